r"""Grasp quality indices, batched (docs/conventions.md §8).

Ferrari–Canny ε, wrench-space volume, task ε, resistance, the singular-value indices of the grasp
map and the hand-configuration indices of a :class:`~graspkit.kinematics.handgrasp.HandGrasp`.
Every function takes a :class:`Grasp` (single or batched) and returns an array of its batch shape
(a float for a single grasp).

Torques are divided by a torque scale λ before wrench spaces are compared: ``torque_scale=None``
takes, per grasp, the largest distance from the grasp's centre to a contact; the value used is
reported with ``return_details=True``.

ε comes from the support function of the wrench space by an expanding polytope
(:mod:`graspkit.statics.support`): exact for linearised cones, a certified bracket for the
exact ones, and no Minkowski points for L∞. The hull (qhull) path stays as
``method="hull"``, the oracle the tests compare with, and computes the volume.

**No value is a guess.** ε rests on whether the origin lies strictly inside the wrench space,
which is the force-closure question for the same cones (§6): it is decided, with a checked
certificate, by :func:`~graspkit.statics.closure.force_closure`. Where that answer is
``NOT_CLOSURE``, ε is exactly 0; where it is ``INCONCLUSIVE``, or where the bracket could not
be closed, ε is NaN and the details say so (``status``), never 0. Singular values below
the rank tolerance are exactly 0 (:func:`graspkit._linalg.singular_values`), so ratios of them
are 0 or ``inf``, not rounding noise. Hull indices whose L∞ wrench space is too large to build
(:data:`LINF_POINT_LIMIT`) raise :class:`InputError` saying so, and :func:`summary` records them
as not computable in :attr:`QualitySummary.notes`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit._linalg import lapack, numerical_rank
from graspkit.defaults import EDGES, EPSILON_TOL
from graspkit.errors import InputError
from graspkit.statics._formulation import CONES
from graspkit.statics._results import batch_value as _shape
from graspkit.statics._results import status_counts, value_range
from graspkit.statics._singular_indices import (
    ellipsoid_volume,
    isotropy,
    manipulability_volume,
    min_singular,
    singularity_distance,
    transformation_uniformity,
)
from graspkit.statics._torque_scale import divide_torques, torque_factors, torque_scales
from graspkit.statics.closure import ClosureStatus, force_closure
from graspkit.statics.forces import ForceStatus, contact_forces
from graspkit.statics.friction import min_friction
from graspkit.statics.grasp import Grasp
from graspkit.statics.support import (
    CONVERGED,
    FAILED,
    ITERATION_LIMIT,
    MAX_POINTS,
    boundary_distance,
)
from graspkit.statics.wrench_space import (
    Facets,
    l1_points,
    linf_point_count,
    linf_points,
    map_hulls,
)
from graspkit.tolerances import EPA_POLYTOPE_RTOL, FACET_REACH_ATOL, LEAST_SQUARES_RTOL
from graspkit.validation import (
    check_choice,
    check_finite_array,
    check_positive,
    check_positive_int,
)

__all__ = [
    "LINF_POINT_LIMIT",
    "NORMS",
    "QualityResult",
    "QualitySummary",
    "ellipsoid_volume",
    "epsilon",
    "isotropy",
    "manipulability_volume",
    "min_friction",
    "min_singular",
    "resistance",
    "singularity_distance",
    "summary",
    "task_epsilon",
    "transformation_uniformity",
    "volume",
]

NORMS = ("L1", "Linf")

METHODS = ("support", "hull")
"""How :func:`epsilon` is computed: the expanding polytope, or qhull's hull (the oracle)."""

LINF_POINT_LIMIT = 20_000
"""Largest number of Minkowski-sum points (``Π_i (n_i + 1)``) for which an L∞ index is built by
default: 9⁴ = 6561 for four hard fingers with 8 edges. Its hull in 6-D takes about a second;
the count grows exponentially with the number of contacts."""


