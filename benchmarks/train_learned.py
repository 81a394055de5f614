"""Make the shipped weights of the learned grasp model, from a dataset this script generates.

1. Generates (or finishes: the run resumes) a dataset of random 3-finger grasps of hard
   fingers, μ = 0.5, on the 78 YCB objects (``graspkit.dataset.generate``, the ``ycb`` and
   ``dataset`` extras), ``--per-object`` grasps each, seed 0, in partitions of 400.
2. With ``--validate``: trains on 50 objects and scores the 12 validation objects
   (:func:`validation`). The network's widths, the epochs and the closure threshold were
   chosen on these numbers; the test objects below took no part in choosing anything.
3. Trains the network (``graspkit.learn.train``) on 62 objects, holding out the 16 test
   objects, every fifth YCB object in name order (:func:`held_out`): none of their grasps is
   trained on.
4. Evaluates it on the test objects (``graspkit.learn.evaluate``: closure ROC AUC, ε R²
   and Spearman, the throughput of prediction against exact ε on the same batch) and writes
   the calibration plot.
5. Writes the model to ``--out`` (default: the package's shipped weights).

Run from the repository root: ``python benchmarks/train_learned.py`` (README, "The learned
alternative"). The numbers it prints are the README's.
"""

from __future__ import annotations

import argparse
import time

import torch

from graspkit import dataset, defaults, learn
from graspkit.dataset.sources import resolve
from graspkit.learn.model import shipped_path

FINGERS, MODEL, MU = 3, "hard", 0.5
"""The grasps of the dataset."""


CHUNK = 400
"""Grasps per partition of the dataset."""


def held_out() -> list[str]:
    """The test objects: every fifth YCB object in name order (16)."""
    return [source.id for source in resolve("ycb")][::5]


def validation() -> list[str]:
    """The validation objects: every fifth of the other 62, from the third (12)."""
    test = set(held_out())
    return [source.id for source in resolve("ycb") if source.id not in test][2::5]


def fit(examples: learn.LabelledGrasps, epochs: int, holdout: list[str]) -> learn.TrainResult:
    """Train with the shipped settings, holding out ``holdout``, and report the time."""
    began = time.perf_counter()
    result = learn.train(examples, epochs=epochs, seed=0, holdout=holdout, progress=True)
    print(
        f"trained on {len(result.trained_on)} objects ({result.model.training['grasps']} "
        f"grasps), {epochs} epochs in {time.perf_counter() - began:.0f} s "
        f"({torch.get_num_threads()} threads): loss {result.losses[0]:.4g} -> "
        f"{result.losses[-1]:.4g}"
    )
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default="learn-ycb", help="the dataset's folder")
    parser.add_argument("--per-object", type=int, default=2000, help="grasps per object")
    parser.add_argument("--epochs", type=int, default=defaults.LEARN_EPOCHS)
    parser.add_argument("--workers", type=int, default=2, help="dataset worker processes")
    parser.add_argument("--out", default=str(shipped_path()), help="the model file")
    parser.add_argument(
        "--plot", default="docs/figures/learned_calibration.png", help="the calibration plot"
    )
    parser.add_argument("--threads", type=int, default=2, help="PyTorch threads")
    parser.add_argument(
        "--validate", action="store_true", help="first score the settings on the validation set"
    )
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    began = time.perf_counter()
    summary = dataset.generate(
        "ycb",
        args.data,
        fingers=FINGERS,
        model=MODEL,
        mu=MU,
        per_object=args.per_object,
        seed=0,
        chunk=CHUNK,
        workers=args.workers,
    )
    print(
        f"dataset: {summary.computed_rows} grasps computed in {time.perf_counter() - began:.0f} s"
    )
    began = time.perf_counter()
    examples = learn.read(args.data)
    print(f"read and relabelled {len(examples)} grasps in {time.perf_counter() - began:.1f} s")
    if args.validate:
        trial = fit(examples, args.epochs, held_out() + validation())
        print("validation:", learn.evaluate(trial.model, examples, objects=validation()))
    result = fit(examples, args.epochs, held_out())
    evaluation = learn.evaluate(result.model, examples)
    print(evaluation)
    learn.plot_calibration(evaluation, args.plot)
    out = result.model.save(args.out)
    print(f"wrote {out} ({out.stat().st_size / 1024:.0f} KiB) and {args.plot}")


if __name__ == "__main__":  # Dask starts worker processes, which import this file
    main()
