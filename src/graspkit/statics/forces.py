"""Contact forces: feasibility and optimal distribution, and internal forces.

``contact_forces`` solves ``G x = w`` for ``x ∈ FC``, where ``w`` is the wrench the contacts apply
to the object (to resist an external wrench ``w_e`` pass ``−w_e``), optionally optimising a
criterion Φ(x) (docs/conventions.md §7, problems 2 and 3; the grasp map G of §5).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit._linalg import lapack, numerical_rank
from graspkit._solvers.conic import ConicProgram, ConicSolution, SolveStatus
from graspkit.errors import InputError
from graspkit.statics._certificates import forces_hold, infeasibility_holds
from graspkit.statics._formulation import (
    ConeLayout,
    cone_layout,
    normalised_grasp_map,
)
from graspkit.statics._results import as_batch, none_if_absent, status_counts, value_range
from graspkit.statics._torque_scale import torque_factors
from graspkit.statics.grasp import Grasp
from graspkit.tolerances import LOAD_LIMIT, OBJECTIVE_RTOL
from graspkit.validation import check_choice, check_finite_array, check_positive

OBJECTIVES = ("min_normal_sum", "min_max_normal", "max_margin", "min_norm")


class ForceStatus(Enum):
    """Answer to "can the contacts apply this wrench?"."""

    FEASIBLE = "feasible"
    INFEASIBLE = "infeasible"
    INCONCLUSIVE = "inconclusive"


@dataclass(frozen=True, eq=False, repr=False)
class ForceResult:
    """Contact forces for a wrench, or a proof that none exist; fields have the batch shape.

    Attributes
    ----------
    status : ForceStatus or ndarray of ForceStatus
        ``INCONCLUSIVE`` when the solver stopped short and neither answer could be checked.
    forces : ndarray, shape (..., Σ m_i), or None
        Contact forces in the contact frames with ``G x = w``; NaN rows (``None`` alone) where
        infeasible.
    normal_forces : ndarray, shape (..., k), or None
        The normal component of each contact force.
    value : float, ndarray or None
        The optimal objective (``Σ x_n``, ``max x_n``, the margin ``d*`` or ``‖x‖²``); ``None``
        for a pure feasibility question, NaN where infeasible.
    certificate : ndarray, shape (..., p), or None
        Where infeasible: a unit ``v`` with ``vᵀw + max_normal Σ u < 0`` and
        ``Gᵀv + Σ u_i e_{i,n}`` in the dual cones (``u = 0`` except for ``max_margin``); without
        a bound this reads ``vᵀw < 0 ≤ vᵀGx`` for every admissible x.
    bound_multipliers : ndarray, shape (..., k), or None
        The ``u ≥ 0`` of the certificate, for the normal-force bound of ``max_margin``.
    weights : ndarray, shape (..., n_generators), or None
        Linearised cones only: generator weights λ with ``forces = S λ``.

    """

    status: ForceStatus | NDArray[np.object_]
    forces: NDArray[np.float64] | None
    normal_forces: NDArray[np.float64] | None
    value: float | NDArray[np.float64] | None
    certificate: NDArray[np.float64] | None
    bound_multipliers: NDArray[np.float64] | None
    weights: NDArray[np.float64] | None
    wrench: NDArray[np.float64]
    objective: str | None
    cone: str
    edges: int
    max_normal: float
    solver_status: str | NDArray[np.object_]
    grasp: Grasp = field(repr=False)

    def __repr__(self) -> str:
        cones = "exact cones" if self.cone == "exact" else f"linearised cones, {self.edges} edges"
        objective = self.objective or "feasibility"
        if not self.grasp.batch_shape:
            text = self.status.value
            if self.status == ForceStatus.FEASIBLE and self.normal_forces is not None:
                if self.value is not None:
                    text += f", {objective} = {float(self.value):.6g}"
                text += f", largest normal force {float(np.max(self.normal_forces)):.6g}"
            return f"ForceResult({text}, {cones})"
        values = "" if self.value is None else f"; {objective} {value_range(self.value)}"
        return (
            f"ForceResult(batch shape {self.grasp.batch_shape}: {status_counts(self.status)}"
            f"{values}; {cones})"
        )

    @property
    def feasible(self) -> bool | NDArray[np.bool_]:
        """``True`` where forces were found (inconclusive answers are ``False``)."""
        found = np.asarray(self.status, dtype=object) == ForceStatus.FEASIBLE
        return bool(found) if found.ndim == 0 else found

    def verify(self) -> bool | NDArray[np.bool_]:
        """Re-check forces or certificate against G recomputed from the grasp.

        Feasible: ``G x = w`` to relative precision, ``x`` in the cones (and under
        ``max_normal`` for ``max_margin``), and ``value`` equal to the objective at ``x``.
        Infeasible: the Farkas inequalities of ``certificate`` (docs/conventions.md §7).
        Inconclusive: ``False``.

        Returns
        -------
        bool or ndarray of bool
            Per grasp, whether the answer is proven.

        """
        grasp = self.grasp
        layout = cone_layout(grasp, self.cone, self.edges)
        grasp_map, scale = normalised_grasp_map(grasp)
        batch = grasp.batch_shape
        factors = torque_factors(grasp, scale)
        wrench = np.broadcast_to(self.wrench, (*batch, grasp.wrench_dim)) / factors
        bound = self.max_normal if self.objective == "max_margin" else None
        status = np.asarray(self.status, dtype=object).reshape(batch)
        source = self.weights if self.cone == "linear" else self.forces
        variables = as_batch(source, batch, layout.num_vars)
        feasible = forces_hold(layout, grasp_map, wrench, variables, bound)
        feasible &= _value_matches(self, layout, variables)
        direction = as_batch(self.certificate, batch, grasp.wrench_dim) * factors
        multipliers = as_batch(self.bound_multipliers, batch, grasp.num_contacts)
        proof = infeasibility_holds(layout, grasp_map, wrench, direction, multipliers, bound)
        ok = np.where(
            status == ForceStatus.FEASIBLE,
            feasible,
            np.where(status == ForceStatus.INFEASIBLE, proof, False),
        ).astype(bool)
        return bool(ok) if ok.ndim == 0 else ok


def _objective_value(
    objective: str | None, layout: ConeLayout, variables: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The objective evaluated at ``variables`` (``(..., n)``) from its definition."""
    forces = variables @ layout.to_forces.T
    normals = variables @ layout.normal_rows.T
    if objective == "min_normal_sum":
        return np.sum(normals, axis=-1)
    if objective == "min_max_normal":
        return np.max(normals, axis=-1)
    if objective == "min_norm":
        return np.sum(forces**2, axis=-1)
    if objective == "max_margin":
        return layout.rows.margin(variables)
    return np.zeros(variables.shape[:-1])


