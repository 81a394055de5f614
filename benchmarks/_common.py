"""What the benchmarks and the tests share: timing, the random sphere grasps, the Shadow hand.

Each benchmark imports these from here (``from _common import ...``: the scripts run from
``benchmarks/``, which Python puts first on the path) instead of from another benchmark. The
test suite imports the grasp generators from here too (``benchmarks._common``: pytest puts the
repository root on the path), so the tests measure on the very grasps the benchmarks time.
"""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import numpy as np

import graspkit as gk

SHADOW_PREGRASP = {"robot0:THJ4": -1.0, "robot0:THJ3": 1.2}
"""The Shadow hand's opening posture: fingers straight (0), the thumb turned to oppose them;
with the palm facing along its −y axis (SHADOW_APPROACH). GraspIt! keeps such a pre-grasp and
approach direction per hand; graspkit takes them as arguments."""

SHADOW_APPROACH = (0.0, -1.0, 0.0)


def timed(function, *args, repeat: int = 3, **options):
    """Result and the best wall time of ``repeat`` calls ``function(*args, **options)``, after a
    warm-up call."""
    function(*args, **options)
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        result = function(*args, **options)
        best = min(best, time.perf_counter() - start)
    return result, best


def sphere_points(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """Random points on the unit sphere, ``shape + (3,)``."""
    points = rng.normal(size=(*shape, 3))
    return points / np.linalg.norm(points, axis=-1, keepdims=True)


def random_sphere_grasps(
    seed: int, count: int, contacts: int, model: gk.ContactModel, noise: float = 0.3
) -> gk.Grasp:
    """Contacts on the unit sphere with inward normals −p + noise·N(0, I) (the benchmark's set)."""
    rng = np.random.default_rng(seed)
    points = sphere_points(rng, (count, contacts))
    normals = -points + noise * rng.normal(size=points.shape)
    return gk.Grasp.from_normals(points, normals, model)


def random_grasps(count: int, seed: int = 0, mu: float = 0.5, contacts: int = 4) -> gk.Grasp:
    """Hard fingers of friction ``mu`` at random points of the unit sphere."""
    return random_sphere_grasps(seed, count, contacts, gk.HardFinger(mu))


def shadow_hand() -> Path:
    """gymnasium-robotics' Shadow hand MJCF, found without importing its environments."""
    spec = importlib.util.find_spec("gymnasium_robotics")
    if spec is None or not spec.submodule_search_locations:
        raise SystemExit(
            "needs gymnasium-robotics (the test extra): pip install gymnasium-robotics"
        )
    return Path(spec.submodule_search_locations[0]) / "envs" / "assets" / "hand" / "reach.xml"


def allegro_hand() -> Path:
    """example-robot-data's right Allegro hand URDF (a cmeel package), found by its metadata."""
    import importlib.metadata

    try:
        files = importlib.metadata.files("example-robot-data") or []
    except importlib.metadata.PackageNotFoundError:
        files = []
    for file in files:
        if str(file).endswith("allegro_hand_description/urdf/allegro_right_hand.urdf"):
            return Path(str(file.locate()))
    raise SystemExit("needs example-robot-data (the test extra): pip install example-robot-data")


def test_hand(name: str):
    """One of the three test hands by name (``three_finger``, ``shadow``, ``allegro``), as its
    file is: no pre-grasp, no approach axis."""
    from graspkit import hand

    if name == "three_finger":
        return hand.models.load("three_finger")
    return hand.load(shadow_hand() if name == "shadow" else allegro_hand())


def load_hand(name: str):
    """The hand and its (theta0, approach) for the search; None means graspkit's defaults."""
    from graspkit import hand

    if name == "three_finger":
        return hand.models.load("three_finger"), None, None
    shadow = hand.load(shadow_hand())
    opening = np.clip(0.0, shadow.joint_limits[:, 0], shadow.joint_limits[:, 1])
    for joint, value in SHADOW_PREGRASP.items():
        opening[shadow.joint_names.index(joint)] = value
    return shadow, opening, SHADOW_APPROACH
