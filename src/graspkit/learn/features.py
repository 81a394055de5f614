r"""Per-contact features of a grasp for the learned surrogate (docs/conventions.md §16).

Each contact i of a grasp becomes the row

.. math:: x_i = \big(\hat p_i,\ n_i,\ \mu_i,\ \gamma_i / \lambda,\ e_{\text{model}(i)}\big),
          \qquad \hat p_i = (p_i - c) / \lambda, \qquad \lambda = \max_j \|p_j - c\|

with ``c`` the grasp's centre (the torque reference, the centre of mass in a dataset), ``n_i``
the inward unit normal, ``μ_i`` and ``γ_i`` the friction parameters of its model (0 where the
model has none) and ``e`` a one-hot code of the model's kind. ``λ`` is the default torque scale
of :func:`graspkit.statics.quality.epsilon` (docs/conventions.md §8): scaling a grasp by ``s``
about ``c`` scales every length, λ included, so ε at the default scale is a function of these
features alone, and so is force closure. Only numpy here; the network that reads the rows is
:mod:`graspkit.learn.network`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.statics.contact import (
    ContactModel,
    EllipticSoftFinger,
    Frictionless,
    HardFinger,
    SoftFinger,
)
from graspkit.statics.grasp import Grasp

KINDS: tuple[type[ContactModel], ...] = (Frictionless, HardFinger, SoftFinger, EllipticSoftFinger)
"""Contact model kinds, in the order of the one-hot code."""

GEOMETRY = 6
"""Leading columns of a contact's row: the scaled position (3) and the normal (3)."""

SCALARS = ("mu", "gamma_over_scale", *(f"is_{kind.__name__}" for kind in KINDS))
"""Names of the columns after the geometry: rotation-invariant scalars of the contact."""

WIDTH = GEOMETRY + len(SCALARS)
"""Columns of a contact's row."""

SPEC = {
    "version": 1,
    "columns": ["px", "py", "pz", "nx", "ny", "nz", *SCALARS],
    "scale": "largest distance from the grasp's centre to a contact (default torque scale)",
    "frame": "object frame, positions relative to the grasp's centre",
}
"""What a saved model records of its input, and refuses to load if it differs."""


def model_scalars(models: tuple[ContactModel, ...]) -> NDArray[np.float64]:
    """The scalar columns of each contact model, γ not yet divided by the scale.

    Parameters
    ----------
    models : tuple of ContactModel
        One per contact.

    Returns
    -------
    ndarray, shape (k, len(SCALARS))
        ``μ``, ``γ`` and the one-hot kind of each model.

    Raises
    ------
    InputError
        For a model kind the network was not built for.

    """
    rows = np.zeros((len(models), len(SCALARS)))
    for i, model in enumerate(models):
        if type(model) not in KINDS:
            raise InputError(
                f"grasp: contact {i} has model {model!r}; the learned model knows "
                f"{', '.join(kind.__name__ for kind in KINDS)}"
            )
        rows[i, 0] = getattr(model, "mu", 0.0)
        rows[i, 1] = getattr(model, "gamma", 0.0)
        rows[i, 2 + KINDS.index(type(model))] = 1.0
    return rows


