r"""Montana's equations of contact: how contacts move when a finger rolls or slides (19.2.5–6).

The contact between a finger surface and an object surface is ``η = (α_f, α_o, ψ)``: chart
coordinates on each and the contact angle. With ``(v, ω)`` the body velocity of the finger
relative to the object in the finger's contact frame (docs/conventions.md §10),
``R_ψ = [[cos ψ, −sin ψ], [−sin ψ, −cos ψ]]``, ``K̃_o = R_ψ K_o R_ψ`` and ``H = (K_f + K̃_o)⁻¹``:

.. math::
    \dot\alpha_f = M_f^{-1} H \left(\begin{bmatrix}-\omega_y\\ \omega_x\end{bmatrix}
        - \tilde K_o \begin{bmatrix}v_x\\ v_y\end{bmatrix}\right),\quad
    \dot\alpha_o = M_o^{-1} R_\psi H \left(\begin{bmatrix}-\omega_y\\ \omega_x\end{bmatrix}
        + K_f \begin{bmatrix}v_x\\ v_y\end{bmatrix}\right),\quad
    \dot\psi = \omega_z + T_f M_f \dot\alpha_f + T_o M_o \dot\alpha_o,

with ``v_z = 0``. :func:`integrate` integrates η together with the object's pose relative to
the finger, ``ġ_fo = −V̂ g_fo`` with ``V = Ad_{g_{f c_f}} (v, ω)``, so that the contact
conditions can be checked along the way (:meth:`Trajectory.residuals`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from graspkit.errors import InputError
from graspkit.geometry.spatial import hat, inverse_transform, pose, rotation_angle, wrap_angle
from graspkit.geometry.surfaces import ChartError, Surface
from graspkit.tolerances import (
    INTEGRATION_ATOL,
    INTEGRATION_RTOL,
    RIGID_TOL,
    SINGULAR_CURVATURE_RTOL,
)
from graspkit.validation import check_finite_array, check_positive_int, check_transform


@dataclass(frozen=True)
class ContactState:
    """A contact ``(α_f, α_o, ψ)`` (or its rate, as returned by :func:`contact_rates`)."""

    alpha_f: NDArray[np.float64]
    alpha_o: NDArray[np.float64]
    psi: float

    def __post_init__(self) -> None:
        for name in ("alpha_f", "alpha_o"):
            value = check_finite_array(getattr(self, name), name, 1)
            if value.shape != (2,):
                raise InputError(f"{name} must have 2 components (u, v), got shape {value.shape}")
            object.__setattr__(self, name, value)
        psi = check_finite_array(self.psi, "psi")
        if psi.shape != ():
            raise InputError(f"psi must be a number, got shape {psi.shape}")
        object.__setattr__(self, "psi", float(psi))

    def as_vector(self) -> NDArray[np.float64]:
        """The state as one vector.

        Returns
        -------
        ndarray, shape (5,)
            ``η = (u_f, v_f, u_o, v_o, ψ)``.

        """
        return np.concatenate([self.alpha_f, self.alpha_o, [self.psi]])

    @classmethod
    def from_vector(cls, eta: ArrayLike) -> ContactState:
        """The state of a vector ``η = (u_f, v_f, u_o, v_o, ψ)``.

        Parameters
        ----------
        eta : array_like, shape (5,)
            The vector.

        Returns
        -------
        ContactState
            The state.

        Raises
        ------
        InputError
            If ``eta`` is not 5 finite numbers.

        """
        values = check_finite_array(eta, "eta", 1)
        if values.shape != (5,):
            raise InputError(f"eta must have 5 components, got shape {values.shape}")
        return cls(values[:2], values[2:4], float(values[4]))


def psi_matrix(psi: float) -> NDArray[np.float64]:
    """The matrix ``R_ψ = [[cos ψ, −sin ψ], [−sin ψ, −cos ψ]]`` (docs/conventions.md §10).

    Parameters
    ----------
    psi : float
        The contact angle (rad).

    Returns
    -------
    ndarray, shape (2, 2)
        ``R_ψ``.

    """
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s], [-s, -c]])


def contact_rotation(psi: float) -> NDArray[np.float64]:
    """``R_{c_o c_f}``: the finger's contact frame in the object's (docs/conventions.md §10).

    Parameters
    ----------
    psi : float
        The contact angle (rad).

    Returns
    -------
    ndarray, shape (3, 3)
        The rotation.

    """
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s, 0.0], [-s, -c, 0.0], [0.0, 0.0, -1.0]])


def _twist_parts(v: ArrayLike, omega: ArrayLike) -> tuple[NDArray, NDArray]:
    linear = check_finite_array(v, "v", 1)
    angular = check_finite_array(omega, "omega", 1)
    if linear.shape != (3,) or angular.shape != (3,):
        raise InputError(
            f"v and omega must have 3 components, got {linear.shape}, {angular.shape}"
        )
    if abs(linear[2]) > RIGID_TOL:
        raise InputError(f"v: v_z must be 0 for rigid bodies in contact, got v_z = {linear[2]:g}")
    return linear, angular


def contact_rates(
    finger: Surface,
    obj: Surface,
    st: ContactState,
    *,
    v: ArrayLike,
    omega: ArrayLike,
    check: bool = True,
) -> ContactState:
    """``η̇`` of Montana's equations for the relative twist ``(v, ω)`` (module docstring).

    Parameters
    ----------
    finger, obj : Surface
        The finger's and the object's surfaces.
    st : ContactState
        The contact.
    v, omega : array_like, shape (3,)
        The finger's body velocity relative to the object in its contact frame (``v_z = 0``).
    check : bool
        Whether to check that the contact points lie inside their charts.

    Returns
    -------
    ContactState
        The rates ``(α̇_f, α̇_o, ψ̇)``.

    Raises
    ------
    InputError
        If ``v_z ≠ 0``, or the relative curvature ``K_f + K̃_o`` is singular.
    ChartError
        If a contact point is outside its chart (unless ``check=False``, used by
        :func:`integrate`, which watches the charts with events).

    """
    linear, angular = _twist_parts(v, omega)
    m_f, k_f, t_f = finger.geometry(st.alpha_f, check)
    m_o, k_o, t_o = obj.geometry(st.alpha_o, check)
    rotation = psi_matrix(st.psi)
    k_o_turned = rotation @ k_o @ rotation
    relative = k_f + k_o_turned
    scale = max(1.0, float(np.max(np.abs(relative))))
    if abs(np.linalg.det(relative)) <= SINGULAR_CURVATURE_RTOL * scale**2:
        raise InputError(
            "finger, obj: the relative curvature K_f + K̃_o is singular at this contact "
            f"(eigenvalues {np.linalg.eigvals(relative).round(9)})"
        )
    spin = np.array([-angular[1], angular[0]])
    slide = linear[:2]
    h = np.linalg.inv(relative)
    alpha_f = np.linalg.solve(m_f, h @ (spin - k_o_turned @ slide))
    alpha_o = np.linalg.solve(m_o, rotation @ h @ (spin + k_f @ slide))
    psi = angular[2] + t_f @ (m_f @ alpha_f) + t_o @ (m_o @ alpha_o)
    return ContactState(alpha_f, alpha_o, float(psi))


def rolling_fields(
    finger: Surface, obj: Surface, st: ContactState
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The vector fields ``(g₁, g₂)`` of pure rolling, ``η̇ = g₁ ω_x + g₂ ω_y``.

    Pure rolling: ``v = 0``, ``ω_z = 0`` (docs/conventions.md §10).

    Parameters
    ----------
    finger, obj : Surface
        The finger's and the object's surfaces.
    st : ContactState
        The contact.

    Returns
    -------
    g1, g2 : ndarray, shape (5,)
        The rates of unit rolling about x and about y.

    """
    zero = np.zeros(3)
    first = contact_rates(finger, obj, st, v=zero, omega=[1.0, 0.0, 0.0]).as_vector()
    second = contact_rates(finger, obj, st, v=zero, omega=[0.0, 1.0, 0.0]).as_vector()
    return first, second


