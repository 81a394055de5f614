"""DexGraspBench's grasp files, read and written (docs/conventions.md §13).

A benchmark grasp file is one ``.npy`` file holding a pickled dict: ``obj_path`` (the object's
folder), ``obj_scale``, ``obj_pose`` (7: position, quaternion w x y z), ``pregrasp_qpos``,
``grasp_qpos``, ``squeeze_qpos`` and optionally ``approach_qpos`` (``(T, 7 + J)``); a qpos is
the hand root's 7 free-joint values (the pose of the hand file's world frame) then the hand
file's hinge and slide joints in the file's order. The object folder holds
``urdf/meshes/convex_piece_*.obj`` (what the benchmark simulates), ``mesh/simplified.obj`` and
``info/simplified.json`` (``mass``, ``density``, ``scale``).

Files are read with a restricted unpickler that builds only NumPy arrays and plain Python
values, so a grasp file cannot run code.
"""

from __future__ import annotations

import functools
import io
import json
import pickle
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.geometry import spatial
from graspkit.geometry.objects import GraspObject, MeshObject, from_trimesh
from graspkit.kinematics.hand.hand import Hand
from graspkit.sim.protocol import DexGraspBench
from graspkit.tolerances import BASE_JOINT_ATOL, FILE_QPOS_ATOL
from graspkit.validation import check_nonnegative

STAGES = ("pregrasp", "grasp", "squeeze")
"""The postures of a benchmark grasp, in the order it replays them."""

OBJECT_MESH = Path("mesh") / "simplified.obj"
PIECES = Path("urdf") / "meshes"
INFO = Path("info") / "simplified.json"


