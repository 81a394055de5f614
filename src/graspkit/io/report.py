"""Reports of an analysis: readable text and a JSON-ready dictionary. No mathematics here."""

from __future__ import annotations

from collections import Counter
from itertools import pairwise
from typing import Any

import numpy as np

from graspkit.statics.closure import ClosureResult, ClosureStatus
from graspkit.statics.forces import ForceResult, ForceStatus
from graspkit.statics.grasp import Grasp
from graspkit.statics.quality import QualitySummary
from graspkit.tolerances import DISPLAY_NOISE_RTOL


def _vector(values: np.ndarray | None, digits: int = 4) -> str:
    """``(a, b, …)`` with solver noise (below 1e-8 of the largest entry) shown as 0."""
    if values is None:
        return "-"
    array = np.asarray(values, dtype=float)
    noise = DISPLAY_NOISE_RTOL * max(1.0, float(np.max(np.abs(array), initial=0.0)))
    array = np.where(np.abs(array) < noise, 0.0, array) + 0.0
    return "(" + ", ".join(f"{v:.{digits}g}" for v in array) + ")"


def _number(value: float | None) -> float | None:
    """A JSON-safe float: non-finite numbers become ``None``."""
    if value is None or not np.isfinite(value):
        return None
    return float(value)


def _array(values: np.ndarray | None) -> list[float] | None:
    return None if values is None else [float(v) + 0.0 for v in np.asarray(values)]


def _per_contact(grasp: Grasp, flat: np.ndarray) -> list[np.ndarray]:
    return [flat[a:b] for a, b in pairwise(grasp.offsets)]


