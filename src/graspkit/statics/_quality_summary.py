"""The summary of every quality index of one grasp (:func:`~graspkit.statics.quality.summary`).

Each index as :mod:`.quality` computes it (docs/conventions.md §8), with the one torque scale
λ; an index that cannot be computed is NaN, with its reason in :attr:`QualitySummary.notes`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.defaults import EPSILON_TOL
from graspkit.statics._batch import BatchAnswers
from graspkit.statics._quality_common import (
    closure_answers,
    hull_size_problem,
    resistance_values,
)
from graspkit.statics._quality_hull import task_index, volume_index
from graspkit.statics._quality_support import support_epsilon_index
from graspkit.statics._singular_indices import ellipsoid_volume, isotropy, min_singular
from graspkit.statics.closure import ClosureStatus
from graspkit.statics.grasp import Grasp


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


def summarise(
    grasp: Grasp,
    edges: int,
    scales: NDArray,
    external_wrench: ArrayLike | None,
    tasks: NDArray[np.float64] | None,
    cone: str,
) -> QualitySummary:
    """Every index of the single ``grasp`` with torque scale ``scales`` (checked arguments).

    ``external_wrench`` (for the resistance, with ``cone``) and ``tasks`` (for task ε) are
    optional; their indices are ``None`` without them.
    """
    closure = closure_answers(grasp, edges)
    notes: dict[str, str] = {}

    def record(name: str, index: BatchAnswers) -> float:
        if index["reason"][0] is not None:
            notes[name] = index["reason"][0]
        return float(index["value"][0])

    values: dict[str, float] = {}
    exact = closure_answers(grasp, edges, "exact")
    for norm, suffix in (("L1", "l1"), ("Linf", "linf")):
        values[f"epsilon_{suffix}"] = record(
            f"epsilon_{suffix}",
            support_epsilon_index(grasp, norm, "linear", edges, scales, closure, EPSILON_TOL),
        )
    values["epsilon_exact"] = record(
        "epsilon_exact",
        support_epsilon_index(grasp, "L1", "exact", edges, scales, exact, EPSILON_TOL),
    )
    points, _ = hull_size_problem(grasp, "Linf", edges)
    for norm, suffix in (("L1", "l1"), ("Linf", "linf")):
        _, problem = hull_size_problem(grasp, norm, edges)
        if problem is not None:
            values[f"volume_{suffix}"] = float("nan")
            notes[f"volume_{suffix}"] = problem
            continue
        values[f"volume_{suffix}"] = record(
            f"volume_{suffix}", volume_index(grasp, norm, edges, scales, closure)
        )
    scale = float(scales)
    resisting = None
    if external_wrench is not None:
        forces, solver = resistance_values(grasp, external_wrench, cone, edges)
        resisting = float(forces[0])
        if np.isnan(resisting):
            notes["resistance"] = (
                f"the force solver stopped short of a verified answer (solver: {solver[0]})"
            )
    task = None
    if tasks is not None:
        task = record("task_epsilon", task_index(grasp, tasks, edges, scales, closure))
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
