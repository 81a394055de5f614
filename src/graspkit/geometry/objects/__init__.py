"""Graspable objects: analytic primitives and triangle meshes (through trimesh).

Every object samples its surface uniformly by area (:meth:`GraspObject.sample_surface`) and
projects points onto it (:meth:`GraspObject.closest`), both with **inward** normals, the
direction a finger pushes (``docs/conventions.md §3``). ``center_of_mass`` (uniform density) is
the default torque reference and ``max_radius`` (the largest distance from it to the surface)
the torque scale λ of the grasp metrics of :mod:`graspkit.synthesis` (``docs/conventions.md
§8``); ``bounds`` is the axis-aligned bounding box of the surface.

One module per job; this package re-exports their public names:

- :mod:`~graspkit.geometry.objects.base`: the :class:`GraspObject` interface;
- :mod:`~graspkit.geometry.objects.primitives`: :class:`Sphere`, :class:`Box`,
  :class:`Cylinder`;
- :mod:`~graspkit.geometry.objects.meshes`: :class:`MeshObject`, :func:`load` and
  :func:`from_trimesh`, with what a mesh's orientation check and repairs decide ("Meshes and
  their orientation", "Repairing open meshes"); the checks themselves are in the private
  :mod:`~graspkit.geometry.objects._mesh_checks`;
- :mod:`~graspkit.geometry.objects.ycb`: :func:`ycb_names`, :func:`ycb_path`,
  :func:`load_ycb` (the ``ycb`` extra).
"""

from graspkit.errors import InputError, MeshRepairWarning, MissingExtraError
from graspkit.geometry.objects.base import GraspObject
from graspkit.geometry.objects.meshes import (
    INSIDE_OUT,
    MASS_PROPERTIES,
    MeshObject,
    from_trimesh,
    load,
)
from graspkit.geometry.objects.primitives import Box, Cylinder, Sphere
from graspkit.geometry.objects.ycb import load_ycb, ycb_names, ycb_path

__all__ = [
    "INSIDE_OUT",
    "MASS_PROPERTIES",
    "Box",
    "Cylinder",
    "GraspObject",
    "InputError",
    "MeshObject",
    "MeshRepairWarning",
    "MissingExtraError",
    "Sphere",
    "from_trimesh",
    "load",
    "load_ycb",
    "ycb_names",
    "ycb_path",
]
