r"""A finger: a serial chain by the product of exponentials (docs/conventions.md §11).

.. math:: g(\theta) = e^{\hat\xi_1\theta_1} \cdots e^{\hat\xi_n\theta_n}\, g(0), \qquad
          J^s = [\xi_1,\ \mathrm{Ad}_{e^{\hat\xi_1\theta_1}} \xi_2,\ \dots], \qquad
          J^b = \mathrm{Ad}_{g(\theta)^{-1}} J^s

Twists are ``(v, ω)`` in palm coordinates at θ = 0: revolute ``ξ = (−ω × q, ω)`` with ‖ω‖ = 1,
prismatic ``ξ = (v, 0)`` with ‖v‖ = 1. Angles ``theta`` are ``(..., n)``.
"""

from __future__ import annotations

from collections.abc import Sequence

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

    def _pass(
        self,
        values: NDArray[np.float64],
        tips: NDArray[np.float64] | None = None,
        columns: NDArray[np.float64] | None = None,
        index: Sequence[int] | None = None,
    ) -> None:
        """One pass down the chain for B configurations kept on the *last* axis.

        ``values (n, B)`` are the joint values. The fingertip poses go into ``tips (4, 4, B)``
        and Jacobian column j, ``Ad_{P_{j−1}} ξ_j = (R v + p × R ω, R ω)`` with ``P_{j−1}`` the
        product of the exponentials before joint j, into ``columns[:, index[j]]`` of a
        ``(6, ·, B)`` array. Each exponential is ``A₀ + sin θ A₁ + (1 − cos θ) A₂ + θ A₃``
        (:func:`_exponential_basis`), so the whole batch costs a few contiguous vector
        operations per joint.
        """
        n, count = values.shape
        coefficients = np.empty((n, 4, count))
        coefficients[:, 0], coefficients[:, 1] = 1.0, np.sin(values)
        coefficients[:, 2], coefficients[:, 3] = 1.0 - np.cos(values), values
        exps = (self._basis @ coefficients).reshape(n, 3, 4, count)
        rotation, position = None, None
        for j in range(n):
            if columns is not None:
                linear, angular = columns[:3, index[j]], columns[3:, index[j]]
                v, w = self.twists[j, :3], self.twists[j, 3:]
                if rotation is None:
                    linear[:], angular[:] = v[:, None], w[:, None]
                else:
                    np.einsum("acB,c->aB", rotation, w, out=angular)
                    np.einsum("acB,c->aB", rotation, v, out=linear)
                    linear[0] += position[1] * angular[2] - position[2] * angular[1]
                    linear[1] += position[2] * angular[0] - position[0] * angular[2]
                    linear[2] += position[0] * angular[1] - position[1] * angular[0]
            if rotation is None:
                rotation, position = exps[0, :, :3], exps[0, :, 3]
            else:
                position = np.einsum("acB,cB->aB", rotation, exps[j, :, 3]) + position
                rotation = np.einsum("acB,cbB->abB", rotation, exps[j, :, :3])
        if tips is not None:
            np.einsum("acB,cb->abB", rotation, self.home[:3, :3], out=tips[:3, :3])
            np.einsum("acB,c->aB", rotation, self.home[:3, 3], out=tips[:3, 3])
            tips[:3, 3] += position
            tips[3, :3], tips[3, 3] = 0.0, 1.0

    def _run(
        self, theta: ArrayLike, poses: bool, jacobians: bool
    ) -> tuple[NDArray[np.float64] | None, NDArray[np.float64] | None]:
        """:meth:`_pass` on ``theta (..., n)``, returned with the batch axes first again."""
        angles = self._angles(theta)
        batch, n = angles.shape[:-1], self.num_joints
        values = angles.reshape(-1, n).T
        tips = np.empty((4, 4, values.shape[1])) if poses else None
        columns = np.empty((6, n, values.shape[1])) if jacobians else None
        self._pass(values, tips, columns, range(n))
        return (
            None if tips is None else np.moveaxis(tips, -1, 0).reshape(*batch, 4, 4),
            None if columns is None else np.moveaxis(columns, -1, 0).reshape(*batch, 6, n),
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
        return self._run(theta, poses=True, jacobians=True)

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
        return self._run(theta, poses=True, jacobians=False)[0]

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
        return self._run(theta, poses=False, jacobians=True)[1]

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
