"""min_friction: the least shared friction coefficient for exact-cone force closure.

Expected values come from closed forms (antipodal angles, the margin of a symmetric grasp) or
from a plain bisection on force_closure written here, never from min_friction itself.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import graspkit as gk
from graspkit.errors import InputError
from graspkit.statics.closure import ClosureStatus, force_closure
from graspkit.statics.contact import EllipticSoftFinger, Frictionless, HardFinger, SoftFinger
from graspkit.statics.friction import FrictionResult, infinite_friction_grasp, min_friction
from graspkit.statics.grasp import Grasp
from graspkit.tolerances import MARGIN_TOL

CLOSED_FORM_ATOL = 1e-6
"""The value is the least μ with a *proven* margin d* > MARGIN_TOL: about 2e-7 above tan α."""

GRID = (0.2, 0.4, 0.6, 0.8, 1.0, 1.2)
"""GraspNet-1Billion's friction coefficients."""


def three_on_equator(model):
    angles = np.deg2rad([0.0, 120.0, 240.0])
    points = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], axis=-1)
    return Grasp.from_normals(points, -points, model)


def pair(alpha1, alpha2, model, tilt=0.0, planar=False):
    """Contacts at (∓1, 0, 0); inward normals at angles α₁, α₂ to the line joining them.

    ``tilt`` turns the second normal about the line, out of the plane of the first one.
    """
    n1 = np.array([np.cos(alpha1), np.sin(alpha1), 0.0])
    n2 = np.array([-np.cos(alpha2), np.sin(alpha2) * np.cos(tilt), np.sin(alpha2) * np.sin(tilt)])
    points = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    normals = np.stack([n1, n2])
    if planar:
        return Grasp.from_normals(points[:, :2], normals[:, :2], model)
    return Grasp.from_normals(points, normals, model)


def with_mu(grasp, models):
    return Grasp(grasp.positions, grasp.rotations, models, grasp.center)


def plain_bisection(grasp, models_at, high=4.0, tol=1e-7):
    """Least μ at which force_closure proves closure, by bisection on [0, high]; None if above."""
    if not force_closure(with_mu(grasp, models_at(high))).is_closure:
        return None
    low = 0.0
    while high - low > tol:
        middle = 0.5 * (low + high)
        if force_closure(with_mu(grasp, models_at(middle))).is_closure:
            high = middle
        else:
            low = middle
    return high


def test_three_hard_fingers_close_for_every_positive_mu() -> None:
    grasp = three_on_equator(HardFinger(0.5))
    # μ = 0: three frictionless contacts in a plane, rank 2, proven not closure.
    assert force_closure(three_on_equator(HardFinger(0.0))).status == ClosureStatus.NOT_CLOSURE
    result = min_friction(grasp, tol=1e-9, return_details=True)
    assert isinstance(result, FrictionResult)
    # Equal normal forces 1/3 with no tangential force: d* = μ/3, proven once d* > MARGIN_TOL.
    assert 0.0 < result.value <= 3.0 * MARGIN_TOL * (1.0 + 1e-2) + 1e-9
    assert result.value == result.upper
    assert result.lower >= 0.0
    assert result.lower_certificate.status == ClosureStatus.NOT_CLOSURE
    assert result.upper_certificate.status == ClosureStatus.CLOSURE
    assert result.lower_certificate.verify() and result.upper_certificate.verify()
    assert isinstance(min_friction(grasp), float)


PAIRS = [(0.2, 0.5), (0.7, 0.1), (0.3, -0.4), (0.0, 0.6)]


@pytest.mark.parametrize(("alpha1", "alpha2"), PAIRS)
@pytest.mark.parametrize("model", [SoftFinger(0.5, 0.05), EllipticSoftFinger(0.5, 0.05)])
def test_two_soft_fingers_in_a_plane_need_tan_of_the_larger_angle(alpha1, alpha2, model) -> None:
    expected = np.tan(max(abs(alpha1), abs(alpha2)))
    result = min_friction(pair(alpha1, alpha2, model), return_details=True)
    assert result.value == pytest.approx(expected, abs=CLOSED_FORM_ATOL)
    assert result.lower <= result.upper == result.value
    assert result.upper_certificate.verify() and result.lower_certificate.verify()
    # The bracket is as narrow as the proofs allow: far below the closed-form tolerance.
    assert result.upper - result.lower < 0.1 * CLOSED_FORM_ATOL


