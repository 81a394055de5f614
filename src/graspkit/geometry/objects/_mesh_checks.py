"""Checking and mending a triangle mesh: its orientation, and trimesh's repairs of an open mesh.

What each check decides, and the order of the repairs, is the contract that
:mod:`graspkit.geometry.objects.meshes` documents ("Meshes and their orientation", "Repairing
open meshes"); :class:`~graspkit.geometry.objects.meshes.MeshObject` runs these when it is
made. Each function reports its changes in words, for :attr:`MeshObject.repairs`.
"""

from __future__ import annotations

import numpy as np

from graspkit.errors import InputError
from graspkit.tolerances import FLAT_MESH_RTOL, MIN_MESH_EXTENT, SIGNED_VOLUME_RTOL


def check_solid(mesh, source: str) -> None:
    """Refuse a mesh that cannot be an object: non-finite, microscopic, or flat.

    Checked before any repair: every vertex finite (a NaN vertex is named, not dropped), a
    bounding-box diagonal of at least :data:`~graspkit.tolerances.MIN_MESH_EXTENT`, and vertices
    spanning three dimensions (``σ₃/σ₁ >`` :data:`~graspkit.tolerances.FLAT_MESH_RTOL`): one
    triangle, or a set of zero-area faces, bounds no solid.

    Raises
    ------
    InputError
        Naming ``source`` and what is wrong.

    """
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    bad = np.flatnonzero(~np.all(np.isfinite(vertices), axis=1))
    if bad.size:
        raise InputError(
            f"{source}: vertex {int(bad[0])} is {vertices[bad[0]].tolist()} "
            f"({_count(bad.size, 'vertex')} not finite in all)"
        )
    used = vertices[np.unique(np.asarray(mesh.faces))]
    diagonal = float(np.linalg.norm(np.ptp(used, axis=0)))
    if diagonal < MIN_MESH_EXTENT:
        raise InputError(
            f"{source}: the mesh is {diagonal:.3g} m across, below {MIN_MESH_EXTENT:g} m: "
            "not an object in metres (scale it to metres first)"
        )
    spread = np.linalg.svd(used - used.mean(axis=0), compute_uv=False)
    if spread.size < 3 or spread[2] <= FLAT_MESH_RTOL * spread[0]:
        raise InputError(
            f"{source}: the mesh is flat (its {len(used)} vertices lie in a plane or on a "
            "line): it bounds no solid to grasp"
        )


def merge_overlapping_bodies(mesh, source: str):
    """The union of a closed mesh's bodies where they overlap, and the repair made (in words).

    Overlapping closed bodies (two boxes exported as one file) are watertight, yet their
    summed volume counts the overlap twice and part of each surface lies inside the other.
    When a closed, outward mesh has several bodies and none encloses another (no cavities),
    their union (manifold3d, trimesh's boolean engine) replaces them if its volume is smaller
    than the sum by more than :data:`~graspkit.tolerances.SIGNED_VOLUME_RTOL` ``L³``.

    Returns ``(mesh, repairs)``; the mesh is the input when nothing changed.
    """
    import trimesh

    if not mesh.is_watertight or mesh.body_count < 2:
        return mesh, ()
    parts = mesh.split(only_watertight=False)
    if any(float(part.volume) <= 0.0 for part in parts):
        return mesh, ()  # a cavity (an inward body): nested, not overlapping
    total = float(sum(part.volume for part in parts))
    try:
        union = trimesh.boolean.union(parts, engine="manifold")
    except Exception as exc:  # manifold3d's own errors; the mesh is what it is
        raise InputError(
            f"{source}: its {len(parts)} bodies could not be merged ({type(exc).__name__}: {exc})"
        ) from exc
    scale = float(np.linalg.norm(mesh.extents)) ** 3
    if total - float(union.volume) <= SIGNED_VOLUME_RTOL * scale:
        return mesh, ()
    return union, (
        f"its {len(parts)} closed bodies overlap (their volumes sum to {total:.4g}, counting the "
        f"overlap twice): replaced by their union (volume {float(union.volume):.4g})",
    )


