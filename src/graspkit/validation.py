"""Input validators: each converts one kind of input and raises :class:`InputError` naming it.

Shapes follow the batching convention of DESIGN.md: optional leading batch axes, then fixed
trailing axes documented per argument (points are ``(..., k, d)``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.tolerances import (
    MEMORY_SHARE,
    ORTHONORMAL_ATOL,
    TRANSFORM_ROW_ATOL,
    ZERO_VECTOR_RTOL,
)


def check_finite_array(value: ArrayLike, name: str, min_ndim: int = 0) -> NDArray[np.float64]:
    """Return ``value`` as a float64 array, rejecting non-numeric or non-finite entries.

    Raises
    ------
    InputError
        If ``value`` is not numeric, has fewer than ``min_ndim`` axes, or holds NaN or inf.

    """
    try:
        given = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of numbers, got {_short(value)}") from exc
    if given.dtype.kind in "bc":  # booleans would count as 0/1; complex would lose a part
        kind = "booleans" if given.dtype.kind == "b" else "complex numbers"
        raise InputError(f"{name} must hold real numbers, got {kind} (dtype {given.dtype})")
    try:
        array = given.astype(np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of numbers, got {_short(value)}") from exc
    if array.ndim < min_ndim:
        raise InputError(f"{name} must have at least {min_ndim} axes, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        bad = array[~np.isfinite(array)].ravel()[0]
        raise InputError(f"{name} must be finite, got {bad} in an array of shape {array.shape}")
    return array


def _short(value: object) -> str:
    """``repr(value)``, cut to a line's worth."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _real_number(value: object, name: str) -> float:
    """``value`` as a float; booleans and complex numbers are refused, not converted."""
    if isinstance(value, bool | np.bool_ | complex | np.complexfloating):
        raise InputError(f"{name} must be a real number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a number, got {_short(value)}") from exc


def check_nonnegative(value: float, name: str) -> float:
    """Return ``value`` as a float, rejecting non-finite or negative values.

    Raises
    ------
    InputError
        If ``value`` is not a finite number ``≥ 0``.

    """
    number = _real_number(value, name)
    if not np.isfinite(number) or number < 0.0:
        raise InputError(f"{name} must be a finite number >= 0, got {value!r}")
    return number


def check_positive(value: float, name: str) -> float:
    """Return ``value`` as a float, rejecting non-finite values and values ``≤ 0``.

    Raises
    ------
    InputError
        If ``value`` is not a finite number ``> 0``.

    """
    number = _real_number(value, name)
    if not np.isfinite(number) or number <= 0.0:
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return number


def check_positive_int(value: int, name: str, minimum: int = 1) -> int:
    """Return ``value`` as an int, rejecting non-integers and values below ``minimum``.

    Raises
    ------
    InputError
        If ``value`` is not an integer ``≥ minimum``.

    """
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise InputError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_seed(seed: int) -> int:
    """Return ``seed`` as an int, the seed of a NumPy random generator.

    Parameters
    ----------
    seed : int
        An integer ``≥ 0``; the same seed gives the same samples.

    Returns
    -------
    int

    Raises
    ------
    InputError
        Naming ``seed``, if it is not an integer ``≥ 0`` (``-1``, ``1.5`` and ``True`` are
        refused).

    """
    return check_positive_int(seed, "seed", 0)


