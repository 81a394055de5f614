"""Closed linkages: a four-bar gripper's loops solved in the kinematics (tests/linkages.py),
against the parallelogram's closed form, finite differences and MuJoCo's own simulation."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import graspkit as gk
from graspkit import hand, objects, scene, synthesis
from tests.linkages import four_bar_gripper


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("linkages")


@pytest.fixture(scope="module")
def gripper(folder):
    return hand.load(four_bar_gripper(folder))


def test_the_crank_is_the_one_coordinate_and_the_loops_solve_the_rest(gripper) -> None:
    # The right crank is driven (its actuator), the left one follows it (a joint equality);
    # each loop solves its coupler first (on no finger's chain), then its rocker.
    assert gripper.joint_names == ["right_crank"]
    assert [loop.dependent for loop in gripper.joints.loops] == [
        ("right_coupler", "right_rocker"),
        ("left_coupler", "left_rocker"),
    ]


def test_parallelogram_rocker_turns_as_the_crank_does(folder) -> None:
    # AB ∥ DC and AD ∥ BC: the rocker's angle is the crank's, the coupler's relative angle its
    # negative (the coupler keeps its direction); the Jacobian's tip speed likewise.
    parallel = hand.load(four_bar_gripper(folder, parallelogram=True))
    for crank in np.linspace(-0.35, 0.45, 7):
        values = parallel.file_positions(np.array([crank]))
        assert values["right_rocker"] == pytest.approx(crank, abs=1e-9)
        assert values["right_coupler"] == pytest.approx(-crank, abs=1e-9)
        assert values["left_rocker"] == pytest.approx(crank, abs=1e-9)
    # A rocker of length L + 2 cm turning at the crank's rate: the tip moves at that radius.
    jacobian = parallel.spatial_jacobians(np.array([0.2]))[0]
    tip = parallel.fingertip_poses(np.array([0.2]))[0][:3, 3]
    pivot = np.array([0.045, 0.0, 0.0])  # the rocker's
    speed = jacobian[:3, 0] - np.cross(tip, jacobian[3:, 0])
    np.testing.assert_allclose(jacobian[3:, 0], [0.0, 1.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(speed, np.cross([0.0, 1.0, 0.0], tip - pivot), atol=1e-9)


def test_jacobian_through_the_loop_matches_finite_differences(gripper) -> None:
    theta = np.array([-0.17])
    step = 1e-6
    poses, jacobians = gripper.kinematics(theta)
    up = gripper.fingertip_poses(theta + step)[:, :3, 3]
    down = gripper.fingertip_poses(theta - step)[:, :3, 3]
    numeric = (up - down) / (2 * step)
    for finger in range(2):
        tip = poses[finger][:3, 3]
        speed = jacobians[finger][:3, 0] - np.cross(tip, jacobians[finger][3:, 0])
        np.testing.assert_allclose(speed, numeric[finger], atol=1e-8)


def _mujoco_rest(model, data, crank: float) -> dict:
    """MuJoCo's own answer: the actuator holds the crank, the equalities close the loops."""
    mujoco.mj_resetData(model, data)
    data.ctrl[0] = crank
    for _ in range(5000):
        mujoco.mj_step(model, data)
    assert np.max(np.abs(data.qvel)) < 0.01  # at rest
    joints = {j: float(data.qpos[model.joint(j).qposadr[0]]) for j in JOINTS}
    tips = {s: data.site_xpos[model.site(f"{s}_tip").id].copy() for s in ("right", "left")}
    gaps = {}  # how far MuJoCo's soft connect leaves the loop open
    for side in ("right", "left"):
        eq = model.equality(f"{side}_loop")
        first, second = int(eq.obj1id[0]), int(eq.obj2id[0])
        ends = [
            data.xmat[b].reshape(3, 3) @ eq.data[k : k + 3] + data.xpos[b]
            for b, k in ((first, 0), (second, 3))
        ]
        gaps[f"{side}_gap"] = float(np.linalg.norm(ends[0] - ends[1]))
    return joints | tips | gaps


JOINTS = [f"{s}_{j}" for s in ("right", "left") for j in ("crank", "coupler", "rocker")]


