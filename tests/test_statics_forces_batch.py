"""Batched linearised contact_forces (min_normal_sum, feasibility) against the per-grasp path."""

from __future__ import annotations

import numpy as np
import pytest

import graspkit as gk
from graspkit.statics import forces as forces_module

from .conftest import random_sphere_grasps

BATCHED = (forces_module.BATCHED_SOLVER_STATUS, forces_module.BATCHED_INFEASIBLE_STATUS)


def per_grasp(grasp: gk.Grasp, wrench: np.ndarray, objective: str | None) -> list:
    """``contact_forces`` on each grasp of a flat batch alone (the per-grasp Clarabel path)."""
    wrenches = np.broadcast_to(wrench, (*grasp.batch_shape, grasp.wrench_dim))
    return [
        gk.contact_forces(grasp[i], wrenches[i], objective=objective, cone="linear")
        for i in range(grasp.batch_shape[0])
    ]


def assert_matches_per_grasp(
    grasp: gk.Grasp, wrench: np.ndarray, objective: str | None = "min_normal_sum"
) -> gk.ForceResult:
    """Same statuses and values (1e-7 relative) as the per-grasp path; every answer verifies."""
    batched = gk.contact_forces(grasp, wrench, objective=objective, cone="linear")
    singles = per_grasp(grasp, wrench, objective)
    statuses = np.array([single.status for single in singles], dtype=object)
    np.testing.assert_array_equal(batched.status, statuses)
    assert np.all(batched.verify())
    assert all(single.verify() for single in singles)
    feasible = statuses == gk.ForceStatus.FEASIBLE
    if objective is None:
        assert batched.value is None
    else:
        values = np.array([single.value for single in singles])
        np.testing.assert_allclose(batched.value[feasible], values[feasible], rtol=1e-7, atol=1e-9)
        assert np.all(np.isnan(batched.value[~feasible]))
    # Feasible answers carry forces and no certificate, infeasible ones the reverse (u = 0).
    assert np.all(np.isfinite(batched.forces[feasible]))
    assert np.all(np.isnan(batched.certificate[feasible]))
    assert np.all(np.isnan(batched.bound_multipliers[feasible]))
    infeasible = statuses == gk.ForceStatus.INFEASIBLE
    assert np.all(np.isnan(batched.forces[infeasible]))
    np.testing.assert_allclose(np.linalg.norm(batched.certificate[infeasible], axis=-1), 1.0)
    np.testing.assert_array_equal(batched.bound_multipliers[infeasible], 0.0)
    np.testing.assert_allclose(
        batched.normal_forces,
        batched.weights @ forces_module.cone_layout(grasp, "linear", batched.edges).normal_rows.T,
    )
    return batched


def settled_in_batch(result: gk.ForceResult) -> float:
    """The fraction of answers the batched LPs gave (the rest came from the per-grasp path)."""
    return float(np.mean(np.isin(np.asarray(result.solver_status), BATCHED)))


def test_hard_fingers_fixed_wrench_2000() -> None:
    grasp = random_sphere_grasps(seed=0, count=2000, contacts=4, model=gk.HardFinger(0.5))
    result = assert_matches_per_grasp(grasp, np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]))
    feasible = np.mean(result.feasible)
    assert 0.2 < feasible < 0.9  # a mixed batch: both answers are exercised
    assert settled_in_batch(result) > 0.95


def test_hard_fingers_random_wrenches() -> None:
    grasp = random_sphere_grasps(seed=1, count=600, contacts=4, model=gk.HardFinger(0.5))
    wrench = np.random.default_rng(2).normal(size=(600, 6))
    result = assert_matches_per_grasp(grasp, wrench)
    assert settled_in_batch(result) > 0.95


def test_soft_fingers() -> None:
    grasp = random_sphere_grasps(seed=3, count=300, contacts=3, model=gk.SoftFinger(0.5, 0.1))
    assert_matches_per_grasp(grasp, np.random.default_rng(4).normal(size=(300, 6)))


