"""MuJoCo worlds that replay a grasp under the protocol's disturbances (docs/conventions.md §13).

A world owns one compiled model and one :class:`mujoco.MjData`, reused for every trial. It
turns a grasp into a start (``qpos``) and three control targets (pre-grasp, grasp, squeeze);
:func:`trial` then runs one disturbance from a fresh reset.

* :class:`HandWorld`: a hand and an object as in a scene (:func:`graspkit.scene.build_spec`,
  its ``qpos`` laid out as the scene's) with the protocol's physics. The palm is held where
  the file puts it (its base joints by joint equalities at their values, a free or ball joint
  above it by a weld at ``qpos0``); the fingers are position-servoed: the file's own
  position actuators are kept (tendons and couplings included) and every finger joint none
  drives gets a servo of gain ``kp``. A target posture becomes controls through MuJoCo's own
  transmission: ``ctrl = actuator_length`` at that posture.
* :class:`PointWorld`: the object alone, and per contact a sphere on three sliding joints
  (world x, y, z) with position servos of stiffness ``finger_stiffness``. Each sphere meets the
  object through an explicit contact pair whose dimension follows the contact model
  (frictionless 1, hard finger 3, soft finger 4 with torsional friction γ) and whose friction
  is the model's μ.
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
    ancestors,
    build_spec,
    by_kind,
    compile_spec,
    palm_body,
)
from graspkit.sim.protocol import STANDARD_FORCE, STANDARD_KP, DexGraspBench
from graspkit.tolerances import CONTROL_PROBE_STEP

__all__ = ["HandWorld", "PointWorld", "finger_damping", "object_inertia", "trial"]

SOLREF = (0.005, 1.0)
"""Contact stiffness (time constant s, damping ratio) of the hand's geoms, DexGraspBench's."""

SOLIMP = (0.5, 0.99, 1e-4)
"""Contact impedance of the hand's geoms, DexGraspBench's."""

FINGER_MASS = 0.01
"""Mass (kg) of a point contact's sphere."""

ROLLING = 1e-4
"""Rolling friction of the object's geoms (condim 4 leaves it unused)."""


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


def _physics(spec: Any, mujoco: Any, protocol: DexGraspBench) -> None:
    """The protocol's simulation options: step, integrator, no gravity, cones, no-slip."""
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


def _object_inertial(spec: Any, mujoco: Any, obj: GraspObject, mass: float) -> Any:
    """Give the object's body its mass and inertia explicitly; return the body."""
    body = spec.body(OBJECT_BODY)
    centre, moments, axes = object_inertia(obj, mass)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, axes.ravel())
    body.explicitinertial = True
    body.mass, body.ipos, body.iquat, body.inertia = mass, centre, quat, moments
    return body


def _quat_angle(q0: NDArray, q1: NDArray) -> float:
    """The angle (degrees) of the rotation between two unit quaternions (inf if not finite)."""
    cosine = abs(float(np.dot(q0, q1)))
    if not np.isfinite(cosine):
        return np.inf
    return float(np.degrees(2.0 * np.arccos(min(1.0, cosine))))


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

    def penetration(self, qpos: NDArray) -> float:
        """The deepest penetration (m, ≥ 0) between the object and anything at ``qpos``."""
        mj, data = self._mj, self.data
        data.qpos[:] = qpos
        mj.mj_fwdPosition(self.model, data)
        deepest = 0.0
        for index in range(data.ncon):
            contact = data.contact[index]
            bodies = self.model.geom_bodyid[[contact.geom1, contact.geom2]]
            if self.body in bodies:
                deepest = max(deepest, -float(contact.dist))
        return deepest


def trial(
    world: _World, start: NDArray, targets: list[NDArray], wrench: NDArray
) -> tuple[float, float]:
    """One disturbance from a fresh reset: stage through ``targets``, then push the object.

    Parameters
    ----------
    world : HandWorld or PointWorld
    start : ndarray
        ``qpos`` at the start (the pre-grasp).
    targets : list of ndarray
        Controls of pre-grasp, grasp and squeeze; each stage is linear in ``waypoints`` steps.
    wrench : ndarray, shape (6,)
        Force and torque on the object (world frame, at its centre of mass).

    Returns
    -------
    displacement : float
        Largest motion (m) of the object's centre of mass from its start seen at a check;
        inf when the simulation diverged (a failure, never a hold).
    rotation : float
        Largest turn (degrees) from its start seen at a check; inf likewise.

    """
    # MuJoCo's warnings are not printed (nor logged to MUJOCO_LOG.TXT): the one they would
    # report, a diverged simulation, is read from data.warning (_diverged), a failure.
    with caught_warnings(world._mj):
        return _staged_trial(world, start, targets, wrench)


