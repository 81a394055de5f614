"""The interface every graspable object implements: :class:`GraspObject`.

An object samples its surface uniformly by area and projects points onto it, both with
**inward** normals (``docs/conventions.md §3``), and knows its centre of mass, its largest
radius and its bounding box (:mod:`graspkit.geometry.objects`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit import defaults
from graspkit.errors import InputError
from graspkit.validation import check_finite_array, check_positive_int, check_seed


class GraspObject(ABC):
    """An object whose surface can be sampled and projected onto, with inward normals.

    Subclasses implement :meth:`_sample_surface` and :meth:`_closest` on validated input, and
    the properties :attr:`center_of_mass`, :attr:`max_radius` and :attr:`bounds`.
    """

    @property
    @abstractmethod
    def center_of_mass(self) -> NDArray[np.float64]:
        """Centre of mass of the solid (uniform density), ``(3,)``."""

    @property
    @abstractmethod
    def max_radius(self) -> float:
        """Largest distance from the centre of mass to the surface."""

    @property
    @abstractmethod
    def bounds(self) -> NDArray[np.float64]:
        """Axis-aligned bounding box of the surface in the object frame, ``(2, 3)``.

        Row 0 holds the smallest coordinates and row 1 the largest, as trimesh's
        ``Trimesh.bounds``; ``bounds[0, 2]`` is the object's lowest point along its z.
        """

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
