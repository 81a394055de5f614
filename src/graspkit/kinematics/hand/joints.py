r"""A hand's joint coordinates: the independent joints, and the joints coupled to them.

A model file's joints below the palm (its *file joints*) are either independent — they are the
hand's coordinates θ — or coupled: a MuJoCo joint equality (also what MuJoCo makes of a URDF
``<mimic>``) makes joint ``a`` a polynomial of joint ``b``,

.. math:: a - a_0 = \sum_{k=0}^{4} c_k\, (b - b_0)^k,

with ``a_0, b_0`` the joints' reference values (``qpos0``); without ``b``, ``a = a_0 + c_0`` is
fixed. Couplings may chain (``b`` coupled in turn). The file joints' values and their derivatives
``∂x/∂θ`` follow by evaluating the couplings in dependency order (the chain rule), so every
Jacobian in independent coordinates is ``J_file · ∂x/∂θ`` (docs/conventions.md §11).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.validation import check_finite_array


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

    def __init__(self, file_joints: Sequence[str], couplings: Sequence[Coupling] = ()) -> None:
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
        self.independent = tuple(n for n in self.file_joints if n not in by_joint)
        self._columns = np.array([index[n] for n in self.independent], dtype=int)
        self._order = [
            (index[c.joint], None if c.source is None else index[c.source], c)
            for c in _dependency_order(by_joint)
        ]

    @property
    def num_coordinates(self) -> int:
        """The number N of independent coordinates."""
        return len(self.independent)

    def values(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """File joint values ``(..., M)`` for independent coordinates ``theta (..., N)``."""
        out = np.zeros((*theta.shape[:-1], len(self.file_joints)))
        out[..., self._columns] = theta
        for target, source, coupling in self._order:
            if source is None:
                out[..., target] = coupling.reference + coupling.polycoef[0]
            else:
                out[..., target] = coupling.value(out[..., source])
        return out

    def derivatives(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """``∂x/∂θ``, shape ``(..., M, N)``: 1 for an independent joint, the chain rule else."""
        values = self.values(theta)
        out = np.zeros((*theta.shape[:-1], len(self.file_joints), self.num_coordinates))
        out[..., self._columns, np.arange(self.num_coordinates)] = 1.0
        for target, source, coupling in self._order:
            if source is not None:
                slope = coupling.derivative(values[..., source])
                out[..., target, :] = slope[..., None] * out[..., source, :]
        return out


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
