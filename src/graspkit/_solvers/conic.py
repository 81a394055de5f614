r"""The one place that talks to a conic solver (Clarabel), for LPs, SOCPs and QPs.

A :class:`ConicProgram` is

.. math:: \min_z \tfrac12 z^T P z + q^T z \quad \text{s.t.} \quad M_j z + c_j \in K_j,

with each ``K_j`` the zero cone ``{0}``, the non-negative orthant or a second-order cone
``{(t, u) : ‖u‖ ≤ t}``. Its dual multipliers ``y_j ∈ K_j*`` satisfy ``P z + q = Σ M_jᵀ y_j`` at an
optimum; for an infeasible program the solver returns instead a Farkas certificate
``y_j ∈ K_j*`` with ``Σ M_jᵀ y_j = 0`` and ``Σ c_jᵀ y_j < 0``. Solver statuses are mapped onto
:class:`SolveStatus`; the solver's own status string is kept alongside.
"""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from enum import Enum

import clarabel
import numpy as np
from numpy.typing import NDArray
from scipy import sparse

from graspkit.errors import SolverError
from graspkit.tolerances import SOLVER_TOL

PROGRAMS_PER_THREAD = 64
""":func:`solve_each` gives a thread no fewer programs than this (a solver's set-up and a
thread's start cost about as much as a few solves)."""


class SolveStatus(Enum):
    """Outcome of a conic solve."""

    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    UNBOUNDED = "unbounded"
    INACCURATE = "inaccurate"
    FAILED = "failed"


_STATUS = {
    "Solved": SolveStatus.SOLVED,
    "PrimalInfeasible": SolveStatus.INFEASIBLE,
    "DualInfeasible": SolveStatus.UNBOUNDED,
    "AlmostSolved": SolveStatus.INACCURATE,
    "AlmostPrimalInfeasible": SolveStatus.INACCURATE,
    "AlmostDualInfeasible": SolveStatus.INACCURATE,
}


@dataclass(frozen=True)
class ConicSolution:
    """A solver's answer: status, primal point, and the multipliers of each constraint block."""

    status: SolveStatus
    solver_status: str
    primal: NDArray[np.float64]
    duals: dict[str, NDArray[np.float64]]
    objective: float


class ConicProgram:
    """A conic program over ``num_vars`` variables, built block by block, then solved once."""

    def __init__(self, num_vars: int) -> None:
        self.num_vars = num_vars
        self._blocks: list[tuple[str, str, NDArray[np.float64], NDArray[np.float64]]] = []

    def add(
        self, name: str, kind: str, matrix: NDArray[np.float64], offset: NDArray[np.float64]
    ) -> None:
        """Add the block ``matrix @ z + offset ∈ K`` to the program.

        Parameters
        ----------
        name : str
            A unique name; the block's multipliers come back under it.
        kind : {"zero", "nonneg", "soc"}
            The cone K: ``{0}``, the non-negative orthant, or a second-order cone (first row
            the bound ``t``).
        matrix : ndarray, shape (rows, num_vars)
            The block's matrix; a block of no rows is skipped.
        offset : ndarray, shape (rows,)
            Its offset.

        Raises
        ------
        ValueError
            For a duplicate name (a programming error, not a user's).

        """
        if matrix.shape[0] == 0:
            return
        if any(block[0] == name for block in self._blocks):
            raise ValueError(f"duplicate constraint block name {name!r}")
        self._blocks.append((name, kind, np.asarray(matrix, float), np.asarray(offset, float)))

    def solve(
        self, linear: NDArray[np.float64], quadratic: NDArray[np.float64] | None = None
    ) -> ConicSolution:
        """Minimise ``½ zᵀ P z + qᵀ z`` over the blocks added so far.

        Parameters
        ----------
        linear : ndarray, shape (num_vars,)
            ``q``.
        quadratic : ndarray, shape (num_vars, num_vars), optional
            ``P``, positive semidefinite; none for an LP or SOCP.

        Returns
        -------
        ConicSolution
            Status (Clarabel's own status string alongside), point and multipliers. A solver
            that stops short (iteration limit, numerical trouble) is ``FAILED``, not an error.

        Raises
        ------
        SolverError
            If Clarabel raises (bad data, a Rust panic): the message names Clarabel, the
            problem size and what it reported.

        """
        hessian = (
            sparse.csc_matrix((self.num_vars, self.num_vars))
            if quadratic is None
            else sparse.triu(sparse.csc_matrix(quadratic), format="csc")
        )
        matrix, offset, cones = self.data()
        with _clarabel(self.num_vars, matrix.shape[0]):
            solver = clarabel.DefaultSolver(
                hessian,
                np.asarray(linear, float),
                sparse.csc_matrix(matrix),
                offset,
                cones,
                _settings(),
            )
            answer = solver.solve()
        return self.solution(answer)

    def data(self) -> tuple[NDArray[np.float64], NDArray[np.float64], list]:
        """Clarabel's dense ``A = −M``, ``b = c`` and cones (``A z + s = b``, ``s ∈ K``)."""
        matrix = -np.vstack([b[2] for b in self._blocks])
        offset = np.concatenate([b[3] for b in self._blocks])
        cones = []
        for _, kind, block, _ in self._blocks:
            rows = block.shape[0]
            if kind == "zero":
                cones.append(clarabel.ZeroConeT(rows))
            elif kind == "nonneg":
                cones.append(clarabel.NonnegativeConeT(rows))
            else:
                cones.append(clarabel.SecondOrderConeT(rows))
        return matrix, offset, cones

    def solution(self, answer: object) -> ConicSolution:
        """Clarabel's ``answer`` as a :class:`ConicSolution`, multipliers split by block."""
        name = str(answer.status)
        status = _STATUS.get(name, SolveStatus.FAILED)
        primal = np.asarray(answer.x, dtype=float)
        multipliers = np.asarray(answer.z, dtype=float)
        if name in ("Solved", "AlmostSolved") and not np.all(np.isfinite(primal)):
            status = SolveStatus.FAILED  # whatever the status says, a NaN point is no answer
        duals = {}
        start = 0
        for block_name, _, block, _ in self._blocks:
            duals[block_name] = multipliers[start : start + block.shape[0]]
            start += block.shape[0]
        return ConicSolution(
            status=status,
            solver_status=name,
            primal=primal,
            duals=duals,
            objective=float(answer.obj_val),
        )


