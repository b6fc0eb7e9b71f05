"""The package's own imports form no cycle: no two of its modules import each other, directly
or round a loop (a package's ``__init__`` counted as a module), read from the sources with
``ast``: every ``import`` and ``from ... import`` of its modules, inside functions too."""

import ast
from pathlib import Path

import rotordrop

PACKAGE = Path(rotordrop.__file__).resolve().parent


def modules() -> dict[str, tuple[Path, bool]]:
    """Every module of the package by dotted name: its file, and whether it is an
    ``__init__``."""
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        init = parts[-1] == "__init__"
        out[".".join(parts[:-1] if init else parts)] = (path, init)
    return out


def imported(name: str, path: Path, init: bool, known) -> set[str]:
    """The package's modules that module ``name`` imports: for ``from X import a``, the
    submodule ``X.a`` where there is one, else ``X``."""
    package = name if init else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base
                       for a in node.names]
        else:
            continue
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                out.add(target)
    return out


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of two or more modules (Tarjan's algorithm)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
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

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def import_graph() -> dict[str, set[str]]:
    known = modules()
    return {name: imported(name, path, init, known) for name, (path, init) in known.items()}


def test_the_graph_sees_the_imports_it_must():
    """The reader finds relative, absolute, function-level and package imports."""
    graph = import_graph()
    assert "rotordrop.kernels" in graph["rotordrop.simulation"]           # from . import kernels
    assert "rotordrop.rotors.from_ross" in graph["rotordrop.rotors.description"]  # in a method
    assert "rotordrop._version" in graph["rotordrop"]                     # the __init__
    assert "rotordrop.reporting.page" in graph["rotordrop"]               # inside report()
    assert "rotordrop.kernels.layout" in graph["rotordrop.kernels.dopri"]


def test_a_loop_is_found():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c"]]


def test_no_module_imports_one_that_imports_it_back():
    assert cycles(import_graph()) == []
