"""A hand grasps an object: contacts, closing, J_h per link, evaluation, search."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np
import pytest
import trimesh

import graspkit as gk
from graspkit import hand, objects, scene, synthesis
from graspkit.defaults import PALM_STANDOFF
from graspkit.synthesis import approach
from graspkit.synthesis.hand_priors import tips_in_palm

try:
    import gymnasium_robotics

    GYM = Path(os.path.dirname(gymnasium_robotics.__file__)) / "envs" / "assets"
except ImportError:  # pragma: no cover - in the test extra
    GYM = None

needs_gym = pytest.mark.skipif(GYM is None, reason="gymnasium-robotics (test extra)")


def below(distance: float) -> np.ndarray:
    """The palm ``distance`` below the object's origin, its z axis (the fingers) up."""
    pose = np.eye(4)
    pose[2, 3] = -distance
    return pose


def shadow_pregrasp(shadow) -> np.ndarray:
    """The Shadow hand's opening posture: fingers straight, the thumb turned to oppose them."""
    opening = np.clip(0.0, shadow.joint_limits[:, 0], shadow.joint_limits[:, 1])
    opening[shadow.joint_names.index("robot0:THJ4")] = -1.0
    opening[shadow.joint_names.index("robot0:THJ3")] = 1.2
    return opening


@pytest.fixture(scope="module")
def three_finger():
    return hand.models.load("three_finger")


@pytest.fixture(scope="module")
def ball_scene(three_finger):
    return scene.Scene(three_finger, objects.Sphere(0.03))


def test_the_closed_hand_touches_a_sphere_on_its_surface(ball_scene) -> None:
    closed = ball_scene.close(ball_scene.hand.neutral_theta(), below(0.06))
    assert closed.reasons == ["contact"] * 3
    assert closed.contacts
    for contact in closed.contacts:
        # Closed form: the sphere's surface and its inward normal.
        assert abs(np.linalg.norm(contact.position) - 0.03) <= 1e-9
        np.testing.assert_allclose(contact.normal, -contact.position / 0.03, atol=1e-9)
        assert contact.finger in (0, 1, 2) and contact.depth >= 1
        assert -1e-3 <= contact.distance <= scene.TOUCH_DISTANCE
    assert closed.penetration <= 1e-3


def test_contacts_on_a_mesh_match_trimesh_signed_distance_and_face_normals(three_finger) -> None:
    box = trimesh.creation.box(extents=[0.05, 0.05, 0.05])
    obj = objects.from_trimesh(box)
    in_scene = scene.Scene(three_finger, obj)
    closed = in_scene.close(three_finger.neutral_theta(), below(0.06))
    assert closed.contacts
    points = np.array([c.position for c in closed.contacts])
    distance = trimesh.proximity.signed_distance(box, points)
    assert np.max(np.abs(distance)) <= 1e-4
    _, _, faces = trimesh.proximity.closest_point(box, points)
    for contact, face in zip(closed.contacts, faces, strict=True):
        np.testing.assert_allclose(contact.normal, -box.face_normals[face], atol=1e-6)


@pytest.mark.parametrize("height", [0.045, 0.06, 0.075])
@pytest.mark.parametrize("limit", [1e-3, 2e-4])
def test_close_never_ends_deeper_than_the_limit(ball_scene, height, limit) -> None:
    closed = ball_scene.close(
        ball_scene.hand.neutral_theta(), below(height), max_penetration=limit
    )
    assert closed.penetration <= limit + 1e-12
    assert set(closed.reasons) <= {"contact", "joint limit", "no progress"}


def test_fingers_that_cannot_reach_stop_at_a_limit_or_for_want_of_progress(three_finger) -> None:
    far = scene.Scene(three_finger, objects.Sphere(0.01))
    # Straight above: each finger straightens toward the ball and can come no closer.
    closed = far.close(three_finger.neutral_theta(), below(0.5))
    assert closed.contacts == [] and set(closed.reasons) == {"no progress"}
    # Far to the side of finger 0: it bends toward the ball until its flexion limit.
    pose = np.eye(4)
    pose[:3, 3] = [-0.5, 0.0, -0.02]
    closed = far.close(three_finger.neutral_theta(), pose)
    assert closed.contacts == [] and closed.reasons[0] == "joint limit"
    assert np.any(np.isclose(closed.theta[:3], three_finger.joint_limits[:3, 1], atol=0.05))


