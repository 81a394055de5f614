"""ε from support functions (the expanding polytope) against qhull, pyramids and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

import graspkit as gk
from graspkit.statics import support as support_module

from .conftest import equator, random_sphere_grasps

q = gk.quality


def qhull_epsilon(points: np.ndarray) -> float:
    """ε of conv(points) by SciPy's qhull directly: −(largest facet offset), 0 if outside."""
    return max(0.0, -float(np.max(ConvexHull(points).equations[:, -1])))


def minkowski_points(grasp: gk.Grasp, edges: int, scale: float) -> np.ndarray:
    """All sums of one point of each {0} ∪ W_i (the L∞ wrench space's spanning points)."""
    wrenches = grasp.primitive_wrenches(edges, scale)
    owners = np.asarray(grasp.generator_contacts(edges))
    total = np.zeros((1, wrenches.shape[0]))
    for contact in range(grasp.num_contacts):
        choices = np.vstack([np.zeros(wrenches.shape[0]), wrenches[:, owners == contact].T])
        total = (total[:, None, :] + choices[None]).reshape(-1, wrenches.shape[0])
    return total


def mixed_grasps(seed: int, count: int) -> gk.Grasp:
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(count, 4, 3))
    points /= np.linalg.norm(points, axis=-1, keepdims=True)
    normals = -points + 0.3 * rng.normal(size=points.shape)
    models = [
        gk.HardFinger(0.6),
        gk.SoftFinger(0.4, 0.05),
        gk.EllipticSoftFinger(0.5, 0.08),
        gk.Frictionless(),
    ]
    return gk.Grasp.from_normals(points, normals, models)


# -- linearised cones: a polytope, so the answer is qhull's ------------------------------------


@pytest.mark.parametrize("norm", ["L1", "Linf"])
def test_linearised_epsilon_equals_qhull_on_random_grasps(norm) -> None:
    count = 120 if norm == "L1" else 40  # an L∞ hull of 625 points takes qhull ~0.1 s
    grasps = random_sphere_grasps(seed=3, count=count, contacts=4, model=gk.HardFinger(0.5))
    edges = 8 if norm == "L1" else 4
    values = q.epsilon(grasps, norm, edges=edges, torque_scale=1.0)
    closure = gk.force_closure(grasps, "linear", edges).is_closure
    for i in range(count):
        if norm == "L1":
            points = grasps[i].primitive_wrenches(edges, 1.0).T
        else:
            points = minkowski_points(grasps[i], edges, 1.0)
        expected = qhull_epsilon(points) if closure[i] else 0.0
        assert values[i] == pytest.approx(expected, abs=1e-10)
    assert 0.15 * count < np.sum(values > 0) < 0.9 * count


def test_mixed_models_and_the_hull_oracle_agree() -> None:
    grasps = mixed_grasps(seed=1, count=60)
    for norm in ("L1", "Linf"):
        support = q.epsilon(grasps, norm, edges=4, return_details=True)
        hull = q.epsilon(grasps, norm, edges=4, return_details=True, method="hull")
        np.testing.assert_allclose(support.value, hull.value, atol=1e-10)
        assert np.all(support.status == hull.status)
        closed = support.value > 0
        assert closed.sum() > 5
        # The weakest direction is the nearest facet's normal: the same facet as qhull's.
        np.testing.assert_allclose(
            support.weakest_wrench[closed], hull.weakest_wrench[closed], atol=1e-6
        )


def test_symmetric_grasps_with_coplanar_wrenches_match_qhull() -> None:
    """Degenerate inputs: many primitive wrenches on one facet plane."""
    cases = [
        gk.Grasp.from_normals(equator(3), -equator(3), gk.HardFinger(0.5)),
        gk.Grasp.from_normals(equator(4), -equator(4), gk.HardFinger(0.3)),
        gk.Grasp.from_normals(equator(6), -equator(6), gk.SoftFinger(0.4, 0.1)),
    ]
    cube = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1.0]])
    cases.append(gk.Grasp.from_normals(cube, -cube, gk.HardFinger(0.4)))
    for grasp in cases:
        for edges in (4, 8):
            expected = qhull_epsilon(grasp.primitive_wrenches(edges, 1.0).T)
            assert q.epsilon(grasp, edges=edges, torque_scale=1.0) == pytest.approx(
                expected, abs=1e-10
            )


