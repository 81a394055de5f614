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
from graspkit.tolerances import CLEAR_RANK_RTOL, RANK_RTOL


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
    """Whether each ``A (..., m, n)`` has full row rank by a wide margin (a fast filter).

    From the Cholesky factor ``L`` of ``A Aᵀ`` (:func:`clearly_nonsingular_factor`): True
    where the guaranteed bound ``σ_min/σ_max ≥ 1 / (‖L⁻¹‖_F ‖A‖_F)`` exceeds
    ``CLEAR_RANK_RTOL``. The bound compares every row with the largest scale of the whole
    matrix, so rows of round-off (a frictionless grasp map's torques at 1e-17) never count as
    independent. False means "not clearly": such matrices need :func:`numerical_rank`, not a
    verdict from here.

    Parameters
    ----------
    A : ndarray, shape (..., m, n)
        A batch of matrices.

    Returns
    -------
    ndarray of bool, shape (...)

    """
    gram = A @ np.swapaxes(A, -1, -2)
    flat = gram.reshape(-1, *gram.shape[-2:])
    try:
        factor = np.linalg.cholesky(flat)
    except np.linalg.LinAlgError:
        factor = np.zeros_like(flat)
        for k in range(flat.shape[0]):
            try:
                factor[k] = np.linalg.cholesky(flat[k])
            except np.linalg.LinAlgError:
                continue  # a zero factor: not clear
    size = np.sqrt(np.einsum("...ii->...", gram)).reshape(-1)
    upper = np.swapaxes(factor, -1, -2)  # L Lᵀ = A Aᵀ: Lᵀ has the singular values of A
    return clearly_nonsingular_factor(upper, size).reshape(gram.shape[:-2])


def clearly_nonsingular_factor(
    upper: NDArray[np.float64], size: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """Whether triangular ``R (..., m, m)``, with the singular values of some ``A``, is clear.

    ``σ_min(A) = σ_min(R) ≥ 1/‖R⁻¹‖_F`` and ``σ_max(A) ≤ size`` (``‖A‖_F``): True where
    ``‖R⁻¹‖_F · size < 1 / CLEAR_RANK_RTOL``, which proves ``σ_min/σ_max > CLEAR_RANK_RTOL``
    (a thousand times :data:`~graspkit.tolerances.RANK_RTOL`). ``R⁻¹`` comes from back
    substitution, row by row over the batch (cheaper than LAPACK's batched inverse at this
    size); a zero or non-finite pivot gives False.

    Parameters
    ----------
    upper : ndarray, shape (..., m, m)
        Upper triangular factors (``A = Q R`` of ``Aᵀ``, or ``Lᵀ`` of ``A Aᵀ = L Lᵀ``).
    size : ndarray, shape (...)
        ``‖A‖_F`` (any upper bound on ``σ_max(A)``).

    Returns
    -------
    ndarray of bool, shape (...)

    """
    m = upper.shape[-1]
    pivots = np.einsum("...ii->...i", upper)
    usable = np.all(np.isfinite(upper), axis=(-2, -1)) & np.all(pivots != 0.0, axis=-1)
    safe = np.where(usable[..., None, None], upper, np.eye(m))
    inverse = np.zeros(safe.shape)
    with np.errstate(over="ignore", invalid="ignore"):
        for i in range(m - 1, -1, -1):  # row i of R⁻¹: (e_i − R_{i,>i} R⁻¹_{>i}) / R_ii
            row = -np.einsum("...k,...kj->...j", safe[..., i, i + 1 :], inverse[..., i + 1 :, :])
            row[..., i] += 1.0
            inverse[..., i, :] = row / safe[..., i, i, None]
        bound = np.linalg.norm(inverse, axis=(-2, -1)) * size
    return usable & np.isfinite(bound) & (bound * CLEAR_RANK_RTOL < 1.0)
