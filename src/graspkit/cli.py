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
    analyze.add_argument("--json", action="store_true", help="print one JSON object")
    analyze.add_argument("--cone", choices=("exact", "linear"), help="override the spec's cone")
    analyze.add_argument("--edges", type=int, help="override the spec's number of cone edges")
    return parser


def _analyze(args: argparse.Namespace) -> int:
    from graspkit.closure import force_closure
    from graspkit.forces import contact_forces
    from graspkit.io.report import json_report, text_report
    from graspkit.io.spec import build_grasp, load_spec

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
    if args.json:
        print(json.dumps(json_report(grasp, closure, forces, spec.name), indent=2))
    else:
        print(text_report(grasp, closure, forces, spec.name))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 success, 2 bad input)."""
    args = _parser().parse_args(argv)
    try:
        return _analyze(args)
    except InputError as exc:
        message = " ".join(str(exc).split())
        print(f"graspkit: error: {message}", file=sys.stderr)
        return 2


def run() -> None:
    """Console-script entry point: exit with :func:`main`'s status."""
    sys.exit(main())


if __name__ == "__main__":
    run()