def test_planar_grasps_exact_and_linear_cones_are_the_same_polytope() -> None:
    rng = np.random.default_rng(4)
    points = rng.normal(size=(40, 3, 2))
    points /= np.linalg.norm(points, axis=-1, keepdims=True)
    normals = -points + 0.3 * rng.normal(size=points.shape)
    grasps = gk.Grasp.from_normals(points, normals, gk.HardFinger(0.4))
    linear = q.epsilon(grasps, torque_scale=1.0)
    exact = q.epsilon(grasps, cone="exact", torque_scale=1.0, return_details=True)
    for i in range(40):
        expected = qhull_epsilon(grasps[i].primitive_wrenches(8, 1.0).T) if linear[i] else 0.0
        assert linear[i] == pytest.approx(expected, abs=1e-10)
    np.testing.assert_allclose(exact.value, linear, atol=1e-9)
    assert np.sum(linear > 0) > 5


# -- exact cones: a certified bracket ---------------------------------------------------------


def test_exact_bracket_lies_between_inscribed_and_circumscribed_pyramids() -> None:
    """Inscribed pyramids give W_in ⊂ W, circumscribed ones (μ / cos(π/k)) W ⊂ W_out."""
    edges, mu = 64, 0.5
    grasps = random_sphere_grasps(seed=7, count=60, contacts=4, model=gk.HardFinger(mu))
    wider = gk.Grasp(grasps.positions, grasps.rotations, gk.HardFinger(mu / np.cos(np.pi / edges)))
    exact = q.epsilon(grasps, cone="exact", torque_scale=1.0, return_details=True)
    inner = q.epsilon(grasps, edges=edges, torque_scale=1.0)
    outer = q.epsilon(wider, edges=edges, torque_scale=1.0)
    closed = exact.value > 0
    assert closed.sum() > 20
    assert np.all(inner <= exact.lower + 1e-12)
    assert np.all(exact.lower <= exact.upper)
    assert np.all(exact.upper <= outer + 1e-12)
    width = exact.upper - exact.lower
    assert np.all(width[closed] <= 1e-6 * np.maximum(1.0, exact.value[closed]))
    # The pyramids are within a factor 1/cos(π/64) of each other: so is the bracket.
    assert np.all(outer[closed] - inner[closed] < 0.01)


def test_linearised_epsilon_converges_to_the_exact_one_from_below() -> None:
    grasps = random_sphere_grasps(seed=2, count=40, contacts=4, model=gk.HardFinger(0.6))
    exact = q.epsilon(grasps, cone="exact", torque_scale=1.0, return_details=True)
    closed = exact.value > 0
    gaps = []
    previous = np.zeros(40)
    for edges in (8, 16, 64):
        linear = q.epsilon(grasps, edges=edges, torque_scale=1.0)
        assert np.all(linear <= exact.lower + 1e-12)  # inscribed cones: from below
        assert np.all(linear >= previous - 1e-12)  # 8 ⊂ 16 ⊂ 64 edges (each doubles, or more)
        previous = linear
        gaps.append(np.max(exact.lower[closed] - linear[closed]))
    # The pyramids' friction shortfall 1 − cos(π/k) falls 64-fold from 8 to 64 edges; the gap
    # follows it (within a factor 2).
    shortfall = (1 - np.cos(np.pi / 64)) / (1 - np.cos(np.pi / 8))
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 2 * shortfall * gaps[0]


def test_soft_finger_bracket_against_its_pyramids() -> None:
    edges, mu, gamma = 64, 0.4, 0.05
    grasps = random_sphere_grasps(seed=5, count=30, contacts=4, model=gk.SoftFinger(mu, gamma))
    wider = gk.Grasp(
        grasps.positions, grasps.rotations, gk.SoftFinger(mu / np.cos(np.pi / edges), gamma)
    )
    exact = q.epsilon(grasps, cone="exact", torque_scale=1.0, return_details=True)
    inner = q.epsilon(grasps, edges=edges, torque_scale=1.0)
    outer = q.epsilon(wider, edges=edges, torque_scale=1.0)
    assert np.sum(exact.value > 0) > 5
    assert np.all(inner <= exact.lower + 1e-12) and np.all(exact.upper <= outer + 1e-12)


def test_exact_linf_and_elliptic_brackets_close_to_tol() -> None:
    grasps = mixed_grasps(seed=3, count=40)
    for norm in ("L1", "Linf"):
        for tol in (1e-4, 1e-7):
            result = q.epsilon(grasps, norm, cone="exact", tol=tol, return_details=True)
            closed = result.value > 0
            assert closed.sum() > 5
            width = result.upper - result.lower
            assert np.all(width[closed] <= tol * np.maximum(1.0, result.value[closed]))
            inner = q.epsilon(grasps, norm, edges=16)  # inscribed cones
            assert np.all(inner <= result.upper + 1e-12)


