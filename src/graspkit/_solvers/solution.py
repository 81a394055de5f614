"""The result type shared by the batched LP solvers."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class BatchLPSolution:
    """Solutions of a batch of standard-form LPs.

    Attributes
    ----------
    converged : ndarray of bool, shape (N,)
        Where the relative residuals and gap reached the solver's convergence tolerance.
    x, y, z : ndarray, shapes (N, n), (N, m), (N, n)
        Primal point, equality multipliers and reduced costs (``Aᵀy + z = c``), meaningful
        where ``converged``.
    objective : ndarray, shape (N,)
        ``cᵀx``.
    iterations : int
        Iterations the batch needed.
    ray : ndarray, shape (N, m), or None
        Batched simplex only: where it stopped at a row ``r`` with ``x_{B_r} < 0`` and no
        entering column, the candidate Farkas ray ``v = (B⁻¹)_r`` (``Aᵀv ≥ 0`` up to the pivot
        tolerance, ``bᵀv < 0``: the LP is infeasible); NaN rows elsewhere. Unchecked: callers
        verify it before use. ``None`` from solvers that do not provide it.

    """

    converged: NDArray[np.bool_]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    z: NDArray[np.float64]
    objective: NDArray[np.float64]
    iterations: int
    ray: NDArray[np.float64] | None = None
