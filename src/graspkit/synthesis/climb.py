"""The climb: parallel stochastic hill climbing of contact grasps on an object's surface.

The default proposer of :func:`graspkit.synthesis.search`. A population of random grasps (drawn
by :mod:`graspkit.synthesis.sampling`) climbs the metric: each step moves one finger of every
member to a nearby surface point (a Gaussian step projected back with ``closest``) or, early on,
tries a fresh random grasp, and keeps the change when the metric improves; the step shrinks
geometrically from :data:`STEP_START` to :data:`STEP_END` as the budget runs out, and every
:data:`ELITISM_PERIOD` steps the better half of the population replaces the worse half. Every
proposal is one grasp, scored in a batched call, and the budget counts them; a proposal that
breaks ``min_spacing`` is discarded unscored (it still counts).

The climb sees the metric only through a scorer (:data:`Scorer`) and returns every grasp it had
scored (:class:`Scored`); :func:`graspkit.synthesis.search` picks the best of them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from graspkit.geometry.objects import GraspObject
from graspkit.synthesis.sampling import _draw, _spacing_error, _spread_ok

__all__ = [
    "ELITISM_PERIOD",
    "ELITISM_START",
    "EXPLORATION",
    "STEP_END",
    "STEP_START",
    "Scored",
    "Scorer",
    "climb",
]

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

Scorer = Callable[[NDArray, NDArray], tuple[NDArray[np.float64], int]]
"""The metric as a proposer sees it: given contact points and inward normals ``(N, k, 3)``, the
score of each grasp (``−inf`` where force closure is undecided, never an improvement) and how
many were undecided."""


@dataclass(frozen=True)
class Scored:
    """The grasps a proposer had the metric score, and what scoring them cost.

    Attributes
    ----------
    points, normals : ndarray, shape (m, k, 3)
        Contact points and inward unit normals of the grasps scored; every one meets the
        search's ``min_spacing``.
    scores : ndarray, shape (m,)
        Their scores (``−inf`` where undecided).
    history : ndarray, shape (steps, 2)
        ``(evaluations so far, best score so far)`` after each step.
    evaluations : int
        Grasps proposed, the rejected ones included.
    rejected : int
        Proposals discarded unscored because two of their contacts were too close.
    undecided : int
        Proposals whose force closure was undecided.

    """

    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    scores: NDArray[np.float64]
    history: NDArray[np.float64]
    evaluations: int
    rejected: int
    undecided: int


def climb(
    o: GraspObject,
    fingers: int,
    *,
    total: int,
    size: int,
    spacing: float,
    rng: np.random.Generator,
    evaluate: Scorer,
    report: Callable[[int], object],
) -> Scored:
    """Climb ``size`` grasps in parallel on ``o`` for ``total`` proposals (module docstring).

    Parameters
    ----------
    o : GraspObject
        The object.
    fingers : int
        Contacts per grasp.
    total : int
        Grasps to propose, the initial population included.
    size : int
        Grasps climbing in parallel (at most ``total``).
    spacing : float
        Least distance (m) between two contacts of a grasp.
    rng : numpy.random.Generator
        The generator of every random choice (advanced by the call).
    evaluate : Scorer
        The metric.
    report : callable
        Called after every step with the number of grasps it proposed.

    Returns
    -------
    Scored
        The initial population and every later proposal whose score is finite.

    Raises
    ------
    InputError
        When the initial population cannot meet ``spacing`` (the message says how many
        grasps break it).

    """
    k = fingers
    points, normals, ok = _draw(o, k, size, rng, spacing)
    if not np.all(ok):
        raise _spacing_error(int(np.sum(~ok)), size, k, spacing)
    scores, undecided = evaluate(points, normals)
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
            trial_s, unknown = evaluate(trial_p, trial_n)
        else:
            trial_s, unknown = np.full(batch, -np.inf), 0
            if np.any(valid):
                trial_s[valid], unknown = evaluate(trial_p[valid], trial_n[valid])
            rejected += int(np.sum(~valid))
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
    return Scored(
        np.concatenate(archive_p),
        np.concatenate(archive_n),
        np.concatenate(archive_s),
        np.array(history),
        used,
        rejected,
        undecided,
    )
