"""Reading a dataset back, and what is in it: the manifest and statistics per object.

:func:`read` gives the rows of a complete dataset in manifest order; :func:`info` the manifest
and, per object, grasps, closure rate and quantiles of ε (L1, exact cones) over the partitions
that are complete; :func:`plot_epsilon` draws ε histograms per object (the ``viz`` extra).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from graspkit.dataset import manifest as manifests
from graspkit.dataset.manifest import Parameters
from graspkit.dataset.partitions import Partition, layout, read_rows, rows_if_complete
from graspkit.errors import InputError, MissingExtraError

QUANTILES = (0.05, 0.5, 0.95)
"""Quantiles of ε (L1, exact cones) in a summary."""


@dataclass(frozen=True)
class ObjectStats:
    """What one object's complete partitions hold.

    Attributes
    ----------
    id : str
        The object.
    grasps : int
        Rows.
    closure, not_closure, inconclusive : int
        Rows by exact-cone closure status.
    epsilon : tuple of float
        Quantiles :data:`QUANTILES` of ``epsilon_exact`` over the force-closure rows where it
        is decided (NaN when there are none; every other decided ε is 0).
    undecided : int
        Rows whose ``epsilon_exact`` is NaN.
    simulated, held : int
        Rows with a simulated outcome (``--simulate``), and those that held.

    """

    id: str
    grasps: int
    closure: int
    not_closure: int
    inconclusive: int
    epsilon: tuple[float, ...]
    undecided: int
    simulated: int = 0
    held: int = 0

    @property
    def closure_rate(self) -> float:
        """Share of the rows that are force closure (NaN without rows)."""
        return self.closure / self.grasps if self.grasps else math.nan

    @property
    def success_rate(self) -> float:
        """Share of the simulated rows that held (NaN without simulated rows)."""
        return self.held / self.simulated if self.simulated else math.nan


@dataclass(frozen=True)
class DatasetSummary:
    """A dataset's manifest and statistics; what :func:`info` and ``generate`` return.

    Attributes
    ----------
    path : Path
        The dataset's folder.
    manifest : dict
        Its manifest (docs/conventions.md §15).
    objects : tuple of ObjectStats
        Per object, in manifest order.
    partitions : int
        Partitions the dataset has in all.
    complete : int
        Partitions complete and intact.
    computed : int
        Partitions this run computed (0 for :func:`info`).
    computed_rows : int
        Rows in them.
    seconds : float
        Wall time of the run (NaN for :func:`info`).

    """

    path: Path
    manifest: dict[str, Any]
    objects: tuple[ObjectStats, ...]
    partitions: int
    complete: int
    computed: int = 0
    computed_rows: int = 0
    seconds: float = math.nan

    @property
    def grasps(self) -> int:
        """Rows in the complete partitions."""
        return sum(o.grasps for o in self.objects)

    @property
    def closure_rate(self) -> float:
        """Share of all rows that are force closure (NaN without rows)."""
        closures = sum(o.closure for o in self.objects)
        return closures / self.grasps if self.grasps else math.nan

    @property
    def success_rate(self) -> float:
        """Share of all simulated rows that held (NaN without simulated rows)."""
        simulated = sum(o.simulated for o in self.objects)
        return sum(o.held for o in self.objects) / simulated if simulated else math.nan

    @property
    def throughput(self) -> float:
        """Rows computed per second of this run (NaN for :func:`info` or an empty run)."""
        if not self.computed_rows or not self.seconds > 0:
            return math.nan
        return self.computed_rows / self.seconds

    def table(self) -> str:
        """The summary as a text table: one line per object, then the totals.

        Returns
        -------
        str

        """
        labels = "  ".join(f"{f'q{round(100 * q):02d}':>7}" for q in QUANTILES)
        simulated = any(o.simulated for o in self.objects)
        held = f" {'held':>8}" if simulated else ""  # the simulated success rate
        blank = f" {'':>8}" if simulated else ""
        lines = [
            f"{'':<28} {'':>9} {'':>8}{blank}  {'epsilon of the closures':<{len(labels)}}  "
            "epsilon",
            f"{'object':<28} {'grasps':>9} {'closure':>8}{held}  {labels}  undecided",
        ]
        for o in self.objects:
            quantiles = "  ".join(f"{_number(v):>7}" for v in o.epsilon)
            rate = f" {_percent(o.success_rate):>8}" if simulated else ""
            lines.append(
                f"{o.id:<28} {o.grasps:>9} {_percent(o.closure_rate):>8}{rate}  {quantiles}  "
                f"{o.undecided:>9}"
            )
        rate = f" {_percent(self.success_rate):>8}" if simulated else ""
        lines.append(
            f"{'all':<28} {self.grasps:>9} {_percent(self.closure_rate):>8}{rate}  "
            f"({self.complete} of {self.partitions} partitions complete)"
        )
        if self.computed:
            lines.append(
                f"computed {self.computed} partitions ({self.computed_rows} grasps) in "
                f"{self.seconds:.1f} s: {self.throughput:.1f} grasps/s; "
                f"{self.complete - self.computed} were already complete"
            )
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


def _number(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{value:.4f}"


def _percent(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{100 * value:.1f}%"


def open_dataset(path: str | Path) -> tuple[Path, dict[str, Any], list[Partition], list]:
    """A dataset's folder, manifest, partitions and those of them that are complete.

    Parameters
    ----------
    path : str or Path
        The dataset's folder.

    Returns
    -------
    folder, manifest, partitions, complete
        ``complete``: the partitions whose files are complete and intact
        (:func:`~graspkit.dataset.partitions.rows_if_complete`).

    Raises
    ------
    InputError
        If the folder or its manifest is missing or unreadable.

    """
    folder = Path(path)
    if not folder.is_dir():
        raise InputError(f"path: {str(folder)!r} is not a folder")
    found = manifests.read(folder)
    if found is None:
        raise InputError(f"path: {str(folder)!r} holds no {manifests.MANIFEST}")
    try:
        parameters = Parameters(**found["parameters"])
        objects = [(o["id"], Path(o["source"])) for o in found["objects"]]
    except (KeyError, TypeError) as exc:
        raise InputError(f"{folder / manifests.MANIFEST}: parameters or objects: {exc}") from exc
    partitions = layout(folder, objects, parameters)
    complete = [p for p in partitions if rows_if_complete(p, parameters) is not None]
    return folder, found, partitions, complete


def _column(complete: list[Partition], object_id: str, name: str) -> np.ndarray:
    """Column ``name`` of one object's complete partitions, as one array."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    parts = [pq.read_table(p.path, columns=[name]) for p in complete if p.object_id == object_id]
    if name == "closure":
        arrays = [np.asarray(t[name], dtype=str) for t in parts]
        return np.concatenate(arrays or [np.zeros(0, str)])
    # Numbers and booleans as float64, nulls as NaN.
    arrays = [t[name].cast(pa.float64()).to_numpy() for t in parts]
    return np.concatenate(arrays or [np.zeros(0)])


