"""Reading the hand grasp report that ``graspkit validate`` replays.

``graspkit grasp HAND OBJECT --json`` prints it
(:func:`graspkit.io.grasp_report.hand_grasp_report`; with ``--search``, the ranked grasps of
:func:`~graspkit.io.grasp_report.hand_search_rows` as its ``search`` list). What a replay needs
of it::

    hand: three_finger                 # the hand and the object, as given to `graspkit grasp`
    object: sphere:0.03
    contact_model: {model: hard, mu: 0.5, gamma: 0.005}   # or one mapping per contact
    palm_pose: [[...], [...], [...], [...]]               # 4 x 4, the palm in the object frame
    theta: [...]                       # the independent joint values
    search:                            # optional: each grasp with its own palm_pose and theta
      - {rank: 1, palm_pose: ..., theta: ...}

Errors name the file and the field (``FILE: search[2]: palm_pose: ...``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from graspkit import defaults
from graspkit.errors import InputError
from graspkit.statics.contact import ContactModel, contact_model


@dataclass(frozen=True)
class ReportedGrasp:
    """One hand grasp of a report.

    Attributes
    ----------
    source : str
        Where it is, for messages: ``FILE`` or ``FILE: search[i]``.
    label : str
        Its name in the results: ``grasp``, or ``rank r`` for a grasp of the ``search`` list.
    palm_pose : ndarray, shape (4, 4)
        The palm in the object frame (checked as a pose where the grasp is built).
    theta : ndarray, shape (n,)
        The independent joint values.

    """

    source: str
    label: str
    palm_pose: NDArray[np.float64]
    theta: NDArray[np.float64]


@dataclass(frozen=True)
class HandReport:
    """What a hand grasp report records.

    Attributes
    ----------
    hand, object : str or None
        The hand and the object as ``graspkit grasp`` was given them (None: not recorded).
    models : ContactModel or list of ContactModel
        The contact model, or one per contact (a hard finger of the default μ if none is
        recorded).
    grasps : tuple of ReportedGrasp
        The report's grasp, or every grasp of its ``search`` list.

    """

    hand: str | None
    object: str | None
    models: ContactModel | list[ContactModel]
    grasps: tuple[ReportedGrasp, ...]


def is_hand_report(data: dict) -> bool:
    """Whether a file's mapping is what ``graspkit grasp --json`` prints.

    Parameters
    ----------
    data : dict
        The file's top-level mapping (:func:`graspkit.io.spec.read_mapping`).

    Returns
    -------
    bool
        True when it has ``theta`` and ``palm_pose``.

    """
    return "theta" in data and "palm_pose" in data


def read_hand_report(file: Path, data: dict) -> HandReport:
    """The hand, object, contact models and grasps of a hand grasp report.

    Parameters
    ----------
    file : Path
        The report, for messages.
    data : dict
        Its top-level mapping (:func:`graspkit.io.spec.read_mapping`).

    Returns
    -------
    HandReport

    Raises
    ------
    InputError
        Naming the file and the field: a contact model that is not a mapping of model, mu,
        gamma (or one :func:`~graspkit.statics.contact.contact_model` refuses), a ``search``
        that is not a non-empty list of mappings, or a ``palm_pose`` or ``theta`` that is not
        finite numbers of its shape.

    """
    hand, obj = data.get("hand"), data.get("object")
    models = _models(file, data)
    search = data.get("search")
    if search is not None and not (isinstance(search, list) and search):
        raise InputError(f"{file}: search: expected a list of grasps")
    rows = [(f"{file}", data, "grasp")] if search is None else []
    for i, row in enumerate(search or []):
        if not isinstance(row, dict):
            raise InputError(f"{file}: search[{i}]: expected a mapping")
        rows.append((f"{file}: search[{i}]", row, f"rank {row.get('rank', i + 1)}"))
    grasps = tuple(
        ReportedGrasp(
            source,
            label,
            _array(row.get("palm_pose"), (4, 4), f"{source}: palm_pose"),
            _array(row.get("theta"), (-1,), f"{source}: theta"),
        )
        for source, row, label in rows
    )
    return HandReport(
        hand if isinstance(hand, str) else None,
        obj if isinstance(obj, str) else None,
        models,
        grasps,
    )


def _models(file: Path, data: dict) -> ContactModel | list[ContactModel]:
    """The contact model(s) a report records (a hard finger of the default μ if none)."""
    recorded = data.get("contact_model")
    if recorded is None:
        return contact_model(defaults.CONTACT_MODEL, defaults.MU, defaults.GAMMA)
    rows = recorded if isinstance(recorded, list) else [recorded]
    models = []
    for i, row in enumerate(rows):
        where = f"{file}: contact_model" + (f"[{i}]" if isinstance(recorded, list) else "")
        if not isinstance(row, dict):
            raise InputError(f"{where}: expected a mapping of model, mu, gamma")
        models.append(contact_model(row.get("model"), row.get("mu"), row.get("gamma"), where))
    return models[0] if not isinstance(recorded, list) else models


def _array(value: Any, shape: tuple[int, ...], where: str) -> NDArray[np.float64]:
    """A finite float array of ``shape`` (``-1``: any length) from a report's field."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{where}: expected numbers") from exc
    fits = array.ndim == len(shape) and all(
        want in (-1, got) for want, got in zip(shape, array.shape, strict=True)
    )
    if not fits or not np.all(np.isfinite(array)):
        described = " x ".join("N" if n == -1 else str(n) for n in shape)
        raise InputError(f"{where}: expected finite numbers, {described}")
    return array
