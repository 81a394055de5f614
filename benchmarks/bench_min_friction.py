"""min_friction against the per-μ loop it replaced, on the same grasps in one process.

    python benchmarks/bench_min_friction.py [--grasps 1000] [--object 5]

Grasps: ``synthesis.random_grasps(obj, 3, grasps, 0)`` on the YCB object ``ycb_names()[object]``,
three hard fingers. The baseline is the search min_friction used before (kept here, values
only): the infinite-friction grasp, μ = 0, doubling, then plain bisection to
``FRICTION_TOL``, every trial one ``force_closure(·, cone="exact")`` call per distinct μ, each
on a batch of one once the grasps' brackets differ. Each path is timed once (the baseline
takes tens of milliseconds per grasp), after a warm-up call on a few grasps. Prints both
costs per grasp, their ratio, whether the ``inf``/NaN answers are the same grasps, and the
largest difference of the finite values relative to ``max(1, μ)``.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import graspkit as gk
from graspkit import objects, synthesis
from graspkit.statics.closure import ClosureStatus, force_closure
from graspkit.statics.friction import (
    MAX_DOUBLINGS,
    _certified_mu,
    _finite_forces,
    _models_at,
    infinite_friction_grasp,
)
from graspkit.tolerances import FRICTION_TOL


def per_mu_loop(grasp: gk.Grasp, tol: float = FRICTION_TOL) -> np.ndarray:
    """The previous min_friction (flat batch, values only): force_closure per distinct μ."""
    count = grasp.batch_shape[0]
    value = np.full(count, np.nan)
    lower, upper = np.full(count, -np.inf), np.full(count, np.inf)
    low_band, high_band = np.full(count, np.inf), np.full(count, -np.inf)

    def decide(rows: np.ndarray, mus: np.ndarray) -> np.ndarray:
        status = np.empty(rows.size, dtype=object)
        for mu in np.unique(mus):
            chosen = np.flatnonzero(mus == mu)
            result = force_closure(grasp[rows[chosen]].with_models(_models_at(grasp, mu)))
            for local, (slot, row) in enumerate(zip(chosen, rows[chosen], strict=True)):
                outcome = status[slot] = result.status[local]
                if outcome == ClosureStatus.CLOSURE:
                    upper[row] = min(upper[row], mu)
                elif outcome == ClosureStatus.NOT_CLOSURE:
                    lower[row] = max(lower[row], mu)
                else:
                    low_band[row], high_band[row] = min(low_band[row], mu), max(high_band[row], mu)
        return status

    def bisect(active: np.ndarray) -> None:
        while active.size:
            low, up = lower[active], upper[active]
            width = tol * np.maximum(1.0, up)
            left_end = np.clip(low_band[active], low, up)
            right_start = np.clip(high_band[active], low, up)
            left, right = 0.5 * (low + left_end), 0.5 * (right_start + up)
            do_left = (left_end - low > width) & (left > low) & (left < left_end)
            do_right = (up - right_start > width) & (right > right_start) & (right < up)
            do_right &= ~(do_left & (right == left))
            done = active[~(do_left | do_right)]
            value[done] = upper[done]
            if not (do_left | do_right).any():
                return
            rows = np.concatenate([active[do_left], active[do_right]])
            decide(rows, np.concatenate([left[do_left], right[do_right]]))
            active = active[do_left | do_right]

    infinite, groups = infinite_friction_grasp(grasp)
    limit = force_closure(infinite)
    limit_status = np.asarray(limit.status, dtype=object)
    value[limit_status == ClosureStatus.NOT_CLOSURE] = np.inf
    closable = np.flatnonzero(limit_status == ClosureStatus.CLOSURE)
    forces = _finite_forces(infinite[closable], groups, limit.internal_force[closable], grasp)
    certified = _certified_mu(grasp, forces)
    zero = decide(closable, np.zeros(closable.size))
    value[closable[zero == ClosureStatus.CLOSURE]] = 0.0
    keep = zero == ClosureStatus.NOT_CLOSURE
    active, trial = closable[keep], np.where(certified[keep] > 0.0, 2.0 * certified[keep], 1.0)
    for _ in range(MAX_DOUBLINGS):
        if not active.size:
            break
        pending = decide(active, trial) != ClosureStatus.CLOSURE
        bisect(active[~pending])
        active, trial = active[pending], 2.0 * trial[pending]
    return value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=1000)
    parser.add_argument("--object", type=int, default=5)
    args = parser.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the mesh repair notes of the YCB loader
        obj = objects.load_ycb(objects.ycb_names()[args.object])
    points, normals = synthesis.random_grasps(obj, 3, args.grasps, 0)
    grasps = gk.Grasp.from_normals(points, normals, gk.HardFinger(0.5))

    per_mu_loop(grasps[:3])
    gk.quality.min_friction(grasps[:3])
    start = time.perf_counter()
    old = per_mu_loop(grasps)
    old_time = time.perf_counter() - start
    start = time.perf_counter()
    new = gk.quality.min_friction(grasps)
    new_time = time.perf_counter() - start

    count = args.grasps
    print(f"{count} grasps, 3 hard fingers on {objects.ycb_names()[args.object]}")
    print(f"per-μ loop (before): {1e3 * old_time / count:8.2f} ms/grasp")
    print(f"min_friction (now):  {1e3 * new_time / count:8.2f} ms/grasp")
    print(f"ratio: {old_time / new_time:.1f}x")
    same = np.array_equal(np.isposinf(old), np.isposinf(new))
    same &= np.array_equal(np.isnan(old), np.isnan(new))
    finite = np.isfinite(old) & np.isfinite(new)
    difference = np.abs(old[finite] - new[finite]) / np.maximum(1.0, old[finite])
    print(f"same inf/NaN grasps: {same}; {int(finite.sum())} finite values")
    print(f"largest difference / max(1, μ): {difference.max(initial=0.0):.3g}")


if __name__ == "__main__":
    main()
