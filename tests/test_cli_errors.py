"""Every bad input of the command line: one line `graspkit: error: ...` and exit status 2."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from graspkit.cli import main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SPHERE = EXAMPLES / "three_fingers_sphere.yaml"
ROLL = EXAMPLES / "ball_square_loop.yaml"
HAND_OBJECT = EXAMPLES / "three_finger_ball.yaml"
MANY = EXAMPLES / "sphere_grasps.json"
MESH = EXAMPLES / "objects" / "cup.stl"
THETA = "0.1,0.6,0.8,-0.2,0.5,0.9,0,0.7,0.6"
PYDANTIC_WORDS = ("pydantic", "Spec", "BaseModel", "Input should", "Traceback", "validation error")


def fails(capsys: pytest.CaptureFixture, argv: list[str], *needles: str) -> str:
    """Run the command line; it must exit 2 with one line naming every needle."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("graspkit: error: "), err
    for needle in needles:
        assert needle in err, (needle, err)
    for word in PYDANTIC_WORDS:
        assert word not in err, (word, err)
    return err


def binary(tmp_path: Path, name: str) -> Path:
    path = tmp_path / name
    path.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe\x00binary")
    return path


@pytest.mark.parametrize(
    "argv",
    [
        ["analyze", "{spec}"],
        ["rank", "{spec}"],
        ["roll", "{spec}"],
        ["hand", "three_finger", "--object", "{spec}"],
    ],
    ids=["analyze", "rank", "roll", "hand --object"],
)
@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_binary_spec_files_are_refused(argv, suffix, tmp_path, capsys) -> None:
    path = binary(tmp_path, "picture" + suffix)
    args = [a.replace("{spec}", str(path)) for a in argv]
    fails(capsys, args, str(path), "not a UTF-8 text file")


def test_a_directory_as_spec_is_refused(tmp_path, capsys) -> None:
    fails(capsys, ["analyze", str(tmp_path)], str(tmp_path), "cannot read")


@pytest.mark.parametrize(
    "argv",
    [
        ["analyze", str(SPHERE), "--plot", "{missing}/x.png"],
        ["rank", str(SPHERE), "--out", "{missing}/x.csv"],
        ["roll", str(ROLL), "--out", "{missing}/x.csv"],
        ["roll", str(ROLL), "--plot", "{missing}/x.svg"],
        ["hand", "three_finger", "--plot", "{missing}/x.png"],
        ["sample", str(MESH), "-n", "5", "--out", "{missing}/x.parquet"],
        ["search", str(MESH), "--budget", "40", "--out", "{missing}/x.json"],
        ["search", str(MESH), "--budget", "40", "--plot", "{missing}/x.html"],
    ],
    ids=[
        "analyze --plot",
        "rank --out",
        "roll --out",
        "roll --plot",
        "hand --plot",
        "sample --out",
        "search --out",
        "search --plot",
    ],
)
def test_outputs_in_a_missing_directory_are_refused(argv, tmp_path, capsys) -> None:
    missing = tmp_path / "no" / "such"
    args = [a.replace("{missing}", str(missing)) for a in argv]
    option = "--plot" if "--plot" in args else "--out"
    fails(capsys, args, option, "does not exist", str(missing))
    assert not missing.exists()


@pytest.mark.parametrize("command", ["sample", "search"])
@pytest.mark.parametrize(
    ("option", "value", "words"),
    [
        ("--seed", "-1", ("--seed", "integer >= 0", "'-1'")),
        ("--seed", "1.5", ("--seed", "integer >= 0")),
        ("--min-spacing", "-0.01", ("--min-spacing", "from 0", "'-0.01'")),
        ("--min-spacing", "nan", ("--min-spacing", "finite")),
        ("--fingers", "1", ("--fingers", "integer from 2 to 1000")),
        ("--fingers", "100000", ("--fingers", "integer from 2 to 1000", "100000")),
        ("--edges", "100", ("--edges", "from 3 to 64")),
    ],
)
def test_bad_numbers_on_sample_and_search(command, option, value, words, tmp_path, capsys):
    extra = ["--out", str(tmp_path / "x.parquet")] if command == "sample" else []
    fails(capsys, [command, str(MESH), option, value, *extra], *words)


