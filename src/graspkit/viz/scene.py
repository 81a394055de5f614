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


BOUNDS_PADDING = 1.05
"""Half-side of a panel's cube of axes, as a multiple of the half-extent of its items."""

EMPTY_HALF_SIDE = 1.0
"""Half-side (m) of the cube of axes of a panel whose items have no extent."""


@dataclass
class Points:
    """Markers.

    Attributes
    ----------
    xyz : ndarray, shape (n, 3)
        Where (m).
    color : str
        A matplotlib/plotly colour (see :data:`OKABE_ITO`).
    label : str
        Legend entry.
    size : float
        Marker area (matplotlib points²).

    """

    xyz: NDArray[np.float64]
    color: str
    label: str
    size: float = 40.0


@dataclass
class Segments:
    """Straight segments from ``start`` to ``end``.

    Attributes
    ----------
    start, end : ndarray, shape (n, 3)
        Ends of the segments (m).
    color : str
        Colour.
    label : str
        Legend entry.
    arrows : bool
        Draw arrowheads at ``end``.
    width : float
        Line width (points).

    """

    start: NDArray[np.float64]
    end: NDArray[np.float64]
    color: str
    label: str
    arrows: bool = False
    width: float = 1.5


@dataclass
class Polyline:
    """A path.

    Attributes
    ----------
    xyz : ndarray, shape (n, 3)
        The points it passes through, in order (m).
    color : str
        Colour.
    label : str
        Legend entry.
    width : float
        Line width (points).

    """

    xyz: NDArray[np.float64]
    color: str
    label: str
    width: float = 2.0


@dataclass
class Mesh:
    """A triangle mesh, drawn translucent.

    Attributes
    ----------
    vertices : ndarray, shape (v, 3)
        Vertex positions (m).
    faces : ndarray, shape (f, 3)
        Vertex indices of each triangle.
    color : str
        Colour.
    label : str
        Legend entry.
    opacity : float
        From 0 (invisible) to 1 (opaque).

    """

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    color: str
    label: str
    opacity: float = 0.3


@dataclass
class Panel:
    """One 3-D view.

    Attributes
    ----------
    title : str
        Shown above the view.
    items : list
        :class:`Points`, :class:`Segments`, :class:`Polyline` and :class:`Mesh` items, drawn
        in order (surfaces first, markers last).
    axes : (str, str, str)
        Axis labels, with units.

    """

    title: str
    items: list = field(default_factory=list)
    axes: tuple[str, str, str] = ("x (m)", "y (m)", "z (m)")


@dataclass
class Figure:
    """Panels side by side, and a title. Save it with :func:`graspkit.viz.save`.

    Attributes
    ----------
    title : str
        The figure's title.
    panels : list of Panel
        The views, left to right.

    """

    title: str
    panels: list[Panel]


def bounds(panel: Panel) -> tuple[NDArray, NDArray]:
    """Lower and upper corners of a cube holding every item (for equal aspect).

    Parameters
    ----------
    panel : Panel
        The view.

    Returns
    -------
    low, high : ndarray, shape (3,)
        Opposite corners of the cube, padded by :data:`BOUNDS_PADDING`.

    """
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
    half = 0.5 * float(np.max(stacked.max(axis=0) - stacked.min(axis=0))) or EMPTY_HALF_SIDE
    return centre - BOUNDS_PADDING * half, centre + BOUNDS_PADDING * half
