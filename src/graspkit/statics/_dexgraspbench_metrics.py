"""DexGraspBench's analytic grasp metrics: dfc, tdg and qp, as its source computes them.

docs/conventions.md §17 has the formulas and every difference from the benchmark's code
(``src/task/fc_metric/`` of JYChen18/DexGraspBench). All three are "lower is better" and take
the contacts as the benchmark does: the points ``p_i`` and the inward unit normals ``n_i``
(the direction a finger pushes), torques about the contacts' centroid, not ``grasp.center``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from graspkit._solvers.conic import ConicProgram, SolveStatus
from graspkit.tolerances import BENCH_ARM_FLOOR, BENCH_FRAME_SWITCH, BENCH_NORM_FLOOR


def bench_frames(normals: NDArray[np.float64]) -> NDArray[np.float64]:
    """The benchmark's contact frames ``[n, t₁, t₂]`` (columns), ``(..., 3, 3)``.

    ``t₁`` is ``ŷ`` made orthogonal to ``n`` (``ẑ`` where ``|n·ŷ| >`` BENCH_FRAME_SWITCH) and
    ``t₂ = n × t₁`` (its ``rot_util.np_normal_to_rot``). The normal is the *first* axis there.
    """
    helper = np.zeros_like(normals)
    near_y = np.abs(normals[..., 1]) > BENCH_FRAME_SWITCH
    helper[..., 1] = np.where(near_y, 0.0, 1.0)
    helper[..., 2] = np.where(near_y, 1.0, 0.0)
    first = helper - np.sum(helper * normals, axis=-1, keepdims=True) * normals
    first = _unit(first)
    second = np.cross(normals, first)
    return np.stack([normals, first, second], axis=-1)


def normalised_arms(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """``r_i = (p_i − p̄) / (mean_i ‖p_i − p̄‖ + floor)``: arms about the centroid, scale-free."""
    offsets = points - points.mean(axis=-2, keepdims=True)
    radius = np.linalg.norm(offsets, axis=-1).mean(axis=-1)
    return offsets / (radius + BENCH_ARM_FLOOR)[..., None, None]


def dfc_values(points: NDArray[np.float64], normals: NDArray[np.float64]) -> NDArray[np.float64]:
    """``‖Σ_i (n_i, r_i × n_i)‖₂`` per grasp (normalised arms)."""
    arms = normalised_arms(points)
    force = normals.sum(axis=-2)
    torque = np.cross(arms, normals).sum(axis=-2)
    return np.sqrt(np.sum(force**2, axis=-1) + np.sum(torque**2, axis=-1))


def tdg_values(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    mu: NDArray[np.float64],
    directions: NDArray[np.float64],
) -> NDArray[np.float64]:
    r"""``mean_k (1 − cos∠(w_k, u_k))`` with ``u_k = (d_k, 0)`` and ``w_k = Σ_i G_i f_i(d_k)``.

    ``f_i(d)`` is the benchmark's point of contact ``i``'s friction cone (truncated at unit
    normal force) for the direction ``v = R_iᵀ d / ‖R_iᵀ d‖`` in its frame (normal first): with
    ``c = v·e_n``, ``p = v − c e_n``, ``α = arccos c``, ``β = arctan μ_i`` and the rim point
    ``h = e_n + μ_i p/‖p‖``: ``e_n + p / clip(c, cos(β)/2, 100)`` for ``α ≤ β``, ``h`` for
    ``β < α ≤ π/2``, and ``h ‖p‖ / (‖p‖ − 2 μ_i c)`` beyond. ``G_i = [R_i; r̂_i × R_i]`` with
    the normalised arms; ``d_k`` unit force directions.
    """
    frames = bench_frames(normals)  # (..., k, 3, 3)
    arms = normalised_arms(points)
    local = _unit(np.einsum("...kab,ma->...kmb", frames, directions))  # (..., k, m, 3)
    c = local[..., 0]
    perp = local.copy()
    perp[..., 0] = 0.0
    size = np.linalg.norm(perp, axis=-1)
    mu_k = mu[..., :, None]
    alpha, beta = np.arccos(np.clip(c, -1.0, 1.0)), np.arctan(mu_k)
    axis = np.zeros(3)
    axis[0] = 1.0
    rim = axis + mu_k[..., None] * _unit(perp)
    inside = axis + perp / np.clip(c, np.cos(beta) / 2.0, 100.0)[..., None]
    shrink = size / (size - 2.0 * mu_k * np.clip(c, -100.0, 0.0))
    support = np.where(
        (alpha <= beta)[..., None],
        inside,
        np.where((alpha <= np.pi / 2)[..., None], rim, shrink[..., None] * rim),
    )
    forces = np.einsum("...kab,...kmb->...kma", frames, support)  # object frame
    torques = np.cross(arms[..., :, None, :], forces)
    wrench = np.concatenate([forces.sum(axis=-3), torques.sum(axis=-3)], axis=-1)  # (..., m, 6)
    cosine = np.einsum("...ma,ma->...m", _unit(wrench)[..., :3], directions)
    return np.mean(1.0 - cosine, axis=-1)


def bench_directions(count: int, seed: int) -> NDArray[np.float64]:
    """``count`` random unit 3-vectors: normalised Gaussians, as the benchmark draws them."""
    return _unit(np.random.default_rng(seed).standard_normal((count, 3)))


def _unit(vectors: NDArray[np.float64]) -> NDArray[np.float64]:
    """``v / max(‖v‖, floor)`` along the last axis (the benchmark's ``np_normalize_vector``)."""
    return vectors / np.maximum(np.linalg.norm(vectors, axis=-1, keepdims=True), BENCH_NORM_FLOOR)


def qp_values(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    mu: NDArray[np.float64],
    torsion: NDArray[np.float64],
    loads: NDArray[np.float64],
) -> NDArray[np.float64]:
    r"""``mean_g ‖A x*_g + g‖₂``, ``x*_g = argmin ½‖A x + g‖²`` over the benchmark's contacts.

    Six non-negative parameters a contact (MuJoCo's condim-4 pyramid): its frame wrench is
    ``(Σx, μ(x₀ − x₁), μ(x₂ − x₃), μ_t(x₄ − x₅))`` (normal, two tangential forces, the torsional
    torque), with ``Σ_k x_ik ≤ 1`` per contact and ``Σ x ≥ 1`` over all; arms ``p_i − p̄`` in
    the grasp's units (not normalised). One Clarabel QP per grasp and load; NaN where the solver
    does not finish (the benchmark's code reports 1.0 there).
    """
    batch = points.shape[:-2]
    flat_points = points.reshape(-1, *points.shape[-2:])
    flat_normals = normals.reshape(-1, *normals.shape[-2:])
    values = np.full(flat_points.shape[0], np.nan)
    for index, (p, n) in enumerate(zip(flat_points, flat_normals, strict=True)):
        matrix = _qp_matrix(p, n, mu, torsion)
        residuals = [_qp_residual(matrix, load) for load in loads]
        values[index] = np.mean(residuals)
    return values.reshape(batch)


def _qp_matrix(
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    mu: NDArray[np.float64],
    torsion: NDArray[np.float64],
) -> NDArray[np.float64]:
    """``A (6, 6k)``: the object-frame wrench of the six parameters of every contact."""
    frames = bench_frames(normals)
    arms = points - points.mean(axis=0)
    blocks = []
    for frame, arm, friction, twist in zip(frames, arms, mu, torsion, strict=True):
        normal, first, second = frame[:, 0], frame[:, 1], frame[:, 2]
        local = np.array(  # rows: normal force, t1 force, t2 force, torque about n
            [
                [1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
                [friction, -friction, 0.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, friction, -friction, 0.0, 0.0],
                [0.0, 0.0, 0.0, 0.0, twist, -twist],
            ]
        )
        columns = np.zeros((6, 4))
        for j, axis in enumerate((normal, first, second)):
            columns[:3, j] = axis
            columns[3:, j] = np.cross(arm, axis)
        columns[3:, 3] = normal
        blocks.append(columns @ local)
    return np.hstack(blocks)


def _qp_residual(matrix: NDArray[np.float64], load: NDArray[np.float64]) -> float:
    """``‖A x* + g‖`` of the QP over the benchmark's constraints, or NaN if undecided."""
    size = matrix.shape[1]
    contacts = size // 6
    program = ConicProgram(size)
    program.add("nonnegative", "nonneg", np.eye(size), np.zeros(size))
    per_contact = np.kron(np.eye(contacts), np.ones((1, 6)))
    program.add("pressure", "nonneg", -per_contact, np.ones(contacts))
    program.add("total", "nonneg", np.ones((1, size)), -np.ones(1))
    solution = program.solve(matrix.T @ load, matrix.T @ matrix)
    if solution.status is not SolveStatus.SOLVED:
        return float("nan")
    return float(np.linalg.norm(matrix @ solution.primal + load))
