r"""The permutation- and rigid-motion-invariant network over contacts (docs/conventions.md §16).

Contact rows ``x_i = (p̂_i, n_i, s_i)`` (:mod:`graspkit.learn.features`) enter only through
rotation-invariant numbers: the inner products of the vectors ``{p̂_i, n_i}`` (their Gram
matrix) and the distances and angles they determine. Every ordered pair of contacts gets

.. math:: e_{ij} = \big(\hat p_i \cdot \hat p_j,\ \hat p_i \cdot n_j,\ n_i \cdot \hat p_j,
          \ n_i \cdot n_j,\ r_{ij}^2,\ r_{ij},\ n_i \cdot u_{ij},\ -n_j \cdot u_{ij},
          \ s_i,\ s_j\big), \qquad r_{ij} = \|\hat p_j - \hat p_i\|,
          \ u_{ij} = (\hat p_j - \hat p_i) / r_{ij}

(``u_ii = 0``): the cosines between each inward normal and the line to the other contact are
what a friction cone tests, and a small ReLU network does not easily divide by ``r``, so they
are given. A pair layer ``ψ(e) = ReLU(W e + b)`` maps every pair, a masked mean over ``j``
gives each contact its message ``m_i``; the contact network ``φ`` (two ReLU layers) maps
``(p̂_i·p̂_i, p̂_i·n_i, s_i, m_i)`` to ``h_i``; the mean and the maximum of ``h_i`` over the
contacts feed the head ``ρ``:

.. math:: y = \rho\Big(\operatorname{mean}_i h_i,\ \max_i h_i\Big), \quad
          h_i = \varphi\Big(\hat p_i \cdot \hat p_i,\ \hat p_i \cdot n_i,\ s_i,
          \ \tfrac1k \textstyle\sum_j \psi(e_{ij})\Big)

Relabelling the contacts permutes the ``e_ij`` and the ``h_i`` (sums and maxima do not change,
up to the rounding of float sums); a rotation or reflection ``R`` of the grasp about its centre
keeps every inner product (a translation moves the centre with it). The Gram matrix determines
the contacts up to such a motion, so no information that ε or closure depends on is lost:
both are invariant under it (the wrench space moves by the isometry ``diag(R, det R · R)``).
Outputs: the closure logit; a signed score ``z`` with ``ε = EPSILON_UNIT · max(z, 0)`` (never
negative, and exactly 0, like exact ε, where ``z ≤ 0``; a prediction also sets it to 0 where
the closure probability is below :data:`graspkit.learn.model.CLOSURE_THRESHOLD`); and the logit
of simulated success (trained only where a dataset has it). The idea of pooled shared
per-element networks is Zaheer et al., "Deep Sets", NeurIPS 2017.

The computation runs on *columns*: tensors of shape ``(features, k, B)`` with the batch last
and contiguous, so every elementwise step and every product runs over long rows of grasps
(with the batch first, the inner dimensions of 3 and the tiny per-grasp matrices cost several
times more on a CPU). :meth:`GraspNet.forward` takes rows ``(B, k, WIDTH)`` and transposes;
prediction builds columns directly (:func:`graspkit.learn.features.contact_columns`).
"""

from __future__ import annotations

import math

from graspkit import defaults
from graspkit.learn._torch import torch
from graspkit.learn.features import GEOMETRY, SCALARS
from graspkit.validation import check_positive_int

nn = torch.nn

EPSILON_UNIT = 0.1
"""The network's ε output is in units of this (ε of random grasps lies mostly below 0.3)."""

PAIR_INVARIANTS = 8
"""Rotation-invariant numbers of ``e_ij`` before ``s_i`` and ``s_j``."""

CONTACT_INPUTS = 2 + len(SCALARS)
"""Columns of a contact's own invariants (before its message)."""

OUTPUTS = ("closure_logit", "epsilon_score", "success_logit")
"""The head's outputs, in order."""

_TINY = 1e-6
"""The distance is clamped at this (scaled) before dividing by it: ``u_ii = 0`` because its
numerator is exactly 0, and nearly coincident contacts get a bounded, meaningless direction."""


def _affine(layer: nn.Linear, x: torch.Tensor) -> torch.Tensor:
    """``W x + b`` over the leading (feature) axis of a column tensor ``(in, ...)``."""
    y = torch.addmm(
        layer.bias[:, None], layer.weight, x.reshape(x.shape[0], math.prod(x.shape[1:]))
    )
    return y.reshape(layer.out_features, *x.shape[1:])


