"""Statics and solvers: public SciPy only, no global state at import, named tolerances."""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import graspkit
from graspkit.statics import wrench_space

PACKAGE = Path(graspkit.__file__).parent
OWN = sorted(
    [
        *PACKAGE.joinpath("statics").glob("*.py"),
        *PACKAGE.joinpath("_solvers").glob("*.py"),
        PACKAGE / "_linalg.py",
    ]
)


def tree(path: Path) -> ast.Module:
    return ast.parse(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize("path", OWN, ids=lambda p: p.name)
def test_only_public_scipy(path: Path) -> None:
    private = []
    for node in ast.walk(tree(path)):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("scipy"):
            names = [f"{node.module}.{alias.name}" for alias in node.names]
        else:
            continue
        private += [n for n in names if n.startswith("scipy") and "._" in n]
    assert private == []
    assert "_qhull" not in path.read_text(encoding="utf-8")


def test_importing_statics_changes_no_global_state() -> None:
    """Environment, NumPy error and print settings, warning filters and threads stay as they were.

    The third-party libraries are imported first: their own import-time filters are not ours.
    """
    code = """
import json, os, threading, warnings
import numpy as np, scipy.optimize, scipy.sparse, scipy.spatial, clarabel
def state():
    return {
        "environ": dict(os.environ), "errors": np.geterr(), "print": repr(np.get_printoptions()),
        "threads": threading.active_count(), "filters": repr(warnings.filters),
    }
before = state()
import graspkit.statics.quality, graspkit.statics.forces, graspkit._solvers.dispatch
after = state()
print(json.dumps({k: before[k] == after[k] for k in before}))
"""
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert json.loads(result.stdout) == dict.fromkeys(
        ("environ", "errors", "print", "threads", "filters"), True
    )


def test_hull_threads_are_counted_when_called(monkeypatch) -> None:
    assert not hasattr(wrench_space, "THREADS")  # no count frozen at import
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0}, raising=False)
    assert wrench_space.hull_threads() == 1
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(64)), raising=False)
    assert wrench_space.hull_threads() == wrench_space.MAX_HULL_THREADS
    monkeypatch.delattr(os, "sched_getaffinity", raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    assert wrench_space.hull_threads() == 2


def test_map_hulls_gives_the_same_answers_in_any_number_of_threads() -> None:
    import numpy as np

    rng = np.random.default_rng(0)
    sets = [rng.normal(size=(20, 4)) for _ in range(7)]
    one = wrench_space.map_hulls(sets.__getitem__, list(range(7)), threads=1)
    three = wrench_space.map_hulls(sets.__getitem__, list(range(7)), threads=3)
    for a, b in zip(one, three, strict=True):
        np.testing.assert_array_equal(a.offsets, b.offsets)
        assert a.volume == b.volume


@pytest.mark.parametrize("path", OWN, ids=lambda p: p.name)
def test_tiny_and_huge_literals_are_named_constants(path: Path) -> None:
    """A literal like 1e-9 or 1e6 inside code is an unnamed tolerance: name it."""
    module = tree(path)
    parents = {child: node for node in ast.walk(module) for child in ast.iter_child_nodes(node)}
    found = []
    for node in ast.walk(module):
        if not isinstance(node, ast.Constant) or type(node.value) is not float:
            continue
        if node.value == 0.0 or 1e-3 <= abs(node.value) < 1e5:
            continue
        parent = parents[node]
        if not (isinstance(parent, ast.Assign) and parents.get(parent) is module):
            found.append(f"line {node.lineno}: {node.value!r}")
    assert found == []
