"""The row schema of a grasp dataset, in one place (docs/conventions.md §15).

One row per grasp. Contacts are in the object frame (the mesh file's), normals point into the
object (§3). Every metric is a float64 and NaN where it could not be decided (an inconclusive
closure test, an ε bracket that did not close), never a made-up 0; the hand columns are null
for point grasps and ``sim_success`` is null unless the run simulated.
"""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import MissingExtraError


def pyarrow() -> Any:
    """Import pyarrow, or say which extra provides it.

    Returns
    -------
    module
        ``pyarrow``.

    Raises
    ------
    MissingExtraError
        Without pyarrow (the ``dataset`` extra).

    """
    try:
        import pyarrow as pa
    except ImportError as exc:
        raise MissingExtraError("dataset", "pyarrow", "grasp datasets") from exc
    return pa


METRICS = (
    "epsilon_exact",
    "epsilon_linear",
    "epsilon_linf",
    "min_friction",
    "volume",
    "sigma_min",
    "isotropy",
)
"""The metric columns, in schema order (float64, NaN where undecided)."""


def schema() -> Any:
    """The Arrow schema of every partition (docs/conventions.md §15).

    Returns
    -------
    pyarrow.Schema
        ``object``, ``grasp``, ``positions``, ``normals``, ``model``, ``mu``, ``torsional``,
        ``closure``, the :data:`METRICS`, ``links``, ``posture``, ``palm_pose`` (16 values,
        row-major), ``pregrasp``, ``squeeze``, ``penetration`` and ``sim_success``.

    """
    pa = pyarrow()
    vectors = pa.list_(pa.list_(pa.float64(), 3))
    return pa.schema(
        [
            ("object", pa.string()),
            ("grasp", pa.int64()),
            ("positions", vectors),
            ("normals", vectors),
            ("model", pa.string()),
            ("mu", pa.float64()),
            ("torsional", pa.float64()),
            ("closure", pa.string()),
            *[(name, pa.float64()) for name in METRICS],
            ("links", pa.list_(pa.string())),
            ("posture", pa.list_(pa.float64())),
            ("palm_pose", pa.list_(pa.float64(), 16)),
            ("pregrasp", pa.list_(pa.float64())),
            ("squeeze", pa.list_(pa.float64())),
            ("penetration", pa.float64()),
            ("sim_success", pa.bool_()),
        ]
    )


def vectors(values: list[NDArray[np.float64]]) -> Any:
    """A ``list<fixed_size_list<float64, 3>>`` column from one ``(k_i, 3)`` array per row.

    Parameters
    ----------
    values : list of ndarray, shape (k_i, 3)
        Contact points or normals of each grasp.

    Returns
    -------
    pyarrow.ListArray

    """
    pa = pyarrow()
    counts = np.array([len(v) for v in values], dtype=np.int32)
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
    flat = np.concatenate([np.asarray(v, dtype=float).reshape(-1) for v in values])
    inner = pa.FixedSizeListArray.from_arrays(pa.array(flat, pa.float64()), 3)
    return pa.ListArray.from_arrays(pa.array(offsets), inner)


def table(columns: dict[str, Any]) -> Any:
    """A table of the schema from its columns; a column left out is all null.

    Parameters
    ----------
    columns : dict of str to array_like or pyarrow.Array
        Column name to values, all of one length; ``object`` must be given.

    Returns
    -------
    pyarrow.Table
        The columns in schema order, cast to their types.

    """
    pa = pyarrow()
    fields = schema()
    length = len(columns["object"])
    arrays = []
    for field in fields:
        value = columns.get(field.name)
        if value is None:
            arrays.append(pa.nulls(length, field.type))
        elif isinstance(value, pa.Array):
            arrays.append(value.cast(field.type))
        else:
            arrays.append(pa.array(value, field.type))
    return pa.Table.from_arrays(arrays, schema=fields)


def _digest_array(array: Any, sink: Any) -> None:
    """Feed one column's values (not its buffers' layout) to ``sink``."""
    pa = pyarrow()
    sink.update(np.asarray(array.is_null(), dtype=bool).tobytes())
    kind = array.type
    if pa.types.is_list(kind) or pa.types.is_fixed_size_list(kind):
        lengths = array.value_lengths().fill_null(0)
        sink.update(np.asarray(lengths, dtype=np.int64).tobytes())
        _digest_array(array.flatten(), sink)
    elif pa.types.is_string(kind):
        sink.update("\0".join(text or "" for text in array.to_pylist()).encode("utf-8"))
    elif pa.types.is_boolean(kind):
        sink.update(np.asarray(array.fill_null(False), dtype=bool).tobytes())
    else:
        sink.update(np.asarray(array.fill_null(0), dtype=kind.to_pandas_dtype()).tobytes())


def digest(data: Any) -> str:
    """SHA-256 of a table's column names and values, independent of chunks and buffers.

    Types are not part of it (Parquet renames the item field of lists): check the schema
    separately.

    Parameters
    ----------
    data : pyarrow.Table
        The table (its schema metadata is not part of the digest).

    Returns
    -------
    str
        The hexadecimal digest: equal for tables with equal names and values (NaN bit
        patterns included), whatever their chunking or how they were read.

    """
    sink = hashlib.sha256()
    for name, column in zip(data.column_names, data.columns, strict=True):
        sink.update(f"{name}\0".encode())
        _digest_array(column.combine_chunks(), sink)
    return sink.hexdigest()
