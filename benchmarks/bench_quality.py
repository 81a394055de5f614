"""Batched grasp analysis against per-grasp SciPy loops, on the same grasps in one process.

    python benchmarks/bench_quality.py [--grasps 2000] [--memory-grasps 100000]
        [--linf-baseline 3] [--many-grasps 50] [--only exact-closure]

Grasps: 4 hard fingers (μ = 0.5, 8 edges) at random points of the unit sphere with inward
normals −p + 0.3·N(0, I), renormalised; about half are force closure. Every timing is the best
of three calls after a warm-up call (the baselines' too; exact-cone closure: the best of ten
calls of graspkit's, tens of milliseconds each and easily disturbed, and of two of the loop).
Prints throughput of both paths, their ratio and the largest difference of their results.

Exact cones: the baseline is a plain per-grasp Clarabel loop (the closure SOCP
``max d s.t. G x = 0, Σ x_n = 1, ‖x_t‖ ≤ μ x_n − d`` built and solved for each grasp, no
certificate), against ``force_closure(grasps, "exact")`` with its default optimal margins and
with ``margin="bound"`` (the pyramid filter).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys

import clarabel
import numpy as np
from scipy import sparse
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

import graspkit as gk
from _common import random_grasps, timed

EDGES = 8
MU = 0.5


def linprog_closure(wrenches: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per grasp: rank test and max d s.t. Wλ = 0, Σλ = 1, λ ≥ d, by HiGHS."""
    decisions, margins = [], []
    for w in wrenches:
        p, n = w.shape
        c = np.r_[np.zeros(n), -1.0]
        a_eq = np.vstack([np.hstack([w, np.zeros((p, 1))]), np.r_[np.ones(n), 0.0]])
        b_eq = np.r_[np.zeros(p), 1.0]
        a_ub = np.hstack([-np.eye(n), np.ones((n, 1))])
        res = linprog(
            c,
            A_ub=a_ub,
            b_ub=np.zeros(n),
            A_eq=a_eq,
            b_eq=b_eq,
            bounds=[(None, None)] * (n + 1),
            method="highs",
        )
        margin = -res.fun if res.status == 0 else -np.inf
        decisions.append(np.linalg.matrix_rank(w) == p and margin > gk.tolerances.MARGIN_TOL)
        margins.append(margin)
    return np.array(decisions), np.array(margins)


def clarabel_closure(grasps: gk.Grasp, mu: float) -> np.ndarray:
    """Per grasp: d* of the exact-cone closure SOCP of hard fingers, by Clarabel, no checks.

    Variables ``(x, d)``, ``x`` the 3 k contact forces: ``G x = 0``, ``Σ x_n = 1`` and
    ``(μ x_n − d, x_t) ∈ SOC`` per contact; ``d* = −inf`` where Clarabel says infeasible.
    """
    k = grasps.num_contacts
    n = 3 * k
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_feas = settings.tol_gap_abs = settings.tol_gap_rel = gk.tolerances.SOLVER_TOL
    cones = [clarabel.ZeroConeT(7)] + [clarabel.SecondOrderConeT(3)] * k
    q = np.zeros(n + 1)
    q[n] = -1.0
    hessian = sparse.csc_matrix((n + 1, n + 1))
    b = np.zeros(7 + n)
    b[6] = 1.0
    cone_rows = np.zeros((n, n + 1))  # s = −A z: rows (μ x_n − d, x_1, x_2) of each contact
    for i in range(k):
        cone_rows[3 * i, 3 * i + 2], cone_rows[3 * i, n] = -mu, 1.0
        cone_rows[3 * i + 1, 3 * i] = cone_rows[3 * i + 2, 3 * i + 1] = -1.0
    margins = []
    for grasp_map in grasps.G:
        a = np.zeros((7 + n, n + 1))
        a[:6, :n] = grasp_map
        a[6, 2:n:3] = 1.0
        a[7:] = cone_rows
        solver = clarabel.DefaultSolver(hessian, q, sparse.csc_matrix(a), b, cones, settings)
        answer = solver.solve()
        status = str(answer.status)
        if status == "Solved":
            margins.append(answer.x[n])
        elif status == "PrimalInfeasible":
            margins.append(-np.inf)
        else:
            margins.append(np.nan)
    return np.array(margins)


