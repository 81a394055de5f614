"""Contact models: wrench basis B_i, friction cone FC_i, its generators and its dual cone.

Follows docs/conventions.md §3 (contact frames) and §4 (models and cones). The contact force
``x_i`` is expressed in the contact frame C_i, whose z axis is the normal pointing into the
object. Its components are

============================  ==========  ===================================================
model                         ``x_i``     cone ``FC_i``
============================  ==========  ===================================================
:class:`Frictionless`         (x_n,)      x_n ≥ 0
:class:`HardFinger`           (x, y, n)   ‖(x₁, x₂)‖ ≤ μ x₃
:class:`SoftFinger`           (x, y, n,   ‖(x₁, x₂)‖ ≤ μ x₃ and |x₄| ≤ γ x₃
                              τ_n)
:class:`EllipticSoftFinger`   same        ‖(x₁/μ, x₂/μ, x₄/γ)‖ ≤ x₃
============================  ==========  ===================================================

In a planar grasp (2-D points) a contact frame has columns (t, n); a hard finger's force is
(x_t, x_n) with |x_t| ≤ μ x_n, a frictionless one's is (x_n,). Soft fingers have no planar form.

``B_i`` is a selection of columns of the contact's wrench transform ``Ad_{g_{oc}⁻¹}ᵀ``, so models
describe it by :meth:`ContactModel.columns`. A coefficient of zero (μ = 0 or γ = 0) forces the
matching components to zero; margins then measure the relative interior of the cone.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.statics._cones import ConeRows, rows_from_pairs, slice_support, soft_rows
from graspkit.tolerances import INRADIUS_RTOL
from graspkit.validation import check_nonnegative, check_positive_int

MIN_EDGES = 3
"""The fewest edges a linearised 3-D cone may have: fewer span no open set."""


class ContactModel(ABC):
    """A contact model: which wrenches a contact transmits and its friction cone.

    The one interface every part of graspkit uses to ask a model what it is (the way jaxlie's
    ``MatrixLieGroup`` is the one interface of its groups): its wrench basis (:meth:`columns`),
    its cone (:meth:`generators`, :meth:`cone_rows`, :meth:`dual_margin`,
    :meth:`slice_terms`, :meth:`support`, :meth:`pyramid_scale`), its friction
    (:attr:`frictional`, :meth:`with_mu`, :meth:`least_closing_mu`), its MuJoCo contact
    (:meth:`mujoco_contact`) and its names (:attr:`name`, :meth:`describe`). Code outside this
    module never tests a model's concrete class; a new model implements these methods and is
    added to :data:`MODEL_NAMES` through :func:`contact_model`.
    """

    name: ClassVar[str]
    """The model's name as spec files, reports and the command line spell it."""

    frictional: ClassVar[bool] = True
    """Whether the model has a tangential friction coefficient μ (all but frictionless)."""

    @abstractmethod
    def columns(self, planar: bool) -> tuple[int, ...]:
        """Columns of ``Ad_{g_{oc}⁻¹}ᵀ`` kept by ``B_i`` (docs/conventions.md §4, §5).

        Parameters
        ----------
        planar : bool
            Whether the grasp is planar (3 wrench columns) or spatial (6).

        Returns
        -------
        tuple of int
            The kept columns, in the order of the force components ``x_i``.

        Raises
        ------
        InputError
            For a model without a planar form, when ``planar`` is true.

        """

    @abstractmethod
    def generators(self, edges: int, planar: bool) -> NDArray[np.float64]:
        """Generators of the linearised cone at unit normal force, on the exact cone (§4).

        Parameters
        ----------
        edges : int
            Edges of the linearised cone (at least :data:`MIN_EDGES`; planar cones are exact).
        planar : bool
            Whether the grasp is planar.

        Returns
        -------
        ndarray, shape (m_i, n_generators)

        Raises
        ------
        InputError
            For invalid ``edges``, or a planar grasp of a model without a planar form.

        """

    @abstractmethod
    def cone_rows(self, planar: bool) -> ConeRows:
        """The cone, shrunk by a margin ``d``, as conic constraints (docs/conventions.md §4).

        Parameters
        ----------
        planar : bool
            Whether the grasp is planar.

        Returns
        -------
        ConeRows

        """

    @abstractmethod
    def dual_margin(self, y: NDArray[np.float64], planar: bool) -> NDArray[np.float64]:
        """A number that is ``≥ 0`` exactly when ``y`` lies in the dual cone ``FC_i*`` (§4).

        Parameters
        ----------
        y : ndarray, shape (..., m_i)
            Covectors on this contact's force components.
        planar : bool
            Whether the grasp is planar.

        Returns
        -------
        ndarray, shape (...)

        """

    @abstractmethod
    def slice_terms(
        self, planar: bool
    ) -> tuple[NDArray[np.float64], tuple[NDArray[np.float64], ...]]:
        r"""The cone's slice at unit normal force as a point plus a sum of ellipsoids (§8).

        .. math:: FC_i \cap \{x_n = 1\} = c + \textstyle\sum_b A_b^T B_b, \qquad
                  h_i(y) = y^T c + \textstyle\sum_b \|A_b y\|

        with ``B_b`` unit balls: a hard finger's disk is one term, a soft finger's cylinder
        a disk plus a segment, the elliptic cone's ellipsoid one term. :meth:`support` and
        the wrench-space supports (:mod:`graspkit.statics.support`) are built from these.

        Parameters
        ----------
        planar : bool
            Whether the grasp is planar.

        Returns
        -------
        center : ndarray, shape (m_i,)
            ``c``: the unit normal force.
        terms : tuple of ndarray, each shape (r_b, m_i)
            The matrices ``A_b`` (none for a frictionless contact; zero rows where μ or γ is 0).

        """

    def support(
        self, y: NDArray[np.float64], planar: bool
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        r"""Support function of the cone's slice at unit normal force, with a maximiser.

        .. math:: h_i(y) = \max \{ y^T x : x \in FC_i,\ x_n = 1 \}
                  = y^T c + \textstyle\sum_b \|A_b y\|, \qquad
                  x = c + \textstyle\sum_b A_b^T A_b y / \|A_b y\|

        from :meth:`slice_terms` (docs/conventions.md §8); a term with ``A_b y = 0`` adds
        nothing to ``x``.

        Parameters
        ----------
        y : ndarray, shape (..., m_i)
            Covectors on this contact's force components.
        planar : bool
            Whether the grasp is planar.

        Returns
        -------
        value : ndarray, shape (...)
            ``h_i(y)``.
        force : ndarray, shape (..., m_i)
            A force ``x`` of the slice with ``yᵀx = h_i(y)``.

        """
        center, terms = self.slice_terms(planar)
        return slice_support(center, terms, y)

    @abstractmethod
    def with_mu(self, mu: float) -> ContactModel:
        """The same kind of model with friction coefficient ``mu``; other coefficients kept.

        Parameters
        ----------
        mu : float
            The new friction coefficient, ≥ 0 (ignored by frictionless contacts).

        Returns
        -------
        ContactModel

        """

    @abstractmethod
    def least_closing_mu(
        self, x: NDArray[np.float64], planar: bool, margin: float = 0.0
    ) -> NDArray[np.float64]:
        r"""The least μ at which forces ``x`` keep ``margin`` in the μ-dependent cone constraints.

        Hard and soft fingers: ``(‖x_t‖ + τ) / x_n`` (from ``‖x_t‖ ≤ μ x_n − τ``); elliptic
        soft fingers: ``‖x_t‖ / √((x_n − τ)² − (x₄/γ)²)`` (from ``‖(x_t/μ, x₄/γ)‖ ≤ x_n − τ``);
        frictionless contacts: 0 (docs/conventions.md §4). ``inf`` where no μ is enough. The
        constraints that do not involve μ (``x_n ≥ τ``, ``|x₄| ≤ γ x_n − τ``) are left out.

        Parameters
        ----------
        x : ndarray, shape (..., m_i)
            The contact's force components.
        planar : bool
            Whether the grasp is planar.
        margin : float
            The margin τ ≥ 0.

        Returns
        -------
        ndarray, shape (...)

        """

    @abstractmethod
    def pyramid_scale(self, edges: int, planar: bool) -> NDArray[np.float64]:
        r"""Per force component, the factor that makes the inscribed pyramid circumscribed.

        The ``cone="linear"`` generators (:meth:`generators`) span a pyramid inscribed in the
        exact cone; multiplying their components by these factors gives one circumscribed
        about it (docs/conventions.md §4): ``1 / cos(π/k)`` on the tangential components of
        round cones (a regular k-gon of circumradius ``R`` has inradius ``R cos(π/k)``),
        ``1 / r`` on the ellipsoid's axes (``r`` the inradius of the hull of the unit
        generators), 1 where the generators are exact.

        Parameters
        ----------
        edges : int
            The number k of pyramid edges.
        planar : bool
            Whether the grasp is planar.

        Returns
        -------
        ndarray, shape (m_i,)

        """

    @abstractmethod
    def mujoco_contact(self) -> tuple[int, tuple[float, float, float, float, float]]:
        """MuJoCo's contact dimension ``condim`` and friction ``(μ, μ, γ, 0, 0)`` for this model.

        Returns
        -------
        int
            1 (frictionless), 3 (sliding friction) or 4 (sliding and torsional).
        tuple of 5 floats
            Sliding, sliding, torsional, rolling, rolling coefficients.

        """

    @abstractmethod
    def describe(self) -> str:
        """A short human-readable name with coefficients, for reports.

        Returns
        -------
        str
            Such as ``"hard finger (mu = 0.5)"``.

        """

    def size(self, planar: bool) -> int:
        """The number ``m_i`` of force components the contact transmits.

        Parameters
        ----------
        planar : bool
            Whether the grasp is planar.

        Returns
        -------
        int

        """
        return len(self.columns(planar))

    def normal_index(self, planar: bool) -> int:
        """Index of the normal-force component within ``x_i`` (docs/conventions.md §3).

        Parameters
        ----------
        planar : bool
            Whether the grasp is planar.

        Returns
        -------
        int

        """
        return self.columns(planar).index(1 if planar else 2)


def _planar_only_frictionless_or_hard(model: ContactModel, planar: bool) -> None:
    if planar:
        raise InputError(
            f"models: {type(model).__name__} has no planar form; "
            "planar grasps take Frictionless or HardFinger"
        )


def _edge_angles(edges: int) -> NDArray[np.float64]:
    """Angles ``2πj/k`` of the k edges of an inscribed pyramid."""
    edges = check_positive_int(edges, "edges", MIN_EDGES)
    return 2.0 * np.pi * np.arange(edges) / edges


@dataclass(frozen=True)
class Frictionless(ContactModel):
    """Frictionless point contact: only a pushing normal force, ``B_i = e₃``, ``x ≥ 0``."""

    name: ClassVar[str] = "frictionless"
    frictional: ClassVar[bool] = False

    def columns(self, planar: bool) -> tuple[int, ...]:
        """The normal-force column."""
        return (1,) if planar else (2,)

    def generators(self, edges: int, planar: bool) -> NDArray[np.float64]:
        """The single generator: unit normal force."""
        return np.ones((1, 1))

    def cone_rows(self, planar: bool) -> ConeRows:
        """``x_n − d ≥ 0``."""
        return ConeRows(size=1, nonneg=np.ones((1, 1)), nonneg_margin=np.ones(1))

    def dual_margin(self, y: NDArray[np.float64], planar: bool) -> NDArray[np.float64]:
        """``y_n``: the cone is self-dual."""
        return y[..., 0]

    def slice_terms(self, planar: bool) -> tuple[NDArray[np.float64], tuple]:
        """The slice is the single point ``x_n = 1``."""
        return np.ones(1), ()

    def with_mu(self, mu: float) -> ContactModel:
        """Itself: a frictionless contact has no μ."""
        return self

    def least_closing_mu(
        self, x: NDArray[np.float64], planar: bool, margin: float = 0.0
    ) -> NDArray[np.float64]:
        """0: no constraint involves μ."""
        return np.zeros(np.shape(x)[:-1])

    def pyramid_scale(self, edges: int, planar: bool) -> NDArray[np.float64]:
        """1: the single generator is exact."""
        return np.ones(1)

    def mujoco_contact(self) -> tuple[int, tuple[float, float, float, float, float]]:
        """``condim = 1``, no friction."""
        return 1, (0.0, 0.0, 0.0, 0.0, 0.0)

    def describe(self) -> str:
        """Name for reports."""
        return "frictionless"


@dataclass(frozen=True)
class _CoulombContact(ContactModel, ABC):
    """A contact with Coulomb friction coefficient ``mu`` on its tangential force."""

    mu: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "mu", check_nonnegative(self.mu, "mu"))

    def with_mu(self, mu: float) -> ContactModel:
        """The same model with friction coefficient ``mu``."""
        return replace(self, mu=mu)

    def least_closing_mu(
        self, x: NDArray[np.float64], planar: bool, margin: float = 0.0
    ) -> NDArray[np.float64]:
        """``(‖x_t‖ + τ) / x_n``, inf where ``x_n ≤ 0``."""
        tangential = np.linalg.norm(x[..., : 1 if planar else 2], axis=-1)
        normal = x[..., self.normal_index(planar)]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(normal > 0.0, (tangential + margin) / normal, np.inf)

    def pyramid_scale(self, edges: int, planar: bool) -> NDArray[np.float64]:
        """``1 / cos(π/k)`` on the tangential components in 3-D; the planar edges are exact."""
        factors = np.ones(self.size(planar))
        if not planar:
            factors[:2] = 1.0 / np.cos(np.pi / check_positive_int(edges, "edges", MIN_EDGES))
        return factors


