"""Grasp spec files (YAML or JSON), validated with pydantic.

A spec describes contacts on an object and, optionally, a wrench to apply::

    name: three fingers on a sphere        # optional
    model: hard                            # default model: frictionless | hard | soft | elliptic
    mu: 0.5                                # default friction coefficient
    gamma: 0.005                           # default torsional friction (m), soft models
    center: [0, 0, 0]                      # torque reference point (default: origin)
    contacts:
      - position: [1, 0, 0]
        normal: [-1, 0, 0]                 # inward normal, or `frame`: 3x3 columns [x y z]
        model: soft                        # per-contact overrides of model, mu, gamma
    external_wrench: [0, 0, -9.81, 0, 0, 0]   # to resist (forces solve G x = -external_wrench)
    # or wrench: [...]                     # the wrench the contacts apply (G x = wrench)
    objective: min_max_normal              # none, min_normal_sum, min_max_normal,
                                           # max_margin or min_norm
    cone: exact                            # exact | linear
    edges: 8
    max_normal: 1.0                        # bound on normal forces for max_margin

Planar specs use 2-D positions, normals or 2x2 frames, and 3-component wrenches (f_x, f_y, τ_z).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from graspkit.errors import InputError, SpecError
from graspkit.statics.contact import (
    ContactModel,
    EllipticSoftFinger,
    Frictionless,
    HardFinger,
    SoftFinger,
)
from graspkit.statics.grasp import Grasp

ModelName = Literal["frictionless", "hard", "soft", "elliptic"]
Objective = Literal["none", "min_normal_sum", "min_max_normal", "max_margin", "min_norm"]

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False)


class ContactSpec(BaseModel):
    """One contact: a position, an inward normal or a full frame, and an optional model."""

    model_config = _STRICT

    position: list[float] = Field(min_length=2, max_length=3)
    normal: list[float] | None = Field(default=None, min_length=2, max_length=3)
    frame: list[list[float]] | None = Field(default=None, min_length=2, max_length=3)
    model: ModelName | None = None
    mu: float | None = Field(default=None, ge=0.0)
    gamma: float | None = Field(default=None, ge=0.0)

    @model_validator(mode="after")
    def _one_orientation(self) -> ContactSpec:
        if (self.normal is None) == (self.frame is None):
            raise ValueError("give exactly one of `normal` and `frame`")
        dim = len(self.position)
        if self.normal is not None and len(self.normal) != dim:
            raise ValueError(f"normal must have {dim} components like position")
        if self.frame is not None and (
            len(self.frame) != dim or any(len(row) != dim for row in self.frame)
        ):
            raise ValueError(f"frame must be a {dim}x{dim} matrix like position's dimension")
        return self


class GraspSpec(BaseModel):
    """A whole spec file: contacts, defaults for their models, and the wrench question."""

    model_config = _STRICT

    name: str | None = None
    description: str | None = None
    model: ModelName = "hard"
    mu: float | None = Field(default=None, ge=0.0)
    gamma: float | None = Field(default=None, ge=0.0)
    center: list[float] | None = Field(default=None, min_length=2, max_length=3)
    contacts: list[ContactSpec] = Field(min_length=1)
    wrench: list[float] | None = Field(default=None, min_length=3, max_length=6)
    external_wrench: list[float] | None = Field(default=None, min_length=3, max_length=6)
    objective: Objective = "min_max_normal"
    cone: Literal["exact", "linear"] = "exact"
    edges: int = Field(default=8, ge=3)
    max_normal: float = Field(default=1.0, gt=0.0)
    torque_scale: float | None = Field(default=None, gt=0.0)
    task_wrenches: list[list[float]] | None = Field(default=None, min_length=1)

    @model_validator(mode="after")
    def _consistent(self) -> GraspSpec:
        dims = {len(c.position) for c in self.contacts}
        if len(dims) > 1:
            raise ValueError("contacts mix 2-D and 3-D positions")
        dim = dims.pop()
        if self.center is not None and len(self.center) != dim:
            raise ValueError(f"center must have {dim} components like the contact positions")
        if self.wrench is not None and self.external_wrench is not None:
            raise ValueError("give at most one of `wrench` and `external_wrench`")
        given = self.wrench if self.wrench is not None else self.external_wrench
        p = 3 if dim == 2 else 6
        if given is not None and len(given) != p:
            raise ValueError(f"a wrench has {p} components (force, torque) for {dim}-D contacts")
        if self.task_wrenches is not None and any(len(t) != p for t in self.task_wrenches):
            raise ValueError(f"task_wrenches must each have {p} components for {dim}-D contacts")
        return self

    @property
    def external(self) -> np.ndarray | None:
        """The external wrench to resist: ``external_wrench``, or ``−wrench``."""
        target = self.target_wrench
        return None if target is None else -target

    @property
    def target_wrench(self) -> np.ndarray | None:
        """The wrench the contacts must apply: ``wrench``, or ``−external_wrench``."""
        if self.wrench is not None:
            return np.array(self.wrench, dtype=float)
        if self.external_wrench is not None:
            return -np.array(self.external_wrench, dtype=float)
        return None


def _model(spec: GraspSpec, contact: ContactSpec, index: int) -> ContactModel:
    """The contact model of ``contacts[index]``, filling in the spec-level defaults."""
    name = contact.model or spec.model
    mu = contact.mu if contact.mu is not None else spec.mu
    gamma = contact.gamma if contact.gamma is not None else spec.gamma
    where = f"contacts[{index}]"
    if name == "frictionless":
        return Frictionless()
    if mu is None:
        raise SpecError(f"{where}.mu: a {name} contact needs a friction coefficient `mu`")
    if name == "hard":
        return HardFinger(mu)
    if gamma is None:
        raise SpecError(f"{where}.gamma: a {name} contact needs a torsional coefficient `gamma`")
    return SoftFinger(mu, gamma) if name == "soft" else EllipticSoftFinger(mu, gamma)


def build_grasp(spec: GraspSpec) -> Grasp:
    """The :class:`Grasp` a validated spec describes.

    Raises
    ------
    SpecError
        Naming the contact field whose values the grasp rejects (zero normal, a frame that is
        not a rotation, a soft model in a planar spec).

    """
    models = [_model(spec, contact, i) for i, contact in enumerate(spec.contacts)]
    planar = len(spec.contacts[0].position) == 2
    for i, model in enumerate(models):
        try:
            model.columns(planar)
        except InputError as exc:
            raise SpecError(f"contacts[{i}].model: {exc}") from exc
    frames = []
    for i, contact in enumerate(spec.contacts):
        try:
            if contact.frame is not None:
                frames.append(Grasp([contact.position], [contact.frame], models[i]).rotations[0])
            else:
                single = Grasp.from_normals([contact.position], [contact.normal], models[i])
                frames.append(single.rotations[0])
        except InputError as exc:
            field = "frame" if contact.frame is not None else "normal"
            raise SpecError(f"contacts[{i}].{field}: {exc}") from exc
    positions = [c.position for c in spec.contacts]
    return Grasp(positions, np.array(frames), models, spec.center)


def _location(error: dict) -> str:
    """``contacts[1].mu`` from a pydantic error location."""
    text = ""
    for part in error["loc"]:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text or "spec"


def validate_spec(model: type[BaseModel], data: object, source: str):
    """Validate ``data`` as ``model``; a failure becomes a one-line :class:`SpecError`."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        message = first["msg"].removeprefix("Value error, ")
        more = len(exc.errors()) - 1
        extra = f" (and {more} more problem{'s' if more > 1 else ''})" if more else ""
        raise SpecError(f"{source}: {_location(first)}: {message}{extra}") from exc


