"""Hand-grasp synthesis judged by the benchmark: held shares on ten YCB objects, three hands.

    python benchmarks/bench_hand_search.py [--hands shadow allegro three_finger]
        [--objects NAME ...] [--budget 60] [--seed 0] [--workers 2] [--baselines]

For each hand (as its file is: no pre-grasp or approach given) and object, graspkit's search
(``synthesis.hand_search``: inferred priors, Gauss–Newton refinement, internal-force squeeze,
the staging of the best candidates replayed until 10 keep the object in place) makes
``--budget`` candidates and returns its best 10; their motion (pre-grasp, grasp, squeeze,
``HandSearchResult.records``) is replayed under ``sim.DexGraspBench()``, the benchmark's
protocol. Printed per hand and object: how many of the 10 held, whether the best held, the
deepest hand–object and hand–hand penetration of any returned posture, the search's and the
simulation's seconds, and held grasps per second end to end. The ``validated`` rows time the
search as a user makes held grasps: ``hand_search(..., top=budget, validate=True)``, every kept
candidate settled and simulated, only the held ones returned (held of simulated, held grasps
per second end to end). With ``--baselines`` two
baselines get the same time (their candidate counts set from a 4-candidate pilot): random
palm poses closed GraspIt!-style (``method="close"``, ``refine=0``) and the search as it was
before the refinement (``method="close"``, the neutral opening posture and the approach to the
fingertips' centroid, BODex's squeeze). Objects run in parallel on the Dask cluster the dataset
command uses (``--workers`` processes); the last line gives the wall time, beside BODex's 49
grasps per second on one RTX 3090.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from _common import test_hand

OBJECTS = (
    "005_tomato_soup_can",  # a can
    "009_gelatin_box",  # a box
    "025_mug",  # a mug
    "011_banana",  # a thin, banana-like object
    "056_tennis_ball",  # a ball
    "044_flat_screwdriver",  # a tool
    "013_apple",
    "006_mustard_bottle",
    "061_foam_brick",
    "077_rubiks_cube",
)
"""Ten YCB objects of different shapes and sizes."""

HANDS = ("shadow", "allegro", "three_finger")


def _replay(found, protocol) -> tuple[np.ndarray, float]:
    """Replay the returned grasps' own motion under the protocol."""
    from graspkit import sim

    if not found.grasps:
        return np.zeros(0, dtype=bool), 0.0
    start = time.perf_counter()
    result = sim.evaluate(found.records(), protocol=protocol, workers=1)
    return np.atleast_1d(result.success), time.perf_counter() - start


def _yes(flag: bool | None) -> str:
    """A table cell: yes, no, or - where it does not apply."""
    return "-" if flag is None else "yes" if flag else "no"


def _row(hand_name, object_name, method, found, held, search_s, sim_s) -> dict:
    """One line of the table."""
    deepest = max([0.0, *found.penetration]) * 1e3
    own = max([0.0, *found.self_penetration]) * 1e3
    return {
        "hand": hand_name,
        "object": object_name,
        "method": method,
        "candidates": found.evaluations,
        "returned": len(found.grasps),
        "held": int(held.sum()),
        "top1": bool(held[0]) if len(held) else False,
        "penetration_mm": deepest,
        "self_mm": own,
        "search_s": search_s,
        "sim_s": sim_s,
    }