@dataclass(frozen=True, repr=False)
class QualityResult:
    """A quality index with what it was computed with; fields have the grasp's batch shape.

    Attributes
    ----------
    value : float or ndarray
        The index; NaN where it could not be decided (see ``status``).
    torque_scale : float or ndarray
        The torque scale λ used (torques divided by it).
    weakest_wrench : ndarray, shape (..., p), or None
        ε only: the outward unit normal of the wrench-space facet closest to the origin, in
        scaled wrench coordinates (force, torque / λ): the direction the grasp resists least.
        NaN rows where ε is 0 or NaN.
    status : ClosureStatus or ndarray of ClosureStatus
        Whether the origin is strictly inside the wrench space: the force-closure answer for the
        same linearised cones (docs/conventions.md §6). ε rests on it: ε = 0 exactly where it is
        ``NOT_CLOSURE`` and NaN exactly where it is ``INCONCLUSIVE`` (which includes a hull that
        cannot confirm a proven closure). Volume and task ε do not rest on it; they are NaN where
        their hull could not be computed, and the status is ``INCONCLUSIVE`` there too.
    index : str
        Which index this is (``"epsilon L1"``, ``"epsilon L1 exact"``, ``"volume Linf"``,
        ``"task epsilon"``).
    lower, upper : float or ndarray, or None
        ε only: a certified bracket ``lower ≤ ε ≤ upper`` from the expanding polytope (equal
        to round-off for linearised cones; ``upper − lower ≤ tol · max(1, value)`` for exact
        ones, where ``value = lower``). 0 where the grasp is not force closure; NaN where the
        closure test was undecided. An exact-cone bracket that did not close is kept here
        while ``value`` is NaN.

    """

    value: float | NDArray[np.float64]
    torque_scale: float | NDArray[np.float64]
    weakest_wrench: NDArray[np.float64] | None = None
    status: ClosureStatus | NDArray[np.object_] | None = None
    index: str = ""
    lower: float | NDArray[np.float64] | None = None
    upper: float | NDArray[np.float64] | None = None

    def __repr__(self) -> str:
        name = self.index or "quality"
        if np.ndim(self.value) == 0:
            status = "" if self.status is None else f", {self.status.value}"
            bracket = ""
            if self.index.endswith("exact") and self.lower is not None:
                bracket = f" in [{float(self.lower):.9g}, {float(self.upper):.9g}]"
            return (
                f"QualityResult({name} = {float(self.value):.6g}{bracket}{status}, "
                f"torque scale {float(self.torque_scale):.6g})"
            )
        status = "" if self.status is None else f"; {status_counts(self.status)}"
        return (
            f"QualityResult({name}, batch shape {np.shape(self.value)}: "
            f"{value_range(self.value)}{status}; "
            f"torque scale {value_range(self.torque_scale)})"
        )


# -- shared machinery ------------------------------------------------------------------------


@dataclass
class _Index:
    """One index over a flat batch: values, statuses and, where NaN, the reason why."""

    values: NDArray[np.float64]
    status: NDArray[np.object_]
    reasons: list[str | None]
    weakest: NDArray[np.float64] | None = None
    lower: NDArray[np.float64] | None = None
    upper: NDArray[np.float64] | None = None

    def undecided(self, flat: int, reason: str) -> None:
        self.values[flat] = np.nan
        self.status[flat] = ClosureStatus.INCONCLUSIVE
        self.reasons[flat] = reason


@dataclass(frozen=True)
class _Closure:
    """The linearised force-closure answers of a flat batch, and why undecided ones are."""

    status: NDArray[np.object_]
    solver: NDArray[np.object_]
    certificate: NDArray[np.float64]
    cone: str = "linear"

    def reason(self, flat: int) -> str:
        cones = "exact cones" if self.cone == "exact" else "linearised cones"
        return (
            f"force closure for the {cones} is undecided (solver: "
            f"{self.solver[flat]}), so is whether the origin is inside the wrench space"
        )


def _closure(grasp: Grasp, edges: int, cone: str = "linear") -> _Closure:
    """Closure answers over the flat batch with their certificates (§6).

    Exact cones use the batched pyramid filter (``margin="bound"``): its decisions are those of
    the conic program, and every closure it settles carries a checked internal force.
    """
    if cone == "exact":
        result = force_closure(grasp, cone="exact", margin="bound")
        certificate = result.internal_force
    else:
        result = force_closure(grasp, cone="linear", edges=edges)
        certificate = result.weights
    status = np.asarray(result.status, dtype=object).reshape(-1)
    solver = np.asarray(result.solver_status, dtype=object).reshape(-1)
    certificate = np.asarray(certificate, dtype=float).reshape(status.size, -1)
    return _Closure(status=status, solver=solver, certificate=certificate, cone=cone)


def _scaled_wrenches(grasp: Grasp, edges: int, scales: NDArray) -> NDArray[np.float64]:
    """Primitive wrenches with torques divided by the per-grasp λ, flat ``(count, p, n)``."""
    wrenches = divide_torques(grasp, grasp.G @ grasp.generator_matrix(edges), scales)
    return wrenches.reshape(-1, *wrenches.shape[-2:])


def _point_sets(grasp: Grasp, norm: str, edges: int, wrenches: NDArray):
    """A function from a flat batch index to the wrench-space points of that grasp."""
    if norm == "L1":
        return lambda i: l1_points(wrenches[i])
    groups = grasp.generator_contacts(edges)
    return lambda i: linf_points(wrenches[i], groups)


