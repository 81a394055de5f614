"""Objects: sampling, projection and loading."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy import stats

import graspkit as gk
from graspkit import objects
from graspkit.errors import InputError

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


SECTIONS = 64
"""Sections of trimesh's tessellated sphere and cylinder: a vertex every 2π/64 about z."""


@pytest.mark.parametrize(
    ("obj", "tessellated"),
    [
        (PRIMITIVES[0], trimesh.creation.uv_sphere(0.05, count=[SECTIONS, SECTIONS])),
        (PRIMITIVES[1], trimesh.creation.box([0.1, 0.06, 0.04])),
        (PRIMITIVES[2], trimesh.creation.cylinder(0.03, 0.1, sections=SECTIONS)),
    ],
    ids=lambda o: type(o).__name__,
)
def test_primitive_bounds_are_trimeshs_bounds_of_the_same_shape(obj, tessellated) -> None:
    # A tessellation's vertices lie on the surface and are 2π/SECTIONS apart, so its bounds
    # are within r (1 − cos(π/SECTIONS)) of the exact ones (exact for the box).
    radius = getattr(obj, "r", 0.0)
    gap = radius * (1 - np.cos(np.pi / SECTIONS))
    assert obj.bounds.shape == (2, 3)
    np.testing.assert_allclose(obj.bounds, tessellated.bounds, rtol=0, atol=gap + 1e-15)
    # Every surface sample lies in the box, and the extremes are reached.
    points, _ = obj.sample_surface(20000, seed=2)
    assert np.all(points >= obj.bounds[0] - 1e-15) and np.all(points <= obj.bounds[1] + 1e-15)
    size = obj.bounds[1] - obj.bounds[0]
    np.testing.assert_allclose(points.min(axis=0), obj.bounds[0], atol=0.01 * size.max())
    np.testing.assert_allclose(points.max(axis=0), obj.bounds[1], atol=0.01 * size.max())


def test_mesh_bounds_are_the_extremes_of_its_vertices() -> None:
    mesh = trimesh.load(MESHES / "l_bracket.stl", force="mesh")
    mesh.apply_translation([0.01, -0.02, 0.03])  # off the origin: no symmetry to hide behind
    obj = objects.from_trimesh(mesh)
    vertices = np.asarray(mesh.vertices)
    np.testing.assert_array_equal(obj.bounds, [vertices.min(axis=0), vertices.max(axis=0)])


