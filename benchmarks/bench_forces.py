"""Batched contact_forces against the per-grasp loop, on the same grasps in one process.

    python benchmarks/bench_forces.py [--grasps 2000] [--random-loads]

Grasps: those of ``bench_quality.random_grasps`` (4 hard fingers, μ = 0.5, at random points of
the unit sphere with inward normals −p + 0.3·N(0, I)). Load: ``w = (0, 0, −1, 0, 0, 0)``, the
wrench the contacts apply (``--random-loads``: one N(0, I) wrench per grasp); ``max_normal``
is 1. The baseline is graspkit's own per-grasp path (``contact_forces`` on each single grasp,
one Clarabel solve each); the batched call is one ``contact_forces`` on the whole batch.
Linearised cones have 8 edges. Every timing is the best of five calls after a warm-up call
(the per-grasp loop: one call after a warm-up). Prints both throughputs, their ratio,
whether the statuses are identical, the largest difference of the values, and how many
answers the batched call left to Clarabel.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import graspkit as gk
from _common import random_grasps, timed

EDGES = 8
LINEAR_OBJECTIVES = ("min_normal_sum", "min_max_normal", "max_margin", None)
EXACT_OBJECTIVES = (None, "min_normal_sum", "min_max_normal", "max_margin", "min_norm")


def per_grasp_loop(
    grasps: gk.Grasp, wrench: np.ndarray, objective: str | None, cone: str
) -> list[gk.ForceResult]:
    """``contact_forces`` on each grasp alone."""
    return [
        gk.contact_forces(grasps[i], wrench[i], objective, cone, edges=EDGES)
        for i in range(grasps.batch_shape[0])
    ]


def compare(
    grasps: gk.Grasp, wrench: np.ndarray, objective: str | None, cone: str
) -> tuple[float, float]:
    """Time both paths, print the comparison; return the ratio and max relative difference."""
    count = grasps.batch_shape[0]
    singles, base_time = timed(per_grasp_loop, grasps, wrench, objective, cone, repeat=1)
    batched, fast_time = timed(
        gk.contact_forces, grasps, wrench, objective, cone, edges=EDGES, repeat=5
    )
    statuses = np.array([single.status for single in singles], dtype=object)
    feasible = statuses == gk.ForceStatus.FEASIBLE
    same = int(np.sum(statuses == batched.status))
    if objective is None:
        difference = "no objective value"
        relative = 0.0
    else:
        values = np.array([single.value for single in singles])
        delta = np.abs(values[feasible] - batched.value[feasible])
        relative = float(np.max(delta / np.maximum(1.0, np.abs(values[feasible])), initial=0.0))
        difference = (
            f"max |value difference| {np.max(delta, initial=0.0):.2e} (relative {relative:.1e})"
        )
    solver = np.asarray(batched.solver_status).astype(str)
    left = int(np.sum(~np.char.startswith(solver, "batched LP")))
    cones = "exact cones" if cone == "exact" else f"linearised cones ({EDGES} edges)"
    ratio = base_time / fast_time
    print(f"contact forces, {cones}, objective {objective}, {count} grasps")
    print(f"  per-grasp loop  {count / base_time:10.0f} grasps/s  ({base_time:.3f} s)")
    print(f"  batched         {count / fast_time:10.0f} grasps/s  ({fast_time:.3f} s)")
    print(f"  ratio           {ratio:10.1f} x")
    print(
        f"  identical statuses: {same}/{count} ({np.mean(feasible):.1%} feasible); {difference}; "
        f"all verify: {bool(np.all(batched.verify()))}; {left} left to Clarabel"
    )
    return ratio, relative


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=2000)
    parser.add_argument("--random-loads", action="store_true")
    args = parser.parse_args()
    print(f"cores: {os.cpu_count()} (the LPs run in one thread); numpy {np.__version__}")
    grasps = random_grasps(args.grasps)
    if args.random_loads:
        wrench = np.random.default_rng(1).normal(size=(args.grasps, 6))
    else:
        wrench = np.broadcast_to(np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]), (args.grasps, 6))
    summary = []
    for objective in LINEAR_OBJECTIVES:
        summary.append(("linear", objective, *compare(grasps, wrench, objective, "linear")))
    for objective in EXACT_OBJECTIVES:
        summary.append(("exact", objective, *compare(grasps, wrench, objective, "exact")))
    print("summary (ratio, max relative value difference):")
    for cone, objective, ratio, relative in summary:
        print(f"  {cone:6} {objective!s:15} {ratio:7.1f} x  {relative:.1e}")


if __name__ == "__main__":
    main()