def _hulls(
    point_sets, count: int, wanted: NDArray[np.bool_] | None, volume: bool = False
) -> list[Facets | None]:
    """Hull facets per flat batch index (``None`` where not wanted or not computable)."""
    indices = list(range(count)) if wanted is None else np.flatnonzero(wanted).tolist()
    facets = map_hulls(point_sets, indices, volume)
    out: list[Facets | None] = [None] * count
    for index, facet in zip(indices, facets, strict=True):
        out[index] = facet
    return out


def _linf_size_problem(grasp: Grasp, edges: int, limit: int) -> tuple[int, str | None]:
    """The exact L∞ point count and, where it exceeds ``limit``, a one-line reason."""
    generators = [m.generators(edges, grasp.planar).shape[1] for m in grasp.models]
    points = linf_point_count(generators)
    if points <= limit:
        return points, None
    kinds = sorted(set(generators))
    per = f"{kinds[0]}" if len(kinds) == 1 else f"{kinds[0]} to {kinds[-1]}"
    return points, (
        f"the L-infinity wrench space of {grasp.num_contacts} contacts with {per} cone "
        f"generators each needs {points:,} Minkowski points (product of n_i + 1), over the "
        f"limit of {limit:,}; use fewer contacts or cone edges, or the L1 index"
    )


def _check_linf_size(grasp: Grasp, edges: int, max_points: int | None) -> None:
    limit = LINF_POINT_LIMIT
    if max_points is not None:
        limit = check_positive_int(max_points, "max_points")
    _, problem = _linf_size_problem(grasp, edges, limit)
    if problem is not None:
        raise InputError(
            f"norm='Linf': {problem} (norm='L1'), or raise max_points if the time and memory "
            "are acceptable"
        )


_HULL_FAILED = "qhull could not build the hull of a full-dimensional wrench set"


def _full_dimensional(points: NDArray[np.float64]) -> bool:
    """Whether points ``(count, p)`` span ℝᵖ affinely (by the one numerical rank)."""
    centred = points - points.mean(axis=0)
    return int(numerical_rank(centred)) == points.shape[1]


# -- ε -----------------------------------------------------------------------------------------


def _hull_epsilon_index(
    grasp: Grasp,
    norm: str,
    edges: int,
    scales: NDArray,
    closure: _Closure,
    hulls: list[Facets | None] | None = None,
    wanted: NDArray[np.bool_] | None = None,
) -> _Index:
    """ε from qhull's hulls of the closure grasps (linearised cones): the test oracle.

    ``hulls`` (per flat index, at least for the closure grasps) are computed when not given;
    ``wanted`` limits the grasps computed (default: every proven closure).
    """
    wrenches = _scaled_wrenches(grasp, edges, scales)
    count = wrenches.shape[0]
    index = _Index(
        values=np.zeros(count),
        status=closure.status.copy(),
        reasons=[None] * count,
        weakest=np.full((count, grasp.wrench_dim), np.nan),
    )
    proven = closure.status == ClosureStatus.CLOSURE
    if wanted is not None:
        proven &= wanted
    if hulls is None:
        hulls = _hulls(_point_sets(grasp, norm, edges, wrenches), count, proven)
    for flat in range(count):
        if closure.status[flat] == ClosureStatus.INCONCLUSIVE:
            index.undecided(flat, closure.reason(flat))
        if not proven[flat]:
            continue
        facets = hulls[flat]
        if facets is None:
            index.undecided(
                flat,
                "qhull could not build the wrench space of this force-closure grasp, "
                "so the distance to its boundary is unknown",
            )
            continue
        closest = int(np.argmax(facets.offsets))
        distance = -float(facets.offsets[closest])
        if distance > 0.0:
            index.values[flat] = distance
            index.weakest[flat] = facets.normals[closest]
        else:
            index.undecided(
                flat,
                "the wrench-space hull puts the origin on its boundary although force "
                "closure was proven: the grasp is numerically borderline",
            )
    index.lower = index.values.copy()
    index.upper = index.values.copy()
    return index


