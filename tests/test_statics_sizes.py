"""Sizes are counted exactly and too-large L∞ wrench spaces are refused quickly, with reasons."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import graspkit as gk
from graspkit.statics.quality import LINF_POINT_LIMIT
from graspkit.statics.wrench_space import linf_point_count, linf_points

from .conftest import equator, random_sphere_grasps

q = gk.quality


def twenty_contacts() -> gk.Grasp:
    return random_sphere_grasps(seed=1, count=1, contacts=20, model=gk.HardFinger(0.5))[0]


def test_the_point_count_is_exact_beyond_int64() -> None:
    # Brute force on small cases: every choice of one point of each {0} ∪ W_i.
    for sizes in ([1], [3, 2], [4, 1, 2], [2, 2, 2, 2]):
        expected = len(list(itertools.product(*[range(n + 1) for n in sizes])))
        assert linf_point_count(sizes) == expected
        wrenches = np.random.default_rng(0).normal(size=(3, sum(sizes)))
        groups = np.repeat(np.arange(len(sizes)), sizes)
        assert linf_points(wrenches, groups).shape == (expected, 3)
    count = linf_point_count([8] * 20)
    assert count == 9**20 == 12_157_665_459_056_928_801
    assert count > np.iinfo(np.int64).max  # np.prod would have wrapped around
    assert isinstance(count, int)


def never_build(*args, **kwargs):
    raise AssertionError("the Minkowski points of a too-large wrench space were built")


@pytest.mark.parametrize(
    "index", [lambda g, norm: q.epsilon(g, norm, method="hull"), q.volume], ids=["hull", "volume"]
)
def test_a_too_large_linf_wrench_space_is_refused_quickly(index, monkeypatch) -> None:
    grasp = twenty_contacts()
    monkeypatch.setattr("graspkit.statics._quality_hull.linf_points", never_build)
    with pytest.raises(gk.InputError) as info:
        index(grasp, norm="Linf")
    message = str(info.value)
    assert "12,157,665,459,056,928,801" in message  # the count
    assert f"{LINF_POINT_LIMIT:,}" in message  # the limit
    assert "fewer contacts or cone edges" in message and "norm='L1'" in message
    assert "max_points" in message


def test_max_points_moves_the_limit_both_ways() -> None:
    points = equator(3)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))  # 5³ = 125 points
    with pytest.raises(gk.InputError, match="125 Minkowski points"):
        q.epsilon(grasp, "Linf", edges=4, method="hull", max_points=124)
    hull = q.epsilon(grasp, "Linf", edges=4, method="hull", max_points=125)
    assert hull == pytest.approx(q.epsilon(grasp, "Linf", edges=4), abs=1e-12)
    with pytest.raises(gk.InputError, match="max_points applies to method='hull'"):
        q.epsilon(grasp, "Linf", edges=4, max_points=125)
    with pytest.raises(gk.InputError, match="max_points"):
        q.volume(grasp, "Linf", edges=4, max_points=0)


def test_summary_of_twenty_contacts_returns_quickly_with_notes(monkeypatch) -> None:
    grasp = twenty_contacts()
    monkeypatch.setattr("graspkit.statics._quality_hull.linf_points", never_build)
    result = q.summary(grasp, external_wrench=[0, 0, -1.0, 0, 0, 0], task_wrenches=np.eye(6))
    # L∞ ε comes from the support function: no Minkowski points, and a value.
    assert result.epsilon_linf == pytest.approx(
        q.epsilon(grasp, "Linf", torque_scale=result.torque_scale), rel=1e-12
    )
    assert result.epsilon_linf > result.epsilon_l1 > 0
    assert np.isnan(result.volume_linf)
    assert set(result.notes) == {"volume_linf"}
    for reason in result.notes.values():
        assert "12,157,665,459,056,928,801" in reason and "fewer contacts" in reason
        assert "\n" not in reason
    assert result.linf_points == 9**20
    # Everything else is computed and agrees with the single indices.
    assert result.epsilon_l1 == pytest.approx(q.epsilon(grasp, torque_scale=result.torque_scale))
    assert result.epsilon_l1 > 0 and result.volume_l1 > 0 and result.isotropy > 0
    assert np.isfinite(result.resistance) and result.task_epsilon > 0


def test_summary_without_problems_has_no_notes() -> None:
    grasp = random_sphere_grasps(seed=5, count=1, contacts=3, model=gk.HardFinger(0.8))[0]
    result = q.summary(grasp, edges=4)
    assert result.notes == {}
    assert result.linf_points == 5**3
    assert result.epsilon_linf == q.epsilon(grasp, "Linf", edges=4)
    assert result.epsilon_exact == q.epsilon(grasp, cone="exact", edges=4)
