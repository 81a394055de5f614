"""Montana's equations: coupled consistency of contact and pose, closed forms, errors."""

from __future__ import annotations

import numpy as np
import pytest

from graspkit import rolling as rl
from graspkit import surfaces as sf

PAIRS = {
    "sphere on plane": (sf.Sphere(0.5), sf.Plane(), rl.ContactState([0.1, 0.2], [0.0, 0.0], 0.3)),
    "sphere on sphere": (
        sf.Sphere(0.4),
        sf.Sphere(0.9),
        rl.ContactState([0.2, -0.4], [-0.1, 0.5], 1.1),
    ),
    "torus on ellipsoid": (
        sf.Torus(1.0, 0.3),
        sf.Ellipsoid(1.0, 0.6, 0.8),
        rl.ContactState([0.1, 0.2], [0.2, 0.4], 0.3),
    ),
    "ellipsoid on plane": (
        sf.Ellipsoid(0.5, 0.3, 0.4),
        sf.Plane(),
        rl.ContactState([0.3, -0.2], [1.0, -2.0], -0.7),
    ),
    "torus on torus": (
        sf.Torus(1.0, 0.4),
        sf.Torus(0.8, 0.3),
        rl.ContactState([0.5, 0.1], [-0.3, 0.2], 2.0),
    ),
}

MOTIONS = {
    "rolling": lambda t: ([0.0, 0.0, 0.0], [0.3 * np.cos(t), 0.5, 0.0]),
    "sliding": lambda t: ([0.2, -0.1 * t, 0.0], [0.1, 0.2, 0.0]),
    "spinning": lambda t: ([0.05, 0.02, 0.0], [0.2, -0.3, 0.8 * np.sin(t)]),
}


@pytest.mark.parametrize("pair", PAIRS, ids=str)
@pytest.mark.parametrize("motion", MOTIONS, ids=str)
def test_contact_and_pose_stay_consistent(pair: str, motion: str) -> None:
    """The contact points coincide, normals stay antiparallel, ψ matches the frames."""
    finger, obj, st0 = PAIRS[pair]
    times = np.linspace(0.0, 1.0, 41)
    trajectory = rl.integrate(
        finger, obj, st0, MOTIONS[motion], t_span=(0.0, 1.0), rtol=1e-10, t_eval=times
    )
    np.testing.assert_allclose(trajectory.t, times)
    residuals = trajectory.residuals()
    assert max(residuals.values()) <= 1e-8, residuals
    assert np.ptp(trajectory.states, axis=0).max() > 0.05  # the contact did move


def test_a_misplaced_contact_angle_breaks_consistency() -> None:
    """Control: integrating with R_ψ transposed (a typo) must violate the checks."""
    finger, obj, st0 = PAIRS["torus on ellipsoid"]
    original = rl.psi_matrix
    try:
        rl.psi_matrix = lambda psi: original(psi).T @ np.diag([1.0, -1.0])
        bad = rl.integrate(finger, obj, st0, MOTIONS["rolling"], t_span=(0.0, 1.0))
    finally:
        rl.psi_matrix = original
    assert max(bad.residuals().values()) > 1e-4


def test_ball_rolled_through_theta_moves_its_contact_by_rho_theta() -> None:
    rho, rate, duration = 0.3, 0.7, 2.0
    finger, obj = sf.Sphere(rho), sf.Plane()
    st0 = rl.ContactState([0.0, 0.0], [0.0, 0.0], 0.0)
    trajectory = rl.integrate(
        finger, obj, st0, lambda t: ([0, 0, 0], [rate, 0.0, 0.0]), t_span=(0.0, duration)
    )
    travelled = np.linalg.norm(trajectory.states[-1, 2:4] - trajectory.states[0, 2:4])
    assert travelled == pytest.approx(rho * rate * duration, rel=1e-9)


def test_rolling_around_a_latitude_turns_psi_by_minus_two_pi_sin_u0() -> None:
    rho, u0 = 0.5, 0.6
    finger, obj = sf.Sphere(rho), sf.Plane()
    st0 = rl.ContactState([u0, 0.0], [0.0, 0.0], 0.0)
    # ω_x = cos u0 makes v̇_f = 1 with u_f fixed: one loop in 2π.
    trajectory = rl.integrate(
        finger, obj, st0, lambda t: ([0, 0, 0], [np.cos(u0), 0.0, 0.0]), t_span=(0.0, 2 * np.pi)
    )
    np.testing.assert_allclose(trajectory.states[:, 0], u0, atol=1e-9)
    assert trajectory.states[-1, 4] - trajectory.states[0, 4] == pytest.approx(
        -2 * np.pi * np.sin(u0), rel=1e-9
    )


def test_rolling_fields_are_the_rates_of_unit_rolling() -> None:
    finger, obj, st = PAIRS["torus on ellipsoid"]
    first, second = rl.rolling_fields(finger, obj, st)
    combined = rl.contact_rates(finger, obj, st, v=[0, 0, 0], omega=[0.3, -0.8, 0.0]).as_vector()
    np.testing.assert_allclose(combined, 0.3 * first - 0.8 * second, atol=1e-13)


