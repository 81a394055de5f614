"""``graspkit sample`` and ``graspkit search``: grasps on meshes."""

from __future__ import annotations

import argparse
import json

from graspkit.cli.common import plot

SAMPLE_CHUNK = 200
"""Grasps scored per batched call of ``graspkit sample`` (the progress bar's step)."""


def sample(args: argparse.Namespace) -> int:
    """``graspkit sample MESH``: sample and score grasps, write a Parquet table."""
    import numpy as np

    from graspkit import synthesis
    from graspkit.geometry.objects import load
    from graspkit.io.grasp_table import write_grasp_table
    from graspkit.io.progress import progress
    from graspkit.statics import quality
    from graspkit.statics.contact import HardFinger
    from graspkit.statics.grasp import Grasp
    from graspkit.validation import check_positive_int

    count = check_positive_int(args.n, "-n")
    fingers = check_positive_int(args.fingers, "--fingers", 2)
    obj = load(args.mesh)
    model = HardFinger(args.mu)
    if fingers == 2:
        pairs = synthesis.antipodal(obj, count, args.mu, seed=args.seed)
        points, normals = pairs.positions, pairs.normals
    else:
        rng = np.random.default_rng(args.seed)
        points, normals = synthesis.random_grasps(obj, fingers, count, rng, args.min_spacing)
    scale = obj.max_radius
    rows: dict[str, list] = {"epsilon": [], "volume": [], "min_singular": [], "isotropy": []}
    chunks = [
        slice(s, min(s + SAMPLE_CHUNK, len(points))) for s in range(0, len(points), SAMPLE_CHUNK)
    ]
    for chunk in progress(chunks, [c.stop - c.start for c in chunks], "scoring"):
        grasp = Grasp.from_normals(points[chunk], normals[chunk], model, obj.center_of_mass)
        rows["epsilon"].append(np.atleast_1d(quality.epsilon(grasp, torque_scale=scale)))
        rows["volume"].append(np.atleast_1d(quality.volume(grasp, torque_scale=scale)))
        rows["min_singular"].append(np.atleast_1d(quality.min_singular(grasp, scale)))
        rows["isotropy"].append(np.atleast_1d(quality.isotropy(grasp, scale)))
    metrics = {key: np.concatenate(values) for key, values in rows.items()}
    write_grasp_table(args.out, points, normals, metrics, mu=args.mu, torque_scale=scale)
    best = int(np.argmax(metrics["epsilon"]))
    print(
        f"{len(points)} grasps on {args.mesh} ({fingers} fingers, mu {args.mu:g}, torque scale "
        f"{scale:.4g} m): {np.mean(metrics['epsilon'] > 0):.1%} force closure, best epsilon "
        f"{metrics['epsilon'][best]:.4g}; wrote {args.out}"
    )
    return 0


def search(args: argparse.Namespace) -> int:
    """``graspkit search MESH``: search for the best grasps and print them ranked."""
    from graspkit import synthesis
    from graspkit.geometry.objects import load
    from graspkit.io.report import search_table
    from graspkit.statics.contact import HardFinger

    obj = load(args.mesh)
    result = synthesis.search(
        obj,
        fingers=args.fingers,
        model=HardFinger(args.mu),
        budget=args.budget,
        seed=args.seed,
        min_spacing=args.min_spacing,
        top=args.top,
    )
    rows = [
        {"epsilon": float(score), "contacts": result.grasps.positions[i].tolist()}
        for i, score in enumerate(result.scores)
    ]
    if args.plot:
        plot(args.plot, "grasp", result.grasps[0], obj)
    if args.json:
        print(json.dumps({"torque_scale": result.torque_scale, "grasps": rows}, indent=2))
    else:
        print(search_table(args.mesh, result))
    return 0
