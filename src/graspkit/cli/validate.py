"""``graspkit validate FILE``: do the grasps of a file hold in MuJoCo? (:mod:`graspkit.sim`).

``FILE`` (the default ``--format graspkit``) is either a grasp spec of point contacts, as
``graspkit analyze`` and ``graspkit rank`` read it (one grasp or a ``grasps:`` list), on the
object ``--object`` (a mesh file, or ``sphere:R``, ``box:X,Y,Z``, ``cylinder:R,H``, as for
``graspkit grasp``); or the JSON report of a hand grasp that ``graspkit grasp HAND OBJECT
--json`` prints (with ``--search``, every grasp of its ``search`` list). A report records its
hand, object and contact model; ``--hand`` and ``--object`` override them. The hand grasp is
rebuilt in a :class:`graspkit.scene.Scene` by :meth:`graspkit.HandGrasp.from_scene` and every
grasp is replayed by :func:`graspkit.sim.evaluate` under :class:`graspkit.sim.DexGraspBench`,
whose defaults the protocol options keep (``--help`` shows them). One row per grasp, then how
many held. With ``--format dexgraspbench``, ``FILE`` is one of DexGraspBench's grasp files or a
folder of them (:func:`graspkit.sim.read_dexgraspbench` on the hand ``--hand``), and the summary
is the benchmark's: the grasp and object success rates, the refusals for penetration (by
pair), the mean displacement.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import Any

from graspkit.cli.common import (
    TABLES,
    command,
    palm_option,
    real,
    seed_option,
    workers_option,
)
from graspkit.errors import InputError
from graspkit.io.limits import MAX_HOLD_TIME, SPEC_LIMIT

AXIS_LABELS = ("-x", "+x", "-y", "+y", "-z", "+z")
"""Names of the default disturbances (:data:`graspkit.sim.AXIS_FORCES`), in order."""

FORMATS = ("graspkit", "dexgraspbench")
"""What ``FILE`` may be: graspkit's spec or report, or DexGraspBench's grasp files."""

CHUNK_PER_WORKER = 16
"""Grasps per worker in each call of :func:`graspkit.sim.evaluate` while a progress bar shows."""


class ProtocolDefault:
    """The default of a protocol option: :class:`~graspkit.sim.DexGraspBench`'s own value.

    Read only when ``--help`` prints it, so that building the parser imports no physics; an
    option left at it is left out of the protocol, which then keeps its own default.

    Parameters
    ----------
    name : str
        The :class:`~graspkit.sim.DexGraspBench` field.

    """

    def __init__(self, name: str) -> None:
        self.name = name

    def __str__(self) -> str:
        from graspkit.sim import DexGraspBench

        return str(getattr(DexGraspBench(), self.name))

    __repr__ = __str__


NUMERIC_OPTIONS = (
    ("--mass", "mass", "object mass (kg)"),
    (
        "--friction",
        "friction",
        "sliding friction of the hand's contacts (point contacts use their models' mu)",
    ),
    (
        "--torsional-friction",
        "torsional_friction",
        "torsional friction (m) of the hand's contacts (point contacts: their gamma)",
    ),
    ("--force-scale", "force_scale", "each push is force-scale x mass newtons"),
    ("--hold-time", "hold_time", "seconds each push is held"),
    (
        "--pose-noise",
        "pose_noise",
        "standard deviation (m) of a random shift of the object's start (drawn by --seed)",
    ),
)
"""The protocol's numeric options: (option, :class:`~graspkit.sim.DexGraspBench` field, help)."""

PROTOCOL_OPTIONS = {field: option for option, field, _ in NUMERIC_OPTIONS} | {
    "cone": "--cone",
    "setting": "--setting",
}
"""The :class:`~graspkit.sim.DexGraspBench` fields the command line sets, and their options."""


