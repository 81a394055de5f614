"""The package's shape: no import cycles, layers import only downwards, cheap top-level import.

The import graph is read from the source with :mod:`ast` (module-level and function-level
imports alike), so a lazy import inside a function cannot hide a cycle either.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

import graspkit

PACKAGE = Path(graspkit.__file__).resolve().parent

LAYERS = {
    "graspkit.errors": 0,
    "graspkit.tolerances": 0,
    "graspkit.defaults": 1,
    "graspkit.validation": 1,
    "graspkit._linalg": 1,
    "graspkit._progress": 1,
    "graspkit.geometry": 2,
    "graspkit._solvers": 2,
    "graspkit.statics": 3,
    "graspkit.kinematics": 4,
    "graspkit.scene": 5,
    "graspkit.sim": 6,
    "graspkit.learn": 6,
    "graspkit.synthesis": 7,
    "graspkit.io": 8,
    "graspkit.dataset.layout": 0,
    "graspkit.dataset": 8,
    "graspkit.viz": 8,
    "graspkit.cli": 9,
}
"""Layer of each top-level part: a module may import only from its own part or a lower layer."""


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def all_modules() -> dict[str, Path]:
    return {module_name(path): path for path in PACKAGE.rglob("*.py")}


def imports_of(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """The graspkit modules that ``name`` imports (a name imported from a package that is a
    submodule counts as that submodule)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            submodules = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in modules]
            targets = submodules or [base]
        else:
            continue
        found.update(t for t in targets if t in modules and t not in (name, "graspkit"))
    return found


def graph() -> dict[str, set[str]]:
    modules = all_modules()
    return {name: imports_of(name, path, modules) for name, path in modules.items()}


def part(name: str) -> str:
    for prefix in sorted(LAYERS, key=len, reverse=True):
        if name == prefix or name.startswith(prefix + "."):
            return prefix
    raise AssertionError(f"{name} belongs to no layer of LAYERS: add it there")


