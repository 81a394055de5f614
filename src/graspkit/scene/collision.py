"""Contacts between a hand's links and the object, from MuJoCo's collision detection.

A contact's point and normal are the object's: MuJoCo's point on the object side, projected
onto the true surface (:meth:`GraspObject.closest`, which matters only for decomposed meshes),
with the inward normal there; its signed distance is MuJoCo's (negative: penetration).
Contacts of one link closer than :data:`MERGE_DISTANCE` are merged (the deepest kept).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.geometry.objects import GraspObject
from graspkit.geometry.spatial import inverse_transform
from graspkit.kinematics.hand.hand import Hand
from graspkit.scene._model import (
    CONTACT_MARGIN,
    OBJECT_BODY,
    QposLayout,
    link_table,
    object_pose,
    tip_frames,
)

__all__ = ["MERGE_DISTANCE", "TOUCH_DISTANCE", "Collider", "Contact"]

TOUCH_DISTANCE = 2e-4
"""A link touches the object when their signed distance is at most this (m)."""

MERGE_DISTANCE = 5e-3
"""Contacts of one link closer than this (m) are one contact (the deepest is kept)."""


@dataclass(frozen=True)
class Contact:
    """A contact between a hand link and the object, in the object frame.

    Attributes
    ----------
    position : ndarray, shape (3,)
        The contact point on the object's surface.
    normal : ndarray, shape (3,)
        The object's inward unit normal there.
    distance : float
        Signed distance between the link and the object (m); negative is penetration.
    body : str
        The link (MuJoCo body name).
    finger : int or None
        The finger the link belongs to (None: the palm, which θ does not move).
    depth : int
        How many of the finger's joints (palm to tip) move the link.

    """

    position: NDArray[np.float64]
    normal: NDArray[np.float64]
    distance: float
    body: str
    finger: int | None
    depth: int = 0


class Collider:
    """The contact queries of a compiled scene: the hand's links against the object.

    Parameters
    ----------
    hand : Hand
    obj : GraspObject
    model : mujoco.MjModel
        Compiled from :func:`~graspkit.scene.build_spec` of ``hand`` and ``obj``.

    Attributes
    ----------
    data : mujoco.MjData
        The state every query places the hand and the object in.
    object_geoms, collision_geoms : set of int
        The object's geoms, and the hand's geoms that collide with it.
    links : dict of int to (int or None, int)
        Per hand body, its finger and depth (:func:`~graspkit.scene._model.link_table`).

    """

    def __init__(self, hand: Hand, obj: GraspObject, model: Any) -> None:
        import mujoco

        self._mj = mujoco
        self.hand, self.object, self.model = hand, obj, model
        self.data = mujoco.MjData(model)
        body = int(model.body(OBJECT_BODY).id)
        bodies = model.geom_bodyid
        self.object_geoms = {g for g in range(model.ngeom) if bodies[g] == body}
        self.collision_geoms = {
            g
            for g in range(model.ngeom)
            if model.geom_contype[g] == 1 and g not in self.object_geoms
        }
        self.links = link_table(model, hand)
        self._tips = tip_frames(model, hand)
        self._layout = QposLayout(model, hand)
        self._is_object = np.isin(np.arange(model.ngeom), list(self.object_geoms))
        self._is_colliding = np.isin(np.arange(model.ngeom), list(self.collision_geoms))

    def place(self, theta: ArrayLike, palm_pose: ArrayLike) -> NDArray[np.float64]:
        """Set the joints and the object's pose; run kinematics and collision. Returns g_wo.

        Parameters
        ----------
        theta : array_like, shape (N,)
            Within the joint limits.
        palm_pose : array_like, shape (4, 4)
            The palm in the object frame.

        Returns
        -------
        ndarray, shape (4, 4)
            The object in the model's world.

        """
        pose = object_pose(self.hand, palm_pose)
        self.place_object(theta, pose)
        return pose

    def place_object(self, theta: ArrayLike, pose: NDArray[np.float64]) -> None:
        """Set the joints and the object at ``pose`` (``g_wo``); run kinematics and collision.

        Parameters
        ----------
        theta : array_like, shape (N,)
            Within the joint limits.
        pose : ndarray, shape (4, 4)
            The object in the model's world.

        """
        self._layout.write(self.data.qpos, pose, self.hand.check_joint_limits(theta))
        self._mj.mj_fwdPosition(self.model, self.data)

    def raw(self, margin: float = CONTACT_MARGIN) -> Iterator[tuple[Any, int, float]]:
        """MuJoCo's hand-object contacts within ``margin``: (contact, hand geom, sign).

        The sign turns MuJoCo's contact normal into the one from the hand into the object. A
        model compiled with a larger geom margin (the search's refinement) reports farther
        pairs too.
        """
        for index, hand_geom, sign in zip(*self.pairs(margin), strict=True):
            yield self.data.contact[int(index)], int(hand_geom), float(sign)

    def pairs(
        self, margin: float = CONTACT_MARGIN
    ) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.float64]]:
        """:meth:`raw` as arrays: indices into ``data.contact``, hand geoms and signs.

        Parameters
        ----------
        margin : float
            Farthest distance (m) of a reported pair.

        Returns
        -------
        index, hand_geom : ndarray of int, shape (k,)
        sign : ndarray, shape (k,)
            ±1: the contact normal times it points from the hand into the object.

        """
        contact = self.data.contact
        geoms = np.asarray(contact.geom, dtype=np.intp).reshape(-1, 2)
        first_is_object = self._is_object[geoms[:, 0]]
        hand_geom = np.where(first_is_object, geoms[:, 1], geoms[:, 0])
        keep = (
            (first_is_object | self._is_object[geoms[:, 1]])
            & self._is_colliding[hand_geom]
            & (np.asarray(contact.dist) <= margin)
        )
        index = np.flatnonzero(keep)
        return index, hand_geom[index], np.where(first_is_object[index], -1.0, 1.0)

    def link(self, geom: int) -> tuple[int | None, int]:
        """The finger and depth of the link that carries a hand geom."""
        return self.links.get(int(self.model.geom_bodyid[geom]), (None, 0))

    def contacts(self, theta: ArrayLike, palm_pose: ArrayLike) -> list[Contact]:
        """The contacts at a posture and palm pose (:meth:`graspkit.scene.Scene.contacts`)."""
        to_object = inverse_transform(self.place(theta, palm_pose))
        found: dict[int, list[tuple[float, NDArray, NDArray]]] = {}
        for contact, hand_geom, sign in self.raw():
            normal = sign * np.asarray(contact.frame[:3])  # from the hand into the object
            point = np.asarray(contact.pos) + 0.5 * float(contact.dist) * normal
            body = int(self.model.geom_bodyid[hand_geom])
            if self.links.get(body, (None, 0))[1] < 0:
                continue  # a linkage's link on no finger's chain: no J_h row (docs §12)
            local = to_object[:3, :3] @ point + to_object[:3, 3]
            found.setdefault(body, []).append((float(contact.dist), local, normal))
        kept_items: list[tuple[int, float, NDArray]] = []
        for body, items in sorted(found.items()):
            items.sort(key=lambda item: item[0])
            kept: list[tuple[float, NDArray, NDArray]] = []
            for item in items:
                if all(np.linalg.norm(item[1] - k[1]) >= MERGE_DISTANCE for k in kept):
                    kept.append(item)
            kept_items += [(body, distance, point) for distance, point, _ in kept]
        if not kept_items:
            return []
        surface, inward = self.object.closest(np.array([point for _, _, point in kept_items]))
        out = []
        for (body, distance, _), position, normal in zip(kept_items, surface, inward, strict=True):
            finger, depth = self.links.get(body, (None, 0))
            name = self.model.body(body).name
            out.append(Contact(position, normal, distance, name, finger, depth))
        return out

    def finger_distances(self, theta: ArrayLike, palm_pose: ArrayLike) -> dict[int | None, float]:
        """The least signed distance of each finger's links (:meth:`Scene.finger_distances`)."""
        self.place(theta, palm_pose)
        out: dict[int | None, float] = {}
        for contact, hand_geom, _ in self.raw():
            finger = self.link(hand_geom)[0]
            out[finger] = min(out.get(finger, np.inf), float(contact.dist))
        return out

    def touched_depths(self, theta: ArrayLike, palm_pose: ArrayLike) -> dict[int, int]:
        """Per finger, the depth of its deepest link within :data:`TOUCH_DISTANCE`."""
        self.place(theta, palm_pose)
        out: dict[int, int] = {}
        for contact, hand_geom, _ in self.raw():
            if contact.dist <= TOUCH_DISTANCE:
                finger, depth = self.link(hand_geom)
                if finger is not None:
                    out[finger] = max(out.get(finger, 0), depth)
        return out

    def tip_position(self, finger: int) -> NDArray[np.float64]:
        """Where ``finger``'s tip is (world), as the last query placed the hand."""
        kind, identifier = self._tips[finger]
        return self.data.site_xpos[identifier] if kind == "site" else self.data.xpos[identifier]
