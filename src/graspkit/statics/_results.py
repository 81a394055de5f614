"""Packing of batched result fields: absent certificates are NaN rows, or ``None`` alone."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def as_batch(value: ArrayLike | None, batch: tuple[int, ...], size: int) -> NDArray[np.float64]:
    """Return a result field as a ``batch + (size,)`` array, NaN where it is absent."""
    if value is None:
        return np.full((*batch, size), np.nan)
    return np.asarray(value, dtype=float).reshape(*batch, size)


def none_if_absent(array: NDArray[np.float64], single: bool) -> NDArray[np.float64] | None:
    """For a single grasp, ``None`` instead of an all-NaN field; batches keep their NaN rows."""
    if single and np.all(np.isnan(array)):
        return None
    return array
