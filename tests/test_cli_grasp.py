"""``graspkit grasp HAND OBJECT``: a hand closes on an object; the report equals the library's."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

import graspkit as gk
from graspkit import hand, objects, scene, synthesis
from graspkit.cli import main
from graspkit.defaults import MAX_PENETRATION, OBJECT_MASS, PALM_STANDOFF

PALM = np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -0.06], [0, 0, 0, 1]])
"""The default palm pose under a sphere of radius 3 cm: 3 cm below its lowest point."""


def run(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def run_json(capsys, *argv: str) -> dict:
    status, out, err = run(capsys, *argv, "--json")
    assert status == 0, err
    return json.loads(out)


@pytest.fixture(scope="module")
def library():
    """The same grasp through the library: close at the default pose, then evaluate."""
    h = hand.models.load("three_finger")
    s = scene.Scene(h, objects.Sphere(0.03))
    closed = s.close(h.neutral_theta(), PALM)
    evaluation = scene.evaluate(s, closed.theta, PALM, gk.HardFinger(0.5))
    return s, closed, evaluation


def test_the_default_palm_pose_is_the_librarys():
    assert np.allclose(synthesis.default_palm_pose(objects.Sphere(0.03)), PALM)


def test_the_penetration_limit_and_mass_are_one_default_for_the_command_and_the_library():
    import inspect

    from graspkit.cli import _parser

    args = _parser().parse_args(["grasp", "three_finger", "sphere:0.03"])
    assert args.max_penetration == MAX_PENETRATION
    for function in (scene.Scene.close, synthesis.hand_search):
        default = inspect.signature(function).parameters["max_penetration"].default
        assert default == MAX_PENETRATION
    assert args.mass == OBJECT_MASS
    for function in (scene.evaluate, synthesis.hand_search):
        assert inspect.signature(function).parameters["mass"].default == OBJECT_MASS


def test_text_report_closes_to_force_closure(capsys):
    status, out, err = run(capsys, "grasp", "three_finger", "sphere:0.03")
    assert status == 0, err
    assert "Force closure (exact cones): yes" in out
    assert "certificate verified independently: yes" in out
    assert "fingers stopped on: 0 contact, 1 contact, 2 contact" in out
    assert "position (0, 0, -0.06) m" in out
    for heading in ("Contacts (object frame, per link)", "Epsilon (L1", "Hold against", "Pen"):
        assert heading in out
    for name in hand.models.load("three_finger").joint_names:
        assert name in out


def test_json_numbers_are_the_librarys(capsys, library):
    s, closed, evaluation = library
    report = run_json(capsys, "grasp", "three_finger", "sphere:0.03")
    assert np.allclose(report["palm_pose"], PALM)
    assert report["palm_quaternion"] == [1.0, 0.0, 0.0, 0.0]
    assert np.allclose(report["theta"], closed.theta)
    assert report["closing"] == closed.reasons
    assert report["closure"]["status"] == "force closure" and report["closure"]["is_closure"]
    assert report["closure"]["verified"]
    assert report["closure"]["margin"] == pytest.approx(evaluation.closure.margin)
    assert report["epsilon"] == pytest.approx(evaluation.epsilon, rel=1e-9)
    assert report["penetration"] == pytest.approx(evaluation.penetration)
    assert report["hold"]["feasible"] and report["holds"]
    assert np.allclose(report["hold"]["torques"], evaluation.hold.torques)
    assert np.allclose(report["hold"]["forces"], evaluation.hold.forces.forces)
    contacts = evaluation.grasp.scene_contacts
    assert [c["body"] for c in report["contacts"]] == [c.body for c in contacts]
    assert [c["finger"] for c in report["contacts"]] == [c.finger for c in contacts]
    for row, contact in zip(report["contacts"], contacts, strict=True):
        assert row["distance"] == pytest.approx(contact.distance)
        assert np.allclose(row["position"], contact.position)
        assert np.allclose(row["normal"], contact.normal)
    assert report["links"] == {c.body: 1 for c in contacts}
    joints = report["hold"]["joints"]
    assert [j["name"] for j in joints] == list(s.hand.joint_names)
    assert all(j["lower"] is None and j["upper"] is None and j["within"] for j in joints)
    assert "text" not in report


def test_explicit_pose_theta_and_no_close_give_the_same_grasp(capsys, library):
    _, closed, evaluation = library
    theta = ",".join(f"{v:.17g}" for v in closed.theta)
    # A rounded unit quaternion is normalised (a length of 2 is refused: test_bad_input_cli).
    pose = ["0", "0", "-0.06", "1.0004", "0", "0", "0"]
    report = run_json(
        capsys, "grasp", "three_finger", "sphere:0.03", "--palm-pose", *pose, "--theta", theta,
        "--no-close",
    )  # fmt: skip
    assert report["closing"] is None
    assert report["palm_quaternion"] == [1.0, 0.0, 0.0, 0.0]
    assert report["epsilon"] == pytest.approx(evaluation.epsilon, rel=1e-9)
    assert np.allclose(report["hold"]["torques"], evaluation.hold.torques)


def test_contact_model_mu_and_mass_reach_the_library(capsys, library):
    s, closed, _ = library
    report = run_json(
        capsys, "grasp", "three_finger", "sphere:0.03", "--model", "soft", "--mu", "0.8",
        "--gamma", "0.002", "--mass", "0.3",
    )  # fmt: skip
    expected = scene.evaluate(s, closed.theta, PALM, gk.SoftFinger(0.8, 0.002), mass=0.3)
    assert report["epsilon"] == pytest.approx(expected.epsilon, rel=1e-9)
    assert np.allclose(report["hold"]["torques"], expected.hold.torques)
    assert report["hold"]["mass"] == 0.3


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_out_writes_the_contacts_table(capsys, tmp_path: Path, suffix: str, library):
    contacts = library[2].grasp.scene_contacts
    path = tmp_path / f"contacts{suffix}"
    status, _, err = run(capsys, "grasp", "three_finger", "sphere:0.03", "--out", str(path))
    assert status == 0, err
    if suffix == ".csv":
        with path.open(newline="") as stream:
            rows = list(csv.DictReader(stream))
    else:
        document = json.loads(path.read_text())
        rows = document["rows"]
        assert document["metadata"]["hand"] == "three_finger"
    assert [r["body"] for r in rows] == [c.body for c in contacts]
    assert [int(r["finger"]) for r in rows] == [c.finger for c in contacts]
    for row, contact in zip(rows, contacts, strict=True):
        assert float(row["distance"]) == pytest.approx(contact.distance, rel=1e-9)
        xyz = [float(row[f"p_{a}"]) for a in "xyz"]
        assert np.allclose(xyz, contact.position)


def test_plot_draws_the_hand_grasp(capsys, tmp_path: Path):
    path = tmp_path / "grasp.png"
    status, _, err = run(capsys, "grasp", "three_finger", "sphere:0.03", "--plot", str(path))
    assert status == 0, err
    assert path.stat().st_size > 10_000


def test_primitives_and_a_mesh_file(capsys, tmp_path: Path):
    import trimesh

    box = run_json(capsys, "grasp", "three_finger", "box:0.05,0.05,0.05")
    assert box["closure"]["is_closure"]
    assert np.allclose(box["palm_position"], [0, 0, -0.025 - PALM_STANDOFF])
    cylinder = run_json(capsys, "grasp", "three_finger", "cylinder:0.03,0.1")
    assert np.allclose(cylinder["palm_position"], [0, 0, -0.05 - PALM_STANDOFF])
    mesh = tmp_path / "ball.stl"
    trimesh.creation.icosphere(3, 0.03).export(mesh)
    ball = run_json(capsys, "grasp", "three_finger", str(mesh))
    assert ball["object"] == str(mesh)
    assert ball["closure"]["is_closure"]
    assert len(ball["contacts"]) > 0


LIMITED = """
  <actuator>
    <motor joint="f0_flex0" gear="2" ctrlrange="-0.001 0.001" ctrllimited="true"/>
    <motor joint="f1_flex0" forcerange="-1 1" forcelimited="true"/>
  </actuator>
