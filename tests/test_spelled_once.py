"""The file names and status values of the run, pack and sweep directories are spelled in
mbs.io.rundir alone (RunDir, PackDir, SweepDir, Status, State), and the config is indexed raw
only in the config module and the records: read from every module's string constants and
subscripts with `ast` (docstrings and comments are free to name them)."""

from __future__ import annotations

import ast
import re

from mbs.io.rundir import LOG_FILES, PackDir, RunDir, State, Status, SweepDir

from test_dependencies import modules

OWNERS = {"mbs.io.rundir"}
FILE_NAMES = sorted({
    *(getattr(RunDir, k) for k in dir(RunDir) if k.isupper()),
    *(getattr(PackDir, k) for k in dir(PackDir) if k.isupper()),
    SweepDir.RECORD, SweepDir.REPORT_MD, SweepDir.THRESHOLDS, *LOG_FILES.values(),
    ".mbs.lock", ".mbs.reserve", "worker.log"} - {RunDir.OWN_PACK})
STATUS_VALUES = sorted({getattr(Status, k) for k in dir(Status) if k.isupper()} | set(State.ALL))
NAME = re.compile("|".join(rf"(?<![\w.]){re.escape(n)}(?![\w])" for n in FILE_NAMES))


def _docstrings(tree: ast.AST) -> set[int]:
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                found.add(id(body[0].value))
    return found


def _keys(tree: ast.AST) -> set[int]:
    """String constants used as a key: of a dict display, a subscript, or the first argument of
    get/pop/setdefault (a record's field named "missing" is not a status)."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            found |= {id(k) for k in node.keys if k is not None}
        elif isinstance(node, ast.Subscript):
            found.add(id(node.slice))
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
              and node.func.attr in ("get", "pop", "setdefault") and node.args):
            found.add(id(node.args[0]))
    return found


def spelled(source: str) -> list[tuple[int, str]]:
    """(line, literal) of every file name or status value spelled in `source`."""
    tree = ast.parse(source)
    skip, keys = _docstrings(tree), _keys(tree)
    out = []
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Constant) and isinstance(node.value, str)) or id(node) in skip:
            continue
        if (found := NAME.search(node.value)):
            out.append((node.lineno, found.group(0)))
        elif node.value in STATUS_VALUES and id(node) not in keys:
            out.append((node.lineno, node.value))
    return out


def test_a_spelled_name_is_found():
    source = ('"""run.json in a docstring is free"""\n'
              'A = "run.json"\nB = f"no {x}/summary.json"\nC = s == "finished"\n'
              'D = {"missing": []}\nE = r.get("failed")\nF = "running the deck"\n')
    assert spelled(source) == [(2, "run.json"), (3, "summary.json"), (4, "finished")]


def test_file_names_and_statuses_are_spelled_in_rundir_alone():
    bad = [f"{name}:{line} {text!r}" for name, path in modules().items() if name not in OWNERS
           for line, text in spelled(path.read_text())]
    assert not bad, "spell these through mbs.io.rundir:\n" + "\n".join(bad)


SECTIONS = {"bed", "grading", "material", "domain", "contacts", "packing", "flow", "run"}
CONFIG_OWNERS = {"mbs.workflow.config", "mbs.io.records"}


def _names_a_config(node: ast.AST) -> bool:
    """An expression that names a config: config, cfg, stable, self.config, record.config ..."""
    name = node.id if isinstance(node, ast.Name) else (
        node.attr if isinstance(node, ast.Attribute) else "")
    return "config" in name or "cfg" in name or name == "stable"


def raw_config_reads(source: str) -> list[int]:
    """Lines that index a config by a section name (config["flow"], cfg["bed"]["name"])
    rather than through mbs.io.records.Settings."""
    return sorted({node.lineno for node in ast.walk(ast.parse(source))
                   if isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Constant)
                   and node.slice.value in SECTIONS and _names_a_config(node.value)})


def test_a_raw_config_read_is_found():
    assert raw_config_reads('a = config["flow"]["depth"]\nb = Settings(cfg).flow.depth\n'
                            'c = summary.data["bed"]\nd = self.config["run"]\n') == [1, 4]


def test_the_config_is_read_through_its_sections_outside_the_config_module():
    bad = [f"{name}:{line}" for name, path in modules().items() if name not in CONFIG_OWNERS
           for line in raw_config_reads(path.read_text())]
    assert not bad, "read these through mbs.io.records.Settings:\n" + "\n".join(bad)