def _support_epsilon_index(
    grasp: Grasp,
    norm: str,
    cone: str,
    edges: int,
    scales: NDArray,
    closure: _Closure,
    tol: float,
) -> _Index:
    """ε over the flat batch by the expanding polytope on the support function (§8).

    Closure grasps get the bracket; a bracket that did not close within
    :data:`~graspkit.statics.support.MAX_POINTS` points, or an iteration that lost its
    polytope, leaves ε NaN with the reason (linearised cones fall back to the hull first).
    """
    count = closure.status.size
    index = _Index(
        values=np.zeros(count),
        status=closure.status.copy(),
        reasons=[None] * count,
        weakest=np.full((count, grasp.wrench_dim), np.nan),
        lower=np.zeros(count),
        upper=np.zeros(count),
    )
    proven = closure.status == ClosureStatus.CLOSURE
    run_tol = EPA_POLYTOPE_RTOL if cone == "linear" else tol
    bracket = boundary_distance(
        grasp, norm, cone, edges, scales, closure.certificate, proven, run_tol
    )
    converged = proven & (bracket.outcome == CONVERGED)
    index.values[converged] = bracket.lower[converged]
    index.lower[proven] = bracket.lower[proven]
    index.upper[proven] = bracket.upper[proven]
    index.weakest[converged] = bracket.normal[converged]
    failed = proven & (bracket.outcome == FAILED)
    if cone == "linear" and failed.any():
        hull = _hull_epsilon_index(grasp, norm, edges, scales, closure, wanted=failed)
        for flat in np.flatnonzero(failed):
            index.values[flat] = index.lower[flat] = index.upper[flat] = hull.values[flat]
            index.weakest[flat] = hull.weakest[flat]
            if hull.reasons[flat] is not None:
                index.undecided(flat, hull.reasons[flat])
        failed[:] = False
    for flat in range(count):
        if closure.status[flat] == ClosureStatus.INCONCLUSIVE:
            index.undecided(flat, closure.reason(flat))
            index.lower[flat] = index.upper[flat] = np.nan
        elif failed[flat]:
            index.undecided(
                flat,
                "the expanding polytope lost its structure on this numerically degenerate "
                "wrench space, so the distance to its boundary is unknown",
            )
        elif proven[flat] and bracket.outcome[flat] == ITERATION_LIMIT:
            index.undecided(
                flat,
                f"the bracket [{bracket.lower[flat]:.9g}, {bracket.upper[flat]:.9g}] did not "
                f"close to tol = {tol:g} within {MAX_POINTS} support points; raise tol",
            )
    return index


def epsilon(
    grasp: Grasp,
    norm: str = "L1",
    cone: str = "linear",
    edges: int = EDGES,
    torque_scale: float | None = None,
    tol: float = EPSILON_TOL,
    return_details: bool = False,
    method: str = "support",
    max_points: int | None = None,
) -> float | NDArray[np.float64] | QualityResult:
    r"""Ferrari–Canny ε: distance from the origin to the boundary of the grasp wrench space.

    .. math:: \varepsilon = \min_{\|u\| = 1} h(u), \quad h_{L1}(u) = \max_i h_i(u), \quad
              h_{L\infty}(u) = \textstyle\sum_i \max(0, h_i(u))

    with ``h_i`` the support function of contact i's wrenches at unit normal force, torques
    divided by λ (docs/conventions.md §8): a max over the primitive wrenches for linearised
    cones, the closed form :meth:`ContactModel.support` for exact ones. ε is found by the
    expanding polytope (:mod:`graspkit.statics.support`), which refines only the boundary near
    the origin: no hull, and no ``Π (n_i + 1)`` Minkowski points for L∞. For linearised cones
    the wrench space is a polytope and the answer is exact (equal to the hull's, which
    ``method="hull"`` computes as an oracle); for exact cones it is a certified bracket
    ``lower ≤ ε ≤ upper`` with ``upper − lower ≤ tol · max(1, ε)``, and ``value = lower``.

    Whether the origin is strictly inside is the force-closure question for the same cones
    (§6), decided with a checked certificate by
    :func:`~graspkit.statics.closure.force_closure`; the certificate also gives the polytope
    the iteration starts from.

    Parameters
    ----------
    grasp : Grasp
        Single or batched grasp, 3-D or planar.
    norm : {"L1", "Linf"}
        Σ normal forces ≤ 1 (hull of the contacts' wrench sets) or each normal force ≤ 1 (their
        Minkowski sum).
    cone : {"linear", "exact"}
        Linearised cones with ``edges`` edges, or the exact (round) cones.
    edges : int
        Edges of the linearised cones (at least 3).
    torque_scale : float, optional
        λ; default, per grasp, the largest distance from ``grasp.center`` to a contact.
    tol : float
        Exact cones: relative width of the bracket at which the iteration stops (linearised
        cones run to round-off).
    return_details : bool
        Return a :class:`QualityResult` with λ, the weakest wrench direction, the status and
        the bracket (``lower``, ``upper``).
    method : {"support", "hull"}
        ``"hull"``: qhull's hull of the primitive wrenches (or their Minkowski points), the
        slow oracle; linearised cones only.
    max_points : int, optional
        ``method="hull"`` only: largest L∞ point count to build (default
        :data:`LINF_POINT_LIMIT`).

    Returns
    -------
    float, ndarray or QualityResult
        ε ≥ 0 per grasp: exactly 0 where the grasp is not force closure (including degenerate
        grasps, rank < p); NaN where that is undecided, or where the bracket did not close.

    Raises
    ------
    InputError
        For an unknown norm, cone or method, invalid ``edges``, ``tol`` or ``torque_scale``
        (see :func:`~graspkit.statics.grasp.Grasp.scaled_G`), ``method="hull"`` with exact
        cones, or a hull L∞ wrench space of more than ``max_points`` points.

    """
    check_choice(norm, "norm", NORMS)
    check_choice(cone, "cone", CONES)
    check_choice(method, "method", METHODS)
    edges = check_positive_int(edges, "edges", 3)
    tol = check_positive(tol, "tol")
    if tol >= 1.0:
        raise InputError(f"tol must be below 1 (a relative bracket width), got {tol!r}")
    scales = torque_scales(grasp, torque_scale)
    name = f"epsilon {norm}" + (" exact" if cone == "exact" else "")
    if method == "hull":
        if cone == "exact":
            raise InputError(
                "method='hull' needs cone='linear': the exact cones' wrench space is not a "
                "polytope (method='support' brackets it)"
            )
        if norm == "Linf":
            _check_linf_size(grasp, edges, max_points)
        index = _hull_epsilon_index(grasp, norm, edges, scales, _closure(grasp, edges))
    else:
        if max_points is not None:
            raise InputError("max_points applies to method='hull' only")
        closure = _closure(grasp, edges, cone)
        index = _support_epsilon_index(grasp, norm, cone, edges, scales, closure, tol)
    return _pack(grasp, index, scales, name, return_details)