def add_parser(commands: Any) -> None:
    """Add ``graspkit validate`` to the subcommands.

    Parameters
    ----------
    commands : argparse subparsers action
        Where commands are added.

    """
    parser = command(
        commands,
        "validate",
        "replay grasps in MuJoCo under DexGraspBench's protocol: do they hold?",
        "Replay each grasp of FILE in MuJoCo (graspkit.sim.evaluate) under DexGraspBench's "
        "protocol: the hand goes from a pre-grasp to the grasp and squeezes, then a force of "
        "force-scale x mass newtons pushes the object along -x, +x, -y, +y, -z, +z in turn, "
        "each from a fresh start, for --hold-time seconds (--setting tabletop: on a floor, "
        "lifted 10 cm). A grasp holds when under every push the object moves less than 5 cm "
        "and turns less than 15 degrees; one whose pre-grasp penetrates the object or the "
        "hand itself more than 1 cm is refused. FILE is a grasp spec of point "
        "contacts (as for `graspkit analyze`; give --object), or the JSON report of "
        "`graspkit grasp HAND OBJECT --json` (every grasp of its list with --search), which "
        "records its hand, object and contact model (--hand and --object override them), or "
        "with --format dexgraspbench a folder of DexGraspBench's grasp files on --hand. "
        "Prints one row per grasp and how many held.",
    )
    parser.add_argument(
        "file",
        metavar="FILE",
        help="grasp spec (.yaml, .yml, .json) or the JSON of `graspkit grasp ... --json`; "
        "with --format dexgraspbench, a grasp file (.npy) or a folder of them",
    )
    parser.add_argument(
        "--format",
        choices=FORMATS,
        default="graspkit",
        help="what FILE is: graspkit's spec or report, or DexGraspBench's grasp files (BODex's "
        "output; give --hand)",
    )
    parser.add_argument(
        "--objects-root",
        metavar="DIR",
        help="with --format dexgraspbench: the folder a file's obj_path is relative to "
        "(default: the nearest folder above the file that holds it)",
    )
    parser.add_argument(
        "--hand",
        metavar="HAND",
        help="shipped model name or .urdf/.xml file: FILE holds hand grasps (default: the "
        "hand a `graspkit grasp` report records)",
    )
    palm_option(parser)
    parser.add_argument(
        "--object",
        metavar="OBJECT",
        help="mesh file (STL, OBJ, PLY) or sphere:R, box:X,Y,Z, cylinder:R,H (m); required "
        "for a spec of point contacts (default for hand grasps: the report's object)",
    )
    for option, field, text in NUMERIC_OPTIONS:
        largest = MAX_HOLD_TIME if field == "hold_time" else SPEC_LIMIT
        parser.add_argument(
            option, type=real(0.0, largest), default=ProtocolDefault(field), help=text
        )
    parser.add_argument(
        "--cone",
        choices=("elliptic", "pyramidal"),
        default=ProtocolDefault("cone"),
        help="MuJoCo's friction cones",
    )
    parser.add_argument(
        "--setting",
        choices=("fc", "tabletop"),
        default=ProtocolDefault("setting"),
        help="the benchmark's setting: fc (the object floating, pushed six ways) or tabletop "
        "(on a floor, lifted 10 cm; hand grasps only)",
    )
    seed_option(parser, "seed of the random start (--pose-noise); the same seed, the same result")
    workers_option(parser, "processes simulating (default: one per core, at most one per grasp)")
    parser.add_argument("--out", help=f"also write the table: {TABLES}")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _protocol(args: argparse.Namespace) -> Any:
    """The protocol of the options given (the others at DexGraspBench's defaults)."""
    from graspkit import sim

    given = {
        name: getattr(args, name)
        for name in PROTOCOL_OPTIONS
        if not isinstance(getattr(args, name), ProtocolDefault)
    }
    try:
        return sim.DexGraspBench(**given)
    except InputError as exc:
        message = str(exc)
        for name, option in PROTOCOL_OPTIONS.items():
            message = message.replace(f"protocol.{name} ", f"{option} ")
        raise InputError(message) from exc


