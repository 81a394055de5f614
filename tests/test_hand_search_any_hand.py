"""The hand search on any hand: inferred priors, self-penetration, the Gauss–Newton refinement
against finite differences, validated grasps and the motion they replay."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import graspkit as gk
from graspkit import hand, objects, scene, sim, synthesis
from graspkit.scene._hand_file import reference_posture
from graspkit.sim.hand_world import HandWorld
from graspkit.sim.postures import clip_to_limits, pregrasp_posture
from graspkit.synthesis import approach, palm_search, screening
from graspkit.synthesis.hand_priors import hand_priors, tips_in_palm
from graspkit.synthesis.refinement import GraspRefiner, _moved
from tests.test_hand_real import ALLEGRO, SHADOW_REACH

THREE = hand.models.load("three_finger")


def test_three_finger_priors_have_the_closed_forms_of_its_symmetry() -> None:
    # Three identical fingers at 120° about the palm's z: the grasp centre and the approach lie
    # on that axis, every abduction is a spread (sign 0, mid-range), and the opening posture
    # puts every fingertip farther from the axis than at mid-range.
    # (To 1e-6: the file writes the fingers' 120° placements to its own few decimals.)
    priors = hand_priors(THREE)
    np.testing.assert_allclose(priors.approach, [0.0, 0.0, 1.0], atol=1e-6)
    np.testing.assert_allclose(priors.centre[:2], 0.0, atol=1e-6)
    abduct = [i for i, n in enumerate(THREE.joint_names) if "abduct" in n]
    assert np.all(priors.closing[abduct] == 0)
    np.testing.assert_allclose(priors.opening[abduct], THREE.neutral_theta()[abduct])
    radius = lambda theta: np.linalg.norm(tips_in_palm(THREE, theta)[:, :2], axis=1)  # noqa: E731
    assert np.all(radius(priors.opening) > radius(THREE.neutral_theta()) + 1e-3)
    assert priors.pads == tuple(f.name for f in THREE.fingers)  # the tips' bodies


def test_two_straight_fingers_close_toward_each_other() -> None:
    # The planar two-finger hand: fingers at x = ±3 cm pointing along +z, hinges about +y. Their
    # tips point at the point beyond the centre, so each is judged toward the centre: the left
    # finger's joints close with +θ (z turns toward +x), the right finger's with −θ, and the
    # opening posture spreads them halfway to their limits.
    planar = hand.models.load("planar_two_finger")
    priors = hand_priors(planar)
    np.testing.assert_allclose(priors.approach, [0.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_array_equal(priors.closing, [1.0, 1.0, -1.0, -1.0])
    np.testing.assert_allclose(priors.opening, [-0.785, -0.785, 0.785, 0.785])


@pytest.mark.skipif(SHADOW_REACH is None, reason="needs gymnasium-robotics (the test extra)")
def test_shadow_priors_face_the_palm_and_open_the_fingers() -> None:
    # The Shadow hand's palm faces its −y with the fingers along +z (the file's frames): the
    # inferred approach is within 10° of −y; every finger flexion joint closes with +θ and the
    # opening posture is between its lower limit and mid-range.
    shadow = hand.load(SHADOW_REACH)
    priors = hand_priors(shadow)
    assert np.degrees(np.arccos(priors.approach @ [0.0, -1.0, 0.0])) < 10.0
    for name in ("FF", "MF", "RF", "LF"):
        for joint in (2, 1):
            index = shadow.joint_names.index(f"robot0:{name}J{joint}")
            low, high = shadow.joint_limits[index]
            assert priors.closing[index] == 1
            assert low < priors.opening[index] < 0.5 * (low + high)
    # Overrides are taken as they are.
    given = synthesis.hand_priors(shadow, shadow.neutral_theta(), (0.0, 0.0, 2.0))
    np.testing.assert_allclose(given.approach, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(given.opening, shadow.neutral_theta())


@pytest.mark.skipif(SHADOW_REACH is None, reason="needs gymnasium-robotics (the test extra)")
def test_self_penetration_finds_crossed_fingers_and_nothing_at_rest() -> None:
    shadow = hand.load(SHADOW_REACH)
    in_scene = scene.Scene(shadow, objects.Sphere(0.03))
    rest = reference_posture(shadow)
    assert in_scene.self_penetration(rest, np.eye(4)) == 0.0
    crossed = rest.copy()  # the fore and middle fingers spread toward each other
    crossed[shadow.joint_names.index("robot0:FFJ3")] = -0.349
    crossed[shadow.joint_names.index("robot0:MFJ3")] = 0.349
    depth = in_scene.self_penetration(crossed, np.eye(4))
    assert depth > 1e-3
    _, pair = in_scene.self_collider.penetration(crossed)
    assert "ffproximal" in pair or "ffknuckle" in pair or "ffmiddle" in pair
    # MuJoCo's own answer on the hand's file alone agrees on the deepest pair's depth.
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(SHADOW_REACH))
    data = mujoco.MjData(model)
    for name, value in shadow.file_positions(crossed).items():
        data.qpos[model.joint(name).qposadr[0]] = value
    mujoco.mj_forward(model, data)
    names = [
        [model.body(model.geom_bodyid[g]).name for g in (c.geom1, c.geom2)]
        for c in data.contact[: data.ncon]
    ]
    deepest = max(
        (
            -c.dist
            for c, pair in zip(data.contact[: data.ncon], names, strict=True)
            if all(n.startswith("robot0:") for n in pair)
        ),
        default=0.0,
    )
    assert depth == pytest.approx(deepest, abs=1e-6)


@pytest.mark.skipif(ALLEGRO is None, reason="needs example-robot-data (the test extra)")
def test_link_pairs_overlapping_at_rest_are_part_of_the_model() -> None:
    # The URDF Allegro hand's thumb base sinks 6.8 mm into the palm at every posture: the pair
    # is left out (as MuJoCo leaves a parent and its child), the thumb tip in the palm is not.
    allegro = hand.load(ALLEGRO)
    in_scene = scene.Scene(allegro, objects.Sphere(0.03))
    assert ("palm_link", "link_13.0") in in_scene.self_collider.built_in
    assert in_scene.self_penetration(reference_posture(allegro), np.eye(4)) == 0.0
    closed = allegro.joint_limits[:, 1]
    assert in_scene.self_penetration(closed, np.eye(4)) > 1e-2


def _start(in_scene, priors, seed: int):
    points, normals = in_scene.object.sample_surface(1, seed=seed)
    rotation = approach.palm_rotation(priors.approach, normals[0], 0.4)
    reach = float(np.max(np.linalg.norm(tips_in_palm(in_scene.hand, priors.opening), axis=1)))
    return approach.backed_off(
        in_scene,
        priors.opening,
        rotation,
        priors.centre,
        reach=reach,
        point=points[0],
        normal=normals[0],
    )


def test_refinement_jacobian_matches_finite_differences() -> None:
    # Part way through a refinement (pads near, some touching), every residual's row against
    # central differences of the residuals in θ and in the object's twist (v, ω).
    ball = objects.Sphere(0.035)
    in_scene = scene.Scene(THREE, ball)
    priors = hand_priors(THREE)
    refiner = GraspRefiner(in_scene, priors)
    start = _start(in_scene, priors, seed=4)
    partway = refiner.refine(priors.opening, start, iterations=4)
    theta, pose = partway.theta, in_scene.object_pose(partway.palm_pose)
    rows = refiner._collect(theta, pose)[0]
    analytic = refiner._jacobian(theta, pose, rows)
    count, step = THREE.num_joints, 1e-6
    numeric = np.zeros_like(analytic)
    for column in range(count + 6):
        delta = np.zeros(count + 6)
        delta[column] = step

        def residuals(sign: float, delta: np.ndarray = delta) -> np.ndarray:
            moved = _moved(
                pose,
                sign * delta[count : count + 3],
                sign * delta[count + 3 :],
                ball.center_of_mass,
            )
            return refiner._collect(theta + sign * delta[:count], moved)[0].vector

        numeric[:, column] = (residuals(1.0) - residuals(-1.0)) / (2.0 * step)
    assert len(rows.values) > 3  # pads and penetrations both
    np.testing.assert_allclose(analytic, numeric, atol=1e-5)


def test_refinement_puts_every_pad_on_the_ball_with_nothing_inside() -> None:
    ball = objects.Sphere(0.035)
    in_scene = scene.Scene(THREE, ball)
    priors = hand_priors(THREE)
    refined = GraspRefiner(in_scene, priors).refine(priors.opening, _start(in_scene, priors, 4))
    assert np.all(np.abs(refined.pad_gaps) <= 3e-4)
    assert refined.penetration <= 3e-4 and refined.self_penetration == 0.0
    touching = {c.finger for c in in_scene.touching(refined.theta, refined.palm_pose)}
    assert touching == {0, 1, 2}


def _check_motion(found, in_scene, protocol) -> None:
    """Every returned grasp's postures: clear of the object and of the hand itself."""
    for grasp, pre, theta, squeeze, pose in zip(
        found.grasps, found.pregrasps, found.thetas, found.squeezes, found.palm_poses, strict=True
    ):
        for posture in (pre, theta, squeeze):
            assert in_scene.self_penetration(posture, pose) <= 1e-3
        for posture in (pre, theta):
            deepest = min(in_scene.finger_distances(posture, pose).values(), default=np.inf)
            assert deepest >= -1e-3
        # The pre-grasp backs the contacts off by the flexing joints the servos can turn only,
        # swinging none of them more than OPENING_SWING.
        world = HandWorld(in_scene.hand, in_scene.object, protocol)
        flexing = (hand_priors(in_scene.hand).closing != 0) & world.movable()
        expected = pregrasp_posture(
            grasp, in_scene.object_pose(pose), protocol.pregrasp_distance, flexing
        )
        swing = np.max(np.abs(expected - theta))
        if swing > palm_search.OPENING_SWING:
            expected = theta + (expected - theta) * (palm_search.OPENING_SWING / swing)
        # The settling may have chosen to start at the grasp instead.
        assert np.allclose(pre, expected) or np.array_equal(pre, theta)
        np.testing.assert_allclose(pre[~flexing], theta[~flexing], atol=1e-12)
        grip = dataclasses.replace(protocol, grip_force=palm_search.GRIP_FORCE)
        pressing = sim.pressing_posture(grasp, grip)
        bodex = clip_to_limits(in_scene.hand, 2 * theta - pre)
        shares = [
            clip_to_limits(in_scene.hand, theta + s * (full - theta))
            for s in palm_search.SQUEEZE_SHARES
            for full in (pressing, bodex)
        ]
        assert any(np.allclose(squeeze, s, atol=1e-9) for s in shares)