CLOSURE_REPEAT = 5
"""Timed calls of each side of the exact-cone closure comparison (the best one counts)."""


def bench_exact_closure(grasps: gk.Grasp) -> None:
    """Exact-cone closure: the plain Clarabel loop against force_closure, both margins."""
    count = grasps.batch_shape[0]
    base_margins, base_time = timed(clarabel_closure, grasps, MU, repeat=CLOSURE_REPEAT)
    for margin in ("optimal", "bound"):
        exact, fast_time = timed(
            gk.force_closure, grasps, "exact", EDGES, margin, repeat=CLOSURE_REPEAT
        )
        conic = ~np.char.startswith(exact.solver_status.astype(str), "batched LP filter")
        both = conic & np.isfinite(base_margins) & np.isfinite(exact.margin)
        same_sign = (base_margins > gk.tolerances.MARGIN_TOL) == exact.is_closure
        bounded = ~conic & exact.is_closure
        excess = exact.margin[bounded] - base_margins[bounded]
        excess = f"{np.max(excess):.1e}" if excess.size else "n/a (none settled by the filter)"
        difference = np.max(np.abs(base_margins[both] - exact.margin[both]), initial=0.0)
        report(
            f"force closure, exact cones, margin={margin!r}, {count} grasps "
            f"({np.mean(exact.is_closure):.1%} closure; baseline: plain Clarabel loop)",
            count,
            base_time,
            fast_time,
            f"max |margin difference| {difference:.2e} on the {int(conic.sum())} solved by "
            f"Clarabel; the filter's closure margins exceed the loop's d* by at most "
            f"{excess}; decisions agree with "
            f"d* > MARGIN_TOL: {int(same_sign.sum())}/{count}; "
            f"all verify: {bool(np.all(exact.verify()))}; "
            f"inconclusive: {int(np.sum(exact.status == gk.ClosureStatus.INCONCLUSIVE))}",
        )


def hull_epsilon(wrenches: np.ndarray) -> np.ndarray:
    """Per grasp: ε = −max facet offset of qhull's hull of the primitive wrenches (0 if ≤ 0)."""
    out = []
    for w in wrenches:
        try:
            offsets = ConvexHull(w.T).equations[:, -1]
            out.append(max(0.0, -float(np.max(offsets))))
        except QhullError:
            out.append(0.0)
    return np.array(out)


def report(name: str, count: int, base_time: float, fast_time: float, difference: str) -> None:
    print(f"{name}")
    print(f"  baseline  {count / base_time:12.0f} grasps/s  ({base_time:.3f} s)")
    print(f"  graspkit  {count / fast_time:12.0f} grasps/s  ({fast_time:.3f} s)")
    print(f"  ratio     {base_time / fast_time:12.1f} x")
    print(f"  {difference}")


def peak_memory_child(count: int) -> None:
    grasps = random_grasps(count, seed=1)
    result = gk.force_closure(grasps, cone="linear", edges=EDGES)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB -> MiB
    print(f"{peak:.0f} {np.mean(result.is_closure):.3f}")


def bench_contact_forces(grasps: gk.Grasp, count: int) -> None:
    """Linearised min_normal_sum forces for one load: a per-grasp loop against one batch call."""
    wrench = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])

    def loop() -> list:
        return [
            gk.contact_forces(grasps[i], wrench, "min_normal_sum", "linear", edges=EDGES)
            for i in range(count)
        ]

    singles, base_time = timed(loop, repeat=2)
    batched, fast_time = timed(
        gk.contact_forces, grasps, wrench, "min_normal_sum", "linear", edges=EDGES
    )
    statuses = np.array([single.status for single in singles], dtype=object)
    values = np.array([single.value for single in singles])
    feasible = statuses == gk.ForceStatus.FEASIBLE
    same = int(np.sum(statuses == batched.status))
    difference = np.abs(values[feasible] - batched.value[feasible])
    relative = difference / np.maximum(1.0, np.abs(values[feasible]))
    report(
        f"contact forces, linear cones (min_normal_sum), {count} grasps "
        f"({np.mean(feasible):.1%} feasible for w = (0, 0, -1, 0, 0, 0); "
        "baseline: contact_forces on each grasp)",
        count,
        base_time,
        fast_time,
        f"identical statuses: {same}/{count}; max |value difference| "
        f"{np.max(difference, initial=0.0):.2e} (relative {np.max(relative, initial=0.0):.1e}); "
        f"all verify: {bool(np.all(batched.verify()))}",
    )


