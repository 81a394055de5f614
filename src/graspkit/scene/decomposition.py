"""Convex pieces of a mesh for MuJoCo, by CoACD, cached on disk.

MuJoCo collides a mesh as its convex hull, so a mesh that is not convex is split into convex
pieces by CoACD (the ``coacd`` package, a dependency of graspkit, as DexGraspBench does). The
pieces are stored under :func:`cache_directory` by a hash of the mesh and the threshold, so a
mesh is decomposed once per machine.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from graspkit.geometry.objects import MeshObject

__all__ = ["COACD_THRESHOLD", "cache_directory", "convex_pieces"]

COACD_THRESHOLD = 0.05
"""CoACD's concavity threshold: smaller splits finer (more pieces, slower)."""


def cache_directory() -> Path:
    """Where convex decompositions are cached: ``$GRASPKIT_CACHE`` or ``~/.cache/graspkit``.

    Returns
    -------
    Path

    """
    root = os.environ.get("GRASPKIT_CACHE")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "graspkit"


def convex_pieces(obj: MeshObject, threshold: float = COACD_THRESHOLD) -> list[Any]:
    """Convex pieces of a mesh: the mesh itself if convex, else CoACD's, cached by hash.

    Parameters
    ----------
    obj : MeshObject
        The mesh.
    threshold : float
        CoACD's concavity threshold.

    Returns
    -------
    list of (vertices (n, 3), faces (m, 3)) tuples

    Raises
    ------
    ImportError
        If ``coacd`` cannot be imported: graspkit's installation is broken (coacd is one of
        its dependencies, not an extra), and the message says to reinstall it.

    """
    mesh = obj.mesh
    if mesh.is_convex:
        return [(np.asarray(mesh.vertices), np.asarray(mesh.faces))]
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    digest.update(f"coacd threshold {threshold}".encode())
    path = cache_directory() / "coacd" / f"{digest.hexdigest()}.npz"
    if path.is_file():
        stored = np.load(path)
        count = int(stored["count"])
        return [(stored[f"v{i}"], stored[f"f{i}"]) for i in range(count)]
    try:  # imported here: a convex or cached mesh never loads it
        import coacd
    except ImportError as error:
        raise ImportError(
            "convex decomposition of meshes needs coacd, a dependency of graspkit that cannot "
            f"be imported ({error}): the installation is broken, reinstall graspkit "
            "(pip install --force-reinstall graspkit)"
        ) from error
    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces)), threshold=threshold
    )
    pieces = [(np.asarray(v, dtype=float), np.asarray(f, dtype=np.int64)) for v, f in parts]
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {f"v{i}": v for i, (v, _) in enumerate(pieces)}
    arrays.update({f"f{i}": f for i, (_, f) in enumerate(pieces)})
    # A name of its own per writer: processes decomposing the same mesh at once each write
    # whole files and the last rename wins (same content).
    with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".npz", delete=False) as handle:
        np.savez(handle, count=len(pieces), **arrays)
    Path(handle.name).replace(path)
    return pieces
