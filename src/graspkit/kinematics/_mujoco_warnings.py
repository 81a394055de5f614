"""MuJoCo's warnings caught where graspkit calls MuJoCo, never printed or logged to a file.

MuJoCo's default handler prints a warning to standard output (into a CLI's JSON, say) and
appends it to a ``MUJOCO_LOG.TXT`` in the working directory. Around every parse, compile and
simulation, :func:`caught_warnings` collects them instead; the caller says what they mean (the
hand loader passes them on as Python warnings naming the file; a simulation reads divergence
from ``data.warning`` and answers it as a failure).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any


@contextlib.contextmanager
def caught_warnings(mujoco: Any) -> Iterator[list[str]]:
    """Collect MuJoCo's warnings while the block runs, then restore the previous handler.

    Parameters
    ----------
    mujoco : module
        The ``mujoco`` module.

    Yields
    ------
    list of str
        The warnings, in order, as MuJoCo wrote them.

    """
    found: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(found.append)
    try:
        yield found
    finally:
        mujoco.set_mju_user_warning(previous)
