"""Statics of a hand grasp in a scene: closure, ε, the hold against gravity, torque limits.

:func:`evaluate` builds the hand grasp a scene detects (:meth:`HandGrasp.from_scene`), decides
exact-cone force closure and ε, solves the contact forces that hold the object against
gravity and checks the joint torques they need against the torque ranges the hand's file
allows (:func:`torque_limits`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from graspkit import defaults
from graspkit.errors import InputError
from graspkit.tolerances import TORQUE_LIMIT_ATOL
from graspkit.validation import check_finite_array, check_positive

if TYPE_CHECKING:  # for annotations only: the evaluation imports them when it runs
    from graspkit.kinematics.handgrasp import HandGrasp, HoldResult
    from graspkit.scene._scene import Scene
    from graspkit.statics.closure import ClosureResult
    from graspkit.statics.contact import ContactModel

__all__ = ["Evaluation", "evaluate", "torque_limits"]


@dataclass(frozen=True)
class Evaluation:
    """Everything graspkit says about one hand grasp in a scene.

    Attributes
    ----------
    grasp : HandGrasp
        The hand grasp (contacts as detected, J_h per link).
    closure : ClosureResult
        Exact-cone force closure with its certificate.
    epsilon : float
        ε (L1, exact cones, lower end of its bracket); 0 where not closure, NaN if undecided.
    hold : HoldResult
        Contact forces resisting gravity on the object and the joint torques they need.
    torque_limits : ndarray, shape (N, 2)
        Per independent joint, the torque range the file allows (±inf where it sets none).
    within_limits : ndarray of bool, shape (N,)
        Whether each hold torque fits its range (False everywhere when nothing holds).
    penetration : float
        The deepest penetration of any link into the object (m, ≥ 0).

    """

    grasp: HandGrasp
    closure: ClosureResult
    epsilon: float
    hold: HoldResult
    torque_limits: NDArray[np.float64]
    within_limits: NDArray[np.bool_]
    penetration: float

    @property
    def holds(self) -> bool:
        """Whether forces resist gravity with every joint torque within its limits."""
        return bool(self.hold.feasible and np.all(self.within_limits))


def torque_limits(scene: Scene) -> NDArray[np.float64]:
    """The torque range of each independent joint of the hand, from the model file.

    A joint's ``actuatorfrcrange`` (where ``actuatorfrclimited``) bounds the total actuator
    force on it; each actuator that drives the joint directly adds ``gear ×`` its
    ``forcerange`` (where force-limited) or, for a motor (fixed gain, no bias), ``gear × gain ×``
    its ``ctrlrange``. A joint whose actuators set no bound (tendon drives, position servos
    without a force range) is unbounded (±inf), and so is a joint with no actuator.

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    ndarray, shape (N, 2)
        Lower and upper torque per independent joint (``hand.joint_names``).

    """
    import mujoco as mj

    model = scene.model
    out = np.tile([-np.inf, np.inf], (scene.hand.num_joints, 1))
    for index, name in enumerate(scene.hand.joint_names):
        joint = int(model.joint(name).id)
        low, high, bounded = 0.0, 0.0, False
        for actuator in range(model.nu):
            if model.actuator_trntype[actuator] != mj.mjtTrn.mjTRN_JOINT:
                continue
            if int(model.actuator_trnid[actuator, 0]) != joint:
                continue
            gear = float(model.actuator_gear[actuator, 0])
            motor = (
                model.actuator_gaintype[actuator] == mj.mjtGain.mjGAIN_FIXED
                and model.actuator_biastype[actuator] == mj.mjtBias.mjBIAS_NONE
            )
            if model.actuator_forcelimited[actuator]:
                span = gear * model.actuator_forcerange[actuator]
            elif motor and model.actuator_ctrllimited[actuator]:
                span = (
                    gear * model.actuator_gainprm[actuator, 0] * model.actuator_ctrlrange[actuator]
                )
            else:
                low, high, bounded = -np.inf, np.inf, True
                continue
            low, high, bounded = low + float(np.min(span)), high + float(np.max(span)), True
        if not bounded:
            low, high = -np.inf, np.inf
        if model.jnt_actfrclimited[joint]:
            low = max(low, float(model.jnt_actfrcrange[joint, 0]))
            high = min(high, float(model.jnt_actfrcrange[joint, 1]))
        out[index] = low, high
    return out


def evaluate(
    scene: Scene,
    theta: ArrayLike,
    palm_pose: ArrayLike,
    models: ContactModel | list[ContactModel],
    *,
    mass: float = defaults.OBJECT_MASS,
    gravity: ArrayLike = (0.0, 0.0, -9.81),
) -> Evaluation:
    """Closure, ε, the hold against gravity and the torque limits of a hand grasp.

    Parameters
    ----------
    scene : Scene
    theta : array_like, shape (N,)
        The posture (usually :meth:`Scene.close`'s).
    palm_pose : array_like, shape (4, 4)
        The palm in the object frame.
    models : ContactModel or sequence of ContactModel
        The contacts' models.
    mass : float
        The object's mass (kg).
    gravity : array_like, shape (3,)
        Gravity in the object frame (m/s²).

    Returns
    -------
    Evaluation

    Raises
    ------
    InputError
        If no link touches the object, or an argument is invalid.

    """
    from graspkit.kinematics.handgrasp import HandGrasp
    from graspkit.statics.closure import force_closure
    from graspkit.statics.quality import epsilon

    mass = check_positive(mass, "mass")
    gravity = check_finite_array(gravity, "gravity")
    if gravity.shape != (3,):
        raise InputError(f"gravity must be a 3-vector (m/s²), got shape {gravity.shape}")
    grasp = HandGrasp.from_scene(scene, theta, palm_pose, models)
    closure = force_closure(grasp.grasp, cone="exact")
    weight = mass * gravity
    centre = scene.object.center_of_mass
    wrench = np.r_[weight, np.cross(centre, weight)]
    hold = grasp.hold(wrench)
    limits = torque_limits(scene)
    if hold.feasible:
        slack = TORQUE_LIMIT_ATOL
        inside = (hold.torques >= limits[:, 0] - slack) & (hold.torques <= limits[:, 1] + slack)
    else:
        inside = np.zeros(scene.hand.num_joints, dtype=bool)
    deepest = max([0.0] + [-c.distance for c in scene.contacts(theta, palm_pose)])
    return Evaluation(
        grasp=grasp,
        closure=closure,
        epsilon=float(epsilon(grasp.grasp, cone="exact")),
        hold=hold,
        torque_limits=limits,
        within_limits=inside,
        penetration=deepest,
    )
