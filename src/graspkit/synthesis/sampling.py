"""Random contact-level grasps: spaced uniform k-finger grasps and antipodal pairs.

:func:`random_grasps` draws k-finger grasps of independent, area-uniform surface contacts;
:func:`antipodal` keeps the pairs of surface samples whose connecting line lies inside both
friction cones (the two-finger force-closure test of Nguyen, ``docs/conventions.md §4``).

**Contact spacing.** Both take ``min_spacing``, the least distance between two contacts of a
grasp, and enforce it. Random grasps meet it by rejection: a grasp with two contacts too close
is replaced whole by a fresh one that meets it, so the grasps stay uniform given the
constraint. When rejection cannot meet it within :data:`MAX_DRAWS_PER_GRASP` draws per grasp, an
:class:`~graspkit.errors.InputError` names ``min_spacing`` and says how many grasps still
break it. The searches of :mod:`graspkit.synthesis.climb` and :mod:`graspkit.synthesis.learned`
draw their random grasps here too.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit import defaults
from graspkit.errors import InputError
from graspkit.geometry.objects import GraspObject
from graspkit.statics.contact import HardFinger
from graspkit.statics.grasp import Grasp
from graspkit.validation import check_memory, check_nonnegative, check_positive_int, check_seed

__all__ = [
    "ANTIPODAL_CANDIDATES",
    "DRAW_BATCH",
    "MAX_DRAWS_PER_GRASP",
    "REJECTION_MARGIN",
    "antipodal",
    "random_grasps",
]

ANTIPODAL_CANDIDATES = 2000
"""Surface samples among which :func:`antipodal` looks for pairs (memory grows as the
square: about 200 MB at 2,000)."""

MAX_DRAWS_PER_GRASP = 10_000
"""Random grasps drawn per grasp asked for, at most, to meet ``min_spacing`` by rejection: an
acceptance rate below 1/10,000 is taken for an impossible spacing."""

REJECTION_MARGIN = 1.25
"""While rejecting, each batch draws this many times the grasps that the acceptance rate seen
so far predicts are needed (so one batch usually suffices)."""

DRAW_BATCH = 16_384
"""Most random grasps drawn at once while rejecting (bounds memory: about 10 MB at 4
fingers)."""


def _spread_ok(points: NDArray, spacing: float) -> NDArray[np.bool_]:
    """Whether every pair of contacts of each grasp ``(N, k, 3)`` is at least ``spacing`` apart."""
    if spacing <= 0.0:
        return np.ones(points.shape[0], dtype=bool)
    gaps = np.linalg.norm(points[:, :, None] - points[:, None, :], axis=-1)
    k = points.shape[1]
    gaps[:, np.arange(k), np.arange(k)] = np.inf
    return np.min(gaps, axis=(1, 2)) >= spacing


def _generator(rng: np.random.Generator | int) -> np.random.Generator:
    """``rng`` itself when it is a generator, else a generator seeded by it (checked)."""
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(check_seed(rng))


def _draw(
    o: GraspObject, fingers: int, count: int, rng: np.random.Generator, spacing: float
) -> tuple[NDArray, NDArray, NDArray[np.bool_]]:
    """Random grasps meeting ``spacing`` by rejection; and which meet it in the end.

    Grasps that break it are replaced by fresh grasps that meet it, drawn in batches sized by
    the acceptance rate seen so far (exact rejection sampling: the result is uniform given
    the constraint), until every grasp meets it or :data:`MAX_DRAWS_PER_GRASP` per grasp
    have been drawn.

    Parameters
    ----------
    o : GraspObject
        The object.
    fingers : int
        Contacts per grasp.
    count : int
        Grasps to draw.
    rng : numpy.random.Generator
        The generator (advanced by the call).
    spacing : float
        Least distance (m) between two contacts of a grasp.

    Returns
    -------
    points, normals : ndarray, shape (count, fingers, 3)
        Contact points and inward unit normals.
    ok : ndarray of bool, shape (count,)
        Which grasps meet ``spacing`` (all of them unless rejection gave up).

    """
    points, normals = o.sample_surface(count * fingers, seed=int(rng.integers(2**31)))
    points, normals = points.reshape(count, fingers, 3), normals.reshape(count, fingers, 3)
    ok = _spread_ok(points, spacing)
    drawn, accepted, limit = count, int(ok.sum()), count * MAX_DRAWS_PER_GRASP
    while not np.all(ok) and drawn < limit:
        missing = np.flatnonzero(~ok)
        wanted = int(np.ceil(REJECTION_MARGIN * missing.size * drawn / max(accepted, 1)))
        size = max(1, min(DRAW_BATCH, limit - drawn, wanted))
        fresh_p, fresh_n = o.sample_surface(size * fingers, seed=int(rng.integers(2**31)))
        fresh_p, fresh_n = fresh_p.reshape(size, fingers, 3), fresh_n.reshape(size, fingers, 3)
        good = np.flatnonzero(_spread_ok(fresh_p, spacing))
        drawn, accepted = drawn + size, accepted + good.size
        filled, chosen = missing[: good.size], good[: missing.size]
        points[filled], normals[filled] = fresh_p[chosen], fresh_n[chosen]
        ok[filled] = True
    return points, normals, ok


def _spacing_error(violating: int, count: int, fingers: int, spacing: float) -> InputError:
    """The error for ``violating`` of ``count`` grasps that rejection could not space."""
    return InputError(
        f"min_spacing: {violating} of {count} random {fingers}-finger grasps still have two "
        f"contacts closer than {spacing:g} m after {count * MAX_DRAWS_PER_GRASP:,} draws; "
        "lower min_spacing or use fewer fingers"
    )


def random_grasps(
    o: GraspObject,
    fingers: int,
    count: int,
    rng: np.random.Generator | int = defaults.SEED,
    min_spacing: float = 0.0,
) -> tuple[NDArray, NDArray]:
    """Draw grasps of independent, uniformly random surface contacts, ``min_spacing`` apart.

    Parameters
    ----------
    o : GraspObject
        The object.
    fingers : int
        Contacts per grasp (at least 1).
    count : int
        Grasps to draw (at least 1).
    rng : numpy.random.Generator or int
        A generator (advanced by the call), or a seed (an integer ``≥ 0``).
    min_spacing : float
        Least distance (m) between two contacts of a grasp; grasps that break it are replaced
        by fresh ones that meet it (rejection), so the result is uniform given the constraint.

    Returns
    -------
    points, normals : ndarray, shape (count, fingers, 3)
        Contact points and inward unit normals; every grasp meets ``min_spacing``.

    Raises
    ------
    InputError
        Naming ``min_spacing`` when it is negative, or when some grasps still break it after
        :data:`MAX_DRAWS_PER_GRASP` draws per grasp (the message says how many); naming
        ``seed``, ``fingers`` or ``count`` when they are invalid.

    """
    k = check_positive_int(fingers, "fingers", 1)
    n = check_positive_int(count, "count", 1)
    spacing = check_nonnegative(min_spacing, "min_spacing")
    # Points and normals (6 float64 a contact) and the draw's temporaries, about 4 times that.
    check_memory(4.0 * 6 * 8 * float(n) * k, f"count = {n:,} grasps of {k} contacts")
    points, normals, ok = _draw(o, k, n, _generator(rng), spacing)
    if not np.all(ok):
        raise _spacing_error(int(np.sum(~ok)), n, k, spacing)
    return points, normals


def antipodal(
    o: GraspObject,
    n: int,
    mu: float = defaults.MU,
    *,
    seed: int = defaults.SEED,
    candidates: int = ANTIPODAL_CANDIDATES,
    min_spacing: float = 0.0,
) -> Grasp:
    """Up to ``n`` antipodal two-finger grasps (Nguyen's two-finger force-closure test).

    Among ``candidates`` surface samples, a pair (i, j) qualifies when ``d = p_j − p_i`` makes
    an angle below ``atan μ`` with the inward normal at i and ``−d`` with the inward normal at
    j (both contacts inside the other's friction cone, ``docs/conventions.md §4``), and
    ``‖d‖ ≥ min_spacing``. Pairs are drawn without replacement in a seeded random order.

    Parameters
    ----------
    o : GraspObject
        The object.
    n : int
        Most pairs to return.
    mu : float
        Friction coefficient of the contacts (``≥ 0``).
    seed : int
        Seed (an integer ``≥ 0``).
    candidates : int
        Surface samples to pair up (at least 2).
    min_spacing : float
        Least distance (m) between the two contacts.

    Returns
    -------
    Grasp
        A batched grasp ``(m, 2)`` of HardFinger(mu), ``m ≤ n``, about ``o.center_of_mass``.

    Raises
    ------
    InputError
        If no pair qualifies (too few candidates, too little friction, too large a spacing), or
        an argument is invalid (the message names it).

    """
    count = check_positive_int(n, "n")
    friction = check_nonnegative(mu, "mu")
    spacing = check_nonnegative(min_spacing, "min_spacing")
    seed = check_seed(seed)
    samples = check_positive_int(candidates, "candidates", 2)
    points, normals = o.sample_surface(samples, seed=seed)
    delta = points[None, :, :] - points[:, None, :]
    length = np.linalg.norm(delta, axis=-1)
    np.fill_diagonal(length, np.inf)
    direction = delta / length[..., None]
    limit = np.cos(np.arctan(friction))
    at_i = np.einsum("ijk,ik->ij", direction, normals) >= limit
    at_j = np.einsum("ijk,jk->ij", -direction, normals) >= limit
    rows, cols = np.nonzero(np.triu(at_i & at_j & (length >= spacing), k=1))
    if rows.size == 0:
        reason = f"mu = {mu}" + (f" and min_spacing = {spacing:g} m" if spacing > 0 else "")
        what = "mu and min_spacing" if spacing > 0 else "mu"
        raise InputError(f"{what}: no antipodal pair among {samples} samples with {reason}")
    order = np.random.default_rng(seed).permutation(rows.size)[:count]
    pairs = np.stack([rows[order], cols[order]], -1)
    return Grasp.from_normals(
        points[pairs], normals[pairs], HardFinger(friction), o.center_of_mass
    )