def test_the_bracket_is_certified_by_the_support_function() -> None:
    """upper = h(u) at the returned direction; h(u) ≥ lower for every unit u (ε is the min)."""
    grasps = random_sphere_grasps(seed=9, count=20, contacts=4, model=gk.HardFinger(0.5))
    result = q.epsilon(grasps, cone="exact", torque_scale=1.0, return_details=True)
    support = support_module.wrench_support(grasps, "L1", "exact", 8, np.ones(20))
    values, _ = support(result.weakest_wrench)
    closed = result.value > 0
    assert np.all(values[closed] >= result.lower[closed] - 1e-12)
    assert np.all(values[closed] <= result.lower[closed] * (1 + 1e-6) + 1e-6)
    rng = np.random.default_rng(0)
    for _ in range(20):
        directions = rng.normal(size=(20, 6))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        values, points = support(directions)
        assert np.all(values[closed] >= result.lower[closed] - 1e-12)
        np.testing.assert_allclose(np.sum(points * directions, axis=1), values, atol=1e-12)


def test_three_fingers_at_120_degrees_have_a_finite_exact_bracket() -> None:
    points = equator(3)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    exact = q.epsilon(grasp, cone="exact", return_details=True)
    assert exact.status == gk.ClosureStatus.CLOSURE
    assert q.epsilon(grasp, edges=64) <= exact.lower <= exact.upper
    assert exact.upper - exact.lower <= 1e-6


# -- support functions of the models ------------------------------------------------------------


MODELS = [
    (gk.HardFinger(0.5), False),
    (gk.HardFinger(0.7), True),
    (gk.SoftFinger(0.4, 0.02), False),
    (gk.EllipticSoftFinger(0.6, 0.03), False),
    (gk.Frictionless(), False),
    (gk.SoftFinger(0.0, 0.02), False),
]


@settings(max_examples=60, deadline=None)
@given(
    st.sampled_from(range(len(MODELS))),
    st.lists(st.floats(-5, 5), min_size=4, max_size=4),
)
@example(2, [0.0, 0.0, 0.0, 9.6299751039278e-160])  # ‖γ y₄‖ once underflowed when squared
def test_model_support_is_attained_in_the_slice_and_beats_every_generator(index, values) -> None:
    model, planar = MODELS[index]
    y = np.array(values[: model.size(planar)])
    value, force = model.support(y, planar)
    assert value == pytest.approx(y @ force, abs=1e-12)
    assert force[model.normal_index(planar)] == pytest.approx(1.0)
    rows = model.cone_rows(planar)
    assert rows.margin(force) >= -1e-12 and rows.forced_residual(force) <= 1e-12
    generators = model.generators(512, planar)
    best = np.max(y @ generators)
    assert value >= best - 1e-12  # the generators lie in the slice
    assert value - best <= 1e-4 * (1 + np.abs(y).sum())  # and come close to its boundary


# -- many contacts, L∞ -----------------------------------------------------------------------


def test_twenty_contacts_linf_needs_no_minkowski_points(monkeypatch) -> None:
    def never_build(*args, **kwargs):
        raise AssertionError("Minkowski points were built")

    monkeypatch.setattr("graspkit.statics._quality_hull.linf_points", never_build)
    grasp = random_sphere_grasps(seed=11, count=3, contacts=20, model=gk.HardFinger(0.5))
    linf = q.epsilon(grasp, "Linf", edges=16, return_details=True)
    l1 = q.epsilon(grasp, "L1", edges=16)
    assert np.all(linf.value > l1) and np.all(l1 > 0)  # the L1 space lies inside the L∞ one
    support = support_module.wrench_support(grasp, "Linf", "linear", 16, linf.torque_scale)
    values, _ = support(linf.weakest_wrench)
    np.testing.assert_allclose(values, linf.value, rtol=1e-10)


# -- never a guess --------------------------------------------------------------------------------


def test_a_bracket_that_does_not_close_is_nan_with_the_bracket_kept(monkeypatch) -> None:
    monkeypatch.setattr(support_module, "MAX_POINTS", 2)
    grasp = gk.Grasp.from_normals(equator(3), -equator(3), gk.HardFinger(0.5))
    result = q.epsilon(grasp, cone="exact", return_details=True)
    assert np.isnan(result.value) and result.status == gk.ClosureStatus.INCONCLUSIVE
    assert 0 < result.lower < result.upper
    notes = q.summary(grasp).notes
    assert "did not close" in notes["epsilon_exact"]


