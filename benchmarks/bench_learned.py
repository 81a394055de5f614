"""The learned proposer against the exact-only search, on YCB objects the network never saw.

For each of the 16 YCB objects the shipped model held out (its training record)
and each seed, ``synthesis.search`` runs twice on the same object with 3 hard fingers, μ = 0.5:

- exact only (``proposer="climb"``, the default): hill climbing on the metric, ``--budget``
  evaluations;
- learned (``proposer="learned"``): the network ranks ``--candidates`` random grasps (default
  ``synthesis.LEARNED_CANDIDATES`` per scored grasp), polishes the best, and the metric scores
  the ``--learned-budget`` it ranks highest.

Both are scored by the same metric (ε, L1, 8-edge cones, torque scale = the object's size),
which alone decides what each returns. Printed per object: the best ε and the top-10 mean of
each (mean over the seeds) and the wall time of each (PyTorch on ``--threads`` threads, 1 by
default: on a busy 2-core machine 2 threads made prediction 18 times slower).
Run: ``python benchmarks/bench_learned.py``.

``--busy`` times instead ``model.predict`` against exact ε (``quality.epsilon(cone="exact")``)
on random 3-contact grasps of the unit sphere, with and without another CPU-bound process (a
busy loop), predicting on the threads graspkit chooses (``learn.model.inference_threads``) and
on PyTorch's own count for every batch (as before that rule), and prints each ratio.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import time
import warnings

import numpy as np
import torch

import graspkit as gk
from graspkit import learn, objects, synthesis
from graspkit.learn import model as learned_model
from graspkit.statics import quality

SEEDS = (0, 1, 2)
"""Seeds of each search."""


def timed(o, seed: int, **options) -> tuple[float, float, float]:
    """Best ε, top-10 mean and seconds of one search."""
    began = time.perf_counter()
    found = synthesis.search(o, 3, model=gk.HardFinger(0.5), seed=seed, top=10, **options)
    return float(found.scores[0]), float(found.scores.mean()), time.perf_counter() - began


BUSY_SIZES = (1_500, 32_000)
"""Batches of ``--busy``."""

BUSY_REPEATS = 5
"""Timed runs of each in ``--busy``; the fastest counts."""


def spin() -> None:
    """Keep one core busy until terminated."""
    while True:
        pass


def fastest(run) -> float:
    """The least wall time of :data:`BUSY_REPEATS` calls of ``run``."""
    times = []
    for _ in range(BUSY_REPEATS):
        began = time.perf_counter()
        run()
        times.append(time.perf_counter() - began)
    return min(times)


def busy() -> None:
    """Prediction against exact ε, idle and beside a busy process, chosen threads and PyTorch's."""
    torch.set_num_threads(os.cpu_count() or 1)
    model = learn.load()
    rule = learned_model.SERIAL_COLUMNS
    print(
        f"{os.cpu_count()} cores; PyTorch's count {torch.get_num_threads()}; ratio = exact/predict"
    )
    for load in (False, True):
        spinner = multiprocessing.get_context("spawn").Process(target=spin, daemon=True)
        if load:
            spinner.start()
            time.sleep(1.0)
        for size in BUSY_SIZES:
            rng = np.random.default_rng(size)
            points = rng.normal(size=(size, 3, 3))
            points /= np.linalg.norm(points, axis=-1, keepdims=True)
            grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
            model.predict(grasp[:8])
            quality.epsilon(grasp[:8], cone="exact")
            exact = fastest(lambda g=grasp: quality.epsilon(g, cone="exact"))
            chosen = fastest(lambda g=grasp: model.predict(g))
            learned_model.SERIAL_COLUMNS = 0  # every batch on PyTorch's count
            try:
                theirs = fastest(lambda g=grasp: model.predict(g))
            finally:
                learned_model.SERIAL_COLUMNS = rule
            print(
                f"{'busy' if load else 'idle'} {size:>6} grasps: exact {exact * 1e3:8.1f} ms; "
                f"predict on {learned_model.inference_threads(size, 3)} thread(s) "
                f"{chosen * 1e3:7.2f} ms ({exact / chosen:6.1f}x), on "
                f"{torch.get_num_threads()} {theirs * 1e3:7.2f} ms ({exact / theirs:6.1f}x)"
            )
        if load:
            spinner.terminate()
            spinner.join()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=2000, help="exact-only evaluations")
    parser.add_argument("--learned-budget", type=int, default=1000, help="learned: evaluations")
    parser.add_argument("--candidates", type=int, help="learned: ranked grasps")
    parser.add_argument("--threads", type=int, default=1, help="PyTorch threads")
    parser.add_argument("--busy", action="store_true", help="predict against exact, loaded")
    args = parser.parse_args()
    if args.busy:
        busy()
        return
    torch.set_num_threads(args.threads)
    model = learn.load()
    names = model.training["held_out"]
    ranked = args.candidates or synthesis.LEARNED_CANDIDATES * args.learned_budget
    print(
        f"exact only: budget {args.budget}; learned: {ranked} candidates ranked, "
        f"{args.learned_budget} scored; seeds {SEEDS}; 3 x HardFinger(0.5)"
    )
    print(
        f"{'object':<22} {'exact: best':>11} {'top-10':>7} {'s':>6}   "
        f"{'learned: best':>13} {'top-10':>7} {'s':>6}"
    )
    rows = []
    for name in names:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gk.MeshRepairWarning)
            o = objects.load_ycb(name)
        synthesis.search(o, 3, budget=64, seed=99)  # warm: compile, mesh queries
        synthesis.search(o, 3, budget=64, seed=99, proposer="learned", learned=model)
        climb = [timed(o, s, budget=args.budget) for s in SEEDS]
        learned = [
            timed(
                o,
                s,
                budget=args.learned_budget,
                proposer="learned",
                learned=model,
                candidates=ranked,
            )
            for s in SEEDS
        ]
        c, m = np.mean(climb, axis=0), np.mean(learned, axis=0)
        rows.append((c, m))
        print(
            f"{name:<22} {c[0]:>11.4f} {c[1]:>7.4f} {c[2]:>6.2f}   "
            f"{m[0]:>13.4f} {m[1]:>7.4f} {m[2]:>6.2f}"
        )
    c, m = np.mean([r[0] for r in rows], axis=0), np.mean([r[1] for r in rows], axis=0)
    print(
        f"{'mean':<22} {c[0]:>11.4f} {c[1]:>7.4f} {c[2]:>6.2f}   "
        f"{m[0]:>13.4f} {m[1]:>7.4f} {m[2]:>6.2f}"
    )
    best = sum(r[1][0] >= r[0][0] for r in rows)
    top = sum(r[1][1] >= r[0][1] for r in rows)
    print(
        f"learned >= exact on {best} of {len(rows)} objects (best), {top} (top-10 mean), in "
        f"{m[2] / c[2]:.2f} of the wall time"
    )


if __name__ == "__main__":
    main()
