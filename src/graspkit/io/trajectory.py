"""Rolling trajectories out: CSV, JSON or Parquet files and a readable summary.

No mathematics here: path lengths and angles come from
:class:`~graspkit.kinematics.rolling.Trajectory`.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from graspkit.errors import InputError
from graspkit.io.format import json_array, number, vector
from graspkit.io.tables import check_output, write_table
from graspkit.kinematics.rolling import Trajectory

COLUMNS = ["t", "u_f", "v_f", "u_o", "v_o", "psi"] + [
    f"g_fo_{row}{col}" for row in range(3) for col in range(4)
]
"""Table columns: time, contact state, then the first three rows of ``g_fo`` (the object frame in
the finger frame)."""


def trajectory_json(trajectory: Trajectory, name: str | None) -> dict[str, Any]:
    """The trajectory and its contact residuals as a JSON-ready dictionary.

    Parameters
    ----------
    trajectory : Trajectory
        An integrated motion.
    name : str or None
        The spec's name.

    Returns
    -------
    dict
        ``name``, ``t``, ``states``, ``state_names``, ``object_poses`` and ``residuals``
        (non-finite numbers as None).

    """
    return {
        "name": name,
        "t": json_array(trajectory.t),
        "states": json_array(trajectory.states),
        "state_names": COLUMNS[1:6],
        "object_poses": json_array(trajectory.object_poses),
        "residuals": {key: json_array(v) for key, v in trajectory.residuals().items()},
    }


def trajectory_columns(trajectory: Trajectory) -> dict[str, np.ndarray]:
    """The trajectory as table columns (:data:`COLUMNS`), one row per time.

    Parameters
    ----------
    trajectory : Trajectory
        An integrated motion.

    Returns
    -------
    dict of str to ndarray
        Column name to values.

    """
    flat = np.column_stack(
        [
            trajectory.t,
            trajectory.states,
            trajectory.object_poses[:, :3, :].reshape(len(trajectory.t), -1),
        ]
    )
    return {name: flat[:, i] for i, name in enumerate(COLUMNS)}


def write_trajectory(trajectory: Trajectory, path: str, name: str | None) -> None:
    """Write ``.csv`` or ``.parquet`` (one row per time) or ``.json`` (:func:`trajectory_json`).

    Parameters
    ----------
    trajectory : Trajectory
        An integrated motion.
    path : str
        The output file; its suffix picks the format.
    name : str or None
        The spec's name (JSON and Parquet metadata).

    Raises
    ------
    InputError
        For another suffix, a missing directory, or a file that cannot be written.
    MissingExtraError
        For Parquet without pyarrow.

    """
    target = check_output(path)
    if target.suffix.lower() != ".json":
        write_table(path, trajectory_columns(trajectory), {"name": name or ""})
        return
    try:
        target.write_text(
            json.dumps(trajectory_json(trajectory, name), allow_nan=False), encoding="utf-8"
        )
    except OSError as exc:
        raise InputError(f"--out: cannot write {path!r} ({exc.strerror or exc})") from exc


def trajectory_summary(trajectory: Trajectory, name: str | None) -> str:
    """Start and end of the motion, how far each contact travelled, and the residuals.

    Parameters
    ----------
    trajectory : Trajectory
        An integrated motion.
    name : str or None
        The spec's name.

    Returns
    -------
    str
        A few lines of text; non-finite numbers read ``not computable``.

    """
    start, end = trajectory.states[0], trajectory.states[-1]
    residuals = trajectory.residuals()

    def angles(values: np.ndarray) -> str:
        return vector(values, 6)

    turned = np.degrees(trajectory.turn_angle())
    moved = vector([trajectory.object_displacement()], 6)[1:-1]
    lines = [
        f"Rolling {name!r}:" if name else "Rolling:",
        f"  duration {number(trajectory.duration)} s, {trajectory.t.size} samples",
        f"  start: alpha_f {angles(start[:2])}, alpha_o {angles(start[2:4])}, "
        f"psi {angles(start[4:])[1:-1]}",
        f"  end:   alpha_f {angles(end[:2])}, alpha_o {angles(end[2:4])}, "
        f"psi {angles(end[4:])[1:-1]}",
        f"  contact path length: {number(trajectory.finger_path_length())} m on the finger, "
        f"{number(trajectory.object_path_length())} m on the object",
        f"  contact point on the object moved by {moved} m",
        f"  finger turned by {number(turned)} deg relative to the object",
        "  contact residuals (points m, normals, angle): "
        + ", ".join(number(residuals[key], 2) for key in ("points", "normals", "angle")),
    ]
    return "\n".join(lines)
