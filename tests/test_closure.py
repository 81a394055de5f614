"""Force closure: textbook grasps, certificates, and properties on random grasps."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

import graspkit as gk

from .conftest import (
    equator,
    random_sphere_grasps,
    rigidly_moved,
    sphere_grasps,
    sphere_points,
    with_friction_scaled,
)

CUBE_SEVEN = np.array(
    [
        [-0.4, 0.4, 1.0],
        [-1.0, -0.4, -0.8],
        [1.0, 0.0, -0.8],
        [0.4, -1.0, -0.8],
        [0.0, 0.8, -1.0],
        [0.8, 1.0, 0.0],
        [-0.8, -0.8, -1.0],
    ]
)


def cube_normals(points: np.ndarray) -> np.ndarray:
    """Inward normals of the faces of [-1, 1]^3 the points lie on."""
    normals = np.zeros_like(points)
    axis = np.argmax(np.abs(points), axis=-1)
    normals[np.arange(len(points)), axis] = -np.sign(points[np.arange(len(points)), axis])
    return normals


def origin_strictly_inside_hull(points: np.ndarray) -> bool:
    """Independent closure test for linearised cones: qhull's facets around the origin."""
    try:
        hull = ConvexHull(points)
    except QhullError:
        return False  # flat point set: no interior at all
    return bool(np.all(hull.equations[:, -1] < -1e-9))


@pytest.mark.parametrize("mu", [0.1, 0.5, 1.0, 3.0])
@pytest.mark.parametrize("cone", ["exact", "linear"])
def test_two_antipodal_hard_fingers_are_not_force_closure(mu: float, cone: str) -> None:
    points = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    result = gk.force_closure(gk.Grasp.from_normals(points, -points, gk.HardFinger(mu)), cone=cone)
    assert result.status == gk.ClosureStatus.NOT_CLOSURE
    assert result.rank == 5
    assert result.margin > 0  # squeezing is possible: only the rank test rejects the grasp
    assert result.internal_force is not None
    # The unresisted wrench is the moment about the contact line.
    np.testing.assert_allclose(np.abs(result.separating_wrench), [0, 0, 0, 1, 0, 0], atol=1e-9)
    assert result.verify()


def test_two_antipodal_soft_fingers_are_force_closure() -> None:
    points = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    grasp = gk.Grasp.from_normals(points, -points, gk.SoftFinger(0.5, 0.1))
    for cone in ("exact", "linear"):
        result = gk.force_closure(grasp, cone=cone)
        assert result.is_closure and result.rank == 6 and result.verify()
        assert result.separating_wrench is None


def test_three_hard_fingers_at_120_degrees() -> None:
    """Closure with margin μ/3 exactly: d ≤ μ x_n,i for all i and min x_n,i ≤ 1/3, attained."""
    points = equator(3)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    result = gk.force_closure(grasp)
    assert result.is_closure and result.verify()
    assert result.margin == pytest.approx(0.5 / 3, rel=1e-7)
    np.testing.assert_allclose(result.internal_force[2::3], 1 / 3, atol=1e-7)
    linear = gk.force_closure(grasp, cone="linear", edges=8)
    assert linear.is_closure and linear.verify()
    assert linear.margin == pytest.approx(1 / 24, rel=1e-7)  # uniform weights over 24 edges


@given(st.integers(1, 12), st.integers(0, 2**32 - 1))
def test_frictionless_contacts_on_a_sphere_are_never_force_closure(count: int, seed: int) -> None:
    points = sphere_points(np.random.default_rng(seed), (count,))
    result = gk.force_closure(gk.Grasp.from_normals(points, -points, gk.Frictionless()))
    assert result.status == gk.ClosureStatus.NOT_CLOSURE
    assert result.rank <= 3
    assert result.verify()


def test_seven_frictionless_contacts_hold_a_cube_and_no_six_of_them_do() -> None:
    grasp = gk.Grasp.from_normals(CUBE_SEVEN, cube_normals(CUBE_SEVEN), gk.Frictionless())
    result = gk.force_closure(grasp)
    assert result.is_closure and result.verify()
    assert origin_strictly_inside_hull(grasp.G.T)
    for subset in itertools.combinations(range(7), 6):
        points = CUBE_SEVEN[list(subset)]
        six = gk.force_closure(
            gk.Grasp.from_normals(points, cube_normals(points), gk.Frictionless())
        )
        assert six.status == gk.ClosureStatus.NOT_CLOSURE and six.verify()


