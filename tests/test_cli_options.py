"""The command line's options: version, help with defaults, shared defaults and names, tables in
CSV/JSON/Parquet with --json everywhere, progress bars, cheap --help, 'not computable'."""

from __future__ import annotations

import csv
import dataclasses
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import graspkit as gk
from graspkit import defaults
from graspkit.cli import _parser, main
from graspkit.cli.common import batches, progress_bar
from graspkit.io.report import quality_lines, ranking_table
from graspkit.statics.contact import MODEL_NAMES

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SPHERE = EXAMPLES / "three_fingers_sphere.yaml"
ROLL = EXAMPLES / "ball_square_loop.yaml"
MANY = EXAMPLES / "sphere_grasps.json"
MESH = EXAMPLES / "objects" / "cup.stl"


def test_version(capsys) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"graspkit {gk.__version__}"


@pytest.mark.parametrize(
    ("command", "shown"),
    [
        ("search", [f"(default: {defaults.SEARCH_BUDGET})", f"(default: {defaults.SEED})"]),
        ("sample", [f"(default: {defaults.FINGERS})", f"(default: {defaults.EDGES})"]),
        ("hand", [f"(default: {defaults.MU})", f"(default: {defaults.CONTACT_MODEL})"]),
        ("rank", ["(default: L1)"]),
    ],
)
def test_help_shows_the_defaults(command, shown, capsys) -> None:
    assert main([command, "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    for text in shown:
        assert text in out


def test_the_cli_and_the_library_share_defaults_and_model_names() -> None:
    import inspect

    from graspkit import synthesis

    parser = _parser()
    search = parser.parse_args(["search", "m.stl"])
    library = inspect.signature(synthesis.search).parameters
    assert search.budget == defaults.SEARCH_BUDGET == library["budget"].default
    assert search.seed == defaults.SEED and search.fingers == defaults.FINGERS
    assert search.edges == defaults.EDGES and search.mu == defaults.MU
    hand = parser.parse_args(["hand", "three_finger"])
    assert (hand.contact, hand.mu, hand.gamma) == (
        defaults.CONTACT_MODEL,
        defaults.MU,
        defaults.GAMMA,
    )
    contact = next(a for a in _subparser(parser, "hand")._actions if a.dest == "contact")
    assert tuple(contact.choices) == MODEL_NAMES


def _subparser(parser, name):
    import argparse

    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices[name]


def test_elliptic_contacts_from_the_command_line_and_object_specs(capsys) -> None:
    theta = "0.1,0.6,0.8,-0.2,0.5,0.9,0,0.7,0.6"
    assert main(["hand", "three_finger", "--theta", theta, "--contact", "elliptic", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert "elliptic soft finger (mu = 0.5, gamma = 0.005 m)" in report["text"]


def test_help_imports_no_solver_mesh_or_physics_library() -> None:
    heavy = ["clarabel", "scipy.spatial", "trimesh", "mujoco"]
    code = (
        "import sys, contextlib, io\n"
        "from graspkit.cli import main\n"
        "for argv in (['--help'], ['analyze', '--help'], ['hand', '--help'], ['--version']):\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        assert main(argv) == 0\n"
        f"print([m for m in {heavy!r} if m in sys.modules])\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def read_table(path: Path) -> list[dict]:
    """Rows of a CSV, JSON or Parquet table as dictionaries."""
    if path.suffix == ".csv":
        with path.open(newline="") as stream:
            return list(csv.DictReader(stream))
    if path.suffix == ".json":
        document = json.loads(path.read_text())
        assert set(document) == {"metadata", "columns", "rows"}
        return document["rows"]
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()


@pytest.mark.parametrize("suffix", [".csv", ".json", ".parquet"])
def test_every_table_command_writes_csv_json_and_parquet(suffix, tmp_path, capsys) -> None:
    commands = {
        "rank": (["rank", str(MANY), "--top", "5"], 5, "epsilon"),
        "roll": (["roll", str(ROLL)], 121, "psi"),
        "sample": (["sample", str(MESH), "-n", "12"], 12, "isotropy"),
        "search": (["search", str(MESH), "--budget", "64", "--top", "3"], 3, "n2_z"),
    }
    for name, (argv, rows, column) in commands.items():
        out = tmp_path / f"{name}{suffix}"
        assert main([*argv, "--out", str(out)]) == 0, name
        capsys.readouterr()
        if name == "roll" and suffix == ".json":
            data = json.loads(out.read_text())  # the trajectory document
            assert len(data["t"]) == rows
            continue
        table = read_table(out)
        assert len(table) == rows, name
        assert column in table[0], name


@pytest.mark.parametrize(
    "argv",
    [
        ["analyze", str(SPHERE)],
        ["rank", str(MANY), "--top", "3"],
        ["roll", str(ROLL)],
        ["hand", "three_finger"],
        ["sample", str(MESH), "-n", "8", "--out", "{tmp}/x.csv"],
        ["search", str(MESH), "--budget", "64", "--top", "2"],
    ],
    ids=lambda argv: argv[0],
)
def test_every_command_has_json(argv, tmp_path, capsys) -> None:
    args = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main([*args, "--json"]) == 0
    json.loads(capsys.readouterr().out)


def test_search_reports_spacing_and_rejections(capsys) -> None:
    argv = ["search", str(MESH), "--budget", "200", "--top", "3", "--min-spacing", "0.03"]
    assert main([*argv, "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["min_spacing"] == 0.03 and document["evaluations"] == 200
    assert isinstance(document["rejected"], int)
    for grasp in document["grasps"]:
        points = np.array(grasp["contacts"])
        gaps = [np.linalg.norm(points[i] - points[j]) for i in range(3) for j in range(i)]
        assert min(gaps) >= 0.03


def test_progress_bars_appear_at_once_when_forced(capsys, monkeypatch) -> None:
    monkeypatch.setenv("GRASPKIT_PROGRESS", "1")
    with progress_bar(10, "working") as bar:
        assert "working:" in capsys.readouterr().err  # drawn before the first item
        bar.update(10)
    capsys.readouterr()
    monkeypatch.setenv("GRASPKIT_PROGRESS", "0")
    with progress_bar(10, "quiet") as bar:
        bar.update(10)
    assert capsys.readouterr().err == ""
    monkeypatch.delenv("GRASPKIT_PROGRESS")
    with progress_bar(10, "not a terminal") as bar:  # pytest's stderr is not a TTY
        bar.update(10)
    assert capsys.readouterr().err == ""


def test_batches_start_with_one_item_and_grow_while_fast() -> None:
    class Bar:
        def __init__(self) -> None:
            self.steps: list[int] = []

        def update(self, n: int) -> None:
            self.steps.append(n)

    bar = Bar()
    seen = [list(batch) for batch in batches(list(range(100)), bar, 16)]
    assert [len(b) for b in seen][:5] == [1, 2, 4, 8, 16]
    assert [i for b in seen for i in b] == list(range(100)) and bar.steps == [len(b) for b in seen]
    slow = Bar()
    sizes = []
    for batch in batches(list(range(6)), slow, 16):
        sizes.append(len(batch))
        time.sleep(0.25)  # each batch slower than two bar steps: stay at one item
    assert sizes == [1] * 6


@pytest.mark.parametrize(
    ("argv", "label"),
    [
        (["rank", str(MANY)], "ranking:"),
        (["sample", str(MESH), "-n", "30", "--out", "{tmp}/x.csv"], "scoring:"),
        (["search", str(MESH), "--budget", "64"], "searching:"),
    ],
    ids=lambda v: v if isinstance(v, str) else v[0],
)
def test_long_commands_show_a_progress_bar(argv, label, tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.setenv("GRASPKIT_PROGRESS", "1")
    assert main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == 0
    assert label in capsys.readouterr().err


def test_analyze_with_twenty_contacts_is_quick_and_says_what_is_not_computable(
    tmp_path, capsys, monkeypatch
) -> None:
    rng = np.random.default_rng(0)
    points = rng.normal(size=(20, 3))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    spec = {
        "mu": 0.5,
        "contacts": [{"position": p.tolist(), "normal": (-p).tolist()} for p in points],
        "external_wrench": [0, 0, -1, 0, 0, 0],
    }
    path = tmp_path / "twenty.yaml"
    path.write_text(yaml.safe_dump(spec))

    def never_build(*args, **kwargs):
        raise AssertionError("the Minkowski points of a too-large wrench space were built")

    monkeypatch.setattr("graspkit.statics._quality_hull.linf_points", never_build)
    assert main(["analyze", str(path)]) == 0
    out = capsys.readouterr().out
    lines = {line.split(":")[0].strip(): line for line in out.splitlines()}
    label = "wrench space volume Linf"
    assert "not computable: " in lines[label] and "Minkowski points" in lines[label]
    # L∞ ε needs no Minkowski points: the support function gives it.
    assert "not computable" not in lines["epsilon Linf (each normal force <= 1)"]
    assert not re.search(r"\b(nan|inf)\b", out.lower())
    assert main(["analyze", str(path), "--json"]) == 0
    quality = json.loads(capsys.readouterr().out)["quality"]
    assert quality["volume_linf"] is None and "Minkowski" in quality["notes"]["volume_linf"]
    assert quality["epsilon_linf"] > quality["epsilon_l1"] > 0


def test_nan_and_inf_are_never_printed_as_numbers() -> None:
    from graspkit.io.spec import build_grasp, load_spec

    real = gk.quality.summary(build_grasp(load_spec(SPHERE)))
    fields = {f.name for f in dataclasses.fields(real)}
    changes = {"epsilon_l1": float("nan"), "isotropy": float("inf"), "resistance": float("nan")}
    if "notes" in fields:
        changes["notes"] = {"epsilon_l1": "the closure test was inconclusive"}
    broken = dataclasses.replace(real, **changes)
    text = "\n".join(quality_lines(broken))
    assert not re.search(r"\b(nan|inf)\b", text.lower())
    assert text.count("not computable") == 3
    if "notes" in fields:
        assert "not computable: the closure test was inconclusive" in text
    table = ranking_table(
        [{"source": "a", "epsilon": None, "is_closure": False, "torque_scale": float("nan")}]
    )
    assert "not computable" in table and not re.search(r"\bnan\b", table.lower())


def test_a_singular_hand_says_which_index_is_not_computable(capsys) -> None:
    assert main(["hand", "planar_two_finger"]) == 0
    out = capsys.readouterr().out
    assert "transformation uniformity sigma_max/sigma_min: not computable" in out
    assert not re.search(r"\b(nan|inf)\b", out.lower())
    assert main(["hand", "planar_two_finger", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["transformation_uniformity"] is None


def test_genuine_bugs_are_not_swallowed(monkeypatch) -> None:
    from graspkit.cli import statics

    def broken(args):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(statics, "analyze", broken)
    with pytest.raises(ZeroDivisionError):
        main(["analyze", str(SPHERE)])


def _commands(parser):
    """Every (sub)command's parser, by its full name (``learn train`` included)."""
    import argparse

    found = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found[name] = sub
                found.update({f"{name} {k}": v for k, v in _commands(sub).items()})
    return found


def test_shared_options_read_the_same_in_every_command() -> None:
    """--seed, --workers, --mu, --edges and --min-spacing come from cli.common: one type, one
    range and one default wherever a command takes them."""
    import argparse

    commands = _commands(_parser())
    seen = {"seed": [], "workers": [], "mu": [], "edges": [], "min_spacing": []}
    for name, sub in commands.items():
        for action in sub._actions:
            if action.dest in seen:
                seen[action.dest].append((name, action))
    assert {n for n, _ in seen["seed"]} == {
        "sample", "search", "grasp", "validate", "dataset", "learn train",
    }  # fmt: skip
    assert {n for n, _ in seen["workers"]} == {"validate", "dataset", "grasp"}
    for name, action in seen["seed"]:
        assert action.default == defaults.SEED and action.type("7") == 7, name
        with pytest.raises(argparse.ArgumentTypeError, match="integer >= 0"):
            action.type("-1")
    for name, action in seen["workers"]:
        assert action.default is None and action.metavar == "N", name
        with pytest.raises(argparse.ArgumentTypeError, match="integer >= 1"):
            action.type("0")
    for name, action in seen["mu"]:
        assert action.default == defaults.MU, name
        assert action.help == "friction coefficient (>= 0)", name
        with pytest.raises(argparse.ArgumentTypeError, match="finite number from 0"):
            action.type("-0.1")
    for name, action in seen["edges"] + seen["min_spacing"]:
        assert action.type.__name__ in ("integer", "number"), name