def statistics(found: dict[str, Any], complete: list[Partition]) -> list[ObjectStats]:
    """Per-object statistics of the complete partitions.

    Parameters
    ----------
    found : dict
        Its manifest.
    complete : list of Partition
        The partitions to count.

    Returns
    -------
    list of ObjectStats
        One per object of the manifest, in its order.

    """
    stats = []
    for entry in found["objects"]:
        closure = _column(complete, entry["id"], "closure")
        epsilon = _column(complete, entry["id"], "epsilon_exact")
        success = _column(complete, entry["id"], "sim_success")  # NaN: not simulated
        decided = epsilon[(closure == "closure") & ~np.isnan(epsilon)]
        stats.append(
            ObjectStats(
                id=entry["id"],
                grasps=int(closure.size),
                closure=int(np.sum(closure == "closure")),
                not_closure=int(np.sum(closure == "not_closure")),
                inconclusive=int(np.sum(closure == "inconclusive")),
                epsilon=tuple(
                    float(np.quantile(decided, q)) if decided.size else math.nan for q in QUANTILES
                ),
                undecided=int(np.count_nonzero(np.isnan(epsilon))),
                simulated=int(np.count_nonzero(~np.isnan(success))),
                held=int(np.count_nonzero(success == 1.0)),
            )
        )
    return stats


