"""graspkit: the mechanics of multifingered grasping.

Grasp statics (contact models, friction cones, the grasp map, force closure with certificates,
contact-force optimisation, internal forces, quality), contact kinematics (surfaces, rolling)
and hand kinematics (fingers, the hand Jacobian, Ω = (G, FC, J_h)). Formulas follow
``docs/conventions.md``.

Every public name is loaded on first use (PEP 562), so ``import graspkit`` imports no solver,
mesh or physics library. The subpackages show the layers: ``geometry`` → ``statics`` →
``kinematics`` → applications (``scene``, ``synthesis``, ``dataset``, ``viz``, ``cli``).
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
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


class _ShortPathFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Makes ``import graspkit.quality`` (and the other short paths) load the layered module.

    Only names under ``graspkit.<short name>`` of :data:`_MODULES` are answered; the module
    object is the layered one, so both paths give the same classes.
    """

    def find_spec(self, fullname, path=None, target=None):
        head, _, rest = fullname.removeprefix("graspkit.").partition(".")
        if not fullname.startswith("graspkit.") or head not in _MODULES:
            return None
        target_name = _MODULES[head] + ("." + rest if rest else "")
        if target_name == fullname:
            return None
        return importlib.util.spec_from_loader(fullname, self, origin=target_name)

    def create_module(self, spec):
        module = importlib.import_module(spec.origin)
        sys.modules[spec.name] = module
        return module

    def exec_module(self, module) -> None:
        """The layered module has run already."""


if not any(isinstance(finder, _ShortPathFinder) for finder in sys.meta_path):
    sys.meta_path.insert(0, _ShortPathFinder())  # before the path finder, or it loads twice
