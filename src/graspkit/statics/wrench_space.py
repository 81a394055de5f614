"""Grasp wrench spaces as convex hulls (qhull through SciPy's public API), threaded.

The L1 wrench space is ``conv(⋃ W_i)`` (Σ normal forces ≤ 1); the L∞ one is the Minkowski sum
``⊕_i conv({0} ∪ W_i)`` (each normal force ≤ 1), whose points are all sums of one point of each
``{0} ∪ W_i``: their number is ``Π_i (n_i + 1)`` (docs/conventions.md §8), so L∞ hulls cost far
more than L1 ones and :func:`linf_point_count` counts them, exactly, before any is built. qhull
releases the GIL, so hulls of a batch are computed in threads; how many is decided at each call
(:func:`hull_threads`), not at import.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

MAX_HULL_THREADS = 4
"""At most this many threads compute the hulls of a batch (more did not help, measured)."""

FAST_OPTIONS = "Q0 Q3 Q5"
"""qhull options tried first: no pre-merging, several times faster on grasp wrench sets. When
qhull reports a precision problem with them, the default options (merged facets) are used."""


def hull_threads() -> int:
    """Threads for the hulls of a batch, read when called.

    Returns
    -------
    int
        ``min(MAX_HULL_THREADS, CPUs this process may run on)``, at least 1.

    """
    try:
        available = len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        available = os.cpu_count() or 1
    return max(1, min(MAX_HULL_THREADS, available))


@dataclass(frozen=True)
class Facets:
    """Facets ``normals @ x + offsets ≤ 0`` of a full-dimensional hull, and its volume.

    Attributes
    ----------
    normals : ndarray, shape (f, p)
        Outward unit normals.
    offsets : ndarray, shape (f,)
        Offsets: ``-offsets`` is each facet's signed distance from the origin.
    volume : float
        The hull's volume (NaN where not asked for).

    """

    normals: NDArray[np.float64]
    offsets: NDArray[np.float64]
    volume: float


def hull_facets(points: NDArray[np.float64], volume: bool = True) -> Facets | None:
    """Facets of ``conv(points)``; ``None`` where qhull finds no full-dimensional hull.

    qhull runs first with :data:`FAST_OPTIONS`, then, on a precision error, with its defaults.

    Parameters
    ----------
    points : ndarray, shape (count, p)
        The points.
    volume : bool
        Whether to report the volume (SciPy's public ``ConvexHull`` computes it either way).

    Returns
    -------
    Facets or None
        ``None`` where both attempts raise :class:`scipy.spatial.QhullError`: the points are
        not full-dimensional, or qhull could not resolve them. Callers tell those apart.

    """
    points = np.ascontiguousarray(points, dtype=float)
    for options in (FAST_OPTIONS, None):
        try:
            hull = ConvexHull(points, qhull_options=options)
        except QhullError:
            continue
        size = float(hull.volume) if volume else float("nan")
        return Facets(hull.equations[:, :-1], hull.equations[:, -1], size)
    return None


def l1_points(wrenches: NDArray[np.float64]) -> NDArray[np.float64]:
    """Points spanning the L1 wrench space: the primitive wrenches ``(p, n)`` as ``(n, p)``.

    Parameters
    ----------
    wrenches : ndarray, shape (p, n)
        Primitive wrenches as columns.

    Returns
    -------
    ndarray, shape (n, p)

    """
    return wrenches.T


def linf_point_count(generators: Sequence[int]) -> int:
    """The number ``Π_i (n_i + 1)`` of points spanning the L∞ wrench space, as a Python int.

    Exact for any number of contacts (no fixed-width integer overflows), so it can be compared
    with a limit before anything is allocated (docs/conventions.md §8).

    Parameters
    ----------
    generators : sequence of int
        The number ``n_i`` of cone generators of each contact.

    Returns
    -------
    int

    """
    return math.prod(int(n) + 1 for n in generators)


def linf_points(wrenches: NDArray[np.float64], groups: Sequence[int]) -> NDArray[np.float64]:
    """All sums of one point from each ``{0} ∪ W_i`` (the L∞ wrench space's spanning points).

    Parameters
    ----------
    wrenches : ndarray, shape (p, n)
        Primitive wrenches as columns.
    groups : sequence of int, length n
        The contact each column belongs to.

    Returns
    -------
    ndarray, shape (Π_i (n_i + 1), p)
        Callers check the size first with :func:`linf_point_count`.

    """
    groups = np.asarray(groups)
    total = np.zeros((1, wrenches.shape[0]))
    for contact in np.unique(groups):
        choices = np.vstack([np.zeros(wrenches.shape[0]), wrenches[:, groups == contact].T])
        total = (total[:, None, :] + choices[None, :, :]).reshape(-1, wrenches.shape[0])
    return total


def map_hulls(
    point_sets: Callable[[int], NDArray[np.float64]],
    indices: Sequence[int],
    volume: bool = True,
    threads: int | None = None,
) -> list[Facets | None]:
    """``hull_facets(point_sets(i), volume)`` for each index, in threads.

    Each thread takes an interleaved share of the indices (one task per thread, not per hull).

    Parameters
    ----------
    point_sets : callable
        From an index to its points ``(count, p)``.
    indices : sequence of int
        The indices to compute.
    volume : bool
        Passed to :func:`hull_facets`.
    threads : int, optional
        Number of threads; :func:`hull_threads` when omitted.

    Returns
    -------
    list of Facets or None
        In the order of ``indices``.

    """
    count = hull_threads() if threads is None else max(1, int(threads))
    count = min(count, max(1, len(indices)))

    def share(start: int) -> list[Facets | None]:
        return [hull_facets(point_sets(i), volume) for i in indices[start::count]]

    if count == 1:
        return share(0)
    with ThreadPoolExecutor(count) as pool:
        shares = list(pool.map(share, range(count)))
    out: list[Facets | None] = [None] * len(indices)
    for start, results in enumerate(shares):
        out[start::count] = results
    return out