def orient_outward(mesh, source: str, inside_out: str):
    """The mesh with outward face normals, and the repairs made to it (module docstring).

    Returns ``(mesh, repairs, verified)``; the mesh is a copy when it had to change.
    """
    import trimesh

    if not mesh.is_watertight:
        return mesh, (), False
    repairs: list[str] = []
    if not mesh.is_winding_consistent:
        if inside_out == "raise":
            raise InputError(f"{source}: the mesh's faces are not consistently wound")
        before = np.asarray(mesh.faces)
        mesh = mesh.copy()
        trimesh.repair.fix_winding(mesh)  # a walk over the face adjacency (networkx)
        reversed_count = int(np.sum(np.any(np.asarray(mesh.faces) != before, axis=1)))
        repairs.append(f"made the face winding consistent ({reversed_count} faces reversed)")
    faces = np.asarray(mesh.faces)
    bodies = trimesh.graph.connected_components(
        mesh.face_adjacency, nodes=np.arange(len(faces)), min_len=1
    )
    parts = [mesh.submesh([body], append=True) for body in bodies]
    volumes = [float(part.volume) for part in parts]  # signed: negative when inside out
    measurable = [
        abs(volume) > SIGNED_VOLUME_RTOL * float(np.linalg.norm(part.extents)) ** 3
        for volume, part in zip(volumes, parts, strict=True)
    ]
    flip = []
    for index, part in enumerate(parts):
        if not measurable[index]:
            continue
        depth = sum(  # how many other closed bodies enclose this one (a cavity: 1)
            bool(other.contains(part.vertices[:1])[0])
            for j, other in enumerate(parts)
            if j != index and measurable[j]
        )
        if np.sign(volumes[index]) != (-1.0) ** depth:
            flip.append(index)
    if flip:
        what = (
            f"the normals pointed into the volume (signed volume {volumes[0]:.4g})"
            if len(bodies) == 1
            else f"the normals of {len(flip)} of its {len(bodies)} bodies pointed into their "
            f"volume (bodies {', '.join(str(i) for i in flip)})"
        )
        if inside_out == "raise":
            raise InputError(f"{source}: the mesh is inside out: {what}")
        inverted = faces.copy()
        for index in flip:
            inverted[bodies[index]] = inverted[bodies[index]][:, ::-1]
        mesh = mesh.copy()
        mesh.faces = inverted
        repairs.append(f"inverted the faces: {what}")
    return mesh, tuple(repairs), all(measurable)


def _count(number: int, what: str) -> str:
    return f"{number} {what}" + ("" if number == 1 else "s")


def mend(mesh):
    """A copy of an open mesh mended by trimesh's routines, and the repairs made (in words).

    The steps and their order are those the module docstring cites; a step that changes
    nothing is not listed. The copy may still be open.
    """
    import trimesh

    mesh = mesh.copy()
    repairs: list[str] = []
    vertices = len(mesh.vertices)
    mesh.merge_vertices()
    if len(mesh.vertices) < vertices:
        repairs.append(f"merged {_count(vertices - len(mesh.vertices), 'duplicate vertex')}")
    keep = mesh.nondegenerate_faces()
    if not keep.all():
        mesh.update_faces(keep)
        repairs.append(f"removed {_count(int(np.sum(~keep)), 'degenerate face')}")
    _, inverse = trimesh.grouping.unique_rows(np.sort(mesh.faces, axis=1))
    copies = np.bincount(inverse)[inverse]
    if np.any(copies > 1):
        mesh.update_faces(copies == 1)
        repairs.append(
            f"removed {_count(int(np.sum(copies > 1)), 'coincident face')} (every copy of "
            f"{_count(int(np.sum(np.bincount(inverse) > 1)), 'repeated face')})"
        )
    mesh.remove_unreferenced_vertices()
    faces = len(mesh.faces)
    trimesh.repair.fill_holes(mesh)
    if len(mesh.faces) > faces:
        repairs.append(f"filled holes with {_count(len(mesh.faces) - faces, 'face')}")
    return mesh, repairs


def open_edges(mesh) -> str:
    """How the mesh fails to be closed: its boundary and non-manifold edges, in words."""
    counts = np.bincount(mesh.edges_unique_inverse, minlength=len(mesh.edges_unique))
    return (
        f"{_count(int(np.sum(counts == 1)), 'boundary edge')}, "
        f"{_count(int(np.sum(counts > 2)), 'non-manifold edge')}"
    )
