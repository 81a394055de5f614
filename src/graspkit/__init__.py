"""graspkit: the mechanics of multifingered grasping.

Grasp statics (contact models, friction cones, the grasp map, force closure with certificates,
contact-force optimisation, internal forces). Formulas follow ``CONVENTIONS.md``.
"""

from graspkit import quality, tolerances, wrench_space
from graspkit.closure import ClosureResult, ClosureStatus, force_closure
from graspkit.contact import ContactModel, EllipticSoftFinger, Frictionless, HardFinger, SoftFinger
from graspkit.errors import GraspkitError, InputError
from graspkit.forces import ForceResult, ForceStatus, contact_forces, internal_forces
from graspkit.grasp import Grasp
from graspkit.handgrasp import HandGrasp, HoldResult

__all__ = [
    "ClosureResult",
    "ClosureStatus",
    "ContactModel",
    "EllipticSoftFinger",
    "ForceResult",
    "ForceStatus",
    "Frictionless",
    "Grasp",
    "GraspkitError",
    "HandGrasp",
    "HardFinger",
    "HoldResult",
    "InputError",
    "SoftFinger",
    "contact_forces",
    "force_closure",
    "internal_forces",
    "quality",
    "tolerances",
    "wrench_space",
]

__version__ = "0.1.0"
