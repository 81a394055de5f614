"""Tables out: CSV, JSON or Parquet, chosen by the file's suffix. No mathematics here.

Every command that writes a table (``rank``, ``roll``, ``sample``, ``search``) writes it through
:func:`write_table`, so ``--out`` takes the same three formats everywhere:

- ``.csv``: a header row, then one row per record; a value that is not computable is an empty
  cell; ``metadata`` is not written.
- ``.json``: ``{"metadata": {...}, "columns": [...], "rows": [{column: value}, ...]}``; a
  value that is not computable is ``null``.
- ``.parquet`` (the ``parquet`` extra, pyarrow): one column per column, ``metadata`` in the
  file's key-value metadata; non-finite values stay NaN.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from graspkit.errors import InputError, MissingExtraError
from graspkit.io.format import is_computable, json_number

TABLE_SUFFIXES = (".csv", ".json", ".parquet")
"""The formats of ``--out`` wherever a table is written."""


def _pyarrow():
    """Import pyarrow and pyarrow.parquet, or say which extra provides them."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:
        raise MissingExtraError("parquet", "pyarrow", "writing Parquet (--out *.parquet)") from exc
    return pa, pq


def check_output(
    path: str, option: str = "--out", suffixes: tuple[str, ...] = TABLE_SUFFIXES
) -> Path:
    """Check, before any work is done, that ``path`` can be written as one of ``suffixes``.

    Parameters
    ----------
    path : str
        The file to write.
    option : str
        The option or field that named it, for messages.
    suffixes : tuple of str
        Accepted suffixes (lower case, with the dot).

    Returns
    -------
    Path
        The path.

    Raises
    ------
    InputError
        If the suffix is not accepted, the directory does not exist, or the path is a directory.
    MissingExtraError
        For ``.parquet`` without pyarrow (the ``parquet`` extra).

    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in suffixes:
        raise InputError(f"{option} must end in {', '.join(suffixes)}, got {str(path)!r}")
    parent = target.parent
    if not parent.is_dir():
        raise InputError(f"{option}: directory {str(parent)!r} does not exist (for {str(path)!r})")
    if target.is_dir():
        raise InputError(f"{option}: {str(path)!r} is a directory")
    try:  # a real write: permissions, read-only mounts and root alike
        with tempfile.TemporaryFile(dir=parent):
            pass
    except OSError as exc:
        raise InputError(
            f"{option}: cannot write in {str(parent)!r} ({exc.strerror or exc})"
        ) from exc
    if target.exists() and not os.access(target, os.W_OK):
        raise InputError(f"{option}: {str(path)!r} exists and is not writable")
    if suffix == ".parquet":
        _pyarrow()
    return target


def _cell(value: Any) -> Any:
    """A CSV or JSON cell: numbers as numbers, not computable ones as None."""
    if isinstance(value, str | bool | np.bool_) or value is None:
        return bool(value) if isinstance(value, np.bool_) else value
    if isinstance(value, int | np.integer):
        return int(value)
    return json_number(value)


def write_table(
    path: str,
    columns: dict[str, ArrayLike | list],
    metadata: dict[str, Any] | None = None,
    option: str = "--out",
) -> None:
    """Write equal-length ``columns`` as a CSV, JSON or Parquet table (module docstring).

    Parameters
    ----------
    path : str
        Output file; its suffix picks the format.
    columns : dict of str to array_like
        Column name to values, all of one length.
    metadata : dict, optional
        Key-value pairs describing the table (JSON and Parquet only).
    option : str
        The option that named the path, for messages.

    Raises
    ------
    InputError
        If the suffix is not ``.csv``, ``.json`` or ``.parquet``, or the file cannot be written.
    MissingExtraError
        For Parquet without pyarrow.

    """
    target = check_output(path, option)
    suffix = target.suffix.lower()
    names = list(columns)
    values = [list(np.asarray(columns[name]).tolist()) for name in names]
    lengths = {len(v) for v in values}
    if len(lengths) > 1:
        raise InputError(f"columns must have one length, got {sorted(lengths)}")
    info = {key: _cell(value) for key, value in (metadata or {}).items()}
    try:
        if suffix == ".parquet":
            pa, pq = _pyarrow()
            table = pa.table({name: np.asarray(columns[name]) for name in names})
            table = table.replace_schema_metadata({k: str(v) for k, v in info.items()})
            pq.write_table(table, str(target))
        elif suffix == ".json":
            rows = [
                dict(zip(names, map(_cell, row), strict=True)) for row in zip(*values, strict=True)
            ]
            document = {"metadata": info, "columns": names, "rows": rows}
            target.write_text(json.dumps(document, allow_nan=False), encoding="utf-8")
        else:
            with target.open("w", newline="", encoding="utf-8") as stream:
                writer = csv.writer(stream)
                writer.writerow(names)
                for row in zip(*values, strict=True):
                    writer.writerow([_csv(value) for value in row])
    except OSError as exc:
        raise InputError(f"{option}: cannot write {str(path)!r} ({exc.strerror or exc})") from exc


def _csv(value: Any) -> str:
    """A CSV cell: floats with 12 significant digits, not computable ones empty."""
    if isinstance(value, bool | str):
        return str(value)
    if isinstance(value, int):
        return str(value)
    return f"{value:.12g}" if is_computable(value) else ""


def grasp_columns(
    points: np.ndarray, normals: np.ndarray, metrics: dict[str, np.ndarray]
) -> dict[str, np.ndarray]:
    """The columns of a grasp table: ``grasp``, ``p{i}_{x,y,z}``, ``n{i}_{x,y,z}``, metrics.

    Parameters
    ----------
    points, normals : ndarray, shape (N, k, 3)
        Contact points and inward normals of N grasps of k contacts.
    metrics : dict of str to ndarray, shape (N,)
        Per-grasp values, appended in order.

    Returns
    -------
    dict of str to ndarray
        Column name to values.

    """
    columns: dict[str, np.ndarray] = {"grasp": np.arange(len(points))}
    for i in range(points.shape[1]):
        for axis, name in enumerate("xyz"):
            columns[f"p{i}_{name}"] = points[:, i, axis]
        for axis, name in enumerate("xyz"):
            columns[f"n{i}_{name}"] = normals[:, i, axis]
    columns.update(metrics)
    return columns
