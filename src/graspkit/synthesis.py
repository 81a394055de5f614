"""Grasp synthesis on objects: antipodal pairs, random grasps and a search for good grasps.

:func:`antipodal` draws surface points and keeps pairs whose connecting line lies inside both
friction cones (the two-finger force-closure test of Nguyen). :func:`random_grasps` draws
k-finger grasps of independent uniform contacts. :func:`search` looks for k-finger grasps
maximising ε (``docs/conventions.md §8``) by parallel stochastic hill climbing on the surface:
a population of random grasps, each step moving one finger of every member to a nearby surface
point (a Gaussian step projected back with ``closest``) or, early on, trying a fresh random
grasp, keeping the change when the metric improves; the step shrinks as the budget runs out and
the better half of the population periodically replaces the worse half. Every proposal is one
grasp, scored in a batched call, and ``budget`` counts them. With ``proposer="learned"`` the
learned model of :mod:`graspkit.learn` proposes instead: it ranks many random grasps by
predicted ε, polishes the best on the prediction, and the metric scores the ``budget`` it ranks
highest (docs/conventions.md §16; imported only then, so the ``learn`` extra is needed only
then).

**Contact spacing.** Fingers have a size, so every function takes ``min_spacing``: the least
distance between two contacts of a grasp. It is *enforced*: every grasp returned has all its
contact pairs at least ``min_spacing`` apart. Random grasps meet it by rejection (a grasp with
two contacts too close is replaced whole, so the grasps stay uniform given the constraint); a
search discards the proposals that break it unscored (they still count towards the budget, and
:attr:`SearchResult.rejected` says how many there were). When rejection cannot meet it, an
:class:`InputError` names ``min_spacing`` and says how many grasps still violate it.

**Seeds** are integers ``≥ 0``; the same seed gives the same result. Defaults (fingers, budget,
seed, cone edges, friction) are those of :mod:`graspkit.defaults`, shared with the command line.

Measured (``benchmarks/bench_synthesis.py``: 3,000 evaluations, 3 seeds, HardFinger(0.5),
torque scale = the object's largest radius): after 2,000 evaluations the search's best ε beats
the best of as many random grasps on every shipped object and the sphere (cup 0.146 vs 0.109,
L-bracket 0.118 vs 0.096, torus 0.178 vs 0.100), and it reaches 95 % of the best value either
found in 800–2,200 evaluations, where random sampling never does within 3,000.

:func:`hand_search` (from :mod:`graspkit.hand_search`) searches palm poses of a real hand
around the object, closes the hand and scores the grasp it makes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from graspkit import defaults
from graspkit.errors import InputError, SolverError
from graspkit.geometry.objects import GraspObject
from graspkit.hand_search import HandSearchResult as HandSearchResult  # re-exported
from graspkit.hand_search import hand_search as hand_search  # re-exported
from graspkit.statics import quality
from graspkit.statics.contact import ContactModel, HardFinger
from graspkit.statics.grasp import Grasp

if TYPE_CHECKING:
    from graspkit.learn.model import LearnedModel

from graspkit.validation import (
    check_choice,
    check_nonnegative,
    check_positive,
    check_positive_int,
    check_seed,
)

METRICS = ("epsilon",)
"""Metrics :func:`search` can maximise."""

PROPOSERS = ("climb", "learned")
"""How :func:`search` proposes the grasps it scores: hill climbing on the metric itself, or
the learned model ranking many random grasps (:mod:`graspkit.learn`)."""

LEARNED_CANDIDATES = 20
"""Random grasps the learned proposer ranks per grasp it scores exactly, by default."""

LEARNED_STEPS = 32
"""Steps of hill climbing on the predicted ε that polish the learned proposer's best
candidates before the exact metric confirms them."""

EXPLORATION = 0.5
"""Share of the search's proposals that are fresh random grasps at the start (falling to 0)."""

