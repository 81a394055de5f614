"""``graspkit learn train|eval``: the learned grasp model (:mod:`graspkit.learn`).

``graspkit learn train DATASET --out model.pt`` trains the network on a dataset's exact labels,
holding out whole objects (``--holdout`` names them, or gives the share to hold out), and
prints which objects were held out and the loss; ``graspkit learn eval MODEL DATASET`` scores a
model on the dataset's objects it was not trained on (closure ROC AUC, ε R² and Spearman, the
throughput against exact ε) and ``--plot`` draws the calibration plot. Both need the ``learn``
extra (PyTorch).
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from graspkit import defaults
from graspkit.cli.common import command, integer, progress_setting, seed_option
from graspkit.errors import InputError
from graspkit.io.limits import MAX_EPOCHS

MODEL_SUFFIXES = (".pt",)
"""What ``--out`` of ``learn train`` writes."""

PLOT_SUFFIXES = (".png", ".svg", ".pdf")
"""What ``--plot`` of ``learn eval`` writes (matplotlib)."""


def add_parser(commands: Any) -> None:
    """Add ``graspkit learn`` with its ``train`` and ``eval`` subcommands.

    Parameters
    ----------
    commands : argparse subparsers action
        Where commands are added.

    """
    learn = command(
        commands,
        "learn",
        "train and evaluate the learned grasp model (closure probability and epsilon)",
        "A permutation- and rigid-motion-invariant network over contacts, trained on a "
        "dataset's exact labels with whole objects held out (the 'learn' extra: PyTorch).",
    )
    actions = learn.add_subparsers(dest="learn_command", required=True, metavar="ACTION")
    train = command(
        actions,
        "train",
        "train a model on a dataset, holding out whole objects",
        "Train the network on the grasps of a dataset folder (_manifest.json and "
        "data/<object>/part-*.parquet), holding out whole objects, and write the model.",
    )
    train.add_argument("dataset", metavar="DATASET", help="the dataset's folder")
    train.add_argument("--out", required=True, help="the model file to write (.pt)")
    train.add_argument(
        "--epochs",
        type=integer(1, MAX_EPOCHS),
        default=defaults.LEARN_EPOCHS,
        help="passes over the training grasps",
    )
    train.add_argument(
        "--width",
        type=integer(1, 1024),
        default=defaults.LEARN_WIDTH,
        help="hidden width of the contact and head layers",
    )
    train.add_argument(
        "--pair",
        type=integer(1, 1024),
        default=defaults.LEARN_PAIR,
        help="width of the pair layer",
    )
    train.add_argument(
        "--holdout",
        metavar="IDS|SHARE",
        help=f"objects to hold out, comma separated, or the share of them held out at random "
        f"(default {defaults.LEARN_HOLDOUT})",
    )
    seed_option(train, "seed (>= 0)")
    _threads(train)
    train.add_argument("--json", action="store_true", help="print the summary as JSON")
    evaluate = command(
        actions,
        "eval",
        "score a model on a dataset's held-out objects",
        "Closure ROC AUC and calibration, epsilon R^2 and Spearman's rank correlation, and "
        "the throughput of prediction against exact epsilon on the same batch, on the "
        "dataset's objects that the model was not trained on.",
    )
    evaluate.add_argument("model", metavar="MODEL", help="a model file (graspkit learn train)")
    evaluate.add_argument("dataset", metavar="DATASET", help="the dataset's folder")
    evaluate.add_argument(
        "--plot", help=f"also draw the calibration plot: {', '.join(PLOT_SUFFIXES)}"
    )
    _threads(evaluate)
    evaluate.add_argument("--json", action="store_true", help="print one JSON object")


def _threads(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--threads",
        type=integer(1, 1024),
        help="PyTorch threads (default: PyTorch's own; 1 is fastest for small batches on a "
        "busy machine)",
    )


def _holdout(text: str | None) -> list[str] | float | None:
    """``--holdout``: None, a share (a number) or object ids (comma separated)."""
    if text is None:
        return None
    try:
        share = float(text)
    except ValueError:
        names = [part.strip() for part in text.split(",") if part.strip()]
        if not names:
            raise InputError(f"--holdout: expected object ids or a share, got {text!r}") from None
        return names
    if not (math.isfinite(share) and 0.0 < share < 1.0):
        raise InputError(f"--holdout: a share must lie strictly between 0 and 1, got {text!r}")
    return share


def learn(args: argparse.Namespace) -> int:
    """Run ``graspkit learn train`` or ``graspkit learn eval``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        0 when done.

    Raises
    ------
    InputError
        For a bad option, dataset or model file (printed as one line, exit status 2).
    MissingExtraError
        Without PyTorch (the ``learn`` extra) or, for ``--plot``, matplotlib.

    """
    from graspkit.io.tables import check_output

    if args.threads is not None:
        from graspkit.learn._torch import torch

        torch.set_num_threads(args.threads)
    if args.learn_command == "train":
        check_output(args.out, "--out", MODEL_SUFFIXES)
        return _train(args)
    if args.plot is not None:
        check_output(args.plot, "--plot", PLOT_SUFFIXES)
    return _evaluate(args)


def _train(args: argparse.Namespace) -> int:
    holdout = _holdout(args.holdout)
    from graspkit.learn.training import train

    result = train(
        args.dataset,
        epochs=args.epochs,
        seed=args.seed,
        holdout=holdout,
        width=args.width,
        pair=args.pair,
        progress=progress_setting(),
    )
    result.model.save(args.out)
    summary = {
        "model": args.out,
        "trained_on": list(result.trained_on),
        "held_out": list(result.held_out),
        "grasps": result.model.training["grasps"],
        "epochs": args.epochs,
        "loss_first_epoch": float(result.losses[0]),
        "loss_last_epoch": float(result.losses[-1]),
    }
    if args.json:
        print(json.dumps(summary))
        return 0
    print(
        f"Trained on {summary['grasps']} grasps of {len(result.trained_on)} objects, "
        f"{args.epochs} epochs: loss {summary['loss_first_epoch']:.4g} -> "
        f"{summary['loss_last_epoch']:.4g}"
    )
    print(f"  held out ({len(result.held_out)}): {', '.join(result.held_out)}")
    print(f"  wrote {args.out}")
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from graspkit.learn.evaluation import evaluate, plot_calibration
    from graspkit.learn.model import load

    scores = evaluate(load(args.model), args.dataset)
    if args.plot is not None:
        plot_calibration(scores, args.plot)
    if args.json:
        fields = (
            "grasps",
            "closure_auc",
            "epsilon_r2",
            "epsilon_spearman",
            "closure_epsilon_r2",
            "closure_epsilon_spearman",
            "success_auc",
            "calibration_error",
            "timed",
            "predict_seconds",
            "exact_seconds",
            "threads",
        )
        found = {name: getattr(scores, name) for name in fields}
        found = {
            k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in found.items()
        }
        print(json.dumps({"objects": list(scores.objects), **found, "speedup": scores.speedup}))
        return 0
    print(scores)
    return 0
