"""DexGraspBench's grasp files: written by graspkit, read back, and refused when wrong."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import graspkit as gk
from graspkit import hand, objects, sim
from graspkit.errors import InputError
from graspkit.geometry import spatial
from graspkit.sim.benchmark_files import file_joints
from tests.test_hand_real import SHADOW_REACH


def staged(h, obj, seed: int = 0) -> sim.BenchmarkGrasp:
    """A grasp of ``h`` below ``obj``: a palm pose and three postures inside the limits."""
    rng = np.random.default_rng(seed)
    lower, upper = h.joint_limits[:, 0], h.joint_limits[:, 1]
    lower, upper = (
        np.where(np.isfinite(lower), lower, -1.0),
        np.where(np.isfinite(upper), upper, 1.0),
    )
    theta = lower + (upper - lower) * rng.uniform(0.3, 0.7, size=len(lower))
    palm = np.eye(4)
    turn = rng.normal(size=4)
    palm[:3, :3] = spatial.rotation_from_quaternion(turn / np.linalg.norm(turn))
    palm[:3, 3] = [0.01, -0.02, -0.07]
    back = palm.copy()
    back[:3, 3] -= 0.01 * palm[:3, 2]
    return sim.BenchmarkGrasp(
        hand=h, obj=obj, palm_pose=palm, pregrasp_palm_pose=back,
        pregrasp=lower + 0.9 * (theta - lower), grasp=theta, squeeze=lower + 1.1 * (theta - lower),
        obj_pose=np.r_[0.1, 0.2, 0.3, np.cos(0.3), 0.0, np.sin(0.3), 0.0],
    )  # fmt: skip


def hands() -> list:
    found = [hand.models.load("three_finger")]
    if SHADOW_REACH is not None:
        found.append(hand.load(SHADOW_REACH))
    return found


@pytest.mark.parametrize("h", hands(), ids=lambda h: h.source.name)
def test_read_write_read_gives_the_same_arrays(h, tmp_path: Path) -> None:
    grasps = [staged(h, objects.Box([0.05, 0.04, 0.06]), seed) for seed in range(3)]
    files = sim.write_dexgraspbench(grasps, tmp_path / "out")
    first = sim.read_dexgraspbench(tmp_path / "out", h)
    assert [g.file for g in first] == sorted(files)
    sim.write_dexgraspbench(first, tmp_path / "again")
    second = sim.read_dexgraspbench(tmp_path / "again", h)
    for original, one, two in zip(grasps, first, second, strict=True):
        for stage in sim.benchmark_files.STAGES:
            np.testing.assert_allclose(one.qpos(stage), original.qpos(stage), atol=1e-12)
            np.testing.assert_array_equal(two.qpos(stage), one.qpos(stage))
            np.testing.assert_allclose(getattr(one, stage), getattr(original, stage), atol=1e-12)
        np.testing.assert_allclose(one.palm_pose, original.palm_pose, atol=1e-12)
        np.testing.assert_allclose(one.pregrasp_palm_pose, original.pregrasp_palm_pose, atol=1e-12)
    # qpos: the root's 7 values, then every hinge and slide joint of the hand file.
    document = np.load(files[0], allow_pickle=True).item()
    assert document["grasp_qpos"].shape == (7 + len(file_joints(h)),)
    assert set(document) == {
        "obj_path",
        "obj_scale",
        "obj_pose",
        *(f"{s}_qpos" for s in sim.benchmark_files.STAGES),
    }


def test_the_object_folder_follows_the_benchmarks_layout(tmp_path: Path) -> None:
    h = hand.models.load("three_finger")
    sim.write_dexgraspbench([staged(h, objects.Sphere(0.03))], tmp_path)
    folder = tmp_path / "objects" / "object000"
    assert (folder / "mesh" / "simplified.obj").is_file()
    assert list((folder / "urdf" / "meshes").glob("convex_piece_*.obj"))
    read = sim.read_dexgraspbench(tmp_path, h)[0]
    assert read.obj.volume == pytest.approx(4 / 3 * np.pi * 0.03**3, rel=0.01)


def test_a_relative_object_path_is_found_above_the_file_or_under_objects_root(
    tmp_path: Path,
) -> None:
    h = hand.models.load("three_finger")
    [file] = sim.write_dexgraspbench([staged(h, objects.Sphere(0.03))], tmp_path / "set")
    document = np.load(file, allow_pickle=True).item()
    document["obj_path"] = "objects/object000"
    np.save(file, document, allow_pickle=True)
    assert sim.read_dexgraspbench(file, h)[0].obj_path == "objects/object000"  # found above
    moved = tmp_path / "elsewhere"
    shutil.move(tmp_path / "set" / "objects", moved / "objects")
    with pytest.raises(InputError, match="obj_path: no folder 'objects/object000' above the file"):
        sim.read_dexgraspbench(file, h)
    assert sim.read_dexgraspbench(file, h, objects_root=moved)[0].obj is not None


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("grasp_qpos", np.zeros(5), r"grasp_qpos: expected \(16,\) finite numbers"),
        ("obj_scale", -1.0, "obj_scale: must be positive"),
        ("obj_path", 3, "obj_path: expected the object folder's path"),
        ("pregrasp_qpos", None, "pregrasp_qpos: missing"),
        ("obj_pose", np.zeros(7), r"\.npy: obj_pose: the quaternion .* must not be zero"),
        (
            "grasp_qpos",
            np.zeros(16),
            r"\.npy: grasp_qpos: root: the quaternion .* must not be zero",
        ),
    ],
)
def test_a_malformed_file_is_named_with_its_key(tmp_path: Path, key, value, message) -> None:
    h = hand.models.load("three_finger")
    [file] = sim.write_dexgraspbench([staged(h, objects.Sphere(0.03))], tmp_path)
    document = np.load(file, allow_pickle=True).item()
    if value is None:
        del document[key]
    else:
        document[key] = value
    np.save(file, document, allow_pickle=True)
    with pytest.raises(InputError, match=message):
        sim.read_dexgraspbench(file, h)


def test_a_file_that_would_build_other_objects_is_refused(tmp_path: Path) -> None:
    # A pickle may name any callable; the reader builds arrays and plain values only.
    file = tmp_path / "evil.npy"
    np.save(file, {"obj_path": Path("/")}, allow_pickle=True)
    with pytest.raises(InputError, match="refusing to build pathlib"):
        sim.read_dexgraspbench(file, hand.models.load("three_finger"))


def test_a_scene_hand_grasp_is_staged_with_the_bodex_squeeze(tmp_path: Path) -> None:
    from graspkit import scene, synthesis
    from graspkit.kinematics.handgrasp import HandGrasp

    h = hand.models.load("three_finger")
    ball = objects.Sphere(0.03)
    s = scene.Scene(h, ball)
    palm = synthesis.default_palm_pose(ball)
    closed = s.close(h.neutral_theta(), palm)
    grasp = HandGrasp.from_scene(s, closed.theta, palm, gk.HardFinger(0.5))
    staged_grasp = sim.BenchmarkGrasp.from_hand_grasp(grasp)
    np.testing.assert_array_equal(staged_grasp.grasp, grasp.theta)
    assert not np.allclose(staged_grasp.pregrasp, grasp.theta)  # the fingers open
    expected = np.clip(2 * grasp.theta - staged_grasp.pregrasp, *h.joint_limits.T)
    np.testing.assert_allclose(staged_grasp.squeeze, expected)  # BODex: 2 grasp - pregrasp
    [file] = sim.write_dexgraspbench([staged_grasp], tmp_path)
    back = sim.read_dexgraspbench(file, h)[0]
    np.testing.assert_allclose(back.palm_pose, palm, atol=1e-12)
    np.testing.assert_allclose(back.squeeze, staged_grasp.squeeze, atol=1e-12)
