r"""Parametric surfaces and their geometric parameters (M, K, T) (seed 19.2.2–19.2.3).

A surface is a chart ``c(u, v)`` with the outward normal ``c_u × c_v``. Its Gauss frame and
geometric parameters follow ``docs/conventions.md §9``, in the form that also holds for
non-orthogonal charts:

.. math::
    x = \frac{c_u}{\|c_u\|},\quad z = \frac{c_u \times c_v}{\|c_u \times c_v\|},\quad
    y = z \times x, \qquad M = [x\ y]^T [c_u\ c_v],\quad K = [x\ y]^T [z_u\ z_v] M^{-1},\quad
    T = y^T [x_u\ x_v] M^{-1}.

For an orthogonal chart ``M = diag(‖c_u‖, ‖c_v‖)``. The primitives give closed forms; other
surfaces (and :class:`Ellipsoid`, whose chart is not orthogonal) use the exact formulas above
with analytic second derivatives. Coordinates ``uv`` are arrays ``(..., 2)``. Periodic
coordinates wrap into ``[−π, π)``; a point outside a non-periodic bound, or at a chart
singularity (a sphere's pole), raises :class:`ChartError`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError, MissingExtraError
from graspkit.geometry.spatial import wrap_angle
from graspkit.tolerances import CHART_SINGULAR_RTOL
from graspkit.validation import check_finite_array, check_positive


class ChartError(InputError):
    """Chart coordinates outside the chart's domain or at one of its singularities."""


Domain = tuple[tuple[float, float], tuple[float, float]]


def _cross(a: NDArray, b: NDArray) -> NDArray:
    return np.cross(a, b)


def _unit(vectors: NDArray) -> tuple[NDArray, NDArray]:
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return vectors / norm, norm


def _derivative_of_unit(vector: NDArray, norm: NDArray, derivative: NDArray) -> NDArray:
    """Derivative of ``vector/‖vector‖`` given the derivative of ``vector``."""
    unit = vector / norm
    return (derivative - unit * np.sum(unit * derivative, axis=-1, keepdims=True)) / norm


def _stack2(a: NDArray, b: NDArray) -> NDArray:
    """Columns ``[a b]`` of ``(..., 3)`` vectors as ``(..., 3, 2)``."""
    return np.stack([a, b], axis=-1)