@pytest.mark.parametrize(("alpha1", "alpha2"), PAIRS)
def test_two_hard_fingers_in_the_plane_need_tan_of_the_larger_angle(alpha1, alpha2) -> None:
    expected = np.tan(max(abs(alpha1), abs(alpha2)))
    value = min_friction(pair(alpha1, alpha2, HardFinger(0.3), planar=True))
    assert value == pytest.approx(expected, abs=CLOSED_FORM_ATOL)


def test_torsion_lowers_the_answer_out_of_the_plane() -> None:
    alpha1, alpha2 = 0.4, 0.5
    in_plane = np.tan(alpha2)
    turned = min_friction(pair(alpha1, alpha2, SoftFinger(0.5, 0.5), tilt=np.pi / 2))
    assert 0.0 < turned < in_plane - 1e-2
    # Independent check: force_closure itself closes just above, not well below.
    models = SoftFinger(turned * (1 + 1e-4), 0.5)
    assert force_closure(pair(alpha1, alpha2, models, tilt=np.pi / 2)).is_closure
    below = SoftFinger(turned * (1 - 1e-3), 0.5)
    assert force_closure(pair(alpha1, alpha2, below, tilt=np.pi / 2)).status == (
        ClosureStatus.NOT_CLOSURE
    )


def random_grasps(count, contacts, seed):
    """Points on the unit sphere, inward normals tilted at random by up to about 40°."""
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(count, contacts, 3))
    points /= np.linalg.norm(points, axis=-1, keepdims=True)
    normals = -points + 0.6 * rng.uniform(-1.0, 1.0, size=points.shape)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    return points, normals


@pytest.mark.parametrize(
    ("contacts", "kinds"),
    [
        (3, (HardFinger, HardFinger, HardFinger)),
        (4, (HardFinger, SoftFinger, Frictionless, HardFinger)),
    ],
)
def test_agrees_with_a_plain_bisection_and_batches(contacts, kinds) -> None:
    points, normals = random_grasps(8, contacts, seed=contacts)

    def models_at(mu):
        return [
            Frictionless()
            if kind is Frictionless
            else kind(mu, 0.2)
            if kind is SoftFinger
            else kind(mu)
            for kind in kinds
        ]

    batch = Grasp.from_normals(points, normals, models_at(0.5))
    values = min_friction(batch, tol=1e-8)
    assert values.shape == (8,)
    found = 0
    for index in range(8):
        single = batch[index]
        assert min_friction(single, tol=1e-8) == values[index]
        reference = plain_bisection(single, models_at)
        if reference is None:
            assert values[index] > 4.0
        else:
            found += 1
            assert values[index] == pytest.approx(reference, abs=2e-7)
    assert found >= 2


def test_batch_shape_is_kept() -> None:
    points, normals = random_grasps(6, 4, seed=7)
    grasp = Grasp.from_normals(
        points.reshape(2, 3, 4, 3), normals.reshape(2, 3, 4, 3), HardFinger(1.0)
    )
    result = min_friction(grasp, tol=1e-6, return_details=True)
    flat = min_friction(Grasp.from_normals(points, normals, HardFinger(1.0)), tol=1e-6)
    assert result.value.shape == result.lower.shape == result.upper_certificate.shape == (2, 3)
    np.testing.assert_array_equal(result.value.reshape(-1), flat)


def test_two_hard_fingers_in_space_are_never_closure() -> None:
    grasp = pair(0.0, 0.0, HardFinger(1.0))
    result = min_friction(grasp, return_details=True)
    assert result.value == result.lower == result.upper == np.inf
    certificate = result.lower_certificate
    assert certificate.status == ClosureStatus.NOT_CLOSURE and certificate.rank == 5
    assert certificate.verify()
    assert result.upper_certificate is None
    # Independently: a huge μ is still not closure (rank 5, no torque about the line).
    assert not force_closure(pair(0.0, 0.0, HardFinger(1e6))).is_closure


