"""Tiny grasp datasets in the layout of the datasets issue, with graspkit's real labels.

``_manifest.json`` (objects with ``id``, ``center_of_mass`` and ``size``) and one Parquet file
per object under ``data/<id>/part-00000.parquet``, rows of the dataset schema's columns that
:mod:`graspkit.learn.data` reads: random grasps (``synthesis.random_grasps``) labelled by
``force_closure`` with exact cones.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

import graspkit as gk
from graspkit import synthesis
from graspkit.dataset.layout import MANIFEST


def write_dataset(
    folder: Path,
    objects: dict,
    fingers: int = 3,
    count: int = 200,
    model: str = "hard",
    mu: float = 0.5,
    gamma: float | None = None,
    seed: int = 0,
    success: bool = False,
) -> Path:
    """Write ``count`` labelled random grasps of each object (a dict id -> GraspObject)."""
    contact = gk.contact_model(model, mu=mu, gamma=gamma)
    folder.mkdir(parents=True, exist_ok=True)
    entries = []
    for index, (name, obj) in enumerate(objects.items()):
        points, normals = synthesis.random_grasps(obj, fingers, count, seed + index)
        grasp = gk.Grasp.from_normals(points, normals, contact, obj.center_of_mass)
        status = gk.force_closure(grasp, cone="exact", margin="bound").status
        vectors = pa.list_(pa.list_(pa.float64(), 3))
        columns = {
            "object": pa.array([name] * count),
            "grasp": pa.array(np.arange(count), pa.int64()),
            "positions": pa.array(points.tolist(), vectors),
            "normals": pa.array(normals.tolist(), vectors),
            "model": pa.array([model] * count),
            "mu": pa.array(np.full(count, getattr(contact, "mu", 0.0))),
            "torsional": pa.array(np.full(count, getattr(contact, "gamma", np.nan))),
            "closure": pa.array([s.name.lower() for s in status]),
            "sim_success": pa.array(
                [bool(v) for v in np.random.default_rng(seed).random(count) < 0.5]
                if success
                else [None] * count,
                pa.bool_(),
            ),
        }
        part = folder / "data" / name / "part-00000.parquet"
        part.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(pa.table(columns), part)
        entries.append(
            {
                "id": name,
                "center_of_mass": [float(x) for x in obj.center_of_mass],
                "size": float(obj.max_radius),
            }
        )
    (folder / MANIFEST).write_text(json.dumps({"objects": entries}), encoding="utf-8")
    return folder