def test_rigidity_and_singular_curvature_are_rejected() -> None:
    finger, obj, st = PAIRS["sphere on plane"]
    with pytest.raises(ValueError, match="v_z"):
        rl.contact_rates(finger, obj, st, v=[0, 0, 0.1], omega=[0, 0, 0])
    flat = rl.ContactState([0.0, 0.0], [0.0, 0.0], 0.0)
    with pytest.raises(ValueError, match="relative curvature"):
        rl.contact_rates(sf.Plane(), sf.Plane(), flat, v=[0, 0, 0], omega=[1.0, 0, 0])
    with pytest.raises(ValueError, match="alpha_f"):
        rl.ContactState([0.0], [0.0, 0.0], 0.0)


def test_reaching_a_pole_stops_with_an_error_naming_the_time() -> None:
    finger, obj = sf.Sphere(0.5), sf.Plane()
    st0 = rl.ContactState([1.2, 0.0], [0.0, 0.0], 0.0)
    # α̇_f = (−ω_y, ...): ω_y = −1 drives u_f up to the pole at π/2 in about 0.37 s.
    with pytest.raises(sf.ChartError, match=r"finger chart .* at t = 0\.3"):
        rl.integrate(finger, obj, st0, lambda t: ([0, 0, 0], [0.0, -1.0, 0.0]), t_span=(0.0, 1.0))


@pytest.mark.parametrize("samples", [2, 7, 101, 121, 250])
def test_piecewise_trajectories_have_one_row_per_requested_time(samples: int) -> None:
    """Leg ends are integration boundaries, not extra rows: exactly the linspace times."""
    legs = [(0.6, [0, 0, 0], [1.0, 0, 0]), (0.6, [0, 0, 0], [0, 1.0, 0])]
    legs += [(0.1, [0.01, 0, 0], [0, 0, 0.5]), (1.1, [0, 0, 0], [-1.0, 0, 0])]
    trajectory = rl.integrate_piecewise(
        sf.Sphere(0.03), sf.Plane(), rl.ContactState([0, 0], [0, 0], 0), legs, samples=samples
    )
    assert trajectory.t.shape == (samples,)
    assert trajectory.states.shape == (samples, 5)
    assert trajectory.object_poses.shape == (samples, 4, 4)
    np.testing.assert_allclose(trajectory.t, np.linspace(0, 2.4, samples), rtol=0, atol=1e-12)
    assert np.all(np.diff(trajectory.t) > 0)
    assert max(trajectory.residuals().values()) < 1e-8


def test_piecewise_states_match_one_integration_at_shared_times() -> None:
    """Constant inputs split in two legs give the trajectory of one leg at the same times."""
    finger, obj, start = PAIRS["sphere on sphere"]
    twist = ([0.05, 0.0, 0.0], [0.2, -0.3, 0.1])
    whole = rl.integrate_piecewise(finger, obj, start, [(1.0, *twist)], samples=11)
    split = rl.integrate_piecewise(
        finger, obj, start, [(0.35, *twist), (0.65, *twist)], samples=11
    )
    np.testing.assert_array_equal(whole.t, split.t)
    np.testing.assert_allclose(split.states, whole.states, atol=1e-9)
    np.testing.assert_allclose(split.object_poses, whole.object_poses, atol=1e-9)


def test_trajectory_lengths_angles_and_repr() -> None:
    """A ball of radius ρ rolled through θ about x: both contacts travel ρθ, it turns by θ."""
    rho, theta = 0.5, 0.8
    trajectory = rl.integrate_piecewise(
        sf.Sphere(rho),
        sf.Plane(),
        rl.ContactState([0, 0], [0, 0], 0),
        [(theta, [0, 0, 0], [1, 0, 0])],
        samples=50,
    )
    assert trajectory.object_path_length() == pytest.approx(rho * theta, rel=1e-3)
    assert trajectory.finger_path_length() == pytest.approx(rho * theta, rel=1e-3)
    assert trajectory.object_displacement() == pytest.approx(rho * theta, rel=1e-9)
    assert trajectory.turn_angle() == pytest.approx(theta, rel=1e-9)
    assert trajectory.duration == pytest.approx(theta)
    assert repr(trajectory) == "Trajectory(50 samples, t = 0..0.8 s, finger Sphere, object Plane)"
    assert "finger turned by 45.84 deg" in str(trajectory)


def test_bad_poses_and_samples_are_refused() -> None:
    finger, obj, start = PAIRS["sphere on plane"]
    skewed = np.eye(4)
    skewed[0, 0] = 2.0
    with pytest.raises(ValueError, match="pose0"):
        rl.integrate(
            finger, obj, start, lambda t: ([0, 0, 0], [1, 0, 0]), t_span=(0, 1), pose0=skewed
        )
    with pytest.raises(ValueError, match="samples"):
        rl.integrate_piecewise(finger, obj, start, [(1.0, [0, 0, 0], [1, 0, 0])], samples=1)
