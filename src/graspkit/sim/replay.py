"""``sim.evaluate``: does a grasp hold in MuJoCo under the protocol? (docs/conventions.md §13).

Both kinds of grasp press with an internal force: the contact forces ``x`` of ``G x = 0``
(``contact_forces`` with zero load and ``max_margin`` over linearised cones), scaled so that
the largest normal force is ``grip_force`` (equal normal pushes of ``grip_force`` where no
internal force exists).

A hand grasp (:meth:`HandGrasp.from_scene`) is replayed by its hand: the pre-grasp posture
moves each contact back by ``pregrasp_distance`` along its normal (the least-norm joint motion
whose contact points' normal speeds are all ``−1``, from the contacts' link Jacobians, scaled,
and clipped to the joint limits; halved while any link penetrates the object); the grasp
targets are the grasp's own posture; the squeeze targets add the servo commands whose
generalised forces apply those contact forces at the contact points (``Σ J_iᵀ f_i``, least
squares over the servos: :meth:`HandWorld.squeeze`). A grasp of point contacts on an object
becomes spheres that start ``pregrasp_distance`` out along each normal, touch at the contact,
and then press: each sphere's servo target moves by ``f_i / finger_stiffness``.

Every grasp is replayed once per disturbance from a fresh reset. Batches run in a pool of
processes (``concurrent.futures``, started once and kept; each process builds a world once per
object, hand and protocol and reuses it, one MjData each); the result does not depend on how
many workers there are. Worker processes start by ``spawn``, which runs the main script again;
a script that calls in from its top level without an ``if __name__ == "__main__":`` guard would
start workers without end, so such a call runs here instead, with one warning
(:func:`run_here`).
"""

from __future__ import annotations

import ast
import hashlib
import os
import pickle
import sys
import warnings
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.geometry.objects import GraspObject, MeshObject
from graspkit.kinematics.handgrasp import HandGrasp
from graspkit.scene import convex_pieces
from graspkit.sim.benchmark_files import STAGES, BenchmarkGrasp
from graspkit.sim.hand_world import HandWorld
from graspkit.sim.postures import clip_to_limits, pregrasp_posture
from graspkit.sim.protocol import DexGraspBench, SimResult
from graspkit.sim.worlds import PointWorld, Target, trials
from graspkit.statics.forces import contact_forces
from graspkit.statics.grasp import Grasp
from graspkit.tolerances import SQUEEZE_FORCE_ATOL, SURFACE_CONTACT_ATOL
from graspkit.validation import check_seed

__all__ = ["evaluate", "squeeze_forces"]


WORLD_CACHE = 8
"""Worlds a process keeps (the most recently used), so that repeated calls reuse them."""

_WORLDS: dict[str, Any] = {}
"""Per process: the worlds built so far, by the digest of their recipe."""

_POOL: list = []
"""The pool of worker processes, kept between calls: ``[(size, executor)]`` or empty."""

_WARNED: dict = {}
"""The warnings registry of :func:`run_here`: each script line is warned about once."""


def _is_main_test(test: ast.expr) -> bool:
    """Whether ``test`` is ``__name__ == "__main__"`` (either way round)."""
    if not (isinstance(test, ast.Compare) and len(test.ops) == 1):
        return False
    sides = [test.left, *test.comparators]
    names = [s.id for s in sides if isinstance(s, ast.Name)]
    texts = [s.value for s in sides if isinstance(s, ast.Constant)]
    return isinstance(test.ops[0], ast.Eq) and names == ["__name__"] and texts == ["__main__"]