def material_point_velocity(in_scene, theta, pose, body: str, point_world, h=1e-6):
    """Finite differences of a point fixed on a link, through MuJoCo's own kinematics."""
    model, data = in_scene.model, in_scene.data
    identifier = model.body(body).id

    def body_pose(values):
        in_scene.contacts(values, pose)  # places the joints and the object, runs mj_fwdPosition
        return data.xpos[identifier].copy(), data.xmat[identifier].reshape(3, 3).copy()

    position, rotation = body_pose(theta)
    local = rotation.T @ (point_world - position)
    limits = in_scene.hand.joint_limits
    columns = []
    for j in range(theta.size):
        # Central differences; one-sided at a joint limit (the posture may sit on one).
        up = h if theta[j] + h <= limits[j, 1] else 0.0
        down = h if theta[j] - h >= limits[j, 0] else 0.0
        plus, minus = theta.copy(), theta.copy()
        plus[j] += up
        minus[j] -= down
        plus_p, plus_r = body_pose(plus)
        minus_p, minus_r = body_pose(minus)
        columns.append(((plus_p + plus_r @ local) - (minus_p + minus_r @ local)) / (up + down))
    return np.array(columns).T  # (3, N), world frame


def test_hand_jacobian_rows_of_a_mid_link_contact_are_the_links_point_velocity(
    ball_scene,
) -> None:
    hand_model = ball_scene.hand
    pose = below(0.06)
    closed = ball_scene.close(hand_model.neutral_theta(), pose)
    grasp = gk.HandGrasp.from_scene(ball_scene, closed.theta, pose, gk.HardFinger(0.5))
    middle = [
        i for i, (finger, depth) in enumerate(grasp.links) if depth < 3 and finger is not None
    ]
    assert middle, "expected a contact on a proximal link"
    for index in middle:
        contact = grasp.contact_poses[index]
        body = grasp.scene_contacts[index].body
        velocity = material_point_velocity(ball_scene, closed.theta, pose, body, contact[:3, 3])
        expected = contact[:3, :3].T @ velocity  # in the contact frame: the hard finger's rows
        rows = grasp.J_h[3 * index : 3 * index + 3]
        np.testing.assert_allclose(rows, expected, atol=1e-7)


def test_power_grasp_and_pinch_agree_with_force_closure_on_the_same_contacts(ball_scene) -> None:
    """Three fingers wrap a ball; two fingertips of the planar gripper pinch a smaller one."""
    pincher = scene.Scene(hand.models.load("planar_two_finger"), objects.Sphere(0.02))
    cases = [(ball_scene, below(0.06)), (pincher, below(0.09))]
    for model in (gk.HardFinger(0.5), gk.SoftFinger(0.5, 0.005)):
        answers = []
        for in_scene, pose in cases:
            closed = in_scene.close(in_scene.hand.neutral_theta(), pose)
            assert set(closed.reasons) == {"contact"}
            result = scene.evaluate(in_scene, closed.theta, pose, model)
            touching = in_scene.touching(closed.theta, pose)
            direct = gk.Grasp.from_normals(
                np.array([c.position for c in touching]),
                np.array([c.normal for c in touching]),
                model,
            )
            reference = gk.force_closure(direct)
            assert result.closure.status == reference.status
            assert result.closure.verify()
            answers.append(result.closure.is_closure)
        assert answers[0]  # three fingers around a ball close it
    fingers = {c.finger for c in pincher.touching(closed.theta, below(0.09))}
    assert fingers == {0, 1}


def test_evaluation_holds_against_gravity_within_unbounded_limits(ball_scene) -> None:
    pose = below(0.06)
    closed = ball_scene.close(ball_scene.hand.neutral_theta(), pose)
    result = scene.evaluate(ball_scene, closed.theta, pose, gk.HardFinger(0.5), mass=0.2)
    assert result.holds and result.epsilon > 0
    forces = result.hold.forces
    # The forces balance the weight: G x = −w.
    weight = np.r_[0, 0, -9.81 * 0.2, 0, 0, 0]
    np.testing.assert_allclose(result.grasp.grasp.G @ forces.forces, -weight, atol=1e-6)
    np.testing.assert_allclose(result.hold.torques, result.grasp.J_h.T @ forces.forces)
    assert np.all(np.isinf(result.torque_limits))  # the shipped model has no actuators


