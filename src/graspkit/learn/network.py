r"""The permutation- and rigid-motion-invariant network over contacts (docs/conventions.md §16).

Contact rows ``x_i = (p̂_i, n_i, s_i)`` (:mod:`graspkit.learn.features`) enter only through
rotation-invariant numbers: inner products of the vectors ``{p̂_i, n_i}`` and the distances and
angles they determine. Every pair of contacts ``i ≠ j`` gives contact ``i`` the invariants

.. math:: e_{ij} = \big(\hat p_i \cdot \hat p_j,\ \hat p_i \cdot n_j,\ n_i \cdot \hat p_j,
          \ n_i \cdot n_j,\ r_{ij}^2,\ r_{ij},\ n_i \cdot u_{ij},\ -n_j \cdot u_{ij}\big),
          \qquad r_{ij} = \|\hat p_j - \hat p_i\|,\ u_{ij} = (\hat p_j - \hat p_i) / r_{ij}

(the cosines between each inward normal and the line to the other contact are what a friction
cone tests), and every triple ``T = {a, b, c}`` gives each of its contacts

.. math:: t_{T,i} = \big(|n_i \cdot \nu_T|,\ (n_i \cdot \nu_T)\, g_T,\ |g_T|\big), \qquad
          \nu_T = \frac{w_T}{\sqrt{\|w_T\|^2 + \tau^2}},
          \ w_T = (\hat p_b - \hat p_a) \times (\hat p_c - \hat p_a),
          \ g_T = -\hat p_a \cdot \nu_T

the cosine of its normal with the normal ``ν_T`` of the triple's plane and the offset ``g_T``
of the grasp's centre from that plane (the product is positive where the normal points to the
centre's side). Three contact forces in equilibrium lie in their plane, so how far each normal
leans out of it decides much of force closure and ε; pair invariants alone do not give it
(it needs the angle between ``u_ij`` and ``u_il``). Each number is unchanged when ``ν_T``
changes sign (relabelling the triple, or a reflection). ``ν_T`` is the unit normal wherever the
triangle is not tiny against :data:`PLANE_SOFTENING` ``= τ``, and shrinks to 0 as it
degenerates: the plane of three nearly collinear contacts is undefined, and a hard
normalisation would turn their rounding, which depends on the labels, into a random direction.

The pair layer ``ψ_ij = ReLU(W e_ij + W_r s_i + W_s s_j + b)`` is averaged over ``j ≠ i`` into
the message ``m_i``, the ``t_{T,i}`` over the triples holding ``i`` into ``t_i``; one contact
layer maps ``(p̂_i·p̂_i, p̂_i·n_i, t_i, m_i, s_i)`` to ``h_i``, and the mean and the maximum of
``h_i`` over the contacts feed a two-layer head:

.. math:: y = \rho\Big(\operatorname{mean}_i h_i,\ \max_i h_i\Big), \quad
          h_i = \operatorname{ReLU}\Big(W_h\big(\hat p_i \cdot \hat p_i,\ \hat p_i \cdot n_i,
          \ t_i,\ \tfrac{1}{k-1} \textstyle\sum_{j \ne i} \psi_{ij},\ s_i\big) + b_h\Big)

(``k`` the grasp's real contacts where a mask marks padding).

Relabelling the contacts permutes the pairs, the triples and the ``h_i`` (sums and maxima do not
change; the numbers are rounded differently, which float32 keeps small); a rotation or
reflection ``R`` about the centre keeps every number above (a translation moves the centre with
it). All are functions of the Gram matrix of ``{p̂_i, n_i}`` (a product of two triple products
is a determinant of inner products), which determines the contacts up to such a motion, so no
information that ε or closure depends on is lost: both are invariant under it (the wrench space
moves by the isometry ``diag(R, det R · R)``). Outputs: the closure logit; a signed score ``z``
with ``ε = EPSILON_UNIT · max(z, 0)`` (a prediction also sets ε to 0 where the closure
probability is below :data:`graspkit.learn.model.CLOSURE_THRESHOLD`); and the logit of simulated
success (trained only where a dataset has it). The idea of pooled shared per-element networks is
Zaheer et al., "Deep Sets", NeurIPS 2017.

The computation runs on *columns*: tensors of shape ``(features, k, B)`` with the batch last and
contiguous, so every step runs over long rows of grasps. Each unordered pair's invariants are
computed once: those of ``(j, i)`` are a permutation of those of ``(i, j)`` (:data:`SWAP`), so
one product with the rows of ``W`` and ``W P`` interleaved gives both directions. Where the
scalars are the same in every grasp of the batch (the same models, none with torsional friction,
whose γ/λ differs from grasp to grasp), their terms are computed once, not per grasp. The
invariants are written in place, a few passes over the batch each, and where no contact is
padding the means' divisors ``k − 1`` and ``(k − 1)(k − 2)/2`` divide the contact layer's
weights rather than the sums (docs/conventions.md §16).
:meth:`GraspNet.forward` takes rows ``(B, k, WIDTH)`` and transposes; prediction builds
columns directly (:func:`graspkit.learn.features.contact_columns`).
"""

