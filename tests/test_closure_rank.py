"""The rank of a grasp map with round-off rows: the fast rank filter never claims full rank."""

from __future__ import annotations

import numpy as np
import pytest

import graspkit as gk
from graspkit._linalg import clearly_full_row_rank, numerical_rank
from graspkit.statics._certificates import internal_force_holds
from graspkit.statics._formulation import cone_layout, normalised_grasp_map


def centred_frictionless(seed: int, upper: bool = False) -> gk.Grasp:
    """Ten frictionless contacts on the unit sphere, normals through the centre.

    Every torque ``p × n`` is zero up to round-off (about 1e-17): rank G is 3. With
    ``upper`` all contacts lie on the upper half (not closure in the forces either).
    """
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(10, 3))
    if upper:
        points[:, 2] = np.abs(points[:, 2]) + 0.2
    points /= np.linalg.norm(points, axis=-1, keepdims=True)
    return gk.Grasp.from_normals(points, -points, gk.Frictionless())


@pytest.mark.parametrize("seed", range(5))
def test_round_off_rows_are_not_clearly_full_rank(seed: int) -> None:
    grasp_map = centred_frictionless(seed).G
    torques = np.abs(grasp_map[3:])
    assert 0.0 < torques.max() < 1e-15  # round-off, not exact zeros
    assert numerical_rank(grasp_map) == 3
    assert not clearly_full_row_rank(grasp_map[None])[0]


def test_rank_filter_is_scale_free_and_accepts_well_conditioned_maps() -> None:
    rng = np.random.default_rng(5)
    full = rng.normal(size=(20, 6, 12))
    assert np.all(clearly_full_row_rank(full))
    assert np.all(clearly_full_row_rank(1e-30 * full))
    # One row a thousandth of the others is still clearly independent; at 1e-12 it is not.
    for factor, clear in ((1e-3, True), (1e-12, False)):
        scaled = full.copy()
        scaled[:, 5] *= factor
        assert np.all(clearly_full_row_rank(scaled) == clear)
        assert np.all(numerical_rank(scaled) == (6 if clear else 5))
    assert not np.any(clearly_full_row_rank(np.zeros((2, 6, 12))))


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("upper", [False, True])
@pytest.mark.parametrize(("cone", "margin"), [("exact", "optimal"), ("exact", "bound"),
                                              ("linear", "optimal")])  # fmt: skip
def test_centred_frictionless_contacts_are_never_closure(
    seed: int, upper: bool, cone: str, margin: str
) -> None:
    grasp = centred_frictionless(seed, upper)
    result = gk.force_closure(grasp, cone, 8, margin)
    assert result.rank == 3
    assert result.status == gk.ClosureStatus.NOT_CLOSURE
    assert result.verify()


def test_certificate_check_rejects_a_rank_deficient_map() -> None:
    grasp = centred_frictionless(0)
    layout = cone_layout(grasp, "exact", 8)
    grasp_map, _ = normalised_grasp_map(grasp)
    inside = np.full(layout.num_vars, 1.0 / layout.num_vars)  # positive normal forces
    assert not internal_force_holds(layout, grasp_map, inside)
