"""Library calls a new user gets wrong: each is one InputError naming the argument."""

from __future__ import annotations

import inspect
from pathlib import Path

import numpy as np
import pytest

import graspkit as gk
from graspkit import hand, learn, objects, scene, sim, synthesis
from graspkit import quality as q
from graspkit.errors import InputError

TRIANGLE = np.array([[1.0, 0.0, 0.0], [-0.5, 0.866, 0.0], [-0.5, -0.866, 0.0]])


def triangle_grasp(scale: float = 1.0) -> gk.Grasp:
    return gk.Grasp.from_normals(TRIANGLE * scale, -TRIANGLE, gk.HardFinger(0.5))


def grasp_fronts() -> list:
    """Every public function of ``graspkit`` and ``graspkit.quality`` taking a grasp first."""
    found = []
    for module in (gk, q):
        for name in module.__all__:
            value = getattr(module, name)
            if (
                inspect.isfunction(value)
                and next(iter(inspect.signature(value).parameters), "") == "grasp"
            ):
                found.append(value)
    return found


def test_the_grasp_fronts_are_found() -> None:
    names = {f.__name__ for f in grasp_fronts()}
    assert {"force_closure", "contact_forces", "epsilon", "min_friction", "volume"} <= names


@pytest.mark.parametrize("front", grasp_fronts(), ids=lambda f: f.__name__)
@pytest.mark.parametrize("value", [None, np.eye(6)], ids=["None", "matrix"])
def test_a_grasp_front_names_what_it_got_instead_of_a_grasp(front, value) -> None:
    arguments = [value] + [np.zeros(6)] * (
        sum(
            p.default is inspect.Parameter.empty and p.kind is p.POSITIONAL_OR_KEYWORD
            for p in inspect.signature(front).parameters.values()
        )
        - 1
    )
    with pytest.raises(InputError, match=r"^grasp must be a graspkit Grasp .*got (None|ndarray)"):
        front(*arguments)


@pytest.mark.parametrize(
    ("positions", "normals", "message"),
    [
        (np.zeros((3, 4)), np.ones((3, 4)), r"positions must have shape \(\.\.\., k, 3\)"),
        (TRIANGLE, np.ones((3, 2)), r"normals must have shape \(\.\.\., k, 3\) like positions"),
        (TRIANGLE * (1 + 1j), -TRIANGLE, "positions must hold real numbers, got complex"),
        (TRIANGLE > 0, -TRIANGLE, "positions must hold real numbers, got booleans"),
        (TRIANGLE, -TRIANGLE.astype(complex), "normals must hold real numbers, got complex"),
    ],
)
def test_from_normals_names_the_bad_array(positions, normals, message) -> None:
    with pytest.raises(InputError, match=message):
        gk.Grasp.from_normals(positions, normals, gk.HardFinger(0.5))


def test_a_boolean_or_complex_coefficient_is_not_a_number() -> None:
    with pytest.raises(InputError, match="mu must be a real number, got True"):
        gk.HardFinger(True)
    with pytest.raises(InputError, match="mu must be a real number"):
        gk.HardFinger(0.5 + 0.1j)


def test_coordinates_whose_squares_overflow_are_refused() -> None:
    with pytest.raises(InputError, match=r"positions reach 1e\+200, beyond 1e\+150"):
        triangle_grasp(1e200)
    # The same grasp in a sane unit is decided (no overflow, a proper rank).
    assert gk.force_closure(triangle_grasp(1e100)).rank == gk.force_closure(triangle_grasp()).rank


def test_task_epsilon_of_no_task_is_refused() -> None:
    with pytest.raises(InputError, match="task_wrenches must hold at least one wrench"):
        q.task_epsilon(triangle_grasp(), np.zeros((0, 6)))


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ((None,), "path must be a model file's path"),
        ((123,), "path must be a model file's path"),
    ],
)
def test_hand_load_names_a_path_that_is_not_one(arguments, message) -> None:
    with pytest.raises(InputError, match=message):
        hand.load(*arguments)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"base_joints": "wrong"}, "base_joints must be a mapping"),
        ({"tips": "tip"}, "tips must be a list of site or body names"),
        ({"palm": 3}, "palm must be a body name"),
    ],
)
def test_hand_load_names_a_bad_option(options, message) -> None:
    path = hand.models.path("three_finger")
    with pytest.raises(InputError, match=message):
        hand.load(path, **options)


def test_sim_evaluate_of_nothing_names_the_grasp() -> None:
    with pytest.raises(
        InputError, match="grasp: a HandGrasp, a BenchmarkGrasp, a sequence of them, or a Grasp"
    ):
        sim.evaluate(None)


def test_scene_evaluate_refuses_a_negative_mass() -> None:
    h = hand.models.load("three_finger")
    s = scene.Scene(h, objects.Sphere(0.03))
    palm = synthesis.default_palm_pose(objects.Sphere(0.03))
    with pytest.raises(InputError, match="mass must be a finite number > 0"):
        scene.evaluate(s, h.neutral_theta(), palm, gk.HardFinger(0.5), mass=-1.0)
    with pytest.raises(InputError, match="gravity must be a 3-vector"):
        scene.evaluate(s, h.neutral_theta(), palm, gk.HardFinger(0.5), gravity=[0, -9.81])


def test_learn_load_names_what_is_not_a_model(tmp_path: Path) -> None:
    pytest.importorskip("torch")
    with pytest.raises(InputError, match="model: a model file's path"):
        learn.load(123)
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"e" * 200)
    with pytest.raises(InputError, match=r"junk\.pt' is not a graspkit model file"):
        learn.load(junk)


def test_learn_load_refuses_nan_weights(tmp_path: Path) -> None:
    torch = pytest.importorskip("torch")
    good = tmp_path / "good.pt"
    learn.load().save(good)
    content = torch.load(good, weights_only=True)
    first = next(iter(content["weights"]))
    content["weights"][first] = content["weights"][first] * float("nan")
    broken = tmp_path / "nan.pt"
    torch.save(content, broken)
    with pytest.raises(InputError, match=rf"damaged weights \(NaN or inf in {first}"):
        learn.load(broken)
