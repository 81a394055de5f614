"""Spatial algebra on batched arrays: poses, hat maps, adjoints and the wrench transform.

Twists and wrenches are (linear, angular) everywhere (docs/conventions.md §2).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit.tolerances import ZERO_AXIS_ATOL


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