def minkowski_points(wrenches: np.ndarray, contacts: int) -> np.ndarray:
    """All sums of one point of each {0} ∪ W_i: the points whose hull is the L∞ space."""
    per = wrenches.shape[1] // contacts
    total = np.zeros((1, wrenches.shape[0]))
    for i in range(contacts):
        choices = np.vstack([np.zeros(wrenches.shape[0]), wrenches[:, i * per : (i + 1) * per].T])
        total = (total[:, None, :] + choices[None]).reshape(-1, wrenches.shape[0])
    return total


def bench_linf(grasps: gk.Grasp, baseline_count: int) -> None:
    """L∞ ε, 4 contacts × 8 edges: ConvexHull of the 9⁴ Minkowski points vs the support path.

    The hull takes seconds per grasp, so it runs on the first ``baseline_count`` force-closure
    grasps; the ratio compares time per grasp (graspkit's over the whole batch).
    """
    count = grasps.batch_shape[0]
    closure = np.flatnonzero(gk.force_closure(grasps, "linear", EDGES).is_closure)
    chosen = closure[:baseline_count]
    wrenches = grasps[chosen].primitive_wrenches(edges=EDGES, torque_scale=1.0)

    def hulls() -> np.ndarray:
        return np.array([qhull_distance(minkowski_points(w, 4)) for w in wrenches])

    base_eps, base_time = timed(hulls, repeat=1)
    eps, fast_time = timed(
        gk.quality.epsilon, grasps, "Linf", "linear", edges=EDGES, torque_scale=1.0
    )
    per_base, per_fast = base_time / chosen.size, fast_time / count
    print(f"epsilon Linf, linearised cones, 4 contacts x {EDGES} edges ({9**4} Minkowski points)")
    print(f"  baseline  {per_base * 1e3:12.1f} ms/grasp  (ConvexHull, {chosen.size} grasps)")
    print(f"  graspkit  {per_fast * 1e3:12.4f} ms/grasp  ({count} grasps, {fast_time:.3f} s)")
    print(f"  ratio     {per_base / per_fast:12.0f} x")
    print(f"  max |difference| {np.max(np.abs(base_eps - eps[chosen])):.2e}")


def qhull_distance(points: np.ndarray) -> float:
    """−(largest facet offset) of qhull's hull of ``points`` (0 if the origin is outside)."""
    return max(0.0, -float(np.max(ConvexHull(points).equations[:, -1])))


def bench_many_contacts(count: int) -> None:
    """L∞ ε of 20 contacts × 16 edges: 17²⁰ Minkowski points, no hull can be built."""
    rng = np.random.default_rng(2)
    points = rng.normal(size=(count, 20, 3))
    points /= np.linalg.norm(points, axis=-1, keepdims=True)
    grasps = gk.Grasp.from_normals(points, -points + 0.3 * rng.normal(size=points.shape),
                                   gk.HardFinger(0.5))  # fmt: skip
    eps, fast_time = timed(
        gk.quality.epsilon, grasps, "Linf", "linear", edges=16, torque_scale=1.0, repeat=1
    )
    single, single_time = timed(
        gk.quality.epsilon, grasps[0], "Linf", "linear", edges=16, torque_scale=1.0
    )
    print(f"epsilon Linf, 20 contacts x 16 edges ({17**20:.1e} Minkowski points), {count} grasps")
    print(f"  graspkit  {fast_time / count * 1e3:12.2f} ms/grasp in a batch, "
          f"{single_time * 1e3:.2f} ms for one grasp alone")  # fmt: skip
    same = bool(np.isclose(eps[0], single))
    print(f"  epsilon   {np.min(eps):.4g} to {np.max(eps):.4g} (all force closure: "
          f"{bool(np.all(eps > 0))}; batch == single: {same})")  # fmt: skip


