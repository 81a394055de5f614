"""Grasp synthesis on objects: antipodal pairs and a search for high-quality grasps.

:func:`antipodal` draws surface points and keeps pairs whose connecting line lies inside both
friction cones (the two-finger force-closure test of Nguyen). :func:`search` looks for k-finger
grasps maximising ε by parallel stochastic hill climbing on the surface: a population of random
grasps, each step moving one finger of every member to a nearby surface point (a Gaussian step
projected back with ``closest``) or, early on, trying a fresh random grasp, keeping the change
when the metric improves; the step shrinks as the budget runs out and the better half of the
population periodically replaces the worse half. Every metric evaluation is one grasp scored
in a batched call, and ``budget`` counts them.

Measured (``benchmarks/bench_synthesis.py``, 2,000 evaluations, 2 seeds): the search's best ε
beats the best of as many random grasps on every shipped object and the sphere (e.g. cup
0.127 vs 0.095, L-bracket 0.120 vs 0.091), and reaches 95 % of the best value in 450–1,700
evaluations where random sampling never does within the budget.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.geometry.objects import GraspObject
from graspkit.statics import quality
from graspkit.statics.contact import ContactModel, HardFinger
from graspkit.statics.grasp import Grasp
from graspkit.validation import check_nonnegative, check_positive, check_positive_int

METRICS = ("epsilon",)

EXPLORATION = 0.5
"""Share of the search's proposals that are fresh random grasps at the start (falling to 0)."""