def test_zero_friction_behaves_as_frictionless() -> None:
    """μ = 0 cones have empty interior in ℝ³; closure uses their relative interior."""
    grasp = gk.Grasp.from_normals(CUBE_SEVEN, cube_normals(CUBE_SEVEN), gk.HardFinger(0.0))
    result = gk.force_closure(grasp)
    assert result.is_closure and result.verify()
    reference = gk.force_closure(
        gk.Grasp.from_normals(CUBE_SEVEN, cube_normals(CUBE_SEVEN), gk.Frictionless())
    )
    assert result.margin == pytest.approx(reference.margin, rel=1e-6)


@given(st.integers(0, 2**32 - 1))
def test_three_planar_frictionless_contacts_are_never_force_closure(seed: int) -> None:
    rng = np.random.default_rng(seed)
    points = rng.uniform(-1, 1, (3, 2))
    normals = rng.normal(size=(3, 2))
    result = gk.force_closure(gk.Grasp.from_normals(points, normals, gk.Frictionless()))
    assert result.status == gk.ClosureStatus.NOT_CLOSURE and result.verify()


def test_four_planar_frictionless_contacts_on_a_square_pinwheel() -> None:
    points = np.array([[1.0, 0.5], [-1.0, -0.5], [0.5, 1.0], [-0.5, -1.0]])
    normals = np.array([[-1.0, 0], [1.0, 0], [0, -1.0], [0, 1.0]])
    result = gk.force_closure(gk.Grasp.from_normals(points, normals, gk.Frictionless()))
    assert result.is_closure and result.verify()
    assert result.margin == pytest.approx(0.25, rel=1e-7)  # the four wrenches sum to zero
    # Moving one contact to the axis of symmetry breaks the pinwheel.
    points[0] = [1.0, -0.5]
    broken = gk.force_closure(gk.Grasp.from_normals(points, normals, gk.Frictionless()))
    assert broken.status == gk.ClosureStatus.NOT_CLOSURE and broken.verify()


def test_planar_antipodal_hard_fingers_are_force_closure() -> None:
    points = np.array([[1.0, 0.0], [-1.0, 0.0]])
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.3))
    result = gk.force_closure(grasp)
    assert result.is_closure and result.rank == 3 and result.verify()
    assert result.margin == pytest.approx(0.15, rel=1e-7)


def test_a_single_contact_has_an_infeasible_closure_program() -> None:
    grasp = gk.Grasp.from_normals([[1.0, 0, 0]], [[-1.0, 0, 0]], gk.HardFinger(0.5))
    result = gk.force_closure(grasp)
    assert result.status == gk.ClosureStatus.NOT_CLOSURE
    assert result.margin == -np.inf or result.rank < 6
    assert result.verify()


@pytest.mark.parametrize("cone", ["exact", "linear"])
def test_batched_results_match_single_grasps(cone: str) -> None:
    grasps = random_sphere_grasps(seed=4, count=12, contacts=4, model=gk.HardFinger(0.5))
    batch = gk.force_closure(grasps, cone=cone)
    assert batch.is_closure.shape == (12,) and batch.verify().shape == (12,)
    assert batch.internal_force.shape == (12, 12) and batch.separating_wrench.shape == (12, 6)
    assert 0 < batch.is_closure.sum() < 12
    for i in range(12):
        single = gk.force_closure(grasps[i], cone=cone)
        assert single.status == batch.status[i]
        assert single.margin == pytest.approx(batch.margin[i], abs=1e-8)
    assert np.all(batch.verify())


def test_linearised_closure_agrees_with_qhull() -> None:
    grasps = random_sphere_grasps(seed=5, count=40, contacts=4, model=gk.HardFinger(0.5))
    result = gk.force_closure(grasps, cone="linear", edges=8)
    wrenches = grasps.primitive_wrenches(edges=8)
    expected = [origin_strictly_inside_hull(w.T) for w in wrenches]
    np.testing.assert_array_equal(result.is_closure, expected)


@given(sphere_grasps(), st.sampled_from(["exact", "linear"]))
def test_every_certificate_verifies(grasp: gk.Grasp, cone: str) -> None:
    result = gk.force_closure(grasp, cone=cone)
    assume(result.status != gk.ClosureStatus.INCONCLUSIVE)
    assert result.verify()


@given(sphere_grasps(), st.integers(0, 2**32 - 1))
def test_answers_are_invariant_under_a_rigid_motion(grasp: gk.Grasp, seed: int) -> None:
    moved, _ = rigidly_moved(grasp, np.random.default_rng(seed))
    before, after = gk.force_closure(grasp), gk.force_closure(moved)
    assume(abs(before.margin) > 1e-5)
    assert before.status == after.status
    assert before.rank == after.rank
    assert after.margin == pytest.approx(before.margin, rel=1e-5, abs=1e-7)
    assert after.verify()


