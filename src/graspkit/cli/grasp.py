"""``graspkit grasp HAND OBJECT``: a hand closes on an object; its contacts and Ω judged.

The hand (a shipped model name or a MuJoCo/URDF file, as for ``graspkit hand``) and the object
(a mesh file, or a primitive ``sphere:R``, ``box:X,Y,Z``, ``cylinder:R,H``) are put in one
:class:`graspkit.scene.Scene`. The palm sits at ``--palm-pose`` (by default
:func:`graspkit.synthesis.default_palm_pose`), the hand starts at ``--theta`` (default:
mid-range) and, unless ``--no-close``, closes on the object
(:meth:`~graspkit.scene.Scene.close`). The grasp it makes is evaluated by
:func:`graspkit.scene.evaluate`; ``--search`` instead asks
:func:`graspkit.synthesis.hand_search` for the best palm poses and reports the best one.
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from typing import Any

from graspkit import defaults
from graspkit.cli.common import (
    PICTURES,
    TABLES,
    check_plot,
    command,
    contact_options,
    integer,
    numbers,
    palm_option,
    plot,
    real,
    seed_option,
    warn_not_computable,
    workers_option,
)
from graspkit.errors import InputError
from graspkit.io.limits import MAX_HAND_BUDGET

GRAVITY = (0.0, 0.0, -9.81)
"""Gravity in the object frame (m/s²): along −z, the palm approaching from below."""

PRIMITIVES = {"sphere": ("R", 1), "box": ("X,Y,Z", 3), "cylinder": ("R,H", 2)}
"""Primitive object specs: kind → (what follows the colon, how many numbers)."""

_PRIMITIVE = re.compile(r"^(sphere|box|cylinder):(.*)$", re.IGNORECASE)


def add_parser(commands: Any) -> None:
    """Add ``graspkit grasp`` to the subcommands.

    Parameters
    ----------
    commands : argparse subparsers action
        Where commands are added.

    """
    parser = command(
        commands,
        "grasp",
        "close a hand on an object and judge the grasp: contacts per link, closure, "
        "epsilon, hold torques vs limits, penetration",
        "Put a hand (a shipped model name or a .xml/.urdf file) and an object (a mesh file, "
        "or sphere:R, box:X,Y,Z (side lengths), cylinder:R,H (axis z), in metres) in one "
        "MuJoCo scene. The palm sits at --palm-pose in the object frame (default: approaching "
        f"from below along +z, its axes the object's, {defaults.PALM_STANDOFF:g} m below the "
        "object's lowest point, centred under its centre of mass); the hand starts at --theta "
        "(default: mid-range) and by default closes on the object until each finger touches "
        "(--no-close: judge --theta as it is). Reports the contacts per link, force closure "
        "with its certificate, epsilon (L1, exact cones), the joint torques holding the "
        "object against gravity against the file's torque limits, and the deepest "
        "penetration. --search looks for the best palm poses instead.",
    )
    parser.add_argument("hand", metavar="HAND", help="shipped model name or .urdf/.xml file")
    parser.add_argument(
        "object",
        metavar="OBJECT",
        help="mesh file (STL, OBJ, PLY) or sphere:R, box:X,Y,Z, cylinder:R,H (m)",
    )
    palm_option(parser)
    parser.add_argument(
        "--palm-pose",
        nargs=7,
        type=real(),
        metavar=("X", "Y", "Z", "QW", "QX", "QY", "QZ"),
        help="the palm in the object frame: position (m) and unit quaternion (w, x, y, z) "
        f"(default: {defaults.PALM_STANDOFF:g} m below the object, approaching along +z)",
    )
    parser.add_argument(
        "--theta",
        help="independent joint values in `graspkit hand --list-joints` order, comma "
        "separated (default: mid-range); the opening posture when closing",
    )
    parser.add_argument(
        "--close",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="close the fingers on the object first (the default; --no-close: judge --theta)",
    )
    parser.add_argument(
        "--max-penetration",
        type=real(0.0),
        default=defaults.MAX_PENETRATION,
        help="deepest penetration (m) a closing step may reach",
    )
    contact_options(parser)
    parser.add_argument(
        "--mass",
        type=real(0.0),
        default=defaults.OBJECT_MASS,
        help="object mass (kg) held against gravity (along -z of the object frame)",
    )
    parser.add_argument(
        "--search",
        action="store_true",
        help="search palm poses (graspkit.synthesis.hand_search) and report the best",
    )
    parser.add_argument(
        "--budget",
        type=integer(1, MAX_HAND_BUDGET),
        help="candidates the search makes and scores (with --search; default: hand_search's)",
    )
    parser.add_argument(
        "--top",
        type=integer(1),
        help="grasps the search reports (with --search; default: hand_search's)",
    )
    parser.add_argument(
        "--validate",
        action="store_true",
        help="with --search: simulate the candidates under sim.DexGraspBench() (the benchmark's "
        "protocol), best first, keep only held ones and print the held share",
    )
    workers_option(parser, "processes for --validate's simulation (default: one per core)")
    seed_option(parser, "seed of the search's random choices (with --search)")
    parser.add_argument(
        "--approach",
        type=float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="the palm's approach axis in palm coordinates (with --search; default: inferred "
        "from the hand, graspkit.synthesis.hand_priors); --theta is then the opening posture",
    )
    parser.add_argument("--out", help=f"also write the contacts table: {TABLES}")
    parser.add_argument("--plot", help=f"also draw the hand grasp: {PICTURES}")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def parse_object(text: str):
    """The object of ``OBJECT``: a primitive spec or a mesh file.

    Parameters
    ----------
    text : str
        ``sphere:R``, ``box:X,Y,Z`` (side lengths), ``cylinder:R,H`` (radius and height,
        axis z), in metres; anything else is a mesh file.

    Returns
    -------
    GraspObject

    Raises
    ------
    InputError
        Naming ``OBJECT``, for a primitive whose numbers are wrong, or a name that is neither
        a primitive spec nor an existing file.

    """
    from graspkit.geometry import objects

    match = _PRIMITIVE.match(text.strip())
    if match:
        kind = match.group(1).lower()
        shape, count = PRIMITIVES[kind]
        values = numbers(match.group(2), f"OBJECT {kind}:{shape}", count)
        if min(values) <= 0:
            raise InputError(f"OBJECT {kind}:{shape}: every size must be > 0, got {text!r}")
        if kind == "sphere":
            return objects.Sphere(values[0])
        if kind == "box":
            return objects.Box(values)
        return objects.Cylinder(values[0], values[1])
    if not Path(text).is_file():
        spec = ", ".join(f"{kind}:{shape}" for kind, (shape, _) in PRIMITIVES.items())
        raise InputError(f"OBJECT: {text!r} is neither a primitive ({spec}) nor a mesh file")
    from graspkit.cli.objects import load_mesh

    return load_mesh(text)


def _check_options(args: argparse.Namespace) -> None:
    """Refuse options that do not go together, before any work."""
    if args.search:
        if args.palm_pose is not None:
            raise InputError("--search chooses the palm pose; drop --palm-pose")
        if not args.close:
            raise InputError("--search closes every palm pose it tries; drop --no-close")
    else:
        given = [
            option
            for option, value in (
                ("--budget", args.budget),
                ("--top", args.top),
                ("--approach", args.approach),
                ("--validate", args.validate or None),
                ("--workers", args.workers),
            )
            if value is not None
        ]
        if given:
            verb = "go" if len(given) > 1 else "goes"
            raise InputError(f"{', '.join(given)} only {verb} with --search")


def _search(scene: Any, args: argparse.Namespace, models: Any, theta: Any) -> Any:
    """Run :func:`graspkit.synthesis.hand_search` with the command's options.

    ``--theta`` is the opening posture and ``--approach`` the palm's approach axis (both
    inferred by the search where not given); ``--validate`` simulates the candidates.
    """
    from graspkit import synthesis

    options: dict[str, Any] = {"seed": args.seed, "validate": args.validate}
    if args.workers is not None:
        options["workers"] = args.workers
    if args.budget is not None:
        options["budget"] = args.budget
    if args.top is not None:
        options["top"] = args.top
    return synthesis.hand_search(
        scene,
        models=models,
        theta0=theta,
        approach=args.approach,
        max_penetration=args.max_penetration,
        mass=args.mass,
        **options,
    )


def grasp(args: argparse.Namespace) -> int:
    """``graspkit grasp HAND OBJECT``: close a hand on an object and report the grasp.

    Parameters
    ----------
    args : argparse.Namespace
        ``hand``, ``object``, ``palm``, ``palm_pose``, ``theta``, ``close``,
        ``max_penetration``, ``model``, ``mu``, ``gamma``, ``mass``, ``search``, ``budget``,
        ``top``, ``seed``, ``out``, ``plot``, ``json``.

    Returns
    -------
    int
        0, or 1 when ε is not computable (the closure test was undecided).

    Raises
    ------
    InputError
        For a hand or object that cannot be loaded, joint values outside the limits (naming
        the joint), a zero quaternion, options that do not go together, or a palm pose and
        posture where no link touches the object.

    """
    import numpy as np

    from graspkit import scene as scenes
    from graspkit.cli.kinematics import _load_hand
    from graspkit.geometry import spatial
    from graspkit.io.grasp_report import contact_columns, hand_grasp_report, hand_search_rows
    from graspkit.io.tables import check_output, write_table
    from graspkit.kinematics import hand as hands
    from graspkit.statics.contact import contact_model
    from graspkit.synthesis import palm_search

    _check_options(args)
    if args.out:
        check_output(args.out)
    check_plot(args.plot)
    models = contact_model(args.model, args.mu, args.gamma, where="--model")
    loaded = _load_hand(hands, args.hand, args.palm)
    obj = parse_object(args.object)
    if args.palm_pose is not None:
        quaternion = spatial.unit_quaternion(args.palm_pose[3:], "--palm-pose", given_as_unit=True)
        pose = spatial.pose(spatial.rotation_from_quaternion(quaternion), args.palm_pose[:3])
    else:
        pose = palm_search.default_palm_pose(obj)
        quaternion = spatial.quaternion_from_rotation(pose[:3, :3])
    if args.theta is None:
        theta = loaded.neutral_theta()
    else:
        theta = loaded.check_joint_limits(np.array(numbers(args.theta, "--theta")), "--theta")
    scene = scenes.Scene(loaded, obj)
    found, reasons = None, None
    if args.search:
        found = _search(scene, args, models, None if args.theta is None else theta)
        if len(found.scores) == 0:
            what = "held in simulation" if args.validate else "made a grasp"
            raise InputError(f"--search: no palm pose {what}; try a larger --budget")
        pose = np.asarray(found.palm_poses[0], dtype=float)
        quaternion = spatial.quaternion_from_rotation(pose[:3, :3])
        theta = np.asarray(found.thetas[0], dtype=float)
    elif args.close:
        closed = scene.close(theta, pose, max_penetration=args.max_penetration)
        theta, reasons = closed.theta, list(closed.reasons)
    if not scene.touching(theta, pose):
        hint = " (try without --no-close)" if not args.close and not args.search else ""
        raise InputError(f"--palm-pose, --theta: no link of the hand touches the object{hint}")
    gravity = np.asarray(GRAVITY)
    evaluation = scenes.evaluate(scene, theta, pose, models, mass=args.mass, gravity=gravity)
    report = hand_grasp_report(
        args.hand,
        args.object,
        evaluation,
        palm_pose=pose,
        quaternion=quaternion,
        reasons=reasons,
        mass=args.mass,
        gravity=gravity,
        max_penetration=args.max_penetration,
    )
    if found is not None:
        report["search"] = hand_search_rows(found)
        if args.validate:
            report["validation"] = {
                "protocol": "DexGraspBench",
                "simulated": found.simulated,
                "held": found.held,
                "held_share": found.held_share,
            }
    if args.out:
        write_table(
            args.out,
            contact_columns(evaluation.grasp.scene_contacts),
            {"hand": args.hand, "object": args.object, "epsilon": evaluation.epsilon},
        )
    if args.plot:
        plot(args.plot, "hand_grasp", evaluation.grasp, scene, evaluation.hold)
    if args.json:
        del report["text"]
        print(json.dumps(report, indent=2, allow_nan=False))
    else:
        text = report["text"]
        if found is not None:
            from graspkit.io.grasp_report import hand_search_table

            text = hand_search_table(args.hand, args.object, found) + "\n\nBest:\n" + text
            if args.validate:
                text = (
                    f"Validated under DexGraspBench: {found.held} of {found.simulated} simulated "
                    f"candidates held ({100.0 * found.held_share:.1f} %)\n\n" + text
                )
        print(text)
    computable = bool(np.isfinite(evaluation.epsilon))
    return warn_not_computable(0 if computable else 1, 1, "epsilon")
