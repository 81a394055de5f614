"""Pictures: PNG decoded and checked, HTML self-contained, CLI --plot."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from matplotlib import image
from mpl_toolkits.mplot3d import proj3d

import graspkit as gk
from graspkit import hand, objects, viz
from graspkit import rolling as rl
from graspkit import surfaces as sf
from graspkit.cli import main
from graspkit.errors import MissingExtraError

from . import browser

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def three_fingers() -> gk.Grasp:
    angles = 2 * np.pi * np.arange(3) / 3
    points = 0.05 * np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], -1)
    return gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))


def test_png_has_the_right_size_is_not_blank_and_shows_the_contacts(tmp_path: Path) -> None:
    grasp = three_fingers()
    forces = gk.contact_forces(grasp, [0, 0, 1.0, 0, 0, 0], objective="min_max_normal").forces
    figure = viz.grasp(grasp, objects.Sphere(0.05), forces)
    path = viz.save(figure, tmp_path / "grasp.png")
    pixels = image.imread(path)
    assert pixels.shape[:2] == (500, 600)  # 6 x 5 inches at 100 dpi
    assert pixels[..., :3].std() > 0.05
    # Each contact marker is drawn where the 3-D axes project it.
    fig = viz.to_matplotlib(figure)
    fig.canvas.draw()
    rendered = np.asarray(fig.canvas.buffer_rgba())[..., :3] / 255.0
    ax = fig.axes[0]
    target = np.array(matplotlib.colors.to_rgb(viz.OKABE_ITO["vermillion"]))
    for point in grasp.positions:
        x, y, _ = proj3d.proj_transform(*point, ax.get_proj())
        px, py = ax.transData.transform((x, y))
        row, col = round(rendered.shape[0] - py), round(px)
        window = rendered[row - 4 : row + 5, col - 4 : col + 5].reshape(-1, 3)
        assert np.min(np.linalg.norm(window - target, axis=1)) < 0.15


@pytest.mark.parametrize("suffix", [".svg", ".pdf"])
def test_vector_formats(tmp_path: Path, suffix: str) -> None:
    path = viz.save(viz.wrench_space(three_fingers()), tmp_path / f"ws{suffix}")
    assert path.stat().st_size > 1000


def test_html_is_one_offline_file(tmp_path: Path) -> None:
    path = viz.save(viz.grasp(three_fingers(), objects.Sphere(0.05)), tmp_path / "grasp.html")
    text = path.read_text(encoding="utf-8")
    assert "Plotly.newPlot" in text and len(text) > 1_000_000  # plotly.js is embedded
    assert not re.search(r"<script[^>]+src=[\"']https?://", text)  # no CDN


def test_every_figure_renders(tmp_path: Path) -> None:
    three = hand.models.load("three_finger")
    theta = np.array([0.1, 0.6, 0.8, -0.2, 0.5, 0.9, 0.0, 0.7, 0.6])
    hg = gk.HandGrasp.at_fingertips(three, theta, gk.HardFinger(0.5))
    trajectory = rl.integrate(
        sf.Sphere(0.03),
        sf.Plane(),
        rl.ContactState([0, 0], [0, 0], 0),
        lambda t: ([0, 0, 0], [1.0, 0.5, 0]),
        t_span=(0, 1.0),
        t_eval=np.linspace(0, 1, 30),
    )
    figures = {
        "hand": viz.hand(hg),
        "rolling": viz.rolling(trajectory),
        "force": viz.wrench_space(three_fingers(), fix="force"),
        "planar": viz.grasp(
            gk.Grasp.from_normals([[1.0, 0], [-1.0, 0]], [[-1.0, 0], [1.0, 0]], gk.HardFinger(0.3))
        ),
    }
    for name, figure in figures.items():
        pixels = image.imread(viz.save(figure, tmp_path / f"{name}.png"))
        assert pixels[..., :3].std() > 0.05, name


def test_cli_plots(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    outputs = {
        "analyze": ["analyze", str(EXAMPLES / "three_fingers_sphere.yaml")],
        "roll": ["roll", str(EXAMPLES / "ball_square_loop.yaml")],
        "hand": ["hand", "three_finger"],
        "search": ["search", str(EXAMPLES / "objects" / "cup.stl"), "--budget", "200"],
    }
    for name, command in outputs.items():
        target = tmp_path / f"{name}.png"
        assert main([*command, "--plot", str(target)]) == 0, name
        assert image.imread(target)[..., :3].std() > 0.05
    capsys.readouterr()
    assert main(["hand", "three_finger", "--plot", str(tmp_path / "x.gif")]) == 2
    assert ".png" in capsys.readouterr().err


@pytest.mark.skipif(
    browser.chromium() is None, reason="needs Debian's chromium (.ci/run installs it)"
)
def test_html_renders_in_chromium_offline_without_errors(tmp_path: Path) -> None:
    import io

    path = viz.save(viz.grasp(three_fingers(), objects.Sphere(0.05)), tmp_path / "grasp.html")
    report = browser.open_page(path)
    assert report.errors == []
    assert [url for url in report.requests if not url.startswith("file://")] == []
    pixels = image.imread(io.BytesIO(report.screenshot), format="png")
    assert pixels.shape[0] > 300 and pixels[..., :3].std() > 0.02


def test_plot_without_the_viz_extra_says_which_extra(tmp_path: Path, capsys, monkeypatch) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "matplotlib", None)  # as if not installed
    target = tmp_path / "x.png"
    assert main(["hand", "three_finger", "--plot", str(target)]) == 2
    err = capsys.readouterr().err.strip()
    assert "graspkit[viz]" in err and len(err.splitlines()) == 1
    assert not target.exists()


GLOBAL_STATE = textwrap.dedent(
    """
    import sys, tempfile, pathlib
    import matplotlib
    raw = dict.__getitem__(matplotlib.rcParams, "backend")  # unresolved: no get_backend() yet
    import numpy as np
    import graspkit as gk
    from graspkit import objects, viz
    points = 0.05 * np.array([[1.0, 0, 0], [-0.5, 0.8, 0], [-0.5, -0.8, 0]])
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    folder = pathlib.Path(tempfile.mkdtemp())
    for suffix in (".png", ".svg", ".pdf"):
        viz.save(viz.grasp(grasp, objects.Sphere(0.05)), folder / f"grasp{suffix}")
        assert (folder / f"grasp{suffix}").stat().st_size > 1000
    fig = viz.to_matplotlib(viz.wrench_space(grasp))
    fig.canvas.draw()
    assert "matplotlib.pyplot" not in sys.modules, "pyplot was imported"
    assert dict.__getitem__(matplotlib.rcParams, "backend") is raw, "the backend was set"
    print(matplotlib.get_backend())
    """
)


@pytest.mark.parametrize("backend", [None, "svg", "pdf"])
def test_pictures_leave_the_backend_and_pyplot_alone(backend: str | None) -> None:
    """In a fresh interpreter: no pyplot import, no backend switch, whatever MPLBACKEND says."""
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    if backend is not None:
        env["MPLBACKEND"] = backend
    run = subprocess.run(
        [sys.executable, "-c", GLOBAL_STATE], env=env, capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr
    if backend is not None:
        assert run.stdout.strip() == backend


def test_to_matplotlib_gives_a_figure_outside_pyplot() -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = viz.to_matplotlib(viz.grasp(three_fingers()))
    assert type(fig) is Figure and isinstance(fig.canvas, FigureCanvasAgg)
    assert fig.canvas.manager is None  # pyplot's figures have a manager; this one is not one


@pytest.mark.parametrize(
    ("package", "suffix"), [("matplotlib", ".png"), ("matplotlib", ".pdf"), ("plotly", ".html")]
)
def test_a_missing_package_names_the_viz_extra(tmp_path, monkeypatch, package, suffix) -> None:
    for name in list(sys.modules):
        if name == package or name.startswith(package + "."):
            monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, package, None)  # as if not installed
    target = tmp_path / f"x{suffix}"
    with pytest.raises(MissingExtraError, match=r"graspkit\[viz\]") as caught:
        viz.save(viz.grasp(three_fingers()), target)
    assert isinstance(caught.value, ImportError)
    assert caught.value.extra == "viz" and caught.value.package == package
    assert package in str(caught.value) and not target.exists()


def test_zero_forces_draw_without_dividing_by_zero(tmp_path: Path) -> None:
    grasp = three_fingers()
    figure = viz.grasp(grasp, forces=np.zeros(9))
    arrows = next(item for item in figure.panels[0].items if item.label == "contact forces")
    np.testing.assert_array_equal(arrows.start, arrows.end)  # zero-length arrows at contacts
    np.testing.assert_array_equal(arrows.end, grasp.positions)
    # Non-zero forces: the largest arrow is CONE_LENGTH times the contacts' spread.
    forces = gk.contact_forces(grasp, [0, 0, 1.0, 0, 0, 0], objective="min_max_normal").forces
    drawn = viz.grasp(grasp, forces=forces).panels[0].items
    arrows = next(item for item in drawn if item.label == "contact forces")
    longest = np.max(np.linalg.norm(arrows.end - arrows.start, axis=1))
    spread = np.ptp(grasp.positions, axis=0).max()
    peak = np.max(np.abs(forces))
    lengths = np.linalg.norm(forces.reshape(3, 3), axis=1)
    assert longest == pytest.approx(viz.figures.CONE_LENGTH * spread * lengths.max() / peak)
    assert image.imread(viz.save(figure, tmp_path / "zero.png"))[..., :3].std() > 0.05
