r"""The torque scale λ: the one place where torques are made commensurate with forces.

Wrenches mix forces (N) and torques (N·m). Before they are compared, torque components are
divided by a length λ (docs/conventions.md §8): wrench-space indices use the λ the caller gives,
or per grasp the default

.. math:: \lambda_0 = \max_i \|p_i - c\|,

the largest distance from the grasp's centre ``c`` to a contact (1 where every contact sits at
the centre). The closure and force programs divide by ``λ₀`` only to condition themselves; their
answers do not depend on it.

Every caller goes through :func:`default_torque_scale`, :func:`torque_scales`,
:func:`divide_torques` and :func:`torque_factors`; none divides torque rows by itself.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError
from graspkit.tolerances import TORQUE_SCALE_RATIO_LIMIT
from graspkit.validation import check_positive


class GraspLike(Protocol):
    """What these helpers read of a :class:`graspkit.statics.grasp.Grasp` (no import cycle)."""

    @property
    def positions(self) -> NDArray[np.float64]: ...
    @property
    def center(self) -> NDArray[np.float64]: ...
    @property
    def batch_shape(self) -> tuple[int, ...]: ...
    @property
    def wrench_dim(self) -> int: ...
    @property
    def torque_rows(self) -> slice: ...


def default_torque_scale(grasp: GraspLike) -> NDArray[np.float64]:
    r"""The default torque scale λ₀ of each grasp of a batch, shape ``grasp.batch_shape``.

    .. math:: \lambda_0 = \max_i \|p_i - c\| \quad (1 \text{ where that is } 0)

    (docs/conventions.md §8).

    Parameters
    ----------
    grasp : Grasp
        A single grasp or a batch.

    Returns
    -------
    ndarray
        λ₀ per grasp, in the length unit of the positions (a 0-d array for a single grasp).

    """
    distance = np.linalg.norm(grasp.positions - grasp.center[..., None, :], axis=-1)
    scale = np.max(distance, axis=-1)
    return np.where(scale > 0.0, scale, 1.0)


def torque_scales(
    grasp: GraspLike, torque_scale: float | None = None, name: str = "torque_scale"
) -> NDArray[np.float64]:
    """The torque scale λ of each grasp: the given length, or :func:`default_torque_scale`.

    A given λ is refused when it is more than :data:`~graspkit.tolerances.TORQUE_SCALE_RATIO_LIMIT`
    times larger or smaller than some grasp's own size λ₀: the scaled torques would then swamp
    the forces, or vanish beside them (or overflow), and every index computed from them would
    be rounding noise (docs/conventions.md §8).

    Parameters
    ----------
    grasp : Grasp
        A single grasp or a batch.
    torque_scale : float, optional
        λ, a positive length; ``None`` for the default λ₀ per grasp.
    name : str
        How error messages name the argument.

    Returns
    -------
    ndarray
        λ per grasp, shape ``grasp.batch_shape``.

    Raises
    ------
    InputError
        If ``torque_scale`` is not a finite positive number, or is too far from the grasp's size.

    """
    default = default_torque_scale(grasp)
    if torque_scale is None:
        return default
    scale = check_positive(torque_scale, name)
    with np.errstate(over="ignore", divide="ignore"):
        ratio = np.maximum(default / scale, scale / default)
    worst = float(np.max(ratio, initial=1.0))
    if not worst <= TORQUE_SCALE_RATIO_LIMIT:
        size = float(np.ravel(default)[int(np.argmax(ratio))])
        direction = "smaller" if scale < size else "larger"
        raise InputError(
            f"{name} = {scale:.6g} is {worst:.3g} times {direction} than the grasp's size "
            f"(largest distance from the centre to a contact, {size:.6g}); torques divided by it "
            f"would {'swamp' if scale < size else 'vanish beside'} the forces and every index "
            f"would be rounding noise. Give a length within a factor "
            f"{TORQUE_SCALE_RATIO_LIMIT:.0e} of the grasp's size, such as the object's radius "
            f"(or omit it for that default)"
        )
    return np.full(grasp.batch_shape, scale)


def torque_factors(grasp: GraspLike, scales: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per-component divisors of a wrench: λ on the torque rows, 1 on the force rows.

    A wrench ``w`` (``(..., p)``) in scaled coordinates is ``w / torque_factors``; a covector
    ``v`` goes the other way, ``v_raw ∝ v_scaled / factors`` (docs/conventions.md §8).

    Parameters
    ----------
    grasp : Grasp
        Gives the wrench dimension p and which rows hold torques.
    scales : array_like
        λ per grasp (any shape; usually ``grasp.batch_shape``).

    Returns
    -------
    ndarray, shape ``scales.shape + (p,)``

    """
    scales = np.asarray(scales, dtype=float)
    factors = np.ones((*scales.shape, grasp.wrench_dim))
    factors[..., grasp.torque_rows] = scales[..., None]
    return factors


def divide_torques(
    grasp: GraspLike, matrix: NDArray[np.float64], scales: NDArray[np.float64]
) -> NDArray[np.float64]:
    """A copy of ``matrix`` (``(..., p, n)``, wrenches as columns) with torque rows divided by λ.

    Parameters
    ----------
    grasp : Grasp
        Gives which rows hold torques.
    matrix : ndarray, shape (..., p, n)
        The grasp map G, primitive wrenches, or any matrix whose columns are wrenches.
    scales : array_like
        λ per grasp, broadcast against the batch axes of ``matrix``.

    Returns
    -------
    ndarray, shape (..., p, n)
        ``diag(1, 1/λ) matrix`` (docs/conventions.md §8).

    """
    out = np.array(matrix, dtype=float, copy=True)
    out[..., grasp.torque_rows, :] /= np.asarray(scales, dtype=float)[..., None, None]
    return out