STEP_START = 0.25
"""A search's first finger steps (standard deviation per axis), as a fraction of
``max_radius``."""

STEP_END = 0.004
"""A search's last finger steps, as a fraction of ``max_radius`` (geometric decay between)."""

ELITISM_PERIOD = 8
"""Steps between the search's replacements of the worse half of its population by the
better half."""

ELITISM_START = 0.2
"""Share of the budget spent before the first replacement (exploration comes first)."""

POPULATION = 32
"""Grasps climbing in parallel in a search (one batched metric call per step)."""

TOP = 10
"""Grasps a search returns."""

ANTIPODAL_CANDIDATES = 2000
"""Surface samples among which :func:`antipodal` looks for pairs (memory grows as the
square: about 200 MB at 2,000)."""

MAX_DRAWS_PER_GRASP = 10_000
"""Random grasps drawn per grasp asked for, at most, to meet ``min_spacing`` by rejection: an
acceptance rate below 1/10,000 is taken for an impossible spacing."""

REJECTION_MARGIN = 1.25
"""While rejecting, each batch draws this many times the grasps that the acceptance rate seen
so far predicts are needed (so one batch usually suffices)."""

DRAW_BATCH = 16_384
"""Most random grasps drawn at once while rejecting (bounds memory: about 10 MB at 4
fingers)."""

Progress = bool | Callable[[int], object] | None
"""The ``progress`` argument of :func:`search`: ``None``/``False`` (silent), ``True`` (a tqdm
bar on standard error) or a callable given the number of grasps evaluated since its last
call."""


def _spread_ok(points: NDArray, spacing: float) -> NDArray[np.bool_]:
    """Whether every pair of contacts of each grasp ``(N, k, 3)`` is at least ``spacing`` apart."""
    if spacing <= 0.0:
        return np.ones(points.shape[0], dtype=bool)
    gaps = np.linalg.norm(points[:, :, None] - points[:, None, :], axis=-1)
    k = points.shape[1]
    gaps[:, np.arange(k), np.arange(k)] = np.inf
    return np.min(gaps, axis=(1, 2)) >= spacing


def min_gaps(points: NDArray) -> NDArray[np.float64]:
    """The smallest distance between two contacts of each grasp.

    Parameters
    ----------
    points : array_like, shape (..., k, 3)
        Contact points of one grasp or a batch of them.

    Returns
    -------
    ndarray, shape (...)
        ``min_{i≠j} ‖p_i − p_j‖`` per grasp (``inf`` for one contact).

    """
    p = np.asarray(points, dtype=float)
    gaps = np.linalg.norm(p[..., :, None, :] - p[..., None, :, :], axis=-1)
    k = p.shape[-2]
    gaps[..., np.arange(k), np.arange(k)] = np.inf
    return np.min(gaps, axis=(-2, -1))


def _generator(rng: np.random.Generator | int) -> np.random.Generator:
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(check_seed(rng))


def _score(o, points, normals, model, edges, scale) -> NDArray[np.float64]:
    """ε of each grasp; NaN where force closure is undecided (``docs/conventions.md §6``)."""
    grasp = Grasp.from_normals(points, normals, model, o.center_of_mass)
    return np.asarray(
        quality.epsilon(grasp, "L1", edges=edges, torque_scale=scale), dtype=float
    ).reshape(-1)


def _decided(scores: NDArray[np.float64]) -> tuple[NDArray[np.float64], int]:
    """Scores with undecided (NaN) ones as −inf, never an improvement; and how many."""
    unknown = np.isnan(scores)
    return np.where(unknown, -np.inf, scores), int(unknown.sum())


