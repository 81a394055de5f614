r"""A hand and an object in one MuJoCo model: contacts from geometry, and closing the hand.

``Scene(h, obj)`` compiles, through :class:`mujoco.MjSpec` (no XML strings), the hand's own
file (``h.source``) with the object added on a free body (docs/conventions.md §12). The object
frame is the reference frame of every result: for a palm pose ``g_op`` (the palm in the object
frame) the object sits at ``g_wo = g_wp · g_op⁻¹`` in the file's world, where ``g_wp = h.base``
is the palm at the hand's base-joint values, and the hand's joints take ``θ``.

* Only the hand's collision geoms take part (a geom with ``contype = conaffinity = 0`` is
  visual); they collide with the object and not with each other.
* Primitives become MuJoCo primitives. MuJoCo collides a mesh as its convex hull, so a mesh
  that is not convex is split into convex pieces by CoACD (the ``coacd`` package, as
  DexGraspBench does), cached on disk under :func:`cache_directory` by the mesh's hash.
* A contact's point and normal are the object's: MuJoCo's point on the object side,
  projected onto the true surface (:meth:`GraspObject.closest`, which matters only for
  decomposed meshes), with the inward normal there; its signed distance is MuJoCo's
  (negative: penetration). Contacts of one link closer than :data:`MERGE_DISTANCE` are merged
  (the deepest kept).

``close`` is GraspIt!'s auto-grasp: every finger whose last link does not touch yet moves the
joints beyond its deepest touching link (those before it are held, so a finger wraps around
the object) along a closing direction — given, or by default ``J⁺ (c − p)``, the least-norm
motion of those joints that carries its fingertip toward the object's centre — in steps of at
most :data:`CLOSE_STEP` radians, clipped to the joint limits; a step that would penetrate more
than ``max_penetration`` is halved until it does not.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError, MissingExtraError
from graspkit.geometry.objects import Box, Cylinder, GraspObject, MeshObject, Sphere
from graspkit.geometry.spatial import inverse_transform
from graspkit.kinematics.hand.hand import Hand
from graspkit.kinematics.hand.loader import model_spec
from graspkit.validation import check_transform

if TYPE_CHECKING:  # for annotations only: the evaluation imports them when it runs
    from graspkit.kinematics.handgrasp import HandGrasp, HoldResult
    from graspkit.statics.closure import ClosureResult
    from graspkit.statics.contact import ContactModel

__all__ = [
    "CLOSE_STEP",
    "CONTACT_MARGIN",
    "MERGE_DISTANCE",
    "CloseResult",
    "Contact",
    "Evaluation",
    "Scene",
    "add_object",
    "build_spec",
    "cache_directory",
    "compile_spec",
    "convex_pieces",
    "evaluate",
    "torque_limits",
]

CONTACT_MARGIN = 2e-3
"""Contacts are reported up to this signed distance (m) between a link and the object."""

TOUCH_DISTANCE = 2e-4
"""A link touches the object when their signed distance is at most this (m)."""

MERGE_DISTANCE = 5e-3
"""Contacts of one link closer than this (m) are one contact (the deepest is kept)."""

CLOSE_STEP = 0.05
"""Largest joint motion (rad, or m for a slide joint) of one closing step (halved near the
object, so it bounds the speed of closing, not its precision)."""

CLOSE_STEPS = 400
"""Closing steps at most."""

HALVINGS = 12
"""Times a closing step that penetrates too deep is halved before the finger stops."""

PROGRESS_TOL = 1e-6
"""A finger whose fingertip moves less than this (m) in a step makes no progress."""

COACD_THRESHOLD = 0.05
"""CoACD's concavity threshold: smaller splits finer (more pieces, slower)."""

OBJECT_BODY = "graspkit_object"
"""Name of the body that carries the object in the scene's model. It hangs from a free joint,
not from the world (a mocap body): MuJoCo never collides two bodies welded to the world, so a
palm without joints would pass through a mocap object unseen."""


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


def cache_directory() -> Path:
    """Where convex decompositions are cached: ``$GRASPKIT_CACHE`` or ``~/.cache/graspkit``.

    Returns
    -------
    Path

    """
    root = os.environ.get("GRASPKIT_CACHE")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "graspkit"


