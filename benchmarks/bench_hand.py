"""Batched hand kinematics against a per-configuration MuJoCo loop, on the same inputs.

    python benchmarks/bench_hand.py [--configs 10000] [--seed 0] [--model FILE]

The hand: the Shadow hand MJCF of gymnasium-robotics (``envs/assets/hand/reach.xml``) unless
``--model`` names another file. Configurations: uniform within the joint limits (seeded; ±π for
an unbounded joint). graspkit computes every fingertip pose and spatial Jacobian of all of them
in one call each; the baseline sets MuJoCo's ``qpos`` from ``Hand.file_positions`` (the joints
above the palm at their held values), then per configuration runs ``mj_kinematics`` and
``mj_comPos`` (the kinematic part of ``mj_fwdPosition``, which ``mj_jacSite`` needs) and
``mj_jacSite`` at each fingertip site. MuJoCo's world-frame point Jacobian ``jacp`` and angular
Jacobian ``jacr`` become graspkit's spatial twists ``(ṗ − ω × p, ω)`` (docs/conventions.md §11),
and its columns those of the independent joints (the chain rule through the couplings where the
file has joint equalities), after the timed loop. Every timing is the best of three calls after
a warm-up call. Prints throughput of both paths, their ratio and the largest differences.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import mujoco
import numpy as np

from _common import shadow_hand
from graspkit import hand
from graspkit.errors import InputError

HINGE_OR_SLIDE = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


def timed(functions: dict, repeat: int = 3) -> tuple[dict, dict]:
    """Results and best wall times of ``repeat`` calls of each function, after a warm-up call
    of each; the calls alternate between the functions, so that a load spike on a shared
    machine slows one round of all of them rather than all rounds of one."""
    results = {name: function() for name, function in functions.items()}
    best = dict.fromkeys(functions, np.inf)
    for _ in range(repeat):
        for name, function in functions.items():
            start = time.perf_counter()
            results[name] = function()
            best[name] = min(best[name], time.perf_counter() - start)
    return results, best


def random_configurations(h, count: int, seed: int) -> np.ndarray:
    """``(count, N)`` joint values uniform within the limits (±π where a side is open)."""
    limits = np.array(h.joint_limits, dtype=float)
    lower = np.where(np.isfinite(limits[:, 0]), limits[:, 0], -np.pi)
    upper = np.where(np.isfinite(limits[:, 1]), limits[:, 1], np.pi)
    return np.random.default_rng(seed).uniform(lower, upper, size=(count, h.num_joints))


def graspkit_kinematics(h, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(h.fingertip_poses(theta)), np.asarray(h.spatial_jacobians(theta))


def file_positions(h, theta: np.ndarray) -> dict[str, np.ndarray]:
    """Every file joint's value per configuration, ``name -> (count,)``."""
    try:
        batched = h.file_positions(theta)
        if all(np.shape(value) == (len(theta),) for value in batched.values()):
            return {name: np.asarray(value, dtype=float) for name, value in batched.items()}
    except (TypeError, ValueError, InputError):  # one configuration at a time
        pass
    rows = [h.file_positions(angles) for angles in theta]
    return {name: np.array([row[name] for row in rows], dtype=float) for name in rows[0]}


