"""The ``graspkit`` command: a thin front over the library.

Errors in the input (spec fields, files, arguments, a missing extra) print one line and exit
with status 2. Commands live in :mod:`~graspkit.cli.statics` (analyze, rank),
:mod:`~graspkit.cli.kinematics` (roll, hand) and :mod:`~graspkit.cli.objects` (sample, search);
each imports what it needs when it runs.
"""

from __future__ import annotations

import argparse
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


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 success, 2 bad input)."""
    args = _parser().parse_args(argv)
    from graspkit.cli import kinematics, objects, statics

    command = {
        "analyze": statics.analyze,
        "rank": statics.rank,
        "roll": kinematics.roll,
        "hand": kinematics.hand,
        "sample": objects.sample,
        "search": objects.search,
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