@dataclass(frozen=True)
class BenchmarkGrasp:
    """A hand grasp as DexGraspBench stores it: a palm pose and three postures on an object.

    Attributes
    ----------
    hand : Hand
        The hand (its file's joint order is the files' qpos order).
    obj : GraspObject
        The object, in metres, in its own frame.
    palm_pose : ndarray, shape (4, 4)
        The palm in the object frame at the grasp (and the squeeze).
    pregrasp_palm_pose : ndarray, shape (4, 4)
        The palm in the object frame at the pre-grasp.
    pregrasp, grasp, squeeze : ndarray, shape (N,)
        The hand's independent joint values (``hand.joint_names``) of each stage.
    approach : ndarray or None, shape (T, 7 + J)
        The approach qpos, as the file holds it (arm settings only).
    obj_path : str
        The object's folder as the file names it.
    obj_scale : float
        The scale applied to the folder's meshes.
    obj_pose : ndarray, shape (7,)
        The object's pose in the benchmark's world (position, quaternion w x y z).
    file : Path or None
        Where the grasp was read from (None before it is written).
    file_qpos : dict of str to ndarray, optional
        The qpos arrays as the file held them; :meth:`qpos` returns these, bit for bit, while
        they agree with the poses and postures above (so read → write → read keeps the files'
        arrays exactly).
    obj_pieces : tuple of (vertices, faces), optional
        The convex pieces the benchmark simulates (the folder's ``urdf/meshes``, scaled); None:
        the object's own decomposition.
    obj_volume : float, optional
        The volume (m³) the benchmark's mass rule divides by (``mass / density`` of the
        folder's ``info/simplified.json``, at ``obj_scale``); None: the object's volume.

    """

    hand: Hand
    obj: GraspObject
    palm_pose: NDArray[np.float64]
    pregrasp_palm_pose: NDArray[np.float64]
    pregrasp: NDArray[np.float64]
    grasp: NDArray[np.float64]
    squeeze: NDArray[np.float64]
    approach: NDArray[np.float64] | None = None
    obj_path: str = ""
    obj_scale: float = 1.0
    obj_pose: NDArray[np.float64] = field(default_factory=lambda: np.r_[0.0, 0, 0, 1, 0, 0, 0])
    file: Path | None = None
    file_qpos: dict[str, NDArray[np.float64]] | None = field(default=None, compare=False)
    obj_pieces: tuple | None = field(default=None, compare=False, repr=False)
    obj_volume: float | None = None

    @classmethod
    def from_hand_grasp(
        cls,
        grasp: Any,
        pregrasp_distance: float = DexGraspBench.pregrasp_distance,
        pregrasp: NDArray[np.float64] | None = None,
        squeeze: NDArray[np.float64] | None = None,
    ) -> BenchmarkGrasp:
        """A scene's hand grasp staged as the benchmark stores one, for writing.

        The pre-grasp is the posture whose contacts are ``pregrasp_distance`` back along
        their normals (what :func:`graspkit.sim.evaluate` replays), the palm unchanged; the
        squeeze follows BODex's data, ``2·grasp − pregrasp``, clipped to the joint limits.
        A motion of its own (a search's, :meth:`HandSearchResult.records`) is given as
        ``pregrasp`` and ``squeeze`` instead.
        The benchmark's world is the scene's (the hand file's): the hand's root at the
        origin, the object where the scene puts it, so that :func:`graspkit.sim.evaluate`
        gives this grasp the hand grasp's answer.

        Parameters
        ----------
        grasp : HandGrasp
            Made by ``HandGrasp.from_scene``.
        pregrasp_distance : float
            How far (m) the pre-grasp backs each contact off.
        pregrasp, squeeze : ndarray, shape (N,), optional
            The pre-grasp and squeeze postures to store (within the joint limits); by default
            derived as above.

        Returns
        -------
        BenchmarkGrasp

        """
        from graspkit.kinematics.handgrasp import HandGrasp
        from graspkit.sim.postures import clip_to_limits, pregrasp_posture

        if not isinstance(grasp, HandGrasp) or grasp.scene is None:
            raise InputError("grasp: a HandGrasp made by HandGrasp.from_scene")
        distance = check_nonnegative(pregrasp_distance, "pregrasp_distance")
        object_pose = grasp.scene.object_pose(grasp.palm_pose)
        theta = np.asarray(grasp.theta, dtype=np.float64)
        if pregrasp is None:
            pre = pregrasp_posture(grasp, object_pose, distance)
        else:
            pre = grasp.hand.check_joint_limits(pregrasp, "pregrasp").copy()
        if squeeze is None:
            pressed = clip_to_limits(grasp.hand, 2.0 * theta - pre)
        else:
            pressed = grasp.hand.check_joint_limits(squeeze, "squeeze").copy()
        position = object_pose[:3, 3]
        quaternion = spatial.quaternion_from_rotation(object_pose[:3, :3])
        return cls(
            hand=grasp.hand,
            obj=grasp.scene.object,
            palm_pose=np.asarray(grasp.palm_pose, dtype=np.float64),
            pregrasp_palm_pose=np.asarray(grasp.palm_pose, dtype=np.float64),
            pregrasp=pre,
            grasp=theta,
            squeeze=pressed,
            obj_pose=np.concatenate([position, quaternion]),
        )

    @property
    def world_object(self) -> NDArray[np.float64]:
        """The object's pose in the benchmark's world, ``g_Wo`` (4 × 4, from ``obj_pose``)."""
        return pose_matrix(self.obj_pose, "obj_pose")

    def qpos(self, stage: str) -> NDArray[np.float64]:
        """The benchmark's qpos of ``stage``: root pose (7), then the file's joints.

        Parameters
        ----------
        stage : {"pregrasp", "grasp", "squeeze"}

        Returns
        -------
        ndarray, shape (7 + J,)

        """
        if stage not in STAGES:
            raise InputError(f"stage must be one of {', '.join(STAGES)}, got {stage!r}")
        palm = self.pregrasp_palm_pose if stage == "pregrasp" else self.palm_pose
        root = self.world_object @ palm @ spatial.inverse_transform(self.hand.base)
        quaternion = spatial.quaternion_from_rotation(root[:3, :3])
        joints = _file_joint_values(self.hand, getattr(self, stage))
        computed = np.concatenate([root[:3, 3], quaternion, joints])
        stored = (self.file_qpos or {}).get(stage)
        if stored is not None and _same_pose(stored, computed):
            return stored.copy()
        return computed


