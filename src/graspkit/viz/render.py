"""Rendering of :mod:`graspkit.viz.scene` figures: matplotlib files and self-contained HTML."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspkit.errors import InputError
from graspkit.viz.scene import Figure, Mesh, Points, Polyline, Segments, bounds

STATIC = (".png", ".svg", ".pdf")


def _need(module: str):
    try:
        return __import__(module)
    except ImportError as exc:
        raise ImportError(f"pictures need {module}: pip install 'graspkit[viz]'") from exc


def to_matplotlib(figure: Figure, size: tuple[float, float] = (6.0, 5.0), dpi: int = 100):
    """A matplotlib Figure with one 3-D axes per panel (equal aspect, labelled, legend)."""
    _need("matplotlib")
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib import pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    count = len(figure.panels)
    fig = plt.figure(figsize=(size[0] * count, size[1]), dpi=dpi)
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
                    ax.quiver(*item.start.T, *d.T, color=item.color, arrow_length_ratio=0.25)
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
    """A plotly Figure with one 3-D scene per panel."""
    _need("plotly")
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
                marker={"color": item.color, "size": 5},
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
                line={"color": item.color, "width": 4},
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
            line={"color": item.color, "width": 4},
            name=item.label,
        )
    ]


def save(figure: Figure, path: str | Path) -> Path:
    """Write ``figure`` to ``.png``, ``.svg``, ``.pdf`` (matplotlib) or ``.html`` (plotly).

    HTML embeds plotly.js: one file that works offline, with no CDN link.

    Raises
    ------
    InputError
        For another file suffix.
    ImportError
        Without the ``viz`` extra.

    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix in STATIC:
        fig = to_matplotlib(figure)
        fig.savefig(target)
        from matplotlib import pyplot as plt

        plt.close(fig)
    elif suffix == ".html":
        to_plotly(figure).write_html(target, include_plotlyjs=True, full_html=True)
    else:
        raise InputError(f"--plot must end in .png, .svg, .pdf or .html, got {str(path)!r}")
    return target
