"""Contact forces: every objective against an independent formulation, and certificates."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.optimize import linprog, nnls

import graspkit as gk

from .conftest import equator, random_sphere_grasps, rigidly_moved, sphere_grasps

OBJECTIVES = ["min_normal_sum", "min_max_normal", "max_margin", "min_norm"]


def closure_grasps(model: gk.ContactModel, count: int = 4) -> list[gk.Grasp]:
    """Random 4-contact grasps that are force closure, so that every wrench is feasible."""
    batch = random_sphere_grasps(seed=11, count=30, contacts=4, model=model)
    closure = gk.force_closure(batch).is_closure
    return [batch[i] for i in np.flatnonzero(closure)[:count]]


# -- independent formulations -----------------------------------------------------------------
#
# Linearised cones: HiGHS LPs over generator weights λ (the V-representation), and NNLS with a
# stiff penalty on G S λ = w for min_norm. Exact cones: LPs over the forces themselves with the
# friction disk replaced by regular k-gons given by facets (the H-representation): the inscribed
# k-gon {y·e_j ≤ r cos(π/k)} and the circumscribed one {y·e_j ≤ r} sandwich the exact optimum,
# within a relative π²/(2k²). min_norm with exact cones: Dykstra's alternating projections
# onto {G x = w} and the cones, whose projections are closed forms.

PENALTY = 1e8
HIGHS_TIGHT = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


def membership_matrix(grasp: gk.Grasp, edges: int) -> np.ndarray:
    groups = grasp.generator_contacts(edges)
    out = np.zeros((grasp.num_contacts, groups.size))
    out[groups, np.arange(groups.size)] = 1.0
    return out


def linearised_reference(
    grasp: gk.Grasp, wrench: np.ndarray, objective: str, edges: int, max_normal: float
) -> float:
    S = grasp.generator_matrix(edges)
    W = grasp.G @ S
    n, k = W.shape[1], grasp.num_contacts
    membership = membership_matrix(grasp, edges)
    pad = np.zeros((k, 1))
    if objective == "min_normal_sum":
        return linprog(np.ones(n), A_eq=W, b_eq=wrench, bounds=(0, None), method="highs").fun
    if objective == "min_max_normal":
        res = linprog(
            np.r_[np.zeros(n), 1.0],
            A_ub=np.hstack([membership, pad - 1.0]),
            b_ub=np.zeros(k),
            A_eq=np.hstack([W, np.zeros((6, 1))]),
            b_eq=wrench,
            bounds=(0, None),
            method="highs",
        )
        return res.fun
    if objective == "max_margin":
        A_ub = np.vstack([np.hstack([-np.eye(n), np.ones((n, 1))]), np.hstack([membership, pad])])
        res = linprog(
            np.r_[np.zeros(n), -1.0],
            A_ub=A_ub,
            b_ub=np.r_[np.zeros(n), np.full(k, max_normal)],
            A_eq=np.hstack([W, np.zeros((6, 1))]),
            b_eq=wrench,
            bounds=(0, None),
            method="highs",
        )
        return -res.fun
    stacked = np.vstack([S, np.sqrt(PENALTY) * W])
    target = np.r_[np.zeros(S.shape[0]), np.sqrt(PENALTY) * wrench]
    weights, _ = nnls(stacked, target, maxiter=50 * n)
    assert np.max(np.abs(W @ weights - wrench)) < 1e-6
    return float(np.sum((S @ weights) ** 2))


def facet_lp(
    grasp: gk.Grasp,
    wrench: np.ndarray,
    objective: str,
    sides: int,
    shrink: float,
    max_normal: float,
) -> float:
    """Exact-cone LP objectives with each friction disk replaced by a k-gon given by facets.

    Variables (x, t): t is the peak normal force (min_max_normal) or the margin d (max_margin).
    Disk facets: x_t·e_j ≤ shrink (μ x_n − d); soft fingers add |x₄| ≤ γ x_n − d exactly.
    """
    m = grasp.G.shape[1]
    angles = (2 * np.arange(sides) + 1) * np.pi / sides
    rows, bounds_rhs = [], []
    uses_margin = objective == "max_margin"
    for model, a in zip(grasp.models, grasp.offsets[:-1], strict=True):
        block = np.zeros((sides, m + 1))
        block[:, a] = np.cos(angles)
        block[:, a + 1] = np.sin(angles)
        block[:, a + 2] = -shrink * model.mu
        if uses_margin:
            block[:, m] = shrink
        rows.append(block)
        if isinstance(model, gk.SoftFinger):
            torsion = np.zeros((2, m + 1))
            torsion[:, a + 3] = [1.0, -1.0]
            torsion[:, a + 2] = -model.gamma
            if uses_margin:
                torsion[:, m] = 1.0
            rows.append(torsion)
    normals = grasp.normal_components
    picker = np.zeros((len(normals), m + 1))
    picker[np.arange(len(normals)), normals] = 1.0
    c = np.zeros(m + 1)
    if objective == "min_normal_sum":
        c[normals] = 1.0
    elif objective == "min_max_normal":
        peak = picker.copy()
        peak[:, m] = -1.0
        rows.append(peak)
        c[m] = 1.0
    else:
        rows.append(picker)
        bounds_rhs = [max_normal] * len(normals)
        c[m] = -1.0
    A_ub = np.vstack(rows)
    b_ub = np.r_[np.zeros(A_ub.shape[0] - len(bounds_rhs)), bounds_rhs]
    bounds = [(None, None)] * m + [(0, None)]
    for index in normals:
        bounds[index] = (0, None)
    res = linprog(
        c,
        A_ub=A_ub,
        b_ub=b_ub,
        A_eq=np.hstack([grasp.G, np.zeros((6, 1))]),
        b_eq=wrench,
        bounds=bounds,
        method="highs",
        options=HIGHS_TIGHT,
    )
    assert res.status == 0, res.message
    return -res.fun if uses_margin else res.fun


def project_to_cone(t: np.ndarray, u: np.ndarray, slope: float) -> tuple[np.ndarray, np.ndarray]:
    """Euclidean projection of (t, u) onto {‖u‖ ≤ slope · t} (closed form)."""
    size = np.linalg.norm(u, axis=-1)
    if size <= slope * t:
        return t, u
    if slope * size <= -t:
        return 0.0 * t, 0.0 * u
    cos_a, sin_a = 1 / np.hypot(1, slope), slope / np.hypot(1, slope)
    length = t * cos_a + size * sin_a
    return length * cos_a, length * sin_a * u / size


def dykstra_min_norm(grasp: gk.Grasp, wrench: np.ndarray, iterations: int = 60000) -> float:
    """min ‖x‖² over {G x = w} ∩ cones: Dykstra's projection of 0 onto the intersection."""
    G = grasp.G
    pinv = np.linalg.pinv(G)

    def affine(x: np.ndarray) -> np.ndarray:
        return x - pinv @ (G @ x - wrench)

    def friction(x: np.ndarray) -> np.ndarray:
        out = x.copy()
        for model, a in zip(grasp.models, grasp.offsets[:-1], strict=True):
            out[a + 2], out[a : a + 2] = project_to_cone(x[a + 2], x[a : a + 2], model.mu)
        return out

    def torsion(x: np.ndarray) -> np.ndarray:
        out = x.copy()
        for model, a in zip(grasp.models, grasp.offsets[:-1], strict=True):
            if isinstance(model, gk.SoftFinger):
                out[a + 2], out[a + 3 : a + 4] = project_to_cone(
                    x[a + 2], x[a + 3 : a + 4], model.gamma
                )
        return out

    projections = [affine, friction, torsion]
    x = np.zeros(G.shape[1])
    increments = [np.zeros_like(x) for _ in projections]
    for _ in range(iterations):
        previous = x
        for j, project in enumerate(projections):
            y = project(x + increments[j])
            increments[j] = x + increments[j] - y
            x = y
        if np.max(np.abs(x - previous)) < 1e-14:
            break
    return float(x @ x)