@pytest.mark.parametrize(
    "name",
    [
        "three_finger",
        pytest.param(
            "shadow",
            marks=pytest.mark.skipif(
                SHADOW_REACH is None, reason="needs gymnasium-robotics (the test extra)"
            ),
        ),
        pytest.param(
            "allegro",
            marks=pytest.mark.skipif(
                ALLEGRO is None, reason="needs example-robot-data (the test extra)"
            ),
        ),
    ],
)
def test_validated_search_on_a_sphere_returns_held_grasps_whose_motion_replays(
    name: str, tmp_path
) -> None:
    h = {"three_finger": THREE, "shadow": SHADOW_REACH, "allegro": ALLEGRO}[name]
    h = h if isinstance(h, hand.Hand) else hand.load(h)
    in_scene = scene.Scene(h, objects.Sphere(0.04))
    protocol = sim.DexGraspBench()
    found = synthesis.hand_search(in_scene, 8, top=3, seed=0, validate=True, workers=1)
    assert len(found.grasps) >= 1 and found.simulated >= len(found.grasps)
    assert found.held >= len(found.grasps) and 0 < found.held_share <= 1
    assert np.all(found.simulation.success)
    _check_motion(found, in_scene, protocol)
    # The motion as the benchmark stores it (the returned postures) replays to the same answer.
    records = found.records()
    for record, pre, squeeze in zip(records, found.pregrasps, found.squeezes, strict=True):
        np.testing.assert_array_equal(record.pregrasp, pre)
        np.testing.assert_array_equal(record.squeeze, squeeze)
    with pytest.raises(gk.InputError, match="squeeze"):
        sim.BenchmarkGrasp.from_hand_grasp(found.grasps[0], squeeze=h.joint_limits[:, 1] + 1.0)
    files = sim.write_dexgraspbench(records, tmp_path)
    again = sim.evaluate(
        [sim.read_dexgraspbench(f, h)[0] for f in files], protocol=protocol, workers=1
    )
    assert np.all(again.success)


