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

Each problem runs on its own in a compiled kernel (numba, one thread, NumPy's error model: a
division by zero gives inf or NaN, never an exception), a few microseconds for a grasp's LP.
On random grasp problems the crash vertex is nearly optimal (about two dual pivots on
average). A problem whose final basis does not pass an independent optimality check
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

_TINY = float(np.finfo(np.float64).tiny)
"""The least slack a crash step weighs a rate against (a zero slack still blocks first)."""


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _dot(x, y):  # pragma: no cover - compiled
    """``x · y`` by a loop: for vectors of a few entries, cheaper than a BLAS call."""
    total = 0.0
    for i in range(x.size):
        total += x[i] * y[i]
    return total


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _transposed_product(A, vector, out):  # pragma: no cover - compiled
    """``out = Aᵀ vector``, row by row of ``A``: the inner loop runs along a row (SIMD)."""
    out[:] = 0.0
    for i in range(A.shape[0]):
        weight = vector[i]
        for j in range(A.shape[1]):
            out[j] += A[i, j] * weight


@njit(cache=True, nogil=True, error_model="numpy")
def _crash(A, b, c, scale, basis, slack, tight, ray, frame, direction, rate):  # pragma: no cover
    """Ray shooting from ``y = 0`` to a dual vertex; fills ``basis``, ``slack``, ``tight``.

    Each of the m steps moves ``y`` along ``b`` projected off the normals already tight until
    a new constraint (the largest rate / slack) becomes tight; rates at round-off level
    (normals in the span of the tight ones) never block. Returns False where the basis is
    unusable; a ray that nothing blocks, ``d`` with ``Aᵀd ≤ 0`` (up to the rate floor), makes
    the primal infeasible and ``v = −d`` is written to ``ray``. ``frame (m, m)`` (orthonormal
    rows spanning the tight normals), ``direction (m,)`` and ``rate (n,)`` are scratch.
    """
    m, n = A.shape
    direction[:] = b
    for j in range(n):
        slack[j] = c[j]
        tight[j] = False
    for step in range(m):
        floor = SIMPLEX_PIVOT_RTOL * scale * np.sqrt(_dot(direction, direction))
        _transposed_product(A, direction, rate)
        entering, best_rate, best_slack = -1, 0.0, 1.0
        for j in range(n):  # the largest rate / slack, compared without dividing
            moving = rate[j] > floor and not tight[j]
            room = max(slack[j], _TINY)
            if moving and (entering < 0 or rate[j] * best_slack > best_rate * room):
                entering, best_rate, best_slack = j, rate[j], room
        if entering < 0:
            for i in range(m):
                ray[i] = -direction[i]
            return False
        length = best_slack / best_rate
        for j in range(n):
            slack[j] -= length * rate[j]
        tight[entering] = True
        basis[step] = entering
        normal = frame[step]
        for r in range(m):
            normal[r] = A[r, entering]
        for i in range(step):
            along = _dot(frame[i], normal)
            for r in range(m):
                normal[r] -= along * frame[i, r]
        norm = np.sqrt(_dot(normal, normal))
        if not norm > 0.0:
            return False
        along = _dot(normal, direction) / (norm * norm)
        for r in range(m):
            direction[r] -= along * normal[r]
            normal[r] /= norm
    for j in range(n):
        slack[j] = 0.0 if tight[j] else max(slack[j], 0.0)
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def _invert(A, basis, inverse, work):  # pragma: no cover - compiled
    """``inverse = B⁻¹``, ``B = A[:, basis]``, by Gauss–Jordan with partial pivoting.

    ``work (m, m)`` is scratch. Returns False on a zero or non-finite pivot (``inverse`` is
    then garbage).
    """
    m = basis.size
    for i in range(m):
        for r in range(m):
            work[i, r] = A[i, basis[r]]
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


