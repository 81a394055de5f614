"""A hand: fingers on a palm placed in the world, and fingertip inverse kinematics.

Fingertip poses and Jacobians follow docs/conventions.md §11.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.geometry.spatial import adjoint, hat
from graspkit.kinematics.hand.finger import Finger
from graspkit.tolerances import IK_DAMPING, IK_DAMPING_MIN, IK_TOL, REACH_TOL
from graspkit.validation import check_finite_array, check_transform, check_unit_vectors


@dataclass(frozen=True, repr=False)
class IKResult:
    """Inverse kinematics: all joint angles, and per finger the residual and whether it reached.

    ``residuals[i]`` is the norm of the position error (plus the normal error when normals were
    given) of finger i at the returned ``theta``; ``reached = residuals <= REACH_TOL``.

    Attributes
    ----------
    theta : ndarray, shape (n_joints,)
        The joint angles found, finger after finger.
    residuals : ndarray, shape (k,)
        Per finger, the remaining error.
    reached : ndarray of bool, shape (k,)
        Per finger, whether its target was reached.

    """

    theta: NDArray[np.float64]
    residuals: NDArray[np.float64]
    reached: NDArray[np.bool_]

    @property
    def success(self) -> bool:
        """Whether every finger reached its target."""
        return bool(np.all(self.reached))

    def __repr__(self) -> str:
        return (
            f"IKResult({int(np.count_nonzero(self.reached))} of {self.reached.size} fingers "
            f"reached, worst residual {float(np.max(self.residuals)):.3g})"
        )


class Hand:
    """Fingers attached to a palm whose pose in the world is ``base``.

    Finger twists are in palm coordinates, so a fingertip in the world is
    ``base @ finger.forward(θ_i)``; ``theta`` holds all joints, finger after finger.
    """

    def __init__(self, fingers: Sequence[Finger], base: ArrayLike | None = None) -> None:
        self.fingers = tuple(fingers)
        if not self.fingers or not all(isinstance(f, Finger) for f in self.fingers):
            raise InputError("fingers must be a non-empty sequence of Finger")
        pose = np.eye(4) if base is None else check_transform(base, "base")
        if pose.shape != (4, 4):
            raise InputError(f"base must be a single 4x4 transform, got shape {pose.shape}")
        self.base = pose
        self.offsets = (0, *np.cumsum([f.num_joints for f in self.fingers]).tolist())

    def __repr__(self) -> str:
        fingers = ", ".join(
            f"{f.name or f'finger {i}'}: {f.num_joints}" for i, f in enumerate(self.fingers)
        )
        where = ", ".join(f"{v:.4g}" for v in self.base[:3, 3])
        return (
            f"Hand({len(self.fingers)} fingers, {self.num_joints} joints [{fingers}], "
            f"palm at ({where}))"
        )

    @property
    def joint_limits(self) -> NDArray[np.float64]:
        """Lower and upper limits of every joint, ``(n_joints, 2)``; ±inf where unlimited."""
        parts = []
        for finger in self.fingers:
            if finger.joint_limits is None:
                parts.append(np.tile([-np.inf, np.inf], (finger.num_joints, 1)))
            else:
                parts.append(finger.joint_limits)
        return np.concatenate(parts)

    @property
    def joint_names(self) -> list[str]:
        """A name per joint: the model file's, else ``finger/j``."""
        names = []
        for i, finger in enumerate(self.fingers):
            label = finger.name or f"finger {i}"
            own = finger.joint_names or [f"{label}/{j}" for j in range(finger.num_joints)]
            names.extend(own)
        return names

    def neutral_theta(self) -> NDArray[np.float64]:
        """Joint angles in the middle of every joint's range (0 for unlimited joints).

        Returns
        -------
        ndarray, shape (n_joints,)
            The angles, finger after finger.

        """
        return self._default_start()

    def check_joint_limits(self, theta: ArrayLike, name: str = "theta") -> NDArray[np.float64]:
        """Return ``theta`` (n_joints,) if every angle lies within its joint's limits.

        Parameters
        ----------
        theta : array_like, shape (n_joints,)
            All joint angles, finger after finger.
        name : str
            How to name the argument in the error message.

        Returns
        -------
        ndarray, shape (n_joints,)
            The angles as an array.

        Raises
        ------
        InputError
            Naming the first joint (index and name) outside its limits, and the limits.

        """
        angles = np.concatenate(self.split(theta, name))
        limits = self.joint_limits
        outside = np.flatnonzero((angles < limits[:, 0]) | (angles > limits[:, 1]))
        if outside.size:
            j = int(outside[0])
            more = f" (and {outside.size - 1} more)" if outside.size > 1 else ""
            raise InputError(
                f"{name}[{j}] = {angles[j]:g} (joint {self.joint_names[j]!r}) is outside its "
                f"limits [{limits[j, 0]:g}, {limits[j, 1]:g}]{more}"
            )
        return angles

    @property
    def num_joints(self) -> int:
        """The number of joints of all fingers together."""
        return self.offsets[-1]

    def split(self, theta: ArrayLike, name: str = "theta") -> list[NDArray[np.float64]]:
        """``theta`` (n_joints,) as one array per finger.

        Parameters
        ----------
        theta : array_like, shape (n_joints,)
            All joint angles, finger after finger.
        name : str
            How to name the argument in error messages.

        Returns
        -------
        list of ndarray
            One array of ``n_i`` angles per finger.

        Raises
        ------
        InputError
            If ``theta`` is not finite or has the wrong length.

        """
        angles = check_finite_array(theta, name, 1)
        if angles.shape != (self.num_joints,):
            raise InputError(
                f"{name} must have {self.num_joints} angles, got shape {angles.shape}"
            )
        return [angles[a:b] for a, b in zip(self.offsets[:-1], self.offsets[1:], strict=True)]

    def fingertip_poses(self, theta: ArrayLike) -> NDArray[np.float64]:
        """World poses of the fingertip frames, ``base @ g_i(θ_i)``.

        Parameters
        ----------
        theta : array_like, shape (n_joints,)
            All joint angles, finger after finger.

        Returns
        -------
        ndarray, shape (k, 4, 4)
            One pose per finger.

        """
        return np.stack(
            [
                self.base @ f.forward(t)
                for f, t in zip(self.fingers, self.split(theta), strict=True)
            ]
        )

    def spatial_jacobians(self, theta: ArrayLike) -> list[NDArray[np.float64]]:
        """World spatial Jacobian of each finger, ``Ad_base J^s`` (docs/conventions.md §11).

        Parameters
        ----------
        theta : array_like, shape (n_joints,)
            All joint angles, finger after finger.

        Returns
        -------
        list of ndarray, each shape (6, n_i)
            One Jacobian per finger.

        """
        lift = adjoint(self.base)
        return [
            lift @ f.spatial_jacobian(t)
            for f, t in zip(self.fingers, self.split(theta), strict=True)
        ]

    def inverse_kinematics(
        self,
        targets: ArrayLike,
        normals: ArrayLike | None = None,
        theta0: ArrayLike | None = None,
        restarts: int = 8,
        seed: int = 0,
    ) -> IKResult:
        """Joint angles placing each fingertip at ``targets`` (world, ``(k, 3)``).

        With ``normals`` (``(k, 3)``) the fingertip's z axis is also aligned with them.
        Damped least squares within the joint limits, from ``theta0`` (default: mid-range or
        0) and, where that does not reach, from ``restarts`` seeded random configurations.

        Parameters
        ----------
        targets : array_like, shape (k, 3)
            One world point per finger.
        normals : array_like, shape (k, 3), optional
            Directions for the fingertips' z axes (normalised here).
        theta0 : array_like, shape (n_joints,), optional
            The first guess.
        restarts : int
            Random restarts per finger that does not reach from ``theta0``.
        seed : int
            Seed of the restarts.

        Returns
        -------
        IKResult
            The angles, and per finger the residual and whether it reached.

        Raises
        ------
        InputError
            If an argument has the wrong shape or is not finite, or a normal is zero.

        """
        points = check_finite_array(targets, "targets", 2)
        if points.shape != (len(self.fingers), 3):
            raise InputError(
                f"targets must have shape ({len(self.fingers)}, 3), got {points.shape}"
            )
        axes = None if normals is None else check_unit_vectors(normals, "normals")
        if axes is not None and axes.shape != points.shape:
            raise InputError(f"normals must have shape {points.shape}, got {axes.shape}")
        start = (
            self._default_start() if theta0 is None else check_finite_array(theta0, "theta0", 1)
        )
        starts = self.split(start)
        rng = np.random.default_rng(seed)
        solution, residuals = [], []
        for i, finger in enumerate(self.fingers):
            goal_axis = None if axes is None else axes[i]
            best, best_error = None, np.inf
            for attempt in range(restarts + 1):
                guess = starts[i] if attempt == 0 else self._random_angles(finger, rng)
                theta, error = self._solve_finger(finger, points[i], goal_axis, guess)
                if error < best_error:
                    best, best_error = theta, error
                if best_error <= REACH_TOL:
                    break
            solution.append(best)
            residuals.append(best_error)
        errors = np.array(residuals)
        return IKResult(np.concatenate(solution), errors, errors <= REACH_TOL)

    def _default_start(self) -> NDArray[np.float64]:
        parts = []
        for finger in self.fingers:
            if finger.joint_limits is None:
                parts.append(np.zeros(finger.num_joints))
            else:
                parts.append(finger.joint_limits.mean(axis=1))
        return np.concatenate(parts)

    @staticmethod
    def _random_angles(finger: Finger, rng: np.random.Generator) -> NDArray[np.float64]:
        if finger.joint_limits is None:
            return rng.uniform(-np.pi, np.pi, finger.num_joints)
        return rng.uniform(finger.joint_limits[:, 0], finger.joint_limits[:, 1])

    def _solve_finger(
        self, finger: Finger, target: NDArray, axis: NDArray | None, theta: NDArray
    ) -> tuple[NDArray, float]:
        """Damped least squares with step halving and clipping to the joint limits."""
        lift = adjoint(self.base)
        lower, upper = (
            (np.full(finger.num_joints, -np.inf), np.full(finger.num_joints, np.inf))
            if finger.joint_limits is None
            else (finger.joint_limits[:, 0], finger.joint_limits[:, 1])
        )

        def residual(angles: NDArray) -> tuple[NDArray, NDArray]:
            pose = self.base @ finger.forward(angles)
            jacobian = lift @ finger.spatial_jacobian(angles)
            point, z = pose[:3, 3], pose[:3, 2]
            # ṗ = v_s + ω_s × p, ż = ω_s × z for the spatial twist (v_s, ω_s).
            rows = [jacobian[:3] - hat(point) @ jacobian[3:]]
            errors = [target - point]
            if axis is not None:
                rows.append(-hat(z) @ jacobian[3:])
                errors.append(axis - z)
            return np.concatenate(errors), np.vstack(rows)

        theta = np.clip(theta, lower, upper)
        error, jacobian = residual(theta)
        damping = IK_DAMPING
        for _ in range(200):
            norm = np.linalg.norm(error)
            if norm <= IK_TOL:
                break
            gram = jacobian.T @ jacobian
            step = np.linalg.solve(gram + damping * np.eye(len(theta)), jacobian.T @ error)
            for _ in range(30):
                trial = np.clip(theta + step, lower, upper)
                trial_error, trial_jacobian = residual(trial)
                if np.linalg.norm(trial_error) < norm:
                    theta, error, jacobian = trial, trial_error, trial_jacobian
                    damping = max(damping / 3.0, IK_DAMPING_MIN)
                    break
                step *= 0.5
                damping *= 4.0
            else:
                break
        return theta, float(np.linalg.norm(error))
