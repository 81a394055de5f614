"""Training examples read from a grasp dataset's Parquet rows (docs/conventions.md §15, §16).

A dataset is a folder with ``_manifest.json`` (per object its ``id`` and ``center_of_mass``) and
its rows under ``data/<object>/part-*.parquet``, one row per grasp. The labels are graspkit's
own exact ones: the ``closure`` status of the row (exact cones; independent of any torque
scale), ``sim_success`` where the dataset was simulated, and ε with exact cones at the default
torque scale (§8), recomputed from the row's contacts because the dataset stores ε at the
object's size. An undecided label is NaN and takes no part in training or evaluation.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from graspkit.dataset.layout import MANIFEST, PARTS
from graspkit.errors import InputError, MissingExtraError
from graspkit.learn.features import WIDTH, contact_rows, model_scalars
from graspkit.statics import quality
from graspkit.statics.contact import contact_model
from graspkit.statics.grasp import Grasp

COLUMNS = ("object", "positions", "normals", "model", "mu", "torsional", "closure", "sim_success")
"""The columns read."""


@dataclass(frozen=True)
class LabelledGrasps:
    """Contact rows and labels of a dataset's grasps, padded to the most contacts.

    Attributes
    ----------
    rows : ndarray of float32, shape (N, K, WIDTH)
        :func:`~graspkit.learn.features.contact_rows` of each grasp, zero past its contacts.
    mask : ndarray of bool, shape (N, K)
        Which rows are contacts.
    closure : ndarray, shape (N,)
        1 for force closure, 0 for not, NaN where undecided (exact cones).
    epsilon : ndarray, shape (N,)
        ε, L1, exact cones, default torque scale; NaN where undecided.
    success : ndarray, shape (N,)
        Simulated success (1 or 0), NaN where not simulated.
    objects : ndarray of str, shape (N,)
        The object of each grasp.
    grasps : list of (Grasp, ndarray)
        The grasps as batched :class:`~graspkit.Grasp` objects, one per group of rows with the
        same contact count and models, with the row indices of each.
    source : str
        The dataset's folder, as given to :func:`read`.

    """

    rows: NDArray[np.float32]
    mask: NDArray[np.bool_]
    closure: NDArray[np.float64]
    epsilon: NDArray[np.float64]
    success: NDArray[np.float64]
    objects: NDArray[np.str_]
    grasps: list[tuple[Grasp, NDArray[np.intp]]]
    source: str = ""

    def __len__(self) -> int:
        return int(self.rows.shape[0])

    def subset(self, keep: NDArray[np.bool_]) -> LabelledGrasps:
        """The examples where ``keep`` is true (``grasps`` restricted likewise).

        Parameters
        ----------
        keep : ndarray of bool, shape (N,)
            Which examples.

        Returns
        -------
        LabelledGrasps

        """
        where = np.flatnonzero(keep)
        renumber = np.full(len(self), -1)
        renumber[where] = np.arange(where.size)
        groups = []
        for grasp, index in self.grasps:
            inside = keep[index]
            if np.any(inside):
                groups.append((grasp[np.flatnonzero(inside)], renumber[index[inside]]))
        return LabelledGrasps(
            self.rows[where],
            self.mask[where],
            self.closure[where],
            self.epsilon[where],
            self.success[where],
            self.objects[where],
            groups,
            self.source,
        )


def _pyarrow() -> Any:
    try:
        import pyarrow.dataset as ds
    except ImportError as exc:
        raise MissingExtraError("parquet", "pyarrow", "reading a grasp dataset") from exc
    return ds


def _manifest(folder: Path) -> dict[str, NDArray[np.float64]]:
    """Centre of mass of each object of the dataset's manifest."""
    path = folder / MANIFEST
    try:
        found = json.loads(path.read_text(encoding="utf-8"))
        return {
            str(entry["id"]): np.asarray(entry["center_of_mass"], dtype=float)
            for entry in found["objects"]
        }
    except FileNotFoundError as exc:
        raise InputError(f"dataset: {str(folder)!r} holds no {MANIFEST}") from exc
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f"dataset: {str(path)!r} is not a dataset manifest ({exc})") from exc


