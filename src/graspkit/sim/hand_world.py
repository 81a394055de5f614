"""DexGraspBench's model of a hand and an object, for the replay (docs/conventions.md §13).

DexGraspBench builds its model of a hand and an object (``MjHO``) from a fresh
:class:`mujoco.MjSpec` (MuJoCo's default solver settings) holding the hand's file, whose world
body hangs from a free joint welded to a mocap body (:data:`HAND_BASE`, :data:`MOCAP_BODY`, the
weld's impedance :data:`BASE_WELD_SOLIMP`); every hand geom has the benchmark's contact
stiffness (:data:`~graspkit.sim.worlds.HAND_SOLREF`, :data:`~graspkit.sim.worlds.HAND_SOLIMP`)
and its own collision filter (so fingers collide with fingers where the file lets them); the
object is its convex pieces at the density of the benchmark's rule, with MuJoCo's default
contact parameters, which MuJoCo averages with the hand's; every geom has the protocol's
friction and condim 4; the tabletop setting adds a floor (:data:`FLOOR`). :class:`HandWorld`
builds the same. The fingers are position-servoed: the file's own position actuators are kept
(tendons and couplings included) and every finger joint none drives gets a servo of gain
``kp``; joints above the palm are held at the hand's base values. A target posture becomes
controls through MuJoCo's own transmission: ``ctrl = actuator_length`` at that posture (the
benchmark's ``actuator_moment · qpos``, the same for joint and fixed-tendon transmissions).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.geometry.objects import GraspObject
from graspkit.kinematics.hand.hand import Hand
from graspkit.kinematics.hand.loader import BOUND_INERTIA, BOUND_MASS
from graspkit.scene._hand_file import SELF_BASE, attach_hand, built_in_pairs, compile_attached
from graspkit.scene._model import ancestors, palm_body
from graspkit.sim.protocol import STANDARD_FORCE, STANDARD_KP, DexGraspBench
from graspkit.sim.worlds import (
    HAND_SOLIMP,
    HAND_SOLREF,
    Target,
    _physics,
    _slerp,
    _World,
    add_benchmark_object,
)
from graspkit.tolerances import CONTROL_PROBE_STEP

__all__ = ["BASE_WELD_SOLIMP", "FLOOR", "HAND_BASE", "MOCAP_BODY", "HandWorld"]

BASE_WELD_SOLIMP = (0.9, 0.95, 1e-3, 0.5, 2.0)
"""Impedance of the weld that holds the hand's base to the mocap body (the benchmark's)."""

HAND_BASE = SELF_BASE
"""The body (and free joint) that carries the hand file's world frame."""

MOCAP_BODY = "graspkit_hand_mocap"
"""The mocap body the hand's base is welded to; it moves along the stages' palm poses."""

FLOOR = "graspkit_floor"
"""The floor plane (z = 0) of the tabletop setting."""


