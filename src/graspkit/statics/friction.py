r"""The least friction coefficient that makes a grasp force closure (docs/conventions.md §6).

:func:`min_friction` brackets the least μ by closure decisions with exact cones, grasp by grasp:
Dinkelbach and secant steps on the closure margin ``d*(μ)``, then bisection.
Every answer rests on closure decisions with checked certificates: the value is bracketed by a
coefficient at which non-closure is proven and one at which closure is proven, and a decision that
is ``INCONCLUSIVE`` at a bracket end gives NaN, never a guess. Whether *some* coefficient closes
the grasp is decided first and exactly, on the grasp with unbounded tangential friction
(:func:`infinite_friction_grasp`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from graspkit._solvers.conic import ReusedSolver
from graspkit.errors import InputError
from graspkit.statics._closure_conic import (
    ClosureBasis,
    ClosureDecision,
    ClosureStatus,
    accept,
    closure_basis,
    closure_program,
    obstructed,
)
from graspkit.statics._formulation import ConeLayout, cone_layout, normalised_grasp_map
from graspkit.statics._results import batch_value, value_range
from graspkit.statics.closure import ClosureResult, closure_result, force_closure
from graspkit.statics.contact import ContactModel, Frictionless
from graspkit.statics.grasp import Grasp, check_grasp, frames_from_normals
from graspkit.tolerances import FRICTION_TOL, MARGIN_TOL
from graspkit.validation import check_positive

__all__ = ["MAX_DOUBLINGS", "FrictionResult", "infinite_friction_grasp", "min_friction"]

MAX_DOUBLINGS = 64
"""How often the trial upper coefficient may double before the search gives up (NaN): closure is
already proven for some finite μ when the search starts, so only a solver that keeps failing to
prove it can exhaust this."""

DESCENT_STEPS = 40
"""Most trials per grasp of the secant search (:func:`_narrow`); what is left after these is
bisected (:func:`_bisect`)."""

DESCENT_MARGIN = MARGIN_TOL * (1.0 + 1e-3)
"""The margin τ the secant search aims at (:func:`_narrow`): above MARGIN_TOL by ``10⁻¹⁰``, about
the solver's error on ``d*`` (SOLVER_TOL), so a trial aimed there is closure yet lies within
about ``10⁻¹⁰ / (∂d*/∂μ)`` of the least μ at which closure is proven."""

SEARCH_CHUNK = 256
"""Grasps searched together: bounds the conic solvers kept alive between trials."""


@dataclass(frozen=True, eq=False, repr=False)
class FrictionResult:
    """The least friction coefficient with its bracket and certificates (batch-shaped fields).

    Attributes
    ----------
    value : float or ndarray
        The least μ (``= upper``); ``inf`` where no μ closes the grasp, NaN where a closure
        decision at a bracket end was inconclusive.
    lower : float or ndarray
        A μ at which non-closure is proven (``inf`` where it is proven for every μ, by the
        infinite-friction grasp); NaN where none was needed (closure already at μ = 0) or the
        search stopped undecided before one was found.
    upper : float or ndarray
        A μ at which closure is proven; ``inf`` where no μ closes, NaN where none was proven.
        Where ``value`` is finite, ``upper − lower ≤ tol · max(1, value)`` (``lower`` NaN only
        when ``value = 0``).
    lower_certificate : ClosureResult, ndarray of ClosureResult, or None
        The single-grasp ``NOT_CLOSURE`` result at ``lower`` (for ``lower = inf``: of the
        infinite-friction grasp); ``verify()`` re-checks it. ``None`` where ``lower`` is NaN.
    upper_certificate : ClosureResult, ndarray of ClosureResult, or None
        The single-grasp ``CLOSURE`` result at ``upper``; ``None`` where ``upper`` is not finite.

    """

    value: Any
    lower: Any
    upper: Any
    lower_certificate: Any
    upper_certificate: Any

    def __repr__(self) -> str:
        if np.ndim(self.value) == 0:
            return (
                f"FrictionResult(min mu {float(self.value):.6g}, "
                f"bracket [{float(self.lower):.6g}, {float(self.upper):.6g}])"
            )
        values = np.asarray(self.value)
        return f"FrictionResult(batch shape {values.shape}: min mu {value_range(values)})"


def infinite_friction_grasp(grasp: Grasp) -> tuple[Grasp, NDArray[np.intp]]:
    r"""The grasp with unbounded tangential friction ("μ = ∞"), as a grasp of bounded models.

    The limit of the cones ``FC_i(μ)`` as μ → ∞ is ``{x_n ≥ 0, x_t free}`` (soft fingers keep
    ``|x₄| ≤ γ x_n``; docs/conventions.md §4). A free tangential force along a unit tangent
    ``t`` is the difference of two frictionless pushes with normals ``+t`` and ``−t`` at the same
    point, so each frictional contact becomes: its model at μ = 0 (the normal force, and the
    torsion for soft fingers) plus frictionless contacts with normals ``±x, ±y`` of its frame
    (``±t`` in the plane). An internal force strictly inside these cones, ``λ_± > 0``, maps to
    ``x_t = λ₊ − λ₋`` with ``x_n > 0``, the interior of the limit cone, and back
    (``λ_± = max(±x_t, 0) + s`` with ``s > 0``); the ranges of the grasp maps are equal. So this
    grasp is force closure (§6) exactly when the limit cones are.

    Parameters
    ----------
    grasp : Grasp
        Single or batched, 3-D or planar.

    Returns
    -------
    Grasp
        The expanded grasp, same batch shape.
    ndarray of intp, shape (k, 1 + 2 t)
        Per original contact, the indices in the expanded grasp of its base contact and of its
        tangential pushes ``(+x, −x, +y, −y)`` (``t`` = 2 in 3-D, 1 in the plane); −1 for
        frictionless contacts, which have none.

    """
    planar = grasp.planar
    tangents = 1 if planar else 2
    positions, rotations = grasp.positions, grasp.rotations
    bases = [model.with_mu(0.0) for model in grasp.models]
    extra_positions, extra_normals = [], []
    groups = np.full((grasp.num_contacts, 1 + 2 * tangents), -1, dtype=np.intp)
    groups[:, 0] = np.arange(grasp.num_contacts)
    for index, model in enumerate(grasp.models):
        if not model.frictional:
            continue
        slot = 1
        for axis in range(tangents):
            for sign in (1.0, -1.0):
                groups[index, slot] = grasp.num_contacts + len(extra_positions)
                extra_positions.append(positions[..., index, :])
                extra_normals.append(sign * rotations[..., index, :, axis])
                slot += 1
    if not extra_positions:
        return grasp, groups
    new_positions = np.concatenate([positions, np.stack(extra_positions, axis=-2)], axis=-2)
    frames = frames_from_normals(np.stack(extra_normals, axis=-2))
    new_rotations = np.concatenate([rotations, frames], axis=-3)
    models = [*bases, *[Frictionless()] * len(extra_positions)]
    return Grasp(new_positions, new_rotations, models, grasp.center), groups


def _finite_forces(
    infinite: Grasp, groups: NDArray[np.intp], forces: NDArray[np.float64], grasp: Grasp
) -> NDArray[np.float64]:
    """Forces of the infinite grasp's internal force, as forces of the original ``grasp``.

    Each contact keeps its own components; its tangential ones are ``x_t = λ₊ − λ₋`` of its
    opposed pushes (:func:`infinite_friction_grasp`). ``G x`` is the same wrench, 0.
    """
    normal = infinite.normal_components
    tangents = 1 if grasp.planar else 2
    result = np.array(forces[..., : grasp.offsets[-1]])
    for row, start in zip(groups, grasp.offsets[:-1], strict=True):
        if row[1] >= 0:
            pushes = forces[..., normal[row[1:]]]
            result[..., start : start + tangents] = pushes[..., 0::2] - pushes[..., 1::2]
    return result


def _certified_mu(grasp: Grasp, forces: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per grasp, the least μ whose cones hold forces ``x`` from :func:`_finite_forces`.

    The largest :meth:`~graspkit.statics.contact.ContactModel.least_closing_mu` (margin 0)
    over the contacts; above it the same internal force lies strictly inside every cone of
    ``grasp``.
    """
    ratio = np.zeros(forces.shape[:-1])
    for model, start, end in zip(grasp.models, grasp.offsets[:-1], grasp.offsets[1:], strict=True):
        ratio = np.maximum(ratio, model.least_closing_mu(forces[..., start:end], grasp.planar))
    return ratio