def _pair_invariants(p: torch.Tensor, n: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """``(e_ij without s, p̂_i·p̂_i, p̂_i·n_i)`` of columns ``p, n`` of shape ``(3, k, B)``."""
    pp = (p[:, :, None] * p[:, None]).sum(0)  # (k, k, B): p_i · p_j
    pn = (p[:, :, None] * n[:, None]).sum(0)  # p_i · n_j
    nn_ = (n[:, :, None] * n[:, None]).sum(0)
    own = torch.diagonal(pp, dim1=0, dim2=1).T  # (k, B): p_i · p_i
    facing = torch.diagonal(pn, dim1=0, dim2=1).T  # p_i · n_i
    # from the differences, not ‖p_i‖² + ‖p_j‖² − 2 p_i·p_j, which cancels in float32
    difference = p[:, None] - p[:, :, None]  # (3, k, k, B): p_j − p_i
    squared = (difference * difference).sum(0)
    distance = squared.sqrt()
    inverse = 1.0 / distance.clamp(min=_TINY)
    leaving = (n[:, :, None] * difference).sum(0) * inverse  # n_i · (p_j − p_i) / r
    arriving = -(n[:, None] * difference).sum(0) * inverse  # −n_j · (p_j − p_i) / r
    pairs = torch.stack([pp, pn, pn.transpose(0, 1), nn_, squared, distance, leaving, arriving])
    return pairs, own, facing


class GraspNet(nn.Module):
    """Closure logit, signed ε score and success logit of batches of contact rows.

    Parameters
    ----------
    width : int
        Hidden width of ``φ`` and ``ρ``.
    pair : int
        Width of the pair layer ``ψ``.

    Raises
    ------
    InputError
        Naming ``width`` or ``pair`` when it is not a positive integer.

    """

    def __init__(self, width: int, pair: int = defaults.LEARN_PAIR) -> None:
        super().__init__()
        self.width = check_positive_int(width, "width")
        self.pair_width = check_positive_int(pair, "pair")
        self.pair = nn.Linear(PAIR_INVARIANTS + 2 * len(SCALARS), self.pair_width)
        self.contact = nn.ModuleList(
            [nn.Linear(CONTACT_INPUTS + self.pair_width, width), nn.Linear(width, width)]
        )
        self.hidden = nn.Linear(2 * width, width)
        self.out = nn.Linear(width, len(OUTPUTS))

    def forward(self, rows: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        """The outputs :data:`OUTPUTS` of each grasp.

        Parameters
        ----------
        rows : Tensor, shape (B, k, WIDTH)
            Contact rows (:func:`graspkit.learn.features.contact_rows`), padded.
        mask : Tensor of bool, shape (B, k), optional
            Which rows are contacts (the rest is padding, ignored); None: all are.

        Returns
        -------
        Tensor, shape (B, 3)
            Closure logit, the signed ε score ``z`` (ε = ``EPSILON_UNIT · max(z, 0)``) and
            success logit.

        """
        columns = rows.permute(2, 1, 0).contiguous()
        return self.forward_columns(columns, None if mask is None else mask.T).T

    def forward_columns(
        self, columns: torch.Tensor, mask: torch.Tensor | None = None
    ) -> torch.Tensor:
        """The outputs of grasps given as columns (the module docstring's layout).

        Parameters
        ----------
        columns : Tensor, shape (WIDTH, k, B)
            ``columns[:, i, b]`` is contact ``i`` of grasp ``b``; contiguous.
        mask : Tensor of bool, shape (k, B), optional
            Which contacts are real; None: all are.

        Returns
        -------
        Tensor, shape (3, B)
            The outputs :data:`OUTPUTS`, one column per grasp.

        """
        k, count = columns.shape[1], columns.shape[2]
        p, n, s = columns[:3], columns[3:GEOMETRY], columns[GEOMETRY:]
        pairs, own, facing = _pair_invariants(p, n)
        shape = (s.shape[0], k, k, count)
        e = torch.cat([pairs, s[:, :, None].expand(shape), s[:, None].expand(shape)])
        a = _affine(self.pair, e).relu_()  # (P, k, k, B)
        if mask is None:
            message = a.mean(2)
        else:
            weight = mask.to(columns.dtype)  # (k, B)
            count_j = weight.sum(0).clamp(min=1.0)
            message = (a * weight).sum(2) / count_j
        h = torch.cat([own[None], facing[None], s, message])
        for layer in self.contact:
            h = _affine(layer, h).relu_()  # (width, k, B)
        if mask is None:
            mean, peak = h.mean(1), h.amax(1)
        else:
            mean = (h * weight).sum(1) / count_j
            peak = h.masked_fill(~mask, -torch.inf).amax(1)
        return _affine(self.out, _affine(self.hidden, torch.cat([mean, peak])).relu_())
