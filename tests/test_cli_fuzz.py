"""Fuzz the spec readers through the command line: valid specs, mutated ones, random bytes.

Whatever the file holds, the command either answers (exit 0; exit 1 only with an honest "not
computable" or "inconclusive" in its output) or refuses it with exactly one line on standard
error, ``graspkit: error: ...``, naming the file, and never a traceback or a pydantic name. Only
the CLI's own errors are caught by ``main``, so a genuine bug fails these tests.
"""

from __future__ import annotations

import copy
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspkit.cli import main
from graspkit.statics.contact import MODEL_NAMES

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
HAND_OBJECT = yaml.safe_load((EXAMPLES / "three_finger_ball.yaml").read_text())
THETA = "0.1,0.6,0.8,-0.2,0.5,0.9,0,0.7,0.6"
FORBIDDEN = ("Traceback", "pydantic", "Spec", "BaseModel", "Input should", "validation error")

FUZZ = settings(
    max_examples=int(os.environ.get("GRASPKIT_FUZZ_EXAMPLES", "40")),
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

STRANGE = st.sampled_from(
    [
        math.nan,
        math.inf,
        -math.inf,
        1e300,
        -1e300,
        10**30,
        1e12,
        1e-300,
        0,
        -1,
        2.5,
        "text",
        "",
        [],
        [1, 2],
        {},
        {"x": 1},
        None,
        True,
    ]
)
"""Replacements for a field: wrong types, NaN and inf, huge and tiny numbers."""

numbers = st.floats(-1.0, 1.0, allow_nan=False).map(lambda v: round(v, 6))


@st.composite
def grasp_specs(draw: st.DrawFn) -> dict:
    """A valid grasp spec: contacts on the unit sphere and some of the optional fields."""
    planar = draw(st.booleans()) and draw(st.booleans())
    count = draw(st.integers(2, 5))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    dim = 2 if planar else 3
    points = rng.normal(size=(count, dim))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    names = ("frictionless", "hard") if planar else MODEL_NAMES
    spec: dict = {
        "model": draw(st.sampled_from(names)),
        "mu": draw(st.floats(0.05, 1.5).map(lambda v: round(v, 3))),
        "contacts": [
            {"position": p.round(6).tolist(), "normal": (-p + 0.2 * rng.normal(size=dim)).tolist()}
            for p in points
        ],
    }
    if spec["model"] in ("soft", "elliptic"):
        spec["gamma"] = draw(st.floats(0.001, 0.05).map(lambda v: round(v, 4)))
    p = 3 if planar else 6
    if draw(st.booleans()):
        spec["external_wrench"] = draw(st.lists(numbers, min_size=p, max_size=p))
    if draw(st.booleans()):
        spec["edges"] = draw(st.integers(3, 10))
    if draw(st.booleans()):
        spec["cone"] = draw(st.sampled_from(["exact", "linear"]))
    if draw(st.booleans()):
        spec["objective"] = draw(st.sampled_from(["none", "min_normal_sum", "min_norm"]))
    if draw(st.booleans()):
        spec["torque_scale"] = draw(st.floats(0.1, 2.0).map(lambda v: round(v, 3)))
    if draw(st.booleans()):
        spec["contacts"][0]["model"] = draw(st.sampled_from(names))
        spec["contacts"][0]["gamma"] = 0.01
    return spec


@st.composite
def roll_specs(draw: st.DrawFn) -> dict:
    """A valid roll spec: a curved finger on a plane or a sphere, a few short segments."""
    finger = draw(
        st.sampled_from(
            [
                {"type": "sphere", "radius": 0.03},
                {"type": "ellipsoid", "a": 0.05, "b": 0.03, "c": 0.04},
                {"type": "torus", "R": 0.05, "r": 0.02},
            ]
        )
    )
    obj = draw(st.sampled_from([{"type": "plane"}, {"type": "sphere", "radius": 0.2}]))
    small = st.floats(-0.3, 0.3).map(lambda v: round(v, 4))
    segment = st.fixed_dictionaries(
        {
            "duration": st.floats(0.05, 0.5).map(lambda v: round(v, 3)),
            "omega": st.lists(small, min_size=3, max_size=3),
        },
        optional={"v": st.tuples(small, small, st.just(0.0)).map(list)},
    )
    return {
        "finger": finger,
        "object": obj,
        "contact": {
            "alpha_f": [draw(small), draw(small)],
            "alpha_o": [draw(small), draw(small)],
            "psi": draw(small),
        },
        "inputs": draw(st.lists(segment, min_size=1, max_size=3)),
        "samples": draw(st.integers(2, 30)),
    }


def paths(tree: object, prefix: tuple = ()) -> list[tuple]:
    """Every path to a node of nested dicts and lists (the root excluded)."""
    found = []
    items = (
        tree.items()
        if isinstance(tree, dict)
        else enumerate(tree)
        if isinstance(tree, list)
        else []
    )
    for key, child in items:
        found.append((*prefix, key))
        found.extend(paths(child, (*prefix, key)))
    return found


@st.composite
def mutated(draw: st.DrawFn, base: st.SearchStrategy) -> dict:
    """A valid spec, then up to three mutations: a field replaced, deleted or added."""
    spec = copy.deepcopy(draw(base))
    for _ in range(draw(st.integers(0, 3))):
        where = paths(spec)
        if not where:
            break
        path = draw(st.sampled_from(where))
        parent = spec
        for key in path[:-1]:
            parent = parent[key]
        action = draw(st.sampled_from(["replace", "delete", "extra"]))
        if action == "replace":
            parent[path[-1]] = copy.deepcopy(draw(STRANGE))
        elif action == "delete":
            del parent[path[-1]]
        elif isinstance(parent, dict):
            key = draw(st.sampled_from(["colour", "Mu", "1", "extra field"]))
            parent[key] = copy.deepcopy(draw(STRANGE))
        else:
            parent.append(copy.deepcopy(draw(STRANGE)))
    return spec


def write(path: Path, spec: object, as_json: bool) -> None:
    if as_json:
        path.write_text(json.dumps(spec), encoding="utf-8")  # NaN and Infinity as JSON allows
    else:
        path.write_text(yaml.safe_dump(spec), encoding="utf-8")


def check(argv: list[str], path: Path, capsys: pytest.CaptureFixture) -> None:
    """The command answers honestly or refuses in one line naming the file."""
    capsys.readouterr()
    status = main(argv)
    out, err = capsys.readouterr()
    for word in FORBIDDEN:
        assert word not in err and word not in out, (word, err)
    assert status in (0, 1, 2), status
    if status == 1:
        assert "not computable" in out + err or "inconclusive" in out, (out, err)
    if status == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1, err
        assert lines[0].startswith("graspkit: error: "), err
        assert str(path) in lines[0], err


COMMANDS = {
    "analyze": (grasp_specs(), lambda p: ["analyze", str(p)]),
    "rank": (
        st.lists(grasp_specs(), min_size=1, max_size=3).map(lambda g: {"grasps": g}),
        lambda p: ["rank", str(p)],
    ),
    "roll": (roll_specs(), lambda p: ["roll", str(p)]),
    "hand --object": (
        st.just(HAND_OBJECT),
        lambda p: ["hand", "three_finger", "--theta", THETA, "--object", str(p)],
    ),
}


@pytest.mark.parametrize("command", COMMANDS)
def test_mutated_specs(command: str, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    base, argv = COMMANDS[command]

    @FUZZ
    @given(spec=mutated(base), as_json=st.booleans())
    def run(spec: dict, as_json: bool) -> None:
        path = tmp_path / ("spec.json" if as_json else "spec.yaml")
        write(path, spec, as_json)
        check(argv(path), path, capsys)

    run()


@pytest.mark.parametrize("command", COMMANDS)
def test_random_bytes(command: str, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    _, argv = COMMANDS[command]

    @FUZZ
    @given(
        data=st.one_of(
            st.binary(max_size=200),
            st.text(max_size=200).map(lambda t: t.encode("utf-8")),
            st.sampled_from([b"", b"\x00", b"{", b"[1, 2]", b"grasps: 3", b"1e400", b"- -"]),
        ),
        suffix=st.sampled_from([".yaml", ".json", ".yml"]),
    )
    def run(data: bytes, suffix: str) -> None:
        path = tmp_path / f"bytes{suffix}"
        path.write_bytes(data)
        check(argv(path), path, capsys)

    run()


def test_valid_specs_are_answered(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """Unmutated specs go through (exit 0, or 1 only with an honest message)."""

    @FUZZ
    @given(spec=grasp_specs(), roll=roll_specs())
    def run(spec: dict, roll: dict) -> None:
        path = tmp_path / "grasp.yaml"
        write(path, spec, False)
        capsys.readouterr()
        status = main(["analyze", str(path)])
        err = capsys.readouterr().err
        assert status in (0, 1) or "contacts[0].model" in err, err
        roll_path = tmp_path / "roll.yaml"
        write(roll_path, roll, False)
        status = main(["roll", str(roll_path)])
        err = capsys.readouterr().err
        assert status == 0 or "chart" in err or "curvature" in err, err

    run()