def _vectors(column: Any) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """Values ``(Σ k_i, 3)`` and per-row counts ``k_i`` of a list-of-3-vectors column."""
    lists = column.combine_chunks()
    counts = np.asarray(lists.value_lengths(), dtype=np.intp)
    flat = np.asarray(lists.flatten().flatten(), dtype=float)
    return flat.reshape(-1, 3), counts


def read(path: str | Path) -> LabelledGrasps:
    """Read a dataset's grasps and label them for learning.

    Parameters
    ----------
    path : str or Path
        The dataset's folder (``_manifest.json`` and ``data/<object>/part-*.parquet``).

    Returns
    -------
    LabelledGrasps
        Every row, in file order.

    Raises
    ------
    InputError
        Naming the folder: no manifest, no rows, a row of an object the manifest lacks, or a
        row whose contacts or model are invalid.
    MissingExtraError
        Without pyarrow.

    """
    ds = _pyarrow()
    folder = Path(path)
    if not folder.is_dir():
        raise InputError(f"dataset: {str(folder)!r} is not a folder")
    centers = _manifest(folder)
    files = sorted(str(p) for p in folder.glob(PARTS))
    if not files:
        raise InputError(f"dataset: {str(folder)!r} holds no rows ({PARTS})")
    try:
        table = ds.dataset(files, format="parquet").to_table(columns=list(COLUMNS))
    except (OSError, ValueError) as exc:  # pyarrow's errors derive from these
        raise InputError(f"dataset: cannot read the rows of {str(folder)!r} ({exc})") from exc
    objects = np.asarray(table.column("object").to_pylist(), dtype=str)
    unknown = sorted(set(objects) - set(centers))
    if unknown:
        raise InputError(
            f"dataset: {str(folder)!r} has rows of {unknown[0]!r}, not in its manifest"
        )
    positions, counts = _vectors(table.column("positions"))
    normals, _ = _vectors(table.column("normals"))
    return _examples(table, objects, positions, normals, counts, centers, folder)


def _examples(table, objects, positions, normals, counts, centers, folder) -> LabelledGrasps:
    """Rows, labels and grasp groups of the table's grasps."""
    n, most = len(objects), int(counts.max())
    starts = np.concatenate([[0], np.cumsum(counts)])
    center = np.stack([centers[name] for name in objects]) if n else np.zeros((0, 3))
    names = table.column("model").to_pylist()
    mus = np.asarray(table.column("mu").to_numpy(zero_copy_only=False), dtype=float)
    gammas = np.array(table.column("torsional").to_numpy(zero_copy_only=False), dtype=float)
    gammas[np.isnan(gammas)] = 0.0  # NaN: the model has no torsional friction
    status = np.asarray(table.column("closure").to_pylist(), dtype=object)
    success = np.asarray(
        [np.nan if s is None else float(s) for s in table.column("sim_success").to_pylist()]
    )
    rows = np.zeros((n, most, WIDTH), dtype=np.float32)
    mask = np.zeros((n, most), dtype=bool)
    epsilon = np.full(n, np.nan)
    groups: dict[tuple, list[int]] = {}
    for i in range(n):
        groups.setdefault((int(counts[i]), names[i], mus[i], gammas[i]), []).append(i)
    grasps = []
    for (k, name, mu, gamma), members in groups.items():
        index = np.asarray(members, dtype=np.intp)
        at = starts[index][:, None] + np.arange(k)
        try:
            model = contact_model(name, mu=mu, gamma=gamma)
            grasp = Grasp.from_normals(positions[at], normals[at], model, center[index])
        except InputError as exc:
            raise InputError(f"dataset: {str(folder)!r}: {exc}") from exc
        rows[index, :k] = contact_rows(
            grasp.positions, grasp.normals, grasp.center, model_scalars(grasp.models)
        )
        mask[index, :k] = True
        epsilon[index] = quality.epsilon(grasp, "L1", cone="exact")
        grasps.append((grasp, index))
    closure = np.select([status == "closure", status == "not_closure"], [1.0, 0.0], np.nan)
    epsilon[np.isnan(closure)] = np.nan
    return LabelledGrasps(rows, mask, closure, epsilon, success, objects, grasps, str(folder))
