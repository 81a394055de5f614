"""The linearised point-finger world (``sim.linear``): closed forms, equilibrium and MuJoCo."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspkit as gk
from graspkit import objects, sim
from graspkit.errors import InputError
from graspkit.sim import replay, worlds
from graspkit.sim.linear import step_response

R = 0.03
BALL = objects.Sphere(R)
INERTIA = 0.4 * 0.1 * R**2 * np.eye(3)  # a 0.1 kg ball's, about its centre
PAIR = np.array([[R, 0.0, 0.0], [-R, 0.0, 0.0]])
SQUEEZE = 5.0 * -PAIR / R  # 5 N inward at each of the two contacts


def oscillator(protocol: sim.DexGraspBench, fingers: int):
    """Displacement and acceleration of the object on ``fingers`` parallel finger springs
    under a unit step force: the closed form of ``M x'' + C x' + K x = 1``."""
    mass = protocol.mass + fingers * worlds.FINGER_MASS
    stiffness = fingers * protocol.finger_stiffness
    damping = fingers * worlds.finger_damping(protocol)
    omega = np.sqrt(stiffness / mass)
    zeta = damping / (2.0 * np.sqrt(stiffness * mass))
    assert 0 < zeta < 1  # underdamped: the step overshoots
    damped = omega * np.sqrt(1 - zeta**2)
    t = np.arange(protocol.hold_steps + 1) * protocol.timestep
    decay = np.exp(-zeta * omega * t)
    ratio = zeta / np.sqrt(1 - zeta**2)
    x = (1 - decay * (np.cos(damped * t) + ratio * np.sin(damped * t))) / stiffness
    speed = omega / np.sqrt(1 - zeta**2) * decay * np.sin(damped * t) / stiffness
    return x, (1 - damping * speed - stiffness * x) / mass


def test_an_antipodal_pair_under_a_push_along_its_axis_is_a_damped_oscillator() -> None:
    protocol = sim.DexGraspBench()
    push = np.array([1.0, 0, 0, 0, 0, 0])
    response = step_response(
        PAIR, -PAIR / R, SQUEEZE, 0.5, wrench=push, centre=np.zeros(3), inertia=INERTIA
    )
    x, _ = oscillator(protocol, 2)
    assert np.allclose(response.displacement, x, rtol=0, atol=1e-12)
    assert x.max() > 1.1 * x[-1]  # the overshoot the static test does not see
    assert np.allclose(response.rotation, 0.0)
    # Settled: each spring takes half the push, the near contact presses harder.
    pressing = np.einsum("ki,ki->k", response.forces[-1], -PAIR / R)
    assert np.allclose(pressing, [5.5, 4.5], atol=1e-9)


def test_a_push_across_an_antipodal_pair_loads_friction_with_the_overshoot() -> None:
    # Along y each finger's tangential force is (m x'' − F)/2 (the object's own equation);
    # the margin is μ 5 N less its peak, which the finger masses and the overshoot raise.
    protocol = sim.DexGraspBench()
    push = np.array([0, 1.0, 0, 0, 0, 0])
    response = step_response(
        PAIR, -PAIR / R, SQUEEZE, 0.5, wrench=push, centre=np.zeros(3), inertia=INERTIA
    )
    _, acceleration = oscillator(protocol, 2)  # per unit push
    tangential = np.abs(protocol.mass * acceleration - 1.0) / 2.0
    assert response.margin == pytest.approx(0.5 * 5.0 - tangential.max(), abs=1e-9)
    assert tangential.max() > 0.5  # more than the static half of the push


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.tuples(*[st.floats(-1, 1)] * 3), min_size=3, max_size=5),
    st.tuples(*[st.floats(-1, 1)] * 6),
)
def test_the_object_obeys_newtons_law_under_the_contact_forces(directions, load) -> None:
    # m d'' = w_f + Σ f_i and I φ'' = w_τ + Σ p_i × f_i, the accelerations by second
    # differences of the returned motion at a fine step (independent of the solver's own).
    directions = np.array(directions)
    lengths = np.linalg.norm(directions, axis=1)
    if np.any(lengths < 0.1):
        return
    normals = -directions / lengths[:, None]
    points = -R * normals
    if np.linalg.matrix_rank(points - points.mean(axis=0), tol=1e-3) < 2:
        return  # collinear contacts leave a free turn
    protocol = sim.DexGraspBench(timestep=1e-4, hold_time=0.05)
    wrench = np.array(load) * [1, 1, 1, 0.02, 0.02, 0.02]
    preload = np.zeros_like(points)
    response = step_response(
        points, normals, preload, 0.5, wrench=wrench, centre=0, inertia=INERTIA, protocol=protocol
    )
    q, f = response.motion, response.forces[1:-1]
    acceleration = (q[2:] - 2 * q[1:-1] + q[:-2]) / protocol.timestep**2
    force = f.sum(axis=1) + wrench[:3]
    torque = np.cross(points, f).sum(axis=1) + wrench[3:]
    scale = np.abs(wrench).max() + 1e-3
    assert np.allclose(protocol.mass * acceleration[:, :3], force, atol=1e-3 * scale)
    assert np.allclose(acceleration[:, 3:] @ INERTIA, torque, atol=1e-3 * scale * R)


def test_mujocos_point_world_at_a_fine_step_follows_the_linear_model() -> None:
    # Three hard fingers at 120°: MuJoCo's peak motion under each of the six loads (seen at
    # every step) against the model's. Its contacts are soft and its fingers slide along
    # the contact during the squeeze, which adds a little motion: within 5 % at a 1 ms step.
    protocol = sim.DexGraspBench(
        timestep=0.001, steps_per_waypoint=40, check_every=1, hold_time=0.5
    )
    angles = np.radians([0, 120, 240])
    points = R * np.stack([np.cos(angles), np.sin(angles), 0 * angles], axis=1)
    grasp = gk.Grasp.from_normals(points, -points / R, gk.HardFinger(0.6))
    simulated = sim.evaluate(grasp, BALL, protocol, workers=1)
    preload = replay._pressing_forces(grasp, np.asarray(grasp.rotations)[None], protocol)[0]
    for wrench, moved in zip(protocol.wrenches, simulated.displacement, strict=True):
        linear = step_response(
            points,
            -points / R,
            preload,
            0.6,
            wrench=wrench,
            centre=np.zeros(3),
            inertia=INERTIA,
            protocol=protocol,
        )
        assert linear.margin > 0  # it sticks: the model applies
        assert moved == pytest.approx(linear.displacement.max(), rel=0.05)


def test_bad_input_names_the_argument() -> None:
    push = np.zeros(6)
    with pytest.raises(InputError, match="wrench"):
        step_response(
            PAIR, -PAIR / R, SQUEEZE, 0.5, wrench=push[:3], centre=np.zeros(3), inertia=INERTIA
        )
    with pytest.raises(InputError, match="normals"):
        step_response(
            PAIR, -PAIR[:1] / R, SQUEEZE, 0.5, wrench=push, centre=np.zeros(3), inertia=INERTIA
        )
    with pytest.raises(InputError, match="preload"):
        step_response(
            PAIR, -PAIR / R, [np.nan] * 3, 0.5, wrench=push, centre=np.zeros(3), inertia=INERTIA
        )
