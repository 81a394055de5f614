"""The qhull indices of :mod:`.quality` (docs/conventions.md §8): ε's oracle, volume, task ε.

The grasp wrench space of linearised cones, built as qhull's hull of the primitive wrenches
(L1) or of their Minkowski points (L∞), torques divided by the per-grasp λ. ε from the hull is
the oracle ``epsilon(method="hull")`` the tests compare the expanding polytope with.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from graspkit._linalg import lapack, numerical_rank
from graspkit.statics._batch import BatchAnswers
from graspkit.statics._quality_common import ClosureAnswers, index_answers, undecided
from graspkit.statics._torque_scale import divide_torques, torque_factors
from graspkit.statics.closure import ClosureStatus
from graspkit.statics.grasp import Grasp
from graspkit.statics.wrench_space import Facets, l1_points, linf_points, map_hulls
from graspkit.tolerances import FACET_REACH_ATOL, LEAST_SQUARES_RTOL

HULL_FAILED = "qhull could not build the hull of a full-dimensional wrench set"
"""The reason an index is NaN where qhull failed on a full-dimensional wrench set."""

PointSets = Callable[[int], NDArray[np.float64]]
"""A function from a flat batch index to the wrench-space points of that grasp."""


def _scaled_wrenches(grasp: Grasp, edges: int, scales: NDArray) -> NDArray[np.float64]:
    """Primitive wrenches with torques divided by the per-grasp λ, flat ``(count, p, n)``."""
    wrenches = divide_torques(grasp, grasp.G @ grasp.generator_matrix(edges), scales)
    return wrenches.reshape(-1, *wrenches.shape[-2:])


def _point_sets(grasp: Grasp, norm: str, edges: int, wrenches: NDArray) -> PointSets:
    """The wrench-space points of each grasp of the flat batch, on demand."""
    if norm == "L1":
        return lambda i: l1_points(wrenches[i])
    groups = grasp.generator_contacts(edges)
    return lambda i: linf_points(wrenches[i], groups)


def _hulls(
    point_sets: PointSets, count: int, wanted: NDArray[np.bool_] | None, volume: bool = False
) -> list[Facets | None]:
    """Hull facets per flat batch index (``None`` where not wanted or not computable)."""
    indices = list(range(count)) if wanted is None else np.flatnonzero(wanted).tolist()
    facets = map_hulls(point_sets, indices, volume)
    out: list[Facets | None] = [None] * count
    for index, facet in zip(indices, facets, strict=True):
        out[index] = facet
    return out


def _full_dimensional(points: NDArray[np.float64]) -> bool:
    """Whether points ``(count, p)`` span ℝᵖ affinely (by the one numerical rank)."""
    centred = points - points.mean(axis=0)
    return int(numerical_rank(centred)) == points.shape[1]


def hull_epsilon_index(
    grasp: Grasp,
    norm: str,
    edges: int,
    scales: NDArray,
    closure: ClosureAnswers,
    wanted: NDArray[np.bool_] | None = None,
) -> BatchAnswers:
    """ε from qhull's hulls of the closure grasps (linearised cones): the test oracle.

    ``wanted`` limits the grasps computed (default: every proven closure). The bracket
    (``lower``, ``upper``) is the value itself.
    """
    wrenches = _scaled_wrenches(grasp, edges, scales)
    count = wrenches.shape[0]
    index = index_answers(closure, grasp.wrench_dim, bracket=True)
    proven = closure.status == ClosureStatus.CLOSURE
    if wanted is not None:
        proven &= wanted
    hulls = _hulls(_point_sets(grasp, norm, edges, wrenches), count, proven)
    for flat in range(count):
        if closure.status[flat] == ClosureStatus.INCONCLUSIVE:
            undecided(index, flat, closure.reason(flat))
        if not proven[flat]:
            continue
        facets = hulls[flat]
        if facets is None:
            undecided(
                index,
                flat,
                "qhull could not build the wrench space of this force-closure grasp, "
                "so the distance to its boundary is unknown",
            )
            continue
        closest = int(np.argmax(facets.offsets))
        distance = -float(facets.offsets[closest])
        if distance > 0.0:
            index.settle(flat, value=distance, weakest=facets.normals[closest])
        else:
            undecided(
                index,
                flat,
                "the wrench-space hull puts the origin on its boundary although force "
                "closure was proven: the grasp is numerically borderline",
            )
    index["lower"][:] = index["value"]
    index["upper"][:] = index["value"]
    return index


def volume_index(
    grasp: Grasp, norm: str, edges: int, scales: NDArray, closure: ClosureAnswers
) -> BatchAnswers:
    """Volumes over the flat batch; 0 exactly where the wrench set is not full-dimensional."""
    wrenches = _scaled_wrenches(grasp, edges, scales)
    count = wrenches.shape[0]
    point_sets = _point_sets(grasp, norm, edges, wrenches)
    hulls = _hulls(point_sets, count, None, volume=True)
    index = index_answers(closure)
    for flat, facets in enumerate(hulls):
        if facets is not None:
            index.settle(flat, value=facets.volume)
        elif _full_dimensional(point_sets(flat)):
            undecided(index, flat, HULL_FAILED)
    return index


def _outside_span(points: NDArray[np.float64], tasks: NDArray[np.float64]) -> bool:
    """Whether some task wrench has a component outside the linear span of ``points``."""
    with lapack("the span of a flat wrench space"):
        coefficients, *_ = np.linalg.lstsq(points.T, tasks.T, rcond=None)
    residual = np.linalg.norm(points.T @ coefficients - tasks.T, axis=0)
    return bool(np.any(residual > LEAST_SQUARES_RTOL * np.linalg.norm(tasks, axis=1)))


def task_index(
    grasp: Grasp, tasks: NDArray, edges: int, scales: NDArray, closure: ClosureAnswers
) -> BatchAnswers:
    """Task ε over the flat batch, from the facets of the L1 wrench space with the origin."""
    wrenches = _scaled_wrenches(grasp, edges, scales)
    count = wrenches.shape[0]
    with_origin = np.concatenate([wrenches, np.zeros((*wrenches.shape[:-1], 1))], axis=-1)
    point_sets = _point_sets(grasp, "L1", edges, with_origin)
    hulls = _hulls(point_sets, count, None)
    factors = torque_factors(grasp, scales).reshape(-1, grasp.wrench_dim)
    index = index_answers(closure)
    for flat, facets in enumerate(hulls):
        scaled = tasks / factors[flat]
        if not np.any(scaled):
            index.settle(flat, value=np.inf)  # s · {0} lies in every wrench space
        elif facets is not None:
            reach = scaled @ facets.normals.T  # a_f · t_k
            with np.errstate(divide="ignore"):
                limits = np.where(reach > FACET_REACH_ATOL, -facets.offsets / reach, np.inf)
            index.settle(flat, value=max(0.0, float(np.min(limits))))
        elif _full_dimensional(point_sets(flat)):
            undecided(index, flat, HULL_FAILED)
        elif not _outside_span(point_sets(flat), scaled):
            undecided(
                index,
                flat,
                "the wrench space is flat and the task wrenches lie in its span: task epsilon "
                "inside a flat wrench space is not computed",
            )
        # else: a flat wrench space and a task wrench off its span: s* = 0 exactly.
    return index