def test_planar_grasps() -> None:
    rng = np.random.default_rng(5)
    points = rng.uniform(-1.0, 1.0, (300, 3, 2))
    normals = -points + 0.5 * rng.normal(size=points.shape)
    grasp = gk.Grasp.from_normals(points, normals, gk.HardFinger(0.4))
    assert_matches_per_grasp(grasp, rng.normal(size=(300, 3)))


def test_feasibility_objective_none() -> None:
    grasp = random_sphere_grasps(seed=6, count=400, contacts=4, model=gk.HardFinger(0.5))
    result = assert_matches_per_grasp(grasp, np.random.default_rng(7).normal(size=(400, 6)), None)
    assert result.objective is None


def test_mostly_infeasible_batch() -> None:
    # Frictionless contacts resist few loads: nearly every answer needs a certificate.
    grasp = random_sphere_grasps(seed=8, count=300, contacts=4, model=gk.Frictionless())
    result = assert_matches_per_grasp(grasp, np.random.default_rng(9).normal(size=(300, 6)))
    assert np.mean(result.feasible) < 0.5


def test_zero_wrench() -> None:
    grasp = random_sphere_grasps(seed=10, count=200, contacts=4, model=gk.HardFinger(0.5))
    result = assert_matches_per_grasp(grasp, np.zeros(6))
    assert np.all(result.feasible)
    np.testing.assert_array_equal(result.value, 0.0)
    np.testing.assert_array_equal(result.forces, 0.0)


def test_degenerate_grasps_fall_back() -> None:
    # Two antipodal hard fingers (rank G = 5) beside random ones; loads along the axis and off.
    rng = np.random.default_rng(11)
    points = rng.normal(size=(100, 2, 3))
    points[:50, 1] = -points[:50, 0]
    points /= np.linalg.norm(points, axis=-1, keepdims=True)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    wrench = np.zeros((100, 6))
    wrench[::2] = rng.normal(size=(50, 6))
    wrench[1::2, :3] = -points[1::2, 0] * rng.uniform(0.1, 2.0, (50, 1))
    assert_matches_per_grasp(grasp, wrench)


def test_large_loads_and_batch_shape() -> None:
    grasp = random_sphere_grasps(seed=12, count=120, contacts=4, model=gk.HardFinger(0.8))
    wrench = 1e9 * np.random.default_rng(13).normal(size=(120, 6))
    flat = assert_matches_per_grasp(grasp, wrench)
    shaped_grasp = gk.Grasp(
        grasp.positions.reshape(3, 40, 4, 3),
        grasp.rotations.reshape(3, 40, 4, 3, 3),
        gk.HardFinger(0.8),
        center=grasp.center.reshape(3, 40, 3),
    )
    shaped = gk.contact_forces(
        shaped_grasp, wrench.reshape(3, 40, 6), objective="min_normal_sum", cone="linear"
    )
    assert shaped.status.shape == (3, 40)
    np.testing.assert_array_equal(shaped.status.reshape(-1), flat.status)
    np.testing.assert_allclose(shaped.value.reshape(-1), flat.value, rtol=1e-12)
    assert np.all(shaped.verify())


@pytest.mark.parametrize("objective", ["min_norm"])
def test_other_objectives_stay_per_grasp(objective: str) -> None:
    # min_max_normal and max_margin are batched too (tests/test_forces_batched.py).
    grasp = random_sphere_grasps(seed=14, count=5, contacts=4, model=gk.HardFinger(0.5))
    result = gk.contact_forces(grasp, np.r_[0.0, 0.0, -1.0, 0, 0, 0], objective, cone="linear")
    assert settled_in_batch(result) == 0.0


def test_single_grasp_keeps_the_per_grasp_path() -> None:
    grasp = random_sphere_grasps(seed=15, count=1, contacts=4, model=gk.HardFinger(0.5))[0]
    result = gk.contact_forces(grasp, np.r_[0.0, 0.0, -1.0, 0, 0, 0], "min_normal_sum", "linear")
    assert result.solver_status not in BATCHED
    assert result.verify()