class MujocoLoop:
    """MuJoCo's model of the same file, its ``qpos`` per configuration and the tip sites."""

    def __init__(self, path: Path, h, theta: np.ndarray) -> None:
        self.model = mujoco.MjModel.from_xml_path(str(path))
        self.data = mujoco.MjData(self.model)
        model = self.model
        self.qpos = np.tile(model.qpos0, (len(theta), 1))
        self.positions = file_positions(h, theta)
        for name, column in {**h.base_joints, **self.positions}.items():
            joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if joint < 0:
                raise SystemExit(f"MuJoCo has no joint {name!r}")
            if int(model.jnt_type[joint]) not in HINGE_OR_SLIDE:
                raise SystemExit(f"joint {name!r} is neither a hinge nor a slide")
            self.qpos[:, model.jnt_qposadr[joint]] = column
        self.sites, self.bodies = [], []
        for finger in h.fingers:
            site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, finger.tip)
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, finger.tip)
            if site < 0 and body < 0:
                raise SystemExit(f"fingertip {finger.tip!r} is neither a site nor a body")
            self.sites.append(site)
            self.bodies.append(body if site < 0 else -1)

    def run(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Per configuration: tip positions, rotations, ``jacp`` and ``jacr`` (world frame)."""
        model, data = self.model, self.data
        count, tips, nv = len(self.qpos), len(self.sites), model.nv
        positions = np.empty((count, tips, 3))
        rotations = np.empty((count, tips, 9))
        jacp = np.empty((count, tips, 3, nv))
        jacr = np.empty((count, tips, 3, nv))
        kinematics, com, jac_site, jac_body = (
            mujoco.mj_kinematics,
            mujoco.mj_comPos,
            mujoco.mj_jacSite,
            mujoco.mj_jacBody,
        )
        targets = list(enumerate(zip(self.sites, self.bodies, strict=True)))
        for row in range(count):
            data.qpos[:] = self.qpos[row]
            kinematics(model, data)
            com(model, data)
            for i, (site, body) in targets:
                if site >= 0:
                    positions[row, i] = data.site_xpos[site]
                    rotations[row, i] = data.site_xmat[site]
                    jac_site(model, data, jacp[row, i], jacr[row, i], site)
                else:
                    positions[row, i] = data.xpos[body]
                    rotations[row, i] = data.xmat[body]
                    jac_body(model, data, jacp[row, i], jacr[row, i], body)
        return positions, rotations, jacp, jacr


def independent_columns(h, model, positions: dict[str, np.ndarray]) -> np.ndarray:
    """``(count, nv, N)``: d qvel / d θ by the chain rule through the couplings.

    Identity on the independent joints' dof columns; a coupled joint's row is the derivative
    of its polynomial at its source's value, ``Σ_k k c_k (s − s_ref)^(k−1)``, times its
    source's row (couplings may chain); a joint held fixed has a zero row.
    """
    count = len(next(iter(positions.values())))
    rows = {}
    for j, name in enumerate(h.joint_names):
        rows[name] = np.zeros((count, h.num_joints))
        rows[name][:, j] = 1.0
    pending = list(h.couplings)
    while pending:
        ready = [c for c in pending if c.source is None or c.source in rows]
        if not ready:
            raise SystemExit(f"couplings form a cycle: {[c.joint for c in pending]}")
        for coupling in ready:
            if coupling.source is None:
                rows[coupling.joint] = np.zeros((count, h.num_joints))
            else:
                s = positions[coupling.source] - coupling.source_reference
                slope = sum(k * c * s ** (k - 1) for k, c in enumerate(coupling.polycoef) if k)
                rows[coupling.joint] = slope[:, None] * rows[coupling.source]
            pending.remove(coupling)
    chain = np.zeros((count, model.nv, h.num_joints))
    for name, row in rows.items():
        chain[:, model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)]] = row
    return chain


def to_spatial(positions, jacp, jacr, chain) -> np.ndarray:
    """MuJoCo's ``(jacp, jacr)`` as graspkit's ``(count, k, 6, N)`` spatial Jacobians."""
    linear = jacp - np.cross(jacr, positions[..., :, None], axis=-2)  # ṗ − ω × p per column
    twists = np.concatenate([linear, jacr], axis=-2)  # (count, k, 6, nv)
    return twists @ chain[:, None]


def poses_of(positions: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    poses = np.zeros((*positions.shape[:-1], 4, 4))
    poses[..., :3, :3] = rotations.reshape(*rotations.shape[:-1], 3, 3)
    poses[..., :3, 3] = positions
    poses[..., 3, 3] = 1.0
    return poses


def report(name: str, count: int, base_time: float, fast_time: float, difference: str) -> None:
    print(f"{name}")
    print(f"  baseline  {count / base_time:12.0f} configurations/s  ({base_time:.3f} s)")
    print(f"  graspkit  {count / fast_time:12.0f} configurations/s  ({fast_time:.3f} s)")
    print(f"  ratio     {base_time / fast_time:12.1f} x")
    print(f"  {difference}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3, help="timed calls of each path")
    parser.add_argument("--model", type=Path, help="an MJCF or URDF hand (default: Shadow)")
    args = parser.parse_args()
    path = args.model or shadow_hand()

    h = hand.load(path)
    theta = random_configurations(h, args.configs, args.seed)
    loop = MujocoLoop(path, h, theta)
    print(
        f"cores: {os.cpu_count()} (the MuJoCo loop runs in one thread); numpy {np.__version__}, "
        f"mujoco {mujoco.__version__}"
    )
    print(
        f"hand: {path.name}, palm {h.palm!r}, {len(h.fingers)} fingers, {h.num_joints} "
        f"independent joints, {len(h.couplings)} couplings, {len(h.base_joints)} base joints "
        f"held fixed (MuJoCo nv = {loop.model.nv})"
    )
    paths = {
        "mujoco": loop.run,
        "graspkit": lambda: graspkit_kinematics(h, theta),
        "poses": lambda: h.fingertip_poses(theta),
        "jacobians": lambda: h.spatial_jacobians(theta),
    }
    if hasattr(h, "kinematics"):  # poses and Jacobians from one pass
        paths["kinematics"] = lambda: h.kinematics(theta)
    results, best = timed(paths, args.repeat)
    positions, rotations, jacp, jacr = results["mujoco"]
    expected_poses = poses_of(positions, rotations)
    expected = to_spatial(
        positions, jacp, jacr, independent_columns(h, loop.model, loop.positions)
    )
    for name, label in (
        ("graspkit", "fingertip_poses + spatial_jacobians"),
        ("kinematics", "Hand.kinematics (both in one pass)"),
    ):
        if name not in results:
            continue
        poses, jacobians = results[name]
        report(
            f"{label}, {args.configs} configurations, {len(h.fingers)} tips",
            args.configs,
            best["mujoco"],
            best[name],
            f"max |pose difference| {np.max(np.abs(poses - expected_poses)):.2e}; "
            f"max |Jacobian difference| {np.max(np.abs(jacobians - expected)):.2e}",
        )
    print(
        f"graspkit alone: fingertip_poses {best['poses']:.3f} s, "
        f"spatial_jacobians {best['jacobians']:.3f} s"
    )


if __name__ == "__main__":
    main()
