"""A small scene description that renders to matplotlib (PNG/SVG/PDF) or plotly (HTML).

Figures are lists of panels, each a list of items (points, segments, polylines, triangle
meshes) in metres; colours come from the Okabe–Ito palette, which stays distinct for the
common forms of colour blindness.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

OKABE_ITO = {
    "orange": "#E69F00",
    "sky": "#56B4E9",
    "green": "#009E73",
    "yellow": "#F0E442",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "purple": "#CC79A7",
    "grey": "#999999",
}
"""The Okabe–Ito colour-blind-safe palette."""


@dataclass
class Points:
    """Markers at ``xyz (n, 3)``."""

    xyz: NDArray[np.float64]
    color: str
    label: str
    size: float = 40.0


@dataclass
class Segments:
    """Straight segments ``start (n, 3)`` to ``end (n, 3)``; arrowheads when ``arrows``."""

    start: NDArray[np.float64]
    end: NDArray[np.float64]
    color: str
    label: str
    arrows: bool = False
    width: float = 1.5


@dataclass
class Polyline:
    """A path through ``xyz (n, 3)``."""

    xyz: NDArray[np.float64]
    color: str
    label: str
    width: float = 2.0


@dataclass
class Mesh:
    """A triangle mesh ``vertices (v, 3)``, ``faces (f, 3)``."""

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    color: str
    label: str
    opacity: float = 0.3


@dataclass
class Panel:
    """One 3-D view: items, a title and axis labels (with units)."""

    title: str
    items: list = field(default_factory=list)
    axes: tuple[str, str, str] = ("x (m)", "y (m)", "z (m)")


@dataclass
class Figure:
    """Panels side by side, and a title. Save it with :func:`graspkit.viz.save`."""

    title: str
    panels: list[Panel]


def bounds(panel: Panel) -> tuple[NDArray, NDArray]:
    """Lower and upper corners of a cube holding every item (for equal aspect)."""
    points = []
    for item in panel.items:
        if isinstance(item, Points | Polyline):
            points.append(item.xyz)
        elif isinstance(item, Segments):
            points += [item.start, item.end]
        elif isinstance(item, Mesh):
            points.append(item.vertices)
    stacked = np.vstack(points) if points else np.zeros((1, 3))
    centre = 0.5 * (stacked.min(axis=0) + stacked.max(axis=0))
    half = 0.5 * float(np.max(stacked.max(axis=0) - stacked.min(axis=0))) or 1.0
    return centre - 1.05 * half, centre + 1.05 * half
