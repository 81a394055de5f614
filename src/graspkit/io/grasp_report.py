"""Reports of a hand grasping an object in a scene: text, JSON and the contacts table.

What ``graspkit grasp`` prints and writes. No mathematics here: the numbers come from
:func:`graspkit.scene.evaluate` (and :meth:`graspkit.scene.Scene.close`), the closure
certificate is summarised as in :mod:`graspkit.io.report`.
"""

from __future__ import annotations

from collections import Counter
from itertools import pairwise
from typing import Any

import numpy as np

from graspkit import defaults
from graspkit.io.format import NOT_COMPUTABLE, json_array, json_number, number, vector
from graspkit.io.report import closure_reason, json_report
from graspkit.statics.closure import ClosureStatus
from graspkit.statics.forces import ForceStatus
from graspkit.tolerances import DISPLAY_NOISE_RTOL

VERDICTS = {
    ClosureStatus.CLOSURE: "yes",
    ClosureStatus.NOT_CLOSURE: "no",
    ClosureStatus.INCONCLUSIVE: "inconclusive",
}
"""How a closure status reads in the text report."""


def contact_model_json(models: Any) -> dict[str, Any] | list[dict[str, Any]]:
    """The contact model(s) of a grasp as ``contact_model(model, mu, gamma)`` rebuilds them.

    Parameters
    ----------
    models : sequence of ContactModel
        One per contact.

    Returns
    -------
    dict or list of dict
        ``{"model", "mu", "gamma"}`` (None where the model has no such coefficient), one
        mapping when every contact shares the model, else one per contact.

    """
    rows = [
        {
            "model": m.name,
            "mu": json_number(getattr(m, "mu", None)),
            "gamma": json_number(getattr(m, "gamma", None)),
        }
        for m in models
    ]
    return rows[0] if rows and all(row == rows[0] for row in rows) else rows


def _finger(value: int | None) -> str:
    return "palm" if value is None else str(value)


def _limit(value: float) -> float | None:
    """A torque limit for JSON: None for an unbounded side (±inf)."""
    return None if np.isinf(value) else float(value) + 0.0


def _range_text(lower: float, upper: float) -> str:
    if np.isinf(lower) and np.isinf(upper):
        return "unbounded"
    low = "unbounded" if np.isinf(lower) else f"{lower:.4g}"
    high = "unbounded" if np.isinf(upper) else f"{upper:.4g}"
    return f"[{low}, {high}]"


def contact_columns(contacts: list[Any]) -> dict[str, list]:
    """The columns of the contacts table: link, finger, distance, point and inward normal.

    Parameters
    ----------
    contacts : list of graspkit.scene.Contact
        The contacts, in the object frame.

    Returns
    -------
    dict of str to list
        ``contact`` (index), ``body``, ``finger`` (None for the palm), ``depth``,
        ``distance`` (m, negative: penetration), ``p_x, p_y, p_z`` (m) and ``n_x, n_y, n_z``.

    """
    columns: dict[str, list] = {
        "contact": list(range(len(contacts))),
        "body": [c.body for c in contacts],
        "finger": [c.finger for c in contacts],
        "depth": [int(c.depth) for c in contacts],
        "distance": [float(c.distance) for c in contacts],
    }
    for axis, name in enumerate("xyz"):
        columns[f"p_{name}"] = [float(c.position[axis]) for c in contacts]
    for axis, name in enumerate("xyz"):
        columns[f"n_{name}"] = [float(c.normal[axis]) for c in contacts]
    return columns


def _contact_json(contact: Any) -> dict[str, Any]:
    return {
        "body": contact.body,
        "finger": contact.finger,
        "depth": int(contact.depth),
        "distance": json_number(contact.distance),
        "position": json_array(contact.position),
        "normal": json_array(contact.normal),
    }


