r"""A batched interior-point solver for many small linear programs in standard form.

Solves, for every problem ``k`` of a batch at once,

.. math:: \min_x c_k^T x \quad \text{s.t.} \quad A_k x = b_k,\ x \ge 0,

by Mehrotra's predictor–corrector primal–dual method (Nocedal & Wright, *Numerical
Optimization*, 2nd ed., Algorithm 14.3), vectorised over the batch: every iteration forms the
``m × m`` normal equations ``A D Aᵀ`` of all unfinished problems with one batched product and
solves them with one batched Cholesky factorisation. Problems leave the active set as they
converge. A problem that does not converge (infeasible, unbounded, rank-deficient ``A``, or
too ill-conditioned) is reported as such and must be handed to a general solver; nothing is
guessed.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit._solvers.solution import BatchLPSolution
from graspkit.tolerances import (
    CHOLESKY_PIVOT_ATOL,
    CLEAR_RANK_PIVOT_RTOL,
    IPM_CONVERGENCE_TOL,
    IPM_START_SHIFT,
)

MAX_ITERATIONS = 40
"""Iterations after which unfinished problems are reported as not converged."""

STEP_FRACTION = 0.995
"""Fraction of the step to the boundary of the positive orthant that an iterate takes."""

DIVERGENCE_FACTOR = 1e6
"""A problem stops once its KKT error exceeds this multiple of the best error it reached (it is
diverging; its best iterate is kept)."""

COMPACT_BELOW = 0.75
"""The working copies are compacted once fewer than this fraction of their problems still run."""


def _pair_products(A: NDArray[np.float64]) -> NDArray[np.float64]:
    """Products ``Q[b, q, k] = A[b, i_q, k] A[b, j_q, k]`` over the pairs ``i_q ≤ j_q``.

    The shape is ``(B, m(m+1)/2, n)``.

    ``A`` is fixed during a solve, so with ``Q`` each normal matrix ``A D Aᵀ`` is a single
    batched product ``Q w``.
    """
    size = A.shape[1]
    out = np.empty((A.shape[0], size * (size + 1) // 2, A.shape[2]))
    for q, (i, j) in enumerate(zip(*np.triu_indices(size), strict=True)):
        np.multiply(A[:, i, :], A[:, j, :], out=out[:, q, :])
    return out


class _NormalSystem:
    """The factorised normal matrix ``A D Aᵀ`` of a batch, for repeated solves.

    The ``m × m`` matrices are small (m = 6 for grasps): the Cholesky factorisation and the
    substitutions run entry by entry, each entry a vector over the batch, which is faster
    than one LAPACK call per matrix. A pivot that is not positive marks the system as not
    positive definite (``pivot_rtol`` sets "positive").
    """

    def __init__(
        self,
        pairs: NDArray[np.float64],
        weight: NDArray[np.float64],
        size: int,
        pivot_rtol: float = CHOLESKY_PIVOT_ATOL,
    ) -> None:
        # einsum, not matmul: a BLAS call per tiny matrix (and BLAS threads) costs more here.
        flat = np.einsum("bqk,bk->bq", pairs, weight)
        position = {pair: q for q, pair in enumerate(zip(*np.triu_indices(size), strict=True))}
        self.good = np.ones(flat.shape[0], dtype=bool)
        self.lower: list[list[NDArray[np.float64]]] = [[] for _ in range(size)]
        self.inverse_diagonal: list[NDArray[np.float64]] = []
        for j in range(size):
            pivot = flat[:, position[j, j]].copy()
            for k in range(j):
                pivot -= self.lower[j][k] ** 2
            self.good &= pivot > pivot_rtol * flat[:, position[j, j]]
            inverse = 1.0 / np.sqrt(np.where(self.good, pivot, 1.0))
            self.inverse_diagonal.append(inverse)
            self.lower[j].append(1.0 / inverse)
            for i in range(j + 1, size):
                entry = flat[:, position[j, i]].copy()
                for k in range(j):
                    entry -= self.lower[i][k] * self.lower[j][k]
                self.lower[i].append(entry * inverse)

    def solve(self, rhs: NDArray[np.float64]) -> NDArray[np.float64]:
        """``(A D Aᵀ)⁻¹ rhs`` for ``rhs (B, m)`` by forward and backward substitution."""
        size = rhs.shape[1]
        forward: list[NDArray[np.float64]] = []
        for i in range(size):
            value = rhs[:, i].copy()
            for k in range(i):
                value -= self.lower[i][k] * forward[k]
            forward.append(value * self.inverse_diagonal[i])
        out: list[NDArray[np.float64]] = [np.empty(0)] * size
        for i in reversed(range(size)):
            value = forward[i].copy()
            for k in range(i + 1, size):
                value -= self.lower[k][i] * out[k]
            out[i] = value * self.inverse_diagonal[i]
        return np.stack(out, axis=-1)


def _matvec(matrix: NDArray[np.float64], vector: NDArray[np.float64]) -> NDArray[np.float64]:
    """Batched ``A x`` for ``A (B, m, n)`` and ``x (B, n)``."""
    return np.einsum("bij,bj->bi", matrix, vector)


def _rmatvec(matrix: NDArray[np.float64], vector: NDArray[np.float64]) -> NDArray[np.float64]:
    """Batched ``Aᵀ y`` for ``A (B, m, n)`` and ``y (B, m)``."""
    return np.einsum("bji,bj->bi", matrix, vector)


def _step_length(point: NDArray, direction: NDArray) -> NDArray:
    """Largest ``α ∈ [0, 1]`` with ``point + α direction ≥ 0`` for ``point > 0``, per problem.

    ``α = 1 / max(1, max_j −direction_j / point_j)``.
    """
    return 1.0 / np.maximum(1.0, np.max(-direction / point, axis=-1))


def _starting_point(
    A: NDArray, pairs: NDArray, b: NDArray, c: NDArray
) -> tuple[NDArray, NDArray, NDArray, NDArray[np.bool_]]:
    """Mehrotra's starting point: least-squares ``x`` and ``(y, z)`` shifted into the interior.

    Problems whose ``A Aᵀ`` has a Cholesky pivot below ``CLEAR_RANK_PIVOT_RTOL`` of its diagonal
    entry are flagged: their ``A`` is (nearly) rank-deficient and they are not solved here.
    """
    gram = _NormalSystem(pairs, np.ones(c.shape), A.shape[1], CLEAR_RANK_PIVOT_RTOL)
    x = _rmatvec(A, gram.solve(b))
    y = gram.solve(_matvec(A, c))
    z = c - _rmatvec(A, y)
    x = x + np.maximum(-1.5 * np.min(x, axis=-1), 0.0)[:, None] + IPM_START_SHIFT
    z = z + np.maximum(-1.5 * np.min(z, axis=-1), 0.0)[:, None] + IPM_START_SHIFT
    product = np.sum(x * z, axis=-1)
    x += (0.5 * product / np.sum(z, axis=-1))[:, None]
    z += (0.5 * product / np.sum(x, axis=-1))[:, None]
    return x, y, z, gram.good


def solve_standard_lps(
    A: NDArray[np.float64], b: NDArray[np.float64], c: NDArray[np.float64]
) -> BatchLPSolution:
    """Solve ``min cᵀx s.t. A x = b, x ≥ 0`` for ``A (N, m, n)``, ``b (N, m)``, ``c (N, n)``.

    ``A`` must have full row rank, clearly (see :data:`CLEAR_RANK_PIVOT_RTOL`), for a problem
    to be attempted; others come back unconverged. Each problem keeps the iterate of smallest KKT
    error it reached, so a problem whose normal equations become too ill-conditioned near the
    end is judged on its best iterate, not on a diverged one.

    Parameters
    ----------
    A : ndarray, shape (N, m, n)
        Constraint matrices.
    b : ndarray, shape (N, m)
        Right-hand sides.
    c : ndarray, shape (N, n)
        Costs.

    Returns
    -------
    BatchLPSolution
        ``converged`` marks the problems settled; the others must go to a general solver.

    """
    count, _, n = A.shape
    pairs = _pair_products(A)
    x, y, z, good = _starting_point(A, pairs, b, c)
    best = [x.copy(), y.copy(), z.copy()]
    best_error = np.full(count, np.inf)
    b_scale = 1.0 + np.linalg.norm(b, axis=-1)
    c_scale = 1.0 + np.linalg.norm(c, axis=-1)
    # Working copies of the problems still running. Finished problems stay frozen in them
    # until a quarter of the working set has finished, then the copies are compacted.
    index = np.flatnonzero(good)
    Ak, Qk, bk, ck = A[index], pairs[index], b[index], c[index]
    xk, yk, zk = x[index], y[index], z[index]
    running = np.ones(index.size, dtype=bool)
    iterations = 0
    for iterations in range(1, MAX_ITERATIONS + 1):  # noqa: B007 - reported after the loop
        r_primal = _matvec(Ak, xk) - bk
        r_dual = _rmatvec(Ak, yk) + zk - ck
        primal_obj = np.sum(ck * xk, axis=-1)
        gap = np.abs(primal_obj - np.sum(bk * yk, axis=-1)) / (1.0 + np.abs(primal_obj))
        error = np.maximum.reduce(
            [
                np.linalg.norm(r_primal, axis=-1) / b_scale[index],
                np.linalg.norm(r_dual, axis=-1) / c_scale[index],
                gap,
            ]
        )
        improved = running & (error < best_error[index])
        for store, current in zip(best, (xk, yk, zk), strict=True):
            store[index[improved]] = current[improved]
        best_error[index[improved]] = error[improved]
        # A problem stops once converged, or once it has gone far past its best iterate.
        running &= (error > IPM_CONVERGENCE_TOL) & (error < DIVERGENCE_FACTOR * best_error[index])
        if not np.any(running):
            break
        if np.count_nonzero(running) < COMPACT_BELOW * running.size:
            index, Ak, Qk, bk, ck = (
                index[running],
                Ak[running],
                Qk[running],
                bk[running],
                ck[running],
            )
            xk, yk, zk = xk[running], yk[running], zk[running]
            r_primal, r_dual = r_primal[running], r_dual[running]
            running = running[running]

        mu = np.sum(xk * zk, axis=-1) / n
        weight = xk / zk
        system = _NormalSystem(Qk, weight, Ak.shape[1])

        def direction(r_xz: NDArray) -> tuple[NDArray, NDArray, NDArray]:
            # Δx = Z⁻¹r_xz + D r_d + D AᵀΔy, with (A D Aᵀ) Δy = −r_p − A (Z⁻¹r_xz + D r_d).
            base = r_xz / zk + weight * r_dual  # noqa: B023
            dy = system.solve(-r_primal - _matvec(Ak, base))  # noqa: B023
            back = _rmatvec(Ak, dy)  # noqa: B023
            return base + weight * back, dy, -r_dual - back  # noqa: B023

        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            dx_a, _, dz_a = direction(-xk * zk)
            alpha_p = _step_length(xk, dx_a)[:, None]
            alpha_d = _step_length(zk, dz_a)[:, None]
            mu_affine = np.sum((xk + alpha_p * dx_a) * (zk + alpha_d * dz_a), axis=-1) / n
            sigma = (mu_affine / mu) ** 3
            dx, dy, dz = direction(-xk * zk - dx_a * dz_a + (sigma * mu)[:, None])
            alpha_p = STEP_FRACTION * _step_length(xk, dx)[:, None]
            alpha_d = STEP_FRACTION * _step_length(zk, dz)[:, None]
            new_x = xk + alpha_p * dx
            new_y = yk + alpha_d * dy
            new_z = zk + alpha_d * dz
        healthy = system.good & np.all(np.isfinite(new_x), -1) & np.all(np.isfinite(new_y), -1)
        healthy &= np.all(np.isfinite(new_z), -1)
        running &= healthy
        move = running[:, None]
        xk, yk, zk = (
            np.where(move, new_x, xk),
            np.where(move, new_y, yk),
            np.where(move, new_z, zk),
        )
    x, y, z = best
    return BatchLPSolution(
        converged=best_error <= IPM_CONVERGENCE_TOL,
        x=x,
        y=y,
        z=z,
        objective=np.sum(c * x, axis=-1),
        iterations=iterations,
    )
