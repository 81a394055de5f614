"""``graspkit dataset OBJECTS...`` and ``graspkit dataset-info DIR``: grasp datasets at scale.

A thin front over :func:`graspkit.dataset.generate` and :func:`graspkit.dataset.info`
(docs/conventions.md §15 for the rows, the partitions and the manifest).
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from graspkit import defaults
from graspkit.cli.common import (
    command,
    contact_options,
    integer,
    progress_setting,
    seed_option,
    workers_option,
)
from graspkit.errors import InputError
from graspkit.io.limits import MAX_CONTACTS, MAX_HAND_BUDGET, MAX_PER_OBJECT


def add_parser(commands: Any) -> None:
    """Add ``graspkit dataset`` and ``graspkit dataset-info`` to the subcommands.

    Parameters
    ----------
    commands : argparse subparsers action
        Where commands are added.

    """
    make = command(
        commands,
        "dataset",
        "generate and score a grasp dataset on Dask, stored as partitioned Parquet",
        "Draw --per-object grasps of --fingers random contacts on each object (or, with "
        "--hand, search hand grasps with that budget), score each (closure, epsilon exact, "
        "linear and Linf, min friction, volume, sigma_min, isotropy; --simulate also replays "
        "it in MuJoCo) and write them to DIR/data as Parquet partitions of --chunk grasps, "
        "with DIR/_manifest.json. Runs on a new Dask LocalCluster of --workers processes, on "
        "--scheduler ADDRESS, or in this process (--scheduler local). Run it again to resume: "
        "complete partitions are kept; a changed parameter is refused.",
    )
    make.add_argument(
        "objects",
        nargs="+",
        help="mesh files, folders of meshes, or an installed object set (ycb)",
    )
    make.add_argument("--out", required=True, metavar="DIR", help="the dataset's folder")
    make.add_argument(
        "--fingers",
        type=integer(2, MAX_CONTACTS),
        default=defaults.FINGERS,
        help="contacts per point grasp",
    )
    contact_options(make)
    make.add_argument(
        "--per-object",
        type=integer(1, MAX_PER_OBJECT),
        default=defaults.DATASET_PER_OBJECT,
        metavar="N",
        help="grasps per object (with --hand: search evaluations per object)",
    )
    make.add_argument("--hand", help="hand grasps: a shipped hand model or a .urdf/.xml file")
    make.add_argument(
        "--simulate", action="store_true", help="also replay each grasp in MuJoCo (slow)"
    )
    seed_option(make, "seed of the dataset (an integer >= 0); the same seed, the same rows")
    make.add_argument(
        "--chunk",
        type=integer(1),
        default=defaults.DATASET_CHUNK,
        metavar="N",
        help="grasps per partition",
    )
    where = make.add_mutually_exclusive_group()
    workers_option(where, "worker processes of the local Dask cluster (default: one per core)")
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="an existing Dask scheduler (tcp://host:8786), or 'local' for this process",
    )

    info = command(
        commands,
        "dataset-info",
        "the manifest and per-object statistics of a grasp dataset",
        "Print a dataset's parameters, objects and package versions, and per object the "
        "grasps, closure rate and quantiles of epsilon (L1, exact cones) over its complete "
        "partitions.",
    )
    info.add_argument("dir", metavar="DIR", help="the dataset's folder")
    info.add_argument("--plot", help="also draw epsilon histograms per object: .png, .svg, .pdf")
    info.add_argument("--json", action="store_true", help="print one JSON object")


def dataset(args: argparse.Namespace) -> int:
    """``graspkit dataset OBJECTS... --out DIR``: generate (or resume) a dataset.

    Parameters
    ----------
    args : argparse.Namespace
        ``objects``, ``out``, ``fingers``, ``model``, ``mu``, ``gamma``, ``per_object``,
        ``hand``, ``simulate``, ``seed``, ``chunk``, ``workers``, ``scheduler``.

    Returns
    -------
    int
        0.

    """
    from graspkit.dataset import generate

    if args.hand is not None and args.per_object > MAX_HAND_BUDGET:
        raise InputError(
            f"--per-object: with --hand it is a hand search's budget, at most "
            f"{MAX_HAND_BUDGET:,} evaluations an object (about three a second), "
            f"got {args.per_object:,}"
        )
    summary = generate(
        args.objects,
        args.out,
        fingers=args.fingers,
        model=args.model,
        mu=args.mu,
        gamma=args.gamma,
        per_object=args.per_object,
        hand=args.hand,
        simulate=args.simulate,
        seed=args.seed,
        chunk=args.chunk,
        scheduler=args.scheduler,
        workers=args.workers,
        progress=progress_setting(),
    )
    print(summary.table())
    return 0


def dataset_info(args: argparse.Namespace) -> int:
    """``graspkit dataset-info DIR``: the manifest and statistics of a dataset.

    Parameters
    ----------
    args : argparse.Namespace
        ``dir``, ``plot``, ``json``.

    Returns
    -------
    int
        0.

    """
    from graspkit.dataset import info
    from graspkit.dataset.info import plot_epsilon

    summary = info(args.dir)
    if args.plot:
        plot_epsilon(args.dir, args.plot)
    found = summary.manifest
    if args.json:
        document = {
            "manifest": found,
            "partitions": summary.partitions,
            "complete": summary.complete,
            "objects": [
                {
                    "id": o.id,
                    "grasps": o.grasps,
                    "closure": o.closure,
                    "not_closure": o.not_closure,
                    "inconclusive": o.inconclusive,
                    "epsilon_quantiles": [None if v != v else v for v in o.epsilon],
                    "epsilon_undecided": o.undecided,
                }
                for o in summary.objects
            ],
        }
        print(json.dumps(document, indent=2, allow_nan=False))
        return 0
    parameters = ", ".join(f"{k} {v}" for k, v in found["parameters"].items())
    packages = ", ".join(f"{k} {v}" for k, v in found["packages"].items())
    print(f"Dataset {args.dir}: {len(found['objects'])} objects")
    print(f"  parameters: {parameters}")
    print(f"  seeding: {found['seeding']}")
    print(f"  packages: {packages}")
    repaired = [o["id"] for o in found["objects"] if o["repairs"]]
    if repaired:
        print(f"  meshes repaired when loaded: {', '.join(repaired)}")
    print(summary.table())
    return 0