class ReusedSolver:
    """Solves a sequence of LPs/SOCPs of one shape with one Clarabel solver.

    The first program sets up the solver (and its sparsity pattern); a later one whose cones,
    shape and nonzero pattern fit is solved after :meth:`clarabel.DefaultSolver.update` with
    its values (``A``, ``b``, ``q``), which skips the set-up: about ten times cheaper for the
    small closure programs of :func:`~graspkit.statics.friction.min_friction`, which change
    only the friction coefficient between solves. A program that does not fit sets up a new
    solver. Answers are those of :meth:`ConicProgram.solve` up to the solver's tolerance.
    """

    def __init__(self) -> None:
        self._solver = None
        self._key: tuple | None = None
        self._pattern: NDArray[np.bool_] | None = None

    def solve(
        self,
        program: ConicProgram,
        linear: NDArray[np.float64],
        values: NDArray[np.float64] | None = None,
    ) -> ConicSolution:
        """Minimise ``qᵀ z`` (no quadratic term) over ``program``'s blocks.

        Parameters
        ----------
        program : ConicProgram
            The blocks (their names, cones, shapes and offsets).
        linear : ndarray, shape (num_vars,)
            ``q``.
        values : ndarray, optional
            Clarabel's ``A = −M`` to use instead of the program's own stacked matrix: the
            same blocks with other values (a caller that knows how they change, here with μ,
            need not build a program for each).

        Raises
        ------
        SolverError
            As :meth:`ConicProgram.solve`.

        """
        if values is None:
            values = -np.vstack([block[2] for block in program._blocks])
        matrix = values
        offset = np.concatenate([block[3] for block in program._blocks])
        key = tuple((kind, block.shape) for _, kind, block, _ in program._blocks)
        nonzero = matrix != 0.0
        linear = np.asarray(linear, float)
        with _clarabel(program.num_vars, matrix.shape[0]):
            if key == self._key and not np.any(nonzero & ~self._pattern):
                self._solver.update(A=matrix.T[self._pattern.T], b=offset, q=linear)
            else:
                hessian = sparse.csc_matrix((program.num_vars, program.num_vars))
                _, _, cones = program.data()
                self._solver = clarabel.DefaultSolver(
                    hessian, linear, sparse.csc_matrix(matrix), offset, cones, _settings()
                )
                self._key, self._pattern = key, nonzero
            answer = self._solver.solve()
        return program.solution(answer)


@dataclass(frozen=True)
class BatchConicSolution:
    """The answers of :meth:`SharedPatternSolver.solve_each`, one row per program."""

    status: NDArray[np.object_]
    """:class:`SolveStatus` per program."""
    solver_status: NDArray[np.object_]
    """Clarabel's own status string per program."""
    primal: NDArray[np.float64]
    """``(count, num_vars)``."""
    duals: dict[str, NDArray[np.float64]]
    """The multipliers of each constraint block, ``(count, rows)``."""


