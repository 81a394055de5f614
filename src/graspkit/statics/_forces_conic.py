"""The per-grasp conic path of :func:`~graspkit.statics.forces.contact_forces` (Clarabel).

One grasp's program of docs/conventions.md §7 (feasibility, or an optimal distribution) over the
exact or linearised cones, solved for the load divided by its size, with fallback programs for a
Farkas certificate that checks out. Every batch answer the batched paths
(:mod:`._forces_batched`) leave open, and every single grasp, is answered here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from graspkit._solvers.conic import ConicProgram, ConicSolution, SolveStatus
from graspkit.errors import InputError
from graspkit.statics._certificates import forces_hold, infeasibility_holds
from graspkit.statics._forces_common import ForceStatus, as_reported, objective_value
from graspkit.statics._formulation import ConeLayout


@dataclass(frozen=True)
class ConicForceAnswer:
    """One grasp's answer from :func:`solve_one`, in the torque-normalised coordinates.

    Attributes
    ----------
    status : ForceStatus
        Feasible, infeasible (with a checked certificate) or inconclusive.
    solver_status : str
        Clarabel's status of the solve that gave the answer.
    variables : ndarray, shape (n,)
        The layout's variables (forces, or generator weights λ); NaN unless feasible.
    value : float
        The objective at ``variables``; NaN unless feasible.
    direction, multipliers : ndarray, shapes (p,) and (k,)
        The certificate ``(v, u)`` scaled as reported (:func:`as_reported`); NaN unless
        infeasible.

    """

    status: ForceStatus
    solver_status: str
    variables: NDArray[np.float64]
    value: float
    direction: NDArray[np.float64]
    multipliers: NDArray[np.float64]


def _build(
    layout: ConeLayout,
    grasp_map: NDArray[np.float64],
    wrench: NDArray[np.float64],
    objective: str | None,
    bound: float | None,
) -> tuple[ConicProgram, NDArray[np.float64], NDArray[np.float64] | None]:
    """Set up one grasp's program: (program, linear objective, quadratic objective).

    ``bound`` (the normal-force limit of ``max_margin``) adds ``x_{i,n} ≤ bound``.
    """
    n = layout.num_vars
    k = layout.normal_rows.shape[0]
    extra = 1 if objective in ("min_max_normal", "max_margin") else 0
    total = n + extra
    program = ConicProgram(total)
    matrix = np.zeros((wrench.size, total))
    matrix[:, :n] = grasp_map @ layout.to_forces
    program.add("wrench", "zero", matrix, -wrench)
    layout.add_cones(program, margin_index=n if objective == "max_margin" else None)
    linear = np.zeros(total)
    quadratic = None
    normals = np.zeros((k, total))
    normals[:, :n] = layout.normal_rows
    if bound is not None:
        program.add("bound", "nonneg", -normals, np.full(k, bound))
    if objective == "min_normal_sum":
        linear[:n] = layout.normal_rows.sum(axis=0)
    elif objective == "min_max_normal":
        below = -normals
        below[:, n] = 1.0
        program.add("peak", "nonneg", below, np.zeros(k))
        linear[n] = 1.0
    elif objective == "min_norm":
        quadratic = np.zeros((total, total))
        quadratic[:n, :n] = 2.0 * layout.to_forces.T @ layout.to_forces
    elif objective == "max_margin":
        program.add("margin", "nonneg", np.eye(total)[n : n + 1], np.zeros(1))
        linear[n] = -1.0
    return program, linear, quadratic


def _solve(
    layout: ConeLayout,
    grasp_map: NDArray[np.float64],
    wrench: NDArray[np.float64],
    objective: str | None,
    bound: float | None,
) -> ConicSolution:
    """Build and solve one grasp's program."""
    program, linear, quadratic = _build(layout, grasp_map, wrench, objective, bound)
    return program.solve(linear, quadratic)