def convex_pieces(obj: MeshObject, threshold: float = COACD_THRESHOLD) -> list[Any]:
    """Convex pieces of a mesh: the mesh itself if convex, else CoACD's, cached by hash.

    Parameters
    ----------
    obj : MeshObject
        The mesh.
    threshold : float
        CoACD's concavity threshold.

    Returns
    -------
    list of (vertices (n, 3), faces (m, 3)) tuples

    Raises
    ------
    MissingExtraError
        If ``coacd`` is not installed.

    """
    mesh = obj.mesh
    if mesh.is_convex:
        return [(np.asarray(mesh.vertices), np.asarray(mesh.faces))]
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    digest.update(f"coacd threshold {threshold}".encode())
    path = cache_directory() / "coacd" / f"{digest.hexdigest()}.npz"
    if path.is_file():
        stored = np.load(path)
        count = int(stored["count"])
        return [(stored[f"v{i}"], stored[f"f{i}"]) for i in range(count)]
    try:
        import coacd
    except ImportError as error:
        raise MissingExtraError("", "coacd", "convex decomposition of meshes") from error
    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces)), threshold=threshold
    )
    pieces = [(np.asarray(v, dtype=float), np.asarray(f, dtype=np.int64)) for v, f in parts]
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {f"v{i}": v for i, (v, _) in enumerate(pieces)}
    arrays.update({f"f{i}": f for i, (_, f) in enumerate(pieces)})
    # A name of its own per writer: processes decomposing the same mesh at once each write
    # whole files and the last rename wins (same content).
    with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".npz", delete=False) as handle:
        np.savez(handle, count=len(pieces), **arrays)
    Path(handle.name).replace(path)
    return pieces


def add_object(spec: Any, obj: GraspObject) -> Any:
    """Add the object to a spec as geoms of a free body :data:`OBJECT_BODY`; return the body.

    Its geoms collide with the hand's marked geoms only (``contype`` 0, ``conaffinity`` 1)
    and report contacts up to :data:`CONTACT_MARGIN`.

    Parameters
    ----------
    spec : mujoco.MjSpec
    obj : GraspObject
        A primitive or a mesh (decomposed by :func:`convex_pieces` unless convex).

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

    def geom(**kwargs: Any) -> None:
        kwargs.setdefault("name", f"{OBJECT_BODY}_geom")
        body.add_geom(contype=0, conaffinity=1, margin=CONTACT_MARGIN, **kwargs)

    if isinstance(obj, Sphere):
        geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[obj.r, 0, 0])
    elif isinstance(obj, Box):
        geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=list(obj.half))
    elif isinstance(obj, Cylinder):
        geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[obj.r, obj.h / 2.0, 0])
    elif isinstance(obj, MeshObject):
        for index, (vertices, faces) in enumerate(convex_pieces(obj)):
            name = f"{OBJECT_BODY}_piece{index}"
            spec.add_mesh(
                name=name,
                uservert=np.asarray(vertices, dtype=float).ravel().tolist(),
                userface=np.asarray(faces, dtype=int).ravel().tolist(),
            )
            geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=name, name=name)
    else:
        raise InputError(f"obj: a Sphere, Box, Cylinder or MeshObject, got {type(obj).__name__}")
    return body


def build_spec(hand: Hand, obj: GraspObject) -> Any:
    """The :class:`mujoco.MjSpec` of a scene, not compiled (module docstring).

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
    try:
        return spec.compile()
    except ValueError as error:
        raise InputError(f"{hand.source}: the scene does not compile: {error}") from error