def strongly_connected(edges: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's algorithm: the components with more than one module (each one a cycle)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in edges[node]:
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for node in edges:
        if node not in index:
            visit(node)
    return cycles


def test_the_graph_is_read_from_the_real_package():
    edges = graph()
    assert "graspkit.statics.closure" in edges
    assert "graspkit._solvers.dispatch" in edges["graspkit.statics.closure"]
    assert "graspkit.statics.grasp" in edges["graspkit.statics.closure"]


def test_cycle_finder_finds_a_cycle():
    assert strongly_connected({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [
        ["a", "b", "c"]
    ]
    assert strongly_connected({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles():
    edges = graph()
    edges.pop("graspkit")  # the lazy top level imports by name strings, never statements
    assert strongly_connected(edges) == []


def test_layers_import_only_downwards():
    edges = graph()
    edges.pop("graspkit")
    upward = [
        f"{source} -> {target}"
        for source, targets in edges.items()
        for target in targets
        if part(source) != part(target) and LAYERS[part(target)] >= LAYERS[part(source)]
    ]
    assert upward == []


def test_private_modules_are_not_reexported_by_name():
    public = {**graspkit._NAMES, **graspkit._MODULES}
    assert not [m for m in public.values() if any(p.startswith("_") for p in m.split("."))]


def run_python(code: str) -> str:
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    return result.stdout.strip()


HEAVY = ("clarabel", "scipy", "trimesh", "mujoco", "pydantic", "matplotlib", "plotly", "torch")


def test_import_graspkit_is_cheap():
    loaded = run_python(
        "import sys, graspkit; "
        f"print(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r})))"
    )
    assert loaded == "[]"


@pytest.mark.parametrize(
    ("short", "layered"),
    [
        ("quality", "graspkit.statics.quality"),
        ("surfaces", "graspkit.geometry.surfaces"),
        ("objects", "graspkit.geometry.objects"),
        ("rolling", "graspkit.kinematics.rolling"),
        ("hand", "graspkit.kinematics.hand"),
        ("wrench_space", "graspkit.statics.wrench_space"),
    ],
)
def test_short_module_names_are_the_layered_modules(short, layered):
    import importlib

    assert getattr(graspkit, short) is importlib.import_module(layered)
    namespace: dict = {}
    exec(f"from graspkit import {short} as module", namespace)
    assert namespace["module"] is importlib.import_module(layered)


def test_import_graspkit_changes_no_import_machinery():
    """No meta-path finder or path hook is installed: ``import graspkit`` has no side effects."""
    changed = run_python(
        "import sys; before = (list(sys.meta_path), list(sys.path_hooks)); import graspkit; "
        "print((list(sys.meta_path), list(sys.path_hooks)) != before)"
    )
    assert changed == "False"


def test_readme_names_stay_importable():
    from graspkit import hand, objects, rolling, surfaces, synthesis, viz  # noqa: F401

    for name in (
        "Grasp",
        "force_closure",
        "contact_forces",
        "internal_forces",
        "HandGrasp",
        "HardFinger",
        "SoftFinger",
        "EllipticSoftFinger",
        "Frictionless",
        "ClosureStatus",
        "ForceStatus",
        "InputError",
        "SolverError",
        "MissingExtraError",
    ):
        assert getattr(graspkit, name) is not None
    assert callable(graspkit.quality.epsilon)
    assert hand.models.names()
    assert sorted(dir(graspkit)) == sorted(graspkit.__all__)


def test_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        _ = graspkit.nonexistent


PARAMETERS = {
    "HAND_SOLIMP": "MuJoCo's contact impedance (DexGraspBench's values), a physical parameter",
    "ROLLING": "rolling friction of the object's geoms (m), a physical parameter",
    "TOUCH_DISTANCE": "the signed distance (m) at which a link touches: a contact model",
    "PREGRASP_DEPTH": "the penetration (m) a pre-grasp may have: part of the protocol",
    "PAD_DEPTH": "the pad gap (m) the grasp refinement aims at: a contact model",
    "BOUND_MASS": "the least mass (kg) MuJoCo's compiler gives a massless link",
    "BOUND_INERTIA": "the least inertia (kg m²) MuJoCo's compiler gives a massless link",
    "SPEC_LIMIT": "the largest number a spec file may hold: an input range",
    "DIVERGENCE_FACTOR": "when the interior-point method stops a diverging problem: a step rule",
}
"""Module-level constants outside tolerances.py allowed a tiny or huge value, and why: each is a
physical quantity, an input range or an algorithm parameter, not a numerical tolerance."""


def tiny_or_huge_literals(source: str, label: str) -> list[str]:
    """Float literals ``0 < |x| < 10⁻³`` or ``|x| ≥ 10⁵`` in ``source``, except the values of the
    module-level constants named in :data:`PARAMETERS`."""
    module = ast.parse(source)
    allowed = set()
    for node in module.body:
        targets = node.targets if isinstance(node, ast.Assign) else []
        if isinstance(node, ast.AnnAssign):
            targets = [node.target]
        if any(isinstance(t, ast.Name) and t.id in PARAMETERS for t in targets):
            allowed.update(id(n) for n in ast.walk(node))
    return [
        f"{label}:{node.lineno}: {node.value!r}"
        for node in ast.walk(module)
        if isinstance(node, ast.Constant)
        and type(node.value) is float
        and node.value != 0.0
        and not 1e-3 <= abs(node.value) < 1e5
        and id(node) not in allowed
    ]


def test_tolerance_literals_live_only_in_tolerances_py():
    """Every tiny or huge number is a named tolerance in graspkit/tolerances.py (or one of the
    named physical and algorithm parameters of :data:`PARAMETERS`), in the whole package."""
    found = [
        line
        for path in sorted(PACKAGE.rglob("*.py"))
        if path.name != "tolerances.py" or path.parent != PACKAGE
        for line in tiny_or_huge_literals(
            path.read_text(encoding="utf-8"), str(path.relative_to(PACKAGE))
        )
    ]
    assert found == []


def test_the_literal_finder_finds_literals():
    source = "X = 1e-9\nROLLING = 1e-4\n\ndef f(a):\n    return a > 1e-12 or a < 2e6 or a == 0.5\n"
    assert tiny_or_huge_literals(source, "probe.py") == [
        "probe.py:1: 1e-09",
        "probe.py:5: 1e-12",
        "probe.py:5: 2000000.0",
    ]


BASE_MODULES = {
    "__init__", "errors", "tolerances", "defaults", "validation", "_linalg", "_progress",
}  # fmt: skip
"""The only modules at the top of the package: everything else lives in a layer's folder."""


def test_the_top_level_holds_only_base_modules():
    top = {path.stem for path in PACKAGE.glob("*.py")}
    assert top == BASE_MODULES


MAX_MODULE_LINES = 700
"""The longest a source module may be: past it, a module does more than one job."""


def test_no_source_module_is_longer_than_the_limit():
    long = {
        str(path.relative_to(PACKAGE)): lines
        for path in PACKAGE.rglob("*.py")
        if (lines := len(path.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES
    }
    assert long == {}


CONCRETE_MODELS = {"Frictionless", "HardFinger", "SoftFinger", "EllipticSoftFinger"}


def concrete_model_checks(source: str) -> list[int]:
    """Lines of ``isinstance``/``issubclass`` calls, ``type(x) is`` comparisons and dict keys
    that name a concrete contact model: per-model logic outside the model interface."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        names: set[str] = set()
        if isinstance(node, ast.Call) and getattr(node.func, "id", "") in (
            "isinstance",
            "issubclass",
        ):
            names = {getattr(n, "id", getattr(n, "attr", "")) for n in ast.walk(node.args[1])}
        elif isinstance(node, ast.Compare) and any(
            isinstance(op, ast.Is | ast.IsNot | ast.Eq) for op in node.ops
        ):
            names = {getattr(n, "attr", getattr(n, "id", "")) for n in node.comparators}
        elif isinstance(node, ast.Dict):
            names = {getattr(k, "attr", getattr(k, "id", "")) for k in node.keys if k}
        elif isinstance(node, ast.MatchClass):
            names = {getattr(node.cls, "attr", getattr(node.cls, "id", ""))}
        if names & CONCRETE_MODELS:
            lines.append(node.lineno)
    return lines


def test_no_per_model_logic_outside_the_contact_module():
    found = {
        str(path.relative_to(PACKAGE)): lines
        for path in PACKAGE.rglob("*.py")
        if path != PACKAGE / "statics" / "contact.py"
        and (lines := concrete_model_checks(path.read_text(encoding="utf-8")))
    }
    assert found == {}


def test_the_model_check_finder_finds_checks():
    source = (
        "if isinstance(m, HardFinger | SoftFinger):\n    pass\n"
        "names = {Frictionless: 'f'}\n"
        "ok = isinstance(m, ContactModel)\n"
        "same = type(m) is gk.EllipticSoftFinger\n"
    )
    assert concrete_model_checks(source) == [1, 3, 5]


MAX_POSITIONAL = 4
"""The most positional parameters of a public function with more than five: the rest are
keyword-only (``*``), so a call names its options."""

LONG_SIGNATURE = 5


def long_positional_signatures(functions: dict[str, Callable]) -> dict[str, int]:
    """The functions of more than :data:`LONG_SIGNATURE` parameters with more than
    :data:`MAX_POSITIONAL` positional ones, with their count of positional parameters."""
    positional = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    found = {}
    for name, function in functions.items():
        parameters = inspect.signature(function).parameters.values()
        count = sum(parameter.kind in positional for parameter in parameters)
        if len(parameters) > LONG_SIGNATURE and count > MAX_POSITIONAL:
            found[name] = count
    return found


def public_functions() -> dict[str, Callable]:
    """Every public function defined in a public module of the package, by qualified name."""
    functions = {}
    for name in sorted(all_modules()):
        if any(part.startswith("_") for part in name.split(".")):
            continue
        module = importlib.import_module(name)
        for attribute, value in vars(module).items():
            if (
                not attribute.startswith("_")
                and inspect.isfunction(value)
                and value.__module__ == name
            ):
                functions[f"{name}.{attribute}"] = value
    return functions


def test_long_public_signatures_are_keyword_only_after_the_first_few():
    functions = public_functions()
    assert "graspkit.kinematics.rolling.integrate" in functions
    found = long_positional_signatures(functions)
    assert found == {}


def test_the_signature_finder_finds_long_positional_signatures():
    def long(a, b, c, d, e, f=0):
        pass

    def keyword_only(a, b, c, d, *, e, f=0):
        pass

    def short(a, b, c, d, e):
        pass

    found = long_positional_signatures({"long": long, "kw": keyword_only, "short": short})
    assert found == {"long": 6}