def solve_one(
    layout: ConeLayout,
    grasp_map: NDArray[np.float64],
    wrench: NDArray[np.float64],
    factors: NDArray[np.float64],
    objective: str | None,
    max_normal: float,
) -> ConicForceAnswer:
    """Solve one grasp: its status, solver status, variables, value and certificate ``(v, u)``.

    Every program is positively homogeneous in the load: ``(x, d)`` solves it for
    ``(w, max_normal)`` exactly when ``(x, d) / s`` does for ``(w, max_normal) / s``. The solver
    therefore sees the load divided by ``s = max(1, ‖w‖∞, max_normal)`` (a 1e12 N load is as easy
    as a 1 N one), and the answer is scaled back and checked on the caller's load.

    An answer is returned only once it checks out (:func:`forces_hold` or
    :func:`infeasibility_holds`, the certificate scaled as reported, :func:`as_reported`,
    with ``factors`` the grasp's torque factors). Infeasibility does not depend on the
    objective, and the accuracy of the solver's Farkas certificates does: when the optimising
    solve ends without a valid answer, the ``min_normal_sum`` program and then the plain
    feasibility program (same constraints) are tried for a certificate that checks out, and
    under a normal-force bound last the ``min_normal_sum`` program without it (a load
    infeasible without the bound is infeasible with it; ``u = 0``). The solves run only as
    far as needed. Measured on 15,000 random
    problems, this leaves no inconclusive answer where one program alone left 0.3%.

    Raises
    ------
    InputError
        If the forces for this load, or their objective, overflow float64.

    """
    n = layout.num_vars
    k = layout.normal_rows.shape[0]
    nan_vars, nan_v, nan_u = np.full(n, np.nan), np.full(wrench.size, np.nan), np.full(k, np.nan)
    bound = max_normal if objective == "max_margin" else None
    load = max(1.0, float(np.max(np.abs(wrench), initial=0.0)), bound or 0.0)
    small_wrench = wrench / load
    small_bound = None if bound is None else bound / load
    solution = _solve(layout, grasp_map, small_wrench, objective, small_bound)
    with np.errstate(over="ignore", invalid="ignore"):
        variables = solution.primal[:n] * load
        value = objective_value(objective, layout, variables)
        if objective == "max_margin":
            value = solution.primal[n] * load
    solved = solution.status in (SolveStatus.SOLVED, SolveStatus.INACCURATE)
    if solved and np.all(np.isfinite(solution.primal)) and not np.isfinite(value):
        raise InputError(
            f"wrench: a load of size {load:.3g} needs contact forces (or an objective "
            f"{objective!r}) beyond the range of float64; express the load in other units"
        )
    if solved and forces_hold(layout, grasp_map, wrench, variables, bound):
        return ConicForceAnswer(
            ForceStatus.FEASIBLE, solution.solver_status, variables, float(value), nan_v, nan_u
        )
    programs = [(objective, small_bound)]
    programs += [
        (fallback, small_bound) for fallback in ("min_normal_sum", None) if fallback != objective
    ]
    if small_bound is not None:
        # A load infeasible without the bound is infeasible with it (u = 0 serves).
        programs.append(("min_normal_sum", None))
    for attempt_number, (program_objective, program_bound) in enumerate(programs):
        attempt = (
            solution
            if attempt_number == 0
            else _solve(layout, grasp_map, small_wrench, program_objective, program_bound)
        )
        if attempt.status not in (SolveStatus.INFEASIBLE, SolveStatus.INACCURATE):
            continue
        # (v, u) proves infeasibility of (w, b) / s, hence of (w, b): the Farkas inequalities
        # are homogeneous in the load.
        direction, multipliers = as_reported(
            -attempt.duals["wrench"], attempt.duals.get("bound", np.zeros(k)), factors
        )
        if infeasibility_holds(layout, grasp_map, wrench, direction, multipliers, bound):
            return ConicForceAnswer(
                ForceStatus.INFEASIBLE,
                attempt.solver_status,
                nan_vars,
                np.nan,
                direction,
                multipliers,
            )
    return ConicForceAnswer(
        ForceStatus.INCONCLUSIVE, solution.solver_status, nan_vars, np.nan, nan_v, nan_u
    )
