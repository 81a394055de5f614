"""Hands from URDF or MJCF files, through MuJoCo's parser (no hand-written XML parsing).

The model's single body under the world is the palm; every chain from the palm to a leaf body
is a finger, with its hinge (revolute) and slide (prismatic) joints. Twists are read at
``qpos = 0`` from MuJoCo's joint axes and anchors and expressed in palm coordinates; the
fingertip frame is a site whose name contains ``tip`` on the leaf body, or the leaf body's
frame. Joint limits come from the file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspkit.errors import InputError
from graspkit.geometry.spatial import inverse_transform, pose
from graspkit.kinematics.hand.finger import Finger
from graspkit.kinematics.hand.hand import Hand

HINGE, SLIDE = 3, 2  # mujoco.mjtJoint values

OPEN_BOUND = 1e3
"""Stand-in (rad or m) for the missing bound of a joint limited on one side only, so that the
finger's limits stay finite."""


def load(path: str | Path) -> Hand:
    """Load a hand from a ``.urdf`` or ``.xml`` (MJCF) file.

    Parameters
    ----------
    path : str or Path
        The model file.

    Returns
    -------
    Hand
        One finger per chain from the palm to a leaf body, the palm's pose as ``base``.

    Raises
    ------
    InputError
        If the file cannot be read or parsed, has no single palm body, or uses joints other
        than hinges and slides.

    """
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - mujoco is a core dependency
        raise ImportError("loading hands needs mujoco: pip install mujoco") from exc
    file = Path(path)
    if not file.is_file():
        raise InputError(f"{file}: no such model file")
    try:
        model = mujoco.MjModel.from_xml_path(str(file))
    except ValueError as exc:
        raise InputError(f"{file}: cannot load model: {str(exc).splitlines()[0]}") from exc
    data = mujoco.MjData(model)
    data.qpos[:] = 0.0
    mujoco.mj_kinematics(model, data)
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    if len(roots) != 1:
        raise InputError(
            f"{file}: needs exactly one body under the world (the palm), got {len(roots)}"
        )
    # URDF import fuses a fixed root link into the world: then the world is the palm.
    palm = roots[0] if model.body_jntnum[roots[0]] == 0 else 0
    palm_pose = pose(data.xmat[palm].reshape(3, 3), data.xpos[palm])
    to_palm = inverse_transform(palm_pose)
    children = {
        b: [c for c in range(model.nbody) if model.body_parentid[c] == b and c != b]
        for b in range(model.nbody)
    }
    fingers = []
    for leaf in (b for b in range(model.nbody) if not children[b] and b != palm):
        chain, body = [], leaf
        while body != palm:
            if body == 0:
                break
            chain.append(body)
            body = model.body_parentid[body]
        if body != palm:
            continue
        chain.reverse()
        twists, limits, limited, joint_names = [], [], False, []
        for link in chain:
            for joint in range(
                model.body_jntadr[link], model.body_jntadr[link] + model.body_jntnum[link]
            ):
                kind = model.jnt_type[joint]
                joint_names.append(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint))
                axis = to_palm[:3, :3] @ data.xaxis[joint]
                if kind == HINGE:
                    anchor = to_palm[:3, :3] @ data.xanchor[joint] + to_palm[:3, 3]
                    twists.append(np.r_[-np.cross(axis, anchor), axis])
                elif kind == SLIDE:
                    twists.append(np.r_[axis, 0.0, 0.0, 0.0])
                else:
                    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
                    raise InputError(f"{file}: joint {name!r} is neither a hinge nor a slide")
                limited |= bool(model.jnt_limited[joint])
                limits.append(
                    model.jnt_range[joint] if model.jnt_limited[joint] else [-np.inf, np.inf]
                )
        if not twists:
            continue
        tip = pose(data.xmat[leaf].reshape(3, 3), data.xpos[leaf])
        for site in range(model.nsite):
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SITE, site) or ""
            if model.site_bodyid[site] == leaf and "tip" in name:
                tip = pose(data.site_xmat[site].reshape(3, 3), data.site_xpos[site])
                break
        limit_array = np.array(limits, dtype=float)
        if limited and not np.all(np.isfinite(limit_array)):
            limit_array = np.where(
                np.isfinite(limit_array), limit_array, np.sign(limit_array) * OPEN_BOUND
            )
        fingers.append(
            Finger(
                np.array(twists),
                to_palm @ tip,
                joint_limits=limit_array if limited else None,
                name=mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, leaf),
                joint_names=joint_names,
            )
        )
    if not fingers:
        raise InputError(f"{file}: no finger (no chain of joints from the palm to a leaf body)")
    return Hand(fingers, base=palm_pose)
