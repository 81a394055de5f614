"""Contact models: generators, margins and dual cones against their definitions."""

from __future__ import annotations

import numpy as np
import pytest

import graspkit as gk

MODELS = [
    gk.Frictionless(),
    gk.HardFinger(0.5),
    gk.HardFinger(0.0),
    gk.SoftFinger(0.4, 0.02),
    gk.SoftFinger(0.4, 0.0),
    gk.SoftFinger(0.0, 0.03),
    gk.EllipticSoftFinger(0.7, 0.05),
    gk.EllipticSoftFinger(0.0, 0.05),
    gk.EllipticSoftFinger(0.7, 0.0),
]


def exact_margin(model: gk.ContactModel, x: np.ndarray) -> np.ndarray:
    """The margin of CONVENTIONS.md written out per model (positive-coefficient cases)."""
    if isinstance(model, gk.Frictionless):
        return x[..., 0]
    tangential = np.linalg.norm(x[..., :2], axis=-1)
    if isinstance(model, gk.HardFinger):
        return model.mu * x[..., 2] - tangential
    if isinstance(model, gk.SoftFinger):
        return np.minimum(
            model.mu * x[..., 2] - tangential, model.gamma * x[..., 2] - np.abs(x[..., 3])
        )
    scaled = np.stack([x[..., 0] / model.mu, x[..., 1] / model.mu, x[..., 3] / model.gamma], -1)
    return x[..., 2] - np.linalg.norm(scaled, axis=-1)


def test_hard_finger_edges_follow_the_documented_directions() -> None:
    edges = gk.HardFinger(0.5).generators(8, planar=False)
    for j in range(8):
        angle = 2 * np.pi * j / 8
        np.testing.assert_allclose(edges[:, j], [0.5 * np.cos(angle), 0.5 * np.sin(angle), 1.0])


WITH_FRICTION = [
    m
    for m in MODELS
    if not isinstance(m, gk.Frictionless) and m.mu > 0 and getattr(m, "gamma", 1.0) > 0
]


@pytest.mark.parametrize("model", WITH_FRICTION)
def test_generators_lie_on_the_exact_cone_at_unit_normal_force(model: gk.ContactModel) -> None:
    generators = model.generators(8, planar=False).T
    normal = generators[:, model.normal_index(False)]
    np.testing.assert_allclose(normal, 1.0)
    margins = model.cone_rows(False).margin(generators)
    np.testing.assert_allclose(margins, 0.0, atol=1e-12)


@pytest.mark.parametrize(
    "model",
    [
        gk.HardFinger(0.5),
        gk.SoftFinger(0.4, 0.02),
        gk.EllipticSoftFinger(0.7, 0.05),
        gk.Frictionless(),
    ],
)
def test_margin_matches_the_closed_form(model: gk.ContactModel) -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(size=(200, model.size(False)))
    np.testing.assert_allclose(
        model.cone_rows(False).margin(x), exact_margin(model, x), atol=1e-12
    )


def test_zero_coefficients_force_components_to_zero() -> None:
    rows = gk.HardFinger(0.0).cone_rows(False)
    assert rows.zero == (0, 1)
    assert rows.forced_residual(np.array([0.3, -0.4, 1.0])) == pytest.approx(0.4)
    assert gk.SoftFinger(0.4, 0.0).cone_rows(False).zero == (3,)
    assert gk.EllipticSoftFinger(0.0, 0.05).cone_rows(False).zero == (0, 1)


