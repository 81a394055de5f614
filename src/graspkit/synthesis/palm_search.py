r"""The hand search: palm poses of a real hand around an object, closed, scored and refined.

:func:`hand_search` (re-exported as :func:`graspkit.synthesis.hand_search`). The frames and
rules are those of docs/conventions.md §12.

Each candidate is a palm pose in the object frame. It is made from a surface point ``p`` with
inward normal ``n``: the palm's approach axis ``a`` (given per hand, as GraspIt! does, or from
the palm to its grasp centre, the fingertips' centroid with every joint mid-range) is turned onto
``n``, a roll about it is drawn (every other draw lays the fingers across the object's longest
principal axis, so that they wrap it; the others at random), the grasp centre is put on the
line through ``p`` along ``n``, and the open hand comes in along that line from far out until
a link is within :data:`CLEARANCE` of the object (GraspIt!'s approach). :meth:`Scene.close`
then closes the hand and :func:`graspkit.scene.evaluate` scores it: ε with exact cones, 0
where not force closure. A grasp that penetrates deeper than ``max_penetration`` or whose hold
torques exceed the file's limits is rejected (never among the results); one that cannot hold
the object at all stays, with ε = 0 unless it is force closure.

Refinement is an elitist **cross-entropy method** on the approach: after the random phase, each
generation draws new approaches around the :data:`ELITE` best so far (the surface point moved
by a Gaussian step and projected back onto the surface, the approach tilted off that point's
normal by a Gaussian angle, the roll turned by another, and the opening posture changed by a
Gaussian share of each joint's range, :data:`POSTURE`, so that the search also finds the
pre-grasp that suits the object), approaches and closes each, and shrinks the spreads. It suits
this score: closing makes it discontinuous in the pose (a finger finds or misses the object)
and flat in places (ε = 0 for every non-closure), so gradients are useless, while a population
refitted to its elites spends the budget where closures are, and each generation is a batch
that could be evaluated in parallel. Grasps of equal ε (every non-closure has 0) rank by the
least friction coefficient that would make them closure
(:func:`~graspkit.statics.friction.min_friction`, to :data:`MISS_TOL`), so that before the
first closure the elites are the nearest misses.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from graspkit import defaults
from graspkit.errors import InputError
from graspkit.geometry.spatial import rotation_about
from graspkit.scene import CONTACT_MARGIN, Scene, evaluate
from graspkit.statics.contact import ContactModel, HardFinger
from graspkit.statics.friction import min_friction
from graspkit.tolerances import FINGER_DIRECTION_ATOL, PARALLEL_SINE_ATOL
from graspkit.validation import check_nonnegative, check_positive_int, check_seed

if TYPE_CHECKING:
    from graspkit.geometry.objects import GraspObject
    from graspkit.kinematics.handgrasp import HandGrasp
    from graspkit.statics.grasp import Grasp

__all__ = ["CLEARANCE", "HandSearchResult", "default_palm_pose", "hand_search"]

CLEARANCE = CONTACT_MARGIN
"""Gap (m) between the open hand and the object at the start of closing (the scene's contact
margin: a link nearer than this is a contact)."""

APPROACH_STEP = 5e-3
"""Step (m) of the open hand's approach along the normal: thinner than any link of a hand, so
the approach cannot step over an object."""

REFINE = 0.6
"""Default share of the budget spent refining (the rest goes to random palm poses first)."""

SPREAD = 0.08
"""Starting spread of the refinement's surface-point steps, in object radii."""

TILT = 0.15
"""Starting spread (rad) of the refinement's tilt of the approach off the surface normal."""

TURN = 0.4
"""Starting spread (rad) of the refinement's turn of the roll."""

POSTURE = 0.1
"""Starting spread of the refinement's change of the opening posture, per joint, as a share of
that joint's range."""

ELITE = 2
"""Elite approaches a refinement generation draws around (a local search around the best)."""

GENERATION = 5
"""Poses per refinement generation."""

SHRINK = 0.85
"""Factor on the position and angle spreads after each generation."""