def test_unvalidated_search_returns_the_motion_too_and_method_close_is_kept() -> None:
    in_scene = scene.Scene(THREE, objects.Sphere(0.04))
    found = synthesis.hand_search(in_scene, 6, top=3, seed=1)
    assert found.simulation is None and found.simulated == 0 and np.isnan(found.held_share)
    _check_motion(found, in_scene, sim.DexGraspBench())
    closed = synthesis.hand_search(in_scene, 6, top=3, seed=1, method="close")
    assert len(closed.grasps) >= 1 and closed.pregrasps.shape == closed.thetas.shape
    with pytest.raises(Exception, match="method"):
        synthesis.hand_search(in_scene, 6, method="anneal")


def _with_joint_friction(tmp_path, frictions: dict[str, float]):
    """The three-finger hand with friction loss (N m) on some joints, loaded from a copy."""
    text = (hand.models.path("three_finger")).read_text()
    for joint, friction in frictions.items():
        text = text.replace(f'name="{joint}"', f'name="{joint}" frictionloss="{friction}"', 1)
    path = tmp_path / "three_finger_friction.xml"
    path.write_text(text)
    return hand.load(path)


def test_joints_whose_friction_the_servos_cannot_beat_start_at_the_grasp(tmp_path) -> None:
    # DexGraspBench's servos push at most 3 N m (gear 1): friction loss 3.1 holds a joint,
    # 2.9 does not. The search's pre-grasp leaves the held joint at its grasp value.
    stiff = _with_joint_friction(tmp_path, {"f0_flex0": 3.1, "f1_flex0": 2.9})
    ball = objects.Sphere(0.04)
    movable = HandWorld(stiff, ball, sim.DexGraspBench()).movable()
    expected = np.array([name != "f0_flex0" for name in stiff.joints.independent])
    np.testing.assert_array_equal(movable, expected)
    assert HandWorld(THREE, ball, sim.DexGraspBench()).movable().all()
    # Under the file's own gains the added servos are not force-limited: every joint moves.
    assert HandWorld(stiff, ball, sim.DexGraspBench(gains="file")).movable().all()
    in_scene = scene.Scene(stiff, ball)
    found = synthesis.hand_search(in_scene, 6, top=3, seed=1, settle=False)  # the pre-grasps
    assert len(found.grasps) >= 1
    held = list(stiff.joints.independent).index("f0_flex0")
    np.testing.assert_allclose(found.pregrasps[:, held], found.thetas[:, held], atol=1e-12)
    assert np.any(found.pregrasps != found.thetas)
    _check_motion(found, in_scene, sim.DexGraspBench())


