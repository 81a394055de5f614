"""How well do graspkit's analytic metrics predict whether a grasp holds in MuJoCo?

    python benchmarks/study_sim_vs_metrics.py [--per-object 40] [--workers 2] [--out FILE]

Grasps (random and searched; point contacts and hand grasps; shipped meshes, primitives and
YCB objects) are simulated under DexGraspBench's protocol (``graspkit.sim``), and each analytic
metric is scored as a predictor of the simulated success by its ROC AUC (the Mann–Whitney
statistic, from scipy):

* closure (exact cones), ε L1 with exact and with linearised (8-edge) cones, ε L∞;
* the least peak normal force resisting the six loads (``contact_forces`` with
  ``min_max_normal`` against each disturbance, the largest over the six; lower is better,
  infinite when some load cannot be resisted), and for hand grasps the same with the joint
  torques held within the file's limits;
* isotropy (σ_min / σ_max of the scaled grasp map).

The contacts are judged with the models the simulator uses: hand grasps with elliptic soft
fingers of μ = 0.6 and γ = 0.02 (MuJoCo's condim 4 with elliptic cones), point contacts with
their own models. Every disagreement between "resists the six loads" and the simulation is put
in a category by a test on that grasp (printed with its rule). Prints the success rates, the AUC
table, the categories and simulated evaluations per second.
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.stats import mannwhitneyu

import graspkit as gk
from _common import load_hand  # the Shadow hand with its pre-grasp and approach
from graspkit import hand, objects, scene, sim, synthesis
from graspkit.sim import DexGraspBench, hand_world, replay, worlds
from graspkit.sim.linear import step_response

REPO = Path(__file__).resolve().parents[1]
SHIPPED = ("cup", "l_bracket", "cone", "torus")
YCB = ("013_apple", "025_mug", "006_mustard_bottle", "011_banana", "055_baseball")
HAND_MODEL = gk.EllipticSoftFinger(0.6, 0.02)
"""The hand contacts as MuJoCo's condim-4 elliptic cones with the protocol's friction."""


def auc(score: np.ndarray, success: np.ndarray) -> float:
    """ROC AUC of ``score`` for ``success``: U / (n₁ n₀) of the Mann–Whitney test (ties ½)."""
    positive, negative = score[success], score[~success]
    if len(positive) == 0 or len(negative) == 0:
        return float("nan")
    u = mannwhitneyu(positive, negative, alternative="two-sided").statistic
    return float(u) / (len(positive) * len(negative))


def loads(
    grasp: gk.Grasp,
    centre: np.ndarray,
    protocol: DexGraspBench,
    rotation: np.ndarray | None = None,
) -> np.ndarray:
    """The wrenches the contacts must apply to balance each disturbance, ``(k, ..., 6)``.

    A disturbance ``(f, τ)`` acts at the centre of mass ``c``; about the grasp's centre ``o``
    it is ``(f, τ + (c − o) × f)``, and the contacts must apply its negative. The protocol's
    pushes are along the world's axes: in the object frame they are ``Rᵀ f`` for the object's
    orientation ``R`` in the world (``rotation``, default the identity).
    """
    turn = np.eye(3) if rotation is None else rotation
    arm = centre - np.asarray(grasp.center)  # (..., 3)
    out = []
    for wrench in protocol.wrenches:
        force = np.broadcast_to(turn.T @ wrench[:3], arm.shape)
        torque = turn.T @ wrench[3:]
        out.append(-np.concatenate([force, torque + np.cross(arm, force)], axis=-1))
    return np.array(out)


def point_metrics(
    grasp: gk.Grasp,
    centre: np.ndarray,
    protocol: DexGraspBench,
    rotation: np.ndarray | None = None,
) -> dict:
    """Every metric of a batch of point-contact grasps on an object whose centre of mass is
    ``centre``."""
    least = np.zeros(grasp.batch_shape)
    for wrench in loads(grasp, centre, protocol, rotation):
        found = gk.contact_forces(grasp, wrench, objective="min_max_normal")
        peak = np.where(
            found.feasible, np.max(np.nan_to_num(found.normal_forces, nan=np.inf), axis=-1), np.inf
        )
        least = np.maximum(least, peak)
    return {
        "closure": np.asarray(gk.force_closure(grasp, cone="exact").is_closure, dtype=float),
        "eps_exact": np.asarray(gk.quality.epsilon(grasp, cone="exact"), dtype=float),
        "eps_linear": np.asarray(gk.quality.epsilon(grasp), dtype=float),
        "eps_linf": np.asarray(gk.quality.epsilon(grasp, norm="Linf"), dtype=float),
        "least_normal": least,
        "least_normal_limits": np.array(least, dtype=float),  # no joints: the same
        "actuated": np.asarray(np.isfinite(least), dtype=float),  # no actuators: the same
        "isotropy": np.asarray(gk.quality.isotropy(grasp), dtype=float),
        **bench_metrics(grasp),
    }


BENCH_MODEL = gk.SoftFinger(0.3, 0.01)
"""The contacts DexGraspBench scores its metrics with: half its friction (μ 0.3, μ_t 0.01)."""


def bench_metrics(grasp: gk.Grasp) -> dict[str, np.ndarray]:
    """DexGraspBench's dfc, tdg and qp of the same contacts, with the benchmark's friction."""
    bench = gk.Grasp(grasp.positions, grasp.rotations, BENCH_MODEL)
    return {
        "dfc": np.asarray(gk.quality.dfc(bench), dtype=float),
        "tdg": np.asarray(gk.quality.tdg(bench), dtype=float),
        "qp": np.asarray(gk.quality.qp(bench), dtype=float),
    }


def hand_metrics(grasps: list, protocol: DexGraspBench) -> dict[str, np.ndarray]:
    """Every metric of a list of hand grasps (their contacts re-modelled as HAND_MODEL)."""
    rows = {
        k: []
        for k in (
            "closure",
            "eps_exact",
            "eps_linear",
            "eps_linf",
            "least_normal",
            "least_normal_limits",
            "isotropy",
            "squeeze_within_limits",
            "actuated",
            "grasp_depth",
            "dfc",
            "tdg",
            "qp",
        )
    }
    worlds_by_scene: dict[int, object] = {}
    for item in grasps:
        judged = gk.HandGrasp.from_scene(item.scene, item.theta, item.palm_pose, HAND_MODEL)
        centre = item.scene.object.center_of_mass
        turn = item.scene.object_pose(item.palm_pose)[:3, :3]  # the object in the world
        metrics = point_metrics(judged.grasp, centre, protocol, turn)
        limits = scene.torque_limits(item.scene)
        limited = 0.0
        for wrench in loads(judged.grasp, centre, protocol, turn):
            held = judged.hold(-wrench)  # hold() takes the external wrench
            inside = held.feasible and np.all(
                (held.torques >= limits[:, 0] - 1e-12) & (held.torques <= limits[:, 1] + 1e-12)
            )
            if not inside:
                limited = np.inf
                break
        metrics["least_normal_limits"] = np.maximum(metrics["least_normal"], limited)
        torques = judged.J_h.T @ replay.squeeze_forces(judged.grasp, protocol)[0]
        inside = (torques >= limits[:, 0] - 1e-12) & (torques <= limits[:, 1] + 1e-12)
        metrics["squeeze_within_limits"] = float(np.all(inside))
        if id(item.scene) not in worlds_by_scene:
            worlds_by_scene[id(item.scene)] = hand_world.HandWorld(
                item.scene.hand, item.scene.object, protocol
            )
        metrics["actuated"] = float(
            actuated(worlds_by_scene[id(item.scene)], judged, centre, protocol)
        )
        metrics["grasp_depth"] = object_depth(worlds_by_scene[id(item.scene)], judged)
        for key in rows:
            rows[key].append(float(metrics[key]))
    return {k: np.array(v) for k, v in rows.items()}


def object_depth(world, judged: gk.HandGrasp) -> float:
    """The deepest penetration (m) of the hand in the object at the grasp posture, as MuJoCo
    collides them (the convex pieces), hand–object contacts only."""
    import mujoco

    model, data = world.model, world.data
    data.qpos[:] = world.qpos(judged.theta, judged.scene.object_pose(judged.palm_pose))
    mujoco.mj_fwdPosition(model, data)
    depths = [
        -float(contact.dist)
        for contact in data.contact[: data.ncon]
        if world.body in model.geom_bodyid[[contact.geom1, contact.geom2]]
    ]
    return max([0.0, *depths])


def actuated(world, judged: gk.HandGrasp, centre: np.ndarray, protocol: DexGraspBench) -> bool:
    """Whether the hand's own actuators, within their ranges, can resist each of the six loads.

    The statics with the actuation written out (linearised cones, HiGHS): contact forces
    ``x = S λ`` (``λ ≥ 0``) with ``G x = −w`` and joint torques ``J_hᵀ x = Lᵀ u``, where
    ``L = ∂ length/∂θ`` are the actuators' moment arms (MuJoCo's lengths by differences) and
    each actuator force ``u_a`` lies within its force range and, for a position servo, within
    ``kp (ctrl − length)`` over its control range. An under-actuated hand (the Shadow hand
    drives J1 + J0 of each finger through one tendon) may have contact forces in the cones
    whose torques no actuator command makes.
    """
    import mujoco
    from scipy.optimize import linprog

    model, data = world.model, world.data
    object_pose = judged.scene.object_pose(judged.palm_pose)

    def lengths(theta):
        data.qpos[:] = world.qpos(theta, object_pose)
        mujoco.mj_fwdPosition(model, data)
        return data.actuator_length.copy()

    here = lengths(judged.theta)
    step = 1e-6
    arms = np.array(
        [
            (lengths(judged.theta + step * np.eye(len(judged.theta))[j]) - here) / step
            for j in range(len(judged.theta))
        ]
    )  # (n, nu): τ_θ = arms @ u
    gain = model.actuator_gainprm[:, 0]
    low = np.where(model.actuator_forcelimited, model.actuator_forcerange[:, 0], -np.inf)
    high = np.where(model.actuator_forcelimited, model.actuator_forcerange[:, 1], np.inf)
    limited = model.actuator_ctrllimited.astype(bool)
    low = np.where(limited, np.maximum(low, gain * (model.actuator_ctrlrange[:, 0] - here)), low)
    high = np.where(
        limited, np.minimum(high, gain * (model.actuator_ctrlrange[:, 1] - here)), high
    )
    generators = judged.grasp.generator_matrix(8)
    grasp_map, jacobian = judged.grasp.G, judged.J_h
    g, nu = generators.shape[1], model.nu
    equal = np.vstack(
        [
            np.hstack([grasp_map @ generators, np.zeros((6, nu))]),
            np.hstack([jacobian.T @ generators, -arms]),
        ]
    )
    bounds = [(0, None)] * g + [
        (None if not np.isfinite(a) else a, None if not np.isfinite(b) else b)
        for a, b in zip(low, high, strict=True)
    ]
    turn = object_pose[:3, :3]
    for wrench in loads(judged.grasp, centre, protocol, turn):
        found = linprog(
            np.zeros(g + nu),
            A_eq=equal,
            b_eq=np.r_[wrench, np.zeros(len(judged.theta))],
            bounds=bounds,
            method="highs",
        )
        if found.status != 0:
            return False
    return True


def point_sets(per_object: int, seed: int):
    """(name, object, grasp batch) for random and searched point grasps on each object."""
    shipped = [(n, objects.load(REPO / "examples" / "objects" / f"{n}.stl")) for n in SHIPPED]
    ycb = [(n, objects.load_ycb(n)) for n in YCB if n in objects.ycb_names()]
    for name, obj in shipped + ycb:
        for fingers, model in ((3, gk.HardFinger(0.6)), (4, gk.EllipticSoftFinger(0.6, 0.005))):
            points, normals = synthesis.random_grasps(obj, fingers, per_object // 2, seed)
            yield f"{name}/random{fingers}", obj, gk.Grasp.from_normals(points, normals, model)
            found = synthesis.search(
                obj, fingers, model=model, budget=400, seed=seed, top=per_object // 4
            )
            yield f"{name}/search{fingers}", obj, found.grasps


def hand_sets(per_object: int, seed: int):
    """(name, hand grasps) from the hand search (every kept grasp, random phase included)."""
    three = hand.models.load("three_finger")
    for label, obj in (
        ("sphere", objects.Sphere(0.03)),
        ("box", objects.Box([0.05, 0.04, 0.06])),
        ("cylinder", objects.Cylinder(0.025, 0.08)),
    ):
        found = synthesis.hand_search(
            scene.Scene(three, obj), per_object, seed=seed, top=per_object, models=HAND_MODEL
        )
        yield f"three_finger/{label}", found.grasps
    try:
        shadow, opening, approach = load_hand("shadow")
    except ImportError:  # gymnasium-robotics (test extra)
        return
    for name in YCB[:3]:
        in_scene = scene.Scene(shadow, objects.load_ycb(name))
        found = synthesis.hand_search(
            in_scene,
            per_object,
            seed=seed,
            top=per_object,
            models=HAND_MODEL,
            theta0=opening,
            approach=approach,
        )
        yield f"shadow/{name}", found.grasps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-object", type=int, default=40)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--out", type=Path, help="write every grasp's metrics and outcome (.parquet)"
    )
    args = parser.parse_args()
    if args.per_object < 4:
        parser.error("--per-object must be at least 4 (a quarter of it is searched)")
    protocol = DexGraspBench()
    records: list[dict] = []
    items: list[tuple] = []  # per record: (object or None, the grasp) for the categories
    simulated, sim_time = 0, 0.0

    def add(kind: str, name: str, metrics: dict, result: sim.SimResult) -> None:
        for i in range(result.success.size):
            row = {"kind": kind, "set": name, "success": bool(result.success.reshape(-1)[i])}
            row.update({k: float(np.reshape(v, -1)[i]) for k, v in metrics.items()})
            row["displacement"] = float(np.max(result.displacement.reshape(-1, 6)[i]))
            row["rotation"] = float(np.max(result.rotation.reshape(-1, 6)[i]))  # NaN: refused
            row["refused"] = bool(result.refused.reshape(-1)[i])
            records.append(row)

    for name, obj, grasp in point_sets(args.per_object, args.seed):
        metrics = point_metrics(grasp, obj.center_of_mass, protocol)
        start = time.perf_counter()
        result = sim.evaluate(grasp, obj, protocol, workers=args.workers)
        sim_time += time.perf_counter() - start
        simulated += result.success.size
        add("point", name, metrics, result)
        items.extend((obj, grasp[i]) for i in range(result.success.size))
        print(
            f"{name:<32}{result.success.size:>5} grasps  {np.mean(result.success):6.1%} held"
            f"  {int(np.sum(result.refused))} refused"
        )
    for name, grasps in hand_sets(args.per_object, args.seed):
        if not grasps:
            continue
        metrics = hand_metrics(grasps, protocol)
        start = time.perf_counter()
        result = sim.evaluate(grasps, protocol=protocol, workers=args.workers)
        sim_time += time.perf_counter() - start
        simulated += result.success.size
        add("hand", name, metrics, result)
        items.extend((None, g) for g in grasps)
        print(
            f"{name:<32}{result.success.size:>5} grasps  {np.mean(result.success):6.1%} held"
            f"  {int(np.sum(result.refused))} refused"
        )
    report(records, simulated, sim_time, args.workers)
    categories(records, items, protocol, args.workers)
    if args.out:
        import pyarrow as pa
        import pyarrow.parquet as pq

        columns = {key for record in records for key in record}
        rows = [{key: record.get(key) for key in sorted(columns)} for record in records]
        pq.write_table(pa.Table.from_pylist(rows), args.out)


METRICS = (
    ("closure (exact cones)", "closure", 1.0),
    ("eps L1, exact cones", "eps_exact", 1.0),
    ("eps L1, 8-edge cones", "eps_linear", 1.0),
    ("eps Linf, 8-edge cones", "eps_linf", 1.0),
    ("least normal force, six loads", "least_normal", -1.0),
    ("same, joint torques within limits", "least_normal_limits", -1.0),
    ("resists the six loads through the actuators", "actuated", 1.0),
    ("isotropy", "isotropy", 1.0),
    ("DexGraspBench dfc", "dfc", -1.0),
    ("DexGraspBench tdg", "tdg", -1.0),
    ("DexGraspBench qp", "qp", -1.0),
)
"""(label, column, sign): the score is sign × column, higher predicting success."""


def report(records: list[dict], simulated: int, seconds: float, workers: int) -> None:
    success = np.array([r["success"] for r in records])
    kinds = np.array([r["kind"] for r in records])
    print(f"\n{len(records)} grasps, {np.mean(success):.1%} held in simulation")
    print(
        f"simulated {simulated} grasps × 6 disturbances in {seconds:.1f} s on {workers} workers: "
        f"{simulated / seconds:.2f} grasps/s"
    )
    header = f"{'metric':<36}{'AUC all':>9}{'point':>9}{'hand':>9}"
    print("\n" + header)
    for label, column, sign in METRICS:
        values = np.array([r[column] for r in records])
        score = sign * np.nan_to_num(values, nan=-np.inf if sign > 0 else np.inf, posinf=np.inf)
        score = np.where(np.isinf(score), np.sign(score) * 1e300, score)
        row = [auc(score, success)]
        for kind in ("point", "hand"):
            pick = kinds == kind
            row.append(auc(score[pick], success[pick]))
        print(f"{label:<36}" + "".join(f"{v:>9.3f}" for v in row))
    resists = np.array([np.isfinite(r["least_normal_limits"]) for r in records])
    print("\n'resists the six loads' (torques within limits for hands) vs simulation:")
    for predicted in (True, False):
        for held in (True, False):
            count = int(np.sum((resists == predicted) & (success == held)))
            print(
                f"  predicted {'resists' if predicted else 'fails  '}  simulated "
                f"{'held' if held else 'lost'}: {count}"
            )


CALM = (0.0,) * 6
"""A disturbance of nothing: does the closing alone lose the object?"""


def settled_contacts(grasp, obj, protocol: DexGraspBench):
    """The contacts MuJoCo settles on after the squeeze (no load), in the object's frame.

    Replays the staging alone and reads MuJoCo's contacts on the object: per contact its
    point, inward normal and force on the object (``mj_contactForce``), the finger (point
    grasps; 0 for a hand) and its model, and the object's centre of mass (``"centre"``): what
    :func:`realised` and :func:`step_margin` judge, replayed once per grasp.
    """
    import mujoco

    brief = replace(protocol, hold_time=protocol.timestep)
    if obj is None:
        recipes, tasks = replay._hand_tasks([grasp], brief, np.zeros((1, 3)))
        world = hand_world.HandWorld(recipes[0][2], recipes[0][1], brief)
        centre, models = grasp.scene.object.center_of_mass, None
    else:
        recipes, tasks = replay._point_tasks(grasp, obj, brief, np.zeros((1, 3)))
        world = worlds.PointWorld(obj, recipes[0][2], brief)
        centre, models = obj.center_of_mass, grasp.models
    start, _, targets = replay._staging(world, tasks[0])
    worlds.trial(world, start, targets, np.zeros(6))
    model, data = world.model, world.data
    rotation = data.xmat[world.body].reshape(3, 3)
    origin = data.xpos[world.body]
    found = {"points": [], "normals": [], "forces": [], "fingers": [], "models": []}
    local = np.zeros(6)
    for index in range(data.ncon):
        contact = data.contact[index]
        first, second = model.geom_bodyid[contact.geom1], model.geom_bodyid[contact.geom2]
        if world.body not in (first, second):
            continue
        mujoco.mj_contactForce(model, data, index, local)
        frame = contact.frame.reshape(3, 3)  # rows: normal (geom1 → geom2), tangents
        sign = 1.0 if second == world.body else -1.0  # the force on geom2 is +frame.T f
        other = model.body(first if second == world.body else second).name
        finger = int(other.removeprefix("graspkit_finger")) if models is not None else 0
        found["points"].append(rotation.T @ (contact.pos - origin))
        found["normals"].append(rotation.T @ (sign * frame[0]))
        found["forces"].append(rotation.T @ (sign * frame.T @ local[:3]))
        found["fingers"].append(finger)
        found["models"].append(HAND_MODEL if models is None else models[finger])
    settled = {k: v if k == "models" else np.array(v) for k, v in found.items()}
    return {**settled, "centre": centre, "rotation": rotation.copy()}


def realised(found: dict, protocol: DexGraspBench) -> tuple[float, float]:
    """The statics of the contacts MuJoCo settles on after the squeeze (no load).

    ``found`` is :func:`settled_contacts`'. Returns the least peak normal force with which
    those contacts resist the six loads (inf: they cannot) and the peak normal force MuJoCo
    realises.
    """
    if len(found["points"]) == 0:
        return np.inf, 0.0
    settled = gk.Grasp.from_normals(found["points"], found["normals"], found["models"])
    need = float(
        point_metrics(settled, found["centre"], protocol, found["rotation"])["least_normal"]
    )
    pushes = np.einsum("ki,ki->k", found["forces"], found["normals"])
    return need, float(pushes.max())


def step_margin(found: dict, obj: objects.GraspObject, protocol: DexGraspBench) -> float:
    """The least friction margin (N) of the settled point contacts' step response.

    The linear model of the point world (:func:`graspkit.sim.linear.step_response`: sticking
    contacts, the finger servos as springs and dampers) from MuJoCo's settled contacts and
    forces, under each of the six loads applied suddenly; negative when a contact slips or
    lifts off on the way to the new equilibrium. A finger touching two convex pieces counts
    as one contact: the pieces' forces summed, at their force-weighted point, along their
    summed normal force.
    """
    fingers = sorted(set(found["fingers"].tolist()))
    if len(fingers) < 2:
        return -np.inf
    points, normals, forces, mu = [], [], [], []
    for finger in fingers:
        mine = found["fingers"] == finger
        push = np.einsum("ki,ki->k", found["forces"][mine], found["normals"][mine])
        weights = push / push.sum() if push.sum() > 0 else np.full(mine.sum(), 1 / mine.sum())
        normal = (found["normals"][mine] * push[:, None]).sum(axis=0)
        points.append(weights @ found["points"][mine])
        normals.append(normal)  # step_response normalises it
        forces.append(found["forces"][mine].sum(axis=0))
        mu.append(found["models"][np.flatnonzero(mine)[0]].mu)
    _, moments, axes = worlds.object_inertia(obj, protocol.mass)
    inertia = axes @ np.diag(moments) @ axes.T
    centre, turn = found["centre"], found["rotation"]
    return min(
        step_response(
            points,
            normals,
            forces,
            mu,
            wrench=np.r_[turn.T @ wrench[:3], turn.T @ wrench[3:]],  # world → object frame
            centre=centre,
            inertia=inertia,
            protocol=protocol,
        ).margin
        for wrench in protocol.wrenches
    )


def categories(records: list[dict], items: list[tuple], protocol: DexGraspBench, workers: int):
    """Put each disagreement between "resists the six loads" and the simulation in a category.

    Predicted to resist but lost, tested in this order:

    * refused: the protocol refused it, its pre-grasp penetrating the object or the hand
      itself more than 1 cm (not simulated);
    * penetration: at the grasp posture the hand is more than 1 mm deep in the convex pieces
      MuJoCo collides (it pushes the overlap apart);
    * torque limits: the squeeze's joint torques exceed the file's limits (hand grasps);
    * under-actuation: no contact forces resisting the loads are made by the hand's own
      actuators within their ranges (:func:`actuated`);
    * grip: the loads need a larger normal force than the squeeze's ``grip_force``;
    * closing: the object is lost with no disturbance at all (the staging pushes it away);
    * settled contacts: the contacts MuJoCo settles on after the squeeze (no load) cannot
      resist the loads (:func:`realised`: the same static test on MuJoCo's own contacts);
    * settled squeeze: they can, but with a larger peak normal force than MuJoCo's squeeze
      makes;
    * step response (point grasps): the loads come on suddenly, and the finger springs' linear
      response from the settled contacts (:func:`step_margin`) pulls a contact out of its
      friction cone while the object swings into its new equilibrium (the overshoot a static
      test does not see);
    * grip margin: it holds with twice the grip (the compliant servos need headroom above the
      static least force: under a load the contacts must move before the force grows);
    * softness: it holds when replayed at a 1 ms step with 4× stiffer servos, the hand file's
      own included (finger compliance lets the contacts move until they slip);
    * otherwise unexplained.

    Predicted not to resist but held: the object moved less than the limits in the 2 s (no
    static equilibrium needed to stay within 5 cm and 15°).
    """
    calm = replace(protocol, disturbances=(CALM,))
    stiff = replace(
        protocol,
        timestep=0.001,
        steps_per_waypoint=4 * protocol.steps_per_waypoint,
        check_every=4 * protocol.check_every,
        finger_stiffness=4 * protocol.finger_stiffness,
        servo_scale=4 * protocol.servo_scale,
    )
    firmer = replace(protocol, grip_force=2 * protocol.grip_force)
    counts: dict[str, int] = {}
    for record, (obj, grasp) in zip(records, items, strict=True):
        resists = np.isfinite(record["least_normal_limits"])
        if resists == record["success"]:
            continue
        if not resists:
            label = "held without static equilibrium (moved less than the limits)"
        elif record["refused"]:
            label = "refused: the pre-grasp penetrates the object or the hand over 1 cm"
        elif record.get("grasp_depth", 0.0) > 1e-3:
            label = "penetration: starts deeper than 1 mm"
        elif record["kind"] == "hand" and not record["squeeze_within_limits"]:
            label = "torque limits: the squeeze needs more than the file allows"
        elif record["kind"] == "hand" and not record["actuated"]:
            label = "under-actuation: the hand's actuators cannot make the forces the loads need"
        elif record["least_normal"] > protocol.grip_force:
            label = "grip: the loads need more normal force than the squeeze"
        elif not bool(sim.evaluate(grasp, obj, calm, workers=1).success):
            label = "closing: lost with no disturbance"
        elif not np.isfinite(
            (settled := realised(found := settled_contacts(grasp, obj, protocol), protocol))[0]
        ):
            label = "settled contacts: those MuJoCo settles on cannot resist the loads"
        elif settled[0] > settled[1]:  # the force they need against the peak MuJoCo makes
            label = "settled squeeze: MuJoCo's squeeze is weaker than the loads need"
        elif record["kind"] == "point" and step_margin(found, obj, protocol) < 0:
            label = "step response: the springs' overshoot slips a contact (linear model)"
        elif bool(sim.evaluate(grasp, obj, firmer, workers=1).success):
            label = "grip margin: holds with twice the grip"
        elif bool(sim.evaluate(grasp, obj, stiff, workers=1).success):
            label = "softness: holds at 1 ms with 4x stiffer servos"
        else:
            label = "unexplained"
        record["category"] = label
        counts[label] = counts.get(label, 0) + 1
    print("\ndisagreements by category:")
    for label, count in sorted(counts.items(), key=lambda item: -item[1]):
        print(f"  {count:>4}  {label}")


if __name__ == "__main__":
    main()
