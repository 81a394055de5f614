"""The ``graspkit`` command: a thin front over the library.

Exit status: 0 when the command computed its answer; 1 when it ran but its main answer is not
computable (NaN or inf, reported as "not computable") or a solver failed; 2 for bad input (an
argument, a spec file or its field, an output path, a missing extra), which prints one line
``graspkit: error: ...`` on standard error and never a traceback.

Commands live in :mod:`~graspkit.cli.statics` (analyze, rank), :mod:`~graspkit.cli.kinematics`
(roll, hand), :mod:`~graspkit.cli.objects` (sample, search), :mod:`~graspkit.cli.grasp` (grasp),
:mod:`~graspkit.cli.validate` (validate: grasps replayed in MuJoCo by :mod:`graspkit.sim`),
:mod:`~graspkit.cli.dataset` (dataset, dataset-info: :mod:`graspkit.dataset`) and
:mod:`~graspkit.cli.learn` (learn train, learn eval: :mod:`graspkit.learn`);
each imports what it needs when it runs, so ``graspkit --help`` loads no solver, mesh or
physics library. Defaults come from
:mod:`graspkit.defaults`, shared with the library, and ``--help`` shows them.

Progress (on standard error) shows on long runs: tqdm's bar in a terminal, periodic lines on a
pipe or in a file (:mod:`graspkit._progress`); ``GRASPKIT_PROGRESS=1`` forces the bar,
``GRASPKIT_PROGRESS=0`` turns progress off.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import warnings
from collections.abc import Sequence

from graspkit import __version__, defaults
from graspkit.cli.common import (
    PICTURES,
    TABLES,
    HelpFormatter,
    command,
    contact_options,
    edges_option,
    integer,
    mu_option,
    palm_option,
    seed_option,
    spacing_option,
)
from graspkit.errors import InputError, MissingExtraError, SolverError
from graspkit.io.limits import MAX_CONTACTS, MAX_GRASPS, MAX_SEARCH_BUDGET


class UsageError(Exception):
    """A command line argparse refuses; :func:`main` prints it as one line."""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (no usage block) and exit status 2."""

    def error(self, message: str):  # type: ignore[override]
        """Raise :class:`UsageError` instead of printing the usage and exiting."""
        raise UsageError(f"{message} (see `{self.prog} --help`)")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="graspkit",
        description="Mechanics of multifingered grasping.",
        epilog="Exit status: 0 done, 1 main answer not computable, 2 bad input. "
        "GRASPKIT_PROGRESS=1 forces progress bars on (0: off).",
        formatter_class=HelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"graspkit {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    analyze = command(
        commands,
        "analyze",
        "force closure, contact forces and quality of a grasp spec (YAML or JSON)",
        "Decide force closure with a certificate, find contact forces that apply the spec's "
        "wrench, and compute every quality index.",
    )
    analyze.add_argument("spec", help="path to a .yaml, .yml or .json spec")
    analyze.add_argument("--cone", choices=("exact", "linear"), help="override the spec's cone")
    edges_option(analyze, None, "override the spec's number of cone edges")
    analyze.add_argument("--plot", help=f"also draw a picture: {PICTURES}")
    analyze.add_argument("--json", action="store_true", help="print one JSON object")

    rank = command(
        commands,
        "rank",
        "rank grasps by Ferrari-Canny epsilon",
        "Compute epsilon for every grasp of the given specs (each a single grasp or a `grasps:` "
        "list) in batches, and print them best first.",
    )
    rank.add_argument("specs", nargs="+", help="spec files (.yaml, .yml, .json)")
    rank.add_argument("--norm", choices=("L1", "Linf"), default="L1", help="epsilon's norm")
    rank.add_argument(
        "--cone",
        choices=("linear", "exact"),
        default="linear",
        help="linearised cones (exact polytope answer) or the round cones (certified bracket)",
    )
    edges_option(rank, None, "cone edges (default: each spec's)")
    rank.add_argument("--top", type=integer(1), metavar="N", help="keep only the best N")
    rank.add_argument("--out", help=f"also write the table: {TABLES}")
    rank.add_argument("--json", action="store_true", help="print a JSON list")

    hand = command(
        commands,
        "hand",
        "hand Jacobian, manipulability, contact forces and joint torques of a hand posture",
        "Put a hand (a shipped model name or a URDF/MJCF file) at joint angles within its "
        "limits, with contacts at the fingertips facing their centroid (or those of --object), "
        "and report J_h's rank, manipulability, the hand indices and, for a wrench, forces and "
        "joint torques. --list-joints shows what the file became: the palm, the joints above "
        "it held fixed, each finger's tip and joints with their limits, and the couplings.",
    )
    hand.add_argument("model", nargs="?", help="shipped model name or .urdf/.xml file")
    listing = hand.add_mutually_exclusive_group()
    listing.add_argument("--list", action="store_true", help="list the shipped models")
    listing.add_argument(
        "--list-joints",
        action="store_true",
        help="list the palm, base joints, fingers, tips, joints, limits and couplings",
    )
    palm_option(hand)
    hand.add_argument(
        "--theta",
        help="independent joint values in --list-joints order, comma separated "
        "(default: mid-range)",
    )
    contact_options(hand, "--contact")
    hand.add_argument("--wrench", help="external wrench fx,fy,fz,tx,ty,tz to resist (N, N m)")
    hand.add_argument(
        "--object", help="object spec: pose, contact frames per fingertip, model, wrench"
    )
    hand.add_argument("--plot", help=f"also draw a picture: {PICTURES}")
    hand.add_argument("--json", action="store_true", help="print one JSON object")

    sample = command(
        commands,
        "sample",
        "sample grasps on a mesh, score them and write the table",
        "Sample k-finger grasps on a mesh (antipodal pairs for 2 fingers, random surface "
        "contacts otherwise) and write one row per grasp with its contacts and metrics.",
    )
    sample.add_argument("mesh", help="mesh file (STL, OBJ, PLY)")
    sample.add_argument(
        "--fingers",
        type=integer(2, MAX_CONTACTS),
        default=defaults.FINGERS,
        help="contacts per grasp",
    )
    mu_option(sample)
    sample.add_argument("-n", type=integer(1, MAX_GRASPS), default=1000, help="number of grasps")
    edges_option(sample, defaults.EDGES, "cone edges of the metrics")
    seed_option(sample)
    spacing_option(sample)
    sample.add_argument("--out", required=True, help=f"output table: {TABLES}")
    sample.add_argument("--json", action="store_true", help="print the summary as JSON")

    search = command(
        commands,
        "search",
        "search a mesh for high-epsilon grasps and print them ranked",
        "Stochastic hill climbing on the surface for the best k-finger grasps.",
    )
    search.add_argument("mesh", help="mesh file (STL, OBJ, PLY)")
    search.add_argument(
        "--fingers",
        type=integer(2, MAX_CONTACTS),
        default=defaults.FINGERS,
        help="contacts per grasp",
    )
    mu_option(search)
    search.add_argument(
        "--budget",
        type=integer(1, MAX_SEARCH_BUDGET),
        default=defaults.SEARCH_BUDGET,
        help="metric evaluations",
    )
    search.add_argument("--top", type=integer(1), default=10, help="grasps to report")
    search.add_argument(
        "--proposer",
        choices=("climb", "learned"),
        default="climb",
        help="hill climbing on epsilon, or the learned model ranking many random grasps "
        "(the 'learn' extra; the shipped weights)",
    )
    edges_option(search, defaults.EDGES, "cone edges of epsilon")
    seed_option(search)
    spacing_option(search)
    search.add_argument("--out", help=f"also write the ranked grasps: {TABLES}")
    search.add_argument("--plot", help=f"also draw the best grasp: {PICTURES}")
    search.add_argument("--json", action="store_true", help="print one JSON object")

    roll = command(
        commands,
        "roll",
        "integrate a rolling/sliding motion of a finger surface on an object surface",
        "Integrate Montana's contact equations for the piecewise-constant inputs of a roll "
        "spec, with the object pose, and report or write the trajectory (one row per time).",
    )
    roll.add_argument("spec", help="path to a roll spec (.yaml, .yml, .json)")
    roll.add_argument("--out", help=f"write the trajectory: {TABLES}")
    roll.add_argument("--plot", help=f"also draw a picture: {PICTURES}")
    roll.add_argument("--json", action="store_true", help="print the trajectory as JSON")

    from graspkit.cli import dataset, grasp, learn, validate

    grasp.add_parser(commands)
    validate.add_parser(commands)
    dataset.add_parser(commands)
    learn.add_parser(commands)
    return parser


