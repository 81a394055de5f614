"""A hand's own file on a free base: the model the benchmark simulates, and its self-collision.

DexGraspBench puts the hand's file in a fresh :class:`mujoco.MjSpec`, its world body hanging
from a free joint (docs/conventions.md §13); the file's scenery (a floor, a table, an object of
its own) is left out with the bodies that carry it, the geoms of bodies above the palm (an arm)
take no part in collisions, and the palm subtree keeps the file's own collision filter (which
finger pairs may touch, the parent–child exclusion, ``<exclude>``). :func:`attach_hand` builds
that; the simulator (:class:`graspkit.sim.hand_world.HandWorld`) adds its physics to it, and
:class:`SelfCollider` asks it where the hand penetrates itself.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.kinematics._mujoco_warnings import caught_warnings
from graspkit.kinematics.hand.hand import Hand
from graspkit.kinematics.hand.loader import BOUND_INERTIA, BOUND_MASS, model_spec
from graspkit.scene._model import compile_spec, link_table, subtree_names

__all__ = [
    "SELF_BASE",
    "SelfCollider",
    "SelfContact",
    "attach_hand",
    "built_in_pairs",
    "palm_bodies",
    "reference_posture",
]

SELF_BASE = "graspkit_hand_base"
"""The body (and free joint) that carries the hand file's world frame."""


def palm_bodies(spec: Any, palm: str) -> tuple[set[str], set[str]]:
    """The names of the palm and the bodies below it, and of the bodies above it.

    Parameters
    ----------
    spec : mujoco.MjSpec
        The hand's file.
    palm : str
        The palm body (``"world"`` for a palm fused into the world).

    Returns
    -------
    below, above : set of str

    Raises
    ------
    InputError
        If the palm is not a body of the file.

    """
    if palm == "world":
        return subtree_names(spec.worldbody), set()
    paths = [(spec.worldbody, ())]
    while paths:
        body, path = paths.pop()
        if body.name == palm:
            return subtree_names(body), set(path) | {spec.worldbody.name}
        paths.extend((child, (*path, body.name)) for child in body.bodies)
    raise InputError(f"hand: its palm {palm!r} is not a body of its file")


def attach_hand(
    spec: Any,
    hand: Hand,
    base: str = SELF_BASE,
    solref: tuple[float, ...] | None = None,
    solimp: tuple[float, ...] | None = None,
) -> Any:
    """Attach the hand's file to ``spec`` on a free body ``base`` (module docstring).

    Parameters
    ----------
    spec : mujoco.MjSpec
        Where the hand goes (its world body).
    hand : Hand
        Loaded from a file (``hand.source``).
    base : str
        Name of the body, and of its free joint, that carries the file's world frame.
    solref, solimp : tuple of float, optional
        Contact parameters given to every kept geom of the hand.

    Returns
    -------
    mujoco.MjsBody
        The base body.

    """
    import mujoco

    with caught_warnings(mujoco):  # hand.load passed on what the file's parse says
        child = model_spec(hand.source)
    for body in child.bodies:  # a mocap body in the file (a tracker) rides on the base
        body.mocap = False
    below, above = palm_bodies(child, hand.palm)
    for body in list(child.worldbody.bodies):  # scenery: a floor body, a free object
        if body.name not in below | above:
            child.delete(body)
    for geom in list(child.geoms):
        name = geom.parent.name
        if geom.type == mujoco.mjtGeom.mjGEOM_PLANE or name not in below | above:
            child.delete(geom)
            continue
        if name not in below:
            geom.contype, geom.conaffinity = 0, 0
        if solref is not None:
            geom.solref[: len(solref)] = solref
        if solimp is not None:
            geom.solimp[: len(solimp)] = solimp
    frame = spec.worldbody.add_frame()
    with warnings.catch_warnings(), caught_warnings(mujoco):
        # Without a prefix the hand keeps its names (MuJoCo warns that it could not be
        # saved to a file again, which graspkit never does).
        warnings.filterwarnings("ignore", message="Attaching a spec with an empty prefix")
        body = frame.attach_body(child.worldbody, "", "")
    body.name = base
    body.add_freejoint(name=base)
    return body