def run_here(what: str, workers: int) -> bool:
    """Whether work meant for ``workers`` processes must run in this process instead.

    A worker started by ``spawn`` (and Dask's, and ``forkserver``'s) first runs the main
    script again as ``__mp_main__``. That is harmless behind ``if __name__ == "__main__":``,
    but a call made from the script's top level outside such a block would run again in every
    worker, which then starts workers of its own: Python refuses, and the pool breaks. So when
    this call comes from the main script's top-level code outside the guard, the work runs
    here, and a warning (once per script line) says how to get the workers back. A main
    script that is not a file (``python -`` reads it from standard input, ``__file__`` is
    ``<stdin>``) cannot be run again by a worker at all: its work runs here too, with a warning.

    Parameters
    ----------
    what : str
        The call, as the warning names it (``"sim.evaluate"``).
    workers : int
        The processes it would have used.

    Returns
    -------
    bool
        True for a script without the guard around the call, or one that is not a file;
        False otherwise (a guarded script, a module, an interactive session or notebook,
        whose ``__main__`` has no file).

    """
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if main is None or path is None:
        return False
    if not Path(path).is_file():
        warnings.warn(
            f"{what} runs in this process, not in {workers} worker processes: they would run "
            f"the main script {path} again, which is not a file",
            UserWarning,
            stacklevel=3,
        )
        return True
    line = None
    frame = sys._getframe(1)
    while frame is not None:  # the outermost frame of the script's top-level code
        if frame.f_globals is vars(main) and frame.f_code.co_name == "<module>":
            line = frame.f_lineno
        frame = frame.f_back
    if line is None:
        return False
    try:
        tree = ast.parse(Path(path).read_bytes())
    except (OSError, SyntaxError, ValueError):
        return False
    guards = [n for n in ast.walk(tree) if isinstance(n, ast.If) and _is_main_test(n.test)]
    if any(n.lineno <= line <= (n.end_lineno or n.lineno) for n in guards):
        return False
    warnings.warn_explicit(
        f"{what} runs in this process, not in {workers} worker processes: each would run "
        f'{path} again from its top; put its work under `if __name__ == "__main__":` to use '
        "them",
        UserWarning,
        path,
        line,
        registry=_WARNED,
    )
    return True


class _Task(NamedTuple):
    """One grasp to replay: its world's recipe, the protocol and the stages' postures."""

    recipe: int
    protocol: DexGraspBench
    postures: list[NDArray]
    """Pre-grasp and grasp (and a squeeze the grasp gives): joint values, or sphere centres."""
    object_pose: NDArray
    """The object in the world (4 × 4)."""
    press: tuple | None
    """For ``squeeze="internal_force"``: the contacts' links, points and forces (world)."""
    bases: list[NDArray] | None
    """A hand's base pose (7) at the pre-grasp, grasp and squeeze; None for point contacts."""


def _world(key: str, recipe: tuple, protocol: DexGraspBench) -> Any:
    """The world of ``recipe`` (kind, object, hand or contact models), built once per process."""
    if key not in _WORLDS:
        kind, target, other, *pieces = recipe
        if kind == "hand":
            _WORLDS[key] = HandWorld(other, target, protocol, *pieces)
        else:
            _WORLDS[key] = PointWorld(target, other, protocol)
        while len(_WORLDS) > WORLD_CACHE:
            _WORLDS.pop(next(iter(_WORLDS)))
    _WORLDS[key] = _WORLDS.pop(key)  # the most recently used last
    return _WORLDS[key]


def _run_job(key: str, recipe: tuple, tasks: list[_Task], stop: bool) -> list[tuple]:
    """Replay a chunk of grasps that share one world."""
    return [_run(_world(key, recipe, task.protocol), task, stop) for task in tasks]


