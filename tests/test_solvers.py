"""The batched LP solvers against HiGHS on random and degenerate problems."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from graspkit._linalg import clearly_full_row_rank
from graspkit._solvers.dispatch import solve_small_lps
from graspkit._solvers.interior_point import solve_standard_lps
from graspkit._solvers.simplex import solve_by_simplex


def random_problems(count: int, m: int, n: int, seed: int) -> tuple[np.ndarray, ...]:
    """Feasible, bounded LPs: b = A x0 with x0 > 0, and c > 0."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(count, m, n))
    b = np.einsum("kij,kj->ki", A, rng.uniform(0.1, 1.0, (count, n)))
    c = rng.uniform(0.5, 2.0, (count, n))
    return A, b, c


def highs(A: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    return np.array(
        [
            linprog(ck, A_eq=Ak, b_eq=bk, bounds=(0, None), method="highs").fun
            for Ak, bk, ck in zip(A, b, c, strict=True)
        ]
    )


@pytest.mark.parametrize("solver", [solve_by_simplex, solve_standard_lps, solve_small_lps])
def test_optima_match_highs(solver) -> None:
    A, b, c = random_problems(60, 6, 20, seed=0)
    solution = solver(A, b, c)
    assert solution.converged.mean() > 0.95
    expected = highs(A, b, c)
    ok = solution.converged
    np.testing.assert_allclose(solution.objective[ok], expected[ok], rtol=1e-7, atol=1e-9)
    # Certificates of optimality: primal feasibility, dual feasibility, zero gap.
    np.testing.assert_allclose(np.einsum("kij,kj->ki", A, solution.x)[ok], b[ok], atol=1e-7)
    assert np.all(solution.x[ok] >= -1e-9)
    reduced = c - np.einsum("kij,ki->kj", A, solution.y)
    assert np.all(reduced[ok] >= -1e-7)
    np.testing.assert_allclose(
        np.sum(b * solution.y, axis=1)[ok], expected[ok], rtol=1e-6, atol=1e-8
    )


def test_simplex_gives_exact_vertices() -> None:
    A, b, c = random_problems(40, 6, 16, seed=1)
    solution = solve_by_simplex(A, b, c)
    assert np.all(np.sum(solution.x > 1e-12, axis=1)[solution.converged] <= 6)


def test_infeasible_problems_are_not_reported_converged() -> None:
    A, b, c = random_problems(10, 6, 20, seed=2)
    A[:, 0, :] = np.abs(A[:, 0, :])
    b[:, 0] = -1.0  # row 0: positive combination of positive entries equals −1: impossible
    for solver in (solve_by_simplex, solve_standard_lps, solve_small_lps):
        assert not np.any(solver(A, b, c).converged)


def test_simplex_rejects_non_positive_costs() -> None:
    A, b, c = random_problems(2, 6, 10, seed=3)
    c[0, 0] = 0.0
    with pytest.raises(ValueError, match="c"):
        solve_by_simplex(A, b, c)


def test_rank_filter() -> None:
    rng = np.random.default_rng(4)
    full = rng.normal(size=(5, 6, 12))
    deficient = full.copy()
    deficient[:, 5] = deficient[:, 0] + deficient[:, 1]
    nearly = full.copy()
    nearly[:, 5] = deficient[:, 5] + 1e-9 * rng.normal(size=(5, 12))
    assert np.all(clearly_full_row_rank(full))
    assert not np.any(clearly_full_row_rank(deficient))
    assert not np.any(clearly_full_row_rank(nearly))
