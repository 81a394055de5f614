"""A trained grasp-quality network: prediction, saving and loading (docs/conventions.md §16).

A model file is ``torch.save`` of one dict: ``format`` (:data:`FORMAT`), ``format_version``
(:data:`FORMAT_VERSION`), the ``graspkit_version`` that wrote it, the ``features`` spec it was
trained on (:data:`graspkit.learn.features.SPEC`), the ``network`` settings, the ``weights``
(a state dict on the CPU) and a ``training`` record (dataset, objects trained on and held out,
epochs, seed, losses, and whether a success head was trained). It is read back with
``torch.load(weights_only=True)``, which runs no code from the file.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from graspkit import __version__
from graspkit.errors import InputError
from graspkit.learn._torch import torch
from graspkit.learn.domain import closure_impossible, is_domain, warn_outside
from graspkit.learn.features import GEOMETRY, SPEC, contact_columns, grasp_inputs
from graspkit.learn.network import EPSILON_UNIT, GraspNet
from graspkit.statics.grasp import Grasp

FORMAT = "graspkit-learn"
"""The ``format`` field of a model file."""

FORMAT_VERSION = 3
"""The model file layout this graspkit writes and reads; another one is refused (version 1 was
the network before the pair distances and cosines, version 2 the one before the triple
invariants, :mod:`graspkit.learn.network`)."""

SHIPPED = "grasp_net.pt"
"""The shipped weights' file name in ``graspkit/learn/weights``."""

PREDICT_COLUMNS = 1 << 18
"""At most this many contacts, pairs and triples in one forward pass (:func:`pass_grasps`; a
pass holds at least one grasp).

The network's intermediate tensors grow with these counts, ``k + C(k, 2) + C(k, 3)`` per grasp
of ``k`` contacts, so this bounds a pass's memory whatever ``k`` (measured: a pass raised the
peak memory by 27, 21, 28 and 34 MB at ``k`` = 3, 5, 8 and 12; passes of 16,384 grasps had
needed 700 MB at ``k = 12``). Every step of the network is a few short PyTorch operations, so
fewer, longer passes pay less of their fixed cost: 37,449 grasps of 3 contacts make one pass
(measured on 32,000 grasps after exact ε: 0.36 µs a grasp in one pass, 0.44 in two)."""


def _columns(k: int) -> int:
    """Contacts, pairs and triples of one grasp of ``k`` contacts (at least 1)."""
    return max(1, k + math.comb(k, 2) + math.comb(k, 3))


