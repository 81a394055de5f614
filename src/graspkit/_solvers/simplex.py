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

All problems step together, each step a few vector operations over the batch; finished
problems drop out of the working set. On random grasp problems the crash vertex is nearly
optimal (about two dual pivots on average). A problem whose final basis does not pass an
independent optimality check — ``x_B = A_B⁻¹ b ≥ 0`` and reduced costs ``c − Aᵀy ≥ 0``
with residuals recomputed from the original data — is reported as not converged, for a more
robust solver to take; nothing is guessed. A problem found primal infeasible (a crash ray
that nothing blocks, or a leaving row with no entering column) stops at once and reports its
Farkas ray, unchecked, for the caller to verify.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit._solvers.solution import BatchLPSolution
from graspkit.tolerances import SIMPLEX_FEASIBILITY_RTOL, SIMPLEX_PIVOT_RTOL

MAX_PIVOTS = 60
"""Dual simplex pivots after which problems still running are reported as not converged."""

COMPACT_ABOVE = 0.25
"""The working state is compacted once more than this fraction of its problems has finished."""


def _project_out(frame: NDArray, vectors: NDArray) -> NDArray:
    """``v − Q Qᵀ v`` for orthonormal columns ``frame (B, m, r)`` and ``vectors (B, m)``."""
    if frame.shape[2] == 0:
        return vectors.copy()
    return vectors - np.einsum("kij,kj->ki", frame, np.einsum("kij,ki->kj", frame, vectors))


