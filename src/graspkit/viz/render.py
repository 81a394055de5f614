"""Rendering of :mod:`graspkit.viz.scene` figures: matplotlib files and self-contained HTML.

Nothing here changes global state: matplotlib figures are made with its object-oriented API
(``matplotlib.figure.Figure`` on an Agg canvas), never through ``pyplot`` or
``matplotlib.use``, so the caller's backend and pyplot's figure list stay as they were.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import numpy as np

from graspkit.errors import InputError, MissingExtraError
from graspkit.viz.scene import Figure, Mesh, Points, Polyline, Segments, bounds

STATIC = (".png", ".svg", ".pdf")
"""File suffixes :func:`save` writes through matplotlib (``.html`` goes through plotly)."""

PANEL_SIZE = (6.0, 5.0)
"""Size of one panel of a matplotlib figure, in inches (width, height)."""

DPI = 100
"""Dots per inch of PNG pictures."""

ARROW_HEAD = 0.25
"""Arrowheads' length as a fraction of their arrow (matplotlib)."""

HTML_MARKER = 5
"""Marker diameter of points in HTML pictures (plotly pixels)."""

HTML_LINE = 4
"""Line width of paths and segments in HTML pictures (plotly pixels)."""


def _need(package: str, feature: str) -> None:
    """Import ``package`` or raise :class:`MissingExtraError` naming the ``viz`` extra."""
    try:
        importlib.import_module(package)
    except ImportError as exc:
        raise MissingExtraError("viz", package, feature) from exc


def to_matplotlib(figure: Figure, size: tuple[float, float] = PANEL_SIZE, dpi: int = DPI):
    """Render a figure with matplotlib: one 3-D axes per panel (equal aspect, labelled, legend).

    The figure is a ``matplotlib.figure.Figure`` on an Agg canvas, not registered with
    ``pyplot``: save it with ``fig.savefig(...)``; nothing needs closing.

    Parameters
    ----------
    figure : graspkit.viz.Figure
        The scene description.
    size : (float, float)
        Width and height of one panel, in inches.
    dpi : int
        Dots per inch.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    MissingExtraError
        Without matplotlib (the ``viz`` extra).

    """
    _need("matplotlib", "PNG, SVG and PDF pictures")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure as MatplotlibFigure
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the "3d" projection)
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    count = len(figure.panels)
    fig = MatplotlibFigure(figsize=(size[0] * count, size[1]), dpi=dpi)
    FigureCanvasAgg(fig)
    fig.suptitle(figure.title)
    for index, panel in enumerate(figure.panels):
        ax = fig.add_subplot(1, count, index + 1, projection="3d")
        ax.computed_zorder = False  # insertion order: figures add surfaces first, markers last
        for item in panel.items:
            if isinstance(item, Mesh):
                triangles = item.vertices[item.faces]
                ax.add_collection3d(
                    Poly3DCollection(
                        triangles,
                        facecolor=item.color,
                        alpha=item.opacity,
                        edgecolor="none",
                        label=item.label,
                    )
                )
            elif isinstance(item, Points):
                ax.scatter(
                    *item.xyz.T, color=item.color, s=item.size, label=item.label, depthshade=False
                )
            elif isinstance(item, Polyline):
                ax.plot(*item.xyz.T, color=item.color, lw=item.width, label=item.label, zorder=2)
            elif isinstance(item, Segments):
                first = True
                for a, b in zip(item.start, item.end, strict=True):
                    ax.plot(
                        *np.stack([a, b]).T,
                        color=item.color,
                        lw=item.width,
                        label=item.label if first else None,
                    )
                    first = False
                if item.arrows and len(item.start):
                    d = item.end - item.start
                    ax.quiver(*item.start.T, *d.T, color=item.color, arrow_length_ratio=ARROW_HEAD)
        low, high = bounds(panel)
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(low[1], high[1])
        ax.set_zlim(low[2], high[2])
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel(panel.axes[0])
        ax.set_ylabel(panel.axes[1])
        ax.set_zlabel(panel.axes[2])
        ax.set_title(panel.title)
        ax.legend(loc="upper left", fontsize="small")
    return fig


def to_plotly(figure: Figure):
    """Render a figure with plotly: one 3-D scene per panel (equal aspect, labelled).

    Parameters
    ----------
    figure : graspkit.viz.Figure
        The scene description.

    Returns
    -------
    plotly.graph_objects.Figure

    Raises
    ------
    MissingExtraError
        Without plotly (the ``viz`` extra).

    """
    _need("plotly", "HTML pictures")
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    count = len(figure.panels)
    fig = make_subplots(
        rows=1,
        cols=count,
        specs=[[{"type": "scene"}] * count],
        subplot_titles=[p.title for p in figure.panels],
    )
    for index, panel in enumerate(figure.panels):
        for item in panel.items:
            for trace in _plotly_traces(go, item):
                fig.add_trace(trace, row=1, col=index + 1)
        low, high = bounds(panel)
        scene = {
            f"{axis}axis": {"title": label, "range": [low[i], high[i]]}
            for i, (axis, label) in enumerate(zip("xyz", panel.axes, strict=True))
        }
        fig.update_layout(
            **{f"scene{index + 1 if index else ''}": {**scene, "aspectmode": "cube"}}
        )
    fig.update_layout(title=figure.title, showlegend=True)
    return fig


def _plotly_traces(go, item) -> list:
    if isinstance(item, Mesh):
        v, f = item.vertices, item.faces
        return [
            go.Mesh3d(
                x=v[:, 0],
                y=v[:, 1],
                z=v[:, 2],
                i=f[:, 0],
                j=f[:, 1],
                k=f[:, 2],
                color=item.color,
                opacity=item.opacity,
                name=item.label,
                showlegend=True,
            )
        ]
    if isinstance(item, Points):
        return [
            go.Scatter3d(
                x=item.xyz[:, 0],
                y=item.xyz[:, 1],
                z=item.xyz[:, 2],
                mode="markers",
                marker={"color": item.color, "size": HTML_MARKER},
                name=item.label,
            )
        ]
    if isinstance(item, Polyline):
        return [
            go.Scatter3d(
                x=item.xyz[:, 0],
                y=item.xyz[:, 1],
                z=item.xyz[:, 2],
                mode="lines",
                line={"color": item.color, "width": HTML_LINE},
                name=item.label,
            )
        ]
    gaps = np.full((len(item.start), 1, 3), np.nan)
    path = np.concatenate([item.start[:, None], item.end[:, None], gaps], axis=1).reshape(-1, 3)
    return [
        go.Scatter3d(
            x=path[:, 0],
            y=path[:, 1],
            z=path[:, 2],
            mode="lines",
            line={"color": item.color, "width": HTML_LINE},
            name=item.label,
        )
    ]


def save(figure: Figure, path: str | Path) -> Path:
    """Write ``figure`` to ``.png``, ``.svg``, ``.pdf`` (matplotlib) or ``.html`` (plotly).

    HTML embeds plotly.js: one file that works offline, with no CDN link. The matplotlib
    backend in use is left alone (see the module docstring).

    Parameters
    ----------
    figure : graspkit.viz.Figure
        The scene description.
    path : str or Path
        The file to write; its suffix picks the format.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        For another file suffix.
    MissingExtraError
        Without the ``viz`` extra (an ``ImportError`` whose message names it).

    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix in STATIC:
        to_matplotlib(figure).savefig(target)
    elif suffix == ".html":
        to_plotly(figure).write_html(target, include_plotlyjs=True, full_html=True)
    else:
        raise InputError(f"--plot must end in .png, .svg, .pdf or .html, got {str(path)!r}")
    return target
