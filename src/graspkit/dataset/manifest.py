"""The manifest of a dataset: what made it, so that the same command gives the same rows.

``_manifest.json`` in the dataset's folder (docs/conventions.md §15) records the parameters,
the seeding rule, the package versions and, per object, its source file, the file's SHA-256,
its centre of mass and size (the largest distance from the centre of mass to the surface,
which is also the torque scale of its metrics) and the repairs made when it was loaded. A run
on a folder that already holds a manifest compares its own against it and refuses any change
of a parameter or an object, naming it; package versions that differ are only warned about.
"""

from __future__ import annotations

import hashlib
import json
import math
import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
from importlib import metadata
from pathlib import Path
from typing import Any

from graspkit.dataset.layout import MANIFEST, temporary
from graspkit.dataset.sources import ObjectSource
from graspkit.errors import InputError
from graspkit.statics.contact import MODEL_NAMES

FORMAT = "graspkit-dataset/3"
"""The manifest's ``format`` field: which layout and schema the folder follows."""

SEEDING = "numpy.random.default_rng([seed, object index, chunk index])"
"""How each partition's random generator is made (docs/conventions.md §15)."""

PACKAGES = ("graspkit", "numpy", "scipy", "clarabel", "numba", "trimesh", "mujoco", "pyarrow")
"""Packages whose versions the manifest records."""


