r"""The hand search: palm poses of a real hand around an object, optimised, scored, validated.

:func:`hand_search` (re-exported as :func:`graspkit.synthesis.hand_search`). The frames and
rules are those of docs/conventions.md §12.

What a person gives GraspIt! per hand — the palm's approach axis, an opening posture, where
contacts belong — is inferred from the hand's model (:func:`~graspkit.synthesis.hand_priors`;
``theta0=`` and ``approach=`` override it). Each candidate is a palm pose in the object frame,
made from a surface point ``p`` with inward normal ``n``: the approach axis is turned onto
``n``, a roll about it is drawn (every other draw lays the fingers across the object's longest
principal axis, so that they wrap it), the grasp centre is put on the line through ``p`` along
``n``, and the open hand comes in along that line from far out until a link is within
:data:`CLEARANCE` of the object (GraspIt!'s approach; sphere-traced). With
``method="optimise"`` the candidate is then refined by Levenberg–Marquardt on the palm pose and
the joints (:mod:`~graspkit.synthesis.refinement`: every pad on the surface, nothing inside the
object or inside the hand); with ``method="close"`` the hand closes GraspIt!-style
(:meth:`Scene.close`). :func:`graspkit.scene.evaluate` scores the grasp: ε with exact cones, 0
where not force closure, ties broken by the least friction coefficient that would make it
closure (:func:`~graspkit.statics.friction.min_friction`, to :data:`MISS_TOL`), so that before
the first closure the elites are the nearest misses.

Each kept grasp carries the motion the benchmark replays: a pre-grasp (the contacts backed off
the protocol's distance by the flexing joints the protocol's servos can turn against the file's
joint friction, :meth:`graspkit.sim.hand_world.HandWorld.movable`; no joint swinging more than
:data:`OPENING_SWING`), the grasp, and a squeeze (``squeeze=``: the internal force's posture, or
BODex's rule). A grasp is rejected when the hand penetrates the object deeper than
``max_penetration`` at the pre-grasp or the grasp, penetrates itself that deep at any of the
three postures, or would need more torque than the file's limits to hold the object.

After the random phase an elitist **cross-entropy method** draws new approaches around the
:data:`ELITE` best so far (the surface point moved by a Gaussian step and projected back onto
the surface, the approach tilted off that point's normal, the roll turned, the opening posture
changed by a Gaussian share of each joint's range, :data:`POSTURE`) and shrinks the spreads.
With ``settle=True`` (the default) the best candidates' staging is replayed under the protocol
with no disturbance, each trying its motions in turn (backed-off pre-grasp or none, the
squeeze's shares), and only those with a motion that leaves the object in place are returned,
the steadiest first (:mod:`~graspkit.synthesis.screening`): a grasp whose staging moves the
object fails under every disturbance of the benchmark, and one that barely moves it holds most
often.
With ``validate=True`` the kept candidates are simulated under :class:`graspkit.sim.DexGraspBench`,
best first, their own motion replayed as the benchmark replays a grasp file, and only the held
ones are returned.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from graspkit import defaults
from graspkit.errors import InputError, LinkageError
from graspkit.geometry.spatial import rotation_about
from graspkit.scene import Scene, evaluate
from graspkit.sim.benchmark_files import BenchmarkGrasp
from graspkit.sim.hand_world import HandWorld
from graspkit.sim.postures import clip_to_limits, pregrasp_posture
from graspkit.sim.pressing import pressing_posture
from graspkit.sim.protocol import DexGraspBench, SimResult
from graspkit.statics.contact import ContactModel, HardFinger
from graspkit.statics.friction import min_friction
from graspkit.synthesis.approach import (
    CLEARANCE,
    backed_off,
    longest_axis,
    palm_rotation,
    traced,
    wrapping_roll,
)
from graspkit.synthesis.hand_priors import hand_priors, tips_in_palm
from graspkit.synthesis.refinement import GraspRefiner
from graspkit.synthesis.screening import Candidate, keep_held, keep_settled, record
from graspkit.validation import check_nonnegative, check_positive, check_positive_int, check_seed

if TYPE_CHECKING:
    from graspkit.geometry.objects import GraspObject
    from graspkit.kinematics.handgrasp import HandGrasp
    from graspkit.statics.grasp import Grasp

__all__ = [
    "CLEARANCE",
    "GRIP_FORCE",
    "METHODS",
    "SQUEEZES",
    "SQUEEZE_SHARES",
    "HandSearchResult",
    "default_palm_pose",
    "hand_search",
]

METHODS = ("optimise", "close")
"""What :func:`hand_search` does with a candidate after its approach."""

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

OPENING_SWING = 0.3
"""Largest joint motion (rad, or m) from a grasp's pre-grasp to the grasp: a pre-grasp that would
back a contact on a short lever off by swinging a joint further is scaled back to it (the
contacts then back off less than the protocol's distance)."""

SQUEEZE_SHARES = (1.0, 0.5, 0.25)
"""The squeeze ``grasp + s (squeeze − grasp)`` takes the first ``s`` whose posture keeps the
hand out of itself: a full squeeze that would drive two fingers into each other where the
object is not presses half or a quarter as far."""

GRIP_FORCE = 20.0
"""Largest normal force (N) of the internal force a searched grasp's squeeze presses with: four
times the protocol's default ``grip_force`` (5 N), which held fewer grasps in the benchmark
(Shadow on five YCB objects, 60 candidates, top 10: 8 of 50 held at 2.5 N, 15 at 5 N, 18 at
10 N, 22 at 20 N; the three-finger hand on three: 2, 3, 6 and 6 of 30); the standard servos'
±3 N m caps what any finger reaches."""

SQUEEZES = ("internal_force", "bodex")
"""The squeeze postures :func:`hand_search` can give its grasps."""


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
        Deepest penetration of each into the object (m).
    pregrasps : ndarray, shape (m, N)
        The pre-grasp postures: every contact backed off the protocol's
        ``pregrasp_distance`` along its normal (:func:`graspkit.sim.pregrasp_posture`) by the
        joints that close the hand and that the servos can move (a joint whose friction the
        servos cannot overcome starts at its grasp value); with ``settle``, the grasp
        posture itself where starting there is the motion that held the object.
    squeezes : ndarray, shape (m, N)
        The squeeze postures (the ``squeeze`` argument), within the joint limits: the targets
        that press the contacts (with ``settle``, the share of :data:`SQUEEZE_SHARES` whose
        staging held the object).
    self_penetration : ndarray, shape (m,)
        Deepest penetration of the hand into itself over the three postures (m).
    simulation : SimResult or None
        With ``validate=True``, the simulation of the returned grasps (all held).
    settled : int
        How many candidates' staging was simulated (``settle``: the staging alone, no disturbance).
    simulated, held : int
        How many candidates were simulated, and how many of them held (0 without validation).

    """

    palm_poses: NDArray[np.float64]
    thetas: NDArray[np.float64]
    scores: NDArray[np.float64]
    grasps: list[HandGrasp]
    evaluations: int
    closure: NDArray[np.bool_]
    penetration: NDArray[np.float64]
    pregrasps: NDArray[np.float64]
    squeezes: NDArray[np.float64]
    self_penetration: NDArray[np.float64]
    simulation: SimResult | None = None
    settled: int = 0
    simulated: int = 0
    held: int = 0

    def records(self) -> list[BenchmarkGrasp]:
        """The grasps as DexGraspBench stores them, for :func:`graspkit.sim.write_dexgraspbench`.

        Each with its palm pose, and its pre-grasp, grasp and squeeze postures as returned.
        """
        return [
            record(grasp, pregrasp, squeeze)
            for grasp, pregrasp, squeeze in zip(
                self.grasps, self.pregrasps, self.squeezes, strict=True
            )
        ]

    @property
    def held_share(self) -> float:
        """Share of the simulated candidates that held (NaN without validation)."""
        return self.held / self.simulated if self.simulated else float("nan")


def _least_friction(grasp: Grasp) -> float:
    """The least μ that makes ``grasp`` closure (inf if none; a miss's distance to closure)."""
    value = float(min_friction(grasp, tol=MISS_TOL))
    return value if np.isfinite(value) else np.inf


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
    method: str = "optimise",
    squeeze: str = "internal_force",
    grip_force: float = GRIP_FORCE,
    validate: bool = False,
    settle: bool = True,
    protocol: DexGraspBench | None = None,
    workers: int | None = None,
) -> HandSearchResult:
    """Search palm poses around the object for the best hand grasps (module docstring).

    Parameters
    ----------
    scene : Scene
        The hand and the object.
    budget : int
        Candidates to make and score (each one approach, then the optimisation or the
        closing).
    seed : int
        Seed of every random choice; the same seed gives the same result.
    top : int
        How many grasps to return.
    models : ContactModel, optional
        The contacts' model (default a hard finger with μ = :data:`~graspkit.defaults.MU`).
    theta0 : ndarray, shape (N,), optional
        The opening posture (default inferred, :func:`~graspkit.synthesis.hand_priors`).
    approach : array_like, shape (3,), optional
        The palm's approach axis in palm coordinates (GraspIt!'s per-hand approach
        direction; default inferred, :func:`~graspkit.synthesis.hand_priors`).
    max_penetration : float
        Deepest penetration (m) of the hand into the object, or into itself, that a kept
        grasp may have at its pre-grasp, grasp and (into itself) squeeze postures.
    mass : float
        The object's mass (kg) for the hold against gravity (−z of the object frame).
    refine : float
        Share of the budget for the cross-entropy search around the best approaches, in
        [0, 1); 0 is random approaches only.
    method : {"optimise", "close"}
        What a candidate does after its approach: ``"optimise"`` moves palm and joints by
        Gauss–Newton until every pad touches and nothing penetrates
        (:mod:`~graspkit.synthesis.refinement`); ``"close"`` closes the hand GraspIt!-style
        (:meth:`Scene.close`), the search before the refinement existed.
    squeeze : {"internal_force", "bodex"}
        The squeeze posture each grasp carries: ``"internal_force"``, the posture whose servo
        errors under ``protocol`` press with the grasp's internal force
        (:func:`graspkit.sim.pressing_posture`; BODex's rule for a grasp without one);
        ``"bodex"``, ``2·grasp − pregrasp``. Either is scaled back (:data:`SQUEEZE_SHARES`)
        where it would drive the hand into itself.
    grip_force : float
        The largest normal force (N) of the internal force the ``"internal_force"`` squeeze
        presses with (:data:`GRIP_FORCE`); the servos' force limits cap what it reaches.
    validate : bool
        Simulate the kept candidates, best first, under ``protocol`` until ``top`` have held
        (or none is left) and return only held ones, with their :class:`SimResult`.
    settle : bool
        Replay each candidate's staging (pre-grasp → grasp → squeeze, no disturbance) under
        ``protocol`` best first, trying its other motions where the object does not stay
        put, until twice ``top`` have a motion that holds it, and return the steadiest of
        those (force closure first, then the least motion of the object;
        :func:`~graspkit.synthesis.screening.keep_settled`); ``validate`` then simulates them
        in that order. False returns the candidates by ε, unsimulated.
    protocol : DexGraspBench, optional
        The simulation's protocol (default ``sim.DexGraspBench()``); its
        ``pregrasp_distance`` also sets the pre-grasps.
    workers : int, optional
        Processes for the simulation (:func:`graspkit.sim.evaluate`).

    Returns
    -------
    HandSearchResult
        Up to ``top`` grasps that were not rejected, best first.

    Raises
    ------
    InputError
        For a budget, top, seed, refine, method, squeeze or grip force out of range, an
        opening posture outside the joint limits, or an approach axis that is not a non-zero
        3-vector (the message names it).

    """
    budget = check_positive_int(budget, "budget")
    if not 0.0 <= refine < 1.0:
        raise InputError(f"refine must be in [0, 1), got {refine!r}")
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(map(repr, METHODS))}, got {method!r}")
    if squeeze not in SQUEEZES:
        raise InputError(
            f"squeeze must be one of {', '.join(map(repr, SQUEEZES))}, got {squeeze!r}"
        )
    top = check_positive_int(top, "top")
    grip = check_positive(grip_force, "grip_force")
    rng = np.random.default_rng(check_seed(seed))
    model = HardFinger(defaults.MU) if models is None else models
    protocol = DexGraspBench() if protocol is None else protocol
    hand = scene.hand
    priors = hand_priors(hand, theta0, approach)
    opening, centre, axis = priors.opening, priors.centre, priors.approach
    reach = float(np.max(np.linalg.norm(tips_in_palm(hand, opening), axis=1)))
    lower, upper = hand.joint_limits[:, 0], hand.joint_limits[:, 1]
    span = np.where(np.isfinite(upper - lower), upper - lower, 2.0 * np.pi)
    refiner = GraspRefiner(scene, priors) if method == "optimise" else None
    world = HandWorld(hand, scene.object, protocol)
    flexing = (priors.closing != 0) & world.movable()  # the joints a pre-grasp opens
    if squeeze != "internal_force":
        world = None
    pressing = replace(protocol, grip_force=grip)
    found: list[Candidate] = []

    def approach_pose(start: tuple) -> NDArray | None:
        """The palm pose of an approach along ``normal`` at ``point`` (None: no approach)."""
        point, normal, roll, posture = start
        rotation = palm_rotation(axis, normal, roll)
        if refiner is not None:
            return traced(
                refiner, posture, rotation, centre, reach=reach, point=point, normal=normal
            )
        return backed_off(
            scene, posture, rotation, centre, reach=reach, point=point, normal=normal
        )

    def grasp(start: tuple, pose: NDArray) -> tuple[NDArray, NDArray] | None:
        """The closed posture and palm pose of ``method="close"`` (None: rejected)."""
        closed = scene.close(start[3], pose, max_penetration=max_penetration)
        if not closed.contacts or closed.penetration > max_penetration:
            return None
        return closed.theta, pose

    def run(starts: list[tuple]) -> None:
        """Approach, grasp (the refinement: all at once), score; keep the ones not rejected.

        A start is (surface point, approach normal, roll, opening posture); a closed linkage
        that cannot close on the way gives nothing.
        """
        approached = []
        for start in starts:
            try:
                pose = approach_pose(start)
            except LinkageError:
                continue
            if pose is not None:
                approached.append((start, pose))
        if not approached:
            return
        grasps: list = []  # the refinement's, all at once
        if refiner is not None:
            postures = np.array([start[3] for start, _ in approached])
            refined = refiner.refine_many(postures, np.array([pose for _, pose in approached]))
            grasps = [
                None if r is None or r.penetration > max_penetration else (r.theta, r.palm_pose)
                for r in refined
            ]
        for index, (start, pose) in enumerate(approached):
            try:
                done = grasps[index] if refiner is not None else grasp(start, pose)
                if done is None:
                    continue
                theta, palm = done
                kept = _score(
                    scene, theta, palm, model, mass, max_penetration, pressing, world, flexing
                )
            except LinkageError:
                continue
            if kept is not None:
                kept.start = start
                found.append(kept)

    random_count = max(1, round((1.0 - refine) * budget))
    points, normals = scene.object.sample_surface(random_count, seed=int(rng.integers(2**31)))
    fingers = centre - (centre @ axis) * axis  # the fingers' direction across the palm
    long_axis = longest_axis(scene)
    starts = []
    for index, (point, normal) in enumerate(zip(points, normals, strict=True)):
        roll = float(rng.uniform(-np.pi, np.pi))
        if index % 2 == 0:  # every other draw wraps the fingers around the object's long axis
            roll = wrapping_roll(axis, fingers, normal, long_axis, roll)
        starts.append((point, normal, roll, opening))
    run(starts)
    spread, tilt, turn, bend = SPREAD * scene.object.max_radius, TILT, TURN, POSTURE
    spent = random_count
    while spent < budget:
        elite = sorted(found, key=lambda item: item.rank, reverse=True)[:ELITE]
        if not elite:  # nothing kept yet: keep sampling at random
            points, normals = scene.object.sample_surface(1, seed=int(rng.integers(2**31)))
            run([(points[0], normals[0], float(rng.uniform(-np.pi, np.pi)), opening)])
            spent += 1
            continue
        starts = []
        for _ in range(min(GENERATION, budget - spent)):
            point, normal, roll, posture = elite[int(rng.integers(len(elite)))].start
            moved, surface_normal = scene.object.closest(point + rng.normal(0.0, spread, 3))
            side = np.cross(surface_normal, rng.normal(size=3))
            side /= np.linalg.norm(side)
            tilted = rotation_about(side, float(rng.normal(0.0, tilt))) @ surface_normal
            bent = np.clip(posture + rng.normal(0.0, bend, len(posture)) * span, lower, upper)
            starts.append((moved, tilted, roll + float(rng.normal(0.0, turn)), bent))
            spent += 1
        run(starts)
        spread, tilt, turn, bend = (value * SHRINK for value in (spread, tilt, turn, bend))
    ranked = sorted(found, key=lambda item: item.rank, reverse=True)
    simulation, settled, simulated, held = None, 0, 0, 0
    if validate:
        ranked, simulation, settled, simulated, held = keep_held(
            ranked, top, protocol, workers, settle
        )
    elif settle:
        ranked, settled = keep_settled(ranked, top, protocol, workers)
    return _result(ranked[:top], hand.num_joints, spent, simulation, settled, simulated, held)