# -- tests ------------------------------------------------------------------------------------


def test_three_fingers_hold_a_weight_with_the_closed_form_forces() -> None:
    """Each finger carries mg/3 by friction, so Σ x_n = mg/μ and max x_n = mg/(3μ)."""
    points = equator(3)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    weight = np.array([0, 0, 2.0, 0, 0, 0])
    total = gk.contact_forces(grasp, weight, objective="min_normal_sum")
    assert total.feasible and total.verify()
    assert total.value == pytest.approx(2.0 / 0.5, rel=1e-7)
    peak = gk.contact_forces(grasp, weight, objective="min_max_normal")
    assert peak.value == pytest.approx(2.0 / 1.5, rel=1e-7)
    np.testing.assert_allclose(peak.normal_forces, 2.0 / 1.5, rtol=1e-6)
    np.testing.assert_allclose(grasp.G @ peak.forces, weight, atol=1e-8)


@pytest.mark.parametrize("objective", OBJECTIVES)
@pytest.mark.parametrize("model", [gk.HardFinger(0.5), gk.SoftFinger(0.4, 0.05)])
def test_linearised_objectives_match_highs(objective: str, model: gk.ContactModel) -> None:
    rng = np.random.default_rng(7)
    for grasp in closure_grasps(model, count=3):
        wrench = 0.3 * rng.normal(size=6)
        result = gk.contact_forces(
            grasp, wrench, objective=objective, cone="linear", edges=8, max_normal=2.0
        )
        assert result.feasible and result.verify()
        expected = linearised_reference(grasp, wrench, objective, 8, 2.0)
        assert result.value == pytest.approx(expected, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("objective", ["min_normal_sum", "min_max_normal", "max_margin"])
@pytest.mark.parametrize("model", [gk.HardFinger(0.6), gk.SoftFinger(0.5, 0.05)])
def test_exact_objectives_match_facet_lps(objective: str, model: gk.ContactModel) -> None:
    """The two LPs bracket the true optimum; with enough sides the bracket is 1e-6 wide.

    The slack on the bracket is HiGHS's own feasibility tolerance.
    """
    rng = np.random.default_rng(8)
    sides = 16384
    for grasp in closure_grasps(model, count=3):
        wrench = 0.3 * rng.normal(size=6)
        result = gk.contact_forces(grasp, wrench, objective=objective, max_normal=2.0)
        assert result.feasible and result.verify()
        inner = facet_lp(grasp, wrench, objective, sides, np.cos(np.pi / sides), 2.0)
        outer = facet_lp(grasp, wrench, objective, sides, 1.0, 2.0)
        low, high = sorted([inner, outer])
        assert high - low <= 1e-6 * abs(result.value)
        slack = 1e-8 * abs(result.value)
        assert low - slack <= result.value <= high + slack


@pytest.mark.parametrize("model", [gk.HardFinger(0.6), gk.SoftFinger(0.5, 0.05)])
def test_exact_min_norm_matches_dykstra(model: gk.ContactModel) -> None:
    rng = np.random.default_rng(9)
    for grasp in closure_grasps(model, count=2):
        wrench = 0.3 * rng.normal(size=6)
        result = gk.contact_forces(grasp, wrench, objective="min_norm")
        assert result.feasible and result.verify()
        assert result.value == pytest.approx(dykstra_min_norm(grasp, wrench), rel=1e-6)


@pytest.mark.parametrize("objective", ["min_normal_sum", "min_max_normal", "min_norm"])
def test_exact_optimum_lies_between_inscribed_and_circumscribed_pyramids(objective: str) -> None:
    """Pyramid(μ) ⊂ cone(μ) ⊂ pyramid(μ / cos(π/k)): minimum costs are ordered the other way."""
    edges = 16
    grasp = closure_grasps(gk.HardFinger(0.5), count=1)[0]
    wide = gk.Grasp(grasp.positions, grasp.rotations, gk.HardFinger(0.5 / np.cos(np.pi / edges)))
    wrench = np.array([0.1, -0.2, 0.5, 0.01, 0.02, -0.01])
    exact = gk.contact_forces(grasp, wrench, objective=objective).value
    inscribed = gk.contact_forces(
        grasp, wrench, objective=objective, cone="linear", edges=edges
    ).value
    circumscribed = gk.contact_forces(
        wide, wrench, objective=objective, cone="linear", edges=edges
    ).value
    assert circumscribed - 1e-8 <= exact <= inscribed + 1e-8


@pytest.mark.parametrize("cone", ["exact", "linear"])
def test_unreachable_wrenches_come_with_a_farkas_certificate(cone: str) -> None:
    antipodal = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    grasp = gk.Grasp.from_normals(antipodal, -antipodal, gk.HardFinger(0.5))
    twist = np.array([0, 0, 0, 1.0, 0, 0])  # a moment about the contact line
    result = gk.contact_forces(grasp, twist, objective="min_normal_sum", cone=cone)
    assert result.status == gk.ForceStatus.INFEASIBLE and not result.feasible
    assert result.forces is None and np.isnan(result.value)
    v = result.certificate
    assert v @ twist < 0
    assert result.verify()

    pull = np.array([0, 0, 1.0, 0, 0, 0])
    frictionless = gk.Grasp.from_normals(equator(3), -equator(3), gk.Frictionless())
    result = gk.contact_forces(frictionless, pull, cone=cone)
    assert result.status == gk.ForceStatus.INFEASIBLE and result.verify()
    assert result.certificate @ pull < 0


def test_the_normal_force_bound_of_max_margin_has_its_own_certificate() -> None:
    points = equator(3)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    heavy = np.array([0, 0, 10.0, 0, 0, 0])  # needs Σ x_n ≥ 20 > 3 · max_normal
    bounded = gk.contact_forces(grasp, heavy, objective="max_margin", max_normal=1.0)
    assert bounded.status == gk.ForceStatus.INFEASIBLE and bounded.verify()
    assert np.all(bounded.bound_multipliers >= 0) and bounded.bound_multipliers.sum() > 0
    assert gk.contact_forces(grasp, heavy).feasible  # without the bound it is feasible
    relaxed = gk.contact_forces(grasp, heavy, objective="max_margin", max_normal=10.0)
    assert relaxed.feasible and relaxed.verify()
    assert np.all(relaxed.normal_forces <= 10.0 + 1e-7)


def test_planar_forces() -> None:
    points = np.array([[1.0, 0.0], [-1.0, 0.0]])
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.25))
    result = gk.contact_forces(grasp, [0.0, 1.0, 0.0], objective="min_normal_sum")
    assert result.feasible and result.verify()
    assert result.value == pytest.approx(1.0 / 0.25, rel=1e-7)
    assert result.forces.shape == (4,)