def _value_matches(
    result: ForceResult, layout: ConeLayout, variables: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """Whether ``result.value`` is the objective at the forces (the margin: at most it)."""
    batch = result.grasp.batch_shape
    if result.objective is None:
        return np.ones(batch, dtype=bool)
    value = np.asarray(result.value, dtype=float).reshape(batch)
    actual = _objective_value(result.objective, layout, np.nan_to_num(variables))
    slack = OBJECTIVE_RTOL * np.maximum(1.0, np.abs(actual))
    if result.objective == "max_margin":
        return actual >= value - slack
    return np.abs(actual - value) <= slack


def contact_forces(
    grasp: Grasp,
    wrench: ArrayLike,
    objective: str | None = None,
    cone: str = "exact",
    edges: int = 8,
    max_normal: float = 1.0,
) -> ForceResult:
    """Find contact forces ``x ∈ FC`` with ``G x = wrench``, optionally optimal.

    The three problems of grasp statics (docs/conventions.md §7): feasibility, and an optimal
    distribution for a criterion Φ(x). Infeasible answers come with a Farkas certificate. The
    programs are solved for the load divided by its size and scaled back, so huge loads are as
    accurate as small ones.

    Parameters
    ----------
    grasp : Grasp
        A grasp or a batch of grasps.
    wrench : array_like, shape (p,) or (..., p)
        The wrench ``(f, τ)`` the contacts must apply to the object, torque about
        ``grasp.center``; broadcast against the batch.
    objective : {None, "min_normal_sum", "min_max_normal", "max_margin", "min_norm"}
        ``None``: feasibility only. ``min_normal_sum``: minimise ``Σ x_{i,n}``.
        ``min_max_normal``: minimise ``max_i x_{i,n}``. ``min_norm``: minimise ``‖x‖₂²``.
        ``max_margin``: maximise ``d ≥ 0`` with ``‖x_{i,t}‖ ≤ μ x_{i,n} − d`` (and
        ``|x_{i,4}| ≤ γ x_{i,n} − d``; elliptic: ``‖(x₁/μ, x₂/μ, x₄/γ)‖ ≤ x₃ − d``;
        linearised cones: ``λ_j ≥ d``) subject to ``x_{i,n} ≤ max_normal``.
    cone : {"exact", "linear"}
        Exact friction cones or inscribed pyramids with ``edges`` edges.
    edges : int
        Edges of the linearised cones (at least 3).
    max_normal : float
        Upper bound on each normal force, used by ``max_margin`` only.

    Returns
    -------
    ForceResult
        Forces (or an infeasibility certificate); ``verify()`` re-checks them.

    Raises
    ------
    InputError
        For an unknown objective or cone, invalid ``edges`` or ``max_normal``, a wrench that is
        not finite or does not have p components, or a load beyond
        :data:`~graspkit.tolerances.LOAD_LIMIT` (whose forces could not be checked in float64).
    SolverError
        If the conic solver (Clarabel) fails outright; a solver that merely stops short gives
        ``INCONCLUSIVE`` instead.

    """
    if objective is not None:
        check_choice(objective, "objective", OBJECTIVES)
    layout = cone_layout(grasp, cone, edges)
    bound = check_positive(max_normal, "max_normal")
    batch = grasp.batch_shape
    p = grasp.wrench_dim
    target = check_finite_array(wrench, "wrench", min_ndim=1)
    if target.shape[-1] != p:
        raise InputError(f"wrench must have {p} components (f, τ), got shape {target.shape}")
    try:
        target = np.broadcast_to(target, (*batch, p))
    except ValueError as exc:
        raise InputError(
            f"wrench of shape {target.shape} does not match the batch {batch}"
        ) from exc
    grasp_map, scale = normalised_grasp_map(grasp)
    factors = torque_factors(grasp, scale)
    scaled_target = target / factors
    _check_load(scaled_target, bound if objective == "max_margin" else None)

    n = layout.num_vars
    status = np.empty(batch, dtype=object)
    solver = np.empty(batch, dtype=object)
    variables = np.full((*batch, n), np.nan)
    values = np.full(batch, np.nan)
    direction = np.full((*batch, p), np.nan)
    multipliers = np.full((*batch, grasp.num_contacts), np.nan)
    for index in np.ndindex(batch):
        outcome = _solve_one(layout, grasp_map[index], scaled_target[index], objective, bound)
        status[index], solver[index], variables[index], values[index] = outcome[:4]
        direction[index], multipliers[index] = outcome[4], outcome[5]
    # Certificates back to raw wrench coordinates: v_raw ∝ D v, with u scaled alike.
    direction = direction / factors
    norm = np.linalg.norm(direction, axis=-1, keepdims=True)
    direction, multipliers = direction / norm, multipliers / norm
    forces = variables @ layout.to_forces.T
    normals = variables @ layout.normal_rows.T
    single = not batch

    return ForceResult(
        status=status.item() if single else status,
        forces=none_if_absent(forces, single),
        normal_forces=none_if_absent(normals, single),
        value=None if objective is None else (float(values) if single else values),
        certificate=none_if_absent(direction, single),
        bound_multipliers=none_if_absent(multipliers, single),
        weights=none_if_absent(variables, single) if cone == "linear" else None,
        wrench=target,
        objective=objective,
        cone=cone,
        edges=edges,
        max_normal=bound,
        solver_status=solver.item() if single else solver,
        grasp=grasp,
    )


def _check_load(wrench: NDArray[np.float64], bound: float | None) -> None:
    """Refuse loads whose forces the checks could not square without overflow (LOAD_LIMIT)."""
    largest = float(np.max(np.abs(wrench), initial=0.0))
    if not largest <= LOAD_LIMIT:
        raise InputError(
            f"wrench: a component of size {largest:.3g} (torques divided by the grasp's size) "
            f"is beyond {LOAD_LIMIT:.0e}, where checking the contact forces would overflow "
            "float64; express the load in other units"
        )
    if bound is not None and not bound <= LOAD_LIMIT:
        raise InputError(
            f"max_normal = {bound:.3g} is beyond {LOAD_LIMIT:.0e}, where checking the contact "
            "forces would overflow float64; express it in other units"
        )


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


def _solve_one(
    layout: ConeLayout,
    grasp_map: NDArray[np.float64],
    wrench: NDArray[np.float64],
    objective: str | None,
    max_normal: float,
) -> tuple:
    """Solve one grasp: (status, solver status, variables, value, certificate v, multipliers u).

    Every program is positively homogeneous in the load: ``(x, d)`` solves it for
    ``(w, max_normal)`` exactly when ``(x, d) / s`` does for ``(w, max_normal) / s``. The solver
    therefore sees the load divided by ``s = max(1, ‖w‖∞, max_normal)`` (a 1e12 N load is as easy
    as a 1 N one), and the answer is scaled back and checked on the caller's load.

    An answer is returned only once it checks out (:func:`forces_hold` or
    :func:`infeasibility_holds`). Infeasibility does not depend on the objective, and the
    accuracy of the solver's Farkas certificates does: when the optimising solve ends without a
    valid answer, the ``min_normal_sum`` program and then the plain feasibility program (same
    constraints) are tried for a certificate that checks out. Measured on 15,000 random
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
        value = _objective_value(objective, layout, variables)
        if objective == "max_margin":
            value = solution.primal[n] * load
    solved = solution.status in (SolveStatus.SOLVED, SolveStatus.INACCURATE)
    if solved and np.all(np.isfinite(solution.primal)) and not np.isfinite(value):
        raise InputError(
            f"wrench: a load of size {load:.3g} needs contact forces (or an objective "
            f"{objective!r}) beyond the range of float64; express the load in other units"
        )
    if solved and forces_hold(layout, grasp_map, wrench, variables, bound):
        return ForceStatus.FEASIBLE, solution.solver_status, variables, float(value), nan_v, nan_u
    attempts = [solution]
    for fallback in ("min_normal_sum", None):
        if fallback != objective:
            attempts.append(_solve(layout, grasp_map, small_wrench, fallback, small_bound))
    for attempt in attempts:
        direction = -attempt.duals["wrench"]
        multipliers = attempt.duals.get("bound", np.zeros(k))
        # (v, u) proves infeasibility of (w, b) / s, hence of (w, b): the Farkas inequalities
        # are homogeneous in the load.
        if attempt.status in (SolveStatus.INFEASIBLE, SolveStatus.INACCURATE) and (
            infeasibility_holds(layout, grasp_map, wrench, direction, multipliers, bound)
        ):
            return (
                ForceStatus.INFEASIBLE,
                attempt.solver_status,
                nan_vars,
                np.nan,
                direction,
                multipliers,
            )
    return ForceStatus.INCONCLUSIVE, solution.solver_status, nan_vars, np.nan, nan_v, nan_u


def internal_forces(grasp: Grasp) -> NDArray[np.float64]:
    """An orthonormal basis of ``ker G``: the internal forces (docs/conventions.md §7).

    Internal forces ``x_N`` with ``G x_N = 0`` squeeze the object without moving it; those
    inside the cones are ``ker G ∩ FC``. The rank is the one numerical rank of G with torques
    divided by the grasp's size (:func:`graspkit._linalg.numerical_rank`).

    Parameters
    ----------
    grasp : Grasp
        A grasp, or a batch whose grasp maps all have the same rank.

    Returns
    -------
    ndarray, shape (..., Σ m_i, Σ m_i − rank G)
        Orthonormal columns.

    Raises
    ------
    InputError
        If the grasps of a batch have kernels of different dimensions (index the batch).
    SolverError
        If LAPACK's SVD does not converge.

    """
    grasp_map, _ = normalised_grasp_map(grasp)
    ranks = np.atleast_1d(numerical_rank(grasp_map))
    if np.any(ranks != ranks.flat[0]):
        raise InputError(
            "grasp: the grasps of this batch have grasp maps of different ranks "
            f"({sorted(set(ranks.tolist()))}), so their kernels differ in dimension; "
            "call internal_forces on each grasp"
        )
    with lapack("the kernel of the grasp map"):
        _, _, right = np.linalg.svd(grasp_map, full_matrices=True)
    return np.swapaxes(right[..., int(ranks.flat[0]) :, :], -1, -2)