def check_choice(value: str, name: str, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices``.

    Raises
    ------
    InputError
        If ``value`` is not one of ``choices``.

    """
    if value not in choices:
        raise InputError(f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def check_unit_vectors(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """Return the vectors along the last axis of ``value`` normalised to unit length.

    Raises
    ------
    InputError
        If an entry is non-finite or a vector has zero length.

    """
    array = check_finite_array(value, name, min_ndim=1)
    norms = np.linalg.norm(array, axis=-1, keepdims=True)
    scale = max(float(np.max(np.abs(array), initial=0.0)), 1.0)
    if np.any(norms <= ZERO_VECTOR_RTOL * scale):
        index = np.argwhere(norms[..., 0] <= ZERO_VECTOR_RTOL * scale)[0]
        raise InputError(f"{name} has a zero vector at index {tuple(int(i) for i in index)}")
    return array / norms


def check_rotations(value: ArrayLike, name: str, dim: int) -> NDArray[np.float64]:
    """Return ``value`` as rotation matrices of shape ``(..., dim, dim)``.

    Each matrix must satisfy ``|RᵀR − I| ≤ ORTHONORMAL_ATOL`` entrywise and ``det R > 0``.

    Raises
    ------
    InputError
        If the trailing shape is wrong, or a matrix is not a proper rotation.

    """
    array = check_finite_array(value, name, min_ndim=2)
    if array.shape[-2:] != (dim, dim):
        raise InputError(f"{name} must have shape (..., {dim}, {dim}), got {array.shape}")
    gram = np.swapaxes(array, -1, -2) @ array
    error = np.max(np.abs(gram - np.eye(dim)), axis=(-2, -1))
    if np.any(error > ORTHONORMAL_ATOL):
        index = np.unravel_index(int(np.argmax(error)), error.shape)
        raise InputError(
            f"{name} must hold orthonormal matrices: |RᵀR − I| = {float(error[index]):.3g} "
            f"at index {tuple(int(i) for i in index)}"
        )
    if np.any(np.linalg.det(array) <= 0.0):
        raise InputError(f"{name} must hold right-handed frames (det R = +1), got det R = -1")
    return array


def check_transform(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """Return ``value`` as homogeneous transforms ``(..., 4, 4)``: rotation block in SO(3).

    The rotation block must pass :func:`check_rotations` and the last row must be
    ``(0, 0, 0, 1)`` within ``TRANSFORM_ROW_ATOL``. Every 4×4 pose argument goes through here.

    Raises
    ------
    InputError
        Naming ``name``, if the shape is not ``(..., 4, 4)``, an entry is not finite, the
        rotation block is not a proper rotation, or the last row is not ``(0, 0, 0, 1)``.

    """
    array = check_finite_array(value, name, min_ndim=2)
    if array.shape[-2:] != (4, 4):
        raise InputError(f"{name} must be a 4x4 homogeneous transform, got shape {array.shape}")
    row_error = np.max(np.abs(array[..., 3, :] - [0.0, 0.0, 0.0, 1.0]), axis=-1)
    if np.any(row_error > TRANSFORM_ROW_ATOL):
        index = np.unravel_index(int(np.argmax(row_error)), row_error.shape)
        raise InputError(
            f"{name} must have last row (0, 0, 0, 1), got {array[index][3].tolist()}"
            + (f" at index {tuple(int(i) for i in index)}" if index else "")
        )
    check_rotations(array[..., :3, :3], f"{name} (rotation block)", 3)
    return array


def check_memory(nbytes: float, what: str) -> None:
    """Refuse, before allocating, work whose arrays would take over half the machine's memory.

    Parameters
    ----------
    nbytes : float
        The estimated bytes (a float: estimates of absurd requests overflow no integer).
    what : str
        The request, for the message ("positions of 10¹² grasps").

    Raises
    ------
    InputError
        Naming ``what``, the estimate and the limit.

    """
    total = _physical_memory()
    if nbytes > MEMORY_SHARE * total:
        raise InputError(
            f"{what} needs about {_bytes(nbytes)} of memory, over {MEMORY_SHARE:.0%} of this "
            f"machine's {_bytes(total)}; ask for less (or in parts)"
        )


def _physical_memory() -> float:
    """Bytes of physical memory (``sysconf``), or 16 GiB where the system does not say."""
    import os

    try:
        return float(os.sysconf("SC_PAGE_SIZE")) * float(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):
        return 16.0 * 2**30


def _bytes(count: float) -> str:
    """``count`` bytes in words: ``"21.8 TiB"``."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if count < 1024.0 or unit == "PiB":
            return f"{count:.3g} {unit}" if unit != "B" else f"{count:.0f} B"
        count /= 1024.0
    return f"{count:.3g} PiB"
