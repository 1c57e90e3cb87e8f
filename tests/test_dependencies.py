"""The package's import graph, read from the sources (ast): no cycles, and the dependency rule of
docs/architecture.md. A lazy import inside a function counts like one at the top."""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
# source folder -> the package it installs as (pyproject.toml wheel.packages)
ROOTS = {REPO / "src" / "mbs": "mbs", REPO / "workflow": "mbs.workflow", REPO / "post": "mbs.post"}

# layer of each module prefix (the longest matching prefix wins); a module may import its own
# layer and the layers below, except where FORBIDDEN says otherwise
LAYERS = [
    ("mbs.physics", 0),
    ("mbs.geometry", 0),          # plane sections of spheres, for drawing
    ("mbs.surface_shares", 0),    # each class's share of a bed's surface (packing and post)
    ("mbs.installation", 1),      # where the binaries are
    ("mbs.io", 1),                # the run directory's files
    ("mbs.engines", 2),           # the engine interface and its two engines
    ("mbs.post", 3),              # reads run directories; never the workflow
    ("mbs.workflow", 3),          # renders, packs, runs; never the post-processing
    ("mbs.workflow.commands", 4),  # command line: may call the post-processing (sweep reports)
    ("mbs.post.commands", 4),
    ("mbs.workflow.studies", 5),  # a paper's study: uses the workflow and the post-processing
    ("mbs.cli", 6),
    ("mbs", 6),                   # the package's __init__ (version only)
]
FORBIDDEN = [("mbs.post", "mbs.workflow"), ("mbs.workflow", "mbs.post")]
ALLOWED_ACROSS = ("mbs.workflow.commands", "mbs.workflow.studies", "mbs.post.commands", "mbs.cli")


def modules() -> dict[str, Path]:
    found = {}
    for root, package in ROOTS.items():
        for path in sorted(root.rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join([package, *parts])] = path
    return found


def imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The package modules `name` imports (relative imports resolved)."""
    is_package = path.name == "__init__.py"
    base = name.split(".") if is_package else name.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        targets = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            stem = base[:len(base) - node.level + 1] if node.level else []
            module = ".".join(stem + ([node.module] if node.module else []))
            targets = [module] + [f"{module}.{a.name}" for a in node.names]
        for target in targets:
            while target and target not in known:       # a name imported from a module
                target = target.rpartition(".")[0]
            if target and target != name:
                out.add(target)
    return out


def graph() -> dict[str, set[str]]:
    mods = modules()
    known = set(mods)
    return {name: imports(name, path, known) for name, path in mods.items()}


def layer(name: str) -> int:
    return max((p for p in LAYERS if name == p[0] or name.startswith(p[0] + ".")),
               key=lambda p: len(p[0]))[1]


def within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """A cycle (as a path that returns to its start) or None; a package importing its own
    submodules (an __init__ re-exporting) is not a cycle through the package."""
    state, stack = {}, []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges.get(node, ())):
            if within(node, nxt):                  # a submodule importing its parent package
                continue
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_graph_is_read_from_the_sources():
    edges = graph()
    assert "mbs.workflow.runner" in edges and "mbs.engines" in edges["mbs.workflow.runner"]
    assert "mbs.physics" in edges["mbs.post.formulas"]


def test_no_import_cycle():
    assert find_cycle(graph()) is None, f"import cycle: {' -> '.join(find_cycle(graph()))}"


def test_a_cycle_is_found():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


def test_imports_follow_the_dependency_rule():
    bad = []
    for name, targets in graph().items():
        for target in targets:
            if within(name, target):
                continue                           # a module of a package reading the package
            if layer(target) > layer(name):
                bad.append(f"{name} -> {target} (layer {layer(name)} imports layer {layer(target)})")
            for src, dst in FORBIDDEN:
                if within(name, src) and within(target, dst) and not any(
                        within(name, a) for a in ALLOWED_ACROSS):
                    bad.append(f"{name} -> {target} ({src} never imports {dst})")
    assert not bad, "\n".join(sorted(bad))
