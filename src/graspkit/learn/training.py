r"""Training the grasp network on a dataset, split by object (docs/conventions.md §16).

The objects are split, never the grasps: every grasp of a held-out object is kept out of
training, so the evaluation measures how the network does on objects it has not seen. The loss
per mini-batch is

.. math:: L = \operatorname{BCE}(z_c, c) + \operatorname{mean}\, r^2 + \operatorname{BCE}(z_s, s),
          \qquad r = \begin{cases} z - \varepsilon / u & \varepsilon > 0 \\
          \max(z, 0) & \varepsilon = 0 \end{cases}

over the examples whose label is decided (``z`` the network's signed ε score, ``u`` =
:data:`~graspkit.learn.network.EPSILON_UNIT`: a grasp with ε = 0 only has to score ``z ≤ 0``,
a regression censored at 0; the success term only where the dataset was simulated),
minimised by Adam (Kingma & Ba, 2015) with a cosine-decaying learning rate. No augmentation:
the network is invariant to relabelling the contacts and to rigid motions by construction
(:mod:`graspkit.learn.network`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from graspkit import defaults
from graspkit._progress import progress_bar
from graspkit.errors import InputError
from graspkit.learn._torch import torch
from graspkit.learn.data import LabelledGrasps, read
from graspkit.learn.domain import domain_of
from graspkit.learn.model import LearnedModel
from graspkit.learn.network import EPSILON_UNIT, GraspNet
from graspkit.validation import check_positive, check_positive_int, check_seed

BATCH = 256
"""Grasps per mini-batch."""

LEARNING_RATE = 3e-3
"""Adam's initial learning rate (decays to 0 on a cosine)."""


@dataclass(frozen=True)
class TrainResult:
    """A trained model and how training went.

    Attributes
    ----------
    model : LearnedModel
        The model (its ``training`` record holds the fields below too).
    losses : ndarray, shape (epochs,)
        Mean training loss of each epoch.
    trained_on : tuple of str
        The objects whose grasps were trained on.
    held_out : tuple of str
        The objects held out (none of their grasps was seen).

    """

    model: LearnedModel
    losses: NDArray[np.float64]
    trained_on: tuple[str, ...]
    held_out: tuple[str, ...]


def split(
    objects: NDArray[np.str_], holdout: Sequence[str] | float | None, seed: int
) -> tuple[list[str], list[str]]:
    """Split a dataset's objects into trained-on and held-out ones.

    Parameters
    ----------
    objects : ndarray of str
        The object of every example.
    holdout : sequence of str, float or None
        Object ids to hold out; or the share of objects to hold out, chosen at random by
        ``seed``; None for ``defaults.LEARN_HOLDOUT``.
    seed : int
        Seed of the random choice.

    Returns
    -------
    trained_on, held_out : list of str
        Sorted object ids; neither is empty.

    Raises
    ------
    InputError
        Naming ``holdout``: an id the dataset does not hold, a share outside (0, 1), or a
        split that leaves no object on one side (a dataset of one object cannot be split).

    """
    names = sorted(set(objects.tolist()))
    if holdout is None or isinstance(holdout, float):
        share = defaults.LEARN_HOLDOUT if holdout is None else holdout
        if not 0.0 < share < 1.0:
            raise InputError(f"holdout: a share of the objects must lie in (0, 1), got {share}")
        count = max(1, round(share * len(names)))
        order = np.random.default_rng(seed).permutation(len(names))
        held = sorted(names[i] for i in order[:count])
    else:
        held = sorted(set(holdout))
        missing = [name for name in held if name not in names]
        if missing:
            raise InputError(
                f"holdout: the dataset holds no object {missing[0]!r} "
                f"(it holds {', '.join(names[:5])}{', ...' if len(names) > 5 else ''})"
            )
    trained = [name for name in names if name not in held]
    if not trained or not held:
        raise InputError(
            f"holdout: the split of the dataset's {len(names)} objects must leave at least one "
            "to train on and one held out"
        )
    return trained, held


def _loss(net: GraspNet, x, m, c, e, s) -> torch.Tensor:
    """The training loss of one mini-batch (the module's formula)."""
    y = net(x, m)
    total = y.new_zeros(())
    known = ~torch.isnan(c)
    if known.any():
        total = total + torch.nn.functional.binary_cross_entropy_with_logits(y[known, 0], c[known])
    known = ~torch.isnan(e)
    if known.any():
        z, target = y[known, 1], e[known] / EPSILON_UNIT
        # A grasp with ε = 0 only needs z <= 0 (censored at 0); one with ε > 0 needs z = ε/u.
        miss = torch.where(target > 0, z - target, z.clamp(min=0.0))
        total = total + torch.mean(miss**2)
    known = ~torch.isnan(s)
    if known.any():
        total = total + torch.nn.functional.binary_cross_entropy_with_logits(y[known, 2], s[known])
    return total


