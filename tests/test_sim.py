"""Simulated validation in MuJoCo: the protocol, point contacts, hand grasps."""

from __future__ import annotations

import subprocess
import sys

import mujoco
import numpy as np
import pytest
import trimesh

import graspkit as gk
from graspkit import hand, objects, scene, sim
from graspkit.errors import InputError
from graspkit.sim import hand_world, worlds
from tests.test_scene import GYM, needs_gym

BALL = objects.Sphere(0.03)


def equator(count: int, model, radius: float = 0.03) -> gk.Grasp:
    """``count`` contacts evenly spaced on the sphere's equator, normals inward."""
    angles = 2 * np.pi * np.arange(count) / count
    points = radius * np.stack([np.cos(angles), np.sin(angles), 0 * angles], axis=1)
    return gk.Grasp.from_normals(points, -points / radius, model)


def about_x(torque: float) -> sim.DexGraspBench:
    """A protocol whose disturbances are torques of ``torque`` N m about ±x."""
    scale = torque / (10.0 * 0.1)
    return sim.DexGraspBench(disturbances=((0, 0, 0, scale, 0, 0), (0, 0, 0, -scale, 0, 0)))


def test_three_hard_fingers_at_120_degrees_hold_a_sphere() -> None:
    result = sim.evaluate(equator(3, gk.HardFinger(0.5)), BALL)
    assert result.success.shape == () and bool(result.success)
    assert result.displacement.shape == (6,) and result.rotation.shape == (6,)
    assert np.all(result.displacement < 0.01) and np.all(result.rotation < 2.0)
    assert result.initial_penetration < 1e-6  # the spheres start touching


def test_two_antipodal_hard_fingers_let_it_spin_about_their_axis_soft_fingers_do_not() -> None:
    hard = sim.evaluate(equator(2, gk.HardFinger(0.5)), BALL, about_x(0.01))
    soft = sim.evaluate(equator(2, gk.SoftFinger(0.5, 0.01)), BALL, about_x(0.01))
    # Closure agrees: no hard pair resists a torque about the line between them.
    assert not gk.force_closure(equator(2, gk.HardFinger(0.5))).is_closure
    assert not bool(hard.success) and np.all(hard.rotation >= 15.0)
    assert np.all(hard.displacement < 1e-3)  # it turns in place
    # Soft fingers: |τ| ≤ Σ γ f_n = 2 × 0.01 m × 5 N (the grip) = 0.1 N m > 0.01 N m.
    assert bool(soft.success) and np.all(soft.rotation < 1.0)


def test_frictionless_fingers_let_a_sphere_turn() -> None:
    result = sim.evaluate(equator(3, gk.Frictionless()), BALL, about_x(0.005))
    assert not bool(result.success) and np.all(result.rotation >= 15.0)