def _draw(
    o: GraspObject, fingers: int, count: int, rng: np.random.Generator, spacing: float
) -> tuple[NDArray, NDArray, NDArray[np.bool_]]:
    """Random grasps meeting ``spacing`` by rejection; and which meet it in the end.

    Grasps that break it are replaced by fresh grasps that meet it, drawn in batches sized by
    the acceptance rate seen so far (exact rejection sampling: the result is uniform given
    the constraint), until every grasp meets it or :data:`MAX_DRAWS_PER_GRASP` per grasp
    have been drawn.
    """
    points, normals = o.sample_surface(count * fingers, seed=int(rng.integers(2**31)))
    points, normals = points.reshape(count, fingers, 3), normals.reshape(count, fingers, 3)
    ok = _spread_ok(points, spacing)
    drawn, accepted, limit = count, int(ok.sum()), count * MAX_DRAWS_PER_GRASP
    while not np.all(ok) and drawn < limit:
        missing = np.flatnonzero(~ok)
        wanted = int(np.ceil(REJECTION_MARGIN * missing.size * drawn / max(accepted, 1)))
        size = max(1, min(DRAW_BATCH, limit - drawn, wanted))
        fresh_p, fresh_n = o.sample_surface(size * fingers, seed=int(rng.integers(2**31)))
        fresh_p, fresh_n = fresh_p.reshape(size, fingers, 3), fresh_n.reshape(size, fingers, 3)
        good = np.flatnonzero(_spread_ok(fresh_p, spacing))
        drawn, accepted = drawn + size, accepted + good.size
        filled, chosen = missing[: good.size], good[: missing.size]
        points[filled], normals[filled] = fresh_p[chosen], fresh_n[chosen]
        ok[filled] = True
    return points, normals, ok


def _spacing_error(violating: int, count: int, fingers: int, spacing: float) -> InputError:
    return InputError(
        f"min_spacing: {violating} of {count} random {fingers}-finger grasps still have two "
        f"contacts closer than {spacing:g} m after {count * MAX_DRAWS_PER_GRASP:,} draws; "
        "lower min_spacing or use fewer fingers"
    )


def random_grasps(
    o: GraspObject,
    fingers: int,
    count: int,
    rng: np.random.Generator | int = defaults.SEED,
    min_spacing: float = 0.0,
) -> tuple[NDArray, NDArray]:
    """Draw grasps of independent, uniformly random surface contacts, ``min_spacing`` apart.

    Parameters
    ----------
    o : GraspObject
        The object.
    fingers : int
        Contacts per grasp (at least 1).
    count : int
        Grasps to draw (at least 1).
    rng : numpy.random.Generator or int
        A generator (advanced by the call), or a seed (an integer ``≥ 0``).
    min_spacing : float
        Least distance (m) between two contacts of a grasp; grasps that break it are replaced
        by fresh ones that meet it (rejection), so the result is uniform given the constraint.

    Returns
    -------
    points, normals : ndarray, shape (count, fingers, 3)
        Contact points and inward unit normals; every grasp meets ``min_spacing``.

    Raises
    ------
    InputError
        Naming ``min_spacing`` when it is negative, or when some grasps still break it after
        :data:`MAX_DRAWS_PER_GRASP` draws per grasp (the message says how many); naming
        ``seed``, ``fingers`` or ``count`` when they are invalid.

    """
    k = check_positive_int(fingers, "fingers", 1)
    n = check_positive_int(count, "count", 1)
    spacing = check_nonnegative(min_spacing, "min_spacing")
    points, normals, ok = _draw(o, k, n, _generator(rng), spacing)
    if not np.all(ok):
        raise _spacing_error(int(np.sum(~ok)), n, k, spacing)
    return points, normals


