"""Objects: sampling, projection and loading."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy import stats

from graspkit import objects

MESHES = Path(__file__).resolve().parent.parent / "examples" / "objects"
PRIMITIVES = [objects.Sphere(0.05), objects.Box([0.1, 0.06, 0.04]), objects.Cylinder(0.03, 0.1)]


def outward_distance(obj: objects.GraspObject, points: np.ndarray) -> np.ndarray:
    """Signed distance to the analytic surface (0 on it)."""
    if isinstance(obj, objects.Sphere):
        return np.linalg.norm(points, axis=1) - obj.r
    if isinstance(obj, objects.Box):
        return np.max(np.abs(points) - obj.half, axis=1)
    radial = np.hypot(points[:, 0], points[:, 1]) - obj.r
    return np.maximum(radial, np.abs(points[:, 2]) - obj.h / 2)


@pytest.mark.parametrize("obj", PRIMITIVES, ids=lambda o: type(o).__name__)
def test_samples_lie_on_the_surface_with_inward_normals(obj: objects.GraspObject) -> None:
    points, normals = obj.sample_surface(2000, seed=1)
    np.testing.assert_allclose(outward_distance(obj, points), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)
    # A small step along the normal goes inside.
    assert np.all(outward_distance(obj, points + 1e-4 * normals) < 0)


def test_sphere_sampling_is_uniform() -> None:
    """Archimedes: z is uniform on [−r, r] for uniform points on a sphere (KS test)."""
    points, _ = objects.Sphere(1.0).sample_surface(5000, seed=2)
    assert stats.kstest(points[:, 2], "uniform", args=(-1, 2)).pvalue > 0.01


def test_box_sampling_is_area_weighted() -> None:
    box = objects.Box([0.1, 0.06, 0.04])
    _, normals = box.sample_surface(30000, seed=3)
    counts = [np.sum(np.abs(normals[:, axis]) > 0.5) for axis in range(3)]
    hx, hy, hz = box.half
    areas = np.array([hy * hz, hx * hz, hx * hy])
    expected = 30000 * areas / areas.sum()
    assert stats.chisquare(counts, expected).pvalue > 0.01


@pytest.mark.parametrize("obj", PRIMITIVES, ids=lambda o: type(o).__name__)
def test_closest_is_idempotent_and_matches_the_analytic_projection(obj) -> None:
    rng = np.random.default_rng(4)
    points = rng.normal(0, 0.06, (500, 3))
    projected, _ = obj.closest(points)
    np.testing.assert_allclose(outward_distance(obj, projected), 0.0, atol=1e-12)
    again, _ = obj.closest(projected)
    np.testing.assert_allclose(again, projected, atol=1e-12)
    if isinstance(obj, objects.Sphere):
        np.testing.assert_allclose(
            projected, obj.r * points / np.linalg.norm(points, axis=1)[:, None]
        )
    # The projection is the nearest surface point: no sampled surface point is closer.
    surface, _ = obj.sample_surface(20000, seed=5)
    nearest = np.min(np.linalg.norm(points[:50, None] - surface[None], axis=2), axis=1)
    assert np.all(np.linalg.norm(points[:50] - projected[:50], axis=1) <= nearest + 1e-12)


def test_mesh_objects_agree_with_their_primitive() -> None:
    mesh = objects.from_trimesh(trimesh.creation.icosphere(5, 0.05))
    assert mesh.watertight
    np.testing.assert_allclose(mesh.center_of_mass, 0.0, atol=1e-6)
    assert mesh.max_radius == pytest.approx(0.05)
    points, normals = mesh.sample_surface(500, seed=0)
    np.testing.assert_allclose(np.linalg.norm(points, axis=1), 0.05, atol=2e-4)
    assert np.all(np.sum(points * normals, axis=1) < 0)  # inward
    projected, _ = mesh.closest(points * 1.3)
    np.testing.assert_allclose(projected, points, atol=2e-3)


@pytest.mark.parametrize("name", ["cup", "l_bracket", "cone", "torus"])
def test_shipped_meshes_load_watertight(name: str) -> None:
    obj = objects.load(MESHES / f"{name}.stl")
    assert obj.watertight and obj.max_radius > 0
    assert "assumed metres" in obj.units or obj.units


def test_bad_mesh_files_give_one_line_errors(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="no such mesh file"):
        objects.load(tmp_path / "absent.stl")
    empty = tmp_path / "empty.stl"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match="empty"):
        objects.load(empty)
    text = tmp_path / "notes.obj"
    text.write_text("this is not a mesh\n")
    with pytest.raises(ValueError, match="mesh"):
        objects.load(text)
    open_mesh = trimesh.creation.icosphere(2, 1.0)
    open_mesh.update_faces(np.arange(len(open_mesh.faces) - 3))
    hole = objects.from_trimesh(open_mesh)
    assert not hole.watertight
    with pytest.raises(ValueError, match="not watertight"):
        _ = hole.center_of_mass