def test_an_impossible_spacing_says_how_many_grasps_violate_it(tmp_path, capsys) -> None:
    out = tmp_path / "x.csv"
    err = fails(capsys, ["sample", str(MESH), "-n", "5", "--min-spacing", "5", "--out", str(out)])
    assert "min_spacing" in err and "of 5" in err


@pytest.mark.parametrize(
    ("line", "field"),
    [
        ("external_wrench: [0, 0, -1.0e12, 0, 0, 0]", "external_wrench[2]"),
        ("external_wrench: [0, 0, .inf, 0, 0, 0]", "external_wrench[2]"),
        ("external_wrench: [0, 0, .nan, 0, 0, 0]", "external_wrench[2]"),
        ("torque_scale: 1.0e-300", "torque_scale"),
        ("torque_scale: .inf", "torque_scale"),
        ("max_normal: 0", "max_normal"),
        ("edges: 1000000000000000000000", "edges"),
        ("mu: 1.0e+300", "mu"),
    ],
)
def test_huge_tiny_and_non_finite_numbers_are_refused(line, field, tmp_path, capsys) -> None:
    text = SPHERE.read_text()
    key = line.split(":")[0]
    kept = [row for row in text.splitlines() if not row.startswith(key + ":")]
    path = tmp_path / "bad.yaml"
    path.write_text("\n".join([*kept, line]) + "\n")
    fails(capsys, ["analyze", str(path)], str(path), field)


def test_nan_in_a_json_spec_is_refused(tmp_path, capsys) -> None:
    path = tmp_path / "bad.json"
    path.write_text('{"mu": 0.5, "contacts": [{"position": [NaN, 0, 0], "normal": [-1, 0, 0]}]}')
    fails(capsys, ["analyze", str(path)], str(path), "contacts[0].position[0]", "finite")


def test_spec_errors_name_the_file_and_field_without_class_names(tmp_path, capsys) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("mu: 0.5\ncontacts: [3]\n")
    fails(capsys, ["analyze", str(path)], str(path), "contacts[0]", "mapping")
    path.write_text("contacts:\n  - {position: [1, 0, 0], normal: [-1, 0, 0]}\n")
    fails(capsys, ["analyze", str(path)], str(path), "contacts[0].mu")
    path.write_text("mu: 0.5\ncontacts:\n  - {position: [1, 0, 0], normal: [0, 0, 0]}\n")
    fails(capsys, ["analyze", str(path)], str(path), "contacts[0].normal")
    path.write_text("mu: 0.5\nmodel: sticky\ncontacts:\n  - {position: [1, 0], normal: [-1, 0]}")
    fails(capsys, ["analyze", str(path)], str(path), "model", "'elliptic'")
    bad_many = tmp_path / "many.yaml"
    bad_many.write_text(
        "grasps:\n  - mu: 0.5\n    contacts: [{position: [1, 0, 0], normal: [-1, 0, 0]}]\n"
        "  - contacts: [{position: [1, 0, 0], normal: [-1, 0, 0]}]\n"
    )
    fails(capsys, ["rank", str(bad_many)], str(bad_many), "grasps[1]", "contacts[0].mu")


def test_roll_spec_errors_name_the_file_and_field(tmp_path, capsys) -> None:
    path = tmp_path / "bad.yaml"
    text = ROLL.read_text()
    path.write_text(text.replace("{type: plane}", "{type: pancake}"))
    fails(capsys, ["roll", str(path)], str(path), "object", "'plane'")
    path.write_text(text.replace("omega: [1.0, 0.0, 0.0]}", "v: [0, 0, 1], omega: [1, 0, 0]}"))
    fails(capsys, ["roll", str(path)], str(path), "inputs[0]", "v_z")
    path.write_text(text.replace("duration: 0.6", "duration: 100000"))
    fails(capsys, ["roll", str(path)], str(path), "inputs", "at most 1000")
    path.write_text(text.replace("samples: 121", "samples: 1"))
    fails(capsys, ["roll", str(path)], str(path), "samples")
    path.write_text(text.replace("alpha_f: [0.0, 0.0]", "alpha_f: [1.5707963267948966, 0]"))
    fails(capsys, ["roll", str(path)], str(path), "contact.alpha_f")