def closure_reason(result: ClosureResult) -> str:
    """Why the grasp is, or is not, force closure, in one sentence."""
    p = result.grasp.wrench_dim
    if result.status == ClosureStatus.CLOSURE:
        return (
            f"G has full rank {p} and an internal force lies strictly inside every cone "
            f"(margin {result.margin:.4g})"
        )
    if result.status == ClosureStatus.INCONCLUSIVE:
        return (
            f"the solver could not decide (margin {result.margin:.3g}, "
            f"solver status {result.solver_status})"
        )
    if result.rank < p:
        return (
            f"rank G = {result.rank} < {p}: wrenches along {_vector(result.separating_wrench, 3)} "
            "cannot be resisted"
        )
    return (
        "no internal force lies strictly inside the cones "
        f"(margin {result.margin:.4g}); every wrench w the contacts apply has "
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


def _optional(value: float | None, missing: str) -> str:
    return missing if value is None else f"{value:.6g}"


def quality_lines(quality: QualitySummary) -> list[str]:
    """The quality indices as report lines, with the torque scale they used."""
    skipped = f"skipped ({quality.linf_points} Minkowski points; use fewer --edges)"
    lines = [
        f"Quality (torque scale {quality.torque_scale:.6g} m, {quality.edges} cone edges):",
        f"  epsilon L1 (sum of normal forces <= 1):   {quality.epsilon_l1:.6g}",
        f"  epsilon Linf (each normal force <= 1):    {_optional(quality.epsilon_linf, skipped)}",
        f"  wrench space volume L1:                   {quality.volume_l1:.6g}",
        f"  wrench space volume Linf:                 {_optional(quality.volume_linf, skipped)}",
        f"  smallest singular value of G:             {quality.min_singular:.6g}",
        f"  isotropy sigma_min / sigma_max:           {quality.isotropy:.6g}",
        f"  ellipsoid volume sqrt(det G G^T):         {quality.ellipsoid_volume:.6g}",
    ]
    if quality.resistance is not None:
        lines.append(f"  least normal force resisting the load:    {quality.resistance:.6g} N")
    if quality.task_epsilon is not None:
        lines.append(f"  task epsilon (scale of the task space):   {quality.task_epsilon:.6g}")
    return lines


def quality_json(quality: QualitySummary) -> dict[str, Any]:
    """The quality indices as a JSON-ready dictionary (non-finite values become null)."""
    return {
        "torque_scale": quality.torque_scale,
        "edges": quality.edges,
        "epsilon_l1": _number(quality.epsilon_l1),
        "epsilon_linf": _number(quality.epsilon_linf),
        "volume_l1": _number(quality.volume_l1),
        "volume_linf": _number(quality.volume_linf),
        "linf_points": quality.linf_points,
        "min_singular": _number(quality.min_singular),
        "isotropy": _number(quality.isotropy),
        "ellipsoid_volume": _number(quality.ellipsoid_volume),
        "resistance": _number(quality.resistance),
        "resistance_possible": None
        if quality.resistance is None
        else bool(np.isfinite(quality.resistance)),
        "task_epsilon": _number(quality.task_epsilon),
    }


def text_report(
    grasp: Grasp,
    closure: ClosureResult,
    forces: ForceResult | None,
    name: str | None = None,
    quality: QualitySummary | None = None,
) -> str:
    """A readable report of a closure answer, a force distribution and quality indices."""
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
            value = "" if forces.value is None else f", objective value {forces.value:.6g}"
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
    """The same content as :func:`text_report` as a JSON-ready dictionary."""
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
    """A table of grasps sorted by ε, best first: rank, ε, closure, torque scale, source."""
    header = f"{'rank':>4}  {'epsilon':>10}  {'closure':>7}  {'torque scale':>12}  grasp"
    lines = [header, "-" * len(header)]
    for place, row in enumerate(rows, start=1):
        closure = "yes" if row["is_closure"] else "no"
        lines.append(
            f"{place:>4}  {row['epsilon']:>10.6g}  {closure:>7}  {row['torque_scale']:>12.6g}  "
            f"{row['source']}"
        )
    return "\n".join(lines)


def hand_report(name: str, hand_grasp: Any, held: Any | None) -> dict[str, Any]:
    """A hand posture's J_h rank, manipulability, indices and, if held, forces and torques.

    Returns a JSON-ready dictionary whose ``text`` entry is the readable report.
    """
    from graspkit.statics import quality

    jacobian = hand_grasp.J_h
    rank = int(np.linalg.matrix_rank(jacobian))
    manipulable = bool(hand_grasp.is_manipulable())
    indices = {
        "singularity_distance": quality.singularity_distance(hand_grasp),
        "manipulability_volume": quality.manipulability_volume(hand_grasp),
        "transformation_uniformity": quality.transformation_uniformity(hand_grasp),
    }
    report: dict[str, Any] = {
        "model": name,
        "theta": _array(hand_grasp.theta),
        "J_h_shape": list(jacobian.shape),
        "J_h_rank": rank,
        "manipulable": manipulable,
        "internal_motions": int(hand_grasp.internal_motions().shape[1]),
        **{key: _number(value) for key, value in indices.items()},
        "hold": None,
    }
    fingers, joints = len(hand_grasp.hand.fingers), hand_grasp.hand.num_joints
    lines = [
        f"Hand {name!r}: {fingers} fingers, {joints} joints, "
        f"contacts: {hand_grasp.grasp.models[0].describe()}",
        f"  theta {_vector(hand_grasp.theta)}",
        f"  J_h {jacobian.shape[0]} x {jacobian.shape[1]}, rank {rank}; "
        f"manipulable: {'yes' if manipulable else 'no'}; "
        f"internal finger motions: {report['internal_motions']}",
        f"  singularity distance sigma_min(H_O): {indices['singularity_distance']:.6g}",
        f"  manipulability volume sqrt(det H_O H_O^T): {indices['manipulability_volume']:.6g}",
        "  transformation uniformity sigma_max/sigma_min: "
        f"{indices['transformation_uniformity']:.6g}",
    ]
    if held is not None:
        report["hold"] = {
            "feasible": held.feasible,
            "forces": _array(held.forces.forces),
            "torques": _array(held.torques),
            "certificate": _array(held.forces.certificate),
        }
        if held.feasible:
            lines.append(f"  contact forces {_vector(held.forces.forces)}")
            lines.append(f"  joint torques (N m) {_vector(held.torques)}")
        else:
            lines.append(
                "  the contacts cannot resist this wrench; proof: v = "
                f"{_vector(held.forces.certificate, 3)}"
            )
    report["text"] = "\n".join(lines)
    return report


def search_table(source: str, result: Any) -> str:
    """The best grasps of a search, ranked: ε and the contact points (mm)."""
    lines = [
        f"Best {len(result.scores)} grasps on {source} after {result.evaluations} evaluations "
        f"(torque scale {result.torque_scale:.4g} m):",
        f"{'rank':>4}  {'epsilon':>10}  contacts (mm)",
    ]
    for place, (score, points) in enumerate(
        zip(result.scores, result.grasps.positions, strict=True)
    ):
        contacts = "  ".join(_vector(1000 * p, 3) for p in points)
        lines.append(f"{place + 1:>4}  {score:>10.5g}  {contacts}")
    return "\n".join(lines)
