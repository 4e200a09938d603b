"""The package's architecture: every module imports, imports flow one way down the layers, no
function-level imports of drake_tail, no import cycle, and every public module declares
``__all__``.

Layers, lowest first: model < symbolic < drake < io < analysis < viz < apps < cli. A module may
import its own layer or a lower one. The top-level ``drake_tail/__init__.py`` is the facade (it
re-exports the main entry points and may import any layer; no layer may import it), and
``drake_tail.data`` / ``drake_tail.urdf`` are resource packages anyone may use. The checks read
each module's source with :mod:`ast`, so they see every import statement, executed or not.

The one lazy form: the command line (``drake_tail.cli``, so that ``--help`` loads no pydrake) names
what a command runs with ``lazy("drake_tail.X", "name")`` (:mod:`drake_tail.cli.lazy`) instead of a
module-level import. The checks read each such call as a module-level import of ``drake_tail.X``
(so the layer rules hold for it) and refuse it outside ``drake_tail.cli``.
"""

import ast
import importlib
import importlib.util
import pkgutil

import pytest

import drake_tail

LAYERS = ("model", "symbolic", "drake", "io", "analysis", "viz", "apps", "cli")
RESOURCES = ("drake_tail.data", "drake_tail.urdf")
FACADE = "drake_tail"
#: The package whose modules may name their imports with ``lazy(...)`` (drake_tail.cli.lazy).
LAZY_PACKAGE = "drake_tail.cli"


def _module_names() -> list:
    names = [FACADE]
    for info in pkgutil.walk_packages(drake_tail.__path__, prefix=f"{FACADE}."):
        if info.name.rsplit(".", 1)[-1] == "__main__":
            continue  # runs the command line when imported
        names.append(info.name)
    return sorted(names)


MODULES = _module_names()


def _source(name: str) -> "tuple[str, bool]":
    """(file path, is_package) of module ``name``, found without importing it."""
    spec = importlib.util.find_spec(name)
    return spec.origin, spec.submodule_search_locations is not None


def _is_resource(name: str) -> bool:
    return any(name == r or name.startswith(r + ".") for r in RESOURCES)


def _layer(name: str) -> "int | None":
    """Index of ``name``'s layer in LAYERS; None for the facade and the resources."""
    parts = name.split(".")
    if len(parts) < 2 or _is_resource(name):
        return None
    return LAYERS.index(parts[1]) if parts[1] in LAYERS else None


def _imports(name: str) -> list:
    """``(target module, line, function-level)`` for each drake_tail import of module ``name``."""
    path, is_package = _source(name)
    with open(path, encoding="utf-8") as file:
        source = file.read()
    return _imports_in(source, name if is_package else name.rpartition(".")[0])


def _lazy_target(node) -> "str | None":
    """The module a ``lazy("module", ...)`` call names, or None for any other node."""
    if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "lazy"
            and node.args and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)):
        return node.args[0].value
    return None


def _imports_in(source: str, package: str) -> list:
    """The drake_tail imports of ``source`` (a module of ``package``), resolving relative ones;
    ``from X import y`` counts as importing ``X.y`` when that is a module, else ``X``; a
    ``lazy("X", ...)`` call counts as a module-level import of ``X`` (see :func:`_lazy_imports`
    for where it is allowed)."""
    found = []

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef,
                                                       ast.Lambda))
            if isinstance(child, ast.Import):
                for alias in child.names:
                    found.append((alias.name, child.lineno, in_function))
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[:len(base) - (child.level - 1)]
                    module = ".".join(base + ([child.module] if child.module else []))
                else:
                    module = child.module or ""
                for alias in child.names:
                    candidate = f"{module}.{alias.name}"
                    target = candidate if candidate in MODULES else module
                    found.append((target, child.lineno, in_function))
            elif _lazy_target(child) is not None:
                found.append((_lazy_target(child), child.lineno, False))
            visit(child, nested)

    visit(ast.parse(source), False)
    unique = dict.fromkeys(found)  # one entry per statement and target, in source order
    return [(target, line, inner) for target, line, inner in unique
            if target == FACADE or target.startswith(FACADE + ".")]


def test_import_parser_on_a_planted_module():
    """The parser sees relative, absolute and function-level imports (else every check below
    would pass vacuously)."""
    source = ("import numpy\n"
              "from drake_tail.model import params\n"
              "from .common import CliError\n"
              "def f():\n"
              "    from drake_tail.drake import plant\n"
              "    return plant\n")
    assert _imports_in(source, "drake_tail.cli") == [
        ("drake_tail.model.params", 2, False), ("drake_tail.cli.common", 3, False),
        ("drake_tail.drake.plant", 5, True)]


def test_import_parser_reads_a_lazy_name_as_a_module_level_import():
    source = ("from drake_tail.cli.lazy import lazy\n"
              "run = lazy(\"drake_tail.apps.maneuver\", \"run_maneuver\")\n"
              "def f():\n"
              "    return lazy(\"drake_tail.drake.plant\")\n")
    assert _imports_in(source, "drake_tail.cli") == [
        ("drake_tail.cli.lazy", 1, False), ("drake_tail.apps.maneuver", 2, False),
        ("drake_tail.drake.plant", 4, False)]
    # a lazy upward import is still an upward import
    assert _problems("drake_tail.model.params", [("drake_tail.apps.maneuver", 2, False)]) == [
        "line 2: model imports the higher layer apps (drake_tail.apps.maneuver)"]