def antipodal(
    o: GraspObject,
    n: int,
    mu: float = defaults.MU,
    seed: int = defaults.SEED,
    candidates: int = ANTIPODAL_CANDIDATES,
    min_spacing: float = 0.0,
) -> Grasp:
    """Up to ``n`` antipodal two-finger grasps (Nguyen's two-finger force-closure test).

    Among ``candidates`` surface samples, a pair (i, j) qualifies when ``d = p_j − p_i`` makes
    an angle below ``atan μ`` with the inward normal at i and ``−d`` with the inward normal at
    j (both contacts inside the other's friction cone, ``docs/conventions.md §4``), and
    ``‖d‖ ≥ min_spacing``. Pairs are drawn without replacement in a seeded random order.

    Parameters
    ----------
    o : GraspObject
        The object.
    n : int
        Most pairs to return.
    mu : float
        Friction coefficient of the contacts (``≥ 0``).
    seed : int
        Seed (an integer ``≥ 0``).
    candidates : int
        Surface samples to pair up (at least 2).
    min_spacing : float
        Least distance (m) between the two contacts.

    Returns
    -------
    Grasp
        A batched grasp ``(m, 2)`` of HardFinger(mu), ``m ≤ n``, about ``o.center_of_mass``.

    Raises
    ------
    InputError
        If no pair qualifies (too few candidates, too little friction, too large a spacing), or
        an argument is invalid (the message names it).

    """
    count = check_positive_int(n, "n")
    friction = check_nonnegative(mu, "mu")
    spacing = check_nonnegative(min_spacing, "min_spacing")
    seed = check_seed(seed)
    samples = check_positive_int(candidates, "candidates", 2)
    points, normals = o.sample_surface(samples, seed=seed)
    delta = points[None, :, :] - points[:, None, :]
    length = np.linalg.norm(delta, axis=-1)
    np.fill_diagonal(length, np.inf)
    direction = delta / length[..., None]
    limit = np.cos(np.arctan(friction))
    at_i = np.einsum("ijk,ik->ij", direction, normals) >= limit
    at_j = np.einsum("ijk,jk->ij", -direction, normals) >= limit
    rows, cols = np.nonzero(np.triu(at_i & at_j & (length >= spacing), k=1))
    if rows.size == 0:
        reason = f"mu = {mu}" + (f" and min_spacing = {spacing:g} m" if spacing > 0 else "")
        what = "mu and min_spacing" if spacing > 0 else "mu"
        raise InputError(f"{what}: no antipodal pair among {samples} samples with {reason}")
    order = np.random.default_rng(seed).permutation(rows.size)[:count]
    pairs = np.stack([rows[order], cols[order]], -1)
    return Grasp.from_normals(
        points[pairs], normals[pairs], HardFinger(friction), o.center_of_mass
    )


@dataclass(frozen=True)
class SearchResult:
    """The best grasps a search found, best first.

    Attributes
    ----------
    grasps : Grasp
        A batched grasp ``(m, k)``, ``m ≤ top``; every grasp meets ``min_spacing``.
    scores : ndarray, shape (m,)
        Their ε, in decreasing order.
    history : ndarray, shape (steps, 2)
        ``(evaluations so far, best score so far)`` after each step.
    torque_scale : float
        The torque scale λ the scores used (``docs/conventions.md §8``).
    evaluations : int
        Grasps proposed (the budget), the rejected ones included.
    min_spacing : float
        The spacing every returned grasp meets (m).
    rejected : int
        Proposals discarded unscored because two of their contacts were closer than
        ``min_spacing``.
    undecided : int
        Proposals whose ε is NaN because their force closure is undecided (a margin within
        tolerance of 0, ``docs/conventions.md §6``); never kept nor returned.

    """

    grasps: Grasp
    scores: NDArray[np.float64]
    history: NDArray[np.float64]
    torque_scale: float
    evaluations: int = field(default=0)
    min_spacing: float = field(default=0.0)
    rejected: int = field(default=0)
    undecided: int = field(default=0)


def _progress_sink(progress: Progress, total: int) -> tuple[Callable[[int], object], object]:
    """The per-step reporter of ``progress`` and the tqdm bar to close (or ``None``)."""
    if progress is None or progress is False:
        return (lambda done: None), None
    if progress is True:
        from tqdm.auto import tqdm

        bar = tqdm(total=total, unit="grasp", desc="search", leave=False, dynamic_ncols=True)
        return bar.update, bar
    if callable(progress):
        return progress, None
    raise InputError(
        f"progress must be True, False, None or a callable taking a count, got {progress!r}"
    )