def _pack(grasp: Grasp, index: _Index, scales: NDArray, name: str, return_details: bool):
    """The value of an index in the grasp's batch shape, or its :class:`QualityResult`."""
    batch = grasp.batch_shape
    value = _shape(index.values, batch)
    if not return_details:
        return value
    return QualityResult(
        value=value,
        torque_scale=_shape(scales.reshape(-1), batch),
        weakest_wrench=None if index.weakest is None else index.weakest.reshape(*batch, -1),
        status=_shape(index.status, batch),
        index=name,
        lower=None if index.lower is None else _shape(index.lower, batch),
        upper=None if index.upper is None else _shape(index.upper, batch),
    )


def _wrench_space_index(
    grasp: Grasp,
    norm: str,
    edges: int,
    torque_scale: float | None,
    max_points: int | None,
    compute,
    name: str,
    return_details: bool,
):
    """Validate, compute one hull index (the volume) and pack it as its caller returns."""
    check_choice(norm, "norm", NORMS)
    edges = check_positive_int(edges, "edges", 3)
    scales = torque_scales(grasp, torque_scale)
    if norm == "Linf":
        _check_linf_size(grasp, edges, max_points)
    index = compute(grasp, norm, edges, scales, _closure(grasp, edges))
    return _pack(grasp, index, scales, f"{name} {norm}", return_details)


# -- volume ------------------------------------------------------------------------------------


def _volume_index(
    grasp: Grasp,
    norm: str,
    edges: int,
    scales: NDArray,
    closure: _Closure,
    hulls: list[Facets | None] | None = None,
) -> _Index:
    """Volumes over the flat batch; ``hulls`` (with volumes) are computed when not given."""
    wrenches = _scaled_wrenches(grasp, edges, scales)
    count = wrenches.shape[0]
    point_sets = _point_sets(grasp, norm, edges, wrenches)
    if hulls is None:
        hulls = _hulls(point_sets, count, None, volume=True)
    index = _Index(np.zeros(count), closure.status.copy(), [None] * count)
    for flat, facets in enumerate(hulls):
        if facets is not None:
            index.values[flat] = facets.volume
        elif _full_dimensional(point_sets(flat)):
            index.undecided(flat, _HULL_FAILED)
    return index


