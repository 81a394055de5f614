"""Hand models shipped with graspkit, as small MJCF files next to this module."""

from __future__ import annotations

from pathlib import Path

from graspkit.errors import InputError

_HERE = Path(__file__).resolve().parent


def names() -> list[str]:
    """Names of the shipped models.

    Returns
    -------
    list of str
        Sorted model names, for :func:`load`.

    """
    return sorted(p.stem for p in _HERE.glob("*.xml"))


def path(name: str) -> Path:
    """The file of a shipped model.

    Parameters
    ----------
    name : str
        One of :func:`names`.

    Returns
    -------
    Path
        The model's MJCF file.

    Raises
    ------
    InputError
        For an unknown name (the message lists the shipped ones).

    """
    file = _HERE / f"{name}.xml"
    if not file.is_file():
        raise InputError(f"model: unknown hand model {name!r}; shipped: {', '.join(names())}")
    return file


def load(name: str):
    """Load a shipped model by name.

    Parameters
    ----------
    name : str
        One of :func:`names`.

    Returns
    -------
    Hand
        The hand, through :func:`graspkit.kinematics.hand.load`.

    Raises
    ------
    InputError
        For an unknown name.

    """
    from graspkit.kinematics.hand.loader import load as load_file

    return load_file(path(name))
