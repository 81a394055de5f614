"""The contact-level search: k-finger grasps on an object maximising ε, and what it found.

:func:`search` validates its arguments, turns the metric (ε, ``docs/conventions.md §8``) into a
scorer and hands it to a proposer: the climb (:mod:`graspkit.synthesis.climb`, the default) or
the learned model (:mod:`graspkit.synthesis.learned`, ``docs/conventions.md §16``). Of every
grasp the proposer had scored, it returns the :data:`TOP` best as a :class:`SearchResult`.

**Undecided grasps.** A grasp whose force closure is undecided (a margin within tolerance of 0,
``docs/conventions.md §6``) has a NaN ε; it is scored ``−inf``, never an improvement, never
returned, and :attr:`SearchResult.undecided` counts them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from graspkit import defaults
from graspkit._progress import progress_bar
from graspkit.errors import InputError, SolverError
from graspkit.geometry.objects import GraspObject
from graspkit.statics import quality
from graspkit.statics.contact import ContactModel, HardFinger
from graspkit.statics.grasp import Grasp
from graspkit.synthesis.climb import Scored, climb
from graspkit.synthesis.learned import LEARNED_CANDIDATES, rank_and_polish, shipped_model
from graspkit.validation import (
    check_choice,
    check_nonnegative,
    check_positive,
    check_positive_int,
    check_seed,
)

if TYPE_CHECKING:
    from graspkit.learn.model import LearnedModel

__all__ = ["METRICS", "POPULATION", "PROPOSERS", "TOP", "Progress", "SearchResult", "search"]

METRICS = ("epsilon",)
"""Metrics :func:`search` can maximise."""

PROPOSERS = ("climb", "learned")
"""How :func:`search` proposes the grasps it scores: hill climbing on the metric itself, or
the learned model ranking many random grasps (:mod:`graspkit.learn`)."""

POPULATION = 32
"""Grasps climbing in parallel in a search (one batched metric call per step)."""

TOP = 10
"""Grasps a search returns."""

Progress = bool | Callable[[int], object] | None
"""The ``progress`` argument of :func:`search`: ``None``/``False`` (silent), ``True`` (a tqdm
bar on standard error) or a callable given the number of grasps evaluated since its last
call."""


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


def _score(
    o: GraspObject,
    points: NDArray,
    normals: NDArray,
    model: ContactModel,
    edges: int,
    scale: float,
) -> NDArray[np.float64]:
    """ε of each grasp; NaN where force closure is undecided (``docs/conventions.md §6``)."""
    grasp = Grasp.from_normals(points, normals, model, o.center_of_mass)
    return np.asarray(
        quality.epsilon(grasp, "L1", edges=edges, torque_scale=scale), dtype=float
    ).reshape(-1)


def _decided(scores: NDArray[np.float64]) -> tuple[NDArray[np.float64], int]:
    """Scores with undecided (NaN) ones as −inf, never an improvement; and how many."""
    unknown = np.isnan(scores)
    return np.where(unknown, -np.inf, scores), int(unknown.sum())


def _progress_sink(progress: Progress, total: int) -> tuple[Callable[[int], object], object]:
    """The per-step reporter of ``progress`` and the tqdm bar to close (or ``None``)."""
    if progress is None or progress is False:
        return (lambda done: None), None
    if progress is True:
        bar = progress_bar(total, "search", "grasp", True)
        return bar.update, bar
    if callable(progress):
        return progress, None
    raise InputError(
        f"progress must be True, False, None or a callable taking a count, got {progress!r}"
    )


def search(
    o: GraspObject,
    fingers: int = defaults.FINGERS,
    *,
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

    ``proposer="climb"`` (the default) climbs on the metric itself
    (:mod:`graspkit.synthesis.climb`). ``proposer="learned"`` lets the learned model
    (:mod:`graspkit.learn`) propose (:mod:`graspkit.synthesis.learned`): it predicts ε (exact
    cones, default torque scale) of ``candidates`` random grasps, polishes the best
    ``population`` of them by :data:`~graspkit.synthesis.learned.LEARNED_STEPS` steps of hill
    climbing on the prediction, and the ``budget`` grasps it ranks highest, all distinct, are
    scored by the metric, which alone decides what is returned (docs/conventions.md §16).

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
        :data:`~graspkit.synthesis.learned.LEARNED_CANDIDATES` × ``budget``; at least
        ``budget``).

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
            learned = shipped_model()

    def evaluate(points: NDArray, normals: NDArray) -> tuple[NDArray[np.float64], int]:
        return _decided(_score(o, points, normals, contact, edges, scale))

    report, bar = _progress_sink(progress, total)
    try:
        if proposer == "learned":
            scored = rank_and_polish(
                o,
                k,
                contact,
                total=total,
                size=size,
                spacing=spacing,
                rng=rng,
                evaluate=evaluate,
                report=report,
                learned=learned,
                pool=pool,
            )
        else:
            scored = climb(
                o,
                k,
                total=total,
                size=size,
                spacing=spacing,
                rng=rng,
                evaluate=evaluate,
                report=report,
            )
    finally:
        if bar is not None:
            bar.close()
    return _best(scored, best_count, o, contact, scale, spacing)


def _best(
    scored: Scored,
    top: int,
    o: GraspObject,
    contact: ContactModel,
    scale: float,
    spacing: float,
) -> SearchResult:
    """The ``top`` best of the grasps a proposer scored, best first (ties in scoring order)."""
    finite = np.flatnonzero(np.isfinite(scored.scores))
    if finite.size == 0:
        raise SolverError(
            f"epsilon: force closure was undecided for all {scored.undecided} grasps scored"
        )
    best = finite[np.argsort(-scored.scores[finite], kind="stable")[:top]]
    grasps = Grasp.from_normals(
        scored.points[best], scored.normals[best], contact, o.center_of_mass
    )
    return SearchResult(
        grasps,
        scored.scores[best],
        scored.history,
        float(scale),
        scored.evaluations,
        spacing,
        scored.rejected,
        scored.undecided,
    )
