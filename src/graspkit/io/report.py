"""Reports of an analysis: readable text and a JSON-ready dictionary. No mathematics here."""

from __future__ import annotations

from collections import Counter
from itertools import pairwise
from typing import Any

import numpy as np

from graspkit.io.format import NOT_COMPUTABLE, json_array, json_number, number, vector
from graspkit.statics.closure import ClosureResult, ClosureStatus
from graspkit.statics.forces import ForceResult, ForceStatus
from graspkit.statics.grasp import Grasp
from graspkit.statics.quality import QualitySummary


def _vector(values: np.ndarray | None, digits: int = 4) -> str:
    return vector(values, digits)


def _number(value: float | None) -> float | None:
    return json_number(value)


def _array(values: np.ndarray | None) -> list[float] | None:
    return json_array(values)


def _per_contact(grasp: Grasp, flat: np.ndarray) -> list[np.ndarray]:
    return [flat[a:b] for a, b in pairwise(grasp.offsets)]


def closure_reason(result: ClosureResult) -> str:
    """Why the grasp is, or is not, force closure, in one sentence (docs/conventions.md §6).

    Parameters
    ----------
    result : ClosureResult
        The answer and its certificate.

    Returns
    -------
    str
        The reason, quoting the margin or the separating wrench.

    """
    p = result.grasp.wrench_dim
    if result.status == ClosureStatus.CLOSURE:
        return (
            f"G has full rank {p} and an internal force lies strictly inside every cone "
            f"(margin {number(result.margin, 4)})"
        )
    if result.status == ClosureStatus.INCONCLUSIVE:
        return (
            f"the solver could not decide (margin {number(result.margin, 3)}, "
            f"solver status {result.solver_status})"
        )
    if result.rank < p:
        return (
            f"rank G = {result.rank} < {p}: wrenches along {_vector(result.separating_wrench, 3)} "
            "cannot be resisted"
        )
    return (
        "no internal force lies strictly inside the cones "
        f"(margin {number(result.margin, 4)}); every wrench w the contacts apply has "
        f"v·w >= 0 for v = {_vector(result.separating_wrench, 3)}"
    )


def _grasp_lines(grasp: Grasp, name: str | None) -> list[str]:
    kinds = Counter(m.describe() for m in grasp.models)
    models = ", ".join(f"{count} x {kind}" for kind, count in kinds.items())
    dim = "planar" if grasp.planar else "3-D"
    title = f"Grasp {name!r}: " if name else "Grasp: "
    return [
        f"{title}{grasp.num_contacts} contacts ({dim}), {models}",
        f"  torque centre {_vector(grasp.center)}",
    ]


QUALITY_FIELDS = (
    ("epsilon_l1", "epsilon L1 (sum of normal forces <= 1)"),
    ("epsilon_linf", "epsilon Linf (each normal force <= 1)"),
    ("epsilon_exact", "epsilon L1, exact cones"),
    ("volume_l1", "wrench space volume L1"),
    ("volume_linf", "wrench space volume Linf"),
    ("min_singular", "smallest singular value of G"),
    ("isotropy", "isotropy sigma_min / sigma_max"),
    ("ellipsoid_volume", "ellipsoid volume sqrt(det G G^T)"),
)
"""The indices of a :class:`QualitySummary` every report shows, with their labels."""


def quality_notes(quality: QualitySummary) -> dict[str, str]:
    """Why each index that is not computable was skipped, by field name.

    The library's ``notes`` (field → reason); an L∞ index the summary left out (``None``) is
    explained by its Minkowski point count.

    Parameters
    ----------
    quality : QualitySummary
        The quality of one grasp.

    Returns
    -------
    dict of str to str
        Field name to a one-line reason.

    """
    notes = dict(getattr(quality, "notes", None) or {})
    for field in ("volume_linf",):
        if getattr(quality, field) is None and field not in notes:
            notes[field] = (
                f"the Linf wrench space needs {quality.linf_points} Minkowski points; "
                "use fewer --edges or contacts"
            )
    return notes