def search(
    o: GraspObject,
    fingers: int = defaults.FINGERS,
    model: ContactModel | None = None,
    metric: str = "epsilon",
    budget: int = defaults.SEARCH_BUDGET,
    seed: int = defaults.SEED,
    min_spacing: float = 0.0,
    torque_scale: float | None = None,
    edges: int = defaults.EDGES,
    population: int = POPULATION,
    top: int = TOP,
    progress: Progress = None,
    proposer: str = "climb",
    learned: LearnedModel | None = None,
    candidates: int | None = None,
) -> SearchResult:
    """Search for ``fingers``-contact grasps on ``o`` maximising ε within ``budget`` proposals.

    ``proposer="climb"`` (the default) climbs on the metric itself (the module's docstring).
    ``proposer="learned"`` lets the learned model (:mod:`graspkit.learn`) propose: it predicts
    ε (exact cones, default torque scale) of ``candidates`` random grasps, polishes the best
    ``population`` of them by :data:`LEARNED_STEPS` steps of hill climbing on the prediction,
    and the ``budget`` grasps it ranks highest, all distinct, are scored by the metric, which
    alone decides what is returned (docs/conventions.md §16).

    Parameters
    ----------
    o : GraspObject
        The object (a mesh needs a centre of mass: watertight, or loaded with
        ``repair=True``, which mends it or estimates it and says so).
    fingers : int
        Contacts per grasp (at least 2).
    model : ContactModel, optional
        Contact model; default ``HardFinger(defaults.MU)``.
    metric : {"epsilon"}
        The Ferrari–Canny ε₁ with ``edges`` cone edges (``docs/conventions.md §8``).
    budget : int
        Grasps proposed (the initial population included); each is scored once, unless it
        breaks ``min_spacing``.
    seed : int
        Seed (an integer ``≥ 0``); the same seed gives the same result.
    min_spacing : float
        Least distance between two contacts of a grasp (a finger has a size), in metres;
        every returned grasp meets it.
    torque_scale : float, optional
        Torque scale λ of the scores; ``o.max_radius`` by default.
    edges : int
        Edges of the linearised friction cones of ε.
    population : int
        Grasps climbing in parallel (one batched metric call per step).
    top : int
        How many of the best grasps to return (fewer when fewer distinct grasps met the
        spacing).
    progress : bool or callable, optional
        ``True`` shows a tqdm bar counting evaluated grasps (on standard error); a callable is
        called after every step with the number of grasps that step proposed (at most
        ``population``; the calls add up to ``budget``), e.g. ``bar.update`` of a tqdm bar.
    proposer : {"climb", "learned"}
        Who proposes the grasps the metric scores.
    learned : LearnedModel, optional
        ``proposer="learned"``: the model (default :func:`graspkit.learn.load`, the shipped
        weights).
    candidates : int, optional
        ``proposer="learned"``: random grasps ranked by the model (default
        :data:`LEARNED_CANDIDATES` × ``budget``; at least ``budget``).

    Returns
    -------
    SearchResult

    Raises
    ------
    InputError
        When an argument is invalid (the message names it), or when the initial random
        population cannot meet ``min_spacing`` (the message says how many grasps break it).
    SolverError
        If force closure was undecided for every grasp scored (none has a known ε).
    MissingExtraError
        For ``proposer="learned"`` without PyTorch (the ``learn`` extra).

    """
    check_choice(metric, "metric", METRICS)
    check_choice(proposer, "proposer", PROPOSERS)
    k = check_positive_int(fingers, "fingers", 2)
    total = check_positive_int(budget, "budget", 1)
    size = min(check_positive_int(population, "population", 1), total)
    best_count = check_positive_int(top, "top", 1)
    edges = check_positive_int(edges, "edges", 3)
    spacing = check_nonnegative(min_spacing, "min_spacing")
    rng = np.random.default_rng(check_seed(seed))
    contact = HardFinger(defaults.MU) if model is None else model
    if not isinstance(contact, ContactModel):
        raise InputError(f"model must be a ContactModel, got {model!r}")
    scale = o.max_radius if torque_scale is None else check_positive(torque_scale, "torque_scale")
    if proposer == "learned":
        pool = LEARNED_CANDIDATES * total if candidates is None else candidates
        pool = check_positive_int(pool, "candidates", total)
        if learned is None:
            from graspkit.learn.model import load

            learned = load()
    report, bar = _progress_sink(progress, total)
    try:
        if proposer == "learned":
            return _learned(
                o,
                k,
                contact,
                total,
                size,
                best_count,
                edges,
                spacing,
                scale,
                rng,
                report,
                learned,
                pool,
            )
        return _climb(o, k, contact, total, size, best_count, edges, spacing, scale, rng, report)
    finally:
        if bar is not None:
            bar.close()