def bench_exact_epsilon(grasps: gk.Grasp) -> None:
    """Exact-cone ε: bracket widths and time; linearised ε converging to it from below."""
    count = grasps.batch_shape[0]
    exact, fast_time = timed(
        lambda: gk.quality.epsilon(grasps, "L1", "exact", torque_scale=1.0, return_details=True)
    )
    closed = exact.value > 0
    width = (exact.upper - exact.lower)[closed] / np.maximum(1.0, exact.value[closed])
    print(f"epsilon L1, exact cones, {count} grasps ({closed.mean():.1%} force closure)")
    print(f"  graspkit  {fast_time / count * 1e3:12.3f} ms/grasp on average ({fast_time:.3f} s, "
          "exact closure included)")  # fmt: skip
    print(f"  bracket   max relative width {np.max(width):.2e} (tol 1e-6); "
          f"NaN: {int(np.isnan(exact.value).sum())}")  # fmt: skip
    for edges in (8, 16, 64):
        linear = gk.quality.epsilon(grasps, "L1", "linear", edges=edges, torque_scale=1.0)
        gap = exact.lower[closed] - linear[closed]
        below = bool(np.all(gap >= -1e-12))
        print(f"  {edges:3d} edges: linearised below exact by {np.mean(gap):.2e} on average, "
              f"{np.max(gap):.2e} at most; never above: {below}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=2000)
    parser.add_argument("--memory-grasps", type=int, default=100_000)
    parser.add_argument("--linf-baseline", type=int, default=3, help="grasps for the L∞ hull")
    parser.add_argument("--many-grasps", type=int, default=50, help="20-contact grasps")
    parser.add_argument("--memory-child", type=int, help=argparse.SUPPRESS)
    parser.add_argument(
        "--only", choices=["exact-closure"], help="run only this part (the exact-cone closure)"
    )
    args = parser.parse_args()
    if args.memory_child:
        peak_memory_child(args.memory_child)
        return
    if args.only == "exact-closure":
        bench_exact_closure(random_grasps(args.grasps))
        return

    threads = gk.wrench_space.hull_threads()
    print(
        f"cores: {os.cpu_count()} (qhull threads: {threads}; the LPs run in one thread); "
        f"numpy {np.__version__}"
    )
    grasps = random_grasps(args.grasps)
    wrenches = grasps.primitive_wrenches(edges=EDGES, torque_scale=1.0)

    (base_decisions, base_margins), base_time = timed(linprog_closure, wrenches)
    result, fast_time = timed(gk.force_closure, grasps, "linear", EDGES)
    agree = int(np.sum(result.is_closure == base_decisions))
    finite = np.isfinite(base_margins) & np.isfinite(result.margin)
    report(
        f"force closure, {args.grasps} grasps ({np.mean(base_decisions):.1%} closure)",
        args.grasps,
        base_time,
        fast_time,
        f"identical decisions: {agree}/{args.grasps}; max |margin difference| "
        f"{np.max(np.abs(base_margins[finite] - result.margin[finite])):.2e}",
    )

    bench_exact_closure(grasps)

    base_eps, base_time = timed(hull_epsilon, wrenches, repeat=2)
    eps, fast_time = timed(
        gk.quality.epsilon, grasps, "L1", "linear", edges=EDGES, torque_scale=1.0
    )
    report(
        f"epsilon L1, linearised cones, {args.grasps} grasps (ConvexHull per grasp vs the "
        "expanding polytope)",
        args.grasps,
        base_time,
        fast_time,
        f"max |difference| {np.max(np.abs(base_eps - eps)):.2e}",
    )
    bench_linf(grasps, args.linf_baseline)
    bench_many_contacts(args.many_grasps)
    bench_exact_epsilon(grasps)

    child = subprocess.run(
        [sys.executable, __file__, "--memory-child", str(args.memory_grasps)],
        capture_output=True,
        text=True,
        check=True,
    )
    peak, share = child.stdout.split()
    print(
        f"peak memory of one closure call on {args.memory_grasps} grasps: {peak} MiB "
        f"(process total, {float(share):.1%} closure)"
    )

    bench_contact_forces(grasps, args.grasps)


if __name__ == "__main__":
    main()