MISS_TOL = 0.05
"""Relative precision of the least closing μ that ranks the non-closure grasps."""

BISECTIONS = 8
"""Halvings of the last approach step (to 20 µm)."""


@dataclass(frozen=True)
class HandSearchResult:
    """The best hand grasps found, best first.

    Attributes
    ----------
    palm_poses : ndarray, shape (m, 4, 4)
        Palm poses in the object frame.
    thetas : ndarray, shape (m, N)
        The closed postures.
    scores : ndarray, shape (m,)
        ε (L1, exact cones) of each.
    grasps : list of HandGrasp
        The hand grasps (contacts as the scene detects them).
    evaluations : int
        Close-and-score evaluations spent.
    closure : ndarray of bool, shape (m,)
        Which are force closure (exact cones).
    penetration : ndarray, shape (m,)
        Deepest penetration of each (m).

    """

    palm_poses: NDArray[np.float64]
    thetas: NDArray[np.float64]
    scores: NDArray[np.float64]
    grasps: list[HandGrasp]
    evaluations: int
    closure: NDArray[np.bool_]
    penetration: NDArray[np.float64]


def _least_friction(grasp: Grasp) -> float:
    """The least μ that makes ``grasp`` closure (inf if none; a miss's distance to closure)."""
    value = float(min_friction(grasp, tol=MISS_TOL))
    return value if np.isfinite(value) else np.inf


def _tips_in_palm(scene: Scene, theta: NDArray[np.float64]) -> NDArray[np.float64]:
    """The fingertips' positions at ``theta`` in palm coordinates, ``(k, 3)``."""
    hand = scene.hand
    tips = hand.fingertip_poses(theta)[:, :3, 3]
    return (tips - hand.base[:3, 3]) @ hand.base[:3, :3]


def _palm_rotation(axis: NDArray, normal: NDArray, roll: float) -> NDArray[np.float64]:
    """A rotation taking the palm's approach ``axis`` onto the inward ``normal``, then ``roll``."""
    cross = np.cross(axis, normal)
    sine, cosine = np.linalg.norm(cross), float(axis @ normal)
    if sine < PARALLEL_SINE_ATOL:
        turn = np.eye(3) if cosine > 0 else rotation_about(_perpendicular(axis), np.pi)
    else:
        turn = rotation_about(cross / sine, float(np.arctan2(sine, cosine)))
    return rotation_about(normal, roll) @ turn


def _long_axis(scene: Scene) -> NDArray[np.float64]:
    """The object's longest principal direction (of surface samples), a unit vector."""
    points, _ = scene.object.sample_surface(512, seed=0)
    centred = points - points.mean(axis=0)
    _, vectors = np.linalg.eigh(centred.T @ centred)
    return vectors[:, -1]


def _wrapping_roll(
    axis: NDArray, fingers: NDArray, normal: NDArray, long_axis: NDArray, fallback: float
) -> float:
    """The roll about ``normal`` that lays the fingers across ``long_axis`` (so they wrap it).

    ``fallback`` where the approach runs along the long axis or the hand has no finger
    direction (fingers all around the approach axis).
    """
    across = long_axis - (long_axis @ normal) * normal
    if np.linalg.norm(across) < 0.3 or np.linalg.norm(fingers) < FINGER_DIRECTION_ATOL:
        return fallback
    start = _palm_rotation(axis, normal, 0.0) @ (fingers / np.linalg.norm(fingers))
    target = np.cross(normal, across / np.linalg.norm(across))  # in the plane, ⟂ the long axis
    if fallback < 0:
        target = -target
    return float(np.arctan2(np.cross(start, target) @ normal, start @ target))


def _perpendicular(vector: NDArray) -> NDArray[np.float64]:
    """A unit vector perpendicular to ``vector``."""
    other = np.eye(3)[int(np.argmin(np.abs(vector)))]
    out = np.cross(vector, other)
    return out / np.linalg.norm(out)


