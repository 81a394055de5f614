"""Hand files with mistakes MuJoCo lets through: inverted ranges, couplings to nothing."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from graspkit import HardFinger, hand
from graspkit.cli import main
from graspkit.errors import InputError
from graspkit.kinematics.handgrasp import HandGrasp
from tests.test_hand import URDF

MJCF = """<mujoco><compiler angle="radian"/><worldbody><body name="palm">
  <body name="l1"><joint name="j1" type="hinge" range="{range}"/>
    <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.05"/><site name="tip" pos="0 0 0.05"/>
  </body></body></worldbody></mujoco>"""


def test_an_inverted_mjcf_range_is_named(tmp_path: Path, capsys) -> None:
    path = tmp_path / "inverted.xml"
    path.write_text(MJCF.format(range="1.5 0"))
    with pytest.raises(InputError, match=r"joint 'j1' has the inverted range 1.5 to 0"):
        hand.load(path)
    assert main(["hand", str(path), "--list-joints"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "write it as '0 1.5'" in err
    # The range the right way round loads, limited.
    path.write_text(MJCF.format(range="0 1.5"))
    assert hand.load(path).joint_limits.tolist() == [[0.0, 1.5]]


def test_an_inverted_urdf_limit_is_named(tmp_path: Path) -> None:
    path = tmp_path / "inverted.urdf"
    path.write_text(URDF.replace('lower="-1" upper="1"', 'lower="1" upper="-1"'))
    with pytest.raises(InputError, match=r"joint 'a' has the inverted range 1 to -1"):
        hand.load(path)


def test_a_urdf_mimic_of_a_missing_joint_is_named(tmp_path: Path) -> None:
    path = tmp_path / "mimic.urdf"
    path.write_text(
        URDF.replace("</joint>\n</robot>", '  <mimic joint="nowhere"/>\n  </joint>\n</robot>')
    )
    assert "nowhere" in path.read_text()
    with pytest.raises(
        InputError,
        match=r"mimic\.urdf: joint 'b' mimics joint 'nowhere', which the file does not define",
    ):
        hand.load(path)


def test_a_urdf_mimic_of_an_existing_joint_is_a_coupling(tmp_path: Path) -> None:
    path = tmp_path / "mimic.urdf"
    path.write_text(
        URDF.replace('type="prismatic"', 'type="revolute"')
        .replace('lower="0" upper="0.03"', 'lower="-1" upper="1"')
        .replace(
            "</joint>\n</robot>", '  <mimic joint="a" multiplier="0.5"/>\n  </joint>\n</robot>'
        )
    )
    loaded = hand.load(path)
    assert len(loaded.couplings) == 1


ONE_FINGER = """<robot name="one">
  <link name="palm"/>
  <link name="l1"><inertial><mass value="0.1"/>
    <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="a" type="revolute">
    <parent link="palm"/><child link="l1"/>
    <origin xyz="0 0 0.02"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_a_one_finger_urdf_answers_a_wrench(tmp_path: Path, capsys) -> None:
    path = tmp_path / "one.urdf"
    path.write_text(ONE_FINGER)
    assert main(["hand", str(path), "--wrench", "0,0,-1,0,0,0"]) == 0
    out = capsys.readouterr().out
    assert "1 fingers, 1 joints" in out and "contact forces" in out
    # The contact normal is the tip frame's z axis (the centroid is the tip itself).
    one = hand.load(path)
    grasp = HandGrasp.at_fingertips(one, [0.0], HardFinger(0.5))
    tip = one.fingertip_poses([0.0])[0]
    np.testing.assert_allclose(grasp.grasp.normals[0], tip[:3, 2], atol=1e-12)


def test_at_fingertips_follows_the_joint_limits_as_the_cli_does(tmp_path: Path, capsys) -> None:
    three = hand.models.load("three_finger")
    theta = three.neutral_theta()
    theta[0] = three.joint_limits[0, 1] + 1.0
    with pytest.raises(InputError, match=r"theta\[0\] = .* is outside its limits"):
        HandGrasp.at_fingertips(three, theta, HardFinger(0.5))
    text = ",".join(f"{v:g}" for v in theta)
    assert main(["hand", "three_finger", "--theta", text]) == 2
    assert "--theta[0]" in capsys.readouterr().err


def test_a_penetrating_hand_grasp_leads_with_the_penetration(capsys) -> None:
    argv = ["grasp", "three_finger", "sphere:0.03", "--palm-pose", "0", "0", "-0.03", "1", "0",
            "0", "0", "--no-close"]  # fmt: skip
    assert main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].startswith("  WARNING: the hand penetrates the object by 8 mm, over the 1 mm")
    assert main([*argv, "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["penetrates"] is True and report["max_penetration"] == 0.001
    # The default, closed grasp touches without entering: no warning.
    assert main(["grasp", "three_finger", "sphere:0.03"]) == 0
    assert "WARNING" not in capsys.readouterr().out


def test_the_readme_names_shadow_hand_files_that_exist() -> None:
    gym = pytest.importorskip("gymnasium_robotics")
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    named = re.findall(r"(?:gymnasium_robotics/)?envs/assets/[\w/]+\.xml", readme)
    assert named, "the README names the Shadow hand's files"
    root = Path(gym.__file__).parent
    for path in named:
        assert (root / path.removeprefix("gymnasium_robotics/")).is_file(), path


def test_mujoco_warnings_name_the_file_and_leave_no_log(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "nan.xml"
    path.write_text(
        MJCF.format(range="0 1.5").replace('size="0.01"', 'size="0.01" rgba="nan 1 1 1"')
    )
    with pytest.warns(UserWarning, match=r"nan\.xml: MuJoCo: XML contains a 'NaN'"):
        hand.load(path)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
