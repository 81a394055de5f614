"""Partitions of a dataset: one chunk of one object's grasps, made, written and checked.

A partition is the unit of work and of storage (docs/conventions.md §15): chunk ``c`` of object
``o`` (its index in the manifest) holds grasps ``c·chunk … c·chunk + count − 1`` of that object,
drawn from ``numpy.random.default_rng([seed, o, c])``, so its rows depend on neither the number
of workers nor the order in which partitions run. It lives in
``DIR/data/<object id>/part-<c:05d>.parquet``, written under a temporary name that starts with
a dot in the same folder and renamed into place (:func:`os.replace`, atomic), with its row
count and the SHA-256 of its values (:func:`graspkit.dataset.schema.digest`) in the Parquet
file's key-value metadata. A partition counts as done only when its file reads back with that
row count and digest; anything else (a truncated file, a leftover temporary one) is redone.
"""

from __future__ import annotations

import functools
import os
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from graspkit.dataset.layout import DATA, TEMPORARY, partition_name, temporary
from graspkit.dataset.manifest import Parameters
from graspkit.dataset.schema import digest, pyarrow, schema, table, vectors

PARTITION_KEY = b"graspkit.partition"
ROWS_KEY = b"graspkit.rows"
DIGEST_KEY = b"graspkit.sha256"


@dataclass(frozen=True)
class Partition:
    """One chunk of one object's grasps.

    Attributes
    ----------
    object_id : str
        The object's id (its mesh's stem).
    object_index : int
        Its index in the manifest's objects (part of the seed).
    chunk : int
        The chunk's index (part of the seed).
    start : int
        Index of its first grasp within the object.
    count : int
        Grasps to draw (point grasps) or the hand search's budget (hand grasps).
    source : Path
        The mesh file.
    path : Path
        The partition's Parquet file.

    """

    object_id: str
    object_index: int
    chunk: int
    start: int
    count: int
    source: Path
    path: Path

    @property
    def name(self) -> str:
        """``<object id>/<chunk>``, the partition's name in its file's metadata."""
        return f"{self.object_id}/{self.chunk}"


def layout(folder: Path, objects: list[tuple[str, Path]], parameters: Parameters) -> list:
    """Every partition of a dataset, object by object, chunk by chunk.

    Parameters
    ----------
    folder : Path
        The dataset's folder.
    objects : list of (str, Path)
        Id and mesh file of each object, in the manifest's order.
    parameters : Parameters
        The run's parameters (``per_object``, ``chunk``).

    Returns
    -------
    list of Partition

    """
    return [
        Partition(
            object_id,
            index,
            chunk,
            chunk * parameters.chunk,
            parameters.count(chunk),
            source,
            folder / DATA / object_id / partition_name(chunk),
        )
        for index, (object_id, source) in enumerate(objects)
        for chunk in range(parameters.chunks)
    ]


@functools.lru_cache(maxsize=8)
def load_object(path: Path) -> Any:
    """The mesh at ``path`` as every partition sees it (``repair=True``), cached per process.

    Repairs are recorded in the manifest, so their warnings are not repeated here.

    Parameters
    ----------
    path : Path
        The mesh file.

    Returns
    -------
    MeshObject

    """
    from graspkit.errors import MeshRepairWarning
    from graspkit.geometry.objects import load

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshRepairWarning)
        return load(path, repair=True)


@functools.lru_cache(maxsize=2)
def _scene(hand: str, path: Path) -> Any:
    """The hand (a shipped model or a file) and the object in one scene, cached per process."""
    from graspkit.kinematics import hand as hands
    from graspkit.scene import Scene

    loaded = hands.models.load(hand) if hand in hands.models.names() else hands.load(hand)
    return Scene(loaded, load_object(path))


def _model(parameters: Parameters) -> Any:
    from graspkit.statics.contact import contact_model

    return contact_model(parameters.model, parameters.mu, parameters.gamma, where="model")


