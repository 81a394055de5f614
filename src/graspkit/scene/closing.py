r"""Closing a hand on the object, GraspIt!-style (its auto-grasp).

Every finger whose last link does not touch yet moves the joints beyond its deepest touching
link (those before it are held, so a finger wraps around the object) along a closing
direction — given, or by default ``J⁺ (c − p)``, the least-norm motion of those joints that
carries its fingertip toward the object's centre — in steps of at most :data:`CLOSE_STEP`
radians, clipped to the joint limits; a step that would penetrate more than
``max_penetration`` is halved until it does not.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit import defaults
from graspkit.errors import InputError
from graspkit.geometry.spatial import point_jacobian
from graspkit.kinematics.hand.hand import Hand
from graspkit.scene._model import object_pose
from graspkit.scene.collision import TOUCH_DISTANCE, Collider, Contact
from graspkit.tolerances import CLOSING_PROGRESS_ATOL
from graspkit.validation import check_transform

__all__ = ["CLOSE_STEP", "CLOSE_STEPS", "HALVINGS", "CloseResult", "close"]

CLOSE_STEP = 0.05
"""Largest joint motion (rad, or m for a slide joint) of one closing step (halved near the
object, so it bounds the speed of closing, not its precision)."""

CLOSE_STEPS = 400
"""Closing steps at most."""

HALVINGS = 12
"""Times a closing step that penetrates too deep is halved before the finger stops."""


@dataclass(frozen=True)
class CloseResult:
    """The posture the hand closed to, its contacts, and why each finger stopped.

    Attributes
    ----------
    theta : ndarray, shape (N,)
    contacts : list of Contact
    reasons : list of str
        Per finger: ``"contact"``, ``"joint limit"`` or ``"no progress"``.

    """

    theta: NDArray[np.float64]
    contacts: list[Contact]
    reasons: list[str]

    @property
    def penetration(self) -> float:
        """The deepest penetration (m, ≥ 0) among the contacts."""
        return max([0.0] + [-c.distance for c in self.contacts])


@dataclass
class _Finger:
    """One finger while the hand closes.

    Attributes
    ----------
    index : int
        The finger's index in ``hand.fingers``.
    columns : list of ndarray of int
        Per depth ``d`` (0 to the chain's length), the independent joints that its first ``d``
        joints move.
    held : int
        The depth of its deepest link that has touched: the joints up to it are held still.
    reason : str or None
        Why it stopped (:class:`CloseResult`); None while it moves.

    """

    index: int
    columns: list[NDArray[np.intp]] = field(repr=False)
    held: int = 0
    reason: str | None = None

    @property
    def free(self) -> NDArray[np.intp]:
        """The joints it moves: those of the whole chain that the held links do not hold."""
        return np.setdiff1d(self.columns[-1], self.columns[self.held])

    @property
    def tip_touches(self) -> bool:
        """Whether its last link has touched."""
        return self.held >= len(self.columns) - 1


def close(
    collider: Collider,
    theta0: ArrayLike,
    palm_pose: ArrayLike,
    direction: ArrayLike | None = None,
    max_penetration: float = defaults.MAX_PENETRATION,
) -> CloseResult:
    """Close the hand on the object (module docstring; :meth:`graspkit.scene.Scene.close`).

    Parameters
    ----------
    collider : Collider
        The scene's contact queries.
    theta0 : array_like, shape (N,)
        The opening posture, within the joint limits.
    palm_pose : array_like, shape (4, 4)
        The palm in the object frame (held still).
    direction : array_like, shape (N,), optional
        Joint velocities of closing; by default the least-norm motion toward the centre.
    max_penetration : float
        Deepest penetration (m) a closing step may reach.

    Returns
    -------
    CloseResult

    Raises
    ------
    InputError
        For invalid postures, poses, directions or a negative ``max_penetration``.

    """
    hand = collider.hand
    theta = hand.check_joint_limits(theta0, "theta0").copy()
    pose = check_transform(palm_pose, "palm_pose")
    if max_penetration < 0:
        raise InputError(f"max_penetration must be >= 0, got {max_penetration!r}")
    given = None
    if direction is not None:
        given = np.asarray(direction, dtype=float)
        if given.shape != theta.shape or not np.all(np.isfinite(given)):
            raise InputError(f"direction must be {theta.shape} finite joint velocities")
    fingers = [_Finger(index, columns) for index, columns in enumerate(_depth_columns(hand))]
    centre = (object_pose(hand, pose) @ np.r_[collider.object.center_of_mass, 1.0])[:3]
    closer = _Closer(collider, pose, max_penetration, centre)
    for _ in range(CLOSE_STEPS):
        touched = collider.touched_depths(theta, pose)
        for finger in fingers:
            finger.held = max(finger.held, touched.get(finger.index, 0))
            if finger.reason is None and finger.tip_touches:
                finger.reason = "contact"
        moving = [finger for finger in fingers if finger.reason is None]
        if not moving:
            break
        tips, jacobians = hand.kinematics(theta)
        for finger in moving:
            tip = tips[finger.index][:3, 3]
            step = _closing_step(theta, tip, jacobians[finger.index], finger.free, given, centre)
            if step is None:
                finger.reason = "contact" if finger.held else "no progress"
                continue
            finger.reason = closer.advance(theta, finger.index, step, tip)
    reasons = [finger.reason or "no progress" for finger in fingers]
    return CloseResult(theta, collider.contacts(theta, pose), reasons)


def _depth_columns(hand: Hand) -> list[list[NDArray[np.intp]]]:
    """Per finger and depth d, the independent joints that its first d joints move."""
    theta = hand.neutral_theta()
    out = []
    for finger, chain in enumerate(hand.finger_joints):
        links = [(finger, depth) for depth in range(len(chain) + 1)]
        jacobians = hand.link_jacobians(theta, links)
        out.append([np.flatnonzero(np.any(np.abs(j) > 0, axis=0)) for j in jacobians])
    return out


class _Closer:
    """Moves one finger a step at a time, for one palm pose."""

    def __init__(
        self,
        collider: Collider,
        pose: NDArray[np.float64],
        max_penetration: float,
        centre: NDArray[np.float64],
    ) -> None:
        self.collider, self.pose, self.centre = collider, pose, centre
        self.max_penetration = max_penetration
        limits = collider.hand.joint_limits
        self.lower, self.upper = limits[:, 0], limits[:, 1]

    def advance(
        self, theta: NDArray[np.float64], finger: int, step: NDArray, tip: NDArray
    ) -> str | None:
        """Move ``finger`` by ``step`` (halved while too deep); its stop reason or None.

        A step that the limits clip to nothing, or after which the fingertip (at ``tip``
        before it) comes no closer to the object's centre (by
        :data:`~graspkit.tolerances.CLOSING_PROGRESS_ATOL`), ends the finger: ``"joint
        limit"`` where one of the joints it moves sits at a limit, ``"no progress"``
        otherwise. ``theta`` is updated in place.
        """
        lower, upper = self.lower, self.upper
        before = float(np.linalg.norm(tip - self.centre))
        for _ in range(HALVINGS):
            trial = np.clip(theta + step, lower, upper)
            moved = np.abs(trial - theta) >= CLOSING_PROGRESS_ATOL
            if not moved.any():
                return "joint limit"
            deepest = self.collider.finger_distances(trial, self.pose).get(finger, np.inf)
            if deepest >= -self.max_penetration:
                theta[:] = trial
                if deepest <= TOUCH_DISTANCE:
                    return None  # a link touches: the closing loop holds the joints behind it
                gap = float(np.linalg.norm(self.collider.tip_position(finger) - self.centre))
                if gap > before - CLOSING_PROGRESS_ATOL:
                    moving = step != 0
                    stuck = (theta[moving] <= lower[moving]) | (theta[moving] >= upper[moving])
                    return "joint limit" if stuck.any() else "no progress"
                return None
            step = step / 2.0
        return "contact"


def _closing_step(
    theta: NDArray[np.float64],
    tip: NDArray[np.float64],
    jacobian: NDArray[np.float64],
    columns: NDArray[np.intp],
    given: NDArray[np.float64] | None,
    centre: NDArray[np.float64],
) -> NDArray[np.float64] | None:
    """One finger's closing motion, scaled to :data:`CLOSE_STEP` (None when it is zero).

    By default the least-norm joint motion moving the tip point toward ``centre``: the tip's
    velocity is ``v = v_s + ω × p`` from its world spatial Jacobian (docs/conventions.md §12).
    """
    step = np.zeros_like(theta)
    if given is not None:
        step[columns] = given[columns]
    else:
        linear = point_jacobian(jacobian, tip)
        step[columns] = np.linalg.pinv(linear[:, columns]) @ (centre - tip)
    size = np.max(np.abs(step))
    if not size > 0:
        return None
    return step * (CLOSE_STEP / size)
