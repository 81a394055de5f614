"""Graspable objects: analytic primitives and triangle meshes (through trimesh).

Every object samples its surface uniformly by area (:meth:`GraspObject.sample_surface`) and
projects points onto it (:meth:`GraspObject.closest`), both with **inward** normals, the
direction a finger pushes (``docs/conventions.md §3``). ``center_of_mass`` (uniform density) is
the default torque reference and ``max_radius`` (the largest distance from it to the surface)
the torque scale λ of the grasp metrics of :mod:`graspkit.synthesis` (``docs/conventions.md
§8``).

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
  either, so the grasp metrics refuse it until it is repaired.
"""

from __future__ import annotations

import warnings
from abc import ABC, abstractmethod
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit import defaults
from graspkit.errors import InputError, MeshRepairWarning
from graspkit.tolerances import SIGNED_VOLUME_RTOL
from graspkit.validation import (
    check_choice,
    check_finite_array,
    check_positive,
    check_positive_int,
    check_seed,
)

INSIDE_OUT = ("fix", "raise")
"""What :class:`MeshObject` does with an inside-out watertight mesh: invert it, or refuse it."""


class GraspObject(ABC):
    """An object whose surface can be sampled and projected onto, with inward normals.

    Subclasses implement :meth:`_sample_surface` and :meth:`_closest` on validated input, and
    the properties :attr:`center_of_mass` and :attr:`max_radius`.
    """

    @property
    @abstractmethod
    def center_of_mass(self) -> NDArray[np.float64]:
        """Centre of mass of the solid (uniform density), ``(3,)``."""

    @property
    @abstractmethod
    def max_radius(self) -> float:
        """Largest distance from the centre of mass to the surface."""

    def sample_surface(self, n: int, seed: int = defaults.SEED) -> tuple[NDArray, NDArray]:
        """Sample ``n`` points uniformly by area on the surface, with inward unit normals.

        Parameters
        ----------
        n : int
            How many points (at least 1).
        seed : int
            Seed of the random generator (an integer ``≥ 0``); the same seed gives the same
            points.

        Returns
        -------
        points, normals : ndarray, shape (n, 3)
            Surface points and the inward unit normals there (``docs/conventions.md §3``).

        Raises
        ------
        InputError
            Naming ``n`` or ``seed`` when they are not valid.

        """
        count = check_positive_int(n, "n", 1)
        return self._sample_surface(count, check_seed(seed))

    def closest(self, points: ArrayLike) -> tuple[NDArray, NDArray]:
        """Project points onto the surface.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Points anywhere, inside or outside the object.

        Returns
        -------
        nearest, normals : ndarray, shape (..., 3)
            The nearest surface points and the inward unit normals there.

        Raises
        ------
        InputError
            Naming ``points`` when they are not finite or not ``(..., 3)``.

        """
        return self._closest(_points(points))

    @abstractmethod
    def _sample_surface(self, count: int, seed: int) -> tuple[NDArray, NDArray]:
        """:meth:`sample_surface` with a validated count and seed."""

    @abstractmethod
    def _closest(self, points: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """:meth:`closest` of validated points ``(..., 3)``."""


def _points(points: ArrayLike) -> NDArray[np.float64]:
    array = check_finite_array(points, "points", 1)
    if array.shape[-1] != 3:
        raise InputError(f"points must have shape (..., 3), got {array.shape}")
    return array


class Sphere(GraspObject):
    """A solid ball of radius ``r`` centred at the origin.

    Parameters
    ----------
    r : float
        Radius (m), positive.

    """

    def __init__(self, r: float) -> None:
        self.r = check_positive(r, "r")

    def __repr__(self) -> str:
        return f"Sphere(r={self.r!r})"

    @property
    def center_of_mass(self) -> NDArray[np.float64]:
        """The origin."""
        return np.zeros(3)

    @property
    def max_radius(self) -> float:
        """``r``."""
        return self.r

    def _sample_surface(self, count: int, seed: int) -> tuple[NDArray, NDArray]:
        """Normalised Gaussian directions (uniform on the sphere)."""
        directions = np.random.default_rng(seed).normal(size=(count, 3))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        return self.r * directions, -directions

    def _closest(self, points: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Radial projection (the centre itself projects to +z)."""
        norm = np.linalg.norm(points, axis=-1, keepdims=True)
        direction = np.where(norm > 0, points / np.where(norm > 0, norm, 1.0), [0.0, 0.0, 1.0])
        return self.r * direction, -direction


class Box(GraspObject):
    """A solid box with the given full ``extents`` ``(x, y, z)``, centred at the origin.

    Parameters
    ----------
    extents : array_like, shape (3,)
        Full side lengths (m), positive.

    """

    def __init__(self, extents: ArrayLike) -> None:
        size = check_finite_array(extents, "extents", 1)
        if size.shape != (3,) or np.any(size <= 0):
            raise InputError(f"extents must be three positive lengths, got {extents!r}")
        self.extents = tuple(float(x) for x in size)
        self.half = size / 2.0

    def __repr__(self) -> str:
        return f"Box(extents={self.extents!r})"

    @property
    def center_of_mass(self) -> NDArray[np.float64]:
        """The origin."""
        return np.zeros(3)

    @property
    def max_radius(self) -> float:
        """Half the diagonal."""
        return float(np.linalg.norm(self.half))

    def _sample_surface(self, count: int, seed: int) -> tuple[NDArray, NDArray]:
        """A face with probability ∝ its area, then a uniform point on it."""
        rng = np.random.default_rng(seed)
        hx, hy, hz = self.half
        areas = np.array([hy * hz, hy * hz, hx * hz, hx * hz, hx * hy, hx * hy])
        faces = rng.choice(6, size=count, p=areas / areas.sum())
        points = rng.uniform(-1.0, 1.0, (count, 3)) * self.half
        axis, sign = faces // 2, np.where(faces % 2 == 0, 1.0, -1.0)
        points[np.arange(count), axis] = sign * self.half[axis]
        normals = np.zeros((count, 3))
        normals[np.arange(count), axis] = -sign
        return points, normals

    def _closest(self, points: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Clamp outside points to the box; push inside points to the nearest face."""
        flat = points.reshape(-1, 3)
        out = np.clip(flat, -self.half, self.half)
        inside = np.all(np.abs(flat) < self.half, axis=1)
        gap = self.half - np.abs(flat)
        axis = np.where(
            inside, np.argmin(gap, axis=1), np.argmax(np.abs(flat) / self.half, axis=1)
        )
        rows = np.arange(len(flat))
        sign = np.where(flat[rows, axis] >= 0, 1.0, -1.0)
        out[rows, axis] = sign * self.half[axis]
        normals = np.zeros_like(out)
        normals[rows, axis] = -sign
        return out.reshape(points.shape), normals.reshape(points.shape)


class Cylinder(GraspObject):
    """A solid cylinder of radius ``r`` and height ``h`` about z, centred at the origin.

    Parameters
    ----------
    r, h : float
        Radius and height (m), positive.

    """

    def __init__(self, r: float, h: float) -> None:
        self.r = check_positive(r, "r")
        self.h = check_positive(h, "h")

    def __repr__(self) -> str:
        return f"Cylinder(r={self.r!r}, h={self.h!r})"

    @property
    def center_of_mass(self) -> NDArray[np.float64]:
        """The origin."""
        return np.zeros(3)

    @property
    def max_radius(self) -> float:
        """Distance to a rim point."""
        return float(np.hypot(self.r, self.h / 2))

    def _sample_surface(self, count: int, seed: int) -> tuple[NDArray, NDArray]:
        """Side or caps with probability ∝ area; caps uniform by ``r√U``."""
        rng = np.random.default_rng(seed)
        side, cap = 2 * np.pi * self.r * self.h, np.pi * self.r**2
        part = rng.choice(3, size=count, p=np.array([side, cap, cap]) / (side + 2 * cap))
        angle = rng.uniform(-np.pi, np.pi, count)
        radius = np.where(part == 0, self.r, self.r * np.sqrt(rng.uniform(0, 1, count)))
        height = np.where(
            part == 0,
            rng.uniform(-self.h / 2, self.h / 2, count),
            np.where(part == 1, self.h / 2, -self.h / 2),
        )
        points = np.stack([radius * np.cos(angle), radius * np.sin(angle), height], -1)
        normals = np.where(
            (part == 0)[:, None],
            -np.stack([np.cos(angle), np.sin(angle), np.zeros(count)], -1),
            np.stack([np.zeros(count), np.zeros(count), np.where(part == 1, -1.0, 1.0)], -1),
        )
        return points, normals

    def _closest(self, points: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Nearest point on the side or a cap (exact)."""
        p = points.reshape(-1, 3)
        rho = np.hypot(p[:, 0], p[:, 1])
        radial = np.where(
            rho[:, None] > 0, p[:, :2] / np.where(rho > 0, rho, 1.0)[:, None], [1.0, 0.0]
        )
        z = p[:, 2]
        # Candidate on the side (height clamped) and on the nearer cap (radius clamped).
        side = np.column_stack([self.r * radial, np.clip(z, -self.h / 2, self.h / 2)])
        cap_z = np.where(z >= 0, self.h / 2, -self.h / 2)
        cap = np.column_stack([np.minimum(rho, self.r)[:, None] * radial, cap_z])
        use_side = np.linalg.norm(side - p, axis=1) <= np.linalg.norm(cap - p, axis=1)
        out = np.where(use_side[:, None], side, cap)
        normals = np.where(
            use_side[:, None],
            -np.column_stack([radial, np.zeros(len(p))]),
            np.column_stack([np.zeros((len(p), 2)), -np.sign(cap_z)]),
        )
        return out.reshape(points.shape), normals.reshape(points.shape)


def _orient_outward(mesh, source: str, inside_out: str):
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
    if repairs:
        warnings.warn(f"{source}: {'; '.join(repairs)}", MeshRepairWarning, stacklevel=4)
    return mesh, tuple(repairs), all(measurable)


class MeshObject(GraspObject):
    """A triangle mesh (a ``trimesh.Trimesh``), with inward normals.

    The mesh's orientation is checked, and an inside-out watertight mesh fixed or refused, as
    the module docstring describes.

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

    Attributes
    ----------
    mesh : trimesh.Trimesh
        The mesh used, with outward face normals when it is watertight.
    repairs : tuple of str
        What was changed when the object was made, in words; empty when nothing was.
    orientation_verified : bool
        Whether the face normals are known to point outward: ``True`` for watertight meshes
        whose bodies all enclose a measurable volume, ``False`` for open meshes (not judged).

    Raises
    ------
    InputError
        If the mesh has no faces, or is inside out and ``inside_out="raise"``.

    """

    def __init__(
        self, mesh, smooth: bool = False, source: str = "mesh", inside_out: str = "fix"
    ) -> None:
        check_choice(inside_out, "inside_out", INSIDE_OUT)
        if len(getattr(mesh, "faces", [])) == 0:
            raise InputError(f"{source}: the mesh has no faces")
        self.source, self.smooth = source, bool(smooth)
        self.mesh, self.repairs, self.orientation_verified = _orient_outward(
            mesh, source, inside_out
        )

    def __repr__(self) -> str:
        name = Path(self.source).name if self.source != "mesh" else "mesh"
        extra = ", smooth=True" if self.smooth else ""
        repaired = f", repairs={len(self.repairs)}" if self.repairs else ""
        return (
            f"MeshObject({name!r}, vertices={len(self.mesh.vertices)}, "
            f"faces={len(self.mesh.faces)}, watertight={self.watertight}{extra}{repaired})"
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
        """Centre of mass of the enclosed solid.

        Raises
        ------
        InputError
            If the mesh is not watertight (it has no volume).

        """
        if not self.watertight:
            raise InputError(
                f"{self.source}: the mesh is not watertight, so it has no volume or centre "
                "of mass; repair it or give a torque centre"
            )
        return np.asarray(self.mesh.center_mass, dtype=float)

    @property
    def max_radius(self) -> float:
        """Largest distance from the centre of mass to a vertex."""
        return float(np.max(np.linalg.norm(self.mesh.vertices - self.center_of_mass, axis=1)))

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


def from_trimesh(mesh, smooth: bool = False, inside_out: str = "fix") -> MeshObject:
    """Wrap a ``trimesh.Trimesh`` (not modified; a repaired mesh is a copy).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The mesh, in metres.
    smooth : bool
        Interpolate vertex normals instead of flat face normals.
    inside_out : {"fix", "raise"}
        What to do with an inside-out watertight mesh (see :class:`MeshObject`).

    Returns
    -------
    MeshObject

    """
    return MeshObject(mesh, smooth=smooth, inside_out=inside_out)


def load(path: str | Path, smooth: bool = False, inside_out: str = "fix") -> MeshObject:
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
    try:
        mesh = trimesh.load(file, force="mesh")
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise InputError(f"{file}: not a readable mesh ({type(exc).__name__}: {exc})") from exc
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(f"{file}: holds no triangle mesh")
    return MeshObject(mesh, smooth=smooth, source=str(file), inside_out=inside_out)