class _ConeValues:
    """The cone rows of the closure program at μ > 0, as Clarabel's matrix rows ``−M_cones(μ)``.

    They do not depend on the grasp's geometry, only on its models, and for every model the
    entries are constants or ``c·μ`` (docs/conventions.md §4), so ``−M(μ) = K₀ + μ K₁`` with
    ``K₁ = −M(2) + M(1)`` and ``K₀ = −M(1) − K₁``: exact in floating point for such entries,
    and checked at μ = 3. Where the check fails, the rows are built at each μ instead.
    """

    def __init__(self, template: Grasp) -> None:
        self.template = template
        one, two = self.build(1.0), self.build(2.0)
        self.slope = two - one
        self.base = one - self.slope
        self.affine = np.array_equal(self.base + 3.0 * self.slope, self.build(3.0))

    def build(self, mu: float) -> NDArray[np.float64]:
        """The rows at ``mu`` from the cone layout, as :func:`closure_program` adds them."""
        layout = _layout_at(self.template, mu)
        no_map = np.zeros((self.template.wrench_dim, layout.num_vars))
        matrix, _, _ = closure_program(layout, no_map)[0].data()
        return matrix[self.template.wrench_dim + 1 :]

    def __call__(self, mu: float) -> NDArray[np.float64]:
        return self.base + mu * self.slope if self.affine else self.build(mu)