class Surface(ABC):
    """A parametric surface ``c(u, v)`` with outward normal ``c_u × c_v`` (§9).

    Subclasses give :attr:`domain` and :meth:`_derivatives`; closed forms of
    :meth:`_geometry` and :meth:`inverse` where they have them.
    """

    #: Which of (u, v) are angles that wrap into [−π, π).
    periodic: tuple[bool, bool] = (False, False)
    #: A length of the surface (its radius, say) that sets what counts as a singular chart.
    length_scale: float = 1.0

    @property
    @abstractmethod
    def domain(self) -> Domain:
        """``((u_min, u_max), (v_min, v_max))``; infinite bounds for unbounded directions."""

    @abstractmethod
    def _derivatives(self, u: NDArray, v: NDArray) -> tuple[NDArray, ...]:
        """``(c, c_u, c_v, c_uu, c_uv, c_vv)``, each ``(..., 3)``."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._parameters()})"

    def _parameters(self) -> str:
        """The constructor's arguments, as the repr shows them."""
        return ""

    def check_chart(self, uv: ArrayLike, name: str = "uv") -> NDArray[np.float64]:
        """Return ``uv`` with periodic coordinates wrapped; raise outside the chart.

        Parameters
        ----------
        uv : array_like, shape (..., 2)
            Chart coordinates.
        name : str
            The argument's name, for messages.

        Returns
        -------
        ndarray, shape (..., 2)
            ``uv`` with periodic coordinates wrapped into ``[−π, π)``.

        Raises
        ------
        ChartError
            Outside a non-periodic bound of :attr:`domain`, or at a chart singularity.

        """
        coords = check_finite_array(uv, name, min_ndim=1)
        if coords.shape[-1] != 2:
            raise InputError(f"{name} must have shape (..., 2), got {coords.shape}")
        coords = coords.copy()
        for axis, ((low, high), wraps) in enumerate(zip(self.domain, self.periodic, strict=True)):
            if wraps:
                coords[..., axis] = wrap_angle(coords[..., axis])
            elif np.any((coords[..., axis] <= low) | (coords[..., axis] >= high)):
                bad = coords[..., axis][(coords[..., axis] <= low) | (coords[..., axis] >= high)]
                label = "uv"[axis]
                raise ChartError(
                    f"{name}: {label} = {float(bad.ravel()[0]):.6g} is outside the chart's "
                    f"({low:.6g}, {high:.6g}) of {type(self).__name__}"
                )
        if np.any(self.chart_margin(coords) <= 0.0):
            raise ChartError(f"{name}: chart singularity of {type(self).__name__} at {coords}")
        return coords

    def chart_margin(self, uv: NDArray[np.float64]) -> NDArray[np.float64]:
        """Distance from a chart singularity: ``‖c_u × c_v‖ / L² − CHART_SINGULAR_RTOL``.

        Parameters
        ----------
        uv : ndarray, shape (..., 2)
            Chart coordinates (not checked).

        Returns
        -------
        ndarray, shape (...)
            Positive inside the chart, ``≤ 0`` where it is singular; L is
            :attr:`length_scale`.

        """
        _, c_u, c_v, *_ = self._derivatives(uv[..., 0], uv[..., 1])
        area = np.linalg.norm(_cross(c_u, c_v), axis=-1)
        return area / self.length_scale**2 - CHART_SINGULAR_RTOL

    def _coords(self, uv: ArrayLike, check: bool) -> NDArray[np.float64]:
        return self.check_chart(uv) if check else np.asarray(uv, dtype=float)

    def point(self, uv: ArrayLike, check: bool = True) -> NDArray[np.float64]:
        """The surface point ``c(u, v)``.

        Parameters
        ----------
        uv : array_like, shape (..., 2)
            Chart coordinates.
        check : bool
            ``False`` skips :meth:`check_chart` (for integrators probing past a chart's edge,
            which watch :meth:`chart_margin` themselves).

        Returns
        -------
        ndarray, shape (..., 3)

        Raises
        ------
        ChartError
            Outside the chart, when ``check``.

        """
        coords = self._coords(uv, check)
        return self._derivatives(coords[..., 0], coords[..., 1])[0]

    def frame(self, uv: ArrayLike, check: bool = True) -> NDArray[np.float64]:
        """The Gauss frame ``[x y z]`` (columns), z the outward normal (§9).

        Parameters
        ----------
        uv : array_like, shape (..., 2)
            Chart coordinates.
        check : bool
            ``False`` skips :meth:`check_chart`.

        Returns
        -------
        ndarray, shape (..., 3, 3)
            Right-handed rotations: ``x = c_u/‖c_u‖``, ``z`` the unit normal, ``y = z × x``.

        """
        coords = self._coords(uv, check)
        _, c_u, c_v, *_ = self._derivatives(coords[..., 0], coords[..., 1])
        x, _ = _unit(c_u)
        z, _ = _unit(_cross(c_u, c_v))
        return np.stack([x, _cross(z, x), z], axis=-1)

    def geometry(self, uv: ArrayLike, check: bool = True) -> tuple[NDArray, NDArray, NDArray]:
        """The geometric parameters (M, K, T) of the surface (§9).

        Parameters
        ----------
        uv : array_like, shape (..., 2)
            Chart coordinates.
        check : bool
            ``False`` skips :meth:`check_chart`.

        Returns
        -------
        M : ndarray, shape (..., 2, 2)
            Metric tensor (upper triangular; diagonal for orthogonal charts).
        K : ndarray, shape (..., 2, 2)
            Curvature tensor, positive definite on convex bodies.
        T : ndarray, shape (..., 2)
            Torsion form.

        """
        return self._geometry(self._coords(uv, check))

    def _geometry(self, coords: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray]:
        """The general (non-orthogonal) formulas of the module docstring."""
        _, c_u, c_v, c_uu, c_uv, c_vv = self._derivatives(coords[..., 0], coords[..., 1])
        x, norm_u = _unit(c_u)
        normal = _cross(c_u, c_v)
        z, norm_n = _unit(normal)
        y = _cross(z, x)
        tangent = _stack2(x, y)  # (..., 3, 2)
        metric = np.swapaxes(tangent, -1, -2) @ _stack2(c_u, c_v)
        inverse = np.linalg.inv(metric)
        z_u = _derivative_of_unit(normal, norm_n, _cross(c_uu, c_v) + _cross(c_u, c_uv))
        z_v = _derivative_of_unit(normal, norm_n, _cross(c_uv, c_v) + _cross(c_u, c_vv))
        x_u = _derivative_of_unit(c_u, norm_u, c_uu)
        x_v = _derivative_of_unit(c_u, norm_u, c_uv)
        curvature = np.swapaxes(tangent, -1, -2) @ _stack2(z_u, z_v) @ inverse
        torsion = (y[..., None, :] @ _stack2(x_u, x_v) @ inverse)[..., 0, :]
        return metric, curvature, torsion

    def inverse(self, points: ArrayLike) -> NDArray[np.float64]:
        """Chart coordinates of points on (or near) the surface.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Points on the surface.

        Returns
        -------
        ndarray, shape (..., 2)

        Raises
        ------
        NotImplementedError
            For a surface without a closed-form inverse.

        """
        raise NotImplementedError(f"{type(self).__name__} has no closed-form inverse")