def pass_grasps(k: int) -> int:
    """Grasps of ``k`` contacts per forward pass: ``PREDICT_COLUMNS // (k + C(k, 2) + C(k, 3))``.

    Parameters
    ----------
    k : int
        Contacts per grasp (padding included).

    Returns
    -------
    int
        At least 1.

    """
    return max(1, PREDICT_COLUMNS // _columns(k))


SERIAL_COLUMNS = 1 << 17
"""Passes of fewer contacts, pairs and triples than this run on one PyTorch thread
(:func:`inference_threads`): 18,724 grasps of 3 contacts, 5,041 of 5, 1,424 of 8.

A pass is a few hundred short operations, and with two threads each one ends at a barrier
where a thread waits for the other; while another process keeps a core busy, that wait is a
time slice of the scheduler, not microseconds. Measured on this project's 2-core machine, busy
with other work (best of 15 to 25 runs, one thread against two): 1,500 grasps of 3 contacts
1.7 ms against 18 ms, 1,600 of 5 contacts 3.0 ms against 557 ms, 12,000 of 3 (84,000 columns)
14.5 ms against 18.3 ms. Longer passes are left to PyTorch's count: on an idle machine two
threads predict 32,000 grasps of 3 contacts (224,000 columns) in 13.8 ms (the README)."""


def inference_threads(count: int, k: int) -> int:
    """PyTorch's intra-op threads for predicting ``count`` grasps of ``k`` contacts.

    One while the longest pass (``min(count, pass_grasps(k))`` grasps) holds fewer than
    :data:`SERIAL_COLUMNS` contacts, pairs and triples; otherwise ``torch.get_num_threads()``,
    what PyTorch or the caller (``torch.set_num_threads``) chose.

    Parameters
    ----------
    count : int
        Grasps predicted.
    k : int
        Contacts per grasp (padding included).

    Returns
    -------
    int
        At least 1.

    """
    if min(count, pass_grasps(k)) * _columns(k) < SERIAL_COLUMNS:
        return 1
    return torch.get_num_threads()


@contextlib.contextmanager
def intra_op_threads(threads: int) -> Iterator[None]:
    """Run the block on ``threads`` PyTorch intra-op threads, then restore the count.

    ``torch.get_num_threads()`` is the same after the block as before it, so a prediction
    changes no global state (the count is process-wide: threads of one process that predict at
    the same time share it).

    Parameters
    ----------
    threads : int
        At least 1.

    """
    before = torch.get_num_threads()
    if threads == before:
        yield
        return
    torch.set_num_threads(threads)
    try:
        yield
    finally:
        torch.set_num_threads(before)


CLOSURE_THRESHOLD = 0.5
"""Where the closure probability is below this the network calls the grasp not force closure,
and its ε is 0, as exact ε is for such a grasp (docs/conventions.md §16)."""


@dataclass(frozen=True)
class Prediction:
    """What the network predicts for a batch of grasps (arrays of the batch shape).

    Attributes
    ----------
    closure_probability : ndarray
        Estimated probability that :func:`graspkit.force_closure` (exact cones) says closure.
    epsilon : ndarray
        Estimate of ``gk.quality.epsilon(grasp, cone="exact")`` at its default torque scale
        (≥ 0).
    success_probability : ndarray or None
        Estimated probability that the grasp holds in simulation, where the model was trained
        on simulated outcomes; else None.

    """

    closure_probability: NDArray[np.float64]
    epsilon: NDArray[np.float64]
    success_probability: NDArray[np.float64] | None = None


@dataclass
class LearnedModel:
    """A trained :class:`~graspkit.learn.network.GraspNet` and what it was trained on.

    Attributes
    ----------
    net : GraspNet
        The network.
    training : dict
        The training record (see the module docstring).
    source : str
        Where the model came from (a file, or "trained in this process").

    """

    net: GraspNet
    training: dict[str, Any] = field(default_factory=dict)
    source: str = "trained in this process"

    @property
    def has_success(self) -> bool:
        """Whether the success head was trained (the dataset had simulated outcomes)."""
        return bool(self.training.get("success_head", False))

    def _forward(
        self,
        geometry: NDArray[np.float32],
        scalars: NDArray[np.float32],
        mask: NDArray[np.bool_] | None,
    ) -> torch.Tensor:
        """Closure probability, ε and success probability ``(3, N)`` of one pass of columns."""
        device = next(self.net.parameters()).device
        m = None if mask is None else torch.from_numpy(np.ascontiguousarray(mask)).to(device)
        y = self.net.forward_columns(
            torch.from_numpy(geometry).to(device), torch.from_numpy(scalars).to(device), m
        )
        y[::2].sigmoid_()  # both probabilities in one pass (rows 0 and 2)
        y[1].clamp_(min=0.0).mul_(EPSILON_UNIT).masked_fill_(y[0] < CLOSURE_THRESHOLD, 0.0)
        return y.cpu()

    def _passes(
        self, count: int, k: int, columns: Callable[[int, int], tuple]
    ) -> NDArray[np.float64]:
        """The outputs ``(count, 3)`` of ``count`` grasps of ``k`` contacts, in passes.

        ``columns(start, stop)`` gives the geometry, scalars and mask (or None) of grasps
        start:stop. They run on :func:`inference_threads` threads.
        """
        self.net.eval()
        out = torch.zeros(3, count)
        with torch.inference_mode(), intra_op_threads(inference_threads(count, k)):
            size = pass_grasps(k)
            for start in range(0, count, size):
                stop = min(start + size, count)
                out[:, start:stop] = self._forward(*columns(start, stop))
        return out.numpy().T.astype(np.float64)

    def outputs(self, rows: NDArray[np.float32], mask: NDArray[np.bool_]) -> NDArray[np.float64]:
        """The network's outputs for padded contact rows, in batches, without gradients.

        Parameters
        ----------
        rows : ndarray of float32, shape (N, k, WIDTH)
            Contact rows.
        mask : ndarray of bool, shape (N, k)
            Which rows are contacts.

        Returns
        -------
        ndarray, shape (N, 3)
            Closure probability, ε (0 where the closure probability is below
            :data:`CLOSURE_THRESHOLD`) and success probability.

        """

        def columns(start: int, stop: int):
            part = mask[start:stop]
            chunk = np.ascontiguousarray(rows[start:stop].transpose(2, 1, 0), dtype=np.float32)
            return chunk[:GEOMETRY], chunk[GEOMETRY:], None if part.all() else part.T

        return self._passes(rows.shape[0], rows.shape[1], columns)

    def predict(self, grasp: Grasp) -> Prediction:
        """Predict force closure and ε of a (batched) grasp of point contacts.

        Parameters
        ----------
        grasp : Grasp
            3-D contacts with their models (frictionless, hard, soft or elliptic soft),
            torques about ``grasp.center``.

        Returns
        -------
        Prediction
            Arrays of shape ``grasp.batch_shape``; ε is 0 where the closure probability is
            below :data:`CLOSURE_THRESHOLD`. Both are 0 where the contacts have fewer force
            components than closure needs (:func:`~graspkit.learn.domain.closure_impossible`);
            grasps outside the recorded training domain get a
            :class:`~graspkit.errors.LearnedDomainWarning`.

        Raises
        ------
        InputError
            For a planar grasp, a model kind the network does not know, or contacts all at the
            centre.

        """
        positions, normals, center, scalars = grasp_inputs(grasp)
        warn_outside(self.training.get("domain"), grasp, self.source)

        def columns(start: int, stop: int):
            part = slice(start, stop)
            return *contact_columns(positions[part], normals[part], center[part], scalars), None

        y = self._passes(positions.shape[0], positions.shape[1], columns)
        if closure_impossible(grasp):  # a proof, not a guess: no probability of closure
            y[:, :2] = 0.0
        shape = grasp.batch_shape
        success = y[:, 2].reshape(shape) if self.has_success else None
        return Prediction(y[:, 0].reshape(shape), y[:, 1].reshape(shape), success)

    def save(self, path: str | Path) -> Path:
        """Write the model to ``path`` (:data:`FORMAT`, version :data:`FORMAT_VERSION`).

        Parameters
        ----------
        path : str or Path
            The file (conventionally ``.pt``); its folder must exist.

        Returns
        -------
        Path
            The file written.

        Raises
        ------
        InputError
            If the folder does not exist.

        """
        target = Path(path)
        if not target.parent.is_dir():
            raise InputError(f"out: directory {str(target.parent)!r} does not exist")
        state = {name: value.detach().cpu() for name, value in self.net.state_dict().items()}
        torch.save(
            {
                "format": FORMAT,
                "format_version": FORMAT_VERSION,
                "graspkit_version": __version__,
                "features": SPEC,
                "network": {"width": self.net.width, "pair": self.net.pair_width},
                "weights": state,
                "training": self.training,
            },
            target,
        )
        return target


def shipped_path() -> Path:
    """The shipped weights file in the package.

    Returns
    -------
    Path

    """
    return Path(str(resources.files("graspkit.learn") / "weights" / SHIPPED))


def load(path: str | Path | None = None) -> LearnedModel:
    """Load a model file, or the shipped weights (``path=None``), on the CPU.

    Parameters
    ----------
    path : str or Path, optional
        A file written by :meth:`LearnedModel.save` (``graspkit learn train``).

    Returns
    -------
    LearnedModel

    Raises
    ------
    InputError
        Naming the file: it does not exist, is not a graspkit model, was written in another
        format version (the message gives both), or its features differ from this graspkit's.
    MissingExtraError
        Without PyTorch (the ``learn`` extra).

    """
    if path is not None and not isinstance(path, str | os.PathLike):
        raise InputError(f"model: a model file's path (str or Path), got {path!r}")
    file = shipped_path() if path is None else Path(path)
    try:
        found = torch.load(file, map_location="cpu", weights_only=True)
    except FileNotFoundError as exc:
        raise InputError(f"model: {str(file)!r} does not exist") from exc
    except IsADirectoryError as exc:
        raise InputError(f"model: {str(file)!r} is a folder, not a model file") from exc
    except Exception as exc:  # torch's unpickler raises anything at all on foreign bytes
        detail = f"{type(exc).__name__}: {exc}".splitlines()[0][:120]
        raise InputError(f"model: {str(file)!r} is not a graspkit model file ({detail})") from exc
    if not isinstance(found, dict) or found.get("format") != FORMAT:
        raise InputError(f"model: {str(file)!r} is not a graspkit model file (no {FORMAT!r})")
    version = found.get("format_version")
    if version != FORMAT_VERSION:
        raise InputError(
            f"model: {str(file)!r} has format version {version!r} (written by graspkit "
            f"{found.get('graspkit_version')}); graspkit {__version__} reads format version "
            f"{FORMAT_VERSION} only: train it again with this graspkit"
        )
    if found.get("features") != SPEC:
        raise InputError(
            f"model: {str(file)!r} was trained on other features ({found.get('features')!r}); "
            f"this graspkit computes {SPEC!r}"
        )
    try:
        settings = found["network"]
        net = GraspNet(settings["width"], settings["pair"])
        net.load_state_dict(found["weights"])
    except (KeyError, TypeError, ValueError, RuntimeError, InputError) as exc:
        detail = str(exc).splitlines()[0][:160] if str(exc) else type(exc).__name__
        raise InputError(f"model: {str(file)!r} has damaged weights ({detail})") from exc
    broken = [name for name, value in net.state_dict().items() if not bool(value.isfinite().all())]
    if broken:
        raise InputError(
            f"model: {str(file)!r} has damaged weights (NaN or inf in {', '.join(broken[:3])}"
            f"{' ...' if len(broken) > 3 else ''})"
        )
    training = found.get("training", {})
    if not isinstance(training, dict):
        raise InputError(f"model: {str(file)!r} has a damaged training record (not a mapping)")
    if "domain" in training and not is_domain(training["domain"]):
        raise InputError(
            f"model: {str(file)!r} has a damaged training domain ({training['domain']!r:.80})"
        )
    net.eval()
    return LearnedModel(net, dict(training), str(file))
