"""Helpers shared by the commands: pictures and number lists from the command line."""

from __future__ import annotations

from graspkit.errors import InputError


def plot(path: str, kind: str, *args, **kwargs) -> None:
    """Draw figure ``kind`` of :mod:`graspkit.viz` and save it to ``path``."""
    from graspkit import viz

    viz.save(getattr(viz, kind)(*args, **kwargs), path)


def numbers(text: str, name: str) -> list[float]:
    """Comma-separated numbers of option ``name``; a one-line error otherwise."""
    try:
        return [float(part) for part in text.split(",") if part.strip()]
    except ValueError as exc:
        raise InputError(f"{name}: expected comma-separated numbers, got {text!r}") from exc
