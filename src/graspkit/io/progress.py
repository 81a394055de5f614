"""A minimal progress bar on standard error, for long batches in the CLI."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator, Sequence
from typing import TypeVar

Item = TypeVar("Item")

MIN_ITEMS = 200
"""Batches of fewer grasps than this show no bar."""


def progress(items: Sequence[Item], sizes: Sequence[int], label: str) -> Iterator[Item]:
    """Yield ``items`` while drawing ``label [#####.....] done/total`` on standard error.

    ``sizes`` gives how many grasps each item stands for. The bar is drawn when the total is at
    least :data:`MIN_ITEMS` and standard error is a terminal, or when the environment sets
    ``GRASPKIT_PROGRESS=1``; it is erased at the end.
    """
    total = sum(sizes)
    forced = os.environ.get("GRASPKIT_PROGRESS") == "1"
    shown = total >= MIN_ITEMS and (sys.stderr.isatty() or forced)
    width, done = 30, 0
    for item, size in zip(items, sizes, strict=True):
        yield item
        done += size
        if shown:
            filled = width * done // total
            sys.stderr.write(f"\r{label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
            sys.stderr.flush()
    if shown:
        sys.stderr.write("\r" + " " * (len(label) + width + 24) + "\r")
        sys.stderr.flush()
