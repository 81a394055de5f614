"""``graspkit validate DIR --format dexgraspbench``: the benchmark's files and its summary."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from graspkit import hand, sim
from tests.test_cli_grasp import run, run_json


@pytest.fixture(scope="module")
def grasp_folder(tmp_path_factory, power_grasp) -> Path:
    """Three grasps of the three-finger hand on a ball in the benchmark's files.

    The power grasp; the same with its fingers left open (no grasp, no squeeze: lost); and
    one refused, its palm 1.5 cm into the ball at the pre-grasp.
    """
    record = sim.BenchmarkGrasp.from_hand_grasp(power_grasp)
    sunk = record.palm_pose.copy()
    sunk[2, 3] += 0.045  # the palm 4.5 cm up: 1.5 cm into the ball
    folder = tmp_path_factory.mktemp("bench")
    sim.write_dexgraspbench(
        [
            record,
            replace(record, squeeze=record.pregrasp, grasp=record.pregrasp, file_qpos=None),
            replace(record, pregrasp_palm_pose=sunk, file_qpos=None),
        ],
        folder,
    )
    return folder


def test_the_summary_is_the_benchmarks_and_the_numbers_sim_evaluates(capsys, grasp_folder):
    report = run_json(
        capsys, "validate", str(grasp_folder), "--format", "dexgraspbench", "--hand",
        "three_finger", "--workers", "1",
    )  # fmt: skip
    rows = report["grasps"]
    assert [row["source"] for row in rows] == sorted(row["source"] for row in rows)
    read = sim.read_dexgraspbench(grasp_folder, hand.models.load("three_finger"))
    direct = sim.evaluate(read, workers=1)
    assert [row["success"] for row in rows] == direct.success.tolist() == [True, False, False]
    np.testing.assert_allclose(
        [row["max_displacement_mm"] for row in rows[:2]],
        1000 * direct.displacement[:2].max(axis=1),
    )
    summary = report["summary"]
    assert summary["held"] == 1 and summary["count"] == 3 and summary["refused"] == 1
    assert summary["success_rate"] == pytest.approx(1 / 3)
    assert summary["objects"] == 1 and summary["object_success_rate"] == 1.0
    [(pair, times)] = summary["refusals"].items()
    assert times == 1 and "object" in pair and pair == rows[2]["refusal"]
    assert rows[2]["max_displacement_mm"] is None  # refused: not simulated (NaN)
    simulated = [row["max_displacement_mm"] for row in rows[:2]]
    assert summary["mean_displacement_mm"] == pytest.approx(np.mean(simulated))


def test_the_text_names_the_refused_pair(capsys, grasp_folder):
    status, out, _ = run(
        capsys, "validate", str(grasp_folder), "--format", "dexgraspbench", "--hand",
        "three_finger", "--workers", "1",
    )  # fmt: skip
    assert status == 0
    assert "Held 1 of 3 (success rate 33.33 %), 1 refused for penetration" in out
    assert "object success rate 100 %" in out and "refused 1 x:" in out


def test_without_a_hand_it_says_so_in_one_line(capsys, grasp_folder):
    status, _, err = run(capsys, "validate", str(grasp_folder), "--format", "dexgraspbench")
    assert status == 2 and err.count("\n") == 1 and "give --hand" in err
