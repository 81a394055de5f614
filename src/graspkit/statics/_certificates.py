"""Independent re-checks of the certificates that closure and force results carry.

These kernels take the grasp map recomputed from the grasp, never the solver's matrices, and
work on batches (leading axes). They are what ``verify()`` of every result calls.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit._linalg import clearly_nonsingular_factor, lapack, numerical_rank
from graspkit.statics._formulation import ConeLayout
from graspkit.tolerances import UNIT_DIRECTION_ATOL, VERIFY_TOL


def matrix_scale(matrix: NDArray[np.float64]) -> NDArray[np.float64]:
    """``max(1, max |entry|)`` per matrix of a batch: the scale residuals are relative to."""
    return np.maximum(1.0, np.max(np.abs(matrix), axis=(-2, -1)))


def internal_force_holds(
    layout: ConeLayout,
    grasp_map: NDArray[np.float64],
    variables: NDArray[np.float64],
    *,
    full_rank: NDArray[np.bool_] | None = None,
) -> NDArray[np.bool_]:
    """Whether ``variables`` prove force closure: full rank and a kernel point inside the cones.

    With ``A = G S`` restricted to the free variables and ``Aᵀ = Q R`` (a batched QR), the
    rank is p where ``R`` shows it clearly (:func:`clearly_nonsingular_factor`), else by the
    SVD (:func:`numerical_rank`); at rank p, ``variables`` (``(..., n)``, forces or generator
    weights) are projected onto ``ker A`` exactly (``z − Q Qᵀ z``) and must then lie strictly
    inside the cones. NaN rows are False. A caller that has already proven ``rank A = p``
    (:func:`~graspkit._linalg.clearly_full_row_rank` of the same ``A``) passes ``full_rank``
    (all True) and skips the rank test.
    """
    free = layout.free
    matrix = (grasp_map @ layout.to_forces)[..., free]
    p, columns = matrix.shape[-2:]
    if columns < p:
        return np.zeros(variables.shape[:-1], dtype=bool)
    point = np.nan_to_num(variables[..., free])
    with lapack("the projection onto ker G"):
        basis, upper = np.linalg.qr(np.swapaxes(matrix, -1, -2))
    projected = point - (basis @ (np.swapaxes(basis, -1, -2) @ point[..., None]))[..., 0]
    full = np.zeros(variables.shape)
    full[..., free] = projected
    inside = layout.rows.margin(full) > 0.0
    if full_rank is not None:
        return inside & full_rank & np.all(np.isfinite(variables), axis=-1)
    full_rank = np.array(clearly_nonsingular_factor(upper, np.linalg.norm(matrix, axis=(-2, -1))))
    unclear = ~full_rank & inside
    full_rank[unclear] = numerical_rank(matrix[unclear]) == p
    return inside & full_rank & np.all(np.isfinite(variables), axis=-1)


def separating_wrench_holds(
    layout: ConeLayout, grasp_map: NDArray[np.float64], direction: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """Whether the unit vector ``v`` (``(..., p)``) has ``Gᵀv`` in the dual of the cones.

    Then ``vᵀ G x ≥ 0`` for every admissible ``x``: no wrench with ``vᵀw < 0`` can be applied,
    which disproves force closure. NaN rows are False.
    """
    finite = np.all(np.isfinite(direction), axis=-1)
    vector = np.nan_to_num(direction)
    unit = np.abs(np.linalg.norm(vector, axis=-1) - 1.0) <= UNIT_DIRECTION_ATOL
    covector = (vector[..., None, :] @ grasp_map)[..., 0, :]
    dual = layout.dual_margin(covector) >= -VERIFY_TOL * matrix_scale(grasp_map)
    return finite & unit & dual


def _residual_scale(grasp_map: NDArray, wrench: NDArray, forces: NDArray) -> NDArray:
    """``1 + ‖w‖∞ + max|G| ‖x‖∞``: what the residual of ``G x = w`` is measured against."""
    return (
        1.0
        + np.max(np.abs(wrench), axis=-1)
        + matrix_scale(grasp_map) * np.max(np.abs(forces), axis=-1)
    )


def forces_hold(
    layout: ConeLayout,
    grasp_map: NDArray[np.float64],
    wrench: NDArray[np.float64],
    variables: NDArray[np.float64],
    max_normal: float | None,
) -> NDArray[np.bool_]:
    """Whether ``variables`` give forces in the cones with ``G x = w`` (and ``x_n ≤ max_normal``).

    ``variables`` are forces (exact cones) or generator weights (linearised), ``(..., n)``.
    NaN rows are False.
    """
    finite = np.all(np.isfinite(variables), axis=-1)
    point = np.nan_to_num(variables)
    forces = point @ layout.to_forces.T
    residual = np.max(np.abs((grasp_map @ forces[..., None])[..., 0] - wrench), axis=-1)
    size = np.maximum(1.0, np.max(np.abs(point), axis=-1))
    ok = residual <= VERIFY_TOL * _residual_scale(grasp_map, wrench, forces)
    ok &= layout.rows.margin(point) >= -VERIFY_TOL * size
    ok &= layout.rows.forced_residual(point) <= VERIFY_TOL * size
    if max_normal is not None:
        normals = point @ layout.normal_rows.T
        ok &= np.all(normals <= max_normal * (1.0 + VERIFY_TOL), axis=-1)
    return finite & ok


def infeasibility_holds(
    layout: ConeLayout,
    grasp_map: NDArray[np.float64],
    wrench: NDArray[np.float64],
    direction: NDArray[np.float64],
    bound_multipliers: NDArray[np.float64],
    max_normal: float | None,
) -> NDArray[np.bool_]:
    """Whether ``(v, u)`` proves that no admissible ``x`` has ``G x = w``.

    The Farkas certificate: ``u ≥ 0``, ``Gᵀv + Σ_i u_i e_{i,n}`` in the dual cones and
    ``vᵀw + max_normal Σ u_i < 0`` (``u = 0`` without a normal-force bound). For every
    admissible x, ``vᵀw = vᵀGx ≥ −Σ u_i x_{i,n} ≥ −max_normal Σ u_i``: a contradiction.
    NaN rows are False.
    """
    finite = np.all(np.isfinite(direction), axis=-1) & np.all(np.isfinite(bound_multipliers), -1)
    vector = np.nan_to_num(direction)
    bounds = np.nan_to_num(bound_multipliers)
    covector = (vector[..., None, :] @ grasp_map)[..., 0, :]
    covector[..., layout.grasp.normal_components] += bounds
    scale = matrix_scale(grasp_map)
    ok = layout.dual_margin(covector) >= -VERIFY_TOL * scale
    ok &= np.all(bounds >= -VERIFY_TOL, axis=-1)
    limit = 0.0 if max_normal is None else max_normal
    gap = np.sum(vector * wrench, axis=-1) + limit * np.sum(bounds, axis=-1)
    ok &= gap < -VERIFY_TOL * (1.0 + np.max(np.abs(wrench), axis=-1))
    return finite & ok
