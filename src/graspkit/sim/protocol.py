"""The simulated validation protocol and its result (docs/conventions.md §13).

:class:`DexGraspBench` holds the parameters of the protocol that DexGraspBench (the benchmark of
BODex, ICRA 2025) runs in MuJoCo, with its values as defaults; :class:`SimResult` is what
:func:`graspkit.sim.evaluate` returns.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np
from numpy.typing import NDArray

from graspkit.errors import InputError

__all__ = ["AXIS_FORCES", "GAINS", "SETTINGS", "SQUEEZES", "DexGraspBench", "SimResult"]

AXIS_FORCES = tuple(
    tuple(float(sign) if k == axis else 0.0 for k in range(6))
    for axis in range(3)
    for sign in (-1, 1)
)
"""Unit forces along the world's −x, +x, −y, +y, −z, +z (no torque): DexGraspBench's six
disturbances."""

SETTINGS = ("fc", "tabletop")
"""The settings of :class:`DexGraspBench`, by the benchmark's names: ``"fc"`` (the object
floating, pushed six ways) and ``"tabletop"`` (the object on a floor, lifted)."""

SQUEEZES = ("bodex", "internal_force")
"""The squeeze rules of :class:`DexGraspBench` (the benchmark's first)."""

GAINS = ("standard", "file")
"""The hand gains of :class:`DexGraspBench` (the benchmark's first)."""

STANDARD_KP = 5.0
"""DexGraspBench's gain (N m/rad) of every finger actuator ("kp is set to 5 because the object is
heavy", its ``assets/hand/README.md``)."""

STANDARD_FORCE = 3.0
"""DexGraspBench's force range ±3 (N m) of every finger actuator of its Shadow hand."""

_POSITIVE = (
    "mass",
    "friction",
    "force_scale",
    "hold_time",
    "timestep",
    "max_displacement",
    "max_rotation",
    "max_penetration",
    "kp",
    "servo_scale",
    "impratio",
    "finger_radius",
    "finger_stiffness",
    "grip_force",
    "lift_height",
)
_NON_NEGATIVE = ("torsional_friction", "kv", "pregrasp_distance", "pose_noise")
_COUNTS = ("check_every", "waypoints", "steps_per_waypoint")


@dataclass(frozen=True)
class DexGraspBench:
    """DexGraspBench's simulated validation, every parameter an argument with its default.

    A hand grasp is replayed as the benchmark's ``fcMocapEval`` replays a grasp file: the
    hand's base hangs from a free joint welded to a mocap body, which moves along the palm
    poses of the stages while the finger servos follow the postures (pre-grasp → grasp →
    squeeze, each stage in ``waypoints`` linear steps of ``steps_per_waypoint`` simulation
    steps); then a disturbance along a world axis acts on the object for ``hold_time``
    seconds. Every disturbance starts from a fresh reset. The grasp succeeds when under every
    disturbance the object's frame stays within ``max_displacement`` and ``max_rotation`` of
    its initial pose (checked every ``check_every`` steps). A grasp whose hand at the
    pre-grasp lies deeper than ``max_penetration`` in the object or in itself (finger in
    finger, finger in palm) is refused unsimulated, a failure. In the ``"tabletop"`` setting
    the object stands on a floor (z = 0) and is pushed down by ``force_scale × mass`` from
    the start (the benchmark's stand-in for gravity); after the squeeze the palm rises by
    ``lift_height`` and the grasp succeeds when the object rose with it. A simulation that
    diverges is a failure. Point-contact grasps (spheres on sliding joints) replay the same
    stages without a palm (docs/conventions.md §13).

    Parameters
    ----------
    mass : float
        The benchmark's object mass (kg), turned into a density as it does: ``mass / V`` with
        ``V`` the object's volume (a grasp file's ``info/simplified.json``: ``mass / density``
        at its scale), given to the convex pieces that are simulated, so that the simulated
        mass is ``mass × ΣV_pieces / V`` (MuJoCo computes it and the inertia from the pieces).
    friction, torsional_friction : float
        Sliding and torsional (m) friction of every geom (hand, object, floor). Point
        contacts use their own models' μ and γ instead.
    force_scale : float
        Each default disturbance is ``force_scale × mass`` newtons (about the weight).
    disturbances : tuple of 6-tuples, optional
        Unit wrenches ``(f, τ)`` in the world frame, acting at the object's centre of mass,
        scaled by ``force_scale × mass`` (torques in N m per N). Default
        :data:`AXIS_FORCES`. Unused in the tabletop setting.
    hold_time : float
        Seconds each disturbance is held.
    check_every : int
        Steps between the checks of the object's motion.
    timestep : float
        Simulation step (s).
    waypoints, steps_per_waypoint : int
        The staging of pre-grasp → grasp → squeeze.
    max_displacement : float
        Largest motion (m) of the object's frame origin of a success.
    max_rotation : float
        Largest turn of the object (degrees) of a success.
    max_penetration : float
        A grasp whose pre-grasp has a hand–object or hand–hand penetration deeper than this
        (m) is refused.
    kp, kv : float
        Gain (N m/rad; N/m on a slide joint) and damping of the position servos added to joints
        the hand's file does not actuate (a file's own actuators are kept).
    servo_scale : float
        Factor on the gain and damping of every hand servo, the file's own included.
    cone : {"elliptic", "pyramidal"}
        MuJoCo's friction cones.
    impratio : float
        MuJoCo's frictional-to-normal impedance ratio.
    noslip_iterations : int
        MuJoCo's no-slip solver iterations.
    pregrasp_distance : float
        The pre-grasp: each contact backed off this far (m) along its normal.
    finger_radius : float
        Radius (m) of the sphere that stands in for a point contact.
    finger_stiffness : float
        Stiffness (N/m) of a point contact's position servo: the stiffest that stays stable at
        the 4 ms step (a sweep of 100–3000 N/m on the study's grasps: 1000 N/m and more go
        unstable; 500 N/m agreed best with the statics).
    grip_force : float
        Largest normal force (N) of the internal force the contacts press with at the squeeze
        (hand grasps and point contacts alike): five times the default disturbance.
    pose_noise : float
        Standard deviation (m) of a random shift of the object's start (0: none; the seed
        draws it).
    squeeze : {"bodex", "internal_force"}
        The squeeze posture. ``"bodex"``, the rule BODex's data follows (DexGraspBench's example
        grasps satisfy it): ``squeeze = 2·grasp − pregrasp`` (joints clipped to their limits;
        point contacts pressed in by ``pregrasp_distance``). ``"internal_force"``: graspkit's
        variant, servo targets that press with the internal force of ``grip_force``.
    gains : {"standard", "file"}
        ``"standard"``: DexGraspBench's hand gains, every finger actuator a position servo of
        gain :data:`STANDARD_KP` and force range ±:data:`STANDARD_FORCE` (its hand README),
        damped as the file (or ``kv``) damps it; ``"file"``: the file's own actuators as they
        are (``kp``, ``kv`` for the joints none drives). Point contacts use
        ``finger_stiffness`` either way.
    setting : {"fc", "tabletop"}
        The benchmark's setting (:data:`SETTINGS`); the tabletop is for hand grasps.
    lift_height : float
        How far (m) the tabletop setting lifts the palm after the squeeze.

    """

    mass: float = 0.1
    friction: float = 0.6
    torsional_friction: float = 0.02
    force_scale: float = 10.0
    disturbances: tuple[tuple[float, ...], ...] = field(default=AXIS_FORCES)
    hold_time: float = 2.0
    check_every: int = 50
    timestep: float = 0.004
    waypoints: int = 10
    steps_per_waypoint: int = 10
    max_displacement: float = 0.05
    max_rotation: float = 15.0
    max_penetration: float = 0.01
    kp: float = 5.0
    kv: float = 0.05
    servo_scale: float = 1.0
    cone: str = "elliptic"
    impratio: float = 10.0
    noslip_iterations: int = 2
    pregrasp_distance: float = 0.01
    finger_radius: float = 0.005
    finger_stiffness: float = 500.0
    grip_force: float = 5.0
    pose_noise: float = 0.0
    squeeze: str = "bodex"
    gains: str = "standard"
    setting: str = "fc"
    lift_height: float = 0.1

    def __post_init__(self) -> None:
        for name in _POSITIVE:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
                raise InputError(f"protocol.{name} must be a positive number, got {value!r}")
        for name in _NON_NEGATIVE:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value >= 0):
                raise InputError(f"protocol.{name} must be a number >= 0, got {value!r}")
        for name in _COUNTS:
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise InputError(f"protocol.{name} must be a positive integer, got {value!r}")
        if not (isinstance(self.noslip_iterations, int) and self.noslip_iterations >= 0):
            value = self.noslip_iterations
            raise InputError(f"protocol.noslip_iterations must be an integer >= 0, got {value!r}")
        if self.cone not in ("elliptic", "pyramidal"):
            raise InputError(f"protocol.cone must be 'elliptic' or 'pyramidal', got {self.cone!r}")
        for name, choices in (("squeeze", SQUEEZES), ("gains", GAINS), ("setting", SETTINGS)):
            if getattr(self, name) not in choices:
                raise InputError(
                    f"protocol.{name} must be one of {', '.join(map(repr, choices))}, "
                    f"got {getattr(self, name)!r}"
                )
        wrenches = np.asarray(self.disturbances, dtype=float)
        if wrenches.ndim != 2 or wrenches.shape[1] != 6 or len(wrenches) == 0:
            raise InputError("protocol.disturbances must be a sequence of 6-vectors (f, τ)")
        if not np.all(np.isfinite(wrenches)):
            raise InputError("protocol.disturbances must be finite")
        object.__setattr__(self, "disturbances", tuple(map(tuple, wrenches.tolist())))

    @property
    def wrenches(self) -> NDArray[np.float64]:
        """The disturbances in newtons and newton-metres, ``(k, 6)``."""
        return self.force_scale * self.mass * np.asarray(self.disturbances, dtype=float)

    @property
    def loads(self) -> NDArray[np.float64]:
        """What acts on the object in turn, world frame ``(k, 6)``.

        The disturbances, or in the tabletop setting the one staging force
        ``−force_scale × mass`` along z.
        """
        if self.setting == "tabletop":
            return self.force_scale * self.mass * np.array([AXIS_FORCES[4]])
        return self.wrenches

    @property
    def hold_steps(self) -> int:
        """Simulation steps each disturbance is held."""
        return max(1, round(self.hold_time / self.timestep))

    def describe(self) -> dict[str, object]:
        """The parameters as a plain dictionary (for reports and manifests)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class SimResult:
    """Whether grasps held in simulation, and how far the object moved.

    Attributes
    ----------
    success : ndarray of bool, batch shape
        Held under every disturbance (and not refused).
    displacement : ndarray, batch shape + (k,)
        Per disturbance (:attr:`DexGraspBench.loads`), the largest motion (m) of the object's
        frame origin seen at a check (up to the first failing check); in the tabletop setting
        the one entry is how far the object ended from its lifted pose. NaN for a refused
        grasp (not simulated), inf for a diverged simulation.
    rotation : ndarray, batch shape + (k,)
        Per disturbance, the largest turn (degrees) of the object seen likewise.
    initial_penetration : ndarray, batch shape
        The deepest penetration (m, ≥ 0) at the pre-grasp of the pairs the benchmark checks:
        hand–object and hand–hand (for point contacts, sphere–object).
    refused : ndarray of bool, batch shape
        Refused unsimulated: ``initial_penetration`` above the protocol's ``max_penetration``.
    refusal : ndarray of str, batch shape
        For a refused grasp, the pair that penetrates deepest (``"rh_ffdistal / object"``,
        ``"rh_ffdistal / rh_mfdistal"``); ``""`` otherwise.

    """

    success: NDArray[np.bool_]
    displacement: NDArray[np.float64]
    rotation: NDArray[np.float64]
    initial_penetration: NDArray[np.float64]
    refused: NDArray[np.bool_]
    refusal: NDArray[np.str_]

    def __repr__(self) -> str:
        count = self.success.size
        held = int(np.sum(self.success))
        loads = self.displacement.shape[-1]
        refused = int(np.sum(self.refused))
        return f"SimResult({held} of {count} grasps held, {refused} refused, {loads} loads)"
