"""Spec files as a new user writes them: the README's own form, booleans, repeated keys."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import graspkit as gk
from graspkit.cli import main
from graspkit.errors import SpecError
from graspkit.io.spec import build_grasp, load_spec

README = Path(__file__).resolve().parent.parent / "README.md"


def readme_spec() -> str:
    """The YAML block of the README's "Spec files" section, as printed there."""
    section = README.read_text(encoding="utf-8").split("## Spec files", 1)[1]
    return re.search(r"```yaml\n(.*?)```", section, re.S).group(1)


def least_normal_force(path: Path) -> float:
    spec = load_spec(path)
    grasp = build_grasp(spec)
    result = gk.contact_forces(grasp, spec.target_wrench, spec.objective, spec.cone)
    return float(result.normal_forces.max())


def test_the_readme_spec_loads_as_printed(tmp_path: Path) -> None:
    path = tmp_path / "readme.yaml"
    path.write_text(readme_spec(), encoding="utf-8")
    assert least_normal_force(path) > 0.0


def test_a_frame_written_as_the_readme_documents_it_is_read_as_rows(tmp_path: Path) -> None:
    # Contact 0's normal (-1, 0, 0) written as the README's comment shows: the axes as rows.
    text = readme_spec()
    x, y, z = [0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]  # x × y = z, z inward
    framed = text.replace("normal: [-1.0, 0.0, 0.0]", f"frame: [{x}, {y}, {z}]", 1)
    assert framed != text
    by_normal, by_frame = tmp_path / "normal.yaml", tmp_path / "frame.yaml"
    by_normal.write_text(text, encoding="utf-8")
    by_frame.write_text(framed, encoding="utf-8")
    grasp = build_grasp(load_spec(by_frame))
    np.testing.assert_allclose(grasp.rotations[0], np.array([x, y, z]).T)
    np.testing.assert_allclose(grasp.normals[0], z)
    # The exact cone is round: the tangents' choice leaves the forces' optimum unchanged.
    assert least_normal_force(by_frame) == pytest.approx(least_normal_force(by_normal), rel=1e-6)


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("mu: true\ncontacts:\n  - {position: [1, 0, 0], normal: [-1, 0, 0]}\n", "mu"),
        ("mu: 0.5\ncontacts:\n  - {position: [true, 0, 0], normal: [-1, 0, 0]}\n", "position"),
        (
            "mu: 0.5\nedges: true\ncone: linear\ncontacts:\n  - {position: [1, 0, 0], "
            "normal: [-1, 0, 0]}\n",
            "edges",
        ),
        ("mu: 0.5\ncontacts:\n  - {position: [1, 0, 0], normal: [-1, 0, 0], mu: false}\n", "mu"),
    ],
)
def test_a_boolean_is_not_a_number(tmp_path: Path, text: str, where: str) -> None:
    path = tmp_path / "bool.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SpecError, match=rf"{where}.*expected .*, got (True|False)"):
        load_spec(path)


@pytest.mark.parametrize(
    ("name", "text"),
    [
        (
            "top.yaml",
            "mu: 0.5\nmu: 0.7\ncontacts:\n  - {position: [1, 0, 0], normal: [-1, 0, 0]}\n",
        ),
        (
            "nested.yaml",
            "mu: 0.5\ncontacts:\n  - position: [1, 0, 0]\n    normal: [-1, 0, 0]\n"
            "    position: [2, 0, 0]\n",
        ),
        (
            "top.json",
            '{"mu": 0.5, "mu": 0.7, "contacts": [{"position": [1, 0, 0], "normal": [-1, 0, 0]}]}',
        ),
    ],
)
def test_a_repeated_key_is_refused(tmp_path: Path, name: str, text: str) -> None:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SpecError, match=r"duplicate key '(mu|position)'"):
        load_spec(path)


def test_the_cli_names_the_repeated_key_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    path = tmp_path / "twice.yaml"
    path.write_text("mu: 0.5\nmu: 0.7\ncontacts:\n  - {position: [1, 0, 0], normal: [-1, 0, 0]}\n")
    assert main(["analyze", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "duplicate key 'mu' at line 2" in err