def solve_each(
    program: ConicProgram,
    linear: NDArray[np.float64],
    values: NDArray[np.float64],
    pattern: NDArray[np.bool_],
    threads: int = 1,
) -> BatchConicSolution:
    """Solve many LPs/SOCPs that share ``program``'s blocks but not their matrix values.

    Every program has ``program``'s blocks (names, cones, shapes, offsets) and the objective
    ``q = linear``; only Clarabel's matrix ``A = −M`` differs, ``values[k]`` for program k.
    One solver is set up on ``pattern`` (entries zero in a program are kept as explicit
    zeros) and each later program only updates the values, which skips the set-up (symbolic
    factorisation), the larger part of a small program's solve. A pattern that does not depend
    on the batch makes each program's answer the same whatever else is solved with it.
    The programs should be scaled alike (no equilibration is applied). Answers are those of
    :meth:`ConicProgram.solve` up to the solver's tolerance; a NaN point is ``FAILED``
    whatever the status says. With ``threads > 1`` contiguous shares of at least
    :data:`PROGRAMS_PER_THREAD` programs are solved in threads, one solver each (Clarabel
    releases the GIL while it solves; a solve carries nothing to the next, so the answers do
    not depend on the share a program falls in).

    Parameters
    ----------
    program : ConicProgram
        The blocks; their own matrix is not used.
    linear : ndarray, shape (num_vars,)
        ``q``.
    values : ndarray, shape (count, rows, num_vars)
        Clarabel's ``A`` of each program (``count ≥ 1``).
    pattern : ndarray of bool, shape (rows, num_vars)
        The entries that may be nonzero: every nonzero of ``values`` must be in it.
    threads : int, optional
        The most threads to solve in (default 1).

    Raises
    ------
    SolverError
        As :meth:`ConicProgram.solve`.

    """
    count, rows, num_vars = values.shape
    if np.any((values != 0.0) & ~pattern):
        raise ValueError("a program has a nonzero outside the shared pattern")
    columns, entries = np.nonzero(pattern.T)  # column-major: Clarabel's CSC order
    nonzeros = values[:, entries, columns]
    _, offset, cones = program.data()
    # Clarabel equilibrates once, at set-up, and scales updated values by those factors: the
    # first program's scaling would serve them all, so none is used (measured: margins of the
    # closure programs then within 3e-11 of fresh solves, 2e-10 with the first one's scaling).
    settings = _settings()
    settings.equilibrate_enable = False

    def solve_share(share: NDArray[np.float64]) -> list:
        answers = []
        with _clarabel(num_vars, rows):
            solver = clarabel.DefaultSolver(
                sparse.csc_matrix((num_vars, num_vars)),
                np.asarray(linear, float),
                sparse.csc_matrix((share[0], (entries, columns)), shape=(rows, num_vars)),
                offset,
                cones,
                settings,
            )
            for index, share_values in enumerate(share):
                if index:
                    solver.update(A=share_values)
                answers.append(solver.solve())
        return answers

    share_count = max(1, min(int(threads), count // PROGRAMS_PER_THREAD))
    shares = np.array_split(nonzeros, share_count)
    if share_count == 1:
        answers = solve_share(nonzeros)
    else:
        with ThreadPoolExecutor(share_count, thread_name_prefix="graspkit-conic") as pool:
            answers = [answer for part in pool.map(solve_share, shares) for answer in part]
    primal = [answer.x for answer in answers]
    multipliers = [answer.z for answer in answers]
    names = [str(answer.status) for answer in answers]
    points = np.array(primal, dtype=float).reshape(count, num_vars)
    solver_status = np.array(names, dtype=object)
    status = np.array([_STATUS.get(name, SolveStatus.FAILED) for name in names], dtype=object)
    solved = np.isin(solver_status, ("Solved", "AlmostSolved"))
    status[solved & ~np.all(np.isfinite(points), axis=1)] = SolveStatus.FAILED
    stacked = np.array(multipliers, dtype=float).reshape(count, rows)
    duals, start = {}, 0
    for block_name, _, block, _ in program._blocks:
        duals[block_name] = stacked[:, start : start + block.shape[0]]
        start += block.shape[0]
    return BatchConicSolution(status, solver_status, points, duals)


def _settings() -> clarabel.DefaultSettings:
    """Clarabel's settings for every solve: quiet, feasibility and gap at :data:`SOLVER_TOL`."""
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_feas = SOLVER_TOL
    settings.tol_gap_abs = SOLVER_TOL
    settings.tol_gap_rel = SOLVER_TOL
    return settings


@contextmanager
def _clarabel(num_vars: int, rows: int) -> Iterator[None]:
    """What Clarabel raises (bad data, a Rust panic) becomes a :class:`SolverError`."""
    try:
        yield
    except (KeyboardInterrupt, SystemExit, GeneratorExit):
        raise
    except BaseException as exc:  # Rust panics surface as BaseException subclasses
        raise SolverError(
            f"Clarabel failed on a conic program with {num_vars} variables and "
            f"{rows} constraint rows: {type(exc).__name__}: {exc}"
        ) from exc
