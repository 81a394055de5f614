r"""A finger: a serial chain by the product of exponentials (docs/conventions.md §11).

.. math:: g(\theta) = e^{\hat\xi_1\theta_1} \cdots e^{\hat\xi_n\theta_n}\, g(0), \qquad
          J^s = [\xi_1,\ \mathrm{Ad}_{e^{\hat\xi_1\theta_1}} \xi_2,\ \dots], \qquad
          J^b = \mathrm{Ad}_{g(\theta)^{-1}} J^s

Twists are ``(v, ω)`` in palm coordinates at θ = 0: revolute ``ξ = (−ω × q, ω)`` with ‖ω‖ = 1,
prismatic ``ξ = (v, 0)`` with ‖v‖ = 1. Angles ``theta`` are ``(..., n)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.geometry.spatial import adjoint, hat, inverse_transform
from graspkit.tolerances import UNIT_TWIST_ATOL, ZERO_AXIS_ATOL
from graspkit.validation import check_finite_array, check_transform


class Finger:
    """A serial chain from the palm to a fingertip frame.

    Parameters
    ----------
    twists : array_like, shape (n, 6)
        Joint twists ``(v, ω)`` in palm coordinates at θ = 0 (unit ω, or ω = 0 and unit v).
    home : array_like, shape (4, 4)
        The fingertip frame in palm coordinates at θ = 0.
    joint_limits : array_like, shape (n, 2), optional
        Lower and upper joint limits (rad or m), ±inf where a joint has none; unlimited when
        omitted.
    name : str, optional
    joint_names : sequence of str, optional
        Names of the joints (from a model file), in chain order.
    tip : str, optional
        The site or body of the model file whose frame is the fingertip frame.

    """

    def __init__(
        self,
        twists: ArrayLike,
        home: ArrayLike,
        joint_limits: ArrayLike | None = None,
        name: str | None = None,
        joint_names: list[str] | None = None,
        tip: str | None = None,
    ) -> None:
        xi = check_finite_array(twists, "twists", 2)
        if xi.ndim != 2 or xi.shape[1] != 6 or xi.shape[0] < 1:
            raise InputError(f"twists must have shape (n, 6) with n >= 1, got {xi.shape}")
        angular = np.linalg.norm(xi[:, 3:], axis=1)
        linear = np.linalg.norm(xi[:, :3], axis=1)
        unit = np.where(angular > ZERO_AXIS_ATOL, angular, linear)
        if np.any(np.abs(unit - 1.0) > UNIT_TWIST_ATOL):
            raise InputError(
                "twists: each needs a unit ω (revolute) or ω = 0 and unit v (prismatic)"
            )
        pose = check_transform(home, "home")
        if pose.shape != (4, 4):
            raise InputError(f"home must be a single 4x4 transform, got shape {pose.shape}")
        limits = None
        if joint_limits is not None:
            limits = _check_limits(joint_limits, xi.shape[0])
        if joint_names is not None and len(joint_names) != xi.shape[0]:
            raise InputError(f"joint_names must name {xi.shape[0]} joints, got {len(joint_names)}")
        self.twists, self.home, self.joint_limits, self.name = xi, pose, limits, name
        self.tip = tip if tip is not None else name
        self._basis = _exponential_basis(xi)
        self.joint_names = None if joint_names is None else list(joint_names)

    @property
    def num_joints(self) -> int:
        """The number n of joints."""
        return self.twists.shape[0]

    def _angles(self, theta: ArrayLike) -> NDArray[np.float64]:
        angles = check_finite_array(theta, "theta", 1)
        if angles.shape[-1] != self.num_joints:
            raise InputError(f"theta must have {self.num_joints} angles, got shape {angles.shape}")
        return angles

    def _prefixes(self, angles: NDArray) -> tuple[NDArray, NDArray]:
        """Rotations and positions of the products ``e^{ξ̂₁θ₁}⋯e^{ξ̂ⱼθⱼ}``, j = 0..n.

        ``angles (..., n)`` are flattened to a batch of B configurations, kept on the *last*
        axis so that every step is a few contiguous vector operations: shapes
        ``(n + 1, 3, 3, B)`` and ``(n + 1, 3, B)``, j = 0 the identity. Each exponential is
        ``A₀ + sin θ A₁ + (1 − cos θ) A₂ + θ A₃`` with the constant matrices of
        :func:`_exponential_basis`.
        """
        n = self.num_joints
        flat = angles.reshape(-1, n).T  # (n, B)
        coefficients = np.stack([np.ones_like(flat), np.sin(flat), 1.0 - np.cos(flat), flat], 1)
        exps = (self._basis @ coefficients).reshape(n, 3, 4, -1)  # (n, 3, 4, B)
        rotations = np.empty((n + 1, 3, 3, flat.shape[1]))
        positions = np.empty((n + 1, 3, flat.shape[1]))
        rotations[0], positions[0] = np.eye(3)[:, :, None], 0.0
        for j in range(n):
            rotations[j + 1] = np.einsum("acB,cbB->abB", rotations[j], exps[j, :, :3])
            positions[j + 1] = np.einsum("acB,cB->aB", rotations[j], exps[j, :, 3]) + positions[j]
        return rotations, positions

    def _tip(self, rotations: NDArray, positions: NDArray) -> NDArray[np.float64]:
        """``e^{ξ̂₁θ₁}⋯e^{ξ̂ₙθₙ} g(0)`` from the last prefix, ``(B, 4, 4)``."""
        out = np.zeros((rotations.shape[-1], 4, 4))
        out[:, :3, :3] = np.einsum("acB,cb->Bab", rotations[-1], self.home[:3, :3])
        out[:, :3, 3] = np.einsum("acB,c->Ba", rotations[-1], self.home[:3, 3]) + positions[-1].T
        out[:, 3, 3] = 1.0
        return out

    def _columns(self, rotations: NDArray, positions: NDArray) -> NDArray[np.float64]:
        """Columns ``Ad_{P_{j−1}} ξ_j = (R v + p × R ω, R ω)`` of the prefixes, ``(n, 6, B)``."""
        angular = np.einsum("jacB,jc->jaB", rotations[:-1], self.twists[:, 3:])
        linear = np.einsum("jacB,jc->jaB", rotations[:-1], self.twists[:, :3])
        linear += np.cross(positions[:-1], angular, axis=1)
        return np.concatenate([linear, angular], axis=1)

    def _batched(self, theta: ArrayLike) -> tuple[NDArray, NDArray, tuple[int, ...]]:
        """Tip poses ``(B, 4, 4)``, Jacobian columns ``(n, 6, B)`` and the batch shape."""
        angles = self._angles(theta)
        rotations, positions = self._prefixes(angles)
        return (
            self._tip(rotations, positions),
            self._columns(rotations, positions),
            angles.shape[:-1],
        )

    def kinematics(self, theta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The fingertip poses and spatial Jacobians together, from one pass over the chain.

        Parameters
        ----------
        theta : array_like, shape (..., n)
            Joint angles.

        Returns
        -------
        poses : ndarray, shape (..., 4, 4)
            As :meth:`forward`.
        jacobians : ndarray, shape (..., 6, n)
            As :meth:`spatial_jacobian`.

        """
        poses, columns, batch = self._batched(theta)
        jacobians = np.moveaxis(columns, -1, 0).transpose(0, 2, 1)  # (B, 6, n)
        return poses.reshape(*batch, 4, 4), jacobians.reshape(*batch, 6, self.num_joints)

    def forward(self, theta: ArrayLike) -> NDArray[np.float64]:
        """The fingertip frame in palm coordinates, ``g(θ)`` (docs/conventions.md §11).

        Parameters
        ----------
        theta : array_like, shape (..., n)
            Joint angles (rad for revolute joints, m for prismatic ones).

        Returns
        -------
        ndarray, shape (..., 4, 4)
            The fingertip poses.

        Raises
        ------
        InputError
            If ``theta`` is not finite or has the wrong number of angles.

        """
        angles = self._angles(theta)
        return self._tip(*self._prefixes(angles)).reshape(*angles.shape[:-1], 4, 4)

    def spatial_jacobian(self, theta: ArrayLike) -> NDArray[np.float64]:
        """The spatial Jacobian ``J^s(θ)`` in palm coordinates (docs/conventions.md §11).

        Column j is ``Ad_{e^{ξ̂₁θ₁}⋯e^{ξ̂_{j−1}θ_{j−1}}} ξ_j``.

        Parameters
        ----------
        theta : array_like, shape (..., n)
            Joint angles.

        Returns
        -------
        ndarray, shape (..., 6, n)
            The Jacobians, twists ``(v, ω)`` per column.

        Raises
        ------
        InputError
            If ``theta`` is not finite or has the wrong number of angles.

        """
        return self.kinematics(theta)[1]

    def body_jacobian(self, theta: ArrayLike) -> NDArray[np.float64]:
        """The body Jacobian ``J^b(θ) = Ad_{g(θ)⁻¹} J^s(θ)`` (docs/conventions.md §11).

        Parameters
        ----------
        theta : array_like, shape (..., n)
            Joint angles.

        Returns
        -------
        ndarray, shape (..., 6, n)
            The Jacobians in fingertip coordinates.

        Raises
        ------
        InputError
            If ``theta`` is not finite or has the wrong number of angles.

        """
        angles = self._angles(theta)
        return adjoint(inverse_transform(self.forward(angles))) @ self.spatial_jacobian(angles)

    def __repr__(self) -> str:
        limits = "unlimited" if self.joint_limits is None else "limited"
        return f"Finger({self.name or 'unnamed'}, {self.num_joints} joints, {limits})"