def test_settling_keeps_the_ranked_candidates_whose_staging_holds_with_that_motion() -> None:
    in_scene = scene.Scene(THREE, objects.Sphere(0.04))
    protocol = sim.DexGraspBench()
    ranked = synthesis.hand_search(in_scene, 8, top=8, seed=2, settle=False)
    assert ranked.settled == 0
    found = synthesis.hand_search(in_scene, 8, top=3, seed=2, workers=1)
    assert 1 <= len(found.grasps) <= 3 and found.settled >= len(found.grasps)
    # The settled grasps are the ranking's, each with a motion that held, the steadiest first:
    # force closure first, then the least motion of the object in its settling.
    order = [
        next(i for i, pose in enumerate(ranked.palm_poses) if np.allclose(pose, kept))
        for kept in found.palm_poses
    ]
    np.testing.assert_allclose(found.thetas, ranked.thetas[order])
    staged = sim.evaluate(found.records(), protocol=screening.settling(protocol), workers=1)
    assert np.all(staged.success)
    motion = np.maximum(
        staged.displacement[:, 0] / protocol.max_displacement,
        staged.rotation[:, 0] / protocol.max_rotation,
    )
    steadiness = list(zip(~found.closure, motion, strict=True))
    assert steadiness == sorted(steadiness)
    # It settled candidates until SETTLE_POOL times the 3 wanted had passed, or all of them.
    assert found.settled >= min(len(ranked.grasps), screening.SETTLE_POOL * 3)
    _check_motion(found, in_scene, protocol)
    assert screening.settling(protocol).disturbances == ((0.0,) * 6,)
    assert screening.settling(protocol).hold_steps == protocol.check_every
