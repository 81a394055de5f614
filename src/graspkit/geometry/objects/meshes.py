"""Triangle meshes as graspable objects, through trimesh: :class:`MeshObject` and its loaders.

A mesh samples its surface by area and projects points onto it with trimesh, with **inward**
normals (``docs/conventions.md §3``). The checks and repairs below are made by
:mod:`graspkit.geometry.objects._mesh_checks` when a :class:`MeshObject` is made.

Meshes and their orientation
----------------------------
A mesh's inward normals are its face normals negated, so they are only right when the faces
are wound counter-clockwise seen from outside (outward face normals). Every
:class:`MeshObject` checks this when it is made:

- **Watertight meshes** have a well-defined signed volume per connected body, positive when
  the body's normals point outward. A body at nesting depth ``d`` (enclosed by ``d`` other
  bodies: a cavity has ``d = 1``) must have the sign ``(−1)^d``; a body with the other sign is
  inside out. With ``inside_out="fix"`` (the default) its faces are inverted, the change is
  listed in :attr:`MeshObject.repairs` and a :class:`MeshRepairWarning` is issued; with
  ``inside_out="raise"`` an :class:`InputError` naming the file is raised instead. Inconsistent
  winding (a watertight mesh whose neighbouring faces disagree) is made consistent first, and
  reported the same way.
- **Open (non-watertight) meshes** enclose no volume, so their signed volume depends on the
  origin and says nothing about which side is inside; a single open sheet has no inside at
  all. Their orientation is **not judged**: the normals are used as the file gives them and
  :attr:`MeshObject.orientation_verified` is ``False``. Such a mesh has no centre of mass
  either, so the grasp metrics refuse it unless it is repaired (``repair=True``, below).

Repairing open meshes
---------------------
With ``repair=True`` (the default of :func:`~graspkit.geometry.objects.ycb.load_ycb` and of
the ``graspkit sample`` and ``graspkit search`` commands) an open mesh is first mended with
trimesh's own routines, in this order: ``merge_vertices``; removal of degenerate faces
(``nondegenerate_faces``, trimesh's default height); removal of every copy of a face that
occurs more than once (a pair of coincident faces wound in opposite directions is a
zero-thickness fin that makes its edges non-manifold); ``trimesh.repair.fill_holes``; then the
orientation check above (which runs ``fix_winding``). What changed is listed in
:attr:`MeshObject.repairs` and reported by one :class:`MeshRepairWarning`.

- If the mesh is then watertight, its centre of mass and volume are **exact** (trimesh's mass
  properties of the repaired mesh): :attr:`MeshObject.mass_properties` is ``"exact"``.
- Otherwise they are **estimated** from the convex hull of the mesh, and
  :attr:`MeshObject.mass_properties` is ``"convex hull estimate"`` (also in the repairs and the
  warning): the hull's volume is an upper bound of the solid's, and its centroid is the centre
  of mass exactly when the object is convex. A voxel fill is not used: filling needs a closed
  surface, which is what such a mesh lacks. The normals of the still-open mesh are used as
  given (``orientation_verified`` is ``False``).

A watertight mesh is never changed by ``repair=True`` (only the orientation check applies).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError, MeshRepairWarning
from graspkit.geometry.objects._mesh_checks import (
    check_solid,
    mend,
    merge_overlapping_bodies,
    open_edges,
    orient_outward,
)
from graspkit.geometry.objects.base import GraspObject
from graspkit.tolerances import SIGNED_VOLUME_RTOL
from graspkit.validation import check_choice

INSIDE_OUT = ("fix", "raise")
"""What :class:`MeshObject` does with an inside-out watertight mesh: invert it, or refuse it."""

MASS_PROPERTIES = ("exact", "convex hull estimate")
"""How :class:`MeshObject` knows its centre of mass and volume (module docstring)."""


class MeshObject(GraspObject):
    """A triangle mesh (a ``trimesh.Trimesh``), with inward normals.

    The mesh's orientation is checked, and an inside-out watertight mesh fixed or refused, as
    the module docstring describes; with ``repair=True`` an open mesh is mended, or its mass
    properties estimated, as the module docstring also describes.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The mesh, in metres. It is not modified: a repaired mesh is a copy.
    smooth : bool
        Interpolate vertex normals instead of using flat face normals.
    source : str
        Where the mesh came from (its file), for messages and the repr.
    inside_out : {"fix", "raise"}
        Invert an inside-out watertight mesh (reported in :attr:`repairs` and by a
        :class:`MeshRepairWarning`), or raise :class:`InputError`.
    repair : bool
        Mend an open mesh with trimesh's repair routines and, when it stays open, estimate its
        centre of mass and volume from its convex hull (reported in :attr:`repairs`,
        :attr:`mass_properties` and by a :class:`MeshRepairWarning`). ``False`` leaves an open
        mesh as it is, without a centre of mass.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        The mesh used, with outward face normals when it is watertight.
    repairs : tuple of str
        What was changed (or estimated) when the object was made, in words; empty when
        nothing was.
    orientation_verified : bool
        Whether the face normals are known to point outward: ``True`` for watertight meshes
        whose bodies all enclose a measurable volume, ``False`` for open meshes (not judged).
    mass_properties : {"exact", "convex hull estimate"} or None
        How :attr:`center_of_mass` and :attr:`volume` are known: from the (possibly repaired)
        watertight mesh, estimated from the convex hull of an open one, or not at all (``None``:
        an open mesh with ``repair=False``, or one whose hull is flat).

    Raises
    ------
    InputError
        If the mesh has no faces, or is inside out and ``inside_out="raise"``.

    """

    def __init__(
        self,
        mesh,
        smooth: bool = False,
        source: str = "mesh",
        inside_out: str = "fix",
        repair: bool = False,
    ) -> None:
        check_choice(inside_out, "inside_out", INSIDE_OUT)
        if len(getattr(mesh, "faces", [])) == 0:
            raise InputError(f"{source}: the mesh has no faces")
        check_solid(mesh, source)
        self.source, self.smooth = source, bool(smooth)
        mended: list[str] = []
        if repair and not mesh.is_watertight:
            mesh, mended = mend(mesh)
            if len(mesh.faces) == 0:
                raise InputError(f"{source}: no face is left once degenerate, repeated faces go")
            check_solid(mesh, source)  # what is left may be flat
        mesh, oriented, self.orientation_verified = orient_outward(mesh, source, inside_out)
        self.mesh, merged = merge_overlapping_bodies(mesh, source)
        oriented = (*oriented, *merged)
        self._hull = None
        if self.mesh.is_watertight:
            volume = float(self.mesh.volume)
            if (
                not abs(volume)
                > SIGNED_VOLUME_RTOL * float(np.linalg.norm(self.mesh.extents)) ** 3
            ):
                raise InputError(
                    f"{source}: the closed mesh encloses no volume ({volume:.3g} m³): a flat or "
                    "folded surface, not a solid to grasp"
                )
            self.mass_properties: str | None = "exact"
            if mended:
                mended.append("the mesh is now watertight: centre of mass and volume exact")
        elif repair:
            scale = float(np.linalg.norm(self.mesh.extents)) ** 3
            with np.errstate(invalid="ignore", divide="ignore"):  # a flat hull: no centroid
                self._hull = self.mesh.convex_hull
                hull_volume = float(self._hull.volume)
            if hull_volume > SIGNED_VOLUME_RTOL * scale:
                self.mass_properties = "convex hull estimate"
                mended.append(
                    f"the mesh is still not watertight ({open_edges(self.mesh)}): centre of "
                    f"mass and volume estimated from its convex hull (volume {hull_volume:.4g}, "
                    "an upper bound)"
                )
            else:
                self._hull, self.mass_properties = None, None
                mended.append(
                    f"the mesh is still not watertight ({open_edges(self.mesh)}) and its "
                    "convex hull is flat: no centre of mass or volume"
                )
        else:
            self.mass_properties = None
        self.repairs = (*mended, *oriented)
        if self.repairs:
            warnings.warn(f"{source}: {'; '.join(self.repairs)}", MeshRepairWarning, stacklevel=3)

    def __repr__(self) -> str:
        name = Path(self.source).name if self.source != "mesh" else "mesh"
        extra = ", smooth=True" if self.smooth else ""
        repaired = f", repairs={len(self.repairs)}" if self.repairs else ""
        estimated = (
            f", mass_properties={self.mass_properties!r}"
            if self.mass_properties == "convex hull estimate"
            else ""
        )
        return (
            f"MeshObject({name!r}, vertices={len(self.mesh.vertices)}, "
            f"faces={len(self.mesh.faces)}, watertight={self.watertight}{extra}{repaired}"
            f"{estimated})"
        )

    @property
    def watertight(self) -> bool:
        """Whether the mesh encloses a volume."""
        return bool(self.mesh.is_watertight)

    @property
    def fixed_inside_out(self) -> bool:
        """Whether faces were inverted because the mesh was inside out."""
        return any(r.startswith("inverted") for r in self.repairs)

    @property
    def units(self) -> str:
        """The file's units when it says, else "unknown (assumed metres)"."""
        return self.mesh.units or "unknown (assumed metres)"

    @property
    def center_of_mass(self) -> NDArray[np.float64]:
        """Centre of mass of the enclosed solid (uniform density).

        Exact for a watertight mesh; the centroid of the convex hull when
        :attr:`mass_properties` is ``"convex hull estimate"`` (module docstring). It is the
        default torque reference of the grasp metrics (``docs/conventions.md §8``).

        Raises
        ------
        InputError
            If the mesh is open and was not repaired or estimated (it has no volume).

        """
        self._require_mass("centre of mass")
        solid = self.mesh if self._hull is None else self._hull
        return np.asarray(solid.center_mass, dtype=float)

    @property
    def volume(self) -> float:
        """Volume of the enclosed solid (m³); that of the convex hull when estimated.

        Raises
        ------
        InputError
            If the mesh is open and was not repaired or estimated.

        """
        self._require_mass("volume")
        return float((self.mesh if self._hull is None else self._hull).volume)

    def _require_mass(self, what: str) -> None:
        if self.mass_properties is None:
            hint = (
                "its convex hull is flat"
                if self.repairs
                else "load it with repair=True (trimesh's repairs, else a convex-hull "
                "estimate) or give a torque centre"
            )
            raise InputError(
                f"{self.source}: the mesh is not watertight, so it has no volume or {what}; {hint}"
            )

    @property
    def max_radius(self) -> float:
        """Largest distance from the centre of mass to a vertex."""
        return float(np.max(np.linalg.norm(self.mesh.vertices - self.center_of_mass, axis=1)))

    @property
    def bounds(self) -> NDArray[np.float64]:
        """The extremes of the vertices the faces use (trimesh's ``Trimesh.bounds``)."""
        return np.array(self.mesh.bounds, dtype=float)

    def _normals(self, faces: NDArray, points: NDArray) -> NDArray:
        if not self.smooth:
            return -np.asarray(self.mesh.face_normals[faces])
        import trimesh

        triangles = self.mesh.triangles[faces]
        weights = trimesh.triangles.points_to_barycentric(triangles, points)
        corners = self.mesh.vertex_normals[self.mesh.faces[faces]]
        blended = np.einsum("ij,ijk->ik", weights, corners)
        return -blended / np.linalg.norm(blended, axis=1, keepdims=True)

    def _sample_surface(self, count: int, seed: int) -> tuple[NDArray, NDArray]:
        """Area-weighted samples (trimesh) with inward normals."""
        import trimesh

        points, faces = trimesh.sample.sample_surface(self.mesh, count, seed=seed)
        return np.asarray(points), self._normals(faces, np.asarray(points))

    def _closest(self, points: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Nearest points on the mesh (trimesh proximity) with inward normals."""
        import trimesh

        nearest, _, faces = trimesh.proximity.closest_point(self.mesh, points.reshape(-1, 3))
        normals = self._normals(faces, nearest)
        return nearest.reshape(points.shape), normals.reshape(points.shape)


def from_trimesh(
    mesh, smooth: bool = False, inside_out: str = "fix", repair: bool = False
) -> MeshObject:
    """Wrap a ``trimesh.Trimesh`` (not modified; a repaired mesh is a copy).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The mesh, in metres.
    smooth : bool
        Interpolate vertex normals instead of flat face normals.
    inside_out : {"fix", "raise"}
        What to do with an inside-out watertight mesh (see :class:`MeshObject`).
    repair : bool
        Mend an open mesh, else estimate its mass properties (see :class:`MeshObject`).

    Returns
    -------
    MeshObject

    """
    return MeshObject(mesh, smooth=smooth, inside_out=inside_out, repair=repair)


def load(
    path: str | Path, smooth: bool = False, inside_out: str = "fix", repair: bool = False
) -> MeshObject:
    """Load a mesh file (STL, OBJ, PLY, … as trimesh reads them).

    Parameters
    ----------
    path : str or Path
        The file, in metres.
    smooth : bool
        Interpolate vertex normals instead of flat face normals.
    inside_out : {"fix", "raise"}
        Invert an inside-out watertight mesh and warn (:class:`MeshRepairWarning`, and
        :attr:`MeshObject.repairs`), or raise :class:`InputError` naming the file.
    repair : bool
        Mend an open mesh with trimesh's repair routines, else estimate its centre of mass and
        volume from its convex hull; both reported (:attr:`MeshObject.repairs`,
        :attr:`MeshObject.mass_properties`, :class:`MeshRepairWarning`).

    Returns
    -------
    MeshObject

    Raises
    ------
    InputError
        One line for a missing or empty file, one that holds no triangle mesh, or an inside-out
        mesh with ``inside_out="raise"``.

    """
    import trimesh

    check_choice(inside_out, "inside_out", INSIDE_OUT)
    file = Path(path)
    if not file.is_file():
        raise InputError(f"{file}: no such mesh file")
    if file.stat().st_size == 0:
        raise InputError(f"{file}: the file is empty")
    if file.suffix.lower() == ".stl":
        _check_binary_stl_length(file)
    try:  # unprocessed: trimesh's processing would drop non-finite vertices without a word
        mesh = trimesh.load(file, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise InputError(f"{file}: not a readable mesh ({type(exc).__name__}: {exc})") from exc
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(f"{file}: holds no triangle mesh")
    check_solid(mesh, str(file))
    mesh.process()  # what trimesh.load does by default: merge duplicate vertices
    return MeshObject(mesh, smooth=smooth, source=str(file), inside_out=inside_out, repair=repair)


def _check_binary_stl_length(file: Path) -> None:
    """Refuse a binary STL whose length disagrees with its triangle count (a cut-off file).

    A binary STL is an 80-byte header, a little-endian ``uint32`` count ``n`` and ``n`` records
    of 50 bytes. An ASCII STL (starting with ``solid`` and with no consistent binary length) is
    left to trimesh.
    """
    size = file.stat().st_size
    with file.open("rb") as stream:
        start = stream.read(512)
    if start.lstrip().lower().startswith(b"solid") and start.isascii():
        return  # ASCII STL
    if len(start) < 84:
        raise InputError(f"{file}: a binary STL needs at least 84 bytes, the file has {size}")
    count = int.from_bytes(start[80:84], "little")
    expected = 84 + 50 * count
    if size == expected:
        return
    raise InputError(
        f"{file}: a cut-off or damaged binary STL: its header counts {count} triangles "
        f"({expected} bytes), the file has {size} bytes"
    )