def metrics(grasp: Any, scale: float, edges: int) -> dict[str, Any]:
    """Closure and every metric column of a batch of grasps (docs/conventions.md §15).

    Parameters
    ----------
    grasp : Grasp
        A batch ``(n,)`` of grasps with the object's centre of mass as their centre.
    scale : float
        Torque scale λ (the object's size).
    edges : int
        Edges of the linearised cones.

    Returns
    -------
    dict of str to ndarray, shape (n,)
        ``closure`` (``"closure"``, ``"not_closure"`` or ``"inconclusive"``: the lower-case name
        of the :class:`~graspkit.ClosureStatus` of exact-cone force closure) and the
        :data:`~graspkit.dataset.schema.METRICS`, NaN where undecided.

    """
    from graspkit.statics import quality
    from graspkit.statics.closure import force_closure

    closure = force_closure(grasp, cone="exact", margin="bound")
    return {
        "closure": [status.name.lower() for status in np.atleast_1d(closure.status)],
        "epsilon_exact": quality.epsilon(grasp, "L1", cone="exact", torque_scale=scale),
        "epsilon_linear": quality.epsilon(grasp, "L1", edges=edges, torque_scale=scale),
        "epsilon_linf": quality.epsilon(grasp, "Linf", edges=edges, torque_scale=scale),
        "min_friction": quality.min_friction(grasp),
        "volume": quality.volume(grasp, "L1", edges=edges, torque_scale=scale),
        "sigma_min": quality.min_singular(grasp, scale),
        "isotropy": quality.isotropy(grasp, scale),
    }


def _common(part: Partition, parameters: Parameters, model: Any, rows: int) -> dict[str, Any]:
    """The columns every row of a partition shares."""
    return {
        "object": [part.object_id] * rows,
        "model": [parameters.model] * rows,
        "mu": np.full(rows, float(getattr(model, "mu", 0.0))),
        "torsional": np.full(rows, float(getattr(model, "gamma", np.nan))),
    }


def point_rows(part: Partition, parameters: Parameters, rng: np.random.Generator) -> Any:
    """The rows of a partition of point grasps.

    Parameters
    ----------
    part : Partition
        Which grasps.
    parameters : Parameters
        The run's parameters.
    rng : numpy.random.Generator
        The partition's generator (:func:`generator`).

    Returns
    -------
    pyarrow.Table

    """
    from graspkit import synthesis
    from graspkit.statics.grasp import Grasp

    obj = load_object(part.source)
    model = _model(parameters)
    points, normals = synthesis.random_grasps(obj, parameters.fingers, part.count, rng)
    grasp = Grasp.from_normals(points, normals, model, obj.center_of_mass)
    columns = _common(part, parameters, model, part.count)
    columns.update(metrics(grasp, obj.max_radius, parameters.edges))
    columns["grasp"] = np.arange(part.start, part.start + part.count)
    columns["positions"] = vectors(list(points))
    columns["normals"] = vectors(list(normals))
    if parameters.simulate:
        from graspkit import sim

        seed = int(rng.integers(2**31))
        columns["sim_success"] = np.atleast_1d(
            sim.evaluate(grasp, obj, seed=seed, workers=1).success
        )
    return table(columns)


def hand_rows(part: Partition, parameters: Parameters, rng: np.random.Generator) -> Any:
    """The rows of a partition of hand grasps: one hand search with the partition's budget.

    Parameters
    ----------
    part : Partition
        Which object and budget (``count``, also the most grasps kept).
    parameters : Parameters
        The run's parameters (``hand`` set).
    rng : numpy.random.Generator
        The partition's generator (:func:`generator`); it seeds the search.

    Returns
    -------
    pyarrow.Table
        One row per grasp the search kept, best first (contacts on any link).

    """
    from graspkit.statics.grasp import Grasp
    from graspkit.synthesis import hand_search

    scene = _scene(str(parameters.hand), part.source)
    obj = scene.object
    model = _model(parameters)
    seed = int(rng.integers(2**31))
    # Every kept candidate, unsimulated (settle=False): the rows are what the search finds,
    # and --simulate labels them; dropping the ones whose staging fails would bias the labels.
    found = hand_search(
        scene, budget=part.count, seed=seed, top=part.count, models=model, settle=False
    )
    if not found.grasps:
        return schema().empty_table()
    rows = len(found.grasps)
    per_grasp = [
        metrics(
            Grasp(g.grasp.positions[None], g.grasp.rotations[None], model, obj.center_of_mass),
            obj.max_radius,
            parameters.edges,
        )
        for g in found.grasps
    ]
    columns = _common(part, parameters, model, rows)
    columns.update(
        {
            name: np.concatenate([np.atleast_1d(m[name]) for m in per_grasp])
            for name in per_grasp[0]
        }
    )
    columns["grasp"] = np.arange(part.start, part.start + rows)
    columns["positions"] = vectors([g.grasp.positions for g in found.grasps])
    columns["normals"] = vectors([g.grasp.rotations[:, :, 2] for g in found.grasps])
    columns["links"] = [[c.body for c in g.scene_contacts] for g in found.grasps]
    columns["posture"] = [list(theta) for theta in found.thetas]
    columns["palm_pose"] = [list(pose.ravel()) for pose in found.palm_poses]
    columns["pregrasp"] = [list(theta) for theta in found.pregrasps]
    columns["squeeze"] = [list(theta) for theta in found.squeezes]
    columns["penetration"] = np.asarray(found.penetration, dtype=float)
    if parameters.simulate:  # each grasp's own motion, as the benchmark replays its files
        from graspkit import sim

        seed = int(rng.integers(2**31))
        success = sim.evaluate(found.records(), seed=seed, workers=1).success
        columns["sim_success"] = np.atleast_1d(success)
    return table(columns)


