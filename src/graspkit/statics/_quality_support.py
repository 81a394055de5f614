"""ε of :mod:`.quality` by the expanding polytope on the support function (docs/conventions.md §8).

The bracket of :func:`~graspkit.statics.support.boundary_distance` for every proven closure of
the batch; linearised cones whose polytope degenerated fall back to the qhull oracle
(:mod:`._quality_hull`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit.statics._batch import BatchAnswers
from graspkit.statics._quality_common import ClosureAnswers, index_answers, undecided
from graspkit.statics._quality_hull import hull_epsilon_index
from graspkit.statics.closure import ClosureStatus
from graspkit.statics.grasp import Grasp
from graspkit.statics.support import (
    CONVERGED,
    FAILED,
    ITERATION_LIMIT,
    MAX_POINTS,
    boundary_distance,
)
from graspkit.tolerances import EPA_POLYTOPE_RTOL


def support_epsilon_index(
    grasp: Grasp,
    norm: str,
    cone: str,
    edges: int,
    scales: NDArray,
    closure: ClosureAnswers,
    tol: float,
) -> BatchAnswers:
    """ε over the flat batch by the expanding polytope on the support function (§8).

    Closure grasps get the bracket; a bracket that did not close within
    :data:`~graspkit.statics.support.MAX_POINTS` points, or an iteration that lost its
    polytope, leaves ε NaN with the reason (linearised cones fall back to the hull first).
    """
    count = closure.status.size
    index = index_answers(closure, grasp.wrench_dim, bracket=True)
    proven = closure.status == ClosureStatus.CLOSURE
    run_tol = EPA_POLYTOPE_RTOL if cone == "linear" else tol
    bracket = boundary_distance(
        grasp,
        norm,
        cone,
        edges,
        scales=scales,
        certificate=closure.certificate,
        wanted=proven,
        tol=run_tol,
    )
    converged = proven & (bracket.outcome == CONVERGED)
    index.settle(converged, value=bracket.lower[converged], weakest=bracket.normal[converged])
    index.settle(proven, lower=bracket.lower[proven], upper=bracket.upper[proven])
    failed = proven & (bracket.outcome == FAILED)
    if cone == "linear" and failed.any():
        hull = hull_epsilon_index(grasp, norm, edges, scales, closure, wanted=failed)
        for flat in np.flatnonzero(failed):
            value = hull["value"][flat]
            index.settle(
                flat, value=value, lower=value, upper=value, weakest=hull["weakest"][flat]
            )
            if hull["reason"][flat] is not None:
                undecided(index, flat, hull["reason"][flat])
        failed[:] = False
    for flat in range(count):
        if closure.status[flat] == ClosureStatus.INCONCLUSIVE:
            undecided(index, flat, closure.reason(flat))
            index.settle(flat, lower=np.nan, upper=np.nan)
        elif failed[flat]:
            undecided(
                index,
                flat,
                "the expanding polytope lost its structure on this numerically degenerate "
                "wrench space, so the distance to its boundary is unknown",
            )
        elif proven[flat] and bracket.outcome[flat] == ITERATION_LIMIT:
            undecided(
                index,
                flat,
                f"the bracket [{bracket.lower[flat]:.9g}, {bracket.upper[flat]:.9g}] did not "
                f"close to tol = {tol:g} within {MAX_POINTS} support points; raise tol",
            )
    return index