def _device(device: str | None) -> torch.device:
    if device is None:
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    try:
        return torch.device(device)
    except RuntimeError as exc:
        raise InputError(f"device: {device!r} is not a torch device ({exc})") from exc


def train(
    dataset: str | Path | LabelledGrasps,
    *,
    epochs: int = defaults.LEARN_EPOCHS,
    seed: int = defaults.SEED,
    holdout: Sequence[str] | float | None = None,
    width: int = defaults.LEARN_WIDTH,
    pair: int = defaults.LEARN_PAIR,
    batch: int = BATCH,
    learning_rate: float = LEARNING_RATE,
    device: str | None = None,
    progress: bool | None = None,
) -> TrainResult:
    """Train a grasp network on a dataset's exact labels, holding out whole objects.

    Parameters
    ----------
    dataset : str, Path or LabelledGrasps
        A dataset folder (:func:`graspkit.learn.data.read`) or examples read already.
    epochs : int
        Passes over the training grasps.
    seed : int
        Seed (``≥ 0``) of the split, the initial weights and the batch order; on the CPU the
        same seed gives the same model.
    holdout : sequence of str, float or None
        The objects to hold out, or the share of them (see :func:`split`).
    width : int
        Hidden width of the network's contact and head layers.
    pair : int
        Width of its pair layer.
    batch : int
        Grasps per mini-batch.
    learning_rate : float
        Adam's initial learning rate.
    device : str, optional
        A torch device (``"cpu"``, ``"cuda"``); default a GPU when one is present.
    progress : bool or None
        Progress over the epochs on standard error (False: none; a bar in a terminal,
        periodic lines elsewhere: :func:`graspkit._progress.progress_bar`).

    Returns
    -------
    TrainResult

    Raises
    ------
    InputError
        Naming the argument: invalid values, a dataset that cannot be read or split, or no
        training grasp with a decided label.

    """
    n_epochs = check_positive_int(epochs, "epochs")
    size = check_positive_int(batch, "batch")
    rate = check_positive(learning_rate, "learning_rate")
    seed = check_seed(seed)
    examples = dataset if isinstance(dataset, LabelledGrasps) else read(dataset)
    trained_on, held_out = split(examples.objects, holdout, seed)
    inside = np.isin(examples.objects, trained_on)
    if not np.any(inside & ~(np.isnan(examples.closure) & np.isnan(examples.success))):
        raise InputError("dataset: no training grasp has a decided label")
    where = _device(device)
    torch.manual_seed(seed)
    net = GraspNet(width, pair).to(where)
    tensors = [
        torch.from_numpy(array[inside]).to(where)
        for array in (
            examples.rows,
            examples.mask,
            examples.closure.astype(np.float32),
            examples.epsilon.astype(np.float32),
            examples.success.astype(np.float32),
        )
    ]
    count = int(tensors[0].shape[0])
    steps = n_epochs * -(-count // size)
    optimiser = torch.optim.Adam(net.parameters(), lr=rate)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, T_max=steps)
    order = torch.Generator().manual_seed(seed)
    losses = np.zeros(n_epochs)
    bar = progress_bar(n_epochs, "train", "epoch", progress)
    net.train()
    for epoch in range(n_epochs):
        permutation = torch.randperm(count, generator=order).to(where)
        total = 0.0
        for start in range(0, count, size):
            chosen = permutation[start : start + size]
            loss = _loss(net, *(t[chosen] for t in tensors))
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            schedule.step()
            total += float(loss.detach()) * int(chosen.shape[0])
        losses[epoch] = total / count
        bar.set_postfix_str(f"loss {losses[epoch]:.4g}", refresh=False)
        bar.update(1)
    bar.close()
    net.eval()
    net.to("cpu")
    record = {
        "dataset": examples.source,
        "trained_on": trained_on,
        "held_out": held_out,
        "epochs": n_epochs,
        "seed": seed,
        "width": net.width,
        "pair": net.pair_width,
        "grasps": count,
        "losses": [float(v) for v in losses],
        "success_head": bool(np.any(~np.isnan(examples.success[inside]))),
        "domain": domain_of(grasp for grasp, rows in examples.grasps if np.any(inside[rows])),
        "device": str(where),
    }
    return TrainResult(LearnedModel(net, record), losses, tuple(trained_on), tuple(held_out))
