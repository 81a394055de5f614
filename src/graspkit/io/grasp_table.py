"""Grasp tables out: one row per grasp with its contacts and metrics, as Parquet (pyarrow)."""

from __future__ import annotations

import numpy as np

from graspkit.errors import InputError


def write_grasp_table(
    path: str,
    points: np.ndarray,
    normals: np.ndarray,
    metrics: dict[str, np.ndarray],
    **metadata: float,
) -> None:
    """Write ``(N, k, 3)`` contacts, inward normals and per-grasp metrics to a Parquet file.

    Columns: ``grasp``, ``p{i}_{x,y,z}``, ``n{i}_{x,y,z}`` per contact i, then each metric;
    ``metadata`` (μ, torque scale, …) goes into the file's key-value metadata.

    Raises
    ------
    ImportError
        Without pyarrow: install the ``parquet`` extra.
    InputError
        If the path does not end in ``.parquet`` or cannot be written.

    """
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:
        raise ImportError(
            "writing Parquet needs pyarrow: pip install 'graspkit[parquet]'"
        ) from exc
    if not str(path).endswith(".parquet"):
        raise InputError(f"--out must end in .parquet, got {path!r}")
    columns: dict[str, np.ndarray] = {"grasp": np.arange(len(points))}
    for i in range(points.shape[1]):
        for axis, name in enumerate("xyz"):
            columns[f"p{i}_{name}"] = points[:, i, axis]
            columns[f"n{i}_{name}"] = normals[:, i, axis]
    columns.update(metrics)
    table = pa.table(columns)
    table = table.replace_schema_metadata({k: str(v) for k, v in metadata.items()})
    try:
        pq.write_table(table, path)
    except OSError as exc:
        raise InputError(f"--out: cannot write {path!r} ({exc})") from exc
