"""Spatial algebra on batched arrays: poses, hat maps, adjoints and the wrench transform.

Twists and wrenches are (linear, angular) everywhere (docs/conventions.md §2).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.tolerances import UNIT_QUATERNION_ATOL, ZERO_AXIS_ATOL, ZERO_QUATERNION_ATOL
from graspkit.validation import check_finite_array


def hat(vectors: NDArray[np.float64]) -> NDArray[np.float64]:
    """Skew-symmetric matrices ``p̂`` with ``p̂ q = p × q``, for ``(..., 3)`` -> ``(..., 3, 3)``."""
    x, y, z = vectors[..., 0], vectors[..., 1], vectors[..., 2]
    zero = np.zeros_like(x)
    return np.stack(
        [
            np.stack([zero, -z, y], axis=-1),
            np.stack([z, zero, -x], axis=-1),
            np.stack([-y, x, zero], axis=-1),
        ],
        axis=-2,
    )


def point_jacobian(
    jacobians: NDArray[np.float64], points: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Velocity Jacobians ``J_v − p̂ J_ω`` of world points ``p`` fixed to bodies.

    A body with world spatial Jacobian ``J = (J_v; J_ω)`` moves its material point at ``p`` with
    velocity ``v_s + ω × p`` (docs/conventions.md §2): ``(..., 6, N)`` and ``(..., 3)`` ->
    ``(..., 3, N)``, batch axes broadcast.
    """
    jacobians = np.asarray(jacobians, dtype=float)
    points = np.asarray(points, dtype=float)
    return jacobians[..., :3, :] - np.cross(points[..., :, None], jacobians[..., 3:, :], axis=-2)


def wrench_transform(
    positions: NDArray[np.float64], rotations: NDArray[np.float64]
) -> NDArray[np.float64]:
    r"""The map ``Ad_{g⁻¹}ᵀ`` taking a wrench in frame ``g = (R, p)`` to the reference frame.

    In 3-D (positions ``(..., 3)``, rotations ``(..., 3, 3)``) it is the ``(..., 6, 6)`` matrix

    .. math:: \mathrm{Ad}_{g^{-1}}^T = \begin{bmatrix} R & 0 \\ \hat p R & R \end{bmatrix}

    (docs/conventions.md §2). In the plane (``(..., 2)``, ``(..., 2, 2)``) it is the
    ``(..., 3, 3)`` matrix ``[[R, 0], [p × R, 1]]`` acting on ``(f_x, f_y, τ_z)``, where row
    ``p × R`` holds ``p_x R_{1j} − p_y R_{0j}``.
    """
    dim = positions.shape[-1]
    batch = np.broadcast_shapes(positions.shape[:-1], rotations.shape[:-2])
    if dim == 3:
        out = np.zeros((*batch, 6, 6))
        out[..., :3, :3] = rotations
        out[..., 3:, 3:] = rotations
        out[..., 3:, :3] = hat(positions) @ rotations
        return out
    out = np.zeros((*batch, 3, 3))
    out[..., :2, :2] = rotations
    out[..., 2, :2] = (
        positions[..., 0, None] * rotations[..., 1, :]
        - positions[..., 1, None] * rotations[..., 0, :]
    )
    out[..., 2, 2] = 1.0
    return out


def adjoint(transforms: NDArray[np.float64]) -> NDArray[np.float64]:
    """``Ad_g = [[R, p̂R], [0, R]]`` of ``(..., 4, 4)`` transforms, ``(..., 6, 6)``."""
    rotation, position = transforms[..., :3, :3], transforms[..., :3, 3]
    out = np.zeros((*transforms.shape[:-2], 6, 6))
    out[..., :3, :3] = rotation
    out[..., 3:, 3:] = rotation
    out[..., :3, 3:] = hat(position) @ rotation
    return out


