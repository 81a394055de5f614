"""``graspkit dataset`` and ``graspkit dataset-info``: output, errors, and a killed run resumed."""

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

from graspkit import dataset
from graspkit.cli import main

pytest.importorskip("pyarrow")
pytest.importorskip("dask.distributed")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "objects"
MESHES = [str(EXAMPLES / "cone.stl"), str(EXAMPLES / "cup.stl")]
OPTIONS = ["--per-object", "6", "--chunk", "3", "--seed", "3"]


@pytest.fixture(scope="module")
def made(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("cli") / "grasps"
    assert main(["dataset", *MESHES, *OPTIONS, "--out", str(folder), "--scheduler", "local"]) == 0
    return folder


def error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("graspkit: error: ")
    return err[0]


def test_dataset_prints_the_summary_table(tmp_path, capsys):
    out = tmp_path / "grasps"
    assert main(["dataset", *MESHES, *OPTIONS, "--out", str(out), "--scheduler", "local"]) == 0
    text = capsys.readouterr().out
    assert text.splitlines()[1].split()[:3] == ["object", "grasps", "closure"]
    assert "computed 4 partitions (12 grasps)" in text
    assert "grasps/s" in text
    assert dataset.read(out).num_rows == 12


def test_dataset_info_shows_manifest_and_statistics(made, capsys):
    assert main(["dataset-info", str(made)]) == 0
    text = capsys.readouterr().out
    assert "parameters: fingers 3, model hard, mu 0.5" in text
    assert "seeding: numpy.random.default_rng([seed, object index, chunk index])" in text
    assert "4 of 4 partitions complete" in text
    assert main(["dataset-info", str(made), "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert [o["grasps"] for o in document["objects"]] == [6, 6]
    assert document["manifest"]["parameters"]["seed"] == 3


def test_dataset_info_plots_histograms(made, tmp_path):
    pytest.importorskip("matplotlib")
    picture = tmp_path / "eps.png"
    assert main(["dataset-info", str(made), "--plot", str(picture)]) == 0
    assert picture.read_bytes()[:4] == b"\x89PNG"


def test_plot_without_matplotlib_names_the_extra(made, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    assert main(["dataset-info", str(made), "--plot", str(tmp_path / "eps.png")]) == 2
    assert "graspkit[viz]" in error_line(capsys)


@pytest.mark.parametrize(
    ("arguments", "named"),
    [
        (["dataset", "no_such.stl", "--out", "{tmp}/x"], "objects: 'no_such.stl'"),
        (["dataset", *MESHES, "--out", "{tmp}/x", "--hand", "nope"], "hand: 'nope'"),
        (["dataset", *MESHES, "--out", "{tmp}/x", "--chunk", "0"], "--chunk"),
        (
            ["dataset", *MESHES, "--out", "{tmp}/x", "--workers", "2", "--scheduler", "local"],
            "--scheduler",
        ),
        (["dataset", *MESHES, "--out", "{tmp}/no/x"], "out: directory"),
        (["dataset-info", "{tmp}"], "holds no _manifest.json"),
        (["dataset-info", "{made}", "--plot", "{tmp}/e.gif"], "--plot"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(made, tmp_path, capsys, arguments, named):
    argv = [a.format(tmp=tmp_path, made=made) for a in arguments]
    assert main(argv) == 2
    assert named in error_line(capsys)


def test_a_changed_parameter_is_refused(made, capsys):
    argv = [
        "dataset",
        *MESHES,
        *OPTIONS,
        "--mu",
        "0.7",
        "--out",
        str(made),
        "--scheduler",
        "local",
    ]
    assert main(argv) == 2
    assert error_line(capsys).startswith("graspkit: error: mu: ")


def test_a_killed_run_resumes_to_the_same_dataset(tmp_path, capsys):
    """Kill the command (client, scheduler and workers) once a partition has landed."""
    options = ["--per-object", "40", "--chunk", "2", "--seed", "11"]
    out = tmp_path / "killed"
    command = [sys.executable, "-m", "graspkit.cli", "dataset", *MESHES, *options]
    process = subprocess.Popen(
        [*command, "--out", str(out), "--workers", "2"],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env={**os.environ, "GRASPKIT_PROGRESS": "0"},
    )
    deadline = time.monotonic() + 120
    while not list(out.glob("data/*/part-*.parquet")):
        assert process.poll() is None, process.stderr.read().decode()
        assert time.monotonic() < deadline
        time.sleep(0.01)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=30)
    process.stderr.close()
    time.sleep(0.5)  # nothing is left running to write more
    interrupted = dataset.info(out)
    assert 0 < interrupted.complete < interrupted.partitions == 40
    assert main([*command[3:], "--out", str(out), "--scheduler", "local"]) == 0
    assert f"{40 - interrupted.complete} partitions" in capsys.readouterr().out
    reference = tmp_path / "reference"
    dataset.generate(
        MESHES, reference, per_object=40, chunk=2, seed=11, scheduler="local", progress=False
    )
    resumed, expected = dataset.read(out), dataset.read(reference)
    assert resumed.num_rows == expected.num_rows == 80
    for name in resumed.column_names:
        left, right = resumed[name].to_pylist(), expected[name].to_pylist()
        if name in ("mu", "torsional") or name.startswith(
            ("epsilon", "min_", "vol", "sig", "iso")
        ):
            np.testing.assert_array_equal(np.array(left, float), np.array(right, float), name)
        else:
            assert left == right, name
