r"""A batched dual simplex method with a ray-shooting crash, for many small LPs.

For every problem ``k`` of a batch, ``min c_kᵀx s.t. A_k x = b_k, x ≥ 0`` with ``A_k`` of
shape ``(m, n)``, m small (m = 6 for grasps) and ``c_k > 0``, so that ``y = 0`` is strictly
feasible for the dual ``max bᵀy s.t. Aᵀy ≤ c``.

1. *Crash*: from ``y = 0``, m ray-shooting steps climb the dual objective: each moves along
   ``b`` projected onto the orthogonal complement of the constraints already tight, until a
   new constraint becomes tight. After m steps ``y`` is a vertex of the dual polytope: a
   dual-feasible basis.
2. *Dual simplex* (Chvátal, *Linear Programming*, ch. 10): while some ``x_B = B⁻¹b`` is
   negative, that row leaves and the ratio test on the reduced costs picks the entering
   column; the basis inverse is kept by rank-one updates.

Each problem runs on its own in a compiled kernel (numba, one thread), a few microseconds
for a grasp's LP. On random grasp problems the crash vertex is nearly optimal (about two dual
pivots on average). A problem whose final basis does not pass an independent optimality check
— ``x_B = A_B⁻¹ b ≥ 0`` and reduced costs ``c − Aᵀy ≥ 0`` with residuals recomputed from the
original data, in NumPy — is reported as not converged, for a more robust solver to take;
nothing is guessed. A problem found primal infeasible (a crash ray that nothing blocks, or a
leaving row with no entering column) stops at once and reports its Farkas ray, unchecked, for
the caller to verify.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from graspkit._solvers.solution import BatchLPSolution
from graspkit.tolerances import SIMPLEX_FEASIBILITY_RTOL, SIMPLEX_PIVOT_RTOL

MAX_PIVOTS = 60
"""Dual simplex pivots after which a problem still running is reported as not converged."""


@njit(cache=True, nogil=True, inline="always")
def _dot(x, y):  # pragma: no cover - compiled
    """``x · y`` by a loop: for vectors of a few entries, cheaper than a BLAS call."""
    total = 0.0
    for i in range(x.size):
        total += x[i] * y[i]
    return total


@njit(cache=True, nogil=True, inline="always")
def _apply(matrix, vector, out):  # pragma: no cover - compiled
    """``out = matrix @ vector`` by loops (small matrices)."""
    for i in range(matrix.shape[0]):
        out[i] = _dot(matrix[i], vector)


@njit(cache=True, nogil=True)
def _crash(cols, b, c, scale, basis, slack, tight, ray):  # pragma: no cover - compiled
    """Ray shooting from ``y = 0`` to a dual vertex; fills ``basis``, ``slack``, ``tight``.

    ``cols (n, m)`` holds the columns ``a_j`` of ``A`` as rows.

    Each of the m steps moves ``y`` along ``b`` projected off the normals already tight until
    a new constraint (the largest rate / slack) becomes tight; rates at round-off level
    (normals in the span of the tight ones) never block. Returns False where the basis is
    unusable; a ray that nothing blocks, ``d`` with ``Aᵀd ≤ 0`` (up to the rate floor), makes
    the primal infeasible and ``v = −d`` is written to ``ray``.
    """
    n, m = cols.shape
    frame = np.zeros((m, m))  # orthonormal rows spanning the tight normals
    direction = b.copy()
    rate = np.empty(n)
    tiny = np.finfo(np.float64).tiny
    for j in range(n):
        slack[j] = c[j]
        tight[j] = False
    for step in range(m):
        floor = SIMPLEX_PIVOT_RTOL * scale * np.sqrt(_dot(direction, direction))
        entering, top = -1, -np.inf
        for j in range(n):
            rate[j] = _dot(cols[j], direction)
            if not tight[j] and rate[j] > floor:
                pressure = rate[j] / max(slack[j], tiny)
                if pressure > top:
                    entering, top = j, pressure
        if entering < 0:
            for i in range(m):
                ray[i] = -direction[i]
            return False
        for j in range(n):
            slack[j] -= rate[j] / top
        tight[entering] = True
        basis[step] = entering
        normal = frame[step]
        normal[:] = cols[entering]
        for i in range(step):
            along = _dot(frame[i], normal)
            for r in range(m):
                normal[r] -= along * frame[i, r]
        length = np.sqrt(_dot(normal, normal))
        if not length > 0.0:
            return False
        along = _dot(normal, direction) / (length * length)
        for r in range(m):
            direction[r] -= along * normal[r]
            normal[r] /= length
    for j in range(n):
        slack[j] = 0.0 if tight[j] else max(slack[j], 0.0)
    return True


@njit(cache=True, nogil=True)
def _invert(cols, basis, inverse):  # pragma: no cover - compiled
    """``inverse = B⁻¹``, ``B = A[:, basis]``, by Gauss–Jordan with partial pivoting.

    Returns False on a zero or non-finite pivot (``inverse`` is then garbage).
    """
    m = basis.size
    work = np.empty((m, m))
    for i in range(m):
        for r in range(m):
            work[i, r] = cols[basis[r], i]
            inverse[i, r] = 1.0 if i == r else 0.0
    for col in range(m):
        best = col
        for row in range(col + 1, m):
            if abs(work[row, col]) > abs(work[best, col]):
                best = row
        pivot = work[best, col]
        if pivot == 0.0 or not np.isfinite(pivot):
            return False
        for k in range(m):
            work[col, k], work[best, k] = work[best, k], work[col, k]
            inverse[col, k], inverse[best, k] = inverse[best, k], inverse[col, k]
            work[col, k] /= pivot
            inverse[col, k] /= pivot
        for row in range(m):
            factor = work[row, col]
            if row != col and factor != 0.0:
                for k in range(m):
                    work[row, k] -= factor * work[col, k]
                    inverse[row, k] -= factor * inverse[col, k]
    for i in range(m):
        for r in range(m):
            if not np.isfinite(inverse[i, r]):
                return False
    return True


@njit(cache=True, nogil=True)
def _dual_simplex(cols, b, c, scale, basis, values, duals, ray):  # pragma: no cover - compiled
    """The crash, then dual simplex pivots (Chvátal, ch. 10) on one problem, in place.

    While some ``x_B = B⁻¹b`` is negative, its row ``r`` leaves; ``α_j = (B⁻¹)_r a_j`` and the
    entering column minimises ``z_j / −α_j`` over ``α_j < 0``; ``B⁻¹`` is kept by rank-one
    updates. No entering column proves primal infeasibility: ``v = (B⁻¹)_r`` has
    ``Aᵀv = α ≥ 0`` (up to the pivot tolerance) and ``bᵀv = x_{B_r} < 0``, written to ``ray``.
    Returns ``(finished, pivots)``; ``values`` and ``duals`` are meaningful where finished.
    """
    n, m = cols.shape
    slack = np.empty(n)
    tight = np.empty(n, dtype=np.bool_)
    if not _crash(cols, b, c, scale, basis, slack, tight, ray):
        return False, 0
    inverse = np.empty((m, m))
    if not _invert(cols, basis, inverse):
        return False, 0
    _apply(inverse, b, values)
    column, row = np.empty(m), np.empty(m)
    alpha = np.empty(n)
    for pivots in range(MAX_PIVOTS + 1):
        leaving, largest = 0, 0.0
        for i in range(m):
            largest = max(largest, abs(values[i]))
            if values[i] < values[leaving]:
                leaving = i
        lowest = values[leaving]
        if lowest >= -SIMPLEX_FEASIBILITY_RTOL * (1.0 + largest):
            for r in range(m):
                duals[r] = 0.0
                for i in range(m):
                    duals[r] += inverse[i, r] * c[basis[i]]
            return True, pivots
        if pivots == MAX_PIVOTS:
            break
        row[:] = inverse[leaving]
        largest = 0.0
        for j in range(n):
            alpha[j] = _dot(row, cols[j])
            largest = max(largest, abs(alpha[j]))
        floor = -SIMPLEX_PIVOT_RTOL * (1.0 + largest)
        entering, theta = -1, np.inf
        for j in range(n):
            if alpha[j] < floor and not tight[j] and slack[j] / -alpha[j] < theta:
                entering, theta = j, slack[j] / -alpha[j]
        if entering < 0:
            ray[:] = row
            return False, pivots
        _apply(inverse, cols[entering], column)
        pivot = column[leaving]
        if pivot == 0.0:
            return False, pivots
        for j in range(n):
            slack[j] += theta * alpha[j]
        step = lowest / pivot
        for i in range(m):
            values[i] -= step * column[i]
            for r in range(m):
                inverse[i, r] -= column[i] * row[r] / pivot
        values[leaving] = step
        for r in range(m):
            inverse[leaving, r] = row[r] / pivot
        tight[basis[leaving]] = False
        tight[entering] = True
        slack[entering] = 0.0
        basis[leaving] = entering
    return False, MAX_PIVOTS


@njit(cache=True, nogil=True)
def _solve_all(cols, b, c, scale, basis, values, duals, finished, rays):  # pragma: no cover
    """:func:`_dual_simplex` on every problem of the batch ``cols (N, n, m)`` (``Aᵀ``).

    Returns the most pivots a problem took.
    """
    most = 0
    for k in range(cols.shape[0]):
        finished[k], pivots = _dual_simplex(
            cols[k], b[k], c[k], scale, basis[k], values[k], duals[k], rays[k]
        )
        most = max(most, pivots)
    return most


def solve_by_simplex(
    A: NDArray[np.float64], b: NDArray[np.float64], c: NDArray[np.float64]
) -> BatchLPSolution:
    """Solve ``min cᵀx s.t. A x = b, x ≥ 0`` for ``A (N, m, n)``, ``b (N, m)``, ``c (N, n) > 0``.

    Parameters
    ----------
    A : ndarray, shape (N, m, n)
        Constraint matrices.
    b : ndarray, shape (N, m)
        Right-hand sides.
    c : ndarray, shape (N, n)
        Costs, all positive.

    Returns
    -------
    BatchLPSolution
        ``y`` are the equality multipliers of the final basis and ``z = c − Aᵀy`` its reduced
        costs; ``converged`` marks the problems whose basis passed the final optimality check.
        ``ray`` holds, for problems the crash or a pivot found primal infeasible, an unchecked
        Farkas ray ``v`` (``Aᵀv ≥ 0``, ``bᵀv < 0``); such problems stop pivoting at once.

    Raises
    ------
    ValueError
        If some cost is not positive (the crash needs ``y = 0`` strictly dual feasible).

    """
    if not np.all(c > 0.0):
        raise ValueError("c: the dual simplex crash needs positive costs")
    b, c = np.ascontiguousarray(b, dtype=np.float64), np.ascontiguousarray(c, dtype=np.float64)
    count, m, _ = A.shape
    basis = np.zeros((count, m), dtype=np.intp)
    values, duals = np.zeros((count, m)), np.zeros((count, m))
    finished = np.zeros(count, dtype=bool)
    rays = np.full((count, m), np.nan)
    scale = 1.0 + float(np.max(np.abs(A), initial=0.0))
    cols = np.ascontiguousarray(np.swapaxes(A, 1, 2))
    pivots = _solve_all(cols, b, c, scale, basis, values, duals, finished, rays)
    values[~finished], duals[~finished] = 0.0, 0.0
    return _checked(A, b, c, basis, values, duals, finished, pivots, rays)


def _checked(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    c: NDArray[np.float64],
    basis: NDArray[np.intp],
    values: NDArray[np.float64],
    duals: NDArray[np.float64],
    finished: NDArray[np.bool_],
    pivots: int,
    rays: NDArray[np.float64],
) -> BatchLPSolution:
    """Check each final basis from the original data: feasible, optimal and accurate.

    Optimal means, each up to ``SIMPLEX_FEASIBILITY_RTOL`` relative to the data:
    ``x_B ≥ 0`` with residual ``A_B x_B − b ≈ 0``, reduced costs ``c − Aᵀy ≥ 0``, and ``≈ 0``
    on the basis (``A_Bᵀ y = c_B``). The residuals catch any drift of the rank-one updated inverse.
    """
    count, m, n = A.shape
    basic = np.take_along_axis(A, np.repeat(basis[:, None, :], m, axis=1), axis=2)
    residual = np.einsum("kij,kj->ki", basic, values) - b
    reduced = c - np.einsum("kij,ki->kj", A, duals)
    tolerance = SIMPLEX_FEASIBILITY_RTOL * (1.0 + np.abs(b).max(axis=1) + np.abs(c).max(axis=1))
    primal = np.all(values >= -tolerance[:, None], axis=1)
    primal &= np.all(np.abs(residual) <= tolerance[:, None], axis=1)
    dual = np.all(reduced >= -tolerance[:, None], axis=1)
    dual &= np.all(np.abs(np.take_along_axis(reduced, basis, axis=1)) <= tolerance[:, None], 1)
    x = np.zeros((count, n))
    np.put_along_axis(x, basis, np.maximum(values, 0.0), axis=1)
    return BatchLPSolution(
        converged=finished & primal & dual,
        x=x,
        y=duals,
        z=reduced,
        objective=np.sum(c * x, axis=1),
        iterations=pivots,
        ray=rays,
    )