@pytest.mark.parametrize("cone", ["exact", "linear"])
def test_batches_give_batched_fields(cone: str) -> None:
    grasps = random_sphere_grasps(seed=12, count=8, contacts=4, model=gk.HardFinger(0.5))
    wrench = np.array([0, 0, 0.5, 0, 0, 0])
    result = gk.contact_forces(grasps, wrench, objective="min_max_normal", cone=cone)
    assert result.forces.shape == (8, 12)
    assert result.normal_forces.shape == (8, 4)
    assert result.value.shape == (8,) and result.certificate.shape == (8, 6)
    assert result.feasible.shape == (8,)
    assert 0 < result.feasible.sum() < 8
    assert np.all(result.verify())
    for i in range(8):
        single = gk.contact_forces(grasps[i], wrench, objective="min_max_normal", cone=cone)
        assert single.status == result.status[i]


def test_tampered_results_do_not_verify() -> None:
    points = equator(3)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    wrench = np.array([0, 0, 1.0, 0, 0, 0])
    good = gk.contact_forces(grasp, wrench, objective="min_normal_sum")
    assert good.verify()
    assert not dataclasses.replace(good, forces=good.forces * 1.1).verify()  # G x ≠ w
    assert not dataclasses.replace(good, value=good.value * 0.9).verify()  # not the objective
    outside = good.forces.copy()
    outside[0] += 5.0
    outside[3] -= 5.0  # keeps Σ of a pair but leaves the cones and breaks G x = w
    assert not dataclasses.replace(good, forces=outside).verify()

    antipodal = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    stuck = gk.Grasp.from_normals(antipodal, -antipodal, gk.HardFinger(0.5))
    bad = gk.contact_forces(stuck, [0, 0, 0, 1.0, 0, 0])
    assert bad.verify()
    assert not dataclasses.replace(bad, certificate=-bad.certificate).verify()


