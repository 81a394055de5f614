"""Exact-cone closure of batches by the pyramid filter (``margin="bound"``) against the conic path.

The filter (docs/conventions.md §4, §6) must give the per-grasp conic path's decisions, with
certificates that the exact-cone ``verify()`` accepts, and leave what it cannot prove to that
path.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import graspkit as gk
from graspkit._solvers.conic import PROGRAMS_PER_THREAD
from graspkit.statics import _closure_conic as closure_conic
from graspkit.statics import closure as closure_module
from graspkit.statics._closure_conic import closure_program
from graspkit.statics._formulation import cone_layout, normalised_grasp_map
from graspkit.statics.closure import FILTER_EDGES, _pyramids
from graspkit.statics.contact import _sphere_inradius

from .conftest import random_rotation, random_sphere_grasps, sphere_points

CLOSURE, NOT_CLOSURE, INCONCLUSIVE = (
    gk.ClosureStatus.CLOSURE,
    gk.ClosureStatus.NOT_CLOSURE,
    gk.ClosureStatus.INCONCLUSIVE,
)


def per_grasp(grasps: gk.Grasp) -> list[gk.ClosureResult]:
    """The conic path, one grasp at a time (what the filter must agree with)."""
    return [gk.force_closure(grasps[i]) for i in range(grasps.batch_shape[0])]


def assert_same_decisions(grasps: gk.Grasp) -> gk.ClosureResult:
    """The filtered batch decides as the conic path does and every decision verifies."""
    batch = gk.force_closure(grasps, margin="bound")
    singles = per_grasp(grasps)
    verified = batch.verify()
    for i, single in enumerate(singles):
        if single.status == INCONCLUSIVE:
            # The filter may prove what the conic solver could not, never without a proof.
            assert batch.status[i] == INCONCLUSIVE or verified[i]
            continue
        assert batch.status[i] == single.status, i
        assert batch.rank[i] == single.rank, i
    decided = np.asarray(batch.status, dtype=object) != INCONCLUSIVE
    assert np.all(verified[decided])
    return batch


def filter_decided(result: gk.ClosureResult) -> np.ndarray:
    return np.array([s.startswith("batched LP filter") for s in result.solver_status.tolist()])


def test_two_thousand_random_grasps_decide_as_the_conic_path() -> None:
    """The benchmark's grasps: 4 hard fingers (μ = 0.5) on the unit sphere."""
    grasps = random_sphere_grasps(seed=0, count=2000, contacts=4, model=gk.HardFinger(0.5))
    batch = gk.force_closure(grasps, margin="bound")
    singles = per_grasp(grasps)
    reference = np.array([s.status for s in singles], dtype=object)
    assert INCONCLUSIVE not in reference.tolist()
    np.testing.assert_array_equal(batch.status, reference)
    np.testing.assert_array_equal(batch.rank, [s.rank for s in singles])
    assert np.all(batch.verify())
    assert filter_decided(batch).mean() > 0.95  # only a few go to the conic solver

    # Margins: a certified lower bound for filter-decided closure, NaN for filter-decided
    # non-closure, the conic optimum d* for the rest.
    optimal = np.array([s.margin for s in singles])
    by_filter = filter_decided(batch)
    closure = batch.is_closure & by_filter
    assert np.all(batch.margin[closure] > gk.tolerances.MARGIN_TOL)
    assert np.all(batch.margin[closure] <= optimal[closure] + 1e-9)
    assert np.all(np.isnan(batch.margin[~batch.is_closure & by_filter]))
    np.testing.assert_allclose(batch.margin[~by_filter], optimal[~by_filter], atol=1e-8)

    # Near the boundary (|d*| < 1e-3 on the conic path) the decisions still agree.
    near = np.abs(optimal) < 1e-3
    assert near.sum() >= 10
    np.testing.assert_array_equal(batch.status[near], reference[near])


@pytest.mark.parametrize(
    ("contacts", "models"),
    [
        (4, gk.SoftFinger(0.5, 0.05)),
        (2, gk.SoftFinger(0.8, 0.1)),
        (3, gk.EllipticSoftFinger(0.6, 0.08)),
        (4, gk.EllipticSoftFinger(0.6, 0.08)),
        (3, gk.HardFinger(1.0)),
        (
            5,
            [
                gk.HardFinger(0.5),
                gk.SoftFinger(0.3, 0.02),
                gk.EllipticSoftFinger(0.6, 0.08),
                gk.Frictionless(),
                gk.HardFinger(0.0),
            ],
        ),
        (4, [gk.EllipticSoftFinger(0.5, 0.0), gk.SoftFinger(0.0, 0.05)] * 2),
        (7, gk.Frictionless()),
    ],
    ids=["soft", "soft-pairs", "elliptic-3", "elliptic-4", "hard-3", "mixed", "zero", "no-mu"],
)
def test_contact_models_decide_as_the_conic_path(contacts: int, models) -> None:
    grasps = random_sphere_grasps(seed=contacts, count=150, contacts=contacts, model=models)
    assert_same_decisions(grasps)