def test_a_grasp_predicted_not_to_resist_a_load_loses_the_object_and_one_predicted_to_holds():
    # Two antipodal hard fingers: statics says no contact forces balance a torque about the
    # line between them. With no load the grasp is calm; under that torque the object turns
    # out of the grasp. The same load on three hard fingers at 120°, predicted resisted, holds.
    pair = equator(2, gk.HardFinger(0.5))
    twist = np.r_[0.0, 0.0, 0.0, -0.01, 0.0, 0.0]  # what the contacts must apply
    assert not gk.contact_forces(pair, twist).feasible
    calm = sim.evaluate(pair, BALL, sim.DexGraspBench(disturbances=((0.0,) * 6,)))
    assert bool(calm.success) and calm.displacement[0] < 1e-3 and calm.rotation[0] < 1.0
    lost = sim.evaluate(pair, BALL, about_x(0.01))
    assert not bool(lost.success) and np.all(lost.rotation >= 15.0)
    tripod = equator(3, gk.HardFinger(0.5))
    assert gk.contact_forces(tripod, twist).feasible
    assert bool(sim.evaluate(tripod, BALL, about_x(0.01)).success)
    # A force along z: frictionless contacts in the equator cannot resist it, hard ones can.
    up = (0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    slippery = equator(3, gk.Frictionless())
    assert not gk.contact_forces(slippery, np.r_[0.0, 0.0, -1.0, 0, 0, 0]).feasible
    dropped = sim.evaluate(slippery, BALL, sim.DexGraspBench(disturbances=(up,)))
    assert not bool(dropped.success) and dropped.displacement[0] >= 0.05
    assert gk.contact_forces(tripod, np.r_[0.0, 0.0, -1.0, 0, 0, 0]).feasible
    held = sim.evaluate(tripod, BALL, sim.DexGraspBench(disturbances=(up,)))
    assert bool(held.success) and held.displacement[0] < 0.01


def test_contact_dimension_and_friction_follow_the_contact_model() -> None:
    models = (gk.Frictionless(), gk.HardFinger(0.4), gk.SoftFinger(0.3, 0.02))
    world = worlds.PointWorld(BALL, models, sim.DexGraspBench())
    np.testing.assert_array_equal(world.model.pair_dim, [1, 3, 4])
    np.testing.assert_allclose(world.model.pair_friction[1, :3], [0.4, 0.4, 0.0])
    np.testing.assert_allclose(world.model.pair_friction[2, :3], [0.3, 0.3, 0.02])
    assert world.model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    pyramids = worlds.PointWorld(BALL, models, sim.DexGraspBench(cone="pyramidal"))
    assert pyramids.model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    assert np.all(world.model.opt.gravity == 0)


def test_batches_have_the_batch_shape_and_do_not_depend_on_the_workers() -> None:
    good = equator(3, gk.HardFinger(0.5))
    # Three contacts crowded on one side of the ball: no force closure, the pushes lose it.
    angles = np.array([0.0, 0.4, -0.4])
    crowd = 0.03 * np.stack([np.cos(angles), np.sin(angles), 0 * angles], axis=1)
    bad = gk.Grasp.from_normals(crowd, -crowd / 0.03, gk.HardFinger(0.5))
    assert not gk.force_closure(bad).is_closure
    batch = gk.Grasp(
        np.stack([good.positions, bad.positions]).reshape(2, 1, 3, 3),
        np.stack([good.rotations, bad.rotations]).reshape(2, 1, 3, 3, 3),
        gk.HardFinger(0.5),
    )
    here = sim.evaluate(batch, BALL, workers=1)
    pooled = sim.evaluate(batch, BALL, workers=2)
    assert here.success.shape == (2, 1) and here.displacement.shape == (2, 1, 6)
    np.testing.assert_array_equal(here.success[:, 0], [True, False])
    np.testing.assert_array_equal(here.displacement, pooled.displacement)
    np.testing.assert_array_equal(here.rotation, pooled.rotation)
    alone = sim.evaluate(bad, BALL)  # the same grasp alone: the same replay
    np.testing.assert_array_equal(alone.displacement, here.displacement[1, 0])


UNGUARDED = """
import numpy as np
import graspkit as gk
from graspkit import objects, sim

points = 0.03 * np.array([[1.0, 0, 0], [-0.5, 0.866, 0], [-0.5, -0.866, 0]])
one = gk.Grasp.from_normals(points, -points / 0.03, gk.HardFinger(0.5))
batch = gk.Grasp(np.stack([one.positions] * 2), np.stack([one.rotations] * 2), gk.HardFinger(0.5))
print("held", sim.evaluate(batch, objects.Sphere(0.03), workers=2).success.tolist())
"""


def test_a_script_without_a_main_guard_evaluates_a_batch(tmp_path) -> None:
    # spawn's workers run the main script again: unguarded, they broke the pool.
    script = tmp_path / "plain.py"
    script.write_text(UNGUARDED)
    done = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["held [True, True]"]
    assert done.stderr.count("UserWarning: sim.evaluate runs in this process") == 1
    assert 'if __name__ == "__main__":' in done.stderr


def test_a_script_read_from_standard_input_evaluates_a_batch(tmp_path) -> None:
    # `python -`: its __file__ is "<stdin>", which spawn's workers cannot run again.
    done = subprocess.run(
        [sys.executable, "-"],
        input=UNGUARDED,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["held [True, True]"]
    assert "sim.evaluate runs in this process" in done.stderr and "<stdin>" in done.stderr


def test_a_diverging_simulation_is_a_failure_not_a_hold(tmp_path, monkeypatch) -> None:
    # MuJoCo resets a diverged state to qpos0 and carries on: without the check the ball
    # would read as never having moved.
    monkeypatch.chdir(tmp_path)  # MuJoCo logs its warning to MUJOCO_LOG.TXT in the cwd
    huge = sim.DexGraspBench(force_scale=1e30, disturbances=(sim.AXIS_FORCES[0],))
    result = sim.evaluate(equator(3, gk.HardFinger(0.5)), BALL, huge)
    assert not bool(result.success) and np.isinf(result.displacement[0])


def test_the_contacts_take_the_protocols_stiffness(power_grasp) -> None:
    bigger = objects.Sphere(0.031)  # 1 mm more than the grasp's ball: the fingers sink in
    world = hand_world.HandWorld(power_grasp.hand, bigger, sim.DexGraspBench())
    object_pose = power_grasp.scene.object_pose(power_grasp.palm_pose)
    qpos = world.qpos(power_grasp.theta, object_pose)
    world.penetration(qpos)  # places the hand and the ball and finds the contacts
    assert world.data.ncon > 0
    # The benchmark's hand geoms against an object left at MuJoCo's defaults: MuJoCo mixes
    # the two (equal solmix) by their mean.
    default = mujoco.MjSpec().worldbody.add_geom()
    model, ball = world.model, world.model.body(scene.OBJECT_BODY).id
    touching = [
        world.data.contact[index]
        for index in range(world.data.ncon)
        if ball
        in model.geom_bodyid[[world.data.contact[index].geom1, world.data.contact[index].geom2]]
    ]
    assert touching
    for contact in touching:
        np.testing.assert_allclose(contact.solref, (np.r_[0.005, 1.0] + default.solref) / 2)
        np.testing.assert_allclose(
            contact.solimp[:3], (np.r_[0.5, 0.99, 1e-4] + default.solimp[:3]) / 2
        )
        np.testing.assert_allclose(contact.friction[:3], [0.6, 0.6, 0.02])
        assert contact.dim == 4


def test_the_seed_draws_the_start_noise_reproducibly() -> None:
    noisy = sim.DexGraspBench(pose_noise=2e-3, disturbances=(sim.AXIS_FORCES[0],))
    grasp = equator(3, gk.HardFinger(0.5))
    first = sim.evaluate(grasp, BALL, noisy, seed=1)
    again = sim.evaluate(grasp, BALL, noisy, seed=1)
    other = sim.evaluate(grasp, BALL, noisy, seed=2)
    np.testing.assert_array_equal(first.displacement, again.displacement)
    assert not np.array_equal(first.displacement, other.displacement)


def test_a_three_finger_power_grasp_of_a_sphere_holds(power_grasp) -> None:
    assert gk.force_closure(power_grasp.grasp, cone="exact").is_closure
    result = sim.evaluate(power_grasp)
    assert bool(result.success)
    assert np.all(result.displacement < 5e-3)
    deepest = max([0.0] + [-c.distance for c in power_grasp.scene_contacts])
    assert result.initial_penetration == pytest.approx(deepest, abs=2e-4)


def test_a_grasp_starting_too_deep_fails_unsimulated(power_grasp) -> None:
    bigger = scene.Scene(power_grasp.hand, objects.Sphere(0.031))  # 1 mm more: fingers sink
    sunk = gk.HandGrasp.from_scene(
        bigger, power_grasp.theta, power_grasp.palm_pose, gk.HardFinger(0.5)
    )
    deepest = max(-c.distance for c in sunk.scene_contacts)
    assert deepest > 5e-4
    # The benchmark checks the pre-grasp: with no backing off it is the sunk grasp itself.
    flush = sim.DexGraspBench(max_penetration=4e-4, pregrasp_distance=0.0)
    result = sim.evaluate([sunk, power_grasp], protocol=flush)
    assert result.success.shape == (2,) and not result.success[0]
    assert result.initial_penetration[0] == pytest.approx(deepest, abs=2e-4)
    assert list(result.refused) == [True, False]
    assert result.refusal[0].endswith(" / object") or result.refusal[0].startswith("object / ")
    assert result.refusal[1] == ""
    assert np.all(np.isnan(result.displacement[0])) and np.all(np.isfinite(result.displacement[1]))


def test_the_pregrasp_backs_each_contact_off_along_its_normal(power_grasp) -> None:
    from graspkit.sim.postures import pregrasp_posture

    in_scene, grasp = power_grasp.scene, power_grasp
    object_pose = in_scene.object_pose(grasp.palm_pose)
    opened = pregrasp_posture(grasp, object_pose, 1e-3)

    def link_frames(theta):  # MuJoCo's own kinematics, not graspkit's Jacobians
        in_scene._place(theta, grasp.palm_pose)
        ids = [in_scene.model.body(c.body).id for c in grasp.scene_contacts]
        data = in_scene.data
        return [(data.xmat[b].reshape(3, 3).copy(), data.xpos[b].copy()) for b in ids]

    for contact, (r0, x0), (r1, x1) in zip(
        grasp.scene_contacts, link_frames(grasp.theta), link_frames(opened), strict=True
    ):
        start = object_pose[:3, :3] @ contact.position + object_pose[:3, 3]
        local = r0.T @ (start - x0)  # the contact's material point on its link
        normal = object_pose[:3, :3] @ contact.normal
        assert (r1 @ local + x1 - start) @ normal == pytest.approx(-1e-3, abs=1e-4)


@pytest.mark.parametrize(
    "obj",
    [objects.Sphere(0.02), objects.Box([0.02, 0.04, 0.06]), objects.Cylinder(0.015, 0.05)],
    ids=["sphere", "box", "cylinder"],
)
def test_object_inertia_matches_mujocos_own_from_the_geometry(obj) -> None:
    # MuJoCo computes a primitive geom's inertia from its density; at the same mass the
    # closed forms must agree.
    spec = mujoco.MjSpec()
    scene.add_object(spec, obj)
    model = spec.compile()
    body = model.body(scene.OBJECT_BODY)
    mass = float(body.mass[0])
    centre, moments, axes = worlds.object_inertia(obj, mass)
    frame = np.zeros(9)
    mujoco.mju_quat2Mat(frame, body.iquat)
    theirs = frame.reshape(3, 3) @ np.diag(body.inertia) @ frame.reshape(3, 3).T
    ours = axes @ np.diag(moments) @ axes.T  # the full tensors, axes included
    np.testing.assert_allclose(ours, theirs, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(centre, body.ipos, atol=1e-12)


def test_mesh_inertia_matches_trimesh_at_uniform_density() -> None:
    box = objects.from_trimesh(trimesh.creation.box(extents=[0.02, 0.04, 0.06]))
    _, moments, axes = worlds.object_inertia(box, 0.1)
    _, closed, closed_axes = worlds.object_inertia(objects.Box([0.02, 0.04, 0.06]), 0.1)
    np.testing.assert_allclose(
        axes @ np.diag(moments) @ axes.T,
        closed_axes @ np.diag(closed) @ closed_axes.T,
        rtol=1e-9,
        atol=1e-15,
    )


def test_bad_input_is_refused_by_name(power_grasp) -> None:
    with pytest.raises(InputError, match="obj"):
        sim.evaluate(equator(3, gk.HardFinger(0.5)))
    with pytest.raises(InputError, match="obj"):
        sim.evaluate(power_grasp, BALL)
    at_tips = gk.HandGrasp.at_fingertips(power_grasp.hand, power_grasp.theta, gk.HardFinger(0.5))
    with pytest.raises(InputError, match="from_scene"):
        sim.evaluate(at_tips)
    with pytest.raises(InputError, match=r"protocol\.mass"):
        sim.DexGraspBench(mass=0.0)
    with pytest.raises(InputError, match=r"protocol\.cone"):
        sim.DexGraspBench(cone="round")
    with pytest.raises(InputError, match=r"protocol\.disturbances"):
        sim.DexGraspBench(disturbances=((1.0, 0.0),))
    with pytest.raises(InputError, match="workers"):
        sim.evaluate(equator(3, gk.HardFinger(0.5)), BALL, workers=0)
    with pytest.raises(InputError, match="planar"):
        planar = gk.Grasp.from_normals(
            np.array([[0.03, 0.0], [-0.03, 0.0]]),
            np.array([[-1.0, 0.0], [1.0, 0.0]]),
            gk.HardFinger(0.5),
        )
        sim.evaluate(planar, BALL)


def test_the_hand_world_has_the_protocols_physics_and_servos_on_every_finger_joint() -> None:
    three = hand.models.load("three_finger")  # its file has no actuators
    protocol = sim.DexGraspBench()
    world = hand_world.HandWorld(three, BALL, protocol)
    model = world.model
    assert model.nu == three.num_joints  # one added servo per finger joint
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], protocol.kp)
    firmer = hand_world.HandWorld(three, BALL, sim.DexGraspBench(servo_scale=2.0)).model
    np.testing.assert_allclose(firmer.actuator_gainprm[:, 0], 2 * protocol.kp)
    np.testing.assert_allclose(firmer.actuator_biasprm[:, 1:3], 2 * model.actuator_biasprm[:, 1:3])
    body = model.body(scene.OBJECT_BODY)
    assert float(body.mass[0]) == pytest.approx(protocol.mass)
    np.testing.assert_allclose(body.inertia, 0.4 * protocol.mass * 0.03**2)
    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body.id]
    for geom in geoms:
        np.testing.assert_allclose(model.geom_friction[geom], [0.6, 0.02, worlds.ROLLING])
        assert model.geom_condim[geom] == 4 and model.geom_priority[geom] == 0
    assert model.opt.timestep == protocol.timestep and np.all(model.opt.gravity == 0)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # The servo targets of a posture are the actuator lengths there: the joint values.
    theta = three.neutral_theta()
    np.testing.assert_allclose(world.controls(world.qpos(theta, np.eye(4))), theta)


@needs_gym
def test_a_hand_file_keeps_its_own_position_actuators() -> None:
    shadow = hand.load(GYM / "hand" / "reach.xml")
    world = hand_world.HandWorld(shadow, BALL, sim.DexGraspBench())
    original = mujoco.MjModel.from_xml_path(str(GYM / "hand" / "reach.xml"))
    names = {world.model.actuator(a).name for a in range(world.model.nu)}
    kept = {original.actuator(a).name for a in range(original.nu)}
    assert kept <= names  # every file actuator is a position servo and stays
    added = names - kept
    driven = {
        original.joint(int(original.actuator_trnid[a][0])).name
        for a in range(original.nu)
        if original.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
    }
    assert all(name.removeprefix("graspkit_servo_") not in driven for name in added)
    assert world.model.neq >= len(shadow.base_joints)  # the wrist held by joint equalities
