"""Checking and mending a triangle mesh: its orientation, and trimesh's repairs of an open mesh.

What each check decides, and the order of the repairs, is the contract that
:mod:`graspkit.geometry.objects.meshes` documents ("Meshes and their orientation", "Repairing
open meshes"); :class:`~graspkit.geometry.objects.meshes.MeshObject` runs these when it is
made. Each function reports its changes in words, for :attr:`MeshObject.repairs`.
"""

from __future__ import annotations

import numpy as np

from graspkit.errors import InputError
from graspkit.tolerances import SIGNED_VOLUME_RTOL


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
