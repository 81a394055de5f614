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

    """

    converged: NDArray[np.bool_]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    z: NDArray[np.float64]
    objective: NDArray[np.float64]
    iterations: int