def _climb(o, k, contact, total, size, top, edges, spacing, scale, rng, report) -> SearchResult:
    """The search loop of :func:`search`, on validated arguments."""
    points, normals, ok = _draw(o, k, size, rng, spacing)
    if not np.all(ok):
        raise _spacing_error(int(np.sum(~ok)), size, k, spacing)
    scores, undecided = _decided(_score(o, points, normals, contact, edges, scale))
    used, rejected = size, 0
    report(size)
    history = [(used, float(scores.max()))]
    archive_p, archive_n, archive_s = [points.copy()], [normals.copy()], [scores.copy()]
    step0 = STEP_START * o.max_radius
    while used < total:
        batch = min(size, total - used)
        fraction = used / total
        step = step0 * (STEP_END / STEP_START) ** fraction
        # Each member tries a local move of one finger; while the budget is young, some
        # members try a fresh random grasp instead (exploration, kept when it is better).
        members = np.arange(batch)
        finger = rng.integers(k, size=batch)
        trial_p, trial_n = points[members].copy(), normals[members].copy()
        moved = trial_p[members, finger] + step * rng.normal(size=(batch, 3))
        trial_p[members, finger], trial_n[members, finger] = o.closest(moved)
        fresh = rng.random(batch) < EXPLORATION * (1.0 - fraction)
        if np.any(fresh):
            trial_p[fresh], trial_n[fresh], _ = _draw(o, k, int(fresh.sum()), rng, spacing)
        valid = _spread_ok(trial_p, spacing)
        if np.all(valid):
            trial_s = _score(o, trial_p, trial_n, contact, edges, scale)
        else:
            trial_s = np.full(batch, -np.inf)
            if np.any(valid):
                trial_s[valid] = _score(o, trial_p[valid], trial_n[valid], contact, edges, scale)
            rejected += int(np.sum(~valid))
        trial_s, unknown = _decided(trial_s)
        undecided += unknown
        used += batch
        report(batch)
        better = trial_s > scores[members]
        points[members[better]], normals[members[better]] = trial_p[better], trial_n[better]
        scores[members[better]] = trial_s[better]
        if len(history) % ELITISM_PERIOD == 0 and fraction > ELITISM_START:
            # Elitism: the better half of the population replaces the worse half.
            order = np.argsort(-scores, kind="stable")
            half = size // 2
            points[order[-half:]] = points[order[:half]]
            normals[order[-half:]] = normals[order[:half]]
            scores[order[-half:]] = scores[order[:half]]
        kept = np.isfinite(trial_s)
        archive_p.append(trial_p[kept])
        archive_n.append(trial_n[kept])
        archive_s.append(trial_s[kept])
        history.append((used, float(max(scores.max(), history[-1][1]))))
    all_p = np.concatenate(archive_p)
    all_n = np.concatenate(archive_n)
    all_s = np.concatenate(archive_s)
    finite = np.flatnonzero(np.isfinite(all_s))
    if finite.size == 0:
        raise SolverError(
            f"epsilon: force closure was undecided for all {undecided} grasps scored"
        )
    best = finite[np.argsort(-all_s[finite], kind="stable")[:top]]
    grasps = Grasp.from_normals(all_p[best], all_n[best], contact, o.center_of_mass)
    return SearchResult(
        grasps, all_s[best], np.array(history), float(scale), used, spacing, rejected, undecided
    )