@pytest.mark.parametrize("model", MODELS)
def test_dual_margin_characterises_the_dual_cone(model: gk.ContactModel) -> None:
    """y ∈ FC* ⇔ yᵀx ≥ 0 on the cone: checked against dense samples of the cone's boundary."""
    rng = np.random.default_rng(1)
    size = model.size(False)
    # Dense boundary samples of the cone at unit normal force (the exact cone, not a pyramid).
    generators = model.generators(256, planar=False).T
    ys = rng.normal(size=(400, size))
    products = ys @ generators.T
    dual = model.dual_margin(ys, False)
    inside = dual >= 1e-3
    outside = dual <= -1e-3
    assert np.all(products[inside].min(axis=1) >= 0)
    if np.any(outside):
        # Outside the dual cone there is a cone point with negative product: the worst sample
        # comes within the pyramid's approximation error of -|dual margin|.
        worst = products[outside].min(axis=1)
        assert np.all(worst < 0)


def test_planar_hard_finger_is_exact_with_two_edges() -> None:
    model = gk.HardFinger(0.3)
    edges = model.generators(8, planar=True)
    np.testing.assert_allclose(edges, [[0.3, -0.3], [1.0, 1.0]])
    x = np.array([[0.1, 1.0], [0.5, 1.0], [-0.3, 1.0]])
    np.testing.assert_allclose(model.cone_rows(True).margin(x), [0.2, -0.2, 0.0], atol=1e-15)
    np.testing.assert_allclose(model.dual_margin(np.array([2.0, 1.0]), True), 1.0 - 0.6)


@pytest.mark.parametrize("bad", [-0.1, np.nan, np.inf, "a"])
def test_bad_friction_coefficients_raise_naming_the_argument(bad: object) -> None:
    with pytest.raises(ValueError, match="mu"):
        gk.HardFinger(bad)
    with pytest.raises(ValueError, match="gamma"):
        gk.SoftFinger(0.5, bad)
    with pytest.raises(ValueError, match="gamma"):
        gk.EllipticSoftFinger(0.5, bad)


def test_soft_models_have_no_planar_form() -> None:
    with pytest.raises(ValueError, match="planar"):
        gk.SoftFinger(0.5, 0.1).columns(True)


@pytest.mark.parametrize("edges", [2, 0, 3.5, True])
def test_too_few_edges_raise(edges: object) -> None:
    with pytest.raises(ValueError, match="edges"):
        gk.HardFinger(0.5).generators(edges, planar=False)


# The one contact-model interface: friction, pyramids, MuJoCo terms and names.

FRICTIONAL = [m for m in MODELS if m.frictional and m.mu > 0.0]
POSITIVE = [m for m in FRICTIONAL if getattr(m, "gamma", 1.0) > 0.0]


@pytest.mark.parametrize("model", MODELS, ids=repr)
def test_names_round_trip_through_the_registry(model: gk.ContactModel) -> None:
    from graspkit.statics.contact import MODEL_NAMES

    assert model.name in MODEL_NAMES
    rebuilt = gk.contact_model(
        model.name, getattr(model, "mu", None), getattr(model, "gamma", None)
    )
    assert rebuilt == model
    assert model.frictional == hasattr(model, "mu")


@pytest.mark.parametrize("model", MODELS, ids=repr)
def test_with_mu_keeps_the_kind_and_the_other_coefficients(model: gk.ContactModel) -> None:
    changed = model.with_mu(0.9)
    assert type(changed) is type(model)
    if model.frictional:
        assert changed.mu == 0.9
        assert getattr(changed, "gamma", None) == getattr(model, "gamma", None)
    else:
        assert changed == model


@pytest.mark.parametrize("model", FRICTIONAL, ids=repr)
@pytest.mark.parametrize("tau", [0.0, 0.01])
def test_least_closing_mu_puts_forces_at_the_margin(model: gk.ContactModel, tau: float) -> None:
    """At μ* the cone's own margin (cone_rows, an independent form) is exactly τ."""
    rng = np.random.default_rng(4)
    x = rng.normal(size=(200, model.size(False))) * 0.2
    x[:, 2] = rng.uniform(0.5, 1.5, size=200)
    if model.size(False) == 4:
        x[:, 3] *= getattr(model, "gamma", 0.0)  # torsion inside |x4| < γ x_n
    mu = model.least_closing_mu(x, planar=False, margin=tau)
    assert np.all(np.isfinite(mu))
    for row, value in zip(x, mu, strict=True):
        rows = model.with_mu(float(value)).cone_rows(False)
        at = rows.margin(row)
        if model.name == "soft":  # the torsion rows do not depend on μ and may bind first
            assert at <= tau + 1e-12
            tangential = np.linalg.norm(row[:2])
            np.testing.assert_allclose(value * row[2] - tangential, tau, atol=1e-12)
        else:
            np.testing.assert_allclose(at, tau, atol=1e-12)


