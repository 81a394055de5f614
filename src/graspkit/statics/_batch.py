"""One accumulator for the answers of a flat batch of grasps, filled in any order.

The batched statics paths all answer grasp by grasp, or group by group, out of order: the
batched LP settles some grasps, the pyramids others, the per-grasp solver the rest. Each answer
field is a :class:`Column` of a :class:`BatchAnswers`, holding its fill value (NaN, or ``None``
for statuses) until a grasp is settled; :meth:`BatchAnswers.shaped` gives the columns back in
the grasp's batch shape.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray


@dataclass(frozen=True)
class Column:
    """One answer field: its shape per grasp, its value before a grasp is settled, its dtype."""

    shape: tuple[int, ...] = ()
    fill: Any = np.nan
    dtype: DTypeLike = float


STATUSES = Column(fill=None, dtype=object)
"""A column of statuses (enum members, solver messages or reasons), ``None`` until settled."""


class BatchAnswers:
    """Named answer columns over a flat batch of ``count`` grasps.

    Parameters
    ----------
    count : int
        Grasps in the flat batch.
    **columns : Column
        The answer fields by name.

    """

    def __init__(self, count: int, **columns: Column) -> None:
        self.count = count
        self.columns: dict[str, NDArray[Any]] = {}
        for name, column in columns.items():
            array = np.empty((count, *column.shape), dtype=column.dtype)
            array.fill(column.fill)
            self.columns[name] = array
        self.settled = np.zeros(count, dtype=bool)

    def __getitem__(self, name: str) -> NDArray[Any]:
        return self.columns[name]

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    @property
    def pending(self) -> NDArray[np.intp]:
        """The flat indices of the grasps not settled yet."""
        return np.flatnonzero(~self.settled)

    def settle(self, rows: ArrayLike, **values: ArrayLike) -> None:
        """Write the answers of grasps ``rows`` (an index, indices or a mask), column by name."""
        for name, value in values.items():
            self.columns[name][rows] = value
        self.settled[rows] = True

    def shaped(self, batch: tuple[int, ...]) -> dict[str, NDArray[Any]]:
        """Every column in the batch shape: ``batch + shape`` per column."""
        return {
            name: array.reshape((*batch, *array.shape[1:])) for name, array in self.columns.items()
        }
