"""Packing and describing batched result fields: absent certificates are NaN rows, or ``None``."""

from __future__ import annotations

from collections import Counter
from enum import Enum
from typing import Any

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


def status_counts(status: object) -> str:
    """``"3 force closure, 1 inconclusive"``: how often each status of a batch occurs.

    Statuses are counted in the order of their enum, so descriptions of batches compare.
    """
    flat = np.asarray(status, dtype=object).reshape(-1)
    counts = Counter(flat.tolist())
    members: list = []
    for item in flat:
        if isinstance(item, Enum):
            members = list(type(item))
            break
    ordered = [m for m in members if m in counts] + [m for m in counts if m not in members]
    return ", ".join(f"{counts[m]} {getattr(m, 'value', m)}" for m in ordered)


def value_range(values: ArrayLike, unit: str = "") -> str:
    """``"0.1 to 0.3"`` over the finite entries, with how many are NaN or infinite."""
    array = np.asarray(values, dtype=float).reshape(-1)
    finite = array[np.isfinite(array)]
    suffix = f" {unit}" if unit else ""
    low, high = (f"{finite.min():.4g}", f"{finite.max():.4g}") if finite.size else ("", "")
    if not finite.size:
        text = "none finite"
    elif low == high:
        text = f"{low}{suffix}"
    else:
        text = f"{low} to {high}{suffix}"
    nan = int(np.count_nonzero(np.isnan(array)))
    inf = int(np.count_nonzero(np.isinf(array)))
    extras = [f"{nan} NaN"] * bool(nan) + [f"{inf} infinite"] * bool(inf)
    return text + (f" ({', '.join(extras)})" if extras else "")


def batch_value(values: NDArray, batch: tuple[int, ...]) -> Any:
    """A flat per-grasp array back to the batch shape; a Python scalar for a single grasp."""
    values = np.asarray(values)
    if batch:
        return values.reshape(*batch, *values.shape[1:])
    item = values.reshape(-1, *values.shape[1:])[0]
    return item.item() if isinstance(item, np.generic) else item
