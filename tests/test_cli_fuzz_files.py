"""Fuzz the other files a user hands the command line: meshes, hand models, learned models.

As in ``test_cli_fuzz.py``: whatever the file holds, the command answers (exit 0) or refuses it
with exactly one line, ``graspkit: error: ...``, naming the file, never a traceback.
"""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import given
from hypothesis import strategies as st

from graspkit import hand, objects
from tests.test_cli_fuzz import FUZZ, check

STRANGE_TEXT = ["nan", "inf", "-1", "0", "1e300", "1e-300", "", "a b c", "1.5 0", "0 0 0 0 0 0 0"]
"""Replacements for an attribute of a hand file."""


@st.composite
def meshes(draw: st.DrawFn) -> trimesh.Trimesh:
    """A box or a ball, then broken: scaled, flattened, a bad vertex, faces lost or repeated."""
    base = draw(st.sampled_from(["box", "ball"]))
    mesh = (
        trimesh.creation.box((0.05, 0.04, 0.03))
        if base == "box"
        else trimesh.creation.icosphere(1, 0.03)
    )
    vertices, faces = mesh.vertices.copy(), mesh.faces.copy()
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    for change in draw(
        st.lists(
            st.sampled_from(["scale", "flat", "bad", "drop", "repeat", "flip", "shuffle"]),
            max_size=3,
        )
    ):
        if change == "scale":
            vertices = vertices * draw(st.sampled_from([0.0, 1e-12, 1e-7, 1e6, 1e200]))
        elif change == "flat":
            vertices[:, 2] = 0.0
        elif change == "bad":
            vertices[rng.integers(len(vertices)), rng.integers(3)] = draw(
                st.sampled_from([np.nan, np.inf, 1e300])
            )
        elif change == "drop":
            faces = faces[rng.random(len(faces)) < 0.7] if len(faces) > 1 else faces
        elif change == "repeat":
            faces = np.concatenate([faces, faces[: max(1, len(faces) // 3)]])
        elif change == "flip":
            faces = faces[:, ::-1]
        else:
            faces = rng.integers(0, len(vertices), size=faces.shape)
    return trimesh.Trimesh(vertices, faces, process=False, validate=False)


def test_broken_meshes(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    @FUZZ
    @given(mesh=meshes(), suffix=st.sampled_from([".stl", ".obj", ".ply"]))
    def run(mesh: trimesh.Trimesh, suffix: str) -> None:
        path = tmp_path / f"mesh{suffix}"
        try:
            mesh.export(path)
        except (ValueError, TypeError):
            return  # trimesh could not write it: nothing for graspkit to read
        check(["sample", str(path), "-n", "3", "--out", str(tmp_path / "g.json")], path, capsys)

    run()


def test_mesh_files_of_random_bytes(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    box = tmp_path / "box.stl"
    trimesh.creation.box((0.05,) * 3).export(box)
    whole = box.read_bytes()

    @FUZZ
    @given(
        data=st.one_of(
            st.binary(max_size=300),
            st.integers(0, len(whole)).map(lambda n: whole[:n]),  # cut off
            st.integers(84, len(whole) - 1).map(lambda n: whole[:n] + b"\xff" + whole[n + 1 :]),
        ),
        suffix=st.sampled_from([".stl", ".obj", ".ply", ".off"]),
    )
    def run(data: bytes, suffix: str) -> None:
        path = tmp_path / f"bytes{suffix}"
        path.write_bytes(data)
        check(["sample", str(path), "-n", "3", "--out", str(tmp_path / "g.json")], path, capsys)

    run()


@st.composite
def hand_files(draw: st.DrawFn) -> str:
    """The shipped three-finger hand with an attribute replaced or an element removed."""
    root = ElementTree.parse(hand.models.path("three_finger")).getroot()
    elements = [e for e in root.iter() if e is not root]
    for _ in range(draw(st.integers(1, 3))):
        element = draw(st.sampled_from(elements))
        if draw(st.booleans()) and element.attrib:
            key = draw(st.sampled_from(sorted(element.attrib)))
            element.set(key, draw(st.sampled_from(STRANGE_TEXT)))
        else:
            for parent in root.iter():
                if element in list(parent):
                    parent.remove(element)
                    break
    return ElementTree.tostring(root, encoding="unicode")


def test_mutated_hand_files(tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)

    @FUZZ
    @given(text=hand_files())
    def run(text: str) -> None:
        path = tmp_path / "hand.xml"
        path.write_text(text, encoding="utf-8")
        check(["hand", str(path), "--list-joints"], path, capsys)
        assert not (tmp_path / "MUJOCO_LOG.TXT").exists()  # MuJoCo's warnings stay caught

    run()


def test_hand_files_of_random_bytes(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    @FUZZ
    @given(data=st.binary(max_size=200), suffix=st.sampled_from([".xml", ".urdf"]))
    def run(data: bytes, suffix: str) -> None:
        path = tmp_path / f"hand{suffix}"
        path.write_bytes(data)
        check(["hand", str(path), "--list-joints"], path, capsys)

    run()


@pytest.fixture(scope="module")
def small_dataset(tmp_path_factory) -> Path:
    pytest.importorskip("torch")
    from tests.learn_data import write_dataset

    return write_dataset(
        tmp_path_factory.mktemp("fuzz") / "grasps", {"ball": objects.Sphere(0.04)}, count=12
    )


def test_broken_model_files(tmp_path: Path, capsys: pytest.CaptureFixture, small_dataset) -> None:
    torch = pytest.importorskip("torch")
    from graspkit import learn

    good = tmp_path / "good.pt"
    learn.load().save(good)
    whole = good.read_bytes()
    stored = torch.load(good, weights_only=True)

    def edited(key: str, value: object) -> bytes:
        content = dict(stored)
        content[key] = value
        out = tmp_path / "edited.pt"
        torch.save(content, out)
        return out.read_bytes()

    variants = [
        edited("format_version", "two"),
        edited("features", None),
        edited("network", {"width": -1, "pair": 3}),
        edited("weights", {"nothing": torch.zeros(2)}),
        edited("training", "not a record"),
        edited("training", {"domain": {"contacts": "3", "models": [], "mu": 1, "gamma": None}}),
    ]

    @FUZZ
    @given(
        data=st.one_of(
            st.binary(max_size=300),
            st.integers(0, len(whole) - 1).map(lambda n: whole[:n]),
            st.sampled_from(variants),
        )
    )
    def run(data: bytes) -> None:
        path = tmp_path / "model.pt"
        path.write_bytes(data)
        check(["learn", "eval", str(path), str(small_dataset)], path, capsys)

    run()