def _check_limits(joint_limits: ArrayLike, count: int) -> NDArray[np.float64]:
    """Joint limits ``(count, 2)``: numbers, no NaN, lower ≤ upper; ±inf means unbounded."""
    try:
        limits = np.asarray(joint_limits, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"joint_limits must be numbers, got {joint_limits!r}") from exc
    if (
        limits.shape != (count, 2)
        or np.any(np.isnan(limits))
        or np.any(limits[:, 0] > limits[:, 1])
    ):
        raise InputError(
            f"joint_limits must be ({count}, 2) with lower <= upper (±inf for none), got {limits}"
        )
    return limits


def _exponential_basis(twists: NDArray[np.float64]) -> NDArray[np.float64]:
    r"""The constant matrices of the twist exponentials, top three rows flattened, ``(n, 12, 4)``.

    ``e^{ξ̂θ} = A₀ + sin θ A₁ + (1 − cos θ) A₂ + θ A₃``. A revolute twist ``(v, ω)`` with
    ``‖ω‖ = 1`` rotates by Rodrigues, ``R = I + sin θ K + (1 − cos θ) K²`` with ``K = ω̂``, and
    translates by ``p = (I − R)(ω × v) + ω ωᵀ v θ`` (MLS Prop. 2.9); a prismatic one ``(v, 0)``
    is ``R = I``, ``p = v θ``.
    """
    out = np.zeros((twists.shape[0], 4, 3, 4))
    out[:, 0, :, :3] = np.eye(3)
    for j, (v, w) in enumerate(zip(twists[:, :3], twists[:, 3:], strict=True)):
        if np.linalg.norm(w) <= ZERO_AXIS_ATOL:
            out[j, 3, :, 3] = v
            continue
        skew = hat(w)
        offset = np.cross(w, v)
        out[j, 1, :, :3], out[j, 1, :, 3] = skew, -skew @ offset
        out[j, 2, :, :3], out[j, 2, :, 3] = skew @ skew, -skew @ skew @ offset
        out[j, 3, :, 3] = w * (w @ v)
    return out.reshape(-1, 4, 12).transpose(0, 2, 1).copy()  # (n, 12, 4): entries by coefficient
