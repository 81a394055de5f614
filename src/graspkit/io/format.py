"""Formatting numbers for reports: NaN and inf are "not computable", never a number.

Every report (text, JSON, tables) goes through these helpers, so a quantity the library could not
compute is shown the same way everywhere: ``not computable`` in text (with the library's reason
when it gives one) and ``null`` in JSON.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from graspkit.tolerances import DISPLAY_NOISE_RTOL

NOT_COMPUTABLE = "not computable"
"""How a report shows a quantity that is NaN or infinite."""


def is_computable(value: Any) -> bool:
    """Whether ``value`` is a finite number (None, NaN and ±inf are not).

    Parameters
    ----------
    value : float or None
        A scalar.

    Returns
    -------
    bool
        True for a finite real number.

    """
    if value is None:
        return False
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def number(value: Any, digits: int = 6, note: str | None = None, unit: str = "") -> str:
    """``value`` with ``digits`` significant digits, or ``not computable[: note]``.

    Parameters
    ----------
    value : float or None
        The number to show.
    digits : int
        Significant digits.
    note : str, optional
        Why the value could not be computed, shown after ``not computable:``.
    unit : str
        Appended (after a space) to computable values only.

    Returns
    -------
    str
        The formatted number.

    """
    if not is_computable(value):
        return f"{NOT_COMPUTABLE}: {note}" if note else NOT_COMPUTABLE
    text = f"{float(value):.{digits}g}"
    return f"{text} {unit}" if unit else text


def json_number(value: Any) -> float | None:
    """A JSON-safe float: None for None, NaN and ±inf.

    Parameters
    ----------
    value : float or None
        A scalar.

    Returns
    -------
    float or None
        The value, or None where it is not computable.

    """
    return float(value) + 0.0 if is_computable(value) else None


def json_array(values: ArrayLike | None) -> list | None:
    """A nested list of JSON-safe floats (non-finite entries become None), or None.

    Parameters
    ----------
    values : array_like or None
        Any numeric array.

    Returns
    -------
    list or None
        ``values`` as nested lists.

    """
    if values is None:
        return None
    array = np.asarray(values, dtype=float)
    if array.ndim == 0:
        return json_number(array)  # type: ignore[return-value]
    return [json_array(row) if array.ndim > 1 else json_number(row) for row in array]


def vector(values: ArrayLike | None, digits: int = 4) -> str:
    """``(a, b, …)``; solver noise (below ``DISPLAY_NOISE_RTOL`` of the largest entry) as 0.

    Parameters
    ----------
    values : array_like or None
        A vector; None is shown as ``-``.
    digits : int
        Significant digits per entry.

    Returns
    -------
    str
        The entries in parentheses; non-finite entries are ``not computable``.

    """
    if values is None:
        return "-"
    array = np.atleast_1d(np.asarray(values, dtype=float))
    finite = np.isfinite(array)
    largest = float(np.max(np.abs(array[finite]), initial=0.0))
    noise = DISPLAY_NOISE_RTOL * max(1.0, largest)
    array = np.where(finite & (np.abs(array) < noise), 0.0, array) + 0.0
    return "(" + ", ".join(number(v, digits) for v in array) + ")"
