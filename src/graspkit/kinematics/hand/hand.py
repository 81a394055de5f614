"""A hand: fingers on a palm placed in the world, and fingertip inverse kinematics.

Fingertip poses and Jacobians follow docs/conventions.md §11.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.geometry.spatial import adjoint, hat, inverse_transform
from graspkit.kinematics.hand.finger import Finger
from graspkit.kinematics.hand.joints import Coupling, JointMap, LoopClosure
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
    ``base @ finger.forward(x_i)`` with ``x_i`` the values of finger i's chain joints. The hand's
    coordinates ``theta`` are its *independent* joints (:attr:`joint_names`): a joint shared by
    several fingers (same name in their ``joint_names``) appears once, and joints coupled to
    others (:class:`~graspkit.kinematics.hand.joints.Coupling`) are computed from them. Every
    method takes ``theta`` of shape ``(N,)`` or batched ``(..., N)`` (docs/conventions.md §11).

    Parameters
    ----------
    fingers : sequence of Finger
        The fingers; their ``joint_names`` (or ``finger/j`` when absent) identify the joints.
    base : array_like, shape (4, 4), optional
        The palm's pose in the world (identity by default).
    couplings : sequence of Coupling, optional
        Joints that follow others.
    palm : str
        The palm's name (a body name for loaded hands; ``"world"`` when fused into it).
    base_joints : dict of str to float, optional
        The joints above the palm, held at these values to give ``base`` (for the record).
    source : str or Path, optional
        The model file it was loaded from.
    loops : sequence of LoopClosure, optional
        Closed linkages: joints solved so that two chains meet
        (:class:`~graspkit.kinematics.hand.joints.LoopClosure`).

    Attributes
    ----------
    finger_joints : list of list of str
        Per finger, its joints' names, palm to tip (a shared name is one joint).
    finger_limits : list of ndarray
        Per finger, its joints' limits ``(n_i, 2)``, ±inf where there are none.

    Raises
    ------
    InputError
        If there is no finger, ``base`` is not a single pose, a shared joint has different
        limits in two fingers, or a coupling is invalid.

    """

    def __init__(
        self,
        fingers: Sequence[Finger],
        base: ArrayLike | None = None,
        couplings: Sequence[Coupling] = (),
        palm: str = "palm",
        base_joints: dict[str, float] | None = None,
        source: str | Path | None = None,
        loops: Sequence[LoopClosure] = (),
    ) -> None:
        self.source = None if source is None else Path(source)
        self.fingers = tuple(fingers)
        if not self.fingers or not all(isinstance(f, Finger) for f in self.fingers):
            raise InputError("fingers must be a non-empty sequence of Finger")
        pose = np.eye(4) if base is None else check_transform(base, "base")
        if pose.shape != (4, 4):
            raise InputError(f"base must be a single 4x4 transform, got shape {pose.shape}")
        self.base, self.palm = pose, palm
        self.base_joints = dict(base_joints or {})
        limits: dict[str, NDArray[np.float64]] = {}
        self.finger_joints: list[list[str]] = []
        self.finger_limits: list[NDArray[np.float64]] = []
        for i, finger in enumerate(self.fingers):
            label = finger.name or f"finger {i}"
            names = finger.joint_names or [f"{label}/{j}" for j in range(finger.num_joints)]
            bounds = finger.joint_limits
            if bounds is None:
                bounds = np.tile([-np.inf, np.inf], (finger.num_joints, 1))
            for name, bound in zip(names, bounds, strict=True):
                if name in limits and not np.array_equal(limits[name], bound):
                    raise InputError(
                        f"joint {name!r} is shared by two fingers with different limits "
                        f"({limits[name].tolist()} and {bound.tolist()})"
                    )
                limits.setdefault(name, bound)
            self.finger_joints.append(list(names))
            self.finger_limits.append(np.asarray(bounds, dtype=float))
        for loop in loops:  # joints only a loop moves (a four-bar's crank) are file joints too
            for name, bound in loop.limits.items():
                limits.setdefault(name, np.asarray(bound, dtype=float))
        self.joints = JointMap(list(limits), couplings, loops)
        position = {name: j for j, name in enumerate(self.joints.file_joints)}
        self._chains = [np.array([position[n] for n in names]) for names in self.finger_joints]
        self._limits = np.array([limits[n] for n in self.joints.independent]).reshape(-1, 2)
        lift = adjoint(pose)  # the fingers in world coordinates: e^{(Ad_b ξ)^θ} b = b e^{ξ̂θ}
        self._world = [
            Finger((lift @ f.twists.T).T, pose @ f.home, f.joint_limits, f.name, f.joint_names)
            for f in self.fingers
        ]
        sides = [side for loop in self.joints.loops for side in loop.sides]
        self.linkage_joints: list[list[str]] = [list(side.joint_names or []) for side in sides]
        """Per side of each closed linkage (:attr:`JointMap.loops`), its chain's joints; link
        ``(len(fingers) + k, d)`` of :meth:`link_jacobians` is on side ``k``."""
        self._side_chains = [
            np.array([position[n] for n in names]) for names in self.linkage_joints
        ]
        self._side_world = [
            Finger((lift @ f.twists.T).T, pose @ f.home, f.joint_limits, None, f.joint_names)
            for f in sides
        ]

    def __repr__(self) -> str:
        fingers = ", ".join(
            f"{f.name or f'finger {i}'}: {f.num_joints}" for i, f in enumerate(self.fingers)
        )
        where = ", ".join(f"{v:.4g}" for v in self.base[:3, 3])
        coupled = f", {len(self.couplings)} coupled" if self.couplings else ""
        return (
            f"Hand({len(self.fingers)} fingers, {self.num_joints} joints [{fingers}]{coupled}, "
            f"palm {self.palm!r} at ({where}))"
        )

    @property
    def num_joints(self) -> int:
        """The number N of independent joints: the length of ``theta``."""
        return self.joints.num_coordinates

    @property
    def joint_names(self) -> list[str]:
        """The independent joints, in the order of ``theta``."""
        return list(self.joints.independent)

    @property
    def couplings(self) -> tuple[Coupling, ...]:
        """The joints computed from others (MuJoCo joint equalities, URDF mimic joints)."""
        return self.joints.couplings

    @property
    def joint_limits(self) -> NDArray[np.float64]:
        """Lower and upper limits of every independent joint, ``(N, 2)``; ±inf where none."""
        return self._limits.copy()

    def check_theta(self, theta: ArrayLike, name: str = "theta") -> NDArray[np.float64]:
        """Return ``theta`` as a finite ``(..., N)`` array.

        Parameters
        ----------
        theta : array_like, shape (..., N)
            Independent joint values.
        name : str
            How to name the argument in error messages.

        Returns
        -------
        ndarray, shape (..., N)

        Raises
        ------
        InputError
            If ``theta`` is not finite or its last axis is not N long.

        """
        angles = check_finite_array(theta, name, 1)
        if angles.shape[-1] != self.num_joints:
            raise InputError(
                f"{name} must have {self.num_joints} angles (joint values, last axis), "
                f"got shape {angles.shape}"
            )
        return angles

    def neutral_theta(self) -> NDArray[np.float64]:
        """Each joint in the middle of its range; 0 (or its one bound) where unbounded.

        Returns
        -------
        ndarray, shape (N,)

        """
        lower, upper = self._limits[:, 0], self._limits[:, 1]
        finite = np.isfinite(lower) & np.isfinite(upper)
        middle = 0.5 * (np.where(finite, lower, 0.0) + np.where(finite, upper, 0.0))
        return np.clip(middle, lower, upper)

    def check_joint_limits(self, theta: ArrayLike, name: str = "theta") -> NDArray[np.float64]:
        """Return ``theta`` if every value lies within its joint's limits.

        Parameters
        ----------
        theta : array_like, shape (..., N)
            Independent joint values.
        name : str
            How to name the argument in the error message.

        Returns
        -------
        ndarray, shape (..., N)

        Raises
        ------
        InputError
            Naming the first joint (index and name) outside its limits, and the limits.

        """
        angles = self.check_theta(theta, name)
        lower, upper = self._limits[:, 0], self._limits[:, 1]
        outside = np.argwhere((angles < lower) | (angles > upper))
        if outside.size:
            where = tuple(int(i) for i in outside[0])
            j = where[-1]
            more = f" (and {len(outside) - 1} more)" if len(outside) > 1 else ""
            raise InputError(
                f"{name}[{', '.join(map(str, where))}] = {angles[where]:g} (joint "
                f"{self.joint_names[j]!r}) is outside its limits [{lower[j]:g}, {upper[j]:g}]"
                f"{more}"
            )
        return angles

    def file_positions(self, theta: ArrayLike) -> dict[str, float | NDArray[np.float64]]:
        """The value of every joint the fingers move, coupled ones included.

        Parameters
        ----------
        theta : array_like, shape (..., N)
            Independent joint values.

        Returns
        -------
        dict
            File joint name to its value: a float for a single ``theta``, else an array of
            the batch shape.

        """
        angles = self.check_theta(theta)
        values = self.joints.values(angles)
        single = angles.ndim == 1
        return {
            name: float(values[j]) if single else values[..., j]
            for j, name in enumerate(self.joints.file_joints)
        }

    def finger_angles(self, theta: ArrayLike) -> list[NDArray[np.float64]]:
        """The values of each finger's chain joints, palm to tip.

        Parameters
        ----------
        theta : array_like, shape (..., N)
            Independent joint values.

        Returns
        -------
        list of ndarray, each shape (..., n_i)

        """
        values = self.joints.values(self.check_theta(theta))
        return [values[..., chain] for chain in self._chains]

    def fingertip_poses(self, theta: ArrayLike) -> NDArray[np.float64]:
        """World poses of the fingertip frames, ``base @ g_i(x_i)``.

        Parameters
        ----------
        theta : array_like, shape (..., N)
            Independent joint values.

        Returns
        -------
        ndarray, shape (..., k, 4, 4)
            One pose per finger.

        """
        return self._run(theta, poses=True, jacobians=False)[0]

    def spatial_jacobians(self, theta: ArrayLike) -> NDArray[np.float64]:
        """World spatial Jacobians of the fingertips in the independent coordinates.

        ``Ad_base J^s_i(x_i) ∂x_i/∂θ``: the finger's chain Jacobian lifted to the world and
        composed with the couplings by the chain rule (docs/conventions.md §11). The twist
        ``(v_s, ω_s)`` has ``v_s`` the velocity of the body point at the world origin.

        Parameters
        ----------
        theta : array_like, shape (..., N)
            Independent joint values.

        Returns
        -------
        ndarray, shape (..., k, 6, N)
            One Jacobian per finger; columns of joints a finger does not depend on are 0.

        """
        return self._run(theta, poses=False, jacobians=True)[1]

    def kinematics(self, theta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """:meth:`fingertip_poses` and :meth:`spatial_jacobians` from one pass over each chain.

        Parameters
        ----------
        theta : array_like, shape (..., N)
            Independent joint values.

        Returns
        -------
        poses : ndarray, shape (..., k, 4, 4)
        jacobians : ndarray, shape (..., k, 6, N)

        """
        return self._run(theta, poses=True, jacobians=True)

    def _run(
        self, theta: ArrayLike, poses: bool, jacobians: bool
    ) -> tuple[NDArray[np.float64] | None, NDArray[np.float64] | None]:
        """Fingertip poses and/or Jacobians of every finger, one pass down each chain.

        The configurations are flattened onto the last axis for the passes
        (:meth:`Finger._pass`) and put first again in the results. Columns are written at the
        finger's file joints; couplings then apply the chain rule ``J ∂x/∂θ``.
        """
        angles = self.check_theta(theta)
        batch, count = angles.shape[:-1], len(self.fingers)
        values = self.joints.values(angles).reshape(-1, len(self.joints.file_joints)).T
        size = values.shape[1]
        tips = np.empty((count, 4, 4, size)) if poses else None
        columns = np.zeros((count, 6, values.shape[0], size)) if jacobians else None
        for i, (finger, chain) in enumerate(zip(self._world, self._chains, strict=True)):
            finger._pass(
                values[chain],
                None if tips is None else tips[i],
                None if columns is None else columns[i],
                chain,
            )
        if columns is not None and (self.couplings or self.joints.loops):
            chain_rule = self.joints.derivatives(angles).reshape(size, -1, self.num_joints)
            columns = np.einsum("kcmB,Bmn->kcnB", columns, chain_rule)
        return (
            None if tips is None else np.moveaxis(tips, -1, 0).reshape(*batch, count, 4, 4),
            None
            if columns is None
            else np.moveaxis(columns, -1, 0).reshape(*batch, count, 6, self.num_joints),
        )

    def link_jacobians(
        self, theta: ArrayLike, links: Sequence[tuple[int | None, int]]
    ) -> NDArray[np.float64]:
        """World spatial Jacobians of links along the fingers, in the independent coordinates.

        Link ``(i, d)`` is the body that the first ``d`` joints of finger ``i`` move (palm to
        tip): its spatial Jacobian is the first ``d`` columns of the finger's (a later joint
        does not move it), then the chain rule of the couplings (docs/conventions.md §11).
        ``(None, 0)`` is the palm, which θ does not move: a zero Jacobian. ``i ≥ len(fingers)``
        names side ``i − len(fingers)`` of a closed linkage (:attr:`linkage_joints`), for its
        links on no finger's chain (a four-bar's crank). Each finger's chain is passed once
        for all its links and every posture of the batch.

        Parameters
        ----------
        theta : array_like, shape (..., N)
            Independent joint values: one posture or a batch.
        links : sequence of (int or None, int)
            Finger index (or None) and depth per link, the same for every posture.

        Returns
        -------
        ndarray, shape (..., len(links), 6, N)

        Raises
        ------
        InputError
            For a finger index or depth out of range.

        """
        angles = self.check_theta(theta)
        batch = angles.shape[:-1]
        flat = angles.reshape(-1, self.num_joints)
        values = self.joints.values(flat).T  # (M, B): the batch on the last axis
        count, size = values.shape
        out = np.zeros((size, len(links), 6, count))
        chains, passes = self._chains + self._side_chains, self._world + self._side_world
        whole: dict[int, NDArray[np.float64]] = {}  # per finger, its chain's (B, 6, M)
        for index, (finger, depth) in enumerate(links):
            if finger is None:
                continue
            if not 0 <= finger < len(chains):
                raise InputError(f"links[{index}]: no finger {finger}")
            chain = chains[finger]
            if not 0 <= depth <= chain.size:
                raise InputError(f"links[{index}]: finger {finger} has {chain.size} joints")
            if finger not in whole:
                columns = np.zeros((6, count, size))
                passes[finger]._pass(values[chain], None, columns, chain)
                whole[finger] = np.moveaxis(columns, -1, 0)
            out[:, index][:, :, chain[:depth]] = whole[finger][:, :, chain[:depth]]
        if self.couplings or self.joints.loops:
            out = out @ self.joints.derivatives(flat)[:, None]
        return out.reshape(*batch, len(links), 6, self.num_joints)

    def body_jacobians(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Body Jacobians of the fingertips, ``Ad_{g_i⁻¹} J^s_i``, in fingertip coordinates.

        Parameters
        ----------
        theta : array_like, shape (..., N)
            Independent joint values.

        Returns
        -------
        ndarray, shape (..., k, 6, N)

        """
        poses, jacobians = self.kinematics(theta)
        return adjoint(inverse_transform(poses)) @ jacobians

    def inverse_kinematics(
        self,
        targets: ArrayLike,
        normals: ArrayLike | None = None,
        theta0: ArrayLike | None = None,
        restarts: int = 8,
        seed: int = 0,
    ) -> IKResult:
        """Joint values placing each fingertip at ``targets`` (world, ``(k, 3)``).

        With ``normals`` (``(k, 3)``) the fingertip's z axis is also aligned with them.
        Damped least squares within the joint limits, from ``theta0`` (default:
        :meth:`neutral_theta`) and, where that does not reach, from ``restarts`` seeded random
        configurations. Fingers that share no independent joint are solved one at a time;
        fingers linked by a shared or coupled joint are solved together.

        Parameters
        ----------
        targets : array_like, shape (k, 3)
            One world point per finger.
        normals : array_like, shape (k, 3), optional
            Directions for the fingertips' z axes (normalised here).
        theta0 : array_like, shape (N,), optional
            The first guess.
        restarts : int
            Random restarts per group of fingers that does not reach from ``theta0``.
        seed : int
            Seed of the restarts.

        Returns
        -------
        IKResult
            The joint values, and per finger the residual and whether it reached.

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
        theta = self.neutral_theta() if theta0 is None else self.check_theta(theta0, "theta0")
        if theta.shape != (self.num_joints,):
            raise InputError(f"theta0 must have shape ({self.num_joints},), got {theta.shape}")
        theta = np.clip(theta, self._limits[:, 0], self._limits[:, 1])
        rng = np.random.default_rng(seed)
        residuals = np.zeros(len(self.fingers))
        for fingers, columns in self._ik_groups():
            best, best_error = None, None
            for attempt in range(restarts + 1):
                guess = theta.copy()
                if attempt:
                    guess[columns] = self._random_values(columns, rng)
                found, errors = self._solve_group(fingers, columns, points, axes, guess)
                if best_error is None or np.linalg.norm(errors) < np.linalg.norm(best_error):
                    best, best_error = found, errors
                if np.all(best_error <= REACH_TOL):
                    break
            theta, residuals[fingers] = best, best_error
        return IKResult(theta, residuals, residuals <= REACH_TOL)

    def _ik_groups(self) -> list[tuple[list[int], NDArray[np.intp]]]:
        """Fingers linked by shared independent joints, with those joints' columns."""
        chain_rule = self.joints.derivatives(self.neutral_theta())
        uses = [np.flatnonzero(np.any(chain_rule[chain] != 0, axis=0)) for chain in self._chains]
        groups: list[tuple[list[int], set[int]]] = []
        for i, columns in enumerate(uses):
            joined = [g for g in groups if g[1] & set(columns.tolist())]
            fingers, merged = [i], set(columns.tolist())
            for group in joined:
                fingers += group[0]
                merged |= group[1]
                groups.remove(group)
            groups.append((sorted(fingers), merged))
        return [(fingers, np.array(sorted(cols), dtype=int)) for fingers, cols in groups]

    def _random_values(self, columns: NDArray, rng: np.random.Generator) -> NDArray:
        lower, upper = self._limits[columns, 0], self._limits[columns, 1]
        return rng.uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi))

    def _solve_group(
        self,
        fingers: list[int],
        columns: NDArray,
        targets: NDArray,
        axes: NDArray | None,
        theta: NDArray,
    ) -> tuple[NDArray, NDArray]:
        """Damped least squares on ``columns`` with step halving, clipped to the limits."""
        lower, upper = self._limits[columns, 0], self._limits[columns, 1]

        def residual(values: NDArray) -> tuple[NDArray, NDArray, NDArray]:
            poses = self.fingertip_poses(values)[fingers]
            jacobians = self.spatial_jacobians(values)[fingers][..., columns]
            rows, errors, sizes = [], [], []
            for pose, jacobian, i in zip(poses, jacobians, fingers, strict=True):
                point, z = pose[:3, 3], pose[:3, 2]
                # ṗ = v_s + ω_s × p, ż = ω_s × z for the spatial twist (v_s, ω_s).
                rows.append(jacobian[:3] - hat(point) @ jacobian[3:])
                errors.append(targets[i] - point)
                if axes is not None:
                    rows.append(-hat(z) @ jacobian[3:])
                    errors.append(axes[i] - z)
                sizes.append(np.linalg.norm(np.concatenate(errors[-(1 + (axes is not None)) :])))
            return np.concatenate(errors), np.vstack(rows), np.array(sizes)

        error, jacobian, sizes = residual(theta)
        damping = IK_DAMPING
        for _ in range(200):
            norm = np.linalg.norm(error)
            if norm <= IK_TOL:
                break
            gram = jacobian.T @ jacobian
            step = np.linalg.solve(gram + damping * np.eye(columns.size), jacobian.T @ error)
            for _ in range(30):
                trial = theta.copy()
                trial[columns] = np.clip(theta[columns] + step, lower, upper)
                trial_error, trial_jacobian, trial_sizes = residual(trial)
                if np.linalg.norm(trial_error) < norm:
                    theta, error, jacobian, sizes = trial, trial_error, trial_jacobian, trial_sizes
                    damping = max(damping / 3.0, IK_DAMPING_MIN)
                    break
                step *= 0.5
                damping *= 4.0
            else:
                break
        return theta, sizes
