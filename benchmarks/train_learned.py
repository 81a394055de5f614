"""Make the shipped weights of the learned grasp model, from a dataset this script generates.

1. Generates (or finishes: the run resumes) a dataset of random 3-finger grasps of hard
   fingers, μ = 0.5, on the 78 YCB objects (``graspkit.dataset.generate``, the ``ycb`` and
   ``dataset`` extras), ``--per-object`` grasps each, seed 0.
2. Trains the network (``graspkit.learn.train``) on 62 objects, holding out every fifth YCB
   object in name order (16 objects, :data:`HELD_OUT`): none of their grasps is trained on.
3. Evaluates it on the held-out objects (``graspkit.learn.evaluate``: closure ROC AUC, ε R²
   and Spearman, the throughput of prediction against exact ε on the same batch) and writes
   the calibration plot.
4. Writes the model to ``--out`` (default: the package's shipped weights).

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


def held_out() -> list[str]:
    """Every fifth YCB object in name order."""
    return [source.id for source in resolve("ycb")][::5]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default="learn-ycb", help="the dataset's folder")
    parser.add_argument("--per-object", type=int, default=400, help="grasps per object")
    parser.add_argument("--epochs", type=int, default=defaults.LEARN_EPOCHS)
    parser.add_argument("--workers", type=int, default=2, help="dataset worker processes")
    parser.add_argument("--out", default=str(shipped_path()), help="the model file")
    parser.add_argument(
        "--plot", default="docs/figures/learned_calibration.png", help="the calibration plot"
    )
    parser.add_argument("--threads", type=int, default=1, help="PyTorch threads")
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
        chunk=args.per_object,
        workers=args.workers,
    )
    print(
        f"dataset: {summary.computed_rows} grasps computed in {time.perf_counter() - began:.0f} s"
    )
    began = time.perf_counter()
    examples = learn.read(args.data)
    print(f"read and relabelled {len(examples)} grasps in {time.perf_counter() - began:.1f} s")
    began = time.perf_counter()
    result = learn.train(examples, epochs=args.epochs, seed=0, holdout=held_out(), progress=True)
    print(
        f"trained on {len(result.trained_on)} objects ({result.model.training['grasps']} "
        f"grasps), {args.epochs} epochs in {time.perf_counter() - began:.0f} s "
        f"({torch.get_num_threads()} threads): loss {result.losses[0]:.4g} -> "
        f"{result.losses[-1]:.4g}"
    )
    evaluation = learn.evaluate(result.model, examples)
    print(evaluation)
    learn.plot_calibration(evaluation, args.plot)
    out = result.model.save(args.out)
    print(f"wrote {out} ({out.stat().st_size / 1024:.0f} KiB) and {args.plot}")


if __name__ == "__main__":  # Dask starts worker processes, which import this file
    main()
