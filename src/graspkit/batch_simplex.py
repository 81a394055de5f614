r"""A batched two-phase revised simplex method for many small standard-form LPs.

For every problem ``k`` of a batch, ``min c_kᵀx s.t. A_k x = b_k, x ≥ 0`` with ``A_k`` of
shape ``(m, n)``, m small (m = 6 for grasps). All problems pivot together, one pivot per
step, with the basis inverse kept by rank-one (product-form) updates (Chvátal, *Linear
Programming*, ch. 7): a pivot costs a few vector operations over the batch.

Phase 1 starts from the artificial basis ``diag(sign b)`` and minimises the sum of the
artificials; phase 2 minimises ``cᵀx`` with artificials barred from entering. Dantzig's
rule picks the entering column, the smallest ratio the leaving row. A problem whose final
basis does not pass an independent optimality check — ``x_B = A_B⁻¹ b ≥ 0`` and reduced
costs ``c − Aᵀy ≥ 0`` recomputed by fresh solves — is reported as not converged, so that a
slower, more robust solver can take it; nothing is guessed.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit.batch_lp import BatchLPSolution

MAX_PIVOTS = 80
"""Pivots after which problems still running are reported as not converged."""

PIVOT_TOL = 1e-9
"""Pivot entries and reduced costs smaller than this (relative) count as zero."""

FEASIBILITY_TOL = 1e-9
"""Relative slack allowed in the final optimality check of a basis."""


def solve_by_simplex(
    A: NDArray[np.float64], b: NDArray[np.float64], c: NDArray[np.float64]
) -> BatchLPSolution:
    """Solve ``min cᵀx s.t. A x = b, x ≥ 0`` for ``A (N, m, n)``, ``b (N, m)``, ``c (N, n)``.

    Returns a :class:`BatchLPSolution` whose ``y`` are the equality multipliers of the final
    basis and ``z = c − Aᵀy`` its reduced costs; ``converged`` marks the problems whose basis
    passed the final optimality check.
    """
    count, m, n = A.shape
    sign = np.where(b < 0.0, -1.0, 1.0)
    columns = np.concatenate([A, sign[:, :, None] * np.eye(m)], axis=2)  # artificials last
    phase_two_costs = np.concatenate([c, np.zeros((count, m))], axis=1)
    basis = np.tile(np.arange(n, n + m), (count, 1))
    finished = np.zeros(count, dtype=bool)
    # Working state of the problems still pivoting, compacted as problems finish.
    index = np.arange(count)
    cols, inverse, values = columns, sign[:, :, None] * np.eye(m), np.abs(b)
    costs = np.concatenate([np.zeros((count, n)), np.ones((count, m))], axis=1)
    phase_two = np.zeros(count, dtype=bool)
    work_basis = basis.copy()
    done = np.zeros(count, dtype=bool)
    pivots = 0
    for pivots in range(1, MAX_PIVOTS + 1):  # noqa: B007 - reported after the loop
        duals = np.einsum("kij,ki->kj", inverse, np.take_along_axis(costs, work_basis, axis=1))
        reduced = costs - np.einsum("kij,ki->kj", cols, duals)
        reduced[:, n:] = np.where(phase_two[:, None], np.inf, reduced[:, n:])
        entering = np.argmin(reduced, axis=1)
        optimal = np.take_along_axis(reduced, entering[:, None], axis=1)[:, 0] >= -PIVOT_TOL
        # Phase 1 done: infeasible if an artificial stays positive, else on to phase 2.
        switching = optimal & ~phase_two
        stop = optimal & phase_two & ~done
        if np.any(switching):
            artificial = np.sum(np.where(work_basis >= n, values, 0.0), axis=1)
            limit = FEASIBILITY_TOL * (1.0 + np.abs(values).max(axis=1))
            infeasible = switching & (artificial > limit)
            costs[switching] = phase_two_costs[index[switching]]
            phase_two |= switching & ~infeasible
            stop |= infeasible & ~done
        pivoting = ~optimal & ~done
        if np.any(pivoting):
            _pivot(cols, inverse, values, work_basis, entering, pivoting, phase_two, n)
        done |= stop
        if np.all(done):
            break
        if np.count_nonzero(done) > 0.25 * done.size:  # compact the working set
            basis[index[done]] = work_basis[done]
            finished[index[done]] = True
            keep = ~done
            index, cols, inverse, values = index[keep], cols[keep], inverse[keep], values[keep]
            costs, phase_two, work_basis = costs[keep], phase_two[keep], work_basis[keep]
            done = done[keep]
    basis[index] = work_basis
    finished[index[done]] = True
    return _checked(A, b, c, columns, basis, finished, pivots)


def _pivot(
    cols: NDArray[np.float64],
    inverse: NDArray[np.float64],
    values: NDArray[np.float64],
    basis: NDArray[np.intp],
    entering: NDArray[np.intp],
    pivoting: NDArray[np.bool_],
    phase_two: NDArray[np.bool_],
    n: int,
) -> None:
    """One simplex pivot, in place, for the problems marked ``pivoting``.

    Computed for the whole working set at once (masked), which is cheaper than gathering the
    pivoting problems. A problem with no positive pivot entry (an unbounded direction) is
    left unchanged; it then stalls and fails the final check.
    """
    count = cols.shape[0]
    local = np.arange(count)
    entering_column = cols[local, :, entering]
    direction = np.einsum("kij,kj->ki", inverse, entering_column)  # B⁻¹ a_e
    scale = 1.0 + np.max(np.abs(direction), axis=1, keepdims=True)
    significant = np.abs(direction) > PIVOT_TOL * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = np.where(significant & (direction > 0.0), values / direction, np.inf)
    # An artificial still basic (at zero) in phase 2 leaves at the first chance.
    stuck = (basis >= n) & phase_two[:, None] & significant
    ratios = np.where(stuck, 0.0, ratios)
    leave = np.argmin(ratios, axis=1)
    theta = ratios[local, leave]
    move = pivoting & np.isfinite(theta)
    theta = np.where(move, theta, 0.0)
    pivot = np.where(move, direction[local, leave], 1.0)
    values -= theta[:, None] * direction
    values[local, leave] = np.where(move, theta, values[local, leave])
    pivot_row = inverse[local, leave, :] / pivot[:, None]
    inverse -= (direction * move[:, None])[:, :, None] * pivot_row[:, None, :]
    inverse[local, leave, :] = np.where(move[:, None], pivot_row, inverse[local, leave, :])
    basis[local, leave] = np.where(move, entering, basis[local, leave])


def _basis_solutions(
    basic: NDArray[np.float64], b: NDArray[np.float64], costs: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """``x_B = B⁻¹ b`` and ``y = B⁻ᵀ c_B`` by LU solves; flags singular bases."""
    stacked = np.concatenate([basic, np.swapaxes(basic, -1, -2)], axis=0)
    rhs = np.concatenate([b, costs], axis=0)[..., None]
    try:
        solved = np.linalg.solve(stacked, rhs)[..., 0]
        good = np.ones(stacked.shape[0], dtype=bool)
    except np.linalg.LinAlgError:
        solved = np.zeros(rhs.shape[:-1])
        good = np.zeros(stacked.shape[0], dtype=bool)
        for k in range(stacked.shape[0]):
            try:
                solved[k] = np.linalg.solve(stacked[k], rhs[k])[:, 0]
                good[k] = True
            except np.linalg.LinAlgError:
                continue
    good &= np.all(np.isfinite(solved), axis=1)
    half = basic.shape[0]
    return solved[:half], solved[half:], good[:half] & good[half:]


def _checked(
    A: NDArray[np.float64],
    b: NDArray[np.float64],
    c: NDArray[np.float64],
    columns: NDArray[np.float64],
    basis: NDArray[np.intp],
    finished: NDArray[np.bool_],
    pivots: int,
) -> BatchLPSolution:
    """Recompute ``x_B`` and ``y`` of each final basis by fresh solves and check optimality.

    Optimal means: artificials at zero, ``x_B ≥ 0`` and reduced costs ``c − Aᵀy ≥ 0``, each up
    to :data:`FEASIBILITY_TOL` relative to the data.
    """
    count, m, n = A.shape
    basic = np.take_along_axis(columns, np.repeat(basis[:, None, :], m, axis=1), axis=2)
    basis_costs = np.take_along_axis(np.concatenate([c, np.zeros((count, m))], 1), basis, 1)
    x_basic, duals, invertible = _basis_solutions(basic, b, basis_costs)
    reduced = c - np.einsum("kij,ki->kj", A, duals)
    tolerance = FEASIBILITY_TOL * (1.0 + np.abs(b).max(axis=1) + np.abs(c).max(axis=1))
    full = np.zeros((count, n + m))
    np.put_along_axis(full, basis, x_basic, axis=1)
    primal = np.all(full >= -tolerance[:, None], axis=1)
    primal &= np.all(np.abs(full[:, n:]) <= tolerance[:, None], axis=1)
    dual = np.all(reduced >= -tolerance[:, None], axis=1)
    x = np.maximum(full[:, :n], 0.0)
    return BatchLPSolution(
        converged=finished & invertible & primal & dual,
        x=x,
        y=duals,
        z=reduced,
        objective=np.sum(c * x, axis=1),
        iterations=pivots,
    )
