"""Hand kinematics against pinocchio, finite differences and first principles."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

import graspkit as gk
from graspkit import hand
from graspkit.geometry.spatial import inverse_transform


def pinocchio_model(path) -> tuple[pin.Model, pin.Data]:
    model = pin.buildModelFromMJCF(str(path))
    return model, model.createData()


def pinocchio_q(model: pin.Model, finger: hand.Finger, theta: np.ndarray) -> np.ndarray:
    q = pin.neutral(model)
    for name, angle in zip(finger.joint_names, theta, strict=True):
        q[model.joints[model.getJointId(name)].idx_q] = angle
    return q


def compare_with_pinocchio(path, site_names, rng: np.random.Generator) -> None:
    """Palm-frame comparison (pinocchio's MJCF parser puts the root body at its origin)."""
    h = hand.load(path)
    model, data = pinocchio_model(path)
    palm_frame = model.getFrameId("palm")
    for finger, site in zip(h.fingers, site_names, strict=True):
        frame = model.getFrameId(site)
        for _ in range(5):
            if finger.joint_limits is not None and np.all(np.isfinite(finger.joint_limits)):
                theta = rng.uniform(finger.joint_limits[:, 0], finger.joint_limits[:, 1])
            else:
                theta = rng.uniform(-2, 2, finger.num_joints)
            q = pinocchio_q(model, finger, theta)
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacements(model, data)
            to_palm = inverse_transform(data.oMf[palm_frame].homogeneous)
            expected = to_palm @ data.oMf[frame].homogeneous
            np.testing.assert_allclose(finger.forward(theta), expected, atol=1e-9)
            spatial = gk.spatial.adjoint(to_palm) @ pin.computeFrameJacobian(
                model, data, q, frame, pin.WORLD
            )
            body = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL)
            columns = [model.joints[model.getJointId(n)].idx_v for n in finger.joint_names]
            np.testing.assert_allclose(
                finger.spatial_jacobian(theta), spatial[:, columns], atol=1e-9
            )
            np.testing.assert_allclose(finger.body_jacobian(theta), body[:, columns], atol=1e-9)


@pytest.mark.parametrize("name", ["planar_two_finger", "three_finger", "allegro_like"])
def test_shipped_models_match_pinocchio(name: str) -> None:
    h = hand.models.load(name)
    sites = [f"{f.name}_site" for f in h.fingers]
    compare_with_pinocchio(hand.models.path(name), sites, np.random.default_rng(0))


def test_shipped_models_load_with_their_joint_counts() -> None:
    assert hand.models.names() == ["allegro_like", "planar_two_finger", "three_finger"]
    counts = {
        name: [f.num_joints for f in hand.models.load(name).fingers]
        for name in hand.models.names()
    }
    assert counts == {
        "allegro_like": [4, 4, 4, 4],
        "planar_two_finger": [2, 2],
        "three_finger": [3, 3, 3],
    }
    with pytest.raises(ValueError, match="unknown hand model"):
        hand.models.load("octopus")


def random_chain_mjcf(rng: np.random.Generator, joints: int) -> str:
    """A random serial chain: bodies at random offsets and orientations, hinges and slides."""
    body = '<site name="chain_tip_site" pos="{:.4f} {:.4f} {:.4f}"/>'.format(
        *rng.normal(0, 0.05, 3)
    )
    for index in reversed(range(joints)):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)  # both parsers get the same unit axis and quaternion
        kind = "slide" if rng.random() < 0.3 else "hinge"
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        pos = " ".join(f"{x:.4f}" for x in rng.normal(0, 0.05, 3))
        quat_text = " ".join(f"{x:.15f}" for x in quat)
        axis_text = " ".join(f"{x:.15f}" for x in axis)
        body = (
            f'<body name="link{index}" pos="{pos}" quat="{quat_text}">'
            f'<joint name="j{index}" type="{kind}" axis="{axis_text}" '
            f'pos="{rng.normal(0, 0.02):.4f} 0 0"/><geom type="sphere" size="0.01"/>{body}</body>'
        )
    palm = np.array([0.9, 0.1, 0.3, 0.2]) / np.linalg.norm([0.9, 0.1, 0.3, 0.2])
    return (
        f'<mujoco><worldbody><body name="palm" pos="0.1 -0.2 0.3" '
        f'quat="{" ".join(f"{x:.15f}" for x in palm)}">'
        f'<geom type="sphere" size="0.01"/>{body}</body></worldbody></mujoco>'
    )


