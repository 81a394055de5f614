"""Synthesis: antipodal pairs and the search."""

from __future__ import annotations

import inspect
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graspkit as gk
from graspkit import defaults, objects, synthesis
from graspkit.errors import InputError
from graspkit.synthesis import contact_search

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
    assert np.all(gaps.min(axis=(1, 2)) >= 0.03)
    assert np.all(np.isfinite(first.scores)) and np.all(np.diff(first.scores) <= 0)
    assert first.min_spacing == 0.03 and first.evaluations == 300


def test_bad_arguments() -> None:
    obj = objects.Sphere(0.05)
    with pytest.raises(ValueError, match="fingers"):
        synthesis.search(obj, fingers=1)
    with pytest.raises(ValueError, match="metric"):
        synthesis.search(obj, metric="volume")
    with pytest.raises(ValueError, match="mu"):
        synthesis.antipodal(obj, 10, mu=-1.0)
    with pytest.raises(InputError, match="top"):
        synthesis.search(obj, top=0)
    with pytest.raises(InputError, match="model"):
        synthesis.search(obj, model="hard")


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
    assert main(["sample", str(mesh), "-n", "10", "--out", str(tmp_path / "x.xlsx")]) == 2
    assert main(["sample", str(tmp_path / "missing.stl"), "--out", str(out)]) == 2