def generator(parameters: Parameters, part: Partition) -> np.random.Generator:
    """The partition's random generator: ``default_rng([seed, object index, chunk index])``.

    Parameters
    ----------
    parameters : Parameters
        The run's parameters (``seed``).
    part : Partition
        The partition.

    Returns
    -------
    numpy.random.Generator

    """
    return np.random.default_rng([parameters.seed, part.object_index, part.chunk])


def write(data: Any, part: Partition) -> None:
    """Write a partition's rows atomically: a temporary file in its folder, then a rename.

    Parameters
    ----------
    data : pyarrow.Table
        The rows.
    part : Partition
        Where they go (``part.path``).

    """
    import pyarrow.parquet as pq

    part.path.parent.mkdir(parents=True, exist_ok=True)
    stamped = data.replace_schema_metadata(
        {
            PARTITION_KEY: part.name.encode(),
            ROWS_KEY: str(data.num_rows).encode(),
            DIGEST_KEY: digest(data).encode(),
        }
    )
    writing = temporary(part.path)
    try:
        pq.write_table(stamped, writing)
        os.replace(writing, part.path)
    finally:
        writing.unlink(missing_ok=True)


def make(part: Partition, parameters: Parameters) -> dict[str, Any]:
    """Compute and write one partition; what runs on a Dask worker (or in process).

    Parameters
    ----------
    part : Partition
        The partition.
    parameters : Parameters
        The run's parameters.

    Returns
    -------
    dict
        ``name``, ``count`` (grasps drawn or search budget), ``rows`` and ``seconds`` (the
        time it took where it ran).

    """
    began = time.perf_counter()
    rng = generator(parameters, part)
    rows = hand_rows if parameters.hand is not None else point_rows
    data = rows(part, parameters, rng)
    write(data, part)
    seconds = time.perf_counter() - began
    return {"name": part.name, "count": part.count, "rows": data.num_rows, "seconds": seconds}


def rows_if_complete(part: Partition, parameters: Parameters) -> int | None:
    """The row count of a partition whose file is complete and intact, else None.

    Complete: the file reads as Parquet with the dataset's schema, its metadata names this
    partition, its rows are as many as the metadata says (exactly ``count`` for point grasps,
    at most ``count`` for hand grasps) and their digest is the one recorded.

    Parameters
    ----------
    part : Partition
        The partition.
    parameters : Parameters
        The run's parameters.

    Returns
    -------
    int or None

    """
    import pyarrow.parquet as pq

    pa = pyarrow()
    if not part.path.is_file():
        return None
    try:
        data = pq.read_table(part.path)
    except (OSError, ValueError, pa.ArrowException):
        return None
    meta = data.schema.metadata or {}
    try:
        rows = int(meta.get(ROWS_KEY, b"-1"))
    except ValueError:
        return None
    expected = rows == part.count if parameters.hand is None else 0 <= rows <= part.count
    intact = (
        meta.get(PARTITION_KEY) == part.name.encode()
        and expected
        and data.num_rows == rows
        and data.schema.remove_metadata().equals(schema())
        and meta.get(DIGEST_KEY) == digest(data).encode()
    )
    return rows if intact else None


def remove_temporaries(folder: Path) -> int:
    """Delete partial files that an interrupted run left (their names hold :data:`TEMPORARY`).

    Parameters
    ----------
    folder : Path
        The dataset's folder.

    Returns
    -------
    int
        How many were deleted.

    """
    leftovers = list((folder / DATA).glob(f"*/.*{TEMPORARY}*"))
    for path in leftovers:
        path.unlink(missing_ok=True)
    return len(leftovers)


def read_rows(paths: list[Path]) -> Any:
    """The rows of the given partition files, in that order, as one table.

    Parameters
    ----------
    paths : list of Path
        Partition files.

    Returns
    -------
    pyarrow.Table
        Of the dataset's schema, without the files' metadata.

    """
    import pyarrow.parquet as pq

    pa = pyarrow()
    parts = [pq.read_table(path).replace_schema_metadata(None) for path in paths]
    return pa.concat_tables(parts) if parts else schema().empty_table()
