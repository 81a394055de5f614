"""The grasp: contact frames and contact models on an object, the grasp map G and its wrenches.

docs/conventions.md §5:
``G_i = Ad_{g_{oc_i}⁻¹}ᵀ B_i = [[R_i, 0], [p̂_i R_i, R_i]] B_i`` and ``G = [G_1 … G_k]``, so
``F_o = G x`` is the wrench (force, torque about ``center``) that contact forces ``x`` apply to the
object. Normals point into the object. Arrays carry optional leading batch axes.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit.errors import InputError
from graspkit.geometry.spatial import wrench_transform
from graspkit.statics._torque_scale import divide_torques, torque_scales
from graspkit.statics.contact import ContactModel
from graspkit.tolerances import COORDINATE_LIMIT
from graspkit.validation import (
    check_finite_array,
    check_rotations,
    check_unit_vectors,
)


def check_grasp(value: object, name: str = "grasp") -> Grasp:
    """Return ``value`` if it is a :class:`Grasp`, else raise an error naming ``name``.

    The statics fronts take grasps, not grasp maps: a matrix or ``None`` passed where a grasp
    belongs gets this one line instead of an ``AttributeError`` from deep inside.

    Raises
    ------
    InputError
        If ``value`` is not a :class:`Grasp`.

    """
    if not isinstance(value, Grasp):
        raise InputError(
            f"{name} must be a graspkit Grasp (Grasp(positions, rotations, models) or "
            f"Grasp.from_normals(positions, normals, models)), got {_described(value)}"
        )
    return value


def _described(value: object) -> str:
    """``None``, or the type of ``value`` with its shape when it has one."""
    if value is None:
        return "None"
    shape = getattr(value, "shape", None)
    return type(value).__name__ + (f" of shape {shape}" if shape is not None else "")


def _check_positions(positions: ArrayLike) -> NDArray[np.float64]:
    """Contact points ``(..., k, 3)`` or ``(..., k, 2)`` of finite float64 numbers."""
    points = check_finite_array(positions, "positions", min_ndim=2)
    if points.shape[-1] not in (2, 3):
        raise InputError(
            f"positions must have shape (..., k, 3) or (..., k, 2), got {points.shape}"
        )
    _check_magnitude(points, "positions")
    return points


def _check_magnitude(array: NDArray[np.float64], name: str) -> None:
    """Refuse coordinates beyond :data:`~graspkit.tolerances.COORDINATE_LIMIT`."""
    largest = float(np.max(np.abs(array), initial=0.0))
    if largest > COORDINATE_LIMIT:
        raise InputError(
            f"{name} reach {largest:.3g}, beyond {COORDINATE_LIMIT:.0e} where squared distances "
            "overflow float64; express them in a larger unit"
        )


def _check_models(
    models: ContactModel | Sequence[ContactModel], count: int, planar: bool
) -> tuple[ContactModel, ...]:
    """One model for every contact, or a sequence of ``count`` models."""
    if isinstance(models, ContactModel):
        result = (models,) * count
    else:
        try:
            result = tuple(models)
        except TypeError as exc:
            raise InputError(
                f"models must be a contact model or a sequence of them, got {models!r}"
            ) from exc
        if len(result) != count:
            raise InputError(
                f"models must hold one model per contact ({count}), got {len(result)}"
            )
    for index, model in enumerate(result):
        if not isinstance(model, ContactModel):
            raise InputError(f"models[{index}] must be a contact model, got {model!r}")
        model.columns(planar)  # raises for a model without a planar form
    return result


def frames_from_normals(normals: NDArray[np.float64]) -> NDArray[np.float64]:
    """Right-handed contact frames ``[x y z]`` with ``z`` the given unit normals.

    The tangent ``x`` is the world axis least aligned with the normal, projected onto the tangent
    plane and normalised; ``y = z × x``. In the plane the frame is ``[t n]`` with
    ``t = (n_y, −n_x)``. The choice is deterministic; any other choice rotates the tangential
    forces and leaves ``G x`` unchanged (docs/conventions.md §3).

    Parameters
    ----------
    normals : ndarray, shape (..., 3) or (..., 2)
        Unit inward normals.

    Returns
    -------
    ndarray, shape (..., 3, 3) or (..., 2, 2)
        Rotations whose last column is the normal.

    """
    if normals.shape[-1] == 2:
        tangents = np.stack([normals[..., 1], -normals[..., 0]], axis=-1)
        return np.stack([tangents, normals], axis=-1)
    axis = np.argmin(np.abs(normals), axis=-1)
    reference = np.eye(3)[axis]
    x = reference - np.sum(reference * normals, axis=-1, keepdims=True) * normals
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    y = np.cross(normals, x)
    return np.stack([x, y, normals], axis=-1)


class Grasp:
    """Contacts on an object: positions, contact frames, contact models and a torque centre.

    Parameters
    ----------
    positions : array_like, shape (..., k, 3) or (..., k, 2)
        Contact points in the object frame. Two coordinates make a planar grasp.
    rotations : array_like, shape (..., k, 3, 3) or (..., k, 2, 2)
        Contact frames ``R_{oc_i}`` as columns ``[x y z]`` (planar: ``[t n]``), with the last
        column the normal pointing **into** the object.
    models : ContactModel or sequence of ContactModel
        One model for all contacts, or one per contact. The same for every grasp of a batch.
    center : array_like, shape (..., 3) or (..., 2), optional
        Reference point of torques in the object frame; the origin when omitted.

    Raises
    ------
    InputError
        For non-finite numbers, wrong or mismatched shapes, non-orthonormal or left-handed frames,
        or a model without a planar form in a planar grasp.

    """

    def __init__(
        self,
        positions: ArrayLike,
        rotations: ArrayLike,
        models: ContactModel | Sequence[ContactModel],
        center: ArrayLike | None = None,
    ) -> None:
        points = _check_positions(positions)
        dim = points.shape[-1]
        count = points.shape[-2]
        if count < 1:
            raise InputError("positions must hold at least one contact")
        frames = check_rotations(rotations, "rotations", dim)
        if frames.ndim < 3 or frames.shape[-3] != count:
            raise InputError(
                f"rotations must have shape (..., {count}, {dim}, {dim}) to match positions "
                f"{points.shape}, got {frames.shape}"
            )
        origin = np.zeros(dim) if center is None else check_finite_array(center, "center", 1)
        if origin.shape[-1] != dim:
            raise InputError(f"center must have shape (..., {dim}), got {origin.shape}")
        _check_magnitude(origin, "center")
        try:
            batch = np.broadcast_shapes(points.shape[:-2], frames.shape[:-3], origin.shape[:-1])
        except ValueError as exc:
            raise InputError(
                f"batch shapes of positions {points.shape}, rotations {frames.shape} and "
                f"center {origin.shape} do not broadcast"
            ) from exc
        self._planar = dim == 2
        self._models = _check_models(models, count, self._planar)
        self._positions = np.broadcast_to(points, (*batch, count, dim))
        self._rotations = np.broadcast_to(frames, (*batch, count, dim, dim))
        self._center = np.broadcast_to(origin, (*batch, dim))

    @classmethod
    def from_normals(
        cls,
        positions: ArrayLike,
        normals: ArrayLike,
        models: ContactModel | Sequence[ContactModel],
        center: ArrayLike | None = None,
    ) -> Grasp:
        """Build a grasp from inward normals, tangents chosen by :func:`frames_from_normals`.

        Parameters
        ----------
        positions : array_like, shape (..., k, d)
            Contact points in the object frame.
        normals : array_like, shape (..., k, d)
            Normals pointing into the object (docs/conventions.md §3); normalised here.
        models : ContactModel or sequence of ContactModel
            One model for all contacts, or one per contact.
        center : array_like, shape (..., d), optional
            Reference point of torques; the origin when omitted.

        Returns
        -------
        Grasp

        Raises
        ------
        InputError
            For a zero normal, and everything the constructor refuses.

        """
        points = _check_positions(positions)
        unit = check_unit_vectors(normals, "normals")
        if unit.ndim < 2 or unit.shape[-2:] != points.shape[-2:]:
            raise InputError(
                f"normals must have shape (..., k, {points.shape[-1]}) like positions "
                f"{points.shape}, got {unit.shape}"
            )
        return cls(points, frames_from_normals(unit), models, center)

    # -- geometry ---------------------------------------------------------------------------

    @property
    def positions(self) -> NDArray[np.float64]:
        """Contact points, ``(..., k, d)``."""
        return self._positions

    @property
    def rotations(self) -> NDArray[np.float64]:
        """Contact frames, ``(..., k, d, d)``."""
        return self._rotations

    @property
    def normals(self) -> NDArray[np.float64]:
        """Inward unit normals ``rotations[..., :, -1]``, ``(..., k, d)``."""
        return self._rotations[..., -1]

    @property
    def center(self) -> NDArray[np.float64]:
        """Reference point of torques, ``(..., d)``."""
        return self._center

    @property
    def models(self) -> tuple[ContactModel, ...]:
        """One contact model per contact."""
        return self._models

    @property
    def planar(self) -> bool:
        """Whether the grasp lives in the plane (wrenches ``(f_x, f_y, τ_z)``)."""
        return self._planar

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Leading batch axes; ``()`` for a single grasp."""
        return self._center.shape[:-1]

    @property
    def num_contacts(self) -> int:
        """The number k of contacts."""
        return len(self._models)

    @property
    def wrench_dim(self) -> int:
        """The dimension p of object wrenches: 6 in 3-D, 3 in the plane."""
        return 3 if self._planar else 6

    @property
    def torque_rows(self) -> slice:
        """Rows of a wrench that hold torques: ``3:6`` in 3-D, ``2:3`` in the plane."""
        return slice(2, 3) if self._planar else slice(3, 6)

    @cached_property
    def sizes(self) -> tuple[int, ...]:
        """Force components ``m_i`` of each contact."""
        return tuple(m.size(self._planar) for m in self._models)

    @cached_property
    def offsets(self) -> tuple[int, ...]:
        """Start of each contact's block in the flat force vector (length k + 1)."""
        return (0, *np.cumsum(self.sizes).tolist())

    @cached_property
    def normal_components(self) -> NDArray[np.intp]:
        """Index of each contact's normal force in the flat force vector, ``(k,)``."""
        return np.array(
            [
                start + model.normal_index(self._planar)
                for start, model in zip(self.offsets[:-1], self._models, strict=True)
            ],
            dtype=np.intp,
        )

    # -- the grasp map ----------------------------------------------------------------------

    @cached_property
    def G(self) -> NDArray[np.float64]:
        """The grasp map ``G = [G_1 … G_k]``, ``(..., p, Σ m_i)`` (docs/conventions.md §5)."""
        relative = self._positions - self._center[..., None, :]
        transforms = np.swapaxes(wrench_transform(relative, self._rotations), -1, -2)
        contact = np.repeat(np.arange(self.num_contacts), self.sizes)
        column = np.concatenate([m.columns(self._planar) for m in self._models])
        return np.swapaxes(transforms[..., contact, column, :], -1, -2)

    def generator_matrix(self, edges: int = 8) -> NDArray[np.float64]:
        """Block-diagonal matrix ``S`` of cone generators at unit normal force.

        ``x = S λ`` with ``λ ≥ 0`` spans the linearised (inscribed) cones (docs/conventions.md
        §4).

        Parameters
        ----------
        edges : int
            Edges of the linearised cones.

        Returns
        -------
        ndarray, shape (Σ m_i, n_generators)

        Raises
        ------
        InputError
            For invalid ``edges``.

        """
        blocks = [m.generators(edges, self._planar) for m in self._models]
        out = np.zeros((sum(b.shape[0] for b in blocks), sum(b.shape[1] for b in blocks)))
        row = col = 0
        for block in blocks:
            out[row : row + block.shape[0], col : col + block.shape[1]] = block
            row, col = row + block.shape[0], col + block.shape[1]
        return out

    def generator_contacts(self, edges: int = 8) -> NDArray[np.intp]:
        """The contact each column of :meth:`generator_matrix` belongs to.

        Parameters
        ----------
        edges : int
            Edges of the linearised cones.

        Returns
        -------
        ndarray of int, shape (n_generators,)

        """
        counts = [m.generators(edges, self._planar).shape[1] for m in self._models]
        return np.repeat(np.arange(self.num_contacts), counts)

    def scaled_G(self, torque_scale: float | None = 1.0) -> NDArray[np.float64]:
        """``G`` with its torque rows divided by the torque scale λ (docs/conventions.md §8).

        Parameters
        ----------
        torque_scale : float or None
            λ, a positive length; ``None`` for the default per grasp, the largest distance
            from ``center`` to a contact.

        Returns
        -------
        ndarray, shape (..., p, Σ m_i)
            ``diag(1, 1/λ) G``.

        Raises
        ------
        InputError
            If ``torque_scale`` is not a positive number, or so far from the grasp's size that
            the scaled map would be rounding noise (see
            :data:`~graspkit.tolerances.TORQUE_SCALE_RATIO_LIMIT`).

        """
        return divide_torques(self, self.G, torque_scales(self, torque_scale))

    def primitive_wrenches(
        self, edges: int = 8, torque_scale: float | None = 1.0
    ) -> NDArray[np.float64]:
        """Primitive wrenches ``w_ij = G_i s_ij`` with torques divided by λ.

        ``s_ij`` are the generators of contact i's linearised cone at unit normal force
        (docs/conventions.md §4, §8).

        Parameters
        ----------
        edges : int
            Edges of the linearised cones.
        torque_scale : float or None
            λ, as for :meth:`scaled_G`.

        Returns
        -------
        ndarray, shape (..., p, n_generators)
            Columns ordered contact by contact as in :meth:`generator_matrix`.

        Raises
        ------
        InputError
            For invalid ``edges`` or ``torque_scale``.

        """
        return self.scaled_G(torque_scale) @ self.generator_matrix(edges)

    # -- batches ----------------------------------------------------------------------------

    def __getitem__(self, index: int | slice | tuple) -> Grasp:
        """Select grasps of the batch (indexing the batch axes only)."""
        if not self.batch_shape:
            raise InputError("a single grasp has no batch axes to index")
        centers = self._center[index]
        if centers.ndim == 0:
            raise InputError(f"index {index!r} selects inside a grasp, not among grasps")
        return Grasp(self._positions[index], self._rotations[index], self._models, centers)

    @classmethod
    def stack(cls, grasps: Sequence[Grasp]) -> Grasp:
        """One batch of grasps, stacked along a new first batch axis.

        Parameters
        ----------
        grasps : sequence of Grasp
            Grasps of the same batch shape, contact models and dimension (a batch holds one
            model per contact for all its grasps).

        Returns
        -------
        Grasp
            ``result[i]`` is ``grasps[i]``.

        Raises
        ------
        InputError
            For no grasps, or grasps whose models, dimension or batch shapes differ.

        """
        if not grasps:
            raise InputError("grasps: expected at least one grasp to stack")
        first = grasps[0]
        if any(g.models != first.models or g.planar != first.planar for g in grasps):
            raise InputError("grasps: a batch needs the same contact models in every grasp")
        if any(g.batch_shape != first.batch_shape for g in grasps):
            shapes = sorted({g.batch_shape for g in grasps})
            raise InputError(f"grasps: a stack needs one batch shape, got {shapes}")
        return cls(
            np.stack([g.positions for g in grasps]),
            np.stack([g.rotations for g in grasps]),
            first.models,
            np.stack([g.center for g in grasps]),
        )

    def with_models(self, models: ContactModel | Sequence[ContactModel]) -> Grasp:
        """The same contacts (and batch) with other contact models.

        The geometry was checked when this grasp was built and is shared, not copied or
        checked again; only ``models`` are checked, as the constructor checks them.

        Raises
        ------
        InputError
            For models the constructor refuses.

        """
        grasp = object.__new__(Grasp)
        grasp._planar = self._planar
        grasp._models = _check_models(models, self.num_contacts, self._planar)
        grasp._positions, grasp._rotations = self._positions, self._rotations
        grasp._center = self._center
        return grasp

    def __repr__(self) -> str:
        counts = Counter(model.describe() for model in self._models)
        models = ", ".join(
            kind if count == self.num_contacts else f"{count} x {kind}"
            for kind, count in counts.items()
        )
        plural = "contact" if self.num_contacts == 1 else "contacts"
        dim = "planar" if self._planar else "3-D"
        batch = f", batch shape {self.batch_shape}" if self.batch_shape else ""
        return f"Grasp({self.num_contacts} {plural}, {dim}, {models}{batch})"