def _backed_off(
    scene: Scene,
    theta0: NDArray,
    rotation: NDArray,
    centre: NDArray,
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

    size = 2.0 * (scene.object.max_radius + reach)  # every link is within 2·reach of the centre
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


def default_palm_pose(
    obj: GraspObject, standoff: float = defaults.PALM_STANDOFF
) -> NDArray[np.float64]:
    """The palm below the object, approaching along +z, ``standoff`` under its lowest point.

    The palm's axes are the object's (the shipped hands' fingers point along the palm's +z) and
    its origin is under the object's centre of mass, at the height ``bounds[0, 2] − standoff``
    (:attr:`~graspkit.geometry.objects.GraspObject.bounds`), in the object frame
    (docs/conventions.md §12).

    Parameters
    ----------
    obj : GraspObject
        The object.
    standoff : float
        Gap (m) between the palm and the object's lowest point, ``≥ 0``.

    Returns
    -------
    ndarray, shape (4, 4)
        The palm pose in the object frame.

    Raises
    ------
    InputError
        If ``standoff`` is negative or not finite.

    """
    gap = check_nonnegative(standoff, "standoff")
    centre = np.asarray(obj.center_of_mass, dtype=float)
    pose = np.eye(4)
    pose[:3, 3] = [centre[0], centre[1], float(obj.bounds[0, 2]) - gap]
    return pose


def hand_search(
    scene: Scene,
    budget: int = 200,
    *,
    seed: int = defaults.SEED,
    top: int = 10,
    models: ContactModel | None = None,
    theta0: NDArray[np.float64] | None = None,
    approach: NDArray[np.float64] | None = None,
    max_penetration: float = defaults.MAX_PENETRATION,
    mass: float = defaults.OBJECT_MASS,
    refine: float = REFINE,
) -> HandSearchResult:
    """Search palm poses around the object for the best hand grasps (module docstring).

    Parameters
    ----------
    scene : Scene
        The hand and the object.
    budget : int
        Close-and-score evaluations to spend.
    seed : int
        Seed of every random choice; the same seed gives the same result.
    top : int
        How many grasps to return.
    models : ContactModel, optional
        The contacts' model (default a hard finger with μ = :data:`~graspkit.defaults.MU`).
    theta0 : ndarray, shape (N,), optional
        The opening posture (default ``hand.neutral_theta()``, each joint mid-range).
    approach : array_like, shape (3,), optional
        The palm's approach axis in palm coordinates (GraspIt!'s per-hand approach
        direction); by default from the palm to the grasp centre, the fingertips' centroid
        with every joint mid-range.
    max_penetration : float
        Deepest penetration (m) a kept grasp may have.
    mass : float
        The object's mass (kg) for the hold against gravity (−z of the object frame).
    refine : float
        Share of the budget for the cross-entropy refinement, in [0, 1); 0 is random search.

    Returns
    -------
    HandSearchResult
        Up to ``top`` grasps that were not rejected, best first.

    Raises
    ------
    InputError
        For a budget, top, seed or refine out of range, an opening posture outside the joint
        limits, or an approach axis that is not a non-zero 3-vector (the message names it).

    """
    budget = check_positive_int(budget, "budget")
    if not 0.0 <= refine < 1.0:
        raise InputError(f"refine must be in [0, 1), got {refine!r}")
    top = check_positive_int(top, "top")
    rng = np.random.default_rng(check_seed(seed))
    model = HardFinger(defaults.MU) if models is None else models
    hand = scene.hand
    opening = hand.neutral_theta() if theta0 is None else hand.check_joint_limits(theta0, "theta0")
    centre = _tips_in_palm(scene, hand.neutral_theta()).mean(axis=0)
    reach = float(np.max(np.linalg.norm(_tips_in_palm(scene, opening), axis=1)))
    lower, upper = hand.joint_limits[:, 0], hand.joint_limits[:, 1]
    span = np.where(np.isfinite(upper - lower), upper - lower, 2.0 * np.pi)
    if approach is None:
        if not np.linalg.norm(centre) > 0:
            raise InputError("theta0: the fingertips' centroid is at the palm: give approach")
        axis = centre / np.linalg.norm(centre)
    else:
        axis = np.asarray(approach, dtype=float)
        if axis.shape != (3,) or not np.linalg.norm(axis) > 0:
            raise InputError(f"approach must be a non-zero 3-vector, got {approach!r}")
        axis = axis / np.linalg.norm(axis)
    found: list[tuple[tuple[float, float], NDArray, object, tuple]] = []  # ε, −μ*

    def run(point: NDArray, normal: NDArray, roll: float, posture: NDArray) -> None:
        """Approach along ``normal`` at ``point``, close, score; keep it unless rejected."""
        rotation = _palm_rotation(axis, normal, roll)
        pose = _backed_off(scene, posture, rotation, centre, reach, point, normal)
        if pose is None:
            return
        closed = scene.close(posture, pose, max_penetration=max_penetration)
        if not closed.contacts or closed.penetration > max_penetration:
            return
        try:
            result = evaluate(scene, closed.theta, pose, model, mass=mass)
        except InputError:  # no link touches
            return
        if result.penetration > max_penetration:
            return
        if result.hold.feasible and not np.all(result.within_limits):
            return  # holding it would need more torque than the joints have
        score = result.epsilon if np.isfinite(result.epsilon) else -np.inf
        miss = 0.0 if result.closure.is_closure else _least_friction(result.grasp.grasp)
        found.append(((score, -miss), pose, result, (point, normal, roll, posture)))

    random_count = max(1, round((1.0 - refine) * budget))
    points, normals = scene.object.sample_surface(random_count, seed=int(rng.integers(2**31)))
    fingers = centre - (centre @ axis) * axis  # the fingers' direction across the palm
    long_axis = _long_axis(scene)
    for index, (point, normal) in enumerate(zip(points, normals, strict=True)):
        roll = float(rng.uniform(-np.pi, np.pi))
        if index % 2 == 0:  # every other draw wraps the fingers around the object's long axis
            roll = _wrapping_roll(axis, fingers, normal, long_axis, roll)
        run(point, normal, roll, opening)
    spread, tilt, turn, bend = SPREAD * scene.object.max_radius, TILT, TURN, POSTURE
    spent = random_count
    while spent < budget:
        elite = sorted(found, key=lambda item: item[0], reverse=True)[:ELITE]
        if not elite:  # nothing kept yet: keep sampling at random
            points, normals = scene.object.sample_surface(1, seed=int(rng.integers(2**31)))
            run(points[0], normals[0], float(rng.uniform(-np.pi, np.pi)), opening)
            spent += 1
            continue
        for _ in range(min(GENERATION, budget - spent)):
            point, normal, roll, posture = elite[int(rng.integers(len(elite)))][3]
            moved, surface_normal = scene.object.closest(point + rng.normal(0.0, spread, 3))
            side = np.cross(surface_normal, rng.normal(size=3))
            side /= np.linalg.norm(side)
            approach = rotation_about(side, float(rng.normal(0.0, tilt))) @ surface_normal
            bent = np.clip(posture + rng.normal(0.0, bend, len(posture)) * span, lower, upper)
            run(moved, approach, roll + float(rng.normal(0.0, turn)), bent)
            spent += 1
        spread, tilt, turn, bend = (value * SHRINK for value in (spread, tilt, turn, bend))
    best = sorted(found, key=lambda item: item[0], reverse=True)[:top]
    p = hand.num_joints
    return HandSearchResult(
        palm_poses=np.array([pose for _, pose, _, _ in best]).reshape(-1, 4, 4),
        thetas=np.array([r.grasp.theta for _, _, r, _ in best]).reshape(-1, p),
        scores=np.array([rank[0] for rank, _, _, _ in best]),
        grasps=[r.grasp for _, _, r, _ in best],
        evaluations=spent,
        closure=np.array([bool(r.closure.is_closure) for _, _, r, _ in best], dtype=bool),
        penetration=np.array([r.penetration for _, _, r, _ in best]),
    )
