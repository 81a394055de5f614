"""DexGraspBench's world: the mocap base, pre-grasp refusals, world-axis pushes, the tabletop."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
import pytest
import trimesh

import graspkit as gk
from graspkit import hand, objects, scene, sim
from graspkit.geometry import spatial
from graspkit.sim import hand_world, replay, worlds
from graspkit.sim.benchmark_files import file_joints
from tests.test_hand_real import SHADOW_BLOCK

BALL = objects.Sphere(0.03)


def one_push(force: float, axis: int = 0) -> sim.DexGraspBench:
    """A protocol with one push of ``force`` newtons along world axis ``axis`` (positive)."""
    unit = [0.0] * 6
    unit[axis] = force / (10.0 * 0.1)
    return sim.DexGraspBench(disturbances=(tuple(unit),))


def test_a_scene_grasp_and_its_benchmark_record_get_the_same_answer(power_grasp, tmp_path):
    record = sim.BenchmarkGrasp.from_hand_grasp(power_grasp)
    direct = sim.evaluate(power_grasp)
    staged = sim.evaluate(record)
    np.testing.assert_array_equal(direct.displacement, staged.displacement)
    np.testing.assert_array_equal(direct.rotation, staged.rotation)
    # Through the files: the ball's pieces and mass rule come back from its folder.
    [file] = sim.write_dexgraspbench([record], tmp_path)
    [read] = sim.read_dexgraspbench(file, power_grasp.hand)
    # The ball's file is an icosphere (4 subdivisions): its volume is the rule's.
    assert read.obj_volume == pytest.approx(trimesh.creation.icosphere(4, 0.03).volume)
    through_files = sim.evaluate(read)
    assert bool(direct.success) and bool(through_files.success)
    np.testing.assert_allclose(through_files.displacement, direct.displacement, atol=1e-3)


def test_the_mocap_base_follows_the_palm_from_pregrasp_to_grasp(power_grasp) -> None:
    record = sim.BenchmarkGrasp.from_hand_grasp(power_grasp)
    back = record.palm_pose.copy()
    back[:3, 3] -= 0.02 * back[:3, 2]  # the palm 2 cm back along its normal at the pre-grasp
    moving = replace(record, pregrasp_palm_pose=back, file_qpos=None)
    protocol = sim.DexGraspBench()
    _, tasks = replay._hand_tasks([moving], protocol, np.zeros((1, 3)))
    world = hand_world.HandWorld(moving.hand, moving.obj, protocol)
    start, _, targets = replay._staging(world, tasks[0])
    np.testing.assert_allclose(targets[0][1], moving.qpos("pregrasp")[:7])
    np.testing.assert_allclose(targets[1][1], moving.qpos("grasp")[:7])
    worlds.trial(world, start, targets, np.zeros(6))
    base = world.model.body(hand_world.HAND_BASE).id
    grasp_root = moving.qpos("grasp")
    # The weld has pulled the hand's base along to the grasp's root pose.
    np.testing.assert_allclose(world.data.xpos[base], grasp_root[:3], atol=2e-3)
    assert world.data.xpos[base][2] - start[world._base + 2] == pytest.approx(0.02, abs=2e-3)
    # MuJoCo's own weld: the mocap body's pose, which the base is held to.
    mocap = world.model.body(hand_world.MOCAP_BODY).mocapid[0]
    np.testing.assert_allclose(world.data.mocap_pos[mocap], grasp_root[:3], atol=1e-12)


def overlapping(h: hand.Hand, depth: float) -> np.ndarray:
    """A posture of the allegro-like hand whose index tip sinks ``depth`` into the middle's.

    The index abducts toward the middle finger (all else straight); bisection on its
    abduction, each depth measured by MuJoCo's own geom distance.
    """
    model = mujoco.MjModel.from_xml_path(str(h.source))
    data = mujoco.MjData(model)
    index_tip = [
        g for g in range(model.ngeom) if model.geom_bodyid[g] == model.body("index_tip").id
    ]
    middle_tip = [
        g for g in range(model.ngeom) if model.geom_bodyid[g] == model.body("middle_tip").id
    ]

    def sunk(abduction: float) -> float:
        data.qpos[:] = 0.0
        data.qpos[model.joint("index_0").qposadr[0]] = abduction
        data.qpos[model.joint("middle_0").qposadr[0]] = -0.1
        mujoco.mj_forward(model, data)
        return -mujoco.mj_geomDistance(model, data, index_tip[0], middle_tip[0], 0.05, None)

    low, high = 0.0, 0.47
    for _ in range(40):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if sunk(middle) < depth else (low, middle)
    theta = np.zeros(h.num_joints)
    theta[h.joint_names.index("index_0")] = low
    theta[h.joint_names.index("middle_0")] = -0.1
    assert sunk(low) == pytest.approx(depth, abs=1e-5)
    return theta


@pytest.fixture(scope="module")
def allegro_grasp():
    """The allegro-like hand 30 cm from the ball: only the hand itself can penetrate."""
    allegro = hand.models.load("allegro_like")
    palm = np.eye(4)
    palm[0, 3] = 0.3
    theta = np.zeros(allegro.num_joints)
    return sim.BenchmarkGrasp(
        hand=allegro, obj=BALL, palm_pose=palm, pregrasp_palm_pose=palm,
        pregrasp=theta, grasp=theta, squeeze=theta,
    )  # fmt: skip


def test_fingers_overlapping_by_1_5_cm_at_the_pregrasp_are_refused(allegro_grasp) -> None:
    theta = overlapping(allegro_grasp.hand, 0.015)
    crossed = replace(allegro_grasp, pregrasp=theta, file_qpos=None)
    slight = replace(
        allegro_grasp, pregrasp=overlapping(allegro_grasp.hand, 0.005), file_qpos=None
    )
    result = sim.evaluate([crossed, slight])
    assert list(result.refused) == [True, False]
    assert not result.success[0] and np.all(np.isnan(result.displacement[0]))
    assert result.initial_penetration[0] == pytest.approx(0.015, abs=1e-4)
    assert set(result.refusal[0].split(" / ")) == {"index_tip", "middle_tip"}
    assert result.refusal[1] == "" and np.all(np.isfinite(result.displacement[1]))


def test_the_pushes_act_along_the_world_axes_not_the_objects(power_grasp) -> None:
    turn = np.eye(4)
    turn[:3, :3] = spatial.rotation_about(np.array([0.0, 0.0, 1.0]), np.pi / 2)
    palm = turn @ power_grasp.palm_pose  # the object turned 90° about z in the world
    grasp = gk.HandGrasp.from_scene(power_grasp.scene, power_grasp.theta, palm, gk.HardFinger(0.5))
    object_pose = grasp.scene.object_pose(grasp.palm_pose)
    assert abs(object_pose[0, 0]) < 1e-12  # the object's x axis is not the world's
    protocol = one_push(20.0)  # far more than the grip: the ball is pushed out
    _, tasks = replay._hand_tasks([grasp], protocol, np.zeros((1, 3)))
    world = hand_world.HandWorld(grasp.hand, BALL, protocol)
    start, _, targets = replay._staging(world, tasks[0])
    before = object_pose[:3, 3]
    worlds.trial(world, start, targets, protocol.loads[0])
    moved = world.data.xpos[world.body] - before
    assert np.linalg.norm(moved) > protocol.max_displacement
    assert moved[0] > 0.9 * np.linalg.norm(moved)  # along the world's +x
    assert not bool(sim.evaluate(grasp, protocol=protocol).success)


def test_the_object_mass_follows_the_benchmarks_density_rule(tmp_path) -> None:
    box = objects.Box([0.02, 0.03, 0.04])
    protocol = sim.DexGraspBench()
    three = hand.models.load("three_finger")
    model = hand_world.HandWorld(three, box, protocol).model
    assert float(model.body(scene.OBJECT_BODY).mass[0]) == pytest.approx(0.1, rel=1e-9)
    # Pieces larger than the volume the rule divides by weigh more: mass × ΣV_pieces / V.
    heavier = hand_world.HandWorld(three, box, protocol, volume=0.5 * 0.02 * 0.03 * 0.04).model
    assert float(heavier.body(scene.OBJECT_BODY).mass[0]) == pytest.approx(0.2, rel=1e-9)


def on_the_table(record: sim.BenchmarkGrasp) -> sim.BenchmarkGrasp:
    """The grasp turned upside down with its ball resting on the floor (palm above)."""
    flip = np.r_[0.0, 0.0, 0.03, 0.0, 1.0, 0.0, 0.0]  # 180° about x, centre 3 cm up
    return replace(record, obj_pose=flip, file_qpos=None)


def test_the_tabletop_lifts_the_object_with_the_palm(power_grasp) -> None:
    lifted = on_the_table(sim.BenchmarkGrasp.from_hand_grasp(power_grasp))
    protocol = sim.DexGraspBench(setting="tabletop")
    assert protocol.loads.shape == (1, 6) and protocol.loads[0, 2] == pytest.approx(-1.0)
    result = sim.evaluate(lifted, protocol=protocol)
    assert bool(result.success) and result.displacement.shape == (1,)
    assert result.displacement[0] < 0.01  # it ended 10 cm up, with the palm
    # A squeeze that lets go (the fingers opened back to the pre-grasp) leaves it on the floor.
    loose = replace(lifted, squeeze=lifted.pregrasp)
    dropped = sim.evaluate(loose, protocol=protocol)
    assert not bool(dropped.success) and dropped.displacement[0] > 0.05


def test_a_palm_sunk_in_the_floor_is_refused(power_grasp) -> None:
    record = sim.BenchmarkGrasp.from_hand_grasp(power_grasp)
    upright = replace(record, obj_pose=np.r_[0.0, 0.0, 0.03, 1.0, 0.0, 0.0, 0.0], file_qpos=None)
    result = sim.evaluate(upright, protocol=sim.DexGraspBench(setting="tabletop"))
    assert bool(result.refused) and "graspkit_floor" in str(result.refusal)


def test_point_contacts_have_no_tabletop() -> None:
    angles = 2 * np.pi * np.arange(3) / 3
    points = 0.03 * np.stack([np.cos(angles), np.sin(angles), 0 * angles], axis=1)
    tripod = gk.Grasp.from_normals(points, -points / 0.03, gk.HardFinger(0.6))
    with pytest.raises(gk.InputError, match=r"protocol\.setting='tabletop'"):
        sim.evaluate(tripod, BALL, sim.DexGraspBench(setting="tabletop"))


@pytest.mark.skipif(SHADOW_BLOCK is None, reason="needs gymnasium-robotics (the test extra)")
def test_a_hand_files_own_scenery_is_left_out() -> None:
    # The file's floor and its block on a free joint would ride on the hand's free base
    # (MuJoCo refuses both: a plane on a moving body, a free joint below the top level).
    shadow = hand.load(SHADOW_BLOCK)
    model = mujoco.MjModel.from_xml_path(str(SHADOW_BLOCK))
    assert any(model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE for j in range(model.njnt))
    world = hand_world.HandWorld(shadow, BALL, sim.DexGraspBench()).model
    free = [world.joint(j).name for j in range(world.njnt) if world.jnt_type[j] == 0]
    assert sorted(free) == sorted([hand_world.HAND_BASE, scene.OBJECT_BODY])
    assert world.nq == 7 + 7 + len(file_joints(shadow))


def test_one_staging_for_every_load_gives_each_loads_fresh_reset_numbers(power_grasp) -> None:
    # trials() stages once and restores MuJoCo's state before each load; trial() resets and
    # stages for each. MuJoCo is deterministic: the numbers agree bit for bit, for the loads
    # that hold and for one that pushes the ball out (a load of 20 N along +y).
    protocol = sim.DexGraspBench(
        disturbances=(*sim.DexGraspBench().disturbances, (0, 20, 0, 0, 0, 0))
    )
    _, tasks = replay._hand_tasks([power_grasp], protocol, np.zeros((1, 3)))
    world = hand_world.HandWorld(power_grasp.hand, BALL, protocol)
    start, _, targets = replay._staging(world, tasks[0])
    moved, turned = worlds.trials(world, start, targets, protocol.loads)
    fresh = np.array([worlds.trial(world, start, targets, load) for load in protocol.loads])
    np.testing.assert_array_equal(moved, fresh[:, 0])
    np.testing.assert_array_equal(turned, fresh[:, 1])
    assert moved[-1] >= protocol.max_displacement or turned[-1] >= protocol.max_rotation
    assert np.all(moved[:-1] < protocol.max_displacement)


def test_stopping_at_the_first_failure_keeps_the_answer_and_runs_no_later_load(power_grasp):
    # The ball holds under the standard pushes and not under 20 N along +y, put first.
    pushes = ((0, 20, 0, 0, 0, 0), *sim.DexGraspBench().disturbances)
    protocol = sim.DexGraspBench(disturbances=pushes)
    everything = sim.evaluate([power_grasp, power_grasp], protocol=protocol, workers=1)
    stopped = sim.evaluate(
        [power_grasp, power_grasp], protocol=protocol, workers=1, stop_at_failure=True
    )
    np.testing.assert_array_equal(stopped.success, everything.success)
    assert not np.any(stopped.success)
    np.testing.assert_array_equal(stopped.displacement[:, 0], everything.displacement[:, 0])
    assert np.all(np.isnan(stopped.displacement[:, 1:]))
    assert np.all(np.isfinite(everything.displacement))
    held = sim.evaluate(power_grasp, stop_at_failure=True)  # nothing fails: every load runs
    np.testing.assert_array_equal(held.displacement, sim.evaluate(power_grasp).displacement)
