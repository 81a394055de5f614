"""Grasp datasets at scale: generated in parallel on Dask, stored as Parquet, resumable.

>>> from graspkit import dataset
>>> summary = dataset.generate("ycb", "grasps", fingers=3, model="hard", mu=0.5)  # doctest: +SKIP
>>> print(summary)  # grasps, closure rate and ε quantiles per object, throughput  # doctest: +SKIP
>>> rows = dataset.read("grasps")  # a pyarrow.Table, object by object  # doctest: +SKIP
>>> dataset.info("grasps").manifest["parameters"]  # doctest: +SKIP

The rows, the seeding, the partition layout and the manifest are specified in
docs/conventions.md §15. Modules: :mod:`~graspkit.dataset.schema` (the row schema),
:mod:`~graspkit.dataset.sources` (which meshes), :mod:`~graspkit.dataset.manifest`,
:mod:`~graspkit.dataset.partitions` (one chunk of one object: rows, atomic writes, checks),
:mod:`~graspkit.dataset.run` (:func:`generate` on Dask) and :mod:`~graspkit.dataset.info`
(:func:`read`, :func:`info`). Needs the ``dataset`` extra (pyarrow, ``dask[distributed]``).
"""

from graspkit.dataset.info import DatasetSummary, ObjectStats, info, read
from graspkit.dataset.run import generate

__all__ = ["DatasetSummary", "ObjectStats", "generate", "info", "read"]
