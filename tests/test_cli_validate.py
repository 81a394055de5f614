"""``graspkit validate FILE``: grasps replayed in MuJoCo; the numbers are ``sim.evaluate``'s."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

import graspkit as gk
from graspkit import hand, objects, scene, sim
from graspkit.cli import main
from tests.test_cli_grasp import run, run_json

ANGLES = 2 * np.pi * np.arange(3) / 3


def spec_file(tmp_path: Path, model: str, name: str = "three fingers") -> Path:
    """Three contacts at 120° on the equator of a sphere of radius 3 cm, normals inward."""
    points = 0.03 * np.stack([np.cos(ANGLES), np.sin(ANGLES), 0 * ANGLES], axis=1)
    spec = {
        "name": name,
        "model": model,
        "mu": 0.5,
        "contacts": [{"position": p.tolist(), "normal": (-p / 0.03).tolist()} for p in points],
    }
    path = tmp_path / f"{model}.json"
    path.write_text(json.dumps(spec))
    return path


@pytest.fixture(scope="module")
def grasp_report(tmp_path_factory) -> Path:
    """What ``graspkit grasp three_finger sphere:0.03 --json`` prints, in a file."""
    path = tmp_path_factory.mktemp("grasp") / "g.json"
    import contextlib
    import io

    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["grasp", "three_finger", "sphere:0.03", "--json"]) == 0
    path.write_text(printed.getvalue())
    return path


def test_three_hard_fingers_hold_a_sphere_and_frictionless_ones_do_not(capsys, tmp_path):
    hard = spec_file(tmp_path, "hard")
    report = run_json(capsys, "validate", str(hard), "--object", "sphere:0.03", "--workers", "1")
    (row,) = report["grasps"]
    assert row["success"] is True and row["source"] == "three fingers"
    assert report["summary"]["held"] == 1 and report["summary"]["success_rate"] == 1.0
    assert report["disturbances"] == ["-x", "+x", "-y", "+y", "-z", "+z"]
    # The numbers are the library's.
    points = 0.03 * np.stack([np.cos(ANGLES), np.sin(ANGLES), 0 * ANGLES], axis=1)
    grasp = gk.Grasp.from_normals(points, -points / 0.03, gk.HardFinger(0.5))
    library = sim.evaluate(grasp, objects.Sphere(0.03), workers=1)
    moved = [row[f"displacement_{d}_mm"] for d in report["disturbances"]]
    assert np.allclose(moved, 1000 * library.displacement, rtol=1e-6, atol=1e-9)
    assert row["max_displacement_mm"] == pytest.approx(1000 * library.displacement.max())

    frictionless = spec_file(tmp_path, "frictionless")
    status, out, err = run(
        capsys, "validate", str(frictionless), "--object", "sphere:0.03", "--workers", "1"
    )
    assert status == 0, err
    assert "three fingers  no " in out
    assert "Held 0 of 1 (success rate 0 %)" in out


def test_a_many_grasp_spec_gives_a_row_per_grasp_in_order(capsys, tmp_path):
    hard = json.loads(spec_file(tmp_path, "hard").read_text())
    loose = dict(hard, name="loose", model="frictionless")
    many = tmp_path / "many.json"
    many.write_text(json.dumps({"grasps": [loose, hard, loose]}))
    report = run_json(capsys, "validate", str(many), "--object", "sphere:0.03", "--workers", "1")
    assert [r["success"] for r in report["grasps"]] == [False, True, False]
    assert [r["grasp"] for r in report["grasps"]] == [0, 1, 2]
    assert report["summary"]["held"] == 1 and report["summary"]["count"] == 3


def test_a_grasp_report_round_trips_into_validate(capsys, grasp_report):
    recorded = json.loads(grasp_report.read_text())
    assert recorded["contact_model"] == {"model": "hard", "mu": 0.5, "gamma": None}
    # The report names its hand and object; --hand and --object may repeat them.
    report = run_json(capsys, "validate", str(grasp_report), "--workers", "1")
    again = run_json(
        capsys, "validate", str(grasp_report), "--hand", "three_finger", "--object",
        "sphere:0.03", "--workers", "1",
    )  # fmt: skip
    # The same simulation twice in one process: equal to round-off. With MuJoCo 4.2 and NumPy
    # 2.4 the last digits alternate between two values from run to run in one process (1.5e-13
    # relative); separate processes agree bit for bit, and the cached world's MjData equals a
    # fresh one after mj_resetData, field by field, so the cause is not the world's state.
    assert len(report["grasps"]) == len(again["grasps"])
    for first, second in zip(report["grasps"], again["grasps"], strict=True):
        assert first.keys() == second.keys()
        for key, value in first.items():
            if isinstance(value, float):
                assert second[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key
            else:
                assert second[key] == value, key
    assert report["hand"] == "three_finger" and report["object"] == "sphere:0.03"
    (row,) = report["grasps"]
    assert row["success"] is True
    # The numbers are those of sim.evaluate on the library's grasp.
    three = hand.models.load("three_finger")
    ball = scene.Scene(three, objects.Sphere(0.03))
    palm = np.asarray(recorded["palm_pose"])
    grasp = gk.HandGrasp.from_scene(ball, recorded["theta"], palm, gk.HardFinger(0.5))
    library = sim.evaluate(grasp, workers=1)
    moved = [row[f"displacement_{d}_mm"] for d in report["disturbances"]]
    assert np.allclose(moved, 1000 * library.displacement, rtol=1e-6, atol=1e-9)
    assert row["initial_penetration_mm"] == pytest.approx(1000 * library.initial_penetration)


def test_the_protocol_options_reach_the_simulator(capsys, grasp_report):
    report = run_json(
        capsys, "validate", str(grasp_report), "--mass", "0.2", "--friction", "0.3",
        "--hold-time", "0.5", "--cone", "pyramidal", "--workers", "1",
    )  # fmt: skip
    protocol = report["protocol"]
    assert protocol == {
        **sim.DexGraspBench().describe(),
        "disturbances": [list(d) for d in sim.AXIS_FORCES],
        "mass": 0.2,
        "friction": 0.3,
        "hold_time": 0.5,
        "cone": "pyramidal",
    }


def test_a_bigger_object_sinks_the_fingers_and_the_grasp_is_refused(capsys, grasp_report):
    status, out, err = run(
        capsys, "validate", str(grasp_report), "--object", "sphere:0.05", "--workers", "1"
    )
    assert status == 0, err
    assert "refused" in out and "1 refused for penetration at the pre-grasp" in out
    assert "refused 1 x: object / f" in out  # the pair: the ball and a finger's link


def test_every_grasp_of_a_search_is_validated(capsys, tmp_path):
    found = run_json(
        capsys, "grasp", "three_finger", "sphere:0.03", "--search", "--budget", "6", "--top", "2"
    )
    path = tmp_path / "search.json"
    path.write_text(json.dumps(found))
    report = run_json(capsys, "validate", str(path), "--hand", "three_finger", "--workers", "1")
    assert [r["source"] for r in report["grasps"]] == [
        f"rank {r['rank']}" for r in found["search"]
    ]


def test_out_writes_the_table_as_csv(capsys, tmp_path, grasp_report):
    out = tmp_path / "held.csv"
    status, text, err = run(
        capsys, "validate", str(grasp_report), "--out", str(out), "--workers", "1"
    )
    assert status == 0, err
    assert "Held 1 of 1 (success rate 100 %)" in text
    with out.open(newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 1 and rows[0]["success"] == "True"
    for name in ("grasp", "max_displacement_mm", "max_rotation_deg", "initial_penetration_mm"):
        assert name in rows[0]
    # The same replay straight from the library, pushed along each axis.
    recorded = json.loads(grasp_report.read_text())
    three = hand.models.load("three_finger")
    ball = scene.Scene(three, objects.Sphere(0.03))
    palm = np.asarray(recorded["palm_pose"], dtype=float)
    theta = np.asarray(recorded["theta"], dtype=float)
    direct = sim.evaluate(gk.HandGrasp.from_scene(ball, theta, palm, gk.HardFinger(0.5)))
    for k, axis in enumerate(("-x", "+x", "-y", "+y", "-z", "+z")):
        assert float(rows[0][f"displacement_{axis}_mm"]) == pytest.approx(
            1e3 * direct.displacement[k], rel=1e-9, abs=1e-12
        )
        assert float(rows[0][f"rotation_{axis}_deg"]) == pytest.approx(
            direct.rotation[k], rel=1e-9, abs=1e-12
        )


def test_help_shows_the_protocols_defaults(capsys):
    status, out, _ = run(capsys, "validate", "--help")
    assert status == 0
    flat = " ".join(out.split())
    defaults = sim.DexGraspBench()
    assert f"(default: {defaults.mass})" in flat
    assert f"(default: {defaults.hold_time})" in flat
    assert f"(default: {defaults.cone})" in flat


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["{spec}"], "--object"),
        (["{spec}", "--object", "sphere:0.03", "--cone", "round"], "--cone"),
        (["{missing}", "--object", "sphere:0.03"], "missing.json"),
        (["{spec}", "--object", "sphere:-1"], "--object"),
        (["{spec}", "--object", "sphere:0.03", "--mass", "0"], "--mass"),
        (["{spec}", "--hand", "three_finger"], "hand grasp report"),
        (["{report}", "--object", "sphere:0.01"], "touches"),
        (["{spec}", "--object", "sphere:0.03", "--out", "{tmp}/table.txt"], "--out"),
    ],
)
def test_bad_input_is_one_line_and_status_2(capsys, tmp_path, grasp_report, argv, words):
    names = {
        "spec": str(spec_file(tmp_path, "hard")),
        "missing": str(tmp_path / "missing.json"),
        "report": str(grasp_report),
        "tmp": str(tmp_path),
    }
    status, out, err = run(capsys, "validate", *(a.format(**names) for a in argv))
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("graspkit: error: ")
    assert words in err and "Traceback" not in err


def test_a_report_is_read_with_its_models_and_search_rows(tmp_path):
    from graspkit.io.validate_input import is_hand_report, read_hand_report

    pose = np.eye(4).tolist()
    data = {
        "hand": "three_finger",
        "object": 3,
        "contact_model": [
            {"model": "hard", "mu": 0.5},
            {"model": "soft", "mu": 0.4, "gamma": 0.01},
        ],
        "palm_pose": pose,
        "theta": [0.1, 0.2],
        "search": [
            {"rank": 4, "palm_pose": pose, "theta": [0.3]},
            {"palm_pose": pose, "theta": []},
        ],
    }
    assert is_hand_report(data) and not is_hand_report({"theta": [0.1]})
    report = read_hand_report(tmp_path / "r.json", data)
    assert report.hand == "three_finger" and report.object is None  # not a name: not recorded
    assert report.models == [gk.HardFinger(0.5), gk.SoftFinger(0.4, 0.01)]
    assert [g.label for g in report.grasps] == ["rank 4", "rank 2"]
    assert [g.source for g in report.grasps] == [
        f"{tmp_path / 'r.json'}: search[{i}]" for i in (0, 1)
    ]
    assert report.grasps[0].theta.tolist() == [0.3] and report.grasps[0].palm_pose.shape == (4, 4)
    (only,) = read_hand_report(tmp_path / "r.json", {**data, "search": None}).grasps
    assert only.label == "grasp" and only.theta.tolist() == [0.1, 0.2]
    default = read_hand_report(tmp_path / "r.json", {"palm_pose": pose, "theta": [0.0]})
    assert default.models == gk.HardFinger(gk.defaults.MU)


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"palm_pose": [[1, 0], [0, 1]]}, "r.json: palm_pose: expected finite numbers, 4 x 4"),
        ({"theta": "x"}, "r.json: theta: expected numbers"),
        ({"theta": [0.1, float("nan")]}, "r.json: theta: expected finite numbers, N"),
        (
            {"contact_model": [{"model": "hard", "mu": 0.5}, 3]},
            "r.json: contact_model[1]: expected a mapping",
        ),
        ({"contact_model": {"model": "nope"}}, "r.json: contact_model: unknown contact model"),
        ({"search": []}, "r.json: search: expected a list of grasps"),
        ({"search": [{"palm_pose": np.eye(4).tolist(), "theta": [0]}, 1]}, "search[1]: expected"),
        ({"search": [{"palm_pose": np.eye(4).tolist()}]}, "r.json: search[0]: theta: expected"),
    ],
)
def test_report_errors_name_the_file_and_the_field(tmp_path, change, words):
    from graspkit.io.validate_input import read_hand_report

    data = {"hand": "three_finger", "palm_pose": np.eye(4).tolist(), "theta": [0.1], **change}
    with pytest.raises(gk.InputError) as caught:
        read_hand_report(tmp_path / "r.json", data)
    assert words in str(caught.value) and str(tmp_path) in str(caught.value)
