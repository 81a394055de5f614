"""Pictures of grasps, wrench spaces, hands and rolling motions (the ``viz`` extra).

Figures render to PNG, SVG or PDF through matplotlib and to one self-contained, offline HTML
file through plotly: ``viz.save(fig, "out.png")`` or ``viz.save(fig, "out.html")``.

Importing or using this package changes no global state: matplotlib is used through its
object-oriented API (never ``pyplot`` or ``matplotlib.use``), so the caller's backend is left
as it was. Without matplotlib or plotly, rendering raises
:class:`~graspkit.errors.MissingExtraError` naming the ``viz`` extra.
"""

from graspkit.viz.figures import grasp, hand, hand_grasp, rolling, wrench_space
from graspkit.viz.render import save, to_matplotlib, to_plotly
from graspkit.viz.scene import OKABE_ITO, Figure

__all__ = [
    "OKABE_ITO",
    "Figure",
    "grasp",
    "hand",
    "hand_grasp",
    "rolling",
    "save",
    "to_matplotlib",
    "to_plotly",
    "wrench_space",
]