def test_loop_kinematics_agree_with_mujocos_simulation_of_the_linkage(folder, gripper) -> None:
    # MuJoCo simulates the file: a position servo on the right crank, the connect and joint
    # equalities as (soft) constraints. At rest each side's joints and tip are graspkit's at
    # the crank angle MuJoCo's side reached (the soft joint equality lets the left crank lag a
    # little, so each loop is compared at its own crank), to what MuJoCo's soft connect leaves
    # open: an angle of gap / (the 2 cm coupler), a tip of gap × (tip radius / coupler); the
    # tip's change between two rests is its Jacobian's.
    model = mujoco.MjModel.from_xml_path(str(four_bar_gripper(folder)))
    data = mujoco.MjData(model)
    rests = {crank: _mujoco_rest(model, data, crank) for crank in (-0.3, -0.26, 0.1)}
    for rest in rests.values():
        for finger, side in enumerate(("right", "left")):
            theta = np.array([rest[f"{side}_crank"]])
            values = gripper.file_positions(theta)
            gap = rest[f"{side}_gap"]
            assert gap < 2e-4  # MuJoCo keeps its loop nearly closed
            for joint in ("rocker", "coupler"):
                name = f"{side}_{joint}"
                assert values[name] == pytest.approx(rest[name], abs=2 * gap / 0.02 + 1e-6)
            tip = gripper.fingertip_poses(theta)[finger][:3, 3]
            np.testing.assert_allclose(tip, rest[side], atol=2 * gap * 0.07 / 0.02 + 1e-6)
    low, high = rests[-0.3], rests[-0.26]
    change = (high["right"] - low["right"]) / (high["right_crank"] - low["right_crank"])
    middle = np.array([0.5 * (low["right_crank"] + high["right_crank"])])
    poses, jacobians = gripper.kinematics(middle)
    tip = poses[0][:3, 3]
    speed = jacobians[0][:3, 0] - np.cross(tip, jacobians[0][3:, 0])
    np.testing.assert_allclose(speed, change, rtol=1e-2, atol=2e-4)


def test_a_loop_that_cannot_close_is_refused_by_name(gripper) -> None:
    # Crank turned −π/2 (beyond its range, as the raw joint map allows): its end is 7.07 cm
    # from the rocker's pivot, beyond the rocker and coupler's 6.56 cm reach.
    assert np.all(np.isfinite(gripper.joints.values(np.array([0.5]))))  # at a limit: closes
    with pytest.raises(gk.LinkageError, match="right_loop"):
        gripper.joints.values(np.array([-np.pi / 2]))


def test_linkage_angles_stay_on_their_branch_across_the_range(gripper) -> None:
    # From one end of the crank's range to the other the solved angles change smoothly (no
    # jump to the other assembly, no turn by 2π), and stay within their joints' ranges.
    cranks = np.linspace(-0.35, 0.5, 60)[:, None]
    values = gripper.joints.values(cranks)
    assert np.max(np.abs(np.diff(values, axis=0))) < 0.05
    limits = {n: gripper.joints.loops[0].limits.get(n) for n in gripper.joints.file_joints}
    for column, name in enumerate(gripper.joints.file_joints):
        if limits[name] is not None:
            assert np.all(values[:, column] >= limits[name][0] - 1e-9), name
            assert np.all(values[:, column] <= limits[name][1] + 1e-9), name


def test_a_link_a_connect_equality_holds_ends_no_finger(folder) -> None:
    # Without tip sites, the fingers are the leaf bodies below a joint: the pads, not the
    # couplers (leaves too, but held by the connect equalities).
    path = four_bar_gripper(folder)
    text = path.read_text()
    bare = folder / "no_tip_sites.xml"
    bare.write_text("\n".join(line for line in text.splitlines() if "_tip" not in line))
    loaded = hand.load(bare)
    assert [f.name for f in loaded.fingers] == ["right_pad", "left_pad"]


def test_the_gripper_closes_and_is_searched_like_any_hand(gripper) -> None:
    in_scene = scene.Scene(gripper, objects.Sphere(0.02))
    found = synthesis.hand_search(in_scene, 6, top=3, seed=0, models=gk.SoftFinger(0.5, 0.01))
    assert found.grasps
    best = found.grasps[0]
    assert {c.finger for c in best.scene_contacts} >= {0, 1}  # both fingers on the ball
    assert found.closure[0]  # soft fingers pinching a ball
    # The squeeze presses further in than the grasp (the crank closes with −θ); the pre-grasp
    # opens it, or is the grasp itself where starting there is the motion that settled.
    assert found.squeezes[0][0] < found.thetas[0][0] <= found.pregrasps[0][0]
    ranked = synthesis.hand_search(
        in_scene, 6, top=3, seed=0, models=gk.SoftFinger(0.5, 0.01), settle=False
    )
    assert ranked.squeezes[0][0] < ranked.thetas[0][0] < ranked.pregrasps[0][0]


def test_link_jacobians_of_a_batch_are_each_postures_own(gripper) -> None:
    # One pass per finger for every posture at once: the same numbers as one posture at a
    # time, through a closed linkage (its crank side included) and an open hand.
    three = hand.models.load("three_finger")
    for h, links in (
        (gripper, [(0, 1), (0, gripper.fingers[0].num_joints), (1, 1), (2, 1), (None, 0)]),
        (three, [(0, 1), (0, 3), (1, 2), (2, 3), (None, 0)]),
    ):
        rng = np.random.default_rng(4)
        lower, upper = h.joint_limits[:, 0], h.joint_limits[:, 1]
        thetas = lower + (upper - lower) * rng.uniform(0.2, 0.8, (2, 3, h.num_joints))
        batch = h.link_jacobians(thetas, links)
        assert batch.shape == (2, 3, len(links), 6, h.num_joints)
        for index in np.ndindex(2, 3):
            np.testing.assert_allclose(
                batch[index], h.link_jacobians(thetas[index], links), rtol=0, atol=1e-12
            )
        assert np.all(batch[..., -1, :, :] == 0.0)  # the palm
