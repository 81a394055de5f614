r"""How well, and how fast, a model predicts the exact labels of objects it has not seen.

On the grasps of held-out objects (docs/conventions.md §16):

- closure: the ROC AUC of the predicted probability against exact-cone force closure, by the
  Mann–Whitney statistic (Hanley & McNeil, Radiology 143, 1982) with average ranks for ties,

  .. math:: \mathrm{AUC} = \frac{R_1 - n_1 (n_1 + 1) / 2}{n_1 n_0},

  and its calibration: the predictions cut into :data:`BINS` equal bins of probability, each
  with its mean prediction and the share that is closure, and the expected calibration error
  ``Σ_b (n_b / n) |mean_b − share_b|``;
- ε: the coefficient of determination ``R² = 1 − Σ (ε̂ − ε)² / Σ (ε − ε̄)²`` and Spearman's
  rank correlation, over every grasp with a decided ε and over the force-closure ones alone
  (the non-closure grasps all have ε = 0, so the first mixes ranking with classification);
- the throughput of :meth:`~graspkit.learn.model.LearnedModel.predict` against
  ``quality.epsilon(grasp, cone="exact")`` on the same batch, in the same run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from graspkit.errors import InputError, MissingExtraError
from graspkit.learn.data import LabelledGrasps, read
from graspkit.learn.model import LearnedModel, inference_threads
from graspkit.statics import quality

BINS = 10
"""Bins of predicted probability in the calibration table."""

TIMING = 32_768
"""Most grasps of the batch that prediction and exact ε are timed on."""

REPEATS = 3
"""Timed runs of each on that batch, alternating; the fastest of each counts (the others met a
busy machine)."""


@dataclass(frozen=True)
class Evaluation:
    """A model's scores on held-out objects (every field a plain number or array).

    Attributes
    ----------
    objects : tuple of str
        The objects evaluated (none was trained on).
    grasps : int
        Their grasps.
    closure_auc : float
        ROC AUC of the closure probability (NaN if only one class is present).
    epsilon_r2, epsilon_spearman : float
        R² and Spearman's ρ of ε over the grasps with a decided ε.
    closure_epsilon_r2, closure_epsilon_spearman : float
        The same over the force-closure grasps alone.
    success_auc : float
        ROC AUC of the success probability against simulated success (NaN without both).
    calibration : ndarray, shape (BINS, 3)
        Per bin: mean predicted probability, share of closure, grasps (NaN for empty bins).
    calibration_error : float
        Expected calibration error.
    predicted_epsilon, exact_epsilon, closure_probability, closure : ndarray, shape (grasps,)
        The values compared (NaN where a label is undecided).
    timed : int
        Grasps in the timed batch.
    predict_seconds, exact_seconds : float
        Wall time of ``model.predict`` and of exact ε on that batch (the fastest of
        :data:`REPEATS` runs each).
    threads : int
        PyTorch's intra-op threads of the timed prediction
        (:func:`~graspkit.learn.model.inference_threads`; exact ε runs its own thread pool).

    """

    objects: tuple[str, ...]
    grasps: int
    closure_auc: float
    epsilon_r2: float
    epsilon_spearman: float
    closure_epsilon_r2: float
    closure_epsilon_spearman: float
    success_auc: float
    calibration: NDArray[np.float64]
    calibration_error: float
    predicted_epsilon: NDArray[np.float64]
    exact_epsilon: NDArray[np.float64]
    closure_probability: NDArray[np.float64]
    closure: NDArray[np.float64]
    timed: int
    predict_seconds: float
    exact_seconds: float
    threads: int

    @property
    def speedup(self) -> float:
        """How many times faster prediction is than exact ε on the timed batch."""
        return self.exact_seconds / self.predict_seconds

    def __str__(self) -> str:
        lines = [
            f"Held-out objects ({len(self.objects)}): {', '.join(self.objects)}",
            f"  grasps: {self.grasps}, force closure: {int(np.nansum(self.closure))}",
            f"  closure ROC AUC: {self.closure_auc:.4f}  "
            f"(expected calibration error {self.calibration_error:.4f})",
            f"  epsilon R^2: {self.epsilon_r2:.4f}, Spearman: {self.epsilon_spearman:.4f}  "
            "(all grasps with a decided epsilon)",
            f"  epsilon R^2: {self.closure_epsilon_r2:.4f}, Spearman: "
            f"{self.closure_epsilon_spearman:.4f}  (force-closure grasps only)",
        ]
        if not np.isnan(self.success_auc):
            lines.append(f"  simulated success ROC AUC: {self.success_auc:.4f}")
        lines.append(
            f"  throughput on {self.timed} grasps: predict {self.predict_seconds * 1e3:.3g} ms, "
            f"exact epsilon {self.exact_seconds * 1e3:.4g} ms: {self.speedup:.1f}x faster "
            f"({self.threads} torch thread{'s' if self.threads > 1 else ''})"
        )
        return "\n".join(lines)


def roc_auc(labels: NDArray[np.float64], scores: NDArray[np.float64]) -> float:
    """ROC AUC of ``scores`` for binary ``labels`` (the module's formula).

    Parameters
    ----------
    labels : ndarray, shape (n,)
        1 or 0 (NaN entries are left out).
    scores : ndarray, shape (n,)
        Higher means more likely 1.

    Returns
    -------
    float
        The AUC, NaN if one class is absent.

    """
    known = ~np.isnan(labels)
    y, s = labels[known] == 1, scores[known]
    positive, negative = int(y.sum()), int((~y).sum())
    if positive == 0 or negative == 0:
        return float("nan")
    ranks = stats.rankdata(s)
    return float((ranks[y].sum() - positive * (positive + 1) / 2) / (positive * negative))


def _r2(predicted: NDArray[np.float64], exact: NDArray[np.float64]) -> float:
    spread = np.sum((exact - exact.mean()) ** 2)
    if exact.size < 2 or spread == 0.0:
        return float("nan")
    return float(1.0 - np.sum((predicted - exact) ** 2) / spread)


def _spearman(predicted: NDArray[np.float64], exact: NDArray[np.float64]) -> float:
    if exact.size < 2 or np.all(exact == exact[0]) or np.all(predicted == predicted[0]):
        return float("nan")
    return float(stats.spearmanr(predicted, exact).statistic)


def calibration_table(
    labels: NDArray[np.float64], probability: NDArray[np.float64], bins: int = BINS
) -> tuple[NDArray[np.float64], float]:
    """Reliability of predicted probabilities: per bin the mean, the share and the count.

    Parameters
    ----------
    labels : ndarray, shape (n,)
        1 or 0 (NaN entries are left out).
    probability : ndarray, shape (n,)
        Predicted probabilities of 1.
    bins : int
        Equal-width bins on [0, 1].

    Returns
    -------
    table : ndarray, shape (bins, 3)
        Mean prediction, share of 1 and count of each bin (NaN mean and share when empty).
    error : float
        Expected calibration error (the module's formula).

    """
    known = ~np.isnan(labels)
    y, p = labels[known], probability[known]
    which = np.clip((p * bins).astype(int), 0, bins - 1)
    table = np.full((bins, 3), np.nan)
    for b in range(bins):
        inside = which == b
        table[b, 2] = inside.sum()
        if inside.any():
            table[b, 0], table[b, 1] = p[inside].mean(), y[inside].mean()
    filled = table[:, 2] > 0
    error = float(
        np.sum(table[filled, 2] * np.abs(table[filled, 0] - table[filled, 1])) / max(y.size, 1)
    )
    return table, error


def _held_out(model: LearnedModel, examples: LabelledGrasps, objects) -> list[str]:
    """The objects to evaluate: given ones, or every object of the dataset not trained on."""
    seen = set(model.training.get("trained_on", ()))
    present = sorted(set(examples.objects.tolist()))
    if objects is None:
        chosen = [name for name in present if name not in seen]
        if not chosen:
            raise InputError(
                f"dataset: the model was trained on every one of its {len(present)} objects, "
                "so none is held out to evaluate on"
            )
        return chosen
    chosen = sorted(set(objects))
    for name in chosen:
        if name not in present:
            raise InputError(f"objects: the dataset holds no object {name!r}")
        if name in seen:
            raise InputError(f"objects: {name!r} was trained on; evaluate on held-out objects")
    return chosen


def _seconds(run) -> float:
    """The wall time of one call of ``run``."""
    began = time.perf_counter()
    run()
    return time.perf_counter() - began


def _timing(model: LearnedModel, examples: LabelledGrasps) -> tuple[int, float, float, int]:
    """Grasps, seconds of prediction and exact ε, and threads, on the largest group (≤ TIMING).

    The two alternate, :data:`REPEATS` runs each, so a slow spell of the machine meets both;
    the fastest run of each counts.
    """
    grasp, _ = max(examples.grasps, key=lambda pair: pair[1].size)
    batch = grasp[: min(TIMING, grasp.batch_shape[0])]
    model.predict(batch[:8])  # first calls allocate; keep them out of the times
    quality.epsilon(batch[:8], cone="exact")
    predict = exact = float("inf")
    for _ in range(REPEATS):
        predict = min(predict, _seconds(lambda: model.predict(batch)))
        exact = min(exact, _seconds(lambda: quality.epsilon(batch, cone="exact")))
    count = int(batch.batch_shape[0])
    return count, predict, exact, inference_threads(count, batch.positions.shape[-2])


def evaluate(
    model: LearnedModel,
    dataset: str | Path | LabelledGrasps,
    objects: list[str] | None = None,
) -> Evaluation:
    """Score ``model`` on a dataset's held-out objects (the module's metrics).

    Parameters
    ----------
    model : LearnedModel
        A trained model (:func:`graspkit.learn.load` or :func:`graspkit.learn.train`).
    dataset : str, Path or LabelledGrasps
        A dataset folder or grasps read already.
    objects : list of str, optional
        The objects to evaluate; default every object of the dataset the model was not
        trained on.

    Returns
    -------
    Evaluation

    Raises
    ------
    InputError
        If no object is left to evaluate, or a named object is absent or was trained on.

    """
    examples = dataset if isinstance(dataset, LabelledGrasps) else read(dataset)
    chosen = _held_out(model, examples, objects)
    held = examples.subset(np.isin(examples.objects, chosen))
    y = model.outputs(held.rows, held.mask)
    known = ~np.isnan(held.epsilon)
    closed = known & (held.closure == 1)
    table, error = calibration_table(held.closure, y[:, 0])
    success = roc_auc(held.success, y[:, 2]) if model.has_success else float("nan")
    timed, predict, exact, threads = _timing(model, held)
    return Evaluation(
        tuple(chosen),
        len(held),
        roc_auc(held.closure, y[:, 0]),
        _r2(y[known, 1], held.epsilon[known]),
        _spearman(y[known, 1], held.epsilon[known]),
        _r2(y[closed, 1], held.epsilon[closed]),
        _spearman(y[closed, 1], held.epsilon[closed]),
        success,
        table,
        error,
        y[:, 1],
        held.epsilon,
        y[:, 0],
        held.closure,
        timed,
        predict,
        exact,
        threads,
    )


def plot_calibration(evaluation: Evaluation, path: str | Path) -> Any:
    """Draw the calibration of the closure probability and predicted against exact ε.

    Parameters
    ----------
    evaluation : Evaluation
        What :func:`evaluate` returned.
    path : str or Path
        The picture (``.png``, ``.svg``, ``.pdf``).

    Returns
    -------
    matplotlib.figure.Figure
        The figure, also saved to ``path``.

    Raises
    ------
    MissingExtraError
        Without matplotlib (the ``viz`` extra).

    """
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise MissingExtraError("viz", "matplotlib", "the calibration plot") from exc
    figure = Figure(figsize=(9, 4.2), layout="constrained")
    left, right = figure.subplots(1, 2)
    table = evaluation.calibration
    filled = table[:, 2] > 0
    left.plot([0, 1], [0, 1], color="0.6", linestyle="--", label="perfect calibration")
    left.plot(table[filled, 0], table[filled, 1], marker="o", label="network")
    left.set(
        xlabel="predicted probability of force closure",
        ylabel="share that is force closure (exact)",
        title=f"closure: AUC {evaluation.closure_auc:.3f}, ECE {evaluation.calibration_error:.3f}",
        xlim=(0, 1),
        ylim=(0, 1),
    )
    left.legend(loc="upper left")
    known = ~np.isnan(evaluation.exact_epsilon)
    exact, predicted = evaluation.exact_epsilon[known], evaluation.predicted_epsilon[known]
    right.scatter(exact, predicted, s=3, alpha=0.3)
    top = float(max(exact.max(initial=0.0), predicted.max(initial=0.0))) or 1.0
    right.plot([0, top], [0, top], color="0.6", linestyle="--")
    right.set(
        xlabel="exact ε (L1, exact cones)",
        ylabel="predicted ε",
        title=f"ε: R² {evaluation.epsilon_r2:.3f}, Spearman {evaluation.epsilon_spearman:.3f}",
    )
    figure.savefig(path)
    return figure