def volume(
    grasp: Grasp,
    norm: str = "L1",
    edges: int = 8,
    torque_scale: float | None = None,
    return_details: bool = False,
    max_points: int | None = None,
) -> float | NDArray[np.float64] | QualityResult:
    r"""Volume of the grasp wrench space, torques divided by λ (docs/conventions.md §8).

    .. math:: V_{L1} = \mathrm{vol}\,\mathrm{conv} \textstyle\bigcup_{ij} \{w_{ij}\}, \quad
              V_{L\infty} = \mathrm{vol} \textstyle\bigoplus_i \mathrm{conv}(\{0\} \cup
              \{w_{ij}\}_j)

    Grasps need not be force closure. A wrench set that is not full-dimensional (by the one
    numerical rank) has volume exactly 0.

    Parameters
    ----------
    grasp : Grasp
        Single or batched grasp.
    norm : {"L1", "Linf"}
        Which wrench space (see :func:`epsilon`).
    edges : int
        Edges of the linearised friction cones.
    torque_scale : float, optional
        λ; default, per grasp, the largest distance from ``grasp.center`` to a contact.
    return_details : bool
        Return a :class:`QualityResult` with λ and the status.
    max_points : int, optional
        Largest L∞ point count to build (default :data:`LINF_POINT_LIMIT`).

    Returns
    -------
    float, ndarray or QualityResult
        The volume (in units of the scaled wrench coordinates to the power p); NaN where qhull
        fails on a full-dimensional set.

    Raises
    ------
    InputError
        As :func:`epsilon`.

    """
    return _wrench_space_index(
        grasp, norm, edges, torque_scale, max_points, _volume_index, "volume", return_details
    )


# -- task ε ------------------------------------------------------------------------------------


def _outside_span(points: NDArray[np.float64], tasks: NDArray[np.float64]) -> bool:
    """Whether some task wrench has a component outside the linear span of ``points``."""
    with lapack("the span of a flat wrench space"):
        coefficients, *_ = np.linalg.lstsq(points.T, tasks.T, rcond=None)
    residual = np.linalg.norm(points.T @ coefficients - tasks.T, axis=0)
    return bool(np.any(residual > LEAST_SQUARES_RTOL * np.linalg.norm(tasks, axis=1)))


def _task_index(
    grasp: Grasp, tasks: NDArray, edges: int, scales: NDArray, closure: _Closure
) -> _Index:
    wrenches = _scaled_wrenches(grasp, edges, scales)
    count = wrenches.shape[0]
    with_origin = np.concatenate([wrenches, np.zeros((*wrenches.shape[:-1], 1))], axis=-1)
    point_sets = _point_sets(grasp, "L1", edges, with_origin)
    hulls = _hulls(point_sets, count, None)
    factors = torque_factors(grasp, scales).reshape(-1, grasp.wrench_dim)
    index = _Index(np.zeros(count), closure.status.copy(), [None] * count)
    for flat, facets in enumerate(hulls):
        scaled = tasks / factors[flat]
        if not np.any(scaled):
            index.values[flat] = np.inf  # s · {0} lies in every wrench space
        elif facets is not None:
            reach = scaled @ facets.normals.T  # a_f · t_k
            with np.errstate(divide="ignore"):
                limits = np.where(reach > FACET_REACH_ATOL, -facets.offsets / reach, np.inf)
            index.values[flat] = max(0.0, float(np.min(limits)))
        elif _full_dimensional(point_sets(flat)):
            index.undecided(flat, _HULL_FAILED)
        elif not _outside_span(point_sets(flat), scaled):
            index.undecided(
                flat,
                "the wrench space is flat and the task wrenches lie in its span: task epsilon "
                "inside a flat wrench space is not computed",
            )
        # else: a flat wrench space and a task wrench off its span: s* = 0 exactly.
    return index


def task_epsilon(
    grasp: Grasp,
    task_wrenches: ArrayLike,
    edges: int = 8,
    torque_scale: float | None = None,
    return_details: bool = False,
) -> float | NDArray[np.float64] | QualityResult:
    r"""Largest s with ``s · conv(task wrenches) ⊆ GWS``, the L1 wrench space with the origin.

    With the GWS facets ``a_f · x ≤ b_f`` and the task points ``t_k`` (torques divided by λ like
    the grasp's), convexity gives (docs/conventions.md §8)

    .. math:: s^* = \min_k \min_{f:\ a_f \cdot t_k > 0} \frac{b_f}{a_f \cdot t_k}.

    Parameters
    ----------
    grasp : Grasp
        Single or batched grasp.
    task_wrenches : array_like, shape (m, p)
        Points of the task wrench space ``conv(t_k)``, in raw units (force, torque).
    edges : int
        Edges of the linearised friction cones.
    torque_scale : float, optional
        λ; default, per grasp, the largest distance from ``grasp.center`` to a contact.
    return_details : bool
        Return a :class:`QualityResult` with λ and the status.

    Returns
    -------
    float, ndarray or QualityResult
        s* ≥ 0; ``inf`` for a task of zero wrenches; 0 where the wrench space is flat and a
        task wrench leaves its span; NaN where qhull fails on a full-dimensional set (or the
        task lies inside a flat wrench space's span).

    Raises
    ------
    InputError
        For task wrenches of the wrong shape or not finite, invalid ``edges`` or
        ``torque_scale``.

    """
    edges = check_positive_int(edges, "edges", 3)
    tasks = check_finite_array(task_wrenches, "task_wrenches", min_ndim=2)
    p = grasp.wrench_dim
    if tasks.ndim != 2 or tasks.shape[1] != p:
        raise InputError(f"task_wrenches must have shape (m, {p}), got {tasks.shape}")
    scales = torque_scales(grasp, torque_scale)
    index = _task_index(grasp, tasks, edges, scales, _closure(grasp, edges))
    return _pack(grasp, index, scales, "task epsilon", return_details)


