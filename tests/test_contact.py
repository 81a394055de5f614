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
