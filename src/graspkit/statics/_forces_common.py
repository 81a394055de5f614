"""What the contact-forces front (:mod:`.forces`) and its two backends share.

The status of an answer, the objective evaluated at given variables (docs/conventions.md §7),
and a Farkas certificate scaled as the result reports it (docs/conventions.md §8).
"""

from __future__ import annotations

from enum import Enum

import numpy as np
from numpy.typing import NDArray

from graspkit.statics._formulation import ConeLayout


class ForceStatus(Enum):
    """Answer to "can the contacts apply this wrench?"."""

    FEASIBLE = "feasible"
    INFEASIBLE = "infeasible"
    INCONCLUSIVE = "inconclusive"


def objective_value(
    objective: str | None, layout: ConeLayout, variables: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The objective evaluated at ``variables`` (``(..., n)``) from its definition."""
    forces = variables @ layout.to_forces.T
    normals = variables @ layout.normal_rows.T
    if objective == "min_normal_sum":
        return np.sum(normals, axis=-1)
    if objective == "min_max_normal":
        return np.max(normals, axis=-1)
    if objective == "min_norm":
        return np.sum(forces**2, axis=-1)
    if objective == "max_margin":
        return layout.rows.margin(variables)
    return np.zeros(variables.shape[:-1])


def as_reported(
    direction: NDArray[np.float64],
    multipliers: NDArray[np.float64],
    factors: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A certificate ``(v, u)`` (normalised coordinates) scaled as the result reports it.

    The result's certificate is the unit raw-coordinate ``v_raw = (v / f) / ‖v / f‖``
    (docs/conventions.md §8) with ``u`` scaled alike; ``verify()`` checks
    ``(v, u) / ‖v / f‖``. The Farkas inequalities are homogeneous, but their tolerances are not,
    so a certificate is checked in the scale it is reported in. NaN where ``v = 0``.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        norm = np.linalg.norm(direction / factors, axis=-1, keepdims=True)
        return direction / norm, multipliers / norm