# -- resistance --------------------------------------------------------------------------------


def _resistance_values(
    grasp: Grasp, wrench: ArrayLike, cone: str, edges: int
) -> tuple[NDArray[np.float64], NDArray[np.object_]]:
    target = -check_finite_array(wrench, "wrench", min_ndim=1)
    result = contact_forces(grasp, target, objective="min_normal_sum", cone=cone, edges=edges)
    status = np.asarray(result.status, dtype=object).reshape(-1)
    values = np.where(
        status == ForceStatus.FEASIBLE,
        np.asarray(result.value, dtype=float).reshape(-1),
        np.where(status == ForceStatus.INFEASIBLE, np.inf, np.nan),
    )
    return values, np.asarray(result.solver_status, dtype=object).reshape(-1)


def resistance(
    grasp: Grasp, wrench: ArrayLike, cone: str = "exact", edges: int = 8
) -> float | NDArray[np.float64]:
    r"""Least total normal force that resists the external wrench ``wrench``.

    .. math:: \min \textstyle\sum_i x_{i,n} \quad \text{s.t.}\quad G x = -w_e,\ x \in FC

    (docs/conventions.md §7, solved by :func:`~graspkit.statics.forces.contact_forces`).

    Parameters
    ----------
    grasp : Grasp
        Single or batched grasp.
    wrench : array_like, shape (p,) or (..., p)
        The external wrench ``w_e`` (force, torque about ``grasp.center``).
    cone : {"exact", "linear"}
        Exact or linearised friction cones.
    edges : int
        Edges of the linearised cones.

    Returns
    -------
    float or ndarray
        The least ``Σ x_n``; ``inf`` where a certificate proves no admissible forces resist
        it; NaN where the solver could not decide.

    Raises
    ------
    InputError
        For an invalid wrench, cone or edges, or a load whose forces overflow (see
        :func:`~graspkit.statics.forces.contact_forces`).

    """
    values, _ = _resistance_values(grasp, wrench, cone, edges)
    return _shape(values, grasp.batch_shape)


# -- summary -----------------------------------------------------------------------------------


@dataclass(frozen=True, repr=False)
class QualitySummary:
    """Every quality index of one grasp (see the functions of the same names).

    Attributes
    ----------
    torque_scale : float
        λ used by every index.
    edges : int
        Edges of the linearised cones.
    epsilon_l1, epsilon_linf : float
        ε for both norms, linearised cones; NaN when not computable (see ``notes``).
    epsilon_exact : float
        ε (L1) with the exact cones: the lower end of a bracket of relative width at most
        :data:`~graspkit.defaults.EPSILON_TOL`. It rests on exact-cone closure, which may
        hold where ``status`` (linearised cones) does not.
    volume_l1, volume_linf : float
        Wrench-space volumes; NaN when not computable.
    linf_points : int
        The exact L∞ point count ``Π (n_i + 1)``.
    min_singular, isotropy, ellipsoid_volume : float
        Singular-value indices of G with torques divided by λ.
    resistance : float or None
        Least total normal force resisting the external wrench (``inf`` when impossible);
        ``None`` when none was given.
    task_epsilon : float or None
        Task ε; ``None`` when no task was given.
    status : ClosureStatus or None
        The force-closure answer for the linearised cones, which ε rests on.
    notes : dict of str to str
        For each index that is NaN (not computable): its field name (``"epsilon_linf"``) and a
        one-line reason, such as an L∞ wrench space over :data:`LINF_POINT_LIMIT` points or
        an undecided force-closure test.

    """

    torque_scale: float
    edges: int
    epsilon_l1: float
    epsilon_linf: float
    epsilon_exact: float
    volume_l1: float
    volume_linf: float
    linf_points: int
    min_singular: float
    isotropy: float
    ellipsoid_volume: float
    resistance: float | None
    task_epsilon: float | None
    status: ClosureStatus | None = None
    notes: dict[str, str] = field(default_factory=dict)

    def __repr__(self) -> str:
        def show(name: str) -> str:
            value = getattr(self, name)
            return "not computable" if name in self.notes else f"{value:.4g}"

        status = "" if self.status is None else f"{self.status.value}; "
        parts = [
            f"epsilon L1 {show('epsilon_l1')}",
            f"epsilon Linf {show('epsilon_linf')}",
            f"epsilon exact {show('epsilon_exact')}",
            f"isotropy {show('isotropy')}",
        ]
        if self.resistance is not None:
            parts.append(f"resistance {show('resistance')}")
        if self.task_epsilon is not None:
            parts.append(f"task epsilon {show('task_epsilon')}")
        notes = f"; {len(self.notes)} not computable" if self.notes else ""
        return (
            f"QualitySummary({status}{', '.join(parts)}; torque scale {self.torque_scale:.4g}, "
            f"{self.edges} edges{notes})"
        )