class Scene:
    """A hand and an object in one MuJoCo model (module docstring).

    Parameters
    ----------
    hand : Hand
        Loaded from a file (:func:`graspkit.hand.load` or a shipped model), so that
        ``hand.source`` names it.
    obj : GraspObject
        A primitive or a mesh from :mod:`graspkit.objects`, in its own frame.

    Raises
    ------
    InputError
        If the hand has no source file, the object is of an unknown kind, or the model does
        not compile.

    """

    def __init__(self, hand: Hand, obj: GraspObject) -> None:
        import mujoco

        self.hand, self.object = hand, obj
        self._mj = mujoco
        self.model = compile_spec(build_spec(hand, obj), hand)
        self.data = mujoco.MjData(self.model)
        bodies = self.model.geom_bodyid
        self._object_geoms = {g for g in range(self.model.ngeom) if bodies[g] == self._object_body}
        self._collision_geoms = {
            g
            for g in range(self.model.ngeom)
            if self.model.geom_contype[g] == 1 and g not in self._object_geoms
        }
        self._links = self._link_table()
        self._tips = [
            ("site", int(self.model.site(f.tip).id))
            if _has(self.model, "site", f.tip)
            else (
                "body",
                int(self.model.body(f.tip if _has(self.model, "body", f.tip) else f.name).id),
            )
            for f in hand.fingers
        ]
        self._qpos = {
            name: int(self.model.joint(name).qposadr[0])
            for name in [*hand.joints.file_joints, *hand.base_joints]
        }

    def __repr__(self) -> str:
        return (
            f"Scene({self.hand!r}, {self.object!r}, {len(self._object_geoms)} object geoms, "
            f"{len(self._collision_geoms)} hand collision geoms)"
        )

    @property
    def _object_body(self) -> int:
        return int(self.model.body(OBJECT_BODY).id)

    def _link_table(self) -> dict[int, tuple[int | None, int]]:
        """For each hand body: (finger, depth) of the joints between the palm and it."""
        model, hand = self.model, self.hand
        names = {
            int(model.joint(n).id): n for n in hand.joints.file_joints if _has(model, "joint", n)
        }
        palm = 0 if hand.palm == "world" else int(model.body(hand.palm).id)
        table: dict[int, tuple[int | None, int]] = {}
        for body in range(model.nbody):
            path, current = [], body
            while current not in (palm, 0):
                start, count = model.body_jntadr[current], model.body_jntnum[current]
                path[:0] = [names[j] for j in range(start, start + count) if j in names]
                current = int(model.body_parentid[current])
            if current != palm and palm != 0:
                continue  # not below the palm
            table[body] = (None, 0)
            if not path:
                continue
            for finger, chain in enumerate(hand.finger_joints):
                if chain[: len(path)] == path:
                    table[body] = (finger, len(path))
                    break
        return table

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
        pose = check_transform(palm_pose, "palm_pose")
        if pose.shape != (4, 4):
            raise InputError(f"palm_pose must be one 4x4 transform, got shape {pose.shape}")
        return self.hand.base @ inverse_transform(pose)

    def _place(self, theta: ArrayLike, palm_pose: ArrayLike) -> NDArray[np.float64]:
        """Set the joints and the object's pose; run kinematics and collision. Returns g_wo."""
        mj, model, data = self._mj, self.model, self.data
        values = self.hand.file_positions(self.hand.check_joint_limits(theta))
        object_pose = self.object_pose(palm_pose)
        data.qpos[:] = model.qpos0
        for name, value in {**self.hand.base_joints, **values}.items():
            data.qpos[self._qpos[name]] = value
        start = int(model.joint(OBJECT_BODY).qposadr[0])
        data.qpos[start : start + 3] = object_pose[:3, 3]
        mj.mju_mat2Quat(data.qpos[start + 3 : start + 7], object_pose[:3, :3].ravel())
        mj.mj_fwdPosition(model, data)
        return object_pose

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
            Within :data:`CONTACT_MARGIN`, merged per link, sorted by link then distance.

        Raises
        ------
        InputError
            For a posture outside the joint limits or an invalid pose.

        """
        object_pose = self._place(theta, palm_pose)
        to_object = inverse_transform(object_pose)
        found: dict[int, list[tuple[float, NDArray, NDArray]]] = {}
        for contact, hand_geom, sign in self._raw_contacts():
            normal = sign * np.asarray(contact.frame[:3])  # from the hand into the object
            point = np.asarray(contact.pos) + 0.5 * float(contact.dist) * normal
            body = int(self.model.geom_bodyid[hand_geom])
            local = to_object[:3, :3] @ point + to_object[:3, 3]
            found.setdefault(body, []).append((float(contact.dist), local, normal))
        out = []
        for body, items in sorted(found.items()):
            items.sort(key=lambda item: item[0])
            kept: list[tuple[float, NDArray, NDArray]] = []
            for item in items:
                if all(np.linalg.norm(item[1] - k[1]) >= MERGE_DISTANCE for k in kept):
                    kept.append(item)
            finger, depth = self._links.get(body, (None, 0))
            name = self.model.body(body).name
            for distance, point, _ in kept:
                surface, inward = self.object.closest(point)
                out.append(Contact(surface, inward, distance, name, finger, depth))
        return out

    def _raw_contacts(self):
        """MuJoCo's hand-object contacts within the margin: (contact, hand geom, sign)."""
        data = self.data
        for index in range(data.ncon):
            contact = data.contact[index]
            first, second = int(contact.geom1), int(contact.geom2)
            if first in self._object_geoms:
                hand_geom, sign = second, -1.0
            elif second in self._object_geoms:
                hand_geom, sign = first, 1.0
            else:
                continue
            if hand_geom in self._collision_geoms and contact.dist <= CONTACT_MARGIN:
                yield contact, hand_geom, sign

    def finger_distances(self, theta: ArrayLike, palm_pose: ArrayLike) -> dict[int | None, float]:
        """The least signed distance (m) of each finger's links (None: the palm) to the object.

        The fast query closing and searching use: MuJoCo's distances only, no projection onto
        the surface; a finger with no link within :data:`CONTACT_MARGIN` is absent.

        Parameters
        ----------
        theta, palm_pose
            As for :meth:`contacts`.

        Returns
        -------
        dict of finger index (or None) to distance

        """
        self._place(theta, palm_pose)
        out: dict[int | None, float] = {}
        for contact, hand_geom, _ in self._raw_contacts():
            finger = self._links.get(int(self.model.geom_bodyid[hand_geom]), (None, 0))[0]
            out[finger] = min(out.get(finger, np.inf), float(contact.dist))
        return out

    def close(
        self,
        theta0: ArrayLike,
        palm_pose: ArrayLike,
        direction: ArrayLike | None = None,
        max_penetration: float = 1e-3,
    ) -> CloseResult:
        """Close the hand on the object, GraspIt!-style (module docstring).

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
        hand = self.hand
        theta = hand.check_joint_limits(theta0, "theta0").copy()
        pose = check_transform(palm_pose, "palm_pose")
        if max_penetration < 0:
            raise InputError(f"max_penetration must be >= 0, got {max_penetration!r}")
        given = None
        if direction is not None:
            given = np.asarray(direction, dtype=float)
            if given.shape != theta.shape or not np.all(np.isfinite(given)):
                raise InputError(f"direction must be {theta.shape} finite joint velocities")
        lower, upper = hand.joint_limits[:, 0], hand.joint_limits[:, 1]
        columns = self._depth_columns()
        count = len(hand.fingers)
        reasons: list[str | None] = [None] * count
        held = [0] * count  # per finger, the joints (palm side) held still by a touching link
        centre = (self.object_pose(pose) @ np.r_[self.object.center_of_mass, 1.0])[:3]
        for _ in range(CLOSE_STEPS):
            touched = self._touched_depths(theta, pose)
            for finger in range(count):
                held[finger] = max(held[finger], touched.get(finger, 0))
                if reasons[finger] is None and held[finger] >= len(columns[finger]) - 1:
                    reasons[finger] = "contact"  # its last link touches
            moving = [f for f in range(count) if reasons[f] is None]
            if not moving:
                break
            tips, jacobians = hand.kinematics(theta)
            for finger in moving:
                free = np.setdiff1d(columns[finger][-1], columns[finger][held[finger]])
                tip = tips[finger][:3, 3]
                step = _closing_step(theta, tip, jacobians[finger], free, given, centre)
                if step is None:
                    reasons[finger] = "contact" if held[finger] else "no progress"
                    continue
                gap = float(np.linalg.norm(tip - centre))
                reasons[finger] = self._advance(
                    theta, pose, finger, step, lower, upper, max_penetration, gap, centre
                )
        final = [r or "no progress" for r in reasons]
        return CloseResult(theta, self.contacts(theta, pose), final)

    def _depth_columns(self) -> list[list[NDArray[np.intp]]]:
        """Per finger and depth d, the independent joints that its first d joints move."""
        hand = self.hand
        theta = hand.neutral_theta()
        out = []
        for finger, chain in enumerate(hand.finger_joints):
            links = [(finger, depth) for depth in range(len(chain) + 1)]
            jacobians = hand.link_jacobians(theta, links)
            out.append([np.flatnonzero(np.any(np.abs(j) > 0, axis=0)) for j in jacobians])
        return out

    def _touched_depths(self, theta, pose) -> dict[int, int]:
        """Per finger, the depth of its deepest link within :data:`TOUCH_DISTANCE`."""
        self._place(theta, pose)
        out: dict[int, int] = {}
        for contact, hand_geom, _ in self._raw_contacts():
            if contact.dist <= TOUCH_DISTANCE:
                finger, depth = self._links.get(int(self.model.geom_bodyid[hand_geom]), (None, 0))
                if finger is not None:
                    out[finger] = max(out.get(finger, 0), depth)
        return out

    def _advance(
        self, theta, pose, finger, step, lower, upper, max_penetration, before, centre
    ) -> str | None:
        """Move ``finger`` by ``step`` (halved while too deep); its stop reason or None.

        A step that the limits clip to nothing, or after which the fingertip comes no closer
        to the object's centre (by :data:`PROGRESS_TOL`), ends the finger: ``"joint limit"``
        where one of the joints it moves sits at a limit, ``"no progress"`` otherwise.
        """
        for _ in range(HALVINGS):
            trial = np.clip(theta + step, lower, upper)
            moved = np.abs(trial - theta) >= PROGRESS_TOL
            if not moved.any():
                return "joint limit"
            deepest = self.finger_distances(trial, pose).get(finger, np.inf)
            if deepest >= -max_penetration:
                theta[:] = trial
                if deepest <= TOUCH_DISTANCE:
                    return None  # a link touches: the closing loop holds the joints behind it
                if self._tip_gap(finger, centre) > before - PROGRESS_TOL:
                    moving = step != 0
                    stuck = (theta[moving] <= lower[moving]) | (theta[moving] >= upper[moving])
                    return "joint limit" if stuck.any() else "no progress"
                return None
            step = step / 2.0
        return "contact"

    def _tip_gap(self, finger: int, centre: NDArray[np.float64]) -> float:
        """Distance (m) from ``finger``'s tip, as MuJoCo last placed it, to ``centre`` (world)."""
        kind, identifier = self._tips[finger]
        tip = self.data.site_xpos[identifier] if kind == "site" else self.data.xpos[identifier]
        return float(np.linalg.norm(tip - centre))

    def touching(self, theta: ArrayLike, palm_pose: ArrayLike) -> list[Contact]:
        """The contacts at most :data:`TOUCH_DISTANCE` apart (those a grasp is made of).

        Parameters
        ----------
        theta, palm_pose
            As for :meth:`contacts`.

        Returns
        -------
        list of Contact

        """
        return [c for c in self.contacts(theta, palm_pose) if c.distance <= TOUCH_DISTANCE]