def test_infinite_friction_grasp_frees_the_tangential_forces() -> None:
    grasp = pair(0.3, 0.2, SoftFinger(0.1, 0.05))
    infinite, groups = infinite_friction_grasp(grasp)
    assert infinite.num_contacts == 2 + 2 * 4
    assert groups.shape == (2, 5)
    # Friction 0.1 fails the antipodal test (tan 0.3 > 0.1); unbounded friction passes it.
    assert not force_closure(grasp).is_closure
    assert force_closure(infinite).is_closure


def test_grasps_closed_without_friction_need_none() -> None:
    # Seven contacts on the faces of [-1, 1]^3 that hold the cube frictionless.
    points = np.array(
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
    axis = np.argmax(np.abs(points), axis=-1)
    normals = np.zeros_like(points)
    normals[np.arange(7), axis] = -np.sign(points[np.arange(7), axis])
    assert force_closure(Grasp.from_normals(points, normals, Frictionless())).is_closure
    for model in (Frictionless(), HardFinger(0.5)):
        result = min_friction(Grasp.from_normals(points, normals, model), return_details=True)
        assert result.value == result.upper == 0.0 and np.isnan(result.lower)
        assert result.upper_certificate.verify() and result.lower_certificate is None


@pytest.mark.parametrize(("undecided", "call"), [("infinite", 1), ("zero", 2)])
def test_inconclusive_bracket_ends_give_nan(monkeypatch, undecided, call) -> None:
    """The decision on the infinite-friction grasp, or at μ = 0, is inconclusive: NaN."""
    import graspkit.statics.friction as friction

    calls = []

    def inconclusive(grasp, cone="exact"):
        result = force_closure(grasp, cone=cone)
        calls.append(grasp)
        if len(calls) == call:
            status = np.full(grasp.batch_shape, ClosureStatus.INCONCLUSIVE, dtype=object)
            return replace(result, status=status)
        return result

    monkeypatch.setattr(friction, "force_closure", inconclusive)
    result = min_friction(pair(0.2, 0.3, SoftFinger(0.5, 0.05)), return_details=True)
    assert np.isnan(result.value) and np.isnan(result.upper) and np.isnan(result.lower)
    assert result.lower_certificate is None and result.upper_certificate is None
    assert len(calls) == call


@pytest.mark.parametrize("tol", [0.0, -1e-3, np.nan])
def test_tol_must_be_positive(tol) -> None:
    with pytest.raises(InputError, match="tol"):
        min_friction(three_on_equator(HardFinger(0.5)), tol=tol)


def graspnet_score(values):
    """Least grid μ that is at least ``values``: None where none is."""
    return next((mu for mu in GRID if mu >= values), None)


@pytest.mark.parametrize(("alpha1", "alpha2"), [(0.1, 0.15), (0.3, 0.5), (0.7, 0.2), (0.1, 0.9)])
def test_graspnet_score_from_the_soft_finger_pair(alpha1, alpha2) -> None:
    grasp = pair(alpha1, alpha2, SoftFinger(0.5, 0.01))
    # Nguyen's antipodal test, from the geometry: each normal within arctan μ of the line.
    line = grasp.positions[1] - grasp.positions[0]
    line /= np.linalg.norm(line)
    angles = np.arccos([grasp.normals[0] @ line, -(grasp.normals[1] @ line)])
    antipodal = next((mu for mu in GRID if np.all(angles <= np.arctan(mu))), None)
    assert graspnet_score(min_friction(grasp, tol=1e-6)) == antipodal


def test_result_repr_is_short() -> None:
    single = min_friction(three_on_equator(HardFinger(0.5)), tol=1e-6, return_details=True)
    assert repr(single).startswith("FrictionResult(min mu")
    points, normals = random_grasps(3, 3, seed=1)
    batch = min_friction(
        Grasp.from_normals(points, normals, HardFinger(1.0)), tol=1e-6, return_details=True
    )
    assert "batch shape (3,)" in repr(batch)


def test_public_path() -> None:
    assert gk.quality.min_friction is min_friction
