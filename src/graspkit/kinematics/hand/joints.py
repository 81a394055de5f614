r"""A hand's joint coordinates: the independent joints, and the joints coupled to them.

A model file's joints below the palm (its *file joints*) are either independent — they are the
hand's coordinates θ — or coupled: a MuJoCo joint equality (also what MuJoCo makes of a URDF
``<mimic>``) makes joint ``a`` a polynomial of joint ``b``,

.. math:: a - a_0 = \sum_{k=0}^{4} c_k\, (b - b_0)^k,

with ``a_0, b_0`` the joints' reference values (``qpos0``); without ``b``, ``a = a_0 + c_0`` is
fixed. Couplings may chain (``b`` coupled in turn).

A **loop closure** (:class:`LoopClosure`, what a MuJoCo connect equality makes of a closed
linkage, a four-bar finger) makes some joints implicit functions of the others: two chains
from the palm end at points ``p_1(x_1)``, ``p_2(x_2)`` that must coincide, and the loop's
dependent joints ``d`` are whatever solves ``c = p_1 − p_2 = 0`` given the rest (Gauss–Newton
from their reference values, steps of at most :data:`LOOP_STEP`, hinge angles taken nearest
their references, to
:data:`~graspkit.tolerances.LOOP_CLOSURE_ATOL`). By the implicit function theorem
``∂d/∂x_o = −C_d⁺ C_o`` (``C = ∂c/∂x``, its columns of the dependent and of the other loop
joints; ``C_d`` has full column rank where the linkage is not singular).

The file joints' values and their derivatives ``∂x/∂θ`` follow by evaluating couplings and
loops in dependency order (the chain rule), so every Jacobian in independent coordinates is
``J_file · ∂x/∂θ`` (docs/conventions.md §11).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError, LinkageError
from graspkit.geometry.spatial import point_jacobian
from graspkit.kinematics.hand.finger import Finger
from graspkit.tolerances import LOOP_CLOSURE_ATOL
from graspkit.validation import check_finite_array

LOOP_ITERATIONS = 50
"""Gauss–Newton steps at most to close a loop."""

LOOP_STEP = 0.3
"""Largest change (rad, or m) of a dependent joint in one Gauss–Newton step, so the solution
stays on the assembly branch it starts from."""


@dataclass(frozen=True)
class Coupling:
    """``joint − reference = Σ_k polycoef[k] (source − source_reference)^k``.

    Attributes
    ----------
    joint : str
        The coupled (dependent) joint.
    source : str or None
        The joint it follows; None for a joint held at ``reference + polycoef[0]``.
    polycoef : tuple of float
        Up to five coefficients ``c_0 … c_4`` (MuJoCo's ``polycoef``).
    reference, source_reference : float
        The two joints' reference values (MuJoCo's ``qpos0``).

    """

    joint: str
    source: str | None
    polycoef: tuple[float, ...] = (0.0, 1.0)
    reference: float = 0.0
    source_reference: float = 0.0
    _powers: NDArray[np.float64] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        coefficients = check_finite_array(self.polycoef, f"polycoef of {self.joint!r}", 1)
        if coefficients.ndim != 1 or not 1 <= coefficients.size <= 5:
            raise InputError(
                f"polycoef of {self.joint!r} must hold 1 to 5 numbers, got {self.polycoef!r}"
            )
        object.__setattr__(self, "polycoef", tuple(float(c) for c in coefficients))
        object.__setattr__(self, "_powers", np.arange(coefficients.size, dtype=float))

    def value(self, source_value: NDArray[np.float64]) -> NDArray[np.float64]:
        """The coupled joint's value for the source joint's ``source_value``."""
        u = np.asarray(source_value, dtype=float) - self.source_reference
        return self.reference + np.polynomial.polynomial.polyval(u, self.polycoef)

    def derivative(self, source_value: NDArray[np.float64]) -> NDArray[np.float64]:
        """``d joint / d source`` at ``source_value``: ``Σ_k k c_k (source − ref)^{k−1}``."""
        u = np.asarray(source_value, dtype=float) - self.source_reference
        slope = np.polynomial.polynomial.polyder(self.polycoef)
        return np.polynomial.polynomial.polyval(u, slope) * np.ones_like(u)


@dataclass(frozen=True)
class LoopClosure:
    """Two chains from the palm whose end points coincide (a connect equality).

    Attributes
    ----------
    name : str
        The equality's name (for messages).
    sides : tuple of Finger
        The two chains, in palm coordinates, each ending at the connected point (its tip
        frame's origin).
    dependent : tuple of str
        The joints the closure solves for (joints of the sides).
    reference : tuple of float
        Their start values (the file's ``qpos0``).
    limits : dict of str to tuple of float
        Every joint of the sides and its range (a joint no finger moves becomes a file joint
        of the hand through its loop).

    """

    name: str
    sides: tuple[Finger, Finger]
    dependent: tuple[str, ...]
    reference: tuple[float, ...]
    limits: dict[str, tuple[float, float]] = field(default_factory=dict)
    _joints: tuple[str, ...] = field(init=False, repr=False, compare=False)
    _side_columns: tuple[list[int], ...] = field(init=False, repr=False, compare=False)
    _dependent: list[int] = field(init=False, repr=False, compare=False)
    _hinges: NDArray[np.bool_] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # What every solve needs, worked out once: the loop's joints, where each side's and
        # each dependent's are among them, and which dependents turn (a rotation in the twist).
        names = [n for side in self.sides for n in side.joint_names or []]
        joints = tuple(dict.fromkeys(names))
        turns = {
            name: bool(np.linalg.norm(twist[3:]) > 0)
            for side in self.sides
            for name, twist in zip(side.joint_names or [], side.twists, strict=True)
        }
        object.__setattr__(self, "_joints", joints)
        object.__setattr__(
            self,
            "_side_columns",
            tuple([joints.index(n) for n in side.joint_names or []] for side in self.sides),
        )
        object.__setattr__(self, "_dependent", [joints.index(n) for n in self.dependent])
        object.__setattr__(self, "_hinges", np.array([turns[n] for n in self.dependent], bool))

    @property
    def joints(self) -> tuple[str, ...]:
        """Every joint of the two sides, each once."""
        return self._joints

    def _gap(self, values: NDArray, index: dict[str, int]) -> tuple[NDArray, NDArray]:
        """``c = p_1 − p_2`` ``(B, 3)`` and ``∂c/∂x`` over :attr:`joints` ``(B, 3, L)``."""
        gap = np.zeros((values.shape[0], 3))
        slope = np.zeros((values.shape[0], 3, len(self._joints)))
        for sign, side, positions in zip((1.0, -1.0), self.sides, self._side_columns, strict=True):
            columns = [index[n] for n in side.joint_names]
            poses, jacobians = side.kinematics(values[:, columns])
            point = poses[:, :3, 3]
            linear = point_jacobian(jacobians, point)
            gap += sign * point
            for k, position in enumerate(positions):
                slope[:, :, position] += sign * linear[:, :, k]
        return gap, slope

    def solve(self, values: NDArray[np.float64], index: dict[str, int]) -> None:
        """Fill the dependent joints of ``values (B, M)`` in place (module docstring).

        Raises
        ------
        LinkageError
            Where the loop does not close (the other joints put its ends out of reach).
        """
        dependent, hinges = self._dependent, self._hinges
        columns = [index[n] for n in self.dependent]
        reference = np.asarray(self.reference, dtype=float)
        values[:, columns] = reference
        for _ in range(LOOP_ITERATIONS):
            gap, slope = self._gap(values, index)
            if np.all(np.linalg.norm(gap, axis=1) <= LOOP_CLOSURE_ATOL):
                break
            step = (np.linalg.pinv(slope[:, :, dependent]) @ gap[:, :, None])[:, :, 0]
            largest = np.max(np.abs(step), axis=1, keepdims=True)  # a step stays on its branch
            step *= np.minimum(1.0, LOOP_STEP / np.where(largest > 0, largest, 1.0))
            values[:, columns] -= step
        # A hinge's angle is the one nearest its reference (the same pose 2π away).
        turned = values[:, columns] - reference
        wrapped = np.where(hinges, np.mod(turned + np.pi, 2.0 * np.pi) - np.pi, turned)
        values[:, columns] = reference + wrapped
        gap, _ = self._gap(values, index)
        if np.any(np.linalg.norm(gap, axis=1) > 1e3 * LOOP_CLOSURE_ATOL):
            raise LinkageError(
                f"loop {self.name!r}: the linkage does not close at these joint values "
                f"(its ends stay {float(np.max(np.linalg.norm(gap, axis=1))):.3g} m apart)"
            )

    def slopes(self, values: NDArray[np.float64], index: dict[str, int]) -> NDArray[np.float64]:
        """``∂d/∂x_o`` ``(B, D, L)``: the dependents' change per loop joint.

        The columns of the dependents themselves are zero.
        """
        dependent = self._dependent
        _, slope = self._gap(values, index)
        out = -np.linalg.pinv(slope[:, :, dependent]) @ slope
        out[:, :, dependent] = 0.0
        return out


class JointMap:
    """The file joints of a hand as functions of its independent coordinates.

    Parameters
    ----------
    file_joints : sequence of str
        Every joint the fingers move, each once, in order.
    couplings : sequence of Coupling
        Which of them follow others; the rest are the independent coordinates, in the order of
        ``file_joints``.

    Raises
    ------
    InputError
        If a coupling names a joint that is not a file joint, couples a joint twice, or the
        couplings form a cycle.

    """

    def __init__(
        self,
        file_joints: Sequence[str],
        couplings: Sequence[Coupling] = (),
        loops: Sequence[LoopClosure] = (),
    ) -> None:
        self.file_joints = tuple(file_joints)
        if len(set(self.file_joints)) != len(self.file_joints):
            raise InputError(f"file joints must be distinct, got {self.file_joints}")
        index = {name: i for i, name in enumerate(self.file_joints)}
        by_joint: dict[str, Coupling] = {}
        for coupling in couplings:
            for name in (coupling.joint, coupling.source):
                if name is not None and name not in index:
                    raise InputError(
                        f"coupling of {coupling.joint!r}: joint {name!r} does not move a finger"
                    )
            if coupling.joint in by_joint:
                raise InputError(f"joint {coupling.joint!r} is coupled twice")
            by_joint[coupling.joint] = coupling
        self.couplings = tuple(by_joint.values())
        self.loops = tuple(loops)
        solved = set()
        for loop in self.loops:
            for name in loop.joints:
                if name not in index:
                    raise InputError(f"loop {loop.name!r}: joint {name!r} is not a file joint")
            for name in loop.dependent:
                if name in by_joint or name in solved:
                    raise InputError(f"joint {name!r} is coupled twice (loop {loop.name!r})")
                solved.add(name)
        self.independent = tuple(
            n for n in self.file_joints if n not in by_joint and n not in solved
        )
        self._index = index
        self._columns = np.array([index[n] for n in self.independent], dtype=int)
        self._order = _evaluation_order(set(self.independent), by_joint, self.loops, index)

    @property
    def num_coordinates(self) -> int:
        """The number N of independent coordinates."""
        return len(self.independent)

    def values(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """File joint values ``(..., M)`` for independent coordinates ``theta (..., N)``."""
        batch = theta.shape[:-1]
        out = np.zeros((int(np.prod(batch)), len(self.file_joints)))
        out[:, self._columns] = theta.reshape(-1, self.num_coordinates)
        for step in self._order:
            if isinstance(step, LoopClosure):
                step.solve(out, self._index)
                continue
            target, source, coupling = step
            if source is None:
                out[:, target] = coupling.reference + coupling.polycoef[0]
            else:
                out[:, target] = coupling.value(out[:, source])
        return out.reshape(*batch, len(self.file_joints))

    def derivatives(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """``∂x/∂θ``, shape ``(..., M, N)``: 1 for an independent joint, the chain rule else."""
        batch = theta.shape[:-1]
        values = self.values(theta).reshape(-1, len(self.file_joints))
        out = np.zeros((values.shape[0], len(self.file_joints), self.num_coordinates))
        out[:, self._columns, np.arange(self.num_coordinates)] = 1.0
        for step in self._order:
            if isinstance(step, LoopClosure):
                rows = [self._index[n] for n in step.joints]
                slopes = step.slopes(values, self._index)  # (B, D, L)
                change = slopes @ out[:, rows, :]
                out[:, [self._index[n] for n in step.dependent], :] = change
                continue
            target, source, coupling = step
            if source is not None:
                slope = coupling.derivative(values[:, source])
                out[:, target, :] = slope[:, None] * out[:, source, :]
        return out.reshape(*batch, len(self.file_joints), self.num_coordinates)


def _evaluation_order(
    known: set[str],
    by_joint: dict[str, Coupling],
    loops: tuple[LoopClosure, ...],
    index: dict[str, int],
) -> list:
    """Couplings and loops in an order where each one's inputs come before it.

    A coupling is ready once its source is known, a loop once every joint of it that it does
    not solve for is; a cycle among them is refused.
    """
    _dependency_order(by_joint)  # refuses a cycle of couplings with its path
    pending: list = [*by_joint.values(), *loops]
    order: list = []
    while pending:
        ready = [
            item
            for item in pending
            if (
                isinstance(item, LoopClosure)
                and all(n in known for n in item.joints if n not in item.dependent)
            )
            or (isinstance(item, Coupling) and (item.source is None or item.source in known))
        ]
        if not ready:
            names = ", ".join(
                item.name if isinstance(item, LoopClosure) else item.joint for item in pending
            )
            raise InputError(f"couplings and loops depend on each other in a cycle: {names}")
        for item in ready:
            pending.remove(item)
            if isinstance(item, LoopClosure):
                order.append(item)
                known.update(item.dependent)
            else:
                order.append(
                    (index[item.joint], None if item.source is None else index[item.source], item)
                )
                known.add(item.joint)
    return order


def _dependency_order(by_joint: dict[str, Coupling]) -> list[Coupling]:
    """The couplings ordered so that each comes after the coupling of its source."""
    ordered: list[Coupling] = []
    state: dict[str, str] = {}

    def visit(name: str, path: tuple[str, ...]) -> None:
        if state.get(name) == "done":
            return
        if state.get(name) == "visiting":
            raise InputError(f"couplings form a cycle: {' -> '.join((*path, name))}")
        state[name] = "visiting"
        source = by_joint[name].source
        if source in by_joint:
            visit(source, (*path, name))
        state[name] = "done"
        ordered.append(by_joint[name])

    for name in by_joint:
        visit(name, ())
    return ordered