def test_search_command_prints_a_ranked_table(capsys) -> None:
    from graspkit.cli import main

    assert main(["search", str(MESHES / "cup.stl"), "--budget", "400", "--top", "4"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("Best 4 grasps") and len(lines) == 2 + 4
    values = [float(line.split()[1]) for line in lines[2:]]
    assert values == sorted(values, reverse=True)


BOX = objects.Box([0.08, 0.05, 0.04])


def pairwise_gaps(points: np.ndarray) -> np.ndarray:
    """Smallest contact distance per grasp, by brute force over the pairs."""
    k = points.shape[1]
    return np.array(
        [
            min(np.linalg.norm(grasp[i] - grasp[j]) for i in range(k) for j in range(i + 1, k))
            for grasp in points
        ]
    )


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    spacing=st.floats(0.0, 0.045),
    fingers=st.integers(2, 4),
    seed=st.integers(0, 2**31 - 1),
)
def test_every_returned_grasp_meets_the_spacing(spacing: float, fingers: int, seed: int) -> None:
    points, normals = synthesis.random_grasps(BOX, fingers, 40, seed, spacing)
    assert points.shape == normals.shape == (40, fingers, 3)
    assert np.all(pairwise_gaps(points) >= spacing)
    found = synthesis.search(
        BOX, fingers=fingers, budget=64, seed=seed, min_spacing=spacing, population=16, top=8
    )
    assert 1 <= len(found.scores) <= 8 and np.all(np.isfinite(found.scores))
    assert np.all(pairwise_gaps(found.grasps.positions) >= spacing)
    assert found.evaluations == 64 and 0 <= found.rejected <= 64 - 16
    if spacing == 0.0:
        assert found.rejected == 0
    pairs = synthesis.antipodal(BOX, 30, 0.5, seed=seed, candidates=300, min_spacing=spacing)
    assert np.all(pairwise_gaps(pairs.positions) >= spacing)


def test_rejected_proposals_are_not_scored(monkeypatch) -> None:
    scored = []
    score = contact_search._score

    def counting(o, points, *args):
        scored.append(len(points))
        return score(o, points, *args)

    monkeypatch.setattr(contact_search, "_score", counting)
    found = synthesis.search(BOX, budget=200, seed=4, min_spacing=0.045, population=20)
    assert found.rejected > 0  # a tight spacing for this box: some moves break it
    assert sum(scored) == found.evaluations - found.rejected == 200 - found.rejected
    assert np.all(pairwise_gaps(found.grasps.positions) >= 0.045)


def test_an_impossible_spacing_says_how_many_grasps_violate_it() -> None:
    diagonal = float(np.linalg.norm([0.08, 0.05, 0.04]))
    with pytest.raises(InputError, match=r"min_spacing: 7 of 7 random 3-finger grasps.*70,000"):
        synthesis.random_grasps(BOX, 3, 7, 0, diagonal * 1.01)
    with pytest.raises(InputError, match=r"min_spacing: 8 of 8"):
        synthesis.search(BOX, min_spacing=diagonal * 1.01, population=8)
    with pytest.raises(InputError, match="min_spacing"):
        synthesis.antipodal(BOX, 10, 0.5, candidates=300, min_spacing=diagonal * 1.01)


@pytest.mark.parametrize(
    "call",
    [
        lambda **kw: synthesis.search(BOX, budget=40, **kw),
        lambda **kw: synthesis.random_grasps(BOX, 3, 10, **kw),
        lambda **kw: synthesis.antipodal(BOX, 10, 0.5, **kw),
    ],
    ids=["search", "random_grasps", "antipodal"],
)
def test_negative_spacing_and_seeds_are_refused(call) -> None:
    with pytest.raises(InputError, match="min_spacing"):
        call(min_spacing=-0.01)
    seed = "rng" if "random_grasps" in inspect.getsource(call) else "seed"
    for bad in (-1, 2.5, True):
        with pytest.raises(InputError, match="seed must be an integer >= 0"):
            call(**{seed: bad})


def test_defaults_are_the_shared_defaults() -> None:
    search = inspect.signature(synthesis.search).parameters
    assert search["budget"].default == defaults.SEARCH_BUDGET
    assert search["fingers"].default == defaults.FINGERS
    assert search["seed"].default == defaults.SEED
    assert search["edges"].default == defaults.EDGES
    antipodal = inspect.signature(synthesis.antipodal).parameters
    assert antipodal["mu"].default == defaults.MU and antipodal["seed"].default == defaults.SEED
    sample = inspect.signature(objects.GraspObject.sample_surface).parameters
    assert sample["seed"].default == defaults.SEED
    found = synthesis.search(objects.Sphere(0.05))
    assert found.evaluations == defaults.SEARCH_BUDGET
    assert found.grasps.positions.shape[1] == defaults.FINGERS
    assert all(m == gk.HardFinger(defaults.MU) for m in found.grasps.models)
    quick = synthesis.search(objects.Sphere(0.05), budget=64)
    again = synthesis.search(objects.Sphere(0.05), budget=64, seed=defaults.SEED)
    np.testing.assert_array_equal(quick.scores, again.scores)


def test_progress_counts_every_evaluated_grasp(capsys) -> None:
    counts: list[int] = []
    found = synthesis.search(BOX, budget=150, population=16, progress=counts.append)
    assert sum(counts) == found.evaluations == 150
    assert counts[0] == 16 and max(counts) <= 16 and counts[-1] == 150 - 16 * 9
    assert len(counts) == len(found.history)
    np.testing.assert_array_equal(np.cumsum(counts), found.history[:, 0])
    quiet = synthesis.search(BOX, budget=150, population=16)
    np.testing.assert_array_equal(found.scores, quiet.scores)  # progress changes nothing
    capsys.readouterr()
    synthesis.search(BOX, budget=64, progress=True)
    bar = capsys.readouterr().err
    assert "/64" in bar and "grasp" in bar  # a tqdm bar counting grasps, erased at the end
    with pytest.raises(InputError, match="progress"):
        synthesis.search(BOX, budget=64, progress="yes")


def test_undecided_scores_are_never_kept_nor_returned(monkeypatch) -> None:
    produced = []
    score = contact_search._score

    def sometimes_undecided(o, points, *args):
        values = score(o, points, *args).copy()
        values[::3] = np.nan  # as quality.epsilon reports an undecided force closure
        produced.append(int(np.isnan(values).sum()))
        return values

    monkeypatch.setattr(contact_search, "_score", sometimes_undecided)
    found = synthesis.search(BOX, budget=200, seed=2, population=20)
    assert found.undecided == sum(produced) > 0
    assert np.all(np.isfinite(found.scores)) and np.all(np.isfinite(found.history))
    monkeypatch.undo()
    truth = gk.quality.epsilon(found.grasps, torque_scale=BOX.max_radius)
    np.testing.assert_allclose(found.scores, truth)
    assert found.scores[0] > 0


def test_the_package_keeps_its_public_names_and_has_no_top_level_hand_search() -> None:
    import importlib

    from graspkit.synthesis import palm_search, sampling

    assert synthesis.search is contact_search.search and callable(synthesis.search)
    assert synthesis.hand_search is palm_search.hand_search  # the function, not a module
    assert synthesis.HandSearchResult is palm_search.HandSearchResult
    assert synthesis.random_grasps is sampling.random_grasps
    assert synthesis.antipodal is sampling.antipodal
    assert set(synthesis.__all__) <= set(dir(synthesis))
    assert not hasattr(synthesis, "min_gaps")
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("graspkit.hand_search")


@pytest.mark.parametrize(
    ("function", "positional", "too_many"),
    [
        ("search", ["o", "fingers"], (BOX, 3, gk.HardFinger(0.5))),
        ("hand_search", ["scene", "budget"], (None, 10, 0)),  # refused before the scene is read
    ],
)
def test_long_signatures_take_keywords_after_the_first_arguments(
    function, positional, too_many
) -> None:
    call = getattr(synthesis, function)
    parameters = list(inspect.signature(call).parameters.values())
    kinds = inspect.Parameter
    assert [p.name for p in parameters if p.kind is kinds.POSITIONAL_OR_KEYWORD] == positional
    assert all(p.kind is kinds.KEYWORD_ONLY for p in parameters[len(positional) :])
    with pytest.raises(TypeError, match="positional"):
        call(*too_many)