def _staged_trial(
    world: _World, start: NDArray, targets: list[NDArray], wrench: NDArray
) -> tuple[float, float]:
    """:func:`trial`'s simulation, with MuJoCo's warnings handled by the caller."""
    mj, model, data, protocol = world._mj, world.model, world.data, world.protocol
    mj.mj_resetData(model, data)
    data.qpos[:] = start
    data.ctrl[:] = targets[0]
    mj.mj_forward(model, data)
    centre = data.xipos[world.body].copy()
    quat = data.xquat[world.body].copy()
    for before, after in itertools.pairwise(targets):
        for step in range(1, protocol.waypoints + 1):
            data.ctrl[:] = before + (after - before) * (step / protocol.waypoints)
            for _ in range(protocol.steps_per_waypoint):
                mj.mj_step(model, data)
    if _diverged(mj, data):
        return np.inf, np.inf
    data.xfrc_applied[world.body] = wrench
    moved = turned = 0.0
    for step in range(1, protocol.hold_steps + 1):
        mj.mj_step(model, data)
        if step % protocol.check_every == 0 or step == protocol.hold_steps:
            if _diverged(mj, data):
                return np.inf, np.inf
            moved = max(moved, float(np.linalg.norm(data.xipos[world.body] - centre)))
            turned = max(turned, _quat_angle(quat, data.xquat[world.body]))
            if moved >= protocol.max_displacement or turned >= protocol.max_rotation:
                break
    return moved, turned


