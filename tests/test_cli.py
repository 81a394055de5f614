"""The `graspkit analyze` command and spec files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import graspkit as gk
from graspkit.cli import main
from graspkit.io.spec import build_grasp, load_spec, load_specs

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
MANY = EXAMPLES / "sphere_grasps.json"
ROLL = EXAMPLES / "ball_square_loop.yaml"
HAND_OBJECT = EXAMPLES / "three_finger_ball.yaml"
SPECS = [
    p
    for p in sorted(EXAMPLES.glob("*.yaml")) + sorted(EXAMPLES.glob("*.json"))
    if p not in (MANY, ROLL, HAND_OBJECT)
]

EXPECTED_CLOSURE = {
    "three_fingers_sphere.yaml": True,
    "antipodal_hard.yaml": False,
    "antipodal_soft.json": True,
    "box_seven_frictionless.yaml": True,
    "planar_square.yaml": True,
}


def run_json(path: Path, capsys: pytest.CaptureFixture, *extra: str) -> dict:
    assert main(["analyze", str(path), "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_every_shipped_example_is_covered() -> None:
    assert {p.name for p in SPECS} == set(EXPECTED_CLOSURE)


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.name)
def test_examples_analyze_with_verified_certificates(
    path: Path, capsys: pytest.CaptureFixture
) -> None:
    report = run_json(path, capsys)
    assert report["closure"]["is_closure"] is EXPECTED_CLOSURE[path.name]
    assert report["closure"]["verified"] is True
    assert report["forces"]["feasible"] is True and report["forces"]["verified"] is True
    # The JSON forces are the library's: G x equals the requested wrench.
    grasp = build_grasp(load_spec(path))
    forces = np.array(report["forces"]["forces"])
    np.testing.assert_allclose(grasp.G @ forces, report["forces"]["wrench"], atol=1e-7)


def test_text_report_says_why(capsys: pytest.CaptureFixture) -> None:
    assert main(["analyze", str(EXAMPLES / "antipodal_hard.yaml")]) == 0
    out = capsys.readouterr().out
    assert "Force closure (exact cones): no" in out
    assert "rank G = 5 < 6" in out
    assert "certificate verified independently: yes" in out


def test_external_wrench_is_resisted(capsys: pytest.CaptureFixture) -> None:
    report = run_json(EXAMPLES / "three_fingers_sphere.yaml", capsys)
    np.testing.assert_allclose(report["forces"]["wrench"], [0, 0, 1.962, 0, 0, 0])
    # Closed form: each finger carries mg/3 by friction, so max normal = mg / (3 μ).
    assert report["forces"]["value"] == pytest.approx(1.962 / 1.5, rel=1e-6)


def test_cone_override(capsys: pytest.CaptureFixture) -> None:
    report = run_json(
        EXAMPLES / "three_fingers_sphere.yaml", capsys, "--cone", "linear", "--edges", "4"
    )
    assert report["closure"]["cone"] == "linear" and report["closure"]["edges"] == 4
    assert report["closure"]["margin"] == pytest.approx(1 / 12, rel=1e-6)


BAD_SPECS = [
    ("contacts: []", "contacts"),
    ("contacts:\n  - {position: [1, 0, 0], normal: [-1, 0, 0], mu: -0.5}", "contacts[0].mu"),
    ("contacts:\n  - {position: [1, 0, 0], normal: [0, 0, 0], mu: 0.5}", "contacts[0].normal"),
    ("contacts:\n  - {position: [1, 0, 0], mu: 0.5}", "normal"),
    (
        "contacts:\n  - {position: [.nan, 0, 0], normal: [-1, 0, 0], mu: 0.5}",
        "contacts[0].position",
    ),
    ("contacts:\n  - {position: [1, 0, 0], normal: [-1, 0, 0]}", "contacts[0].mu"),
    ("model: soft\nmu: 0.5\ncontacts:\n  - {position: [1, 0, 0], normal: [-1, 0, 0]}", "gamma"),
    ("contacts:\n  - {position: [1, 0, 0], normal: [-1, 0, 0], mu: 0.5, colour: red}", "colour"),
    (
        "mu: 0.5\ncontacts:\n  - {position: [1, 0, 0], frame: [[1, 0, 0], [0, 1, 0], [0, 0, 2]]}",
        "contacts[0].frame",
    ),
    (
        "mu: 0.5\ncontacts:\n  - {position: [1, 0], normal: [-1, 0]}\nwrench: [0, 0, 0, 0, 0, 0]",
        "wrench",
    ),
    (
        "model: soft\nmu: 0.5\ngamma: 0.1\ncontacts:\n  - {position: [1, 0], normal: [-1, 0]}",
        "contacts[0].model",
    ),
    ("mu: 0.5\nedges: 2\ncontacts:\n  - {position: [1, 0, 0], normal: [-1, 0, 0]}", "edges"),
    ("- just a list", "mapping"),
    ("contacts: [unclosed", "YAML"),
]


@pytest.mark.parametrize(("text", "field"), BAD_SPECS)
def test_bad_specs_give_one_line_naming_the_field_and_exit_2(
    text: str, field: str, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith("graspkit: error:")
    assert field in err


def test_missing_file_and_bad_json(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["analyze", str(tmp_path / "absent.yaml")]) == 2
    assert "cannot read" in capsys.readouterr().err
    broken = tmp_path / "broken.json"
    broken.write_text("{")
    assert main(["analyze", str(broken)]) == 2
    assert "JSON" in capsys.readouterr().err


def test_bad_command_line_edges(capsys: pytest.CaptureFixture) -> None:
    assert main(["analyze", str(EXAMPLES / "three_fingers_sphere.yaml"), "--edges", "2"]) == 2
    assert "edges" in capsys.readouterr().err


def test_console_script_runs_without_traceback(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("contacts: []")
    done = subprocess.run(
        [sys.executable, "-m", "graspkit.cli", "analyze", str(bad)], capture_output=True, text=True
    )
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    good = subprocess.run(
        [sys.executable, "-m", "graspkit.cli", "analyze", str(EXAMPLES / "antipodal_soft.json")],
        capture_output=True,
        text=True,
    )
    assert good.returncode == 0 and "Force closure (exact cones): yes" in good.stdout


def test_spec_models_and_defaults() -> None:
    spec = load_spec(EXAMPLES / "antipodal_soft.json")
    grasp = build_grasp(spec)
    assert grasp.models == (gk.SoftFinger(0.8, 0.005),) * 2
    np.testing.assert_allclose(spec.target_wrench, [0, 0, 1.0, 0, 0, -0.005])


def test_analyze_reports_every_quality_index(capsys: pytest.CaptureFixture) -> None:
    report = run_json(EXAMPLES / "three_fingers_sphere.yaml", capsys)
    quality = report["quality"]
    grasp = build_grasp(load_spec(EXAMPLES / "three_fingers_sphere.yaml"))
    assert quality["torque_scale"] == pytest.approx(0.05)
    assert quality["epsilon_l1"] == pytest.approx(gk.quality.epsilon(grasp), rel=1e-12)
    assert quality["epsilon_linf"] == pytest.approx(gk.quality.epsilon(grasp, "Linf"), rel=1e-12)
    assert quality["resistance"] == pytest.approx(1.962 / 0.5, rel=1e-6)
    for key in ("volume_l1", "volume_linf", "min_singular", "isotropy", "ellipsoid_volume"):
        assert quality[key] > 0
    assert main(["analyze", str(EXAMPLES / "three_fingers_sphere.yaml")]) == 0
    out = capsys.readouterr().out
    assert "Quality (torque scale 0.05 m, 8 cone edges):" in out
    assert "epsilon L1" in out and "epsilon Linf" in out


def test_rank_sorts_by_epsilon_and_agrees_with_the_library(capsys: pytest.CaptureFixture) -> None:
    assert main(["rank", str(MANY), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 300
    values = [row["epsilon"] for row in rows]
    assert values == sorted(values, reverse=True)
    assert 0 < sum(row["is_closure"] for row in rows) < 300
    specs = load_specs(MANY)
    best = int(rows[0]["source"].split("[")[-1].rstrip(")]"))
    assert rows[0]["epsilon"] == pytest.approx(
        gk.quality.epsilon(build_grasp(specs[best])), rel=1e-12
    )


def test_rank_with_exact_cones_agrees_with_the_library(capsys: pytest.CaptureFixture) -> None:
    assert main(["rank", str(MANY), "--cone", "exact", "--top", "5", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 5 and all(row["cone"] == "exact" for row in rows)
    specs = load_specs(MANY)
    for row in rows:
        grasp = build_grasp(specs[int(row["source"].split("[")[-1].rstrip(")]"))])
        exact = gk.quality.epsilon(grasp, cone="exact", return_details=True)
        # Both are lower ends of brackets of width ≤ 1e-6 around the same ε.
        assert exact.lower - 1e-6 <= row["epsilon"] <= exact.upper
        assert row["epsilon"] >= gk.quality.epsilon(grasp)  # inscribed cones lie inside


def test_rank_table_and_progress_bar(
    capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("GRASPKIT_PROGRESS", "1")
    paths = [str(p) for p in SPECS]
    assert main(["rank", str(MANY), *paths, "--top", "4"]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[0].split() == ["rank", "epsilon", "closure", "torque", "scale", "grasp"]
    assert len(lines) == 2 + 4
    # tqdm draws the bar as soon as it starts (0/305) and advances it batch by batch.
    assert "ranking:" in captured.err and "0/305" in captured.err


def test_analyze_refuses_a_many_grasp_file(capsys: pytest.CaptureFixture) -> None:
    assert main(["analyze", str(MANY)]) == 2
    assert "graspkit rank" in capsys.readouterr().err


def test_roll_example_closes_the_square_and_turns_the_ball(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    """Closed forms of the example: the table contact returns, ψ stays 0, Δv_f = T − T/cos T,
    and the ball's net rotation is the product of the four legs' rotations (Rodrigues)."""
    from scipy.spatial.transform import Rotation

    out = tmp_path / "loop.json"
    assert main(["roll", str(ROLL), "--out", str(out)]) == 0
    summary = capsys.readouterr().out
    data = json.loads(out.read_text())
    states = np.array(data["states"])
    leg = 0.6
    np.testing.assert_allclose(states[-1, 2:4], 0.0, atol=1e-10)  # back to the start on the table
    np.testing.assert_allclose(states[:, 4], 0.0, atol=1e-9)  # the spin keeps ψ = 0
    assert states[-1, 1] == pytest.approx(leg - leg / np.cos(leg), rel=1e-8)
    assert max(data["residuals"].values()) < 1e-8
    # With ψ = 0 the finger contact frame is diag(1, −1, −1) in the table's: constant axes.
    legs = [(1, 0, 0), (0, -1, 0), (-1, 0, -np.tan(leg)), (0, 1, 0)]
    net = Rotation.identity()
    for omega in legs:
        net = Rotation.from_rotvec(leg * np.array(omega, float)) * net
    poses = np.array(data["object_poses"])
    turn = poses[-1, :3, :3] @ poses[0, :3, :3].T
    angle = np.degrees(np.arccos((np.trace(turn) - 1) / 2))
    assert angle == pytest.approx(np.degrees(net.magnitude()), rel=1e-8)
    assert f"finger turned by {angle:.6g} deg" in summary


def test_roll_writes_csv_and_rejects_bad_specs(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    out = tmp_path / "loop.csv"
    assert main(["roll", str(ROLL), "--out", str(out)]) == 0
    rows = out.read_text().splitlines()
    assert rows[0].startswith("t,u_f,v_f,u_o,v_o,psi,g_fo_00")
    assert len(rows) == 1 + 121  # one row per requested time, none repeated at leg ends
    capsys.readouterr()
    bad = tmp_path / "bad.yaml"
    bad.write_text(ROLL.read_text().replace("radius: 0.03", "radius: -0.03"))
    assert main(["roll", str(bad)]) == 2
    assert "finger.sphere.radius" in capsys.readouterr().err
    pole = tmp_path / "pole.yaml"
    pole.write_text(
        ROLL.read_text().replace(
            "{duration: 0.6, omega: [0.0, 1.0, 0.0]}", "{duration: 3.0, omega: [0.0, 1.0, 0.0]}"
        )
    )
    assert main(["roll", str(pole)]) == 2
    err = capsys.readouterr().err
    assert "chart singularity at t =" in err and len(err.strip().splitlines()) == 1
    assert main(["roll", str(ROLL), "--out", str(tmp_path / "x.txt")]) == 2


def test_readme_python_examples_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every ```python block of the README runs, in order, in one namespace."""
    import re

    readme = (EXAMPLES.parent / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", readme, re.S)
    assert len(blocks) >= 3
    (tmp_path / "examples").symlink_to(EXAMPLES)  # the examples open files by relative path
    monkeypatch.chdir(tmp_path)  # and write theirs here
    namespace: dict = {}
    for block in blocks:
        exec(block, namespace)