RESUMABLE = ("dataset",)
"""Commands that pick up where an interrupted run stopped when run again."""

INTERRUPTED = 130
"""Exit status after Ctrl-C (128 + SIGINT, as shells report it)."""

BROKEN_PIPE = 141
"""Exit status when standard output's reader has gone (128 + SIGPIPE, as shells report it)."""

NUMBER_LISTS = ("--theta", "--wrench")
"""Options whose value is a comma-separated list of numbers, which may start with a minus."""

_NUMBER_LIST = re.compile(r"^-[\d.][\d.eE+\-]*(,[\s\d.eE+\-]*)*$")


def _join_number_lists(argv: Sequence[str]) -> list[str]:
    """Write ``--theta -0.2,0.5`` as ``--theta=-0.2,0.5`` (also ``--wrench``).

    argparse knows single negative numbers only, so it would take ``-0.2,0.5`` for an option.
    """
    out = list(argv)
    for i in range(len(out) - 1, 0, -1):
        if out[i - 1] in NUMBER_LISTS and _NUMBER_LIST.match(out[i]):
            out[i - 1 : i + 1] = [f"{out[i - 1]}={out[i]}"]
    return out


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: object = None,
    line: str | None = None,
) -> None:
    """Print a warning as one line, ``graspkit: warning: ...``, as errors are (no source line)."""
    print(f"graspkit: warning: {' '.join(str(message).split())}", file=sys.stderr)


