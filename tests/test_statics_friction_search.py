"""min_friction's search: per-grasp trials with a reused solver, secant and Dinkelbach steps.

The reference is the search min_friction used before, kept in the benchmark that measures it
(``benchmarks/bench_min_friction.py``): the infinite-friction grasp,
μ = 0, doubling, then plain bisection, every trial one ``force_closure`` per distinct μ on the
grasps sharing it. Both are proofs of the same statement, so they agree up to the width of
the band of μ where the closure decisions are not monotone (within the solver's accuracy,
about 1e-7 relative; docs/conventions.md §6).
"""

from __future__ import annotations

import numpy as np
import pytest
from benchmarks.bench_min_friction import per_mu_loop

from graspkit._solvers.conic import ConicProgram, ReusedSolver, SolveStatus
from graspkit.statics._formulation import cone_layout
from graspkit.statics.closure import ClosureStatus, force_closure
from graspkit.statics.contact import EllipticSoftFinger, Frictionless, HardFinger, SoftFinger
from graspkit.statics.friction import (
    DESCENT_MARGIN,
    _ConeValues,
    _least_closing_mu,
    _models_at,
    _Search,
    min_friction,
)
from graspkit.statics.grasp import Grasp
from graspkit.tolerances import MARGIN_TOL

BAND_RTOL = 5e-7
"""How far (relative to max(1, μ)) two proofs may land apart: the undecided band."""


def sphere_grasps(count, contacts, seed, planar=False, spread=0.6):
    """Points on the unit sphere (circle), inward normals tilted at random."""
    rng = np.random.default_rng(seed)
    dim = 2 if planar else 3
    points = rng.normal(size=(count, contacts, dim))
    points /= np.linalg.norm(points, axis=-1, keepdims=True)
    normals = -points + spread * rng.uniform(-1.0, 1.0, size=points.shape)
    return points, normals