from __future__ import annotations

import functools
import itertools
import math

from graspkit import defaults
from graspkit.learn._torch import torch
from graspkit.learn.features import GEOMETRY, SCALARS
from graspkit.tolerances import LEARN_DISTANCE_FLOOR
from graspkit.validation import check_positive_int

nn = torch.nn

EPSILON_UNIT = 0.1
"""The network's ε output is in units of this (ε of random grasps lies mostly below 0.3)."""

PAIR_INVARIANTS = 8
"""Numbers of ``e_ij``."""

SWAP = (0, 2, 1, 3, 4, 5, 7, 6)
"""``e_ji`` is ``e_ij`` taken in this order."""

TRIPLE_INVARIANTS = 3
"""Numbers of ``t_{T,i}``."""

CONTACT_INVARIANTS = 2 + TRIPLE_INVARIANTS
"""A contact's own invariants before its message: ``p̂_i·p̂_i``, ``p̂_i·n_i`` and ``t_i``."""

OUTPUTS = ("closure_logit", "epsilon_score", "success_logit")
"""The head's outputs, in order."""

PLANE_SOFTENING = 1e-3
"""``τ`` of the triple normal ``ν_T = w_T / sqrt(‖w_T‖² + τ²)``, in the scaled units of
``p̂`` (``‖w_T‖`` is twice the triangle's area): below about this the triangle counts as
degenerate and its invariants fade to 0. Float32 rounding of ``w_T`` then moves ``ν_T`` by at
most about 1e-7 / τ."""


@functools.lru_cache(maxsize=32)
def subsets(k: int, size: int) -> torch.Tensor:
    """The ``size``-element subsets of ``k`` contacts, shape ``(size, C(k, size))`` (long).

    Parameters
    ----------
    k : int
        Contacts.
    size : int
        Contacts per subset (2: pairs, 3: triples).

    Returns
    -------
    Tensor of int64
        Column ``q`` holds the indices of subset ``q``, increasing, in lexicographic order.
        Never an inference tensor: the cache outlives the ``torch.inference_mode`` of the
        prediction that may fill it, and training indexes with it under autograd.

    """
    chosen = list(itertools.combinations(range(k), size))
    with torch.inference_mode(False):
        return torch.tensor(chosen, dtype=torch.long).reshape(len(chosen), size).T.contiguous()


def _linear(
    weight: torch.Tensor, x: torch.Tensor, bias: torch.Tensor | None = None
) -> torch.Tensor:
    """``W x`` (``+ b`` with a bias) over the leading (feature) axis of a column tensor."""
    flat = x.reshape(x.shape[0], math.prod(x.shape[1:]))
    y = torch.mm(weight, flat) if bias is None else torch.addmm(bias[:, None], weight, flat)
    return y.reshape(weight.shape[0], *x.shape[1:])


def _dot(a: torch.Tensor, b: torch.Tensor, out: torch.Tensor) -> torch.Tensor:
    """``out = Σ_x a[x] b[x]`` over the leading axis (the 3 coordinates; the rest broadcasts)."""
    torch.mul(a[0], b[0], out=out)
    out.addcmul_(a[1], b[1])
    return out.addcmul_(a[2], b[2])


def _all_real(weight: torch.Tensor, chosen: torch.Tensor) -> torch.Tensor:
    """1 where every contact of a subset (a column of ``chosen``) is real, else 0: ``(C, B)``."""
    return weight.index_select(0, chosen.reshape(-1)).view(*chosen.shape, weight.shape[1]).prod(0)


def _mean_divisors(
    real: torch.Tensor | float,
) -> tuple[torch.Tensor | float, torch.Tensor | float]:
    """The pairs and the triples holding a contact, of ``real`` contacts (at least 1 each).

    ``k − 1`` and ``(k − 1)(k − 2) / 2``: the divisors of the means ``m_i`` and ``t_i``.
    """
    others = real - 1.0
    triples = others * (others - 1.0) / 2.0
    if isinstance(real, torch.Tensor):
        return others.clamp(min=1.0), triples.clamp(min=1.0)
    return max(others, 1.0), max(triples, 1.0)