def test_internal_forces_are_an_orthonormal_basis_of_the_kernel() -> None:
    points = equator(3)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    basis = gk.internal_forces(grasp)
    assert basis.shape == (9, 3)
    np.testing.assert_allclose(grasp.G @ basis, 0, atol=1e-12)
    np.testing.assert_allclose(basis.T @ basis, np.eye(3), atol=1e-12)
    squeeze = np.zeros(9)
    squeeze[2::3] = 1.0  # equal normal forces are internal
    np.testing.assert_allclose(basis @ (basis.T @ squeeze), squeeze, atol=1e-12)
    batch = gk.internal_forces(
        random_sphere_grasps(seed=1, count=5, contacts=4, model=gk.HardFinger(0.5))
    )
    assert batch.shape == (5, 12, 6)


def test_internal_forces_reject_batches_of_mixed_rank() -> None:
    points = np.array([equator(3), [[1.0, 0, 0], [-1.0, 0, 0], [0, 0, 0]]])  # collinear: rank 5
    normals = np.array([-equator(3), [[-1.0, 0, 0], [1.0, 0, 0], [0, 1.0, 0]]])
    grasps = gk.Grasp.from_normals(points, normals, gk.HardFinger(0.5))
    with pytest.raises(ValueError, match="ranks"):
        gk.internal_forces(grasps)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"wrench": [0, 0, 1.0]}, "wrench"),
        ({"wrench": [0, 0, np.nan, 0, 0, 0]}, "wrench"),
        ({"objective": "fastest"}, "objective"),
        ({"cone": "cube"}, "cone"),
        ({"edges": 1, "cone": "linear"}, "edges"),
        ({"max_normal": 0.0}, "max_normal"),
        ({"max_normal": np.inf}, "max_normal"),
        ({"max_normal": "a lot"}, "max_normal"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(kwargs: dict, name: str) -> None:
    points = equator(3)
    grasp = gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))
    arguments = {"wrench": [0, 0, 1.0, 0, 0, 0]}
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=name):
        gk.contact_forces(grasp, **arguments)


