r"""Gauss–Newton refinement of a hand grasp: pads on the surface, nothing inside anything.

A hand grasp is the hand's posture ``θ`` and the object's pose relative to the palm. The
refinement moves both to drive three sets of residuals, in metres, to zero
(docs/conventions.md §12):

- **Pad gaps** ``w_pad (d_f − d*)``: per finger, the signed distance ``d_f`` between its last
  link's collision geometry (its pad, :mod:`graspkit.synthesis.hand_priors`) and the object,
  toward the touching depth ``d* =`` :data:`PAD_DEPTH` (a pad a little inside the surface
  counts as touching, :data:`~graspkit.scene.TOUCH_DISTANCE`).
- **Penetrations** ``w_in min(0, d)``: every hand geom against the object (a closed
  linkage's links on no finger's chain, a four-bar's crank, move by their linkage side's
  Jacobian).
- **Self-penetrations** ``w_in min(0, d − g)``: every pair of the hand's geoms that its file
  lets collide (:class:`~graspkit.scene._hand_file.SelfCollider`), kept a gap
  ``g =`` :data:`SELF_GAP` apart.

Distances, nearest points ``a`` (on the hand) and ``b`` (on the other body) and unit normals
``n`` (from ``a`` to ``b``) are MuJoCo's, within :data:`REACH` (a finger farther than that is
pulled by its tip frame toward its nearest surface point, :meth:`GraspObject.closest`). For a
link's world spatial Jacobian ``J = (J_v; J_ω)`` (:meth:`Hand.link_jacobians`) a point ``p`` of
the link moves at ``(J_v − [p]× J_ω) θ̇``; the object turns about its centre of mass ``c`` with
the world twist ``(v, ω)``, so ``b`` moves at ``v + ω × (b − c)``. Hence

.. math::
    \partial d / \partial θ = −n^T (J_v − [a]_× J_ω)_{link(a)},\qquad
    \partial d / \partial (v, ω) = (n^T, ((b − c) × n)^T)

for a hand–object pair, and ``∂d/∂θ = n^T (J(b) − J(a))`` for a pair of the hand's own links.
Each step solves the damped normal equations ``(JᵀJ + λ (diag JᵀJ + I)) δ = −Jᵀ r`` in scaled
variables (the object's shift in units of its largest radius, so that the least-norm step
does not prefer moving the object to closing a finger)
(Levenberg–Marquardt: λ shrinks after a step that lowers ``½|r|²`` and grows, the step
undone, after one that does not), scaled to at most :data:`MAX_JOINT_STEP` rad per joint,
:data:`MAX_SHIFT` m and :data:`MAX_TURN` rad for the object, and clipped to the joint limits.
:meth:`GraspRefiner.refine_many` runs the steps of many grasps in lockstep: one batched pass
for their link Jacobians and one batched solve per step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import LinkageError
from graspkit.geometry.spatial import inverse_transform, point_jacobian, rotation_about
from graspkit.scene import Scene
from graspkit.scene._model import OBJECT_BODY, build_spec, compile_spec, linkage_table
from graspkit.scene._model import object_pose as place_object
from graspkit.scene.collision import Collider
from graspkit.synthesis.hand_priors import HandPriors
from graspkit.tolerances import LM_DAMPING_MIN, REFINE_CONVERGED_ATOL

__all__ = [
    "ITERATIONS",
    "MAX_JOINT_STEP",
    "MAX_SHIFT",
    "MAX_TURN",
    "PAD_DEPTH",
    "REACH",
    "SELF_GAP",
    "GraspRefiner",
    "Refined",
]

REACH = 0.03
"""Distance (m) within which MuJoCo reports a hand geom's distance to the object."""

PAD_DEPTH = -1e-4
"""The pad gap the refinement aims at (m): a tenth of a millimetre inside the surface."""

SELF_GAP = 2e-3
"""Gap (m) the refinement keeps between the hand's own links."""

PAD_WEIGHT = 1.0
"""Weight of the pad gaps."""

INSIDE_WEIGHT = 3.0
"""Weight of the penetrations (object and self)."""


ITERATIONS = 40
"""Gauss–Newton steps at most."""

