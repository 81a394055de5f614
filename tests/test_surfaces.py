"""Surfaces: (M, K, T) against finite differences of their own point and frame."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from graspkit import surfaces as sf

PRIMITIVES = [
    sf.Sphere(0.7),
    sf.Plane(),
    sf.Cylinder(0.4),
    sf.Torus(1.0, 0.35),
    sf.Ellipsoid(1.0, 0.6, 0.8),
]


def random_chart_points(surface: sf.Surface, rng: np.random.Generator, count: int) -> np.ndarray:
    """Chart points well inside the domain (away from poles and far bounds)."""
    points = []
    for (low, high), wraps in zip(surface.domain, surface.periodic, strict=True):
        low, high = max(low, -2.0), min(high, 2.0)
        margin = 0.15 * (high - low) if not wraps else 0.0
        points.append(rng.uniform(low + margin, high - margin, count))
    return np.stack(points, -1)


def geometry_by_finite_differences(surface: sf.Surface, uv: np.ndarray, h: float = 1e-5):
    """(M, K, T) by the definitions, with derivatives by central differences of point/frame."""

    def d(function, axis):
        step = np.zeros(2)
        step[axis] = h
        return (function(uv + step) - function(uv - step)) / (2 * h)

    c_u, c_v = d(surface.point, 0), d(surface.point, 1)
    frame = surface.frame(uv)
    x, y = frame[:, 0], frame[:, 1]
    frame_u, frame_v = d(surface.frame, 0), d(surface.frame, 1)
    tangent = np.stack([x, y], -1)
    metric = tangent.T @ np.stack([c_u, c_v], -1)
    inverse = np.linalg.inv(metric)
    curvature = tangent.T @ np.stack([frame_u[:, 2], frame_v[:, 2]], -1) @ inverse
    torsion = y @ np.stack([frame_u[:, 0], frame_v[:, 0]], -1) @ inverse
    return metric, curvature, torsion


@pytest.mark.parametrize("surface", PRIMITIVES, ids=lambda s: type(s).__name__)
def test_geometry_matches_finite_differences(surface: sf.Surface) -> None:
    rng = np.random.default_rng(0)
    for uv in random_chart_points(surface, rng, 10):
        expected = geometry_by_finite_differences(surface, uv)
        for got, want in zip(surface.geometry(uv), expected, strict=True):
            np.testing.assert_allclose(got, want, atol=1e-6)


@pytest.mark.parametrize("surface", PRIMITIVES, ids=lambda s: type(s).__name__)
def test_closed_forms_match_the_general_formulas(surface: sf.Surface) -> None:
    uv = random_chart_points(surface, np.random.default_rng(1), 20)
    for got, want in zip(surface.geometry(uv), sf.Surface._geometry(surface, uv), strict=True):
        np.testing.assert_allclose(got, want, atol=1e-12)


def test_sphere_torsion_is_minus_tan_u_over_rho() -> None:
    _, curvature, torsion = sf.Sphere(0.7).geometry([0.4, -1.1])
    np.testing.assert_allclose(torsion, [0.0, -np.tan(0.4) / 0.7], atol=1e-15)
    np.testing.assert_allclose(curvature, np.eye(2) / 0.7)


@pytest.mark.parametrize("surface", PRIMITIVES, ids=lambda s: type(s).__name__)
def test_gauss_frames_are_right_handed_with_outward_normals(surface: sf.Surface) -> None:
    uv = random_chart_points(surface, np.random.default_rng(2), 20)
    frames = surface.frame(uv)
    np.testing.assert_allclose(np.linalg.det(frames), 1.0, atol=1e-12)
    np.testing.assert_allclose(
        frames.swapaxes(-1, -2) @ frames, np.broadcast_to(np.eye(3), frames.shape), atol=1e-12
    )
    points, normals = surface.point(uv), frames[..., 2]
    if isinstance(surface, sf.Plane):
        np.testing.assert_allclose(normals, np.broadcast_to([0, 0, 1.0], normals.shape))
    elif isinstance(surface, sf.Torus):
        ring = points.copy()
        ring[:, 2] = 0
        ring *= surface.R / np.linalg.norm(ring, axis=1, keepdims=True)
        assert np.all(np.sum((points - ring) * normals, axis=1) > 0)
    elif isinstance(surface, sf.Cylinder):
        axis_free = points.copy()
        axis_free[:, 2] = 0
        assert np.all(np.sum(axis_free * normals, axis=1) > 0)
    else:
        assert np.all(np.sum(points * normals, axis=1) > 0)


@pytest.mark.parametrize("surface", [sf.Sphere(0.7), sf.Ellipsoid(1.0, 0.6, 0.8)])
def test_curvature_is_positive_definite_on_convex_bodies(surface: sf.Surface) -> None:
    uv = random_chart_points(surface, np.random.default_rng(3), 20)
    curvature = surface.geometry(uv)[1]
    symmetric = 0.5 * (curvature + curvature.swapaxes(-1, -2))
    np.testing.assert_allclose(curvature, symmetric, atol=1e-12)  # K is the shape operator
    assert np.all(np.linalg.eigvalsh(symmetric) > 0)


def test_ellipsoid_chart_is_not_orthogonal_and_m_upper_triangular() -> None:
    metric = sf.Ellipsoid(1.0, 0.6, 0.8).geometry([0.3, 0.8])[0]
    assert abs(metric[0, 1]) > 1e-3 and abs(metric[1, 0]) < 1e-15


def test_parametric_surfaces_match_the_closed_forms() -> None:
    u, v = sp.symbols("u v")
    rho, R, r = 0.7, 1.0, 0.35
    cases = [
        (
            sf.Parametric(
                [rho * sp.cos(u) * sp.cos(v), -rho * sp.cos(u) * sp.sin(v), rho * sp.sin(u)],
                (u, v),
                sf.Sphere(rho).domain,
                (False, True),
            ),
            sf.Sphere(rho),
        ),
        (
            sf.Parametric(
                [(R + r * sp.cos(v)) * sp.cos(u), (R + r * sp.cos(v)) * sp.sin(u), r * sp.sin(v)],
                (u, v),
                sf.Torus(R, r).domain,
                (True, True),
            ),
            sf.Torus(R, r),
        ),
        (
            sf.Parametric(
                [0.4 * sp.cos(u), 0.4 * sp.sin(u), v],
                (u, v),
                sf.Cylinder(0.4).domain,
                (True, False),
            ),
            sf.Cylinder(0.4),
        ),
    ]
    rng = np.random.default_rng(4)
    for parametric, closed in cases:
        uv = random_chart_points(closed, rng, 10)
        np.testing.assert_allclose(parametric.point(uv), closed.point(uv), atol=1e-12)
        np.testing.assert_allclose(parametric.frame(uv), closed.frame(uv), atol=1e-12)
        for got, want in zip(parametric.geometry(uv), closed.geometry(uv), strict=True):
            np.testing.assert_allclose(got, want, atol=1e-12)


@pytest.mark.parametrize("surface", [s for s in PRIMITIVES], ids=lambda s: type(s).__name__)
def test_inverse_recovers_chart_coordinates(surface: sf.Surface) -> None:
    uv = random_chart_points(surface, np.random.default_rng(5), 20)
    np.testing.assert_allclose(
        surface.inverse(surface.point(uv)), surface.check_chart(uv), atol=1e-12
    )


def test_periodic_coordinates_wrap_and_bounds_raise() -> None:
    sphere = sf.Sphere(1.0)
    np.testing.assert_allclose(
        sphere.point([0.2, 0.5 + 2 * np.pi]), sphere.point([0.2, 0.5]), atol=1e-12
    )
    with pytest.raises(sf.ChartError, match="outside"):
        sphere.point([1.7, 0.0])
    with pytest.raises(sf.ChartError, match="singular"):
        sphere.frame([np.pi / 2 - 1e-9, 0.0])
    with pytest.raises(ValueError, match="uv"):
        sphere.point([0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="radius"):
        sf.Sphere(-1.0)
    with pytest.raises(ValueError, match="r must be smaller"):
        sf.Torus(1.0, 2.0)


def test_reprs_show_the_parameters_and_rebuild_the_surface() -> None:
    expected = [
        "Sphere(radius=0.7)",
        "Plane()",
        "Cylinder(radius=0.4)",
        "Torus(R=1.0, r=0.35)",
        "Ellipsoid(a=1.0, b=0.6, c=0.8)",
    ]
    assert [repr(s) for s in PRIMITIVES] == expected
    uv = np.array([[0.3, -0.4], [-0.2, 1.1]])
    for surface in PRIMITIVES:
        again = eval(repr(surface), vars(sf))
        np.testing.assert_array_equal(again.point(uv), surface.point(uv))
    u, v = sp.symbols("u v")
    parametric = sf.Parametric(
        [0.4 * sp.cos(u), 0.4 * sp.sin(u), v], (u, v), sf.Cylinder(0.4).domain, (True, False)
    )
    text = repr(parametric)
    assert text.startswith("Parametric([0.4*cos(u), 0.4*sin(u), v], (u, v), domain=((")
    assert "periodic=(True, False)" in text and "length_scale=1.0" in text


def test_parametric_surfaces_without_sympy_name_the_extra(monkeypatch) -> None:
    import sys

    from graspkit.errors import MissingExtraError

    monkeypatch.setitem(sys.modules, "sympy", None)  # as if not installed
    with pytest.raises(MissingExtraError, match=r"graspkit\[symbolic\]") as caught:
        sf.Parametric(["u", "v", "0"], ("u", "v"), ((-1, 1), (-1, 1)))
    assert caught.value.extra == "symbolic" and isinstance(caught.value, ImportError)
