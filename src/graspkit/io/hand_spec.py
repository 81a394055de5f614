"""Object specs for ``graspkit hand --object``: where the object is and where fingers touch it.

::

    pose: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.1], [0, 0, 0, 1]]   # object in the world
    contacts:                          # per finger: the contact frame in fingertip coordinates
      - [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
      - ...
    model: hard                        # frictionless | hard | soft | elliptic
    mu: 0.5
    gamma: 0.005
    external_wrench: [0, 0, -1, 0, 0, 0]
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from graspkit.io.spec import read_mapping, validate_spec
from graspkit.statics.contact import (
    ContactModel,
    EllipticSoftFinger,
    Frictionless,
    HardFinger,
    SoftFinger,
)

Matrix4 = list[list[float]]


class HandObjectSpec(BaseModel):
    """The object of a hand posture: its pose, the contact frames and the contact model."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    pose: Matrix4 = Field(default_factory=lambda: np.eye(4).tolist())
    contacts: list[Matrix4] = Field(min_length=1)
    model: Literal["frictionless", "hard", "soft", "elliptic"] = "hard"
    mu: float = Field(default=0.5, ge=0.0)
    gamma: float = Field(default=0.005, ge=0.0)
    external_wrench: list[float] | None = Field(default=None, min_length=6, max_length=6)

    def contact_model(self) -> ContactModel:
        """The contact model of every contact."""
        if self.model == "frictionless":
            return Frictionless()
        if self.model == "hard":
            return HardFinger(self.mu)
        kind = SoftFinger if self.model == "soft" else EllipticSoftFinger
        return kind(self.mu, self.gamma)


def load_hand_object(path: str) -> HandObjectSpec:
    """Read and validate an object spec; errors are one line naming the field."""
    file, data = read_mapping(path)
    return validate_spec(HandObjectSpec, data, str(file))