def test_least_closing_mu_is_infinite_without_a_normal_push() -> None:
    x = np.array([[0.1, 0.0, 0.0], [0.1, 0.0, -1.0]])
    assert np.all(np.isinf(gk.HardFinger(0.5).least_closing_mu(x, planar=False)))
    torsion_too_large = np.array([[0.1, 0.0, 1.0, 0.2]])
    elliptic = gk.EllipticSoftFinger(0.5, 0.1)
    assert np.isinf(elliptic.least_closing_mu(torsion_too_large, planar=False))[0]
    np.testing.assert_array_equal(gk.Frictionless().least_closing_mu(np.ones((3, 1)), False), 0)


@pytest.mark.parametrize("model", POSITIVE, ids=repr)
@pytest.mark.parametrize("edges", [4, 8])
def test_pyramid_scale_circumscribes_the_exact_cone(model: gk.ContactModel, edges: int) -> None:
    """The scaled generators' hull (qhull) holds the exact cone's slice at x_n = 1."""
    from scipy.spatial import ConvexHull

    generators = model.generators(edges, planar=False)
    scaled = model.pyramid_scale(edges, planar=False)[:, None] * generators
    spread = [i for i in range(model.size(False)) if i != 2]  # all but the normal force
    keep = [i for i in spread if np.ptp(scaled[i]) > 0]  # a zero coefficient pins a component
    hull = ConvexHull(scaled[keep].T)
    rng = np.random.default_rng(edges)
    directions = rng.normal(size=(500, model.size(False)))
    directions[:, 2] = 0.0
    # boundary points of the slice: the exact margin is 0 at x_n = 1
    x = directions.copy()
    x[:, 2] = 1.0
    for row in x:
        lo, hi = 0.0, 10.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            point = row.copy()
            point[spread] *= mid
            lo, hi = (mid, hi) if exact_margin(model, point) > 0 else (lo, mid)
        point = row.copy()
        point[spread] *= lo
        assert np.all(hull.equations[:, :-1] @ point[keep] + hull.equations[:, -1] <= 1e-9)
    inner = ConvexHull(generators[keep].T)
    assert hull.volume > inner.volume


def test_planar_and_frictionless_pyramids_are_exact() -> None:
    np.testing.assert_array_equal(gk.HardFinger(0.5).pyramid_scale(8, planar=True), [1, 1])
    np.testing.assert_array_equal(gk.Frictionless().pyramid_scale(8, planar=False), [1])


@pytest.mark.parametrize("model", MODELS, ids=repr)
def test_mujoco_contact_terms_compile_into_a_pair(model: gk.ContactModel) -> None:
    """condim and friction as MuJoCo reads them back from a compiled contact pair."""
    import mujoco

    condim, friction = model.mujoco_contact()
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="b")
    body.add_freejoint()
    body.add_geom(name="a", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.1, 0, 0])
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 1])
    spec.add_pair(geomname1="a", geomname2="floor", condim=condim, friction=list(friction))
    compiled = spec.compile()
    assert compiled.pair_dim[0] == condim
    np.testing.assert_allclose(compiled.pair_friction[0], friction)
    mu = getattr(model, "mu", 0.0)
    expected = {False: 1, True: 4 if hasattr(model, "gamma") else 3}[model.frictional]
    assert condim == expected
    assert friction[:2] == (mu, mu) if model.frictional else friction == (0.0,) * 5