class _Trials:
    """Closure decisions of one grasp at coefficients μ > 0, one conic solver kept for all.

    Each decision is :func:`~graspkit.statics.closure.force_closure`'s for the grasp at μ
    (the same program, :func:`closure_program`, and the same checks, :func:`accept`), but G,
    its rank and the normalisation obstruction (:func:`closure_basis`), which do not depend
    on μ > 0, are computed once; the program is built once and only its cone rows change
    with μ (:class:`_ConeValues`); the solver is updated rather than set up again
    (:class:`ReusedSolver`); and the cone layout at μ is built only for the checks that need
    it.
    """

    def __init__(self, cones: _ConeValues, grasp_map: NDArray[np.float64]) -> None:
        self.cones = cones
        self.grasp_map = grasp_map
        self.solver = ReusedSolver()
        self.basis: ClosureBasis | None = None
        self.program: tuple | None = None

    def decide(self, mu: float) -> ClosureDecision:
        """The closure decision of the grasp at ``mu > 0``."""

        def layout_at() -> ConeLayout:
            return _layout_at(self.cones.template, mu)

        if self.basis is None:
            self.basis = closure_basis(layout_at(), self.grasp_map)
        if self.basis.obstruction is not None:
            return obstructed(layout_at(), self.basis)
        if self.program is None:
            program, objective = closure_program(layout_at(), self.grasp_map)
            fixed = program.data()[0][: self.grasp_map.shape[0] + 1]
            self.program = program, objective, fixed
        program, objective, fixed = self.program
        values = np.vstack([fixed, self.cones(mu)])
        solution = self.solver.solve(program, objective, values)
        return accept(layout_at, self.grasp_map, self.basis, solution)


@dataclass(frozen=True)
class _Trial:
    """A decision of :class:`_Trials` at ``mu``, kept as the certificate of a bracket end."""

    mu: float
    outcome: ClosureDecision


_Ref = tuple[ClosureResult, int] | _Trial | None