def parse_spec(data: object, source: str = "spec") -> GraspSpec:
    """Validate already-parsed data (a mapping) as a :class:`GraspSpec`.

    Raises
    ------
    SpecError
        One line: the source, the first invalid field and what is wrong with it.

    """
    return validate_spec(GraspSpec, data, source)


class GraspSetSpec(BaseModel):
    """A file of many grasps: ``grasps:`` followed by a list of grasp specs."""

    model_config = _STRICT

    grasps: list[GraspSpec] = Field(min_length=1)


def read_mapping(path: str | Path) -> tuple[Path, dict]:
    """Read and parse a YAML or JSON file into a mapping."""
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except OSError as exc:
        raise SpecError(f"{file}: cannot read spec file ({exc.strerror or exc})") from exc
    try:
        data = json.loads(text) if file.suffix.lower() == ".json" else yaml.safe_load(text)
    except (json.JSONDecodeError, yaml.YAMLError) as exc:
        detail = str(exc).splitlines()[0]
        kind = "JSON" if file.suffix.lower() == ".json" else "YAML"
        raise SpecError(f"{file}: not valid {kind}: {detail}") from exc
    if not isinstance(data, dict):
        raise SpecError(f"{file}: a spec must be a mapping with a `contacts` or `grasps` list")
    return file, data


def load_specs(path: str | Path) -> list[GraspSpec]:
    """Read a spec file of one grasp, or of many (``grasps: [...]``).

    Raises
    ------
    SpecError
        As :func:`load_spec`, naming the grasp's index in a many-grasp file.

    """
    file, data = read_mapping(path)
    if "grasps" not in data:
        return [parse_spec(data, str(file))]
    return validate_spec(GraspSetSpec, data, str(file)).grasps


def load_spec(path: str | Path) -> GraspSpec:
    """Read and validate a YAML (``.yaml``, ``.yml``) or JSON (``.json``) spec of one grasp.

    Raises
    ------
    SpecError
        If the file is missing, unreadable, not YAML/JSON, holds many grasps, or is invalid.

    """
    file, data = read_mapping(path)
    if "grasps" in data:
        raise SpecError(f"{file}: holds many grasps; analyze takes one (use `graspkit rank`)")
    return parse_spec(data, str(file))