def quality_lines(quality: QualitySummary) -> list[str]:
    """The quality indices as report lines, with the torque scale they used.

    Parameters
    ----------
    quality : QualitySummary
        The quality of one grasp.

    Returns
    -------
    list of str
        One line per index; an index that is not computable reads ``not computable: reason``.

    """
    notes = quality_notes(quality)
    lines = [
        f"Quality (torque scale {number(quality.torque_scale)} m, {quality.edges} cone edges):"
    ]
    for field, label in QUALITY_FIELDS:
        value = number(getattr(quality, field), note=notes.get(field))
        lines.append(f"  {label + ':':<42}{value}")
    if quality.resistance is not None:
        if np.isposinf(quality.resistance):
            value = "none: the contacts cannot resist the load"
        else:
            value = number(quality.resistance, note=notes.get("resistance"), unit="N")
        lines.append(f"  {'least normal force resisting the load:':<42}{value}")
    if quality.task_epsilon is not None:
        value = number(quality.task_epsilon, note=notes.get("task_epsilon"))
        lines.append(f"  {'task epsilon (scale of the task space):':<42}{value}")
    return lines


def quality_json(quality: QualitySummary) -> dict[str, Any]:
    """The quality indices as a JSON-ready dictionary (not computable values become null).

    Parameters
    ----------
    quality : QualitySummary
        The quality of one grasp.

    Returns
    -------
    dict
        Every index, ``linf_points``, ``resistance_possible``, ``status`` (the linearised
        force-closure answer ε rests on, where the library gives it) and ``notes`` (field →
        reason for each index that is null).

    """
    notes = quality_notes(quality)
    report: dict[str, Any] = {
        "torque_scale": _number(quality.torque_scale),
        "edges": quality.edges,
        **{field: _number(getattr(quality, field)) for field, _ in QUALITY_FIELDS},
        "linf_points": quality.linf_points,
        "resistance": _number(quality.resistance),
        "resistance_possible": None
        if quality.resistance is None or np.isnan(quality.resistance)
        else bool(np.isfinite(quality.resistance)),
        "task_epsilon": _number(quality.task_epsilon),
        "notes": notes,
    }
    status = getattr(quality, "status", None)
    report["status"] = None if status is None else str(getattr(status, "value", status))
    return report


def text_report(
    grasp: Grasp,
    closure: ClosureResult,
    forces: ForceResult | None,
    name: str | None = None,
    quality: QualitySummary | None = None,
) -> str:
    """A readable report of a closure answer, a force distribution and quality indices.

    Parameters
    ----------
    grasp : Grasp
        The grasp.
    closure : ClosureResult
        Its force-closure answer with the certificate.
    forces : ForceResult or None
        Contact forces for the spec's wrench, if it gave one.
    name : str, optional
        The spec's name.
    quality : QualitySummary, optional
        Its quality indices.

    Returns
    -------
    str
        The report; values that are not computable read ``not computable``.

    """
    verdict = {
        ClosureStatus.CLOSURE: "yes",
        ClosureStatus.NOT_CLOSURE: "no",
        ClosureStatus.INCONCLUSIVE: "inconclusive",
    }[closure.status]
    lines = _grasp_lines(grasp, name)
    lines += [
        f"Force closure ({closure.cone} cones): {verdict}",
        f"  why: {closure_reason(closure)}",
        f"  rank G = {closure.rank} of {grasp.wrench_dim}",
        f"  certificate verified independently: {'yes' if closure.verify() else 'no'}",
    ]
    if closure.internal_force is not None:
        lines.append("  internal force (contact frames, sum of normal forces = 1):")
        for i, part in enumerate(_per_contact(grasp, closure.internal_force)):
            lines.append(f"    contact {i}: {_vector(part)}")
    if forces is not None:
        objective = forces.objective or "feasibility only"
        wrench = _vector(forces.wrench)
        lines.append(f"Contact forces for wrench {wrench} ({objective}, {forces.cone} cones):")
        if forces.status == ForceStatus.FEASIBLE:
            value = "" if forces.value is None else f", objective value {number(forces.value)}"
            lines.append(f"  feasible: yes{value}")
            for i, part in enumerate(_per_contact(grasp, forces.forces)):
                lines.append(f"    contact {i}: x = {_vector(part)}")
        elif forces.status == ForceStatus.INFEASIBLE:
            lines.append(
                "  feasible: no; proof: v·w < 0 while v·(G x) >= 0 for every admissible x, "
                f"v = {_vector(forces.certificate, 3)}"
            )
        else:
            lines.append(f"  feasible: inconclusive (solver status {forces.solver_status})")
        lines.append(f"  verified independently: {'yes' if forces.verify() else 'no'}")
    if quality is not None:
        lines += quality_lines(quality)
    return "\n".join(lines)