def initial_pose(finger: Surface, obj: Surface, st: ContactState) -> NDArray[np.float64]:
    """``g_fo``: the object's pose relative to the finger that realises the contact ``st``.

    From ``g_{o c_o} = g_{of} g_{f c_f} g_{c_f c_o}``:
    ``g_{of} = g_{o c_o} g_{c_o c_f} g_{f c_f}⁻¹`` (docs/conventions.md §10).

    Parameters
    ----------
    finger, obj : Surface
        The finger's and the object's surfaces.
    st : ContactState
        The contact.

    Returns
    -------
    ndarray, shape (4, 4)
        ``g_fo``.

    """
    object_contact = pose(obj.frame(st.alpha_o), obj.point(st.alpha_o))
    finger_contact = pose(finger.frame(st.alpha_f), finger.point(st.alpha_f))
    between = pose(contact_rotation(st.psi), np.zeros(3))
    return np.linalg.inv(object_contact @ between @ np.linalg.inv(finger_contact))


@dataclass(frozen=True, repr=False)
class Trajectory:
    """An integrated contact motion (docs/conventions.md §10).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times (s).
    states : ndarray, shape (N, 5)
        ``η = (u_f, v_f, u_o, v_o, ψ)``; periodic coordinates wrapped into ``[−π, π)``, ψ not.
    object_poses : ndarray, shape (N, 4, 4)
        ``g_fo``: the object frame in the finger frame.
    finger, obj : Surface
        The surfaces in contact.

    """

    t: NDArray[np.float64]
    states: NDArray[np.float64]
    object_poses: NDArray[np.float64]
    finger: Surface
    obj: Surface

    def __repr__(self) -> str:
        return (
            f"Trajectory({self.t.size} samples, t = {self.t[0]:.6g}..{self.t[-1]:.6g} s, "
            f"finger {type(self.finger).__name__}, object {type(self.obj).__name__})"
        )

    def __str__(self) -> str:
        return (
            f"{self!r}: contact path {self.finger_path_length():.4g} m on the finger, "
            f"{self.object_path_length():.4g} m on the object; finger turned by "
            f"{np.degrees(self.turn_angle()):.4g} deg"
        )

    @property
    def duration(self) -> float:
        """Time from the first sample to the last (s)."""
        return float(self.t[-1] - self.t[0])

    def finger_points(self) -> NDArray[np.float64]:
        """The contact point on the finger at each sample, in finger coordinates ``(N, 3)``.

        Returns
        -------
        ndarray, shape (N, 3)
            Finger coordinates (m).

        """
        return self.finger.point(self.states[:, :2])

    def object_points(self) -> NDArray[np.float64]:
        """The contact point on the object at each sample, in object coordinates ``(N, 3)``.

        Returns
        -------
        ndarray, shape (N, 3)
            Object coordinates (m).

        """
        return self.obj.point(self.states[:, 2:4])

    def finger_path_length(self) -> float:
        """Length (m) of the polyline the contact traces on the finger through the samples.

        Returns
        -------
        float
            Metres.

        """
        return _polyline_length(self.finger_points())

    def object_path_length(self) -> float:
        """Length (m) of the polyline the contact traces on the object through the samples.

        Returns
        -------
        float
            Metres.

        """
        return _polyline_length(self.object_points())

    def object_displacement(self) -> float:
        """Distance (m) between the first and the last contact point on the object.

        Returns
        -------
        float
            Metres.

        """
        points = self.object_points()
        return float(np.linalg.norm(points[-1] - points[0]))

    def turn_angle(self) -> float:
        """Angle (rad, in ``[0, π]``) of the finger's net rotation relative to the object.

        The rotation angle of ``R_end R_startᵀ`` with ``R`` the rotation of ``g_fo``
        (:func:`~graspkit.geometry.spatial.rotation_angle`).

        Returns
        -------
        float
            Radians.

        """
        start, end = self.object_poses[0, :3, :3], self.object_poses[-1, :3, :3]
        return float(rotation_angle(end @ start.T))

    def residuals(self) -> dict[str, float]:
        """Largest violations of the contact conditions along the trajectory.

        Returns
        -------
        dict of str to float
            ``points``: distance between the two contact points (m); ``normals``:
            ``‖R_of z_f + z_o‖``; ``angle``: ``max |R_{c_o}ᵀ R_of R_{c_f} − R_{c_o c_f}(ψ)|``.

        """
        worst = {"points": 0.0, "normals": 0.0, "angle": 0.0}
        for eta, object_pose in zip(self.states, self.object_poses, strict=True):
            st = ContactState.from_vector(eta)
            finger_in_object = inverse_transform(object_pose)
            rotation = finger_in_object[:3, :3]
            point = rotation @ self.finger.point(st.alpha_f) + finger_in_object[:3, 3]
            frame_f, frame_o = self.finger.frame(st.alpha_f), self.obj.frame(st.alpha_o)
            worst["points"] = max(
                worst["points"], float(np.linalg.norm(point - self.obj.point(st.alpha_o)))
            )
            worst["normals"] = max(
                worst["normals"], float(np.linalg.norm(rotation @ frame_f[:, 2] + frame_o[:, 2]))
            )
            angle = frame_o.T @ rotation @ frame_f - contact_rotation(st.psi)
            worst["angle"] = max(worst["angle"], float(np.max(np.abs(angle))))
        return worst


