"""The import direction of docs/architecture.md, checked on the code: layers, and no cycle between files.

Every import of a package module (``import``, ``from ... import``, relative or absolute, at module level or
inside a function) must go to a lower layer, or stay inside its own folder; no group of files may import
each other in a circle.  The layers, from the bottom up, are those of docs/architecture.md.
"""
from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "swarm_topo_ros"

#: Folders (and top-level modules) by layer, bottom first.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("(root)", "defaults", "timebase", "jsonio", "events", "parent_death", "bucket_order"),
    ("sim", "topology"),
    ("control",),
    ("protocol",),
    ("bag", "study", "fastdds_profile"),
    ("nodes", "viz"),
    ("launch",),
    ("cli",),
)
RANK = {name: k for k, names in enumerate(LAYERS) for name in names}


def _module(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _folder(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "(root)"


def _imports() -> dict[str, set[str]]:
    """module -> the package modules it imports."""
    modules = {_module(p): p for p in PACKAGE.rglob("*.py")}
    out: dict[str, set[str]] = defaultdict(set)
    for mod, path in modules.items():
        package = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = package.split(".")[:len(package.split(".")) - node.level + 1] if node.level else []
                target = ".".join(base + ([node.module] if node.module else []))
                names = [target] + [f"{target}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            out[mod] |= {n for n in names if n in modules and n != mod}
    return out


def test_every_folder_has_a_layer():
    folders = {_folder(_module(p)) for p in PACKAGE.rglob("*.py")}
    assert folders == set(RANK), f"folders without a layer: {sorted(folders - set(RANK))}"


def test_imports_go_down_the_layers_or_stay_in_their_folder():
    upward = sorted(f"{mod} -> {dep}" for mod, deps in _imports().items() for dep in deps
                    if _folder(dep) != _folder(mod) and RANK[_folder(dep)] >= RANK[_folder(mod)])
    assert upward == []


def test_no_files_import_each_other_in_a_circle():
    graph = _imports()
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert cycles == []