@pytest.mark.parametrize("seed", range(4))
def test_random_chains_match_pinocchio(seed: int, tmp_path) -> None:
    rng = np.random.default_rng(seed)
    path = tmp_path / "chain.xml"
    path.write_text(random_chain_mjcf(rng, joints=3 + seed))
    compare_with_pinocchio(path, ["chain_tip_site"], rng)


def test_jacobians_match_finite_differences_of_forward() -> None:
    finger = hand.models.load("allegro_like").fingers[3]
    theta = np.array([0.5, 0.3, 0.7, 0.2])
    spatial, body = finger.spatial_jacobian(theta), finger.body_jacobian(theta)
    pose = finger.forward(theta)
    h = 1e-6
    for j in range(4):
        step = np.zeros(4)
        step[j] = h
        derivative = (finger.forward(theta + step) - finger.forward(theta - step)) / (2 * h)
        twist_s = derivative @ inverse_transform(pose)  # ġ g⁻¹
        twist_b = inverse_transform(pose) @ derivative  # g⁻¹ ġ
        for twist, jacobian in ((twist_s, spatial), (twist_b, body)):
            vee = np.r_[twist[:3, 3], twist[2, 1], twist[0, 2], twist[1, 0]]
            np.testing.assert_allclose(vee, jacobian[:, j], atol=1e-8)


def sphere_grasp(h: hand.Hand, theta: np.ndarray, models) -> gk.HandGrasp:
    return gk.HandGrasp.at_fingertips(h, theta, models)


THREE = hand.models.load("three_finger")
THETA = np.array([0.1, 0.6, 0.8, -0.2, 0.5, 0.9, 0.0, 0.7, 0.6])
ALLEGRO = hand.models.load("allegro_like")
ALLEGRO_THETA = np.concatenate([f.joint_limits.mean(axis=1) for f in ALLEGRO.fingers]) + 0.05


@pytest.mark.parametrize(
    "model", [gk.HardFinger(0.5), gk.SoftFinger(0.5, 0.01), gk.Frictionless()]
)
def test_finger_velocities_keep_the_contacts_by_finite_differences(model) -> None:
    """Move the object by V and the joints by θ̇: the constrained relative motion is O(ε²)."""
    hg = sphere_grasp(ALLEGRO, ALLEGRO_THETA, model)
    assert hg.is_manipulable()  # 16 joints: enough for every contact model
    twist = np.array([0.01, -0.02, 0.015, 0.3, -0.2, 0.1])
    rates = hg.finger_velocities(twist)
    np.testing.assert_allclose(hg.J_h @ rates, hg.grasp.G.T @ twist, atol=1e-12)
    eps = 1e-6
    in_object = inverse_transform(hg.object_pose) @ hg.contact_poses

    def relative(sign: float) -> np.ndarray:
        moved_object = hg.object_pose @ gk.spatial.twist_exp(twist, sign * eps)
        tips = ALLEGRO.fingertip_poses(ALLEGRO_THETA + sign * eps * rates)
        return np.stack(
            [
                inverse_transform(moved_object @ oc) @ (tip @ c)
                for oc, tip, c in zip(in_object, tips, hg.contacts, strict=True)
            ]
        )

    derivative = (relative(1.0) - relative(-1.0)) / (2 * eps)
    for i in range(len(ALLEGRO.fingers)):
        d = derivative[i]
        vee = np.r_[d[:3, 3], d[2, 1], d[0, 2], d[1, 0]]
        np.testing.assert_allclose(vee[list(model.columns(False))], 0.0, atol=1e-7)
    if isinstance(model, gk.Frictionless):
        # Frictionless contacts only keep touching: the least-norm motion slides or rolls.
        free = [np.r_[d[:2, 3], d[2, 1], d[0, 2], d[1, 0]] for d in derivative]
        assert np.max(np.abs(free)) > 1e-6