def _score(
    scene: Scene,
    theta: NDArray[np.float64],
    pose: NDArray[np.float64],
    model: ContactModel,
    mass: float,
    max_penetration: float,
    protocol: DexGraspBench,
    world: HandWorld | None,
    flexing: NDArray[np.bool_],
) -> Candidate | None:
    """Score a grasp and derive its pre-grasp and squeeze; None when it is rejected.

    Rejected: no link touches; a penetration of the object deeper than ``max_penetration``
    at the grasp or the pre-grasp; hold torques beyond the file's limits; a penetration of
    the hand into itself deeper than ``max_penetration`` at the pre-grasp, the grasp, or
    every squeeze of :data:`SQUEEZE_SHARES`.
    """
    try:
        result = evaluate(scene, theta, pose, model, mass=mass)
    except InputError:  # no link touches
        return None
    if result.penetration > max_penetration:
        return None
    if result.hold.feasible and not np.all(result.within_limits):
        return None  # holding it would need more torque than the joints have
    theta = result.grasp.theta
    object_pose = scene.object_pose(pose)
    pregrasp = pregrasp_posture(result.grasp, object_pose, protocol.pregrasp_distance, flexing)
    swing = float(np.max(np.abs(pregrasp - theta), initial=0.0))
    if swing > OPENING_SWING:  # a contact on a short lever: open less, not swing a finger
        pregrasp = theta + (pregrasp - theta) * (OPENING_SWING / swing)
    deepest = max(scene.self_penetration(q, pose) for q in (pregrasp, theta))
    if deepest > max_penetration:
        return None
    if world is not None and result.closure.is_closure:
        pressed_in = pressing_posture(result.grasp, protocol, world)
    else:  # BODex's 2·grasp − pregrasp
        pressed_in = clip_to_limits(scene.hand, 2.0 * theta - pregrasp)
    squeezes = []
    for share in SQUEEZE_SHARES:
        squeeze = clip_to_limits(scene.hand, theta + share * (pressed_in - theta))
        pressed = scene.self_penetration(squeeze, pose)
        if pressed <= max_penetration:
            squeezes.append(squeeze)
            deepest = max(deepest, pressed)
    if not squeezes:
        return None
    opened = min(scene.finger_distances(pregrasp, pose).values(), default=np.inf)
    if -opened > max_penetration:
        return None
    score = result.epsilon if np.isfinite(result.epsilon) else -np.inf
    miss = 0.0 if result.closure.is_closure else _least_friction(result.grasp.grasp)
    starts = (pregrasp,) if np.array_equal(pregrasp, theta) else (pregrasp, theta)
    motions = [(start, squeeze) for squeeze in squeezes for start in starts]
    return Candidate((score, -miss), pose, result, pregrasp, squeezes[0], deepest, (), motions)


def _result(
    best: list[Candidate],
    joints: int,
    spent: int,
    simulation: SimResult | None,
    settled: int,
    simulated: int,
    held: int,
) -> HandSearchResult:
    """The search's result from the kept candidates, best first."""
    return HandSearchResult(
        palm_poses=np.array([k.pose for k in best]).reshape(-1, 4, 4),
        thetas=np.array([k.result.grasp.theta for k in best]).reshape(-1, joints),
        scores=np.array([k.rank[0] for k in best]),
        grasps=[k.result.grasp for k in best],
        evaluations=spent,
        closure=np.array([bool(k.result.closure.is_closure) for k in best], dtype=bool),
        penetration=np.array([k.result.penetration for k in best]),
        pregrasps=np.array([k.pregrasp for k in best]).reshape(-1, joints),
        squeezes=np.array([k.squeeze for k in best]).reshape(-1, joints),
        self_penetration=np.array([k.self_penetration for k in best]),
        simulation=simulation,
        settled=settled,
        simulated=simulated,
        held=held,
    )