def _load_object(text: str, where: str) -> Any:
    """The object of ``text`` (:func:`graspkit.cli.grasp.parse_object`); errors name ``where``."""
    from graspkit.cli.grasp import parse_object

    try:
        return parse_object(text)
    except InputError as exc:
        if where == "--object":
            raise InputError(str(exc).replace("OBJECT", "--object", 1)) from exc
        raise InputError(f"{where}: {exc} (give --object)") from exc


def _hand_grasps(args: argparse.Namespace, file: Path, data: dict) -> tuple[dict, list, list]:
    """The hand grasps of a ``graspkit grasp --json`` report: (what, labels, HandGrasps)."""
    from graspkit import scene as scenes
    from graspkit.cli.common import blame
    from graspkit.cli.kinematics import _load_hand
    from graspkit.io.validate_input import is_hand_report, read_hand_report
    from graspkit.kinematics import hand as hands
    from graspkit.kinematics.handgrasp import HandGrasp

    if not is_hand_report(data):
        raise InputError(
            f"{file}: not a hand grasp report (`graspkit grasp HAND OBJECT --json`): it has "
            "no `theta` and `palm_pose`; drop --hand for a spec of point contacts"
        )
    report = read_hand_report(file, data)
    hand_name = args.hand if args.hand is not None else report.hand
    if hand_name is None:
        raise InputError(f"{file}: the report names no hand; give --hand")
    object_name = args.object if args.object is not None else report.object
    if object_name is None:
        raise InputError(f"{file}: the report names no object; give --object")
    where = "--object" if args.object is not None else f"{file}: object {object_name!r}"
    obj = _load_object(object_name, where)
    scene = scenes.Scene(_load_hand(hands, hand_name, args.palm), obj)
    grasps = []
    for row in report.grasps:
        with blame(row.source):
            grasps.append(HandGrasp.from_scene(scene, row.theta, row.palm_pose, report.models))
    what = {"hand": hand_name, "object": object_name}
    return what, [row.label for row in report.grasps], grasps


def _benchmark_grasps(args: argparse.Namespace, path: Path) -> tuple[dict, list, list]:
    """DexGraspBench's grasp files under ``path``: (what, labels, BenchmarkGrasps)."""
    from graspkit import sim
    from graspkit.cli.kinematics import _load_hand
    from graspkit.kinematics import hand as hands

    if args.hand is None:
        raise InputError(
            "--format dexgraspbench: give --hand, the hand file the grasps were made for"
        )
    hand = _load_hand(hands, args.hand, args.palm)
    grasps = sim.read_dexgraspbench(path, hand, args.objects_root)
    base = path if path.is_dir() else path.parent
    labels = [str(g.file.relative_to(base)) for g in grasps]
    return {"hand": args.hand, "object": "the files' objects"}, labels, grasps


def _point_groups(args: argparse.Namespace, file: Path) -> tuple[dict, list, Any, list]:
    """A spec's point grasps: (what, labels, object, [(indices, batched Grasp, source)])."""
    from graspkit.io.spec import build_grasp, load_specs
    from graspkit.statics.grasp import Grasp

    specs = load_specs(file)
    if args.object is None:
        raise InputError(
            f"{file}: a spec of point contacts needs its object: give --object (a mesh file, "
            "sphere:R, box:X,Y,Z or cylinder:R,H)"
        )
    obj = _load_object(args.object, "--object")
    labels, built = [], []
    for i, spec in enumerate(specs):
        labels.append(spec.name or (f"grasps[{i}]" if len(specs) > 1 else "grasp"))
        built.append((spec.source, build_grasp(spec)))
    groups: dict[tuple, list[int]] = {}
    for index, (_, grasp) in enumerate(built):
        groups.setdefault((grasp.models, grasp.planar), []).append(index)
    batches = [
        (members, Grasp.stack([built[i][1] for i in members]), built[members[0]][0])
        for members in groups.values()
    ]
    return {"object": args.object}, labels, obj, batches