@pytest.mark.parametrize(
    ("obj", "lowest"),
    [
        (objects.Sphere(0.03), -0.03),
        (objects.Box([0.02, 0.04, 0.1]), -0.05),
        (objects.Cylinder(0.03, 0.1), -0.05),
    ],
    ids=lambda o: type(o).__name__,
)
def test_the_default_palm_pose_is_the_standoff_below_a_primitive(obj, lowest) -> None:
    expected = below(-lowest + PALM_STANDOFF)
    np.testing.assert_allclose(synthesis.default_palm_pose(obj), expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(
        synthesis.default_palm_pose(obj, standoff=0.0), below(-lowest), rtol=0, atol=1e-15
    )


def test_the_default_palm_pose_is_under_a_meshs_centre_of_mass_below_its_lowest_vertex() -> None:
    # A 2 x 4 x 6 cm box moved to (1, −2, 3) cm: centre of mass there, lowest face at z = 0.
    mesh = trimesh.creation.box([0.02, 0.04, 0.06])
    mesh.apply_translation([0.01, -0.02, 0.03])
    pose = synthesis.default_palm_pose(objects.from_trimesh(mesh), standoff=0.01)
    np.testing.assert_allclose(pose[:3, :3], np.eye(3))
    np.testing.assert_allclose(pose[:3, 3], [0.01, -0.02, -0.01], rtol=0, atol=1e-12)
    with pytest.raises(gk.InputError, match="standoff"):
        synthesis.default_palm_pose(objects.Sphere(0.03), standoff=-0.01)


def test_search_finds_force_closure_grasps_best_first_and_is_deterministic(ball_scene) -> None:
    # Unsettled, the search returns its candidates by ε (settled, the steadiest first).
    found = synthesis.hand_search(ball_scene, budget=16, seed=3, top=5, settle=False)
    again = synthesis.hand_search(ball_scene, budget=16, seed=3, top=5, settle=False)
    assert found.evaluations == 16 and len(found.scores) >= 1
    assert np.all(np.diff(found.scores) <= 0)
    assert np.all(found.closure) and np.all(found.penetration <= 1e-3)
    np.testing.assert_allclose(found.scores, again.scores)
    for grasp, score in zip(found.grasps, found.scores, strict=True):
        assert gk.quality.epsilon(grasp.grasp, cone="exact") == pytest.approx(score, rel=1e-6)


def test_the_open_hand_stops_on_the_near_side_of_a_thin_rod(three_finger) -> None:
    # The open fingers straddle an 8 mm rod without touching it, so a bisection over the
    # whole approach line finds the hand clear beyond it, on the far side (as the first
    # version did). The approach must stop where a link first comes within the clearance,
    # with the hand clear all the way back out.
    rod = scene.Scene(three_finger, objects.Box([0.008, 0.2, 0.008]))
    opening = three_finger.neutral_theta()
    tips = tips_in_palm(rod.hand, opening)
    centre, reach = tips.mean(axis=0), float(np.max(np.linalg.norm(tips, axis=1)))
    axis = centre / np.linalg.norm(centre)
    point, normal = np.array([0.0, 0.0, -0.004]), np.array([0.0, 0.0, 1.0])
    for roll in (0.0, 1.0, 2.5):
        rotation = approach.palm_rotation(axis, normal, roll)
        pose = approach.backed_off(
            rod, opening, rotation, centre, reach=reach, point=point, normal=normal
        )
        assert pose is not None
        for back in np.arange(0.0, 0.3, approach.APPROACH_STEP / 2):
            out = pose.copy()
            out[:3, 3] -= back * normal
            assert not rod.finger_distances(opening, out), back  # clear on the way out
        closer = pose.copy()
        closer[:3, 3] += 1e-3 * normal
        assert rod.finger_distances(opening, closer)  # 1 mm further in meets the rod
        grasp_centre = pose[:3, :3] @ centre + pose[:3, 3]  # on the approach line
        assert np.linalg.norm(np.cross(grasp_centre - point, normal)) < 1e-9


def test_a_non_convex_mesh_is_decomposed_once_and_cached(three_finger, tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPKIT_CACHE", str(tmp_path))
    ell = trimesh.creation.annulus(r_min=0.015, r_max=0.03, height=0.02)
    mesh = objects.from_trimesh(ell)
    pieces = scene.convex_pieces(mesh)
    assert len(pieces) > 1
    for vertices, faces in pieces:
        piece = trimesh.Trimesh(vertices, faces)
        assert piece.is_convex or trimesh.convex.is_convex(piece.convex_hull)
    cached = list((tmp_path / "coacd").iterdir())
    assert len(cached) == 1

    def fail(*args, **kwargs):
        raise AssertionError("CoACD ran again instead of reading the cache")

    import coacd

    monkeypatch.setattr(coacd, "run_coacd", fail)
    again = scene.convex_pieces(mesh)
    assert len(again) == len(pieces)
    in_scene = scene.Scene(three_finger, mesh)
    body = in_scene.model.body(scene.OBJECT_BODY).id
    assert np.count_nonzero(in_scene.model.geom_bodyid == body) == len(pieces)


@needs_gym
def test_shadow_hand_contacts_and_torque_limits_from_its_file() -> None:
    shadow = hand.load(GYM / "hand" / "reach.xml")
    in_scene = scene.Scene(shadow, objects.Sphere(0.035))
    model = mujoco.MjModel.from_xml_path(str(GYM / "hand" / "reach.xml"))
    limits = scene.torque_limits(in_scene)
    for index, name in enumerate(shadow.joint_names):
        joint = model.joint(name).id
        direct = [
            a
            for a in range(model.nu)
            if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
            and model.actuator_trnid[a, 0] == joint
            and model.actuator_forcelimited[a]
        ]
        if direct:
            span = sum(model.actuator_gear[a, 0] * model.actuator_forcerange[a] for a in direct)
            np.testing.assert_allclose(limits[index], [span.min(), span.max()])
    # Searched grasps from the Shadow hand's pre-grasp (open fingers, opposed thumb, palm normal
    # −y): the best force closure, every contact on the ball's surface, none deeper than the
    # limit.
    # 16 candidates, not fewer: before the first closure the search ranks near misses by their
    # least closing μ, found to 5 % (MISS_TOL), so which near misses lead the cross-entropy
    # phase of a tiny budget turns on rounding; 16 found closure for every seed tried (0-3).
    opening = shadow_pregrasp(shadow)
    found = synthesis.hand_search(
        in_scene,
        budget=16,
        seed=0,
        top=3,
        theta0=opening,
        approach=(0.0, -1.0, 0.0),
    )
    assert found.grasps and found.closure[0] and np.all(found.penetration <= 1e-3)
    for grasp in found.grasps:
        assert {c.finger for c in grasp.scene_contacts} - {None}  # fingers, not only the palm
        for contact in grasp.scene_contacts:
            assert abs(np.linalg.norm(contact.position) - 0.035) <= 1e-9
            assert contact.distance >= -1e-3
    # J_h of the real hand (coupled distal joints included) against MuJoCo finite differences.
    grasp, pose = found.grasps[0], found.palm_poses[0]
    for index, contact in enumerate(grasp.scene_contacts):
        velocity = material_point_velocity(
            in_scene, grasp.theta, pose, contact.body, grasp.contact_poses[index][:3, 3]
        )
        expected = grasp.contact_poses[index][:3, :3].T @ velocity
        np.testing.assert_allclose(grasp.J_h[3 * index : 3 * index + 3], expected, atol=1e-6)


@needs_gym
def test_shadow_hand_contacts_on_a_mesh_match_trimesh() -> None:
    # The real hand on a mesh: every contact of its searched grasps lies on the mesh (trimesh's
    # signed distance) with the face's inward normal.
    shadow = hand.load(GYM / "hand" / "reach.xml")
    box = trimesh.creation.box(extents=[0.06, 0.05, 0.07])
    in_scene = scene.Scene(shadow, objects.from_trimesh(box))
    opening = shadow_pregrasp(shadow)
    found = synthesis.hand_search(
        in_scene,
        budget=3,
        seed=0,
        top=3,
        theta0=opening,
        approach=(0.0, -1.0, 0.0),
    )
    contacts = [c for grasp in found.grasps for c in grasp.scene_contacts]
    assert len(contacts) >= 3 and {c.finger for c in contacts} - {None}
    points = np.array([c.position for c in contacts])
    assert np.max(np.abs(trimesh.proximity.signed_distance(box, points))) <= 1e-4
    _, _, faces = trimesh.proximity.closest_point(box, points)
    for contact, face in zip(contacts, faces, strict=True):
        np.testing.assert_allclose(contact.normal, -box.face_normals[face], atol=1e-6)


def test_bad_scene_input_is_refused_by_name(three_finger, ball_scene) -> None:
    unsourced = hand.Hand(three_finger.fingers)  # built in code: no file to put in a scene
    with pytest.raises(gk.InputError, match="hand"):
        scene.Scene(unsourced, objects.Sphere(0.03))
    with pytest.raises(gk.InputError, match="obj"):
        scene.Scene(three_finger, "sphere")
    with pytest.raises(gk.InputError, match="no link of the hand touches"):
        gk.HandGrasp.from_scene(
            ball_scene, three_finger.neutral_theta(), below(0.5), gk.HardFinger(0.5)
        )
    with pytest.raises(gk.InputError, match="theta"):
        ball_scene.contacts(np.full(three_finger.num_joints, 9.0), below(0.06))
    with pytest.raises(gk.InputError, match="palm_pose"):
        ball_scene.contacts(three_finger.neutral_theta(), np.ones((4, 4)))
    with pytest.raises(gk.InputError, match="max_penetration"):
        ball_scene.close(three_finger.neutral_theta(), below(0.06), max_penetration=-1.0)
    with pytest.raises(gk.InputError, match="direction"):
        ball_scene.close(three_finger.neutral_theta(), below(0.06), direction=np.ones(2))
    with pytest.raises(gk.InputError, match="refine"):
        synthesis.hand_search(ball_scene, budget=2, refine=1.0)
