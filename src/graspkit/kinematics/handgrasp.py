r"""The grasp of a hand: Ω = (G, FC, J_h) (docs/conventions.md §11).

.. math:: J_h = \mathrm{blockdiag}_i\left(B_i^T \mathrm{Ad}^{-1}_{g_{s c_i}}
          J^s_i(\theta_i)\right), \qquad J_h \dot\theta = G^T V^b_{o}, \qquad \tau = J_h^T x

with ``g_{s c_i}`` the world pose of contact i as a frame fixed to finger i, and G the grasp map
of the contacts seen from the object frame. The hand moves the object as wanted where
``range(Gᵀ) ⊆ range(J_h)`` (manipulable).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import null_space

from graspkit._linalg import numerical_rank
from graspkit.errors import InputError
from graspkit.geometry.spatial import adjoint, inverse_transform
from graspkit.kinematics.hand.hand import Hand
from graspkit.statics.contact import ContactModel
from graspkit.statics.forces import ForceResult, contact_forces, internal_forces
from graspkit.statics.grasp import Grasp, frames_from_normals
from graspkit.tolerances import LEAST_SQUARES_RTOL, RANK_RTOL
from graspkit.validation import check_finite_array, check_transform


def _single_transform(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """One 4×4 pose through :func:`check_transform`, refusing batches."""
    pose = check_transform(value, name)
    if pose.shape != (4, 4):
        raise InputError(f"{name} must be a single 4x4 transform, got shape {pose.shape}")
    return pose


@dataclass(frozen=True, repr=False)
class HoldResult:
    """Contact forces resisting an external wrench and the joint torques that apply them.

    Attributes
    ----------
    forces : ForceResult
        The full force result, with its certificate when infeasible.
    torques : ndarray, shape (n_joints,), or None
        ``τ = J_hᵀ x`` (docs/conventions.md §11); None where no forces exist.

    """

    forces: ForceResult
    torques: NDArray[np.float64] | None

    @property
    def feasible(self) -> bool:
        """Whether the grasp can resist the wrench within the friction cones."""
        return bool(self.forces.feasible)

    def __repr__(self) -> str:
        if not self.feasible:
            return f"HoldResult({self.forces.status.value}: no forces resist the wrench)"
        normal = np.max(self.forces.normal_forces)
        torque = np.max(np.abs(self.torques)) if self.torques.size else 0.0
        return (
            f"HoldResult(feasible, largest normal force {normal:.4g} N, "
            f"largest joint torque {torque:.4g} N m)"
        )


class HandGrasp:
    """A hand at joint angles ``theta`` touching an object at ``object_pose``.

    Parameters
    ----------
    hand : Hand
    theta : array_like, shape (n_joints,)
        All joints, finger after finger.
    contacts : sequence of (4, 4) arrays
        Per finger, the contact frame in fingertip coordinates ``g_{f_i c_i}`` (z into the
        object).
    object_pose : array_like, shape (4, 4)
        The object frame in the world.
    models : ContactModel or sequence of ContactModel

    """

    def __init__(
        self,
        hand: Hand,
        theta: ArrayLike,
        contacts: Sequence[ArrayLike],
        object_pose: ArrayLike,
        models: ContactModel | Sequence[ContactModel],
    ) -> None:
        self.hand = hand
        self.scene, self.palm_pose = None, None  # set by from_scene
        self.theta = hand.check_theta(theta)
        if self.theta.shape != (hand.num_joints,):
            raise InputError(f"theta must have shape ({hand.num_joints},), got {self.theta.shape}")
        if len(contacts) != len(hand.fingers):
            raise InputError(f"contacts must hold one frame per finger ({len(hand.fingers)})")
        self.contacts = [_single_transform(c, f"contacts[{i}]") for i, c in enumerate(contacts)]
        pose = _single_transform(object_pose, "object_pose")
        self.object_pose = pose
        tips = hand.fingertip_poses(self.theta)
        self.contact_poses = np.stack(
            [tip @ c for tip, c in zip(tips, self.contacts, strict=True)]
        )
        self.links = [(i, f.num_joints) for i, f in enumerate(hand.fingers)]
        in_object = inverse_transform(pose) @ self.contact_poses
        self.grasp = Grasp(in_object[:, :3, 3], in_object[:, :3, :3], models)

    @classmethod
    def from_scene(
        cls,
        scene,
        theta: ArrayLike,
        palm_pose: ArrayLike,
        models: ContactModel | Sequence[ContactModel],
    ) -> HandGrasp:
        """The grasp a hand makes on an object in a :class:`graspkit.scene.Scene`.

        Its contacts are those the scene detects touching (``scene.touching``), on any link;
        each contact's row of ``J_h`` uses the chain up to its link (:meth:`Hand.link_jacobians`:
        the joints beyond it do not move it; a palm contact has a zero row). The object frame
        is the object's, placed in the world as the scene places it.

        Parameters
        ----------
        scene : Scene
            The hand and the object.
        theta : array_like, shape (N,)
            The hand's joint values.
        palm_pose : array_like, shape (4, 4)
            The palm in the object frame.
        models : ContactModel or sequence of ContactModel
            One for every contact, or one per contact.

        Returns
        -------
        HandGrasp
            ``contacts`` holds each contact frame relative to its link's finger tip frame;
            ``scene_contacts`` the scene's :class:`~graspkit.scene.Contact` records;
            ``scene`` and ``palm_pose`` where it came from (None for other hand grasps).

        Raises
        ------
        InputError
            If no link touches the object, or the arguments are invalid.

        """
        found = scene.touching(theta, palm_pose)
        if not found:
            raise InputError("theta, palm_pose: no link of the hand touches the object")
        hand = scene.hand
        object_pose = scene.object_pose(palm_pose)
        self = cls.__new__(cls)  # the contacts are not one per fingertip: fill the fields here
        self.hand = hand
        self.theta = hand.check_theta(theta)
        self.object_pose = object_pose
        frames = frames_from_normals(np.array([c.normal for c in found]))
        local = np.tile(np.eye(4), (len(found), 1, 1))
        local[:, :3, :3] = frames
        local[:, :3, 3] = [c.position for c in found]
        self.contact_poses = object_pose @ local
        self.links = [(c.finger, c.depth) for c in found]
        self.scene_contacts = list(found)
        self.scene, self.palm_pose = scene, check_transform(palm_pose, "palm_pose")
        tips = hand.fingertip_poses(self.theta)
        self.contacts = [
            inverse_transform(tips[c.finger] if c.finger is not None else hand.base) @ pose
            for c, pose in zip(found, self.contact_poses, strict=True)
        ]
        self.grasp = Grasp(local[:, :3, 3], local[:, :3, :3], models)
        return self

    @classmethod
    def at_fingertips(
        cls, hand: Hand, theta: ArrayLike, models: ContactModel | Sequence[ContactModel]
    ) -> HandGrasp:
        """Contacts at the fingertips, normals towards their centroid, the object frame there.

        A quick way to ask "what can this hand do at this posture?"; each contact frame is
        :func:`frames_from_normals` of the direction from the fingertip to the centroid (for a
        one-finger hand, of its tip frame's z axis).

        Parameters
        ----------
        hand : Hand
            The hand.
        theta : array_like, shape (n_joints,)
            All joint angles.
        models : ContactModel or sequence of ContactModel
            The contacts' models.

        Returns
        -------
        HandGrasp
            The object frame at the centroid, axes along the world's.

        Raises
        ------
        InputError
            If a fingertip lies at the centroid (no contact normal), or ``theta`` is invalid or
            outside the joint limits (:meth:`Hand.check_joint_limits`).

        """
        theta = hand.check_joint_limits(theta)  # the rule the CLI's --theta follows
        tips = hand.fingertip_poses(theta)
        centre = tips[:, :3, 3].mean(axis=0)
        contacts = []
        for tip in tips:
            # One finger has no centroid to push towards: its tip frame's z axis is the normal.
            inward = centre - tip[:3, 3] if len(tips) > 1 else tip[:3, 2]
            length = np.linalg.norm(inward)
            if length == 0.0:
                raise InputError("theta: fingertips at their centroid leave no contact normal")
            frame = np.eye(4)
            frame[:3, :3] = tip[:3, :3].T @ frames_from_normals((inward / length)[None])[0]
            contacts.append(frame)
        pose = np.eye(4)
        pose[:3, 3] = centre
        return cls(hand, theta, contacts, pose, models)

    def __repr__(self) -> str:
        kinds = Counter(m.describe() for m in self.grasp.models)
        models = ", ".join(f"{count} x {kind}" for kind, count in kinds.items())
        where = ", ".join(f"{v:.4g}" for v in self.object_pose[:3, 3])
        return (
            f"HandGrasp({len(self.hand.fingers)} fingers, {self.hand.num_joints} joints, "
            f"{models}, object at ({where}))"
        )

    def __str__(self) -> str:
        rows, cols = self.J_h.shape
        return (
            f"{self!r}: J_h {rows} x {cols} of rank {self.jacobian_rank}, "
            f"{'manipulable' if self.is_manipulable() else 'not manipulable'}"
        )

    @property
    def jacobian_rank(self) -> int:
        """Numerical rank of ``J_h``, counted as :meth:`is_manipulable` counts it.

        Singular values above ``RANK_RTOL · σ_max`` (:func:`graspkit._linalg.numerical_rank`).
        """
        return int(numerical_rank(self.J_h, RANK_RTOL))

    @property
    def internal_motion_count(self) -> int:
        """Dimension of ``ker J_h``: independent finger motions that leave the contacts still."""
        return self.hand.num_joints - self.jacobian_rank

    @property
    def J_h(self) -> NDArray[np.float64]:
        """The hand Jacobian ``(Σ m_i, n_joints)`` (module docstring)."""
        rows = []
        jacobians = self.hand.link_jacobians(self.theta, self.links)  # couplings included
        for model, pose, jacobian in zip(
            self.grasp.models, self.contact_poses, jacobians, strict=True
        ):
            body = adjoint(inverse_transform(pose)) @ jacobian  # Ad⁻¹_{g_{s c}} J^s
            rows.append(body[list(model.columns(False)), :])
        return np.vstack(rows)

    def is_manipulable(self, tol: float = RANK_RTOL) -> bool:
        """Whether ``range(Gᵀ) ⊆ range(J_h)``: ``rank [J_h, Gᵀ] = rank J_h``.

        Parameters
        ----------
        tol : float
            Relative rank tolerance (:func:`graspkit._linalg.numerical_rank`).

        Returns
        -------
        bool
            True where the hand can move the object in every direction (docs/conventions.md
            §11).

        """
        jacobian = self.J_h
        both = np.hstack([jacobian, self.grasp.G.T])
        return int(numerical_rank(both, tol)) == int(numerical_rank(jacobian, tol))

    def finger_velocities(self, object_twist: ArrayLike) -> NDArray[np.float64]:
        """Least-norm ``θ̇`` with ``J_h θ̇ = Gᵀ V`` for the object body twist ``V``.

        Parameters
        ----------
        object_twist : array_like, shape (6,)
            The object's body twist ``(v, ω)``.

        Returns
        -------
        ndarray, shape (n_joints,)
            Joint velocities that move the object so, keeping the contacts.

        Raises
        ------
        InputError
            If the twist cannot be achieved (``Gᵀ V`` outside ``range(J_h)``).

        """
        twist = check_finite_array(object_twist, "object_twist", 1)
        if twist.shape != (6,):
            raise InputError(f"object_twist must have 6 components (v, ω), got {twist.shape}")
        target = self.grasp.G.T @ twist
        jacobian = self.J_h
        rates, *_ = np.linalg.lstsq(jacobian, target, rcond=None)
        residual = np.linalg.norm(jacobian @ rates - target)
        if residual > LEAST_SQUARES_RTOL * max(1.0, np.linalg.norm(target)):
            raise InputError(
                f"object_twist: the hand cannot move the object this way (residual {residual:.3g})"
            )
        return rates

    def joint_torques(self, forces: ArrayLike) -> NDArray[np.float64]:
        """The joint torques ``τ = J_hᵀ x`` that apply contact forces ``x``.

        Parameters
        ----------
        forces : array_like, shape (Σ m_i,)
            Contact forces in the contact frames (docs/conventions.md §4).

        Returns
        -------
        ndarray, shape (n_joints,)
            The torques (N m, or N for prismatic joints).

        Raises
        ------
        InputError
            If ``forces`` has the wrong length or is not finite.

        """
        values = check_finite_array(forces, "forces", 1)
        jacobian = self.J_h
        if values.shape != (jacobian.shape[0],):
            raise InputError(
                f"forces must have {jacobian.shape[0]} components, got {values.shape}"
            )
        return jacobian.T @ values

    def hold(
        self, external_wrench: ArrayLike, objective: str | None = "min_max_normal", **kwargs
    ) -> HoldResult:
        """Contact forces in the cones resisting ``external_wrench``, and the joint torques.

        Solves ``G x = −w_e`` (:func:`contact_forces`, keyword arguments passed on); infeasible
        problems return ``torques=None`` and the force result's certificate.

        Parameters
        ----------
        external_wrench : array_like, shape (6,)
            The wrench on the object to resist, in object coordinates.
        objective : str or None
            The force objective of :func:`contact_forces`.
        **kwargs
            Passed to :func:`contact_forces`.

        Returns
        -------
        HoldResult
            The forces and, when feasible, the joint torques.

        """
        wrench = check_finite_array(external_wrench, "external_wrench", 1)
        result = contact_forces(self.grasp, -wrench, objective=objective, **kwargs)
        torques = self.joint_torques(result.forces) if result.feasible else None
        return HoldResult(result, torques)

    def internal_forces(self) -> NDArray[np.float64]:
        """An orthonormal basis of ``ker G`` (internal forces; those in FC squeeze safely).

        Returns
        -------
        ndarray, shape (Σ m_i, d)
            Orthonormal columns.

        """
        return internal_forces(self.grasp)

    def internal_motions(self) -> NDArray[np.float64]:
        """An orthonormal basis of ``ker J_h``: finger motions that leave the contacts still.

        Returns
        -------
        ndarray, shape (n_joints, :attr:`internal_motion_count`)
            Orthonormal columns.

        """
        return null_space(self.J_h, rcond=RANK_RTOL)

    def object_map(self) -> NDArray[np.float64]:
        """``H_O = (G Gᵀ)⁻¹ G J_h``: joint velocities to the object twist (6, n_joints).

        Computed as ``(Gᵀ)⁺ J_h``, which is the same where G has full row rank and stays
        defined (with a zero singular value) where it does not.

        Returns
        -------
        ndarray, shape (6, n_joints)
            ``H_O`` (docs/conventions.md §11).

        """
        return np.linalg.pinv(self.grasp.G.T, rcond=RANK_RTOL) @ self.J_h
