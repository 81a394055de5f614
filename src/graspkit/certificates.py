"""Independent re-checks of the certificates that closure and force results carry.

These kernels take the grasp map recomputed from the grasp, never the solver's matrices, and
work on batches (leading axes). They are what ``verify()`` of every result calls.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit.formulation import ConeLayout
from graspkit.tolerances import RANK_RTOL, VERIFY_TOL


def numerical_rank(matrix: NDArray[np.float64]) -> NDArray[np.intp]:
    """Rank of ``(..., r, c)`` matrices: singular values above ``RANK_RTOL · σ_max``."""
    if matrix.shape[-1] == 0:
        return np.zeros(matrix.shape[:-2], dtype=np.intp)
    values = np.linalg.svd(matrix, compute_uv=False)
    return np.sum(values > RANK_RTOL * values[..., :1], axis=-1)


def matrix_scale(matrix: NDArray[np.float64]) -> NDArray[np.float64]:
    """``max(1, max |entry|)`` per matrix of a batch: the scale residuals are relative to."""
    return np.maximum(1.0, np.max(np.abs(matrix), axis=(-2, -1)))


def internal_force_holds(
    layout: ConeLayout, grasp_map: NDArray[np.float64], variables: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """Whether ``variables`` prove force closure: full rank and a kernel point inside the cones.

    ``variables`` (``(..., n)``, forces or generator weights) are projected onto
    ``ker(G S)`` exactly (``z − A⁺ A z``) and must then lie strictly inside the cones, and
    ``G S`` restricted to the free variables must have rank p. NaN rows are False.
    """
    free = layout.free
    matrix = (grasp_map @ layout.to_forces)[..., free]
    point = np.nan_to_num(variables[..., free])
    projected = point - (np.linalg.pinv(matrix) @ (matrix @ point[..., None]))[..., 0]
    full = np.zeros(variables.shape)
    full[..., free] = projected
    inside = layout.rows.margin(full) > 0.0
    full_rank = numerical_rank(matrix) == grasp_map.shape[-2]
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
    unit = np.abs(np.linalg.norm(vector, axis=-1) - 1.0) <= 1e-6
    covector = (vector[..., None, :] @ grasp_map)[..., 0, :]
    dual = layout.dual_margin(covector) >= -VERIFY_TOL * matrix_scale(grasp_map)
    return finite & unit & dual
