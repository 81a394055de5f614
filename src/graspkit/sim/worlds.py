"""MuJoCo worlds that replay a grasp under the protocol's disturbances (docs/conventions.md §13).

A world owns one compiled model and one :class:`mujoco.MjData`, reused for every trial. It
turns a grasp into a start (``qpos``) and the targets of its stages (pre-grasp, grasp,
squeeze, and the tabletop's lift); :func:`trial` then runs one load from a fresh reset, and
:func:`trials` every load from one staging. The
hand's world is :class:`graspkit.sim.hand_world.HandWorld`; this module holds what both kinds
share (the object as the benchmark simulates it, its physics, the trial) and:

* :class:`PointWorld`: the object alone, and per contact a sphere on three sliding joints
  (world x, y, z) with position servos of stiffness ``finger_stiffness``. Each sphere meets the
  object through an explicit contact pair whose dimension follows the contact model
  (frictionless 1, hard finger 3, soft finger 4 with torsional friction γ), whose friction
  is the model's μ and whose stiffness is the benchmark's hand geoms' (:data:`HAND_SOLREF`,
  :data:`HAND_SOLIMP`), unmixed: the point world stays the stiff limit that its linear model
  (:mod:`graspkit.sim.linear`) describes.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.geometry.objects import Box, Cylinder, GraspObject, MeshObject, Sphere
from graspkit.kinematics._mujoco_warnings import caught_warnings
from graspkit.kinematics.hand.hand import Hand
from graspkit.scene._model import (
    OBJECT_BODY,
    QposLayout,
    add_object,
    by_kind,
)
from graspkit.sim.protocol import DexGraspBench
from graspkit.tolerances import SLERP_ANGLE_ATOL

__all__ = [
    "PointWorld",
    "Target",
    "finger_damping",
    "object_inertia",
    "object_volume",
    "trial",
]

HAND_SOLREF = (0.005, 1.0)
"""Contact stiffness (time constant s, damping ratio) DexGraspBench gives every hand geom."""

HAND_SOLIMP = (0.5, 0.99, 1e-4)
"""Contact impedance DexGraspBench gives every hand geom."""


FINGER_MASS = 0.01
"""Mass (kg) of a point contact's sphere."""

ROLLING = 1e-4
"""Rolling friction of the geoms (MuJoCo's default, which the benchmark keeps; condim 4
leaves it unused)."""

Target = tuple[NDArray[np.float64], NDArray[np.float64] | None]
"""A stage's target: the controls, and the hand base's pose (position, quaternion w x y z;
None for point contacts)."""


def object_inertia(obj: GraspObject, mass: float) -> tuple[NDArray, NDArray, NDArray]:
    """Centre of mass, principal moments and principal axes of ``obj`` at uniform density.

    Closed forms for the primitives (sphere ``2/5 m r²``; box ``m (b² + c²)/12``; cylinder
    ``m (3r² + h²)/12`` and ``m r²/2`` about its axis); a mesh's from trimesh, scaled from unit
    density to ``mass`` (its convex hull where only the hull's properties are known).

    Parameters
    ----------
    obj : GraspObject
    mass : float
        Total mass (kg).

    Returns
    -------
    centre : ndarray, shape (3,)
    moments : ndarray, shape (3,)
    axes : ndarray, shape (3, 3)
        A rotation whose columns are the principal axes.

    Raises
    ------
    InputError
        For a mesh whose mass properties are unknown (an open mesh left unrepaired).

    """

    def sphere(ball: Sphere) -> NDArray:
        return np.eye(3) * 0.4 * mass * ball.r**2

    def box(cuboid: Box) -> NDArray:
        a, b, c = 2.0 * np.asarray(cuboid.half)
        return np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * mass / 12.0

    def cylinder(rod: Cylinder) -> NDArray:
        side = mass * (3.0 * rod.r**2 + rod.h**2) / 12.0
        return np.diag([side, side, 0.5 * mass * rod.r**2])

    def mesh(shape: MeshObject) -> NDArray:
        if shape.mass_properties is None:
            raise InputError("obj: the mesh is open, its inertia is unknown (load with repair)")
        solid = shape.mesh if shape.mass_properties == "exact" else shape.mesh.convex_hull
        return np.asarray(solid.moment_inertia) * mass / float(solid.volume)

    tensor = by_kind(obj, sphere=sphere, box=box, cylinder=cylinder, mesh=mesh)
    moments, axes = np.linalg.eigh(tensor)
    if np.linalg.det(axes) < 0:
        axes[:, 0] = -axes[:, 0]
    return np.asarray(obj.center_of_mass, dtype=float), moments, axes