def summary(
    grasp: Grasp,
    edges: int = 8,
    torque_scale: float | None = None,
    external_wrench: ArrayLike | None = None,
    task_wrenches: ArrayLike | None = None,
    cone: str = "exact",
) -> QualitySummary:
    """All quality indices of a single grasp, with the torque scale they used.

    Indices that cannot be computed are NaN, never an error: their field name and the reason
    go to :attr:`QualitySummary.notes` (an L∞ volume over :data:`LINF_POINT_LIMIT` Minkowski
    points is not built at all; L∞ ε needs no such points). The singular-value indices use G
    with torques divided by the same λ as ε (docs/conventions.md §8).

    Parameters
    ----------
    grasp : Grasp
        A single grasp.
    edges : int
        Edges of the linearised friction cones.
    torque_scale : float, optional
        λ; default the largest distance from ``grasp.center`` to a contact.
    external_wrench : array_like, shape (p,), optional
        A load for :func:`resistance`.
    task_wrenches : array_like, shape (m, p), optional
        Task points for :func:`task_epsilon`.
    cone : {"exact", "linear"}
        Cones for :func:`resistance`.

    Returns
    -------
    QualitySummary

    Raises
    ------
    InputError
        For a batched grasp, or invalid arguments of the underlying indices.

    """
    if grasp.batch_shape:
        raise InputError("grasp: summary takes a single grasp; index the batch")
    edges = check_positive_int(edges, "edges", 3)
    scales = torque_scales(grasp, torque_scale)
    closure = _closure(grasp, edges)
    notes: dict[str, str] = {}

    def record(name: str, index: _Index) -> float:
        if index.reasons[0] is not None:
            notes[name] = index.reasons[0]
        return float(index.values[0])

    values: dict[str, Any] = {}
    exact = _closure(grasp, edges, "exact")
    for norm, suffix in (("L1", "l1"), ("Linf", "linf")):
        values[f"epsilon_{suffix}"] = record(
            f"epsilon_{suffix}",
            _support_epsilon_index(grasp, norm, "linear", edges, scales, closure, EPSILON_TOL),
        )
    values["epsilon_exact"] = record(
        "epsilon_exact",
        _support_epsilon_index(grasp, "L1", "exact", edges, scales, exact, EPSILON_TOL),
    )
    points, problem = _linf_size_problem(grasp, edges, LINF_POINT_LIMIT)
    for norm, suffix in (("L1", "l1"), ("Linf", "linf")):
        if norm == "Linf" and problem is not None:
            values["volume_linf"] = float("nan")
            notes["volume_linf"] = problem
            continue
        values[f"volume_{suffix}"] = record(
            f"volume_{suffix}", _volume_index(grasp, norm, edges, scales, closure)
        )
    scale = float(scales)
    resisting = None
    if external_wrench is not None:
        forces, solver = _resistance_values(grasp, external_wrench, cone, edges)
        resisting = float(forces[0])
        if np.isnan(resisting):
            notes["resistance"] = (
                f"the force solver stopped short of a verified answer (solver: {solver[0]})"
            )
    task = None
    if task_wrenches is not None:
        tasks = check_finite_array(task_wrenches, "task_wrenches", min_ndim=2)
        if tasks.ndim != 2 or tasks.shape[1] != grasp.wrench_dim:
            raise InputError(
                f"task_wrenches must have shape (m, {grasp.wrench_dim}), got {tasks.shape}"
            )
        task = record("task_epsilon", _task_index(grasp, tasks, edges, scales, closure))
    return QualitySummary(
        torque_scale=scale,
        edges=edges,
        epsilon_l1=values["epsilon_l1"],
        epsilon_linf=values["epsilon_linf"],
        epsilon_exact=values["epsilon_exact"],
        volume_l1=values["volume_l1"],
        volume_linf=values["volume_linf"],
        linf_points=points,
        min_singular=min_singular(grasp, scale),
        isotropy=isotropy(grasp, scale),
        ellipsoid_volume=ellipsoid_volume(grasp, scale),
        resistance=resisting,
        task_epsilon=task,
        status=closure.status[0],
        notes=notes,
    )
