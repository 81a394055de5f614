"""Grasp datasets: per-metric cost, a 2-worker LocalCluster against one process, a million rows.

    python benchmarks/bench_dataset.py [--objects 4] [--per-object 250]
    python benchmarks/bench_dataset.py --million [--out /tmp/million]

Default: first the cost per grasp of each metric column on one batch of 1,000 random
three-finger hard-finger grasps (μ = 0.5) of a YCB object, each index called alone as
``graspkit.dataset`` calls it; then the same dataset (the first ``--objects`` YCB objects,
``--per-object`` grasps each, all metrics) made in this process (``scheduler="local"``) and on a
``LocalCluster`` of 2 single-threaded worker processes talking over loopback TCP: grasps per
second of each, their ratio, and the largest difference between the two datasets' rows. For
scale, the same 2-worker cluster runs a pure-Python loop twice at once against once here: the
most two processes can gain on this machine.

``--million``: 1,000,038 three-finger hard point grasps (12,821 per object) over the 78 YCB
objects, all metrics, on a 2-worker LocalCluster into ``--out`` (resumable: run it again to
finish an interrupted run); prints wall time, throughput and each worker's peak memory.
"""

from __future__ import annotations

import argparse
import math
import resource
import shutil
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import graspkit as gk
from graspkit import dataset, objects, synthesis
from graspkit.dataset import run
from graspkit.dataset.partitions import metrics
from graspkit.statics import quality

COST_BATCH = 1000
MILLION_PER_OBJECT = 12_821  # 78 × 12,821 = 1,000,038


def metric_costs(name: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gk.MeshRepairWarning)
        obj = objects.load_ycb(name)
    points, normals = synthesis.random_grasps(obj, 3, COST_BATCH, np.random.default_rng(0))
    grasp = gk.Grasp.from_normals(points, normals, gk.HardFinger(0.5), obj.center_of_mass)
    scale = obj.max_radius
    metrics(grasp[:4], scale, 8)  # compile the ε iteration before timing
    calls = {
        "closure (exact, margin=bound)": lambda: gk.force_closure(grasp, "exact", margin="bound"),
        "epsilon_exact": lambda: quality.epsilon(grasp, cone="exact", torque_scale=scale),
        "epsilon_linear": lambda: quality.epsilon(grasp, torque_scale=scale),
        "epsilon_linf": lambda: quality.epsilon(grasp, "Linf", torque_scale=scale),
        "min_friction": lambda: quality.min_friction(grasp),
        "volume": lambda: quality.volume(grasp, "L1", edges=8, torque_scale=scale),
        "sigma_min": lambda: quality.min_singular(grasp, scale),
        "isotropy": lambda: quality.isotropy(grasp, scale),
    }
    print(f"Cost per grasp of each column, {COST_BATCH} random grasps on {name}, one process:")
    total = 0.0
    for label, call in calls.items():
        began = time.perf_counter()
        call()
        per_grasp = (time.perf_counter() - began) / COST_BATCH
        total += per_grasp
        print(f"  {label:<32} {1e3 * per_grasp:9.3f} ms")
    print(f"  {'all':<32} {1e3 * total:9.3f} ms")
    hours = MILLION_PER_OBJECT * 78 * total / 2 / 3600
    print(f"  a million grasps at this cost on 2 cores: about {hours:.1f} h\n")


def spin(count: int) -> float:
    """Seconds of a pure-Python loop: what two processes on this machine's cores can do."""
    began = time.perf_counter()
    total = 0
    for i in range(count):
        total += i * i
    return time.perf_counter() - began


def machine_scaling() -> None:
    from dask.distributed import Client, LocalCluster

    count = 20_000_000
    alone = spin(count)
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=run.DASHBOARD
        ) as cluster,
        Client(cluster) as client,
    ):
        client.gather([client.submit(spin, 1000, pure=False) for _ in range(4)])
        both = client.gather([client.submit(spin, count, pure=False) for _ in range(2)])
    print(
        f"This machine: one pure-Python loop alone {alone:.2f} s, two at once on the 2 "
        f"workers {max(both):.2f} s: two processes do {2 * alone / max(both):.2f}x the work "
        "of one\n"
    )


def max_difference(a, b) -> float:
    worst = 0.0
    for name in a.column_names:
        left, right = a[name].to_pylist(), b[name].to_pylist()
        if a.schema.field(name).type.equals(b.schema.field(name).type) and name in (
            "mu",
            "torsional",
            *dataset.schema.METRICS,
        ):
            x, y = np.array(left, dtype=float), np.array(right, dtype=float)
            if not np.array_equal(np.isnan(x), np.isnan(y)):
                return math.inf
            both = ~np.isnan(x)
            worst = max(worst, float(np.max(np.abs(x[both] - y[both]), initial=0.0)))
        elif left != right:
            return math.inf
    return worst


def compare(count: int, per_object: int) -> None:
    names = objects.ycb_names()[:count]
    paths = [objects.ycb_path(name) for name in names]
    chunk = max(1, per_object // 4)
    work = Path(tempfile.mkdtemp(prefix="bench_dataset_"))
    try:
        runs = {}
        for label, options in (
            ("one process", {"scheduler": "local"}),
            ("LocalCluster, 2 workers", {"workers": 2}),
        ):
            began = time.perf_counter()
            dataset.generate(
                paths,
                work / label.split()[0],
                per_object=per_object,
                chunk=chunk,
                progress=False,
                **options,
            )
            seconds = time.perf_counter() - began
            runs[label] = (seconds, dataset.read(work / label.split()[0]))
        grasps = count * per_object
        print(
            f"{grasps} grasps ({count} YCB objects x {per_object}, partitions of {chunk}), "
            "all metrics:"
        )
        for label, (seconds, _) in runs.items():
            print(f"  {label:<26} {seconds:7.1f} s  {grasps / seconds:7.1f} grasps/s")
        (one, a), (two, b) = runs.values()
        print(f"  ratio (2 workers / one process): {one / two:.2f}x")
        print(f"  largest difference between the rows: {max_difference(a, b):g}")
    finally:
        shutil.rmtree(work)


def million(out: Path) -> None:
    from dask.distributed import Client, LocalCluster

    began = time.perf_counter()
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=run.DASHBOARD
        ) as cluster,
        Client(cluster) as client,
    ):
        summary = dataset.generate(
            "ycb",
            out,
            per_object=MILLION_PER_OBJECT,
            scheduler=cluster.scheduler_address,
            progress=True,
        )
        peaks = client.run(lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
    seconds = time.perf_counter() - began
    print(summary.table())
    print(
        f"\n{summary.grasps:,} grasps in {summary.complete} of {summary.partitions} partitions; "
        f"this run computed {summary.computed_rows:,} in {seconds:.0f} s "
        f"({seconds / 3600:.2f} h): {summary.computed_rows / seconds:.1f} grasps/s on 2 workers"
    )
    for address, kilobytes in sorted(peaks.items()):
        print(f"  peak memory of worker {address}: {kilobytes / 1024:.0f} MiB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=4)
    parser.add_argument("--per-object", type=int, default=250)
    parser.add_argument("--million", action="store_true")
    parser.add_argument("--out", type=Path, default=Path("/tmp/million"))
    args = parser.parse_args()
    if args.million:
        million(args.out)
        return
    metric_costs("005_tomato_soup_can")
    machine_scaling()
    compare(args.objects, args.per_object)


if __name__ == "__main__":
    main()
