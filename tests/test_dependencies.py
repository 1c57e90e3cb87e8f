"""The package's import graph, read from the sources (ast): no cycles, the dependency rule of
docs/architecture.md, and imports at the top of their module. An import inside a function counts
like one at the top for the rule and the cycles."""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
# source folder -> the package it installs as (pyproject.toml wheel.packages)
ROOTS = {REPO / "src" / "mbs": "mbs", REPO / "workflow": "mbs.workflow", REPO / "post": "mbs.post",
         REPO / "studies": "mbs.studies"}

# layer of each module prefix (the longest matching prefix wins); a module may import its own
# layer and the layers below, except where FORBIDDEN says otherwise
LAYERS = [
    ("mbs.physics", 0),
    ("mbs.geometry", 0),          # plane sections of spheres, for drawing
    ("mbs.drawing", 0),           # grains drawn in side view (bed.png, Fig. 2, the movie)
    ("mbs.surface_shares", 0),    # each class's share of a bed's surface (packing and post)
    ("mbs.errors", 0),            # how a command reports what it refuses
    ("mbs.installation", 1),      # where the binaries are
    ("mbs.provenance", 1),        # the git revision a run records
    ("mbs.io", 1),                # the run directory's files
    ("mbs.engines", 2),           # the engine interface and its two engines
    ("mbs.post", 3),              # reads run directories; never the workflow
    ("mbs.workflow", 3),          # renders, packs, runs; never the post-processing
    ("mbs.commands", 4),          # the command line: may call both (`mbs demo` reports its sweep)
    ("mbs.studies", 5),           # a paper's study: uses the workflow and the post-processing
    ("mbs.cli", 6),
    ("mbs", 6),                   # the package's __init__ (version only)
]
FORBIDDEN = [("mbs.post", "mbs.workflow"), ("mbs.workflow", "mbs.post")]

# Imports inside a function: only of these heavy third-party packages (drawing, the engine, MPI,
# the optional MDAnalysis reader), so that a module that does not need them does not load them;
# and, in a command module (all are imported when `mbs` starts, to build its parser), of a
# package module that loads one of them.
LAZY_PACKAGES = ("matplotlib", "lammps", "mpi4py", "MDAnalysis")
COMMAND_MODULES = ("mbs.cli", "mbs.commands", "mbs.studies.gotoh2000.commands")


def modules() -> dict[str, Path]:
    found = {}
    for root, package in ROOTS.items():
        for path in sorted(root.rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join([package, *parts])] = path
    return found


def import_statements(name: str, path: Path) -> list[tuple[int, list[str], bool]]:
    """(line, absolute names, inside a function) of every import statement of module `name`,
    relative imports resolved; `from M import x` gives M and M.x."""
    is_package = path.name == "__init__.py"
    base = name.split(".") if is_package else name.split(".")[:-1]
    found = []

    def visit(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.Import):
                found.append((child.lineno, [a.name for a in child.names], in_function))
            elif isinstance(child, ast.ImportFrom):
                stem = base[:len(base) - child.level + 1] if child.level else []
                module = ".".join(stem + ([child.module] if child.module else []))
                found.append((child.lineno, [module] + [f"{module}.{a.name}" for a in child.names],
                              in_function))
            visit(child, in_function or isinstance(
                child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

    visit(ast.parse(path.read_text()), False)
    return found


def package_module(target: str, known: set[str]) -> str | None:
    """The package module a dotted name lies in (for a name imported from a module: the module)."""
    while target and target not in known:
        target = target.rpartition(".")[0]
    return target or None


def imports(name: str, path: Path, known: set[str], top_only: bool = False) -> set[str]:
    """The package modules `name` imports; with top_only, those imported at the module's top."""
    out = set()
    for _, targets, in_function in import_statements(name, path):
        if not (top_only and in_function):
            out |= {m for m in (package_module(t, known) for t in targets) if m and m != name}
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


def loading_lazy_packages(mods: dict[str, Path]) -> set[str]:
    """The package modules that load one of LAZY_PACKAGES when imported (by an import at their
    top, or at the top of a package module they import at their top, and so on)."""
    known = set(mods)
    top = {name: imports(name, path, known, top_only=True) for name, path in mods.items()}
    heavy = {name for name, path in mods.items()
             if any(targets[0].split(".")[0] in LAZY_PACKAGES
                    for _, targets, in_function in import_statements(name, path) if not in_function)}
    while more := {name for name, targets in top.items() if name not in heavy and targets & heavy}:
        heavy |= more
    return heavy


def function_level_imports() -> tuple[list[str], list[str]]:
    """(allowed, refused) imports inside functions, each as 'module:line target'."""
    mods = modules()
    known, heavy = set(mods), loading_lazy_packages(mods)
    allowed, refused = [], []
    for name, path in mods.items():
        command = any(within(name, c) for c in COMMAND_MODULES)
        for line, targets, in_function in import_statements(name, path):
            if in_function:
                ok = (targets[0].split(".")[0] in LAZY_PACKAGES
                      or (command and package_module(targets[0], known) in heavy))
                (allowed if ok else refused).append(f"{name}:{line} {targets[0]}")
    return allowed, refused


def test_the_graph_is_read_from_the_sources():
    edges = graph()
    assert "mbs.workflow.runner" in edges and "mbs.engines" in edges["mbs.workflow.runner"]
    assert "mbs.physics" in edges["mbs.post.formulas"]
    assert "mbs.workflow.sweep" in edges["mbs.studies.gotoh2000.study"]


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
                if within(name, src) and within(target, dst):
                    bad.append(f"{name} -> {target} ({src} never imports {dst})")
    assert not bad, "\n".join(sorted(bad))


def test_an_import_inside_a_function_is_found(tmp_path):
    source = tmp_path / "m.py"
    source.write_text("import os\n\n\ndef f():\n    from . import g\n    return g\n")
    assert import_statements("pkg.m", source) == [(1, ["os"], False), (5, ["pkg", "pkg.g"], True)]


def test_the_heavy_packages_are_followed_through_the_package():
    heavy = loading_lazy_packages(modules())
    assert {"mbs.post.figures", "mbs.post.report"} <= heavy       # report draws with figures
    assert not heavy & {"mbs.workflow.sweep", "mbs.post.summary", "mbs.cli"}


def test_imports_are_at_the_top_of_their_module():
    allowed, refused = function_level_imports()
    assert not refused, (f"{len(refused)} of {len(allowed) + len(refused)} imports inside "
                         f"functions are of neither a heavy package ({', '.join(LAZY_PACKAGES)}) "
                         "nor, in a command module, a module that loads one; move them to the "
                         "top:\n" + "\n".join(refused))
