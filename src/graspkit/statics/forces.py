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
from graspkit._solvers.dispatch import IPM_MIN_BATCH, solve_small_lps
from graspkit._solvers.simplex import solve_by_simplex
from graspkit._solvers.solution import BatchLPSolution
from graspkit.errors import InputError
from graspkit.statics._certificates import forces_hold, infeasibility_holds
from graspkit.statics._formulation import (
    ConeLayout,
    cone_layout,
    normalised_grasp_map,
)
from graspkit.statics._results import as_batch, none_if_absent, status_counts, value_range
from graspkit.statics._torque_scale import torque_factors
from graspkit.statics.closure import FILTER_EDGES, _pyramids
from graspkit.statics.grasp import Grasp
from graspkit.tolerances import LOAD_LIMIT, OBJECTIVE_RTOL
from graspkit.validation import check_choice, check_finite_array, check_positive

OBJECTIVES = ("min_normal_sum", "min_max_normal", "max_margin", "min_norm")

BATCHED_OBJECTIVES = (None, "min_normal_sum", "min_max_normal", "max_margin")
"""Objectives a batch of grasps with linearised cones solves as one batched LP (``min_norm``,
a QP, is solved per grasp)."""

BATCH_CHUNK = 8192
"""Grasps per call of the batched LP (bounds its working memory)."""

BATCHED_SOLVER_STATUS = "batched LP: solved"
"""``solver_status`` of the feasible answers the batched LP settled."""

BATCHED_INFEASIBLE_STATUS = "batched LP: infeasible"
"""``solver_status`` of the infeasible answers the batched LP proved."""

FILTER_STATUS_PREFIX = "batched LP filter"
"""Start of the ``solver_status`` of the exact-cone answers the pyramid filter settled."""

