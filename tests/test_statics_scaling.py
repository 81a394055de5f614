"""The torque scale and the size of loads: one helper, refused where results would be noise.

Independent references: the largest centre-to-contact distance by a Python loop, G scaled row by
row by hand, NumPy's SVD of that, and the closed-form forces of three fingers holding a weight
(Σ x_n = mg/μ, max x_n = mg/(3μ)) at 1 N and at 10¹² N.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import graspkit as gk
from graspkit.statics._torque_scale import default_torque_scale, torque_scales
from graspkit.tolerances import LOAD_LIMIT, TORQUE_SCALE_RATIO_LIMIT

from .conftest import equator, random_sphere_grasps

q = gk.quality
STATICS = Path(gk.__file__).parent / "statics"


def three_fingers(radius: float = 1.0) -> gk.Grasp:
    points = equator(3, radius)
    return gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))


def by_hand(grasp: gk.Grasp, scale: float) -> np.ndarray:
    """G with each torque row divided by λ, one row at a time."""
    out = np.array(grasp.G, dtype=float)
    rows = [2] if grasp.planar else [3, 4, 5]
    for row in rows:
        out[..., row, :] = out[..., row, :] / scale
    return out


def test_the_default_torque_scale_is_the_largest_centre_to_contact_distance() -> None:
    grasps = random_sphere_grasps(seed=2, count=7, contacts=4, model=gk.HardFinger(0.5))
    centres = np.random.default_rng(0).normal(size=(7, 3)) * 0.2
    grasps = gk.Grasp(grasps.positions, grasps.rotations, grasps.models, centres)
    expected = [
        max(math.dist(p, c) for p in positions)
        for positions, c in zip(grasps.positions, centres, strict=True)
    ]
    np.testing.assert_allclose(default_torque_scale(grasps), expected, rtol=1e-14)
    details = q.epsilon(grasps, return_details=True)
    np.testing.assert_allclose(details.torque_scale, expected, rtol=1e-14)
    # Every contact at the centre: the scale falls back to 1.
    at_centre = gk.Grasp.from_normals([[0.0, 0, 0]], [[0, 0, 1.0]], gk.HardFinger(0.5))
    assert default_torque_scale(at_centre) == 1.0


def test_every_caller_scales_torques_the_same_way() -> None:
    grasp = random_sphere_grasps(seed=3, count=1, contacts=4, model=gk.SoftFinger(0.5, 0.05))[0]
    scale = 0.37
    expected = by_hand(grasp, scale)
    np.testing.assert_allclose(grasp.scaled_G(scale), expected, rtol=1e-15)
    np.testing.assert_allclose(
        grasp.primitive_wrenches(6, scale), expected @ grasp.generator_matrix(6), rtol=1e-14
    )
    values = np.linalg.svd(expected, compute_uv=False)
    assert q.min_singular(grasp, scale) == pytest.approx(values[-1], rel=1e-12)
    assert q.isotropy(grasp, scale) == pytest.approx(values[-1] / values[0], rel=1e-12)
    default = float(default_torque_scale(grasp))
    np.testing.assert_allclose(grasp.scaled_G(None), by_hand(grasp, default), rtol=1e-15)


def test_no_statics_module_divides_torque_rows_by_itself() -> None:
    """Only the helper touches the torque rows of a wrench matrix."""
    pattern = re.compile(r"torque_rows\s*,?\s*:?\]\s*/=|\[\.\.\., *\w*\.?torque_rows")
    offenders = [
        path.name
        for path in STATICS.glob("*.py")
        if path.name != "_torque_scale.py" and pattern.search(path.read_text(encoding="utf-8"))
    ]
    assert offenders == []


@pytest.mark.parametrize("bad", [1e-300, 5e-324, 1e300, 1e-7, 1e7])
def test_a_torque_scale_that_would_drown_forces_or_torques_is_refused(bad: float) -> None:
    grasp = three_fingers()
    calls = [
        lambda: q.epsilon(grasp, torque_scale=bad),
        lambda: q.epsilon(grasp, "Linf", edges=4, torque_scale=bad),
        lambda: q.volume(grasp, torque_scale=bad),
        lambda: q.task_epsilon(grasp, np.eye(6), torque_scale=bad),
        lambda: q.min_singular(grasp, bad),
        lambda: q.isotropy(grasp, bad),
        lambda: q.ellipsoid_volume(grasp, bad),
        lambda: q.summary(grasp, torque_scale=bad),
        lambda: grasp.scaled_G(bad),
    ]
    for call in calls:
        with pytest.raises(gk.InputError, match=r"torque_scale = .*times (smaller|larger)"):
            call()


def test_the_ratio_limit_is_relative_to_each_grasp_of_a_batch() -> None:
    small, large = three_fingers(1e-3), three_fingers(1e3)
    batch = gk.Grasp(
        np.stack([small.positions, large.positions]),
        np.stack([small.rotations, large.rotations]),
        gk.HardFinger(0.5),
    )
    assert torque_scales(batch, 1.0).tolist() == [1.0, 1.0]  # both within 1e6 of 1 m
    with pytest.raises(gk.InputError, match="torque_scale"):
        torque_scales(batch, 1e-4)  # 1e7 times smaller than the large grasp


def test_torque_scales_just_inside_the_limit_give_consistent_finite_indices() -> None:
    grasp = three_fingers()
    for scale in (TORQUE_SCALE_RATIO_LIMIT / 2, 2 / TORQUE_SCALE_RATIO_LIMIT):
        values = np.linalg.svd(by_hand(grasp, scale), compute_uv=False)
        assert q.min_singular(grasp, scale) == pytest.approx(values[-1], rel=1e-9)
        assert q.ellipsoid_volume(grasp, scale) == pytest.approx(np.prod(values), rel=1e-9)
        eps = q.epsilon(grasp, torque_scale=scale)
        assert np.isfinite(eps) and eps > 0


# -- loads ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("size", [1.0, 1e6, 1e12])
def test_huge_loads_give_the_closed_form_forces(size: float) -> None:
    grasp = three_fingers()
    weight = np.array([0, 0, 2.0 * size, 0, 0, 0])
    total = gk.contact_forces(grasp, weight, "min_normal_sum")
    assert total.feasible and total.verify()
    assert total.value == pytest.approx(2.0 * size / 0.5, rel=1e-7)
    peak = gk.contact_forces(grasp, weight, "min_max_normal")
    assert peak.feasible and peak.verify()
    np.testing.assert_allclose(peak.normal_forces, 2.0 * size / 1.5, rtol=1e-6)
    norm = gk.contact_forces(grasp, weight, "min_norm")
    assert norm.feasible and norm.verify()
    # Each finger: friction 2/3·size upwards, normal force as small as the cone allows.
    per_finger = (2.0 * size / 3) ** 2 * (1 + 1 / 0.5**2)
    assert norm.value == pytest.approx(3 * per_finger, rel=1e-6)
    assert q.resistance(grasp, -weight) == pytest.approx(2.0 * size / 0.5, rel=1e-7)


def test_huge_loads_and_bounds_keep_their_certificates() -> None:
    grasp = three_fingers()
    # max x_n ≥ mg/(3μ) = 4/3·10¹² > 10¹²: infeasible under the bound, with a checked proof.
    bounded = gk.contact_forces(grasp, [0, 0, 2e12, 0, 0, 0], "max_margin", max_normal=1e12)
    assert bounded.status == gk.ForceStatus.INFEASIBLE and bounded.verify()
    roomy = gk.contact_forces(grasp, [0, 0, 2e12, 0, 0, 0], "max_margin", max_normal=2e12)
    assert roomy.feasible and roomy.verify()
    assert np.max(roomy.normal_forces) <= 2e12 * (1 + 1e-7)
    pull = np.array([1e12, 0, 0, 0, 0, 0])  # sideways with two antipodal fingers along z: no
    antipodal = gk.Grasp.from_normals(
        [[0, 0, 1.0], [0, 0, -1.0]], [[0, 0, -1.0], [0, 0, 1.0]], gk.HardFinger(0.5)
    )
    assert gk.contact_forces(antipodal, pull).feasible  # friction carries it
    twist = np.array([0, 0, 0, 0, 0, 1e12])
    stuck = gk.contact_forces(antipodal, twist)
    assert stuck.status == gk.ForceStatus.INFEASIBLE and stuck.verify()


def test_loads_whose_checks_would_overflow_are_refused() -> None:
    grasp = three_fingers()
    with pytest.raises(gk.InputError, match=r"wrench: .*beyond 1e\+150"):
        gk.contact_forces(grasp, [0, 0, 1e200, 0, 0, 0], "min_normal_sum")
    with pytest.raises(gk.InputError, match="wrench"):
        q.resistance(grasp, [0, 0, -1e300, 0, 0, 0])
    with pytest.raises(gk.InputError, match="max_normal"):
        gk.contact_forces(grasp, [0, 0, 1.0, 0, 0, 0], "max_margin", max_normal=1e200)
    # Torques count after division by the grasp's size: a 1 µm grasp scales 1e145 N·m up.
    tiny = three_fingers(1e-6)
    with pytest.raises(gk.InputError, match="wrench"):
        gk.contact_forces(tiny, [0, 0, 0, 0, 0, 1e145])
    limit = LOAD_LIMIT / 10
    assert gk.contact_forces(grasp, [0, 0, limit, 0, 0, 0], "min_normal_sum").verify()
