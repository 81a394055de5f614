"""Batched contact_forces (linearised min_max_normal and max_margin, the exact-cone filter).

Each batch is compared with the per-grasp loop (identical statuses, values to 1e-7 relative,
every answer verifies) and the linearised optima with HiGHS (``scipy.optimize.linprog``).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import linprog

import graspkit as gk
from graspkit._solvers.simplex import solve_by_simplex
from graspkit.statics import forces as forces_module

from .conftest import models_3d, random_sphere_grasps, sphere_points

LINEAR_BATCHED = ("min_max_normal", "max_margin")
BATCHED = (forces_module.BATCHED_SOLVER_STATUS, forces_module.BATCHED_INFEASIBLE_STATUS)
DOWN = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])


def per_grasp(
    grasp: gk.Grasp, wrench: np.ndarray, objective: str | None, cone: str, max_normal: float
) -> list[gk.ForceResult]:
    """``contact_forces`` on each grasp of a flat batch alone (the per-grasp Clarabel path)."""
    wrenches = np.broadcast_to(wrench, (*grasp.batch_shape, grasp.wrench_dim))
    return [
        gk.contact_forces(grasp[i], wrenches[i], objective, cone, max_normal=max_normal)
        for i in range(grasp.batch_shape[0])
    ]


def assert_matches_per_grasp(
    grasp: gk.Grasp,
    wrench: np.ndarray,
    objective: str | None,
    cone: str = "linear",
    max_normal: float = 1.0,
) -> gk.ForceResult:
    """Same statuses and values (1e-7 relative) as the per-grasp loop; every answer verifies."""
    batched = gk.contact_forces(grasp, wrench, objective, cone, max_normal=max_normal)
    singles = per_grasp(grasp, wrench, objective, cone, max_normal)
    statuses = np.array([single.status for single in singles], dtype=object)
    np.testing.assert_array_equal(batched.status, statuses)
    assert np.all(batched.verify())
    assert all(single.verify() for single in singles)
    feasible = statuses == gk.ForceStatus.FEASIBLE
    infeasible = statuses == gk.ForceStatus.INFEASIBLE
    if objective is None:
        assert batched.value is None
    else:
        values = np.array([single.value for single in singles])
        np.testing.assert_allclose(batched.value[feasible], values[feasible], rtol=1e-7, atol=1e-9)
        assert np.all(np.isnan(batched.value[~feasible]))
    assert np.all(np.isfinite(batched.forces[feasible]))
    assert np.all(np.isnan(batched.certificate[feasible]))
    assert np.all(np.isnan(batched.forces[infeasible]))
    np.testing.assert_allclose(np.linalg.norm(batched.certificate[infeasible], axis=-1), 1.0)
    assert np.all(batched.bound_multipliers[infeasible] >= -gk.tolerances.VERIFY_TOL)
    if objective != "max_margin":
        np.testing.assert_array_equal(batched.bound_multipliers[infeasible], 0.0)
    return batched


def share(result: gk.ForceResult, prefixes: tuple[str, ...]) -> float:
    """The fraction of answers whose ``solver_status`` starts with one of ``prefixes``."""
    status = np.asarray(result.solver_status).astype(str)
    return float(np.mean([s.startswith(prefixes) for s in status]))


def mixed_grasps(seed: int, count: int) -> gk.Grasp:
    """Four contacts: hard, soft, frictionless and hard again (one model per contact)."""
    models = [gk.HardFinger(0.6), gk.SoftFinger(0.5, 0.1), gk.Frictionless(), gk.HardFinger(0.3)]
    rng = np.random.default_rng(seed)
    points = sphere_points(rng, (count, 4))
    return gk.Grasp.from_normals(points, -points + 0.3 * rng.normal(size=points.shape), models)


def planar_grasps(seed: int, count: int, contacts: int = 3) -> gk.Grasp:
    rng = np.random.default_rng(seed)
    points = rng.uniform(-1.0, 1.0, (count, contacts, 2))
    normals = -points + 0.5 * rng.normal(size=points.shape)
    return gk.Grasp.from_normals(points, normals, gk.HardFinger(0.4))


# --- linearised cones: min_max_normal and max_margin --------------------------------------


@pytest.mark.parametrize("objective", LINEAR_BATCHED)
def test_hard_fingers_fixed_wrench(objective: str) -> None:
    grasp = random_sphere_grasps(seed=0, count=800, contacts=4, model=gk.HardFinger(0.5))
    result = assert_matches_per_grasp(grasp, DOWN, objective)
    assert 0.2 < np.mean(result.feasible) < 0.9  # both answers are exercised
    assert share(result, BATCHED) > 0.95


@pytest.mark.parametrize("objective", LINEAR_BATCHED)
def test_random_wrenches_and_mostly_infeasible(objective: str) -> None:
    grasp = random_sphere_grasps(seed=1, count=400, contacts=4, model=gk.HardFinger(0.5))
    rng = np.random.default_rng(2)
    result = assert_matches_per_grasp(grasp, rng.normal(size=(400, 6)), objective)
    assert share(result, BATCHED) > 0.95
    frictionless = random_sphere_grasps(seed=3, count=200, contacts=4, model=gk.Frictionless())
    result = assert_matches_per_grasp(frictionless, rng.normal(size=(200, 6)), objective)
    assert np.mean(result.feasible) < 0.5


@pytest.mark.parametrize("max_normal", [0.2, 0.7, 5.0])
def test_max_margin_bounds(max_normal: float) -> None:
    # The bound decides feasibility: tight bounds make loads infeasible with u ≠ 0.
    grasp = random_sphere_grasps(seed=4, count=300, contacts=4, model=gk.HardFinger(0.7))
    result = assert_matches_per_grasp(grasp, 0.5 * DOWN, "max_margin", max_normal=max_normal)
    infeasible = result.status == gk.ForceStatus.INFEASIBLE
    if max_normal == 0.2:
        assert np.any(np.sum(result.bound_multipliers[infeasible], axis=-1) > 1e-6)
    assert share(result, BATCHED) > 0.9


@pytest.mark.parametrize("objective", LINEAR_BATCHED)
@pytest.mark.parametrize(
    "model", [gk.SoftFinger(0.5, 0.1), gk.EllipticSoftFinger(0.6, 0.08)], ids=["soft", "elliptic"]
)
def test_soft_fingers(objective: str, model: gk.ContactModel) -> None:
    grasp = random_sphere_grasps(seed=5, count=200, contacts=3, model=model)
    assert_matches_per_grasp(grasp, np.random.default_rng(6).normal(size=(200, 6)), objective)


@pytest.mark.parametrize("objective", LINEAR_BATCHED)
def test_mixed_models(objective: str) -> None:
    grasp = mixed_grasps(seed=7, count=300)
    wrench = np.random.default_rng(8).normal(size=(300, 6))
    assert_matches_per_grasp(grasp, 0.5 * wrench, objective)


@pytest.mark.parametrize("objective", LINEAR_BATCHED)
def test_planar_grasps(objective: str) -> None:
    grasp = planar_grasps(seed=9, count=300)
    result = assert_matches_per_grasp(
        grasp, np.random.default_rng(10).normal(size=(300, 3)), objective
    )
    assert share(result, BATCHED) > 0.9


@pytest.mark.parametrize("objective", LINEAR_BATCHED)
def test_zero_wrench_large_loads_and_batch_shape(objective: str) -> None:
    grasp = random_sphere_grasps(seed=11, count=120, contacts=4, model=gk.HardFinger(0.8))
    zero = assert_matches_per_grasp(grasp, np.zeros(6), objective)
    assert np.all(zero.feasible)
    if objective == "min_max_normal":
        np.testing.assert_array_equal(zero.value, 0.0)
    wrench = 1e9 * np.random.default_rng(12).normal(size=(120, 6))
    flat = assert_matches_per_grasp(grasp, wrench, objective, max_normal=3e9)
    shaped_grasp = gk.Grasp(
        grasp.positions.reshape(3, 40, 4, 3),
        grasp.rotations.reshape(3, 40, 4, 3, 3),
        gk.HardFinger(0.8),
        center=grasp.center.reshape(3, 40, 3),
    )
    shaped = gk.contact_forces(
        shaped_grasp, wrench.reshape(3, 40, 6), objective, "linear", max_normal=3e9
    )
    np.testing.assert_array_equal(shaped.status.reshape(-1), flat.status)
    np.testing.assert_allclose(shaped.value.reshape(-1), flat.value, rtol=1e-12)
    assert np.all(shaped.verify())


def test_degenerate_grasps_fall_back() -> None:
    # Two antipodal hard fingers (rank G = 5) beside random ones; loads along the axis and off.
    rng = np.random.default_rng(13)
    points = sphere_points(rng, (100, 2))
    points[:50, 1] = -points[:50, 0]
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    wrench = np.zeros((100, 6))
    wrench[::2] = rng.normal(size=(50, 6))
    wrench[1::2, :3] = -points[1::2, 0] * rng.uniform(0.1, 2.0, (50, 1))
    for objective in LINEAR_BATCHED:
        assert_matches_per_grasp(grasp, wrench, objective)


def test_min_norm_stays_per_grasp() -> None:
    grasp = random_sphere_grasps(seed=14, count=5, contacts=4, model=gk.HardFinger(0.5))
    result = gk.contact_forces(grasp, DOWN, "min_norm", cone="linear")
    assert share(result, BATCHED) == 0.0


# --- HiGHS as an independent oracle --------------------------------------------------------


def highs_value(grasp: gk.Grasp, wrench: np.ndarray, objective: str, bound: float) -> float:
    """The linearised optimum by HiGHS from G and the generators; NaN when infeasible."""
    matrix = grasp.G @ grasp.generator_matrix(8)
    p, n = matrix.shape
    k = grasp.num_contacts
    normals = np.zeros((k, n))
    normals[grasp.generator_contacts(8), np.arange(n)] = 1.0
    # Variables (λ, s): s is t (min_max_normal) or d (max_margin).
    a_eq = np.hstack([matrix, np.zeros((p, 1))])
    if objective == "min_max_normal":
        cost = np.r_[np.zeros(n), 1.0]
        a_ub = np.hstack([normals, -np.ones((k, 1))])
        b_ub = np.zeros(k)
    else:
        cost = np.r_[np.zeros(n), -1.0]
        a_ub = np.vstack(
            [np.hstack([-np.eye(n), np.ones((n, 1))]), np.hstack([normals, np.zeros((k, 1))])]
        )
        b_ub = np.r_[np.zeros(n), np.full(k, bound)]
    res = linprog(cost, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=wrench, method="highs")
    if res.status == 2:
        return np.nan
    assert res.status == 0, res.message
    return float(abs(res.fun))


@pytest.mark.parametrize("objective", LINEAR_BATCHED)
def test_against_highs(objective: str) -> None:
    grasp = random_sphere_grasps(seed=15, count=250, contacts=4, model=gk.HardFinger(0.5))
    wrench = 0.5 * np.random.default_rng(16).normal(size=(250, 6))
    result = gk.contact_forces(grasp, wrench, objective, "linear", max_normal=1.5)
    oracle = np.array(
        [highs_value(grasp[i], wrench[i], objective, 1.5) for i in range(250)], dtype=float
    )
    np.testing.assert_array_equal(result.feasible, np.isfinite(oracle))
    found = np.isfinite(oracle)
    assert 0.1 < np.mean(found) < 0.9
    np.testing.assert_allclose(result.value[found], oracle[found], rtol=1e-6, atol=1e-8)


# --- exact cones: the pyramid filter -------------------------------------------------------

EXACT_OBJECTIVES = (None, "min_normal_sum", "min_max_normal", "max_margin", "min_norm")


@pytest.mark.parametrize("objective", EXACT_OBJECTIVES)
def test_exact_cones_hard_fingers(objective: str | None) -> None:
    grasp = random_sphere_grasps(seed=17, count=150, contacts=4, model=gk.HardFinger(0.5))
    wrench = np.random.default_rng(18).normal(size=(150, 6))
    result = assert_matches_per_grasp(grasp, wrench, objective, "exact")
    infeasible = result.status == gk.ForceStatus.INFEASIBLE
    assert np.any(infeasible)
    # Almost every infeasible load is proven by the filter, without a conic solve.
    status = np.asarray(result.solver_status).astype(str)[infeasible]
    filtered = np.char.startswith(status, forces_module.FILTER_STATUS_PREFIX)
    assert np.mean(filtered) > 0.9
    if objective is None:  # feasible loads too: forces over the inscribed pyramids
        assert share(result, (forces_module.FILTER_STATUS_PREFIX,)) > 0.9


@pytest.mark.parametrize("objective", EXACT_OBJECTIVES)
def test_exact_cones_mixed_and_elliptic(objective: str | None) -> None:
    wrench = 0.5 * np.random.default_rng(19).normal(size=(80, 6))
    assert_matches_per_grasp(mixed_grasps(seed=20, count=80), wrench, objective, "exact")
    elliptic = random_sphere_grasps(
        seed=21, count=80, contacts=3, model=gk.EllipticSoftFinger(0.6, 0.08)
    )
    assert_matches_per_grasp(elliptic, wrench, objective, "exact")


@pytest.mark.parametrize("objective", [None, "min_max_normal", "max_margin"])
def test_exact_cones_planar(objective: str | None) -> None:
    # Planar hard-finger pyramids are the exact cones: the filter settles every infeasible load.
    grasp = planar_grasps(seed=22, count=200)
    wrench = np.random.default_rng(23).normal(size=(200, 3))
    result = assert_matches_per_grasp(grasp, wrench, objective, "exact")
    infeasible = result.status == gk.ForceStatus.INFEASIBLE
    status = np.asarray(result.solver_status).astype(str)[infeasible]
    assert np.all(np.char.startswith(status, forces_module.FILTER_STATUS_PREFIX))


def test_exact_cones_max_margin_bound_certificates() -> None:
    grasp = random_sphere_grasps(seed=24, count=150, contacts=4, model=gk.HardFinger(0.7))
    result = assert_matches_per_grasp(grasp, 0.5 * DOWN, "max_margin", "exact", max_normal=0.2)
    infeasible = result.status == gk.ForceStatus.INFEASIBLE
    assert np.any(np.sum(result.bound_multipliers[infeasible], axis=-1) > 1e-6)


def test_exact_single_grasp_keeps_the_conic_path() -> None:
    grasp = random_sphere_grasps(seed=25, count=1, contacts=4, model=gk.HardFinger(0.5))[0]
    result = gk.contact_forces(grasp, 100.0 * DOWN, None, "exact")
    assert not str(result.solver_status).startswith(forces_module.FILTER_STATUS_PREFIX)
    assert result.verify()


# --- the simplex's Farkas rays and a property on random grasps ------------------------------


def test_simplex_reports_farkas_rays() -> None:
    rng = np.random.default_rng(26)
    A = rng.normal(size=(300, 4, 9))
    b = rng.normal(size=(300, 4))
    solution = solve_by_simplex(A, b, np.ones((300, 9)))
    ray = np.all(np.isfinite(solution.ray), axis=-1)
    assert np.any(ray) and not np.any(ray & solution.converged)
    v = solution.ray[ray]
    scale = np.linalg.norm(v, axis=-1)
    assert np.all(np.einsum("kij,ki->kj", A[ray], v) >= -1e-9 * scale[:, None])
    assert np.all(np.sum(b[ray] * v, axis=-1) < 0.0)
    for index in np.flatnonzero(~solution.converged):
        res = linprog(np.ones(9), A_eq=A[index], b_eq=b[index], method="highs")
        assert res.status == 2 or not ray[index]


@st.composite
def grasp_batches(draw: st.DrawFn) -> gk.Grasp:
    """A batch of 12 random grasps sharing one random (mixed) list of contact models."""
    contacts = draw(st.integers(2, 5))
    models = [draw(models_3d) for _ in range(contacts)]
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    points = sphere_points(rng, (12, contacts))
    normals = -points + 0.3 * rng.normal(size=points.shape)
    return gk.Grasp.from_normals(points, normals, models)


@given(
    grasp_batches(),
    st.sampled_from([*LINEAR_BATCHED, None, "min_normal_sum"]),
    st.sampled_from(["linear", "exact"]),
    st.integers(0, 2**32 - 1),
)
def test_property_batch_equals_loop(
    grasp: gk.Grasp, objective: str | None, cone: str, seed: int
) -> None:
    wrench = np.random.default_rng(seed).normal(size=(12, 6))
    assert_matches_per_grasp(grasp, wrench, objective, cone, max_normal=2.0)


def test_single_generator_max_margin_stays_per_grasp() -> None:
    # One frictionless contact: the unit-cost margin form needs two generators.
    rng = np.random.default_rng(27)
    points = sphere_points(rng, (20, 1))
    grasp = gk.Grasp.from_normals(points, -points, gk.Frictionless())
    wrench = np.concatenate([-0.5 * points[:, 0], np.zeros((20, 3))], axis=-1)
    result = assert_matches_per_grasp(grasp, wrench, "max_margin")
    assert share(result, BATCHED) == 0.0
    np.testing.assert_allclose(result.value, 0.5, rtol=1e-7)
