"""Helpers shared by the commands: output paths, pictures, number lists, progress bars."""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from graspkit.errors import InputError, MissingExtraError, SpecError
from graspkit.io.limits import SPEC_LIMIT

PICTURE_SUFFIXES = (".png", ".svg", ".pdf", ".html")
"""What ``--plot`` writes."""

STEP_SECONDS = 0.1
"""Work per progress-bar step that batches aim at: long enough to batch, short enough that the
bar moves several times a second."""


def contact_options(parser: Any, real: Any, option: str = "--model") -> None:
    """Add the contact model options: ``option`` (a model name), ``--mu`` and ``--gamma``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    real : callable
        ``graspkit.cli.real``, the argparse number type.
    option : str
        The model option's name (``--model``; ``graspkit hand`` calls it ``--contact``).

    """
    from graspkit import defaults
    from graspkit.statics.contact import MODEL_NAMES

    parser.add_argument(
        option, choices=MODEL_NAMES, default=defaults.CONTACT_MODEL, help="contact model"
    )
    parser.add_argument(
        "--mu", type=real(0.0), default=defaults.MU, help="friction coefficient (>= 0)"
    )
    parser.add_argument(
        "--gamma",
        type=real(0.0),
        default=defaults.GAMMA,
        help="torsional friction (m, >= 0; soft and elliptic)",
    )


def check_plot(path: str | None) -> None:
    """Check a ``--plot`` path before any work: a picture suffix in an existing directory.

    Parameters
    ----------
    path : str or None
        The option's value (None: no picture).

    Raises
    ------
    InputError
        For another suffix or a directory that does not exist.

    """
    if path is not None:
        from graspkit.io.tables import check_output

        check_output(path, "--plot", PICTURE_SUFFIXES)


def plot(path: str, kind: str, *args: Any, **kwargs: Any) -> None:
    """Draw figure ``kind`` of :mod:`graspkit.viz` and save it to ``path``.

    Parameters
    ----------
    path : str
        The picture file (checked by :func:`check_plot`).
    kind : str
        The :mod:`graspkit.viz` figure function (``"grasp"``, ``"hand"``, ``"rolling"``).
    *args, **kwargs
        Passed to the figure function.

    Raises
    ------
    MissingExtraError
        Without the ``viz`` extra.

    """
    check_plot(path)
    try:
        from graspkit import viz

        viz.save(getattr(viz, kind)(*args, **kwargs), path)
    except MissingExtraError:
        raise
    except ImportError as exc:  # the viz layer names the module it could not import
        cause = exc.__cause__ if isinstance(exc.__cause__, ImportError) else exc
        package = cause.name or "matplotlib"
        raise MissingExtraError("viz", package, "--plot") from exc


def numbers(text: str, name: str, count: int | None = None) -> list[float]:
    """Comma-separated finite numbers of option ``name``.

    Parameters
    ----------
    text : str
        The option's value.
    name : str
        The option, for messages.
    count : int, optional
        How many numbers there must be.

    Returns
    -------
    list of float
        The numbers.

    Raises
    ------
    InputError
        If an entry is not a number, not finite, larger than ``SPEC_LIMIT`` in magnitude, or
        the count is wrong.

    """
    try:
        values = [float(part) for part in text.split(",") if part.strip()]
    except ValueError as exc:
        raise InputError(f"{name}: expected comma-separated numbers, got {text!r}") from exc
    bad = [v for v in values if not math.isfinite(v) or abs(v) > SPEC_LIMIT]
    if bad:
        raise InputError(
            f"{name}: every number must be finite and at most {SPEC_LIMIT:g} in magnitude, "
            f"got {bad[0]:g}"
        )
    if count is not None and len(values) != count:
        raise InputError(f"{name}: expected {count} comma-separated numbers, got {len(values)}")
    return values


@contextmanager
def blame(source: str | None) -> Iterator[None]:
    """Name the spec file in input errors that computations on its values raise.

    The library names the argument (``torque_scale``, ``external_wrench``), which is also the
    spec's field; this adds the file. Errors that already name their file pass unchanged.

    Parameters
    ----------
    source : str or None
        The spec file (None: leave errors as they are).

    Raises
    ------
    SpecError
        ``source: message`` for an :class:`InputError` raised inside the block.

    """
    try:
        yield
    except SpecError:
        raise
    except InputError as exc:
        if source is None:
            raise
        raise SpecError(f"{source}: {exc}") from exc


def progress_bar(total: int, label: str):
    """A tqdm bar on standard error for ``total`` items.

    Shown when standard error is a terminal; ``GRASPKIT_PROGRESS=1`` forces it on and
    ``GRASPKIT_PROGRESS=0`` off. It is drawn as soon as it is made, and cleared at the end.

    Parameters
    ----------
    total : int
        Items to process.
    label : str
        Shown before the bar.

    Returns
    -------
    tqdm.tqdm
        The bar (a context manager); advance it with ``update(n)``.

    """
    from tqdm import tqdm

    setting = os.environ.get("GRASPKIT_PROGRESS")
    disable = {"1": False, "0": True}.get(setting or "")
    return tqdm(
        total=total,
        desc=label,
        unit="grasp",
        file=sys.stderr,
        disable=disable,
        leave=False,
        mininterval=0.1,
        dynamic_ncols=True,
    )


def batches(items: Sequence[Any], bar: Any, largest: int) -> Iterator[Sequence[Any]]:
    """Yield consecutive batches of ``items``, advancing ``bar`` after each.

    Batches start at one item and double while one takes less than half of
    :data:`STEP_SECONDS` (halving when one takes more than twice), up to ``largest``: batched
    computation stays fast and the bar moves several times a second.

    Parameters
    ----------
    items : sequence
        What to process.
    bar : tqdm.tqdm
        Advanced by each batch's length once the caller has processed it.
    largest : int
        The largest batch.

    Yields
    ------
    sequence
        The next batch.

    """
    size, start = 1, 0
    while start < len(items):
        batch = items[start : start + size]
        began = time.perf_counter()
        yield batch
        elapsed = time.perf_counter() - began
        bar.update(len(batch))
        start += len(batch)
        if elapsed < STEP_SECONDS / 2:
            size = min(2 * size, largest)
        elif elapsed > 2 * STEP_SECONDS:
            size = max(1, size // 2)


def warn_not_computable(count: int, total: int, what: str) -> int:
    """Say on standard error how many results are not computable; return the exit status.

    Parameters
    ----------
    count : int
        Results that are NaN or inf.
    total : int
        All results.
    what : str
        What the results are (``"epsilon"``).

    Returns
    -------
    int
        1 when ``count`` is positive (the main answer is not all there), else 0.

    """
    if count:
        print(
            f"graspkit: {count} of {total} {what} not computable (shown as 'not computable')",
            file=sys.stderr,
        )
        return 1
    return 0