def _staging(world: Any, task: _Task) -> tuple[NDArray, NDArray, list[Target]]:
    """A task's start (``qpos`` at the pre-grasp), its grasp ``qpos`` and the stage targets."""
    protocol, postures, object_pose = task.protocol, task.postures, task.object_pose
    if isinstance(world, HandWorld):
        bases = task.bases
        start, touching = (
            world.qpos(theta, object_pose, base)
            for theta, base in zip(postures[:2], bases[:2], strict=True)
        )
        if len(postures) == 3:  # the grasp's own squeeze
            squeezing = world.controls(world.qpos(postures[2], object_pose, bases[2]))
        elif protocol.squeeze == "bodex":  # 2·grasp − pregrasp, within the joint limits
            pressed = clip_to_limits(world.hand, 2.0 * postures[1] - postures[0])
            squeezing = world.controls(world.qpos(pressed, object_pose, bases[2]))
        else:
            squeezing = world.squeeze(touching, *task.press)
        targets = [
            (world.controls(start), bases[0]),
            (world.controls(touching), bases[1]),
            (squeezing, bases[2]),
        ]
        if protocol.setting == "tabletop":  # the lift: the palm rises, the fingers hold
            lifted = bases[2].copy()
            lifted[2] += protocol.lift_height
            targets.append((squeezing, lifted))
        return start, touching, targets
    start = world.qpos(postures[0], object_pose)
    touching = world.qpos(postures[1], object_pose)
    if protocol.squeeze == "bodex":  # the spheres' targets: 2·grasp − pregrasp
        postures = [postures[0], postures[1], 2.0 * postures[1] - postures[0]]
    return start, touching, [(p.ravel(), None) for p in postures]


def _run(world: Any, task: _Task, stop: bool) -> tuple[NDArray, NDArray, float, str]:
    """Replay one grasp: (displacements, rotations, penetration, pair).

    Every load, or with ``stop`` the loads until the first one it fails under.
    """
    protocol = task.protocol
    count = len(protocol.loads)
    start, _, targets = _staging(world, task)
    penetration, pair = world.penetration(start)
    if penetration > protocol.max_penetration:  # refused, as the benchmark refuses
        return np.full(count, np.nan), np.full(count, np.nan), penetration, pair
    moved, turned = trials(world, start, targets, protocol.loads, stop_at_failure=stop)
    return moved, turned, penetration, ""


def _noise(protocol: DexGraspBench, seed: int, count: int) -> NDArray[np.float64]:
    """Per grasp, the random shift (m) of the object's start."""
    if protocol.pose_noise == 0:
        return np.zeros((count, 3))
    # One stream per grasp: a grasp's shift does not depend on the size of its batch.
    streams = (np.random.default_rng([seed, index]) for index in range(count))
    return np.array([stream.normal(0.0, protocol.pose_noise, 3) for stream in streams])


IDENTITY_BASE = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
"""The base pose of a scene's hand grasp: the scene's world is the hand file's."""


def _hand_tasks(grasps: list, protocol: DexGraspBench, shifts: NDArray):
    """The tasks of hand grasps: scene grasps (:class:`HandGrasp`) and benchmark grasps."""
    recipes: list[tuple] = []
    keys: dict[tuple, int] = {}
    tasks = []
    for grasp, shift in zip(grasps, shifts, strict=True):
        if isinstance(grasp, BenchmarkGrasp):
            task = _benchmark_task(grasp, protocol, recipes, keys)
        else:
            task = _scene_task(grasp, protocol, recipes, keys)
        task.object_pose[:3, 3] += shift
        tasks.append(task)
    return recipes, tasks


def _recipe(recipes: list, keys: dict, recipe: tuple, key: tuple) -> int:
    """The index of a world's recipe, added the first time ``key`` is seen."""
    if key not in keys:
        keys[key] = len(recipes)
        recipes.append(recipe)
    return keys[key]


def _scene_task(grasp: HandGrasp, protocol: DexGraspBench, recipes: list, keys: dict) -> _Task:
    scene = grasp.scene
    index = _recipe(recipes, keys, ("hand", scene.object, scene.hand), (id(scene),))
    object_pose = scene.object_pose(grasp.palm_pose)
    pre = pregrasp_posture(grasp, object_pose, protocol.pregrasp_distance)
    press = None
    if protocol.squeeze == "internal_force":
        rotations = np.asarray(grasp.grasp.rotations)[None]
        forces = _pressing_forces(grasp.grasp, rotations, protocol)[0]
        points = np.array([c.position for c in grasp.scene_contacts])
        press = (
            [c.body for c in grasp.scene_contacts],
            points @ object_pose[:3, :3].T + object_pose[:3, 3],
            forces @ object_pose[:3, :3].T,
        )
    bases = [IDENTITY_BASE] * 3
    return _Task(index, protocol, [pre, grasp.theta], object_pose.copy(), press, bases)