def pair_invariants(geometry: torch.Tensor, pairs: torch.Tensor) -> torch.Tensor:
    """``e_ij`` of the pairs ``(i, j)`` = the columns of ``pairs``.

    Parameters
    ----------
    geometry : Tensor, shape (GEOMETRY, k, B)
        Scaled positions and normals (rows 0–2 and 3–5).
    pairs : Tensor of int64, shape (2, q)
        Row 0 the contacts ``i``, row 1 the ``j``.

    Returns
    -------
    Tensor, shape (PAIR_INVARIANTS, q, B)

    """
    q, count = pairs.shape[1], geometry.shape[2]
    # sides[v, x, s]: coordinate x of the position (v = 0) or normal (v = 1) of contact i (s = 0)
    # or j (s = 1); every number below is written in place into e, a few passes over the batch
    sides = geometry.index_select(1, pairs.reshape(-1)).reshape(2, 3, 2, q, count)
    e = geometry.new_empty(PAIR_INVARIANTS, q, count)
    ends = sides.transpose(0, 1)  # (x, v, s, q, B)
    _dot(ends[:, :, None, 0], ends[:, None, :, 1], e[:4].view(2, 2, q, count))
    difference = sides[0, :, 1] - sides[0, :, 0]  # p_j − p_i: ‖p_i‖² + ‖p_j‖² − 2 p_i·p_j cancels
    _dot(difference, difference, e[4])
    distance = torch.sqrt(e[4], out=e[5])
    cosines = _dot(sides[1], difference[:, None], e[6:])  # n_i·(p_j − p_i), n_j·(p_j − p_i)
    cosines.div_(distance.clamp(min=LEARN_DISTANCE_FLOOR))
    e[7].neg_()
    return e


def triple_invariants(geometry: torch.Tensor, triples: torch.Tensor) -> torch.Tensor:
    """``t_{T,i}`` of each triple ``T`` (a column of ``triples``) and each of its contacts.

    Parameters
    ----------
    geometry : Tensor, shape (GEOMETRY, k, B)
        Scaled positions and normals (rows 0–2 and 3–5).
    triples : Tensor of int64, shape (3, t)
        The contacts ``a, b, c`` of each triple.

    Returns
    -------
    Tensor, shape (TRIPLE_INVARIANTS, 3, t, B)
        ``[:, r, T]`` belongs to contact ``triples[r, T]``.

    """
    shape = triples.shape[1], geometry.shape[2]
    members = geometry.index_select(1, triples.reshape(-1))
    members = members.reshape(2, 3, 3, *shape)  # [position/normal, x, member, T, B]
    a = members[0, :, 0]
    edges = members[0, :, 1:] - a[:, None]  # b − a and c − a, (x, 2, t, B)
    cyclic = torch.cat([edges, edges[:2]])  # rows x = 0..4 hold coordinate x mod 3
    # (u × v)_x = u_{x+1} v_{x+2} − u_{x+2} v_{x+1}, every x at once
    normal = cyclic[1:4, 0] * cyclic[2:5, 1]
    normal.addcmul_(cyclic[2:5, 0], cyclic[1:4, 1], value=-1.0)
    normal.mul_(_dot(normal, normal, normal.new_empty(shape)).add_(PLANE_SOFTENING**2).rsqrt_())
    t = geometry.new_empty(TRIPLE_INVARIANTS, 3, *shape)
    offset = _dot(a, normal, t[2, 0]).neg_()  # the centre (the origin) relative to the plane
    cosine = _dot(members[1], normal[:, None], t[0])  # (3 members, t, B)
    torch.mul(cosine, offset, out=t[1])
    cosine.abs_()
    offset.abs_()
    t[2, 1:] = offset
    return t