def json_report(
    grasp: Grasp,
    closure: ClosureResult,
    forces: ForceResult | None,
    name: str | None = None,
    quality: QualitySummary | None = None,
) -> dict[str, Any]:
    """The same content as :func:`text_report` as a JSON-ready dictionary.

    Parameters
    ----------
    grasp : Grasp
        The grasp.
    closure : ClosureResult
        Its force-closure answer with the certificate.
    forces : ForceResult or None
        Contact forces for the spec's wrench, if it gave one.
    name : str, optional
        The spec's name.
    quality : QualitySummary, optional
        Its quality indices.

    Returns
    -------
    dict
        ``name``, ``grasp``, ``closure``, ``forces`` and ``quality``; values that are not
        computable are None.

    """
    report: dict[str, Any] = {
        "name": name,
        "grasp": {
            "num_contacts": grasp.num_contacts,
            "planar": grasp.planar,
            "models": [m.describe() for m in grasp.models],
            "center": _array(grasp.center),
        },
        "closure": {
            "status": closure.status.value,
            "is_closure": bool(closure.is_closure),
            "reason": closure_reason(closure),
            "cone": closure.cone,
            "edges": closure.edges,
            "rank": int(closure.rank),
            "wrench_dim": grasp.wrench_dim,
            "margin": _number(closure.margin),
            "internal_force": _array(closure.internal_force),
            "separating_wrench": _array(closure.separating_wrench),
            "verified": bool(closure.verify()),
            "solver_status": closure.solver_status,
        },
        "forces": None,
        "quality": None if quality is None else quality_json(quality),
    }
    if forces is not None:
        report["forces"] = {
            "status": forces.status.value,
            "feasible": bool(forces.feasible),
            "wrench": _array(forces.wrench),
            "objective": forces.objective,
            "cone": forces.cone,
            "value": None if forces.value is None else _number(forces.value),
            "forces": _array(forces.forces),
            "normal_forces": _array(forces.normal_forces),
            "certificate": _array(forces.certificate),
            "verified": bool(forces.verify()),
            "solver_status": forces.solver_status,
        }
    return report


def ranking_table(rows: list[dict[str, Any]]) -> str:
    """A table of grasps sorted by ε, best first: rank, ε, closure, torque scale, source.

    Parameters
    ----------
    rows : list of dict
        ``source``, ``epsilon``, ``is_closure`` and ``torque_scale`` per grasp.

    Returns
    -------
    str
        The table; an ε that is not computable reads ``not computable``.

    """
    header = f"{'rank':>4}  {'epsilon':>14}  {'closure':>7}  {'torque scale':>12}  grasp"
    lines = [header, "-" * len(header)]
    for place, row in enumerate(rows, start=1):
        closure = "yes" if row["is_closure"] else "no"
        lines.append(
            f"{place:>4}  {number(row['epsilon']):>14}  {closure:>7}  "
            f"{number(row['torque_scale']):>12}  {row['source']}"
        )
    return "\n".join(lines)


def hand_report(name: str, hand_grasp: Any, held: Any | None) -> dict[str, Any]:
    """A hand posture's J_h rank, manipulability, indices and, if held, forces and torques.

    Parameters
    ----------
    name : str
        The hand model's name or file.
    hand_grasp : HandGrasp
        The posture and its contacts.
    held : HoldResult or None
        Forces and torques resisting a wrench, if one was given.

    Returns
    -------
    dict
        A JSON-ready dictionary (not computable values as null) whose ``text`` entry is the
        readable report.

    """
    from graspkit.statics import quality

    rows, cols = hand_grasp.J_h.shape
    rank = hand_grasp.jacobian_rank
    manipulable = bool(hand_grasp.is_manipulable())
    indices = {
        "singularity_distance": quality.singularity_distance(hand_grasp),
        "manipulability_volume": quality.manipulability_volume(hand_grasp),
        "transformation_uniformity": quality.transformation_uniformity(hand_grasp),
    }
    report: dict[str, Any] = {
        "model": name,
        "theta": _array(hand_grasp.theta),
        "J_h_shape": [rows, cols],
        "J_h_rank": rank,
        "manipulable": manipulable,
        "internal_motions": hand_grasp.internal_motion_count,
        **{key: _number(value) for key, value in indices.items()},
        "hold": None,
    }
    fingers, joints = len(hand_grasp.hand.fingers), hand_grasp.hand.num_joints
    kinds = Counter(m.describe() for m in hand_grasp.grasp.models)
    models = ", ".join(f"{count} x {kind}" for kind, count in kinds.items())
    lines = [
        f"Hand {name!r}: {fingers} fingers, {joints} joints, contacts: {models}",
        f"  theta {_vector(hand_grasp.theta)}",
        f"  J_h {rows} x {cols}, rank {rank}; "
        f"manipulable: {'yes' if manipulable else 'no'}; "
        f"internal finger motions: {report['internal_motions']}",
        f"  singularity distance sigma_min(H_O): {number(indices['singularity_distance'])}",
        f"  manipulability volume sqrt(det H_O H_O^T): {number(indices['manipulability_volume'])}",
        "  transformation uniformity sigma_max/sigma_min: "
        + number(
            indices["transformation_uniformity"],
            note="H_O is singular" if indices["singularity_distance"] == 0 else None,
        ),
    ]
    if held is not None:
        report["hold"] = {
            "feasible": held.feasible,
            "status": held.forces.status.value,
            "forces": _array(held.forces.forces),
            "torques": _array(held.torques),
            "certificate": _array(held.forces.certificate),
        }
        if held.feasible:
            lines.append(f"  contact forces {_vector(held.forces.forces)}")
            lines.append(f"  joint torques (N m) {_vector(held.torques)}")
        elif held.forces.status == ForceStatus.INFEASIBLE:
            lines.append(
                "  the contacts cannot resist this wrench; proof: v = "
                f"{_vector(held.forces.certificate, 3)}"
            )
        else:
            lines.append(
                f"  contact forces: {NOT_COMPUTABLE}: the solver could not decide "
                f"(solver status {held.forces.solver_status})"
            )
    report["text"] = "\n".join(lines)
    return report