@pytest.mark.parametrize(
    "models",
    [gk.HardFinger(0.3), [gk.HardFinger(0.3), gk.Frictionless(), gk.HardFinger(0.6)]],
    ids=["hard", "mixed"],
)
def test_planar_grasps_decide_as_the_conic_path(models) -> None:
    rng = np.random.default_rng(11)
    angles = rng.uniform(0.0, 2.0 * np.pi, (200, 3))
    points = np.stack([np.cos(angles), np.sin(angles)], -1)
    normals = -points + 0.3 * rng.normal(size=points.shape)
    batch = assert_same_decisions(gk.Grasp.from_normals(points, normals, models))
    assert np.all(filter_decided(batch))  # planar pyramids are the exact cones


def test_grasps_at_the_critical_friction_decide_as_the_conic_path() -> None:
    """Three hard fingers at 0°, θ, 2θ on the equator, θ within 1e-6° of 90° − atan μ.

    The force directions then just about span the plane: closure flips at that θ, so the
    critical friction lies between the inscribed and the circumscribed pyramids of every round
    and the conic path must decide (or say inconclusive), never the filter by a guess.
    """
    rng = np.random.default_rng(3)
    mu = 0.5
    critical = 90.0 - np.degrees(np.arctan(mu))
    offsets = np.concatenate([[0.0], np.outer([-1.0, 1.0], 10.0 ** -np.arange(1, 7)).ravel()])
    positions, rotations = [], []
    for offset in offsets:
        theta = np.radians(critical + offset)
        angles = np.array([0.0, theta, 2.0 * theta])
        arc = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], -1)
        turn = random_rotation(rng)
        grasp = gk.Grasp.from_normals(arc @ turn.T, -arc @ turn.T, gk.HardFinger(mu))
        positions.append(grasp.positions)
        rotations.append(grasp.rotations)
    grasps = gk.Grasp(np.stack(positions), np.stack(rotations), gk.HardFinger(mu))
    batch = assert_same_decisions(grasps)
    assert {CLOSURE, NOT_CLOSURE} <= set(batch.status.tolist())


def test_rank_deficient_grasps_keep_the_left_null_vector() -> None:
    antipodal = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    points = np.stack([antipodal, antipodal @ random_rotation(np.random.default_rng(1)).T])
    grasps = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    batch = gk.force_closure(grasps, margin="bound")
    assert batch.status.tolist() == [NOT_CLOSURE, NOT_CLOSURE]
    assert batch.rank.tolist() == [5, 5] and np.all(batch.verify())
    assert not np.any(filter_decided(batch))


def test_a_single_grasp_and_the_default_margin() -> None:
    points = sphere_points(np.random.default_rng(2), (4,))
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    optimal, bound = gk.force_closure(grasp), gk.force_closure(grasp, margin="bound")
    assert optimal.status == bound.status == CLOSURE and bound.verify()
    assert 0.0 < bound.margin <= optimal.margin + 1e-9
    assert optimal.solver_status == "Solved"
    assert bound.solver_status.startswith("batched LP filter")
    assert isinstance(bound.margin, float) and bound.internal_force.shape == (12,)
    # Linearised cones ignore `margin`; an unknown one is refused.
    linear = gk.force_closure(grasp, cone="linear", margin="bound")
    assert linear.margin == gk.force_closure(grasp, cone="linear").margin
    with pytest.raises(gk.InputError, match="margin"):
        gk.force_closure(grasp, margin="tight")


def test_unsettled_lps_fall_through_to_the_conic_path(monkeypatch: pytest.MonkeyPatch) -> None:
    """With no LP converged, every grasp gets the conic path's answer and exact margin."""
    real = closure_module.solve_small_lps

    def unconverged(*args):
        solution = real(*args)
        solution.converged[:] = False
        return solution

    monkeypatch.setattr(closure_module, "solve_small_lps", unconverged)
    grasps = random_sphere_grasps(seed=9, count=30, contacts=4, model=gk.SoftFinger(0.5, 0.05))
    batch = gk.force_closure(grasps, margin="bound")
    singles = per_grasp(grasps)
    assert not np.any(filter_decided(batch))
    np.testing.assert_array_equal(batch.status, [s.status for s in singles])
    np.testing.assert_allclose(batch.margin, [s.margin for s in singles], atol=1e-8)


