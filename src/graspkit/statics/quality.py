"""Grasp quality indices, batched.

Ferrari–Canny ε, wrench-space volume, task ε, resistance, and the singular-value indices of the
grasp map. Every function takes a :class:`Grasp` (single or batched) and returns an array of
its batch shape (a float for a single grasp). Torques are divided by a torque scale λ before wrench
spaces are compared: ``torque_scale=None`` takes, per grasp, the largest distance from the
grasp's centre to a contact (CONVENTIONS.md "Ferrari–Canny quality"); the value used is
reported with ``return_details=True``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.statics._formulation import torque_factors, torque_normaliser
from graspkit.statics.closure import force_closure
from graspkit.statics.forces import ForceStatus, contact_forces
from graspkit.statics.grasp import Grasp
from graspkit.statics.wrench_space import Facets, l1_points, linf_points, map_hulls
from graspkit.tolerances import FACET_REACH_ATOL
from graspkit.validation import (
    check_choice,
    check_finite_array,
    check_positive,
    check_positive_int,
)

NORMS = ("L1", "Linf")


@dataclass(frozen=True)
class QualityResult:
    """A quality index with what it was computed with; fields have the grasp's batch shape.

    Attributes
    ----------
    value : float or ndarray
        The index.
    torque_scale : float or ndarray
        The torque scale λ used (torques divided by it).
    weakest_wrench : ndarray, shape (..., p), or None
        ε only: the outward unit normal of the wrench-space facet closest to the origin, in
        scaled wrench coordinates (force, torque / λ): the direction the grasp resists least.
        NaN rows where ε = 0.

    """

    value: float | NDArray[np.float64]
    torque_scale: float | NDArray[np.float64]
    weakest_wrench: NDArray[np.float64] | None = None


def _torque_scales(grasp: Grasp, torque_scale: float | None) -> NDArray[np.float64]:
    """Per-grasp λ: the given positive number, or the largest centre-to-contact distance."""
    if torque_scale is None:
        return torque_normaliser(grasp)
    return np.full(grasp.batch_shape, check_positive(torque_scale, "torque_scale"))


def _scaled_wrenches(grasp: Grasp, edges: int, scales: NDArray[np.float64]) -> NDArray:
    """Primitive wrenches with torques divided by the per-grasp scale, ``(..., p, n)``."""
    wrenches = grasp.G @ grasp.generator_matrix(edges)
    wrenches[..., grasp.torque_rows, :] /= scales[..., None, None]
    return wrenches


def _point_sets(grasp: Grasp, norm: str, edges: int, wrenches: NDArray):
    """A function from a flat batch index to the wrench-space points of that grasp."""
    stacked = wrenches.reshape(-1, *wrenches.shape[-2:])
    if norm == "L1":
        return lambda i: l1_points(stacked[i])
    groups = grasp.generator_contacts(edges)
    return lambda i: linf_points(stacked[i], groups)


def _shape(values: NDArray, batch: tuple[int, ...]) -> float | NDArray:
    return float(values.reshape(())) if not batch else values.reshape(batch)


def _hulls(
    grasp: Grasp,
    norm: str,
    edges: int,
    wrenches: NDArray,
    only: NDArray[np.bool_] | None,
    volume: bool = False,
) -> list[Facets | None]:
    """Hull facets per flat batch index (``None`` where skipped or degenerate)."""
    count = int(np.prod(grasp.batch_shape, dtype=int))
    wanted = np.arange(count) if only is None else np.flatnonzero(only.reshape(-1))
    point_sets = _point_sets(grasp, norm, edges, wrenches)
    facets = map_hulls(point_sets, list(wanted), volume)
    out: list[Facets | None] = [None] * count
    for index, facet in zip(wanted, facets, strict=True):
        out[index] = facet
    return out


def epsilon(
    grasp: Grasp,
    norm: str = "L1",
    edges: int = 8,
    torque_scale: float | None = None,
    return_details: bool = False,
) -> float | NDArray[np.float64] | QualityResult:
    r"""Ferrari–Canny ε: distance from the origin to the boundary of the grasp wrench space.

    .. math:: \varepsilon = \min_{\|u\| = 1} h(u), \quad
              h_{L1}(u) = \max_{ij} u \cdot w_{ij}, \quad
              h_{L\infty}(u) = \sum_i \max(0, \max_j u \cdot w_{ij})

    over primitive wrenches ``w_ij`` with torques divided by λ (CONVENTIONS.md,
    "Ferrari–Canny quality"); the minimum is attained at the closest facet of the hull.
    Grasps that are not force closure (for the same linearised cones) have ε = 0, as do
    degenerate ones (coplanar wrenches, rank < p): never a negative number, never a qhull error.

    Parameters
    ----------
    grasp : Grasp
        Single or batched grasp, 3-D or planar.
    norm : {"L1", "Linf"}
        Σ normal forces ≤ 1 (hull of the primitive wrenches) or each normal force ≤ 1 (their
        Minkowski sum, whose hull has ``Π (n_i + 1)`` points: slow beyond a few contacts).
    edges : int
        Edges of the linearised friction cones.
    torque_scale : float, optional
        λ; default, per grasp, the largest distance from ``grasp.center`` to a contact.
    return_details : bool
        Return a :class:`QualityResult` with λ and the weakest wrench direction.

    """
    check_choice(norm, "norm", NORMS)
    edges = check_positive_int(edges, "edges", 3)
    batch = grasp.batch_shape
    scales = _torque_scales(grasp, torque_scale)
    wrenches = _scaled_wrenches(grasp, edges, scales)
    closure = np.asarray(force_closure(grasp, cone="linear", edges=edges).is_closure)
    hulls = _hulls(grasp, norm, edges, wrenches, closure)
    values = np.zeros(len(hulls))
    weakest = np.full((len(hulls), grasp.wrench_dim), np.nan)
    for index, facets in enumerate(hulls):
        if facets is None:
            continue
        closest = int(np.argmax(facets.offsets))
        values[index] = max(0.0, -float(facets.offsets[closest]))
        if values[index] > 0.0:
            weakest[index] = facets.normals[closest]
    value = _shape(values, batch)
    if not return_details:
        return value
    return QualityResult(
        value=value,
        torque_scale=_shape(scales, batch),
        weakest_wrench=weakest.reshape(*batch, -1),
    )


def volume(
    grasp: Grasp,
    norm: str = "L1",
    edges: int = 8,
    torque_scale: float | None = None,
    return_details: bool = False,
) -> float | NDArray[np.float64] | QualityResult:
    """Volume of the grasp wrench space (L1 hull or L∞ Minkowski sum), torques divided by λ.

    Degenerate wrench spaces (not full-dimensional) have volume 0. Grasps need not be force
    closure.
    """
    check_choice(norm, "norm", NORMS)
    edges = check_positive_int(edges, "edges", 3)
    batch = grasp.batch_shape
    scales = _torque_scales(grasp, torque_scale)
    hulls = _hulls(grasp, norm, edges, _scaled_wrenches(grasp, edges, scales), None, volume=True)
    values = np.array([0.0 if f is None else f.volume for f in hulls])
    value = _shape(values, batch)
    if not return_details:
        return value
    return QualityResult(value=value, torque_scale=_shape(scales, batch))


def _singular_values(grasp: Grasp, torque_scale: float) -> NDArray[np.float64]:
    grasp_map = grasp.scaled_G(torque_scale)
    return np.linalg.svd(grasp_map, compute_uv=False)


def min_singular(grasp: Grasp, torque_scale: float = 1.0) -> float | NDArray[np.float64]:
    """Smallest singular value ``σ_min(G)`` (G with torques divided by ``torque_scale``)."""
    values = _singular_values(grasp, torque_scale)
    return _shape(values[..., -1], grasp.batch_shape)


def isotropy(grasp: Grasp, torque_scale: float = 1.0) -> float | NDArray[np.float64]:
    """``σ_min(G) / σ_max(G)`` in [0, 1]; 1 for a grasp equally strong in every direction."""
    values = _singular_values(grasp, torque_scale)
    ratio = np.where(
        values[..., 0] > 0.0,
        values[..., -1] / np.where(values[..., 0] > 0, values[..., 0], 1.0),
        0.0,
    )
    return _shape(ratio, grasp.batch_shape)


def ellipsoid_volume(grasp: Grasp, torque_scale: float = 1.0) -> float | NDArray[np.float64]:
    """``sqrt(det(G Gᵀ)) = Π σ_i(G)``: volume (up to a constant) of the force ellipsoid."""
    values = _singular_values(grasp, torque_scale)
    return _shape(np.prod(values, axis=-1), grasp.batch_shape)


def task_epsilon(
    grasp: Grasp,
    task_wrenches: ArrayLike,
    edges: int = 8,
    torque_scale: float | None = None,
    return_details: bool = False,
) -> float | NDArray[np.float64] | QualityResult:
    """Largest s with ``s · conv(task wrenches) ⊆ GWS`` (L1 wrench space with the origin).

    The task wrench space ``conv(t_k)`` is given by its points ``(m, p)`` (torques scaled by λ
    like the grasp's). With the GWS facets ``a_f·x ≤ b_f``, convexity gives
    ``s* = min_k min_{f: a_f·t_k > 0} b_f / (a_f·t_k)``. A degenerate GWS gives 0; a task of
    zero wrenches gives ``inf``.
    """
    edges = check_positive_int(edges, "edges", 3)
    tasks = check_finite_array(task_wrenches, "task_wrenches", min_ndim=2)
    p = grasp.wrench_dim
    if tasks.ndim != 2 or tasks.shape[1] != p:
        raise InputError(f"task_wrenches must have shape (m, {p}), got {tasks.shape}")
    batch = grasp.batch_shape
    scales = _torque_scales(grasp, torque_scale)
    wrenches = _scaled_wrenches(grasp, edges, scales)
    with_origin = np.concatenate([wrenches, np.zeros((*wrenches.shape[:-1], 1))], axis=-1)
    hulls = _hulls(grasp, "L1", edges, with_origin, None)
    factors = torque_factors(grasp, scales).reshape(-1, p)
    values = np.zeros(len(hulls))
    for index, facets in enumerate(hulls):
        if facets is None:
            continue
        scaled = tasks / factors[index]
        reach = scaled @ facets.normals.T  # a_f · t_k
        with np.errstate(divide="ignore"):
            limits = np.where(reach > FACET_REACH_ATOL, -facets.offsets / reach, np.inf)
        values[index] = max(0.0, float(np.min(limits)))
    value = _shape(values, batch)
    if not return_details:
        return value
    return QualityResult(value=value, torque_scale=_shape(scales, batch))


def resistance(
    grasp: Grasp, wrench: ArrayLike, cone: str = "exact", edges: int = 8
) -> float | NDArray[np.float64]:
    """Least total normal force ``Σ x_n`` that resists the external wrench ``wrench``.

    Solves ``G x = −wrench``, ``x ∈ FC``, minimising ``Σ x_{i,n}`` (:func:`contact_forces`);
    ``inf`` where no forces resist it, NaN where the solver could not decide.
    """
    target = -check_finite_array(wrench, "wrench", min_ndim=1)
    result = contact_forces(grasp, target, objective="min_normal_sum", cone=cone, edges=edges)
    status = np.asarray(result.status, dtype=object)
    values = np.where(
        status == ForceStatus.FEASIBLE,
        np.asarray(result.value, dtype=float),
        np.where(status == ForceStatus.INFEASIBLE, np.inf, np.nan),
    )
    return _shape(values, grasp.batch_shape)


LINF_POINT_LIMIT = 20_000
"""Largest Minkowski-sum point count for which :func:`summary` computes the L∞ indices."""


@dataclass(frozen=True)
class QualitySummary:
    """Every quality index of one grasp (see the functions of the same names).

    ``epsilon_linf`` and ``volume_linf`` are ``None`` when the L∞ wrench space would need more
    than :data:`LINF_POINT_LIMIT` points (``linf_points`` says how many); ``resistance`` and
    ``task_epsilon`` are ``None`` when no external wrench or task was given.
    """

    torque_scale: float
    edges: int
    epsilon_l1: float
    epsilon_linf: float | None
    volume_l1: float
    volume_linf: float | None
    linf_points: int
    min_singular: float
    isotropy: float
    ellipsoid_volume: float
    resistance: float | None
    task_epsilon: float | None


def summary(
    grasp: Grasp,
    edges: int = 8,
    torque_scale: float | None = None,
    external_wrench: ArrayLike | None = None,
    task_wrenches: ArrayLike | None = None,
    cone: str = "exact",
) -> QualitySummary:
    """All quality indices of a single grasp, with the torque scale they used.

    The singular-value indices use G with torques divided by the same torque scale as ε.

    Raises
    ------
    InputError
        For a batched grasp, or invalid arguments of the underlying indices.

    """
    if grasp.batch_shape:
        raise InputError("grasp: summary takes a single grasp; index the batch")
    edges = check_positive_int(edges, "edges", 3)
    scale = float(_torque_scales(grasp, torque_scale))
    counts = [m.generators(edges, grasp.planar).shape[1] + 1 for m in grasp.models]
    points = int(np.prod(counts))
    small = points <= LINF_POINT_LIMIT
    return QualitySummary(
        torque_scale=scale,
        edges=edges,
        epsilon_l1=epsilon(grasp, "L1", edges, scale),
        epsilon_linf=epsilon(grasp, "Linf", edges, scale) if small else None,
        volume_l1=volume(grasp, "L1", edges, scale),
        volume_linf=volume(grasp, "Linf", edges, scale) if small else None,
        linf_points=points,
        min_singular=min_singular(grasp, scale),
        isotropy=isotropy(grasp, scale),
        ellipsoid_volume=ellipsoid_volume(grasp, scale),
        resistance=None
        if external_wrench is None
        else resistance(grasp, external_wrench, cone=cone, edges=edges),
        task_epsilon=None
        if task_wrenches is None
        else task_epsilon(grasp, task_wrenches, edges, scale),
    )


def _object_map_values(hand_grasp) -> NDArray[np.float64]:
    return np.linalg.svd(hand_grasp.object_map(), compute_uv=False)


def singularity_distance(hand_grasp) -> float:
    """``σ_min(H_O)``, ``H_O = (G Gᵀ)⁻¹ G J_h``: distance of the hand from a singular pose.

    The SynGrasp hand-configuration index (Roa & Suárez's group of indices that depend on the
    hand).
    """
    return float(_object_map_values(hand_grasp)[-1])


def manipulability_volume(hand_grasp) -> float:
    """``sqrt(det(H_O H_Oᵀ))``: volume of the object-velocity ellipsoid for unit joint speeds."""
    return float(np.prod(_object_map_values(hand_grasp)))


def transformation_uniformity(hand_grasp) -> float:
    """``σ_max(H_O) / σ_min(H_O)`` (inf at a singular configuration)."""
    values = _object_map_values(hand_grasp)
    return float(values[0] / values[-1]) if values[-1] > 0 else float("inf")