MAX_JOINT_STEP = 0.15
"""Largest joint motion of one step (rad, or m for a slide joint)."""

MAX_SHIFT = 0.01
"""Largest object translation of one step (m)."""

MAX_TURN = 0.1
"""Largest object rotation of one step (rad)."""

DAMPING = 1e-3
"""Starting Levenberg–Marquardt damping λ."""


@dataclass(frozen=True)
class Refined:
    """Where a refinement ended.

    Attributes
    ----------
    theta : ndarray, shape (N,)
    palm_pose : ndarray, shape (4, 4)
        The palm in the object frame.
    pad_gaps : ndarray, shape (k,)
        Per finger, its pad's signed distance to the object (m; ``inf`` beyond reach).
    penetration : float
        Deepest penetration of the hand into the object (m, ≥ 0).
    self_penetration : float
        Deepest penetration of the hand into itself (m, ≥ 0).
    iterations : int
        Steps taken.

    """

    theta: NDArray[np.float64]
    palm_pose: NDArray[np.float64]
    pad_gaps: NDArray[np.float64]
    penetration: float
    self_penetration: float
    iterations: int


@dataclass
class _Rows:
    """Residuals and their Jacobian rows, as one step collects them."""

    values: list[float]
    pairs: list[tuple[Any, ...]]  # (weight, kind, link_a, a, link_b, b, normal)

    @property
    def vector(self) -> NDArray[np.float64]:
        """The residuals as an array."""
        return np.asarray(self.values, dtype=float)

    @property
    def clear(self) -> bool:
        """Whether every pad touches and nothing penetrates (the pairs' residuals vanish)."""
        return max(np.abs(self.values), default=0.0) < REFINE_CONVERGED_ATOL