@pytest.mark.parametrize("name", ["cup", "l_bracket", "cone", "torus"])
def test_shipped_meshes_load_watertight(name: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing to repair
        obj = objects.load(MESHES / f"{name}.stl")
    assert obj.watertight and obj.max_radius > 0
    assert "assumed metres" in obj.units or obj.units
    assert obj.repairs == () and obj.orientation_verified and not obj.fixed_inside_out
    assert trimesh.load(MESHES / f"{name}.stl", force="mesh").volume > 0  # outward, really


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


def inside_out_copy(source: Path, target: Path) -> Path:
    """``source`` with every face's winding reversed (its normals point into the volume)."""
    mesh = trimesh.load(source, force="mesh")
    mesh.invert()
    mesh.export(target)
    assert trimesh.load(target, force="mesh").volume < 0  # the file really is inside out
    return target


def test_an_inside_out_mesh_is_fixed_and_reported(tmp_path: Path) -> None:
    path = inside_out_copy(MESHES / "cup.stl", tmp_path / "cup_inside_out.stl")
    reference = trimesh.load(MESHES / "cup.stl", force="mesh")  # independent: trimesh's own
    with pytest.warns(objects.MeshRepairWarning, match="cup_inside_out.stl.*inverted"):
        fixed = objects.load(path)
    assert fixed.fixed_inside_out and fixed.orientation_verified
    assert len(fixed.repairs) == 1 and "pointed into the volume" in fixed.repairs[0]
    assert "repairs=1" in repr(fixed)
    assert fixed.mesh.volume == pytest.approx(reference.volume, rel=1e-12)
    np.testing.assert_allclose(fixed.mesh.face_normals, reference.face_normals, atol=1e-12)
    # Sampled normals point into the solid: a small step along them enters it, against
    # them leaves it (trimesh's ray-based containment of the original mesh).
    step = 1e-5  # well below the cup's 4 mm wall
    with pytest.warns(objects.MeshRepairWarning):
        smooth = objects.load(path, smooth=True)
    for obj in (fixed, smooth):
        points, normals = obj.sample_surface(400, seed=2)
        assert np.all(reference.contains(points + step * normals))
        assert not np.any(reference.contains(points - step * normals))
    # ε is the right object's ε: the fixed mesh's scores match those recomputed with the
    # original mesh's normals at the same contacts.
    original = objects.load(MESHES / "cup.stl")
    found = gk.synthesis.search(fixed, budget=160, seed=1, top=5)
    points = found.grasps.positions
    _, true_normals = original.closest(points)
    centre = original.center_of_mass
    truth = gk.Grasp.from_normals(points, true_normals, gk.HardFinger(0.5), centre)
    np.testing.assert_allclose(
        gk.quality.epsilon(truth, torque_scale=original.max_radius), found.scores, atol=1e-9
    )
    assert found.scores[0] > 0.0 and found.torque_scale == pytest.approx(original.max_radius)
    np.testing.assert_allclose(fixed.center_of_mass, original.center_of_mass, atol=1e-12)


def test_an_inside_out_mesh_can_be_refused(tmp_path: Path) -> None:
    path = inside_out_copy(MESHES / "l_bracket.stl", tmp_path / "bracket.stl")
    with pytest.raises(InputError, match=r"bracket\.stl: the mesh is inside out"):
        objects.load(path, inside_out="raise")
    with pytest.raises(InputError, match="inside_out"):
        objects.load(path, inside_out="ignore")


def test_the_callers_mesh_is_not_modified() -> None:
    mesh = trimesh.creation.icosphere(2, 0.05)
    mesh.invert()
    faces = mesh.faces.copy()
    with pytest.warns(objects.MeshRepairWarning):
        obj = objects.from_trimesh(mesh)
    np.testing.assert_array_equal(mesh.faces, faces)
    assert obj.mesh is not mesh and obj.mesh.volume > 0


def outward_count(mesh: trimesh.Trimesh, centre: np.ndarray) -> int:
    """Faces of a sphere-like body about ``centre`` whose normal points away from it."""
    return int(np.sum(np.sum((mesh.triangles_center - centre) * mesh.face_normals, axis=1) > 0))


def test_cavities_keep_their_inward_normals_and_inverted_bodies_are_found() -> None:
    outer, inner = trimesh.creation.icosphere(3, 0.05), trimesh.creation.icosphere(3, 0.03)
    cavity = inner.copy()
    cavity.invert()
    solid_volume = outer.volume - inner.volume  # a hollow ball
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hollow = objects.from_trimesh(trimesh.util.concatenate([outer, cavity]))
    assert hollow.repairs == () and hollow.mesh.volume == pytest.approx(solid_volume)
    # The whole shell inside out: both bodies are inverted back.
    flipped = trimesh.util.concatenate([outer, cavity])
    flipped.invert()
    with pytest.warns(objects.MeshRepairWarning, match="2 of its 2 bodies"):
        repaired = objects.from_trimesh(flipped)
    assert repaired.mesh.volume == pytest.approx(solid_volume)
    # Two separate balls, the second inside out: only it is inverted.
    second = trimesh.creation.icosphere(3, 0.02)
    second.apply_translation([0.2, 0.0, 0.0])
    second.invert()
    with pytest.warns(objects.MeshRepairWarning, match=r"1 of its 2 bodies.*\(bodies 1\)"):
        pair = objects.from_trimesh(trimesh.util.concatenate([outer, second]))
    assert outward_count(pair.mesh, np.zeros(3)) >= len(outer.faces)
    assert pair.mesh.volume == pytest.approx(outer.volume + 4 / 3 * np.pi * 0.02**3, rel=1e-2)
    points, normals = pair.sample_surface(300, seed=0)
    far = points[:, 0] > 0.1
    assert far.any() and np.all(np.sum((points[far] - [0.2, 0, 0]) * normals[far], axis=1) < 0)


def test_inconsistent_winding_of_a_closed_mesh_is_made_consistent() -> None:
    ball = trimesh.creation.icosphere(2, 0.05)
    faces = ball.faces.copy()
    faces[:7] = faces[:7, ::-1]
    broken = trimesh.Trimesh(ball.vertices, faces, process=False)
    assert broken.is_watertight and not broken.is_winding_consistent
    with pytest.warns(objects.MeshRepairWarning, match=r"winding consistent \(7 faces"):
        obj = objects.from_trimesh(broken)
    assert obj.orientation_verified and obj.repairs[0].startswith("made the face winding")
    assert outward_count(obj.mesh, np.zeros(3)) == len(faces)
    with pytest.raises(InputError, match="consistently wound"):
        objects.from_trimesh(broken, inside_out="raise")


def test_open_meshes_are_not_judged() -> None:
    sheet = trimesh.creation.icosphere(2, 1.0)
    sheet.update_faces(np.arange(len(sheet.faces) - 3))
    sheet.invert()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        obj = objects.from_trimesh(sheet)
    assert not obj.watertight and not obj.orientation_verified and obj.repairs == ()
    np.testing.assert_array_equal(obj.mesh.faces, sheet.faces)  # normals as given


@pytest.mark.parametrize(
    "obj", [*PRIMITIVES, objects.load(MESHES / "cone.stl")], ids=lambda o: type(o).__name__
)
def test_seeds_must_be_nonnegative_integers(obj: objects.GraspObject) -> None:
    for bad in (-1, 1.5, True, "3"):
        with pytest.raises(InputError, match="seed"):
            obj.sample_surface(10, seed=bad)
    first, _ = obj.sample_surface(10, seed=np.int64(3))
    again, _ = obj.sample_surface(10, seed=3)
    np.testing.assert_array_equal(first, again)
    with pytest.raises(InputError, match="n must"):
        obj.sample_surface(0)
    with pytest.raises(InputError, match="points"):
        obj.closest([1.0, 2.0])


def test_reprs_show_the_parameters() -> None:
    box = objects.Box([0.08, 0.05, 0.04])
    assert repr(box) == "Box(extents=(0.08, 0.05, 0.04))"
    assert repr(objects.Sphere(0.05)) == "Sphere(r=0.05)"
    assert repr(objects.Cylinder(0.03, 0.1)) == "Cylinder(r=0.03, h=0.1)"
    names = {"Box": objects.Box, "Sphere": objects.Sphere, "Cylinder": objects.Cylinder}
    for obj in [box, *PRIMITIVES]:
        again = eval(repr(obj), names)  # the repr rebuilds the object
        np.testing.assert_array_equal(again.sample_surface(5)[0], obj.sample_surface(5)[0])
    reference = trimesh.load(MESHES / "cup.stl", force="mesh")
    assert repr(objects.load(MESHES / "cup.stl")) == (
        f"MeshObject('cup.stl', vertices={len(reference.vertices)}, "
        f"faces={len(reference.faces)}, watertight=True)"
    )
    assert "smooth=True" in repr(objects.load(MESHES / "cup.stl", smooth=True))
    hole = trimesh.creation.icosphere(1, 1.0)
    hole.update_faces(np.arange(len(hole.faces) - 1))
    assert repr(objects.from_trimesh(hole)).endswith("faces=79, watertight=False)")
