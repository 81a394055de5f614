"""``graspkit sample`` and ``graspkit search``: grasps on meshes."""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING

from graspkit.cli.common import batches, check_plot, plot, progress_bar, warn_not_computable

SAMPLE_BATCH = 200
"""Most grasps scored per batched call of ``graspkit sample``."""

if TYPE_CHECKING:
    from graspkit.geometry.objects import MeshObject


def load_mesh(path: str) -> MeshObject:
    """Load ``path`` with ``repair=True``; say each repair or estimate on standard error.

    Parameters
    ----------
    path : str
        The mesh file.

    Returns
    -------
    MeshObject
        The mesh, an open one mended by trimesh's repairs or with a convex-hull estimate of
        its mass properties (``graspkit.geometry.objects.meshes``, "Repairing open meshes").

    """
    import warnings

    from graspkit.errors import MeshRepairWarning
    from graspkit.geometry.objects import load

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshRepairWarning)
        obj = load(path, repair=True)
    for warning in caught:
        if issubclass(warning.category, MeshRepairWarning):
            print(f"graspkit: warning: {warning.message}", file=sys.stderr)
        else:
            warnings.warn_explicit(
                warning.message, warning.category, warning.filename, warning.lineno
            )
    return obj


def sample(args: argparse.Namespace) -> int:
    """``graspkit sample MESH``: sample and score grasps, write the table.

    Parameters
    ----------
    args : argparse.Namespace
        ``mesh``, ``fingers``, ``mu``, ``n``, ``edges``, ``seed``, ``min_spacing``, ``out``,
        ``json``.

    Returns
    -------
    int
        0, or 1 when some ε is not computable.

    """
    import numpy as np

    from graspkit import synthesis
    from graspkit.io.format import json_number, number
    from graspkit.io.tables import check_output, grasp_columns, write_table
    from graspkit.statics import quality
    from graspkit.statics.contact import contact_model
    from graspkit.statics.grasp import Grasp

    check_output(args.out)
    obj = load_mesh(args.mesh)
    model = contact_model("hard", args.mu, where="--mu")
    if args.fingers == 2:
        pairs = synthesis.antipodal(
            obj, args.n, args.mu, seed=args.seed, min_spacing=args.min_spacing
        )
        points, normals = pairs.positions, pairs.normals
    else:
        rng = np.random.default_rng(args.seed)
        points, normals = synthesis.random_grasps(obj, args.fingers, args.n, rng, args.min_spacing)
    scale = obj.max_radius
    parts: dict[str, list] = {"epsilon": [], "volume": [], "min_singular": [], "isotropy": []}
    with progress_bar(len(points), "scoring") as bar:
        for batch in batches(range(len(points)), bar, SAMPLE_BATCH):
            chunk = slice(batch.start, batch.stop)
            grasp = Grasp.from_normals(points[chunk], normals[chunk], model, obj.center_of_mass)
            edges = args.edges
            parts["epsilon"].append(quality.epsilon(grasp, "L1", edges=edges, torque_scale=scale))
            parts["volume"].append(quality.volume(grasp, "L1", edges=edges, torque_scale=scale))
            parts["min_singular"].append(quality.min_singular(grasp, scale))
            parts["isotropy"].append(quality.isotropy(grasp, scale))
    metrics = {
        key: np.concatenate([np.atleast_1d(v) for v in values]) for key, values in parts.items()
    }
    write_table(
        args.out,
        grasp_columns(points, normals, metrics),
        {"mu": args.mu, "torque_scale": scale, "edges": args.edges, "seed": args.seed},
    )
    epsilons = metrics["epsilon"]
    computable = np.isfinite(epsilons)
    best = float(np.max(epsilons[computable])) if computable.any() else float("nan")
    closure = float(np.mean(epsilons[computable] > 0)) if computable.any() else float("nan")
    if args.json:
        summary = {
            "mesh": args.mesh,
            "grasps": len(points),
            "fingers": args.fingers,
            "mu": args.mu,
            "torque_scale": scale,
            "force_closure_fraction": json_number(closure),
            "best_epsilon": json_number(best),
            "not_computable": int(np.count_nonzero(~computable)),
            "min_spacing": args.min_spacing,
            "out": args.out,
        }
        print(json.dumps(summary, indent=2, allow_nan=False))
    else:
        share = number(100 * closure, 4, unit="%") if np.isfinite(closure) else number(closure)
        print(
            f"{len(points)} grasps on {args.mesh} ({args.fingers} fingers, mu {args.mu:g}, "
            f"torque scale {number(scale, 4)} m): {share} force closure, best epsilon "
            f"{number(best, 4)}; wrote {args.out}"
        )
    return warn_not_computable(int(np.count_nonzero(~computable)), len(points), "epsilon values")


def search(args: argparse.Namespace) -> int:
    """``graspkit search MESH``: search for the best grasps and print them ranked.

    Parameters
    ----------
    args : argparse.Namespace
        ``mesh``, ``fingers``, ``mu``, ``budget``, ``top``, ``edges``, ``seed``,
        ``min_spacing``, ``proposer``, ``out``, ``plot``, ``json``.

    Returns
    -------
    int
        0, or 1 when no grasp's ε is computable.

    """
    import numpy as np

    from graspkit import synthesis
    from graspkit.io.format import json_number
    from graspkit.io.report import search_table
    from graspkit.io.tables import check_output, grasp_columns, write_table
    from graspkit.statics.contact import contact_model

    if args.out:
        check_output(args.out)
    check_plot(args.plot)
    obj = load_mesh(args.mesh)
    with progress_bar(args.budget, "searching") as bar:
        result = synthesis.search(
            obj,
            fingers=args.fingers,
            model=contact_model("hard", args.mu, where="--mu"),
            budget=args.budget,
            seed=args.seed,
            min_spacing=args.min_spacing,
            edges=args.edges,
            top=args.top,
            progress=bar.update,
            proposer=args.proposer,
        )
    scores = np.asarray(result.scores, dtype=float)
    rejected = int(getattr(result, "rejected", 0))
    if args.out:
        write_table(
            args.out,
            grasp_columns(result.grasps.positions, result.grasps.normals, {"epsilon": scores}),
            {"mu": args.mu, "torque_scale": result.torque_scale, "seed": args.seed},
        )
    if args.plot:
        plot(args.plot, "grasp", result.grasps[0], obj)
    if args.json:
        rows = [
            {"epsilon": json_number(score), "contacts": result.grasps.positions[i].tolist()}
            for i, score in enumerate(scores)
        ]
        document = {
            "torque_scale": result.torque_scale,
            "evaluations": result.evaluations,
            "min_spacing": args.min_spacing,
            "rejected": rejected,
            "undecided": int(getattr(result, "undecided", 0)),
            "grasps": rows,
        }
        print(json.dumps(document, indent=2, allow_nan=False))
    else:
        print(search_table(args.mesh, result))
    missing = int(np.count_nonzero(~np.isfinite(scores)))
    return warn_not_computable(
        missing if missing == scores.size else 0, scores.size, "epsilon values"
    )
