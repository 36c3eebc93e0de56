"""The package has no import cycle: the graph of its import statements (static, from the source) is acyclic.

Every ``import`` and ``from ... import`` of every module counts, at module
level and inside functions alike (a function-level cycle is still two layers
that reach into each other: ``runner`` and ``runner2d`` once were one); only
the imports under ``if TYPE_CHECKING:`` are left out, since they never run.
``from P import name`` is an edge to the module ``P.name`` when there is one,
else to ``P``; a submodule's implicit import of its parent package is not an
edge (a package that re-exports its submodules is not a cycle).
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "soilshock"


def _modules() -> dict[str, tuple[Path, bool]]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return out


def _target(module: str, is_package: bool, level: int, name: str | None) -> str:
    if not level:
        return name or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join(base + ([name] if name else []))


def import_graph(module_level_only: bool = False) -> dict[str, set[str]]:
    """``{module: modules of the package it imports}``."""
    modules = _modules()
    graph = {}
    for module, (path, is_package) in modules.items():
        edges: set[str] = set()

        def visit(nodes):
            for node in nodes:
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and module_level_only:
                    continue
                if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                    visit(node.orelse)
                    continue
                if isinstance(node, ast.Import):
                    edges.update(a.name for a in node.names)
                elif isinstance(node, ast.ImportFrom):
                    target = _target(module, is_package, node.level, node.module)
                    for a in node.names:
                        edges.add(f"{target}.{a.name}" if f"{target}.{a.name}" in modules else target)
                for child in ast.iter_child_nodes(node):
                    if isinstance(child, ast.excepthandler):
                        visit(child.body)
                    elif isinstance(child, ast.stmt):
                        visit([child])

        visit(ast.parse(path.read_text()).body)
        graph[module] = {e for e in edges if e in modules and e != module}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each a cycle or more."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strong(w)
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
            strong(v)
    return found


def test_the_package_has_no_import_cycle():
    graph = import_graph()
    assert len(graph) > 40 and "soilshock.runner" in graph["soilshock.cli"]
    assert cycles(graph) == [], "import cycle(s) among: " + "; ".join(" <-> ".join(c) for c in cycles(graph))


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_layers_point_one_way():
    """io.sections (the section types) imports neither the case nor a problem type; the registry
    imports nothing of soilshock at module level; no problem module imports the run controller."""
    module_level = import_graph(module_level_only=True)
    assert not {m for m in module_level["soilshock.io.sections"] if m.startswith(("soilshock.io.case",
                                                                                 "soilshock.problems"))}
    assert module_level["soilshock.problems.registry"] == set()
    everything = import_graph()
    for module, edges in everything.items():
        if module.startswith("soilshock.problems."):
            assert "soilshock.runner.controller" not in edges and "soilshock.cli" not in edges, module
