"""Quality indices against first-principles values and independent methods."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.optimize import linprog

import graspkit as gk

from .conftest import (
    random_rotation,
    random_sphere_grasps,
    rigidly_moved,
    sphere_grasps,
    with_friction_scaled,
)

q = gk.quality


def tetrahedron_inradius_from_origin(points: np.ndarray) -> float:
    """Distance from 0 to the nearest face plane of a tetrahedron containing 0 (cross products)."""
    distances = []
    for leave in range(4):
        a, b, c = points[[i for i in range(4) if i != leave]]
        normal = np.cross(b - a, c - a)
        distances.append(abs(normal @ a) / np.linalg.norm(normal))
    return min(distances)


def planar_antipodal(mu: float) -> gk.Grasp:
    points = np.array([[1.0, 0.0], [-1.0, 0.0]])
    return gk.Grasp.from_normals(points, -points, gk.HardFinger(mu))


def test_planar_antipodal_epsilon_from_first_principles() -> None:
    """Wrenches (∓1, ±μ, ±μ): a tetrahedron around the origin; ε its nearest face distance."""
    mu = 0.4
    grasp = planar_antipodal(mu)
    wrenches = grasp.primitive_wrenches(torque_scale=1.0).T
    expected_points = np.array([[-1, mu, mu], [-1, -mu, -mu], [1, mu, -mu], [1, -mu, mu]])
    assert {tuple(np.round(w, 12)) for w in wrenches} == {tuple(p) for p in expected_points}
    expected = tetrahedron_inradius_from_origin(expected_points.astype(float))
    details = q.epsilon(grasp, return_details=True)
    assert details.value == pytest.approx(expected, rel=1e-12)
    assert details.torque_scale == 1.0
    volume = abs(np.linalg.det(expected_points[1:] - expected_points[0])) / 6
    assert q.volume(grasp) == pytest.approx(volume, rel=1e-12)


def test_planar_pinwheel_epsilon_with_default_torque_scale() -> None:
    points = np.array([[1.0, 0.5], [-1.0, -0.5], [0.5, 1.0], [-0.5, -1.0]])
    normals = np.array([[-1.0, 0], [1.0, 0], [0, -1.0], [0, 1.0]])
    grasp = gk.Grasp.from_normals(points, normals, gk.Frictionless())
    scale = np.hypot(1.0, 0.5)
    wrenches = np.array([[-1, 0, 0.5], [1, 0, 0.5], [0, -1, -0.5], [0, 1, -0.5]])
    wrenches[:, 2] /= scale
    details = q.epsilon(grasp, return_details=True)
    assert details.torque_scale == pytest.approx(scale)
    assert details.value == pytest.approx(tetrahedron_inradius_from_origin(wrenches), rel=1e-12)


def test_support_function_bounds_epsilon_and_the_facet_attains_it() -> None:
    """min_u max_j u·w_j over sampled unit u is an upper bound converging to ε (L1)."""
    grasps = random_sphere_grasps(seed=3, count=30, contacts=4, model=gk.HardFinger(0.6))
    closure = np.flatnonzero(gk.force_closure(grasps, cone="linear").is_closure)[:3]
    rng = np.random.default_rng(0)
    for index in closure:
        grasp = grasps[index]
        details = q.epsilon(grasp, return_details=True)
        wrenches = grasp.primitive_wrenches(torque_scale=details.torque_scale)
        bounds = []
        for samples in (100, 10_000, 200_000):
            u = rng.normal(size=(samples, 6))
            u /= np.linalg.norm(u, axis=1, keepdims=True)
            bounds.append(np.min(np.max(u @ wrenches, axis=1)))
        assert all(b >= details.value - 1e-12 for b in bounds)
        assert bounds[2] <= bounds[0]
        # The facet found attains the bound exactly, with p affinely independent wrenches on it.
        normal = details.weakest_wrench
        support = normal @ wrenches
        assert np.max(support) == pytest.approx(details.value, abs=1e-12)
        on_facet = wrenches[:, np.abs(support - details.value) < 1e-9]
        assert np.linalg.matrix_rank(on_facet[:, 1:] - on_facet[:, :1]) == 5


@given(sphere_grasps(min_contacts=3), st.integers(0, 2**32 - 1))
def test_epsilon_is_invariant_under_a_rigid_motion(grasp: gk.Grasp, seed: int) -> None:
    moved, _ = rigidly_moved(grasp, np.random.default_rng(seed))
    assert q.epsilon(moved) == pytest.approx(q.epsilon(grasp), rel=1e-9, abs=1e-12)


@given(sphere_grasps(min_contacts=3), st.floats(1.0, 3.0))
def test_epsilon_never_decreases_with_friction_or_doubled_edges(
    grasp: gk.Grasp, factor: float
) -> None:
    base = q.epsilon(grasp, edges=4, torque_scale=1.0)
    assert q.epsilon(grasp, edges=8, torque_scale=1.0) >= base - 1e-12
    assert (
        q.epsilon(with_friction_scaled(grasp, factor), edges=4, torque_scale=1.0) >= base - 1e-12
    )


@given(sphere_grasps())
def test_epsilon_is_zero_exactly_when_not_force_closure(grasp: gk.Grasp) -> None:
    closure = gk.force_closure(grasp, cone="linear")
    assume(closure.status != gk.ClosureStatus.INCONCLUSIVE)
    value = q.epsilon(grasp)
    assert value >= 0.0
    assert (value > 0.0) == closure.is_closure


def test_degenerate_grasps_give_zero_without_errors() -> None:
    antipodal = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    rank_five = gk.Grasp.from_normals(antipodal, -antipodal, gk.HardFinger(0.5))
    repeated = gk.Grasp.from_normals(
        np.repeat(antipodal[:1], 4, 0), np.repeat(-antipodal[:1], 4, 0), gk.HardFinger(0.5)
    )
    points = np.random.default_rng(0).normal(size=(6, 3))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    frictionless = gk.Grasp.from_normals(points, -points, gk.Frictionless())
    for grasp in (rank_five, repeated, frictionless):
        for norm in ("L1", "Linf"):
            assert q.epsilon(grasp, norm=norm) == 0.0
        assert q.task_epsilon(grasp, np.eye(6)) == 0.0
    assert q.volume(rank_five) == 0.0 and q.volume(repeated) == 0.0


def test_linf_epsilon_dominates_l1_and_matches_the_minkowski_support_function() -> None:
    angles = 2 * np.pi * np.arange(3) / 3
    points = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], -1)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    l1 = q.epsilon(grasp, "L1", edges=4)
    details = q.epsilon(grasp, "Linf", edges=4, return_details=True)
    assert details.value >= l1 > 0
    wrenches = grasp.primitive_wrenches(edges=4, torque_scale=details.torque_scale)
    groups = grasp.generator_contacts(4)

    def support(u: np.ndarray) -> np.ndarray:
        products = u @ wrenches
        return sum(np.maximum(0, products[:, groups == i].max(axis=1)) for i in range(3))

    assert support(details.weakest_wrench[None])[0] == pytest.approx(details.value, rel=1e-10)
    u = np.random.default_rng(1).normal(size=(50_000, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    assert support(u).min() >= details.value - 1e-12


def test_singular_value_indices_match_numpy() -> None:
    grasps = random_sphere_grasps(seed=9, count=5, contacts=3, model=gk.SoftFinger(0.5, 0.05))
    values = np.linalg.svd(grasps.G, compute_uv=False)
    np.testing.assert_allclose(q.min_singular(grasps), values[:, -1])
    np.testing.assert_allclose(q.isotropy(grasps), values[:, -1] / values[:, 0])
    gram = grasps.G @ grasps.G.swapaxes(-1, -2)
    np.testing.assert_allclose(
        q.ellipsoid_volume(grasps), np.sqrt(np.linalg.det(gram)), rtol=1e-10
    )
    scaled = grasps.scaled_G(2.0)
    np.testing.assert_allclose(
        q.min_singular(grasps, torque_scale=2.0), np.linalg.svd(scaled, compute_uv=False)[:, -1]
    )


def test_task_epsilon_matches_ray_shooting_lps() -> None:
    """Independent: for each task wrench t, max s with s t = W λ, Σλ ≤ 1, λ ≥ 0 (HiGHS)."""
    grasps = random_sphere_grasps(seed=4, count=20, contacts=4, model=gk.HardFinger(0.7))
    rng = np.random.default_rng(2)
    tasks = rng.normal(size=(5, 6))
    details = q.task_epsilon(grasps, tasks, return_details=True)
    for index in range(5):
        scale = details.torque_scale[index]
        wrenches = grasps[index].primitive_wrenches(torque_scale=scale)
        n = wrenches.shape[1]
        limits = []
        for t in tasks:
            scaled = t.copy()
            scaled[3:] /= scale
            res = linprog(
                np.r_[np.zeros(n), -1.0],
                A_eq=np.hstack([wrenches, -scaled[:, None]]),
                b_eq=np.zeros(6),
                A_ub=np.r_[np.ones(n), 0.0][None],
                b_ub=[1.0],
                bounds=[(0, None)] * (n + 1),
                method="highs",
            )
            limits.append(-res.fun)
        assert details.value[index] == pytest.approx(min(limits), rel=1e-7, abs=1e-10)


def test_resistance_is_the_least_normal_force_sum() -> None:
    angles = 2 * np.pi * np.arange(3) / 3
    points = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], -1)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    assert q.resistance(grasp, [0, 0, -3.0, 0, 0, 0]) == pytest.approx(3.0 / 0.5, rel=1e-7)
    antipodal = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    stuck = gk.Grasp.from_normals(antipodal, -antipodal, gk.HardFinger(0.5))
    assert q.resistance(stuck, [0, 0, 0, 1.0, 0, 0]) == np.inf


def test_every_metric_works_on_planar_and_batched_grasps() -> None:
    grasp = planar_antipodal(0.3)
    for metric in (q.epsilon, q.volume):
        assert metric(grasp) > 0 and metric(grasp, norm="Linf") > 0
    assert (
        q.min_singular(grasp) > 0 and 0 < q.isotropy(grasp) <= 1 and q.ellipsoid_volume(grasp) > 0
    )
    assert q.task_epsilon(grasp, [[0, 1.0, 0]]) > 0
    assert q.resistance(grasp, [0, -1.0, 0]) == pytest.approx(1 / 0.3, rel=1e-7)
    batch = random_sphere_grasps(seed=5, count=6, contacts=4, model=gk.HardFinger(0.5))
    values = q.epsilon(batch)
    assert values.shape == (6,) and np.all(values >= 0)
    singles = [q.epsilon(batch[i]) for i in range(6)]
    np.testing.assert_allclose(values, singles, atol=1e-14)
    for metric in (q.volume, q.min_singular, q.isotropy, q.ellipsoid_volume):
        assert metric(batch).shape == (6,)
    assert q.resistance(batch, [0, 0, -1.0, 0, 0, 0]).shape == (6,)
    assert q.task_epsilon(batch, np.eye(6)).shape == (6,)


def test_bad_arguments_raise_value_error() -> None:
    grasp = planar_antipodal(0.3)
    with pytest.raises(ValueError, match="norm"):
        q.epsilon(grasp, norm="L2")
    with pytest.raises(ValueError, match="torque_scale"):
        q.epsilon(grasp, torque_scale=0.0)
    with pytest.raises(ValueError, match="edges"):
        q.volume(grasp, edges=2)
    with pytest.raises(ValueError, match="task_wrenches"):
        q.task_epsilon(grasp, np.eye(6))


def rotated_antipodal(seed: int) -> gk.Grasp:
    """Two antipodal hard fingers, rigidly moved so that G's zero σ comes out as rounding noise."""
    rng = np.random.default_rng(seed)
    rotation = random_rotation(rng)
    points = np.array([[0.7, 0, 0], [-0.7, 0, 0]]) @ rotation.T + rng.normal(size=3)
    normals = np.array([[-1.0, 0, 0], [1.0, 0, 0]]) @ rotation.T
    center = points.mean(axis=0) + 0.1 * rng.normal(size=3)
    return gk.Grasp.from_normals(points, normals, gk.HardFinger(0.5), center=center)