def pose_matrix(pose: NDArray[np.float64], name: str) -> NDArray[np.float64]:
    """The 4 × 4 transform of a benchmark pose ``(x, y, z, qw, qx, qy, qz)``.

    The quaternion is normalised (:func:`~graspkit.geometry.spatial.unit_quaternion`; a zero
    one is refused, naming ``name``).
    """
    quaternion = spatial.unit_quaternion(pose[3:7], name)
    return spatial.pose(spatial.rotation_from_quaternion(quaternion), pose[:3])


def _same_pose(stored: NDArray[np.float64], computed: NDArray[np.float64]) -> bool:
    """Whether two qpos agree to rounding (a quaternion and its negative are one rotation)."""
    if stored.shape != computed.shape:
        return False
    flipped = computed.copy()
    flipped[3:7] *= -1.0
    return any(np.max(np.abs(stored - c)) <= FILE_QPOS_ATOL for c in (computed, flipped))


def read_dexgraspbench(
    path: str | Path, hand: Hand, objects_root: str | Path | None = None
) -> list[BenchmarkGrasp]:
    """Read DexGraspBench grasp files: one ``.npy`` file or every one under a folder.

    Parameters
    ----------
    path : str or Path
        A grasp file, or a folder searched recursively for ``*.npy``.
    hand : Hand
        The hand the files were made for (``hand.load`` of its MJCF or URDF).
    objects_root : str or Path, optional
        What a relative ``obj_path`` is relative to; default the nearest folder above the file
        that holds it.

    Returns
    -------
    list of BenchmarkGrasp
        Sorted by file path, each with ``.file``.

    Raises
    ------
    InputError
        Naming the file and the key for a missing or malformed entry, a qpos whose length is
        not 7 plus the hand file's joints, base joints away from the hand's held values, or an
        object folder that cannot be found or loaded.

    """
    root = Path(path)
    if root.is_dir():
        files = sorted(root.rglob("*.npy"))
        if not files:
            raise InputError(f"{root}: holds no .npy grasp file")
    elif root.is_file():
        files = [root]
    else:
        raise InputError(f"{root}: no such grasp file or folder")
    joints = file_joints(hand)
    objects: dict[tuple[Path, float], GraspObject] = {}
    return [_read_one(file, hand, joints, objects_root, objects) for file in files]


def write_dexgraspbench(grasps: list[BenchmarkGrasp], folder: str | Path) -> list[Path]:
    """Write grasps as DexGraspBench files, with their objects' folders.

    Grasp ``k`` goes to ``FOLDER/graspdata/<object>/<k>.npy``; each object, once, to
    ``FOLDER/objects/<object>/`` in the benchmark's layout (its convex pieces from CoACD for a
    mesh, the primitive itself otherwise; ``scale`` 1: the files' ``obj_scale`` is 1).

    Parameters
    ----------
    grasps : list of BenchmarkGrasp
    folder : str or Path
        Created if missing.

    Returns
    -------
    list of Path
        The grasp files, in the order of ``grasps``.

    """
    out = Path(folder)
    written, names = [], {}
    for index, grasp in enumerate(grasps):
        if not isinstance(grasp, BenchmarkGrasp):
            raise InputError(f"grasps[{index}]: a sim.BenchmarkGrasp, got {type(grasp).__name__}")
        key = id(grasp.obj)
        if key not in names:
            names[key] = f"object{len(names):03d}"
            _write_object(grasp.obj, out / "objects" / names[key])
        target = out / "graspdata" / names[key] / f"{index:05d}.npy"
        target.parent.mkdir(parents=True, exist_ok=True)
        document = {
            "obj_path": str((out / "objects" / names[key]).resolve()),
            "obj_scale": np.float64(1.0),
            "obj_pose": np.asarray(grasp.obj_pose, dtype=np.float64),
            **{f"{stage}_qpos": grasp.qpos(stage) for stage in STAGES},
        }
        if grasp.approach is not None:
            document["approach_qpos"] = np.asarray(grasp.approach, dtype=np.float64)
        np.save(target, document, allow_pickle=True)
        written.append(target)
    return written


