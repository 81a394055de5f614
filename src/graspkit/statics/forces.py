"""Contact forces: feasibility and optimal distribution, and internal forces.

``contact_forces`` solves ``G x = w`` for ``x ∈ FC``, where ``w`` is the wrench the contacts apply
to the object (to resist an external wrench ``w_e`` pass ``−w_e``), optionally optimising a
criterion Φ(x) (docs/conventions.md §7, problems 2 and 3; the grasp map G of §5).

This module is the public front: the result, argument checks and the dispatch over two private
backends, the batched LPs (:mod:`._forces_batched`) and the per-grasp conic programs
(:mod:`._forces_conic`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit._linalg import lapack, numerical_rank
from graspkit.errors import InputError
from graspkit.statics._batch import STATUSES, BatchAnswers, Column
from graspkit.statics._certificates import forces_hold, infeasibility_holds
from graspkit.statics._forces_batched import (
    BATCH_CHUNK,
    BATCHED_INFEASIBLE_STATUS,
    BATCHED_OBJECTIVES,
    BATCHED_SOLVER_STATUS,
    FILTER_STATUS_PREFIX,
    exact_filtered,
    linear_batched,
)
from graspkit.statics._forces_common import ForceStatus, objective_value
from graspkit.statics._forces_conic import solve_one
from graspkit.statics._formulation import ConeLayout, cone_layout, normalised_grasp_map
from graspkit.statics._results import as_batch, none_if_absent, status_counts, value_range
from graspkit.statics._torque_scale import torque_factors
from graspkit.statics.grasp import Grasp, check_grasp
from graspkit.tolerances import CERTIFICATE_COST, LOAD_LIMIT, OBJECTIVE_RTOL
from graspkit.validation import check_choice, check_finite_array, check_positive

__all__ = [
    "BATCHED_INFEASIBLE_STATUS",
    "BATCHED_OBJECTIVES",
    "BATCHED_SOLVER_STATUS",
    "BATCH_CHUNK",
    "CERTIFICATE_COST",
    "FILTER_STATUS_PREFIX",
    "OBJECTIVES",
    "ForceResult",
    "ForceStatus",
    "contact_forces",
    "internal_forces",
]

OBJECTIVES = ("min_normal_sum", "min_max_normal", "max_margin", "min_norm")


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


def _value_matches(
    result: ForceResult, layout: ConeLayout, variables: NDArray[np.float64]
) -> NDArray[np.bool_]:
    """Whether ``result.value`` is the objective at the forces (the margin: at most it)."""
    batch = result.grasp.batch_shape
    if result.objective is None:
        return np.ones(batch, dtype=bool)
    value = np.asarray(result.value, dtype=float).reshape(batch)
    actual = objective_value(result.objective, layout, np.nan_to_num(variables))
    slack = OBJECTIVE_RTOL * np.maximum(1.0, np.abs(actual))
    if result.objective == "max_margin":
        return actual >= value - slack
    return np.abs(actual - value) <= slack


def contact_forces(
    grasp: Grasp,
    wrench: ArrayLike,
    objective: str | None = None,
    cone: str = "exact",
    *,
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
    check_grasp(grasp)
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

    n, k = layout.num_vars, grasp.num_contacts
    limit = bound if objective == "max_margin" else None
    maps = grasp_map.reshape(-1, p, grasp_map.shape[-1])
    loads = scaled_target.reshape(-1, p)
    scales = np.broadcast_to(factors, scaled_target.shape).reshape(-1, p)
    answers = BatchAnswers(
        loads.shape[0],
        status=STATUSES,
        solver=STATUSES,
        variables=Column((n,)),
        value=Column(),
        direction=Column((p,)),
        multipliers=Column((k,)),
    )
    batched = None
    # The unit-cost margin form needs n ≥ 2 generators (its cost is k b − (n − 1) d).
    margin_form = objective != "max_margin" or n >= 2
    if batch and cone == "linear" and objective in BATCHED_OBJECTIVES and margin_form:
        batched = linear_batched(layout, maps, loads, scales, objective, limit)
    elif batch and cone == "exact":
        batched = exact_filtered(layout, maps, loads, scales, objective, limit)
    if batched is not None:
        found = batched.status == ForceStatus.FEASIBLE
        proven = batched.status == ForceStatus.INFEASIBLE
        answers.settle(
            found,
            status=batched.status[found],
            solver=batched.solver[found],
            variables=batched.variables[found],
            value=objective_value(objective, layout, batched.variables[found]),
        )
        answers.settle(
            proven,
            status=batched.status[proven],
            solver=batched.solver[proven],
            direction=batched.direction[proven],
            multipliers=batched.multipliers[proven],
        )
    for flat in answers.pending:
        one = solve_one(layout, maps[flat], loads[flat], scales[flat], objective, bound)
        answers.settle(
            flat,
            status=one.status,
            solver=one.solver_status,
            variables=one.variables,
            value=one.value,
            direction=one.direction,
            multipliers=one.multipliers,
        )
    fields = answers.shaped(batch)
    status, solver, variables, values = (
        fields[name] for name in ("status", "solver", "variables", "value")
    )
    # Certificates back to raw wrench coordinates: v_raw ∝ D v, with u scaled alike.
    direction = fields["direction"] / factors
    norm = np.linalg.norm(direction, axis=-1, keepdims=True)
    direction, multipliers = direction / norm, fields["multipliers"] / norm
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
    check_grasp(grasp)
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
