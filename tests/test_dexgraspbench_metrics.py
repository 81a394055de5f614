"""DexGraspBench's analytic metrics (dfc, tdg, qp) against independent derivations."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

import graspkit as gk
from graspkit import quality as q
from graspkit.errors import InputError
from graspkit.statics._dexgraspbench_metrics import _qp_matrix, bench_frames


def sphere_grasp(directions, radius: float = 0.03, model=None) -> gk.Grasp:
    points = np.asarray(directions, dtype=float)
    points /= np.linalg.norm(points, axis=-1, keepdims=True)
    return gk.Grasp.from_normals(radius * points, -points, model or gk.SoftFinger(0.3, 0.01))


ANTIPODAL = [[1, 0, 0], [-1, 0, 0]]
TETRAHEDRON = [[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]
SAME_SIDE = [[1, 0, 0], [0.9, 0.4359, 0]]


def test_dfc_of_two_antipodal_contacts_is_zero_and_of_one_contact_is_one() -> None:
    assert q.dfc(sphere_grasp(ANTIPODAL)) == pytest.approx(0.0, abs=1e-12)
    # One contact: its arm about the centroid is 0, so the error is |n| = 1.
    assert q.dfc(sphere_grasp([[0, 0, 1]])) == pytest.approx(1.0)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_dfc_is_the_norm_of_the_summed_normal_wrenches(seed: int, scale: float) -> None:
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(4, 3))
    normals = rng.normal(size=(4, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    grasp = gk.Grasp.from_normals(scale * points, normals, gk.HardFinger(0.3))
    # By hand, loop by loop: arms about the centroid over their mean length.
    centre = points.mean(axis=0)
    radius = np.mean([np.linalg.norm(p - centre) for p in points])
    total = np.zeros(6)
    for p, n in zip(points, normals, strict=True):
        total[:3] += n
        total[3:] += np.cross((p - centre) / (radius + 1e-6 / scale), n)
    assert q.dfc(grasp) == pytest.approx(np.linalg.norm(total), rel=1e-6)


def test_the_benchmark_frames_put_the_normal_first_and_switch_near_y() -> None:
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.6, 0.8, 0.0], [0.1, 0.995, 0.0]])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    frames = bench_frames(normals)
    for n, frame in zip(normals, frames, strict=True):
        np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(frame[:, 0], n)
        assert np.linalg.det(frame) == pytest.approx(1.0)
        helper = [0, 0, 1] if abs(n[1]) > 0.99 else [0, 1, 0]
        expected = np.asarray(helper, float) - np.dot(helper, n) * n
        np.testing.assert_allclose(frame[:, 1], expected / np.linalg.norm(expected), atol=1e-12)


def independent_qp(grasp: gk.Grasp, load: np.ndarray) -> float:
    """The same program by SciPy's SLSQP from a feasible start (a second solver)."""
    points, normals = np.asarray(grasp.positions), np.asarray(grasp.normals)
    mu = np.array([m.mu for m in grasp.models])
    torsion = np.array([getattr(m, "gamma", 0.0) for m in grasp.models])
    matrix = _qp_matrix(points, normals, mu, torsion)
    k = len(points)
    constraints = [
        {"type": "ineq", "fun": lambda x, i=i: 1.0 - x[6 * i : 6 * i + 6].sum()} for i in range(k)
    ] + [{"type": "ineq", "fun": lambda x: x.sum() - 1.0}]
    found = minimize(
        lambda x: 0.5 * np.sum((matrix @ x + load) ** 2),
        np.full(6 * k, 1.0 / (6 * k) + 0.01),
        jac=lambda x: matrix.T @ (matrix @ x + load),
        bounds=[(0.0, None)] * (6 * k),
        constraints=constraints,
        method="SLSQP",
        options={"ftol": 1e-14, "maxiter": 500},
    )
    assert found.success, found.message
    return float(np.linalg.norm(matrix @ found.x + load))