def contact_columns(
    positions: NDArray[np.float64],
    normals: NDArray[np.float64],
    center: NDArray[np.float64],
    scalars: NDArray[np.float64],
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """The features of a batch of grasps as columns, the batch last (docs/conventions.md §16).

    The layout the network computes in (:mod:`graspkit.learn.network`): ``geometry[:, i, b]``
    and ``scalars[:, i, b]`` make up the row of contact ``i`` of grasp ``b`` (the batch
    flattened).

    Parameters
    ----------
    positions, normals : ndarray, shape (..., k, 3)
        Contact points and inward unit normals in the object frame.
    center : ndarray, shape (..., 3)
        The grasps' centres (torque reference points).
    scalars : ndarray, shape (k, len(SCALARS)) or (..., k, len(SCALARS))
        :func:`model_scalars` of the contacts (γ in metres).

    Returns
    -------
    geometry : ndarray of float32, shape (GEOMETRY, k, N)
        ``p̂`` and ``n`` of each contact; ``N`` the number of grasps.
    scalars : ndarray of float32, shape (len(SCALARS), k, N) or (len(SCALARS), k, 1)
        The scalar columns, γ divided by the scale λ; one column for the whole batch where they
        are the same in every grasp (every γ is 0 and ``scalars`` has no batch axes).

    Raises
    ------
    InputError
        For a grasp whose contacts all sit at its centre (λ = 0: no scale).

    """
    k = positions.shape[-2]
    flat = positions.reshape(-1, k, 3)
    geometry = np.empty((GEOMETRY, k, flat.shape[0]), dtype=np.float32)
    p = geometry[:3]  # the transposing copy reads the positions once, straight into float32
    centers = np.broadcast_to(center, (*positions.shape[:-2], 3)).reshape(-1, 3)
    np.subtract(flat.transpose(2, 1, 0), centers.T[:, None], out=p, casting="same_kind")
    scale = np.sqrt(np.einsum("ckn,ckn->kn", p, p).max(axis=0, initial=0.0))
    if np.any(scale <= 0.0):
        raise InputError("grasp: every contact is at the centre, so there is no torque scale")
    p /= scale
    # normals are often a strided view (a column of the contact frames): one sequential pass
    # into float32 first, then the transposing copy (measured 1.2 against 2.1 ms, 32,000 grasps)
    directions = np.broadcast_to(normals, positions.shape).reshape(-1, k, 3).astype(np.float32)
    geometry[3:] = directions.transpose(2, 1, 0)
    if scalars.ndim == 2 and not np.any(scalars[:, 1]):
        return geometry, np.ascontiguousarray(scalars.T[:, :, None], dtype=np.float32)
    wide = np.broadcast_to(scalars, (*positions.shape[:-1], len(SCALARS)))
    columns = np.array(wide.reshape(-1, k, len(SCALARS)).transpose(2, 1, 0), np.float32, order="C")
    columns[1] /= scale
    return geometry, columns


def contact_rows(
    positions: NDArray[np.float64],
    normals: NDArray[np.float64],
    center: NDArray[np.float64],
    scalars: NDArray[np.float64],
) -> NDArray[np.float32]:
    """The feature rows of a batch of grasps: :func:`contact_columns` with the batch first.

    Parameters
    ----------
    positions, normals, center, scalars : ndarray
        As for :func:`contact_columns`.

    Returns
    -------
    ndarray of float32, shape (..., k, WIDTH)
        The rows (docs/conventions.md §16); γ divided by the scale λ.

    Raises
    ------
    InputError
        For a grasp whose contacts all sit at its centre (λ = 0: no scale).

    """
    geometry, columns = contact_columns(positions, normals, center, scalars)
    wide = np.broadcast_to(columns, (len(SCALARS), *geometry.shape[1:]))
    rows = np.concatenate([geometry, wide]).transpose(2, 1, 0)
    return rows.reshape(*positions.shape[:-1], WIDTH)


def _checked(grasp: Grasp) -> Grasp:
    if not isinstance(grasp, Grasp):
        raise InputError(f"grasp must be a graspkit Grasp, got {type(grasp).__name__}")
    if grasp.planar:
        raise InputError("grasp: the learned model is for 3-D grasps, got a planar one")
    return grasp


def grasp_rows(grasp: Grasp) -> NDArray[np.float32]:
    """The feature rows of a :class:`~graspkit.Grasp` (single or batched, 3-D).

    Parameters
    ----------
    grasp : Grasp
        Point contacts with their models.

    Returns
    -------
    ndarray of float32, shape (*grasp.batch_shape, k, WIDTH)

    Raises
    ------
    InputError
        For a planar grasp, an unknown model kind, or contacts all at the centre.

    """
    g = _checked(grasp)
    return contact_rows(g.positions, g.normals, g.center, model_scalars(g.models))


def grasp_inputs(
    grasp: Grasp,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """What :func:`contact_columns` takes of a grasp, the batch flattened.

    Parameters
    ----------
    grasp : Grasp
        Point contacts with their models (single or batched, 3-D).

    Returns
    -------
    positions, normals : ndarray, shape (N, k, 3)
    center : ndarray, shape (N, 3)
    scalars : ndarray, shape (k, len(SCALARS))
        ``N = prod(grasp.batch_shape)``.

    Raises
    ------
    InputError
        For a planar grasp or an unknown model kind.

    """
    g = _checked(grasp)
    k = g.positions.shape[-2]
    positions = g.positions.reshape(-1, k, 3)
    normals = np.broadcast_to(g.normals, g.positions.shape).reshape(-1, k, 3)
    center = np.broadcast_to(g.center, (*g.positions.shape[:-2], 3)).reshape(-1, 3)
    return positions, normals, center, model_scalars(g.models)