@given(sphere_grasps(min_contacts=3), st.sampled_from([4, 8, 64]))
def test_linearised_closure_implies_exact_closure(grasp: gk.Grasp, edges: int) -> None:
    linear = gk.force_closure(grasp, cone="linear", edges=edges)
    assume(linear.status != gk.ClosureStatus.INCONCLUSIVE)
    if linear.is_closure:
        assert gk.force_closure(grasp).is_closure


@given(sphere_grasps(min_contacts=3), st.integers(0, 2**32 - 1))
def test_exact_and_linearised_agree_at_64_edges_away_from_the_boundary(
    grasp: gk.Grasp, seed: int
) -> None:
    """The k-edge pyramid contains the cone of friction μ cos(π/k) and lies inside μ's.

    Hence exact closure at μ cos(π/k) ⇒ linear closure ⇒ exact closure at μ; the answers can
    differ only when the critical friction lies in (μ cos(π/64), μ], the boundary region.
    """
    assume(not any(isinstance(m, gk.EllipticSoftFinger) for m in grasp.models))
    linear = gk.force_closure(grasp, cone="linear", edges=64)
    inner = gk.force_closure(with_friction_scaled(grasp, np.cos(np.pi / 64)))
    outer = gk.force_closure(grasp)
    assume(gk.ClosureStatus.INCONCLUSIVE not in (linear.status, inner.status, outer.status))
    if inner.is_closure:
        assert linear.is_closure
    if not outer.is_closure:
        assert not linear.is_closure
    if inner.is_closure == outer.is_closure:  # away from the boundary: they agree
        assert linear.is_closure == outer.is_closure


def test_tampered_certificates_do_not_verify() -> None:
    points = equator(3)
    closure = gk.force_closure(gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5)))
    pushed = closure.internal_force.copy()
    pushed[0] += 1.0  # a large tangential force on contact 0: outside its cone, not internal
    assert not dataclasses.replace(closure, internal_force=pushed).verify()
    assert not dataclasses.replace(closure, internal_force=-closure.internal_force).verify()

    antipodal = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    rank_short = gk.force_closure(
        gk.Grasp.from_normals(antipodal, -antipodal, gk.SoftFinger(0.5, 0.0))
    )
    assert rank_short.status == gk.ClosureStatus.NOT_CLOSURE and rank_short.verify()
    wrong = np.array([1.0, 0, 0, 0, 0, 0])
    assert not dataclasses.replace(rank_short, separating_wrench=wrong).verify()

    # Contacts at 0°, 60°, 120°: the force directions span an arc of 173° < 180° (μ = 0.5), so
    # no internal force exists although rank G = 6; the dual vector separates, its negative not.
    angles = np.radians([0.0, 60.0, 120.0])
    arc = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], -1)
    one_sided = gk.force_closure(gk.Grasp.from_normals(arc, -arc, gk.HardFinger(0.5)))
    assert one_sided.rank == 6 and one_sided.margin < 0
    assert one_sided.status == gk.ClosureStatus.NOT_CLOSURE and one_sided.verify()
    flipped = -one_sided.separating_wrench
    assert not dataclasses.replace(one_sided, separating_wrench=flipped).verify()


def test_a_claimed_closure_of_a_rank_deficient_grasp_does_not_verify() -> None:
    antipodal = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    result = gk.force_closure(gk.Grasp.from_normals(antipodal, -antipodal, gk.HardFinger(0.5)))
    forged = dataclasses.replace(result, status=gk.ClosureStatus.CLOSURE)
    assert not forged.verify()  # the internal force is genuine, the rank is not 6


def test_inconclusive_results_do_not_verify() -> None:
    points = equator(3)
    result = gk.force_closure(gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5)))
    assert not dataclasses.replace(result, status=gk.ClosureStatus.INCONCLUSIVE).verify()


def test_bad_arguments_raise_value_error() -> None:
    points = equator(3)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    with pytest.raises(ValueError, match="cone"):
        gk.force_closure(grasp, cone="pyramid")
    with pytest.raises(ValueError, match="edges"):
        gk.force_closure(grasp, cone="linear", edges=2)


@given(sphere_grasps(min_contacts=2, max_contacts=5))
def test_the_pyramid_filter_decides_as_the_conic_path(grasp: gk.Grasp) -> None:
    """``margin="bound"`` (docs/conventions.md §6): same answer, a verified certificate."""
    optimal = gk.force_closure(grasp)
    bound = gk.force_closure(grasp, margin="bound")
    assume(optimal.status != gk.ClosureStatus.INCONCLUSIVE)
    assert bound.status == optimal.status and bound.rank == optimal.rank
    assert bound.verify()
    if bound.is_closure:
        assert 0.0 < bound.margin <= optimal.margin + 1e-9
