"""Meshes a new user loads: degenerate, non-finite, overlapping, cut off."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

import graspkit as gk
from graspkit import objects, synthesis
from graspkit.cli import main
from graspkit.errors import InputError
from graspkit.geometry.objects import MeshRepairWarning


def saved(mesh: trimesh.Trimesh, path: Path) -> Path:
    mesh.export(path)
    return path


def one_triangle() -> trimesh.Trimesh:
    return trimesh.Trimesh([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]], [[0, 1, 2]], process=False)


def zero_area_triangle() -> trimesh.Trimesh:
    return trimesh.Trimesh([[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0]], [[0, 1, 2]], process=False)


def overlapping_boxes() -> trimesh.Trimesh:
    """Two 10 x 5 x 5 cm boxes crossing at the origin: 2.5e-4 m³ each, 1.25e-4 shared."""
    return trimesh.util.concatenate(
        [trimesh.creation.box((0.1, 0.05, 0.05)), trimesh.creation.box((0.05, 0.1, 0.05))]
    )


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (one_triangle, r"the mesh is flat \(its 3 vertices lie in a plane"),
        (zero_area_triangle, r"the mesh is flat"),
        (
            lambda: trimesh.creation.box((5e-9,) * 3),
            r"the mesh is 8.66e-09 m across, below 1e-06 m",
        ),
    ],
    ids=["one triangle", "zero-area triangle", "5 nm box"],
)
def test_a_degenerate_mesh_is_refused_when_loaded(tmp_path: Path, make, message) -> None:
    path = saved(make(), tmp_path / "degenerate.stl")
    with pytest.raises(InputError, match=rf"degenerate\.stl: {message}"):
        objects.load(path)
    with pytest.raises(InputError, match=message):
        objects.from_trimesh(make())


@pytest.mark.parametrize("command", ["sample", "search"])
def test_the_cli_refuses_a_one_triangle_mesh_in_one_line(tmp_path: Path, capsys, command) -> None:
    path = saved(one_triangle(), tmp_path / "tri.stl")
    assert (
        main([command, str(path), *(["--out", str(tmp_path / "g.json")] * (command == "sample"))])
        == 2
    )
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "tri.stl: the mesh is flat" in err


def test_a_nan_vertex_is_named_not_dropped(tmp_path: Path) -> None:
    box = trimesh.creation.box((0.05,) * 3)
    vertices = box.vertices.copy()
    vertices[3, 1] = np.nan
    path = tmp_path / "nan.obj"
    trimesh.Trimesh(vertices, box.faces, process=False).export(path)
    with pytest.raises(
        InputError, match=r"nan\.obj: vertex 3 is \[.*nan.*\] \(1 vertex not finite"
    ):
        objects.load(path)


def test_overlapping_bodies_are_replaced_by_their_union(tmp_path: Path) -> None:
    path = saved(overlapping_boxes(), tmp_path / "boxes.stl")
    with pytest.warns(
        MeshRepairWarning, match="2 closed bodies overlap .* replaced by their union"
    ):
        obj = objects.load(path)
    # Inclusion–exclusion by hand: 2.5e-4 + 2.5e-4 − 1.25e-4.
    assert obj.volume == pytest.approx(3.75e-4, rel=1e-6)
    assert obj.mass_properties == "exact"
    np.testing.assert_allclose(obj.center_of_mass, 0.0, atol=1e-9)
    # No surface sample lies inside either box (before: 306 of 2,000 inside the other one).
    points, _ = synthesis.random_grasps(obj, 1, 2000, 0)
    for box in overlapping_boxes().split():
        depth = trimesh.proximity.signed_distance(box, points.reshape(-1, 3))  # > 0 inside
        assert depth.max() < 1e-9


def test_disjoint_bodies_are_kept_as_they_are() -> None:
    apart = trimesh.util.concatenate(
        [
            trimesh.creation.box((0.05,) * 3),
            trimesh.creation.box((0.05,) * 3).apply_translation([0.2, 0, 0]),
        ]
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        obj = objects.from_trimesh(apart)
    assert obj.volume == pytest.approx(2 * 0.05**3) and len(obj.mesh.faces) == 24


@pytest.mark.parametrize("cut", [0.5, 0.99])
def test_a_cut_off_binary_stl_says_so(tmp_path: Path, cut: float) -> None:
    path = saved(trimesh.creation.box((0.05,) * 3), tmp_path / "box.stl")
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * cut)])
    with pytest.raises(
        InputError, match=r"box\.stl: a cut-off or damaged binary STL: its header counts 12"
    ):
        objects.load(path)


def test_an_ascii_stl_still_loads(tmp_path: Path) -> None:
    path = tmp_path / "box.stl"
    path.write_text(trimesh.exchange.stl.export_stl_ascii(trimesh.creation.box((0.05,) * 3)))
    assert objects.load(path).volume == pytest.approx(0.05**3)


def test_a_grasp_on_the_repaired_boxes_is_decided() -> None:
    with pytest.warns(MeshRepairWarning):
        obj = objects.from_trimesh(overlapping_boxes())
    points, normals = synthesis.random_grasps(obj, 3, 4, 0)
    result = gk.force_closure(gk.Grasp.from_normals(points, normals, gk.HardFinger(0.5)))
    assert result.status.shape == (4,)