CASES = {
    "3 hard": (3, False, [HardFinger(0.5)] * 3),
    "2 soft": (2, False, [SoftFinger(0.5, 0.1)] * 2),
    "2 elliptic soft": (2, False, [EllipticSoftFinger(0.5, 0.2)] * 2),
    "mixed": (4, False, [HardFinger(0.5), SoftFinger(0.5, 0.2), Frictionless(), HardFinger(1)]),
    "planar 2 hard": (2, True, [HardFinger(0.5)] * 2),
    "planar 3 hard": (3, True, [HardFinger(0.5)] * 3),
    "2 hard (never)": (2, False, [HardFinger(0.5)] * 2),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_agrees_with_the_per_mu_search_and_certificates_verify(case) -> None:
    contacts, planar, models = CASES[case]
    points, normals = sphere_grasps(10, contacts, seed=len(case), planar=planar)
    grasp = Grasp.from_normals(points, normals, models)
    result = min_friction(grasp, return_details=True)
    reference = per_mu_loop(grasp)
    value = np.asarray(result.value)
    np.testing.assert_array_equal(np.isposinf(value), np.isposinf(reference))
    np.testing.assert_array_equal(np.isnan(value), np.isnan(reference))
    finite = np.isfinite(reference)
    if case == "2 hard (never)":
        assert np.all(np.isposinf(value))  # rank 5 for every μ
    else:
        assert finite.sum() >= 3
    scale = np.maximum(1.0, reference[finite])
    assert np.all(np.abs(value[finite] - reference[finite]) <= BAND_RTOL * scale)
    for index in range(grasp.batch_shape[0]):
        # Each grasp alone gives the same answer, bit for bit: the search is per grasp.
        assert min_friction(grasp[index]) == value[index] or np.isnan(value[index])
        upper, lower = result.upper_certificate[index], result.lower_certificate[index]
        if np.isfinite(value[index]) and value[index] > 0.0:
            assert upper.status == ClosureStatus.CLOSURE and upper.verify()
            assert lower.status == ClosureStatus.NOT_CLOSURE and lower.verify()
            assert result.lower[index] < result.upper[index] == value[index]
            assert upper.grasp.models[0] == _models_at(grasp, value[index])[0]
        elif np.isposinf(value[index]):
            assert lower.status == ClosureStatus.NOT_CLOSURE and lower.verify()
            assert upper is None


def test_brackets_meet_the_tolerance_outside_the_band() -> None:
    """Within ``tol`` where no undecided μ lies between; else each end within ``tol`` of it."""
    points, normals = sphere_grasps(30, 3, seed=11)
    grasp = Grasp.from_normals(points, normals, HardFinger(0.5))
    tol = 1e-6
    result = min_friction(grasp, tol=tol, return_details=True)
    finite = np.isfinite(result.value) & (result.value > 0.0)
    assert finite.sum() >= 10
    width = (result.upper - result.lower)[finite]
    scale = np.maximum(1.0, result.upper[finite])
    assert np.all(width > 0.0)
    assert np.mean(width <= tol * scale * (1.0 + 1e-9)) >= 0.6
    assert np.all(width <= (2.0 * tol + BAND_RTOL) * scale)


@pytest.mark.parametrize(
    ("model", "planar"),
    [
        (HardFinger(0.8), False),
        (HardFinger(0.8), True),
        (SoftFinger(0.8, 0.3), False),
        (EllipticSoftFinger(0.8, 0.3), False),
    ],
)
def test_the_dinkelbach_step_keeps_the_margin(model, planar) -> None:
    """At φ(x) the closure certificate x from μ keeps margin τ > MARGIN_TOL (§6)."""
    contacts = 3 if model.__class__ is HardFinger else 2
    points, normals = sphere_grasps(20, contacts, seed=5, planar=planar, spread=0.3)
    grasp = Grasp.from_normals(points, normals, model)
    result = force_closure(grasp)
    closed = np.flatnonzero(result.is_closure)
    assert closed.size >= 3
    forces = result.internal_force[closed]
    step = _least_closing_mu(grasp, forces)
    assert np.all(step < model.mu)
    for row, mu in zip(closed, step, strict=True):
        stepped = grasp[row].with_models(_models_at(grasp, mu))
        margin = cone_layout(stepped, "exact", 8).rows.margin(result.internal_force[row])
        # τ in the friction constraints; the others keep the margin they had at μ.
        assert margin >= min(DESCENT_MARGIN, result.margin[row]) * (1.0 - 1e-6)
        assert margin > MARGIN_TOL
        assert force_closure(stepped).is_closure


def test_contradicting_decisions_are_no_bracket_ends() -> None:
    points, normals = sphere_grasps(1, 3, seed=2)
    search = _Search(Grasp.from_normals(points, normals, HardFinger(0.5)))
    force = np.zeros(9)
    search._record(0, 1.0, ClosureStatus.CLOSURE, None, 0.1, force)
    search._record(0, 0.5, ClosureStatus.NOT_CLOSURE, None, -0.1, force)
    search._record(0, 1.5, ClosureStatus.NOT_CLOSURE, None, 0.0, force)  # above a closure
    search._record(0, 0.4, ClosureStatus.CLOSURE, None, 0.0, force)  # below a non-closure
    assert search.lower[0] == 0.5 and search.upper[0] == 1.0
    assert search.undecided_low[0] == 0.4 and search.undecided_high[0] == 1.5


def test_reused_solver_matches_fresh_solves() -> None:
    """Updated between programs of one shape, rebuilt when the pattern changes."""

    def program(mu, extra=0.0):
        # max d s.t. ‖(x, y)‖ ≤ μ z − d, z = 1, x = extra.
        conic = ConicProgram(4)
        conic.add("fix", "zero", np.array([[0.0, 0.0, 1.0, 0.0], [1.0, 0, 0, 0]]), [-1.0, -extra])
        cone = np.array([[0.0, 0.0, mu, -1.0], [1.0, 0, 0, 0], [0, 1.0, 0, 0]])
        conic.add("cone", "soc", cone, np.zeros(3))
        return conic

    objective = np.array([0.0, 0.0, 0.0, -1.0])
    reused = ReusedSolver()
    for mu, extra in [(0.5, 0.2), (0.3, 0.2), (2.0, 0.1), (0.05, 0.2)]:
        fresh = program(mu, extra).solve(objective)
        again = reused.solve(program(mu, extra), objective)
        assert again.status == fresh.status == SolveStatus.SOLVED
        np.testing.assert_allclose(again.primal, fresh.primal, atol=1e-8)
        assert again.primal[3] == pytest.approx(mu - extra, abs=1e-8)
    # A new nonzero (x = 0 → no coefficient change, but a zero μ entry) refits the solver.
    assert reused.solve(program(0.0, 0.0), objective).primal[3] == pytest.approx(0.0, abs=1e-8)


def test_with_models_keeps_the_contacts() -> None:
    points, normals = sphere_grasps(4, 3, seed=3)
    grasp = Grasp.from_normals(points, normals, HardFinger(0.5))
    other = grasp.with_models(HardFinger(0.9))
    assert other.models == (HardFinger(0.9),) * 3 and other.batch_shape == (4,)
    np.testing.assert_array_equal(other.G, grasp.G)
    np.testing.assert_array_equal(other.rotations, grasp.rotations)
    with pytest.raises(Exception, match="models"):
        grasp.with_models([HardFinger(0.5)])


@pytest.mark.parametrize(
    ("models", "planar"),
    [
        ([HardFinger(0.5)] * 3, False),
        ([HardFinger(0.5)] * 2, True),
        ([SoftFinger(0.5, 0.2), EllipticSoftFinger(0.5, 0.3), Frictionless()], False),
        ([EllipticSoftFinger(0.5, 0.0), SoftFinger(0.5, 0.0)], False),
    ],
)
def test_cone_rows_are_affine_in_mu_bit_for_bit(models, planar) -> None:
    """K₀ + μ K₁ is the matrix closure_program builds at μ, for every model."""
    points, normals = sphere_grasps(2, len(models), seed=1, planar=planar)
    cones = _ConeValues(Grasp.from_normals(points, normals, models))
    assert cones.affine
    for mu in (1e-7, 0.3, 0.7071, 2.5, 1e3):
        np.testing.assert_array_equal(cones(mu), cones.build(mu))
