r"""Support functions of grasp wrench spaces, and the distance to their boundary (§8).

With torques divided by λ, contact ``i`` at unit normal force produces the wrenches
``W_i = G̃_i (FC_i ∩ {x_n = 1})``; its support function is, with ``y = G̃_iᵀ u``, the closed
form :meth:`ContactModel.support` of its model for exact cones, or ``max_j uᵀw_ij`` over the
primitive wrenches for linearised ones. The two wrench spaces of docs/conventions.md §8 are

.. math:: h_{L1}(u) = \max_i h_i(u), \qquad
          h_{L\infty}(u) = \sum_i \max(0, h_i(u)),

the hull of the union (Σ normal forces ≤ 1) and the Minkowski sum of ``conv({0} ∪ W_i)``
(each normal force ≤ 1): no hull and no ``Π (n_i + 1)`` Minkowski points are ever built.
:func:`boundary_distance` brackets ``ε = min_{‖u‖=1} h(u)`` by the expanding polytope
(:mod:`graspkit.statics._expanding_polytope`), started from a cross-polytope that the
force-closure certificate proves to lie inside the wrench space.
"""

from __future__ import annotations

import itertools
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from graspkit.statics._expanding_polytope import (
    CONVERGED,
    EXACT,
    FAILED,
    ITERATION_LIMIT,
    LINEAR,
    MAX_POINTS,
    expand_range,
)
from graspkit.statics._formulation import ConeLayout, cone_layout
from graspkit.statics._torque_scale import divide_torques
from graspkit.statics.grasp import Grasp
from graspkit.statics.wrench_space import hull_threads
from graspkit.tolerances import EPA_VISIBILITY_RTOL

__all__ = [
    "CONVERGED",
    "FAILED",
    "ITERATION_LIMIT",
    "MAX_POINTS",
    "Bracket",
    "WrenchSupport",
    "boundary_distance",
    "slice_support",
    "starting_cross_polytope",
    "wrench_support",
]

RESTARTS = 2
"""Further tries, from turned starting axes, for a problem whose polytope lost its structure
(rare: a numerically degenerate step)."""


def _restart_rotation(attempt: int, p: int) -> NDArray[np.float64]:
    """A fixed orthogonal ``p × p`` matrix for restart ``attempt`` (deterministic)."""
    rotation, _ = np.linalg.qr(np.random.default_rng(attempt).normal(size=(p, p)))
    return rotation


CHUNKS_PER_THREAD = 8
"""Each thread takes this many interleaved shares of a batch (problems differ in cost)."""