def _benchmark_task(
    grasp: BenchmarkGrasp, protocol: DexGraspBench, recipes: list, keys: dict
) -> _Task:
    if protocol.squeeze == "internal_force":
        raise InputError(
            "protocol.squeeze='internal_force' needs a grasp's contacts: a BenchmarkGrasp "
            "replays its own squeeze posture (use the default squeeze)"
        )
    pieces = None if grasp.obj_pieces is None else list(grasp.obj_pieces)
    recipe = ("hand", grasp.obj, grasp.hand, pieces, grasp.obj_volume)
    index = _recipe(recipes, keys, recipe, (id(grasp.hand), id(grasp.obj)))
    object_pose = grasp.world_object
    postures = [grasp.pregrasp, grasp.grasp, grasp.squeeze]
    bases = [grasp.qpos(stage)[:7] for stage in STAGES]
    return _Task(index, protocol, postures, object_pose, None, bases)


def _check_on_surface(grasp: Grasp, obj: GraspObject) -> None:
    """Refuse point contacts farther than SURFACE_CONTACT_ATOL from ``obj``'s surface.

    The replay puts a fingertip at each contact point: one off the surface would start in the
    air (or deep inside) and the simulation would answer another grasp than the one given.
    """
    points = np.asarray(grasp.positions).reshape(-1, 3)
    nearest, _ = obj.closest(points)
    gaps = np.linalg.norm(points - nearest, axis=-1)
    worst = int(np.argmax(gaps))
    if gaps[worst] > SURFACE_CONTACT_ATOL:
        which = np.unravel_index(worst, (*grasp.batch_shape, grasp.num_contacts))
        where = ", ".join(str(int(i)) for i in which)
        raise InputError(
            f"grasp: contact [{where}] lies {1e3 * gaps[worst]:.3g} mm from obj's surface "
            f"(at most {1e3 * SURFACE_CONTACT_ATOL:g} mm); point contacts must be on the object "
            "they are simulated on"
        )


def _point_tasks(grasp: Grasp, obj: GraspObject, protocol: DexGraspBench, shifts: NDArray):
    positions = np.asarray(grasp.positions).reshape(-1, grasp.num_contacts, 3)
    rotations = np.asarray(grasp.rotations).reshape(-1, grasp.num_contacts, 3, 3)
    forces = _pressing_forces(grasp, rotations, protocol)
    recipes = [("point", obj, tuple(grasp.models))]
    tasks = []
    radius, back = protocol.finger_radius, protocol.pregrasp_distance
    for points, frames, pushes, shift in zip(positions, rotations, forces, shifts, strict=True):
        normals = frames[:, :, 2]
        touching = points - radius * normals
        pose = np.eye(4)
        pose[:3, 3] = shift
        postures = [
            touching - back * normals,
            touching,
            touching + pushes / protocol.finger_stiffness,
        ]
        tasks.append(_Task(0, protocol, postures, pose, None, None))
    return recipes, tasks


def squeeze_forces(grasp: Grasp, protocol: DexGraspBench) -> NDArray[np.float64]:
    """The squeeze's contact forces, contact frames, ``(m, Σ m_i)`` for ``m`` grasps.

    The internal force of ``contact_forces`` (zero load, ``max_margin``, linearised cones)
    scaled to a peak normal force of ``grip_force``; equal normal pushes where none exists.
    Torsional components are zero: no servo turns a contact about its normal (module
    docstring).
    """
    unloaded = np.zeros(grasp.wrench_dim)
    found = contact_forces(grasp, unloaded, objective="max_margin", cone="linear")
    size = int(np.sum(grasp.sizes))
    forces = np.zeros((int(np.prod(grasp.batch_shape)), size))
    if found.forces is not None:
        forces[:] = np.asarray(found.forces).reshape(-1, size)
    solved = np.all(np.isfinite(forces), axis=1)  # a grasp without forces: equal pushes
    normal = np.zeros(size, dtype=bool)
    normal[np.asarray(grasp.normal_components)] = True
    column = 0
    for model in grasp.models:
        for component in model.columns(False):
            if component >= 3:
                forces[:, column] = 0.0
            column += 1
    for row, ok in zip(forces, solved, strict=True):
        largest = float(np.max(row[normal])) if ok else 0.0
        if largest > SQUEEZE_FORCE_ATOL:
            row *= protocol.grip_force / largest
        else:
            row[:] = 0.0
            row[normal] = protocol.grip_force
    return forces