def _lazy_imports(source: str) -> list:
    """The lines of ``source`` that call ``lazy(...)`` or ``importlib.import_module``."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        if _lazy_target(node) is not None:
            lines.append(node.lineno)
        elif (isinstance(node, ast.Call) and isinstance(node.func, (ast.Attribute, ast.Name))
              and (node.func.attr if isinstance(node.func, ast.Attribute)
                   else node.func.id) in ("import_module", "__import__")):
            lines.append(node.lineno)
    return sorted(lines)


def test_lazy_finder_on_a_planted_module():
    source = ("import importlib\n"
              "x = lazy(\"drake_tail.drake.plant\", \"make_plant\")\n"
              "y = importlib.import_module(\"drake_tail.drake.plant\")\n"
              "z = len([1])\n")
    assert _lazy_imports(source) == [2, 3]


@pytest.mark.parametrize("name", [m for m in MODULES if m != FACADE])
def test_lazy_imports_only_in_the_command_line(name):
    """Outside drake_tail.cli every import is a statement (the facade's PEP 562 ``__getattr__``
    and :mod:`drake_tail.cli.lazy` itself are the two lazy loaders)."""
    if name == LAZY_PACKAGE or name.startswith(LAZY_PACKAGE + "."):
        return
    path, _ = _source(name)
    with open(path, encoding="utf-8") as file:
        lines = _lazy_imports(file.read())
    assert not lines, f"{name}: lazy import at lines {lines} (only {LAZY_PACKAGE} may)"


@pytest.mark.parametrize("name", MODULES)
def test_module_imports(name):
    importlib.import_module(name)


def _problems(name: str, imports) -> list:
    """Upward imports, imports of the facade and function-level imports among ``imports``."""
    own = _layer(name)
    problems = []
    for target, line, in_function in imports:
        if in_function:
            problems.append(f"line {line}: function-level import of {target}")
        if target == FACADE:
            problems.append(f"line {line}: imports the facade {FACADE} (import the module that "
                            "defines the name)")
            continue
        if _is_resource(target) or own is None:
            continue
        theirs = _layer(target)
        if theirs is not None and theirs > own:
            problems.append(f"line {line}: {LAYERS[own]} imports the higher layer "
                            f"{LAYERS[theirs]} ({target})")
    return problems


def test_subpackages_belong_to_their_layer():
    """A layer's subpackage (``drake/robot_model/``) is that layer: it may not import io."""
    assert _layer("drake_tail.drake.robot_model.parse") == LAYERS.index("drake")
    assert "drake_tail.drake.robot_model.derivation" in MODULES
    assert _problems("drake_tail.drake.robot_model.parse",
                     [("drake_tail.io.model_import", 3, False)]) == [
        "line 3: drake imports the higher layer io (drake_tail.io.model_import)"]


def test_layer_rules_on_planted_imports():
    assert _problems("drake_tail.model.params", [("drake_tail.drake.plant", 3, False)]) == [
        "line 3: model imports the higher layer drake (drake_tail.drake.plant)"]
    assert _problems("drake_tail.cli.common", [("drake_tail", 4, False)])[0].startswith(
        "line 4: imports the facade")
    assert _problems("drake_tail.viz.figures", [("drake_tail.io.files", 5, True)]) == [
        "line 5: function-level import of drake_tail.io.files"]
    assert _problems("drake_tail.apps.sweep", [("drake_tail.model.params", 6, False),
                                               ("drake_tail.data", 7, False)]) == []


@pytest.mark.parametrize("name", [m for m in MODULES if m != FACADE])
def test_imports_flow_down_the_layers(name):
    """No upward import, no import of the facade from inside, no function-level import."""
    problems = _problems(name, _imports(name))
    assert not problems, f"{name}:\n  " + "\n  ".join(problems)


def _graph() -> dict:
    """Module-level import edges between drake_tail modules (the facade left out)."""
    graph = {}
    for name in MODULES:
        if name == FACADE:
            continue
        graph[name] = sorted({target for target, _, in_function in _imports(name)
                              if not in_function and target in MODULES and target != FACADE
                              and target != name})
    return graph


def _cycles(graph: dict) -> list:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on_stack, components = {}, {}, [], set(), []

    def connect(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in graph.get(node, ()):
            if nxt not in index:
                connect(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                components.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            connect(node)
    return components


def test_cycle_finder_finds_a_planted_cycle():
    graph = {"a": ["b"], "b": ["c"], "c": ["a"], "d": ["a"], "e": []}
    assert _cycles(graph) == [["a", "b", "c"]]
    assert _cycles({"a": ["b"], "b": []}) == []


def test_no_import_cycle():
    cycles = _cycles(_graph())
    assert not cycles, "import cycles:\n  " + "\n  ".join(" <-> ".join(c) for c in cycles)


def _public(name: str) -> bool:
    return not any(part.startswith("_") for part in name.split("."))


def _binds_names(name: str) -> bool:
    """True when the module's source defines or imports anything (a package ``__init__`` that
    holds only its docstring exports nothing and needs no ``__all__``)."""
    path, _ = _source(name)
    with open(path, encoding="utf-8") as file:
        tree = ast.parse(file.read())
    return any(not (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant))
               for node in tree.body)


@pytest.mark.parametrize("name", [m for m in MODULES if _public(m) and not _is_resource(m)])
def test_public_module_declares_all(name):
    if not _binds_names(name):
        pytest.skip("docstring-only package")
    module = importlib.import_module(name)
    assert hasattr(module, "__all__"), f"{name} has no __all__"
    missing = [item for item in module.__all__ if not hasattr(module, item)]
    assert not missing, f"{name}.__all__ names undefined {missing}"
    assert len(set(module.__all__)) == len(module.__all__), f"{name}.__all__ has duplicates"