def _limit(value: float) -> float | None:
    """A joint limit for JSON: None for an unbounded side (±inf)."""
    return None if np.isinf(value) else float(value) + 0.0


def _limits_text(lower: float | None, upper: float | None) -> str:
    """``[lower, upper]``; ``unbounded`` for a side that is None, or for the whole joint."""
    if lower is None and upper is None:
        return "unbounded"
    low = "unbounded" if lower is None else f"{lower:.6g}"
    high = "unbounded" if upper is None else f"{upper:.6g}"
    return f"[{low}, {high}]"


def coupling_formula(coupling: Any) -> str:
    """A coupling as a readable formula: ``a = a0 + c0 + c1 (b - b0) + c2 (b - b0)^2 + ...``.

    Parameters
    ----------
    coupling : Coupling
        ``joint − reference = Σ_k polycoef[k] (source − source_reference)^k``; without a
        source, ``joint = reference + polycoef[0]``.

    Returns
    -------
    str
        The formula, zero terms left out (``a = b`` for a plain mimic joint), a held joint
        marked ``(fixed)``.

    """
    coefficients = [float(c) for c in coupling.polycoef]
    offset = float(coupling.reference) + (coefficients[0] if coefficients else 0.0)
    if coupling.source is None:
        return f"{coupling.joint} = {offset:.6g} (fixed)"
    shift = float(coupling.source_reference)
    base = f"({coupling.source} - {shift:.6g})" if shift else coupling.source
    terms = [f"{offset:.6g}"] if offset else []
    for k, c in enumerate(coefficients[1:], start=1):
        if c:
            power = f"^{k}" if k > 1 else ""
            factor = {1.0: "", -1.0: "-"}.get(c, f"{c:.6g} ")
            terms.append(f"{factor}{base}{power}")
    text = " + ".join(terms).replace("+ -", "- ") or "0"
    return f"{coupling.joint} = {text}"


def hand_structure_json(name: str, hand: Any) -> dict[str, Any]:
    """A hand's structure as a JSON-ready dictionary: palm, base joints, fingers, couplings.

    Parameters
    ----------
    name : str
        The hand model's name or file.
    hand : Hand
        The loaded hand.

    Returns
    -------
    dict
        ``model``, ``palm``, ``num_joints``, ``joint_names`` (the order of ``theta``),
        ``joint_limits`` (``[lower, upper]``, null for an unbounded side), ``base_joints``
        (name to held value), ``fingers`` (each ``name``, ``tip`` and its chain ``joints``
        palm to tip: ``name``, ``index`` in ``theta`` or null, ``lower``, ``upper``,
        ``coupled_to``) and ``couplings`` (the polynomial's fields and its ``formula``).

    """
    index = {joint: j for j, joint in enumerate(hand.joint_names)}
    coupled = {c.joint: c for c in hand.couplings}
    fingers = []
    for finger, names, limits in zip(
        hand.fingers, hand.finger_joints, hand.finger_limits, strict=True
    ):
        joints = []
        for joint, (lower, upper) in zip(names, limits, strict=True):
            coupling = coupled.get(joint)
            joints.append(
                {
                    "name": joint,
                    "index": index.get(joint),
                    "lower": _limit(lower),
                    "upper": _limit(upper),
                    "coupled_to": None if coupling is None else coupling.source,
                    "fixed": coupling is not None and coupling.source is None,
                }
            )
        fingers.append({"name": finger.name, "tip": finger.tip, "joints": joints})
    return {
        "model": name,
        "palm": hand.palm,
        "num_joints": hand.num_joints,
        "joint_names": list(hand.joint_names),
        "joint_limits": [[_limit(lo), _limit(hi)] for lo, hi in hand.joint_limits],
        "base_joints": {joint: float(value) for joint, value in hand.base_joints.items()},
        "fingers": fingers,
        "couplings": [
            {
                "joint": c.joint,
                "source": c.source,
                "polycoef": [float(x) for x in c.polycoef],
                "reference": float(c.reference),
                "source_reference": float(c.source_reference),
                "formula": coupling_formula(c),
            }
            for c in hand.couplings
        ],
    }