def compile_attached(spec: Any, hand: Hand) -> Any:
    """:func:`compile_spec`, quiet about how :func:`attach_hand` attached the hand."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Attaching a spec with an empty prefix")
        # The hand file's own solver options lose to the spec's (MuJoCo's defaults), as in
        # the benchmark, where MuJoCo says so in the same words.
        warnings.filterwarnings("ignore", message="Attach conflict")
        return compile_spec(spec, hand)


def reference_posture(hand: Hand) -> NDArray[np.float64]:
    """The hand's reference posture: every joint at the value of its range nearest 0.

    Parameters
    ----------
    hand : Hand

    Returns
    -------
    ndarray, shape (N,)

    """
    return np.clip(0.0, hand.joint_limits[:, 0], hand.joint_limits[:, 1])


def _pose_hand(model: Any, data: Any, hand: Hand, theta: NDArray[np.float64]) -> None:
    """Set ``qpos0`` with the hand at ``theta``, then run the kinematics and collision."""
    import mujoco

    values = hand.file_positions(theta)
    data.qpos[:] = model.qpos0
    for name, value in {**hand.base_joints, **values}.items():
        data.qpos[int(model.joint(name).qposadr[0])] = value
    mujoco.mj_fwdPosition(model, data)


def built_in_pairs(model: Any, hand: Hand) -> frozenset[tuple[str, str]]:
    """The pairs of the hand's links that penetrate each other at its reference posture.

    Such a pair is how the model is built (two links' collision hulls overlapping at the
    joint between them, a thumb's base sunk into the palm), not a posture's collision.

    Parameters
    ----------
    model : mujoco.MjModel
        A compiled model holding the hand's file (alone, or in a scene or a simulation world).
    hand : Hand

    Returns
    -------
    frozenset of (str, str)
        Body names, in MuJoCo's order of the pair.

    """
    import mujoco

    data = mujoco.MjData(model)
    _pose_hand(model, data, hand, reference_posture(hand))
    links = link_table(model, hand)
    pairs = set()
    for index in range(data.ncon):
        contact = data.contact[index]
        bodies = [int(model.geom_bodyid[g]) for g in (contact.geom1, contact.geom2)]
        if contact.dist < 0 and all(body in links for body in bodies):
            pairs.add((model.body(bodies[0]).name, model.body(bodies[1]).name))
    return frozenset(pairs)


@dataclass(frozen=True)
class SelfContact:
    """Two of the hand's geoms near or inside each other (world frame of the hand's file).

    Attributes
    ----------
    distance : float
        Signed distance (m); negative is penetration.
    point_a, point_b : ndarray, shape (3,)
        The nearest points on the first and on the second geom.
    normal : ndarray, shape (3,)
        Unit normal from the first geom to the second.
    links : tuple of (int or None, int)
        The (finger, depth) of the two geoms' links (:func:`~graspkit.scene._model.link_table`).
    bodies : tuple of str
        The two links' body names.

    """

    distance: float
    point_a: NDArray[np.float64]
    point_b: NDArray[np.float64]
    normal: NDArray[np.float64]
    links: tuple[tuple[int | None, int], tuple[int | None, int]]
    bodies: tuple[str, str]


class SelfCollider:
    """Where a hand touches itself: the pairs of its file that MuJoCo would not exclude.

    The hand's file on a free base as :func:`attach_hand` builds it (the benchmark's world,
    without the object), its joints at ``θ`` and the bodies above the palm at the hand's base
    values; MuJoCo's collision detection, with ``margin`` on every geom so that pairs nearer
    than it are reported too. Pairs of links that already penetrate at the hand's reference
    posture (:func:`reference_posture`: the file's zero, clipped to the limits) are part of
    how the model is built (a thumb's hull sunk into the palm at its joint) and are left out,
    as MuJoCo leaves out a parent and its child (:attr:`built_in`; docs/conventions.md §12).

    Parameters
    ----------
    hand : Hand
        Loaded from a file.
    margin : float
        Pairs within this distance (m) are reported.

    """

    def __init__(self, hand: Hand, margin: float = 0.0) -> None:
        import mujoco

        if not isinstance(hand, Hand) or hand.source is None:
            raise InputError("hand: a Hand loaded from a file (hand.load or a shipped model)")
        self._mj, self.hand = mujoco, hand
        spec = mujoco.MjSpec()
        spec.compiler.fusestatic = False  # as the hand's own model: its bodies stay bodies
        spec.compiler.boundmass, spec.compiler.boundinertia = BOUND_MASS, BOUND_INERTIA
        attach_hand(spec, hand)
        for geom in spec.geoms:
            if geom.contype or geom.conaffinity:
                geom.margin = margin
        self.model = compile_attached(spec, hand)
        self.data = mujoco.MjData(self.model)
        self._links = link_table(self.model, hand)
        self.built_in = built_in_pairs(self.model, hand)
        """The link pairs left out: they penetrate at the reference posture."""

    def contacts(self, theta: ArrayLike) -> list[SelfContact]:
        """The hand's pairs within the margin at posture ``theta``.

        Parameters
        ----------
        theta : array_like, shape (N,)
            Within the joint limits.

        Returns
        -------
        list of SelfContact

        """
        model, data = self.model, self.data
        _pose_hand(model, data, self.hand, self.hand.check_joint_limits(theta))
        out = []
        for index in range(data.ncon):
            contact = data.contact[index]
            distance = float(contact.dist)
            normal = np.array(contact.frame[:3])
            centre = np.array(contact.pos)
            bodies = [int(model.geom_bodyid[g]) for g in (contact.geom1, contact.geom2)]
            names = (model.body(bodies[0]).name, model.body(bodies[1]).name)
            if names in self.built_in:
                continue
            out.append(
                SelfContact(
                    distance,
                    centre - 0.5 * distance * normal,
                    centre + 0.5 * distance * normal,
                    normal,
                    (self._links.get(bodies[0], (None, 0)), self._links.get(bodies[1], (None, 0))),
                    names,
                )
            )
        return out

    def penetration(self, theta: ArrayLike) -> tuple[float, str]:
        """The deepest self-penetration (m, ≥ 0) at ``theta`` and the pair (``"a / b"``)."""
        deepest, pair = 0.0, ""
        for contact in self.contacts(theta):
            if -contact.distance > deepest:
                deepest, pair = -contact.distance, " / ".join(contact.bodies)
        return deepest, pair