@dataclass(frozen=True)
class Evaluation:
    """Everything graspkit says about one hand grasp in a scene.

    Attributes
    ----------
    grasp : HandGrasp
        The hand grasp (contacts as detected, J_h per link).
    closure : ClosureResult
        Exact-cone force closure with its certificate.
    epsilon : float
        ε (L1, exact cones, lower end of its bracket); 0 where not closure, NaN if undecided.
    hold : HoldResult
        Contact forces resisting gravity on the object and the joint torques they need.
    torque_limits : ndarray, shape (N, 2)
        Per independent joint, the torque range the file allows (±inf where it sets none).
    within_limits : ndarray of bool, shape (N,)
        Whether each hold torque fits its range (False everywhere when nothing holds).
    penetration : float
        The deepest penetration of any link into the object (m, ≥ 0).

    """

    grasp: HandGrasp
    closure: ClosureResult
    epsilon: float
    hold: HoldResult
    torque_limits: NDArray[np.float64]
    within_limits: NDArray[np.bool_]
    penetration: float

    @property
    def holds(self) -> bool:
        """Whether forces resist gravity with every joint torque within its limits."""
        return bool(self.hold.feasible and np.all(self.within_limits))


def torque_limits(scene: Scene) -> NDArray[np.float64]:
    """The torque range of each independent joint of the hand, from the model file.

    A joint's ``actuatorfrcrange`` (where ``actuatorfrclimited``) bounds the total actuator
    force on it; each actuator that drives the joint directly adds ``gear ×`` its
    ``forcerange`` (where force-limited) or, for a motor (fixed gain, no bias), ``gear × gain ×``
    its ``ctrlrange``. A joint whose actuators set no bound (tendon drives, position servos
    without a force range) is unbounded (±inf), and so is a joint with no actuator.

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    ndarray, shape (N, 2)
        Lower and upper torque per independent joint (``hand.joint_names``).

    """
    mj, model = scene._mj, scene.model
    out = np.tile([-np.inf, np.inf], (scene.hand.num_joints, 1))
    for index, name in enumerate(scene.hand.joint_names):
        joint = int(model.joint(name).id)
        low, high, bounded = 0.0, 0.0, False
        for actuator in range(model.nu):
            if model.actuator_trntype[actuator] != mj.mjtTrn.mjTRN_JOINT:
                continue
            if int(model.actuator_trnid[actuator, 0]) != joint:
                continue
            gear = float(model.actuator_gear[actuator, 0])
            motor = (
                model.actuator_gaintype[actuator] == mj.mjtGain.mjGAIN_FIXED
                and model.actuator_biastype[actuator] == mj.mjtBias.mjBIAS_NONE
            )
            if model.actuator_forcelimited[actuator]:
                span = gear * model.actuator_forcerange[actuator]
            elif motor and model.actuator_ctrllimited[actuator]:
                span = (
                    gear * model.actuator_gainprm[actuator, 0] * model.actuator_ctrlrange[actuator]
                )
            else:
                low, high, bounded = -np.inf, np.inf, True
                continue
            low, high, bounded = low + float(np.min(span)), high + float(np.max(span)), True
        if not bounded:
            low, high = -np.inf, np.inf
        if model.jnt_actfrclimited[joint]:
            low = max(low, float(model.jnt_actfrcrange[joint, 0]))
            high = min(high, float(model.jnt_actfrcrange[joint, 1]))
        out[index] = low, high
    return out