def summarize(path: str | Path, computed: int = 0, rows: int = 0, seconds: float = math.nan):
    """The :class:`DatasetSummary` of a dataset folder.

    Parameters
    ----------
    path : str or Path
        The dataset's folder.
    computed, rows : int
        Partitions and rows the run that asks computed.
    seconds : float
        That run's wall time.

    Returns
    -------
    DatasetSummary

    """
    folder, found, partitions, complete = open_dataset(path)
    return DatasetSummary(
        path=folder,
        manifest=found,
        objects=tuple(statistics(found, complete)),
        partitions=len(partitions),
        complete=len(complete),
        computed=computed,
        computed_rows=rows,
        seconds=seconds,
    )


def info(path: str | Path) -> DatasetSummary:
    """The manifest and statistics of a dataset (complete or not).

    Parameters
    ----------
    path : str or Path
        The dataset's folder (``out`` of :func:`~graspkit.dataset.generate`).

    Returns
    -------
    DatasetSummary
        Statistics over the partitions that are complete and intact; ``complete`` of
        ``partitions`` says how far the dataset is.

    Raises
    ------
    InputError
        If the folder holds no readable manifest.

    """
    return summarize(path)


def read(path: str | Path) -> Any:
    """The rows of a complete dataset, object by object and grasp by grasp (manifest order).

    Parameters
    ----------
    path : str or Path
        The dataset's folder.

    Returns
    -------
    pyarrow.Table
        Of :func:`graspkit.dataset.schema.schema` (docs/conventions.md §15).

    Raises
    ------
    InputError
        If the folder holds no manifest, or some partition is missing or damaged (the message
        says how many; running the same ``generate`` again completes it).

    """
    folder, _, partitions, complete = open_dataset(path)
    missing = [p.name for p in partitions if p not in complete]
    if missing:
        raise InputError(
            f"path: {len(missing)} of {len(partitions)} partitions of {str(folder)!r} are "
            f"missing or damaged (first: {missing[0]}); run the same generation again to finish"
        )
    return read_rows([p.path for p in partitions])


def plot_epsilon(path: str | Path, out: str | Path) -> None:
    """Draw a histogram of ε (L1, exact cones) per object and save it.

    Parameters
    ----------
    path : str or Path
        The dataset's folder.
    out : str or Path
        The picture (``.png``, ``.svg`` or ``.pdf``).

    Raises
    ------
    MissingExtraError
        Without matplotlib (the ``viz`` extra).
    InputError
        For another suffix or a folder of ``out`` that does not exist.

    """
    target = Path(out)
    if target.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise InputError(f"--plot must end in .png, .svg or .pdf, got {str(out)!r}")
    if not target.parent.is_dir():
        raise InputError(f"--plot: directory {str(target.parent)!r} does not exist")
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise MissingExtraError("viz", "matplotlib", "--plot") from exc
    _, found, _, complete = open_dataset(path)
    ids = [o["id"] for o in found["objects"]]
    columns = math.ceil(math.sqrt(len(ids)))
    rows = math.ceil(len(ids) / columns)
    figure = Figure(figsize=(2.4 * columns, 1.8 * rows + 0.4), layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False)
    for axis, name in zip(axes.flat, ids, strict=False):
        values = _column(complete, name, "epsilon_exact")
        axis.hist(values[~np.isnan(values)], bins=30, color="tab:blue")
        axis.set_title(name, fontsize=8)
        axis.tick_params(labelsize=6)
    for axis in list(axes.flat)[len(ids) :]:
        axis.set_visible(False)
    figure.suptitle("epsilon (L1, exact cones) per object")
    figure.savefig(target)
