"""How the open hand comes to the object: its palm pose on an approach (docs/conventions.md §12).

A candidate of :func:`graspkit.synthesis.hand_search` starts from a surface point ``p`` with
inward normal ``n``: the hand's approach axis is turned onto ``n`` with a roll about it
(:func:`palm_rotation`; :func:`wrapping_roll` lays the fingers across the object's longest
principal axis), the grasp centre goes on the line through ``p`` along ``n``, and the open hand
comes in along that line from far out (:func:`far_standoff`) until a link is within
:data:`CLEARANCE` of the object: in fixed steps refined by bisection (:func:`backed_off`,
GraspIt!'s approach) or by sphere tracing (:func:`traced`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from graspkit.geometry.spatial import rotation_about
from graspkit.scene import CONTACT_MARGIN, Scene
from graspkit.tolerances import FINGER_DIRECTION_ATOL, PARALLEL_SINE_ATOL

if TYPE_CHECKING:
    from graspkit.synthesis.refinement import GraspRefiner

__all__ = [
    "APPROACH_STEP",
    "BISECTIONS",
    "CLEARANCE",
    "TRACE_STEPS",
    "backed_off",
    "far_standoff",
    "longest_axis",
    "palm_rotation",
    "traced",
    "wrapping_roll",
]

CLEARANCE = CONTACT_MARGIN
"""Gap (m) between the open hand and the object at the start of closing (the scene's contact
margin: a link nearer than this is a contact)."""

APPROACH_STEP = 5e-3
"""Step (m) of the open hand's approach along the normal: thinner than any link of a hand, so
the approach cannot step over an object."""

BISECTIONS = 8
"""Halvings of the last approach step (to 20 µm)."""

TRACE_STEPS = 200
"""Sphere-tracing steps at most of one approach (each at least half the clearance)."""


def palm_rotation(axis: NDArray, normal: NDArray, roll: float) -> NDArray[np.float64]:
    """A rotation taking the palm's approach ``axis`` onto the inward ``normal``, then ``roll``."""
    cross = np.cross(axis, normal)
    sine, cosine = np.linalg.norm(cross), float(axis @ normal)
    if sine < PARALLEL_SINE_ATOL:
        turn = np.eye(3) if cosine > 0 else rotation_about(_perpendicular(axis), np.pi)
    else:
        turn = rotation_about(cross / sine, float(np.arctan2(sine, cosine)))
    return rotation_about(normal, roll) @ turn


def longest_axis(scene: Scene) -> NDArray[np.float64]:
    """The object's longest principal direction (of surface samples), a unit vector."""
    points, _ = scene.object.sample_surface(512, seed=0)
    centred = points - points.mean(axis=0)
    _, vectors = np.linalg.eigh(centred.T @ centred)
    return vectors[:, -1]


def wrapping_roll(
    axis: NDArray, fingers: NDArray, normal: NDArray, long_axis: NDArray, fallback: float
) -> float:
    """The roll about ``normal`` that lays the fingers across ``long_axis`` (so they wrap it).

    ``fallback`` where the approach runs along the long axis or the hand has no finger
    direction (fingers all around the approach axis).
    """
    across = long_axis - (long_axis @ normal) * normal
    if np.linalg.norm(across) < 0.3 or np.linalg.norm(fingers) < FINGER_DIRECTION_ATOL:
        return fallback
    start = palm_rotation(axis, normal, 0.0) @ (fingers / np.linalg.norm(fingers))
    target = np.cross(normal, across / np.linalg.norm(across))  # in the plane, ⟂ the long axis
    if fallback < 0:
        target = -target
    return float(np.arctan2(np.cross(start, target) @ normal, start @ target))


def _perpendicular(vector: NDArray) -> NDArray[np.float64]:
    """A unit vector perpendicular to ``vector``."""
    other = np.eye(3)[int(np.argmin(np.abs(vector)))]
    out = np.cross(vector, other)
    return out / np.linalg.norm(out)


def backed_off(
    scene: Scene,
    theta0: NDArray,
    rotation: NDArray,
    centre: NDArray,
    *,
    reach: float,
    point: NDArray,
    normal: NDArray,
) -> NDArray[np.float64] | None:
    """The palm pose with its grasp centre on the line ``point − s·normal``, or None.

    GraspIt!'s approach: the open hand starts far out (``s`` beyond the object and the hand's
    reach) and moves in along ``normal`` in steps of :data:`APPROACH_STEP` until a link comes
    within :data:`CLEARANCE`; the last clear stand-off is then refined by bisection. None when
    the hand passes the whole object without meeting it. (A bisection over the whole line
    would not do: a hand moved through a thin object clears it again on the far side.)
    """
    pose = np.eye(4)
    pose[:3, :3] = rotation
    offset = rotation @ centre

    def clear(standoff: float) -> bool:
        pose[:3, 3] = point - standoff * normal - offset
        return not scene.finger_distances(theta0, pose)

    size = far_standoff(scene, reach)
    far = size
    while not clear(far):
        far *= 2.0
    near = far - APPROACH_STEP
    while clear(near):
        if near < -size:
            return None
        far, near = near, near - APPROACH_STEP
    for _ in range(BISECTIONS):
        middle = 0.5 * (near + far)
        near, far = (near, middle) if clear(middle) else (middle, far)
    pose[:3, 3] = point - far * normal - offset
    return pose.copy()


def far_standoff(scene: Scene, reach: float) -> float:
    """A stand-off (m) from which the open hand is clear of the object, and the line's far end.

    Every link is within ``2·reach`` of the grasp centre and the object within its largest
    radius of its own.
    """
    return 2.0 * (scene.object.max_radius + reach)


def traced(
    refiner: GraspRefiner,
    theta0: NDArray,
    rotation: NDArray,
    centre: NDArray,
    *,
    reach: float,
    point: NDArray,
    normal: NDArray,
) -> NDArray[np.float64] | None:
    """The palm pose of :func:`backed_off`, found by sphere tracing along the same line.

    From far out (the hand's and the object's bounding spheres apart), each step moves the
    hand in by its least distance to the object less :data:`CLEARANCE` (never further: a
    step cannot cross the object), until it is within :data:`CLEARANCE`. None when the hand
    passes the whole object without meeting it.
    """
    pose = np.eye(4)
    pose[:3, :3] = rotation
    offset = rotation @ centre
    size = standoff = far_standoff(refiner.scene, reach)
    for _ in range(TRACE_STEPS):
        pose[:3, 3] = point - standoff * normal - offset
        gap = refiner.gap(theta0, pose)
        if gap <= CLEARANCE:
            return pose.copy() if gap >= 0 else None
        standoff -= gap - 0.5 * CLEARANCE
        if standoff < -size:
            return None
    return None