def test_a_failed_iteration_falls_back_to_the_hull_or_is_nan(monkeypatch) -> None:
    def failing(first, last, *args):
        lower, upper, _normal, _iterations, outcome = args[-5:]
        lower[first:last] = upper[first:last] = np.nan
        outcome[first:last] = support_module.FAILED

    monkeypatch.setattr(support_module, "expand_range", failing)
    grasps = random_sphere_grasps(seed=3, count=30, contacts=4, model=gk.HardFinger(0.5))
    linear = q.epsilon(grasps, return_details=True)
    hull = q.epsilon(grasps, return_details=True, method="hull")
    np.testing.assert_allclose(linear.value, hull.value, atol=1e-12)
    exact = q.epsilon(grasps, cone="exact", return_details=True)
    closed = gk.force_closure(grasps).is_closure
    assert np.all(np.isnan(exact.value[closed])) and np.all(exact.value[~closed] == 0.0)
    assert np.all(exact.status[closed] == gk.ClosureStatus.INCONCLUSIVE)


def test_not_closure_is_exactly_zero_with_a_zero_bracket() -> None:
    points = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))  # rank 5
    for cone in ("linear", "exact"):
        result = q.epsilon(grasp, cone=cone, return_details=True)
        assert result.value == result.lower == result.upper == 0.0


def test_batches_equal_single_grasps() -> None:
    grasps = mixed_grasps(seed=8, count=12)
    batch = q.epsilon(grasps)
    singles = [q.epsilon(grasps[i]) for i in range(12)]
    np.testing.assert_allclose(batch, singles, rtol=1e-12, atol=1e-15)
    # Exact cones: a single grasp may start from another certificate; both brackets hold ε.
    batch = q.epsilon(grasps, cone="exact", return_details=True)
    for i in range(12):
        single = q.epsilon(grasps[i], cone="exact", return_details=True)
        assert single.lower <= batch.upper[i] + 1e-12 and batch.lower[i] <= single.upper + 1e-12


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"cone": "round"}, "cone"),
        ({"tol": 0.0}, "tol"),
        ({"tol": 2.0}, "tol"),
        ({"cone": "exact", "method": "hull"}, "method='hull' needs cone='linear'"),
        ({"method": "qhull"}, "method"),
        ({"max_points": 10}, "max_points applies to method='hull'"),
    ],
)
def test_bad_arguments_are_refused_by_name(kwargs, message) -> None:
    grasp = gk.Grasp.from_normals(equator(3), -equator(3), gk.HardFinger(0.5))
    with pytest.raises(gk.InputError, match=message):
        q.epsilon(grasp, **kwargs)


# -- pictures: slices of the wrench space ---------------------------------------------------------


def slice_by_qhull(points: np.ndarray, keep: slice) -> np.ndarray:
    """Vertices of the slice {x : (x, 0) ∈ conv(points)} from qhull's facets (halfspaces)."""
    from scipy.spatial import HalfspaceIntersection

    equations = ConvexHull(points).equations
    halfspaces = np.column_stack([equations[:, :-1][:, keep], equations[:, -1]])
    return HalfspaceIntersection(halfspaces, np.zeros(3)).intersections


@pytest.mark.parametrize("norm", ["L1", "Linf"])
def test_slice_support_matches_the_slice_of_qhulls_hull(norm) -> None:
    points = equator(3)
    grasp = gk.Grasp.from_normals(points, -points + [0, 0, 0.2], gk.HardFinger(0.5))
    edges, keep = 4, slice(0, 3)
    if norm == "L1":
        spanning = grasp.primitive_wrenches(edges, 1.0).T
    else:
        spanning = minkowski_points(grasp, edges, 1.0)
    corners = slice_by_qhull(spanning, keep)
    rng = np.random.default_rng(1)
    directions = rng.normal(size=(40, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    values, maximisers = support_module.slice_support(
        grasp, norm, edges=edges, torque_scale=1.0, keep=keep, directions=directions
    )
    np.testing.assert_allclose(values, np.max(directions @ corners.T, axis=1), atol=1e-9)
    np.testing.assert_allclose(np.sum(maximisers * directions, axis=1), values, atol=1e-12)


def test_the_linf_picture_draws_the_slice_around_its_epsilon_ball() -> None:
    from graspkit import viz

    points = equator(4)
    grasp = gk.Grasp.from_normals(points, -points + [0, 0, 0.3], gk.HardFinger(0.5))
    figure = viz.wrench_space(grasp, norm="Linf")
    slice_mesh, ball = figure.panels[0].items[:2]
    epsilon = q.epsilon(grasp, "Linf")
    assert f"{epsilon:.3g}" in ball.label
    np.testing.assert_allclose(np.linalg.norm(ball.vertices, axis=1), epsilon, rtol=1e-12)
    # The ball lies inside the slice: every facet of the drawn hull is at least ε away.
    equations = ConvexHull(slice_mesh.vertices).equations
    assert np.all(-equations[:, -1] >= epsilon - 1e-9)
    with pytest.raises(gk.InputError, match="norm"):
        viz.wrench_space(grasp, norm="L2")
