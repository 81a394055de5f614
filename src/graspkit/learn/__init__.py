"""The learned alternative: a grasp-quality network trained on graspkit's exact labels.

>>> from graspkit import learn  # doctest: +SKIP
>>> model = learn.load()  # the shipped weights; learn.load("model.pt") for your own
>>> p = model.predict(grasp)  # a batched gk.Grasp of point contacts with their models
>>> p.closure_probability, p.epsilon  # arrays of grasp.batch_shape

A permutation- and rigid-motion-invariant network over the contacts
(:mod:`~graspkit.learn.network`) reads per-contact features (:mod:`~graspkit.learn.features`)
and predicts the probability of force closure (exact cones), ε (L1, exact cones, default
torque scale) and, where a dataset was simulated, the probability of simulated success.
:func:`train` fits it on a dataset's exact labels with a split by object
(:mod:`~graspkit.learn.training`), :func:`evaluate` measures it on held-out objects with the
throughput against exact ε (:mod:`~graspkit.learn.evaluation`). docs/conventions.md §16 has the
features, scaling, network and targets. Needs the ``learn`` extra (PyTorch); every name is
loaded on first use, so without it ``import graspkit.learn`` works and using a name raises
:class:`~graspkit.MissingExtraError` naming the extra.
"""

from __future__ import annotations

import importlib
from typing import Any

_NAMES = {
    "LabelledGrasps": "graspkit.learn.data",
    "read": "graspkit.learn.data",
    "Evaluation": "graspkit.learn.evaluation",
    "evaluate": "graspkit.learn.evaluation",
    "plot_calibration": "graspkit.learn.evaluation",
    "FORMAT_VERSION": "graspkit.learn.model",
    "LearnedModel": "graspkit.learn.model",
    "Prediction": "graspkit.learn.model",
    "load": "graspkit.learn.model",
    "GraspNet": "graspkit.learn.network",
    "TrainResult": "graspkit.learn.training",
    "split": "graspkit.learn.training",
    "train": "graspkit.learn.training",
}
"""Public names and the module that defines each."""

__all__ = sorted(_NAMES)


def __getattr__(name: str) -> Any:
    if name not in _NAMES:
        raise AttributeError(f"module 'graspkit.learn' has no attribute {name!r}")
    value = getattr(importlib.import_module(_NAMES[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
