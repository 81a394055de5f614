r"""Force closure, decided with proof (docs/conventions.md §6).

Force closure ⇔ ``rank G = p`` and some internal force lies strictly inside every cone. With
exact cones the program is the SOCP

.. math:: d^* = \max d \ \text{s.t.}\ G x = 0,\ \textstyle\sum_i x_{i,n} = 1,\
          \|x_{i,t}\| \le \mu_i x_{i,n} - d \ (\text{and } |x_{i,4}| \le \gamma_i x_{i,n} - d),

with linearised cones the LP ``max d s.t. Wλ = 0, Σλ = 1, λ ≥ d`` over the primitive wrenches.
Closure ⇔ rank = p and ``d* > 0``. The rank check is required: two antipodal hard fingers have
``d* > 0`` and rank 5.

Exact cones with ``margin="bound"`` decide most grasps of a batch by two batched LPs
(docs/conventions.md §4, §6): closure over pyramids *inscribed* in the exact cones proves exact
closure, and a separating wrench over pyramids *circumscribed* about them proves exact
non-closure; only the grasps neither settles go to the conic solver.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from graspkit._linalg import clearly_full_row_rank
from graspkit._solvers.dispatch import solve_small_lps
from graspkit.statics._certificates import (
    internal_force_holds,
    separating_wrench_holds,
)
from graspkit.statics._closure_conic import ClosureStatus, conic_decisions
from graspkit.statics._formulation import (
    ConeLayout,
    cone_layout,
    normalised_grasp_map,
)
from graspkit.statics._results import as_batch, none_if_absent, status_counts, value_range
from graspkit.statics._torque_scale import torque_factors
from graspkit.statics.grasp import Grasp, check_grasp
from graspkit.tolerances import MARGIN_TOL
from graspkit.validation import check_choice

BATCH_CHUNK = 8192
"""Grasps per chunk of the batched LP: bounds its memory (about 0.5 MB per 100 grasps)."""

FILTER_EDGES = (8, 48)
"""Edges of the inscribed and circumscribed pyramids of an exact-cone filter, one round each on
the grasps still undecided (the force filter of :mod:`graspkit.statics.forces`). The pyramids of
a round lie within a factor ``1/cos(π/k)`` in friction of each other (1.08 at 8 edges, 1.002 at
48), so only grasps whose critical friction lies in that band are left to the next round."""

CLOSURE_FILTER_EDGES = (6, 24)
"""The rounds of :func:`force_closure`'s filter (``margin="bound"``), as :data:`FILTER_EDGES`.
Measured on random sphere grasps (``benchmarks/bench_quality.py``): 6 edges settle about 93 %
in the cheapest LPs, 24 edges all but a few of the rest (the band ``1/cos(π/24)`` is 1.009),
and those few (0.1 %) go to the conic solver; (8,), (8, 48), (4, 24) and (6, 16, 64) were
slower."""

MARGINS = ("optimal", "bound")
"""What ``margin`` of an exact-cone :func:`force_closure` reports: ``d*`` or a certified bound."""


@dataclass(frozen=True, eq=False, repr=False)
class ClosureResult:
    """A force-closure answer with its certificate; fields have the grasp's batch shape.

    Attributes
    ----------
    status : ClosureStatus or ndarray of ClosureStatus
        The answer. Closure needs ``rank = p`` and ``d* > MARGIN_TOL``. A margin within
        ``±MARGIN_TOL`` counts as not closure only if the dual's separating wrench verifies;
        otherwise, and when the solver stopped short, the answer is ``INCONCLUSIVE``.
    rank : int or ndarray
        Rank of G over the components the cones allow (of ``W`` for linearised cones).
    margin : float or ndarray
        ``d*`` of the closure program (−inf when it is infeasible, NaN when the solver failed).
    internal_force : ndarray, shape (..., Σ m_i), or None
        Contact forces with ``G x = 0``, ``Σ x_n = 1``, strictly inside every cone; present
        whenever ``margin > 0`` (also when rank < p), NaN rows (``None`` alone) otherwise.
    separating_wrench : ndarray, shape (..., p), or None
        For grasps that are not force closure: a unit ``v`` with ``Gᵀv`` in the dual cones, so
        ``vᵀ G x ≥ 0`` for all admissible forces and the wrench ``−v`` cannot be produced (a
        left null vector of G when rank < p). NaN rows (``None`` alone) otherwise.
    weights : ndarray, shape (..., n_generators), or None
        Linearised cones only: generator weights λ with ``internal_force = S λ``.
    solver_status : str or ndarray of str
        Clarabel's own status of the closure program.

    """

    status: ClosureStatus | NDArray[np.object_]
    rank: int | NDArray[np.intp]
    margin: float | NDArray[np.float64]
    internal_force: NDArray[np.float64] | None
    separating_wrench: NDArray[np.float64] | None
    weights: NDArray[np.float64] | None
    solver_status: str | NDArray[np.object_]
    cone: str
    edges: int
    grasp: Grasp = field(repr=False)

    def __repr__(self) -> str:
        cones = "exact cones" if self.cone == "exact" else f"linearised cones, {self.edges} edges"
        p = self.grasp.wrench_dim
        if np.ndim(self.rank) == 0:
            return (
                f"ClosureResult({self.status.value}, rank {self.rank} of {p}, "
                f"margin {float(self.margin):.4g}, {cones})"
            )
        ranks = np.asarray(self.rank)
        low, high = int(ranks.min(initial=p)), int(ranks.max(initial=0))
        rank = f"rank {low}" if low == high else f"rank {low} to {high}"
        return (
            f"ClosureResult(batch shape {ranks.shape}: {status_counts(self.status)}; "
            f"{rank} of {p}; margin {value_range(self.margin)}; {cones})"
        )

    @property
    def is_closure(self) -> bool | NDArray[np.bool_]:
        """``True`` where the status is ``CLOSURE`` (inconclusive answers are ``False``)."""
        closure = np.asarray(self.status, dtype=object) == ClosureStatus.CLOSURE
        return bool(closure) if closure.ndim == 0 else closure

    def verify(self) -> bool | NDArray[np.bool_]:
        """Re-check each certificate against G recomputed from the grasp.

        Closure: the internal force, projected onto ker G, lies strictly inside the cones and
        G has rank p. Not closure: the separating wrench is a unit vector with ``Gᵀv`` in the
        dual cones (docs/conventions.md §6). Inconclusive answers carry no certificate and give
        ``False``.

        Returns
        -------
        bool or ndarray of bool
            Per grasp, whether the answer is proven.

        """
        layout = cone_layout(self.grasp, self.cone, self.edges)
        grasp_map, scale = normalised_grasp_map(self.grasp)
        batch = self.grasp.batch_shape
        p = self.grasp.wrench_dim
        status = np.asarray(self.status, dtype=object).reshape(batch)
        if self.cone == "linear":
            variables = as_batch(self.weights, batch, layout.num_vars)
        else:
            variables = as_batch(self.internal_force, batch, layout.num_vars)
        wrench = as_batch(self.separating_wrench, batch, p) * torque_factors(self.grasp, scale)
        wrench /= np.linalg.norm(wrench, axis=-1, keepdims=True)
        closure = internal_force_holds(layout, grasp_map, variables)
        separated = separating_wrench_holds(layout, grasp_map, wrench)
        ok = np.where(
            status == ClosureStatus.CLOSURE,
            closure,
            np.where(status == ClosureStatus.NOT_CLOSURE, separated, False),
        ).astype(bool)
        return bool(ok) if ok.ndim == 0 else ok


def force_closure(
    grasp: Grasp, cone: str = "exact", edges: int = 8, margin: str = "optimal"
) -> ClosureResult:
    r"""Decide force closure of ``grasp`` (a single grasp or a batch), with a certificate.

    Force closure ⇔ ``rank G = p`` and some internal force lies strictly inside every cone
    (docs/conventions.md §6): with exact cones the SOCP

    .. math:: d^* = \max d \ \text{s.t.}\ G x = 0,\ \textstyle\sum_i x_{i,n} = 1,\
              \|x_{i,t}\| \le \mu_i x_{i,n} - d,

    with linearised cones the LP ``max d s.t. Wλ = 0, Σλ = 1, λ ≥ d``; closure ⇔ rank = p and
    ``d* > MARGIN_TOL``. An answer is reported only with a certificate that checks out;
    otherwise it is ``INCONCLUSIVE``.

    Parameters
    ----------
    grasp : Grasp
        The grasp; a batch gives results of its batch shape.
    cone : {"exact", "linear"}
        Exact friction cones (SOCP) or inscribed pyramids with ``edges`` edges (LP).
    edges : int
        Edges of the linearised cones (ignored by exact cones; at least 3).
    margin : {"optimal", "bound"}
        Exact cones only (linearised cones always report their ``d*``). ``"optimal"``: one
        conic solve per grasp, ``margin`` is the optimum ``d*``. ``"bound"``: the batched
        filter of :func:`_exact_closure_filtered` decides most grasps by two LPs
        (docs/conventions.md §4, §6) and only the rest are solved by the conic solver; the
        decisions and their certificates are those ``"optimal"`` gives (same ``verify()``),
        but for a grasp the filter decides, ``margin`` is a certified *lower bound* on ``d*``
        when it is closure (the exact-cone margin of the reported internal force) and NaN when
        it is not closure (``d* ≤ 0`` is proven, its value not computed). Its
        ``solver_status`` says which grasps the filter decided.

    Returns
    -------
    ClosureResult
        Status, rank, margin ``d*`` and the certificate; ``verify()`` re-checks it.

    Raises
    ------
    InputError
        For an unknown ``cone`` or ``margin``, or invalid ``edges``.
    SolverError
        If the conic solver (Clarabel) or LAPACK fails outright; a solver that merely stops
        short gives ``INCONCLUSIVE`` instead.

    """
    check_grasp(grasp)
    layout = cone_layout(grasp, cone, edges)
    check_choice(margin, "margin", MARGINS)
    maps, scale = normalised_grasp_map(grasp)
    batch = grasp.batch_shape
    p = grasp.wrench_dim
    n = layout.num_vars
    status = np.empty(batch, dtype=object)
    solver = np.empty(batch, dtype=object)
    rank = np.zeros(batch, dtype=np.intp)
    margins = np.zeros(batch)
    variables = np.full((*batch, n), np.nan)
    wrench = np.full((*batch, p), np.nan)
    pending = np.ones(batch, dtype=bool)
    decided = None
    if cone == "linear":
        decided = _linear_closure_batched(layout, maps)
    elif margin == "bound":
        decided = _exact_closure_filtered(layout, maps)
    if decided is not None:
        settled = decided.settled
        pending = ~settled
        status[settled] = decided.status[settled]
        solver[settled] = decided.solver[settled]
        rank[settled] = p
        margins[settled] = decided.margin[settled]
        variables[settled] = decided.weights[settled]
        wrench[settled] = decided.wrench[settled]
    rows = np.flatnonzero(pending.reshape(-1))
    flat_maps = maps.reshape(-1, *maps.shape[-2:])
    if rows.size:
        decided = conic_decisions(layout, flat_maps[rows])
        # Flat views of the contiguous answer arrays, written in place.
        status.reshape(-1)[rows] = decided.status
        solver.reshape(-1)[rows] = decided.solver_status
        rank.reshape(-1)[rows], margins.reshape(-1)[rows] = decided.rank, decided.margin
        variables.reshape(-1, n)[rows] = decided.variables
        wrench.reshape(-1, p)[rows] = decided.wrench
    return closure_result(
        grasp,
        layout,
        scale,
        status=status,
        solver=solver,
        rank=rank,
        margins=margins,
        variables=variables,
        wrench=wrench,
    )


def closure_result(
    grasp: Grasp,
    layout: ConeLayout,
    scale: NDArray[np.float64],
    *,
    status: NDArray[np.object_],
    solver: NDArray[np.object_],
    rank: NDArray[np.intp],
    margins: NDArray[np.float64],
    variables: NDArray[np.float64],
    wrench: NDArray[np.float64],
) -> ClosureResult:
    """The :class:`ClosureResult` of per-grasp answers (arrays of ``grasp``'s batch shape).

    ``wrench`` is in the programs' torque-normalised coordinates and ``variables`` are the
    program variables; both go back to the result's raw coordinates here.
    """
    # Back to raw wrench coordinates: the program's G is D G with D = diag(1, 1/scale).
    wrench = wrench / torque_factors(grasp, scale)
    wrench /= np.linalg.norm(wrench, axis=-1, keepdims=True)
    forces = variables @ layout.to_forces.T
    linear = layout.cone == "linear"
    single = not grasp.batch_shape
    return ClosureResult(
        status=status.item() if single else status,
        rank=int(rank) if single else rank,
        margin=float(margins) if single else margins,
        internal_force=none_if_absent(forces, single),
        separating_wrench=none_if_absent(wrench, single),
        weights=none_if_absent(variables, single) if linear else None,
        solver_status=solver.item() if single else solver,
        cone=layout.cone,
        edges=layout.edges,
        grasp=grasp,
    )


@dataclass(frozen=True)
class _BatchedDecisions:
    """Closure answers the batched LP settled (``settled``); the others go to the conic solver."""

    settled: NDArray[np.bool_]
    status: NDArray[np.object_]
    margin: NDArray[np.float64]
    weights: NDArray[np.float64]
    wrench: NDArray[np.float64]
    solver: NDArray[np.object_]


def _linear_closure_batched(
    layout: ConeLayout, maps: NDArray[np.float64], clear: NDArray[np.bool_] | None = None
) -> _BatchedDecisions:
    """Solve the linearised closure LP of every grasp at once (:func:`solve_small_lps`).

    With ``s = λ − d 1`` the LP ``max d s.t. Wλ = 0, Σλ = 1, λ ≥ d`` becomes the standard form
    ``min 1ᵀs s.t. (W − w̄ 1ᵀ) s = −w̄, s ≥ 0`` with ``w̄ = W 1 / n`` and
    ``d* = (1 − 1ᵀs*) / n``. Its dual ``y`` gives the separating wrench ``v = −y``:
    ``w_j·v ≥ −n d* ≥ 0`` when ``d* ≤ 0``. Closure also needs rank W = p, settled here only
    where it is clear (:func:`clearly_full_row_rank`), unless the caller passes ``clear``
    (per grasp of the flat batch: the rank it needs is clearly p; the exact-cone filter's, of
    G, checked again with each certificate).

    Settled are the grasps of clearly full rank whose LP converged with ``d* > MARGIN_TOL``,
    or with ``d* ≤ MARGIN_TOL`` and a separating wrench that passes the check; the others
    (their rank unclear, the LP unconverged, or borderline) are left to the conic solver.
    """
    batch = maps.shape[:-2]
    flat_maps = maps.reshape(-1, *maps.shape[-2:])
    count, n = flat_maps.shape[0], layout.num_vars
    settled = np.zeros(count, dtype=bool)
    status = np.empty(count, dtype=object)
    margin = np.full(count, np.nan)
    weights = np.full((count, n), np.nan)
    wrench = np.full((count, flat_maps.shape[1]), np.nan)

    def solve_chunk(chunk: slice) -> None:
        grasp_maps = flat_maps[chunk]
        # One GEMM over the stacked rows (a stacked matmul loops over the small matrices).
        rows_of_maps = grasp_maps.reshape(-1, grasp_maps.shape[-1]) @ layout.to_forces
        wrenches = rows_of_maps.reshape(*grasp_maps.shape[:-1], -1)
        mean = wrenches.mean(axis=-1)
        solution = solve_small_lps(wrenches - mean[..., None], -mean, np.ones(wrenches.shape[::2]))
        d_star = (1.0 - solution.objective) / n
        # Closure needs rank W = p too (the LP alone accepts two antipodal hard fingers), and
        # the rank reported for a separated grasp is p: both only where it is clear.
        full = clearly_full_row_rank(wrenches) if clear is None else clear[chunk]
        settles = solution.converged & full
        closure = settles & (d_star > MARGIN_TOL)
        length = np.linalg.norm(solution.y, axis=-1, keepdims=True)
        direction = -solution.y / np.where(length > 0.0, length, 1.0)
        separated = settles & (d_star < -MARGIN_TOL)
        # Within the band |d*| ≤ MARGIN_TOL the dual vector must pass the check (as in accept).
        band = settles & ~closure & ~separated & (d_star <= MARGIN_TOL)
        band[band] = separating_wrench_holds(layout, flat_maps[chunk][band], direction[band])
        separated |= band
        rows = np.arange(count)[chunk]
        settled[rows] = closure | separated
        status[rows[closure]] = ClosureStatus.CLOSURE
        status[rows[separated]] = ClosureStatus.NOT_CLOSURE
        margin[rows] = d_star
        weights[rows[closure]] = solution.x[closure] + d_star[closure, None]
        wrench[rows[separated]] = direction[separated]

    # One chunk after another: the LP's many small NumPy operations hold the GIL, so threads
    # do not help (measured), and worker processes cost more in transfers than they save.
    for start in range(0, count, BATCH_CHUNK):
        solve_chunk(slice(start, min(start + BATCH_CHUNK, count)))
    return _BatchedDecisions(
        settled=settled.reshape(batch),
        status=status.reshape(batch),
        margin=margin.reshape(batch),
        weights=weights.reshape(*batch, n),
        wrench=wrench.reshape(*batch, -1),
        solver=np.full(batch, "batched LP: solved", dtype=object),
    )


def _exact_closure_filtered(layout: ConeLayout, maps: NDArray[np.float64]) -> _BatchedDecisions:
    r"""Decide exact-cone closure by inscribed and circumscribed pyramids, batched (§4, §6).

    Every answer here needs ``rank G = p``; grasps where it is not clear
    (:func:`clearly_full_row_rank`, once for the batch) are left to the conic path, which
    computes the rank (and a left null vector) itself. In rounds over ``k`` in
    :data:`CLOSURE_FILTER_EDGES`, with ``I ⊂ FC ⊂ C`` per contact (:func:`_pyramids`), on the
    grasps no earlier round settled:

    * *Inscribed closure.* The LP over ``I`` (:func:`_linear_closure_batched`) gives weights
      ``λ ≥ d > 0`` with ``G S λ = 0`` and ``Σλ = 1``. The forces ``x = S λ`` have
      ``G x = 0``, ``Σ x_n = 1`` and lie strictly inside ``I ⊂ FC``: exact closure, with
      ``x`` as the exact certificate. Its exact-cone margin ``m(x) ≤ d*`` is reported, a
      certified lower bound. The grasp is settled only when
      ``m(x) > MARGIN_TOL``, so that the conic program (``d* ≥ m(x)``) answers closure too,
      and ``x`` passes the exact check (:func:`internal_force_holds`, what ``verify()``
      applies).
    * *Separation.* A unit ``v`` from the dual of either LP with ``Gᵀv`` in the dual cones of
      the exact cones settles the grasp as not closure (the certificate of an exact-cone
      result). Over ``C`` this holds by construction: ``FC ⊂ C`` gives ``C* ⊂ FC*``. Over
      ``I`` it often holds too when the grasp is far from closure (all ``vᵀ G s_j`` clearly
      positive), which spares most grasps the second LP. The acceptance test is the one
      the conic path and ``verify()`` apply (:func:`separating_wrench_holds`). The margin is
      NaN: ``d* ≤ 0`` is proven, its value is not computed.

    Decisions agree with the conic path: a closure settled here has ``d* > MARGIN_TOL``; a
    separation settled here is a checked certificate that ``d* ≤ 0``, which the conic path
    reports as not closure too, except where ``d*`` lies within ``±MARGIN_TOL`` and the conic
    solver's own dual vector fails the check (it then says inconclusive, and this filter gives
    the proven answer). Nothing is decided without a certificate that passes its check.
    Everything else (rank-deficient grasps, unconverged LPs, grasps whose critical friction
    lies between the two pyramids) is left unsettled for the conic solver. ``weights`` holds the
    exact-cone forces, ``maps`` the torque-normalised grasp maps.
    """
    batch = maps.shape[:-2]
    flat_maps = maps.reshape(-1, *maps.shape[-2:])
    count, p = flat_maps.shape[0], flat_maps.shape[1]
    settled = np.zeros(count, dtype=bool)
    status = np.empty(count, dtype=object)
    solver = np.empty(count, dtype=object)
    margin = np.full(count, np.nan)
    forces = np.full((count, layout.num_vars), np.nan)
    wrench = np.full((count, p), np.nan)

    clear = clearly_full_row_rank(flat_maps[..., layout.free])

    def separate(decided: _BatchedDecisions, rows: NDArray[np.intp], how: str) -> None:
        """Settle ``rows`` whose LP wrench separates for the exact cones."""
        found = decided.settled & (decided.status == ClosureStatus.NOT_CLOSURE)
        rows, direction = rows[found], decided.wrench[found]
        proven = separating_wrench_holds(layout, flat_maps[rows], direction)
        rows = rows[proven]
        settled[rows] = True
        status[rows] = ClosureStatus.NOT_CLOSURE
        solver[rows] = how
        wrench[rows] = direction[proven]

    for edges in CLOSURE_FILTER_EDGES:
        inner, outer = _pyramids(layout, edges)
        rest = np.flatnonzero(~settled & clear)
        if not rest.size:
            break
        first = _linear_closure_batched(inner, flat_maps[rest], clear[rest])
        found = first.settled & (first.status == ClosureStatus.CLOSURE)
        rows = rest[found]
        candidate = first.weights[found] @ inner.to_forces.T
        exact_margin = layout.rows.margin(candidate)
        keep = exact_margin > MARGIN_TOL
        # The rows are clear (rank G = p proven above, G S = G for exact cones): no rank test.
        keep[keep] = internal_force_holds(
            layout, flat_maps[rows[keep]], candidate[keep], full_rank=np.ones(keep.sum(), bool)
        )
        rows, candidate, exact_margin = rows[keep], candidate[keep], exact_margin[keep]
        settled[rows] = True
        status[rows] = ClosureStatus.CLOSURE
        solver[rows] = f"batched LP filter: closure over inscribed pyramids ({edges} edges)"
        margin[rows] = exact_margin
        forces[rows] = candidate
        # Far from closure, the inscribed LP's wrench often separates for the exact cones too.
        separate(
            first, rest, f"batched LP filter: separated over inscribed pyramids ({edges} edges)"
        )
        rest = np.flatnonzero(~settled & clear)
        if rest.size:
            second = _linear_closure_batched(outer, flat_maps[rest], clear[rest])
            how = f"batched LP filter: separated over circumscribed pyramids ({edges} edges)"
            separate(second, rest, how)
    return _BatchedDecisions(
        settled=settled.reshape(batch),
        status=status.reshape(batch),
        margin=margin.reshape(batch),
        weights=forces.reshape(*batch, -1),
        wrench=wrench.reshape(*batch, p),
        solver=solver.reshape(batch),
    )


def _pyramids(layout: ConeLayout, edges: int) -> tuple[ConeLayout, ConeLayout]:
    r"""Linearised layouts of the pyramids inscribed in and circumscribed about the exact cones.

    With ``k = edges`` (docs/conventions.md §4):

    * hard and soft fingers: the inscribed pyramid has its k edges at radius μ (the
      ``cone="linear"`` generators), the circumscribed one at ``μ / cos(π/k)``, whose facets
      touch the round cone (a regular k-gon of circumradius ``R`` has inradius
      ``R cos(π/k)``). The soft finger's torsion bound ``|x₄| ≤ γ x₃`` is linear and kept as
      it is (the generators ``±γ``), so the product of the pyramid and the interval is
      inscribed in, resp. circumscribed about, the soft-finger cone;
    * elliptic soft fingers: ``‖(x₁/μ, x₂/μ, x₄/γ)‖ ≤ x₃`` is the unit ball in the coordinates
      ``u = (x₁/μ, x₂/μ, x₄/γ)`` at unit normal force. The ``cone="linear"`` generators are
      points on that sphere, so their hull is inscribed; divided by the inradius ``r`` of the
      hull of those unit vectors (the least distance of its facets
      from the centre), every facet lies at distance ≥ 1 and the scaled hull contains the
      ball: circumscribed;
    * frictionless contacts and planar hard fingers: their generators are exact; both
      pyramids are the cone itself.

    Both layouts share the generator count and normal rows of the ``cone="linear"`` layout.
    """
    grasp = layout.grasp
    inner = cone_layout(grasp, "linear", edges)
    factors = np.concatenate([model.pyramid_scale(edges, grasp.planar) for model in grasp.models])
    outer = ConeLayout(
        grasp,
        "linear",
        edges,
        factors[:, None] * inner.to_forces,
        inner.normal_rows,
        inner.rows,
    )
    return inner, outer