def file_joints(hand: Hand) -> list[str]:
    """The hand file's hinge and slide joints, in the file's order (the qpos after the root).

    Read once per file version (:func:`_hinges_and_slides`): every stage's qpos of every grasp
    asks for it.
    """
    if hand.source is None:
        raise InputError("hand: a Hand loaded from a file (hand.load or a shipped model)")
    source = Path(hand.source)
    stamp = source.stat()
    return list(_hinges_and_slides(str(source), stamp.st_mtime_ns, stamp.st_size))


@functools.lru_cache(maxsize=32)
def _hinges_and_slides(source: str, mtime_ns: int, size: int) -> tuple[str, ...]:
    """:func:`file_joints` of the file ``source`` as it is at ``mtime_ns`` and ``size``."""
    import mujoco

    from graspkit.kinematics._mujoco_warnings import caught_warnings
    from graspkit.kinematics.hand.loader import model_spec

    with caught_warnings(mujoco):
        model = model_spec(source).compile()
    kinds = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    return tuple(
        mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        for j in range(model.njnt)
        if int(model.jnt_type[j]) in kinds
    )


def _file_joint_values(hand: Hand, theta: NDArray[np.float64]) -> NDArray[np.float64]:
    """Every file joint's value: the fingers' from ``theta``, the base joints' held values."""
    values = dict(hand.base_joints)
    values.update(hand.file_positions(theta))
    return np.array([values.get(name, 0.0) for name in file_joints(hand)], dtype=np.float64)


class _ArraysOnly(pickle.Unpickler):
    """An unpickler that builds NumPy arrays, dtypes and plain values, and nothing else."""

    ALLOWED: ClassVar[frozenset[tuple[str, str]]] = frozenset(
        {
            ("numpy.core.multiarray", "_reconstruct"),
            ("numpy._core.multiarray", "_reconstruct"),
            ("numpy.core.multiarray", "scalar"),
            ("numpy._core.multiarray", "scalar"),
            ("numpy", "ndarray"),
            ("numpy", "dtype"),
            ("builtins", "dict"),
            ("builtins", "list"),
            ("builtins", "tuple"),
            ("builtins", "str"),
            ("builtins", "float"),
            ("builtins", "int"),
            ("collections", "OrderedDict"),
        }
    )

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) not in self.ALLOWED:
            raise pickle.UnpicklingError(f"refusing to build {module}.{name}")
        return super().find_class(module, name)


def _load_document(file: Path) -> dict:
    """The dict a benchmark ``.npy`` file holds, built without running code."""
    try:
        with file.open("rb") as stream:
            version = np.lib.format.read_magic(stream)
            header = (
                np.lib.format.read_array_header_1_0
                if version == (1, 0)
                else np.lib.format.read_array_header_2_0
            )
            shape, _, dtype = header(stream)
            payload = stream.read()
        if dtype != np.dtype(object) or shape != ():
            raise ValueError(f"holds a {dtype} array of shape {shape}, not a pickled dict")
        document = _ArraysOnly(io.BytesIO(payload)).load()
    except (OSError, ValueError, EOFError, pickle.UnpicklingError, AttributeError) as exc:
        raise InputError(f"{file}: not a DexGraspBench grasp file ({exc})") from exc
    if isinstance(document, np.ndarray) and document.shape == ():
        document = document.item()
    if not isinstance(document, dict):
        raise InputError(f"{file}: not a DexGraspBench grasp file (no dict inside)")
    return document