class _Search:
    """Brackets of a flat batch ``(n,)`` of grasps and the closure results that prove them.

    ``lower`` (−inf until proven) and ``upper`` (inf until proven) are the largest μ with proven
    non-closure and the least with proven closure, ``upper_force`` the internal force proving
    ``upper``; ``lower_margin`` is ``d*`` at ``lower``, ``uppers`` and ``upper_margins`` the
    last three proven upper ends and their ``d*`` (newest first, NaN before); ``undecided_low``
    and ``undecided_high`` are the least and largest μ seen inconclusive in between (inf and
    −inf when none).
    """

    def __init__(self, grasp: Grasp) -> None:
        self.grasp = grasp
        self.count = grasp.batch_shape[0]
        self.maps, self.scale = normalised_grasp_map(grasp)
        self.value = np.full(self.count, np.nan)
        self.lower = np.full(self.count, -np.inf)
        self.upper = np.full(self.count, np.inf)
        self.upper_force = np.full((self.count, grasp.offsets[-1]), np.nan)
        self.lower_margin = np.full(self.count, np.nan)
        self.uppers = np.full((self.count, 3), np.nan)
        self.upper_margins = np.full((self.count, 3), np.nan)
        self.undecided_low = np.full(self.count, np.inf)
        self.undecided_high = np.full(self.count, -np.inf)
        self.lower_ref: list[_Ref] = [None] * self.count
        self.upper_ref: list[_Ref] = [None] * self.count
        self.trials: dict[int, _Trials] = {}
        self.cones = _ConeValues(grasp)

    def decide_together(self, rows: NDArray[np.intp], mu: float) -> NDArray[np.object_]:
        """Closure status of grasps ``rows`` at one coefficient, by one batched force_closure."""
        result = force_closure(self.grasp[rows].with_models(_models_at(self.grasp, mu)), "exact")
        status = np.asarray(result.status, dtype=object).reshape(-1)
        for local, row in enumerate(rows):
            ref = (result, local)
            self._record(
                row, mu, status[local], ref, result.margin[local], result.internal_force[local]
            )
        return status

    def decide(self, rows: NDArray[np.intp], mus: NDArray[np.float64]) -> NDArray[np.object_]:
        """Closure status of grasps ``rows`` at coefficients ``mus > 0``, brackets updated."""
        status = np.empty(rows.size, dtype=object)
        for slot, (row, mu) in enumerate(zip(rows.tolist(), mus.tolist(), strict=True)):
            if row not in self.trials:
                self.trials[row] = _Trials(self.cones, self.maps[row])
            outcome = self.trials[row].decide(mu)
            status[slot] = outcome.status
            trial = _Trial(mu, outcome)
            self._record(row, mu, outcome.status, trial, outcome.margin, outcome.variables)
        return status

    def release(self, rows: NDArray[np.intp]) -> None:
        """Drop the solvers of ``rows``, whose search is over."""
        for row in rows.tolist():
            self.trials.pop(row, None)

    def _record(
        self,
        row: int,
        mu: float,
        outcome: ClosureStatus,
        ref: _Ref,
        margin: float,
        force: NDArray[np.float64],
    ) -> None:
        """Move the bracket of ``row`` by the decision ``outcome`` at ``mu`` (margin ``d*``).

        A closure at or below the proven lower end, or a non-closure at or above the proven
        upper end, contradicts monotonicity: the solver's margins are not monotone within
        about its tolerance, and a non-closure is proven only up to VERIFY_TOL. Such a μ is
        no bracket end; it counts as undecided, like an inconclusive one.
        """
        contradicts = (outcome == ClosureStatus.CLOSURE and mu <= self.lower[row]) or (
            outcome == ClosureStatus.NOT_CLOSURE and mu >= self.upper[row]
        )
        if contradicts:
            outcome = ClosureStatus.INCONCLUSIVE
        if outcome == ClosureStatus.CLOSURE and mu < self.upper[row]:
            self.uppers[row] = mu, *self.uppers[row, :2]
            self.upper_margins[row] = margin, *self.upper_margins[row, :2]
            self.upper[row], self.upper_ref[row], self.upper_force[row] = mu, ref, force
        elif outcome == ClosureStatus.NOT_CLOSURE and mu > self.lower[row]:
            self.lower[row], self.lower_ref[row], self.lower_margin[row] = mu, ref, margin
        elif outcome == ClosureStatus.INCONCLUSIVE:
            self.undecided_low[row] = min(self.undecided_low[row], mu)
            self.undecided_high[row] = max(self.undecided_high[row], mu)

    def certificate(self, row: int, ref: _Ref) -> ClosureResult | None:
        """The single-grasp ClosureResult of bracket end ``ref`` of grasp ``row``."""
        if ref is None:
            return None
        if isinstance(ref, _Trial):
            grasp = self.grasp[row].with_models(_models_at(self.grasp, ref.mu))
            layout = _layout_at(grasp, ref.mu)
            got = ref.outcome
            status, solver = (np.array(f, dtype=object) for f in (got.status, got.solver_status))
            answers = {"status": status, "solver": solver, "rank": np.asarray(got.rank)}
            answers |= {"margins": np.asarray(got.margin), "variables": got.variables}
            return closure_result(grasp, layout, self.scale[row], **answers, wrench=got.wrench)
        return _single(ref)


def _models_at(grasp: Grasp, mu: float) -> tuple[ContactModel, ...]:
    """The models of ``grasp`` with friction coefficient ``mu``."""
    return tuple(model.with_mu(mu) for model in grasp.models)


def _layout_at(grasp: Grasp, mu: float) -> ConeLayout:
    """The exact-cone layout of ``grasp``'s models at friction coefficient ``mu``."""
    return cone_layout(grasp.with_models(_models_at(grasp, mu)), "exact", 8)