class Plane(Surface):
    """The plane ``c = (u, v, 0)`` with normal +z: M = I, K = 0, T = 0."""

    @property
    def domain(self) -> Domain:
        """All of ℝ²."""
        return ((-np.inf, np.inf), (-np.inf, np.inf))

    def _derivatives(self, u: NDArray, v: NDArray) -> tuple[NDArray, ...]:
        zero, one = np.zeros_like(u), np.ones_like(u)
        point = np.stack([u, v, zero], -1)
        e_x, e_y, nothing = (
            np.stack(c, -1) for c in ((one, zero, zero), (zero, one, zero), (zero,) * 3)
        )
        return point, e_x, e_y, nothing, nothing, nothing

    def _geometry(self, coords: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        batch = coords.shape[:-1]
        return (
            np.broadcast_to(np.eye(2), (*batch, 2, 2)).copy(),
            np.zeros((*batch, 2, 2)),
            np.zeros((*batch, 2)),
        )

    def inverse(self, points: ArrayLike) -> NDArray[np.float64]:
        """``(x, y)`` of each point (the foot of its perpendicular)."""
        return check_finite_array(points, "points", 1)[..., :2].copy()


class Sphere(Surface):
    """Sphere ``ρ(cos u cos v, −cos u sin v, sin u)``, u latitude, v longitude (§9).

    ``M = diag(ρ, ρ cos u)``, ``K = I/ρ``, ``T = (0, −tan u / ρ)``; singular at the poles.

    Parameters
    ----------
    radius : float
        ρ, positive.

    """

    periodic = (False, True)

    def __init__(self, radius: float) -> None:
        self.radius = check_positive(radius, "radius")
        self.length_scale = self.radius

    def _parameters(self) -> str:
        return f"radius={self.radius!r}"

    @property
    def domain(self) -> Domain:
        """``(−π/2, π/2) × [−π, π)``."""
        return ((-np.pi / 2, np.pi / 2), (-np.pi, np.pi))

    def _derivatives(self, u: NDArray, v: NDArray) -> tuple[NDArray, ...]:
        r = self.radius
        cu, su, cv, sv = np.cos(u), np.sin(u), np.cos(v), np.sin(v)
        zero = np.zeros_like(u)
        point = r * np.stack([cu * cv, -cu * sv, su], -1)
        c_u = r * np.stack([-su * cv, su * sv, cu], -1)
        c_v = r * np.stack([-cu * sv, -cu * cv, zero], -1)
        c_uu = -point
        c_uv = r * np.stack([su * sv, su * cv, zero], -1)
        c_vv = r * np.stack([-cu * cv, cu * sv, zero], -1)
        return point, c_u, c_v, c_uu, c_uv, c_vv

    def _geometry(self, coords: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        r, u = self.radius, coords[..., 0]
        batch = coords.shape[:-1]
        metric = np.zeros((*batch, 2, 2))
        metric[..., 0, 0], metric[..., 1, 1] = r, r * np.cos(u)
        curvature = np.broadcast_to(np.eye(2) / r, (*batch, 2, 2)).copy()
        torsion = np.stack([np.zeros_like(u), -np.tan(u) / r], -1)
        return metric, curvature, torsion

    def inverse(self, points: ArrayLike) -> NDArray[np.float64]:
        """Latitude and longitude of the radial projection of each point."""
        p = check_finite_array(points, "points", 1)
        u = np.arcsin(np.clip(p[..., 2] / np.linalg.norm(p, axis=-1), -1.0, 1.0))
        return np.stack([u, np.arctan2(-p[..., 1], p[..., 0])], -1)


class Cylinder(Surface):
    """Cylinder ``(ρ cos u, ρ sin u, v)``: ``M = diag(ρ, 1)``, ``K = diag(1/ρ, 0)``, ``T = 0``.

    Parameters
    ----------
    radius : float
        ρ, positive.

    """

    periodic = (True, False)

    def __init__(self, radius: float) -> None:
        self.radius = check_positive(radius, "radius")
        self.length_scale = self.radius

    def _parameters(self) -> str:
        return f"radius={self.radius!r}"

    @property
    def domain(self) -> Domain:
        """``[−π, π) × ℝ``."""
        return ((-np.pi, np.pi), (-np.inf, np.inf))

    def _derivatives(self, u: NDArray, v: NDArray) -> tuple[NDArray, ...]:
        r = self.radius
        cu, su = np.cos(u), np.sin(u)
        zero, one = np.zeros_like(u), np.ones_like(u)
        point = np.stack([r * cu, r * su, v], -1)
        c_u = np.stack([-r * su, r * cu, zero], -1)
        c_v = np.stack([zero, zero, one], -1)
        c_uu = np.stack([-r * cu, -r * su, zero], -1)
        nothing = np.zeros_like(point)
        return point, c_u, c_v, c_uu, nothing, nothing

    def _geometry(self, coords: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        batch = coords.shape[:-1]
        metric = np.zeros((*batch, 2, 2))
        metric[..., 0, 0], metric[..., 1, 1] = self.radius, 1.0
        curvature = np.zeros((*batch, 2, 2))
        curvature[..., 0, 0] = 1.0 / self.radius
        return metric, curvature, np.zeros((*batch, 2))

    def inverse(self, points: ArrayLike) -> NDArray[np.float64]:
        """Angle and height of each point."""
        p = check_finite_array(points, "points", 1)
        return np.stack([np.arctan2(p[..., 1], p[..., 0]), p[..., 2]], -1)


class Torus(Surface):
    """Torus ``((R + r cos v) cos u, (R + r cos v) sin u, r sin v)``, ``R > r``.

    ``M = diag(R + r cos v, r)``, ``K = diag(cos v / (R + r cos v), 1/r)``,
    ``T = (sin v / (R + r cos v), 0)``.

    Parameters
    ----------
    R : float
        Distance from the axis to the tube's centre line, positive.
    r : float
        Tube radius, positive and smaller than ``R`` (a ring torus).

    """

    periodic = (True, True)

    def __init__(self, R: float, r: float) -> None:
        self.R = check_positive(R, "R")
        self.r = check_positive(r, "r")
        if self.r >= self.R:
            raise InputError(f"r must be smaller than R for a ring torus, got R={R}, r={r}")
        self.length_scale = self.r

    def _parameters(self) -> str:
        return f"R={self.R!r}, r={self.r!r}"

    @property
    def domain(self) -> Domain:
        """``[−π, π)²``."""
        return ((-np.pi, np.pi), (-np.pi, np.pi))

    def _derivatives(self, u: NDArray, v: NDArray) -> tuple[NDArray, ...]:
        R, r = self.R, self.r
        cu, su, cv, sv = np.cos(u), np.sin(u), np.cos(v), np.sin(v)
        zero = np.zeros_like(u)
        ring = R + r * cv
        point = np.stack([ring * cu, ring * su, r * sv], -1)
        c_u = np.stack([-ring * su, ring * cu, zero], -1)
        c_v = np.stack([-r * sv * cu, -r * sv * su, r * cv], -1)
        c_uu = np.stack([-ring * cu, -ring * su, zero], -1)
        c_uv = np.stack([r * sv * su, -r * sv * cu, zero], -1)
        c_vv = np.stack([-r * cv * cu, -r * cv * su, -r * sv], -1)
        return point, c_u, c_v, c_uu, c_uv, c_vv

    def _geometry(self, coords: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        v = coords[..., 1]
        ring = self.R + self.r * np.cos(v)
        batch = coords.shape[:-1]
        metric = np.zeros((*batch, 2, 2))
        metric[..., 0, 0], metric[..., 1, 1] = ring, self.r
        curvature = np.zeros((*batch, 2, 2))
        curvature[..., 0, 0], curvature[..., 1, 1] = np.cos(v) / ring, 1.0 / self.r
        torsion = np.stack([np.sin(v) / ring, np.zeros_like(v)], -1)
        return metric, curvature, torsion

    def inverse(self, points: ArrayLike) -> NDArray[np.float64]:
        """Both angles of the nearest point on the torus."""
        p = check_finite_array(points, "points", 1)
        radial = np.hypot(p[..., 0], p[..., 1]) - self.R
        return np.stack([np.arctan2(p[..., 1], p[..., 0]), np.arctan2(p[..., 2], radial)], -1)


class Ellipsoid(Surface):
    """Ellipsoid ``(a cos u cos v, −b cos u sin v, c sin u)``; not orthogonal when a ≠ b.

    Its (M, K, T) come from the general formulas (upper-triangular M); singular at the poles.

    Parameters
    ----------
    a, b, c : float
        Semi-axes along x, y and z, positive.

    """

    periodic = (False, True)

    def __init__(self, a: float, b: float, c: float) -> None:
        self.a = check_positive(a, "a")
        self.b = check_positive(b, "b")
        self.c = check_positive(c, "c")
        self.length_scale = min(self.a, self.b, self.c)

    def _parameters(self) -> str:
        return f"a={self.a!r}, b={self.b!r}, c={self.c!r}"

    @property
    def domain(self) -> Domain:
        """``(−π/2, π/2) × [−π, π)``."""
        return ((-np.pi / 2, np.pi / 2), (-np.pi, np.pi))

    def _derivatives(self, u: NDArray, v: NDArray) -> tuple[NDArray, ...]:
        a, b, c = self.a, self.b, self.c
        cu, su, cv, sv = np.cos(u), np.sin(u), np.cos(v), np.sin(v)
        zero = np.zeros_like(u)
        point = np.stack([a * cu * cv, -b * cu * sv, c * su], -1)
        c_u = np.stack([-a * su * cv, b * su * sv, c * cu], -1)
        c_v = np.stack([-a * cu * sv, -b * cu * cv, zero], -1)
        c_uu = np.stack([-a * cu * cv, b * cu * sv, -c * su], -1)
        c_uv = np.stack([a * su * sv, b * su * cv, zero], -1)
        c_vv = np.stack([-a * cu * cv, b * cu * sv, zero], -1)
        return point, c_u, c_v, c_uu, c_uv, c_vv

    def inverse(self, points: ArrayLike) -> NDArray[np.float64]:
        """Chart coordinates of points on the ellipsoid (exact there), via the unit sphere."""
        p = check_finite_array(points, "points", 1)
        scaled = p / np.array([self.a, self.b, self.c])
        u = np.arcsin(np.clip(scaled[..., 2] / np.linalg.norm(scaled, axis=-1), -1.0, 1.0))
        return np.stack([u, np.arctan2(-scaled[..., 1], scaled[..., 0])], -1)


class Parametric(Surface):
    """A surface from sympy expressions ``(x(u, v), y(u, v), z(u, v))``, derivatives symbolic.

    Parameters
    ----------
    expr_xyz : sequence of three sympy expressions
        ``x(u, v), y(u, v), z(u, v)``, oriented so that ``c_u × c_v`` points outward (§9).
    symbols : (sympy.Symbol, sympy.Symbol)
        The chart coordinates ``(u, v)``.
    domain : ((float, float), (float, float))
        ``((u_min, u_max), (v_min, v_max))``.
    periodic : (bool, bool)
        Which coordinates wrap into ``[−π, π)`` (default: neither).
    length_scale : float
        A length of the surface, for detecting singular charts (default 1).

    Raises
    ------
    MissingExtraError
        Without sympy (the ``symbolic`` extra).
    InputError
        Unless there are three expressions and two symbols.

    """

    def __init__(
        self,
        expr_xyz: Sequence,
        symbols: Sequence,
        domain: Domain,
        periodic: tuple[bool, bool] = (False, False),
        length_scale: float = 1.0,
    ) -> None:
        try:
            import sympy
        except ImportError as exc:
            raise MissingExtraError("symbolic", "sympy", "Parametric surfaces") from exc
        if len(expr_xyz) != 3 or len(symbols) != 2:
            raise InputError("expr_xyz needs three expressions and symbols two (u, v)")
        u, v = symbols
        self.expr_xyz, self.symbols = tuple(expr_xyz), (u, v)
        point = sympy.Matrix(list(expr_xyz))
        derivatives = [
            point,
            point.diff(u),
            point.diff(v),
            point.diff(u, 2),
            point.diff(u).diff(v),
            point.diff(v, 2),
        ]
        self._functions = [sympy.lambdify((u, v), list(d), "numpy") for d in derivatives]
        self._domain = (tuple(map(float, domain[0])), tuple(map(float, domain[1])))
        self.periodic = tuple(bool(p) for p in periodic)
        self.length_scale = check_positive(length_scale, "length_scale")

    def _parameters(self) -> str:
        xyz = ", ".join(str(e) for e in self.expr_xyz)
        u, v = self.symbols
        return (
            f"[{xyz}], ({u}, {v}), domain={self._domain!r}, periodic={self.periodic!r}, "
            f"length_scale={self.length_scale!r}"
        )

    @property
    def domain(self) -> Domain:
        """As given."""
        return self._domain

    def _derivatives(self, u: NDArray, v: NDArray) -> tuple[NDArray, ...]:
        out = []
        for function in self._functions:
            parts = [np.broadcast_to(np.asarray(c, dtype=float), u.shape) for c in function(u, v)]
            out.append(np.stack(parts, -1))
        return tuple(out)
