"""The benchmark's rules in sim.DexGraspBench: its squeeze and its hand gains, the old options."""

from __future__ import annotations

import numpy as np
import pytest

import graspkit as gk
from graspkit import hand, objects, sim
from graspkit.errors import InputError
from graspkit.sim import hand_world, replay, worlds
from graspkit.sim.protocol import STANDARD_FORCE, STANDARD_KP
from tests.test_hand_real import SHADOW_REACH

BALL = objects.Sphere(0.03)


def staging(grasp, protocol):
    """The world, the task and the stage targets ``sim.evaluate`` replays ``grasp`` with."""
    recipes, tasks = replay._hand_tasks([grasp], protocol, np.zeros((1, 3)))
    _, target, other = recipes[0]
    world = hand_world.HandWorld(other, target, protocol)
    return world, tasks[0], replay._staging(world, tasks[0])


def test_the_default_is_the_benchmarks() -> None:
    protocol = sim.DexGraspBench()
    assert protocol.squeeze == "bodex" and protocol.gains == "standard"
    with pytest.raises(
        InputError, match=r"protocol\.squeeze must be one of 'bodex', 'internal_force'"
    ):
        sim.DexGraspBench(squeeze="hard")
    with pytest.raises(InputError, match=r"protocol\.gains must be one of"):
        sim.DexGraspBench(gains="soft")


def test_the_bodex_squeeze_of_a_grasp_with_only_pregrasp_and_grasp(power_grasp) -> None:
    world, task, (start, touching, targets) = staging(power_grasp, sim.DexGraspBench())
    pre, grasp = task[2]
    assert not np.allclose(pre, grasp)  # the pre-grasp opens the hand
    squeeze = np.clip(2 * grasp - pre, *power_grasp.hand.joint_limits.T)
    np.testing.assert_allclose(targets[2][0], world.controls(world.qpos(squeeze, task[3])))
    np.testing.assert_allclose(targets[1][0], world.controls(touching))
    np.testing.assert_allclose(targets[0][0], world.controls(start))
    for _, base in targets:  # the scene's world is the hand file's: the base stays put
        np.testing.assert_array_equal(base, [0, 0, 0, 1, 0, 0, 0])


def test_the_internal_force_option_keeps_graspkits_squeeze(power_grasp) -> None:
    protocol = sim.DexGraspBench(squeeze="internal_force", gains="file")
    world, task, (_, touching, targets) = staging(power_grasp, protocol)
    np.testing.assert_array_equal(targets[2][0], world.squeeze(touching, *task[4]))
    held = sim.evaluate(power_grasp, protocol=protocol)
    assert bool(held.success) and np.all(held.displacement < 5e-3)


def test_standard_gains_are_applied_to_every_actuator() -> None:
    three = hand.models.load("three_finger")
    model = hand_world.HandWorld(three, BALL, sim.DexGraspBench()).model
    np.testing.assert_array_equal(model.actuator_gainprm[:, 0], STANDARD_KP)
    np.testing.assert_array_equal(model.actuator_biasprm[:, 1], -STANDARD_KP)
    assert np.all(model.actuator_forcelimited)
    np.testing.assert_array_equal(
        model.actuator_forcerange, [[-STANDARD_FORCE, STANDARD_FORCE]] * model.nu
    )


@pytest.mark.skipif(SHADOW_REACH is None, reason="needs gymnasium-robotics (the test extra)")
def test_standard_gains_replace_a_files_own_and_file_keeps_them() -> None:
    shadow = hand.load(SHADOW_REACH)
    box = objects.Box([0.04, 0.04, 0.04])
    standard = hand_world.HandWorld(shadow, box, sim.DexGraspBench()).model
    own = hand_world.HandWorld(shadow, box, sim.DexGraspBench(gains="file")).model
    assert standard.nu == own.nu
    assert not np.allclose(own.actuator_gainprm[:, 0], STANDARD_KP)  # the file's gains differ
    np.testing.assert_array_equal(standard.actuator_gainprm[:, 0], STANDARD_KP)
    np.testing.assert_array_equal(standard.actuator_forcerange[:, 1], STANDARD_FORCE)


def test_point_contacts_squeeze_by_the_bodex_rule() -> None:
    angles = 2 * np.pi * np.arange(3) / 3
    points = 0.03 * np.stack([np.cos(angles), np.sin(angles), 0 * angles], axis=1)
    tripod = gk.Grasp.from_normals(points, -points / 0.03, gk.HardFinger(0.6))
    protocol = sim.DexGraspBench()
    recipes, tasks = replay._point_tasks(tripod, BALL, protocol, np.zeros((1, 3)))
    world = worlds.PointWorld(BALL, recipes[0][2], protocol)
    _, _, targets = replay._staging(world, tasks[0])
    pre, grasp = tasks[0][2][:2]
    np.testing.assert_allclose(targets[2][0], (2 * grasp - pre).ravel())
    assert bool(sim.evaluate(tripod, BALL, protocol).success)
