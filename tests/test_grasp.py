"""The Grasp and its grasp map G against direct constructions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import graspkit as gk

from .conftest import random_rotation, sphere_grasps


def test_frictionless_column_is_normal_and_moment() -> None:
    """CONVENTIONS.md: a frictionless column is [n; p × n]."""
    rng = np.random.default_rng(0)
    points = rng.normal(size=(4, 3))
    normals = rng.normal(size=(4, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    grasp = gk.Grasp.from_normals(points, normals, gk.Frictionless())
    expected = np.vstack([normals.T, np.cross(points, normals).T])
    np.testing.assert_allclose(grasp.G, expected, atol=1e-14)


def test_hard_and_soft_blocks_match_the_adjoint() -> None:
    rng = np.random.default_rng(1)
    point = rng.normal(size=3)
    frame = random_rotation(rng)
    grasp = gk.Grasp([point], [frame], gk.SoftFinger(0.5, 0.1))
    force_part = grasp.G[:, :3]
    # Columns: force along each frame axis applied at the point: [R e_j; p × R e_j].
    for j in range(3):
        np.testing.assert_allclose(force_part[:3, j], frame[:, j], atol=1e-14)
        np.testing.assert_allclose(force_part[3:, j], np.cross(point, frame[:, j]), atol=1e-14)
    # Torsion column: a pure moment about the normal.
    np.testing.assert_allclose(grasp.G[:, 3], np.r_[0, 0, 0, frame[:, 2]], atol=1e-14)


def test_center_moves_the_torque_reference() -> None:
    points = np.array([[1.0, 2.0, 3.0]])
    normal = np.array([[0.0, 0.0, 1.0]])
    center = np.array([0.5, -1.0, 0.0])
    a = gk.Grasp.from_normals(points, normal, gk.Frictionless(), center=center)
    b = gk.Grasp.from_normals(points - center, normal, gk.Frictionless())
    np.testing.assert_allclose(a.G, b.G)
    np.testing.assert_allclose(a.center, center)


def test_planar_grasp_map() -> None:
    """Planar columns: force R e_j and torque p_x f_y − p_y f_x."""
    points = np.array([[1.0, 0.5], [-2.0, 0.25]])
    normals = np.array([[-1.0, 0.0], [0.6, 0.8]])
    grasp = gk.Grasp.from_normals(points, normals, gk.HardFinger(0.4))
    assert grasp.G.shape == (3, 4)
    for i in range(2):
        for j in range(2):
            f = grasp.rotations[i][:, j]
            column = grasp.G[:, 2 * i + j]
            np.testing.assert_allclose(column[:2], f)
            assert column[2] == pytest.approx(points[i, 0] * f[1] - points[i, 1] * f[0])
    np.testing.assert_allclose(grasp.normals, normals / np.linalg.norm(normals, axis=1)[:, None])


@given(sphere_grasps())
def test_from_normals_gives_right_handed_frames_with_the_normal_last(grasp: gk.Grasp) -> None:
    frames = grasp.rotations
    np.testing.assert_allclose(
        frames.swapaxes(-1, -2) @ frames, np.broadcast_to(np.eye(3), frames.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(frames), 1.0, atol=1e-12)
    np.testing.assert_allclose(grasp.normals, frames[..., :, 2])


@given(sphere_grasps(), st.integers(0, 2**32 - 1))
def test_tangent_choice_only_rotates_the_forces(grasp: gk.Grasp, seed: int) -> None:
    """Turning each frame about its normal changes G by x ↦ R x: G' (Rᵀ x) = G x."""
    rng = np.random.default_rng(seed)
    angles = rng.uniform(-np.pi, np.pi, grasp.num_contacts)
    c, s = np.cos(angles), np.sin(angles)
    spin = np.zeros((grasp.num_contacts, 3, 3))
    spin[:, 0, 0], spin[:, 0, 1], spin[:, 1, 0], spin[:, 1, 1], spin[:, 2, 2] = c, -s, s, c, 1
    turned = gk.Grasp(grasp.positions, grasp.rotations @ spin, grasp.models)
    x = rng.normal(size=grasp.offsets[-1])
    x_turned = x.copy()
    for i, (a, b) in enumerate(zip(grasp.offsets[:-1], grasp.offsets[1:], strict=True)):
        if b - a >= 3:
            x_turned[a : a + 2] = spin[i, :2, :2].T @ x[a : a + 2]
    np.testing.assert_allclose(turned.G @ x_turned, grasp.G @ x, atol=1e-12)


