"""A dataset folder's file names: the one place both its writer and its readers take them from.

``DIR/_manifest.json`` and ``DIR/data/<object id>/part-<chunk:05d>.parquet``
(docs/conventions.md §15). Nothing else lives here, so that a reader in a lower layer
(:mod:`graspkit.learn`) can name the files without importing the writer.

The folder follows the Parquet convention: every file that is not Parquet has a name that
starts with ``_`` (the manifest) or ``.`` (temporary files of the atomic writes), which
pyarrow, pandas and Dask skip, so ``pandas.read_parquet(DIR)``,
``pyarrow.dataset.dataset(DIR)`` and ``dask.dataframe.read_parquet(DIR)`` read every row.
"""

import uuid
from pathlib import Path

MANIFEST = "_manifest.json"
"""The manifest's file name in the dataset's folder (``_``: Parquet readers skip it)."""

DATA = "data"
"""The folder of the partitions inside a dataset's folder."""

PARTS = f"{DATA}/*/part-*.parquet"
"""Every partition's file, as a glob relative to the dataset's folder (temporary files, whose
names start with a dot, do not match)."""


def partition_name(chunk: int) -> str:
    """The file name of chunk ``chunk``'s partition inside its object's folder."""
    return f"part-{chunk:05d}.parquet"


TEMPORARY = ".tmp-"
"""Part of the name of a file being written, after its leading dot (:func:`temporary`)."""


def temporary(path: Path) -> Path:
    """A fresh name beside ``path`` to write it under before renaming: ``.<name>.tmp-<hex>``.

    The leading dot keeps the file out of :data:`PARTS` and out of every Parquet reader's view
    while it is written, and after a crash until the next run removes it.
    """
    return path.with_name(f".{path.name}{TEMPORARY}{uuid.uuid4().hex}")
