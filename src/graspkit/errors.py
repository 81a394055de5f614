"""Exceptions raised by graspkit.

Every error caused by the caller's input is an :class:`InputError`, which is a ``ValueError``
so that ``except ValueError`` keeps working; its message names the offending argument.
"""


class GraspkitError(Exception):
    """Base class of every exception graspkit raises on purpose."""


class InputError(GraspkitError, ValueError):
    """An argument, a spec field or a file content is invalid; the message names it."""


class SpecError(InputError):
    """A spec file is unreadable or invalid; the message names the file and the field."""
