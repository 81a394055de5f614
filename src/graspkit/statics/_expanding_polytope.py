r"""The distance from the origin to the boundary of a wrench space, by an expanding polytope.

For a compact convex body ``W ⊂ ℝᵖ`` with the origin in its interior and support function
``h(u) = max_{w ∈ W} uᵀw``, the distance to the boundary is ``ε = min_{‖u‖=1} h(u)``. The
*expanding polytope* iteration (the EPA of GJK–EPA collision detection, used by Zheng and Chew
for the grasp wrench space) finds it without enumerating the boundary (docs/conventions.md §8):

1. start from a polytope ``P ⊂ W`` around the origin;
2. take the facet of ``P`` closest to the origin, at distance ``d`` with outward normal ``u``;
   query ``h(u)`` and a maximiser ``s``;
3. ``d ≤ ε ≤ h(u)``: ``P ⊂ W`` puts ``P``'s boundary no farther than ``W``'s, and
   ``ε ≤ h(u)`` for every unit ``u``. Stop when ``h(u) − d ≤ tol · max(1, d)``; otherwise add
   ``s`` to ``P`` (it lies beyond that facet) and repeat.

For a polytope ``W`` (linearised cones) each added point is a new vertex of ``W``, so the
iteration ends after finitely many steps with ``h(u) = d``: the facet found is a facet of
``W``. For round cones the bracket closes as ``P`` refines near the nearest boundary point; the
rest of ``P`` is never refined.

``P`` is a simplicial surface: per facet its p vertices, its outward unit normal ``n`` and
offset ``d`` (``nᵀx = d`` on it), and the p facets across its ridges (slot ``k`` across the
ridge that omits vertex ``k``). Adding ``s`` removes the facets it sees (``nᵀs − d > τ``,
found by a walk over neighbours from the closest one) and joins ``s`` to each ridge of the
horizon. The plane through a horizon ridge and ``s`` combines the planes of the two facets
meeting there (visible ``f``, hidden ``g``, excesses ``e = nᵀs − d``, with ``e_g`` capped at 0
for a hidden facet the point lies within the tolerance of)::

    n = −e_g n_f + e_f n_g,   d = −e_g d_f + e_f d_g       (then divided by ‖n‖)

so no linear system is solved. New facets find each other through the (p − 2)-faces they
share, by walking around their (p − 2)-dimensional cores through the visible facets.
A surface that stops being a closed manifold (numerically degenerate input) ends the
problem as FAILED, never with a guess; the caller retries from turned axes.

The support functions are those of :mod:`graspkit.statics.support`: per contact either the
primitive wrenches (linearised cones) or a point plus a sum of ellipsoids (exact cones,
:meth:`ContactModel.slice_terms`), combined as L1 (``max_i h_i``) or L∞ (``Σ_i max(0, h_i)``).
The loop is compiled by Numba and releases the GIL, so a batch runs in threads.
"""

from __future__ import annotations

import numpy as np
from numba import njit

CONVERGED, ITERATION_LIMIT, FAILED = 0, 1, 2
"""Outcomes of one bracket: closed to ``tol``, ran out of points, or lost its polytope."""

LINEAR, EXACT = 0, 1
"""Kinds of support function: primitive wrenches, or points plus sums of ellipsoids."""

MAX_POINTS = 20_000
"""Support points one problem may add at most (its memory grows with them)."""


