"""Grasp wrench spaces as convex hulls (qhull through SciPy), one grasp at a time, threaded.

The L1 wrench space is ``conv(⋃ W_i)`` (Σ normal forces ≤ 1, CONVENTIONS.md "Ferrari–Canny
quality"); the L∞ one is the Minkowski sum ``⊕_i conv({0} ∪ W_i)`` (each normal force ≤ 1),
whose points are all sums of one point of each ``{0} ∪ W_i``: their number is
``Π_i (n_i + 1)``, so L∞ hulls cost far more than L1 ones. qhull releases the GIL, so hulls of
a batch are computed in threads.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

THREADS = min(4, os.cpu_count() or 1)
"""Threads computing hulls of a batch (qhull releases the GIL)."""

FAST_OPTIONS = "Q0 Q3 Q5"
"""qhull options tried first: no pre-merging, several times faster on grasp wrench sets. When
qhull reports a precision problem with them, the default options (merged facets) are used."""


@dataclass(frozen=True)
class Facets:
    """Facets ``normals @ x + offsets ≤ 0`` of a full-dimensional hull, and its volume."""

    normals: NDArray[np.float64]
    offsets: NDArray[np.float64]
    volume: float


def _equations_only(points: NDArray[np.float64], options: str) -> NDArray[np.float64] | None:
    """Facet equations by SciPy's qhull wrapper, skipping the volume ConvexHull always computes.

    Uses SciPy's internal ``_Qhull`` (stable since SciPy 0.12); returns ``None`` where that
    interface is missing or different, so the caller falls back to :class:`ConvexHull`.
    """
    try:
        from scipy.spatial import _qhull

        qhull = _qhull._Qhull(b"i", points, options.encode(), required_options=b"Qt")
    except (ImportError, AttributeError, TypeError):
        return None
    try:
        qhull.triangulate()
        return np.asarray(qhull.get_simplex_facet_array()[2])
    finally:
        qhull.close()


def hull_facets(points: NDArray[np.float64], volume: bool = True) -> Facets | None:
    """Facets of ``conv(points)`` for points ``(count, p)``; ``None`` if not full-dimensional.

    With ``volume=False`` the volume is not computed (reported as NaN), which is faster.
    """
    points = np.ascontiguousarray(points, dtype=float)
    for options in (FAST_OPTIONS, None):
        try:
            equations = None if volume or options is None else _equations_only(points, options)
            if equations is not None:
                return Facets(equations[:, :-1], equations[:, -1], float("nan"))
            hull = ConvexHull(points, qhull_options=options)
        except QhullError:
            continue
        return Facets(hull.equations[:, :-1], hull.equations[:, -1], float(hull.volume))
    return None


def l1_points(wrenches: NDArray[np.float64]) -> NDArray[np.float64]:
    """Points spanning the L1 wrench space: the primitive wrenches ``(p, n)`` as ``(n, p)``."""
    return wrenches.T


def linf_points(wrenches: NDArray[np.float64], groups: Sequence[int]) -> NDArray[np.float64]:
    """All sums of one point from each ``{0} ∪ W_i``; ``groups`` gives each column's contact."""
    groups = np.asarray(groups)
    total = np.zeros((1, wrenches.shape[0]))
    for contact in np.unique(groups):
        choices = np.vstack([np.zeros(wrenches.shape[0]), wrenches[:, groups == contact].T])
        total = (total[:, None, :] + choices[None, :, :]).reshape(-1, wrenches.shape[0])
    return total


def map_hulls(
    point_sets: Callable[[int], NDArray[np.float64]], indices: Sequence[int], volume: bool = True
) -> list[Facets | None]:
    """``hull_facets(point_sets(i), volume)`` for each index, in :data:`THREADS` threads.

    Each thread takes an interleaved share of the indices (one task per thread, not per hull).
    """

    def share(start: int) -> list[Facets | None]:
        return [hull_facets(point_sets(i), volume) for i in indices[start::THREADS]]

    if len(indices) <= 1 or THREADS == 1:
        return share(0) if THREADS == 1 else [hull_facets(point_sets(i), volume) for i in indices]
    with ThreadPoolExecutor(THREADS) as pool:
        shares = list(pool.map(share, range(THREADS)))
    out: list[Facets | None] = [None] * len(indices)
    for start, results in enumerate(shares):
        out[start::THREADS] = results
    return out