def hand_grasp_report(
    hand_name: str,
    object_name: str,
    evaluation: Any,
    *,
    palm_pose: np.ndarray,
    quaternion: np.ndarray,
    reasons: list[str] | None = None,
    mass: float | None = None,
    gravity: np.ndarray | None = None,
    max_penetration: float = defaults.MAX_PENETRATION,
) -> dict[str, Any]:
    """A hand grasp's contacts per link, closure, ε, hold torques against limits, penetration.

    Parameters
    ----------
    hand_name : str
        The hand model's name or file.
    object_name : str
        The object as given (a primitive spec or a mesh file).
    evaluation : graspkit.scene.Evaluation
        What :func:`graspkit.scene.evaluate` found.
    palm_pose : ndarray, shape (4, 4)
        The palm in the object frame.
    quaternion : ndarray, shape (4,)
        The palm's orientation as a unit quaternion ``(w, x, y, z)`` (for the reader).
    reasons : list of str, optional
        Why each finger stopped closing (:class:`graspkit.scene.CloseResult`), if it closed.
    mass : float, optional
        The object's mass (kg) the hold resists.
    gravity : ndarray, shape (3,), optional
        Gravity in the object frame (m/s²).
    max_penetration : float
        The deepest penetration (m) a physical grasp may have; a deeper one leads the text
        with a warning (every number below it describes an impossible grasp).

    Returns
    -------
    dict
        JSON-ready (not computable values as null): ``hand``, ``object``, ``palm_pose``
        (4 × 4), ``palm_position``, ``palm_quaternion``, ``theta``, ``joint_names``,
        ``closing`` (per finger, or null), ``contact_model`` (:func:`contact_model_json`:
        what ``graspkit validate`` rebuilds the grasp with), ``contacts`` (``body``,
        ``finger``, ``depth``, ``distance``, ``position``, ``normal``), ``links`` (contacts
        per link), ``closure`` (as in :func:`graspkit.io.report.json_report`), ``epsilon``,
        ``hold`` (``feasible``, ``status``, ``mass``, ``gravity``, ``forces``, ``torques``,
        ``certificate``, ``joints``: per joint ``name``, ``torque``, ``lower``, ``upper``,
        ``within``), ``holds``, ``penetration``, ``max_penetration``, ``penetrates`` (deeper
        than ``max_penetration``); and ``text``, the readable report.

    """
    grasp = evaluation.grasp
    hand = grasp.hand
    contacts = list(grasp.scene_contacts)
    closure, hold = evaluation.closure, evaluation.hold
    limits, within = evaluation.torque_limits, evaluation.within_limits
    torques = hold.torques if hold.feasible else None
    names = list(hand.joint_names)
    per_link = Counter(c.body for c in contacts)
    joints = [
        {
            "name": name,
            "torque": None if torques is None else json_number(torques[j]),
            "lower": _limit(limits[j, 0]),
            "upper": _limit(limits[j, 1]),
            "within": bool(within[j]),
        }
        for j, name in enumerate(names)
    ]
    report: dict[str, Any] = {
        "hand": hand_name,
        "object": object_name,
        "palm_pose": json_array(palm_pose),
        "palm_position": json_array(palm_pose[:3, 3]),
        "palm_quaternion": json_array(quaternion),
        "theta": json_array(grasp.theta),
        "joint_names": names,
        "closing": None if reasons is None else list(reasons),
        "contact_model": contact_model_json(grasp.grasp.models),
        "contacts": [_contact_json(c) for c in contacts],
        "links": dict(per_link),
        "closure": json_report(grasp.grasp, closure, None)["closure"],
        "epsilon": json_number(evaluation.epsilon),
        "hold": {
            "feasible": bool(hold.feasible),
            "status": hold.forces.status.value,
            "mass": json_number(mass),
            "gravity": json_array(gravity),
            "forces": json_array(hold.forces.forces),
            "torques": json_array(torques),
            "certificate": json_array(hold.forces.certificate),
            "joints": joints,
        },
        "holds": bool(evaluation.holds),
        "penetration": json_number(evaluation.penetration),
        "max_penetration": json_number(max_penetration),
        "penetrates": bool(evaluation.penetration > max_penetration),
    }
    report["text"] = "\n".join(
        _header(report, grasp, contacts)[:1]
        + _penetration_warning(report)
        + _header(report, grasp, contacts)[1:]
        + _contact_lines(contacts)
        + _closure_lines(closure)
        + [f"Epsilon (L1, exact cones): {number(evaluation.epsilon, 6)}"]
        + _hold_lines(report, hold, grasp)
        + [
            f"Penetration (deepest link into the object): "
            f"{number(1000 * evaluation.penetration, 4)} mm"
        ]
    )
    return report


def _penetration_warning(report: dict[str, Any]) -> list[str]:
    """The line that leads a report of a hand inside the object, or none."""
    if not report["penetrates"]:
        return []
    depth, allowed = 1000 * report["penetration"], 1000 * report["max_penetration"]
    return [
        f"  WARNING: the hand penetrates the object by {number(depth, 4)} mm, over the "
        f"{number(allowed, 4)} mm allowed: no real grasp has these contacts, and the answers "
        "below describe an impossible one; move the palm out (--palm-pose)"
    ]


def _header(report: dict[str, Any], grasp: Any, contacts: list[Any]) -> list[str]:
    kinds = Counter(m.describe() for m in grasp.grasp.models)
    models = ", ".join(f"{count} x {kind}" for kind, count in kinds.items())
    lines = [
        f"Hand {report['hand']!r} on {report['object']}: {len(contacts)} contacts on "
        f"{len(report['links'])} links, {models}",
        f"  palm in the object frame: position {vector(report['palm_position'])} m, "
        f"quaternion (w, x, y, z) {vector(report['palm_quaternion'])}",
        f"  theta {vector(grasp.theta)}",
    ]
    if report["closing"] is not None:
        stops = ", ".join(f"{i} {why}" for i, why in enumerate(report["closing"]))
        lines.append(f"  closed; fingers stopped on: {stops}")
    return lines


