"""The :class:`Scene`: a hand and an object in one compiled MuJoCo model."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit import defaults
from graspkit.geometry.objects import GraspObject
from graspkit.kinematics.hand.hand import Hand
from graspkit.scene import closing
from graspkit.scene._hand_file import SelfCollider
from graspkit.scene._model import build_spec, compile_spec, object_pose
from graspkit.scene.collision import TOUCH_DISTANCE, Collider, Contact
from graspkit.validation import check_transform

__all__ = ["Scene"]


class Scene:
    """A hand and an object in one MuJoCo model (:mod:`graspkit.scene`).

    Parameters
    ----------
    hand : Hand
        Loaded from a file (:func:`graspkit.hand.load` or a shipped model), so that
        ``hand.source`` names it.
    obj : GraspObject
        A primitive or a mesh from :mod:`graspkit.objects`, in its own frame.

    Attributes
    ----------
    hand : Hand
    object : GraspObject
    model : mujoco.MjModel
        The compiled scene (:func:`~graspkit.scene.build_spec`).
    data : mujoco.MjData
        Its state, as the last query left it.

    Raises
    ------
    InputError
        If the hand has no source file, the object is of an unknown kind, or the model does
        not compile.

    """

    def __init__(self, hand: Hand, obj: GraspObject) -> None:
        self.hand, self.object = hand, obj
        self._collider = Collider(hand, obj, compile_spec(build_spec(hand, obj), hand))
        self.model, self.data = self._collider.model, self._collider.data
        self._self_collider: SelfCollider | None = None

    def __repr__(self) -> str:
        collider = self._collider
        return (
            f"Scene({self.hand!r}, {self.object!r}, {len(collider.object_geoms)} object geoms, "
            f"{len(collider.collision_geoms)} hand collision geoms)"
        )

    def object_pose(self, palm_pose: ArrayLike) -> NDArray[np.float64]:
        """Where the object sits in the hand file's world for a palm pose in the object frame.

        ``g_wo = g_wp g_op⁻¹`` with ``g_wp = hand.base`` (docs/conventions.md §12).

        Parameters
        ----------
        palm_pose : array_like, shape (4, 4)
            The palm in the object frame.

        Returns
        -------
        ndarray, shape (4, 4)

        Raises
        ------
        InputError
            If ``palm_pose`` is not one rigid transform.

        """
        return object_pose(self.hand, palm_pose)

    def _place(self, theta: ArrayLike, palm_pose: ArrayLike) -> NDArray[np.float64]:
        """Set the joints and the object's pose in :attr:`data`; run kinematics and collision.

        Returns g_wo.
        """
        return self._collider.place(theta, palm_pose)

    def contacts(self, theta: ArrayLike, palm_pose: ArrayLike) -> list[Contact]:
        """The contacts between the hand's links and the object at a posture and palm pose.

        Parameters
        ----------
        theta : array_like, shape (N,)
            The hand's independent joint values, within their limits.
        palm_pose : array_like, shape (4, 4)
            The palm in the object frame.

        Returns
        -------
        list of Contact
            Within :data:`~graspkit.scene.CONTACT_MARGIN`, merged per link
            (:mod:`graspkit.scene.collision`), sorted by link then distance.

        Raises
        ------
        InputError
            For a posture outside the joint limits or an invalid pose.

        """
        return self._collider.contacts(theta, palm_pose)

    def finger_distances(self, theta: ArrayLike, palm_pose: ArrayLike) -> dict[int | None, float]:
        """The least signed distance (m) of each finger's links (None: the palm) to the object.

        The fast query closing and searching use: MuJoCo's distances only, no projection onto
        the surface; a finger with no link within :data:`~graspkit.scene.CONTACT_MARGIN` is
        absent.

        Parameters
        ----------
        theta, palm_pose
            As for :meth:`contacts`.

        Returns
        -------
        dict of finger index (or None) to distance

        """
        return self._collider.finger_distances(theta, palm_pose)

    def close(
        self,
        theta0: ArrayLike,
        palm_pose: ArrayLike,
        direction: ArrayLike | None = None,
        max_penetration: float = defaults.MAX_PENETRATION,
    ) -> closing.CloseResult:
        """Close the hand on the object, GraspIt!-style (:mod:`graspkit.scene.closing`).

        Parameters
        ----------
        theta0 : array_like, shape (N,)
            The opening posture, within the joint limits.
        palm_pose : array_like, shape (4, 4)
            The palm in the object frame (held still).
        direction : array_like, shape (N,), optional
            Joint velocities of closing (each finger uses its own joints' entries); by default,
            per finger and step, the least-norm joint motion toward the object's centre.
        max_penetration : float
            Deepest penetration (m) a closing step may reach.

        Returns
        -------
        CloseResult
            The posture, its contacts and why each finger stopped.

        Raises
        ------
        InputError
            For invalid postures, poses, directions or a negative ``max_penetration``.

        """
        return closing.close(self._collider, theta0, palm_pose, direction, max_penetration)

    def touching(self, theta: ArrayLike, palm_pose: ArrayLike) -> list[Contact]:
        """The contacts at most :data:`~graspkit.scene.TOUCH_DISTANCE` apart (a grasp's).

        Parameters
        ----------
        theta, palm_pose
            As for :meth:`contacts`.

        Returns
        -------
        list of Contact

        """
        return [c for c in self.contacts(theta, palm_pose) if c.distance <= TOUCH_DISTANCE]

    @property
    def self_collider(self) -> SelfCollider:
        """The hand's own collision model (:class:`~graspkit.scene._hand_file.SelfCollider`).

        Compiled on first use.
        """
        if self._self_collider is None:
            self._self_collider = SelfCollider(self.hand)
        return self._self_collider

    def self_collider_with_margin(self, margin: float) -> SelfCollider:
        """A self-collision model reporting the hand's pairs nearer than ``margin`` (m)."""
        return SelfCollider(self.hand, margin)

    def self_penetration(self, theta: ArrayLike, palm_pose: ArrayLike) -> float:
        """The deepest penetration (m, ≥ 0) of the hand into itself at a posture.

        Finger in finger and finger in palm: every pair of the hand's collision geoms that the
        hand's own file lets collide (its ``contype``/``conaffinity``, MuJoCo's parent–child
        exclusion, its ``<exclude>`` pairs), as the benchmark's world checks them
        (docs/conventions.md §13); the bodies above the palm (an arm) take no part.

        Parameters
        ----------
        theta : array_like, shape (N,)
            The hand's joint values, within their limits.
        palm_pose : array_like, shape (4, 4)
            The palm in the object frame (checked; a hand's penetration of itself does not
            depend on where the palm is).

        Returns
        -------
        float
            0 when no pair penetrates.

        Raises
        ------
        InputError
            For a posture outside the joint limits or an invalid pose.

        """
        check_transform(palm_pose, "palm_pose")
        return self.self_collider.penetration(theta)[0]