@njit(cache=True, nogil=True)
def _support(kind, linf, points, columns, centers, blocks, owners, u, out, values, parts):
    """``h(u)``; writes a maximiser to ``out``. ``values (k,)``, ``parts (k, p)`` are scratch."""
    p = u.size
    count = columns.shape[0] if kind == LINEAR else centers.shape[0]
    for i in range(count):
        values[i] = -np.inf
    if kind == LINEAR:
        for i in range(count):
            best = -np.inf
            chosen = columns[i, 0]
            for c in range(columns.shape[1]):
                j = columns[i, c]
                value = 0.0
                for a in range(p):
                    value += points[a, j] * u[a]
                if value > best:
                    best = value
                    chosen = j
            values[i] = best
            for a in range(p):
                parts[i, a] = points[a, chosen]
    else:
        for i in range(count):
            value = 0.0
            for a in range(p):
                value += centers[i, a] * u[a]
                parts[i, a] = centers[i, a]
            values[i] = value
        rank = blocks.shape[2]
        image = np.empty(rank)
        for b in range(blocks.shape[0]):
            i = owners[b]
            length = 0.0
            for r in range(rank):
                total = 0.0
                for a in range(p):
                    total += blocks[b, a, r] * u[a]
                image[r] = total
                length += total * total
            length = np.sqrt(length)
            values[i] += length
            if length > 0.0:
                for a in range(p):
                    total = 0.0
                    for r in range(rank):
                        total += blocks[b, a, r] * image[r]
                    parts[i, a] += total / length
    if not linf:
        best = 0
        for i in range(1, count):
            if values[i] > values[best]:
                best = i
        for a in range(p):
            out[a] = parts[best, a]
        return values[best]
    total = 0.0
    for a in range(p):
        out[a] = 0.0
    for i in range(count):
        if values[i] > 0.0:
            total += values[i]
            for a in range(p):
                out[a] += parts[i, a]
    return total


@njit(cache=True, nogil=True)
def _grow(array, size):
    """``array`` with its first axis grown to ``size`` (new rows uninitialised)."""
    shape = (size,) + array.shape[1:]  # noqa: RUF005 (Numba types this form)
    grown = np.empty(shape, dtype=array.dtype)
    grown[: array.shape[0]] = array
    return grown


@njit(cache=True, nogil=True)
def _slot(row, value, p):
    """Index of ``value`` in ``row[:p]`` (−1 if absent)."""
    for k in range(p):
        if row[k] == value:
            return k
    return -1


@njit(cache=True, nogil=True)
def _join_new_facets(
    created, origins, apexes, made, facet_vertices, neighbours, made_at, seen, step, p, limit
):  # fmt: skip
    """Join the new facets that share a face, by walking around the faces' (p − 2)-cores.

    New facet ``N = R ∪ {s}`` came from visible facet ``f = origins[t]`` with apex slot
    ``j`` (``R = f`` less vertex ``j``). Across its slot ``k`` lies the face
    ``(R − v_k) ∪ {s}``; its partner is the new facet on the next horizon ridge around
    ``F = f − {v_j, v_k}``, reached by crossing the visible facets that contain ``F`` until a
    hidden one is met (``made_at[c, slot]`` names the new facet on ridge ``slot`` of ``c``).
    Returns False when the faces do not pair up: the horizon is not a closed manifold.
    """
    for t in range(made):
        new = created[t]
        f = origins[t]
        j = apexes[t]
        for k in range(p):
            if k == j or neighbours[new, k] != -1:
                continue
            current = f
            omit = facet_vertices[f, k]
            other = facet_vertices[f, j]
            partner = -1
            partner_slot = -1
            for _ in range(limit):
                slot = _slot(facet_vertices[current], omit, p)
                beyond = neighbours[current, slot]
                if seen[beyond] != step:
                    partner = made_at[current, slot]
                    partner_slot = _slot(facet_vertices[current], other, p)
                    break
                entry = _slot(neighbours[beyond], current, p)
                if entry < 0:
                    return False
                omit, other = other, facet_vertices[beyond, entry]
                current = beyond
            if partner < 0 or partner == new or partner_slot < 0:
                return False
            if neighbours[partner, partner_slot] != -1:
                return False
            neighbours[new, k] = partner
            neighbours[partner, partner_slot] = new
    for t in range(made):
        for k in range(p):
            if neighbours[created[t], k] == -1:
                return False
    return True


