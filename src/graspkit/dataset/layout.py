"""A dataset folder's file names: the one place both its writer and its readers take them from.

``DIR/manifest.json`` and ``DIR/data/<object id>/part-<chunk:05d>.parquet``
(docs/conventions.md §15). Nothing else lives here, so that a reader in a lower layer
(:mod:`graspkit.learn`) can name the files without importing the writer.
"""

MANIFEST = "manifest.json"
"""The manifest's file name in the dataset's folder."""

DATA = "data"
"""The folder of the partitions inside a dataset's folder."""

PARTS = f"{DATA}/*/part-*.parquet"
"""Every partition's file, as a glob relative to the dataset's folder (temporary files, whose
names start with a dot, do not match)."""


def partition_name(chunk: int) -> str:
    """The file name of chunk ``chunk``'s partition inside its object's folder."""
    return f"part-{chunk:05d}.parquet"
