"""Grasp spec files (YAML or JSON), validated with pydantic.

A spec describes contacts on an object and, optionally, a wrench to apply::

    name: three fingers on a sphere        # optional
    model: hard                            # frictionless | hard (default) | soft | elliptic
    mu: 0.5                                # friction coefficient (required unless frictionless)
    gamma: 0.005                           # torsional friction (m), required by soft models
    center: [0, 0, 0]                      # torque reference point (default: origin)
    contacts:
      - position: [1, 0, 0]
        normal: [-1, 0, 0]                 # inward normal, or `frame`: its axes as rows
                                           # [[x...], [y...], [z...]], z the normal
        model: soft                        # per-contact overrides of model, mu, gamma
    external_wrench: [0, 0, -9.81, 0, 0, 0]   # to resist (forces solve G x = -external_wrench)
    # or wrench: [...]                     # the wrench the contacts apply (G x = wrench)
    objective: min_max_normal              # none, min_normal_sum, min_max_normal,
                                           # max_margin or min_norm
    cone: exact                            # exact | linear
    edges: 8                               # 3 to MAX_EDGES (default graspkit.defaults.EDGES)
    max_normal: 1.0                        # bound on normal forces for max_margin
    torque_scale: 0.05                     # m; default: the farthest contact from the centre

Planar specs use 2-D positions, normals or 2x2 frames, and 3-component wrenches (f_x, f_y, τ_z).

Model names go through the one registry :func:`graspkit.statics.contact.contact_model`. Every
number must be finite and at most :data:`SPEC_LIMIT` in magnitude, and every positive scale at
least ``1 / SPEC_LIMIT``, so that no computation on a valid spec overflows to inf or NaN. Every
error is a :class:`~graspkit.errors.SpecError` of one line naming the file and the field.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    model_validator,
)

from graspkit import defaults
from graspkit.errors import InputError, SpecError
from graspkit.io.limits import MAX_CONTACTS, MAX_EDGES, SPEC_LIMIT
from graspkit.statics.contact import MIN_EDGES, MODEL_NAMES, ContactModel, contact_model
from graspkit.statics.grasp import Grasp

ModelName = Literal[MODEL_NAMES]  # type: ignore[valid-type]
Objective = Literal["none", "min_normal_sum", "min_max_normal", "max_margin", "min_norm"]

Number = Annotated[float, Field(strict=True, ge=-SPEC_LIMIT, le=SPEC_LIMIT)]
"""A finite number of magnitude at most :data:`SPEC_LIMIT`; strict: ``true`` is not 1."""

Coefficient = Annotated[float, Field(strict=True, ge=0.0, le=SPEC_LIMIT)]
"""A friction coefficient: ``0 ≤ c ≤ SPEC_LIMIT``."""

Scale = Annotated[float, Field(strict=True, ge=1.0 / SPEC_LIMIT, le=SPEC_LIMIT)]
"""A positive scale: ``1 / SPEC_LIMIT ≤ s ≤ SPEC_LIMIT``."""

Edges = Annotated[int, Field(strict=True, ge=MIN_EDGES, le=MAX_EDGES)]
"""Edges of a linearised cone."""

STRICT = ConfigDict(extra="forbid", allow_inf_nan=False)
"""Every spec model: unknown fields and non-finite numbers are errors."""


class ContactSpec(BaseModel):
    """One contact: a position, an inward normal or a full frame, and an optional model.

    ``frame`` lists the contact frame's axes as rows, ``[[x...], [y...], [z...]]`` with ``z``
    the inward normal (docs/conventions.md §3): the transpose of the rotation matrix.
    """

    model_config = STRICT

    position: list[Number] = Field(min_length=2, max_length=3)
    normal: list[Number] | None = Field(default=None, min_length=2, max_length=3)
    frame: list[list[Number]] | None = Field(default=None, min_length=2, max_length=3)
    model: ModelName | None = None
    mu: Coefficient | None = None
    gamma: Coefficient | None = None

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

    model_config = STRICT

    name: str | None = None
    description: str | None = None
    model: ModelName = defaults.CONTACT_MODEL
    mu: Coefficient | None = None
    gamma: Coefficient | None = None
    center: list[Number] | None = Field(default=None, min_length=2, max_length=3)
    contacts: list[ContactSpec] = Field(min_length=1, max_length=MAX_CONTACTS)
    wrench: list[Number] | None = Field(default=None, min_length=3, max_length=6)
    external_wrench: list[Number] | None = Field(default=None, min_length=3, max_length=6)
    objective: Objective = "min_max_normal"
    cone: Literal["exact", "linear"] = "exact"
    edges: Edges = defaults.EDGES
    max_normal: Scale = 1.0
    torque_scale: Scale | None = None
    task_wrenches: list[list[Number]] | None = Field(default=None, min_length=1)

    _source: str = PrivateAttr(default="spec")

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
            field = "wrench" if self.wrench is not None else "external_wrench"
            raise ValueError(
                f"{field}: a wrench has {p} components (force, torque) for {dim}-D contacts"
            )
        if self.task_wrenches is not None and any(len(t) != p for t in self.task_wrenches):
            raise ValueError(f"task_wrenches must each have {p} components for {dim}-D contacts")
        return self

    @property
    def source(self) -> str:
        """Where the spec came from (the file, and the grasp's index in a many-grasp file)."""
        return self._source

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
    try:
        return contact_model(name, mu, gamma, where=f"contacts[{index}]")
    except InputError as exc:
        raise SpecError(f"{spec.source}: {exc}") from exc


def build_grasp(spec: GraspSpec) -> Grasp:
    """The :class:`Grasp` a validated spec describes.

    Parameters
    ----------
    spec : GraspSpec
        A spec from :func:`load_spec`, :func:`load_specs` or :func:`parse_spec`.

    Returns
    -------
    Grasp
        The contacts with their frames and models, and the spec's torque centre.

    Raises
    ------
    SpecError
        Naming the file and the contact field whose values the grasp rejects (a missing
        coefficient, a zero normal, a frame that is not a rotation, a soft model in a planar
        spec).

    """
    models = [_model(spec, contact, i) for i, contact in enumerate(spec.contacts)]
    planar = len(spec.contacts[0].position) == 2
    for i, model in enumerate(models):
        try:
            model.columns(planar)
        except InputError as exc:
            raise SpecError(f"{spec.source}: contacts[{i}].model: {exc}") from exc
    frames = []
    for i, contact in enumerate(spec.contacts):
        try:
            if contact.frame is not None:
                # The spec lists the axes as rows; a rotation matrix holds them as columns.
                rotation = np.transpose(contact.frame)
                frames.append(Grasp([contact.position], [rotation], models[i]).rotations[0])
            else:
                single = Grasp.from_normals([contact.position], [contact.normal], models[i])
                frames.append(single.rotations[0])
        except InputError as exc:
            field = "frame" if contact.frame is not None else "normal"
            raise SpecError(f"{spec.source}: contacts[{i}].{field}: {exc}") from exc
    positions = [c.position for c in spec.contacts]
    return Grasp(positions, np.array(frames), models, spec.center)


_MESSAGES = {
    "model_type": "expected a mapping of fields",
    "model_attributes_type": "expected a mapping of fields",
    "dict_type": "expected a mapping of fields",
    "missing": "required field missing",
    "extra_forbidden": "unknown field",
    "invalid_key": "field names must be strings",
    "finite_number": "must be a finite number",
    "float_type": "expected a number",
    "float_parsing": "expected a number",
    "int_type": "expected an integer",
    "int_parsing": "expected an integer",
    "int_from_float": "expected an integer",
    "list_type": "expected a list",
    "string_type": "expected a string",
    "bool_type": "expected true or false",
}
"""Messages of pydantic's error types, worded for a spec file (no class names)."""


def _message(error: dict) -> str:
    """The error's message for a spec file: no pydantic or class names."""
    kind = error.get("type", "")
    ctx = error.get("ctx") or {}
    if kind in ("too_short", "too_long") and "field_type" in ctx:
        bound = ctx.get("min_length") if kind == "too_short" else ctx.get("max_length")
        relation = "at least" if kind == "too_short" else "at most"
        return f"must have {relation} {bound} entries, got {ctx.get('actual_length')}"
    if kind == "union_tag_invalid":
        expected = ctx.get("expected_tags", "")
        return f"`{ctx.get('discriminator', 'type')}` must be one of {expected}"
    if kind == "union_tag_not_found":
        return f"missing `{str(ctx.get('discriminator', 'type')).strip(chr(39))}`"
    bounds = {
        "greater_than_equal": ("ge", ">="),
        "greater_than": ("gt", ">"),
        "less_than_equal": ("le", "<="),
        "less_than": ("lt", "<"),
    }
    if kind in bounds:
        key, relation = bounds[kind]
        return f"must be {relation} {_shown(ctx.get(key))}, got {_shown(error.get('input'))}"
    if kind == "literal_error":
        return f"must be {ctx.get('expected')}, got {_shown(error.get('input'))}"
    if kind in _MESSAGES:
        if kind.endswith(("_type", "_parsing")) and "input" in error:
            return f"{_MESSAGES[kind]}, got {_shown(error['input'])}"
        return _MESSAGES[kind]
    message = str(error.get("msg", "invalid")).removeprefix("Value error, ")
    return message.replace("Input should be", "must be")


def _shown(value: object) -> str:
    """A short form of the offending input for a message."""
    if isinstance(value, float):
        return f"{value:g}"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _location(error: dict) -> str:
    """``contacts[1].mu`` from a pydantic error location (schema names left out)."""
    text = ""
    for part in error.get("loc", ()):
        if isinstance(part, int):
            text += f"[{part}]"
        elif isinstance(part, str) and part.isidentifier():
            text += f".{part}" if text else part
        elif isinstance(part, str) and _SCHEMA_STEP.fullmatch(part):
            continue  # a step of pydantic's schema (``function-after[...]``), not a field
        else:
            text += f"[{part!r}]"
    return text


_SCHEMA_STEP = re.compile(r"[A-Za-z_-]+\[.*\]")
"""Location parts that name a pydantic schema step rather than a field."""


def validate_spec(model: type[BaseModel], data: object, source: str) -> Any:
    """Validate ``data`` as ``model``; a failure becomes a one-line :class:`SpecError`.

    Parameters
    ----------
    model : type of pydantic BaseModel
        One of the spec models of :mod:`graspkit.io`.
    data : object
        Parsed YAML or JSON.
    source : str
        The file (and position in it) for messages and for errors found later
        (:attr:`GraspSpec.source`).

    Returns
    -------
    BaseModel
        The validated spec.

    Raises
    ------
    SpecError
        ``source: field: what is wrong`` for the first invalid field, with how many more.

    """
    try:
        spec = model.model_validate(data)
    except ValidationError as exc:
        errors = exc.errors()
        first = errors[0]
        more = len(errors) - 1
        extra = f" (and {more} more problem{'s' if more > 1 else ''})" if more else ""
        message = " ".join(_message(first).split())
        where = _location(first)
        raise SpecError(f"{source}: {where + ': ' if where else ''}{message}{extra}") from exc
    if hasattr(spec, "_source"):
        spec._source = source
    return spec


def parse_spec(data: object, source: str = "spec") -> GraspSpec:
    """Validate already-parsed data (a mapping) as a :class:`GraspSpec`.

    Parameters
    ----------
    data : object
        Parsed YAML or JSON.
    source : str
        How messages name where the data came from.

    Returns
    -------
    GraspSpec
        The validated spec.

    Raises
    ------
    SpecError
        One line: the source, the first invalid field and what is wrong with it.

    """
    return validate_spec(GraspSpec, data, source)


class GraspSetSpec(BaseModel):
    """A file of many grasps: ``grasps:`` followed by a list of grasp specs."""

    model_config = STRICT

    grasps: list[GraspSpec] = Field(min_length=1)


def read_mapping(path: str | Path) -> tuple[Path, dict]:
    """Read and parse a YAML or JSON file (``.json``: JSON, anything else: YAML) into a mapping.

    Parameters
    ----------
    path : str or Path
        The spec file.

    Returns
    -------
    (Path, dict)
        The file and its top-level mapping.

    Raises
    ------
    SpecError
        If the file cannot be read, is not UTF-8 text, is not valid YAML or JSON, or does not
        hold a mapping.

    """
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except OSError as exc:
        raise SpecError(f"{file}: cannot read spec file ({exc.strerror or exc})") from exc
    except UnicodeDecodeError as exc:
        raise SpecError(
            f"{file}: not a UTF-8 text file (byte 0x{exc.object[exc.start]:02x} at offset "
            f"{exc.start}); a spec is YAML or JSON text"
        ) from exc
    kind = "JSON" if file.suffix.lower() == ".json" else "YAML"
    try:
        if kind == "JSON":
            data = json.loads(text, object_pairs_hook=_unique_keys)
        else:
            data = yaml.load(text, Loader=_UniqueKeyLoader)  # a SafeLoader: no arbitrary objects
    except _DuplicateKeyError as exc:
        raise SpecError(f"{file}: {exc}") from exc
    except (ValueError, yaml.YAMLError) as exc:  # JSONDecodeError is a ValueError
        detail = " ".join((str(exc).strip().splitlines() or ["unparsable"])[0].split())
        raise SpecError(f"{file}: not valid {kind}: {detail}") from exc
    except RecursionError as exc:
        raise SpecError(f"{file}: not valid {kind}: nested too deeply") from exc
    if not isinstance(data, dict):
        raise SpecError(f"{file}: a spec must be a mapping of fields, got {_kind(data)}")
    return file, data


class _DuplicateKeyError(ValueError):
    """A mapping names one key twice (YAML and JSON would keep the last without a word)."""


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """``object_pairs_hook`` of :func:`json.loads`: a dict, refusing a repeated key."""
    data: dict[str, Any] = {}
    for key, value in pairs:
        if key in data:
            raise _DuplicateKeyError(f"duplicate key {key!r}: each field may be given once")
        data[key] = value
    return data


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing a mapping that repeats a key."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: set[object] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                line = key_node.start_mark.line + 1
                raise _DuplicateKeyError(
                    f"duplicate key {key!r} at line {line}: each field may be given once"
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _kind(data: object) -> str:
    """What a parsed document is, in words."""
    if data is None:
        return "an empty document"
    if isinstance(data, list):
        return "a list"
    if isinstance(data, str):
        return "a string"
    if isinstance(data, bool | int | float):
        return "a number"
    return "a single value"


def load_specs(path: str | Path) -> list[GraspSpec]:
    """Read a spec file of one grasp, or of many (``grasps: [...]``).

    Parameters
    ----------
    path : str or Path
        The spec file.

    Returns
    -------
    list of GraspSpec
        One spec per grasp; each knows its :attr:`~GraspSpec.source` (``file`` or
        ``file: grasps[i]``).

    Raises
    ------
    SpecError
        As :func:`load_spec`, naming the grasp's index in a many-grasp file.

    """
    file, data = read_mapping(path)
    if "grasps" not in data:
        return [parse_spec(data, str(file))]
    grasps = validate_spec(GraspSetSpec, data, str(file)).grasps
    for i, spec in enumerate(grasps):
        spec._source = f"{file}: grasps[{i}]"
    return grasps


def load_spec(path: str | Path) -> GraspSpec:
    """Read and validate a YAML (``.yaml``, ``.yml``) or JSON (``.json``) spec of one grasp.

    Parameters
    ----------
    path : str or Path
        The spec file.

    Returns
    -------
    GraspSpec
        The validated spec.

    Raises
    ------
    SpecError
        If the file is missing, unreadable, not YAML/JSON, holds many grasps, or is invalid.

    """
    file, data = read_mapping(path)
    if "grasps" in data:
        raise SpecError(f"{file}: holds many grasps; analyze takes one (use `graspkit rank`)")
    return parse_spec(data, str(file))