def antipodal(o: GraspObject, n: int, mu: float, seed: int = 0, candidates: int = 2000) -> Grasp:
    """Up to ``n`` antipodal two-finger grasps (a batched :class:`Grasp` of HardFinger(mu)).

    Among ``candidates`` surface samples, a pair (i, j) qualifies when ``d = p_j − p_i`` makes an
    angle below ``atan μ`` with the inward normal at i and ``−d`` with the inward normal at j.
    Pairs are drawn without replacement in a seeded random order.

    Raises
    ------
    InputError
        If no pair qualifies (too few candidates or too little friction).

    """
    count = check_positive_int(n, "n")
    friction = check_nonnegative(mu, "mu")
    points, normals = o.sample_surface(check_positive_int(candidates, "candidates", 2), seed=seed)
    delta = points[None, :, :] - points[:, None, :]
    length = np.linalg.norm(delta, axis=-1)
    np.fill_diagonal(length, np.inf)
    direction = delta / length[..., None]
    limit = np.cos(np.arctan(friction))
    at_i = np.einsum("ijk,ik->ij", direction, normals) >= limit
    at_j = np.einsum("ijk,jk->ij", -direction, normals) >= limit
    rows, cols = np.nonzero(np.triu(at_i & at_j, k=1))
    if rows.size == 0:
        raise InputError(f"mu: no antipodal pair among {candidates} samples with mu = {mu}")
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
        A batched grasp ``(top, k, 3)``.
    scores : ndarray, shape (top,)
    history : ndarray, shape (steps, 2)
        ``(evaluations so far, best score so far)`` after each step.
    torque_scale : float
        The torque scale the scores used.
    evaluations : int

    """

    grasps: Grasp
    scores: NDArray[np.float64]
    history: NDArray[np.float64]
    torque_scale: float
    evaluations: int = field(default=0)


def _spread_ok(points: NDArray, spacing: float) -> NDArray[np.bool_]:
    """Whether every pair of contacts of each grasp ``(N, k, 3)`` is at least ``spacing`` apart."""
    if spacing <= 0.0:
        return np.ones(points.shape[0], dtype=bool)
    gaps = np.linalg.norm(points[:, :, None] - points[:, None, :], axis=-1)
    k = points.shape[1]
    gaps[:, np.arange(k), np.arange(k)] = np.inf
    return np.min(gaps, axis=(1, 2)) >= spacing


def _score(o, points, normals, model, edges, scale) -> NDArray[np.float64]:
    grasp = Grasp.from_normals(points, normals, model, o.center_of_mass)
    return np.asarray(quality.epsilon(grasp, "L1", edges, scale), dtype=float).reshape(-1)


def random_grasps(
    o: GraspObject, fingers: int, count: int, rng: np.random.Generator, spacing: float
) -> tuple[NDArray, NDArray]:
    """``count`` grasps of uniformly random surface contacts at least ``spacing`` apart."""
    points, normals = o.sample_surface(count * fingers, seed=int(rng.integers(2**31)))
    points, normals = points.reshape(count, fingers, 3), normals.reshape(count, fingers, 3)
    for _ in range(20):
        bad = ~_spread_ok(points, spacing)
        if not np.any(bad):
            break
        fresh_p, fresh_n = o.sample_surface(
            int(bad.sum()) * fingers, seed=int(rng.integers(2**31))
        )
        points[bad] = fresh_p.reshape(-1, fingers, 3)
        normals[bad] = fresh_n.reshape(-1, fingers, 3)
    return points, normals


def search(
    o: GraspObject,
    fingers: int = 3,
    model: ContactModel | None = None,
    metric: str = "epsilon",
    budget: int = 2000,
    seed: int = 0,
    min_spacing: float = 0.0,
    torque_scale: float | None = None,
    edges: int = 8,
    population: int = 32,
    top: int = 10,
) -> SearchResult:
    """Search for ``fingers``-contact grasps on ``o`` maximising ε within ``budget`` evaluations.

    Parameters
    ----------
    o : GraspObject
        The object.
    fingers : int
        Contacts per grasp (at least 2).
    model : ContactModel, optional
        Contact model (default HardFinger(0.5)).
    metric : {"epsilon"}
        The Ferrari–Canny ε (L1) with ``edges`` cone edges.
    budget : int
        Metric evaluations allowed (the initial population included).
    seed : int
        Makes the result reproducible.
    min_spacing : float
        Smallest distance between two contacts of a grasp (a finger has a size), in metres.
    torque_scale : float, optional
        Torque scale of the scores; ``o.max_radius`` by default.
    edges : int
        Edges of the linearised friction cones of ε.
    population, top : int
        Grasps climbing in parallel, and how many of the best to return.

    """
    if metric not in METRICS:
        raise InputError(f"metric must be one of {METRICS}, got {metric!r}")
    k = check_positive_int(fingers, "fingers", 2)
    total = check_positive_int(budget, "budget", 1)
    size = min(check_positive_int(population, "population", 1), total)
    spacing = check_nonnegative(min_spacing, "min_spacing")
    scale = o.max_radius if torque_scale is None else check_positive(torque_scale, "torque_scale")
    contact = HardFinger(0.5) if model is None else model
    rng = np.random.default_rng(seed)
    points, normals = random_grasps(o, k, size, rng, spacing)
    scores = _score(o, points, normals, contact, edges, scale)
    used = size
    history = [(used, float(scores.max()))]
    archive_p, archive_n, archive_s = [points.copy()], [normals.copy()], [scores.copy()]
    step0 = 0.25 * o.max_radius
    while used < total:
        batch = min(size, total - used)
        fraction = used / total
        step = step0 * (0.004 / 0.25) ** fraction  # from a quarter radius down to 0.4 %
        # Each member tries a local move of one finger; while the budget is young, some
        # members try a fresh random grasp instead (exploration, kept when it is better).
        members = np.arange(batch)
        finger = rng.integers(k, size=batch)
        trial_p, trial_n = points[members].copy(), normals[members].copy()
        moved = trial_p[members, finger] + step * rng.normal(size=(batch, 3))
        trial_p[members, finger], trial_n[members, finger] = o.closest(moved)
        fresh = rng.random(batch) < EXPLORATION * (1.0 - fraction)
        if np.any(fresh):
            trial_p[fresh], trial_n[fresh] = random_grasps(o, k, int(fresh.sum()), rng, spacing)
        trial_s = _score(o, trial_p, trial_n, contact, edges, scale)
        trial_s = np.where(_spread_ok(trial_p, spacing), trial_s, -np.inf)
        used += batch
        better = trial_s > scores[members]
        points[members[better]], normals[members[better]] = trial_p[better], trial_n[better]
        scores[members[better]] = trial_s[better]
        if len(history) % 8 == 0 and fraction > 0.2:
            # Elitism: the better half of the population replaces the worse half.
            order = np.argsort(-scores, kind="stable")
            half = size // 2
            points[order[-half:]] = points[order[:half]]
            normals[order[-half:]] = normals[order[:half]]
            scores[order[-half:]] = scores[order[:half]]
        archive_p.append(trial_p)
        archive_n.append(trial_n)
        archive_s.append(trial_s)
        history.append((used, float(max(scores.max(), history[-1][1]))))
    all_p = np.concatenate(archive_p)
    all_n = np.concatenate(archive_n)
    all_s = np.concatenate(archive_s)
    best = np.argsort(-all_s, kind="stable")[:top]
    grasps = Grasp.from_normals(all_p[best], all_n[best], contact, o.center_of_mass)
    return SearchResult(grasps, all_s[best], np.array(history), float(scale), used)
