r"""What GraspIt! asks a person for, inferred from a hand's kinematics (docs/conventions.md §12).

A hand search needs three things per hand: the palm's **approach axis**, an **opening**
(pre-grasp) posture, and **where on the links contacts belong**. GraspIt! keeps them per hand,
written by hand; :func:`hand_priors` derives them from the model alone, with one rule each
(palm coordinates throughout; ``θ_mid`` every joint mid-range, ``θ_ref`` every joint at the
value of its range nearest 0, the file's zero):

- **Grasp centre** ``c``: the fingertips' centroid at ``θ_mid`` (half-closed fingers point
  at what they would hold).
- **Approach axis** ``a``: from the palm to ``c`` without the part along the straight
  fingers, ``f`` the fingertips' mean direction at ``θ_ref``: ``a ∝ c − (c·f) f``, the palm's
  normal for a hand whose fingers stand out of the palm's plane and curl over it (a human
  hand, an Allegro hand). Where that leaves less than :data:`PALM_NORMAL_SHARE` of ``|c|``
  (fingers all around the approach, a three-finger gripper), ``a ∝ c``.
- **Closing sign** ``s_j`` of each joint: the sign of the motion of joint ``j`` at ``θ_ref``
  (straight fingers) that brings its finger's tip toward the point ``c + |c| a`` on the
  approach line beyond the centre (``−sign(u·v_j)``, ``v_j`` the tip's velocity per unit of
  joint ``j``, ``u`` the unit vector from that point to the tip); 0 for a joint whose tip
  motion is mostly across that line (its share ``|u·v_j| / |v_j|`` below
  :data:`FLEXION_SHARE`: a spread, an abduction); a finger none of whose joints flexes toward
  that point (straight fingers pointing at it, a two-finger gripper's) is judged toward ``c``.
- **Opening posture**: each flexing joint :data:`OPENING_SHARE` of the way from mid-range to
  its opening limit (the one against its closing sign), every other joint mid-range.
- **Pads**: each finger's tip link (the body its tip frame rides on, not the links rigidly
  joined to it up the chain: a four-bar's rocker), whose collision geometry the search puts on
  the object first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.geometry.spatial import point_jacobian
from graspkit.kinematics.hand.hand import Hand
from graspkit.scene._hand_file import reference_posture

__all__ = [
    "FLEXION_SHARE",
    "OPENING_SHARE",
    "PALM_NORMAL_SHARE",
    "HandPriors",
    "hand_priors",
    "tips_in_palm",
]

PALM_NORMAL_SHARE = 0.3
"""Least share of ``|c|`` the approach keeps across the straight fingers to be the palm's
normal; below it the approach is the direction to the grasp centre."""

FLEXION_SHARE = 0.3
"""Least share of a joint's tip motion along the line to the grasp centre for the joint to
flex (to have a closing sign)."""

OPENING_SHARE = 0.5
"""How far from mid-range toward its opening limit the opening posture puts a flexing joint."""


@dataclass(frozen=True)
class HandPriors:
    """A hand's approach axis, opening posture and pads (module docstring).

    Attributes
    ----------
    approach : ndarray, shape (3,)
        Unit approach axis in palm coordinates.
    opening : ndarray, shape (N,)
        The opening posture.
    centre : ndarray, shape (3,)
        The grasp centre in palm coordinates.
    closing : ndarray, shape (N,)
        Each joint's closing sign (+1, −1, 0 for a joint that does not flex).
    pads : tuple of str
        Per finger, the body its tip frame rides on.

    """

    approach: NDArray[np.float64]
    opening: NDArray[np.float64]
    centre: NDArray[np.float64]
    closing: NDArray[np.float64]
    pads: tuple[str, ...]


def tips_in_palm(hand: Hand, theta: NDArray[np.float64]) -> NDArray[np.float64]:
    """The fingertips' positions at ``theta`` in palm coordinates, ``(k, 3)``.

    Parameters
    ----------
    hand : Hand
    theta : ndarray, shape (N,)

    Returns
    -------
    ndarray, shape (k, 3)

    """
    tips = hand.fingertip_poses(theta)[:, :3, 3]
    return (tips - hand.base[:3, 3]) @ hand.base[:3, :3]


def _closing_signs(hand: Hand, targets: tuple[NDArray, ...]) -> NDArray[np.float64]:
    """Each joint's closing sign at ``θ_ref`` (palm coordinates; module docstring).

    Toward the first target; a finger none of whose joints flexes toward it (its tip points
    straight at it) is judged toward the next.
    """
    straight = reference_posture(hand)
    poses, jacobians = hand.kinematics(straight)
    rotation = hand.base[:3, :3]
    signs = np.zeros(hand.num_joints)
    for finger, tip in enumerate(tips_in_palm(hand, straight)):
        world = poses[finger][:3, 3]
        linear = point_jacobian(jacobians[finger], world)
        velocity = rotation.T @ linear  # tip velocity per joint, palm coordinates
        speed = np.linalg.norm(velocity, axis=0)
        for target in targets:
            away = tip - target
            if not np.linalg.norm(away) > 0:
                continue
            along = away / np.linalg.norm(away) @ velocity
            flexes = (speed > 0) & (np.abs(along) >= FLEXION_SHARE * speed)
            if flexes.any():
                signs[flexes] = -np.sign(along[flexes])
                break
    return signs


def hand_priors(
    hand: Hand, theta0: ArrayLike | None = None, approach: ArrayLike | None = None
) -> HandPriors:
    """Infer a hand's approach axis, opening posture and pads (module docstring).

    Parameters
    ----------
    hand : Hand
    theta0 : array_like, shape (N,), optional
        An opening posture to use instead of the inferred one (within the joint limits).
    approach : array_like, shape (3,), optional
        An approach axis (palm coordinates) to use instead of the inferred one.

    Returns
    -------
    HandPriors

    Raises
    ------
    InputError
        For an opening posture outside the joint limits, an approach that is not a non-zero
        3-vector, or a hand whose fingertips' centroid is at the palm (no approach to infer:
        give ``approach``).

    """
    middle = hand.neutral_theta()
    centre = tips_in_palm(hand, middle).mean(axis=0)
    if approach is None:
        if not np.linalg.norm(centre) > 0:
            raise InputError("hand: the fingertips' centroid is at the palm: give approach")
        straight = tips_in_palm(hand, reference_posture(hand)).mean(axis=0)
        axis = centre.copy()
        if np.linalg.norm(straight) > 0:
            along = straight / np.linalg.norm(straight)
            across = centre - (centre @ along) * along
            if np.linalg.norm(across) >= PALM_NORMAL_SHARE * np.linalg.norm(centre):
                axis = across
        axis = axis / np.linalg.norm(axis)
    else:
        axis = np.asarray(approach, dtype=float)
        if axis.shape != (3,) or not np.all(np.isfinite(axis)) or not np.linalg.norm(axis) > 0:
            raise InputError(f"approach must be a non-zero 3-vector, got {approach!r}")
        axis = axis / np.linalg.norm(axis)
    closing = _closing_signs(hand, (centre + np.linalg.norm(centre) * axis, centre))
    if theta0 is None:
        lower, upper = hand.joint_limits[:, 0], hand.joint_limits[:, 1]
        limit = np.where(closing > 0, lower, upper)
        opening = np.where(closing != 0, middle + OPENING_SHARE * (limit - middle), middle)
    else:
        opening = hand.check_joint_limits(theta0, "theta0").copy()
    pads = tuple(finger.name or "" for finger in hand.fingers)
    return HandPriors(axis, opening, centre, closing, pads)
