"""``graspkit analyze`` and ``graspkit rank``: grasp statics and quality of spec files."""

from __future__ import annotations

import argparse
import json

from graspkit.cli.common import (
    batches,
    blame,
    check_plot,
    plot,
    progress_bar,
    warn_not_computable,
)

RANK_BATCH = 64
"""Most grasps per batched call of ``graspkit rank``."""


def analyze(args: argparse.Namespace) -> int:
    """``graspkit analyze SPEC``: closure, forces and quality of one grasp.

    Parameters
    ----------
    args : argparse.Namespace
        ``spec``, ``cone``, ``edges``, ``plot``, ``json``.

    Returns
    -------
    int
        0, or 1 when the closure question could not be decided.

    """
    from graspkit.io.report import json_report, text_report
    from graspkit.io.spec import build_grasp, load_spec
    from graspkit.statics.closure import ClosureStatus, force_closure
    from graspkit.statics.forces import contact_forces
    from graspkit.statics.quality import summary

    check_plot(args.plot)
    spec = load_spec(args.spec)
    grasp = build_grasp(spec)
    cone = args.cone or spec.cone
    edges = spec.edges if args.edges is None else args.edges
    with blame(spec.source):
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
        print(
            json.dumps(
                json_report(grasp, closure, forces, spec.name, quality), indent=2, allow_nan=False
            )
        )
    else:
        print(text_report(grasp, closure, forces, spec.name, quality))
    return 1 if closure.status == ClosureStatus.INCONCLUSIVE else 0


def rank(args: argparse.Namespace) -> int:
    """``graspkit rank SPECS...``: every grasp ranked by ε, in batches.

    Parameters
    ----------
    args : argparse.Namespace
        ``specs``, ``norm``, ``edges``, ``top``, ``out``, ``json``.

    Returns
    -------
    int
        0, or 1 when some ε is not computable (those rows read "not computable", last).

    """
    import numpy as np

    from graspkit.io.format import is_computable
    from graspkit.io.report import ranking_table
    from graspkit.io.spec import build_grasp, load_specs
    from graspkit.io.tables import check_output, write_table
    from graspkit.statics.grasp import Grasp
    from graspkit.statics.quality import epsilon

    if args.out:
        check_output(args.out)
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
    rows = []
    with progress_bar(len(entries), "ranking") as bar:
        for (_, _, edges, scale), members in groups.items():
            for batch in batches(members, bar, RANK_BATCH):
                grasps = Grasp.stack([entries[i][2] for i in batch])
                with blame(entries[batch[0]][1].source):
                    details = epsilon(
                        grasps,
                        args.norm,
                        cone=args.cone,
                        edges=edges,
                        torque_scale=scale,
                        return_details=True,
                    )
                for j, i in enumerate(batch):
                    value = float(details.value[j])
                    rows.append(
                        {
                            "source": entries[i][0],
                            "epsilon": value if is_computable(value) else None,
                            "is_closure": bool(is_computable(value) and value > 0.0),
                            "torque_scale": float(details.torque_scale[j]),
                            "edges": edges,
                            "norm": args.norm,
                            "cone": args.cone,
                        }
                    )
    rows.sort(key=lambda row: -row["epsilon"] if row["epsilon"] is not None else np.inf)
    missing = sum(row["epsilon"] is None for row in rows)
    rows = rows[: args.top] if args.top else rows
    if args.out:
        columns = {key: [row[key] for row in rows] for key in rows[0]}
        columns["epsilon"] = [np.nan if v is None else v for v in columns["epsilon"]]
        write_table(args.out, columns, {"norm": args.norm, "cone": args.cone})
    print(json.dumps(rows, indent=2, allow_nan=False) if args.json else ranking_table(rows))
    return warn_not_computable(missing, len(entries), "epsilon values")
