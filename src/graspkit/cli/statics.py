"""``graspkit analyze`` and ``graspkit rank``: grasp statics and quality of spec files."""

from __future__ import annotations

import argparse
import json

from graspkit.cli.common import plot


def analyze(args: argparse.Namespace) -> int:
    """``graspkit analyze SPEC``: closure, forces and quality of one grasp."""
    from graspkit.io.report import json_report, text_report
    from graspkit.io.spec import build_grasp, load_spec
    from graspkit.statics.closure import force_closure
    from graspkit.statics.forces import contact_forces
    from graspkit.statics.quality import summary

    spec = load_spec(args.spec)
    grasp = build_grasp(spec)
    cone = args.cone or spec.cone
    edges = spec.edges if args.edges is None else args.edges
    closure = force_closure(grasp, cone=cone, edges=edges)
    forces = None
    if spec.target_wrench is not None:
        objective = None if spec.objective == "none" else spec.objective
        forces = contact_forces(
            grasp,
            spec.target_wrench,
            objective,
            cone=cone,
            edges=edges,
            max_normal=spec.max_normal,
        )
    quality = summary(
        grasp,
        edges=edges,
        torque_scale=spec.torque_scale,
        external_wrench=spec.external,
        task_wrenches=spec.task_wrenches,
        cone=cone,
    )
    if args.plot:
        shown = forces.forces if forces is not None and forces.feasible else None
        plot(args.plot, "grasp", grasp, forces=shown)
    if args.json:
        print(json.dumps(json_report(grasp, closure, forces, spec.name, quality), indent=2))
    else:
        print(text_report(grasp, closure, forces, spec.name, quality))
    return 0


RANK_CHUNK = 64
"""Grasps per batched call of ``graspkit rank`` (the progress bar advances per chunk)."""


def rank(args: argparse.Namespace) -> int:
    """``graspkit rank SPECS...``: every grasp ranked by ε, in batches."""
    import numpy as np

    from graspkit.io.progress import progress
    from graspkit.io.report import ranking_table
    from graspkit.io.spec import build_grasp, load_specs
    from graspkit.statics.grasp import Grasp
    from graspkit.statics.quality import epsilon
    from graspkit.validation import check_positive_int

    if args.top is not None:
        check_positive_int(args.top, "--top")
    entries = []
    for path in args.specs:
        specs = load_specs(path)
        for i, spec in enumerate(specs):
            source = f"{path}[{i}]" if len(specs) > 1 else path
            label = f"{spec.name} ({source})" if spec.name else source
            entries.append((label, spec, build_grasp(spec)))
    groups: dict[tuple, list[int]] = {}
    for index, (_, spec, grasp) in enumerate(entries):
        edges = spec.edges if args.edges is None else args.edges
        key = (grasp.models, grasp.planar, edges, spec.torque_scale)
        groups.setdefault(key, []).append(index)
    chunks = [
        (key, members[start : start + RANK_CHUNK])
        for key, members in groups.items()
        for start in range(0, len(members), RANK_CHUNK)
    ]
    rows = []
    sizes = [len(members) for _, members in chunks]
    for (models, _, edges, scale), members in progress(chunks, sizes, "ranking"):
        batch = Grasp(
            np.stack([entries[i][2].positions for i in members]),
            np.stack([entries[i][2].rotations for i in members]),
            models,
            np.stack([entries[i][2].center for i in members]),
        )
        details = epsilon(batch, args.norm, edges, scale, return_details=True)
        for j, i in enumerate(members):
            rows.append(
                {
                    "source": entries[i][0],
                    "epsilon": float(details.value[j]),
                    "is_closure": bool(details.value[j] > 0.0),
                    "torque_scale": float(details.torque_scale[j]),
                    "edges": edges,
                    "norm": args.norm,
                }
            )
    rows.sort(key=lambda row: -row["epsilon"])
    rows = rows[: args.top] if args.top else rows
    print(json.dumps(rows, indent=2) if args.json else ranking_table(rows))
    return 0