def evaluate(
    scene: Scene,
    theta: ArrayLike,
    palm_pose: ArrayLike,
    models: ContactModel | list[ContactModel],
    mass: float = 0.1,
    gravity: ArrayLike = (0.0, 0.0, -9.81),
) -> Evaluation:
    """Closure, ε, the hold against gravity and the torque limits of a hand grasp.

    Parameters
    ----------
    scene : Scene
    theta : array_like, shape (N,)
        The posture (usually :meth:`Scene.close`'s).
    palm_pose : array_like, shape (4, 4)
        The palm in the object frame.
    models : ContactModel or sequence of ContactModel
        The contacts' models.
    mass : float
        The object's mass (kg).
    gravity : array_like, shape (3,)
        Gravity in the object frame (m/s²).

    Returns
    -------
    Evaluation

    Raises
    ------
    InputError
        If no link touches the object, or an argument is invalid.

    """
    from graspkit.kinematics.handgrasp import HandGrasp
    from graspkit.statics.closure import force_closure
    from graspkit.statics.quality import epsilon

    grasp = HandGrasp.from_scene(scene, theta, palm_pose, models)
    closure = force_closure(grasp.grasp, cone="exact")
    weight = float(mass) * np.asarray(gravity, dtype=float)
    centre = scene.object.center_of_mass
    wrench = np.r_[weight, np.cross(centre, weight)]
    hold = grasp.hold(wrench)
    limits = torque_limits(scene)
    if hold.feasible:
        inside = (hold.torques >= limits[:, 0] - 1e-12) & (hold.torques <= limits[:, 1] + 1e-12)
    else:
        inside = np.zeros(scene.hand.num_joints, dtype=bool)
    deepest = max([0.0] + [-c.distance for c in scene.contacts(theta, palm_pose)])
    return Evaluation(
        grasp=grasp,
        closure=closure,
        epsilon=float(epsilon(grasp.grasp, cone="exact")),
        hold=hold,
        torque_limits=limits,
        within_limits=inside,
        penetration=deepest,
    )


