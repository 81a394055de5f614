"""``graspkit learn train|eval``: the numbers are graspkit.learn's; bad input: one line, exit 2."""

from __future__ import annotations

import json
import math

import pytest

torch = pytest.importorskip("torch")

from graspkit import learn  # noqa: E402
from graspkit.learn.model import FORMAT_VERSION  # noqa: E402
from tests.learn_data import write_dataset  # noqa: E402
from tests.test_cli_grasp import run  # noqa: E402
from tests.test_learn import OBJECTS  # noqa: E402

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return write_dataset(tmp_path_factory.mktemp("cli-learn") / "grasps", OBJECTS, count=60)


@pytest.fixture(scope="module")
def trained(folder, tmp_path_factory):
    path = tmp_path_factory.mktemp("cli-model") / "model.pt"
    out = learn.train(folder, epochs=2, holdout=["bar"], width=8, progress=False)
    out.model.save(path)
    return path


def one_line_error(status: int, err: str, *parts: str) -> None:
    assert status == 2
    assert err.startswith("graspkit: error: ") and err.count("\n") == 1, err
    for part in parts:
        assert part in err, err


def test_train_writes_a_model_and_reports_the_split(capsys, folder, tmp_path):
    out = tmp_path / "m.pt"
    status, text, err = run(
        capsys, "learn", "train", str(folder), "--out", str(out), "--epochs", "2",
        "--width", "8", "--holdout", "ball,can",
    )  # fmt: skip
    assert status == 0, err
    assert "held out (2): ball, can" in text and "Trained on 120 grasps of 2 objects" in text
    model = learn.load(out)
    assert model.training["held_out"] == ["ball", "can"] and model.net.width == 8


def test_train_json_and_a_share_held_out(capsys, folder, tmp_path):
    status, text, err = run(
        capsys, "learn", "train", str(folder), "--out", str(tmp_path / "m.pt"),
        "--epochs", "1", "--width", "8", "--holdout", "0.5", "--seed", "3", "--json",
    )  # fmt: skip
    assert status == 0, err
    summary = json.loads(text)
    assert len(summary["held_out"]) == 2 and len(summary["trained_on"]) == 2
    assert not set(summary["held_out"]) & set(summary["trained_on"])


def test_eval_prints_the_library_numbers(capsys, folder, trained, tmp_path):
    status, text, err = run(capsys, "learn", "eval", str(trained), str(folder), "--json")
    assert status == 0, err
    found = json.loads(text)
    scores = learn.evaluate(learn.load(trained), folder)
    assert found["objects"] == ["bar"] and found["grasps"] == scores.grasps == 60
    for name in ("closure_auc", "epsilon_r2", "epsilon_spearman", "calibration_error"):
        value = math.nan if found[name] is None else found[name]  # JSON null: not computable
        assert value == pytest.approx(getattr(scores, name), nan_ok=True), name
    plot = tmp_path / "calibration.png"
    status, text, err = run(
        capsys, "learn", "eval", str(trained), str(folder), "--plot", str(plot)
    )
    assert status == 0, err
    assert "closure ROC AUC" in text and "faster" in text and plot.stat().st_size > 1000


@pytest.mark.parametrize(
    ("argv", "parts"),
    [
        (["learn", "train", "{missing}", "--out", "{tmp}/m.pt"], ["is not a folder"]),
        (["learn", "train", "{folder}", "--out", "{tmp}/m.txt"], ["--out must end in .pt"]),
        (["learn", "train", "{folder}", "--out", "{tmp}/no/m.pt"], ["--out", "does not exist"]),
        # Checked before training: /proc takes no new files, for root too.
        (
            ["learn", "train", "{folder}", "--out", "/proc/m.pt"],
            ["--out: cannot write in '/proc'"],
        ),
        (["learn", "train", "{folder}", "--out", "{tmp}/m.pt", "--holdout", "2"], ["--holdout"]),
        (
            ["learn", "train", "{folder}", "--out", "{tmp}/m.pt", "--holdout", "zebra"],
            ["holdout: the dataset holds no object 'zebra'"],
        ),
        (["learn", "train", "{folder}", "--out", "{tmp}/m.pt", "--epochs", "0"], ["--epochs"]),
        (["learn", "eval", "{missing}", "{folder}"], ["does not exist"]),
        (["learn", "eval", "{model}", "{folder}", "--plot", "{tmp}/c.html"], ["--plot"]),
        (["learn", "eval", "{junk}", "{folder}"], ["junk.pt", "not a graspkit model file"]),
        (["learn", "eval", "{old}", "{folder}"], ["old.pt", f"format version {FORMAT_VERSION}"]),
        (["learn"], ["learn"]),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, folder, trained, tmp_path, argv, parts):
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"\x00 not a model")
    stored = torch.load(trained, weights_only=True)
    stored["format_version"] = FORMAT_VERSION + 1
    torch.save(stored, tmp_path / "old.pt")
    names = {
        "missing": str(tmp_path / "missing"),
        "tmp": str(tmp_path),
        "folder": str(folder),
        "model": str(trained),
        "junk": str(junk),
        "old": str(tmp_path / "old.pt"),
    }
    status, _, err = run(capsys, *[a.format(**names) for a in argv])
    one_line_error(status, err, *parts)


def test_eval_on_objects_all_trained_on_is_refused(capsys, folder, tmp_path):
    path = tmp_path / "m.pt"
    learn.train(folder, epochs=1, holdout=["bar"], width=8, progress=False).model.save(path)
    other = write_dataset(tmp_path / "seen", {"ball": OBJECTS["ball"]}, count=20)
    status, _, err = run(capsys, "learn", "eval", str(path), str(other))
    one_line_error(status, err, "trained on every one of its 1 objects")


def test_search_with_the_learned_proposer_prints_the_library_grasps(capsys):
    from graspkit import objects, synthesis

    status, text, err = run(
        capsys, "search", "examples/objects/cup.stl", "--proposer", "learned", "--budget", "40",
        "--top", "3", "--json",
    )  # fmt: skip
    assert status == 0, err
    found = json.loads(text)
    library = synthesis.search(
        objects.load("examples/objects/cup.stl"), budget=40, top=3, proposer="learned"
    )
    scores = [grasp["epsilon"] for grasp in found["grasps"]]
    assert scores == pytest.approx(library.scores.tolist(), rel=1e-12)
