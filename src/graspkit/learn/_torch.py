"""PyTorch, imported once for the learned surrogate, or an error naming the ``learn`` extra."""

from __future__ import annotations

from graspkit.errors import MissingExtraError

try:
    import torch
except ImportError as exc:  # pragma: no cover - the test extra installs torch
    raise MissingExtraError("learn", "torch", "the learned grasp model") from exc

__all__ = ["torch"]
