"""Numerical rank and singular values: the one definition every module uses.

A singular value counts when it exceeds ``RANK_RTOL · σ_max`` (:mod:`graspkit.tolerances`);
those below are rounding noise of a zero and are reported as exactly 0, so that a rank, a
smallest singular value and a ratio of singular values always agree with each other.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit.tolerances import CLEAR_RANK_PIVOT_RTOL, RANK_RTOL


def singular_values(matrix: NDArray[np.float64], rtol: float = RANK_RTOL) -> NDArray[np.float64]:
    """Singular values of ``(..., r, c)`` matrices, descending, with noise set to 0.

    Values ``σ_j ≤ rtol · σ_max`` are returned as 0 (an all-zero matrix has only zeros).
    """
    values = np.linalg.svd(matrix, compute_uv=False)
    if values.shape[-1] == 0:
        return values
    return np.where(values > rtol * values[..., :1], values, 0.0)


def numerical_rank(matrix: NDArray[np.float64], rtol: float = RANK_RTOL) -> NDArray[np.intp]:
    """Rank of ``(..., r, c)`` matrices: the number of singular values above ``rtol · σ_max``."""
    if matrix.shape[-1] == 0 or matrix.shape[-2] == 0:
        return np.zeros(matrix.shape[:-2], dtype=np.intp)
    return np.count_nonzero(singular_values(matrix, rtol), axis=-1)


def singular_ratio(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """``σ_min / σ_max`` along the last axis: 0 for a rank-deficient matrix, NaN for a zero one."""
    top = values[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(top > 0.0, values[..., -1] / np.where(top > 0.0, top, 1.0), np.nan)


def clearly_full_row_rank(A: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether each ``A (N, m, n)`` has full row rank by a wide margin (a fast filter).

    True where the Cholesky factor of ``A Aᵀ`` has every squared pivot above
    ``CLEAR_RANK_PIVOT_RTOL`` of its diagonal entry (roughly σ_min/σ_max > 1e-6). False means
    "not clearly": such matrices need :func:`numerical_rank`, not a verdict from here.
    """
    gram = A @ np.swapaxes(A, -1, -2)
    diagonal = np.einsum("kii->ki", gram)
    try:
        factor = np.linalg.cholesky(gram)
    except np.linalg.LinAlgError:
        factor = np.zeros_like(gram)
        for k in range(gram.shape[0]):
            try:
                factor[k] = np.linalg.cholesky(gram[k])
            except np.linalg.LinAlgError:
                continue
    pivots = np.einsum("kii->ki", factor) ** 2
    return np.all(pivots > CLEAR_RANK_PIVOT_RTOL * diagonal, axis=-1)
