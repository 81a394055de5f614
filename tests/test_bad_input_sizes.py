"""Requests that cannot fit or finish: refused up front with the estimate and the limit."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest

import graspkit as gk
from graspkit import objects, synthesis
from graspkit import quality as q
from graspkit.errors import InputError
from graspkit.io.limits import MAX_CONTACTS
from graspkit.io.spec import load_spec
from graspkit.statics.quality import L1_POINT_LIMIT
from tests.test_cli_grasp import run

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def sphere_grasp(contacts: int, seed: int = 0) -> gk.Grasp:
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(contacts, 3))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    return gk.Grasp.from_normals(0.05 * points, -points, gk.HardFinger(0.5))


def test_absurd_edges_are_refused_with_the_estimate() -> None:
    grasp = sphere_grasp(3)
    began = time.perf_counter()
    with pytest.raises(InputError, match=r"edges = 1,000,000,000,000 .* needs about .* PiB"):
        gk.force_closure(grasp, "linear", 10**12)
    with pytest.raises(InputError, match=r"of this machine's .*GiB"):
        q.epsilon(grasp, edges=10**12)
    assert time.perf_counter() - began < 2.0
    assert gk.force_closure(grasp, "linear", 64).rank == 6  # a large but sane count runs


def test_sampling_beyond_memory_is_refused() -> None:
    with pytest.raises(InputError, match=r"count = 1,000,000,000,000 grasps of 3 contacts needs"):
        synthesis.random_grasps(objects.Sphere(0.05), 3, 10**12, 0)


def test_an_l1_hull_over_its_limit_is_refused_or_noted() -> None:
    contacts = L1_POINT_LIMIT // 8 + 1  # hard fingers, 8 edges: just over the limit
    grasp = sphere_grasp(contacts)
    with pytest.raises(InputError, match=rf"hull of {contacts * 8:,} primitive wrenches"):
        q.volume(grasp)
    with pytest.raises(InputError, match="over the limit of 1,000"):
        q.epsilon(grasp, method="hull")
    with pytest.raises(InputError, match="over the limit of 1,000"):
        q.task_epsilon(grasp, np.eye(6))
    assert q.volume(sphere_grasp(contacts - 2)) > 0.0  # under the limit: computed


def test_a_spec_of_too_many_contacts_is_refused(tmp_path: Path, capsys) -> None:
    rng = np.random.default_rng(0)
    points = rng.normal(size=(MAX_CONTACTS + 1, 3))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    contacts = [{"position": list(0.05 * p), "normal": list(-p)} for p in points]
    path = tmp_path / "many.json"
    path.write_text(json.dumps({"mu": 0.5, "contacts": contacts}))
    with pytest.raises(gk.errors.SpecError, match=rf"contacts: must have at most {MAX_CONTACTS}"):
        load_spec(path)
    began = time.perf_counter()
    status, _, err = run(capsys, "analyze", str(path))
    assert status == 2 and "at most 1000 entries, got 1001" in err
    assert time.perf_counter() - began < 5.0


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (
            ["sample", "{cup}", "-n", "1000000000000", "--out", "{tmp}/g.json"],
            "-n: must be an integer from 1 to 10000000",
        ),
        (
            ["search", "{cup}", "--budget", "1000000000000"],
            "--budget: must be an integer from 1 to 10000000",
        ),
        (
            ["grasp", "three_finger", "sphere:0.03", "--search", "--budget", "1000000000000"],
            "--budget: must be an integer from 1 to 100000",
        ),
        (
            ["dataset", "{cup}", "--out", "{tmp}/d", "--fingers", "100000"],
            "--fingers: must be an integer from 2 to 1000",
        ),
        (
            ["dataset", "{cup}", "--out", "{tmp}/d", "--per-object", "1000000000000"],
            "--per-object: must be an integer from 1 to 100000000",
        ),
        (
            ["learn", "train", "{tmp}", "--out", "{tmp}/m.pt", "--epochs", "1000000000000"],
            "--epochs: must be an integer from 1 to 100000",
        ),
        (
            [
                "dataset",
                "{cup}",
                "--out",
                "{tmp}/d",
                "--hand",
                "three_finger",
                "--per-object",
                "1000000",
            ],
            "--per-object: with --hand it is a hand search's budget, at most 100,000",
        ),
        (
            ["validate", "{spec}", "--object", "sphere:0.05", "--hold-time", "1000000"],
            "--hold-time: must be a finite number from 0 to 600",
        ),
    ],
)
def test_requests_that_cannot_finish_are_refused(capsys, tmp_path, argv, words) -> None:
    names = {
        "{cup}": str(EXAMPLES / "objects" / "cup.stl"),
        "{tmp}": str(tmp_path),
        "{spec}": str(EXAMPLES / "three_fingers_sphere.yaml"),
    }
    args = [names.get(a, a) for a in argv]
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    status, _, err = run(capsys, *args)
    assert status == 2 and err.count("\n") == 1 and words in err
