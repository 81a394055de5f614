r"""The least friction coefficient that makes a grasp force closure (docs/conventions.md §6).

:func:`min_friction` bisects on :func:`~graspkit.statics.closure.force_closure` with exact cones.
Every answer rests on closure decisions with checked certificates: the value is bracketed by a
coefficient at which non-closure is proven and one at which closure is proven, and a decision that
is ``INCONCLUSIVE`` at a bracket end gives NaN, never a guess. Whether *some* coefficient closes
the grasp is decided first and exactly, on the grasp with unbounded tangential friction
(:func:`infinite_friction_grasp`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.statics._results import batch_value, value_range
from graspkit.statics.closure import ClosureResult, ClosureStatus, force_closure
from graspkit.statics.contact import (
    ContactModel,
    EllipticSoftFinger,
    Frictionless,
    HardFinger,
    SoftFinger,
)
from graspkit.statics.grasp import Grasp, frames_from_normals
from graspkit.tolerances import FRICTION_TOL
from graspkit.validation import check_positive

__all__ = ["MAX_DOUBLINGS", "FrictionResult", "infinite_friction_grasp", "min_friction"]

MAX_DOUBLINGS = 64
"""How often the trial upper coefficient may double before the search gives up (NaN): closure is
already proven for some finite μ when the search starts, so only a solver that keeps failing to
prove it can exhaust this."""

_Ref = tuple[ClosureResult, int] | None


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


def _with_mu(model: ContactModel, mu: float) -> ContactModel:
    """``model`` with friction coefficient ``mu``; its kind and its γ are kept."""
    if isinstance(model, Frictionless):
        return model
    if isinstance(model, (HardFinger, SoftFinger, EllipticSoftFinger)):
        return replace(model, mu=mu)
    raise InputError(f"models: min_friction does not know how to vary the friction of {model!r}")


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
    bases = [_with_mu(model, 0.0) for model in grasp.models]
    extra_positions, extra_normals = [], []
    groups = np.full((grasp.num_contacts, 1 + 2 * tangents), -1, dtype=np.intp)
    groups[:, 0] = np.arange(grasp.num_contacts)
    for index, model in enumerate(grasp.models):
        if isinstance(model, Frictionless):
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


def _certified_mu(grasp: Grasp, groups: NDArray[np.intp], forces: NDArray[np.float64]) -> Any:
    """Per grasp, ``max_i ‖x_{i,t}‖ / x_{i,n}`` of an internal force of the infinite grasp.

    Above this coefficient the same internal force lies strictly inside every cone of the
    original grasp.
    """
    normal = grasp.normal_components
    ratio = np.zeros(forces.shape[:-1])
    for row in groups:
        if row[1] < 0:
            continue
        pushes = forces[..., normal[row[1:]]]
        tangential = pushes[..., 0::2] - pushes[..., 1::2]
        ratio = np.maximum(
            ratio, np.linalg.norm(tangential, axis=-1) / forces[..., normal[row[0]]]
        )
    return ratio


class _Search:
    """Brackets of a flat batch ``(n,)`` of grasps and the closure results that prove them.

    ``lower`` (−inf until proven) and ``upper`` (inf until proven) are the largest μ with proven
    non-closure and the least with proven closure; ``undecided_low`` and ``undecided_high``
    are the least and largest μ seen inconclusive in between (inf and −inf when none).
    """

    def __init__(self, grasp: Grasp) -> None:
        self.grasp = grasp
        self.count = grasp.batch_shape[0]
        self.positions, self.rotations = grasp.positions, grasp.rotations
        self.center = grasp.center
        self.value = np.full(self.count, np.nan)
        self.lower = np.full(self.count, -np.inf)
        self.upper = np.full(self.count, np.inf)
        self.undecided_low = np.full(self.count, np.inf)
        self.undecided_high = np.full(self.count, -np.inf)
        self.lower_ref: list[_Ref] = [None] * self.count
        self.upper_ref: list[_Ref] = [None] * self.count

    def decide(self, indices: NDArray[np.intp], mus: NDArray[np.float64]) -> NDArray[np.object_]:
        """Closure status of grasps ``indices`` at coefficients ``mus``, brackets updated.

        Grasps sharing a coefficient are decided in one batched call; a grasp may appear more
        than once (at different coefficients).
        """
        status = np.empty(indices.size, dtype=object)
        for mu in np.unique(mus):
            chosen = np.flatnonzero(mus == mu)
            rows = indices[chosen]
            models = [_with_mu(model, float(mu)) for model in self.grasp.models]
            trial = Grasp(self.positions[rows], self.rotations[rows], models, self.center[rows])
            result = force_closure(trial, cone="exact")
            for local, (slot, row) in enumerate(zip(chosen, rows, strict=True)):
                outcome = result.status[local]
                status[slot] = outcome
                if outcome == ClosureStatus.CLOSURE and mu < self.upper[row]:
                    self.upper[row], self.upper_ref[row] = mu, (result, local)
                elif outcome == ClosureStatus.NOT_CLOSURE and mu > self.lower[row]:
                    self.lower[row], self.lower_ref[row] = mu, (result, local)
                elif outcome == ClosureStatus.INCONCLUSIVE:
                    self.undecided_low[row] = min(self.undecided_low[row], mu)
                    self.undecided_high[row] = max(self.undecided_high[row], mu)
        return status


def _single(ref: _Ref) -> ClosureResult | None:
    """The single-grasp ClosureResult at position ``local`` of a batched result."""
    if ref is None:
        return None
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
    their γ (docs/conventions.md §4). Closure is decided with exact cones (§6) by
    :func:`~graspkit.statics.closure.force_closure`, with a checked certificate at every step.

    **Monotone in μ, so bisection is sound.** For μ < μ′ every cone ``FC_i(μ)`` lies inside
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
    force gives the first trial upper bound ``2 max_i ‖x_{i,t}‖ / x_{i,n}``, doubled (at most
    :data:`MAX_DOUBLINGS` times) until closure is proven. E.g. two hard fingers in 3-D have
    rank 5 for every μ (no torque about the line between them): ``inf``.

    The search then bisects ``[lower, upper]`` until ``upper − lower ≤ tol · max(1, upper)``;
    the value is ``upper``, the least μ at which closure was proven. Closure is proven only where
    the margin exceeds ``MARGIN_TOL`` (normal forces summing to 1), so the value lies above the
    mathematical infimum μ* by about ``MARGIN_TOL / (∂d*/∂μ)``: for three hard fingers at 120°
    ``d* = μ/3`` and the value is ``3 · MARGIN_TOL``, not 0; for two soft fingers about
    ``2 · 10⁻⁷`` above ``tan α``. Just above μ* the decisions are ``INCONCLUSIVE`` (closure too
    weak to prove, non-closure false): such a μ is no bracket end, and the two proven ends are
    then narrowed separately up to that undecided band, each to within ``tol · max(1, upper)``;
    when the band is wider than that, so is ``upper − lower`` (``return_details`` shows it; about
    ``10⁻⁸``–``10⁻⁷``, so the default ``tol`` is met only where no band is met). NaN is reported
    where a decision that must be a bracket end is inconclusive: the infinite-friction grasp,
    μ = 0, or every trial upper bound.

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
    certified = _certified_mu(infinite[closable], groups, limit.internal_force[closable])

    # μ = 0.
    zero = search.decide(closable, np.zeros(closable.size))
    search.value[closable[zero == ClosureStatus.CLOSURE]] = 0.0
    keep = zero == ClosureStatus.NOT_CLOSURE
    active, trial = closable[keep], np.where(certified[keep] > 0.0, 2.0 * certified[keep], 1.0)

    # A proven upper bound: double the certified coefficient until closure is proven; an
    # inconclusive trial is no bracket end, so the doubling goes on past it.
    for _ in range(MAX_DOUBLINGS):
        if not active.size:
            break
        outcome = search.decide(active, trial)
        pending = outcome != ClosureStatus.CLOSURE
        bracketed = active[~pending]
        active, trial = active[pending], 2.0 * trial[pending]
        _bisect(search, bracketed, tol)
    return _finish(search, batch, return_details)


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
            return _single(refs[0])
        array = np.empty(search.count, dtype=object)
        array[:] = [_single(ref) for ref in refs]
        return array.reshape(batch)

    return FrictionResult(
        value=value,
        lower=batch_value(lower, batch),
        upper=batch_value(upper, batch),
        lower_certificate=certificates(search.lower_ref),
        upper_certificate=certificates(search.upper_ref),
    )