def object_volume(obj: GraspObject) -> float:
    """The volume (m³) of ``obj``: closed forms for the primitives, a mesh's own.

    Parameters
    ----------
    obj : GraspObject

    Returns
    -------
    float

    """
    return float(
        by_kind(
            obj,
            sphere=lambda ball: 4.0 / 3.0 * np.pi * ball.r**3,
            box=lambda cuboid: np.prod(2.0 * np.asarray(cuboid.half)),
            cylinder=lambda rod: np.pi * rod.r**2 * rod.h,
            mesh=lambda shape: shape.volume,
        )
    )


def add_benchmark_object(
    spec: Any,
    obj: GraspObject,
    protocol: DexGraspBench,
    pieces: list | None = None,
    volume: float | None = None,
) -> Any:
    """Add the object as the benchmark simulates it; return its body.

    Its convex pieces (``pieces``, else :func:`~graspkit.scene.convex_pieces`; a primitive
    itself) collide with everything (``contype = conaffinity = 1``, no margin) at the density
    ``protocol.mass / volume`` of the benchmark's rule (``BaseEval``: ``obj_mass / (coef ×
    scale³)``, ``coef × scale³`` the volume its ``info/simplified.json`` implies), so MuJoCo
    computes the mass and inertia from the pieces.

    Parameters
    ----------
    spec : mujoco.MjSpec
    obj : GraspObject
    protocol : DexGraspBench
    pieces : list of (vertices, faces), optional
        A mesh's convex pieces in the object frame.
    volume : float, optional
        The volume the mass rule divides by (default :func:`object_volume` of ``obj``).

    Returns
    -------
    mujoco.MjsBody

    """
    body = add_object(spec, obj, pieces)
    density = protocol.mass / (object_volume(obj) if volume is None else volume)
    for index, geom in enumerate(body.geoms):
        geom.name = geom.name or f"{OBJECT_BODY}_geom{index}"
        geom.contype, geom.conaffinity, geom.margin = 1, 1, 0.0
        geom.density = density
    return body


def _physics(spec: Any, mujoco: Any, protocol: DexGraspBench) -> None:
    """The protocol's simulation options: step, integrator, no gravity, cones, no-slip.

    The solver keeps MuJoCo's defaults (Newton, 100 iterations), as the benchmark's fresh
    spec does: the hand file's own options are not carried over.
    """
    option = spec.option
    option.timestep = protocol.timestep
    option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    option.gravity = [0.0, 0.0, 0.0]
    option.cone = (
        mujoco.mjtCone.mjCONE_ELLIPTIC
        if protocol.cone == "elliptic"
        else mujoco.mjtCone.mjCONE_PYRAMIDAL
    )
    option.impratio = protocol.impratio
    option.noslip_iterations = protocol.noslip_iterations


def _quat_angle(q0: NDArray, q1: NDArray) -> float:
    """The angle (degrees) of the rotation between two unit quaternions (inf if not finite)."""
    cosine = abs(float(np.dot(q0, q1)))
    if not np.isfinite(cosine):
        return np.inf
    return float(np.degrees(2.0 * np.arccos(min(1.0, cosine))))