@dataclass(frozen=True)
class HardFinger(_CoulombContact):
    """Point contact with Coulomb friction coefficient ``mu``: ``‖(x₁, x₂)‖ ≤ μ x₃``.

    ``B_i = [I₃; 0]`` (docs/conventions.md §4). In the plane the force is ``(x_t, x_n)``.
    """

    name: ClassVar[str] = "hard"

    def mujoco_contact(self) -> tuple[int, tuple[float, float, float, float, float]]:
        """``condim = 3``: sliding friction μ."""
        return 3, (self.mu, self.mu, 0.0, 0.0, 0.0)

    def columns(self, planar: bool) -> tuple[int, ...]:
        """The force columns."""
        return (0, 1) if planar else (0, 1, 2)

    def generators(self, edges: int, planar: bool) -> NDArray[np.float64]:
        """Edges ``(μ cos 2πj/k, μ sin 2πj/k, 1)``; in the plane the exact edges ``(±μ, 1)``."""
        if planar:
            return np.array([[self.mu, -self.mu], [1.0, 1.0]])
        angles = _edge_angles(edges)
        return np.stack([self.mu * np.cos(angles), self.mu * np.sin(angles), np.ones_like(angles)])

    def cone_rows(self, planar: bool) -> ConeRows:
        """``‖x_t‖ ≤ μ x_n − d``; with μ = 0, ``x_t = 0`` and ``x_n ≥ d``."""
        if planar:
            if self.mu == 0.0:
                return ConeRows(
                    2, zero=(0,), nonneg=np.array([[0.0, 1.0]]), nonneg_margin=np.ones(1)
                )
            matrix, margin = rows_from_pairs(2, [([-1.0, self.mu], 1.0), ([1.0, self.mu], 1.0)])
            return ConeRows(2, nonneg=matrix, nonneg_margin=margin)
        if self.mu == 0.0:
            return ConeRows(
                3, zero=(0, 1), nonneg=np.array([[0.0, 0.0, 1.0]]), nonneg_margin=np.ones(1)
            )
        soc = np.array([[0.0, 0.0, self.mu], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        return ConeRows(3, socs=((soc, np.array([1.0, 0.0, 0.0])),))

    def dual_margin(self, y: NDArray[np.float64], planar: bool) -> NDArray[np.float64]:
        """``y_n − μ ‖y_t‖``: the dual of a friction cone of coefficient μ has coefficient 1/μ."""
        if planar:
            return y[..., 1] - self.mu * np.abs(y[..., 0])
        return y[..., 2] - self.mu * np.linalg.norm(y[..., :2], axis=-1)

    def slice_terms(self, planar: bool) -> tuple[NDArray[np.float64], tuple]:
        """The disk ``‖x_t‖ ≤ μ`` at ``x_n = 1`` (in the plane the segment ``|x_t| ≤ μ``)."""
        size = 2 if planar else 3
        center = np.zeros(size)
        center[-1] = 1.0
        return center, (self.mu * np.eye(size)[:-1],)

    def describe(self) -> str:
        """Name for reports."""
        return f"hard finger (mu = {self.mu:g})"


@dataclass(frozen=True)
class _TorsionalContact(_CoulombContact, ABC):
    """A soft contact: friction ``mu`` and torsional friction ``gamma`` (a length, in m).

    ``B_i = [[I₃, 0], [0, e₃]]``: the force and the moment about the normal
    (docs/conventions.md §4).
    """

    gamma: float

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "gamma", check_nonnegative(self.gamma, "gamma"))

    def columns(self, planar: bool) -> tuple[int, ...]:
        """The force columns and the moment about the normal."""
        _planar_only_frictionless_or_hard(self, planar)
        return (0, 1, 2, 5)

    def mujoco_contact(self) -> tuple[int, tuple[float, float, float, float, float]]:
        """``condim = 4``: sliding friction μ and torsional friction γ."""
        return 4, (self.mu, self.mu, self.gamma, 0.0, 0.0)


@dataclass(frozen=True)
class SoftFinger(_TorsionalContact):
    """Soft finger (MLS): friction ``mu`` and torsional friction ``gamma`` (a length).

    ``FC_i``: ``‖(x₁, x₂)‖ ≤ μ x₃`` and ``|x₄| ≤ γ x₃`` (docs/conventions.md §4). For a contact
    disk of radius a under uniform pressure, γ = (2/3) μ a.
    """

    name: ClassVar[str] = "soft"

    def generators(self, edges: int, planar: bool) -> NDArray[np.float64]:
        """Each pyramid edge ``(μ cos, μ sin, 1)`` combined with torsion ``±γ``: 2k generators."""
        _planar_only_frictionless_or_hard(self, planar)
        angles = np.repeat(_edge_angles(edges), 2)
        torsion = np.tile([self.gamma, -self.gamma], angles.size // 2)
        return np.stack(
            [self.mu * np.cos(angles), self.mu * np.sin(angles), np.ones_like(angles), torsion]
        )

    def cone_rows(self, planar: bool) -> ConeRows:
        """``‖x_t‖ ≤ μ x_n − d`` and ``|x₄| ≤ γ x_n − d``."""
        _planar_only_frictionless_or_hard(self, planar)
        return soft_rows(self.mu, self.gamma, elliptic=False)

    def dual_margin(self, y: NDArray[np.float64], planar: bool) -> NDArray[np.float64]:
        """``y₃ − μ ‖(y₁, y₂)‖ − γ |y₄|``, the dual of a product of a cone and an interval."""
        return (
            y[..., 2]
            - self.mu * np.linalg.norm(y[..., :2], axis=-1)
            - self.gamma * np.abs(y[..., 3])
        )

    def slice_terms(self, planar: bool) -> tuple[NDArray[np.float64], tuple]:
        """The cylinder: the disk ``‖x_t‖ ≤ μ`` plus the segment ``|x₄| ≤ γ``."""
        _planar_only_frictionless_or_hard(self, planar)
        axes = np.eye(4)
        return axes[2], (self.mu * axes[:2], self.gamma * axes[3:])

    def describe(self) -> str:
        """Name for reports."""
        return f"soft finger (mu = {self.mu:g}, gamma = {self.gamma:g} m)"


@dataclass(frozen=True)
class EllipticSoftFinger(_TorsionalContact):
    """Soft finger with the elliptic cone ``‖(x₁/μ, x₂/μ, x₄/γ)‖ ≤ x₃`` (docs/conventions.md §4).

    The margin of this model is measured in normal-force units: ``‖(x₁/μ, x₂/μ, x₄/γ)‖ ≤ x₃ − d``.
    """

    name: ClassVar[str] = "elliptic"

    def least_closing_mu(
        self, x: NDArray[np.float64], planar: bool, margin: float = 0.0
    ) -> NDArray[np.float64]:
        """``‖x_t‖ / √((x_n − τ)² − (x₄/γ)²)``, inf where the root is not real and positive.

        With γ = 0 the cone is the soft finger's, and so is the answer.
        """
        if self.gamma == 0.0:
            return super().least_closing_mu(x, planar, margin)
        tangential = np.linalg.norm(x[..., :2], axis=-1)
        normal = x[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            room = (normal - margin) ** 2 - (x[..., 3] / self.gamma) ** 2
            return np.where((normal > margin) & (room > 0.0), tangential / np.sqrt(room), np.inf)

    def pyramid_scale(self, edges: int, planar: bool) -> NDArray[np.float64]:
        """``1 / r`` on ``(x₁, x₂, x₄)``, ``r`` the inradius of the unit generators' hull."""
        _planar_only_frictionless_or_hard(self, planar)
        factors = np.ones(4)
        factors[[0, 1, 3]] = 1.0 / _sphere_inradius(check_positive_int(edges, "edges", MIN_EDGES))
        return factors

    def generators(self, edges: int, planar: bool) -> NDArray[np.float64]:
        """Points ``(μ sin s cos t, μ sin s sin t, 1, γ cos s)`` on the ellipsoid's boundary.

        ``t`` runs over the k edge angles and ``s`` over ``πi/n`` for ``i = 0..n`` with
        ``n = 2 max(1, k // 4)`` (so the equator ``s = π/2`` is included); the poles ``s = 0, π``
        appear once each.
        """
        _planar_only_frictionless_or_hard(self, planar)
        angles = _edge_angles(edges)
        rings = 2 * max(1, angles.size // 4)
        polar = np.pi * np.arange(1, rings) / rings
        s, t = (a.ravel() for a in np.meshgrid(polar, angles, indexing="ij"))
        s = np.concatenate([[0.0], s, [np.pi]])
        t = np.concatenate([[0.0], t, [0.0]])
        return np.stack(
            [
                self.mu * np.sin(s) * np.cos(t),
                self.mu * np.sin(s) * np.sin(t),
                np.ones_like(s),
                self.gamma * np.cos(s),
            ]
        )

    def cone_rows(self, planar: bool) -> ConeRows:
        """``‖(x₁/μ, x₂/μ, x₄/γ)‖ ≤ x₃ − d`` (the MLS rows when μ or γ is zero)."""
        _planar_only_frictionless_or_hard(self, planar)
        return soft_rows(self.mu, self.gamma, elliptic=True)

    def dual_margin(self, y: NDArray[np.float64], planar: bool) -> NDArray[np.float64]:
        """``y₃ − ‖(μ y₁, μ y₂, γ y₄)‖``: the dual ellipsoidal cone."""
        scaled = np.stack([self.mu * y[..., 0], self.mu * y[..., 1], self.gamma * y[..., 3]], -1)
        return y[..., 2] - np.linalg.norm(scaled, axis=-1)

    def slice_terms(self, planar: bool) -> tuple[NDArray[np.float64], tuple]:
        """The ellipsoid ``‖(x₁/μ, x₂/μ, x₄/γ)‖ ≤ 1``: one term ``A = diag(μ, μ, γ)``."""
        _planar_only_frictionless_or_hard(self, planar)
        axes = np.eye(4)
        return axes[2], (np.diag([self.mu, self.mu, self.gamma]) @ axes[[0, 1, 3]],)

    def describe(self) -> str:
        """Name for reports."""
        return f"elliptic soft finger (mu = {self.mu:g}, gamma = {self.gamma:g} m)"


@lru_cache(maxsize=8)
def _sphere_inradius(edges: int) -> float:
    """Inradius of the hull of the elliptic generators' unit vectors (μ = γ = 1), by qhull.

    Shrunk by :data:`~graspkit.tolerances.INRADIUS_RTOL` so that rounding in qhull's offsets
    cannot overstate it.
    """
    from scipy.spatial import ConvexHull  # scipy loads only when an elliptic finger needs it

    points = EllipticSoftFinger(1.0, 1.0).generators(edges, planar=False)[[0, 1, 3]].T
    offsets = ConvexHull(points).equations[:, -1]
    return float(np.min(-offsets)) * (1.0 - INRADIUS_RTOL)


_MODELS: dict[str, type[ContactModel]] = {
    model.name: model for model in (Frictionless, HardFinger, SoftFinger, EllipticSoftFinger)
}
"""The registry: each model class by its :attr:`ContactModel.name`."""

MODEL_NAMES = tuple(_MODELS)
"""The names of the contact models, as spec files and the command line spell them."""


def contact_model(
    name: str, mu: float | None = None, gamma: float | None = None, where: str = "model"
) -> ContactModel:
    """The contact model called ``name`` (one of :data:`MODEL_NAMES`) with its coefficients.

    The one registry from names to models: every spec reader and command-line option uses it
    (docs/conventions.md §4).

    Parameters
    ----------
    name : str
        ``"frictionless"``, ``"hard"`` (:class:`HardFinger`), ``"soft"`` (:class:`SoftFinger`)
        or ``"elliptic"`` (:class:`EllipticSoftFinger`).
    mu, gamma : float, optional
        Friction and torsional friction coefficients; required by the models that have them.
    where : str
        How to name the field in error messages (e.g. ``"contacts[2]"``).

    Returns
    -------
    ContactModel

    Raises
    ------
    InputError
        If ``name`` is unknown, or a coefficient the model needs is missing or invalid.

    """
    if name not in MODEL_NAMES:
        raise InputError(
            f"{where}: unknown contact model {name!r}; one of {', '.join(MODEL_NAMES)}"
        )
    model = _MODELS[name]
    if not model.frictional:
        return model()
    if mu is None:
        raise InputError(f"{where}.mu: a {name} contact needs a friction coefficient `mu`")
    if not issubclass(model, _TorsionalContact):
        return model(mu)
    if gamma is None:
        raise InputError(f"{where}.gamma: a {name} contact needs a torsional coefficient `gamma`")
    return model(mu, gamma)