def _pressing_forces(grasp: Grasp, rotations: NDArray, protocol: DexGraspBench) -> NDArray:
    """Per grasp and contact, the force (world, N) its sphere presses with (module docstring)."""
    count, k = rotations.shape[:2]
    forces = squeeze_forces(grasp, protocol)
    local = np.zeros((count, k, 3))
    column = 0
    for i, model in enumerate(grasp.models):
        for component in model.columns(False):
            if component < 3:
                local[:, i, component] = forces[:, column]
            column += 1
    return np.einsum("bkij,bkj->bki", rotations, local)


def evaluate(
    grasp: HandGrasp | BenchmarkGrasp | Sequence[HandGrasp | BenchmarkGrasp] | Grasp,
    obj: GraspObject | None = None,
    protocol: DexGraspBench | None = None,
    *,
    seed: int = 0,
    workers: int | None = None,
    stop_at_failure: bool = False,
) -> SimResult:
    """Whether grasps hold in MuJoCo under the protocol's disturbances (module docstring).

    Parameters
    ----------
    grasp : HandGrasp, BenchmarkGrasp, sequence of them, or Grasp
        Hand grasps made by :meth:`HandGrasp.from_scene` (the object is their scene's; the
        scene's world is the benchmark's), benchmark grasps (:func:`read_dexgraspbench`:
        their palm poses, postures and object as the files give them), or a grasp (or batch)
        of point contacts on ``obj``.
    obj : GraspObject, optional
        The object of a point-contact grasp, in the grasp's object frame.
    protocol : DexGraspBench, optional
        The parameters (default ``DexGraspBench()``).
    seed : int
        Seed of the protocol's random start (``pose_noise``); the result is deterministic.
    workers : int, optional
        Processes for a batch (default: one per core, at most one per grasp; 1 runs here).
    stop_at_failure : bool
        Stop a grasp's loads at the first it fails under (the later loads' displacement and
        rotation NaN): ``success`` is the same, found sooner.

    Returns
    -------
    SimResult
        ``success`` of the batch shape (``()`` for one grasp; ``(m,)`` for m hand grasps),
        ``displacement`` and ``rotation`` with a last axis of one entry per load (NaN for a
        refused grasp), ``refused`` and ``refusal`` naming the pair that penetrates.

    Raises
    ------
    InputError
        For a hand grasp not made from a scene, a point grasp without its object (or in the
        tabletop setting), a planar grasp, a benchmark grasp with
        ``squeeze="internal_force"``, or invalid arguments.

    """
    protocol = DexGraspBench() if protocol is None else protocol
    if not isinstance(protocol, DexGraspBench):
        raise InputError(f"protocol: a sim.DexGraspBench, got {type(protocol).__name__}")
    seed = check_seed(seed)
    if isinstance(grasp, Grasp):
        if not isinstance(obj, GraspObject):
            raise InputError("obj: a point-contact grasp needs its object (an objects object)")
        if grasp.planar:
            raise InputError("grasp: a planar grasp cannot be simulated in 3-D")
        if protocol.setting == "tabletop":
            raise InputError(
                "protocol.setting='tabletop' lifts a hand by its palm; point contacts have none"
            )
        _check_on_surface(grasp, obj)
        shape = grasp.batch_shape
        count = int(np.prod(shape)) if shape else 1
        recipes, tasks = _point_tasks(grasp, obj, protocol, _noise(protocol, seed, count))
    else:
        single = isinstance(grasp, HandGrasp | BenchmarkGrasp)
        if not single and (isinstance(grasp, str) or not isinstance(grasp, Sequence)):
            raise InputError(
                "grasp: a HandGrasp, a BenchmarkGrasp, a sequence of them, or a Grasp; got "
                f"{type(grasp).__name__}"
            )
        grasps = [grasp] if single else list(grasp)
        for index, item in enumerate(grasps):
            scene_grasp = isinstance(item, HandGrasp) and item.scene is not None
            if not (scene_grasp or isinstance(item, BenchmarkGrasp)):
                raise InputError(
                    f"grasp[{index}]: a HandGrasp made by HandGrasp.from_scene, a "
                    "BenchmarkGrasp, or a Grasp"
                )
        if obj is not None:
            raise InputError(
                "obj: a hand grasp's object is its scene's (or file's); leave obj out"
            )
        if not grasps:
            raise InputError("grasp: an empty sequence of hand grasps")
        shape = () if single else (len(grasps),)
        recipes, tasks = _hand_tasks(grasps, protocol, _noise(protocol, seed, len(grasps)))
    for recipe in recipes:  # decompose meshes here once: the workers read the cache
        if isinstance(recipe[1], MeshObject) and (len(recipe) < 4 or recipe[3] is None):
            convex_pieces(recipe[1])
    outcomes = _map(recipes, tasks, workers, bool(stop_at_failure))
    moved = np.array([o[0] for o in outcomes]).reshape(*shape, -1)
    turned = np.array([o[1] for o in outcomes]).reshape(*shape, -1)
    penetration = np.array([o[2] for o in outcomes]).reshape(shape)
    refusal = np.array([o[3] for o in outcomes], dtype=str).reshape(shape)
    refused = penetration > protocol.max_penetration
    with np.errstate(invalid="ignore"):
        held = (moved < protocol.max_displacement) & (turned < protocol.max_rotation)
    success = np.all(held, axis=-1) & ~refused
    return SimResult(success, moved, turned, penetration, refused, refusal)


