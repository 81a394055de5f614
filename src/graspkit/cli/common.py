"""Helpers shared by the commands: shared options, number types, outputs, progress bars.

Each command module builds its parser from these (:func:`command`, the argparse number types
:func:`integer` and :func:`real`, :func:`seed_option`, :func:`workers_option`, ...), so that an
option means and reads the same in every command; the rest are output paths, pictures, number
lists and progress bars.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from graspkit import _progress, defaults
from graspkit.errors import InputError, MissingExtraError, SpecError
from graspkit.io.limits import MAX_EDGES, SPEC_LIMIT
from graspkit.statics.contact import MIN_EDGES, MODEL_NAMES

TABLES = ".csv, .json or .parquet"
"""What ``--out`` of a table writes, for the help."""

PICTURES = ".png, .svg, .pdf or .html"
"""What ``--plot`` writes, for the help."""

PICTURE_SUFFIXES = (".png", ".svg", ".pdf", ".html")
"""What ``--plot`` writes."""

STEP_SECONDS = 0.1
"""Work per progress-bar step that batches aim at: long enough to batch, short enough that the
bar moves several times a second."""


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` shows each option's default, except where there is none."""

    def _get_help_string(self, action: argparse.Action) -> str:
        missing = action.default is None or action.default is False
        if missing or action.default == argparse.SUPPRESS or action.required:
            return action.help or ""
        return super()._get_help_string(action) or ""


def command(commands: Any, name: str, help: str, description: str) -> argparse.ArgumentParser:
    """Add the subcommand ``name``, whose ``--help`` shows the defaults.

    Parameters
    ----------
    commands : argparse subparsers action
        Where commands are added.
    name, help, description : str
        The command, its line in the list of commands, and its ``--help`` text.

    Returns
    -------
    argparse.ArgumentParser
        The command's parser.

    """
    return commands.add_parser(
        name, help=help, description=description, formatter_class=HelpFormatter
    )


def integer(minimum: int, maximum: int | None = None):
    """An argparse type: an integer in ``[minimum, maximum]``.

    Parameters
    ----------
    minimum : int
        The smallest value accepted.
    maximum : int, optional
        The largest value accepted.

    Returns
    -------
    callable
        Converts the option's text, raising ``argparse.ArgumentTypeError`` with the range.

    """

    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < minimum or (maximum is not None and value > maximum):
            bound = f">= {minimum}" if maximum is None else f"from {minimum} to {maximum}"
            raise argparse.ArgumentTypeError(f"must be an integer {bound}, got {text!r}")
        return value

    convert.__name__ = "integer"
    return convert


def real(minimum: float = -SPEC_LIMIT, maximum: float = SPEC_LIMIT):
    """An argparse type: a finite number in ``[minimum, maximum]``.

    Parameters
    ----------
    minimum, maximum : float
        The range accepted.

    Returns
    -------
    callable
        Converts the option's text, raising ``argparse.ArgumentTypeError`` with the range.

    """

    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value) or not minimum <= value <= maximum:
            raise argparse.ArgumentTypeError(
                f"must be a finite number from {minimum:g} to {maximum:g}, got {text!r}"
            )
        return value

    convert.__name__ = "number"
    return convert


def seed_option(
    parser: Any,
    help: str = "seed of the random choices (an integer >= 0); the same seed, the same result",
) -> None:
    """Add ``--seed``: an integer >= 0, by default :data:`graspkit.defaults.SEED`.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    help : str
        What the seed draws.

    """
    parser.add_argument("--seed", type=integer(0), default=defaults.SEED, help=help)


def workers_option(parser: Any, help: str) -> None:
    """Add ``--workers N``: how many processes (>= 1; no default: the command chooses).

    Parameters
    ----------
    parser : argparse.ArgumentParser or argument group
        Where the option goes.
    help : str
        What the processes do and how many there are by default.

    """
    parser.add_argument("--workers", type=integer(1), metavar="N", help=help)


def spacing_option(parser: Any) -> None:
    """Add ``--min-spacing``: the least distance (m, >= 0) between two contacts of a grasp.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.

    """
    parser.add_argument(
        "--min-spacing",
        type=real(0.0),
        default=0.0,
        help="least distance between two contacts of a grasp (m, >= 0)",
    )


def edges_option(parser: Any, default: int | None, help: str) -> None:
    """Add ``--edges N``: the edges of the linearised cones, in the range the specs take.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    default : int or None
        The default (None: the spec's).
    help : str
        What the edges are for.

    """
    parser.add_argument(
        "--edges", type=integer(MIN_EDGES, MAX_EDGES), default=default, metavar="N", help=help
    )


def palm_option(parser: Any) -> None:
    """Add ``--palm BODY``: the palm body of a hand model file (default: found).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.

    """
    parser.add_argument(
        "--palm", metavar="BODY", help="the palm body of a model file (default: found)"
    )


def mu_option(parser: Any) -> None:
    """Add ``--mu``: the friction coefficient (>= 0), by default :data:`graspkit.defaults.MU`.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.

    """
    parser.add_argument(
        "--mu", type=real(0.0), default=defaults.MU, help="friction coefficient (>= 0)"
    )


def contact_options(parser: Any, option: str = "--model") -> None:
    """Add the contact model options: ``option`` (a model name), ``--mu`` and ``--gamma``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    option : str
        The model option's name (``--model``; ``graspkit hand`` calls it ``--contact``).

    """
    parser.add_argument(
        option, choices=MODEL_NAMES, default=defaults.CONTACT_MODEL, help="contact model"
    )
    mu_option(parser)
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


def progress_setting() -> bool | None:
    """Whether progress shows: ``GRASPKIT_PROGRESS`` 1 (True) or 0 (False), else None.

    Returns
    -------
    bool or None
        None where the variable is unset or anything else: a bar in a terminal, periodic
        lines elsewhere (:mod:`graspkit._progress`); 0 turns both off.

    """
    return {"1": True, "0": False}.get(os.environ.get("GRASPKIT_PROGRESS") or "")


def progress_bar(total: int, label: str):
    """Progress on standard error for ``total`` items (:mod:`graspkit._progress`).

    A tqdm bar in a terminal, drawn as soon as it is made and cleared at the end; on a pipe or
    in a file, a line after two seconds and then every thirty; ``GRASPKIT_PROGRESS=0`` off.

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
    return _progress.progress_bar(total, label, "grasp", progress_setting())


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