CERTIFICATE_COST = 1e8
"""Cost ``K`` of the homogenising variable in the batched certificate LP: its dual leaves the
dual cones by at most ``1/‖y‖ ≈ vᵀw / K`` (see ``_linear_batched``)."""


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

    Batches take batched paths first (docs/conventions.md §4, §7):

    * linearised cones with any objective but ``min_norm`` (a QP): one batched LP per
      objective in unit-cost standard form ``min 1ᵀz s.t. A z = b, z ≥ 0``
      (``min_normal_sum``, ``None``: ``z = λ``, ``A = G S``; ``min_max_normal``: the peak ``t``
      and slacks ``N λ − t 1 + s = 0`` join, ``1ᵀz = (k + 1) t``; ``max_margin``:
      ``λ = ν + d 1`` with slacks ``N λ + s = max_normal 1``, ``1ᵀz = k max_normal −
      (n − 1) d``), solved by the batched dual simplex, with Farkas certificates from its
      rays or from a homogenised LP;
    * exact cones with any objective: loads shown infeasible over the pyramids circumscribed
      about the cones (a certificate there is one for the exact cones) need no conic solve;
      with ``objective=None`` forces found over the inscribed pyramids answer feasible loads.

    Only answers that check out are kept; the other grasps, and every single grasp, are solved
    one by one with Clarabel. Both give the same statuses and (linearised cones) optimal values
    to solver precision; for ``None`` the batched forces may differ (any admissible forces
    answer it), and ``solver_status`` names the path (``"batched LP: ..."``,
    ``"batched LP filter: ..."`` or Clarabel's status).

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
    pending = np.ones(batch, dtype=bool)
    limit = bound if objective == "max_margin" else None
    answers = None
    # The unit-cost margin form needs n ≥ 2 generators (its cost is k b − (n − 1) d).
    margin_form = objective != "max_margin" or layout.num_vars >= 2
    if batch and cone == "linear" and objective in BATCHED_OBJECTIVES and margin_form:
        answers = _linear_batched(layout, grasp_map, scaled_target, factors, objective, limit)
    elif batch and cone == "exact":
        answers = _exact_filtered(layout, grasp_map, scaled_target, factors, objective, limit)
    if answers is not None:
        found = answers.status == ForceStatus.FEASIBLE
        proven = answers.status == ForceStatus.INFEASIBLE
        pending = ~(found | proven)
        status[~pending] = answers.status[~pending]
        solver[~pending] = answers.solver[~pending]
        variables[found] = answers.variables[found]
        values[found] = _objective_value(objective, layout, answers.variables[found])
        direction[proven] = answers.direction[proven]
        multipliers[proven] = answers.multipliers[proven]
    for flat in np.flatnonzero(pending.reshape(-1)):
        index = np.unravel_index(flat, batch)
        outcome = _solve_one(
            layout, grasp_map[index], scaled_target[index], factors[index], objective, bound
        )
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


@dataclass(frozen=True)
class _BatchedAnswers:
    """Answers the batched LPs settled (``status`` not None); the others go to `_solve_one`.

    ``variables`` are those of the caller's layout (generator weights λ for linearised cones,
    forces for exact ones), ``direction`` and ``multipliers`` the certificate ``(v, u)`` in the
    torque-normalised coordinates, ``solver`` the ``solver_status`` of each settled answer.
    """

    status: NDArray[np.object_]
    variables: NDArray[np.float64]
    direction: NDArray[np.float64]
    multipliers: NDArray[np.float64]
    solver: NDArray[np.object_]


def _lp_form(objective: str | None, bound: float | None) -> str:
    """The :func:`_standard_form` that solves ``objective`` (``bound``: the normal-force limit)."""
    if objective == "max_margin":
        return "margin"
    if bound is not None:
        return "bounded"
    return "peak" if objective == "min_max_normal" else "sum"


def _standard_form(
    form: str,
    matrix: NDArray[np.float64],
    normal_rows: NDArray[np.float64],
    loads: NDArray[np.float64],
    bound: NDArray[np.float64] | None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""``(A, b)`` of the standard-form LP ``min 1ᵀz s.t. A z = b, z ≥ 0`` of a linearised program.

    With ``x = S λ``, ``A₀ = G S`` (``matrix``, ``(N, p, n)``), ``N`` the normal rows (row i sums
    the weights of contact i, so ``1ᵀN = 1ᵀ`` and ``N 1 = m``, the generator counts) and
    ``k`` contacts, the linearised programs of docs/conventions.md §7 all take the form the
    batched solvers need, unit costs included (docs/conventions.md §4 for the generators):

    * ``"sum"`` (``min_normal_sum``): ``z = λ``, ``A₀ λ = w``; ``1ᵀz = Σ_i x_{i,n}``.
    * ``"peak"`` (``min_max_normal``, ``min t s.t. N λ ≤ t 1``): ``z = (λ, t, s)`` with
      ``A₀ λ = w`` and ``N λ − t 1 + s = 0``. Since ``1ᵀs = k t − 1ᵀλ``,
      ``1ᵀz = (k + 1) t``: the unit cost is ``t`` shifted along the equality rows (a cost
      ``c − Aᵀy₀`` with ``y₀ = (0, −1/(k+1))`` differs from ``c`` by a constant on the
      feasible set), so minimising it minimises the peak normal force.
    * ``"margin"`` (``max_margin``, ``max d ≥ 0 s.t. λ ≥ d 1, N λ ≤ b 1``): ``λ = ν + d 1``
      and ``z = (ν, d, s)`` with ``A₀ ν + d A₀ 1 = w`` and ``N ν + d m + s = b 1``. Since
      ``1ᵀs = k b − 1ᵀν − n d``, ``1ᵀz = k b − (n − 1) d``: minimising it maximises ``d``
      when ``n ≥ 2`` (a single generator is left to the per-grasp path).
    * ``"bounded"`` (feasibility under the bound, the certificate LP of ``max_margin``):
      ``z = (λ, s)`` with ``A₀ λ = w`` and ``N λ + s = b 1``.

    Parameters
    ----------
    form : {"sum", "peak", "margin", "bounded"}
        The program.
    matrix : ndarray, shape (N, p, n)
        ``G S`` per grasp.
    normal_rows : ndarray, shape (k, n)
        The layout's normal rows.
    loads : ndarray, shape (N, p)
        Right-hand sides ``w``.
    bound : ndarray, shape (N,), or None
        The normal-force bound ``b`` per problem (``"margin"`` and ``"bounded"``).

    Returns
    -------
    A : ndarray, shape (N, p or p + k, n')
        Constraint matrices.
    b : ndarray, shape (N, p or p + k)
        Right-hand sides.

    """
    if form == "sum":
        return matrix, loads
    count, p, n = matrix.shape
    k = normal_rows.shape[0]
    eye = np.broadcast_to(np.eye(k), (count, k, k))
    normals = np.broadcast_to(normal_rows, (count, k, n))
    if form == "peak":
        top = [matrix, np.zeros((count, p, 1 + k))]
        bottom = [normals, np.full((count, k, 1), -1.0), eye]
        rhs = np.zeros((count, k))
    else:
        rhs = np.broadcast_to(np.asarray(bound)[:, None], (count, k))
        if form == "margin":
            top = [matrix, matrix.sum(axis=-1, keepdims=True), np.zeros((count, p, k))]
            bottom = [normals, normals.sum(axis=-1, keepdims=True), eye]
        else:
            top = [matrix, np.zeros((count, p, k))]
            bottom = [normals, eye]
    constraints = np.concatenate(
        [np.concatenate(top, axis=-1), np.concatenate(bottom, axis=-1)], axis=-2
    )
    return constraints, np.concatenate([loads, rhs], axis=-1)


def _weights_from(form: str, z: NDArray[np.float64], n: int) -> NDArray[np.float64]:
    """Generator weights λ from the standard-form variables ``z`` of :func:`_standard_form`."""
    if form == "margin":
        return z[:, :n] + z[:, n : n + 1]
    return z[:, :n]


def _linear_batched(
    layout: ConeLayout,
    grasp_map: NDArray[np.float64],
    wrench: NDArray[np.float64],
    factors: NDArray[np.float64],
    objective: str | None,
    bound: float | None,
    settle_feasible: bool = True,
) -> _BatchedAnswers:
    """A linearised program of every grasp at once, with Farkas certificates.

    The program of ``objective`` (``None`` and ``"min_normal_sum"``: ``min 1ᵀλ``;
    ``"min_max_normal"``; ``"max_margin"`` with normal-force bound ``bound``) in the unit-cost
    standard form of :func:`_standard_form` (docs/conventions.md §7; the form of
    :func:`solve_small_lps`). As in :func:`_solve_one` the LP sees the load divided by
    ``s = max(1, ‖w‖∞, bound)``; with no bound a zero load has the optimum ``z = 0``. Per chunk
    of :data:`BATCH_CHUNK` grasps:

    1. the batched simplex on that LP (exact vertices; an infeasible load never converges,
       so the IPM behind the simplex is not worth running on the unsettled ones yet);
    2. for the loads left, the feasibility LP ``min 1ᵀz s.t. A z = b`` (``"sum"``, or
       ``"bounded"`` under a bound) made always feasible, ``min 1ᵀz + K t s.t. A z + t b = b,
       z, t ≥ 0`` (``K`` = :data:`CERTIFICATE_COST`), through :func:`solve_small_lps`: for an
       infeasible load its dual has ``Aᵀy ≤ 1`` and ``bᵀy = K``, so ``(v, u) = −y / ‖y‖``
       has ``Aᵀ(v, u) ≥ −1/‖y‖`` and ``vᵀw + bound Σ u < 0``, a Farkas certificate
       (docs/conventions.md §7) up to ``1/‖y‖ ≈ |vᵀw| / K``;
    3. for the loads still left, when at least :data:`IPM_MIN_BATCH` and ``settle_feasible``,
       the first LP through :func:`solve_small_lps` again (degenerate feasible loads the IPM
       settles).

    Every answer is kept only once it checks out (:func:`forces_hold`,
    :func:`infeasibility_holds`, on the caller's load, layout and bound); the others
    (degenerate, barely infeasible, not converged) are left to :func:`_solve_one`. Values are
    not computed here: the caller evaluates the objective at the weights.

    Parameters
    ----------
    layout : ConeLayout
        Linearised cones of the grasp structure.
    grasp_map : ndarray, shape (..., p, Σ m_i)
        Torque-normalised grasp maps.
    wrench : ndarray, shape (..., p)
        Loads in the same normalised coordinates.
    factors : ndarray, shape (..., p)
        The torque factors of the normalisation (:func:`torque_factors`): certificates are
        checked as the result reports them (:func:`_as_reported`).
    objective : {None, "min_normal_sum", "min_max_normal", "max_margin"}
        The program.
    bound : float or None
        The normal-force bound (``max_margin``; with ``objective=None``, feasibility under it).
    settle_feasible : bool
        Whether step 3 runs (not when only certificates are wanted).

    Returns
    -------
    _BatchedAnswers
        Status (``FEASIBLE``, ``INFEASIBLE`` or None where not settled), generator weights λ
        where feasible and certificates ``(v, u)`` where infeasible (NaN elsewhere).

    """
    batch = wrench.shape[:-1]
    n, p = layout.num_vars, wrench.shape[-1]
    k = layout.normal_rows.shape[0]
    form = _lp_form(objective, bound)
    proof_form = "sum" if bound is None else "bounded"
    maps = grasp_map.reshape(-1, *grasp_map.shape[-2:])
    loads = wrench.reshape(-1, p)
    count = loads.shape[0]
    scales = np.broadcast_to(factors, wrench.shape).reshape(-1, p)
    status = np.full(count, None, dtype=object)
    weights = np.full((count, n), np.nan)
    direction = np.full((count, p), np.nan)
    multipliers = np.full((count, k), np.nan)
    size = np.maximum(max(1.0, bound or 0.0), np.max(np.abs(loads), axis=-1))
    small_bound = None if bound is None else bound / size

    def accept(rows: NDArray[np.intp], open_: NDArray[np.bool_], solution: BatchLPSolution):
        """Keep the LP's forces where they check out; close those rows of ``open_``."""
        with np.errstate(over="ignore", invalid="ignore"):
            variables = _weights_from(form, solution.x, n) * size[rows, None]
        found = solution.converged & np.all(np.isfinite(variables), axis=-1)
        found[found] = forces_hold(
            layout, maps[rows[found]], loads[rows[found]], variables[found], bound
        )
        weights[rows[found]] = variables[found]
        status[rows[found]] = ForceStatus.FEASIBLE
        open_[open_] = ~found

    def prove(rows: NDArray[np.intp], open_: NDArray[np.bool_], rays: NDArray[np.float64]):
        """Keep the rays ``(v, u)`` (``(N, p + …)``) that prove infeasibility; close those rows.

        A certificate is proven by its check alone, however it was found: the dual of a run
        that stopped short (its K makes the LP badly scaled) often passes.
        """
        length = np.linalg.norm(np.nan_to_num(rays), axis=-1, keepdims=True)
        vector = rays / np.where(length > 0.0, length, 1.0)
        found_v = vector[:, :p]
        found_u = vector[:, p : p + k] if bound is not None else np.zeros((rows.size, k))
        found_v, found_u = _as_reported(found_v, found_u, scales[rows])
        proof = (length[:, 0] > 0.0) & np.all(np.isfinite(vector), axis=-1)
        proof[proof] = infeasibility_holds(
            layout, maps[rows[proof]], loads[rows[proof]], found_v[proof], found_u[proof], bound
        )
        direction[rows[proof]] = found_v[proof]
        multipliers[rows[proof]] = found_u[proof]
        status[rows[proof]] = ForceStatus.INFEASIBLE
        open_[open_] = ~proof

    for start in range(0, count, BATCH_CHUNK):
        rows = np.arange(start, min(start + BATCH_CHUNK, count))
        small = loads[rows] / size[rows, None]
        matrix = maps[rows] @ layout.to_forces
        chunk_bound = None if small_bound is None else small_bound[rows]
        constraints, rhs = _standard_form(form, matrix, layout.normal_rows, small, chunk_bound)
        costs = np.ones(constraints.shape[::2])
        # Without a bound a zero load has the optimum z = 0 (c > 0); the simplex needs b ≠ 0.
        open_ = np.any(rhs != 0.0, axis=-1)
        weights[rows[~open_]] = 0.0
        status[rows[~open_]] = ForceStatus.FEASIBLE
        # 1. The simplex on every other load: exact vertices, or a Farkas ray where it stops.
        if np.any(open_):
            todo = rows[open_]
            solution = solve_by_simplex(constraints[open_], rhs[open_], costs[open_])
            accept(todo, open_, solution)
            left = open_[todo - start]
            prove(todo[left], open_, solution.ray[left])
        # 2. Certificates for the loads left, from the homogenised feasibility LP.
        todo = rows[open_]
        if todo.size:
            proof_matrix, proof_rhs = _standard_form(
                proof_form,
                matrix[open_],
                layout.normal_rows,
                small[open_],
                None if chunk_bound is None else chunk_bound[open_],
            )
            augmented = np.concatenate([proof_matrix, proof_rhs[..., None]], axis=-1)
            proof_costs = np.ones(augmented.shape[::2])
            proof_costs[:, -1] = CERTIFICATE_COST
            solution = solve_small_lps(augmented, proof_rhs, proof_costs)
            prove(todo, open_, -solution.y)
        # 3. Degenerate feasible loads: the dispatcher (the IPM behind the simplex), if enough.
        if settle_feasible and np.count_nonzero(open_) >= IPM_MIN_BATCH:
            solution = solve_small_lps(constraints[open_], rhs[open_], costs[open_])
            accept(rows[open_], open_, solution)
    solver = np.full(count, None, dtype=object)
    solver[status == ForceStatus.FEASIBLE] = BATCHED_SOLVER_STATUS
    solver[status == ForceStatus.INFEASIBLE] = BATCHED_INFEASIBLE_STATUS
    return _BatchedAnswers(
        status=status.reshape(batch),
        variables=weights.reshape(*batch, n),
        direction=direction.reshape(*batch, p),
        multipliers=multipliers.reshape(*batch, k),
        solver=solver.reshape(batch),
    )


def _exact_filtered(
    layout: ConeLayout,
    grasp_map: NDArray[np.float64],
    wrench: NDArray[np.float64],
    factors: NDArray[np.float64],
    objective: str | None,
    bound: float | None,
) -> _BatchedAnswers:
    r"""Exact-cone loads decided by inscribed and circumscribed pyramids, batched (§4, §7).

    In rounds over ``k`` in :data:`~graspkit.statics.closure.FILTER_EDGES`, with
    ``I ⊂ FC ⊂ C`` per contact (:func:`~graspkit.statics.closure._pyramids`), on the loads no
    earlier round settled:

    * *Feasibility over I* (``objective=None`` only, which asks for any admissible forces):
      weights ``λ ≥ 0`` with ``G S_I λ = w`` give forces ``x = S_I λ ∈ I ⊂ FC`` with
      ``G x = w``, kept once they pass :func:`forces_hold` on the exact cones. An optimising
      objective is not settled here: the optimum over I only bounds the exact one.
    * *Infeasibility.* A Farkas certificate ``(v, u)`` of the LP over C (or, with
      ``objective=None``, over I) with ``Gᵀv + Σ_i u_i e_{i,n}`` in the exact dual cones and
      ``vᵀw + b Σ u < 0`` proves the exact program infeasible: no admissible ``x`` has
      ``G x = w`` (docs/conventions.md §7; under the bound ``b`` of ``max_margin`` with
      ``x_{i,n} ≤ b``). Over C it holds by construction (``FC ⊂ C`` gives ``C* ⊂ FC*``);
      over I it often holds for loads far outside. Kept once :func:`infeasibility_holds`
      passes on the exact cones (what ``verify()`` applies).

    The loads left (feasible ones of an optimising objective, and loads whose answer lies
    between the pyramids) go to :func:`_solve_one`. ``variables`` are exact-cone forces.
    """
    batch = wrench.shape[:-1]
    p, n, k = wrench.shape[-1], layout.num_vars, layout.normal_rows.shape[0]
    maps = grasp_map.reshape(-1, *grasp_map.shape[-2:])
    loads = wrench.reshape(-1, p)
    count = loads.shape[0]
    scales = np.broadcast_to(factors, wrench.shape).reshape(-1, p)
    settled = np.zeros(count, dtype=bool)
    status = np.full(count, None, dtype=object)
    solver = np.full(count, None, dtype=object)
    forces = np.full((count, n), np.nan)
    direction = np.full((count, p), np.nan)
    multipliers = np.full((count, k), np.nan)

    def settle_infeasible(answers: _BatchedAnswers, rest: NDArray[np.intp], how: str) -> None:
        proven = answers.status == ForceStatus.INFEASIBLE
        rows = rest[proven]
        v, u = answers.direction[proven], answers.multipliers[proven]
        ok = infeasibility_holds(layout, maps[rows], loads[rows], v, u, bound)
        rows = rows[ok]
        settled[rows] = True
        status[rows] = ForceStatus.INFEASIBLE
        solver[rows] = how
        direction[rows], multipliers[rows] = v[ok], u[ok]

    for edges in FILTER_EDGES:
        inner, outer = _pyramids(layout, edges)
        rest = np.flatnonzero(~settled)
        if not rest.size:
            break
        if objective is None:
            first = _linear_batched(
                inner, maps[rest], loads[rest], scales[rest], None, None, False
            )
            found = first.status == ForceStatus.FEASIBLE
            rows = rest[found]
            candidate = first.variables[found] @ inner.to_forces.T
            ok = forces_hold(layout, maps[rows], loads[rows], candidate, None)
            settled[rows[ok]] = True
            status[rows[ok]] = ForceStatus.FEASIBLE
            solver[rows[ok]] = (
                f"{FILTER_STATUS_PREFIX}: feasible over inscribed pyramids ({edges} edges)"
            )
            forces[rows[ok]] = candidate[ok]
            how = f"{FILTER_STATUS_PREFIX}: infeasible over inscribed pyramids ({edges} edges)"
            settle_infeasible(first, rest, how)
            rest = np.flatnonzero(~settled)
            if not rest.size:
                break
        second = _linear_batched(outer, maps[rest], loads[rest], scales[rest], None, bound, False)
        how = f"{FILTER_STATUS_PREFIX}: infeasible over circumscribed pyramids ({edges} edges)"
        settle_infeasible(second, rest, how)
    return _BatchedAnswers(
        status=status.reshape(batch),
        variables=forces.reshape(*batch, n),
        direction=direction.reshape(*batch, p),
        multipliers=multipliers.reshape(*batch, k),
        solver=solver.reshape(batch),
    )


def _as_reported(
    direction: NDArray[np.float64],
    multipliers: NDArray[np.float64],
    factors: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A certificate ``(v, u)`` (normalised coordinates) scaled as the result reports it.

    The result's certificate is the unit raw-coordinate ``v_raw = (v / f) / ‖v / f‖``
    (docs/conventions.md §8) with ``u`` scaled alike; ``verify()`` checks
    ``(v, u) / ‖v / f‖``. The Farkas inequalities are homogeneous, but their tolerances are not,
    so a certificate is checked in the scale it is reported in. NaN where ``v = 0``.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        norm = np.linalg.norm(direction / factors, axis=-1, keepdims=True)
        return direction / norm, multipliers / norm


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
    factors: NDArray[np.float64],
    objective: str | None,
    max_normal: float,
) -> tuple:
    """Solve one grasp: (status, solver status, variables, value, certificate v, multipliers u).

    Every program is positively homogeneous in the load: ``(x, d)`` solves it for
    ``(w, max_normal)`` exactly when ``(x, d) / s`` does for ``(w, max_normal) / s``. The solver
    therefore sees the load divided by ``s = max(1, ‖w‖∞, max_normal)`` (a 1e12 N load is as easy
    as a 1 N one), and the answer is scaled back and checked on the caller's load.

    An answer is returned only once it checks out (:func:`forces_hold` or
    :func:`infeasibility_holds`, the certificate scaled as reported, :func:`_as_reported`,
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
        direction, multipliers = _as_reported(
            -attempt.duals["wrench"], attempt.duals.get("bound", np.zeros(k)), factors
        )
        if infeasibility_holds(layout, grasp_map, wrench, direction, multipliers, bound):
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
