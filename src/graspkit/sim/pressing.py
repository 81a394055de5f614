r"""The squeeze posture that presses a hand grasp's contacts with an internal force.

A grasp file stores its squeeze as a posture; the benchmark's position servos then push toward
it from the grasp, and the object feels whatever forces the servos' errors make. BODex's rule,
``2·grasp − pregrasp``, presses every contact a pre-grasp distance further in, whatever the
force that makes; :func:`pressing_posture` instead chooses the posture whose servo errors make
the grasp's **internal force**: the contact forces ``f`` of zero net wrench (``G f = 0``) deepest
inside the friction cones (:func:`graspkit.statics.contact_forces`, ``max_margin``), scaled to a
peak normal force of the protocol's ``grip_force`` (the ``"internal_force"`` squeeze of
docs/conventions.md §13). The servo controls that make ``τ = Σ J_iᵀ f_i`` at the grasp come from
:meth:`HandWorld.squeeze`; the posture is the one whose actuator lengths are those controls,
``θ_s = θ + A⁺ (u − ℓ(θ))`` with ``A = ∂ℓ/∂θ`` (central differences of MuJoCo's actuator
lengths; exact for joint servos, least squares through a tendon's coupling).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.kinematics.handgrasp import HandGrasp
from graspkit.sim.hand_world import HandWorld
from graspkit.sim.postures import clip_to_limits
from graspkit.sim.protocol import DexGraspBench
from graspkit.sim.replay import _pressing_forces
from graspkit.tolerances import ACTUATOR_LENGTH_STEP

__all__ = ["pressing_posture"]


def pressing_posture(
    grasp: HandGrasp, protocol: DexGraspBench | None = None, world: HandWorld | None = None
) -> NDArray[np.float64]:
    """The squeeze posture whose servo errors press with the grasp's internal force.

    Parameters
    ----------
    grasp : HandGrasp
        Made by :meth:`HandGrasp.from_scene`.
    protocol : DexGraspBench, optional
        Its servo gains and ``grip_force`` (default ``DexGraspBench()``).
    world : HandWorld, optional
        The protocol's world of this hand and object (built when not given).

    Returns
    -------
    ndarray, shape (N,)
        Within the joint limits.

    Raises
    ------
    InputError
        For a hand grasp not made from a scene.

    """
    if not isinstance(grasp, HandGrasp) or grasp.scene is None:
        raise InputError("grasp: a HandGrasp made by HandGrasp.from_scene")
    protocol = DexGraspBench() if protocol is None else protocol
    scene = grasp.scene
    if world is None:
        world = HandWorld(grasp.hand, scene.object, protocol)
    object_pose = scene.object_pose(grasp.palm_pose)
    rotation, origin = object_pose[:3, :3], object_pose[:3, 3]
    forces = _pressing_forces(grasp.grasp, np.asarray(grasp.grasp.rotations)[None], protocol)[0]
    contacts = grasp.scene_contacts
    points = np.array([c.position for c in contacts]) @ rotation.T + origin
    theta = np.asarray(grasp.theta, dtype=float)
    controls = world.squeeze(
        world.qpos(theta, object_pose), [c.body for c in contacts], points, forces @ rotation.T
    )

    def lengths(posture: NDArray) -> NDArray[np.float64]:
        world.data.qpos[:] = world.qpos(posture, object_pose)
        world._mj.mj_fwdPosition(world.model, world.data)
        return world.data.actuator_length.copy()

    count = len(theta)
    slopes = np.empty((world.model.nu, count))
    for joint in range(count):
        step = np.zeros(count)
        step[joint] = ACTUATOR_LENGTH_STEP
        slopes[:, joint] = (lengths(theta + step) - lengths(theta - step)) / (
            2.0 * ACTUATOR_LENGTH_STEP
        )
    change = np.linalg.lstsq(slopes, controls - lengths(theta), rcond=None)[0]
    return clip_to_limits(grasp.hand, theta + change)
