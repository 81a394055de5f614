r"""The exact closure decision by the conic solver, grasp by grasp (docs/conventions.md §6).

The closure program of one grasp (:func:`closure_program`) is the SOCP

.. math:: d^* = \max d \ \text{s.t.}\ G x = 0,\ \textstyle\sum_i x_{i,n} = 1,\
          x \in \text{the cones shrunk by } d,

and :func:`accept` turns its solution into a :class:`ClosureDecision` with a checked
certificate. :func:`conic_decisions` decides a batch: the linear algebra (rank, the
normalisation obstruction) and the checks at once, and every program solved by one Clarabel
solver whose matrix values change from grasp to grasp
(:func:`~graspkit._solvers.conic.solve_each`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from graspkit._linalg import lapack, numerical_rank
from graspkit._solvers.conic import (
    BatchConicSolution,
    ConicProgram,
    ConicSolution,
    SolveStatus,
    solve_each,
)
from graspkit.statics._certificates import internal_force_holds, separating_wrench_holds
from graspkit.statics._formulation import ConeLayout
from graspkit.statics.wrench_space import hull_threads
from graspkit.tolerances import LEAST_SQUARES_RTOL, MARGIN_TOL

SOLVER_CHUNK = 8192
"""Grasps per shared conic solver: bounds the memory of their stacked program matrices."""


class ClosureStatus(Enum):
    """Answer to "is this grasp force closure?"."""

    CLOSURE = "force closure"
    NOT_CLOSURE = "not force closure"
    INCONCLUSIVE = "inconclusive"


@dataclass(frozen=True)
class ClosureDecision:
    """Closure answers of one grasp, or of a flat batch (a leading axis on every field).

    In the programs' torque-normalised coordinates; :func:`~graspkit.statics.closure.
    closure_result` turns them into a :class:`~graspkit.statics.closure.ClosureResult`.

    Attributes
    ----------
    status : ClosureStatus or ndarray of ClosureStatus
        The answer (``INCONCLUSIVE`` where no certificate checks out).
    solver_status : str or ndarray of str
        The conic solver's own status, or why it was not run.
    rank : int or ndarray of int
        Rank of G over the variables the cones leave free.
    margin : float or ndarray
        ``d*`` (−inf when the program is infeasible, NaN when the solver failed).
    variables : ndarray, shape (..., n)
        The program variables of the internal force where ``d* > MARGIN_TOL``, else NaN.
    wrench : ndarray, shape (..., p)
        The unit separating wrench where the status is not closure, else NaN.

    """

    status: ClosureStatus | NDArray[np.object_]
    solver_status: str | NDArray[np.object_]
    rank: int | NDArray[np.intp]
    margin: float | NDArray[np.float64]
    variables: NDArray[np.float64]
    wrench: NDArray[np.float64]


@dataclass(frozen=True)
class ClosureBasis:
    """What the closure decision learns of a grasp before the conic solve, by linear algebra.

    It depends on the grasp map and on which variables the cones leave free, not on the
    friction coefficients otherwise: :func:`~graspkit.statics.friction.min_friction` reuses it
    for every μ > 0 of a grasp.
    """

    free: NDArray[np.intp]
    rank: int
    obstruction: NDArray[np.float64] | None
    """A unit ``v`` with ``Gᵀv ∝ Σ_i e_{i,n}`` (no internal force has ``Σ x_n = 1``), or None."""


def closure_bases(
    layout: ConeLayout, grasp_maps: NDArray[np.float64]
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Per grasp of a flat batch ``(N, p, Σ m_i)``: the rank and obstruction of a basis.

    The rank of G over the free variables, and the normalisation obstruction of
    :class:`ClosureBasis` (a NaN row where there is none).
    """
    free_matrix = (grasp_maps @ layout.to_forces)[..., layout.free]
    total = layout.normal_rows.sum(axis=0)[layout.free]
    return numerical_rank(free_matrix), _kernel_normalisation_obstructions(free_matrix, total)


def closure_basis(layout: ConeLayout, grasp_map: NDArray[np.float64]) -> ClosureBasis:
    """The :class:`ClosureBasis` of one grasp map ``(p, Σ m_i)`` (:func:`closure_bases`)."""
    ranks, obstructions = closure_bases(layout, grasp_map[None])
    found = bool(np.all(np.isfinite(obstructions[0])))
    return ClosureBasis(layout.free, int(ranks[0]), obstructions[0] if found else None)


def closure_program(
    layout: ConeLayout, grasp_map: NDArray[np.float64]
) -> tuple[ConicProgram, NDArray[np.float64]]:
    """The closure SOCP of one grasp (module docstring) and its objective ``−d``.

    Variables ``(z, d)``: ``G S z = 0``, ``Σ x_n = 1``, ``z`` in the cones shrunk by ``d``.
    """
    matrix = grasp_map @ layout.to_forces
    p, n = matrix.shape
    program = ConicProgram(n + 1)
    program.add("wrench", "zero", np.hstack([matrix, np.zeros((p, 1))]), np.zeros(p))
    total = layout.normal_rows.sum(axis=0)
    program.add("normalise", "zero", np.append(total, 0.0)[None, :], -np.ones(1))
    layout.add_cones(program, margin_index=n)
    objective = np.zeros(n + 1)
    objective[n] = -1.0
    return program, objective


def conic_decisions(layout: ConeLayout, grasp_maps: NDArray[np.float64]) -> ClosureDecision:
    """The closure decisions of a flat batch of grasp maps ``(N, p, Σ m_i)``, ``N ≥ 1``.

    Per grasp the decision of :func:`closure_program` checked by :func:`accept`, or of
    :func:`obstructed` where the normalisation obstruction proves non-closure. The programs
    differ only in their G rows, so :func:`solve_each` solves them with one solver per
    :data:`SOLVER_CHUNK` grasps. The linear algebra runs batched: the rank, and the
    obstruction only where the program did not prove closure (a proven ``d* > MARGIN_TOL``
    has a point with ``G x = 0``, ``Σ x_n = 1``).
    """
    count, p = grasp_maps.shape[:2]
    n = layout.num_vars
    free_matrix = (grasp_maps @ layout.to_forces)[..., layout.free]
    ranks = numerical_rank(free_matrix)
    program, objective = closure_program(layout, grasp_maps[0])
    fixed = program.data()[0]
    # The cone and normalisation rows' own nonzeros, and a dense block for G S.
    pattern = fixed != 0.0
    pattern[:p, :n] = True
    parts = []
    for start in range(0, count, SOLVER_CHUNK):
        maps = grasp_maps[start : start + SOLVER_CHUNK]
        values = np.broadcast_to(fixed, (maps.shape[0], *fixed.shape)).copy()
        values[:, :p, :n] = -(maps @ layout.to_forces)
        solution = solve_each(program, objective, values, pattern, threads=hull_threads())
        parts.append(
            accept_each(lambda: layout, maps, ranks[start : start + SOLVER_CHUNK], solution)
        )
    status = np.concatenate([part.status for part in parts])
    solver_status = np.concatenate([part.solver_status for part in parts])
    margin = np.concatenate([part.margin for part in parts])
    variables = np.concatenate([part.variables for part in parts])
    wrench = np.concatenate([part.wrench for part in parts])
    open_rows = np.flatnonzero(status != ClosureStatus.CLOSURE)
    total = layout.normal_rows.sum(axis=0)[layout.free]
    obstructions = _kernel_normalisation_obstructions(free_matrix[open_rows], total)
    found = np.all(np.isfinite(obstructions), axis=-1)
    rows = open_rows[found]
    status[rows], solver_status[rows], margin[rows] = (
        ClosureStatus.NOT_CLOSURE,
        OBSTRUCTED,
        -np.inf,
    )
    variables[rows], wrench[rows] = np.nan, obstructions[found]
    return ClosureDecision(status, solver_status, ranks, margin, variables, wrench)


OBSTRUCTED = "linear algebra: no internal force has unit normal sum"
"""The solver status of a grasp whose normalisation obstruction proves non-closure."""


def obstructed(layout: ConeLayout, basis: ClosureBasis) -> ClosureDecision:
    """The decision when no x has ``G x = 0`` and ``Σ x_n = 1`` (``d* = −∞``).

    ``Gᵀv = N`` (the obstruction) proves non-closure.
    """
    return ClosureDecision(
        status=ClosureStatus.NOT_CLOSURE,
        solver_status=OBSTRUCTED,
        rank=basis.rank,
        margin=-np.inf,
        variables=np.full(layout.num_vars, np.nan),
        wrench=basis.obstruction,
    )


def accept(
    layout_at: Callable[[], ConeLayout],
    grasp_map: NDArray[np.float64],
    basis: ClosureBasis,
    solution: ConicSolution,
) -> ClosureDecision:
    """:func:`accept_each` for one grasp and one solution of :func:`closure_program`."""
    batch = BatchConicSolution(
        status=np.array([solution.status], dtype=object),
        solver_status=np.array([solution.solver_status], dtype=object),
        primal=solution.primal[None],
        duals={name: dual[None] for name, dual in solution.duals.items()},
    )
    one = accept_each(layout_at, grasp_map[None], np.array([basis.rank]), batch)
    return ClosureDecision(
        status=one.status[0],
        solver_status=one.solver_status[0],
        rank=basis.rank,
        margin=float(one.margin[0]),
        variables=one.variables[0],
        wrench=one.wrench[0],
    )


def accept_each(
    layout_at: Callable[[], ConeLayout],
    grasp_maps: NDArray[np.float64],
    ranks: NDArray[np.intp],
    solution: BatchConicSolution,
) -> ClosureDecision:
    """The decisions from the solutions of :func:`closure_program` of a flat batch: the checks.

    Closure needs rank p and ``d* > MARGIN_TOL``; not closure is rank < p (left null vector)
    or ``d* ≤ MARGIN_TOL`` with the dual's separating wrench, checked when ``|d*| ≤
    MARGIN_TOL``; an ``INACCURATE`` solve decides only with a certificate that checks out.
    ``layout_at()`` gives the layout; it is called only when one of those checks needs it.
    """
    count, p = grasp_maps.shape[:2]
    n = solution.primal.shape[1] - 1
    solved = solution.status
    point = (solved == SolveStatus.SOLVED) | (solved == SolveStatus.INACCURATE)
    infeasible = solved == SolveStatus.INFEASIBLE
    d_star = np.where(infeasible, -np.inf, np.where(point, solution.primal[:, n], np.nan))
    internal = np.where((d_star > MARGIN_TOL)[:, None], solution.primal[:, :n], np.nan)
    dual = -solution.duals["wrench"]
    with np.errstate(over="ignore", invalid="ignore"):  # a failed solve's duals: NaN rows
        norm = np.linalg.norm(dual, axis=-1, keepdims=True)
        unit = np.where(norm > 0.0, dual / np.where(norm > 0.0, norm, 1.0), np.nan)

    status = np.full(count, ClosureStatus.INCONCLUSIVE, dtype=object)  # the solver failed
    wrench = np.full((count, p), np.nan)
    deficient = ranks < p  # decided by linear algebra alone, whatever the solver did
    closure = ~deficient & (d_star > MARGIN_TOL)
    # d* < 0, or d* within the band: closure needs d* > MARGIN_TOL, and the dual vector
    # separates (up to VERIFY_TOL) when d* ≤ MARGIN_TOL; the check settles the band.
    below = ~deficient & (d_star <= MARGIN_TOL)
    status[closure] = ClosureStatus.CLOSURE
    status[below] = ClosureStatus.NOT_CLOSURE
    wrench[below] = unit[below]
    band = np.flatnonzero(below & (d_star >= -MARGIN_TOL))
    if band.size:
        failed = band[~separating_wrench_holds(layout_at(), grasp_maps[band], unit[band])]
        status[failed], wrench[failed] = ClosureStatus.INCONCLUSIVE, np.nan
    for row in np.flatnonzero(deficient):
        free_matrix = (grasp_maps[row] @ layout_at().to_forces)[:, layout_at().free]
        status[row], wrench[row] = ClosureStatus.NOT_CLOSURE, _left_null_vector(free_matrix)

    # An inaccurate solve decides only if its certificate checks out independently.
    inaccurate = (solved == SolveStatus.INACCURATE) & (status != ClosureStatus.INCONCLUSIVE)
    proven = status == ClosureStatus.CLOSURE
    for rows, check, certificate in (
        (np.flatnonzero(inaccurate & proven), internal_force_holds, internal),
        (np.flatnonzero(inaccurate & ~proven), separating_wrench_holds, wrench),
    ):
        if rows.size:
            failed = rows[~check(layout_at(), grasp_maps[rows], certificate[rows])]
            status[failed], wrench[failed] = ClosureStatus.INCONCLUSIVE, np.nan
    return ClosureDecision(status, solution.solver_status, ranks, d_star, internal, wrench)


def _kernel_normalisation_obstructions(
    matrix: NDArray[np.float64], normal_sum: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Per matrix ``(N, p, n)``, a unit ``v`` with ``matrixᵀ v ∝ normal_sum``, or a NaN row.

    Such a ``v`` exists exactly when ``matrix z = 0, normal_sumᵀ z = 1`` has no solution
    (Fredholm alternative), which makes the closure program infeasible. Since the normal-force
    functional lies in the interior of every dual cone, ``v`` is then a separating wrench.
    ``v`` is the least-squares solution of ``matrixᵀ v = normal_sum`` (singular values below
    ``eps · max(p, n)`` of the largest dropped, as ``numpy.linalg.lstsq`` does), accepted
    when its residual is within ``LEAST_SQUARES_RTOL`` of ``‖normal_sum‖``.
    """
    with lapack("the least-squares normalisation of the closure program"):
        left, values, right = np.linalg.svd(matrix, full_matrices=False)
    cutoff = np.finfo(float).eps * max(matrix.shape[-2:]) * values[..., :1]
    inverse = np.where(values > cutoff, 1.0 / np.where(values > 0.0, values, 1.0), 0.0)
    # matrixᵀ = V S Uᵀ, so v = U S⁺ Vᵀ normal_sum.
    solution = np.einsum("kij,kj->ki", left, inverse * (right @ normal_sum))
    residual = np.linalg.norm(np.einsum("kji,kj->ki", matrix, solution) - normal_sum, axis=-1)
    found = residual <= LEAST_SQUARES_RTOL * np.linalg.norm(normal_sum)
    length = np.linalg.norm(solution, axis=-1, keepdims=True)
    unit = solution / np.where(length > 0.0, length, 1.0)
    return np.where(found[:, None] & (length > 0.0), unit, np.nan)


def _left_null_vector(matrix: NDArray[np.float64]) -> NDArray[np.float64]:
    """The unit left singular vector of the smallest singular value (``‖matrixᵀ v‖ = σ_min``)."""
    with lapack("a left null vector of the grasp map"):
        left, _, _ = np.linalg.svd(matrix, full_matrices=True)
    return left[:, -1]
