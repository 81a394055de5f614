r"""The permutation- and rigid-motion-invariant network over contacts (docs/conventions.md §16).

Contact rows ``x_i = (p̂_i, n_i, s_i)`` (:mod:`graspkit.learn.features`) enter only through
their inner products, the Gram matrix of the vectors ``{p̂_i, n_i}``:

.. math:: e_{ij} = \big(\hat p_i \cdot \hat p_j,\ \hat p_i \cdot n_j,\ n_i \cdot \hat p_j,
          \ n_i \cdot n_j,\ \|\hat p_i - \hat p_j\|^2,\ s_i,\ s_j\big)

A shared pair layer ``ψ(e) = SiLU(W e + b)`` maps every ordered pair, a masked mean over ``j``
gives each contact its message ``m_i``; a shared contact network ``φ`` maps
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
negative, and exactly 0, like exact ε, where ``z ≤ 0``: the grasps the network takes for
non-closure tie at 0 as they do in the labels); and the logit of simulated success (trained
only where a dataset has it). The idea of pooled shared
per-element networks is Zaheer et al., "Deep Sets", NeurIPS 2017.
"""

from __future__ import annotations

from graspkit.learn._torch import torch
from graspkit.learn.features import GEOMETRY, SCALARS

nn = torch.nn

EPSILON_UNIT = 0.1
"""The network's ε output is in units of this (ε of random grasps lies mostly below 0.3)."""

GRAM = 5
"""Inner-product columns of ``e_ij`` (the rest are ``s_i`` and ``s_j``)."""

CONTACT_INPUTS = 2 + len(SCALARS)
"""Columns of a contact's own invariants (before its message)."""

OUTPUTS = ("closure_logit", "epsilon_score", "success_logit")
"""The head's outputs, in order."""


def _mlp(inputs: int, width: int, outputs: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(inputs, width), nn.SiLU(), nn.Linear(width, outputs), nn.SiLU())


class GraspNet(nn.Module):
    """Closure logit, signed ε score and success logit of batches of contact rows.

    Parameters
    ----------
    width : int
        Hidden width of ``ψ``, ``φ`` and ``ρ``.

    """

    def __init__(self, width: int) -> None:
        super().__init__()
        self.width = width
        self.gram = nn.Linear(GRAM, width)
        self.first = nn.Linear(len(SCALARS), width, bias=False)
        self.second = nn.Linear(len(SCALARS), width, bias=False)
        self.contact = _mlp(CONTACT_INPUTS + width, width, width)
        self.head = nn.Sequential(
            nn.Linear(2 * width, width), nn.SiLU(), nn.Linear(width, len(OUTPUTS))
        )

    def forward(self, rows: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """The outputs :data:`OUTPUTS` of each grasp.

        Parameters
        ----------
        rows : Tensor, shape (B, k, WIDTH)
            Contact rows (:func:`graspkit.learn.features.contact_rows`), padded.
        mask : Tensor of bool, shape (B, k)
            Which rows are contacts (the rest is padding, ignored).

        Returns
        -------
        Tensor, shape (B, 3)
            Closure logit, the signed ε score ``z`` (ε = ``EPSILON_UNIT · max(z, 0)``) and
            success logit.

        """
        p, n, s = rows[..., :3], rows[..., 3:GEOMETRY], rows[..., GEOMETRY:]
        pp = p @ p.transpose(-1, -2)
        pn = p @ n.transpose(-1, -2)
        own = torch.diagonal(pp, dim1=-2, dim2=-1)
        squared = own[..., :, None] + own[..., None, :] - 2.0 * pp
        gram = torch.stack(
            [pp, pn, pn.transpose(-1, -2), n @ n.transpose(-1, -2), squared], dim=-1
        )
        # ψ(e_ij) = SiLU(W e_ij + b): the s_i and s_j parts of W e_ij computed once per contact.
        pair = nn.functional.silu(
            self.gram(gram) + self.first(s)[..., :, None, :] + self.second(s)[..., None, :, :]
        )
        weight = mask.to(rows.dtype)
        count = weight.sum(-1).clamp(min=1.0)
        message = (pair * weight[:, None, :, None]).sum(-2) / count[:, None, None]
        mine = torch.cat([own[..., None], torch.diagonal(pn, dim1=-2, dim2=-1)[..., None], s], -1)
        h = self.contact(torch.cat([mine, message], dim=-1))
        mean = (h * weight[..., None]).sum(-2) / count[:, None]
        peak = h.masked_fill(~mask[..., None], -torch.inf).amax(-2)
        return self.head(torch.cat([mean, peak], dim=-1))