def one(
    hand_name: str, object_name: str, budget: int, seed: int, baselines: bool, kp: float | None
) -> list:
    """Every method on one hand and object (runs in a Dask worker)."""
    from graspkit import objects, scene, sim, synthesis
    from graspkit.synthesis.hand_priors import hand_priors

    protocol = sim.DexGraspBench() if kp is None else sim.DexGraspBench(gains="file", kp=kp)
    label = "graspkit" if kp is None else f"file-kp{kp:g}"
    grasping = test_hand(hand_name)
    in_scene = scene.Scene(grasping, objects.load_ycb(object_name))
    start = time.perf_counter()
    found = synthesis.hand_search(
        in_scene, budget, seed=seed, top=10, protocol=protocol, workers=1
    )
    search_s = time.perf_counter() - start
    held, sim_s = _replay(found, protocol)
    rows = [_row(hand_name, object_name, label, found, held, search_s, sim_s)]
    start = time.perf_counter()  # end to end: every kept candidate validated, held ones out
    validated = synthesis.hand_search(
        in_scene, budget, seed=seed, top=budget, protocol=protocol, validate=True, workers=1
    )
    row = _row(hand_name, object_name, "validated", validated, np.zeros(0, dtype=bool), 0.0, 0.0)
    row.update(returned=validated.simulated, held=validated.held, top1=None)
    row["search_s"] = time.perf_counter() - start
    rows.append(row)
    if not baselines:
        return rows
    old = hand_priors(grasping)
    before = {
        "theta0": grasping.neutral_theta(),
        "approach": old.centre / np.linalg.norm(old.centre),
        "squeeze": "bodex",
    }
    others = (("random", {"refine": 0.0}), ("before", {"refine": 0.6, **before}))
    for method, options in others:
        options = {**options, "settle": False}
        start = time.perf_counter()
        synthesis.hand_search(in_scene, 4, seed=seed, top=10, method="close", **options)
        per_candidate = (time.perf_counter() - start) / 4
        count = max(4, round(search_s / per_candidate))
        start = time.perf_counter()
        other = synthesis.hand_search(
            in_scene, count, seed=seed, top=10, method="close", **options
        )
        spent = time.perf_counter() - start
        held, sim_s = _replay(other, protocol)
        rows.append(_row(hand_name, object_name, method, other, held, spent, sim_s))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hands", nargs="*", default=list(HANDS), choices=HANDS)
    parser.add_argument("--objects", nargs="*", default=list(OBJECTS))
    parser.add_argument("--budget", type=int, default=60, help="candidates per hand and object")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2, help="Dask worker processes")
    parser.add_argument("--baselines", action="store_true", help="also the two baselines")
    parser.add_argument(
        "--file-gains",
        type=float,
        metavar="KP",
        help="replay under DexGraspBench(gains='file', kp=KP) instead, a variant that is not "
        "the benchmark (for a hand file whose joint friction the standard ±3 N m cannot move)",
    )
    args = parser.parse_args()
    from graspkit.dataset.run import client

    jobs = [(h, o) for h in args.hands for o in args.objects]
    print(
        f"{len(args.hands)} hands x {len(args.objects)} objects, {args.budget} candidates each, "
        f"seed {args.seed}, {args.workers} Dask workers; top 10 replayed under DexGraspBench()"
    )
    start = time.perf_counter()
    with client(None, args.workers) as dask:
        futures = [
            dask.submit(
                one, h, o, args.budget, args.seed, args.baselines, args.file_gains, pure=False
            )
            for h, o in jobs
        ]
        rows = [row for future in futures for row in future.result()]
    wall = time.perf_counter() - start
    header = (
        f"{'hand':<13}{'object':<22}{'method':<10}{'cands':>6}{'held/ret':>10}{'top1':>6}"
        f"{'pen mm':>8}{'self mm':>8}{'search s':>10}{'sim s':>7}{'held/s':>8}"
    )
    print(header)
    for r in rows:
        rate = r["held"] / (r["search_s"] + r["sim_s"])
        print(
            f"{r['hand']:<13}{r['object']:<22}{r['method']:<10}{r['candidates']:>6}"
            f"{r['held']:>5}/{r['returned']:<4}{_yes(r['top1']):>6}"
            f"{r['penetration_mm']:>8.2f}{r['self_mm']:>8.2f}{r['search_s']:>10.1f}"
            f"{r['sim_s']:>7.1f}{rate:>8.3f}"
        )
    print()
    for method in dict.fromkeys(r["method"] for r in rows):
        for h in args.hands:
            mine = [r for r in rows if r["hand"] == h and r["method"] == method]
            held, returned = sum(r["held"] for r in mine), sum(r["returned"] for r in mine)
            seconds = sum(r["search_s"] + r["sim_s"] for r in mine)
            share = 100.0 * held / returned if returned else float("nan")
            rate = f"{held / seconds:.3f} held grasps/s per core"
            if method == "validated":
                print(
                    f"{method:<10}{h:<13} held {held} of {returned} simulated "
                    f"({share:.1f} %), {rate}"
                )
                continue
            top1 = sum(r["top1"] for r in mine)
            print(
                f"{method:<10}{h:<13} held {held}/{returned} returned ({share:.1f} %), best held "
                f"on {top1}/{len(mine)} objects, {rate}"
            )
    print(f"wall {wall:.0f} s on {args.workers} workers (BODex: 49 grasps/s on one RTX 3090)")


if __name__ == "__main__":
    main()
