"""The command line under a new user's hands: Ctrl-C, closed pipes, MuJoCo's log, typos."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import graspkit as gk
from graspkit import objects, sim
from graspkit.cli import main
from tests.test_cli_grasp import run

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
GRASPKIT = [sys.executable, "-m", "graspkit.cli"]


def test_ctrl_c_in_a_dataset_on_workers_is_one_line_and_status_130(tmp_path: Path) -> None:
    pytest.importorskip("dask.distributed")
    out = tmp_path / "grasps"
    command = [
        *GRASPKIT,
        "dataset",
        str(EXAMPLES / "objects"),
        "--out",
        str(out),
        "--per-object",
        "20000",
        "--workers",
        "2",
    ]
    # A new session: the signal goes to the whole process group, as a terminal's Ctrl-C does.
    process = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True, text=True
    )
    deadline = time.monotonic() + 120
    while not list(out.glob("data/*/*.parquet")) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert process.poll() is None, process.communicate()
    os.killpg(process.pid, signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130
    *progress, last = err.strip().splitlines()
    assert last == "graspkit: interrupted; run the same command again to resume"
    assert all(line.startswith("dataset:") for line in progress), err  # lines on a pipe only


def test_a_reader_that_closes_the_pipe_early_gets_quiet(tmp_path: Path) -> None:
    command = [*GRASPKIT, "rank", str(EXAMPLES / "sphere_grasps.json"), "--json"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.read(10)
    process.stdout.close()  # what `| head -c 10` does
    err = process.stderr.read().decode()
    process.wait(timeout=60)
    assert err == "" and process.returncode == 141


def test_a_diverged_simulation_leaves_no_mujoco_log(tmp_path, monkeypatch, capfd) -> None:
    monkeypatch.chdir(tmp_path)
    points = np.array([[0.03, 0, 0], [-0.03, 0, 0], [0, 0.03, 0]])
    grasp = gk.Grasp.from_normals(points, -points / 0.03, gk.HardFinger(0.6))
    protocol = sim.DexGraspBench(force_scale=1e30, hold_time=0.2)  # blows the simulation up
    result = sim.evaluate(grasp, objects.Sphere(0.03), protocol=protocol, workers=1)
    assert not result.success and np.isinf(result.displacement).all()
    assert list(tmp_path.iterdir()) == []
    assert "WARNING" not in capfd.readouterr().out


def grasp_at(capsys, quaternion: tuple[str, ...]) -> tuple[int, str, str]:
    """``graspkit grasp``: the three-finger hand on a ball, palm 6 cm below, at ``quaternion``."""
    palm = ["--palm-pose", "0", "0", "-0.06", *quaternion]
    return run(capsys, "grasp", "three_finger", "sphere:0.03", *palm)


@pytest.mark.parametrize(
    ("quaternion", "message"),
    [
        (
            ("2", "0", "0", "0"),
            "has length 2, not 1 (to 0.001); the unit one in its direction is (1, 0, 0, 0)",
        ),
        (("0", "0", "0", "0"), "must not be zero"),
    ],
)
def test_a_palm_quaternion_that_is_not_a_unit_one_is_refused(capsys, quaternion, message) -> None:
    status, _, err = grasp_at(capsys, quaternion)
    assert status == 2 and err.count("\n") == 1 and message in err


def test_a_rounded_unit_quaternion_is_accepted(capsys) -> None:
    status, out, _ = grasp_at(capsys, ("0.7071", "0.7071", "0", "0"))
    assert status == 0 and "quaternion (w, x, y, z) (0.7071, 0.7071, 0, 0)" in out


@pytest.mark.parametrize(
    ("shape", "gap"), [("sphere:0.02", "30 mm"), ("box:0.1,0.1,0.1", "6.7 mm")]
)
def test_validate_refuses_contacts_off_the_object(capsys, shape, gap) -> None:
    # The example's contacts lie on a 5 cm ball.
    spec = str(EXAMPLES / "three_fingers_sphere.yaml")
    status, _, err = run(capsys, "validate", spec, "--object", shape)
    assert status == 2 and err.count("\n") == 1
    assert f"lies {gap} from obj's surface (at most 1 mm)" in err
    status, out, _ = run(capsys, "validate", spec, "--object", "sphere:0.05")
    assert status == 0 and "Held" in out


def test_sim_evaluate_names_the_contact_off_the_surface() -> None:
    points = np.array([[0.05, 0, 0], [-0.05, 0, 0], [0, 0.0502, 0]])
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.6))
    # Contact 2 is 0.2 mm off: within the limit, simulated; 8 mm off is refused.
    far = gk.Grasp.from_normals(points + np.array([0, 0, 0.03]), -points, gk.HardFinger(0.6))
    # The farthest is named: contact 2 at sqrt(0.0502² + 0.03²) − 0.05 = 8.48 mm.
    with pytest.raises(gk.errors.InputError, match=r"grasp: contact \[2\] lies 8.48 mm from obj"):
        sim.evaluate(far, objects.Sphere(0.05), workers=1)
    result = sim.evaluate(grasp, objects.Sphere(0.05), workers=1)
    assert result.success.shape == ()


def test_dataset_info_names_an_edited_manifest_field(tmp_path: Path, capsys) -> None:
    pytest.importorskip("pyarrow")
    folder = tmp_path / "grasps"
    status, _, _ = run(
        capsys,
        "dataset",
        str(EXAMPLES / "objects" / "cup.stl"),
        "--out",
        str(folder),
        "--per-object",
        "2",
        "--scheduler",
        "local",
    )
    assert status == 0
    manifest = folder / "_manifest.json"
    document = json.loads(manifest.read_text())
    for field, value, expected in [
        ("mu", "abc", "expected a number >= 0, got 'abc'"),
        ("fingers", True, "expected an integer >= 0, got True"),
        ("model", "glue", "expected one of frictionless"),
    ]:
        edited = json.loads(json.dumps(document))
        edited["parameters"][field] = value
        manifest.write_text(json.dumps(edited))
        status, _, err = run(capsys, "dataset-info", str(folder))
        assert status == 2 and f"parameters.{field}: {expected}" in err


def test_progress_on_a_pipe_is_periodic_lines(monkeypatch) -> None:
    import io

    from graspkit import _progress

    pipe = io.StringIO()  # not a terminal, as a pipe or a log file
    monkeypatch.setattr(sys, "stderr", pipe)
    monkeypatch.setattr(_progress, "FIRST_LINE_SECONDS", 0.05)
    monkeypatch.setattr(_progress, "LINE_EVERY_SECONDS", 0.1)
    with _progress.progress_bar(30, "search", "grasp") as bar:
        for _ in range(30):
            time.sleep(0.02)
            bar.update(1)
    lines = pipe.getvalue().splitlines()
    assert "\r" not in pipe.getvalue() and 2 <= len(lines) <= 8
    assert all(line.startswith("search:") and "/30" in line for line in lines)
    assert "<" in lines[-1]  # tqdm's estimate of the time left


def test_a_short_job_on_a_pipe_prints_nothing(monkeypatch) -> None:
    import io

    from graspkit import _progress

    pipe = io.StringIO()
    monkeypatch.setattr(sys, "stderr", pipe)
    with _progress.progress_bar(5, "quick", "grasp") as bar:
        bar.update(5)
    assert pipe.getvalue() == ""


def test_the_readme_says_which_commands_draw(capsys) -> None:
    readme = (EXAMPLES.parent / "README.md").read_text(encoding="utf-8")
    sentence = readme[readme.index("take `--plot out.png") - 60 : readme.index("draw nothing")]
    pictures = ["analyze", "hand", "roll", "search", "grasp"]
    charts = ["dataset-info", "learn eval"]
    silent = ["rank", "sample", "validate", "dataset", "learn train"]
    for name in pictures + charts + silent:
        assert f"`{name}`" in sentence, name

    def help_text(name: str) -> str:
        assert main([*name.split(), "--help"]) == 0
        return capsys.readouterr().out

    for name in pictures:
        assert ".html" in help_text(name).split("--plot", 1)[1], name
    for name in charts:
        text = help_text(name)
        assert "--plot" in text and ".html" not in text.split("--plot", 1)[1], name
    for name in silent:
        assert "--plot" not in help_text(name), name


def test_dataset_tables_show_the_simulated_success_rate(tmp_path: Path, capsys) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    folder = tmp_path / "held"
    status, out, _ = run(
        capsys,
        "dataset",
        str(EXAMPLES / "objects" / "cup.stl"),
        "--out",
        str(folder),
        "--per-object",
        "6",
        "--simulate",
        "--scheduler",
        "local",
    )
    assert status == 0
    column = pq.read_table(folder / "data", columns=["sim_success"])["sim_success"].to_pylist()
    expected = f"{100 * sum(column) / len(column):.1f}%"
    for text in (out, run(capsys, "dataset-info", str(folder))[1]):
        header = next(line for line in text.splitlines() if line.startswith("object"))
        assert header.split()[:4] == ["object", "grasps", "closure", "held"]
        totals = next(line for line in text.splitlines() if line.startswith("all"))
        assert totals.split()[3] == expected
    # Without --simulate there is no such column.
    plain = tmp_path / "plain"
    status, out, _ = run(
        capsys,
        "dataset",
        str(EXAMPLES / "objects" / "cup.stl"),
        "--out",
        str(plain),
        "--per-object",
        "4",
        "--scheduler",
        "local",
    )
    assert status == 0 and "held" not in out


def test_warnings_are_one_line_on_the_command_line(capsys) -> None:
    # A grasp of four contacts lies outside the shipped model's domain (three).
    pytest.importorskip("torch")
    status = main(["search", str(EXAMPLES / "objects" / "cup.stl"), "--fingers", "4",
                   "--budget", "40", "--proposer", "learned"])  # fmt: skip
    err = capsys.readouterr().err
    warned = [line for line in err.splitlines() if "outside what the model was trained on" in line]
    assert status == 0 and warned and all(w.startswith("graspkit: warning: ") for w in warned)
    assert "UserWarning" not in err and ".py:" not in err