def _simulate(run: Any, count: int, workers: int | None, chunked: bool, bar: Any) -> tuple:
    """Call ``run(start, stop)`` over ``count`` grasps; the results joined along the batch.

    In chunks (the bar moving after each) only where ``chunked``: the protocol draws no random
    start, so the chunks give what one call would.
    """
    import os

    import numpy as np

    size = count
    if chunked and not bar.disable:
        size = CHUNK_PER_WORKER * (workers or os.cpu_count() or 1)
    parts = []
    for start in range(0, count, size):
        stop = min(count, start + size)
        parts.append(run(start, stop))
        bar.update(stop - start)
    loads = np.shape(parts[0].displacement)[-1]
    return (
        np.concatenate([np.reshape(p.success, -1) for p in parts]),
        np.concatenate([np.reshape(p.displacement, (-1, loads)) for p in parts]),
        np.concatenate([np.reshape(p.rotation, (-1, loads)) for p in parts]),
        np.concatenate([np.reshape(p.initial_penetration, -1) for p in parts]),
        np.concatenate([np.reshape(p.refusal, -1) for p in parts]).astype(object),
    )


def disturbance_labels(protocol: Any) -> list[str]:
    """Names of the loads: ``-x`` … ``+z`` for the default six, else ``d0``, ``d1`` ….

    The tabletop setting's one load is ``lift``.

    Parameters
    ----------
    protocol : DexGraspBench

    Returns
    -------
    list of str

    """
    from graspkit.sim import AXIS_FORCES

    if protocol.setting == "tabletop":
        return ["lift"]
    disturbances = protocol.disturbances
    if tuple(map(tuple, disturbances)) == AXIS_FORCES:
        return list(AXIS_LABELS)
    return [f"d{k}" for k in range(len(disturbances))]


def result_columns(labels: list[str], outcome: tuple, names: list[str]) -> dict[str, list]:
    """The table: one row per grasp, in millimetres and degrees.

    Parameters
    ----------
    labels : list of str
        Each grasp's name (its spec's name, ``grasp``, ``grasps[i]`` or ``rank r``).
    outcome : tuple of ndarray
        ``success (n,)``, ``displacement (n, k)`` (m), ``rotation (n, k)`` (degrees),
        ``initial_penetration (n,)`` (m) and ``refusal (n,)`` (the pair, ``""``).
    names : list of str
        The disturbances' names (:func:`disturbance_labels`).

    Returns
    -------
    dict of str to list
        ``grasp`` (index), ``source``, ``success``, ``max_displacement_mm``,
        ``max_rotation_deg``, ``initial_penetration_mm`` (at the pre-grasp), ``refusal``
        (the pair penetrating too deep, ``""``), then ``displacement_{d}_mm`` and
        ``rotation_{d}_deg`` per load; NaN where a grasp was refused.

    """
    import numpy as np

    success, moved, turned, depth, refusal = outcome
    columns: dict[str, list] = {
        "grasp": list(range(len(labels))),
        "source": list(labels),
        "success": [bool(s) for s in success],
        "max_displacement_mm": (1000.0 * np.max(moved, axis=-1)).tolist(),
        "max_rotation_deg": np.max(turned, axis=-1).tolist(),
        "initial_penetration_mm": (1000.0 * depth).tolist(),
        "refusal": [str(r) for r in refusal],
    }
    for k, name in enumerate(names):
        columns[f"displacement_{name}_mm"] = (1000.0 * moved[:, k]).tolist()
    for k, name in enumerate(names):
        columns[f"rotation_{name}_deg"] = turned[:, k].tolist()
    return columns


def _summary(columns: dict[str, list], disturbances: int, seconds: float) -> dict[str, Any]:
    """The benchmark's summary: success rate, refusals (by pair), mean displacement, speed."""
    import numpy as np

    count = len(columns["grasp"])
    held = sum(columns["success"])
    moved = [d for d in columns["max_displacement_mm"] if not math.isnan(d)]
    simulated = len(moved)
    trials = simulated * disturbances
    pairs: dict[str, int] = {}
    for pair in columns["refusal"]:
        if pair:
            pairs[pair] = pairs.get(pair, 0) + 1
    finite = [d for d in moved if math.isfinite(d)]
    return {
        "held": held,
        "count": count,
        "success_rate": held / count,
        "refused": count - simulated,
        "refusals": dict(sorted(pairs.items(), key=lambda item: -item[1])),
        "mean_displacement_mm": float(np.mean(finite)) if finite else math.nan,
        "simulations": trials,
        "seconds": seconds,
        "simulations_per_second": trials / seconds if seconds > 0 else None,
    }


