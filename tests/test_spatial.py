"""Quaternions of :mod:`graspkit.geometry.spatial` against SciPy's and MuJoCo's own conversions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspkit.errors import InputError
from graspkit.geometry.spatial import (
    point_jacobian,
    quaternion_from_rotation,
    rotation_about,
    rotation_from_quaternion,
    unit_quaternion,
)


def scalar_last(q: np.ndarray) -> np.ndarray:
    """``(w, x, y, z)`` → SciPy's ``(x, y, z, w)``."""
    return np.roll(q, -1, axis=-1)


def random_quaternions(count: int, seed: int = 0) -> np.ndarray:
    q = np.random.default_rng(seed).normal(size=(count, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def half_turns() -> np.ndarray:
    """Rotations by π (and near it) about each axis and a diagonal: w ≈ 0, so Shepperd's method
    must take x, y or z from the diagonal."""
    axes = [np.eye(3)[i] for i in range(3)] + [np.ones(3) / np.sqrt(3)]
    return np.stack([rotation_about(a, t) for a in axes for t in (np.pi, np.pi - 1e-3)])


def test_rotation_from_quaternion_is_scipys():
    q = random_quaternions(200)
    expected = Rotation.from_quat(scalar_last(q)).as_matrix()
    np.testing.assert_allclose(rotation_from_quaternion(q), expected, atol=1e-14)


def test_rotation_from_quaternion_is_mujocos():
    mujoco = pytest.importorskip("mujoco")
    for q in random_quaternions(50, seed=1):
        expected = np.zeros(9)
        mujoco.mju_quat2Mat(expected, q)
        np.testing.assert_allclose(rotation_from_quaternion(q), expected.reshape(3, 3), atol=1e-14)


def test_quaternion_from_rotation_is_scipys_with_w_nonnegative():
    rotations = np.concatenate([Rotation.random(200, random_state=2).as_matrix(), half_turns()])
    expected = np.roll(Rotation.from_matrix(rotations).as_quat(), 1, axis=-1)  # (w, x, y, z)
    expected *= np.where(expected[:, :1] < 0, -1.0, 1.0)
    found = quaternion_from_rotation(rotations)
    assert np.all(found[:, 0] >= 0)
    # At w = 0 exactly, q and −q both have w ≥ 0: compare up to that sign there.
    sign = np.where(np.sum(found * expected, axis=1, keepdims=True) < 0, -1.0, 1.0)
    np.testing.assert_allclose(found, sign * expected, atol=1e-12)
    np.testing.assert_allclose(rotation_from_quaternion(found), rotations, atol=1e-12)


def test_each_case_of_shepperds_method_round_trips():
    """The largest of 4w², 4x², 4y², 4z² picks the case: one quaternion dominated by each."""
    for k in range(4):
        q = np.full(4, 0.1)
        q[k] = 1.0
        q = unit_quaternion(q)
        assert np.argmax(np.abs(q)) == k
        np.testing.assert_allclose(quaternion_from_rotation(rotation_from_quaternion(q)), q)


def test_conversions_keep_batch_axes():
    q = random_quaternions(12, seed=3).reshape(3, 4, 4)
    rotations = rotation_from_quaternion(q)
    assert rotations.shape == (3, 4, 3, 3)
    back = quaternion_from_rotation(rotations)
    assert back.shape == (3, 4, 4)
    np.testing.assert_allclose(back, q * np.where(q[..., :1] < 0, -1.0, 1.0), atol=1e-12)
    assert quaternion_from_rotation(np.eye(3)).tolist() == [1.0, 0.0, 0.0, 0.0]


def test_unit_quaternion_normalises_and_refuses_zero_naming_the_argument():
    np.testing.assert_allclose(unit_quaternion([2.0, 0.0, 0.0, 0.0]), [1.0, 0.0, 0.0, 0.0])
    batch = unit_quaternion([[0.0, 3.0, 4.0, 0.0], [1.0, 1.0, 1.0, 1.0]])
    np.testing.assert_allclose(batch, [[0.0, 0.6, 0.8, 0.0], [0.5, 0.5, 0.5, 0.5]])
    with pytest.raises(InputError, match=r"--palm-pose: the quaternion .* must not be zero"):
        unit_quaternion([0.0, 0.0, 0.0, 0.0], "--palm-pose")
    with pytest.raises(InputError, match=r"q must have shape \(\.\.\., 4\)"):
        unit_quaternion([1.0, 0.0, 0.0], "q")
    with pytest.raises(InputError, match="q must be finite"):
        unit_quaternion([np.nan, 0.0, 0.0, 1.0], "q")


def test_point_jacobian_moves_a_point_fixed_to_a_fingertip_as_finite_differences_do():
    from graspkit.kinematics.hand import models

    three = models.load("three_finger")
    theta = np.linspace(-0.2, 0.9, three.num_joints)
    local = np.array([0.004, -0.003, 0.01])  # a point fixed in each fingertip frame
    poses, jacobians = three.kinematics(theta)
    points = poses[:, :3, :3] @ local + poses[:, :3, 3]
    analytic = point_jacobian(jacobians, points)  # every finger at once
    step = 1e-6
    for joint in range(three.num_joints):
        moved = [three.fingertip_poses(theta + sign * step * np.eye(three.num_joints)[joint])
                 for sign in (1.0, -1.0)]  # fmt: skip
        ends = [p[:, :3, :3] @ local + p[:, :3, 3] for p in moved]
        np.testing.assert_allclose(
            analytic[:, :, joint], (ends[0] - ends[1]) / (2 * step), atol=1e-8
        )
    # One body's Jacobian and one point give the single answer.
    np.testing.assert_allclose(point_jacobian(jacobians[1], points[1]), analytic[1], atol=0)