def test_virtual_work() -> None:
    hg = sphere_grasp(THREE, THETA, gk.SoftFinger(0.5, 0.01))
    rng = np.random.default_rng(3)
    for _ in range(5):
        forces, rates = rng.normal(size=hg.J_h.shape[0]), rng.normal(size=THREE.num_joints)
        assert hg.joint_torques(forces) @ rates == pytest.approx(
            forces @ (hg.J_h @ rates), rel=1e-12
        )


def test_too_few_joints_are_not_manipulable_enough_are() -> None:
    full = sphere_grasp(THREE, THETA, gk.HardFinger(0.5))
    assert full.is_manipulable()
    locked = hand.Hand(
        [
            hand.Finger(
                f.twists[1:], f.home, None if f.joint_limits is None else f.joint_limits[1:]
            )
            for f in THREE.fingers
        ],
        THREE.base,
    )
    theta = np.concatenate([t[1:] for t in THREE.finger_angles(THETA)])
    reduced = gk.HandGrasp(locked, theta, full.contacts, full.object_pose, gk.HardFinger(0.5))
    assert not reduced.is_manipulable()
    with pytest.raises(ValueError, match="object_twist"):
        reduced.finger_velocities([0.0, 0.0, 0.01, 0.2, 0.0, 0.0])
    assert reduced.internal_motions().shape[1] == 0 or reduced.internal_motions().shape[0] == 6


def test_hold_gives_forces_in_the_cones_and_torques() -> None:
    hg = sphere_grasp(THREE, THETA, gk.HardFinger(0.8))
    held = hg.hold([0, 0, -2.0, 0, 0, 0])
    assert held.feasible and held.forces.verify()
    np.testing.assert_allclose(held.torques, hg.J_h.T @ held.forces.forces)
    np.testing.assert_allclose(hg.grasp.G @ held.forces.forces, [0, 0, 2.0, 0, 0, 0], atol=1e-7)


def test_hand_indices_match_the_object_map() -> None:
    hg = sphere_grasp(THREE, THETA, gk.HardFinger(0.5))
    G, J = hg.grasp.G, hg.J_h
    object_map = np.linalg.lstsq(G @ G.T, G @ J, rcond=None)[0]
    values = np.linalg.svd(object_map, compute_uv=False)
    assert gk.quality.singularity_distance(hg) == pytest.approx(values[-1])
    assert gk.quality.manipulability_volume(hg) == pytest.approx(
        np.sqrt(np.linalg.det(object_map @ object_map.T))
    )
    assert gk.quality.transformation_uniformity(hg) == pytest.approx(values[0] / values[-1])


def test_inverse_kinematics_reaches_reachable_targets_and_reports_others() -> None:
    h = hand.models.load("allegro_like")
    rng = np.random.default_rng(5)
    theta = np.concatenate(
        [rng.uniform(f.joint_limits[:, 0], f.joint_limits[:, 1]) for f in h.fingers]
    )
    targets = h.fingertip_poses(theta)[:, :3, 3]
    result = h.inverse_kinematics(targets)
    assert np.all(result.reached) and np.all(result.residuals <= 1e-8)
    np.testing.assert_allclose(h.fingertip_poses(result.theta)[:, :3, 3], targets, atol=1e-8)
    for finger, angles in zip(h.fingers, h.finger_angles(result.theta), strict=True):
        assert np.all(angles >= finger.joint_limits[:, 0] - 1e-12)
        assert np.all(angles <= finger.joint_limits[:, 1] + 1e-12)
    far = targets.copy()
    far[0] += [0.0, 0.0, 1.0]  # a metre above the index finger: out of reach
    result = h.inverse_kinematics(far)
    assert not result.reached[0] and np.all(result.reached[1:])


