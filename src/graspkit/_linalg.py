"""Numerical rank and singular values: the one definition every module uses.

A singular value counts when it exceeds ``RANK_RTOL · σ_max`` (:mod:`graspkit.tolerances`);
those below are rounding noise of a zero and are reported as exactly 0, so that a rank, a
smallest singular value and a ratio of singular values always agree with each other.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import SolverError
from graspkit.tolerances import CLEAR_RANK_PIVOT_RTOL, RANK_RTOL


@contextmanager
def lapack(what: str) -> Iterator[None]:
    """Re-raise NumPy's ``LinAlgError`` (LAPACK did not converge) as :class:`SolverError`.

    Parameters
    ----------
    what : str
        What was being computed, for the message ("the SVD of the grasp map").

    Raises
    ------
    SolverError
        Naming LAPACK, ``what`` and NumPy's message.

    """
    try:
        yield
    except np.linalg.LinAlgError as exc:
        raise SolverError(f"LAPACK failed computing {what}: {exc}") from exc


def singular_values(matrix: NDArray[np.float64], rtol: float = RANK_RTOL) -> NDArray[np.float64]:
    """Singular values of ``(..., r, c)`` matrices, descending, with noise set to 0.

    Parameters
    ----------
    matrix : ndarray, shape (..., r, c)
        Matrices (finite entries).
    rtol : float
        Values ``σ_j ≤ rtol · σ_max`` are returned as exactly 0.

    Returns
    -------
    ndarray, shape (..., min(r, c))
        Descending; an all-zero matrix has only zeros.

    Raises
    ------
    SolverError
        If LAPACK's SVD does not converge.

    """
    with lapack("singular values"):
        values = np.linalg.svd(matrix, compute_uv=False)
    if values.shape[-1] == 0:
        return values
    return np.where(values > rtol * values[..., :1], values, 0.0)


def numerical_rank(matrix: NDArray[np.float64], rtol: float = RANK_RTOL) -> NDArray[np.intp]:
    """Rank of ``(..., r, c)`` matrices: the number of singular values above ``rtol · σ_max``.

    Parameters
    ----------
    matrix : ndarray, shape (..., r, c)
        Matrices.
    rtol : float
        The relative threshold (:data:`~graspkit.tolerances.RANK_RTOL`).

    Returns
    -------
    ndarray of int, shape (...)

    Raises
    ------
    SolverError
        If LAPACK's SVD does not converge.

    """
    if matrix.shape[-1] == 0 or matrix.shape[-2] == 0:
        return np.zeros(matrix.shape[:-2], dtype=np.intp)
    return np.count_nonzero(singular_values(matrix, rtol), axis=-1)


def singular_ratio(values: NDArray[np.float64]) -> NDArray[np.float64]:
    """``σ_min / σ_max`` along the last axis: 0 for a rank-deficient matrix, NaN for a zero one.

    Parameters
    ----------
    values : ndarray, shape (..., n)
        Descending singular values from :func:`singular_values` (noise already 0).

    Returns
    -------
    ndarray, shape (...)

    """
    top = values[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(top > 0.0, values[..., -1] / np.where(top > 0.0, top, 1.0), np.nan)


def clearly_full_row_rank(A: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether each ``A (N, m, n)`` has full row rank by a wide margin (a fast filter).

    True where the Cholesky factor of ``A Aᵀ`` has every squared pivot above
    ``CLEAR_RANK_PIVOT_RTOL`` of its diagonal entry (roughly σ_min/σ_max above the square root
    of that). False means "not clearly": such matrices need :func:`numerical_rank`, not a
    verdict from here.

    Parameters
    ----------
    A : ndarray, shape (N, m, n)
        A batch of matrices.

    Returns
    -------
    ndarray of bool, shape (N,)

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
