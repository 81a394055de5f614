"""``graspkit hand PATH``: any loadable model file, ``--list-joints`` (text, JSON), ``--theta``."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from graspkit import hand
from graspkit.cli import main
from graspkit.io.report import coupling_formula

COUPLED_HAND = """\
<mujoco model="coupled_two_finger">
  <compiler angle="radian"/>
  <worldbody>
    <body name="mount">
      <joint name="wrist" type="hinge" axis="0 1 0" range="-0.5 0.5"/>
      <geom type="box" size="0.01 0.01 0.01"/>
      <body name="palm" pos="0 0 0.02">
        <geom type="box" size="0.04 0.02 0.005"/>
        <body name="a_base" pos="0.03 0 0">
          <joint name="a_abduct" type="hinge" axis="0 0 1" range="-0.5 0.5"/>
          <geom type="sphere" size="0.008"/>
          <body name="a_proximal" pos="0 0 0.01">
            <joint name="a_flex0" type="hinge" axis="0 1 0" range="0 1.6"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.007"/>
            <body name="a_distal" pos="0 0 0.05">
              <joint name="a_flex1" type="hinge" axis="0 1 0" range="0 1.6"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.007"/>
              <site name="a_tip" pos="0 0 0.04"/>
            </body>
          </body>
        </body>
        <body name="b_base" pos="-0.03 0 0">
          <joint name="b_spin" type="hinge" axis="0 0 1" limited="false"/>
          <geom type="sphere" size="0.008"/>
          <body name="b_distal" pos="0 0 0.01">
            <joint name="b_slide" type="slide" axis="0 0 1" range="0 0.02"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.007"/>
            <site name="b_tip" pos="0 0 0.05"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint joint1="a_flex1" joint2="a_flex0" polycoef="0 0.8 0 0 0"/>
  </equality>
