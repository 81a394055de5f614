"""The MuJoCo model of a hand and an object, shared by the scene and the simulator.

One place builds the :class:`mujoco.MjSpec` of a scene (docs/conventions.md §12), says which
part of ``qpos`` holds what (:class:`QposLayout`), walks the bodies above the palm
(:func:`ancestors`) and tells the object kinds apart (:func:`by_kind`):
:class:`graspkit.scene.Scene` queries the model it compiles, and the simulation worlds of
:mod:`graspkit.sim` add their physics to the same spec and write their starts with the same
layout.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.geometry.objects import Box, Cylinder, GraspObject, MeshObject, Sphere
from graspkit.geometry.spatial import inverse_transform
from graspkit.kinematics._mujoco_warnings import caught_warnings
from graspkit.kinematics.hand.hand import Hand
from graspkit.kinematics.hand.loader import model_spec
from graspkit.scene.decomposition import convex_pieces
from graspkit.validation import check_transform

__all__ = [
    "CONTACT_MARGIN",
    "OBJECT_BODY",
    "QposLayout",
    "add_object",
    "ancestors",
    "build_spec",
    "by_kind",
    "compile_spec",
    "has",
    "link_table",
    "linkage_table",
    "object_pose",
    "palm_body",
    "subtree_names",
    "tip_frames",
]

CONTACT_MARGIN = 2e-3
"""Contacts are reported up to this signed distance (m) between a link and the object."""

OBJECT_BODY = "graspkit_object"
"""Name of the body that carries the object in the scene's model. It hangs from a free joint,
not from the world (a mocap body): MuJoCo never collides two bodies welded to the world, so a
palm without joints would pass through a mocap object unseen."""

T = TypeVar("T")


def by_kind(
    obj: GraspObject,
    *,
    sphere: Callable[[Sphere], T],
    box: Callable[[Box], T],
    cylinder: Callable[[Cylinder], T],
    mesh: Callable[[MeshObject], T],
) -> T:
    """Call the function of the object's kind on it: the one dispatch over object kinds.

    Parameters
    ----------
    obj : GraspObject
    sphere, box, cylinder, mesh : callable
        What to do with each kind.

    Returns
    -------
    object
        The called function's result.

    Raises
    ------
    InputError
        For an object of any other kind.

    """
    if isinstance(obj, Sphere):
        return sphere(obj)
    if isinstance(obj, Box):
        return box(obj)
    if isinstance(obj, Cylinder):
        return cylinder(obj)
    if isinstance(obj, MeshObject):
        return mesh(obj)
    raise InputError(f"obj: a Sphere, Box, Cylinder or MeshObject, got {type(obj).__name__}")


def add_object(spec: Any, obj: GraspObject, pieces: list | None = None) -> Any:
    """Add the object to a spec as geoms of a free body :data:`OBJECT_BODY`; return the body.

    Its geoms collide with the hand's marked geoms only (``contype`` 0, ``conaffinity`` 1)
    and report contacts up to :data:`CONTACT_MARGIN`.

    Parameters
    ----------
    spec : mujoco.MjSpec
    obj : GraspObject
        A primitive or a mesh (decomposed by :func:`~graspkit.scene.convex_pieces` unless
        convex).
    pieces : list of (vertices, faces), optional
        A mesh's convex pieces, in the object frame, instead of its decomposition (the pieces
        a benchmark's object folder ships).

    Returns
    -------
    mujoco.MjsBody

    Raises
    ------
    InputError
        For an object of an unknown kind.

    """
    import mujoco

    body = spec.worldbody.add_body(name=OBJECT_BODY)
    body.add_freejoint(name=OBJECT_BODY)
    kinds = mujoco.mjtGeom

    def geom(**kwargs: Any) -> None:
        kwargs.setdefault("name", f"{OBJECT_BODY}_geom")
        body.add_geom(contype=0, conaffinity=1, margin=CONTACT_MARGIN, **kwargs)

    def convex(mesh: MeshObject) -> None:
        for index, (vertices, faces) in enumerate(
            convex_pieces(mesh) if pieces is None else pieces
        ):
            name = f"{OBJECT_BODY}_piece{index}"
            spec.add_mesh(
                name=name,
                uservert=np.asarray(vertices, dtype=float).ravel().tolist(),
                userface=np.asarray(faces, dtype=int).ravel().tolist(),
            )
            geom(type=kinds.mjGEOM_MESH, meshname=name, name=name)

    by_kind(
        obj,
        sphere=lambda s: geom(type=kinds.mjGEOM_SPHERE, size=[s.r, 0, 0]),
        box=lambda b: geom(type=kinds.mjGEOM_BOX, size=list(b.half)),
        cylinder=lambda c: geom(type=kinds.mjGEOM_CYLINDER, size=[c.r, c.h / 2.0, 0]),
        mesh=convex,
    )
    return body


def build_spec(hand: Hand, obj: GraspObject) -> Any:
    """The :class:`mujoco.MjSpec` of a scene, not compiled (:mod:`graspkit.scene`).

    The hand's file with its collision geoms marked, and the object on its free body
    :data:`OBJECT_BODY`.

    Parameters
    ----------
    hand : Hand
        Loaded from a file (``hand.source``).
    obj : GraspObject
        A primitive or a mesh.

    Returns
    -------
    mujoco.MjSpec
        Not compiled, so that a caller (the simulator) can add to it.

    Raises
    ------
    InputError
        If the hand has no source file or the object is of an unknown kind.

    """
    if not isinstance(hand, Hand) or hand.source is None:
        raise InputError("hand: a Hand loaded from a file (hand.load or a shipped model)")
    if not isinstance(obj, GraspObject):
        raise InputError(f"obj: a graspkit object, got {type(obj).__name__}")
    import mujoco

    with caught_warnings(mujoco):  # hand.load passed on what the file's parse says
        spec = model_spec(hand.source)  # compiled as hand.load compiles it: the same bodies
    _mark_hand_collision_geoms(spec, hand.palm)
    add_object(spec, obj)
    return spec


def compile_spec(spec: Any, hand: Hand) -> Any:
    """Compile a scene's spec, a compiler error becoming an :class:`InputError` on the file.

    Parameters
    ----------
    spec : mujoco.MjSpec
    hand : Hand
        Whose ``source`` the error names.

    Returns
    -------
    mujoco.MjModel

    """
    import mujoco

    try:
        with caught_warnings(mujoco):  # the hand's file said them when hand.load read it
            return spec.compile()
    except ValueError as error:
        raise InputError(f"{hand.source}: the scene does not compile: {error}") from error


def object_pose(hand: Hand, palm_pose: ArrayLike) -> NDArray[np.float64]:
    """Where the object sits in the hand file's world for a palm pose in the object frame.

    ``g_wo = g_wp g_op⁻¹`` with ``g_wp = hand.base`` (docs/conventions.md §12).

    Parameters
    ----------
    hand : Hand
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
    pose = check_transform(palm_pose, "palm_pose")
    if pose.shape != (4, 4):
        raise InputError(f"palm_pose must be one 4x4 transform, got shape {pose.shape}")
    return hand.base @ inverse_transform(pose)


