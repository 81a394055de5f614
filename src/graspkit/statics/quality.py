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

This module is the public front: argument checks and the dispatch over private backends, the
expanding polytope (:mod:`._quality_support`), the qhull oracle, volume and task ε
(:mod:`._quality_hull`) and the summary (:mod:`._quality_summary`), which share
:mod:`._quality_common`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.defaults import EDGES, EPSILON_TOL
from graspkit.errors import InputError
from graspkit.statics._batch import BatchAnswers
from graspkit.statics._dexgraspbench_metrics import (
    bench_directions,
    dfc_values,
    qp_values,
    tdg_values,
)
from graspkit.statics._formulation import CONES
from graspkit.statics._quality_common import (
    L1_POINT_LIMIT,
    LINF_POINT_LIMIT,
    closure_answers,
    hull_size_problem,
    resistance_values,
)
from graspkit.statics._quality_hull import hull_epsilon_index, task_index, volume_index
from graspkit.statics._quality_summary import QualitySummary, summarise
from graspkit.statics._quality_support import support_epsilon_index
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
from graspkit.statics._torque_scale import torque_scales
from graspkit.statics.closure import ClosureStatus
from graspkit.statics.friction import min_friction
from graspkit.statics.grasp import Grasp, check_grasp
from graspkit.validation import (
    check_choice,
    check_finite_array,
    check_memory,
    check_positive,
    check_positive_int,
    check_seed,
)

__all__ = [
    "BENCH_LOADS",
    "L1_POINT_LIMIT",
    "LINF_POINT_LIMIT",
    "NORMS",
    "QualityResult",
    "QualitySummary",
    "dfc",
    "ellipsoid_volume",
    "epsilon",
    "isotropy",
    "manipulability_volume",
    "min_friction",
    "min_singular",
    "qp",
    "resistance",
    "singularity_distance",
    "summary",
    "task_epsilon",
    "tdg",
    "transformation_uniformity",
    "volume",
]

NORMS = ("L1", "Linf")

METHODS = ("support", "hull")
"""How :func:`epsilon` is computed: the expanding polytope, or qhull's hull (the oracle)."""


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


def _check_hull_size(grasp: Grasp, norm: str, edges: int, max_points: int | None) -> None:
    limit = None if max_points is None else check_positive_int(max_points, "max_points")
    _, problem = hull_size_problem(grasp, norm, edges, limit)
    if problem is not None:
        other = " (norm='L1')" if norm == "Linf" else ""
        raise InputError(
            f"norm={norm!r}: {problem}{other}, or raise max_points if the time and memory "
            "are acceptable"
        )


def _checked_tasks(task_wrenches: ArrayLike, p: int) -> NDArray[np.float64]:
    """Task wrenches as an ``(m, p)`` array, or an :class:`InputError` saying what is wrong."""
    tasks = check_finite_array(task_wrenches, "task_wrenches", min_ndim=2)
    if tasks.ndim != 2 or tasks.shape[1] != p:
        raise InputError(f"task_wrenches must have shape (m, {p}), got {tasks.shape}")
    if tasks.shape[0] == 0:
        raise InputError(f"task_wrenches must hold at least one wrench, got shape {tasks.shape}")
    return tasks