def test_primitive_wrenches_are_G_times_generators_with_torque_scale() -> None:
    grasp = gk.Grasp.from_normals(
        [[1.0, 0, 0], [0, 1.0, 0]],
        [[-1.0, 0, 0], [0, -1.0, 0]],
        [gk.HardFinger(0.5), gk.SoftFinger(0.3, 0.01)],
    )
    wrenches = grasp.primitive_wrenches(edges=6, torque_scale=2.0)
    assert wrenches.shape == (6, 6 + 12)
    expected = grasp.G @ grasp.generator_matrix(6)
    expected[3:] /= 2.0
    np.testing.assert_allclose(wrenches, expected)
    first = grasp.rotations[0] @ np.array([0.5, 0.0, 1.0])
    np.testing.assert_allclose(wrenches[:3, 0], first)


def test_batches_broadcast_and_index() -> None:
    rng = np.random.default_rng(3)
    points = rng.normal(size=(5, 3, 3))
    normals = -points
    grasp = gk.Grasp.from_normals(points, normals, gk.HardFinger(0.5))
    assert grasp.batch_shape == (5,)
    assert grasp.G.shape == (5, 6, 9)
    single = grasp[2]
    assert single.batch_shape == ()
    np.testing.assert_allclose(single.G, grasp.G[2])
    assert grasp[1:3].G.shape == (2, 6, 9)
    centered = gk.Grasp.from_normals(
        points[0], normals[0], gk.HardFinger(0.5), center=rng.normal(size=(4, 3))
    )
    assert centered.batch_shape == (4,)


def test_stack_makes_one_batch_of_single_grasps() -> None:
    rng = np.random.default_rng(4)
    points = rng.normal(size=(4, 3, 3))
    models = [gk.HardFinger(0.5), gk.SoftFinger(0.4, 0.01), gk.HardFinger(0.3)]
    singles = [gk.Grasp.from_normals(p, -p, models, center=rng.normal(size=3)) for p in points]
    stacked = gk.Grasp.stack(singles)
    assert stacked.batch_shape == (4,) and stacked.models == singles[0].models
    for i, single in enumerate(singles):
        np.testing.assert_array_equal(stacked[i].G, single.G)
        np.testing.assert_array_equal(stacked.center[i], single.center)
    assert gk.Grasp.stack([stacked[:2], stacked[2:]]).batch_shape == (2, 2)
    with pytest.raises(gk.InputError, match="same contact models"):
        gk.Grasp.stack([singles[0], singles[1].with_models(gk.HardFinger(0.5))])
    with pytest.raises(gk.InputError, match="one batch shape"):
        gk.Grasp.stack([singles[0], stacked[:2]])
    with pytest.raises(gk.InputError, match="at least one grasp"):
        gk.Grasp.stack([])


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"positions": [[np.nan, 0, 0]]}, "positions"),
        ({"positions": [[np.inf, 0, 0]]}, "positions"),
        ({"normals": [[0.0, 0.0, 0.0]]}, "normals"),
        ({"normals": [[1.0, 0.0]]}, "normals"),
        ({"positions": [[1.0, 0, 0], [0, 1.0, 0]]}, "normals"),
        ({"models": [gk.HardFinger(0.5)] * 2}, "models"),
        ({"models": "hard"}, "models"),
        ({"center": [0.0, 0.0]}, "center"),
        ({"positions": [[1.0, 0, 0, 0]]}, "positions"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(kwargs: dict, name: str) -> None:
    arguments = {
        "positions": [[1.0, 0, 0]],
        "normals": [[-1.0, 0, 0]],
        "models": gk.HardFinger(0.5),
    }
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=name):
        gk.Grasp.from_normals(**arguments)


def test_non_orthonormal_or_left_handed_rotations_raise() -> None:
    with pytest.raises(ValueError, match="rotations"):
        gk.Grasp([[1.0, 0, 0]], [np.diag([1.0, 1.0, 2.0])], gk.HardFinger(0.5))
    with pytest.raises(ValueError, match="rotations"):
        gk.Grasp([[1.0, 0, 0]], [np.diag([1.0, 1.0, -1.0])], gk.HardFinger(0.5))


def test_planar_soft_finger_is_rejected() -> None:
    with pytest.raises(ValueError, match="planar"):
        gk.Grasp.from_normals([[1.0, 0]], [[-1.0, 0]], gk.SoftFinger(0.5, 0.1))


def test_bad_torque_scale_raises() -> None:
    grasp = gk.Grasp.from_normals([[1.0, 0, 0]], [[-1.0, 0, 0]], gk.HardFinger(0.5))
    for bad in (0.0, -1.0, np.nan, "x"):
        with pytest.raises(ValueError, match="torque_scale"):
            grasp.primitive_wrenches(torque_scale=bad)