def test_joint_angles_outside_the_limits_are_refused(capsys) -> None:
    fails(
        capsys,
        ["hand", "three_finger", "--theta", "0.1,0.6,0.8,-0.2,0.5,0.9,0,0.7,2.5"],
        "--theta[8] = 2.5",
        "outside its limits [0, 1.6]",
    )
    fails(capsys, ["hand", "three_finger", "--theta", "1,2"], "--theta", "9 angles")
    fails(capsys, ["hand", "three_finger", "--theta", "0,nan"], "--theta", "finite")


def test_hand_options_are_checked(capsys) -> None:
    fails(capsys, ["hand", "three_finger", "--contact", "sticky"], "--contact", "'elliptic'")
    fails(capsys, ["hand", "three_finger", "--mu", "-1"], "--mu")
    fails(capsys, ["hand", "three_finger", "--wrench", "0,0,-1"], "--wrench", "6")
    fails(capsys, ["hand", "no_such_hand"], "no_such_hand")
    fails(capsys, ["hand"], "model")


def test_object_spec_poses_are_checked_and_named(tmp_path, capsys) -> None:
    text = HAND_OBJECT.read_text()
    path = tmp_path / "object.yaml"
    path.write_text(text.replace("- [1.0, 0.0, 0.0, 0.003926]", "- [2.0, 0.0, 0.0, 0.003926]"))
    fails(
        capsys, ["hand", "three_finger", "--object", str(path)], str(path), "pose", "orthonormal"
    )
    path.write_text(
        text.replace("- [0.0, 0.0, 0.0, 1.0]\ncontacts", "- [0.0, 0.0, 1.0, 1.0]\ncontacts")
    )
    fails(capsys, ["hand", "three_finger", "--object", str(path)], str(path), "pose", "last row")
    path.write_text(text.replace("  - [0.0, 0.0, 0.0, 1.0]\n", "", 1))
    fails(capsys, ["hand", "three_finger", "--object", str(path)], str(path), "contacts[0]", "4x4")
    path.write_text(text.replace("model: hard", "model: sticky"))
    fails(capsys, ["hand", "three_finger", "--object", str(path)], str(path), "model")
    fails(
        capsys,
        ["hand", "planar_two_finger", "--object", str(HAND_OBJECT)],
        str(HAND_OBJECT),
        "contacts",
        "2 fingers",
    )


def test_parquet_without_pyarrow_names_the_extra(tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # as if not installed
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    out = tmp_path / "x.parquet"
    fails(capsys, ["rank", str(MANY), "--out", str(out)], "parquet", "graspkit[parquet]")
    fails(capsys, ["roll", str(ROLL), "--out", str(out)], "graspkit[parquet]")
    assert not out.exists()


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["analyze"], ("spec",)),
        (["analyze", str(SPHERE), "--colour", "red"], ("--colour",)),
        (["frobnicate"], ("frobnicate",)),
        (["analyze", str(SPHERE), "--cone", "round"], ("--cone", "round")),
        (["analyze", str(SPHERE), "--edges", "2"], ("--edges",)),
        (["rank", str(MANY), "--top", "0"], ("--top",)),
        (["rank", str(MANY), "--out", "x.txt"], ("--out", ".csv")),
        (["roll", str(ROLL), "--plot", "x.gif"], ("--plot", ".png")),
        ([], ("COMMAND",)),
    ],
)
def test_usage_errors_are_one_line(argv, words, capsys) -> None:
    fails(capsys, argv, *words)


def test_library_refusals_of_spec_values_name_the_file(tmp_path, capsys) -> None:
    """A torque scale far from the grasp's size is refused by the library; the file is named."""
    path = tmp_path / "tiny.yaml"
    path.write_text(
        "mu: 0.5\ntorque_scale: 1000\ncontacts:\n"
        "  - {position: [0.0001, 0, 0], normal: [-1, 0, 0]}\n"
        "  - {position: [-0.00005, 0.0000866, 0], normal: [0.5, -0.866, 0]}\n"
        "  - {position: [-0.00005, -0.0000866, 0], normal: [0.5, 0.866, 0]}\n"
    )
    fails(capsys, ["analyze", str(path)], str(path), "torque_scale")
    fails(capsys, ["rank", str(path)], str(path), "torque_scale")