def test_bad_input() -> None:
    with pytest.raises(ValueError, match="twists"):
        hand.Finger(np.ones((2, 6)), np.eye(4))
    with pytest.raises(ValueError, match="theta"):
        THREE.fingers[0].forward([0.1, 0.2])
    with pytest.raises(ValueError, match="no such model"):
        hand.load("/nonexistent.urdf")


URDF = """<robot name="two_link">
  <link name="palm"/>
  <link name="l1">{inertial}</link>
  <link name="l2">{inertial}</link>
  <joint name="a" type="revolute">
    <parent link="palm"/><child link="l1"/>
    <origin xyz="0 0.01 0.02" rpy="0.1 0.2 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="b" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.03" effort="1" velocity="1"/>
  </joint>
</robot>
""".format(
    inertial='<inertial><mass value="0.1"/>'
    '<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>'
)


def test_urdf_loads_through_mujoco_and_matches_pinocchio(tmp_path) -> None:
    path = tmp_path / "two_link.urdf"
    path.write_text(URDF)
    h = hand.load(path)
    assert len(h.fingers) == 1 and h.fingers[0].num_joints == 2
    np.testing.assert_allclose(h.fingers[0].joint_limits, [[-1, 1], [0, 0.03]])
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    frame = model.getFrameId("l2")
    for theta in ([0.3, 0.01], [-0.8, 0.025]):
        pin.forwardKinematics(model, data, np.array(theta))
        pin.updateFramePlacements(model, data)
        np.testing.assert_allclose(
            h.base @ h.fingers[0].forward(theta), data.oMf[frame].homogeneous, atol=1e-9
        )


TIP_URDF = URDF.replace(
    "</robot>",
    """  <link name="tip_link"/>
  <joint name="tip_fixed" type="fixed">
    <parent link="l2"/><child link="tip_link"/>
    <origin xyz="0.02 -0.01 0.015" rpy="0.4 -0.2 0.7"/>
  </joint>
</robot>""",
)


def test_a_urdf_fixed_tip_link_is_the_default_tip_with_its_pose(tmp_path) -> None:
    """MuJoCo fuses a URDF's fixed links by default; the loader keeps them as frames."""
    path = tmp_path / "tipped.urdf"
    path.write_text(TIP_URDF)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    frame = model.getFrameId("tip_link")
    for h in (hand.load(path), hand.load(path, tips=["tip_link"])):
        assert [f.tip for f in h.fingers] == ["tip_link"]
        assert h.palm == "palm"
        for theta in ([0.3, 0.01], [-0.8, 0.025]):
            pin.forwardKinematics(model, data, np.array(theta))
            pin.updateFramePlacements(model, data)
            np.testing.assert_allclose(
                h.fingertip_poses(theta)[0], data.oMf[frame].homogeneous, atol=1e-9
            )


def test_hand_command(capsys: pytest.CaptureFixture) -> None:
    from graspkit.cli import main

    assert main(["hand", "--list"]) == 0
    assert capsys.readouterr().out.split() == hand.models.names()
    theta = ",".join(str(t) for t in THETA)
    assert (
        main(["hand", "three_finger", "--theta", theta, "--wrench", "0,0,-1,0,0,0", "--json"]) == 0
    )
    report = json.loads(capsys.readouterr().out)
    hg = gk.HandGrasp.at_fingertips(THREE, THETA, gk.HardFinger(0.5))
    assert report["manipulable"] is True and report["J_h_rank"] == 9
    assert report["singularity_distance"] == pytest.approx(gk.quality.singularity_distance(hg))
    np.testing.assert_allclose(
        report["hold"]["torques"], hg.J_h.T @ np.array(report["hold"]["forces"])
    )
    assert main(["hand", "planar_two_finger"]) == 0
    assert "manipulable: no" in capsys.readouterr().out
    assert main(["hand", "three_finger", "--theta", "1,2"]) == 2
    assert "theta" in capsys.readouterr().err