class GraspRefiner:
    """The refinement of hand grasps in one scene (module docstring).

    Parameters
    ----------
    scene : Scene
        The hand and the object.
    priors : HandPriors
        The hand's pads.

    """

    def __init__(self, scene: Scene, priors: HandPriors) -> None:
        self.scene, self.hand = scene, scene.hand
        spec = build_spec(self.hand, scene.object)
        for geom in spec.body(OBJECT_BODY).geoms:
            geom.margin = REACH
        self._collider = Collider(self.hand, scene.object, compile_spec(spec, self.hand))
        self.model = self._collider.model
        self._links = {**self._collider.links, **linkage_table(self.model, self.hand)}
        self._pads = {
            self._colliding_body(int(self.model.body(pad).id)): finger
            for finger, pad in enumerate(priors.pads)
        }
        self._pad_links = [self._links[body] for body in self._pads]
        self._pad_finger = np.full(self.model.nbody, -1, dtype=int)  # per body, its pad's finger
        for body, finger in self._pads.items():
            self._pad_finger[body] = finger
        self._self = scene.self_collider_with_margin(SELF_GAP + 2e-3)

    def _object_pairs(self, theta: NDArray, pose: NDArray) -> tuple[list, dict, float, float]:
        """Hand–object pairs within reach, read as arrays from MuJoCo's contacts.

        Returns the penetrating pairs that are not a pad's nearest, per finger its pad's
        nearest pair, the deepest penetration (m, ≥ 0) and the least distance (m, at most
        :data:`REACH`); a pair is ``(distance, link, a, b, normal)``.
        """
        self._collider.place_object(theta, pose)
        index, hand_geom, sign = self._collider.pairs(REACH)
        if len(index) == 0:
            return [], {}, 0.0, REACH
        contact = self._collider.data.contact
        distance = np.asarray(contact.dist)[index]
        normal = sign[:, None] * np.asarray(contact.frame).reshape(-1, 9)[index, :3]
        centre = np.asarray(contact.pos).reshape(-1, 3)[index]
        bodies = self.model.geom_bodyid[hand_geom]
        fingers = self._pad_finger[bodies]

        def item(row: int) -> tuple:
            half = 0.5 * distance[row] * normal[row]
            link = self._links.get(int(bodies[row]), (None, 0))
            return float(distance[row]), link, centre[row] - half, centre[row] + half, normal[row]

        pads, nearest = {}, set()
        for finger in np.unique(fingers[fingers >= 0]):
            rows = np.flatnonzero(fingers == finger)
            row = int(rows[np.argmin(distance[rows])])
            pads[int(finger)] = item(row)
            nearest.add(row)
        inside = [item(int(r)) for r in np.flatnonzero(distance < 0) if int(r) not in nearest]
        return inside, pads, float(max(0.0, -distance.min())), float(min(REACH, distance.min()))

    def _colliding_body(self, body: int) -> int:
        """``body``, or the nearest body above it on its link that has collision geoms.

        A tip body of visual geoms only (a gripper's silicone pad over its collision boxes)
        puts its finger's pad on the body that carries them.
        """
        model, link = self.model, self._links.get(body)
        colliding = {int(model.geom_bodyid[g]) for g in self._collider.collision_geoms}
        while body not in colliding:
            parent = int(model.body_parentid[body])
            if parent == 0 or self._links.get(parent) != link:
                return body
            body = parent
        return body

    def gap(self, theta: NDArray, palm_pose: NDArray) -> float:
        """The least signed distance (m) between the hand and the object, at most :data:`REACH`.

        Parameters
        ----------
        theta : ndarray, shape (N,)
        palm_pose : ndarray, shape (4, 4)
            The palm in the object frame.

        Returns
        -------
        float
            :data:`REACH` when no hand geom is within it.

        """
        return self._object_pairs(theta, place_object(self.hand, palm_pose))[3]

    def _far_pad(self, finger: int, theta: NDArray, pose: NDArray) -> tuple:
        """A pad beyond reach: its tip frame and the object's nearest surface point."""
        tip = self.hand.fingertip_poses(theta)[finger][:3, 3]
        to_object = inverse_transform(pose)
        local = to_object[:3, :3] @ tip + to_object[:3, 3]
        nearest, _ = self.scene.object.closest(local)
        nearest = pose[:3, :3] @ nearest + pose[:3, 3]
        gap = nearest - tip
        distance = float(np.linalg.norm(gap))
        normal = gap / distance if distance > 0 else np.zeros(3)
        return distance, self._pad_links[finger], tip, nearest, normal

    def _collect(self, theta: NDArray, pose: NDArray) -> tuple[_Rows, NDArray, float, float]:
        """The residuals at ``(θ, g_wo)``, with the pad gaps and the two penetrations."""
        inside, pads, deepest, _ = self._object_pairs(theta, pose)
        rows = _Rows([], [])
        gaps = np.full(len(self.hand.fingers), np.inf)
        for finger in range(len(self.hand.fingers)):
            item = pads.get(finger) or self._far_pad(finger, theta, pose)
            gaps[finger] = item[0] if finger in pads else np.inf
            rows.values.append(PAD_WEIGHT * (item[0] - PAD_DEPTH))
            _, link, a, b, normal = item
            rows.pairs.append((PAD_WEIGHT, "object", link, a, None, b, normal))
        for distance, link, a, b, normal in inside:  # a pad's nearest pair has its gap row
            rows.values.append(INSIDE_WEIGHT * distance)
            rows.pairs.append((INSIDE_WEIGHT, "object", link, a, None, b, normal))
        own = 0.0
        for contact in self._self.contacts(theta):
            own = max(own, -contact.distance)
            if contact.distance < SELF_GAP:
                rows.values.append(INSIDE_WEIGHT * (contact.distance - SELF_GAP))
                rows.pairs.append(
                    (
                        INSIDE_WEIGHT,
                        "self",
                        contact.links[0],
                        contact.point_a,
                        contact.links[1],
                        contact.point_b,
                        contact.normal,
                    )
                )
        return rows, gaps, deepest, own

    def _jacobian(
        self,
        theta: NDArray,
        pose: NDArray,
        rows: _Rows,
        spatial: NDArray | None = None,
        slot: dict | None = None,
    ) -> NDArray[np.float64]:
        """The residuals' Jacobian in ``(θ, v, ω)`` (module docstring), all rows at once.

        ``spatial (L, 6, N)`` and ``slot`` (link → index) are the link Jacobians at ``θ``
        when a batch has them already (:func:`_links_of`); by default they are computed.
        """
        pairs = rows.pairs
        if spatial is None or slot is None:
            links = _links_of([rows])
            spatial = self.hand.link_jacobians(theta, links)  # (L, 6, N)
            slot = {link: i for i, link in enumerate(links)}
        weight = np.array([p[0] for p in pairs])
        own = np.array([p[1] == "self" for p in pairs])
        a, b, normal = (np.array([p[k] for p in pairs]) for k in (3, 5, 6))

        first = point_jacobian(spatial[[slot[p[2]] for p in pairs]], a)  # (R, 3, N)
        along = -np.einsum("ri,rin->rn", normal, first)  # ∂d/∂θ of a hand–object pair
        if own.any():
            second = np.array([slot[p[4]] for p in pairs if p[1] == "self"])
            pulled = point_jacobian(spatial[second], b[own]) - first[own]
            along[own] = np.einsum("ri,rin->rn", normal[own], pulled)
        centre = pose[:3, :3] @ self.scene.object.center_of_mass + pose[:3, 3]
        out = np.zeros((len(pairs), self.hand.num_joints + 6))
        out[:, : self.hand.num_joints] = weight[:, None] * along
        body = ~own
        out[body, -6:-3] = weight[body, None] * normal[body]
        out[body, -3:] = weight[body, None] * np.cross(b[body] - centre, normal[body])
        return out

    def refine(
        self,
        theta: NDArray[np.float64],
        palm_pose: NDArray[np.float64],
        iterations: int = ITERATIONS,
    ) -> Refined:
        """Refine one grasp from ``(θ, palm pose)`` (module docstring; :meth:`refine_many`).

        Parameters
        ----------
        theta : ndarray, shape (N,)
            The start posture, within the joint limits.
        palm_pose : ndarray, shape (4, 4)
            The start palm pose in the object frame.
        iterations : int
            Steps at most.

        Returns
        -------
        Refined

        Raises
        ------
        LinkageError
            If a closed linkage cannot close at the start.

        """
        [refined] = self.refine_many(
            np.asarray(theta)[None], np.asarray(palm_pose)[None], iterations
        )
        if refined is None:
            raise LinkageError("the hand's closed linkages cannot close at the start posture")
        return refined

    def refine_many(
        self,
        thetas: NDArray[np.float64],
        palm_poses: NDArray[np.float64],
        iterations: int = ITERATIONS,
    ) -> list[Refined | None]:
        """Refine a batch of grasps at once (module docstring).

        Levenberg–Marquardt runs on every grasp in lockstep: each step collects every live
        grasp's residuals (MuJoCo's distances, one query per grasp), takes all their link
        Jacobians in one batched pass (:meth:`Hand.link_jacobians`), solves all their damped
        normal equations in one batched solve, and accepts or undoes each grasp's step by its
        own cost; a grasp stops when its residuals vanish or its damping passes 10⁴.

        Parameters
        ----------
        thetas : ndarray, shape (B, N)
            Start postures, within the joint limits.
        palm_poses : ndarray, shape (B, 4, 4)
            Start palm poses in the object frame.
        iterations : int
            Steps at most.

        Returns
        -------
        list of Refined or None
            One per grasp, in order; None where a closed linkage cannot close at the start.

        """
        hand = self.hand
        starts = [hand.check_joint_limits(t).copy() for t in np.asarray(thetas, dtype=float)]
        poses = [place_object(hand, p) for p in np.asarray(palm_poses, dtype=float)]
        live: list[int] = []
        rows: list[_Rows | None] = []
        for index, (theta, pose) in enumerate(zip(starts, poses, strict=True)):
            try:
                rows.append(self._collect(theta, pose)[0])
                live.append(index)
            except LinkageError:
                rows.append(None)
        ended = self._descend(starts, poses, rows, live, iterations)
        out: list[Refined | None] = [None] * len(starts)
        for index in live:
            theta, pose, steps = ended[index]
            _, gaps, deepest, own = self._collect(theta, pose)
            palm = inverse_transform(pose) @ hand.base
            out[index] = Refined(theta, palm, gaps, deepest, own, steps)
        return out

    def _descend(
        self, thetas: list, poses: list, rows: list, live: list[int], iterations: int
    ) -> dict[int, tuple[NDArray[np.float64], NDArray[np.float64], int]]:
        """Levenberg–Marquardt on the live grasps in lockstep: where each ends, after how many."""
        lower, upper = self.hand.joint_limits[:, 0], self.hand.joint_limits[:, 1]
        count = self.hand.num_joints
        units = np.ones(count + 6)  # the object's shift in its radius: a joint's peer
        units[count : count + 3] = self.scene.object.max_radius
        centre = self.scene.object.center_of_mass
        cost = {i: float(np.sum(np.square(rows[i].vector))) for i in live}
        damping = dict.fromkeys(live, DAMPING)
        steps = dict.fromkeys(live, 0)
        going = list(live)
        for step in range(1, iterations + 1):
            for i in going:
                steps[i] = step
            going = [i for i in going if not rows[i].clear]
            if not going:
                break
            links = _links_of([rows[i] for i in going])
            spatial = self.hand.link_jacobians(np.array([thetas[i] for i in going]), links)
            slot = {link: k for k, link in enumerate(links)}
            jacobians = [
                self._jacobian(thetas[i], poses[i], rows[i], spatial[k], slot) * units
                for k, i in enumerate(going)
            ]
            normal = np.stack([j.T @ j for j in jacobians])
            gradient = np.stack(
                [j.T @ rows[i].vector for j, i in zip(jacobians, going, strict=True)]
            )
            ridge = np.array([damping[i] for i in going])[:, None]
            system = normal.copy()  # JᵀJ + λ (diag JᵀJ + I): only the diagonal changes
            diagonal = np.arange(count + 6)
            system[:, diagonal, diagonal] += ridge * (normal[:, diagonal, diagonal] + 1.0)
            moves = -units * np.linalg.solve(system, gradient[..., None])[..., 0]
            stopped = []
            for move, i in zip(moves, going, strict=True):
                scale = max(
                    1.0,
                    float(np.max(np.abs(move[:count]), initial=0.0)) / MAX_JOINT_STEP,
                    float(np.linalg.norm(move[count : count + 3])) / MAX_SHIFT,
                    float(np.linalg.norm(move[count + 3 :])) / MAX_TURN,
                )
                move = move / scale
                trial_theta = np.clip(thetas[i] + move[:count], lower, upper)
                trial_pose = _moved(poses[i], move[count : count + 3], move[count + 3 :], centre)
                try:
                    trial = self._collect(trial_theta, trial_pose)[0]
                except LinkageError:  # a closed linkage cannot reach there: a failed step
                    trial, trial_cost = None, np.inf
                else:
                    trial_cost = float(np.sum(np.square(trial.vector)))
                if trial_cost < cost[i]:
                    thetas[i], poses[i], cost[i], rows[i] = (
                        trial_theta,
                        trial_pose,
                        trial_cost,
                        trial,
                    )
                    damping[i] = max(damping[i] / 3.0, LM_DAMPING_MIN)
                else:
                    damping[i] *= 4.0
                    if damping[i] > 1e4:
                        stopped.append(i)
            going = [i for i in going if i not in stopped]
        return {i: (thetas[i], poses[i], steps[i]) for i in live}


def _links_of(batch: list[_Rows]) -> list[tuple]:
    """The links the residual rows of a batch name, in one order (palm first)."""
    links = set()
    for rows in batch:
        links |= {p[2] for p in rows.pairs} | {p[4] for p in rows.pairs if p[1] == "self"}
    return sorted(links, key=lambda link: (-1 if link[0] is None else link[0], link[1]))


def _moved(pose: NDArray, shift: NDArray, turn: NDArray, centre: NDArray) -> NDArray[np.float64]:
    """The object pose ``g_wo`` moved by the world twist ``(v, ω)`` about its centre of mass."""
    world_centre = pose[:3, :3] @ centre + pose[:3, 3]
    angle = float(np.linalg.norm(turn))
    rotation = rotation_about(turn / angle, angle) if angle > 0 else np.eye(3)
    out = pose.copy()
    out[:3, :3] = rotation @ pose[:3, :3]
    out[:3, 3] = rotation @ (pose[:3, 3] - world_centre) + world_centre + shift
    return out
