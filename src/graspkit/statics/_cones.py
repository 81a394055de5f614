"""Cone constraints of the contact models as conic rows, and slice support functions.

The model-independent pieces of :mod:`graspkit.statics.contact` (docs/conventions.md §4, §8):
:class:`ConeRows` writes a cone shrunk by a margin as zero, non-negative and second-order-cone
rows; :func:`soft_rows` gives the soft-finger rows; :func:`slice_support` evaluates
``max yᵀx`` over a cone's slice at unit normal force.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class ConeRows:
    """A contact cone shrunk by a margin ``d``, written as conic constraints on ``x_i``.

    The shrunk cone is the set of ``x`` with ``x[zero] = 0``,
    ``nonneg @ x − nonneg_margin · d ≥ 0`` and, for each ``(M, m)`` in ``socs``,
    ``M @ x − m · d ∈ SOC`` (the second-order cone ``{(t, u) : ‖u‖ ≤ t}``). At ``d = 0`` it is
    ``FC_i``; ``d > 0`` keeps ``x`` away from the boundary of the cone's relative interior.
    """

    size: int
    zero: tuple[int, ...] = ()
    nonneg: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 0)))
    nonneg_margin: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    socs: tuple[tuple[NDArray[np.float64], NDArray[np.float64]], ...] = ()

    def margin(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Largest ``d`` for which ``x`` satisfies the shrunk constraints (docs/conventions.md §4).

        The forced-zero components are not part of this number; see :meth:`forced_residual`.

        Parameters
        ----------
        x : ndarray, shape (..., size)
            Force components.

        Returns
        -------
        ndarray, shape (...)
            Positive strictly inside the cone.

        """
        candidates = []
        if self.nonneg.size:
            candidates.append((x @ self.nonneg.T) / self.nonneg_margin)
        for matrix, margin in self.socs:
            image = x @ matrix.T
            slack = image[..., 0] - np.linalg.norm(image[..., 1:], axis=-1)
            candidates.append((slack / margin[0])[..., None])
        return np.min(np.concatenate(candidates, axis=-1), axis=-1)

    def forced_residual(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Largest absolute value among the components the cone forces to zero.

        Parameters
        ----------
        x : ndarray, shape (..., size)
            Force components.

        Returns
        -------
        ndarray, shape (...)
            0 where no component is forced to zero.

        """
        if not self.zero:
            return np.zeros(x.shape[:-1])
        return np.max(np.abs(x[..., list(self.zero)]), axis=-1)


def rows_from_pairs(size: int, pairs: list[tuple[list[float], float]]) -> tuple[NDArray, NDArray]:
    """Stack ``(coefficients, margin)`` pairs into the ``nonneg`` matrix and margin vector."""
    if not pairs:
        return np.zeros((0, size)), np.zeros(0)
    return np.array([c for c, _ in pairs], dtype=float), np.array([m for _, m in pairs])


def soft_rows(mu: float, gamma: float, elliptic: bool) -> ConeRows:
    """Cone rows of the soft-finger models on ``x = (x₁, x₂, x₃, x₄)``."""
    if elliptic and mu > 0.0 and gamma > 0.0:
        # ‖(γx₁, γx₂, μx₄)‖ ≤ μγ (x₃ − d), the ellipsoid scaled to avoid dividing by μ or γ.
        soc = np.array(
            [[0.0, 0.0, mu * gamma, 0.0], [gamma, 0, 0, 0], [0, gamma, 0, 0], [0, 0, 0, mu]]
        )
        return ConeRows(4, socs=((soc, np.array([mu * gamma, 0.0, 0.0, 0.0])),))
    # Elliptic with μ = 0 or γ = 0 is the same set as the MLS soft finger.
    zero: list[int] = []
    socs = ()
    pairs: list[tuple[list[float], float]] = []
    if mu > 0.0:
        soc = np.array([[0.0, 0.0, mu, 0.0], [1.0, 0, 0, 0], [0, 1.0, 0, 0]])
        socs = ((soc, np.array([1.0, 0.0, 0.0])),)
    else:
        zero += [0, 1]
    if gamma > 0.0:
        pairs += [([0.0, 0.0, gamma, -1.0], 1.0), ([0.0, 0.0, gamma, 1.0], 1.0)]
    else:
        zero.append(3)
    if mu == 0.0 and gamma == 0.0:
        pairs.append(([0.0, 0.0, 1.0, 0.0], 1.0))
    matrix, margin = rows_from_pairs(4, pairs)
    return ConeRows(4, zero=tuple(zero), nonneg=matrix, nonneg_margin=margin, socs=socs)


def slice_support(
    center: NDArray[np.float64], terms: tuple, y: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""Support function of a slice ``{c + Σ_b A_bᵀ u_b : ‖u_b‖ ≤ 1}``, with a maximiser.

    ``h(y) = yᵀc + Σ_b ‖A_b y‖`` and ``x = c + Σ_b A_bᵀ A_b y / ‖A_b y‖`` (docs/conventions.md
    §8); a term with ``A_b y = 0`` adds nothing to ``x``. Used by
    :meth:`graspkit.statics.contact.ContactModel.support`.

    Parameters
    ----------
    center : ndarray, shape (m,)
        The slice's centre ``c``.
    terms : tuple of ndarray, each shape (r_b, m)
        The matrices ``A_b``.
    y : ndarray, shape (..., m)
        Covectors.

    Returns
    -------
    value : ndarray, shape (...)
    force : ndarray, shape (..., m)

    """
    y = np.asarray(y, dtype=float)
    value = y @ center
    force = np.broadcast_to(center, y.shape).copy()
    for term in terms:
        image = y @ term.T
        # ‖A_b y‖ of the image scaled to a largest entry of 1: squaring a tiny entry
        # (1e-161) would underflow and spoil the unit direction.
        largest = np.max(np.abs(image), axis=-1, keepdims=True)
        scaled = np.divide(image, largest, out=np.zeros_like(image), where=largest > 0.0)
        norm = np.linalg.norm(scaled, axis=-1, keepdims=True)
        value = value + (largest * norm)[..., 0]
        direction = np.divide(scaled, norm, out=np.zeros_like(scaled), where=norm > 0.0)
        force += direction @ term
    return value, force