def test_rank_deficient_grasps_report_exact_zeros_not_rounding_noise() -> None:
    """Rank 5 (nothing resists the moment about the contact line): σ_min is 0, not 1e-17."""
    noisy = 0
    for seed in range(5):
        grasp = rotated_antipodal(seed)
        raw = np.linalg.svd(grasp.G, compute_uv=False)
        assert raw[-1] < 1e-12 * raw[0]  # numerically zero...
        noisy += raw[-1] > 0.0  # ...but rarely exactly zero
        assert gk.force_closure(grasp).rank == 5
        assert q.min_singular(grasp) == 0.0
        assert q.isotropy(grasp) == 0.0
        assert q.ellipsoid_volume(grasp) == 0.0
        assert q.min_singular(grasp, torque_scale=None) == 0.0
        assert q.epsilon(grasp) == 0.0 and q.volume(grasp) == 0.0
    assert noisy >= 3
    batch = random_sphere_grasps(seed=9, count=3, contacts=3, model=gk.HardFinger(0.5))
    assert np.all(q.min_singular(batch) > 0) and np.all(q.isotropy(batch) > 0)


class FixedObjectMap:
    """Stands in for a HandGrasp: the hand indices read only ``object_map()``."""

    def __init__(self, values: list[float], seed: int = 0) -> None:
        rng = np.random.default_rng(seed)
        left, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        right, _ = np.linalg.qr(rng.normal(size=(9, 9)))
        self.matrix = left @ np.diag(values) @ right[:6]

    def object_map(self) -> np.ndarray:
        return self.matrix


def test_hand_indices_at_a_singular_configuration() -> None:
    regular = FixedObjectMap([3.0, 2.0, 1.0, 1.0, 0.5, 0.25])
    assert q.singularity_distance(regular) == pytest.approx(0.25, rel=1e-12)
    assert q.manipulability_volume(regular) == pytest.approx(0.75, rel=1e-12)
    assert q.transformation_uniformity(regular) == pytest.approx(12.0, rel=1e-12)
    singular = FixedObjectMap([3.0, 2.0, 1.0, 1.0, 0.5, 1e-17])
    assert np.linalg.svd(singular.matrix, compute_uv=False)[-1] > 0.0  # noise, not zero
    assert q.singularity_distance(singular) == 0.0
    assert q.manipulability_volume(singular) == 0.0
    assert q.transformation_uniformity(singular) == np.inf
    assert np.isnan(q.transformation_uniformity(FixedObjectMap([0.0] * 6)))
