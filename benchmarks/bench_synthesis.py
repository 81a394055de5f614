"""Grasp search against random sampling: best ε against metric evaluations, same budgets.

    python benchmarks/bench_synthesis.py [--budget 3000] [--seeds 3]

On each shipped object (examples/objects) and a sphere: the best ε so far after each batch for
``synthesis.search`` and for random 3-finger grasps (HardFinger(0.5), torque scale = max radius),
averaged over seeds; prints both curves, and how many evaluations each needs to reach 95 % of the
best value either found. Grasps whose force closure is undecided (ε NaN) count as evaluations
that found nothing, for both methods.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import graspkit as gk
from graspkit import objects, synthesis

OBJECTS = Path(__file__).resolve().parent.parent / "examples" / "objects"
CHECKPOINTS = (100, 250, 500, 1000, 2000, 3000)


def random_curve(obj, budget: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    points, normals = synthesis.random_grasps(obj, 3, budget, rng, 0.0)
    grasp = gk.Grasp.from_normals(points, normals, gk.HardFinger(0.5), obj.center_of_mass)
    scores = np.atleast_1d(gk.quality.epsilon(grasp, torque_scale=obj.max_radius))
    return np.fmax.accumulate(scores)  # an undecided grasp (ε NaN) does not count


def search_curve(obj, budget: int, seed: int) -> np.ndarray:
    result = synthesis.search(obj, fingers=3, budget=budget, seed=seed)
    curve = np.zeros(budget)
    for used, best in result.history:
        curve[int(used) - 1 :] = best
    return np.maximum.accumulate(curve)


def first_reach(curve: np.ndarray, level: float) -> float:
    """Evaluations until ``curve`` first reaches ``level`` (inf: never within the budget)."""
    hits = np.flatnonzero(curve >= level)
    return float(hits[0] + 1) if hits.size else np.inf


def evaluations_to(curve: np.ndarray, level: float) -> str:
    reach = first_reach(curve, level)
    return str(int(reach)) if np.isfinite(reach) else "never"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=3000)
    parser.add_argument("--seeds", type=int, default=3)
    args = parser.parse_args()
    shapes = {p.stem: objects.load(p) for p in sorted(OBJECTS.glob("*.stl"))}
    shapes["sphere"] = objects.Sphere(0.05)
    marks = [c for c in CHECKPOINTS if c <= args.budget]
    print(f"best epsilon after N evaluations (mean of {args.seeds} seeds)")
    print(f"{'object':>10} {'method':>7} " + " ".join(f"{c:>8}" for c in marks) + "   to 95%")
    wins = 0
    start = time.perf_counter()
    for name, obj in shapes.items():
        random = np.mean([random_curve(obj, args.budget, s) for s in range(args.seeds)], axis=0)
        found = np.mean([search_curve(obj, args.budget, s) for s in range(args.seeds)], axis=0)
        level = 0.95 * max(random[-1], found[-1])
        for label, curve in (("random", random), ("search", found)):
            values = " ".join(f"{curve[c - 1]:8.4f}" for c in marks)
            print(f"{name:>10} {label:>7} {values}   {evaluations_to(curve, level):>6}")
        wins += found[-1] > random[-1]
        need_random, need_search = first_reach(random, level), first_reach(found, level)
        print(f"{'':>10} evaluations to 95%: random / search = {need_random / need_search:.1f}")
    print(
        f"search beat random on {wins}/{len(shapes)} objects ({time.perf_counter() - start:.0f} s)"
    )


if __name__ == "__main__":
    main()
