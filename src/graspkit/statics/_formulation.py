"""Contact forces as conic-program variables: exact cones or linearised (inscribed) cones.

Both force-closure and force-distribution programs work on a variable vector ``z``:

* ``cone="exact"``: ``z = x``, the contact forces, constrained by each model's exact cone;
* ``cone="linear"``: ``z = λ ≥ 0``, weights of the cone generators at unit normal force, with
  ``x = S λ`` (:meth:`Grasp.generator_matrix`). Every generator has unit normal force, so
  ``Σ_j λ_j`` is the total normal force.

A :class:`ConeLayout` holds what the programs need and does not depend on where the contacts
are, only on the models, so one layout serves a whole batch.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from itertools import pairwise

import numpy as np
from numpy.typing import NDArray

from graspkit._solvers.conic import ConicProgram
from graspkit.statics._torque_scale import default_torque_scale, divide_torques
from graspkit.statics.contact import ConeRows
from graspkit.statics.grasp import Grasp
from graspkit.validation import check_choice, check_memory, check_positive_int

CONES = ("exact", "linear")


@dataclass(frozen=True)
class ConeLayout:
    """Program variables of one grasp structure and the cone constraints on them.

    Attributes
    ----------
    cone : str
        ``"exact"`` or ``"linear"``.
    edges : int
        Edges of the linearised cones (recorded for both).
    to_forces : ndarray, shape (Σ m_i, n)
        Map from variables to contact forces.
    normal_rows : ndarray, shape (k, n)
        Row i gives the normal force of contact i.
    rows : ConeRows
        The cones (shrunk by a margin ``d``) on the n variables.

    """

    grasp: Grasp
    cone: str
    edges: int
    to_forces: NDArray[np.float64]
    normal_rows: NDArray[np.float64]
    rows: ConeRows

    @property
    def num_vars(self) -> int:
        """The number n of program variables."""
        return self.to_forces.shape[1]

    @cached_property
    def free(self) -> NDArray[np.intp]:
        """Variables not forced to zero by a zero friction coefficient."""
        free = np.ones(self.num_vars, dtype=bool)
        free[list(self.rows.zero)] = False
        return np.flatnonzero(free)

    def dual_margin(self, covector: NDArray[np.float64]) -> NDArray[np.float64]:
        """Smallest dual-cone margin of ``c`` (``(..., Σ m_i)``, a covector on forces).

        ``≥ 0`` exactly when ``cᵀx ≥ 0`` for every ``x`` in the cones: per contact
        :meth:`ContactModel.dual_margin` for exact cones, ``min_j cᵀs_j`` over the generators
        for linearised ones.
        """
        if self.cone == "linear":
            return np.min(covector @ self.to_forces, axis=-1)
        grasp = self.grasp
        margins = [
            model.dual_margin(covector[..., start:stop], grasp.planar)
            for model, (start, stop) in zip(grasp.models, pairwise(grasp.offsets), strict=True)
        ]
        return np.min(np.stack(margins, axis=-1), axis=-1)

    def add_cones(
        self, program: ConicProgram, margin_index: int | None, prefix: str = "cone"
    ) -> None:
        """Add ``z ∈ cones shrunk by d`` to ``program``; ``d = z[margin_index]`` or 0."""
        total = program.num_vars

        def embed(matrix: NDArray[np.float64], margin: NDArray[np.float64]) -> NDArray:
            out = np.zeros((matrix.shape[0], total))
            out[:, : self.num_vars] = matrix
            if margin_index is not None:
                out[:, margin_index] = -margin
            return out

        rows = self.rows
        if rows.zero:
            program.add(
                f"{prefix}:zero", "zero", np.eye(total)[list(rows.zero)], np.zeros(len(rows.zero))
            )
        if rows.nonneg.size:
            program.add(
                f"{prefix}:nonneg",
                "nonneg",
                embed(rows.nonneg, rows.nonneg_margin),
                np.zeros(rows.nonneg.shape[0]),
            )
        for index, (matrix, margin) in enumerate(rows.socs):
            program.add(
                f"{prefix}:soc{index}", "soc", embed(matrix, margin), np.zeros(matrix.shape[0])
            )


def cone_layout(grasp: Grasp, cone: str, edges: int) -> ConeLayout:
    """Build the :class:`ConeLayout` of ``grasp`` for ``cone`` in {"exact", "linear"}.

    Raises
    ------
    InputError
        If ``cone`` is unknown or ``edges`` is not an integer ≥ 3.

    """
    check_choice(cone, "cone", CONES)
    check_positive_int(edges, "edges", 3)
    # The programs hold a few (p + 2) x n matrices for each grasp of a chunk (at most about a
    # thousand at once) and a few n-vectors of answers for every grasp; n is at most 2 edges a
    # contact linearised (soft fingers), the force components exact.
    count = float(np.prod(grasp.batch_shape))
    columns = 2.0 * edges * grasp.num_contacts if cone == "linear" else float(sum(grasp.sizes))
    p = grasp.wrench_dim
    check_memory(
        8.0 * (64 * min(count, 1000.0) * (p + 2) * columns + 4 * count * (columns + p)),
        f"{cone} cones with edges = {edges:,} on {count:,.0f} grasps of {grasp.num_contacts} "
        "contacts",
    )
    if cone == "linear":
        to_forces = grasp.generator_matrix(edges)
        count = to_forces.shape[1]
        normal_rows = np.zeros((grasp.num_contacts, count))
        normal_rows[grasp.generator_contacts(edges), np.arange(count)] = 1.0
        rows = ConeRows(count, nonneg=np.eye(count), nonneg_margin=np.ones(count))
        return ConeLayout(grasp, cone, edges, to_forces, normal_rows, rows)
    size = grasp.offsets[-1]
    normal_rows = np.zeros((grasp.num_contacts, size))
    normal_rows[np.arange(grasp.num_contacts), grasp.normal_components] = 1.0
    return ConeLayout(grasp, cone, edges, np.eye(size), normal_rows, _stack_rows(grasp))


def _stack_rows(grasp: Grasp) -> ConeRows:
    """Block-diagonal union of every contact's :class:`ConeRows` over the flat force vector."""
    size = grasp.offsets[-1]
    zero: list[int] = []
    nonneg, nonneg_margin, socs = [], [], []
    for model, start in zip(grasp.models, grasp.offsets[:-1], strict=True):
        rows = model.cone_rows(grasp.planar)
        zero += [start + i for i in rows.zero]
        if rows.nonneg.size:
            block = np.zeros((rows.nonneg.shape[0], size))
            block[:, start : start + rows.size] = rows.nonneg
            nonneg.append(block)
            nonneg_margin.append(rows.nonneg_margin)
        for matrix, margin in rows.socs:
            block = np.zeros((matrix.shape[0], size))
            block[:, start : start + rows.size] = matrix
            socs.append((block, margin))
    return ConeRows(
        size,
        zero=tuple(zero),
        nonneg=np.vstack(nonneg) if nonneg else np.zeros((0, size)),
        nonneg_margin=np.concatenate(nonneg_margin) if nonneg_margin else np.zeros(0),
        socs=tuple(socs),
    )


def normalised_grasp_map(grasp: Grasp) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(D G, λ₀)``: G with torque rows divided by the default torque scale, per grasp.

    ``D = diag(1, 1/λ₀)`` with λ₀ from :func:`default_torque_scale` (docs/conventions.md §8).
    Closure and feasibility do not depend on it; it only conditions the programs.

    Parameters
    ----------
    grasp : Grasp
        A single grasp or a batch.

    Returns
    -------
    grasp_map : ndarray, shape (..., p, Σ m_i)
        The scaled grasp map ``D G``.
    scale : ndarray, shape ``grasp.batch_shape``
        λ₀ per grasp.

    """
    scale = default_torque_scale(grasp)
    return divide_torques(grasp, grasp.G, scale), scale