@given(
    sphere_grasps(),
    st.integers(0, 2**32 - 1),
    st.sampled_from([None, *OBJECTIVES]),
    st.sampled_from(["exact", "linear"]),
)
def test_every_force_answer_verifies(
    grasp: gk.Grasp, seed: int, objective: str | None, cone: str
) -> None:
    wrench = np.random.default_rng(seed).normal(size=6)
    result = gk.contact_forces(grasp, wrench, objective=objective, cone=cone, max_normal=3.0)
    assume(result.status != gk.ForceStatus.INCONCLUSIVE)
    assert result.verify()


@given(sphere_grasps(min_contacts=3), st.integers(0, 2**32 - 1))
def test_force_answers_are_invariant_under_a_rigid_motion(grasp: gk.Grasp, seed: int) -> None:
    """Moving the grasp by g moves the wrench by Ad_{g⁻¹}ᵀ; forces in contact frames stay."""
    rng = np.random.default_rng(seed)
    moved, rotation = rigidly_moved(grasp, rng)
    wrench = rng.normal(size=6)
    moved_wrench = np.r_[rotation @ wrench[:3], rotation @ wrench[3:]]  # centre moves along
    before = gk.contact_forces(grasp, wrench, objective="min_norm")
    after = gk.contact_forces(moved, moved_wrench, objective="min_norm")
    assume(gk.ForceStatus.INCONCLUSIVE not in (before.status, after.status))
    assert before.status == after.status
    if before.feasible:
        assert after.value == pytest.approx(before.value, rel=1e-6, abs=1e-9)
        np.testing.assert_allclose(after.forces, before.forces, atol=1e-5 * (1 + before.value))


@given(
    st.integers(2, 5),
    st.integers(0, 2**32 - 1),
    st.sampled_from([gk.Frictionless(), gk.HardFinger(0.4)]),
)
def test_planar_certificates_verify(count: int, seed: int, model: gk.ContactModel) -> None:
    rng = np.random.default_rng(seed)
    points = rng.uniform(-1, 1, (count, 2))
    grasp = gk.Grasp.from_normals(points, -points + 0.5 * rng.normal(size=(count, 2)), model)
    closure = gk.force_closure(grasp)
    forces = gk.contact_forces(grasp, rng.normal(size=3), objective="min_normal_sum")
    assume(closure.status != gk.ClosureStatus.INCONCLUSIVE)
    assume(forces.status != gk.ForceStatus.INCONCLUSIVE)
    assert closure.verify() and forces.verify()