def _predicted(learned, o, points, normals, contact) -> NDArray[np.float64]:
    """The learned model's ε of grasps ``(N, k, 3)`` about ``o``'s centre of mass."""
    grasp = Grasp.from_normals(points, normals, contact, o.center_of_mass)
    return learned.predict(grasp).epsilon


def _learned(
    o, k, contact, total, size, top, edges, spacing, scale, rng, report, learned, pool
) -> SearchResult:
    """The learned proposer of :func:`search`: rank, polish, confirm by the metric."""
    points, normals, ok = _draw(o, k, pool, rng, spacing)
    if not np.all(ok):
        raise _spacing_error(int(np.sum(~ok)), pool, k, spacing)
    predicted = _predicted(learned, o, points, normals, contact)
    best = np.argsort(-predicted, kind="stable")[:size]
    climb_p, climb_n, climb_s = points[best].copy(), normals[best].copy(), predicted[best].copy()
    found_p, found_n, found_s = [points], [normals], [predicted]
    members = np.arange(best.size)
    step0 = STEP_START * o.max_radius
    for step in range(LEARNED_STEPS):
        length = step0 * (STEP_END / STEP_START) ** (step / LEARNED_STEPS)
        finger = rng.integers(k, size=best.size)
        trial_p, trial_n = climb_p.copy(), climb_n.copy()
        moved = trial_p[members, finger] + length * rng.normal(size=(best.size, 3))
        trial_p[members, finger], trial_n[members, finger] = o.closest(moved)
        valid = _spread_ok(trial_p, spacing)
        trial_s = np.where(valid, _predicted(learned, o, trial_p, trial_n, contact), -np.inf)
        better = trial_s > climb_s
        climb_p[better], climb_n[better], climb_s[better] = (
            trial_p[better],
            trial_n[better],
            trial_s[better],
        )
        found_p.append(trial_p[valid])
        found_n.append(trial_n[valid])
        found_s.append(trial_s[valid])
    all_p, all_n = np.concatenate(found_p), np.concatenate(found_n)
    _, distinct = np.unique(all_p.reshape(len(all_p), -1), axis=0, return_index=True)
    ranked = distinct[np.argsort(-np.concatenate(found_s)[distinct], kind="stable")][:total]
    scores, undecided = np.empty(0), 0
    history = []
    for start in range(0, ranked.size, size):
        chosen = ranked[start : start + size]
        batch, unknown = _decided(_score(o, all_p[chosen], all_n[chosen], contact, edges, scale))
        scores, undecided = np.concatenate([scores, batch]), undecided + unknown
        report(chosen.size)
        history.append((start + chosen.size, float(scores.max())))
    finite = np.flatnonzero(np.isfinite(scores))
    if finite.size == 0:
        raise SolverError(
            f"epsilon: force closure was undecided for all {undecided} grasps scored"
        )
    keep = finite[np.argsort(-scores[finite], kind="stable")[:top]]
    grasps = Grasp.from_normals(
        all_p[ranked[keep]], all_n[ranked[keep]], contact, o.center_of_mass
    )
    return SearchResult(
        grasps, scores[keep], np.array(history), float(scale), ranked.size, spacing, 0, undecided
    )
