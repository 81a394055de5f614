"""Rolling-motion spec files (YAML or JSON) for ``graspkit roll``, validated with pydantic.

::

    name: ball rolled around a square
    finger: {type: sphere, radius: 0.03}       # sphere | plane | cylinder | torus | ellipsoid
    object: {type: plane}
    contact: {alpha_f: [0, 0], alpha_o: [0, 0], psi: 0}
    inputs:                                    # piecewise-constant twists of the finger
      - {duration: 0.5, v: [0, 0, 0], omega: [1, 0, 0]}   # relative to the object, in its
      - {duration: 0.5, omega: [0, 1, 0]}                 # contact frame; v defaults to 0
    samples: 101                               # evenly spaced output times
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from graspkit.geometry.surfaces import Cylinder, Ellipsoid, Plane, Sphere, Surface, Torus
from graspkit.io.spec import read_mapping, validate_spec
from graspkit.kinematics.rolling import ContactState

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False)
Positive = Annotated[float, Field(gt=0.0)]


class SphereSpec(BaseModel):
    """A sphere of the given radius."""

    model_config = _STRICT
    type: Literal["sphere"]
    radius: Positive


class PlaneSpec(BaseModel):
    """The plane z = 0."""

    model_config = _STRICT
    type: Literal["plane"]


class CylinderSpec(BaseModel):
    """A cylinder of the given radius about z."""

    model_config = _STRICT
    type: Literal["cylinder"]
    radius: Positive


class TorusSpec(BaseModel):
    """A ring torus with radii R > r."""

    model_config = _STRICT
    type: Literal["torus"]
    R: Positive
    r: Positive


class EllipsoidSpec(BaseModel):
    """An ellipsoid with semi-axes a, b, c."""

    model_config = _STRICT
    type: Literal["ellipsoid"]
    a: Positive
    b: Positive
    c: Positive


SurfaceSpec = Annotated[
    SphereSpec | PlaneSpec | CylinderSpec | TorusSpec | EllipsoidSpec, Field(discriminator="type")
]


class ContactSpec(BaseModel):
    """The initial contact: chart coordinates on each surface and the contact angle."""

    model_config = _STRICT
    alpha_f: list[float] = Field(min_length=2, max_length=2)
    alpha_o: list[float] = Field(min_length=2, max_length=2)
    psi: float = 0.0


class SegmentSpec(BaseModel):
    """A constant twist held for ``duration`` seconds."""

    model_config = _STRICT
    duration: Positive
    v: list[float] = Field(default_factory=lambda: [0.0, 0.0, 0.0], min_length=3, max_length=3)
    omega: list[float] = Field(min_length=3, max_length=3)


class RollSpec(BaseModel):
    """A whole rolling-motion spec."""

    model_config = _STRICT
    name: str | None = None
    description: str | None = None
    finger: SurfaceSpec
    object: SurfaceSpec
    contact: ContactSpec
    inputs: list[SegmentSpec] = Field(min_length=1)
    samples: int = Field(default=101, ge=2)


def build_surface(spec: BaseModel) -> Surface:
    """The :class:`Surface` a surface spec describes."""
    if isinstance(spec, SphereSpec):
        return Sphere(spec.radius)
    if isinstance(spec, PlaneSpec):
        return Plane()
    if isinstance(spec, CylinderSpec):
        return Cylinder(spec.radius)
    if isinstance(spec, TorusSpec):
        return Torus(spec.R, spec.r)
    return Ellipsoid(spec.a, spec.b, spec.c)


def initial_state(spec: RollSpec) -> ContactState:
    """The initial :class:`ContactState`."""
    return ContactState(spec.contact.alpha_f, spec.contact.alpha_o, spec.contact.psi)


def load_roll_spec(path: str) -> RollSpec:
    """Read and validate a rolling-motion spec.

    Raises
    ------
    SpecError
        One line naming the file and the first invalid field.

    """
    file, data = read_mapping(path)
    return validate_spec(RollSpec, data, str(file))