class QposLayout:
    """Where a compiled scene keeps its joints and the object's pose in ``qpos``.

    The one layout of every model built on :func:`build_spec` or :func:`add_object`: the
    hand's file joints and base joints (by name) and the object's free joint (position, then
    quaternion ``w, x, y, z``). Joints of neither keep their ``qpos0``.

    Parameters
    ----------
    model : mujoco.MjModel
        Compiled; it holds the joint :data:`OBJECT_BODY`.
    hand : Hand, optional
        The hand whose joints the model holds (None: the object alone).

    """

    def __init__(self, model: Any, hand: Hand | None = None) -> None:
        import mujoco

        self._mj, self._model, self._hand = mujoco, model, hand
        names = [] if hand is None else [*hand.joints.file_joints, *hand.base_joints]
        self.joints = {name: int(model.joint(name).qposadr[0]) for name in names}
        """The ``qpos`` address of each file joint and base joint of the hand."""
        self.object = int(model.joint(OBJECT_BODY).qposadr[0])
        """The ``qpos`` address of the object's free joint."""

    def write(
        self, qpos: NDArray[np.float64], pose: NDArray[np.float64], theta: ArrayLike | None = None
    ) -> None:
        """Fill ``qpos`` in place: ``qpos0``, the hand at ``theta``, the object at ``pose``.

        Parameters
        ----------
        qpos : ndarray, shape (nq,)
            Overwritten.
        pose : ndarray, shape (4, 4)
            The object in the model's world (``g_wo``).
        theta : array_like, shape (N,), optional
            The hand's independent joint values (the file joints follow by
            :meth:`Hand.file_positions`, the base joints take ``hand.base_joints``); needed
            with a hand, unused without one.

        """
        qpos[:] = self._model.qpos0
        hand = self._hand
        if hand is not None:
            values = hand.file_positions(theta)
            for name, value in {**hand.base_joints, **values}.items():
                qpos[self.joints[name]] = value
        start = self.object
        qpos[start : start + 3] = pose[:3, 3]
        self._mj.mju_mat2Quat(qpos[start + 3 : start + 7], pose[:3, :3].ravel())


def has(model: Any, kind: str, name: str) -> bool:
    """Whether the compiled model has a ``kind`` (``"body"``, ``"site"``, ...) named ``name``.

    Parameters
    ----------
    model : mujoco.MjModel
    kind, name : str

    Returns
    -------
    bool

    """
    try:
        getattr(model, kind)(name)
    except KeyError:
        return False
    return True