@dataclass(frozen=True)
class WrenchSupport:
    """Support functions of a flat batch of wrench spaces, as arrays (torques scaled).

    Linearised cones: ``points (B, p, n)``, the primitive wrenches, and ``columns (k, g)``,
    each contact's columns (shorter rows repeat their first column). Exact cones: per contact
    ``centers (B, k, p) = G̃_i c_i`` and per term ``blocks (B, nb, p, r) = G̃_i A_bᵀ`` (zero
    columns pad the ranks) owned by contact ``owners (nb,)``, from
    :meth:`ContactModel.slice_terms`. The arrays of the other kind are empty.
    """

    norm: str
    cone: str
    points: NDArray[np.float64]
    columns: NDArray[np.int64]
    centers: NDArray[np.float64]
    blocks: NDArray[np.float64]
    owners: NDArray[np.int64]

    def __call__(
        self, directions: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``h(u)`` and a maximiser for unit directions ``(B, p)``, one per wrench space.

        Returns
        -------
        values : ndarray, shape (B,)
        points : ndarray, shape (B, p)

        """
        if self.cone == "linear":
            values = np.einsum("bpn,bp->bn", self.points, directions)[:, self.columns]
            best = np.argmax(values, axis=2)  # (B, k)
            chosen = self.columns[np.arange(self.columns.shape[0]), best]
            parts = np.swapaxes(np.take_along_axis(self.points, chosen[:, None, :], 2), 1, 2)
            values = np.take_along_axis(values, best[..., None], 2)[..., 0]
        else:
            values = np.einsum("bkp,bp->bk", self.centers, directions)
            parts = self.centers.copy()
            images = np.einsum("bnpr,bp->bnr", self.blocks, directions)
            lengths = np.linalg.norm(images, axis=-1)
            units = images / np.where(lengths > 0.0, lengths, 1.0)[..., None]
            for term, owner in enumerate(self.owners):
                values[:, owner] += lengths[:, term]
                parts[:, owner] += np.einsum("bpr,br->bp", self.blocks[:, term], units[:, term])
        here = np.arange(values.shape[0])
        if self.norm == "L1":
            best = np.argmax(values, axis=1)
            return values[here, best], parts[here, best]
        active = values > 0.0
        return np.where(active, values, 0.0).sum(axis=1), np.einsum("bk,bkp->bp", active, parts)


def wrench_support(
    grasp: Grasp, norm: str, cone: str, edges: int, scales: NDArray[np.float64]
) -> WrenchSupport:
    """The :class:`WrenchSupport` of every grasp of a batch, torques divided by ``scales``.

    Parameters
    ----------
    grasp : Grasp
        Single or batched.
    norm : {"L1", "Linf"}
        Which wrench space.
    cone : {"exact", "linear"}
        Exact cones or linearised ones with ``edges`` edges.
    edges : int
        Edges of the linearised cones.
    scales : ndarray
        λ per grasp (``grasp.batch_shape``).

    Returns
    -------
    WrenchSupport

    """
    return _support_of_maps(grasp, norm, cone, edges, _scaled_maps(grasp, cone, edges, scales))


def _scaled_maps(grasp: Grasp, cone: str, edges: int, scales: NDArray[np.float64]) -> NDArray:
    """``M = G̃ · to_forces`` per grasp, torques divided by λ, flat ``(count, p, n)``."""
    layout = cone_layout(grasp, cone, edges)
    maps = divide_torques(grasp, grasp.G @ layout.to_forces, scales)
    return np.ascontiguousarray(maps.reshape(-1, *maps.shape[-2:]))


def _support_of_maps(
    grasp: Grasp, norm: str, cone: str, edges: int, maps: NDArray[np.float64]
) -> WrenchSupport:
    """:func:`wrench_support` from the scaled maps (:func:`_scaled_maps`)."""
    p = grasp.wrench_dim
    count = maps.shape[0]
    if cone == "linear":
        owners = np.asarray(grasp.generator_contacts(edges))
        groups = [np.flatnonzero(owners == i) for i in range(grasp.num_contacts)]
        width = max(group.size for group in groups)
        columns = np.array(
            [np.concatenate([g, np.full(width - g.size, g[0])]) for g in groups], dtype=np.int64
        )
        empty = np.zeros((0, 1, p))
        return WrenchSupport(
            norm, cone, maps, columns, empty, np.zeros((0, 1, p, 1)), np.zeros(0, np.int64)
        )
    centers = np.empty((count, grasp.num_contacts, p))
    terms, owners = [], []
    for index, model in enumerate(grasp.models):
        block = maps[:, :, grasp.offsets[index] : grasp.offsets[index + 1]]
        center, matrices = model.slice_terms(grasp.planar)
        centers[:, index] = block @ center
        for matrix in matrices:
            terms.append(block @ matrix.T)
            owners.append(index)
    rank = max((term.shape[-1] for term in terms), default=1)
    blocks = np.zeros((count, len(terms), p, rank))
    for index, term in enumerate(terms):
        blocks[:, index, :, : term.shape[-1]] = term
    return WrenchSupport(
        norm,
        cone,
        np.zeros((0, p, 1)),
        np.zeros((grasp.num_contacts, 1), np.int64),
        centers,
        blocks,
        np.array(owners, dtype=np.int64),
    )


def starting_cross_polytope(
    layout: ConeLayout,
    maps: NDArray[np.float64],
    certificate: NDArray[np.float64],
    rotation: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    r"""A cross-polytope inside each L1 wrench space (so inside the L∞ one), from a certificate.

    ``z*`` (program variables with ``M z* = 0``, normal sum ``σ* = σᵀz*``, cone margin
    ``d* > 0``) proves closure. Along each principal axis ``±u_k`` of ``M`` take
    ``z_k = ±Mᵀu_k / s_k²`` (``M z_k = ±u_k``) with margin ``m`` and normal sum ``Σ``. The
    margin is concave and positively homogeneous, so ``a z* + t z_k`` lies in the cones when
    ``t ≤ a d*/(−m)`` (any ``t`` when ``m ≥ 0``), and its wrench ``±t u_k`` lies in the L1
    wrench space when also ``a σ* + t Σ ≤ 1``:

    .. math:: t = \frac{\alpha}{\sigma^* + \alpha\Sigma}, \quad \alpha = \frac{d^*}{-m}
              \quad (t = 1/\Sigma \text{ when } m \ge 0).

    Parameters
    ----------
    layout : ConeLayout
        Program variables (forces for exact cones, generator weights for linearised ones).
    maps : ndarray, shape (c, p, n)
        ``M``: wrenches (torques scaled) per unit of each variable.
    certificate : ndarray, shape (c, n)
        ``z*`` per grasp.
    rotation : ndarray, shape (p, p), optional
        Turn the axes by this orthogonal matrix (a second start after a failed run).

    Returns
    -------
    basis : ndarray, shape (c, p, p)
        Orthonormal axes ``u_k`` as columns.
    positive, negative : ndarray, shape (c, p)
        The extents ``t`` along ``+u_k`` and ``−u_k``.
    usable : ndarray of bool, shape (c,)
        Where every extent is positive and finite (elsewhere the others are meaningless).

    """
    free = layout.free
    reduced = maps[:, :, free]
    gram = reduced @ np.swapaxes(reduced, 1, 2)
    spread, basis = np.linalg.eigh(gram)
    usable = spread[:, 0] > 0.0
    spread = np.where(spread > 0.0, spread, 1.0)
    axes = np.zeros((maps.shape[0], maps.shape[2], maps.shape[1]))
    axes[:, free] = np.swapaxes(reduced, 1, 2) @ basis / spread[:, None, :]  # z_k as columns
    if rotation is not None:  # z is linear in its wrench: rotate both alike
        basis, axes = basis @ rotation, axes @ rotation
    total = layout.normal_rows.sum(axis=0)
    margin_star = layout.rows.margin(certificate)
    sum_star = certificate @ total
    usable &= margin_star > 0.0
    extents = []
    for sign in (1.0, -1.0):
        along = sign * np.swapaxes(axes, 1, 2)  # (c, p, n)
        margin = layout.rows.margin(along)
        normal_sum = along @ total
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = margin_star[:, None] / -margin
            extent = np.where(
                margin < 0.0, ratio / (sum_star[:, None] + ratio * normal_sum), 1.0 / normal_sum
            )
        usable &= np.all(np.isfinite(extent) & (extent > 0.0), axis=1)
        extents.append(np.where(np.isfinite(extent) & (extent > 0.0), extent, 1.0))
    return basis, extents[0], extents[1], usable


@dataclass(frozen=True)
class Bracket:
    """``lower ≤ ε ≤ upper`` for each grasp of a flat batch, from the expanding polytope.

    Attributes
    ----------
    lower, upper : ndarray, shape (B,)
        The closest facet distance of the inner polytope and the least support value seen;
        NaN where the iteration failed or was not run.
    normal : ndarray, shape (B, p)
        Outward unit normal of the closest facet at the end: the thinnest direction.
    iterations : ndarray of int, shape (B,)
        Support points added.
    outcome : ndarray of int8, shape (B,)
        :data:`CONVERGED`, :data:`ITERATION_LIMIT` or :data:`FAILED`.

    """

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    normal: NDArray[np.float64]
    iterations: NDArray[np.int64]
    outcome: NDArray[np.int8]


def boundary_distance(
    grasp: Grasp,
    norm: str,
    cone: str,
    edges: int,
    *,
    scales: NDArray[np.float64],
    certificate: NDArray[np.float64],
    wanted: NDArray[np.bool_],
    tol: float,
) -> Bracket:
    """Bracket ε for the wanted grasps of a flat batch (the others: NaN, outcome FAILED).

    Parameters
    ----------
    grasp : Grasp
        Single or batched.
    norm, cone, edges, scales
        As for :func:`wrench_support`.
    certificate : ndarray, shape (count, n)
        Closure certificates where wanted: internal forces for exact cones, generator
        weights for linearised ones.
    wanted : ndarray of bool, shape (count,)
        The grasps proven force closure.
    tol : float
        Stop when ``upper − lower ≤ tol · max(1, lower)``.

    Returns
    -------
    Bracket
        A wanted grasp whose certificate gave no starting polytope is FAILED.

    """
    layout = cone_layout(grasp, cone, edges)
    maps = _scaled_maps(grasp, cone, edges, scales)
    support = _support_of_maps(grasp, norm, cone, edges, maps)
    count, p = maps.shape[0], grasp.wrench_dim
    lower = np.full(count, np.nan)
    upper = np.full(count, np.nan)
    normal = np.full((count, p), np.nan)
    iterations = np.zeros(count, dtype=np.int64)
    outcome = np.full(count, FAILED, dtype=np.int8)
    rows = np.flatnonzero(wanted)
    for attempt in range(1 + RESTARTS):
        if rows.size == 0:
            break
        rotation = None if attempt == 0 else _restart_rotation(attempt, p)
        basis, positive, negative, usable = starting_cross_polytope(
            layout, maps[rows], certificate[rows], rotation
        )
        rows, basis, positive, negative = (
            rows[usable],
            basis[usable],
            positive[usable],
            negative[usable],
        )
        found = _run_threaded(support, rows, basis, positive, negative, tol)
        lower[rows], upper[rows], normal[rows], iterations[rows], outcome[rows] = found
        rows = rows[found[-1] == FAILED]
    return Bracket(lower, upper, normal, iterations, outcome)


def _run_threaded(
    support: WrenchSupport,
    rows: NDArray[np.intp],
    basis: NDArray[np.float64],
    positive: NDArray[np.float64],
    negative: NDArray[np.float64],
    tol: float,
) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
    """Run the expanding polytope on ``rows`` in threads.

    Returns ``(lower, upper, normal, iterations, outcome)`` in the order of ``rows``.
    """
    p = basis.shape[-1]
    results = (
        np.full(rows.size, np.nan),
        np.full(rows.size, np.nan),
        np.full((rows.size, p), np.nan),
        np.zeros(rows.size, dtype=np.int64),
        np.full(rows.size, FAILED, dtype=np.int8),
    )
    if rows.size == 0:
        return results
    linear = support.cone == "linear"
    points = support.points[rows] if linear else support.points
    centers = support.centers if linear else support.centers[rows]
    blocks = support.blocks if linear else support.blocks[rows]
    kind = LINEAR if linear else EXACT

    def run(share: tuple[int, int]) -> None:
        expand_range(
            share[0], share[1], kind, support.norm == "Linf", points, support.columns,
            centers, blocks, support.owners, basis, positive, negative, tol, MAX_POINTS,
            EPA_VISIBILITY_RTOL, *results,
        )  # fmt: skip

    threads = hull_threads()
    bounds = np.linspace(0, rows.size, threads * CHUNKS_PER_THREAD + 1).astype(int)
    shares = [(int(a), int(b)) for a, b in itertools.pairwise(bounds) if b > a]
    if threads == 1 or len(shares) == 1:
        for share in shares:
            run(share)
    else:
        list(_pool(threads).map(run, shares))
    return results


_POOLS: dict[int, ThreadPoolExecutor] = {}


def _pool(threads: int) -> ThreadPoolExecutor:
    """A thread pool of ``threads`` workers, started once and reused (starting costs ~ms)."""
    if threads not in _POOLS:
        _POOLS[threads] = ThreadPoolExecutor(threads, thread_name_prefix="graspkit-epsilon")
    return _POOLS[threads]


def slice_support(
    grasp: Grasp,
    norm: str,
    *,
    edges: int,
    torque_scale: float,
    keep: slice,
    directions: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""Support of a slice of one grasp's linearised wrench space, with its maximisers.

    The slice ``S = {x : (x, 0) ∈ W}`` keeps the wrench components ``keep`` and holds the
    others at zero (zero torque: the forces the grasp can apply without twisting). Its support
    function is a linear program over the generator weights λ (docs/conventions.md §8):

    .. math:: h_S(d) = \max\ d^T W_{keep} λ \ \text{s.t.}\ W_{rest} λ = 0,\ λ \ge 0,\
              \textstyle\sum_j λ_j \le 1 \ (L1) \text{ or } \sum_{j \in i} λ_j \le 1
              \ \forall i \ (L\infty)

    solved by HiGHS; the maximisers are vertices of ``S``, so their hull is ``S`` once every
    vertex has been hit.

    Parameters
    ----------
    grasp : Grasp
        A single grasp.
    norm : {"L1", "Linf"}
        Which wrench space.
    edges : int
        Edges of the linearised cones.
    torque_scale : float
        λ of the torque rows.
    keep : slice
        The components kept (``slice(0, 3)``: forces; ``slice(3, 6)``: torques / λ).
    directions : ndarray, shape (m, len(keep))
        Directions in the kept components.

    Returns
    -------
    values : ndarray, shape (m,)
    points : ndarray, shape (m, len(keep))

    Raises
    ------
    SolverError
        If HiGHS does not solve a program (the origin is always feasible, so it should).

    """
    from scipy.optimize import linprog

    from graspkit.errors import SolverError

    wrenches = grasp.primitive_wrenches(edges, torque_scale)
    rows = np.arange(wrenches.shape[0])
    kept, rest = wrenches[keep], wrenches[np.setdiff1d(rows, rows[keep])]
    owners = np.asarray(grasp.generator_contacts(edges))
    if norm == "L1":
        bound = np.ones((1, owners.size))
    else:
        bound = (owners[None, :] == np.arange(grasp.num_contacts)[:, None]).astype(float)
    values = np.empty(len(directions))
    points = np.empty((len(directions), kept.shape[0]))
    for index, direction in enumerate(np.asarray(directions, dtype=float)):
        result = linprog(
            -(direction @ kept),
            A_ub=bound,
            b_ub=np.ones(bound.shape[0]),
            A_eq=rest,
            b_eq=np.zeros(rest.shape[0]),
            bounds=(0, None),
            method="highs",
        )
        if result.status != 0:
            raise SolverError(f"HiGHS could not solve a wrench-space slice: {result.message}")
        points[index] = kept @ result.x
        values[index] = direction @ points[index]
    return values, points