@dataclass(frozen=True)
class Parameters:
    """The parameters that decide a dataset's rows (the manifest's ``parameters``).

    Attributes
    ----------
    fingers : int
        Contacts per point grasp.
    model : str
        Contact model name (:data:`~graspkit.statics.contact.MODEL_NAMES`).
    mu, gamma : float
        Friction and torsional friction coefficients (γ used by soft and elliptic models).
    per_object : int
        Grasps per object (point grasps), or the search budget per object (hand grasps).
    hand : str or None
        The hand of hand grasps (a shipped model or a file); None for point grasps.
    simulate : bool
        Whether rows carry the simulated outcome.
    seed : int
        The dataset's seed.
    chunk : int
        Grasps (or hand-search budget) per partition.
    edges : int
        Edges of the linearised cones of ``epsilon_linear``, ``epsilon_linf`` and ``volume``.

    """

    fingers: int
    model: str
    mu: float
    gamma: float
    per_object: int
    hand: str | None
    simulate: bool
    seed: int
    chunk: int
    edges: int

    @property
    def chunks(self) -> int:
        """Partitions per object."""
        return -(-self.per_object // self.chunk)

    def count(self, chunk: int) -> int:
        """Grasps (or budget) of partition ``chunk`` of an object."""
        return min(self.chunk, self.per_object - chunk * self.chunk)


def sha256(path: Path) -> str:
    """SHA-256 of a file's bytes.

    Parameters
    ----------
    path : Path
        The file.

    Returns
    -------
    str
        The hexadecimal digest.

    """
    sink = hashlib.sha256()
    with path.open("rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            sink.update(block)
    return sink.hexdigest()


def versions() -> dict[str, str | None]:
    """Installed versions of :data:`PACKAGES` (None for one that is not installed).

    Returns
    -------
    dict of str to str or None

    """
    found: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = None
    return found


def object_entry(source: ObjectSource, obj: Any) -> dict[str, Any]:
    """The manifest's record of one object.

    Parameters
    ----------
    source : ObjectSource
        Its id and file.
    obj : MeshObject
        The object as loaded (``repair=True``).

    Returns
    -------
    dict
        ``id``, ``source``, ``sha256``, ``center_of_mass``, ``size`` (the largest distance from
        the centre of mass to the surface, m), ``repairs`` and ``mass_properties``.

    """
    return {
        "id": source.id,
        "source": str(source.path),
        "sha256": sha256(source.path),
        "center_of_mass": [float(x) for x in obj.center_of_mass],
        "size": float(obj.max_radius),
        "repairs": list(obj.repairs),
        "mass_properties": obj.mass_properties,
    }


def build(parameters: Parameters, objects: list[dict[str, Any]]) -> dict[str, Any]:
    """The manifest of a run.

    Parameters
    ----------
    parameters : Parameters
        The run's parameters.
    objects : list of dict
        :func:`object_entry` of each object, in the run's order (its index is the object
        index of the seeding).

    Returns
    -------
    dict
        ``format``, ``parameters``, ``seeding``, ``partitions_per_object``, ``hand_sha256``
        (of a hand file; None for point grasps and shipped hands), ``objects`` and
        ``packages``.

    """
    hand = parameters.hand
    return {
        "format": FORMAT,
        "parameters": asdict(parameters),
        "seeding": SEEDING,
        "partitions_per_object": parameters.chunks,
        "hand_sha256": sha256(Path(hand)) if hand is not None and Path(hand).is_file() else None,
        "objects": objects,
        "packages": versions(),
    }


def read(folder: Path) -> dict[str, Any] | None:
    """The manifest in ``folder``, or None when there is none.

    Parameters
    ----------
    folder : Path
        The dataset's folder.

    Returns
    -------
    dict or None

    Raises
    ------
    InputError
        For a manifest that is not JSON or not a graspkit dataset's.

    """
    path = folder / MANIFEST
    if not path.is_file():
        return None
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: not a readable manifest ({exc})") from exc
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise InputError(f"{path}: format: not a {FORMAT} manifest")
    _check_fields(document, path)
    return document


def _is_count(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _is_coefficient(value: object) -> bool:
    return (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(value)
        and value >= 0
    )


_FIELD_RULES: dict[str, tuple[Callable[[object], bool], str]] = {
    "fingers": (_is_count, "an integer >= 0"),
    "model": (lambda v: v in MODEL_NAMES, f"one of {', '.join(MODEL_NAMES)}"),
    "mu": (_is_coefficient, "a number >= 0"),
    "gamma": (_is_coefficient, "a number >= 0"),
    "per_object": (_is_count, "an integer >= 0"),
    "hand": (lambda v: v is None or isinstance(v, str), "a hand name, a file or null"),
    "simulate": (lambda v: isinstance(v, bool), "true or false"),
    "seed": (_is_count, "an integer >= 0"),
    "chunk": (lambda v: _is_count(v) and v > 0, "an integer >= 1"),
    "edges": (lambda v: _is_count(v) and v >= 3, "an integer >= 3"),
}
"""What each field of a manifest's ``parameters`` must hold (one rule per :class:`Parameters`
field)."""


def _check_fields(document: dict[str, Any], path: Path) -> None:
    """Refuse a manifest whose parameters or objects were edited into nonsense (naming them)."""
    parameters = document.get("parameters")
    if not isinstance(parameters, dict):
        raise InputError(f"{path}: parameters: expected a mapping of the run's parameters")
    for name in (field.name for field in fields(Parameters)):
        if name not in parameters:
            raise InputError(f"{path}: parameters.{name}: missing")
        accepts, expected = _FIELD_RULES[name]
        if not accepts(parameters[name]):
            raise InputError(
                f"{path}: parameters.{name}: expected {expected}, got {parameters[name]!r}"
            )
    objects = document.get("objects")
    if not isinstance(objects, list) or not all(isinstance(o, dict) for o in objects):
        raise InputError(f"{path}: objects: expected a list of object entries")


def write(folder: Path, manifest: dict[str, Any]) -> None:
    """Write ``manifest`` to ``folder/_manifest.json`` atomically (temporary file, rename).

    Parameters
    ----------
    folder : Path
        The dataset's folder.
    manifest : dict
        What :func:`build` made.

    """
    import os

    path = folder / MANIFEST
    writing = temporary(path)
    writing.write_text(json.dumps(manifest, indent=2) + "\n", encoding="utf-8")
    os.replace(writing, path)


def check_same(existing: dict[str, Any], manifest: dict[str, Any], folder: Path) -> None:
    """Refuse a run whose parameters or objects differ from the folder's manifest.

    Parameters
    ----------
    existing : dict
        The manifest already in the folder.
    manifest : dict
        This run's.
    folder : Path
        The folder, for messages.

    Raises
    ------
    InputError
        Naming the first parameter that changed (with both values), the first object that
        was added, removed, moved or whose file changed, or a hand file that changed.

    Warns
    -----
    UserWarning
        For each package whose version differs from the one that wrote the manifest.

    """
    where = folder / MANIFEST
    before, now = existing.get("parameters", {}), manifest["parameters"]
    for name, value in now.items():
        if before.get(name) != value:
            raise InputError(
                f"{name}: {where} was made with {name} = {before.get(name)!r}, this run has "
                f"{value!r}; use another --out folder or the same parameters"
            )
    old = [(o.get("id"), o.get("sha256")) for o in existing.get("objects", [])]
    new = [(o["id"], o["sha256"]) for o in manifest["objects"]]
    if [i for i, _ in old] != [i for i, _ in new]:
        raise InputError(
            f"objects: {where} was made on {len(old)} objects "
            f"({', '.join(i for i, _ in old[:3])}{', ...' if len(old) > 3 else ''}), this run "
            f"gives {len(new)} ({', '.join(i for i, _ in new[:3])}"
            f"{', ...' if len(new) > 3 else ''}) in another order or set"
        )
    for (name, digest), (_, current) in zip(old, new, strict=True):
        if digest != current:
            raise InputError(f"objects: the mesh of {name!r} changed since {where} was written")
    if existing.get("hand_sha256") != manifest["hand_sha256"]:
        raise InputError(f"hand: the file {now['hand']!r} changed since {where} was written")
    for package, version in manifest["packages"].items():
        recorded = existing.get("packages", {}).get(package)
        if recorded != version:
            warnings.warn(
                f"{where} was written with {package} {recorded}, this run has {version}: "
                "new partitions may differ from the old ones",
                UserWarning,
                stacklevel=3,
            )