def _object_rates(labels: list[str], columns: dict[str, list]) -> dict[str, Any]:
    """DexGraspBench's object success rate: the share of objects with a grasp that held.

    An object is a grasp file's folder (the benchmark's: one object at one scale and pose).
    """
    folders: dict[str, bool] = {}
    for label, held in zip(labels, columns["success"], strict=True):
        folder = str(Path(label).parent)
        folders[folder] = folders.get(folder, False) or bool(held)
    return {
        "objects": len(folders),
        "objects_held": sum(folders.values()),
        "object_success_rate": sum(folders.values()) / len(folders),
    }


def _text(what: dict, protocol: Any, columns: dict[str, list], summary: dict) -> str:
    from graspkit.io.format import number

    subject = f"hand {what['hand']!r} on {what['object']}" if "hand" in what else what["object"]
    weight = protocol.force_scale * protocol.mass
    loads = (
        f"a {number(weight, 4)} N staging force and a {number(protocol.lift_height, 4)} m lift"
        if protocol.setting == "tabletop"
        else f"{len(protocol.disturbances)} pushes of {number(weight, 4)} N for "
        f"{number(protocol.hold_time, 4)} s"
    )
    lines = [
        f"Simulated validation of {summary['count']} grasp(s), {subject} (DexGraspBench, "
        f"{protocol.setting}: mass {number(protocol.mass, 4)} kg, friction "
        f"{number(protocol.friction, 4)}, {loads}, {protocol.cone} cones):",
    ]
    width = max([6] + [len(s) for s in columns["source"]])
    lines.append(
        f"  {'#':>3}  {'grasp':<{width}}  {'held':<7}  {'max displacement (mm)':>21}  "
        f"{'max rotation (deg)':>18}  {'pre-grasp penetration (mm)':>26}"
    )
    for i, label in enumerate(columns["source"]):
        moved = columns["max_displacement_mm"][i]
        refused = math.isnan(moved)
        held = "refused" if refused else ("yes" if columns["success"][i] else "no")
        shown_moved = "-" if refused else number(moved, 4)
        turned = "-" if refused else number(columns["max_rotation_deg"][i], 4)
        depth = number(columns["initial_penetration_mm"][i], 4)
        pair = f"  ({columns['refusal'][i]})" if refused and columns["refusal"][i] else ""
        lines.append(
            f"  {i:>3}  {label:<{width}}  {held:<7}  {shown_moved:>21}  {turned:>18}  "
            f"{depth:>26}{pair}"
        )
    rate = f"{100.0 * summary['success_rate']:.4g} %"
    speed = summary["simulations_per_second"]
    pace = f" ({speed:.3g} per second)" if speed is not None else ""
    refused = f", {summary['refused']} refused for penetration at the pre-grasp"
    mean = summary["mean_displacement_mm"]
    moved = "" if math.isnan(mean) else f", mean displacement {number(mean, 4)} mm"
    lines.append(
        f"Held {summary['held']} of {summary['count']} (success rate {rate})"
        f"{refused if summary['refused'] else ''}{moved}; {summary['simulations']} "
        f"simulations in {summary['seconds']:.3g} s{pace}"
    )
    if "objects" in summary:
        share = f"{100.0 * summary['object_success_rate']:.4g} %"
        lines.append(
            f"Objects with a grasp that held: {summary['objects_held']} of "
            f"{summary['objects']} (object success rate {share})"
        )
    for pair, times in summary["refusals"].items():
        lines.append(f"  refused {times} x: {pair}")
    return "\n".join(lines)


def _json_protocol(protocol: Any) -> dict[str, Any]:
    described = protocol.describe()
    described["disturbances"] = [list(d) for d in described["disturbances"]]
    return described


