"""Object specs for ``graspkit hand --object``: where the object is and where fingers touch it.

::

    pose: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.1], [0, 0, 0, 1]]   # object in the world
    contacts:                          # per finger: the contact frame in fingertip coordinates
      - [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
      - ...
    model: hard                        # frictionless | hard | soft | elliptic
    mu: 0.5                            # default graspkit.defaults.MU
    gamma: 0.005                       # default graspkit.defaults.GAMMA (m)
    external_wrench: [0, 0, -1, 0, 0, 0]

Every 4×4 matrix goes through :func:`graspkit.validation.check_transform` (a rotation block and
the last row ``(0, 0, 0, 1)``); numbers obey the limits of :mod:`graspkit.io.spec`.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, Field, PrivateAttr

from graspkit import defaults
from graspkit.errors import InputError, SpecError
from graspkit.io.spec import STRICT, Coefficient, ModelName, Number, read_mapping, validate_spec
from graspkit.statics.contact import ContactModel, contact_model
from graspkit.validation import check_transform

Row4 = list[Number]
Matrix4 = list[Row4]


def _identity() -> list[list[float]]:
    return np.eye(4).tolist()


class HandObjectSpec(BaseModel):
    """The object of a hand posture: its pose, the contact frames and the contact model."""

    model_config = STRICT
    pose: Matrix4 = Field(default_factory=_identity)
    contacts: list[Matrix4] = Field(min_length=1)
    model: ModelName = defaults.CONTACT_MODEL
    mu: Coefficient = defaults.MU
    gamma: Coefficient = defaults.GAMMA
    external_wrench: list[Number] | None = Field(default=None, min_length=6, max_length=6)

    _source: str = PrivateAttr(default="object spec")

    @property
    def source(self) -> str:
        """The file the spec came from."""
        return self._source

    def contact_model(self) -> ContactModel:
        """The contact model of every contact, from the one registry.

        Returns
        -------
        ContactModel
            :func:`graspkit.statics.contact.contact_model` of ``model``, ``mu`` and ``gamma``.

        Raises
        ------
        SpecError
            Naming the file and the field if the registry refuses the coefficients.

        """
        try:
            return contact_model(self.model, self.mu, self.gamma, where="model")
        except InputError as exc:
            raise SpecError(f"{self.source}: {exc}") from exc

    def check_fingers(self, count: int) -> None:
        """Check that the spec gives one contact frame per finger.

        Parameters
        ----------
        count : int
            The hand's number of fingers.

        Raises
        ------
        SpecError
            Naming the file and ``contacts`` when the counts differ.

        """
        if len(self.contacts) != count:
            raise SpecError(
                f"{self.source}: contacts: the hand has {count} fingers, the spec gives "
                f"{len(self.contacts)} contact frames"
            )


def load_hand_object(path: str) -> HandObjectSpec:
    """Read and validate an object spec.

    Parameters
    ----------
    path : str
        A YAML or JSON file (module docstring).

    Returns
    -------
    HandObjectSpec
        The validated spec; ``pose`` and ``contacts`` are proper rigid transforms.

    Raises
    ------
    SpecError
        One line naming the file and the first invalid field.

    """
    file, data = read_mapping(path)
    spec = validate_spec(HandObjectSpec, data, str(file))
    spec._source = str(file)
    for name, value in [("pose", spec.pose)] + [
        (f"contacts[{i}]", c) for i, c in enumerate(spec.contacts)
    ]:
        array = np.asarray(value, dtype=float) if _square(value) else None
        if array is None or array.shape != (4, 4):
            raise SpecError(f"{file}: {name}: must be a 4x4 matrix (four rows of four numbers)")
        try:
            check_transform(array, name)
        except InputError as exc:
            raise SpecError(f"{file}: {exc}") from exc
    return spec


def _square(value: list[list[float]]) -> bool:
    """Whether nested lists form a rectangular matrix."""
    return len({len(row) for row in value}) == 1
