"""The learned proposer: the learned model ranks and polishes, the metric confirms.

``proposer="learned"`` of :func:`graspkit.synthesis.search` (``docs/conventions.md §16``). The
model of :mod:`graspkit.learn` predicts ε of many random grasps (drawn by
:mod:`graspkit.synthesis.sampling`), the best of them are polished by :data:`LEARNED_STEPS` steps
of hill climbing on the prediction (the climb's step schedule, :mod:`graspkit.synthesis.climb`),
and the ``budget`` grasps it ranks highest, all distinct, are scored by the metric, which alone
decides what the search returns. :mod:`graspkit.learn` (PyTorch, the ``learn`` extra) is
imported only when the shipped model is asked for, so graspkit needs the extra only then.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from graspkit.geometry.objects import GraspObject
from graspkit.statics.contact import ContactModel
from graspkit.statics.grasp import Grasp
from graspkit.synthesis.climb import STEP_END, STEP_START, Scored, Scorer
from graspkit.synthesis.sampling import _draw, _spacing_error, _spread_ok

if TYPE_CHECKING:
    from graspkit.learn.model import LearnedModel

__all__ = ["LEARNED_CANDIDATES", "LEARNED_STEPS", "rank_and_polish", "shipped_model"]

LEARNED_CANDIDATES = 20
"""Random grasps the learned proposer ranks per grasp it scores exactly, by default."""

LEARNED_STEPS = 32
"""Steps of hill climbing on the predicted ε that polish the learned proposer's best
candidates before the exact metric confirms them."""


def shipped_model() -> LearnedModel:
    """The shipped model (:func:`graspkit.learn.load`), importing :mod:`graspkit.learn` now.

    Returns
    -------
    LearnedModel

    Raises
    ------
    MissingExtraError
        Without PyTorch (the ``learn`` extra).

    """
    from graspkit.learn.model import load

    return load()


def _predicted(
    learned: LearnedModel,
    o: GraspObject,
    points: NDArray,
    normals: NDArray,
    contact: ContactModel,
) -> NDArray[np.float64]:
    """The learned model's ε of grasps ``(N, k, 3)`` about ``o``'s centre of mass."""
    grasp = Grasp.from_normals(points, normals, contact, o.center_of_mass)
    return learned.predict(grasp).epsilon


def rank_and_polish(
    o: GraspObject,
    fingers: int,
    contact: ContactModel,
    *,
    total: int,
    size: int,
    spacing: float,
    rng: np.random.Generator,
    evaluate: Scorer,
    report: Callable[[int], object],
    learned: LearnedModel,
    pool: int,
) -> Scored:
    """Rank ``pool`` random grasps by ``learned``, polish, and score the ``total`` best.

    Parameters
    ----------
    o : GraspObject
        The object.
    fingers : int
        Contacts per grasp.
    contact : ContactModel
        The contacts' model (the model predicts for it).
    total : int
        Grasps the metric scores, at most (fewer when fewer distinct grasps were found).
    size : int
        Best-ranked grasps polished, and grasps scored per batched metric call.
    spacing : float
        Least distance (m) between two contacts of a grasp.
    rng : numpy.random.Generator
        The generator of every random choice (advanced by the call).
    evaluate : Scorer
        The metric.
    report : callable
        Called after every batch scored with the number of grasps in it.
    learned : LearnedModel
        The model that ranks.
    pool : int
        Random grasps ranked (at least ``total``).

    Returns
    -------
    Scored
        The grasps scored, in ranked order; none rejected.

    Raises
    ------
    InputError
        When the random grasps cannot meet ``spacing`` (the message says how many break it).

    """
    k = fingers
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
        batch, unknown = evaluate(all_p[chosen], all_n[chosen])
        scores, undecided = np.concatenate([scores, batch]), undecided + unknown
        report(chosen.size)
        history.append((start + chosen.size, float(scores.max())))
    return Scored(
        all_p[ranked], all_n[ranked], scores, np.array(history), ranked.size, 0, undecided
    )
