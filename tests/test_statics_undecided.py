"""Undecided answers are NaN with status INCONCLUSIVE, never 0; backend failures are SolverError.

The solvers are made to stop short for real (Clarabel limited to one iteration, the batched LP
reporting no convergence), or the hull step is replaced, and every quality index is checked for
what it then reports.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import graspkit as gk
from graspkit._solvers import conic
from graspkit.statics import _quality_hull as hull_module
from graspkit.statics import closure as closure_module
from graspkit.statics.wrench_space import Facets

from .conftest import equator

q = gk.quality
INCONCLUSIVE = gk.ClosureStatus.INCONCLUSIVE


def three_fingers() -> gk.Grasp:
    """Force closure with a wide margin: hard fingers at 120° on the equator."""
    points = equator(3)
    return gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))


def on_a_line() -> gk.Grasp:
    """Three hard fingers on the x axis: rank 5 (nothing resists the moment about it)."""
    points = np.array([[1.0, 0, 0], [-1.0, 0, 0], [-1.0, 0, 0]])
    return gk.Grasp.from_normals(points, -points, gk.HardFinger(0.5))


def both() -> gk.Grasp:
    """A batch of the two grasps above (same models, same contact count)."""
    first, second = three_fingers(), on_a_line()
    return gk.Grasp(
        np.stack([first.positions, second.positions]),
        np.stack([first.rotations, second.rotations]),
        gk.HardFinger(0.5),
    )


@pytest.fixture
def solvers_stop_short(monkeypatch):
    """Clarabel stops after one iteration (MaxIterations); the batched LP never converges."""
    real_settings = conic.clarabel.DefaultSettings

    def one_iteration():
        settings = real_settings()
        settings.max_iter = 1
        return settings

    real_lps = closure_module.solve_small_lps

    def unconverged(A, b, c):
        solution = real_lps(A, b, c)
        return dataclasses.replace(solution, converged=np.zeros_like(solution.converged))

    monkeypatch.setattr(conic.clarabel, "DefaultSettings", one_iteration)
    monkeypatch.setattr(closure_module, "solve_small_lps", unconverged)


def test_the_fixture_really_stops_the_solvers_short(solvers_stop_short) -> None:
    result = gk.force_closure(three_fingers(), cone="linear")
    assert result.status == INCONCLUSIVE
    assert result.solver_status == "MaxIterations"
    assert np.isnan(result.margin) and not result.verify()
    # Rank < p is decided by linear algebra, whatever the solver did.
    assert gk.force_closure(on_a_line(), cone="linear").status == gk.ClosureStatus.NOT_CLOSURE


@pytest.mark.parametrize("norm", ["L1", "Linf"])
def test_epsilon_of_an_undecided_grasp_is_nan_with_its_status(solvers_stop_short, norm) -> None:
    details = q.epsilon(both(), norm=norm, edges=4, return_details=True)
    assert np.isnan(details.value[0])  # undecided: NaN, not 0
    assert details.value[1] == 0.0  # rank 5: proven not closure, exactly 0
    assert list(details.status) == [INCONCLUSIVE, gk.ClosureStatus.NOT_CLOSURE]
    assert np.all(np.isnan(details.weakest_wrench))
    single = q.epsilon(three_fingers(), norm=norm, edges=4, return_details=True)
    assert np.isnan(single.value) and single.status == INCONCLUSIVE
    assert np.isnan(q.epsilon(three_fingers(), norm=norm, edges=4))


def test_the_same_grasps_are_decided_without_the_fault() -> None:
    details = q.epsilon(both(), edges=4, return_details=True)
    assert details.value[0] > 0 and details.value[1] == 0.0
    assert list(details.status) == [gk.ClosureStatus.CLOSURE, gk.ClosureStatus.NOT_CLOSURE]


def test_volume_and_task_epsilon_report_the_undecided_closure_status(solvers_stop_short) -> None:
    """They do not rest on closure: their values stay, the status says what is known."""
    grasp = three_fingers()
    volume = q.volume(grasp, return_details=True)
    assert volume.status == INCONCLUSIVE
    wrenches = grasp.primitive_wrenches(torque_scale=volume.torque_scale)
    assert volume.value == pytest.approx(ConvexHull(wrenches.T).volume, rel=1e-12)
    task = q.task_epsilon(grasp, np.eye(6), return_details=True)
    assert task.status == INCONCLUSIVE and task.value > 0


def test_summary_of_an_undecided_grasp_has_nan_and_notes(solvers_stop_short) -> None:
    result = q.summary(three_fingers(), edges=4, external_wrench=[0, 0, -1.0, 0, 0, 0])
    assert result.status == INCONCLUSIVE
    assert np.isnan(result.epsilon_l1) and np.isnan(result.epsilon_linf)
    for name in ("epsilon_l1", "epsilon_linf"):
        assert "undecided" in result.notes[name] and "MaxIterations" in result.notes[name]
    assert np.isnan(result.resistance)
    assert "stopped short" in result.notes["resistance"]
    # The indices that need no solver are unaffected.
    assert result.volume_l1 > 0 and result.isotropy > 0
    assert "volume_l1" not in result.notes and "isotropy" not in result.notes


def test_resistance_is_nan_when_the_force_solver_stops_short(solvers_stop_short) -> None:
    assert np.isnan(q.resistance(three_fingers(), [0, 0, -1.0, 0, 0, 0]))
    forces = gk.contact_forces(three_fingers(), [0, 0, 1.0, 0, 0, 0], "min_normal_sum")
    assert forces.status == gk.ForceStatus.INCONCLUSIVE and forces.forces is None


def test_a_hull_qhull_cannot_build_gives_nan_not_zero(monkeypatch) -> None:
    monkeypatch.setattr(
        hull_module, "map_hulls", lambda sets, indices, volume=True: [None] * len(indices)
    )
    details = q.epsilon(both(), edges=4, return_details=True, method="hull")
    assert np.isnan(details.value[0]) and details.status[0] == INCONCLUSIVE
    assert details.value[1] == 0.0 and details.status[1] == gk.ClosureStatus.NOT_CLOSURE
    # The support function needs no hull: ε is unaffected.
    assert q.epsilon(both(), edges=4)[0] > 0.0
    volume = q.volume(both(), edges=4, return_details=True)
    # Full-dimensional wrench set without a hull: NaN; a rank-5 set has volume 0 exactly.
    assert np.isnan(volume.value[0]) and volume.status[0] == INCONCLUSIVE
    assert volume.value[1] == 0.0 and volume.status[1] == gk.ClosureStatus.NOT_CLOSURE
    task = q.task_epsilon(both(), np.eye(6), edges=4, return_details=True)
    assert np.isnan(task.value[0]) and task.status[0] == INCONCLUSIVE
    assert task.value[1] == 0.0  # a flat wrench space and tasks off its span: exactly 0
    notes = q.summary(three_fingers(), edges=4).notes
    assert set(notes) == {"volume_l1", "volume_linf"}
    assert "qhull" in notes["volume_l1"]


def test_a_hull_that_contradicts_a_proven_closure_gives_nan(monkeypatch) -> None:
    """qhull claiming the origin on the boundary of a proven-closure grasp is not believed."""
    normals = np.vstack([np.eye(6), -np.eye(6)])
    offsets = np.full(12, -0.3)
    offsets[0] = 0.0  # the origin on a facet
    fake = Facets(normals, offsets, float("nan"))
    monkeypatch.setattr(
        hull_module, "map_hulls", lambda sets, indices, volume=True: [fake] * len(indices)
    )
    details = q.epsilon(three_fingers(), return_details=True, method="hull")
    assert np.isnan(details.value) and details.status == INCONCLUSIVE
    assert q.epsilon(three_fingers()) > 0.0  # the support function does not use the hull


# -- backend failures ---------------------------------------------------------------------------


class BrokenSolver:
    """Stands in for clarabel.DefaultSolver: builds, then raises when solving."""

    def __init__(self, *args) -> None:
        pass

    def solve(self):
        raise RuntimeError("KKT factorisation failed")


def test_a_clarabel_exception_is_a_solver_error_naming_it(monkeypatch) -> None:
    monkeypatch.setattr(conic.clarabel, "DefaultSolver", BrokenSolver)
    with pytest.raises(gk.SolverError, match=r"Clarabel.*KKT factorisation failed") as info:
        gk.force_closure(three_fingers())
    assert not isinstance(info.value, ValueError)  # not an input error
    assert isinstance(info.value.__cause__, RuntimeError)
    with pytest.raises(gk.SolverError, match="Clarabel"):
        gk.contact_forces(three_fingers(), [0, 0, 1.0, 0, 0, 0], "min_norm")


def test_a_clarabel_constructor_failure_is_a_solver_error(monkeypatch) -> None:
    def refuse(*args):
        raise ValueError("matrix P is not upper triangular")

    monkeypatch.setattr(conic.clarabel, "DefaultSolver", refuse)
    with pytest.raises(gk.SolverError, match=r"Clarabel.*not upper triangular"):
        gk.force_closure(three_fingers())


def test_lapack_non_convergence_is_a_solver_error(monkeypatch) -> None:
    def diverges(*args, **kwargs):
        raise np.linalg.LinAlgError("SVD did not converge")

    monkeypatch.setattr(np.linalg, "svd", diverges)
    with pytest.raises(gk.SolverError, match=r"LAPACK.*SVD did not converge"):
        q.min_singular(three_fingers())
    with pytest.raises(gk.SolverError, match="LAPACK"):
        gk.internal_forces(three_fingers())


def test_bad_input_is_still_an_input_error() -> None:
    with pytest.raises(gk.InputError, match="cone"):
        gk.force_closure(three_fingers(), cone="round")
    with pytest.raises(gk.InputError, match="wrench"):
        gk.contact_forces(three_fingers(), [0, 0, np.inf, 0, 0, 0])
