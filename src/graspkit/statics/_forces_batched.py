"""Batched paths of :func:`~graspkit.statics.forces.contact_forces` (docs/conventions.md §4, §7).

Linearised cones: one unit-cost standard-form LP per objective for a whole batch, solved by the
batched dual simplex with Farkas certificates from its rays or from a homogenised LP
(:func:`linear_batched`). Exact cones: loads decided by the pyramids inscribed in and
circumscribed about the cones (:func:`exact_filtered`). Only answers that check out are kept;
the others are left to the per-grasp conic path (:mod:`._forces_conic`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from graspkit._solvers.dispatch import IPM_MIN_BATCH, solve_small_lps
from graspkit._solvers.simplex import solve_by_simplex
from graspkit._solvers.solution import BatchLPSolution
from graspkit.statics._batch import STATUSES, BatchAnswers, Column
from graspkit.statics._certificates import forces_hold, infeasibility_holds
from graspkit.statics._forces_common import ForceStatus, as_reported
from graspkit.statics._formulation import ConeLayout
from graspkit.statics.closure import FILTER_EDGES, _pyramids
from graspkit.tolerances import CERTIFICATE_COST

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


@dataclass(frozen=True)
class BatchedAnswers:
    """Answers the batched LPs settled (``status`` not None), over a flat batch ``(N, ...)``.

    ``variables`` are those of the caller's layout (generator weights λ for linearised cones,
    forces for exact ones), ``direction`` and ``multipliers`` the certificate ``(v, u)`` in the
    torque-normalised coordinates, ``solver`` the ``solver_status`` of each settled answer. The
    grasps left unsettled go to :func:`~graspkit.statics._forces_conic.solve_one`.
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


def _open_answers(count: int, n: int, p: int, k: int) -> BatchAnswers:
    """The accumulator of :class:`BatchedAnswers` for ``count`` loads, none settled yet."""
    return BatchAnswers(
        count,
        status=STATUSES,
        variables=Column((n,)),
        direction=Column((p,)),
        multipliers=Column((k,)),
        solver=STATUSES,
    )


def linear_batched(
    layout: ConeLayout,
    maps: NDArray[np.float64],
    loads: NDArray[np.float64],
    scales: NDArray[np.float64],
    objective: str | None,
    bound: float | None,
    settle_feasible: bool = True,
) -> BatchedAnswers:
    """A linearised program of every grasp at once, with Farkas certificates.

    The program of ``objective`` (``None`` and ``"min_normal_sum"``: ``min 1ᵀλ``;
    ``"min_max_normal"``; ``"max_margin"`` with normal-force bound ``bound``) in the unit-cost
    standard form of :func:`_standard_form` (docs/conventions.md §7; the form of
    :func:`solve_small_lps`). As in :func:`~graspkit.statics._forces_conic.solve_one` the LP
    sees the load divided by ``s = max(1, ‖w‖∞, bound)``; with no bound a zero load has the
    optimum ``z = 0``. Per chunk of :data:`BATCH_CHUNK` grasps:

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
    (degenerate, barely infeasible, not converged) are left to the per-grasp conic path. Values
    are not computed here: the caller evaluates the objective at the weights.

    Parameters
    ----------
    layout : ConeLayout
        Linearised cones of the grasp structure.
    maps : ndarray, shape (N, p, Σ m_i)
        Torque-normalised grasp maps.
    loads : ndarray, shape (N, p)
        Loads in the same normalised coordinates.
    scales : ndarray, shape (N, p)
        The torque factors of the normalisation (:func:`torque_factors`): certificates are
        checked as the result reports them (:func:`as_reported`).
    objective : {None, "min_normal_sum", "min_max_normal", "max_margin"}
        The program.
    bound : float or None
        The normal-force bound (``max_margin``; with ``objective=None``, feasibility under it).
    settle_feasible : bool
        Whether step 3 runs (not when only certificates are wanted).

    Returns
    -------
    BatchedAnswers
        Status (``FEASIBLE``, ``INFEASIBLE`` or None where not settled), generator weights λ
        where feasible and certificates ``(v, u)`` where infeasible (NaN elsewhere).

    """
    count, p = loads.shape
    n, k = layout.num_vars, layout.normal_rows.shape[0]
    form = _lp_form(objective, bound)
    proof_form = "sum" if bound is None else "bounded"
    answers = _open_answers(count, n, p, k)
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
        answers.settle(
            rows[found],
            status=ForceStatus.FEASIBLE,
            variables=variables[found],
            solver=BATCHED_SOLVER_STATUS,
        )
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
        found_v, found_u = as_reported(found_v, found_u, scales[rows])
        proof = (length[:, 0] > 0.0) & np.all(np.isfinite(vector), axis=-1)
        proof[proof] = infeasibility_holds(
            layout, maps[rows[proof]], loads[rows[proof]], found_v[proof], found_u[proof], bound
        )
        answers.settle(
            rows[proof],
            status=ForceStatus.INFEASIBLE,
            direction=found_v[proof],
            multipliers=found_u[proof],
            solver=BATCHED_INFEASIBLE_STATUS,
        )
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
        answers.settle(
            rows[~open_], status=ForceStatus.FEASIBLE, variables=0.0, solver=BATCHED_SOLVER_STATUS
        )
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
    return BatchedAnswers(**answers.columns)


def exact_filtered(
    layout: ConeLayout,
    maps: NDArray[np.float64],
    loads: NDArray[np.float64],
    scales: NDArray[np.float64],
    objective: str | None,
    bound: float | None,
) -> BatchedAnswers:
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
    between the pyramids) go to the per-grasp conic path. The arguments are those of
    :func:`linear_batched` (flat, torque-normalised); ``variables`` are exact-cone forces.
    """
    count, p = loads.shape
    answers = _open_answers(count, layout.num_vars, p, layout.normal_rows.shape[0])

    def settle_infeasible(batched: BatchedAnswers, rest: NDArray[np.intp], how: str) -> None:
        proven = batched.status == ForceStatus.INFEASIBLE
        rows = rest[proven]
        v, u = batched.direction[proven], batched.multipliers[proven]
        ok = infeasibility_holds(layout, maps[rows], loads[rows], v, u, bound)
        answers.settle(
            rows[ok], status=ForceStatus.INFEASIBLE, solver=how, direction=v[ok], multipliers=u[ok]
        )

    for edges in FILTER_EDGES:
        inner, outer = _pyramids(layout, edges)
        rest = answers.pending
        if not rest.size:
            break
        if objective is None:
            first = linear_batched(inner, maps[rest], loads[rest], scales[rest], None, None, False)
            found = first.status == ForceStatus.FEASIBLE
            rows = rest[found]
            candidate = first.variables[found] @ inner.to_forces.T
            ok = forces_hold(layout, maps[rows], loads[rows], candidate, None)
            answers.settle(
                rows[ok],
                status=ForceStatus.FEASIBLE,
                solver=f"{FILTER_STATUS_PREFIX}: feasible over inscribed pyramids ({edges} edges)",
                variables=candidate[ok],
            )
            how = f"{FILTER_STATUS_PREFIX}: infeasible over inscribed pyramids ({edges} edges)"
            settle_infeasible(first, rest, how)
            rest = answers.pending
            if not rest.size:
                break
        second = linear_batched(outer, maps[rest], loads[rest], scales[rest], None, bound, False)
        how = f"{FILTER_STATUS_PREFIX}: infeasible over circumscribed pyramids ({edges} edges)"
        settle_infeasible(second, rest, how)
    return BatchedAnswers(**answers.columns)
