"""Rolling-motion spec files (YAML or JSON) for ``graspkit roll``, validated with pydantic.

::

    name: ball rolled around a square
    finger: {type: sphere, radius: 0.03}       # sphere | plane | cylinder | torus | ellipsoid
    object: {type: plane}
    contact: {alpha_f: [0, 0], alpha_o: [0, 0], psi: 0}
    inputs:                                    # piecewise-constant twists of the finger
      - {duration: 0.5, v: [0, 0, 0], omega: [1, 0, 0]}   # relative to the object, in its
      - {duration: 0.5, omega: [0, 1, 0]}                 # contact frame; v defaults to 0
    samples: 101                               # evenly spaced output times, one row each

Numbers obey the limits of :mod:`graspkit.io.spec`; the whole motion may turn the finger by at
most :data:`MAX_MOTION` (``Σ duration · (‖ω‖ + ‖v‖ / L)``, L the smallest length of the two
surfaces), which keeps the integration to a few seconds.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, Field, PrivateAttr, model_validator

from graspkit.errors import InputError, SpecError
from graspkit.geometry.surfaces import Cylinder, Ellipsoid, Plane, Sphere, Surface, Torus
from graspkit.io.limits import MAX_MOTION, MAX_SAMPLES
from graspkit.io.spec import STRICT, Number, Scale, read_mapping, validate_spec
from graspkit.kinematics.rolling import ContactState
from graspkit.tolerances import RIGID_TOL

Positive = Scale


class SphereSpec(BaseModel):
    """A sphere of the given radius."""

    model_config = STRICT
    type: Literal["sphere"]
    radius: Positive


class PlaneSpec(BaseModel):
    """The plane z = 0."""

    model_config = STRICT
    type: Literal["plane"]


class CylinderSpec(BaseModel):
    """A cylinder of the given radius about z."""

    model_config = STRICT
    type: Literal["cylinder"]
    radius: Positive


class TorusSpec(BaseModel):
    """A ring torus with radii R > r."""

    model_config = STRICT
    type: Literal["torus"]
    R: Positive
    r: Positive


class EllipsoidSpec(BaseModel):
    """An ellipsoid with semi-axes a, b, c."""

    model_config = STRICT
    type: Literal["ellipsoid"]
    a: Positive
    b: Positive
    c: Positive


SurfaceSpec = Annotated[
    SphereSpec | PlaneSpec | CylinderSpec | TorusSpec | EllipsoidSpec, Field(discriminator="type")
]


class ContactSpec(BaseModel):
    """The initial contact: chart coordinates on each surface and the contact angle."""

    model_config = STRICT
    alpha_f: list[Number] = Field(min_length=2, max_length=2)
    alpha_o: list[Number] = Field(min_length=2, max_length=2)
    psi: Number = 0.0


class SegmentSpec(BaseModel):
    """A constant twist held for ``duration`` seconds."""

    model_config = STRICT
    duration: Positive
    v: list[Number] = Field(default_factory=lambda: [0.0, 0.0, 0.0], min_length=3, max_length=3)
    omega: list[Number] = Field(min_length=3, max_length=3)

    @model_validator(mode="after")
    def _rigid(self) -> SegmentSpec:
        if abs(self.v[2]) > RIGID_TOL:
            raise ValueError(
                f"v: v_z must be 0 (rigid bodies in contact neither separate nor "
                f"interpenetrate), got {self.v[2]:g}"
            )
        return self


class RollSpec(BaseModel):
    """A whole rolling-motion spec."""

    model_config = STRICT
    name: str | None = None
    description: str | None = None
    finger: SurfaceSpec
    object: SurfaceSpec
    contact: ContactSpec
    inputs: list[SegmentSpec] = Field(min_length=1)
    samples: int = Field(default=101, strict=True, ge=2, le=MAX_SAMPLES)

    _source: str = PrivateAttr(default="roll spec")

    @model_validator(mode="after")
    def _bounded_motion(self) -> RollSpec:
        lengths = [_length(self.finger), _length(self.object)]
        scale = min([length for length in lengths if length is not None], default=1.0)
        motion = sum(
            s.duration * (float(np.linalg.norm(s.omega)) + float(np.linalg.norm(s.v)) / scale)
            for s in self.inputs
        )
        if motion > MAX_MOTION:
            raise ValueError(
                f"inputs: the motion turns the finger by {motion:.3g} rad in all "
                f"(duration x (|omega| + |v| / {scale:g} m)); at most {MAX_MOTION:g}"
            )
        return self

    @property
    def source(self) -> str:
        """The file the spec came from."""
        return self._source


def _length(spec: BaseModel) -> float | None:
    """The smallest length of a surface spec (None for the plane)."""
    sizes = [value for key, value in spec.model_dump().items() if key != "type"]
    return min(sizes) if sizes else None


def build_surface(spec: BaseModel, field: str = "surface", source: str = "roll spec") -> Surface:
    """The :class:`Surface` a surface spec describes.

    Parameters
    ----------
    spec : BaseModel
        A surface spec (``finger`` or ``object`` of a :class:`RollSpec`).
    field, source : str
        How errors name the field and the file.

    Returns
    -------
    Surface
        The surface.

    Raises
    ------
    SpecError
        If the surface refuses its dimensions (a torus with ``R <= r``).

    """
    try:
        if isinstance(spec, SphereSpec):
            return Sphere(spec.radius)
        if isinstance(spec, PlaneSpec):
            return Plane()
        if isinstance(spec, CylinderSpec):
            return Cylinder(spec.radius)
        if isinstance(spec, TorusSpec):
            return Torus(spec.R, spec.r)
        return Ellipsoid(spec.a, spec.b, spec.c)
    except InputError as exc:
        raise SpecError(f"{source}: {field}: {exc}") from exc


def initial_state(spec: RollSpec) -> ContactState:
    """The initial :class:`ContactState`.

    Parameters
    ----------
    spec : RollSpec
        A validated roll spec.

    Returns
    -------
    ContactState
        ``(alpha_f, alpha_o, psi)`` of ``contact``.

    """
    return ContactState(spec.contact.alpha_f, spec.contact.alpha_o, spec.contact.psi)


def build_motion(
    spec: RollSpec,
) -> tuple[Surface, Surface, ContactState, list[tuple[float, list[float], list[float]]]]:
    """The surfaces, the initial contact and the segments of a roll spec, all checked.

    Parameters
    ----------
    spec : RollSpec
        A validated roll spec.

    Returns
    -------
    finger, obj : Surface
        The two surfaces.
    st0 : ContactState
        The initial contact, inside both charts.
    segments : list of (duration, v, omega)
        For :func:`graspkit.kinematics.rolling.integrate_piecewise`.

    Raises
    ------
    SpecError
        Naming the file and the field: a surface's dimensions, or an initial contact outside
        its chart or at a chart singularity.

    """
    finger = build_surface(spec.finger, "finger", spec.source)
    obj = build_surface(spec.object, "object", spec.source)
    st0 = initial_state(spec)
    for surface, value, name in (
        (finger, st0.alpha_f, "contact.alpha_f"),
        (obj, st0.alpha_o, "contact.alpha_o"),
    ):
        try:
            surface.check_chart(value, name)
        except InputError as exc:
            raise SpecError(f"{spec.source}: {exc}") from exc
    segments = [(s.duration, s.v, s.omega) for s in spec.inputs]
    return finger, obj, st0, segments


def load_roll_spec(path: str) -> RollSpec:
    """Read and validate a rolling-motion spec.

    Parameters
    ----------
    path : str
        A YAML or JSON file (module docstring).

    Returns
    -------
    RollSpec
        The validated spec.

    Raises
    ------
    SpecError
        One line naming the file and the first invalid field.

    """
    file, data = read_mapping(path)
    return validate_spec(RollSpec, data, str(file))