def epsilon(
    grasp: Grasp,
    norm: str = "L1",
    cone: str = "linear",
    *,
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
        ``method="hull"`` only: largest hull point count to build (default
        :data:`L1_POINT_LIMIT` for L1, :data:`LINF_POINT_LIMIT` for L∞).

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
    check_grasp(grasp)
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
        _check_hull_size(grasp, norm, edges, max_points)
        index = hull_epsilon_index(grasp, norm, edges, scales, closure_answers(grasp, edges))
    else:
        if max_points is not None:
            raise InputError("max_points applies to method='hull' only")
        closure = closure_answers(grasp, edges, cone)
        index = support_epsilon_index(grasp, norm, cone, edges, scales, closure, tol)
    return _pack(grasp, index, scales, name, return_details)


BENCH_LOADS = 0.1 * np.vstack([np.eye(6)[:3] * sign for sign in (-1.0, 1.0)])[[0, 3, 1, 4, 2, 5]]
"""DexGraspBench's six loads of :func:`qp`: 0.1 along −x, +x, −y, +y, −z, +z (forces only)."""


def _bench_contacts(grasp: Grasp) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Points, inward normals, μ and torsional μ (γ, m) per contact of a 3-D grasp."""
    check_grasp(grasp)
    if grasp.planar:
        raise InputError("grasp: DexGraspBench's metrics are defined for 3-D grasps")
    mu = np.array([m.mu if m.frictional else 0.0 for m in grasp.models])
    torsion = np.array([getattr(m, "gamma", 0.0) or 0.0 for m in grasp.models])
    return np.asarray(grasp.positions), np.asarray(grasp.normals), mu, torsion


def dfc(grasp: Grasp) -> float | NDArray[np.float64]:
    r"""DexGraspBench's dfc: ``‖Σ_i (n_i, r̂_i × n_i)‖₂`` (Liu et al.'s force-closure error).

    The net wrench of unit pushes along the inward normals, torques about the contacts'
    centroid with arms divided by their mean distance from it (so scale-free); friction is not
    used. 0 is best: the normals alone balance (two antipodal contacts give 0). As
    ``fc_metric/dfc.py`` of DexGraspBench computes it (docs/conventions.md §17).

    Parameters
    ----------
    grasp : Grasp
        Single or batched, 3-D; ``grasp.center`` is not used (the benchmark's centroid is).

    Returns
    -------
    float or ndarray
        Of the grasp's batch shape; lower is better.

    """
    points, normals, _, _ = _bench_contacts(grasp)
    return _shape(dfc_values(points, normals), grasp.batch_shape)


def tdg(grasp: Grasp, *, directions: int = 1000, seed: int = 0) -> float | NDArray[np.float64]:
    r"""DexGraspBench's tdg: how far the grasp's wrench boundary is from pure forces.

    ``mean_k (1 − cos∠(w_k, u_k))`` over ``directions`` random unit forces ``u_k = (d_k, 0)``,
    with ``w_k = Σ_i G_i f_i(d_k)`` the sum of each contact's friction-cone point for ``d_k``
    (the benchmark's piecewise rule, μ of each contact's model, no torsion) and the normalised
    arms of :func:`dfc`. 0 is best, 2 the worst. As ``fc_metric/tdg.py`` of DexGraspBench
    computes it, except that the directions come from ``seed`` (the benchmark draws new ones
    each call; docs/conventions.md §17).

    Parameters
    ----------
    grasp : Grasp
        Single or batched, 3-D.
    directions : int
        Random force directions (the benchmark's 1000).
    seed : int
        Seed of the directions (an integer ≥ 0); the same seed, the same value.

    Returns
    -------
    float or ndarray
        Of the grasp's batch shape; lower is better.

    """
    points, normals, mu, _ = _bench_contacts(grasp)
    count = check_positive_int(directions, "directions")
    check_memory(8.0 * 12 * count * float(points.size), f"tdg with directions = {count:,}")
    draws = bench_directions(count, check_seed(seed))
    return _shape(tdg_values(points, normals, mu, draws), grasp.batch_shape)


def qp(grasp: Grasp, *, wrenches: ArrayLike | None = None) -> float | NDArray[np.float64]:
    r"""DexGraspBench's qp: the mean residual of balancing small loads with bounded forces.

    For each load ``g``: ``min ½‖A x + g‖²`` over six non-negative parameters a contact
    (MuJoCo's condim-4 pyramid: normal ``Σx``, tangential ``μ(x₀ − x₁)``, ``μ(x₂ − x₃)``,
    torsion ``μ_t(x₄ − x₅)`` with μ and γ of the contact's model), each contact's normal force
    at most 1 and their total at least 1, torques about the contacts' centroid in the grasp's
    units; the value is the mean of ``‖A x* + g‖₂`` over the loads (Clarabel). Default loads
    :data:`BENCH_LOADS`, the benchmark's ``qp``; ``wrenches=np.zeros((1, 6))`` is its
    ``qp_dfc``. 0 is best. As ``fc_metric/qp.py`` of DexGraspBench computes it, except that a
    solve that does not finish gives NaN, not 1.0 (docs/conventions.md §17).

    Parameters
    ----------
    grasp : Grasp
        Single or batched, 3-D.
    wrenches : array_like, shape (m, 6), optional
        The loads ``g`` (force, torque) to balance.

    Returns
    -------
    float or ndarray
        Of the grasp's batch shape; lower is better, NaN where a solve did not finish.

    """
    points, normals, mu, torsion = _bench_contacts(grasp)
    loads = BENCH_LOADS if wrenches is None else _checked_tasks(wrenches, 6)
    return _shape(qp_values(points, normals, mu, torsion, loads), grasp.batch_shape)


def _pack(
    grasp: Grasp, index: BatchAnswers, scales: NDArray, name: str, return_details: bool
) -> float | NDArray[np.float64] | QualityResult:
    """The value of an index in the grasp's batch shape, or its :class:`QualityResult`."""
    batch = grasp.batch_shape
    value = _shape(index["value"], batch)
    if not return_details:
        return value
    bracket = "lower" in index
    return QualityResult(
        value=value,
        torque_scale=_shape(scales.reshape(-1), batch),
        weakest_wrench=index["weakest"].reshape(*batch, -1) if "weakest" in index else None,
        status=_shape(index["status"], batch),
        index=name,
        lower=_shape(index["lower"], batch) if bracket else None,
        upper=_shape(index["upper"], batch) if bracket else None,
    )


def volume(
    grasp: Grasp,
    norm: str = "L1",
    *,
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
        Largest hull point count to build (default :data:`L1_POINT_LIMIT` primitive
        wrenches for L1, :data:`LINF_POINT_LIMIT` Minkowski points for L∞).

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
    check_grasp(grasp)
    check_choice(norm, "norm", NORMS)
    edges = check_positive_int(edges, "edges", 3)
    scales = torque_scales(grasp, torque_scale)
    _check_hull_size(grasp, norm, edges, max_points)
    index = volume_index(grasp, norm, edges, scales, closure_answers(grasp, edges))
    return _pack(grasp, index, scales, f"volume {norm}", return_details)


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
    check_grasp(grasp)
    edges = check_positive_int(edges, "edges", 3)
    tasks = _checked_tasks(task_wrenches, grasp.wrench_dim)
    _check_hull_size(grasp, "L1", edges, None)
    scales = torque_scales(grasp, torque_scale)
    index = task_index(grasp, tasks, edges, scales, closure_answers(grasp, edges))
    return _pack(grasp, index, scales, "task epsilon", return_details)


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
    check_grasp(grasp)
    values, _ = resistance_values(grasp, wrench, cone, edges)
    return _shape(values, grasp.batch_shape)


def summary(
    grasp: Grasp,
    *,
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
    check_grasp(grasp)
    if grasp.batch_shape:
        raise InputError("grasp: summary takes a single grasp; index the batch")
    edges = check_positive_int(edges, "edges", 3)
    scales = torque_scales(grasp, torque_scale)
    tasks = None if task_wrenches is None else _checked_tasks(task_wrenches, grasp.wrench_dim)
    return summarise(grasp, edges, scales, external_wrench, tasks, cone)
