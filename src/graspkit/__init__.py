"""graspkit: the mechanics of multifingered grasping.

Grasp statics (contact models, friction cones, the grasp map, force closure with certificates,
contact-force optimisation, internal forces, quality), contact kinematics (surfaces, rolling)
and hand kinematics (fingers, the hand Jacobian, Ω = (G, FC, J_h)). Formulas follow
``docs/conventions.md``.

Every public name is loaded on first use (PEP 562), so ``import graspkit`` imports no solver,
mesh or physics library and changes no global state (no import hooks). Short module names are
attributes (``graspkit.quality``, ``from graspkit import hand``), not import paths: ``import
graspkit.statics.quality`` is the module's one path. The subpackages show the layers:
``geometry`` → ``statics`` → ``kinematics`` → applications (``scene``, ``synthesis``,
``dataset``, ``viz``, ``cli``).
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_NAMES = {
    "ClosureResult": "graspkit.statics.closure",
    "ClosureStatus": "graspkit.statics.closure",
    "force_closure": "graspkit.statics.closure",
    "ContactModel": "graspkit.statics.contact",
    "Frictionless": "graspkit.statics.contact",
    "HardFinger": "graspkit.statics.contact",
    "SoftFinger": "graspkit.statics.contact",
    "EllipticSoftFinger": "graspkit.statics.contact",
    "contact_model": "graspkit.statics.contact",
    "ForceResult": "graspkit.statics.forces",
    "ForceStatus": "graspkit.statics.forces",
    "contact_forces": "graspkit.statics.forces",
    "internal_forces": "graspkit.statics.forces",
    "Grasp": "graspkit.statics.grasp",
    "HandGrasp": "graspkit.kinematics.handgrasp",
    "HoldResult": "graspkit.kinematics.handgrasp",
    "GraspkitError": "graspkit.errors",
    "InputError": "graspkit.errors",
    "LinkageError": "graspkit.errors",
    "SolverError": "graspkit.errors",
    "MissingExtraError": "graspkit.errors",
    "MeshRepairWarning": "graspkit.errors",
}
"""Public names and the module that defines each."""

_MODULES = {
    "errors": "graspkit.errors",
    "tolerances": "graspkit.tolerances",
    "geometry": "graspkit.geometry",
    "statics": "graspkit.statics",
    "kinematics": "graspkit.kinematics",
    "spatial": "graspkit.geometry.spatial",
    "surfaces": "graspkit.geometry.surfaces",
    "objects": "graspkit.geometry.objects",
    "contact": "graspkit.statics.contact",
    "grasp": "graspkit.statics.grasp",
    "closure": "graspkit.statics.closure",
    "forces": "graspkit.statics.forces",
    "quality": "graspkit.statics.quality",
    "wrench_space": "graspkit.statics.wrench_space",
    "rolling": "graspkit.kinematics.rolling",
    "hand": "graspkit.kinematics.hand",
    "handgrasp": "graspkit.kinematics.handgrasp",
    "scene": "graspkit.scene",
    "synthesis": "graspkit.synthesis",
    "dataset": "graspkit.dataset",
    "learn": "graspkit.learn",
    "viz": "graspkit.viz",
    "io": "graspkit.io",
    "cli": "graspkit.cli",
}
"""Public modules by their short name (``gk.quality``, ``from graspkit import hand``)."""

__all__ = sorted([*_NAMES, *_MODULES, "__version__"])


def __getattr__(name: str) -> Any:
    if name in _NAMES:
        value = getattr(importlib.import_module(_NAMES[name]), name)
    elif name in _MODULES:
        value = importlib.import_module(_MODULES[name])
    else:
        raise AttributeError(f"module 'graspkit' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
