"""The package's structure, measured from its source (issue #22): no import circle, no
private name imported across subpackages, no module shadowed by a function, no call log.

The import graph counts every ``import`` of a gearcore module, at module level and inside
functions (a lazy import still couples the two modules), but not the ones under ``if
TYPE_CHECKING:``. A subpackage's ``__init__`` re-exporting its own modules is the usual
package shape and makes no circle here: the graph has an edge from the package to its
module, none back unless the module imports the package.
"""

from __future__ import annotations

import ast
import importlib
import pkgutil
from pathlib import Path

import gearcore

PACKAGE = Path(gearcore.__file__).resolve().parent


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()
KNOWN = set(MODULES) | {"gearcore._core"}


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(name: str, *, external: bool = False) -> list[tuple[str, str | None]]:
    """(imported module, imported name or None) of every runtime import in ``name``: of
    gearcore modules, or with ``external`` of any module."""
    path = MODULES[name]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _is_type_checking(node):
            skipped.update(id(n) for n in ast.walk(node))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            out += [(a.name, None) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[: len(parts) - (node.level - 1)]
                base = ".".join(parts + ([node.module] if node.module else []))
            for alias in node.names:
                full = f"{base}.{alias.name}"
                out.append((full, None) if full in KNOWN else (base, alias.name))
    return [(m, n) for m, n in out if (external or m in KNOWN) and m != name]


GRAPH = {name: {m for m, _ in _imports(name)} for name in MODULES}


def _circles() -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    return found


def _subpackage(module: str) -> str:
    """The top-level part a module belongs to: ``gearcore.results`` for
    ``gearcore.results.solution``, ``gearcore`` for a root module."""
    parts = module.split(".")
    if len(parts) >= 2 and (PACKAGE / parts[1]).is_dir():
        return ".".join(parts[:2])
    return "gearcore"


def test_the_graph_sees_the_imports():
    # A parser that found nothing would pass everything below.
    assert "gearcore.results.solution" in GRAPH["gearcore"]
    assert "gearcore._core" in GRAPH["gearcore.simulation.run"]
    assert "gearcore.io.solution_file" in GRAPH["gearcore.results.solution"]  # a lazy import
    assert len(MODULES) > 50


def test_no_import_circle():
    assert _circles() == []


def test_no_private_name_is_imported_across_subpackages():
    # _core (the extension) and _checks (argument conversion) are the package's shared
    # private infrastructure; every other underscored name stays in its subpackage.
    shared = {"gearcore._core", "gearcore._checks", "gearcore._version"}
    crossing = []
    for name in MODULES:
        for module, imported in _imports(name):
            private = imported if imported is not None else module.rpartition(".")[2]
            if not private.startswith("_") or private.startswith("__") or module in shared:
                continue
            target = module if imported is None else f"{module}.{imported}"
            if target in shared or _subpackage(module) == _subpackage(name):
                continue
            crossing.append((name, module, imported))
    assert crossing == []


def test_no_module_is_shadowed_by_a_function():
    shadowed = []
    for info in pkgutil.walk_packages(gearcore.__path__, "gearcore."):
        parent, _, leaf = info.name.rpartition(".")
        if leaf == "__main__":  # importing it runs the command line
            continue
        module = importlib.import_module(info.name)
        attribute = getattr(importlib.import_module(parent), leaf, module)
        if attribute is not module:
            shadowed.append(info.name)
    assert shadowed == []


def test_the_model_is_data_not_a_call_log():
    # The model's truth is its records (gearcore.model.specs), not a replayed list of calls.
    offenders = [str(p) for p in MODULES.values() if "_calls" in p.read_text(encoding="utf-8")]
    assert offenders == []


def test_the_results_draw_and_write_through_plotting_and_io():
    # results/ selects data; matplotlib lives in plotting/, file formats in io/.
    for name in MODULES:
        if not name.startswith("gearcore.results"):
            continue
        for module, _ in _imports(name, external=True):
            assert not module.startswith("matplotlib"), (name, module)
    for name in MODULES:
        if name.startswith("gearcore.io"):
            assert not any(m.startswith("gearcore.results") for m in GRAPH[name]), name


def test_dir_lists_the_public_names():
    assert dir(gearcore) == sorted(gearcore.__all__)
    for name in gearcore.__all__:
        assert hasattr(gearcore, name), name