def _single(ref: tuple[ClosureResult, int]) -> ClosureResult:
    """The single-grasp ClosureResult at position ``local`` of a batched result."""
    result, local = ref

    def row(field: NDArray[np.float64] | None) -> NDArray[np.float64] | None:
        if field is None or np.all(np.isnan(field[local])):
            return None
        return np.array(field[local])

    return ClosureResult(
        status=result.status[local],
        rank=int(result.rank[local]),
        margin=float(result.margin[local]),
        internal_force=row(result.internal_force),
        separating_wrench=row(result.separating_wrench),
        weights=row(result.weights),
        solver_status=result.solver_status[local],
        cone=result.cone,
        edges=result.edges,
        grasp=result.grasp[local],
    )


def min_friction(
    grasp: Grasp, tol: float = FRICTION_TOL, return_details: bool = False
) -> float | NDArray[np.float64] | FrictionResult:
    r"""The least friction coefficient μ, shared by all contacts, that makes the grasp closure.

    Every contact keeps its model's kind: :class:`~graspkit.statics.contact.Frictionless` stays
    frictionless, ``HardFinger(μ)``, ``SoftFinger(μ, γ)`` and ``EllipticSoftFinger(μ, γ)`` keep
    their γ (docs/conventions.md §4). Closure is decided with exact cones (§6): the
    infinite-friction grasp and μ = 0 by :func:`~graspkit.statics.closure.force_closure`, every
    other trial by the same closure program and checks, grasp by grasp (:class:`_Trials`), with
    a checked certificate at every step.

    **Monotone in μ, so a bracket search is sound.** For μ < μ′ every cone ``FC_i(μ)`` lies inside
    ``FC_i(μ′)``, so an internal force strictly inside the cones at μ is strictly inside them
    at μ′, and the rank of G over the allowed components can only grow (μ = 0 drops the
    tangential columns, any μ > 0 keeps them). The closure program's margin ``d*(μ)`` is
    non-decreasing (its feasible set grows), so the computed decision ``d* > MARGIN_TOL`` is
    monotone as well, and the set of closing μ is an interval ``(μ*, ∞)``.

    **When no μ works** (``inf``), decided exactly rather than by a large trial μ: the limit
    μ → ∞ is the cone ``{x_n ≥ 0, x_t free}`` (soft fingers keep ``|x₄| ≤ γ x_n``). If some μ
    closes the grasp, its internal force is inside the limit cones and the rank is the same;
    conversely an internal force strictly inside the limit cones (``x_n > 0``) is strictly
    inside ``FC_i(μ)`` for every ``μ > max_i ‖x_{i,t}‖ / x_{i,n}``. So the grasp is closure for
    some μ exactly when the infinite-friction grasp (:func:`infinite_friction_grasp`, each
    tangential direction as two opposed frictionless pushes) is force closure: a linear
    conic decision by the same :func:`~graspkit.statics.closure.force_closure`. Its internal
    force gives the first trial upper bound, the least μ at which it keeps the margin
    :data:`DESCENT_MARGIN` (a Dinkelbach step, :func:`_least_closing_mu`); should that trial not
    be closure, ``2 max_i ‖x_{i,t}‖ / x_{i,n}``, doubled (at most :data:`MAX_DOUBLINGS` times)
    until closure is proven. E.g. two hard fingers in 3-D have rank 5 for every μ (no torque
    about the line between them): ``inf``.

    The search then narrows ``[lower, upper]`` until ``upper − lower ≤ tol · max(1, upper)``:
    Dinkelbach and secant steps on the margin ``d*(μ)`` from the proven upper end
    (:func:`_narrow`), then bisection (docs/conventions.md §6). The steps only choose the
    trials; the value is ``upper``, the least μ at which closure was proven. Closure is proven
    only where the margin exceeds ``MARGIN_TOL`` (normal forces summing to 1), so the value lies
    above the mathematical infimum μ* by about ``MARGIN_TOL / (∂d*/∂μ)``: for three hard
    fingers at 120° ``d* = μ/3`` and the value is ``3 · MARGIN_TOL``, not 0; for two soft
    fingers about ``2 · 10⁻⁷`` above ``tan α``. Just above μ* the decisions are
    ``INCONCLUSIVE`` (closure too weak to prove, non-closure false): such a μ is no bracket
    end, and the two proven ends are then narrowed separately up to that undecided band, each
    to within ``tol · max(1, upper)``; when the band is wider than that, so is
    ``upper − lower`` (``return_details`` shows it; about ``10⁻⁸``–``10⁻⁶``, so the default
    ``tol`` is met only where no band is met). The solver's margins are monotone only up to its
    accuracy: a closure proven below a proven non-closure (or a non-closure above a closure)
    counts as undecided too. NaN is reported where a decision that must be a bracket end is
    inconclusive: the infinite-friction grasp, μ = 0, or every trial upper bound.

    **GraspNet-1Billion's score** of a two-finger grasp is the least μ in
    ``(0.2, 0.4, …, 1.2)`` for which Nguyen's antipodal test passes: each inward normal lies
    within ``arctan μ`` of the line joining the contacts, i.e. ``μ ≥ tan max(α₁, α₂)``. Two hard
    fingers in 3-D are never force closure (rank 5, as above), so that score is about the
    friction-cone (antipodal) condition, not full closure. It equals the score read from
    ``min_friction`` of the same two contacts as **soft** fingers with any γ > 0 whose normals lie
    in one plane with the line (the torsions supply the missing torque about the axis, and
    ``min_friction = tan max(α₁, α₂)``), or of the **planar** grasp of two hard fingers in the
    plane of the normals: the score is the least grid μ ≥ ``min_friction`` (up to the offset of
    about ``2 · 10⁻⁷`` above, which matters only for an angle within that of a grid value, and
    provided γ is not so small that the torsion margin ``γ x_n`` is itself below
    ``MARGIN_TOL``). With normals out of that common plane the soft-finger value is lower, since
    the torsions then also balance a tilt of the squeezing force toward the normals.

    Parameters
    ----------
    grasp : Grasp
        Single or batched, 3-D or planar (docs/conventions.md §5).
    tol : float
        Relative width of the final bracket, ``> 0`` (default :data:`FRICTION_TOL`).
    return_details : bool
        Return a :class:`FrictionResult` with the bracket and its certificates.

    Returns
    -------
    float, ndarray or FrictionResult
        μ per grasp (a float for a single grasp, an array of the batch shape otherwise);
        ``inf`` where no μ closes the grasp, NaN where a decision was inconclusive.

    Raises
    ------
    InputError
        If ``tol`` is not a finite number ``> 0``, or ``grasp`` is not a Grasp.
    SolverError
        If the conic solver fails outright (see
        :func:`~graspkit.statics.closure.force_closure`).

    """
    check_grasp(grasp)
    tol = check_positive(tol, "tol")
    if not isinstance(grasp, Grasp):
        raise InputError(f"grasp must be a Grasp, got {type(grasp).__name__}")
    batch = grasp.batch_shape
    k, d = grasp.num_contacts, grasp.positions.shape[-1]
    flat = Grasp(
        grasp.positions.reshape(-1, k, d),
        grasp.rotations.reshape(-1, k, d, d),
        grasp.models,
        grasp.center.reshape(-1, d),
    )
    search = _Search(flat)

    # Is any μ enough? The infinite-friction grasp decides it exactly.
    infinite, groups = infinite_friction_grasp(search.grasp)
    limit = force_closure(infinite, cone="exact")
    limit_status = np.asarray(limit.status, dtype=object)
    for row in np.flatnonzero(limit_status == ClosureStatus.NOT_CLOSURE):
        search.value[row] = search.lower[row] = np.inf
        search.lower_ref[row] = (limit, int(row))
    closable = np.flatnonzero(limit_status == ClosureStatus.CLOSURE)
    forces = _finite_forces(infinite[closable], groups, limit.internal_force[closable], flat)
    certified = _certified_mu(flat, forces)
    forces /= forces[:, flat.normal_components].sum(axis=-1, keepdims=True)

    # μ = 0.
    zero = search.decide_together(closable, 0.0) if closable.size else closable
    search.value[closable[zero == ClosureStatus.CLOSURE]] = 0.0
    keep = zero == ClosureStatus.NOT_CLOSURE
    active, certified, forces = closable[keep], certified[keep], forces[keep]
    first = _least_closing_mu(flat, forces)
    doubled = np.where(certified > 0.0, 2.0 * certified, 1.0)
    first = np.where(np.isfinite(first) & (first > 0.0), first, doubled)
    # Grasp by grasp the searches are independent; chunks bound the solvers kept alive.
    for start in range(0, active.size, SEARCH_CHUNK):
        chunk = slice(start, start + SEARCH_CHUNK)
        _search(search, active[chunk], first[chunk], doubled[chunk], tol)
        search.release(active[chunk])
    return _finish(search, batch, return_details)


