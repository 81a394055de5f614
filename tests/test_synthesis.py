"""Synthesis: antipodal pairs and the search."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import graspkit as gk
from graspkit import objects, synthesis

MESHES = Path(__file__).resolve().parent.parent / "examples" / "objects"


@pytest.mark.parametrize(
    "obj",
    [
        objects.Box([0.08, 0.05, 0.04]),
        objects.Cylinder(0.03, 0.1),
        objects.load(MESHES / "cup.stl"),
    ],
    ids=["box", "cylinder", "cup"],
)
def test_antipodal_pairs_pass_the_friction_cone_test(obj) -> None:
    mu = 0.4
    pairs = synthesis.antipodal(obj, 100, mu, seed=0)
    assert pairs.positions.shape[1:] == (2, 3)
    d = pairs.positions[:, 1] - pairs.positions[:, 0]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    limit = np.cos(np.arctan(mu))
    assert np.all(np.sum(d * pairs.normals[:, 0], axis=1) >= limit - 1e-12)
    assert np.all(np.sum(-d * pairs.normals[:, 1], axis=1) >= limit - 1e-12)


def test_soft_finger_antipodal_grasps_are_force_closure() -> None:
    obj = objects.Box([0.08, 0.05, 0.04])
    pairs = synthesis.antipodal(obj, 50, 0.3, seed=1)
    # Strictly inside the cones: the same pairs with more friction, and torsion.
    soft = gk.Grasp(pairs.positions, pairs.rotations, gk.SoftFinger(0.35, 0.002), pairs.center)
    result = gk.force_closure(soft)
    assert np.all(result.is_closure) and np.all(result.verify())


def test_search_on_a_sphere_reaches_the_equilateral_grasp() -> None:
    ball = objects.Sphere(0.05)
    angles = 2 * np.pi * np.arange(3) / 3
    points = 0.05 * np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], -1)
    reference = gk.quality.epsilon(
        gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5)), torque_scale=0.05
    )
    result = synthesis.search(ball, fingers=3, model=gk.HardFinger(0.5), budget=6000, seed=0)
    assert result.torque_scale == pytest.approx(0.05)
    assert result.scores[0] >= 0.99 * reference
    # The reported score is the grasp's ε.
    assert gk.quality.epsilon(result.grasps[0], torque_scale=0.05) == pytest.approx(
        result.scores[0]
    )


def test_search_beats_random_sampling_with_the_same_budget() -> None:
    """On average over the shipped objects (and two seeds), with equal evaluation budgets."""
    budget = 2000
    search_best, random_best = [], []
    for path in sorted(MESHES.glob("*.stl")):
        obj = objects.load(path)
        for seed in (0, 1):
            rng = np.random.default_rng(seed)
            points, normals = synthesis.random_grasps(obj, 3, budget, rng, 0.0)
            grasp = gk.Grasp.from_normals(points, normals, gk.HardFinger(0.5), obj.center_of_mass)
            random_best.append(np.max(gk.quality.epsilon(grasp, torque_scale=obj.max_radius)))
            found = synthesis.search(obj, fingers=3, budget=budget, seed=seed)
            assert found.evaluations == budget
            search_best.append(found.scores[0])
    assert np.mean(search_best) > np.mean(random_best)


def test_search_is_reproducible_and_respects_spacing() -> None:
    obj = objects.Box([0.08, 0.05, 0.04])
    first = synthesis.search(obj, budget=300, seed=3, min_spacing=0.03)
    second = synthesis.search(obj, budget=300, seed=3, min_spacing=0.03)
    np.testing.assert_array_equal(first.scores, second.scores)
    gaps = np.linalg.norm(
        first.grasps.positions[:, :, None] - first.grasps.positions[:, None], axis=-1
    )
    gaps[:, np.arange(3), np.arange(3)] = np.inf
    assert np.all(gaps.min(axis=(1, 2))[first.scores > -np.inf] >= 0.03)
    assert np.all(np.diff(first.scores) <= 0)


def test_bad_arguments() -> None:
    obj = objects.Sphere(0.05)
    with pytest.raises(ValueError, match="fingers"):
        synthesis.search(obj, fingers=1)
    with pytest.raises(ValueError, match="metric"):
        synthesis.search(obj, metric="volume")
    with pytest.raises(ValueError, match="mu"):
        synthesis.antipodal(obj, 10, mu=-1.0)


def test_sample_command_writes_parquet_with_every_metric(tmp_path, capsys) -> None:
    import pyarrow.parquet as pq

    from graspkit.cli import main

    out = tmp_path / "grasps.parquet"
    mesh = MESHES / "l_bracket.stl"
    assert main(["sample", str(mesh), "--fingers", "3", "-n", "300", "--out", str(out)]) == 0
    assert "force closure" in capsys.readouterr().out
    table = pq.read_table(out).to_pydict()
    assert len(table["grasp"]) == 300
    for column in ("p0_x", "n2_z", "epsilon", "volume", "min_singular", "isotropy"):
        assert column in table
    obj = objects.load(mesh)
    points = np.stack([[table[f"p{i}_{a}"] for a in "xyz"] for i in range(3)], 0).transpose(
        2, 0, 1
    )
    normals = np.stack([[table[f"n{i}_{a}"] for a in "xyz"] for i in range(3)], 0).transpose(
        2, 0, 1
    )
    grasp = gk.Grasp.from_normals(
        points[:20], normals[:20], gk.HardFinger(0.5), obj.center_of_mass
    )
    np.testing.assert_allclose(
        table["epsilon"][:20], gk.quality.epsilon(grasp, torque_scale=obj.max_radius)
    )
    assert main(["sample", str(mesh), "-n", "10", "--out", str(tmp_path / "x.csv")]) == 2
    assert main(["sample", str(tmp_path / "missing.stl"), "--out", str(out)]) == 2


def test_search_command_prints_a_ranked_table(capsys) -> None:
    from graspkit.cli import main

    assert main(["search", str(MESHES / "cup.stl"), "--budget", "400", "--top", "4"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("Best 4 grasps") and len(lines) == 2 + 4
    values = [float(line.split()[1]) for line in lines[2:]]
    assert values == sorted(values, reverse=True)