def _crash(
    A: NDArray[np.float64], b: NDArray[np.float64], c: NDArray[np.float64]
) -> tuple[NDArray[np.intp], NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
    """Ray shooting from ``y = 0`` to a dual vertex: (basis, slacks ``c − Aᵀy``, usable, rays).

    A ray that no constraint blocks, ``d`` with ``Aᵀd ≤ 0`` (up to the rate floor) and
    ``bᵀd = ‖d‖² > 0``, makes the dual unbounded and the primal infeasible: ``v = −d`` is a
    Farkas ray (``Aᵀv ≥ 0``, ``bᵀv < 0``), returned in ``rays`` (NaN rows elsewhere).
    """
    count, m, n = A.shape
    rows = np.arange(count)
    slack = c.copy()
    tight = np.zeros((count, n), dtype=bool)
    basis = np.zeros((count, m), dtype=np.intp)
    frame = np.zeros((count, m, m))
    usable = np.ones(count, dtype=bool)
    scale = 1.0 + float(np.max(np.abs(A), initial=0.0))
    direction = b.copy()  # b projected off the tight normals, updated one normal at a time
    rays = np.full((count, m), np.nan)
    for step in range(m):
        rate = np.einsum("kij,ki->kj", A, direction)  # a_j · d
        # The largest rate / slack blocks first; tight constraints never do, nor do rates at
        # round-off level (normals in the span of the tight ones).
        floor = SIMPLEX_PIVOT_RTOL * scale * np.linalg.norm(direction, axis=1, keepdims=True)
        moving = (rate > floor) & ~tight
        pressure = np.where(moving, rate / np.maximum(slack, np.finfo(float).tiny), -np.inf)
        entering = np.argmax(pressure, axis=1)
        top = pressure[rows, entering]
        unblocked = usable & ~np.isfinite(top)
        rays[unblocked] = -direction[unblocked]
        usable &= np.isfinite(top) & (top > 0.0)
        length = np.where(usable, 1.0 / np.where(usable, top, 1.0), 0.0)
        slack -= length[:, None] * rate
        tight[rows, entering] = True
        basis[:, step] = entering
        normal = _project_out(frame[:, :, :step], A[rows, :, entering])
        length = np.linalg.norm(normal, axis=1, keepdims=True)
        usable &= length[:, 0] > 0.0
        unit = normal / np.where(length > 0.0, length, 1.0)
        frame[:, :, step] = unit
        direction -= np.sum(unit * direction, axis=1, keepdims=True) * unit
    slack = np.where(tight, 0.0, np.maximum(slack, 0.0))
    return basis, slack, usable, rays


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
    count, m, _ = A.shape
    basis, slack, usable, rays = _crash(A, b, c)
    basic = np.take_along_axis(A, np.repeat(basis[:, None, :], m, axis=1), axis=2)
    basic = np.where(usable[:, None, None], basic, np.eye(m))
    inverse, invertible = _solve_flagged(basic, np.broadcast_to(np.eye(m), basic.shape))
    good = usable & invertible
    values = np.einsum("kij,kj->ki", inverse, b)
    finished = np.zeros(count, dtype=bool)
    final_basis, final_values, final_duals = (
        basis.copy(),
        np.zeros((count, m)),
        np.zeros((count, m)),
    )
    # Working state of the problems still pivoting, compacted as problems finish.
    index = np.flatnonzero(good)
    cols, inverse, values, slack, basis = (
        A[index],
        inverse[index],
        values[index],
        slack[index],
        basis[index],
    )
    tight = np.zeros(slack.shape, dtype=bool)
    np.put_along_axis(tight, basis, True, axis=1)
    done = np.zeros(index.size, dtype=bool)
    pivots = 0
    for pivots in range(MAX_PIVOTS + 1):
        local = np.arange(index.size)
        leaving = np.argmin(values, axis=1)
        lowest = values[local, leaving]
        optimal = (
            lowest >= -SIMPLEX_FEASIBILITY_RTOL * (1.0 + np.abs(values).max(axis=1))
        ) & ~done
        if np.any(optimal):
            ids = index[optimal]
            final_basis[ids], final_values[ids] = basis[optimal], values[optimal]
            basis_costs = np.take_along_axis(c[ids], basis[optimal], axis=1)
            final_duals[ids] = np.einsum("kij,ki->kj", inverse[optimal], basis_costs)
            finished[ids] = True
        done |= optimal
        if np.all(done) or pivots == MAX_PIVOTS:
            break
        if np.count_nonzero(done) > COMPACT_ABOVE * done.size:
            keep = ~done
            index, cols, inverse, values = index[keep], cols[keep], inverse[keep], values[keep]
            slack, basis, tight, done = slack[keep], basis[keep], tight[keep], done[keep]
            leaving, lowest = leaving[keep], lowest[keep]
            local = np.arange(index.size)
        stuck, ray = _dual_pivot(
            cols, inverse, values, slack, basis, tight, leaving, lowest, ~done
        )
        # A problem that did not move would repeat the same step forever: it leaves the set,
        # not converged, with its Farkas ray where the ratio test found no column.
        rays[index[ray]] = inverse[local[ray], leaving[ray], :]
        done |= stuck
    return _checked(A, b, c, final_basis, final_values, final_duals, finished, pivots, rays)


def _dual_pivot(
    cols: NDArray[np.float64],
    inverse: NDArray[np.float64],
    values: NDArray[np.float64],
    slack: NDArray[np.float64],
    basis: NDArray[np.intp],
    tight: NDArray[np.bool_],
    leaving: NDArray[np.intp],
    lowest: NDArray[np.float64],
    pivoting: NDArray[np.bool_],
) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """One dual simplex pivot, in place, for the problems marked ``pivoting``.

    Row ``r = leaving`` (with ``x_{B_r} < 0``) leaves; ``α_j = (B⁻¹)_r a_j`` and the entering
    column minimises ``z_j / −α_j`` over ``α_j < 0``. A problem with no such column is primal
    infeasible: ``v = (B⁻¹)_r`` has ``Aᵀv = α ≥ 0`` (up to the pivot tolerance) and
    ``bᵀv = x_{B_r} < 0``, a Farkas ray. Such a problem, and one whose pivot entry is zero, is
    left unchanged.

    Returns
    -------
    stuck : ndarray of bool
        The problems marked ``pivoting`` that did not move.
    ray : ndarray of bool
        Those of them with no entering column (their row ``r`` of ``B⁻¹`` is a Farkas ray).

    """
    local = np.arange(cols.shape[0])
    row = inverse[local, leaving, :]
    alpha = np.einsum("ki,kij->kj", row, cols)
    scale = 1.0 + np.max(np.abs(alpha), axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = np.where((alpha < -SIMPLEX_PIVOT_RTOL * scale) & ~tight, slack / -alpha, np.inf)
    entering = np.argmin(ratios, axis=1)
    theta = ratios[local, entering]
    column = np.einsum("kij,kj->ki", inverse, cols[local, :, entering])  # B⁻¹ a_q
    pivot = column[local, leaving]  # equals α_q < 0 where the ratio test found a column
    blocked = ~np.isfinite(theta)  # no entering column
    move = pivoting & ~blocked & (pivot != 0.0)
    theta = np.where(move, theta, 0.0)
    slack += theta[:, None] * alpha
    pivot = np.where(move, pivot, 1.0)
    step = np.where(move, lowest / pivot, 0.0)
    values -= step[:, None] * column
    values[local, leaving] = np.where(move, step, values[local, leaving])
    pivot_row = inverse[local, leaving, :] / pivot[:, None]
    inverse -= (column * move[:, None])[:, :, None] * pivot_row[:, None, :]
    inverse[local, leaving, :] = np.where(move[:, None], pivot_row, inverse[local, leaving, :])
    old = basis[local, leaving]
    moved = local[move]
    tight[moved, old[move]] = False
    tight[moved, entering[move]] = True
    slack[moved, entering[move]] = 0.0
    basis[local, leaving] = np.where(move, entering, old)
    stuck = pivoting & ~move
    return stuck, stuck & blocked


def _solve_flagged(
    matrices: NDArray[np.float64], rhs: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Batched ``matrices⁻¹ rhs`` for ``rhs (B, m)`` or ``(B, m, k)``, flagging singular ones.

    NumPy's batched solve raises if any matrix is singular; the batch is then bisected, so a
    few singular matrices cost a few extra batched calls, not one call per matrix.
    """
    vector = rhs.ndim == 2
    try:
        solved = np.linalg.solve(matrices, rhs[..., None] if vector else rhs)
        solved = solved[..., 0] if vector else solved
        return solved, np.all(np.isfinite(solved.reshape(len(solved), -1)), axis=-1)
    except np.linalg.LinAlgError:
        if matrices.shape[0] == 1:
            return np.zeros(rhs.shape), np.zeros(1, dtype=bool)
    half = matrices.shape[0] // 2
    first, good_first = _solve_flagged(matrices[:half], rhs[:half])
    second, good_second = _solve_flagged(matrices[half:], rhs[half:])
    return np.concatenate([first, second]), np.concatenate([good_first, good_second])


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