def _closing_step(theta, tip, jacobian, columns, given, centre):
    """One finger's closing motion, scaled to :data:`CLOSE_STEP` (None when it is zero).

    By default the least-norm joint motion moving the tip point toward ``centre``: the tip's
    velocity is ``v = v_s + ω × p`` from its world spatial Jacobian (docs/conventions.md §12).
    """
    step = np.zeros_like(theta)
    if given is not None:
        step[columns] = given[columns]
    else:
        linear = jacobian[:3] - np.cross(tip, jacobian[3:].T).T
        step[columns] = np.linalg.pinv(linear[:, columns]) @ (centre - tip)
    size = np.max(np.abs(step))
    if not size > 0:
        return None
    return step * (CLOSE_STEP / size)


def _has(model: Any, kind: str, name: str) -> bool:
    try:
        getattr(model, kind)(name)
    except KeyError:
        return False
    return True


def _mark_hand_collision_geoms(spec: Any, palm: str) -> None:
    """Make the palm subtree's collision geoms collide with the object only (``contype`` 1).

    Geoms elsewhere (a floor, a table in a scene file) and visual-only geoms
    (``contype = conaffinity = 0``) take no part.
    """
    below = set()
    bodies = [spec.worldbody] if palm == "world" else [spec.body(palm)]
    while bodies:
        body = bodies.pop()
        below.add(body.name)
        bodies.extend(body.bodies)
    for geom in spec.geoms:
        if geom.parent.name in below and (geom.contype or geom.conaffinity):
            geom.contype, geom.conaffinity = 1, 0
        else:
            geom.contype, geom.conaffinity = 0, 0