def test_hand_command_with_an_object_spec(capsys: pytest.CaptureFixture) -> None:
    from pathlib import Path

    from graspkit.cli import main

    spec = Path(__file__).resolve().parent.parent / "examples" / "three_finger_ball.yaml"
    theta = ",".join(str(t) for t in THETA)
    assert main(["hand", "three_finger", "--theta", theta, "--object", str(spec), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["hold"]["feasible"] is True
    hg = gk.HandGrasp.at_fingertips(THREE, THETA, gk.HardFinger(0.6))
    held = hg.hold([0, 0, -2.0, 0, 0, 0])
    np.testing.assert_allclose(report["hold"]["torques"], held.torques, atol=1e-6)


def test_every_pose_argument_is_checked_and_named() -> None:
    from graspkit.errors import InputError

    skewed = np.eye(4)
    skewed[:3, :3] *= 1.5
    lifted = np.eye(4)
    lifted[3, 2] = 1.0
    finger = THREE.fingers[0]
    for bad in (skewed, lifted, np.eye(3)):
        with pytest.raises(InputError, match="base"):
            hand.Hand(THREE.fingers, base=bad)
        with pytest.raises(InputError, match="home"):
            hand.Finger(finger.twists, bad)
        with pytest.raises(InputError, match="object_pose"):
            gk.HandGrasp(THREE, THETA, [np.eye(4)] * 3, bad, gk.HardFinger(0.5))
        with pytest.raises(InputError, match=r"contacts\[1\]"):
            gk.HandGrasp(THREE, THETA, [np.eye(4), bad, np.eye(4)], np.eye(4), gk.HardFinger(0.5))


def test_jacobian_rank_agrees_with_manipulability_and_internal_motions() -> None:
    from graspkit._linalg import numerical_rank

    for name in hand.models.names():
        h = hand.models.load(name)
        hg = gk.HandGrasp.at_fingertips(h, h.neutral_theta(), gk.HardFinger(0.5))
        assert hg.jacobian_rank == int(numerical_rank(hg.J_h))
        assert hg.internal_motion_count == hg.internal_motions().shape[1]
        assert hg.internal_motion_count == h.num_joints - hg.jacobian_rank


def test_joint_limits_are_checked_and_name_the_joint() -> None:
    from graspkit.errors import InputError

    limits = THREE.joint_limits
    assert limits.shape == (9, 2)
    np.testing.assert_allclose(THREE.neutral_theta(), limits.mean(axis=1))
    np.testing.assert_allclose(THREE.check_joint_limits(THETA), THETA)
    outside = np.array(THETA)
    outside[4] = limits[4, 1] + 0.1
    with pytest.raises(InputError, match=r"theta\[4\] = .* is outside its limits") as caught:
        THREE.check_joint_limits(outside)
    assert repr(THREE.joint_names[4]) in str(caught.value)


def test_readable_reprs_and_short_summaries() -> None:
    hg = gk.HandGrasp.at_fingertips(THREE, THETA, gk.HardFinger(0.5))
    assert repr(THREE).startswith("Hand(3 fingers, 9 joints [")
    assert repr(hg).startswith("HandGrasp(3 fingers, 9 joints, 3 x hard finger (mu = 0.5)")
    assert "J_h 9 x 9 of rank 9, manipulable" in str(hg)
    held = hg.hold([0, 0, -1, 0, 0, 0])
    assert repr(held).startswith("HoldResult(feasible, largest normal force ")
    assert "N m)" in repr(held) and "array" not in repr(held)
    ik = THREE.inverse_kinematics(THREE.fingertip_poses(THETA)[:, :3, 3])
    assert repr(ik).startswith("IKResult(3 of 3 fingers reached, worst residual ")
    assert ik.success
    assert repr(THREE.fingers[0]).endswith("3 joints, limited)")