class HandWorld(_World):
    """DexGraspBench's model of a hand and an object under the protocol (module docstring).

    Parameters
    ----------
    hand : Hand
        Loaded from a file.
    obj : GraspObject
    protocol : DexGraspBench
    pieces : list of (vertices, faces), optional
        The object's convex pieces (a benchmark folder's); default its decomposition.
    volume : float, optional
        The volume of the benchmark's mass rule (:func:`add_benchmark_object`).

    """

    def __init__(
        self,
        hand: Hand,
        obj: GraspObject,
        protocol: DexGraspBench,
        pieces: list | None = None,
        volume: float | None = None,
    ) -> None:
        import mujoco

        if not isinstance(hand, Hand) or hand.source is None:
            raise InputError("hand: a Hand loaded from a file (hand.load or a shipped model)")
        self.hand = hand
        spec = mujoco.MjSpec()
        spec.compiler.fusestatic = False  # as the hand's own model: its bodies stay bodies
        spec.compiler.balanceinertia = True
        spec.compiler.boundmass, spec.compiler.boundinertia = BOUND_MASS, BOUND_INERTIA
        _physics(spec, mujoco, protocol)
        self._attach_hand(spec, mujoco)
        if protocol.setting == "tabletop":
            spec.worldbody.add_geom(name=FLOOR, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1])
        add_benchmark_object(spec, obj, protocol, pieces, volume)
        for geom in spec.geoms:  # the benchmark's friction on every geom
            geom.friction[:2] = [protocol.friction, protocol.torsional_friction]
            geom.condim = 4
        first = compile_attached(spec, hand)
        for pair in built_in_pairs(first, hand):  # overlapping hulls at a joint: not a contact
            spec.add_exclude(bodyname1=pair[0], bodyname2=pair[1])
        self._hold_base_joints(spec, mujoco, first)
        self._servo_fingers(spec, mujoco, first, protocol)
        super().__init__(compile_attached(spec, hand), protocol, hand)
        model = self.model
        if protocol.gains == "standard":  # DexGraspBench's kp and ±3 on every actuator
            # The damping stays (the file's kv, or protocol.kv on the servos added here): the
            # benchmark's hand files damp their joints (0.05), a file without joint damping
            # and an undamped servo diverge at the 4 ms step.
            model.actuator_gainprm[:, 0] = STANDARD_KP
            model.actuator_biasprm[:, 1] = -STANDARD_KP
            model.actuator_forcelimited[:] = 1
            model.actuator_forcerange[:] = [-STANDARD_FORCE, STANDARD_FORCE]
        # Every servo is a position servo (gain kp, bias −kp·length − kv·velocity): scale both.
        model.actuator_gainprm[:, 0] *= protocol.servo_scale
        model.actuator_biasprm[:, 1:3] *= protocol.servo_scale
        self._finger_dofs = np.array(
            [int(model.joint(name).dofadr[0]) for name in hand.joints.file_joints], dtype=int
        )
        self._base = int(model.joint(HAND_BASE).qposadr[0])
        self._mocap = int(model.body(MOCAP_BODY).mocapid[0])

    def _attach_hand(self, spec: Any, mujoco: Any) -> None:
        """The hand's file on a free base welded to a mocap body (the benchmark's ``_add_hand``).

        :func:`~graspkit.scene._hand_file.attach_hand` keeps the palm subtree's geoms with the
        file's collision filter and the arm's above it without collisions, and leaves the
        file's scenery out; every geom takes the benchmark's :data:`HAND_SOLREF` and
        :data:`HAND_SOLIMP`.
        """
        attach_hand(spec, self.hand, HAND_BASE, HAND_SOLREF, HAND_SOLIMP)
        spec.worldbody.add_body(name=MOCAP_BODY, mocap=True)
        weld = spec.add_equality(
            type=mujoco.mjtEq.mjEQ_WELD,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            name1=MOCAP_BODY,
            name2=HAND_BASE,
            solimp=list(BASE_WELD_SOLIMP),
        )
        # No anchor, a relative pose of zeros (MuJoCo then takes the one at qpos0: the
        # identity) and a torque scale of 1, as the benchmark's weld.
        weld.data[:10] = 0.0
        weld.data[10] = 1.0

    def _hold_base_joints(self, spec: Any, mujoco: Any, model: Any) -> None:
        """Hold the joints above the palm on the hand's base.

        Hinges and slides at their base values by joint equalities, free and ball joints by
        welds to the base at ``qpos0``.
        """
        above = set(ancestors(model, palm_body(model, self.hand)))
        base = int(model.body(HAND_BASE).id)
        for joint in range(model.njnt):
            body = int(model.jnt_bodyid[joint])
            if body not in above or body == base:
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
                    name1=model.body(body).name,
                    name2=HAND_BASE,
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

    def movable(self) -> NDArray[np.bool_]:
        r"""Which hand coordinates the servos can turn against their joints' friction.

        A file joint ``j`` with friction loss ``f_j`` (N m, MuJoCo's ``frictionloss``; a URDF's
        ``<dynamics friction>``) does not move under servos that can put at most
        ``τ_j = Σ_a |M_aj| F_a`` on it (``M`` the actuators' moment arms at the reference
        posture, ``F_a`` each actuator's force limit, ∞ where none): the motion cannot bring it
        from a pre-grasp to the grasp when ``f_j ≥ τ_j`` (docs/conventions.md §12). A coordinate
        is movable when every file joint it moves is.

        Returns
        -------
        ndarray of bool, shape (N,)
            One per hand coordinate (``hand.num_joints``).

        """
        mj, model, data = self._mj, self.model, self.data
        data.qpos[:] = model.qpos0
        mj.mj_fwdPosition(model, data)
        moments = np.zeros((model.nu, model.nv))
        mj.mju_sparse2dense(
            moments, data.actuator_moment, data.moment_rownnz, data.moment_rowadr,
            data.moment_colind,
        )  # fmt: skip
        limited = model.actuator_forcelimited.astype(bool)
        limits = np.where(limited, np.abs(model.actuator_forcerange).max(axis=1), np.inf)
        with np.errstate(invalid="ignore"):  # 0 · ∞ where an actuator does not move a joint
            torque = np.nan_to_num(np.abs(moments[:, self._finger_dofs]) * limits[:, None])
        stuck = model.dof_frictionloss[self._finger_dofs] >= torque.sum(axis=0)
        moved = np.abs(self.hand.joints.derivatives(self.hand.neutral_theta())) > 0.0
        return ~np.any(moved & stuck[:, None], axis=0)

    def qpos(
        self, theta: NDArray, object_pose: NDArray, base: NDArray | None = None
    ) -> NDArray[np.float64]:
        """``qpos`` of a posture with the object at ``object_pose`` (world).

        Parameters
        ----------
        theta : ndarray, shape (N,)
            The hand's independent joint values.
        object_pose : ndarray, shape (4, 4)
        base : ndarray, shape (7,), optional
            The hand file's world frame in the world (position, quaternion w x y z); default
            the identity (the scene's world is the hand file's).

        """
        qpos = np.empty(self.model.nq)
        self.layout.write(qpos, object_pose, theta)
        if base is not None:
            qpos[self._base : self._base + 7] = base
        return qpos

    def command(self, before: Target, after: Target, fraction: float) -> None:
        """Controls and the mocap base ``fraction`` of the way (the base's turn by slerp)."""
        super().command(before, after, fraction)
        (_, start), (_, end) = before, after
        data = self.data
        data.mocap_pos[self._mocap] = start[:3] + (end[:3] - start[:3]) * fraction
        data.mocap_quat[self._mocap] = _slerp(start[3:], end[3:], fraction)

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
