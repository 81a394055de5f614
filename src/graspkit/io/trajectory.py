"""Rolling trajectories out: CSV or JSON files and a readable summary. No mathematics here."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np

from graspkit.errors import InputError
from graspkit.kinematics.rolling import Trajectory

COLUMNS = ["t", "u_f", "v_f", "u_o", "v_o", "psi"] + [
    f"g_fo_{row}{col}" for row in range(3) for col in range(4)
]
"""CSV columns: time, contact state, then the first three rows of ``g_fo`` (the object frame in
the finger frame)."""


def trajectory_json(trajectory: Trajectory, name: str | None) -> dict[str, Any]:
    """The trajectory and its contact residuals as a JSON-ready dictionary."""
    return {
        "name": name,
        "t": trajectory.t.tolist(),
        "states": trajectory.states.tolist(),
        "state_names": COLUMNS[1:6],
        "object_poses": trajectory.object_poses.tolist(),
        "residuals": trajectory.residuals(),
    }


def write_trajectory(trajectory: Trajectory, path: str, name: str | None) -> None:
    """Write ``.csv`` (one row per time) or ``.json``; other suffixes are an error."""
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in (".csv", ".json"):
        raise InputError(f"--out must end in .csv or .json, got {path!r}")
    try:
        if suffix == ".json":
            target.write_text(json.dumps(trajectory_json(trajectory, name)), encoding="utf-8")
            return
        with target.open("w", newline="", encoding="utf-8") as stream:
            writer = csv.writer(stream)
            writer.writerow(COLUMNS)
            for t, state, pose in zip(
                trajectory.t, trajectory.states, trajectory.object_poses, strict=True
            ):
                writer.writerow([f"{value:.12g}" for value in (t, *state, *pose[:3].ravel())])
    except OSError as exc:
        raise InputError(f"--out: cannot write {path!r} ({exc.strerror or exc})") from exc


def trajectory_summary(trajectory: Trajectory, name: str | None) -> str:
    """Start and end of the motion, how far each contact travelled, and the residuals."""
    start, end = trajectory.states[0], trajectory.states[-1]
    finger_points = trajectory.finger.point(trajectory.states[:, :2])
    object_points = trajectory.obj.point(trajectory.states[:, 2:4])
    finger_path = np.linalg.norm(np.diff(finger_points, axis=0), axis=1)
    object_path = np.linalg.norm(np.diff(object_points, axis=0), axis=1)
    moved = np.linalg.norm(object_points[-1] - object_points[0])
    origin_start, origin_end = trajectory.object_poses[0], trajectory.object_poses[-1]
    turn = origin_end[:3, :3] @ origin_start[:3, :3].T
    angle = np.degrees(np.arccos(np.clip((np.trace(turn) - 1.0) / 2.0, -1.0, 1.0)))
    residuals = trajectory.residuals()

    def vector(values: np.ndarray) -> str:
        clean = np.where(np.abs(values) < 1e-12, 0.0, values) + 0.0  # integration noise
        return "(" + ", ".join(f"{v:.6g}" for v in clean) + ")"

    lines = [
        f"Rolling {name!r}:" if name else "Rolling:",
        f"  duration {trajectory.t[-1] - trajectory.t[0]:.6g} s, {trajectory.t.size} samples",
        f"  start: alpha_f {vector(start[:2])}, alpha_o {vector(start[2:4])}, "
        f"psi {vector(start[4:])[1:-1]}",
        f"  end:   alpha_f {vector(end[:2])}, alpha_o {vector(end[2:4])}, "
        f"psi {vector(end[4:])[1:-1]}",
        f"  contact path length: {finger_path.sum():.6g} m on the finger, "
        f"{object_path.sum():.6g} m on the object",
        f"  contact point on the object moved by {vector([moved])[1:-1]} m",
        f"  finger turned by {angle:.6g} deg relative to the object",
        "  contact residuals (points m, normals, angle): "
        f"{residuals['points']:.2g}, {residuals['normals']:.2g}, {residuals['angle']:.2g}",
    ]
    return "\n".join(lines)
