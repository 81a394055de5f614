"""The one dispatch for batches of small LPs: the batched simplex first, then the IPM."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit._solvers.interior_point import solve_standard_lps
from graspkit._solvers.simplex import solve_by_simplex
from graspkit._solvers.solution import BatchLPSolution

IPM_MIN_BATCH = 64
"""Fewer problems than this left by the simplex are not worth the batched IPM's overhead."""


def solve_small_lps(
    A: NDArray[np.float64], b: NDArray[np.float64], c: NDArray[np.float64]
) -> BatchLPSolution:
    """Solve a batch of small standard-form LPs (``c > 0``): batched simplex, then the IPM.

    The dual simplex (:func:`graspkit._solvers.simplex.solve_by_simplex`) returns exact vertex
    solutions and settles almost every problem in a handful of cheap steps; the problems whose
    final basis fails its check go to :func:`solve_standard_lps` when there are at least
    :data:`IPM_MIN_BATCH` of them. ``converged`` is False where no solver settled a problem.

    Parameters
    ----------
    A : ndarray, shape (N, m, n)
        Constraint matrices.
    b : ndarray, shape (N, m)
        Right-hand sides.
    c : ndarray, shape (N, n)
        Costs, all positive.

    Returns
    -------
    BatchLPSolution
        ``converged`` marks the problems settled; the others must go to a general solver.

    """
    first = solve_by_simplex(A, b, c)
    missing = np.flatnonzero(~first.converged)
    if missing.size < IPM_MIN_BATCH:  # a handful is cheaper for the caller's conic solver
        return first
    second = solve_standard_lps(A[missing], b[missing], c[missing])
    x, y, z = first.x.copy(), first.y.copy(), first.z.copy()
    converged = first.converged.copy()
    x[missing], y[missing], z[missing] = second.x, second.y, second.z
    converged[missing] = second.converged
    return BatchLPSolution(
        converged=converged,
        x=x,
        y=y,
        z=z,
        objective=np.sum(c * x, axis=-1),
        iterations=first.iterations + second.iterations,
    )
