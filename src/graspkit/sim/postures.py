"""The postures a replay stages through, derived from a hand grasp (docs/conventions.md §13).

:func:`pregrasp_posture` opens a scene's hand grasp by backing each contact off along its
normal; :func:`clip_to_limits` keeps a posture (BODex's squeeze ``2·grasp − pregrasp``) within
the joint limits. Both :mod:`graspkit.sim.replay` and the benchmark's files
(:meth:`BenchmarkGrasp.from_hand_grasp`) stage a hand grasp with them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit.geometry.spatial import point_jacobian
from graspkit.kinematics.hand.hand import Hand
from graspkit.kinematics.handgrasp import HandGrasp
from graspkit.tolerances import OPENING_SPEED_ATOL

__all__ = ["clip_to_limits", "pregrasp_posture"]

PREGRASP_RCOND = 1e-3
"""Relative cut-off of the pseudo-inverse that opens the hand (nearly dependent contact rows
would otherwise swing joints far for a centimetre of opening)."""

PREGRASP_DEPTH = 1e-4
"""Deepest penetration (m) of any link allowed at the pre-grasp."""

PREGRASP_HALVINGS = 8
"""Halvings of the opening step while a link penetrates; then the pre-grasp is the grasp."""


def clip_to_limits(hand: Hand, theta: NDArray) -> NDArray[np.float64]:
    """``theta`` clipped into the hand's joint limits."""
    return np.clip(theta, hand.joint_limits[:, 0], hand.joint_limits[:, 1])


def pregrasp_posture(
    grasp: HandGrasp,
    object_pose: NDArray,
    distance: float,
    movable: NDArray[np.bool_] | None = None,
) -> NDArray[np.float64]:
    """The posture whose contacts are ``distance`` back along their normals.

    The least-norm joint motion whose contact points' normal speeds are all ``−1`` (from the
    contacts' link Jacobians), scaled so the fastest moves ``distance``, and clipped to the
    joint limits; halved while any link penetrates the object (at most
    :data:`PREGRASP_HALVINGS` times, then the grasp's own posture). ``movable`` (a mask over
    the joints) keeps the others still: a search opens its fingers by their flexing joints,
    not sideways.

    Row ``i`` is ``n_iᵀ (J_v − [p_i]× J_ω)``: the normal speed of contact ``i``'s material
    point for its link's world spatial Jacobian (docs/conventions.md §12).
    """
    points = np.array([c.position for c in grasp.scene_contacts])
    normals = np.array([c.normal for c in grasp.scene_contacts])
    points = points @ object_pose[:3, :3].T + object_pose[:3, 3]
    normals = normals @ object_pose[:3, :3].T
    jacobians = grasp.hand.link_jacobians(grasp.theta, grasp.links)
    if movable is not None:
        jacobians = jacobians * np.asarray(movable, dtype=float)
    rows = np.einsum("ki,kin->kn", normals, point_jacobian(jacobians, points))
    if not np.any(np.abs(rows) > 0):
        return grasp.theta.copy()  # palm contacts only: nothing to open
    step = np.linalg.pinv(rows, rcond=PREGRASP_RCOND) @ np.full(len(rows), -1.0)
    speeds = rows @ step
    moving = speeds < -OPENING_SPEED_ATOL
    scale = distance / float(np.max(-speeds[moving])) if moving.any() else 0.0
    scene = grasp.scene
    for _ in range(PREGRASP_HALVINGS):  # a link the linear step swings into the object
        opened = clip_to_limits(grasp.hand, grasp.theta + scale * step)
        deepest = min(scene.finger_distances(opened, grasp.palm_pose).values(), default=np.inf)
        if deepest >= -PREGRASP_DEPTH:
            return opened
        scale /= 2.0
    return grasp.theta.copy()
