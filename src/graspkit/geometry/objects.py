"""Graspable objects: analytic primitives and triangle meshes (through trimesh).

Every object samples its surface uniformly by area (:meth:`GraspObject.sample_surface`) and
projects points onto it (:meth:`GraspObject.closest`), both with **inward** normals, the
direction a finger pushes (the Grasp convention). ``center_of_mass`` (uniform density) is the
default torque reference and ``max_radius`` (the largest distance from it to the surface) the
default torque scale of grasp metrics.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.validation import check_finite_array, check_positive


class GraspObject(ABC):
    """An object whose surface contacts can be sampled and projected onto."""

    @property
    @abstractmethod
    def center_of_mass(self) -> NDArray[np.float64]:
        """Centre of mass of the solid (uniform density), ``(3,)``."""

    @property
    @abstractmethod
    def max_radius(self) -> float:
        """Largest distance from the centre of mass to the surface."""

    @abstractmethod
    def sample_surface(self, n: int, seed: int = 0) -> tuple[NDArray, NDArray]:
        """``n`` points uniform by area on the surface, inward normals; ``(n, 3)`` each."""

    @abstractmethod
    def closest(self, points: ArrayLike) -> tuple[NDArray, NDArray]:
        """The nearest surface points of ``points`` ``(..., 3)`` and their inward normals."""

    @staticmethod
    def _count(n: int) -> int:
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise InputError(f"n must be a positive integer, got {n!r}")
        return int(n)


def _points(points: ArrayLike) -> NDArray[np.float64]:
    array = check_finite_array(points, "points", 1)
    if array.shape[-1] != 3:
        raise InputError(f"points must have shape (..., 3), got {array.shape}")
    return array


class Sphere(GraspObject):
    """A solid ball of radius ``r`` centred at the origin."""

    def __init__(self, r: float) -> None:
        self.r = check_positive(r, "r")

    @property
    def center_of_mass(self) -> NDArray[np.float64]:
        """The origin."""
        return np.zeros(3)

    @property
    def max_radius(self) -> float:
        """``r``."""
        return self.r

    def sample_surface(self, n: int, seed: int = 0) -> tuple[NDArray, NDArray]:
        """Normalised Gaussian directions (uniform on the sphere)."""
        directions = np.random.default_rng(seed).normal(size=(self._count(n), 3))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        return self.r * directions, -directions

    def closest(self, points: ArrayLike) -> tuple[NDArray, NDArray]:
        """Radial projection (the centre itself projects to +z)."""
        p = _points(points)
        norm = np.linalg.norm(p, axis=-1, keepdims=True)
        direction = np.where(norm > 0, p / np.where(norm > 0, norm, 1.0), [0.0, 0.0, 1.0])
        return self.r * direction, -direction


class Box(GraspObject):
    """A solid box with the given full ``extents`` ``(x, y, z)``, centred at the origin."""

    def __init__(self, extents: ArrayLike) -> None:
        size = check_finite_array(extents, "extents", 1)
        if size.shape != (3,) or np.any(size <= 0):
            raise InputError(f"extents must be three positive lengths, got {extents!r}")
        self.half = size / 2.0

    @property
    def center_of_mass(self) -> NDArray[np.float64]:
        """The origin."""
        return np.zeros(3)

    @property
    def max_radius(self) -> float:
        """Half the diagonal."""
        return float(np.linalg.norm(self.half))

    def sample_surface(self, n: int, seed: int = 0) -> tuple[NDArray, NDArray]:
        """A face with probability ∝ its area, then a uniform point on it."""
        rng = np.random.default_rng(seed)
        count = self._count(n)
        hx, hy, hz = self.half
        areas = np.array([hy * hz, hy * hz, hx * hz, hx * hz, hx * hy, hx * hy])
        faces = rng.choice(6, size=count, p=areas / areas.sum())
        points = rng.uniform(-1.0, 1.0, (count, 3)) * self.half
        axis, sign = faces // 2, np.where(faces % 2 == 0, 1.0, -1.0)
        points[np.arange(count), axis] = sign * self.half[axis]
        normals = np.zeros((count, 3))
        normals[np.arange(count), axis] = -sign
        return points, normals

    def closest(self, points: ArrayLike) -> tuple[NDArray, NDArray]:
        """Clamp outside points to the box; push inside points to the nearest face."""
        p = _points(points)
        flat = p.reshape(-1, 3)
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
        return out.reshape(p.shape), normals.reshape(p.shape)


class Cylinder(GraspObject):
    """A solid cylinder of radius ``r`` and height ``h`` about z, centred at the origin."""

    def __init__(self, r: float, h: float) -> None:
        self.r = check_positive(r, "r")
        self.h = check_positive(h, "h")

    @property
    def center_of_mass(self) -> NDArray[np.float64]:
        """The origin."""
        return np.zeros(3)

    @property
    def max_radius(self) -> float:
        """Distance to a rim point."""
        return float(np.hypot(self.r, self.h / 2))

    def sample_surface(self, n: int, seed: int = 0) -> tuple[NDArray, NDArray]:
        """Side or caps with probability ∝ area; caps uniform by ``r√U``."""
        rng = np.random.default_rng(seed)
        count = self._count(n)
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

    def closest(self, points: ArrayLike) -> tuple[NDArray, NDArray]:
        """Nearest point on the side or a cap (exact)."""
        p = _points(points).reshape(-1, 3)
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
        shape = _points(points).shape
        return out.reshape(shape), normals.reshape(shape)


class MeshObject(GraspObject):
    """A triangle mesh (a ``trimesh.Trimesh``), with inward face normals.

    ``smooth=True`` interpolates vertex normals instead of using flat face normals.
    """

    def __init__(self, mesh, smooth: bool = False, source: str = "mesh") -> None:
        if len(getattr(mesh, "faces", [])) == 0:
            raise InputError(f"{source}: the mesh has no faces")
        self.mesh, self.smooth, self.source = mesh, bool(smooth), source

    @property
    def watertight(self) -> bool:
        """Whether the mesh encloses a volume."""
        return bool(self.mesh.is_watertight)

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

    def sample_surface(self, n: int, seed: int = 0) -> tuple[NDArray, NDArray]:
        """Area-weighted samples (trimesh) with inward normals."""
        import trimesh

        points, faces = trimesh.sample.sample_surface(self.mesh, self._count(n), seed=seed)
        return np.asarray(points), self._normals(faces, np.asarray(points))

    def closest(self, points: ArrayLike) -> tuple[NDArray, NDArray]:
        """Nearest points on the mesh (trimesh proximity) with inward normals."""
        import trimesh

        p = _points(points)
        nearest, _, faces = trimesh.proximity.closest_point(self.mesh, p.reshape(-1, 3))
        normals = self._normals(faces, nearest)
        return nearest.reshape(p.shape), normals.reshape(p.shape)


def from_trimesh(mesh, smooth: bool = False) -> MeshObject:
    """Wrap a ``trimesh.Trimesh``."""
    return MeshObject(mesh, smooth=smooth)


def load(path: str | Path, smooth: bool = False) -> MeshObject:
    """Load a mesh file (STL, OBJ, PLY, … as trimesh reads them).

    Raises
    ------
    InputError
        One line for a missing or empty file, or one that holds no triangle mesh.

    """
    import trimesh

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
    return MeshObject(mesh, smooth=smooth, source=str(file))