def _contact_lines(contacts: list[Any]) -> list[str]:
    width = max([4] + [len(c.body) for c in contacts])
    lines = [
        "Contacts (object frame, per link):",
        f"  {'#':>2}  {'link':<{width}}  {'finger':>6}  {'distance (mm)':>13}  "
        "point (mm); inward normal",
    ]
    for i, c in enumerate(contacts):
        lines.append(
            f"  {i:>2}  {c.body:<{width}}  {_finger(c.finger):>6}  "
            f"{number(1000 * c.distance, 4):>13}  {vector(1000 * np.asarray(c.position))}; "
            f"{vector(c.normal, 3)}"
        )
    return lines


def _closure_lines(closure: Any) -> list[str]:
    return [
        f"Force closure ({closure.cone} cones): {VERDICTS[closure.status]}",
        f"  why: {closure_reason(closure)}",
        f"  rank G = {closure.rank} of {closure.grasp.wrench_dim}",
        f"  certificate verified independently: {'yes' if closure.verify() else 'no'}",
    ]


def _hold_lines(report: dict[str, Any], hold: Any, grasp: Any) -> list[str]:
    info = report["hold"]
    load = f"mass {number(info['mass'], 4)} kg, gravity {vector(info['gravity'])} m/s^2"
    if hold.feasible:
        verdict = "every torque within its limits" if report["holds"] else "some torque too large"
        lines = [f"Hold against gravity ({load}): feasible, {verdict}"]
        lines.append("  contact forces (contact frames, N):")
        flat = np.asarray(hold.forces.forces, dtype=float)
        for i, (a, b) in enumerate(pairwise(grasp.grasp.offsets)):
            lines.append(f"    contact {i}: {vector(flat[a:b])}")
    elif hold.forces.status == ForceStatus.INFEASIBLE:
        lines = [
            f"Hold against gravity ({load}): infeasible; proof: v = "
            f"{vector(hold.forces.certificate, 3)}"
        ]
    else:
        lines = [
            f"Hold against gravity ({load}): {NOT_COMPUTABLE}: the solver could not decide "
            f"(solver status {hold.forces.solver_status})"
        ]
    width = max(len(joint["name"]) for joint in info["joints"])
    shown = [abs(joint["torque"]) for joint in info["joints"] if joint["torque"] is not None]
    noise = DISPLAY_NOISE_RTOL * max([1.0, *shown])  # solver noise reads 0, as in vector()
    lines.append(f"  {'joint':<{width}}  {'torque (N m)':>13}  {'limits (N m)':<22}  within")
    for joint in info["joints"]:
        lower = -np.inf if joint["lower"] is None else joint["lower"]
        upper = np.inf if joint["upper"] is None else joint["upper"]
        value = joint["torque"]
        torque = "-" if value is None else number(0.0 if abs(value) < noise else value, 4)
        lines.append(
            f"  {joint['name']:<{width}}  {torque:>13}  {_range_text(lower, upper):<22}  "
            f"{'yes' if joint['within'] else 'no'}"
        )
    return lines


def hand_search_table(hand_name: str, object_name: str, result: Any) -> str:
    """The best grasps of a hand search, ranked: score, closure, penetration, palm position.

    Parameters
    ----------
    hand_name : str
        The hand model's name or file.
    object_name : str
        The object as given.
    result : HandSearchResult
        What :func:`graspkit.synthesis.hand_search` found (best first).

    Returns
    -------
    str
        A heading and one line per grasp; closure and penetration read ``-`` where the result
        does not carry them.

    """
    rows = hand_search_rows(result)
    spent = getattr(result, "evaluations", None)
    after = f" after {spent} evaluations" if isinstance(spent, int) else ""
    lines = [
        f"Best {len(rows)} palm poses of {hand_name!r} on {object_name}{after}:",
        f"{'rank':>4}  {'score':>12}  {'closure':>12}  {'penetration (mm)':>16}  "
        "palm position (mm)",
    ]
    for row in rows:
        closure = {None: "-", True: "yes", False: "no"}[row["is_closure"]]
        depth = "-" if row["penetration"] is None else number(1000 * row["penetration"], 4)
        lines.append(
            f"{row['rank']:>4}  {number(row['score'], 5):>12}  {closure:>12}  {depth:>16}  "
            f"{vector(1000 * np.asarray(row['palm_pose'])[:3, 3])}"
        )
    return "\n".join(lines)


def hand_search_rows(result: Any) -> list[dict[str, Any]]:
    """The grasps of a hand search as JSON-ready rows, best first.

    Parameters
    ----------
    result : HandSearchResult
        What :func:`graspkit.synthesis.hand_search` found.

    Returns
    -------
    list of dict
        ``rank``, ``score``, ``palm_pose`` (4 × 4), ``theta``, ``is_closure`` and
        ``penetration`` (m); the last two None where the result does not carry them.

    """
    closure = getattr(result, "closure", None)
    depth = getattr(result, "penetration", None)
    rows = []
    for i, (pose, theta, score) in enumerate(
        zip(result.palm_poses, result.thetas, result.scores, strict=True)
    ):
        rows.append(
            {
                "rank": i + 1,
                "score": json_number(score),
                "palm_pose": json_array(pose),
                "theta": json_array(theta),
                "is_closure": None if closure is None else bool(closure[i]),
                "penetration": None if depth is None else json_number(depth[i]),
            }
        )
    return rows