def validate(args: argparse.Namespace) -> int:
    """``graspkit validate FILE``: replay every grasp of a file in MuJoCo and report.

    Parameters
    ----------
    args : argparse.Namespace
        ``file``, ``format``, ``objects_root``, ``hand``, ``palm``, ``object``, the protocol
        options (``mass``, ``friction``, ``torsional_friction``, ``force_scale``,
        ``hold_time``, ``cone``, ``setting``, ``pose_noise``), ``seed``, ``workers``, ``out``,
        ``json``.

    Returns
    -------
    int
        0: it ran (whether or not the grasps held).

    Raises
    ------
    InputError
        For a file that is neither a spec nor a hand grasp report, a spec without
        ``--object``, a hand or object that cannot be loaded, a grasp whose hand touches
        nothing, or a protocol option out of range (naming the option).

    """
    import numpy as np

    from graspkit import sim
    from graspkit.cli.common import blame, progress_bar
    from graspkit.io.format import json_number
    from graspkit.io.spec import read_mapping
    from graspkit.io.tables import check_output, write_table
    from graspkit.io.validate_input import is_hand_report

    if args.out:
        check_output(args.out)
    protocol = _protocol(args)
    benchmark = args.format == "dexgraspbench"
    if benchmark:
        file, data = Path(args.file), {}
    else:
        file, data = read_mapping(args.file)
    options = {"protocol": protocol, "seed": args.seed, "workers": args.workers}
    chunked = protocol.pose_noise == 0
    if benchmark or args.hand is not None or is_hand_report(data):
        if benchmark:
            what, labels, grasps = _benchmark_grasps(args, file)
        else:
            what, labels, grasps = _hand_grasps(args, file, data)
        began = time.perf_counter()
        with progress_bar(len(grasps), "simulating") as bar:
            outcome = _simulate(
                lambda a, b: sim.evaluate(grasps[a:b], **options),
                len(grasps),
                args.workers,
                chunked,
                bar,
            )
        seconds = time.perf_counter() - began
    else:
        what, labels, obj, batches = _point_groups(args, file)
        k = len(protocol.loads)
        outcome = (
            np.zeros(len(labels), dtype=bool),
            np.full((len(labels), k), np.nan),
            np.full((len(labels), k), np.nan),
            np.full(len(labels), np.nan),
            np.full(len(labels), "", dtype=object),
        )
        began = time.perf_counter()
        with progress_bar(len(labels), "simulating") as bar:
            for members, batch, source in batches:

                def run(a: int, b: int, batch: Any = batch) -> Any:
                    return sim.evaluate(batch[a:b], obj, **options)

                with blame(source):
                    found = _simulate(run, len(members), args.workers, chunked, bar)
                for array, values in zip(outcome, found, strict=True):
                    array[members] = values
        seconds = time.perf_counter() - began
    what = {"file": str(file), **what}
    names = disturbance_labels(protocol)
    columns = result_columns(labels, outcome, names)
    summary = _summary(columns, len(names), seconds)
    if benchmark:
        summary.update(_object_rates(labels, columns))
    if args.out:
        scalars = {
            key: value
            for key, value in protocol.describe().items()
            if isinstance(value, int | float | str)
        }
        write_table(
            args.out,
            columns,
            {**what, **scalars, "seed": args.seed, "held": summary["held"], "count": len(labels)},
        )
    if args.json:
        rows = [
            {
                name: json_number(values[i]) if isinstance(values[i], float) else values[i]
                for name, values in columns.items()
            }
            for i in range(len(labels))
        ]
        document = {
            **what,
            "protocol": _json_protocol(protocol),
            "seed": args.seed,
            "disturbances": names,
            "grasps": rows,
            "format": args.format,
            "summary": {
                key: json_number(v) if isinstance(v, float) else v for key, v in summary.items()
            },
        }
        print(json.dumps(document, indent=2, allow_nan=False))
    else:
        print(_text(what, protocol, columns, summary))
    return 0
