"""The ``graspkit`` command: a thin front over the library.

Errors in the input (spec fields, files, arguments) print one line and exit with status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from graspkit.errors import InputError


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="graspkit", description="Mechanics of multifingered grasping."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    analyze = commands.add_parser(
        "analyze",
        help="force closure and contact forces of a grasp spec (YAML or JSON)",
        description="Decide force closure with a certificate and, when the spec gives a wrench, "
        "find contact forces that apply it.",
    )
    analyze.add_argument("spec", help="path to a .yaml, .yml or .json spec")
    analyze.add_argument("--plot", help="also draw a picture: .png, .svg, .pdf or .html")
    analyze.add_argument("--json", action="store_true", help="print one JSON object")
    analyze.add_argument("--cone", choices=("exact", "linear"), help="override the spec's cone")
    analyze.add_argument("--edges", type=int, help="override the spec's number of cone edges")
    rank = commands.add_parser(
        "rank",
        help="rank grasps by Ferrari-Canny epsilon",
        description="Compute epsilon for every grasp of the given specs (each a single grasp or "
        "a `grasps:` list) in batches, and print them best first.",
    )
    rank.add_argument("specs", nargs="+", help="spec files (.yaml, .yml, .json)")
    rank.add_argument("--norm", choices=("L1", "Linf"), default="L1", help="epsilon's norm")
    rank.add_argument("--edges", type=int, help="cone edges (default: each spec's)")
    rank.add_argument("--top", type=int, help="print only the best N")
    rank.add_argument("--json", action="store_true", help="print a JSON list")
    hand = commands.add_parser(
        "hand",
        help="hand Jacobian, manipulability, contact forces and joint torques of a hand posture",
        description="Put a hand (a shipped model name or a URDF/MJCF file) at joint angles, with "
        "contacts at the fingertips facing their centroid, and report J_h's rank, "
        "manipulability, the hand indices and, for a wrench, forces and joint torques.",
    )
    hand.add_argument("model", nargs="?", help="shipped model name or .urdf/.xml file")
    hand.add_argument("--list", action="store_true", help="list the shipped models")
    hand.add_argument("--theta", help="joint angles, comma separated (default: mid-range)")
    hand.add_argument("--contact", choices=("hard", "soft", "frictionless"), default="hard")
    hand.add_argument("--mu", type=float, default=0.5, help="friction coefficient")
    hand.add_argument("--gamma", type=float, default=0.005, help="torsional friction (m)")
    hand.add_argument("--wrench", help="external wrench fx,fy,fz,tx,ty,tz to resist (N, N m)")
    hand.add_argument(
        "--object", help="object spec: pose, contact frames per fingertip, model, wrench"
    )
    hand.add_argument("--plot", help="also draw a picture: .png, .svg, .pdf or .html")
    hand.add_argument("--json", action="store_true", help="print one JSON object")
    sample = commands.add_parser(
        "sample",
        help="sample grasps on a mesh and score them (Parquet)",
        description="Sample k-finger grasps on a mesh (antipodal pairs for 2 fingers, random "
        "surface contacts otherwise) and write one row per grasp with its contacts and metrics.",
    )
    sample.add_argument("mesh", help="mesh file (STL, OBJ, PLY)")
    sample.add_argument("--fingers", type=int, default=3)
    sample.add_argument("--mu", type=float, default=0.5)
    sample.add_argument("-n", type=int, default=1000, help="number of grasps")
    sample.add_argument("--seed", type=int, default=0)
    sample.add_argument("--min-spacing", type=float, default=0.0, help="metres between contacts")
    sample.add_argument("--out", required=True, help="output .parquet file")
    search = commands.add_parser(
        "search",
        help="search a mesh for high-epsilon grasps and print them ranked",
        description="Stochastic hill climbing on the surface for the best k-finger grasps.",
    )
    search.add_argument("mesh", help="mesh file (STL, OBJ, PLY)")
    search.add_argument("--fingers", type=int, default=3)
    search.add_argument("--mu", type=float, default=0.5)
    search.add_argument("--budget", type=int, default=3000, help="metric evaluations")
    search.add_argument("--top", type=int, default=10)
    search.add_argument("--seed", type=int, default=0)
    search.add_argument("--min-spacing", type=float, default=0.0, help="metres between contacts")
    search.add_argument("--plot", help="also draw a picture: .png, .svg, .pdf or .html")
    search.add_argument("--json", action="store_true")
    roll = commands.add_parser(
        "roll",
        help="integrate a rolling/sliding motion of a finger surface on an object surface",
        description="Integrate Montana's contact equations for the piecewise-constant inputs of "
        "a roll spec, with the object pose, and report or write the trajectory.",
    )
    roll.add_argument("spec", help="path to a roll spec (.yaml, .yml, .json)")
    roll.add_argument("--out", help="write the trajectory to this .csv or .json file")
    roll.add_argument("--plot", help="also draw a picture: .png, .svg, .pdf or .html")
    roll.add_argument("--json", action="store_true", help="print the trajectory as JSON")
    return parser


def _analyze(args: argparse.Namespace) -> int:
    from graspkit.closure import force_closure
    from graspkit.forces import contact_forces
    from graspkit.io.report import json_report, text_report
    from graspkit.io.spec import build_grasp, load_spec
    from graspkit.quality import summary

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
        _plot(args.plot, "grasp", grasp, forces=shown)
    if args.json:
        print(json.dumps(json_report(grasp, closure, forces, spec.name, quality), indent=2))
    else:
        print(text_report(grasp, closure, forces, spec.name, quality))
    return 0


def _plot(path: str, kind: str, *args, **kwargs) -> None:
    """Draw figure ``kind`` of :mod:`graspkit.viz` and save it to ``path``."""
    from graspkit import viz

    viz.save(getattr(viz, kind)(*args, **kwargs), path)


def _roll(args: argparse.Namespace) -> int:
    from graspkit.io.roll_spec import build_surface, initial_state, load_roll_spec
    from graspkit.io.trajectory import trajectory_json, trajectory_summary, write_trajectory
    from graspkit.rolling import integrate_piecewise

    spec = load_roll_spec(args.spec)
    segments = [(segment.duration, segment.v, segment.omega) for segment in spec.inputs]
    trajectory = integrate_piecewise(
        build_surface(spec.finger),
        build_surface(spec.object),
        initial_state(spec),
        segments,
        samples=spec.samples,
    )
    if args.out:
        write_trajectory(trajectory, args.out, spec.name)
    if args.plot:
        _plot(args.plot, "rolling", trajectory)
    if args.json:
        print(json.dumps(trajectory_json(trajectory, spec.name)))
    else:
        print(trajectory_summary(trajectory, spec.name))
    return 0


SAMPLE_CHUNK = 200
"""Grasps scored per batched call of ``graspkit sample`` (the progress bar's step)."""


def _sample(args: argparse.Namespace) -> int:
    import numpy as np

    from graspkit import quality, synthesis
    from graspkit.contact import HardFinger
    from graspkit.grasp import Grasp
    from graspkit.io.grasp_table import write_grasp_table
    from graspkit.io.progress import progress
    from graspkit.objects import load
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


def _search(args: argparse.Namespace) -> int:
    from graspkit import synthesis
    from graspkit.contact import HardFinger
    from graspkit.io.report import search_table
    from graspkit.objects import load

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
        _plot(args.plot, "grasp", result.grasps[0], obj)
    if args.json:
        print(json.dumps({"torque_scale": result.torque_scale, "grasps": rows}, indent=2))
    else:
        print(search_table(args.mesh, result))
    return 0


def _numbers(text: str, name: str) -> list[float]:
    try:
        return [float(part) for part in text.split(",") if part.strip()]
    except ValueError as exc:
        raise InputError(f"{name}: expected comma-separated numbers, got {text!r}") from exc


def _hand(args: argparse.Namespace) -> int:
    import numpy as np

    from graspkit import hand as hands
    from graspkit.contact import Frictionless, HardFinger, SoftFinger
    from graspkit.handgrasp import HandGrasp
    from graspkit.io.report import hand_report

    if args.list:
        print("\n".join(hands.models.names()))
        return 0
    if not args.model:
        raise InputError("model: give a shipped model name (see --list) or a model file")
    loaded = (
        hands.models.load(args.model)
        if args.model in hands.models.names()
        else hands.load(args.model)
    )
    if args.theta is None:
        theta = np.concatenate(
            [
                np.zeros(f.num_joints) if f.joint_limits is None else f.joint_limits.mean(axis=1)
                for f in loaded.fingers
            ]
        )
    else:
        theta = np.array(_numbers(args.theta, "--theta"))
    model = {
        "hard": lambda: HardFinger(args.mu),
        "soft": lambda: SoftFinger(args.mu, args.gamma),
        "frictionless": Frictionless,
    }[args.contact]()
    wrench = None if args.wrench is None else _numbers(args.wrench, "--wrench")
    if args.object:
        from graspkit.io.hand_spec import load_hand_object

        spec = load_hand_object(args.object)
        grasp = HandGrasp(loaded, theta, spec.contacts, spec.pose, spec.contact_model())
        wrench = spec.external_wrench if wrench is None else wrench
    else:
        grasp = HandGrasp.at_fingertips(loaded, theta, model)
    held = None if wrench is None else grasp.hold(wrench)
    report = hand_report(args.model, grasp, held)
    if args.plot:
        _plot(args.plot, "hand", grasp)
    print(json.dumps(report, indent=2) if args.json else report["text"])
    return 0


RANK_CHUNK = 64
"""Grasps per batched call of ``graspkit rank`` (the progress bar advances per chunk)."""


def _rank(args: argparse.Namespace) -> int:
    import numpy as np

    from graspkit.grasp import Grasp
    from graspkit.io.progress import progress
    from graspkit.io.report import ranking_table
    from graspkit.io.spec import build_grasp, load_specs
    from graspkit.quality import epsilon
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


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 success, 2 bad input)."""
    args = _parser().parse_args(argv)
    command = {
        "analyze": _analyze,
        "rank": _rank,
        "roll": _roll,
        "hand": _hand,
        "sample": _sample,
        "search": _search,
    }[args.command]
    try:
        return command(args)
    except (InputError, ImportError) as exc:
        message = " ".join(str(exc).split())
        print(f"graspkit: error: {message}", file=sys.stderr)
        return 2


def run() -> None:
    """Console-script entry point: exit with :func:`main`'s status."""
    sys.exit(main())


if __name__ == "__main__":
    run()
