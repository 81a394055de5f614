"""str() and repr() of grasps and results: one short line, never a dump of arrays."""

from __future__ import annotations

import re

import numpy as np

import graspkit as gk

from .conftest import equator, random_sphere_grasps

q = gk.quality


def three_fingers() -> gk.Grasp:
    points = equator(3)
    return gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))


def antipodal() -> gk.Grasp:
    points = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    return gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))


def test_grasp_repr() -> None:
    assert repr(three_fingers()) == "Grasp(3 contacts, 3-D, hard finger (mu = 0.5))"
    mixed = gk.Grasp.from_normals(
        np.tile([1.0, 0.0], (4, 2, 1)),
        np.tile([-1.0, 0.0], (4, 2, 1)),
        [gk.HardFinger(0.3), gk.Frictionless()],
    )
    assert repr(mixed) == (
        "Grasp(2 contacts, planar, 1 x hard finger (mu = 0.3), 1 x frictionless, batch shape (4,))"
    )
    one = gk.Grasp.from_normals([[0, 0, 1.0]], [[0, 0, -1.0]], gk.SoftFinger(0.5, 0.01))
    assert repr(one) == "Grasp(1 contact, 3-D, soft finger (mu = 0.5, gamma = 0.01 m))"


def test_single_closure_results() -> None:
    closure = gk.force_closure(three_fingers())
    # Margin μ/3 exactly (test_closure.py derives it), shown to four digits.
    assert str(closure) == "ClosureResult(force closure, rank 6 of 6, margin 0.1667, exact cones)"
    assert repr(closure) == str(closure)
    linear = gk.force_closure(antipodal(), cone="linear", edges=4)
    assert str(linear) == (
        "ClosureResult(not force closure, rank 5 of 6, margin 0.125, linearised cones, 4 edges)"
    )


def test_batched_results_are_summarised_not_dumped() -> None:
    grasps = random_sphere_grasps(seed=0, count=2000, contacts=4, model=gk.HardFinger(0.5))
    closure = gk.force_closure(grasps, cone="linear")
    text = str(closure)
    assert len(text) < 200 and "\n" not in text and "array" not in text
    closed = int(np.sum(closure.is_closure))
    counts = f"{closed} force closure, {2000 - closed} not force closure"
    assert f"batch shape (2000,): {counts}" in text
    low, high = np.min(closure.margin), np.max(closure.margin)
    assert f"margin {low:.4g} to {high:.4g}" in text

    details = q.epsilon(grasps[:50], return_details=True)
    text = str(details)
    assert text.startswith("QualityResult(epsilon L1, batch shape (50,): 0 to ")
    assert f"{np.max(details.value):.4g};" in text and len(text) < 200
    counts = re.findall(r"(\d+) (force closure|not force closure)", text)
    assert sum(int(n) for n, _ in counts) == 50


def test_force_results() -> None:
    grasp = three_fingers()
    weight = [0, 0, 2.0, 0, 0, 0]
    total = gk.contact_forces(grasp, weight, "min_normal_sum")
    # Σ x_n = mg/μ = 4, each finger 4/3 (closed form, test_forces.py).
    assert str(total) == (
        "ForceResult(feasible, min_normal_sum = 4, largest normal force 1.33333, exact cones)"
    )
    stuck = gk.contact_forces(antipodal(), [0, 0, 0, 1.0, 0, 0])
    assert str(stuck) == "ForceResult(infeasible, exact cones)"
    batch = random_sphere_grasps(seed=1, count=30, contacts=4, model=gk.HardFinger(0.5))
    text = str(gk.contact_forces(batch, weight, "min_normal_sum"))
    assert text.startswith("ForceResult(batch shape (30,): ") and len(text) < 200


def test_quality_results_and_summary() -> None:
    grasp = three_fingers()
    details = q.epsilon(grasp, return_details=True)
    assert str(details) == (
        f"QualityResult(epsilon L1 = {details.value:.6g}, force closure, torque scale 1)"
    )
    volume = q.volume(antipodal(), return_details=True)
    assert str(volume) == "QualityResult(volume L1 = 0, not force closure, torque scale 1)"
    result = q.summary(grasp, edges=4)
    assert str(result) == (
        f"QualitySummary(force closure; epsilon L1 {result.epsilon_l1:.4g}, "
        f"epsilon Linf {result.epsilon_linf:.4g}, epsilon exact {result.epsilon_exact:.4g}, "
        f"isotropy {result.isotropy:.4g}; torque scale 1, 4 edges)"
    )
    exact = q.epsilon(grasp, cone="exact", return_details=True)
    assert str(exact) == (
        f"QualityResult(epsilon L1 exact = {exact.value:.6g} in [{exact.lower:.9g}, "
        f"{exact.upper:.9g}], force closure, torque scale 1)"
    )
    many = q.summary(random_sphere_grasps(seed=1, count=1, contacts=20, model=grasp.models[0])[0])
    assert "epsilon Linf not computable" not in str(many) and "1 not computable" in str(many)