def _wrapped(states: NDArray, finger: Surface, obj: Surface) -> NDArray:
    out = states.copy()
    for column, wraps in enumerate((*finger.periodic, *obj.periodic)):
        if wraps:
            out[:, column] = wrap_angle(out[:, column])
    return out


def _chart_events(surface: Surface, columns: slice, label: str) -> list[Callable]:
    """Terminal events at the chart's non-periodic bounds and singularity, for solve_ivp."""
    events = []
    for axis, ((low, high), wraps) in enumerate(
        zip(surface.domain, surface.periodic, strict=True)
    ):
        if wraps:
            continue
        for bound, sign in ((low, 1.0), (high, -1.0)):
            if np.isfinite(bound):
                index = columns.start + axis

                def event(t, y, index=index, bound=bound, sign=sign):
                    return sign * (y[index] - bound)

                event.terminal, event.label = True, f"{label} chart bound {bound:.6g}"
                events.append(event)

    def singular(t, y):
        return float(surface.chart_margin(y[columns]))

    singular.terminal, singular.label = True, f"{label} chart singularity"
    events.append(singular)
    return events


def integrate(
    finger: Surface,
    obj: Surface,
    st0: ContactState,
    inputs: Callable[[float], tuple[ArrayLike, ArrayLike]],
    *,
    t_span: tuple[float, float],
    pose0: ArrayLike | None = None,
    rtol: float = INTEGRATION_RTOL,
    atol: float = INTEGRATION_ATOL,
    t_eval: ArrayLike | None = None,
) -> Trajectory:
    """Integrate Montana's equations with the object pose, for inputs ``t ↦ (v, ω)``.

    Parameters
    ----------
    finger, obj : Surface
        The finger's and the object's surfaces.
    st0 : ContactState
        The initial contact.
    inputs : callable
        ``inputs(t) -> (v, omega)``, the finger's body velocity relative to the object in its
        contact frame (``v_z = 0``).
    t_span : (t0, t1)
        Start and end times.
    pose0 : (4, 4) array, optional
        Initial ``g_fo``; by default the pose realising ``st0`` (:func:`initial_pose`).
    rtol, atol : float
        Tolerances of the integrator (SciPy's DOP853).
    t_eval : array, optional
        Times at which to report the trajectory (default: the integrator's steps).

    Returns
    -------
    Trajectory
        The states and object poses at the reported times.

    Raises
    ------
    InputError
        If ``pose0`` is not a rigid transform, or the integrator fails.
    ChartError
        When a contact point leaves a chart's domain or reaches a chart singularity, naming the
        time.

    """
    finger.check_chart(st0.alpha_f, "st0.alpha_f")
    obj.check_chart(st0.alpha_o, "st0.alpha_o")
    start = initial_pose(finger, obj, st0) if pose0 is None else check_transform(pose0, "pose0")

    def rates(t: float, y: NDArray) -> NDArray:
        st = ContactState.from_vector(y[:5])
        v, omega = inputs(t)
        eta_dot = contact_rates(finger, obj, st, v=v, omega=omega, check=False).as_vector()
        contact_frame = finger.frame(st.alpha_f, check=False)
        contact_point = finger.point(st.alpha_f, check=False)
        linear, angular = _twist_parts(v, omega)
        omega_f = contact_frame @ angular
        v_f = contact_frame @ linear + np.cross(contact_point, omega_f)
        rotation, position = y[5:14].reshape(3, 3), y[14:17]
        spin = hat(omega_f)
        return np.concatenate([eta_dot, (-spin @ rotation).ravel(), -spin @ position - v_f])

    y0 = np.concatenate([st0.as_vector(), start[:3, :3].ravel(), start[:3, 3]])
    events = _chart_events(finger, slice(0, 2), "finger") + _chart_events(
        obj, slice(2, 4), "object"
    )
    solution = solve_ivp(
        rates, t_span, y0, method="DOP853", rtol=rtol, atol=atol, events=events, t_eval=t_eval
    )
    for event, times in zip(events, solution.t_events, strict=True):
        if len(times):
            raise ChartError(
                f"the contact reaches the {event.label} at t = {times[0]:.6g}; "
                "use another chart or a shorter motion"
            )
    if not solution.success:
        raise InputError(f"integration failed: {solution.message}")
    poses = np.tile(np.eye(4), (solution.t.size, 1, 1))
    poses[:, :3, :3] = solution.y[5:14].T.reshape(-1, 3, 3)
    poses[:, :3, 3] = solution.y[14:17].T
    return Trajectory(
        t=solution.t,
        states=_wrapped(solution.y[:5].T, finger, obj),
        object_poses=poses,
        finger=finger,
        obj=obj,
    )


