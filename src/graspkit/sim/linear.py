"""The point-finger world linearised: the step response of sticking, servoed fingers.

A second model of :class:`~graspkit.sim.worlds.PointWorld` (docs/conventions.md §13, "The
linear model of the point world"): the contacts stick, each finger is a point mass ``m_f`` on
a spring ``K`` and damper ``c`` to its fixed servo target, and the object is rigid with mass
``m`` and inertia ``I_c`` about its centre of mass ``c``. Its small motion ``q = (d, φ)``
(translation of the centre of mass, rotation vector) moves contact ``i`` by ``u_i = A_i q`` with
``A_i = [I, −[p_i − c]×]``, and the finger there moves with it, so under a wrench ``w`` at the
centre of mass suddenly applied at ``t = 0``

    (M + m_f Σ A_iᵀA_i) q̈ + c Σ A_iᵀA_i q̇ + K Σ A_iᵀA_i q = w,   q(0) = q̇(0) = 0,

with ``M = diag(m I₃, I_c)``, and the force of contact ``i`` on the object is its preload minus
what the finger's spring, damper and mass take up: ``f_i = f_i⁰ − K u_i − c u̇_i − m_f ü_i``.
The contacts stay stuck while every ``f_i`` is in its friction cone,
``μ f_i·n_i ≥ ‖f_i − (f_i·n_i) n_i‖``. A load that the static least-force test finds
resistible can still pull a contact out of its cone while the object swings into its new
equilibrium: the step response overshoots the static deflection (by
``exp(−πζ/√(1 − ζ²))`` for one mode of damping ratio ``ζ``).

The response is exact for the linear model: ``z = (q, q̇)`` obeys ``ż = S z + b``, and one
step of ``Δt`` is ``z ← E z + F`` with ``[[E, F], [0, 1]] = exp([[S, b], [0, 0]] Δt)`` (Van
Loan's block exponential, valid when the stiffness is singular too).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import expm

from graspkit.errors import InputError
from graspkit.geometry.spatial import hat
from graspkit.sim.protocol import DexGraspBench
from graspkit.validation import check_finite_array, check_unit_vectors

__all__ = ["StepResponse", "step_response"]


@dataclass(frozen=True)
class StepResponse:
    """The linear model's response to a step load (module docstring).

    Attributes
    ----------
    times : ndarray, shape (T,)
        Seconds after the load starts, every ``protocol.timestep``.
    motion : ndarray, shape (T, 6)
        ``q``: the translation (m) of the centre of mass and the rotation vector (rad).
    displacement : ndarray, shape (T,)
        Motion (m) of the object's centre of mass.
    rotation : ndarray, shape (T,)
        Turn (degrees) of the object, ``‖φ‖``.
    forces : ndarray, shape (T, k, 3)
        Each contact's force on the object (N).
    margin : float
        The least friction margin ``μ f·n − ‖f_t‖`` (N) over every contact and time: negative
        when a contact slips or lifts off.

    """

    times: NDArray[np.float64]
    motion: NDArray[np.float64]
    displacement: NDArray[np.float64]
    rotation: NDArray[np.float64]
    forces: NDArray[np.float64]
    margin: float


def step_response(
    points: NDArray,
    normals: NDArray,
    preload: NDArray,
    mu: float | NDArray,
    *,
    wrench: NDArray,
    centre: NDArray,
    inertia: NDArray,
    protocol: DexGraspBench | None = None,
    finger_mass: float | None = None,
) -> StepResponse:
    """The stuck fingers' response to a wrench applied suddenly at the centre of mass.

    Parameters
    ----------
    points, normals : ndarray, shape (k, 3)
        Contact points and inward normals (normalised here).
    preload : ndarray, shape (k, 3)
        The contacts' forces on the object before the load (N); they balance each other.
    mu : float or ndarray, shape (k,)
        Sliding friction per contact.
    wrench : ndarray, shape (6,)
        Force (N) and torque (N m) on the object at its centre of mass.
    centre : ndarray, shape (3,)
        The centre of mass.
    inertia : ndarray, shape (3, 3)
        The inertia tensor about the centre of mass (kg m²).
    protocol : DexGraspBench, optional
        The object's mass, the finger stiffness (``finger_stiffness``), the sampling
        (``timestep``) and the length (``hold_time``); ``DexGraspBench()`` if omitted.
    finger_mass : float, optional
        Each finger's mass (kg); :data:`graspkit.sim.worlds.FINGER_MASS` if omitted, with the
        point world's critical damping ``c = 2√(K m_f)``.

    Returns
    -------
    StepResponse

    """
    from graspkit.sim.worlds import FINGER_MASS, finger_damping

    protocol = DexGraspBench() if protocol is None else protocol
    points = _shaped(points, "points", (-1, 3))
    k = len(points)
    normals = check_unit_vectors(_shaped(normals, "normals", (k, 3)), "normals")
    preload = _shaped(preload, "preload", (k, 3))
    mu = np.broadcast_to(check_finite_array(mu, "mu"), (k,))
    wrench = _shaped(wrench, "wrench", (6,))
    mass_f = FINGER_MASS if finger_mass is None else float(finger_mass)
    stiffness, damping = protocol.finger_stiffness, finger_damping(protocol, mass_f)
    arms = points - np.asarray(centre, dtype=float)
    maps = np.concatenate([np.broadcast_to(np.eye(3), (k, 3, 3)), -hat(arms)], axis=2)
    gram = np.einsum("kji,kjl->il", maps, maps)  # Σ A_iᵀ A_i
    body = np.zeros((6, 6))
    body[:3, :3] = protocol.mass * np.eye(3)
    body[3:, 3:] = np.asarray(inertia, dtype=float)
    total = body + mass_f * gram
    solve = np.linalg.solve
    system = np.zeros((13, 13))
    system[:6, 6:12] = np.eye(6)
    system[6:12, :6] = -solve(total, stiffness * gram)
    system[6:12, 6:12] = -solve(total, damping * gram)
    system[6:12, 12] = solve(total, wrench)
    step = expm(system * protocol.timestep)
    count = protocol.hold_steps + 1
    states = np.zeros((count, 12))
    for n in range(1, count):
        states[n] = step[:12, :12] @ states[n - 1] + step[:12, 12]
    q, rate = states[:, :6], states[:, 6:]
    acceleration = solve(total, (wrench - q @ (stiffness * gram) - rate @ (damping * gram)).T).T
    motion = np.einsum("kij,tj->tki", maps, stiffness * q + damping * rate + mass_f * acceleration)
    forces = preload[None] - motion
    pressing = np.einsum("tki,ki->tk", forces, normals)
    sliding = np.linalg.norm(forces - pressing[..., None] * normals[None], axis=-1)
    return StepResponse(
        times=np.arange(count) * protocol.timestep,
        motion=q,
        displacement=np.linalg.norm(q[:, :3], axis=1),
        rotation=np.degrees(np.linalg.norm(q[:, 3:], axis=1)),
        forces=forces,
        margin=float(np.min(mu * pressing - sliding)),
    )


def _shaped(value: NDArray, name: str, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """``value`` as a finite float array of ``shape`` (−1: any length), or an error naming it."""
    array = check_finite_array(value, name)
    if array.ndim != len(shape) or any(
        s not in (-1, n) for s, n in zip(shape, array.shape, strict=True)
    ):
        wanted = ", ".join("k" if s == -1 else str(s) for s in shape)
        raise InputError(f"{name} must have shape ({wanted}), got {array.shape}")
    return array