class GraspNet(nn.Module):
    """Closure logit, signed ε score and success logit of batches of contact rows.

    Parameters
    ----------
    width : int
        Hidden width of the contact layer and the head.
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
        self.pair = nn.Linear(PAIR_INVARIANTS, self.pair_width)
        # rows [:pair] act on the receiving contact's scalars s_i, rows [pair:] on s_j
        self.pair_scalars = nn.Linear(len(SCALARS), 2 * self.pair_width, bias=False)
        self.contact = nn.Linear(CONTACT_INVARIANTS + self.pair_width, width)
        self.contact_scalars = nn.Linear(len(SCALARS), width, bias=False)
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
        outputs = self.forward_columns(
            columns[:GEOMETRY], columns[GEOMETRY:], None if mask is None else mask.T
        )
        return outputs.T

    def forward_columns(
        self, geometry: torch.Tensor, scalars: torch.Tensor, mask: torch.Tensor | None = None
    ) -> torch.Tensor:
        """The outputs of grasps given as columns (the module docstring's layout).

        Parameters
        ----------
        geometry : Tensor, shape (GEOMETRY, k, B)
            ``geometry[:, i, b]`` holds ``p̂`` and ``n`` of contact ``i`` of grasp ``b``.
        scalars : Tensor, shape (len(SCALARS), k, B) or (len(SCALARS), k, 1)
            The contacts' scalar columns; one column stands for every grasp
            (:func:`graspkit.learn.features.contact_columns`).
        mask : Tensor of bool, shape (k, B), optional
            Which contacts are real; None: all are.

        Returns
        -------
        Tensor, shape (3, B)
            The outputs :data:`OUTPUTS`, one column per grasp.

        """
        k, count = geometry.shape[1], geometry.shape[2]
        weight = None if mask is None else mask.to(geometry.dtype)  # (k, B)
        real = float(k) if weight is None else weight.sum(0)  # contacts per grasp
        inputs = geometry.new_empty(CONTACT_INVARIANTS + self.pair_width, k, count)
        vectors = geometry.reshape(2, 3, k, count).transpose(0, 1)  # (x, position/normal, k, B)
        _dot(vectors[:, 0], vectors, inputs[:2])  # p̂_i·p̂_i and p̂_i·n_i
        sums = inputs[2:].zero_()
        self._triples(geometry, weight, sums[:TRIPLE_INVARIANTS])
        self._messages(geometry, scalars, weight, sums[TRIPLE_INVARIANTS:])
        pair_share, triple_share = _mean_divisors(real)
        contact = self.contact.weight
        if weight is None:  # the same counts everywhere: divide the weights, not the sums
            divisors = (
                [1.0] * (CONTACT_INVARIANTS - TRIPLE_INVARIANTS)
                + [triple_share] * TRIPLE_INVARIANTS
                + [pair_share] * self.pair_width
            )
            contact = contact / torch.tensor(divisors, dtype=contact.dtype, device=contact.device)
        else:
            sums[:TRIPLE_INVARIANTS].div_(triple_share)
            sums[TRIPLE_INVARIANTS:].div_(pair_share)
        h = _linear(contact, inputs)
        h += _linear(self.contact_scalars.weight, scalars, self.contact.bias)
        h.relu_()  # (width, k, B)
        if weight is None:
            mean, peak = h.mean(1), h.amax(1)
        else:
            mean = (h * weight).sum(1) / real.clamp(min=1.0)
            peak = h.masked_fill(~mask, -torch.inf).amax(1)
        hidden = _linear(self.hidden.weight, torch.cat([mean, peak]), self.hidden.bias).relu_()
        return _linear(self.out.weight, hidden, self.out.bias)

    def _messages(
        self,
        geometry: torch.Tensor,
        scalars: torch.Tensor,
        weight: torch.Tensor | None,
        message: torch.Tensor,
    ) -> None:
        """Add the sums ``Σ_j ψ_ij`` over the other (real) contacts ``j`` to ``message``."""
        k, count, width = geometry.shape[1], geometry.shape[2], self.pair_width
        if k < 2:
            return
        pairs = subsets(k, 2).to(geometry.device)
        q, ends = pairs.shape[1], pairs.reshape(-1)
        e = pair_invariants(geometry, pairs)  # (8, q, B)
        w = self.pair.weight
        swap = torch.tensor(SWAP, device=w.device)
        # row 2r + d: unit r of ψ toward contact i (d = 0) or toward j (d = 1, ψ_ji)
        both = torch.stack([w, w.index_select(1, swap)], 1).reshape(2 * width, PAIR_INVARIANTS)
        a = _linear(both, e).view(width, 2, q, count)
        # the scalar terms W_r s_i + W_s s_j: per contact once, then gathered to the pairs
        own = _linear(self.pair_scalars.weight, scalars).view(2, width, k, -1)  # W_r s, W_s s
        own = own.index_select(2, ends).view(2, width, 2, q, -1)  # [role, unit, end, pair]
        a += own[0] + own[1].flip(1) + self.pair.bias[:, None, None, None]
        a.relu_()
        if weight is not None:
            a = a * _all_real(weight, pairs)
        message.index_add_(1, ends, a.view(width, 2 * q, count))

    @staticmethod
    def _triples(
        geometry: torch.Tensor, weight: torch.Tensor | None, features: torch.Tensor
    ) -> None:
        """Add the sums ``Σ_T t_{T,i}`` over the (real) triples holding ``i`` to ``features``."""
        k = geometry.shape[1]
        if k < 3:
            return
        triples = subsets(k, 3).to(geometry.device)
        members = triples.reshape(-1)
        t = triple_invariants(geometry, triples)  # (3, 3, t, B)
        if weight is not None:
            t = t * _all_real(weight, triples)
        features.index_add_(1, members, t.reshape(TRIPLE_INVARIANTS, members.shape[0], -1))