def palm_body(model: Any, hand: Hand) -> int:
    """The id of the hand's palm body in the model (0, the world, for ``palm="world"``).

    Parameters
    ----------
    model : mujoco.MjModel
    hand : Hand

    Returns
    -------
    int

    """
    return 0 if hand.palm == "world" else int(model.body(hand.palm).id)


def ancestors(model: Any, body: int) -> list[int]:
    """The body and the bodies above it, up to the world (not included), nearest first.

    Parameters
    ----------
    model : mujoco.MjModel
    body : int

    Returns
    -------
    list of int

    """
    chain = []
    while body != 0:
        chain.append(body)
        body = int(model.body_parentid[body])
    return chain


def link_table(model: Any, hand: Hand) -> dict[int, tuple[int | None, int]]:
    """For each body at or below the palm: the finger it belongs to and how many joints move it.

    A body moved by the first ``d`` joints of a finger's chain (palm to tip) is ``(finger,
    d)``; the palm and bodies that no finger joint moves are ``(None, 0)``; a body that only
    a closed linkage's joints move (a four-bar's crank, on no finger's chain) is ``(None, −1)``:
    θ moves it, but no finger Jacobian describes it.

    Parameters
    ----------
    model : mujoco.MjModel
    hand : Hand

    Returns
    -------
    dict of body id to (finger or None, depth)

    """
    table: dict[int, tuple[int | None, int]] = {}
    for body, path in _joint_paths(model, hand).items():
        table[body] = (None, -1) if path else (None, 0)
        for finger, joints in enumerate(hand.finger_joints):
            if path and joints[: len(path)] == path:
                table[body] = (finger, len(path))
                break
    return table


def linkage_table(model: Any, hand: Hand) -> dict[int, tuple[int, int]]:
    """The bodies that only a closed linkage moves, as links of its sides.

    A body whose joints from the palm are the first ``d`` of side ``k``'s chain
    (:attr:`Hand.linkage_joints`) is ``(len(hand.fingers) + k, d)``, the link
    :meth:`Hand.link_jacobians` gives the Jacobian of; bodies a finger's chain holds are not
    listed (:func:`link_table` has them).

    Parameters
    ----------
    model : mujoco.MjModel
    hand : Hand

    Returns
    -------
    dict of body id to (int, int)

    """
    out = {}
    for body, path in _joint_paths(model, hand).items():
        if not path or any(joints[: len(path)] == path for joints in hand.finger_joints):
            continue  # the palm, or a finger's link
        for side, joints in enumerate(hand.linkage_joints):
            if joints[: len(path)] == path:
                out[body] = (len(hand.fingers) + side, len(path))
                break
    return out


def _joint_paths(model: Any, hand: Hand) -> dict[int, list[str]]:
    """For each body at or below the palm, the hand's file joints from the palm down to it."""
    names = {int(model.joint(n).id): n for n in hand.joints.file_joints if has(model, "joint", n)}
    palm = palm_body(model, hand)
    out = {}
    for body in range(model.nbody):
        chain = ancestors(model, body)
        if palm != 0 and palm not in chain:
            continue  # not below the palm
        below = chain[: chain.index(palm)] if palm else chain  # the palm's own joints excluded
        out[body] = [
            names[j] for link in reversed(below) for j in _joints(model, link) if j in names
        ]
    return out


def tip_frames(model: Any, hand: Hand) -> list[tuple[str, int]]:
    """Per finger, its tip in the model: ``("site", id)`` or ``("body", id)``.

    Parameters
    ----------
    model : mujoco.MjModel
    hand : Hand

    Returns
    -------
    list of (str, int)

    """
    return [
        ("site", int(model.site(f.tip).id))
        if has(model, "site", f.tip)
        else ("body", int(model.body(f.tip if has(model, "body", f.tip) else f.name).id))
        for f in hand.fingers
    ]


def subtree_names(body: Any) -> set[str]:
    """The names of a spec body and of every body below it.

    Parameters
    ----------
    body : mujoco.MjsBody

    Returns
    -------
    set of str

    """
    names, bodies = set(), [body]
    while bodies:
        body = bodies.pop()
        names.add(body.name)
        bodies.extend(body.bodies)
    return names


def _joints(model: Any, body: int) -> range:
    """The ids of the joints of one body, in the file's order."""
    start = int(model.body_jntadr[body])
    return range(start, start + int(model.body_jntnum[body]))


def _mark_hand_collision_geoms(spec: Any, palm: str) -> None:
    """Make the palm subtree's collision geoms collide with the object only (``contype`` 1).

    Geoms elsewhere (a floor, a table in a scene file) and visual-only geoms
    (``contype = conaffinity = 0``) take no part.
    """
    below = subtree_names(spec.worldbody if palm == "world" else spec.body(palm))
    for geom in spec.geoms:
        if geom.parent.name in below and (geom.contype or geom.conaffinity):
            geom.contype, geom.conaffinity = 1, 0
        else:
            geom.contype, geom.conaffinity = 0, 0
