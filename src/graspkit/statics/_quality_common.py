"""What the quality front (:mod:`.quality`) and its backends share (docs/conventions.md §6, §8).

The closure answers ε rests on, the accumulator of one index over a flat batch (values,
statuses and, where NaN, the reason why), the L∞ size rule, and the least normal force that
resists a load (docs/conventions.md §7).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.statics._batch import STATUSES, BatchAnswers, Column
from graspkit.statics.closure import ClosureStatus, force_closure
from graspkit.statics.forces import ForceStatus, contact_forces
from graspkit.statics.grasp import Grasp
from graspkit.statics.wrench_space import linf_point_count
from graspkit.validation import check_finite_array

L1_POINT_LIMIT = 1_000
"""Largest number of primitive wrenches whose hull an L1 hull index (volume, task ε, the hull
ε oracle) is built from by default: 125 hard fingers of 8 edges. Primitive wrenches are all
extreme points, so their hull's facets grow fast: 800 points took 1.7 s, 2,400 took 40 s and
1.2 GB (a 3,000-contact spec once asked for 154 GiB)."""

LINF_POINT_LIMIT = 20_000
"""Largest number of Minkowski-sum points (``Π_i (n_i + 1)``) for which an L∞ index is built by
default: 9⁴ = 6561 for four hard fingers with 8 edges. Its hull in 6-D takes about a second;
the count grows exponentially with the number of contacts."""


@dataclass(frozen=True)
class ClosureAnswers:
    """The force-closure answers of a flat batch, and why undecided ones are."""

    status: NDArray[np.object_]
    solver: NDArray[np.object_]
    certificate: NDArray[np.float64]
    cone: str = "linear"

    def reason(self, flat: int) -> str:
        """Why the index of grasp ``flat`` is undecided: its closure test was."""
        cones = "exact cones" if self.cone == "exact" else "linearised cones"
        return (
            f"force closure for the {cones} is undecided (solver: "
            f"{self.solver[flat]}), so is whether the origin is inside the wrench space"
        )


def closure_answers(grasp: Grasp, edges: int, cone: str = "linear") -> ClosureAnswers:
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
    return ClosureAnswers(status=status, solver=solver, certificate=certificate, cone=cone)


def index_answers(
    closure: ClosureAnswers, wrench_dim: int | None = None, bracket: bool = False
) -> BatchAnswers:
    """The accumulator of one index over the flat batch of ``closure``.

    Columns ``value`` (0), ``status`` (the closure answers) and ``reason`` (``None``; why the
    value is NaN); with ``wrench_dim`` the ``weakest`` wrench direction (NaN), with ``bracket``
    the ends ``lower`` and ``upper`` of ε's bracket (0).
    """
    columns = {"value": Column(fill=0.0), "status": STATUSES, "reason": STATUSES}
    if wrench_dim is not None:
        columns["weakest"] = Column((wrench_dim,))
    if bracket:
        columns["lower"] = columns["upper"] = Column(fill=0.0)
    index = BatchAnswers(closure.status.size, **columns)
    index["status"][:] = closure.status
    return index


def undecided(index: BatchAnswers, flat: int, reason: str) -> None:
    """Mark grasp ``flat`` of ``index`` undecided: NaN, ``INCONCLUSIVE``, and why."""
    index.settle(flat, value=np.nan, status=ClosureStatus.INCONCLUSIVE, reason=reason)


def hull_size_problem(
    grasp: Grasp, norm: str, edges: int, limit: int | None = None
) -> tuple[int, str | None]:
    """The exact point count of a wrench-space hull and, where over ``limit``, a one-line reason.

    L1: the ``Σ_i n_i`` primitive wrenches (limit :data:`L1_POINT_LIMIT`); L∞: the
    ``Π_i (n_i + 1)`` Minkowski points (limit :data:`LINF_POINT_LIMIT`).
    """
    generators = [m.generators(edges, grasp.planar).shape[1] for m in grasp.models]
    if norm == "L1":
        points = int(sum(generators))
        limit = L1_POINT_LIMIT if limit is None else limit
        if points <= limit:
            return points, None
        return points, (
            f"the L1 wrench space of {grasp.num_contacts} contacts needs the hull of {points:,} "
            f"primitive wrenches in {grasp.wrench_dim}-D, over the limit of {limit:,} (its "
            "facets grow about as the cube of the count: 800 took 1.7 s, 2,400 took 40 s and "
            "1.2 GB); use fewer contacts or cone edges"
        )
    limit = LINF_POINT_LIMIT if limit is None else limit
    points = linf_point_count(generators)
    if points <= limit:
        return points, None
    kinds = sorted(set(generators))
    per = f"{kinds[0]}" if len(kinds) == 1 else f"{kinds[0]} to {kinds[-1]}"
    return points, (
        f"the L-infinity wrench space of {grasp.num_contacts} contacts with {per} cone "
        f"generators each needs {_count(points)} Minkowski points (product of n_i + 1), over the "
        f"limit of {limit:,}; use fewer contacts or cone edges, or the L1 index"
    )


def resistance_values(
    grasp: Grasp, wrench: ArrayLike, cone: str, edges: int
) -> tuple[NDArray[np.float64], NDArray[np.object_]]:
    """The least ``Σ x_n`` resisting ``wrench`` over the flat batch, and the solver statuses.

    ``inf`` where a certificate proves no admissible forces resist it, NaN where undecided.
    """
    target = -check_finite_array(wrench, "wrench", min_ndim=1)
    result = contact_forces(grasp, target, objective="min_normal_sum", cone=cone, edges=edges)
    status = np.asarray(result.status, dtype=object).reshape(-1)
    values = np.where(
        status == ForceStatus.FEASIBLE,
        np.asarray(result.value, dtype=float).reshape(-1),
        np.where(status == ForceStatus.INFEASIBLE, np.inf, np.nan),
    )
    return values, np.asarray(result.solver_status, dtype=object).reshape(-1)


def _count(number: int) -> str:
    """``12,345``, or ``about 10^286`` for counts of over 30 digits (too long to print)."""
    digits = len(str(number))
    return f"{number:,}" if digits <= 30 else f"about 10^{digits - 1}"