def _slerp(q0: NDArray, q1: NDArray, fraction: float) -> NDArray[np.float64]:
    """The unit quaternion ``fraction`` of the way from ``q0`` to ``q1`` (the shorter arc)."""
    if float(np.dot(q0, q1)) < 0.0:
        q1 = -q1
    cosine = min(1.0, float(np.dot(q0, q1)))
    angle = float(np.arccos(cosine))
    if angle < SLERP_ANGLE_ATOL:
        return np.asarray(q1, dtype=float).copy()
    blend = (np.sin((1.0 - fraction) * angle) * q0 + np.sin(fraction * angle) * q1) / np.sin(angle)
    return blend / np.linalg.norm(blend)


def _diverged(mujoco: Any, data: Any) -> bool:
    """Whether MuJoCo met a bad acceleration, velocity or position since the last reset.

    MuJoCo then resets the data to ``qpos0`` and carries on, so the state alone would look
    calm.
    """
    bad = (
        mujoco.mjtWarning.mjWARN_BADQACC,
        mujoco.mjtWarning.mjWARN_BADQVEL,
        mujoco.mjtWarning.mjWARN_BADQPOS,
    )
    return any(data.warning[int(kind)].number > 0 for kind in bad)


class _World:
    """A compiled model, its data, and its ``qpos`` layout (the scene's, :mod:`graspkit.scene`)."""

    def __init__(self, model: Any, protocol: DexGraspBench, hand: Hand | None = None) -> None:
        import mujoco

        self._mj = mujoco
        self.model, self.protocol = model, protocol
        self.data = mujoco.MjData(model)
        self.body = int(model.body(OBJECT_BODY).id)
        self.layout = QposLayout(model, hand)

    def penetration(self, qpos: NDArray) -> tuple[float, str]:
        """The deepest penetration (m, ≥ 0) at ``qpos`` of a pair the benchmark checks.

        Every contact MuJoCo finds counts (the object against anything, and the hand
        against itself or the floor); its bodies name the pair (``"a / b"``; ``""`` when
        nothing penetrates).
        """
        mj, model, data = self._mj, self.model, self.data
        data.qpos[:] = qpos
        mj.mj_fwdPosition(model, data)
        deepest, pair = 0.0, ""
        for index in range(data.ncon):
            contact = data.contact[index]
            if -float(contact.dist) > deepest:
                deepest = -float(contact.dist)
                pair = " / ".join(self._part(int(g)) for g in (contact.geom1, contact.geom2))
        return deepest, pair

    def _part(self, geom: int) -> str:
        """What a pair's report calls the owner of ``geom``: its body, or a world geom's name."""
        body = int(self.model.geom_bodyid[geom])
        if body == self.body:
            return "object"
        return self.model.body(body).name if body else self.model.geom(geom).name

    def command(self, before: Target, after: Target, fraction: float) -> None:
        """Set the controls ``fraction`` of the way from one target to the next."""
        self.data.ctrl[:] = before[0] + (after[0] - before[0]) * fraction

    def frame(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The object frame's origin and orientation (quaternion) now."""
        return self.data.xpos[self.body].copy(), self.data.xquat[self.body].copy()


def trial(
    world: _World, start: NDArray, targets: list[Target], load: NDArray
) -> tuple[float, float]:
    """One load from a fresh reset: stage through ``targets``, then push (or lift) the object.

    Parameters
    ----------
    world : HandWorld or PointWorld
    start : ndarray
        ``qpos`` at the start (the pre-grasp).
    targets : list of Target
        The stages' targets (pre-grasp, grasp, squeeze, and in the tabletop setting the
        lift); each stage is linear in ``waypoints`` steps (the base's orientation by slerp).
    load : ndarray, shape (6,)
        Force and torque on the object (world frame, at its centre of mass): a disturbance
        held after the staging, or the tabletop's staging force, held throughout.

    Returns
    -------
    displacement : float
        Largest motion (m) of the object's frame origin from its start seen at a check (the
        tabletop: its distance from the lifted start at the end); inf when the simulation
        diverged (a failure, never a hold).
    rotation : float
        Largest turn (degrees) likewise; inf likewise.

    """
    # MuJoCo's warnings are not printed (nor logged to MUJOCO_LOG.TXT): the one they would
    # report, a diverged simulation, is read from data.warning (_diverged), a failure.
    with caught_warnings(world._mj):
        return _staged_trial(world, start, targets, load)


def trials(
    world: _World,
    start: NDArray,
    targets: list[Target],
    loads: NDArray,
    stop_at_failure: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Every load in turn (:func:`trial` each), the staging simulated once for all of them.

    Outside the tabletop setting no load acts during the staging, so every load's run stages
    the same state from the same reset: MuJoCo is deterministic, so the state after the
    staging (:func:`mujoco.mj_getState`, ``mjSTATE_INTEGRATION``, and the warning counters) is
    saved once and restored before each load, which gives each load's numbers bit for bit
    (docs/conventions.md §13; a test compares them with fresh resets). The tabletop setting's
    load acts from the start: each load runs from its own reset.

    Parameters
    ----------
    world : HandWorld or PointWorld
    start : ndarray
        ``qpos`` at the pre-grasp.
    targets : list of Target
        The stages' targets.
    loads : ndarray, shape (k, 6)
        The protocol's loads.
    stop_at_failure : bool
        Run no load after the first that moves the object beyond the protocol's limits.

    Returns
    -------
    displacement, rotation : ndarray, shape (k,)
        As :func:`trial` returns them for each load (NaN for a load not run).

    """
    loads = np.asarray(loads, dtype=float).reshape(-1, 6)
    protocol = world.protocol
    moved, turned = np.full(len(loads), np.nan), np.full(len(loads), np.nan)

    def failed(k: int) -> bool:
        return not (moved[k] < protocol.max_displacement and turned[k] < protocol.max_rotation)

    if protocol.setting == "tabletop":
        for k, load in enumerate(loads):
            moved[k], turned[k] = trial(world, start, targets, load)
            if stop_at_failure and failed(k):
                break
        return moved, turned
    mj, model, data = world._mj, world.model, world.data
    with caught_warnings(mj):
        centre, quat = _stage(world, start, targets)
        if _diverged(mj, data):
            return np.full(len(loads), np.inf), np.full(len(loads), np.inf)
        kind = mj.mjtState.mjSTATE_INTEGRATION
        staged = np.empty(mj.mj_stateSize(model, kind))
        mj.mj_getState(model, data, staged, kind)
        warnings = [(w.number, w.lastinfo) for w in data.warning]
        for k, load in enumerate(loads):
            mj.mj_setState(model, data, staged, kind)
            for warning, (number, info) in zip(data.warning, warnings, strict=True):
                warning.number, warning.lastinfo = number, info
            moved[k], turned[k] = _hold(world, centre, quat, load)
            if stop_at_failure and failed(k):
                break
    return moved, turned


def _stage(
    world: _World, start: NDArray, targets: list[Target], load: NDArray | None = None
) -> tuple[NDArray, NDArray]:
    """Reset at ``start`` and run the stages (``load`` on the object throughout, if given).

    Returns the object's frame (position, quaternion) at the reset.
    """
    mj, model, data, protocol = world._mj, world.model, world.data, world.protocol
    mj.mj_resetData(model, data)
    data.qpos[:] = start
    world.command(targets[0], targets[0], 1.0)
    mj.mj_forward(model, data)
    centre, quat = world.frame()
    if load is not None:  # the tabletop's stand-in for gravity acts from the start
        data.xfrc_applied[world.body] = load
    for before, after in itertools.pairwise(targets):
        for step in range(1, protocol.waypoints + 1):
            world.command(before, after, step / protocol.waypoints)
            for _ in range(protocol.steps_per_waypoint):
                mj.mj_step(model, data)
    return centre, quat


def _hold(world: _World, centre: NDArray, quat: NDArray, load: NDArray) -> tuple[float, float]:
    """Hold ``load`` on the staged object; its largest motion from the reset seen at a check."""
    mj, model, data, protocol = world._mj, world.model, world.data, world.protocol
    data.xfrc_applied[world.body] = load
    moved = turned = 0.0
    for step in range(1, protocol.hold_steps + 1):
        mj.mj_step(model, data)
        if step % protocol.check_every == 0 or step == protocol.hold_steps:
            if _diverged(mj, data):
                return np.inf, np.inf
            position, orientation = world.frame()
            moved = max(moved, float(np.linalg.norm(position - centre)))
            turned = max(turned, _quat_angle(quat, orientation))
            if moved >= protocol.max_displacement or turned >= protocol.max_rotation:
                break
    return moved, turned


def _staged_trial(
    world: _World, start: NDArray, targets: list[Target], load: NDArray
) -> tuple[float, float]:
    """:func:`trial`'s simulation, with MuJoCo's warnings handled by the caller."""
    mj, data, protocol = world._mj, world.data, world.protocol
    tabletop = protocol.setting == "tabletop"
    centre, quat = _stage(world, start, targets, load if tabletop else None)
    if _diverged(mj, data):
        return np.inf, np.inf
    if not tabletop:
        return _hold(world, centre, quat, load)
    lifted, now = centre + np.array([0.0, 0.0, protocol.lift_height]), world.frame()
    return float(np.linalg.norm(now[0] - lifted)), _quat_angle(quat, now[1])


def finger_damping(protocol: DexGraspBench, mass: float = FINGER_MASS) -> float:
    """The point fingers' servo damping ``c = 2√(K m_f)``: critical for a finger alone."""
    return 2.0 * float(np.sqrt(protocol.finger_stiffness * mass))


class PointWorld(_World):
    """An object and spheres standing in for point contacts (module docstring).

    Parameters
    ----------
    obj : GraspObject
    models : sequence of ContactModel
        One per contact.
    protocol : DexGraspBench

    """

    def __init__(self, obj: GraspObject, models: tuple, protocol: DexGraspBench) -> None:
        import mujoco

        spec = mujoco.MjSpec()
        _physics(spec, mujoco, protocol)
        body = add_benchmark_object(spec, obj, protocol)
        object_geoms = []
        for geom in body.geoms:  # the spheres meet the object through their pairs only
            geom.contype, geom.conaffinity = 0, 0
            object_geoms.append(geom.name)
        stiffness, damping = protocol.finger_stiffness, finger_damping(protocol)
        for index, model in enumerate(models):
            finger = spec.worldbody.add_body(name=f"graspkit_finger{index}")
            for axis in range(3):
                joint = f"graspkit_finger{index}_{'xyz'[axis]}"
                slide = mujoco.mjtJoint.mjJNT_SLIDE
                finger.add_joint(type=slide, name=joint, axis=np.eye(3)[axis])
                servo = spec.add_actuator(target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
                servo.set_to_position(kp=stiffness, kv=damping)
            sphere = f"graspkit_finger{index}_sphere"
            finger.add_geom(
                name=sphere,
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[protocol.finger_radius, 0, 0],
                mass=FINGER_MASS,
                contype=0,
                conaffinity=0,
            )
            condim, friction = model.mujoco_contact()
            for geom in object_geoms:
                spec.add_pair(
                    geomname1=geom,
                    geomname2=sphere,
                    condim=condim,
                    friction=list(friction),
                    solref=HAND_SOLREF,
                    solimp=[*HAND_SOLIMP, 0.5, 2.0],
                )
        try:
            compiled = spec.compile()
        except ValueError as error:  # pragma: no cover - the spec is ours
            raise InputError(f"the point-contact world does not compile: {error}") from error
        super().__init__(compiled, protocol)
        self.count = len(models)

    def qpos(self, centres: NDArray, object_pose: NDArray) -> NDArray[np.float64]:
        """``qpos`` with the spheres' centres at ``centres`` ``(k, 3)`` and the object placed."""
        qpos = np.empty(self.model.nq)
        self.layout.write(qpos, object_pose)
        for index, centre in enumerate(centres):
            address = int(self.model.joint(f"graspkit_finger{index}_x").qposadr[0])
            qpos[address : address + 3] = centre
        return qpos
