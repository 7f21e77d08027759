"""No import cycles among the project's modules (softgfx, game, bench), function-level imports
included: every `import` statement anywhere in a module's source is an edge to the module it
names, parsed with `ast` (nothing is imported)."""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("softgfx", "game", "bench")


def project_modules(root: Path = ROOT) -> dict[str, Path]:
    """Dotted module name -> source file, for every .py file of the packages."""
    modules = {}
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            modules[".".join(parts)] = path
    return modules


def imported_modules(name: str, path: Path, modules) -> set[str]:
    """The project modules that the source of module `name` imports, at any depth of its code.

    `from X import Y` names the module X.Y when there is one, else X; relative imports are
    resolved against the module's package. A package's own __init__ run by importing one of
    its modules is not counted: it is not what the statement asks for."""
    is_package = path.name == "__init__.py"
    package = name if is_package else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                origin = ".".join(base + ([node.module] if node.module else []))
            else:
                origin = node.module
            targets = [f"{origin}.{alias.name}" if f"{origin}.{alias.name}" in modules else origin
                       for alias in node.names]
        else:
            continue
        found.update(t for t in targets if t in modules and t != name)
    return found


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph as [a, b, ..., a], or None (depth-first search, sorted order)."""
    state: dict[str, int] = {}                   # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node):
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state:
                cycle = visit(nxt)
                if cycle:
                    return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            cycle = visit(node)
            if cycle:
                return cycle
    return None


def import_graph() -> dict[str, set[str]]:
    modules = project_modules()
    return {name: imported_modules(name, path, modules) for name, path in modules.items()}


def test_the_checker_finds_a_function_level_cycle(tmp_path):
    pkg = tmp_path / "game"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from game.b import thing\n")
    (pkg / "b.py").write_text("def thing():\n    from . import a\n    return a\n")
    (pkg / "c.py").write_text("import game.a\n")
    modules = {n: p for n, p in project_modules(tmp_path).items()}
    graph = {n: imported_modules(n, p, modules) for n, p in modules.items()}
    assert graph["game.b"] == {"game.a"} and graph["game.c"] == {"game.a"}
    assert find_cycle(graph) == ["game.a", "game.b", "game.a"]
    del graph["game.b"]
    assert find_cycle(graph) is None


def test_the_graph_sees_the_projects_imports():
    graph = import_graph()
    assert "game.sim.world" in graph["game.sim"]                  # from .world import ...
    assert "softgfx.pipeline" in graph["game.render.frame"]
    assert len(graph) > 100


def test_no_import_cycles():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)