class HandWorld(_World):
    """A scene's hand and object under the protocol (module docstring).

    Parameters
    ----------
    hand : Hand
        Loaded from a file.
    obj : GraspObject
    protocol : DexGraspBench

    """

    def __init__(self, hand: Hand, obj: GraspObject, protocol: DexGraspBench) -> None:
        import mujoco

        self.hand = hand
        spec = build_spec(hand, obj)
        _physics(spec, mujoco, protocol)
        body = _object_inertial(spec, mujoco, obj, protocol.mass)
        for geom in body.geoms:  # priority 1: its parameters are the contact's (MuJoCo)
            geom.friction = [protocol.friction, protocol.torsional_friction, ROLLING]
            geom.condim, geom.priority, geom.margin = 4, 1, 0.0
            geom.solref, geom.solimp[:3] = SOLREF, SOLIMP
        for geom in spec.geoms:
            if geom.contype == 1:  # the hand's collision geoms (build_spec marks them)
                geom.solref, geom.solimp[:3], geom.margin = SOLREF, SOLIMP, 0.0
        first = compile_spec(spec, hand)
        self._hold_palm(spec, mujoco, first)
        self._servo_fingers(spec, mujoco, first, protocol)
        super().__init__(compile_spec(spec, hand), protocol, hand)
        if protocol.gains == "standard":  # DexGraspBench's kp and ±3 on every actuator
            # The damping stays (the file's kv, or protocol.kv on the servos added here): the
            # benchmark's hand files damp their joints (0.05), a file without joint damping
            # and an undamped servo diverge at the 4 ms step.
            self.model.actuator_gainprm[:, 0] = STANDARD_KP
            self.model.actuator_biasprm[:, 1] = -STANDARD_KP
            self.model.actuator_forcelimited[:] = 1
            self.model.actuator_forcerange[:] = [-STANDARD_FORCE, STANDARD_FORCE]
        # Every servo is a position servo (gain kp, bias −kp·length − kv·velocity): scale both.
        self.model.actuator_gainprm[:, 0] *= protocol.servo_scale
        self.model.actuator_biasprm[:, 1:3] *= protocol.servo_scale
        model = self.model
        self._finger_dofs = np.array(
            [int(model.joint(name).dofadr[0]) for name in hand.joints.file_joints], dtype=int
        )

    def _hold_palm(self, spec: Any, mujoco: Any, model: Any) -> None:
        """Joint equalities at the base joints' values; welds for free or ball joints above."""
        above = set(ancestors(model, palm_body(model, self.hand)))
        for joint in range(model.njnt):
            if int(model.jnt_bodyid[joint]) not in above:
                continue
            name = model.joint(joint).name
            kind = model.jnt_type[joint]
            if kind in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                reference = float(model.qpos0[model.jnt_qposadr[joint]])
                data = np.zeros(11)  # joint = reference + data[0]: held at its base value
                data[0] = self.hand.base_joints.get(name, reference) - reference
                spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=name, data=data)
            else:
                spec.add_equality(
                    type=mujoco.mjtEq.mjEQ_WELD,
                    objtype=mujoco.mjtObj.mjOBJ_BODY,
                    name1=model.body(int(model.jnt_bodyid[joint])).name,
                )

    def _servo_fingers(self, spec: Any, mujoco: Any, model: Any, protocol: DexGraspBench) -> None:
        """Keep the file's position actuators; servo every finger joint that none drives."""
        driven: set[int] = set()
        removed = []
        for index, actuator in enumerate(spec.actuators):
            position = (
                model.actuator_biastype[index] == mujoco.mjtBias.mjBIAS_AFFINE
                and model.actuator_biasprm[index][1] < 0
            )
            if not position:
                removed.append(actuator)
                continue
            target = int(model.actuator_trnid[index][0])
            if model.actuator_trntype[index] == mujoco.mjtTrn.mjTRN_JOINT:
                driven.add(target)
            elif model.actuator_trntype[index] == mujoco.mjtTrn.mjTRN_TENDON:
                start, count = model.tendon_adr[target], model.tendon_num[target]
                for wrap in range(start, start + count):
                    if model.wrap_type[wrap] == mujoco.mjtWrap.mjWRAP_JOINT:
                        driven.add(int(model.wrap_objid[wrap]))
        for actuator in removed:
            spec.delete(actuator)
        for name in self.hand.joints.file_joints:
            if int(model.joint(name).id) not in driven:
                servo = spec.add_actuator(
                    name=f"graspkit_servo_{name}",
                    target=name,
                    trntype=mujoco.mjtTrn.mjTRN_JOINT,
                )
                servo.set_to_position(kp=protocol.kp, kv=protocol.kv)

    def qpos(self, theta: NDArray, object_pose: NDArray) -> NDArray[np.float64]:
        """``qpos`` of a posture with the object at ``object_pose`` (world)."""
        qpos = np.empty(self.model.nq)
        self.layout.write(qpos, object_pose, theta)
        return qpos

    def squeeze(
        self, qpos: NDArray, bodies: list[str], points: NDArray, forces: NDArray
    ) -> NDArray[np.float64]:
        """Servo targets that press with ``forces`` (world, N) at ``points`` on ``bodies``.

        To apply ``f_i`` to the object at ``p_i`` the servos must make the generalised force
        ``τ = Σ J_iᵀ f_i`` on the finger joints (``J_i`` MuJoCo's translational Jacobian of
        ``p_i`` on its link). A servo's force is linear in its command, so ``τ = B δ`` with
        ``B`` the change of ``qfrc_actuator`` per unit command (by differences); the targets
        are the holding commands plus the least-squares ``δ``.

        Parameters
        ----------
        qpos : ndarray
            The grasp configuration.
        bodies : list of str
            Each contact's link.
        points, forces : ndarray, shape (k, 3)
            Contact points and the forces on the object, world frame.

        Returns
        -------
        ndarray, shape (nu,)

        """
        mj, model, data = self._mj, self.model, self.data
        base = self.controls(qpos)  # also places qpos and runs the kinematics
        mj.mj_forward(model, data)
        wanted = np.zeros(model.nv)
        jacobian = np.zeros((3, model.nv))
        for body, point, force in zip(bodies, points, forces, strict=True):
            mj.mj_jac(model, data, jacobian, None, point, model.body(body).id)
            wanted += jacobian.T @ force
        dofs = self._finger_dofs
        delta = CONTROL_PROBE_STEP
        data.ctrl[:] = data.actuator_length
        mj.mj_fwdActuation(model, data)
        holding = data.qfrc_actuator[dofs].copy()
        gains = np.empty((len(dofs), model.nu))
        for actuator in range(model.nu):
            data.ctrl[actuator] += delta
            mj.mj_fwdActuation(model, data)
            gains[:, actuator] = (data.qfrc_actuator[dofs] - holding) / delta
            data.ctrl[actuator] -= delta
        step = np.linalg.lstsq(gains, wanted[dofs], rcond=None)[0]
        return self._within_control_range(base + step)

    def controls(self, qpos: NDArray) -> NDArray[np.float64]:
        """The servo targets that hold ``qpos``: each actuator's length there."""
        self.data.qpos[:] = qpos
        self._mj.mj_fwdPosition(self.model, self.data)
        return self._within_control_range(self.data.actuator_length.copy())

    def _within_control_range(self, ctrl: NDArray) -> NDArray[np.float64]:
        """``ctrl`` clipped to the control range of each control-limited actuator."""
        limited = self.model.actuator_ctrllimited.astype(bool)
        ranges = self.model.actuator_ctrlrange
        ctrl[limited] = np.clip(ctrl[limited], ranges[limited, 0], ranges[limited, 1])
        return ctrl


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
        add_object(spec, obj)
        body = _object_inertial(spec, mujoco, obj, protocol.mass)
        object_geoms = []
        for index, geom in enumerate(body.geoms):
            geom.name = geom.name or f"{OBJECT_BODY}_geom{index}"
            geom.contype, geom.conaffinity, geom.margin = 0, 0, 0.0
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
                    solref=SOLREF,
                    solimp=[*SOLIMP, 0.5, 2.0],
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