@pytest.mark.parametrize("directions", [ANTIPODAL, TETRAHEDRON, SAME_SIDE, [[0, 0, 1]]])
def test_qp_agrees_with_an_independent_qp(directions) -> None:
    grasp = sphere_grasp(directions)
    expected = np.mean([independent_qp(grasp, g) for g in q.BENCH_LOADS])
    assert q.qp(grasp) == pytest.approx(expected, abs=1e-5)
    zero = np.zeros(6)
    assert q.qp(grasp, wrenches=zero[None]) == pytest.approx(independent_qp(grasp, zero), abs=1e-5)


def test_qp_of_one_contact_cannot_balance_a_unit_push() -> None:
    # One contact pushing with total normal force >= 1: the residual is at least about 1.
    assert q.qp(sphere_grasp([[0, 0, 1]]), wrenches=np.zeros((1, 6))) == pytest.approx(
        1.0, abs=1e-6
    )


def tdg_by_loops(grasp: gk.Grasp, directions: np.ndarray) -> float:
    """The benchmark's tdg written out one direction and one contact at a time."""
    points, normals = np.asarray(grasp.positions), np.asarray(grasp.normals)
    centre = points.mean(axis=0)
    radius = np.mean(np.linalg.norm(points - centre, axis=1))
    frames = bench_frames(normals)
    total = 0.0
    for d in directions:
        wrench = np.zeros(6)
        for p, frame, model in zip(points, frames, grasp.models, strict=True):
            v = frame.T @ d
            v /= np.linalg.norm(v)
            c, perp = v[0], v - v[0] * np.array([1.0, 0, 0])
            mu = model.mu
            alpha, beta = np.arccos(np.clip(c, -1, 1)), np.arctan(mu)
            rim = np.array([1.0, 0, 0]) + mu * perp / max(np.linalg.norm(perp), 1e-12)
            if alpha <= beta:
                f = np.array([1.0, 0, 0]) + perp / np.clip(c, np.cos(beta) / 2, 100)
            elif alpha <= np.pi / 2:
                f = rim
            else:
                f = rim * np.linalg.norm(perp) / (np.linalg.norm(perp) - 2 * mu * c)
            force = frame @ f
            wrench[:3] += force
            wrench[3:] += np.cross((p - centre) / (radius + 1e-6), force)
        total += 1.0 - np.dot(wrench[:3], d) / np.linalg.norm(wrench)
    return total / len(directions)


@pytest.mark.parametrize("directions", [ANTIPODAL, TETRAHEDRON, SAME_SIDE])
def test_tdg_follows_the_benchmarks_rule(directions) -> None:
    grasp = sphere_grasp(directions, model=gk.HardFinger(0.3))
    draws = np.random.default_rng(3).standard_normal((1000, 3))
    draws /= np.linalg.norm(draws, axis=1, keepdims=True)
    assert q.tdg(grasp, seed=3) == pytest.approx(tdg_by_loops(grasp, draws), rel=1e-9)


def test_better_grasps_score_lower_and_batches_keep_their_shape() -> None:
    good, bad = sphere_grasp(TETRAHEDRON), sphere_grasp(TETRAHEDRON[:1] * 4)
    for metric in (q.dfc, q.tdg, q.qp):
        assert metric(good) < metric(bad), metric.__name__
    batch = gk.Grasp.stack([sphere_grasp(ANTIPODAL), sphere_grasp(SAME_SIDE)])
    for metric in (q.dfc, q.tdg, q.qp):
        values = metric(batch)
        assert values.shape == (2,)
        assert values[0] == pytest.approx(float(metric(sphere_grasp(ANTIPODAL))))


def test_planar_grasps_are_refused() -> None:
    planar = gk.Grasp.from_normals(
        [[1.0, 0], [-1.0, 0]], [[-1.0, 0], [1.0, 0]], gk.HardFinger(0.3)
    )
    with pytest.raises(InputError, match="3-D grasps"):
        q.dfc(planar)