</mujoco>
"""
"""Two fingers on a palm below a wrist joint: finger a's distal joint follows its proximal one
(0.8 times), finger b has an unbounded hinge and a slide."""

INDEPENDENT = ["a_abduct", "a_flex0", "b_spin", "b_slide"]


def shadow_hand() -> Path | None:
    spec = importlib.util.find_spec("gymnasium_robotics")
    if spec is None or not spec.submodule_search_locations:
        return None
    path = Path(spec.submodule_search_locations[0]) / "envs/assets/hand/reach.xml"
    return path if path.is_file() else None


SHADOW = shadow_hand()
needs_shadow = pytest.mark.skipif(SHADOW is None, reason="needs gymnasium-robotics (test extra)")


@pytest.fixture
def coupled(tmp_path: Path) -> Path:
    path = tmp_path / "coupled_hand.xml"
    path.write_text(COUPLED_HAND, encoding="utf-8")
    return path


def run(capsys: pytest.CaptureFixture, argv: list[str]) -> str:
    """Run the command line; it must exit 0 and print nothing on standard error."""
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert err == ""
    return out


def fails(capsys: pytest.CaptureFixture, argv: list[str], *needles: str) -> str:
    """Run the command line; it must exit 2 with one line naming every needle."""
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("graspkit: error: "), err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, (needle, err)
    return err


def test_list_joints_shows_palm_base_joints_fingers_limits_and_couplings(capsys, coupled):
    out = run(capsys, ["hand", str(coupled), "--list-joints"])
    assert "palm 'palm'" in out
    assert "4 independent joints" in out
    base = out.split("Base joints")[1].split("Finger")[0]
    assert "wrist = 0" in base
    for tip in ("'a_tip'", "'b_tip'"):
        assert f"tip {tip}" in out
    rows = [line.split() for line in out.splitlines() if line.startswith("  ")]
    lines = {row[1]: " ".join(row) for row in rows if row[0] == "-" or row[0].startswith("[")}
    for index, name in enumerate(INDEPENDENT):
        assert lines[name].split()[0] == f"[{index}]", lines[name]
    assert "[-0.5, 0.5]" in lines["a_abduct"]
    assert "[0, 0.02]" in lines["b_slide"]
    assert "unbounded" in lines["b_spin"]
    assert lines["a_flex1"].split()[0] == "-"  # coupled: not a coordinate
    assert "coupled: a_flex1 = 0.8 a_flex0" in lines["a_flex1"]
    assert "coupled" not in lines["a_flex0"]
    assert "Couplings" in out
    assert out.count("coupled: a_flex1 = 0.8 a_flex0") == 2  # in its finger and the list


def test_list_joints_json_has_the_same_content(capsys, coupled):
    report = json.loads(run(capsys, ["hand", str(coupled), "--list-joints", "--json"]))
    assert report["model"] == str(coupled)
    assert report["palm"] == "palm"
    assert report["base_joints"] == {"wrist": 0.0}
    assert report["num_joints"] == 4
    assert report["joint_names"] == INDEPENDENT
    assert report["joint_limits"][INDEPENDENT.index("b_spin")] == [None, None]
    assert report["joint_limits"][INDEPENDENT.index("a_abduct")] == [-0.5, 0.5]
    fingers = {finger["tip"]: finger for finger in report["fingers"]}
    assert set(fingers) == {"a_tip", "b_tip"}
    a_joints = [joint["name"] for joint in fingers["a_tip"]["joints"]]
    assert a_joints == ["a_abduct", "a_flex0", "a_flex1"]
    flex1 = fingers["a_tip"]["joints"][2]
    assert flex1["index"] is None
    assert flex1["coupled_to"] == "a_flex0"
    assert (flex1["lower"], flex1["upper"]) == (0.0, 1.6)
    (coupling,) = report["couplings"]
    assert coupling["joint"] == "a_flex1"
    assert coupling["source"] == "a_flex0"
    assert coupling["polycoef"][:2] == [0.0, 0.8]
    assert coupling["formula"] == "a_flex1 = 0.8 a_flex0"


def test_a_model_file_takes_theta_of_its_independent_joints(capsys, coupled):
    out = run(capsys, ["hand", str(coupled), "--theta", "0.1,0.5,0.2,0.01"])
    assert "2 fingers, 4 joints" in out
    assert "J_h" in out
    default = json.loads(run(capsys, ["hand", str(coupled), "--json"]))
    assert len(default["theta"]) == 4
    negative = json.loads(run(capsys, ["hand", str(coupled), "--theta", "-0.2,0.5,0,0", "--json"]))
    assert negative["theta"] == [-0.2, 0.5, 0.0, 0.0]
    fails(capsys, ["hand", str(coupled), "--theta", "0.1,0.5,0.2"], "--theta", "4")
    fails(capsys, ["hand", str(coupled), "--theta", "0.1,0.5,0.2,0.5"], "b_slide", "limits")


def test_palm_option_picks_the_palm_body(capsys, coupled):
    report = json.loads(
        run(capsys, ["hand", str(coupled), "--palm", "palm", "--list-joints", "--json"])
    )
    assert report["palm"] == "palm"
    assert report["base_joints"] == {"wrist": 0.0}
    fails(capsys, ["hand", "three_finger", "--palm", "palm"], "--palm", "shipped")


def test_bad_model_files_are_one_line_errors(capsys, tmp_path):
    missing = tmp_path / "no_such_hand.xml"
    fails(capsys, ["hand", str(missing), "--list-joints"], str(missing))
    fails(capsys, ["hand", str(missing)], str(missing))
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><body name='palm'>", encoding="utf-8")
    fails(capsys, ["hand", str(broken), "--list-joints"], str(broken))


def test_list_joints_refuses_posture_options(capsys, coupled):
    fails(capsys, ["hand", str(coupled), "--list-joints", "--theta", "0,0,0,0"], "--theta")
    fails(capsys, ["hand", "--list", "--list-joints"], "--list")


def test_list_still_lists_the_shipped_models_and_they_list_their_joints(capsys):
    names = run(capsys, ["hand", "--list"]).split()
    assert "three_finger" in names
    report = json.loads(run(capsys, ["hand", "three_finger", "--list-joints", "--json"]))
    assert len(report["fingers"]) == 3
    assert report["num_joints"] == 9
    assert report["couplings"] == []
    assert "Couplings: none" in run(capsys, ["hand", "three_finger", "--list-joints"])


@needs_shadow
def test_the_shadow_hand_lists_its_joints(capsys):
    out = run(capsys, ["hand", str(SHADOW), "--list-joints"])
    assert "palm 'robot0:palm'" in out
    base = out.split("Base joints")[1].split("Finger")[0]
    assert "robot0:WRJ1" in base
    assert "robot0:WRJ0" in base
    assert out.count("\nFinger ") == 5
    for tip in ("fftip", "mftip", "rftip", "lftip", "thtip"):
        assert tip in out
    report = json.loads(run(capsys, ["hand", str(SHADOW), "--list-joints", "--json"]))
    assert report["num_joints"] == 22
    assert set(report["base_joints"]) == {"robot0:WRJ1", "robot0:WRJ0"}
    assert len(report["fingers"]) == 5
    assert report["couplings"] == []
    thumb = next(f for f in report["fingers"] if "th" in f["tip"])
    assert [j["name"] for j in thumb["joints"]] == [f"robot0:THJ{k}" for k in (4, 3, 2, 1, 0)]


@needs_shadow
def test_the_shadow_hand_takes_theta(capsys):
    report = json.loads(run(capsys, ["hand", str(SHADOW), "--json"]))
    assert len(report["theta"]) == 22
    assert report["J_h_shape"][1] == 22
    theta = ",".join(["0.1"] * 21 + ["-0.1"])
    assert "5 fingers, 22 joints" in run(capsys, ["hand", str(SHADOW), "--theta", theta])
    fails(capsys, ["hand", str(SHADOW), "--theta", "0.1,0.2"], "--theta", "22")


@pytest.mark.parametrize(
    ("coupling", "formula"),
    [
        (hand.Coupling("a", "b", (0.0, 1.0)), "a = b"),
        (hand.Coupling("a", "b", (0.0, -1.0)), "a = -b"),
        (hand.Coupling("a", "b", (0.0, 0.8)), "a = 0.8 b"),
        (
            hand.Coupling("a", "b", (0.2, -1.0, 0.5), 0.1, 0.3),
            "a = 0.3 - (b - 0.3) + 0.5 (b - 0.3)^2",
        ),
        (hand.Coupling("a", None, (0.2,), 0.1), "a = 0.3 (fixed)"),
        (hand.Coupling("a", "b", (0.0, 0.0)), "a = 0"),
    ],
)
def test_coupling_formulas_read_like_the_polynomial(coupling, formula):
    assert coupling_formula(coupling) == formula
