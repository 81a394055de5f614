"""Exceptions raised by graspkit.

Three kinds, so that a caller (and the CLI) can tell whose fault a failure is:

- :class:`InputError` (a ``ValueError``): the caller's input is invalid; the message names the
  argument, or the file and the field.
- :class:`SolverError` (a ``RuntimeError``): a numerical backend (conic solver, integrator)
  failed in a way graspkit cannot turn into an honest INCONCLUSIVE answer.
- :class:`MissingExtraError` (an ``ImportError``): an optional feature needs an extra that is not
  installed; the message names the extra (``pip install "graspkit[viz]"``).
"""


class GraspkitError(Exception):
    """Base class of every exception graspkit raises on purpose."""


class InputError(GraspkitError, ValueError):
    """An argument, a spec field or a file content is invalid; the message names it."""


class SpecError(InputError):
    """A spec file is unreadable or invalid; the message names the file and the field."""


class LinkageError(InputError):
    """A closed linkage cannot close at the joint values given (its loop's ends out of reach)."""


class SolverError(GraspkitError, RuntimeError):
    """A solver or integrator failed; the message names it and what it reported."""


class MissingExtraError(GraspkitError, ImportError):
    """An optional dependency is missing; the message names the extra that provides it."""

    def __init__(self, extra: str, package: str, feature: str) -> None:
        super().__init__(
            f"{feature} needs {package}: install the '{extra}' extra "
            f'(pip install "graspkit[{extra}]")'
        )
        self.extra = extra
        self.package = package


class MeshRepairWarning(UserWarning):
    """A mesh was changed when it was loaded (``MeshObject.repairs`` says how)."""


class LearnedDomainWarning(UserWarning):
    """Grasps given to a learned model lie outside what it was trained on (an extrapolation)."""