def _read_one(
    file: Path,
    hand: Hand,
    joints: list[str],
    objects_root: str | Path | None,
    objects: dict,
) -> BenchmarkGrasp:
    document = _load_document(file)
    size = 7 + len(joints)

    def array(key: str, shape: tuple[int, ...]) -> NDArray[np.float64]:
        if key not in document:
            raise InputError(f"{file}: {key}: missing")
        try:
            value = np.asarray(document[key], dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InputError(f"{file}: {key}: not an array of numbers") from exc
        if value.shape != shape or not np.all(np.isfinite(value)):
            raise InputError(
                f"{file}: {key}: expected {shape} finite numbers (7 root values and the "
                f"{len(joints)} joints of {hand.source.name}), got shape {value.shape}"
            )
        return value

    stages = {stage: array(f"{stage}_qpos", (size,)) for stage in STAGES}
    obj_pose = array("obj_pose", (7,))
    scale = float(array("obj_scale", ()))
    if not scale > 0.0:
        raise InputError(f"{file}: obj_scale: must be positive, got {scale}")
    name = document.get("obj_path")
    if not isinstance(name, str):
        raise InputError(f"{file}: obj_path: expected the object folder's path")
    folder = _object_folder(file, name, objects_root)
    if (folder, scale) not in objects:
        objects[(folder, scale)] = _read_object(folder, scale, file)
    obj, pieces, volume = objects[(folder, scale)]
    approach = None
    if "approach_qpos" in document:
        approach = np.asarray(document["approach_qpos"], dtype=np.float64)
    to_object = spatial.inverse_transform(pose_matrix(obj_pose, f"{file}: obj_pose"))
    palms, thetas = {}, {}
    for stage, qpos in stages.items():
        root = pose_matrix(qpos[:7], f"{file}: {stage}_qpos: root")
        palms[stage] = to_object @ root @ hand.base
        thetas[stage] = _theta(hand, joints, qpos[7:], file, stage)
    return BenchmarkGrasp(
        hand=hand,
        obj=obj,
        palm_pose=palms["grasp"],
        pregrasp_palm_pose=palms["pregrasp"],
        pregrasp=thetas["pregrasp"],
        grasp=thetas["grasp"],
        squeeze=thetas["squeeze"],
        approach=approach,
        obj_path=name,
        obj_scale=scale,
        obj_pose=obj_pose,
        file=file,
        file_qpos=stages,
        obj_pieces=pieces,
        obj_volume=volume,
    )


def _theta(
    hand: Hand, joints: list[str], values: NDArray, file: Path, stage: str
) -> NDArray[np.float64]:
    """The hand's independent joint values from the file's joint values."""
    by_name = dict(zip(joints, values.tolist(), strict=True))
    for name, held in hand.base_joints.items():
        if name in by_name and abs(by_name[name] - held) > BASE_JOINT_ATOL:
            raise InputError(
                f"{file}: {stage}_qpos: base joint {name!r} is {by_name[name]:g}, the hand holds "
                f"it at {held:g}; load the hand with base_joints={{{name!r}: {by_name[name]:g}}}"
            )
    return np.array([by_name[name] for name in hand.joint_names], dtype=np.float64)


def _object_folder(file: Path, name: str, objects_root: str | Path | None) -> Path:
    candidate = Path(name)
    if candidate.is_absolute():
        if candidate.is_dir():
            return candidate
        raise InputError(f"{file}: obj_path: no folder {name!r}")
    bases = [Path(objects_root)] if objects_root is not None else file.resolve().parents
    for base in bases:
        if (base / candidate).is_dir():
            return base / candidate
    where = f"under {objects_root}" if objects_root is not None else "above the file"
    raise InputError(f"{file}: obj_path: no folder {name!r} {where}; give objects_root")


def _read_object(
    folder: Path, scale: float, file: Path
) -> tuple[GraspObject, tuple | None, float | None]:
    """A benchmark folder's object, scaled, with the pieces it simulates and its rule's volume.

    The object is the simplified mesh (else the convex pieces joined).
    """
    import trimesh

    mesh_file = folder / OBJECT_MESH
    files = sorted((folder / PIECES).glob("convex_piece_*.obj"))
    try:
        parts = [trimesh.load(p, force="mesh") for p in files]
        for part in parts:
            part.apply_scale(scale)
        if mesh_file.is_file():
            mesh = trimesh.load(mesh_file, force="mesh").copy()
            mesh.apply_scale(scale)
        elif parts:
            mesh = trimesh.util.concatenate(parts)
        else:
            raise InputError(f"{file}: obj_path: {folder} holds neither {OBJECT_MESH} nor pieces")
    except (ValueError, OSError) as exc:
        raise InputError(f"{file}: obj_path: {folder}: cannot read the mesh ({exc})") from exc
    pieces = tuple((np.asarray(p.vertices), np.asarray(p.faces)) for p in parts) or None
    return from_trimesh(mesh, repair=True), pieces, _info_volume(folder, scale, file)


def _info_volume(folder: Path, scale: float, file: Path) -> float | None:
    """The volume the benchmark's mass rule divides by (None without ``info/simplified.json``).

    ``mass / density × (scale / s)³`` with the file's ``mass``, ``density`` and scale ``s``.
    """
    info_file = folder / INFO
    if not info_file.is_file():
        return None
    try:
        info = json.loads(info_file.read_text(encoding="utf-8"))
        volume = float(info["mass"]) / float(info["density"]) * (scale / float(info["scale"])) ** 3
    except (OSError, ValueError, KeyError, TypeError, ZeroDivisionError) as exc:
        raise InputError(
            f"{file}: obj_path: {info_file}: no mass, density and scale ({exc})"
        ) from exc
    if not (np.isfinite(volume) and volume > 0.0):
        raise InputError(f"{file}: obj_path: {info_file}: mass / density must be positive")
    return volume


def _write_object(obj: GraspObject, folder: Path) -> None:
    """``obj`` in the benchmark's object layout, in metres (scale 1, density 1)."""
    import trimesh

    from graspkit.scene.decomposition import convex_pieces

    if isinstance(obj, MeshObject):
        mesh = obj.mesh
        pieces = convex_pieces(obj)
    else:
        mesh = _primitive_mesh(obj)
        pieces = [mesh]
    (folder / PIECES).mkdir(parents=True, exist_ok=True)
    (folder / OBJECT_MESH).parent.mkdir(parents=True, exist_ok=True)
    (folder / INFO).parent.mkdir(parents=True, exist_ok=True)
    mesh.export(folder / OBJECT_MESH)
    for k, piece in enumerate(pieces):
        vertices, faces = (piece.vertices, piece.faces) if hasattr(piece, "faces") else piece
        trimesh.Trimesh(vertices, faces).export(folder / PIECES / f"convex_piece_{k:03d}.obj")
    info = {
        "gravity_center": [float(v) for v in obj.center_of_mass],
        "scale": 1.0,
        "density": 1.0,
        "mass": float(mesh.volume),
    }
    (folder / INFO).write_text(json.dumps(info), encoding="utf-8")


def _primitive_mesh(obj: GraspObject) -> Any:
    """A triangle mesh of a sphere, box or cylinder (fine enough for the benchmark's pieces)."""
    import trimesh

    from graspkit.geometry.objects import Box, Cylinder, Sphere

    if isinstance(obj, Sphere):
        return trimesh.creation.icosphere(4, obj.r)
    if isinstance(obj, Box):
        return trimesh.creation.box(obj.extents)
    if isinstance(obj, Cylinder):
        return trimesh.creation.cylinder(obj.r, obj.h, sections=64)
    raise InputError(f"obj: no mesh for {type(obj).__name__}")