@njit(cache=True, nogil=True)
def _expand_one(
    kind, linf, points, columns, centers, blocks, owners,
    basis, positive, negative, tol, max_points, visibility, normal_out,
):  # fmt: skip
    """One problem: returns ``(lower, upper, points added, outcome)``; writes the normal."""
    p = basis.shape[0]
    count = columns.shape[0] if kind == LINEAR else centers.shape[0]
    values = np.empty(count)
    parts = np.empty((count, p))
    point = np.empty(p)
    # The starting cross-polytope: vertex k is t⁺_k u_k, vertex p + k is −t⁻_k u_k; facet σ
    # takes the negative vertex where bit k of σ is set, and borders σ ^ 2ᵏ across slot k.
    # Only vertex ids are kept: planes come from planes, never from coordinates.
    vertex_count = 2 * p
    scale = 0.0
    for k in range(p):
        scale = max(scale, positive[k], negative[k])
    start = 1 << p
    capacity = 4 * start
    facet_vertices = np.empty((capacity, p), dtype=np.int32)
    neighbours = np.empty((capacity, p), dtype=np.int32)
    made_at = np.empty((capacity, p), dtype=np.int32)
    normals = np.empty((capacity, p))
    offsets = np.full(capacity, np.inf)
    stamp = np.full(capacity, -1, dtype=np.int64)
    seen = np.full(capacity, -1, dtype=np.int64)
    excess = np.zeros(capacity)
    free = np.empty(capacity, dtype=np.int32)
    free_count = 0
    top = start
    for f in range(start):
        length = 0.0
        for a in range(p):
            normals[f, a] = 0.0
        for k in range(p):
            negative_side = (f >> k) & 1
            facet_vertices[f, k] = k + p * negative_side
            neighbours[f, k] = f ^ (1 << k)
            coefficient = -1.0 / negative[k] if negative_side else 1.0 / positive[k]
            for a in range(p):
                normals[f, a] += coefficient * basis[a, k]
        for a in range(p):
            length += normals[f, a] * normals[f, a]
        length = np.sqrt(length)
        for a in range(p):
            normals[f, a] /= length
        offsets[f] = 1.0 / length
    upper = np.inf
    visible = np.empty(capacity, dtype=np.int32)
    for step in range(max_points + 1):
        closest = -1
        lower = np.inf
        for f in range(top):
            if offsets[f] < lower:
                lower = offsets[f]
                closest = f
        if closest < 0:
            return np.nan, np.nan, step, FAILED
        for a in range(p):
            normal_out[a] = normals[closest, a]
        value = _support(kind, linf, points, columns, centers, blocks, owners,
                         normals[closest], point, values, parts)  # fmt: skip
        if not np.isfinite(value):
            return np.nan, np.nan, step, FAILED
        upper = min(upper, value)
        size = 0.0
        for a in range(p):
            size += point[a] * point[a]
        scale = max(scale, np.sqrt(size))
        gap = value - lower
        if gap <= tol * max(1.0, lower):
            return lower, upper, step, CONVERGED
        if step == max_points:
            return lower, upper, step, ITERATION_LIMIT
        tolerance = visibility * scale
        # Visible facets: a walk over neighbours from the closest one.
        stamp[closest] = step
        seen[closest] = step
        excess[closest] = gap
        visible[0] = closest
        visible_count = 1
        head = 0
        while head < visible_count:
            f = visible[head]
            head += 1
            for k in range(p):
                g = neighbours[f, k]
                if stamp[g] == step:
                    continue
                stamp[g] = step
                e = -offsets[g]
                for a in range(p):
                    e += normals[g, a] * point[a]
                excess[g] = e
                if e > tolerance:
                    seen[g] = step
                    visible[visible_count] = g
                    visible_count += 1
        # Room for at most p new facets per visible one.
        needed = visible_count * p
        if free_count + capacity - top < needed:
            size_new = max(2 * capacity, top + needed)
            facet_vertices = _grow(facet_vertices, size_new)
            neighbours = _grow(neighbours, size_new)
            made_at = _grow(made_at, size_new)
            normals = _grow(normals, size_new)
            offsets = _grow(offsets, size_new)
            offsets[capacity:] = np.inf
            stamp = _grow(stamp, size_new)
            stamp[capacity:] = -1
            seen = _grow(seen, size_new)
            seen[capacity:] = -1
            excess = _grow(excess, size_new)
            free = _grow(free, size_new)
            visible = _grow(visible, size_new)
            capacity = size_new
        # One new facet per horizon ridge, its plane from the two planes meeting there.
        created = np.empty(needed, dtype=np.int32)
        origins = np.empty(needed, dtype=np.int32)
        apexes = np.empty(needed, dtype=np.int32)
        made = 0
        for index in range(visible_count):
            f = visible[index]
            for j in range(p):
                g = neighbours[f, j]
                if seen[g] == step:
                    continue
                if free_count > 0:
                    free_count -= 1
                    new = free[free_count]
                else:
                    new = top
                    top += 1
                e_f = excess[f]
                # A hidden facet within the tolerance of the point counts as through it: the
                # new plane is then its plane (a positive e_g could make the pencil flip).
                e_g = min(excess[g], 0.0)
                length = 0.0
                for a in range(p):
                    facet_vertices[new, a] = facet_vertices[f, a]
                    normals[new, a] = -e_g * normals[f, a] + e_f * normals[g, a]
                    length += normals[new, a] * normals[new, a]
                length = np.sqrt(length)
                offset = -e_g * offsets[f] + e_f * offsets[g]
                if not (length > 0.0 and offset > 0.0):
                    return np.nan, np.nan, step, FAILED
                for a in range(p):
                    normals[new, a] /= length
                offsets[new] = offset / length
                facet_vertices[new, j] = vertex_count
                for k in range(p):
                    neighbours[new, k] = -1
                neighbours[new, j] = g
                made_at[f, j] = new
                back = -1
                for k in range(p):
                    if neighbours[g, k] == f:
                        back = k
                if back < 0:
                    return np.nan, np.nan, step, FAILED
                neighbours[g, back] = new
                stamp[new] = step
                seen[new] = -1
                created[made] = new
                origins[made] = f
                apexes[made] = j
                made += 1
        # New facets border each other across the faces (ridge less a vertex, plus apex).
        if not _join_new_facets(
            created, origins, apexes, made, facet_vertices, neighbours, made_at, seen, step,
            p, visible_count + 1,
        ):  # fmt: skip
            return np.nan, np.nan, step, FAILED
        for index in range(visible_count):
            f = visible[index]
            offsets[f] = np.inf
            free[free_count] = f
            free_count += 1
        vertex_count += 1
    return np.nan, np.nan, max_points, FAILED


@njit(cache=True, nogil=True)
def expand_range(
    first, last, kind, linf, points, columns, centers, blocks, owners,
    basis, positive, negative, tol, max_points, visibility,
    lower, upper, normal, iterations, outcome,
):  # fmt: skip
    """Run problems ``first:last`` of a batch, writing their results in place.

    ``points (B, p, n)`` and ``columns (k, g)`` describe linearised wrench spaces;
    ``centers (B, k, p)``, ``blocks (B, nb, p, r)`` and ``owners (nb,)`` exact ones (the other
    kind's arrays are empty). ``basis (B, p, p)``, ``positive``, ``negative (B, p)`` give the
    starting cross-polytopes.
    """
    for b in range(first, last):
        if kind == LINEAR:
            point_set = points[b]
            center_set = centers[0:0, 0]
            block_set = blocks[0:0, 0]
        else:
            point_set = points[0:0, 0]
            center_set = centers[b]
            block_set = blocks[b]
        result = _expand_one(
            kind, linf, point_set, columns, center_set, block_set, owners,
            basis[b], positive[b], negative[b], tol, max_points, visibility, normal[b],
        )  # fmt: skip
        lower[b], upper[b], iterations[b], outcome[b] = result
