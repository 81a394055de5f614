"""Progress on standard error: a tqdm bar in a terminal, periodic lines on a pipe or a file.

Every long job of graspkit (search, scoring, simulation, datasets, training) reports through
:func:`progress_bar`. In a terminal it is tqdm's bar. Where standard error is not a terminal
(a pipe, a log file, a batch job), tqdm's bar would be one endless line of carriage returns, and
a silent job of hours looks hung: there each state becomes its own line, the first after
:data:`FIRST_LINE_SECONDS` (short jobs print nothing), then one every
:data:`LINE_EVERY_SECONDS`, each with the count, the rate and tqdm's estimate of the time left.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

FIRST_LINE_SECONDS = 2.0
"""A job still running after this long prints its first progress line (with an estimate)."""

LINE_EVERY_SECONDS = 30.0
"""Then one line this often, on a pipe or in a file."""


def progress_bar(
    total: int | None,
    desc: str,
    unit: str,
    enabled: bool | None = None,
    *,
    initial: int = 0,
    leave: bool = False,
) -> Any:
    """A tqdm bar for ``total`` items on standard error.

    Parameters
    ----------
    total : int or None
        Items to process (None: unknown).
    desc, unit : str
        The label and what is counted.
    enabled : bool, optional
        False: silent; True: tqdm's bar wherever standard error goes, drawn at once; None: the
        bar in a terminal, periodic lines elsewhere.
    initial : int
        Items already done (a resumed job).
    leave : bool
        Keep the terminal bar when done.

    Returns
    -------
    tqdm.tqdm
        Advance it with ``update(n)``; close it (or use it as a context manager) when done.

    """
    from tqdm import tqdm

    stream = sys.stderr
    terminal = bool(getattr(stream, "isatty", lambda: False)())
    options: dict[str, Any] = {
        "total": total,
        "initial": initial,
        "desc": desc,
        "unit": unit,
        "disable": enabled is False,
        "leave": leave,
    }
    if terminal or enabled is True:
        return tqdm(**options, file=stream, mininterval=0.1, dynamic_ncols=True)
    lines = _Lines(stream)
    return tqdm(**options, file=lines, mininterval=FIRST_LINE_SECONDS, ncols=100, ascii=True)


class _Lines:
    """A file for tqdm that turns its redraws into whole lines, at most one a period."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream
        self._start = time.monotonic()
        self._last: float | None = None

    def write(self, text: str) -> None:
        state = text.replace("\r", "").strip()
        now = time.monotonic()
        if not state or now - self._start < FIRST_LINE_SECONDS:
            return
        if self._last is not None and now - self._last < LINE_EVERY_SECONDS:
            return
        self._last = now
        self._stream.write(state + "\n")
        self._stream.flush()

    def flush(self) -> None:
        self._stream.flush()

    def isatty(self) -> bool:
        return False