@njit(cache=True, nogil=True, error_model="numpy")
def _dual_simplex(A, b, c, scale, basis, values, duals, ray, scratch):  # pragma: no cover
    """The crash, then dual simplex pivots (Chvátal, ch. 10) on one problem, in place.

    While some ``x_B = B⁻¹b`` is negative, its row ``r`` leaves; ``α_j = (B⁻¹)_r a_j`` and the
    entering column minimises ``z_j / −α_j`` over ``α_j < 0``; ``B⁻¹`` is kept by rank-one
    updates. No entering column proves primal infeasibility: ``v = (B⁻¹)_r`` has
    ``Aᵀv = α ≥ 0`` (up to the pivot tolerance) and ``bᵀv = x_{B_r} < 0``, written to ``ray``.
    Returns ``(finished, pivots)``; ``values`` and ``duals`` are meaningful where finished.
    ``scratch`` holds the work arrays: slack, tight, α, B⁻¹, and scratch of m×m, m and m.
    """
    m, n = A.shape
    slack, tight, alpha, inverse, work, column, row = scratch
    if not _crash(A, b, c, scale, basis, slack, tight, ray, work, column, alpha):
        return False, 0
    if not _invert(A, basis, inverse, work):
        return False, 0
    for i in range(m):
        values[i] = _dot(inverse[i], b)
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
        _transposed_product(A, row, alpha)
        largest = 0.0
        for j in range(n):
            largest = max(largest, abs(alpha[j]))
        floor = -SIMPLEX_PIVOT_RTOL * (1.0 + largest)
        entering, best_slack, best_rate = -1, 0.0, 1.0
        for j in range(n):  # the least z_j / −α_j, compared without dividing
            blocking = alpha[j] < floor and not tight[j]
            if blocking and (entering < 0 or slack[j] * best_rate < best_slack * -alpha[j]):
                entering, best_slack, best_rate = j, slack[j], -alpha[j]
        if entering < 0:
            ray[:] = row
            return False, pivots
        for i in range(m):
            column[i] = 0.0
            for r in range(m):
                column[i] += inverse[i, r] * A[r, entering]
        pivot = column[leaving]
        if pivot == 0.0:
            return False, pivots
        theta = best_slack / best_rate
        for j in range(n):
            slack[j] += theta * alpha[j]
        step = lowest / pivot
        for r in range(m):
            row[r] /= pivot
        for i in range(m):
            values[i] -= step * column[i]
            for r in range(m):
                inverse[i, r] -= column[i] * row[r]
        values[leaving] = step
        inverse[leaving] = row
        tight[basis[leaving]] = False
        tight[entering] = True
        slack[entering] = 0.0
        basis[leaving] = entering
    return False, MAX_PIVOTS


@njit(cache=True, nogil=True, error_model="numpy")
def _solve_all(A, b, c, scale, basis, values, duals, finished, rays):  # pragma: no cover
    """:func:`_dual_simplex` on every problem of the batch ``A (N, m, n)``.

    Returns the most pivots a problem took.
    """
    most = 0
    m, n = A.shape[1:]
    scratch = (
        np.empty(n),
        np.empty(n, dtype=np.bool_),
        np.empty(n),
        np.empty((m, m)),
        np.empty((m, m)),
        np.empty(m),
        np.empty(m),
    )
    for k in range(A.shape[0]):
        finished[k], pivots = _dual_simplex(
            A[k], b[k], c[k], scale, basis[k], values[k], duals[k], rays[k], scratch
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
    A = np.ascontiguousarray(A, dtype=np.float64)
    pivots = _solve_all(A, b, c, scale, basis, values, duals, finished, rays)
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
    count, _, n = A.shape
    signed = np.zeros((count, n))  # x with its basic values as they are, negative ones too
    np.put_along_axis(signed, basis, values, axis=1)
    residual = (A @ signed[:, :, None])[:, :, 0] - b
    reduced = c - (duals[:, None, :] @ A)[:, 0, :]
    tolerance = SIMPLEX_FEASIBILITY_RTOL * (1.0 + np.abs(b).max(axis=1) + np.abs(c).max(axis=1))
    primal = np.all(values >= -tolerance[:, None], axis=1)
    primal &= np.all(np.abs(residual) <= tolerance[:, None], axis=1)
    dual = np.all(reduced >= -tolerance[:, None], axis=1)
    dual &= np.all(np.abs(np.take_along_axis(reduced, basis, axis=1)) <= tolerance[:, None], 1)
    x = np.maximum(signed, 0.0)
    return BatchLPSolution(
        converged=finished & primal & dual,
        x=x,
        y=duals,
        z=reduced,
        objective=np.sum(c * x, axis=1),
        iterations=pivots,
        ray=rays,
    )