@pytest.mark.parametrize("edges", sorted({*FILTER_EDGES, 4, 8}))
def test_pyramids_are_inscribed_and_circumscribed(edges: int) -> None:
    """Inscribed: generators on the cone. Circumscribed: its facets touch (or clear) the cone."""
    models = [gk.HardFinger(0.7), gk.SoftFinger(0.4, 0.03), gk.EllipticSoftFinger(0.6, 0.08)]
    grasp = random_sphere_grasps(seed=0, count=1, contacts=3, model=models)[0]
    inner, outer = _pyramids(cone_layout(grasp, "exact", 8), edges)
    exact = cone_layout(grasp, "exact", 8)
    blocks = np.split(np.arange(grasp.offsets[-1]), grasp.offsets[1:-1])
    inner_margin = exact.rows.margin(inner.to_forces.T)
    assert np.all(inner_margin > -1e-12)  # every inscribed generator lies in the exact cone
    # Hard finger: the circumscribed k-gon at unit normal force has inradius μ.
    hard = outer.to_forces[blocks[0]][:, outer.normal_rows[0] > 0]
    offsets = ConvexHull(hard[:2].T).equations[:, -1]
    np.testing.assert_allclose(-offsets, 0.7, rtol=1e-12)
    # Soft finger: the same polygon, torsion ±γ kept.
    soft = outer.to_forces[blocks[1]][:, outer.normal_rows[1] > 0]
    np.testing.assert_allclose(np.unique(np.round(soft[3], 12)), [-0.03, 0.03])
    np.testing.assert_allclose(-ConvexHull(soft[:2].T).equations[:, -1], 0.4, rtol=1e-9)
    # Elliptic: in u = (x₁/μ, x₂/μ, x₄/γ) every facet is at distance ≥ 1 from the centre.
    elliptic = outer.to_forces[blocks[2]][:, outer.normal_rows[2] > 0]
    unit = elliptic[[0, 1, 3]] / np.array([[0.6], [0.6], [0.08]])
    assert np.min(-ConvexHull(unit.T).equations[:, -1]) >= 1.0 - 1e-12
    assert 0.5 < _sphere_inradius(edges) < 1.0
    # A round cone's boundary lies inside the circumscribed pyramid and outside the inscribed.
    assert Counter(np.round(inner_margin, 9).tolist())[0.0] == inner.to_forces.shape[1]


def test_batched_conic_decisions_match_fresh_solves_and_do_not_depend_on_the_batch(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The shared Clarabel solver (one set-up, updated values) gives each grasp's fresh answer.

    Margins agree with a fresh ``ConicProgram.solve`` per grasp to the solver's tolerance, and
    a grasp's answer is the same, bit for bit, alone or in any batch, in threads or not (the
    solver's pattern does not depend on the batch, and a solve carries nothing to the next).
    """
    count = 3 * PROGRAMS_PER_THREAD + 8
    grasps = random_sphere_grasps(seed=21, count=count, contacts=4, model=gk.HardFinger(0.5))
    monkeypatch.setattr(closure_conic, "hull_threads", lambda: 3)
    batch = gk.force_closure(grasps, "exact")
    monkeypatch.setattr(closure_conic, "hull_threads", lambda: 1)
    serial = gk.force_closure(grasps, "exact")
    np.testing.assert_array_equal(serial.margin, batch.margin)
    np.testing.assert_array_equal(serial.status, batch.status)
    layout = cone_layout(grasps, "exact", 8)
    maps, _ = normalised_grasp_map(grasps)
    fresh = []
    for grasp_map in maps:
        program, objective = closure_program(layout, grasp_map)
        fresh.append(program.solve(objective).primal[-1])
    np.testing.assert_allclose(batch.margin, fresh, rtol=0.0, atol=1e-9)
    for index in (0, PROGRAMS_PER_THREAD + 1, count - 1):
        alone = gk.force_closure(grasps[index], "exact")
        assert alone.margin == batch.margin[index]
        assert alone.status == batch.status[index]
        if alone.is_closure:
            np.testing.assert_array_equal(alone.internal_force, batch.internal_force[index])
        else:
            np.testing.assert_array_equal(alone.separating_wrench, batch.separating_wrench[index])
    reversed_batch = gk.force_closure(grasps[::-1], "exact")
    np.testing.assert_array_equal(reversed_batch.margin[::-1], batch.margin)
    assert np.all(batch.verify())
