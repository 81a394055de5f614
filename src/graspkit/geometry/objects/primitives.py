"""Analytic graspable objects centred at the origin: a sphere, a box and a cylinder.

Each samples its surface exactly uniformly by area and projects onto it in closed form, with
inward normals (``docs/conventions.md §3``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.geometry.objects.base import GraspObject
from graspkit.validation import check_finite_array, check_positive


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

    @property
    def bounds(self) -> NDArray[np.float64]:
        """``±r`` along every axis."""
        return np.array([[-self.r] * 3, [self.r] * 3])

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

    @property
    def bounds(self) -> NDArray[np.float64]:
        """``±extents / 2``."""
        return np.stack([-self.half, self.half])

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

    @property
    def bounds(self) -> NDArray[np.float64]:
        """``±r`` along x and y, ``±h / 2`` along z."""
        return np.array([[-self.r, -self.r, -self.h / 2], [self.r, self.r, self.h / 2]])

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