def inverse_transform(transforms: NDArray[np.float64]) -> NDArray[np.float64]:
    """``g⁻¹ = [[Rᵀ, −Rᵀp], [0, 1]]`` of ``(..., 4, 4)`` transforms."""
    rotation, position = transforms[..., :3, :3], transforms[..., :3, 3]
    out = np.zeros_like(transforms)
    out[..., :3, :3] = np.swapaxes(rotation, -1, -2)
    out[..., :3, 3] = -(np.swapaxes(rotation, -1, -2) @ position[..., None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def twist_exp(twists: NDArray[np.float64], angles: NDArray[np.float64]) -> NDArray[np.float64]:
    """``exp(ξ̂ θ)`` for twists ``(..., 6)`` = (v, ω) and angles ``(...)``, ``(..., 4, 4)``.

    With ``ω ≠ 0``: ``φ = ‖ω‖θ``, unit axis ``a = ω/‖ω‖``, ``u = v/‖ω‖``;
    ``R = e^{âφ}`` (Rodrigues) and ``p = (I − R)(a × u) + a aᵀ u φ``. With ``ω = 0``:
    ``R = I``, ``p = v θ`` (MLS Prop. 2.9).
    """
    v, omega = twists[..., :3], twists[..., 3:]
    theta = np.asarray(angles, dtype=float)[..., None]
    norm = np.linalg.norm(omega, axis=-1, keepdims=True)
    revolute = norm > ZERO_AXIS_ATOL
    safe = np.where(revolute, norm, 1.0)
    axis, linear = np.where(revolute, omega / safe, 0.0), v / safe
    phi = norm * theta
    skew = hat(axis)
    sin, cos = np.sin(phi)[..., None], np.cos(phi)[..., None]
    rotation = np.eye(3) + sin * skew + (1.0 - cos) * (skew @ skew)
    rotation = np.where(revolute[..., None], rotation, np.eye(3))
    turned = ((np.eye(3) - rotation) @ np.cross(axis, linear)[..., None])[..., 0]
    along = axis * np.sum(axis * linear, axis=-1, keepdims=True) * phi
    position = np.where(revolute, turned + along, v * theta)
    out = np.zeros((*rotation.shape[:-2], 4, 4))
    out[..., :3, :3] = rotation
    out[..., :3, 3] = position
    out[..., 3, 3] = 1.0
    return out


def pose(rotation: NDArray[np.float64], position: NDArray[np.float64]) -> NDArray[np.float64]:
    """The homogeneous transform ``[[R, p], [0, 1]]`` of ``(..., 3, 3)`` and ``(..., 3)``.

    The one place that assembles 4×4 poses (``g = (R, p)``, docs/conventions.md §2).
    """
    rotation = np.asarray(rotation, dtype=float)
    position = np.asarray(position, dtype=float)
    batch = np.broadcast_shapes(rotation.shape[:-2], position.shape[:-1])
    out = np.zeros((*batch, 4, 4))
    out[..., :3, :3] = rotation
    out[..., :3, 3] = position
    out[..., 3, 3] = 1.0
    return out


def rotation_about(axis: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    r"""The rotation by ``angle`` about the unit ``axis`` (Rodrigues' formula).

    .. math:: R = I + \sin\theta\, \hat\omega + (1 - \cos\theta)\, \hat\omega^2

    Parameters
    ----------
    axis : ndarray, shape (3,)
        A unit vector.
    angle : float
        The angle (rad), right-handed about ``axis``.

    Returns
    -------
    ndarray, shape (3, 3)

    """
    omega = hat(np.asarray(axis, dtype=float))
    return np.eye(3) + np.sin(angle) * omega + (1.0 - np.cos(angle)) * (omega @ omega)


def wrap_angle(angles: NDArray[np.float64]) -> NDArray[np.float64]:
    """Angles wrapped into ``[−π, π)``: ``(a + π) mod 2π − π``."""
    return (np.asarray(angles, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def rotation_angle(rotations: NDArray[np.float64]) -> NDArray[np.float64]:
    """The angle (rad, in ``[0, π]``) of rotations ``(..., 3, 3)``: ``arccos((tr R − 1) / 2)``.

    The trace is clipped to ``[−1, 3]`` first, so rounding never gives NaN.
    """
    trace = np.trace(np.asarray(rotations, dtype=float), axis1=-2, axis2=-1)
    return np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))


def unit_quaternion(
    quaternions: NDArray[np.float64], name: str = "quaternion", *, given_as_unit: bool = False
) -> NDArray[np.float64]:
    """Quaternions ``(w, x, y, z)`` divided by their lengths (docs/conventions.md §2).

    Parameters
    ----------
    quaternions : array_like, shape (..., 4)
        Scalar part first.
    name : str
        The argument, for messages.
    given_as_unit : bool
        The quaternions were meant to be unit ones (a user typed them): a length further than
        :data:`~graspkit.tolerances.UNIT_QUATERNION_ATOL` from 1 is refused, not normalised.

    Returns
    -------
    ndarray, shape (..., 4)

    Raises
    ------
    InputError
        For a shape other than ``(..., 4)``, non-finite entries, a quaternion shorter than
        :data:`~graspkit.tolerances.ZERO_QUATERNION_ATOL` (no direction), or one not of unit
        length with ``given_as_unit``.

    """
    q = check_finite_array(quaternions, name, 1)
    if q.shape[-1] != 4:
        raise InputError(f"{name} must have shape (..., 4), got {q.shape}")
    length = np.linalg.norm(q, axis=-1, keepdims=True)
    short = length[..., 0] < ZERO_QUATERNION_ATOL
    if np.any(short):
        zero = q.reshape(-1, 4)[short.reshape(-1)][0]
        raise InputError(f"{name}: the quaternion (qw, qx, qy, qz) must not be zero, got {zero}")
    off = np.abs(length[..., 0] - 1.0) > UNIT_QUATERNION_ATOL
    if given_as_unit and np.any(off):
        index = np.flatnonzero(off.reshape(-1))[0]
        wrong, size = q.reshape(-1, 4)[index], float(length.reshape(-1)[index])
        unit = ", ".join(f"{v:.6g}" for v in wrong / size)
        raise InputError(
            f"{name}: the quaternion (qw, qx, qy, qz) {tuple(float(v) for v in wrong)} has "
            f"length {size:.6g}, not 1 (to {UNIT_QUATERNION_ATOL:g}); the unit one in its "
            f"direction is ({unit})"
        )
    return q / length


def rotation_from_quaternion(quaternions: NDArray[np.float64]) -> NDArray[np.float64]:
    r"""The rotations ``(..., 3, 3)`` of unit quaternions ``(w, x, y, z)``, ``(..., 4)``.

    .. math:: R = \begin{bmatrix}
        1 - 2(y^2 + z^2) & 2(xy - wz) & 2(xz + wy) \\
        2(xy + wz) & 1 - 2(x^2 + z^2) & 2(yz - wx) \\
        2(xz - wy) & 2(yz + wx) & 1 - 2(x^2 + y^2)
        \end{bmatrix}

    (docs/conventions.md §2); normalise first with :func:`unit_quaternion`.
    """
    q = np.asarray(quaternions, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=-2,
    )


def quaternion_from_rotation(rotations: NDArray[np.float64]) -> NDArray[np.float64]:
    """The unit quaternions ``(w, x, y, z)``, ``w ≥ 0``, of rotations ``(..., 3, 3)``.

    Shepperd's method (docs/conventions.md §2): of ``4w², 4x², 4y², 4z²`` (read off the trace and
    the diagonal) the largest gives one component by a square root far from zero, and the
    off-diagonal sums and differences divided by it give the other three. Of the pair ``±q``
    standing for a rotation the one with ``w ≥ 0`` is returned (``w = 0``: as found).

    Parameters
    ----------
    rotations : ndarray, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 4)

    """
    r = np.asarray(rotations, dtype=float)
    flat = r.reshape(-1, 3, 3)
    trace = np.trace(flat, axis1=-2, axis2=-1)
    candidates = np.concatenate([trace[:, None], np.diagonal(flat, axis1=-2, axis2=-1)], axis=1)
    case = np.argmax(candidates, axis=1)
    out = np.empty((len(flat), 4))
    for k in range(4):
        m = flat[case == k]
        if k == 0:
            s = 2.0 * np.sqrt(1.0 + trace[case == k])
            q = [
                0.25 * s,
                (m[:, 2, 1] - m[:, 1, 2]) / s,
                (m[:, 0, 2] - m[:, 2, 0]) / s,
                (m[:, 1, 0] - m[:, 0, 1]) / s,
            ]
        elif k == 1:
            s = 2.0 * np.sqrt(1.0 + m[:, 0, 0] - m[:, 1, 1] - m[:, 2, 2])
            q = [
                (m[:, 2, 1] - m[:, 1, 2]) / s,
                0.25 * s,
                (m[:, 0, 1] + m[:, 1, 0]) / s,
                (m[:, 0, 2] + m[:, 2, 0]) / s,
            ]
        elif k == 2:
            s = 2.0 * np.sqrt(1.0 + m[:, 1, 1] - m[:, 0, 0] - m[:, 2, 2])
            q = [
                (m[:, 0, 2] - m[:, 2, 0]) / s,
                (m[:, 0, 1] + m[:, 1, 0]) / s,
                0.25 * s,
                (m[:, 1, 2] + m[:, 2, 1]) / s,
            ]
        else:
            s = 2.0 * np.sqrt(1.0 + m[:, 2, 2] - m[:, 0, 0] - m[:, 1, 1])
            q = [
                (m[:, 1, 0] - m[:, 0, 1]) / s,
                (m[:, 0, 2] + m[:, 2, 0]) / s,
                (m[:, 1, 2] + m[:, 2, 1]) / s,
                0.25 * s,
            ]
        out[case == k] = np.stack(q, axis=-1)
    out = np.where(out[:, :1] >= 0, out, -out) + 0.0
    return out.reshape(*r.shape[:-2], 4)
