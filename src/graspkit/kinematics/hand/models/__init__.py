"""Hand models shipped with graspkit, as small MJCF files next to this module."""

from __future__ import annotations

from pathlib import Path

from graspkit.errors import InputError

_HERE = Path(__file__).resolve().parent


def names() -> list[str]:
    """Names of the shipped models."""
    return sorted(p.stem for p in _HERE.glob("*.xml"))


def path(name: str) -> Path:
    """The file of a shipped model."""
    file = _HERE / f"{name}.xml"
    if not file.is_file():
        raise InputError(f"model: unknown hand model {name!r}; shipped: {', '.join(names())}")
    return file


def load(name: str):
    """Load a shipped model by name (see :func:`names`)."""
    from graspkit.kinematics.hand.loader import load as load_file

    return load_file(path(name))