def _fail(message: str) -> int:
    """Print ``graspkit: error: message`` as one line on standard error; return 2."""
    print(f"graspkit: error: {' '.join(message.split())}", file=sys.stderr)
    return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0 success, 1 main answer not computable or solver failure, 2 bad
        input (one line on standard error), 130 interrupted (Ctrl-C), 141 standard output
        closed by its reader.

    """
    try:
        args = _parser().parse_args(_join_number_lists(sys.argv[1:] if argv is None else argv))
    except UsageError as exc:
        return _fail(str(exc))
    except SystemExit as exc:  # --help and --version print and stop
        return exc.code if isinstance(exc.code, int) else 0
    from graspkit.cli import dataset, grasp, kinematics, learn, objects, statics, validate

    command = {
        "analyze": statics.analyze,
        "rank": statics.rank,
        "roll": kinematics.roll,
        "hand": kinematics.hand,
        "sample": objects.sample,
        "search": objects.search,
        "grasp": grasp.grasp,
        "validate": validate.validate,
        "dataset": dataset.dataset,
        "dataset-info": dataset.dataset_info,
        "learn": learn.learn,
    }[args.command]
    try:
        with warnings.catch_warnings():  # restores the hook after the command
            warnings.showwarning = _show_warning
            return command(args)
    except (InputError, MissingExtraError) as exc:
        return _fail(str(exc))
    except KeyboardInterrupt:
        resume = "; run the same command again to resume" if args.command in RESUMABLE else ""
        print(f"graspkit: interrupted{resume}", file=sys.stderr)
        return INTERRUPTED
    except BrokenPipeError:
        # The reader went away (`graspkit ... | head`): nothing more to say, and nothing to
        # flush into the closed pipe at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return BROKEN_PIPE
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        return _fail(f"{where}{exc.strerror or exc}")
    except SolverError as exc:
        _fail(f"solver failed: {exc}")
        return 1


def run() -> None:
    """Console-script entry point: exit with :func:`main`'s status.

    Standard output is flushed here, so that a reader that closed the pipe early gets the
    quiet :data:`BROKEN_PIPE` status instead of Python's "Exception ignored" message at exit.
    """
    status = main()
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        status = BROKEN_PIPE
    sys.exit(status)


if __name__ == "__main__":
    run()