def _map(
    recipes: list[tuple], tasks: list[_Task], workers: int | None, stop: bool = False
) -> list[tuple]:
    """Run the tasks here (one worker, one task, or :func:`run_here`) or in the pool, in order.

    The tasks of one world go in chunks (a few per worker), each with its recipe and the
    recipe's digest, so that a worker builds a world once and keeps it (:data:`WORLD_CACHE`);
    the pool itself stays up between calls.
    """
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise InputError(f"workers must be a positive integer, got {workers!r}")
    size = min(workers or os.cpu_count() or 1, len(tasks))
    protocol = tasks[0].protocol
    keys = [hashlib.sha256(pickle.dumps((r, protocol))).hexdigest() for r in recipes]
    if size <= 1 or run_here("sim.evaluate", size):
        return [_run(_world(keys[t.recipe], recipes[t.recipe], protocol), t, stop) for t in tasks]
    if not _POOL or _POOL[0][0] != size:
        if _POOL:
            _POOL.pop()[1].shutdown()
        _POOL.append((size, ProcessPoolExecutor(size, mp_context=get_context("spawn"))))
    pool = _POOL[0][1]
    jobs = []
    for index, recipe in enumerate(recipes):
        mine = [position for position, task in enumerate(tasks) if task.recipe == index]
        step = max(1, -(-len(mine) // (2 * size)))
        for start in range(0, len(mine), step):
            chunk = mine[start : start + step]
            future = pool.submit(_run_job, keys[index], recipe, [tasks[p] for p in chunk], stop)
            jobs.append((chunk, future))
    out: list[tuple] = [()] * len(tasks)
    for chunk, future in jobs:
        for position, outcome in zip(chunk, future.result(), strict=True):
            out[position] = outcome
    return out