def _search(
    search: _Search,
    active: NDArray[np.intp],
    first: NDArray[np.float64],
    doubled: NDArray[np.float64],
    tol: float,
) -> None:
    """The least μ of grasps ``active``, not closure at μ = 0.

    A proven upper bound first: the trial ``first``, else ``doubled``, doubled again until
    closure is proven (an inconclusive trial is no bracket end, so the doubling goes on past
    it). Then :func:`_narrow`, and :func:`_bisect` for what it leaves.
    """
    outcome = search.decide(active, first)
    pending = outcome != ClosureStatus.CLOSURE
    _narrow(search, active[~pending], tol)
    _bisect(search, active[~pending], tol)
    active, trial = active[pending], doubled[pending]
    for _ in range(MAX_DOUBLINGS):
        if not active.size:
            break
        outcome = search.decide(active, trial)
        pending = outcome != ClosureStatus.CLOSURE
        bracketed = active[~pending]
        active, trial = active[pending], 2.0 * trial[pending]
        _narrow(search, bracketed, tol)
        _bisect(search, bracketed, tol)


def _narrow(search: _Search, active: NDArray[np.intp], tol: float) -> None:
    r"""Narrow the brackets of ``active`` by secant steps on ``d*(μ)`` from above.

    Every trial returns the margin ``d*(μ)`` of the closure program, non-decreasing in μ, and
    the least μ with proven closure is where ``d*`` crosses MARGIN_TOL. The next trial aims
    at ``d*(μ) = τ`` (:data:`DESCENT_MARGIN`, just above MARGIN_TOL) from the proven upper
    end (docs/conventions.md §6):

    * the Dinkelbach step :func:`_least_closing_mu` of the upper certificate: its internal
      force keeps the margin τ down to there, so the closure program has ``d* ≥ τ`` and the
      trial is closure;
    * with two proven upper ends, the secant through their margins, extrapolated down to τ,
      where it is lower: on the smooth piece of ``d*`` above the least μ it converges
      superlinearly;
    * the midpoint of the bracket where that falls at or below the proven lower end (the
      secant overshot: ``d*`` often bends sharply at the least μ).

    A trial is kept ``tol · max(1, upper)`` inside the bracket, so near an end it is the step
    that closes the bracket. Decisions only move the proven ends (:class:`_Search`), so the
    guarantees are those of bisection whatever the steps. A grasp leaves after
    :data:`DESCENT_STEPS` trials, or once one is inconclusive: :func:`_bisect` goes on from
    its bracket.
    """
    crawling = np.zeros(active.size, dtype=bool)
    for _ in range(DESCENT_STEPS):
        lower, upper = search.lower[active], search.upper[active]
        width = tol * np.maximum(1.0, upper)
        go = (upper - lower > width) & ~np.isfinite(search.undecided_high[active])
        active, lower, upper, width = active[go], lower[go], upper[go], width[go]
        if not active.size:
            return
        trial, falsi = _secant_trial(search, active, crawling[go])
        trial = np.clip(trial, lower + width, upper - width)
        trial = np.where(lower + width < upper - width, trial, 0.5 * (lower + upper))
        crawling = falsi & (search.decide(active, trial) == ClosureStatus.NOT_CLOSURE)