def integrate_piecewise(
    finger: Surface,
    obj: Surface,
    st0: ContactState,
    segments: list[tuple[float, ArrayLike, ArrayLike]],
    *,
    samples: int = 101,
    rtol: float = INTEGRATION_RTOL,
    atol: float = INTEGRATION_ATOL,
) -> Trajectory:
    """Integrate constant twists ``(duration, v, omega)`` one after another.

    Each segment is integrated on its own (no step straddles a jump of the inputs), from the
    state and object pose where the previous one ended (docs/conventions.md §10).

    Parameters
    ----------
    finger, obj : Surface
        The finger's and the object's surfaces.
    st0 : ContactState
        The contact at time 0.
    segments : list of (duration, v, omega)
        Durations (s, positive) and the constant relative twist held during each.
    samples : int
        The trajectory holds exactly this many times, ``linspace(0, Σ durations, samples)``:
        one row per time, none repeated where one segment hands over to the next.
    rtol, atol : float
        Tolerances of the integrator.

    Returns
    -------
    Trajectory
        ``samples`` rows at the requested times.

    Raises
    ------
    InputError
        If there are no segments, a duration is not a finite positive number, or ``samples``
        is not an integer of at least 2.
    ChartError
        When a contact point leaves its chart (see :func:`integrate`).

    """
    if not segments:
        raise InputError("segments: give at least one (duration, v, omega)")
    durations = [float(d) for d, _, _ in segments]
    if any(not np.isfinite(d) or d <= 0 for d in durations):
        raise InputError(f"segments: durations must be positive, got {durations}")
    count = check_positive_int(samples, "samples", 2)
    ends = np.cumsum(durations)
    grid = np.linspace(0.0, ends[-1], count)
    # Every requested time belongs to exactly one segment: (start, end], the first also
    # holding t = 0 and the last everything left (rounding of the cumulative sums).
    owner = np.minimum(np.searchsorted(ends, grid, side="left"), len(segments) - 1)
    state, pose, start = st0, None, 0.0
    times_out, states_out, poses_out = [], [], []
    for index, ((_, v, omega), end) in enumerate(zip(segments, ends, strict=True)):
        wanted = grid[owner == index]
        times = np.union1d(np.clip(wanted, start, end), [end])  # the end carries the state on
        piece = integrate(
            finger,
            obj,
            state,
            lambda t, v=v, omega=omega: (v, omega),
            t_span=(start, end),
            pose0=pose,
            rtol=rtol,
            atol=atol,
            t_eval=times,
        )
        keep = np.isin(piece.t, np.clip(wanted, start, end))
        times_out.append(wanted)
        states_out.append(piece.states[keep])
        poses_out.append(piece.object_poses[keep])
        state = ContactState.from_vector(piece.states[-1])  # wrapped: the charts are periodic
        pose, start = piece.object_poses[-1], end
    return Trajectory(
        t=np.concatenate(times_out),
        states=np.concatenate(states_out),
        object_poses=np.concatenate(poses_out),
        finger=finger,
        obj=obj,
    )


def _polyline_length(points: NDArray[np.float64]) -> float:
    """Length of the polyline through ``points (n, 3)``: the sum of its segments' lengths."""
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
