"""The layout is the architecture (docs/architecture.md): imports inside rockflex point one
way — core → model → engine → io → simulate → plotting → studies → front doors — with no
cycle, and no module imports another module's private (underscore) name."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "rockflex"

# layer of each top-level part of the package; a module may import its own layer or below
LAYERS = {
    "errors": 0, "constants": 0, "validate": 0, "version": 0, "display": 0,
    "model": 1,
    "engine": 2,
    "io": 3,
    "simulate": 4,
    "plotting": 5,
    "studies": 6,
    "paper": 7, "opensees": 7, "explore": 7, "cli": 8, "__main__": 8, "__init__": 9,
}


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        yield path, parts


def _imports(path: Path, parts: tuple[str, ...]):
    """(absolute module parts, imported names, line) of every rockflex import in a file."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = list(parts[:-1])
    typing_only = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If)
                   and isinstance(block.test, ast.Name) and block.test.id == "TYPE_CHECKING"
                   for stmt in block.body for n in ast.walk(stmt)}      # annotations, not imports
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - (node.level - 1)] if node.level > 1 else package
                mod = base + (node.module.split(".") if node.module else [])
            elif node.module and node.module.split(".")[0] == "rockflex":
                mod = node.module.split(".")[1:]
            else:
                continue
            yield mod, [a.name for a in node.names], node.lineno
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "rockflex":
                    yield a.name.split(".")[1:], [], node.lineno


def _layer(parts) -> int:
    if not parts:
        return LAYERS["__init__"]
    if parts[0] not in LAYERS:
        raise AssertionError(f"rockflex.{parts[0]} has no layer in tests/test_architecture.py")
    return LAYERS[parts[0]]


def _plot_forwarding_lines(path: Path) -> set[int]:
    """Lines of the imports inside a method named ``plot``: a result's ``.plot()`` may
    forward to ``plotting/`` by a lazy import (python-control's ``TimeResponseData.plot``);
    nothing else may import up."""
    tree = ast.parse(path.read_text(), filename=str(path))
    return {n.lineno for f in ast.walk(tree) if isinstance(f, ast.FunctionDef) and f.name == "plot"
            for n in ast.walk(f) if isinstance(n, ast.ImportFrom)}


ALL = list(_modules())

# being removed: each entry is a violation still on main (the set is to be empty)
KNOWN_EXCEPTIONS: set[str] = set()


@pytest.mark.parametrize("path,parts", ALL, ids=[".".join(p) for _, p in ALL])
def test_imports_point_down_the_layers(path, parts):
    here = _layer(parts)
    forwarding = _plot_forwarding_lines(path)
    for mod, _names, line in _imports(path, parts):
        target = list(mod)
        if not target:               # "from . import x" inside a package: x is a sibling
            continue
        if target[0] == "plotting" and line in forwarding:
            continue
        if f"{'.'.join(parts)} imports rockflex.{'.'.join(target)}" in KNOWN_EXCEPTIONS:
            continue
        assert _layer(target) <= here, (f"{'.'.join(parts)} (layer {here}) imports rockflex."
                                        f"{'.'.join(target)} (layer {_layer(target)}) at line {line}")


@pytest.mark.parametrize("path,parts", ALL, ids=[".".join(p) for _, p in ALL])
def test_no_private_name_crosses_a_module_boundary(path, parts):
    for mod, names, line in _imports(path, parts):
        private = [n for n in names if n.startswith("_") and n != "__version__"]
        where = f"{'.'.join(parts)} imports private names from rockflex.{'.'.join(mod)}"
        if private and where in KNOWN_EXCEPTIONS:
            continue
        assert not private, f"{where}: {private} (line {line})"


def test_no_import_cycle_between_modules():
    graph = {}
    for path, parts in ALL:
        key = ".".join(parts)
        deps = set()
        for mod, names, _ in _imports(path, parts):
            for n in names or [None]:
                cand = ".".join(mod + [n]) if n else ".".join(mod)
                deps.add(cand if (PACKAGE / Path(*cand.split("."))).with_suffix(".py").exists()
                         else ".".join(mod))
        graph[key] = {d for d in deps if d and d != key and not d.endswith("__init__")}
    state = {}

    def visit(node, stack):
        state[node] = 1
        for d in graph.get(node, ()):
            if d in graph and not d.split(".")[-1] == "__init__":
                if state.get(d) == 1 and {f"cycle {node} ↔ {d}", f"cycle {d} ↔ {node}"} & KNOWN_EXCEPTIONS:
                    continue
                if state.get(d) == 1:
                    raise AssertionError("import cycle: " + " → ".join(stack + [node, d]))
                if d not in state:
                    visit(d, stack + [node])
        state[node] = 2

    for node in graph:
        if node not in state and not node.endswith("__init__"):
            visit(node, [])