def hand_structure_text(name: str, hand: Any) -> str:
    """The content of :func:`hand_structure_json` as readable lines.

    Parameters
    ----------
    name : str
        The hand model's name or file.
    hand : Hand
        The loaded hand.

    Returns
    -------
    str
        The palm, the base joints held fixed with their values, per finger its tip and its
        joints (``theta`` index, name, limits or ``unbounded``, coupling), and the couplings,
        each ``coupled: formula``.

    """
    report = hand_structure_json(name, hand)
    couplings = report["couplings"]
    lines = [
        f"Hand {name!r}: palm {report['palm']!r}, {len(report['fingers'])} fingers, "
        f"{report['num_joints']} independent joints (the order of --theta), "
        f"{len(couplings)} coupled"
    ]
    if report["base_joints"]:
        lines.append("Base joints (above the palm, held fixed):")
        width = max(len(joint) for joint in report["base_joints"])
        lines += [
            f"  {joint:<{width}} = {value:.6g}" for joint, value in report["base_joints"].items()
        ]
    else:
        lines.append("Base joints (above the palm, held fixed): none")
    formulas = {c["joint"]: c["formula"] for c in couplings}
    for finger in report["fingers"]:
        joints = finger["joints"]
        lines.append(f"Finger {finger['name']!r}: tip {finger['tip']!r}, {len(joints)} joints")
        width = max(len(joint["name"]) for joint in joints)
        for joint in joints:
            where = "-" if joint["index"] is None else f"[{joint['index']}]"
            limits = _limits_text(joint["lower"], joint["upper"])
            line = f"  {where:>5} {joint['name']:<{width}}  {limits}"
            if joint["name"] in formulas:
                line += f"  coupled: {formulas[joint['name']]}"
            lines.append(line)
    if couplings:
        lines.append("Couplings (joint equalities, mimic joints):")
        lines += [f"  coupled: {c['formula']}" for c in couplings]
    else:
        lines.append("Couplings: none")
    return "\n".join(lines)


def search_table(source: str, result: Any) -> str:
    """The best grasps of a search, ranked: ε and the contact points (mm).

    Parameters
    ----------
    source : str
        The mesh file.
    result : SearchResult
        What :func:`graspkit.synthesis.search` found.

    Returns
    -------
    str
        A heading and one line per grasp.

    """
    lines = [
        f"Best {len(result.scores)} grasps on {source} after {result.evaluations} evaluations "
        f"(torque scale {number(result.torque_scale, 4)} m):",
        f"{'rank':>4}  {'epsilon':>14}  contacts (mm)",
    ]
    for place, (score, points) in enumerate(
        zip(result.scores, result.grasps.positions, strict=True)
    ):
        contacts = "  ".join(_vector(1000 * p, 3) for p in points)
        lines.append(f"{place + 1:>4}  {number(score, 5):>14}  {contacts}")
    rejected = int(getattr(result, "rejected", 0))
    if rejected:
        spacing = number(getattr(result, "min_spacing", float("nan")), 4)
        lines.append(
            f"every grasp has its contacts at least {spacing} m apart; {rejected} of the "
            f"{result.evaluations} proposals broke --min-spacing and were discarded"
        )
    undecided = int(getattr(result, "undecided", 0))
    if undecided:
        lines.append(
            f"{undecided} of the {result.evaluations} proposals had an epsilon that is not "
            "computable (the closure test was undecided) and were not kept"
        )
    return "\n".join(lines)