def _secant_trial(
    search: _Search, active: NDArray[np.intp], crawling: NDArray[np.bool_]
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The trials of :func:`_narrow` before they are kept inside the brackets.

    Also returns which are regula falsi steps: one is not taken again where the last one only
    moved the lower end.
    """
    lower, upper = search.lower[active], search.upper[active]
    low_margin, margin = search.lower_margin[active], search.upper_margins[active, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        secant = _interpolate(search.uppers[active], search.upper_margins[active])
        falsi = lower + (DESCENT_MARGIN - low_margin) * (upper - lower) / (margin - low_margin)
    step = _least_closing_mu(search.grasp, search.upper_force[active])
    above = np.where(np.isfinite(secant) & (secant < step), secant, step)
    usable = np.isfinite(above) & (above > lower)
    # Below the least μ, d* is often flat near 0, and regula falsi crawls up from the lower
    # end: then, and after a falsi step that only moved the lower end, a quarter of the bracket.
    informative = np.isfinite(falsi) & (low_margin < -MARGIN_TOL) & (falsi > lower) & ~crawling
    fallback = np.where(informative, falsi, lower + 0.25 * (upper - lower))
    return np.where(usable, above, fallback), ~usable & informative


def _interpolate(mus: NDArray[np.float64], margins: NDArray[np.float64]) -> NDArray[np.float64]:
    r"""μ at ``d* = τ`` by inverse interpolation through the last proven upper ends.

    Through three points ``(μ_j, d_j)`` the quadratic μ(d) (inverse quadratic interpolation,
    as in Brent's method), ``μ(τ) = Σ_j μ_j Π_{m≠j} (τ − d_m) / (d_j − d_m)``; through two the
    secant; NaN with fewer.
    """
    shift = DESCENT_MARGIN - margins
    secant = mus[:, 0] + shift[:, 0] * (mus[:, 1] - mus[:, 0]) / (margins[:, 1] - margins[:, 0])
    quadratic = np.zeros(mus.shape[0])
    for j in range(3):
        others = [m for m in range(3) if m != j]
        weight = np.prod([shift[:, m] / (margins[:, j] - margins[:, m]) for m in others], axis=0)
        quadratic += mus[:, j] * weight
    return np.where(np.isfinite(quadratic), quadratic, secant)


def _least_closing_mu(grasp: Grasp, forces: NDArray[np.float64]) -> NDArray[np.float64]:
    r"""Per row of ``forces``, the least μ at which they keep the margin τ in every cone.

    With τ = :data:`DESCENT_MARGIN`, the largest
    :meth:`~graspkit.statics.contact.ContactModel.least_closing_mu` over the contacts
    (docs/conventions.md §4). The constraints that do not involve μ are left out: the trial
    at this μ decides anyway.
    """
    least = np.zeros(forces.shape[0])
    for model, start, end in zip(grasp.models, grasp.offsets[:-1], grasp.offsets[1:], strict=True):
        need = model.least_closing_mu(forces[:, start:end], grasp.planar, DESCENT_MARGIN)
        least = np.maximum(least, need)
    return np.where(np.isnan(least), np.inf, least)


def _bisect(search: _Search, active: NDArray[np.intp], tol: float) -> None:
    """Narrow the proven brackets of ``active`` until they meet ``tol``.

    Without inconclusive answers this is plain bisection of ``[lower, upper]``. Once some μ in
    between is inconclusive, the two proven ends are narrowed separately: ``lower`` by bisecting
    ``[lower, undecided_low]`` and ``upper`` by bisecting ``[undecided_high, upper]``, each until
    it is within ``tol · max(1, upper)`` of the undecided band or of the other end.
    """
    while active.size:
        lower, upper = search.lower[active], search.upper[active]
        width = tol * np.maximum(1.0, upper)
        left_end = np.clip(search.undecided_low[active], lower, upper)
        right_start = np.clip(search.undecided_high[active], lower, upper)
        left = 0.5 * (lower + left_end)
        right = 0.5 * (right_start + upper)
        do_left = (left_end - lower > width) & (left > lower) & (left < left_end)
        do_right = (upper - right_start > width) & (right > right_start) & (right < upper)
        do_right &= ~(do_left & (right == left))
        done = active[~(do_left | do_right)]
        search.value[done] = search.upper[done]
        indices = np.concatenate([active[do_left], active[do_right]])
        if not indices.size:
            return
        search.decide(indices, np.concatenate([left[do_left], right[do_right]]))
        active = active[do_left | do_right]


def _finish(search: _Search, batch: tuple[int, ...], details: bool) -> Any:
    """Results in the batch shape (Python scalars for a single grasp)."""
    value = batch_value(search.value, batch)
    if not details:
        return value
    never = np.isposinf(search.value)
    lower = np.where(np.isfinite(search.lower) | never, search.lower, np.nan)
    upper = np.where(never, np.inf, np.where(np.isfinite(search.upper), search.upper, np.nan))

    def certificates(refs: list[_Ref]) -> Any:
        if not batch:
            return search.certificate(0, refs[0])
        array = np.empty(search.count, dtype=object)
        array[:] = [search.certificate(row, ref) for row, ref in enumerate(refs)]
        return array.reshape(batch)

    return FrictionResult(
        value=value,
        lower=batch_value(lower, batch),
        upper=batch_value(upper, batch),
        lower_certificate=certificates(search.lower_ref),
        upper_certificate=certificates(search.upper_ref),
    )