</mujoco>"""


def test_a_model_file_and_its_torque_limits(capsys, tmp_path: Path):
    source = Path(hand.models.load("three_finger").source).read_text()
    path = tmp_path / "limited.xml"
    path.write_text(source.replace("</mujoco>", LIMITED))
    report = run_json(capsys, "grasp", str(path), "sphere:0.03")
    h = hand.load(path)
    s = scene.Scene(h, objects.Sphere(0.03))
    closed = s.close(h.neutral_theta(), PALM)
    expected = scene.evaluate(s, closed.theta, PALM, gk.HardFinger(0.5))
    joints = {j["name"]: j for j in report["hold"]["joints"]}
    assert joints["f0_flex0"]["lower"] == pytest.approx(-0.002)
    assert joints["f0_flex0"]["upper"] == pytest.approx(0.002)
    assert joints["f1_flex0"]["upper"] == pytest.approx(1.0)
    assert [j["within"] for j in report["hold"]["joints"]] == expected.within_limits.tolist()
    assert not joints["f0_flex0"]["within"]  # |torque| ≈ 0.03 N m > 0.002
    assert report["holds"] is False
    status, out, _ = run(capsys, "grasp", str(path), "sphere:0.03")
    assert status == 0 and "some torque too large" in out


@pytest.mark.parametrize(
    ("argv", "names"),
    [
        (["nohand", "sphere:0.03"], "nohand"),
        (["three_finger", "cone:0.1"], "OBJECT"),
        (["three_finger", "sphere:0"], "OBJECT"),
        (["three_finger", "sphere:a"], "OBJECT"),
        (["three_finger", "box:0.1,0.1"], "OBJECT"),
        (["three_finger", "missing.stl"], "OBJECT"),
        (["three_finger", "sphere:0.03", "--palm-pose", *["0"] * 7], "--palm-pose"),
        (["three_finger", "sphere:0.03", "--palm-pose", "0", "0", "-0.06"], "--palm-pose"),
        (["three_finger", "sphere:0.03", "--theta", "1,2"], "--theta"),
        (["three_finger", "sphere:0.03", "--theta", "9,9,9,9,9,9,9,9,9"], "--theta"),
        (["three_finger", "sphere:0.03", "--no-close"], "--palm-pose"),
        (["three_finger", "sphere:0.03", "--mu", "-1"], "--mu"),
        (["three_finger", "sphere:0.03", "--model", "sticky"], "--model"),
        (["three_finger", "sphere:0.03", "--budget", "5"], "--budget"),
        (["three_finger", "sphere:0.03", "--approach", "0", "0", "1"], "--approach"),
        (["three_finger", "sphere:0.03", "--search", "--approach", "0", "0", "0"], "approach"),
        (["three_finger", "sphere:0.03", "--out", "table.txt"], "--out"),
        (["three_finger", "sphere:0.03", "--plot", "no/such/dir/a.png"], "--plot"),
        (["three_finger", "sphere:0.03", "--palm", "palm"], "--palm"),
    ],
)  # fmt: skip
def test_bad_input_is_one_line_and_exit_2(capsys, argv: list[str], names: str):
    status, out, err = run(capsys, "grasp", *argv)
    assert status == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("graspkit: error: ")
    assert names in lines[0]


def test_help_says_closing_is_the_default(capsys):
    status, out, _ = run(capsys, "grasp", "--help")
    assert status == 0
    assert "--no-close" in out and "closes on the object" in " ".join(out.split())
    assert "sphere:R" in out and "--palm-pose" in out


@pytest.mark.skipif(
    not hasattr(synthesis, "hand_search"), reason="graspkit.synthesis.hand_search not there yet"
)
def test_search_reports_the_best_grasp_of_hand_search(capsys, tmp_path: Path):
    report = run_json(
        capsys, "grasp", "three_finger", "sphere:0.03", "--search", "--budget", "12", "--top",
        "3", "--seed", "1",
    )  # fmt: skip
    h = hand.models.load("three_finger")
    s = scene.Scene(h, objects.Sphere(0.03))
    found = synthesis.hand_search(s, budget=12, seed=1, top=3)
    assert len(report["search"]) == len(found.scores) <= 3
    assert [r["score"] for r in report["search"]] == pytest.approx(list(found.scores))
    assert np.allclose(report["palm_pose"], found.palm_poses[0])
    assert np.allclose(report["theta"], found.thetas[0])
    assert report["epsilon"] == pytest.approx(found.scores[0], rel=1e-6)
    status, out, err = run(
        capsys, "grasp", "three_finger", "sphere:0.03", "--search", "--budget", "12", "--top", "3",
        "--seed", "1",
    )  # fmt: skip
    assert status == 0, err
    assert "Best" in out and "after 12 evaluations" in out


def test_search_takes_the_opening_posture_and_the_approach(capsys):
    h = hand.models.load("three_finger")
    opening = np.clip(h.neutral_theta() - 0.2, h.joint_limits[:, 0], h.joint_limits[:, 1])
    report = run_json(
        capsys, "grasp", "three_finger", "sphere:0.03", "--search", "--budget", "6", "--top",
        "2", "--theta", ",".join(f"{v:.17g}" for v in opening), "--approach", "0", "0", "1",
    )  # fmt: skip
    s = scene.Scene(h, objects.Sphere(0.03))
    found = synthesis.hand_search(s, budget=6, top=2, theta0=opening, approach=(0, 0, 1))
    assert [r["score"] for r in report["search"]] == pytest.approx(list(found.scores))
    assert np.allclose(report["palm_pose"], found.palm_poses[0])
