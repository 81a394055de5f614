"""Singular-value indices of the grasp map and of a hand's object map.

docs/conventions.md §8 and §11. Private: :mod:`graspkit.statics.quality` re-exports them.
Singular values below the rank tolerance are exactly 0 (:func:`graspkit._linalg.singular_values`),
so the indices of a rank-deficient map are 0 (or ``inf`` for a ratio with σ_min below), never
rounding noise.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit._linalg import singular_ratio, singular_values
from graspkit.statics._results import batch_value as _shape
from graspkit.statics.grasp import Grasp, check_grasp

# -- singular values of G ----------------------------------------------------------------------


def _grasp_map_values(grasp: Grasp, torque_scale: float | None) -> NDArray[np.float64]:
    return singular_values(grasp.scaled_G(torque_scale))


def min_singular(grasp: Grasp, torque_scale: float | None = 1.0) -> float | NDArray[np.float64]:
    """Smallest singular value ``σ_min(D G)``, ``D = diag(1, 1/λ)`` (docs/conventions.md §8).

    Parameters
    ----------
    grasp : Grasp
        Single or batched grasp.
    torque_scale : float or None
        λ (default 1, the raw G); ``None`` for the per-grasp default of :func:`epsilon`.

    Returns
    -------
    float or ndarray
        σ_min; exactly 0 where G is rank-deficient (σ ≤ ``RANK_RTOL`` σ_max).

    Raises
    ------
    InputError
        For an invalid ``torque_scale``.

    """
    check_grasp(grasp)
    values = _grasp_map_values(grasp, torque_scale)
    return _shape(values[..., -1].reshape(-1), grasp.batch_shape)


def isotropy(grasp: Grasp, torque_scale: float | None = 1.0) -> float | NDArray[np.float64]:
    """``σ_min(D G) / σ_max(D G)`` in [0, 1]; 1 for a grasp equally strong in every direction.

    docs/conventions.md §8.

    Parameters
    ----------
    grasp : Grasp
        Single or batched grasp.
    torque_scale : float or None
        λ, as for :func:`min_singular`.

    Returns
    -------
    float or ndarray
        The ratio; exactly 0 where G is rank-deficient.

    Raises
    ------
    InputError
        For an invalid ``torque_scale``.

    """
    check_grasp(grasp)
    ratio = singular_ratio(_grasp_map_values(grasp, torque_scale))
    return _shape(ratio.reshape(-1), grasp.batch_shape)


def ellipsoid_volume(
    grasp: Grasp, torque_scale: float | None = 1.0
) -> float | NDArray[np.float64]:
    """``√det(D G (D G)ᵀ) = Π σ_i(D G)``: volume (up to a constant) of the force ellipsoid.

    docs/conventions.md §8.

    Parameters
    ----------
    grasp : Grasp
        Single or batched grasp.
    torque_scale : float or None
        λ, as for :func:`min_singular`.

    Returns
    -------
    float or ndarray
        The product; exactly 0 where G is rank-deficient.

    Raises
    ------
    InputError
        For an invalid ``torque_scale``.

    """
    check_grasp(grasp)
    values = _grasp_map_values(grasp, torque_scale)
    return _shape(np.prod(values, axis=-1).reshape(-1), grasp.batch_shape)


# -- hand-configuration indices ----------------------------------------------------------------


def _object_map_values(hand_grasp) -> NDArray[np.float64]:
    return singular_values(hand_grasp.object_map())


def singularity_distance(hand_grasp) -> float:
    """``σ_min(H_O)``, ``H_O = (G Gᵀ)⁻¹ G J_h``: distance of the hand from a singular pose.

    The SynGrasp hand-configuration index (Roa & Suárez's group of indices that depend on the
    hand); ``H_O`` maps joint velocities to the object twist (docs/conventions.md §11).

    Parameters
    ----------
    hand_grasp : HandGrasp
        The hand, its posture and its contacts.

    Returns
    -------
    float
        σ_min; exactly 0 at a singular configuration (σ ≤ ``RANK_RTOL`` σ_max).

    """
    return float(_object_map_values(hand_grasp)[-1])


def manipulability_volume(hand_grasp) -> float:
    """``√det(H_O H_Oᵀ) = Π σ_i(H_O)``: volume of the object-velocity ellipsoid.

    For unit joint speeds (docs/conventions.md §11).

    Parameters
    ----------
    hand_grasp : HandGrasp
        The hand, its posture and its contacts.

    Returns
    -------
    float
        The product; exactly 0 at a singular configuration.

    """
    return float(np.prod(_object_map_values(hand_grasp)))


def transformation_uniformity(hand_grasp) -> float:
    """``σ_max(H_O) / σ_min(H_O)`` ≥ 1: how unevenly joint speeds move the object.

    docs/conventions.md §11.

    Parameters
    ----------
    hand_grasp : HandGrasp
        The hand, its posture and its contacts.

    Returns
    -------
    float
        The ratio; ``inf`` at a singular configuration (σ_min exactly 0), NaN for a zero map.

    """
    values = _object_map_values(hand_grasp)
    top, bottom = float(values[0]), float(values[-1])
    if top == 0.0:
        return float("nan")
    return top / bottom if bottom > 0.0 else float("inf")
