"""The checkout's layout: nothing at the top level shadows the installed package, and the README's
layout table names folders that exist and every top-level folder of the tree; the provenance
check watches the files the Makefile installs."""

from __future__ import annotations

import re
from pathlib import Path

import mbs
from mbs.provenance import PACKAGE_SOURCES

REPO = Path(__file__).resolve().parents[1]


def test_no_top_level_package_shadows_the_installed_one():
    assert not (REPO / "mbs").exists()
    assert Path(mbs.__file__).resolve().parent != REPO / "mbs"
    for folder in ("workflow", "post", "studies", "commands"):    # the installed mapping
        assert (Path(mbs.__file__).parent / folder).is_dir(), folder


def test_the_readme_layout_table_matches_the_tree():
    # the README is short: the two commands and the worked example's figure come first
    text = (REPO / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    assert text.index("make demo") < text.index("![") < text.index("## Layout")
    layout = text[text.index("## Layout"):]
    table = layout[:layout.index("\n## ")]
    named = re.findall(r"^\| `([^`]+)` \|", table, flags=re.M)
    missing = [p for p in named if not (REPO / p.rstrip("/")).exists()]
    assert not missing, f"README layout names missing paths: {missing}"
    tops = {p.split("/")[0] for p in named}
    # the tracked top-level folders (hidden ones and build outputs aside)
    folders = {p.name for p in REPO.iterdir() if p.is_dir() and not p.name.startswith(".")
               and p.name not in ("build", "runs", "demo-output", "__pycache__")}
    assert folders <= tops, f"top-level folders missing from the README layout: {folders - tops}"


def test_one_engine_error_and_no_engine_derives_from_another():
    from mbs import engines
    from mbs.engines.lammps import LammpsError
    from mbs.engines.liggghts import LiggghtsError
    assert issubclass(LammpsError, engines.EngineError) and issubclass(LiggghtsError, engines.EngineError)
    assert not issubclass(LiggghtsError, LammpsError)
    assert {engines.get(name).name for name in engines.ENGINES} == set(engines.ENGINES)
    assert engines.get(None) is engines.get("lammps")         # a run.json without an engine key


def test_provenance_watches_what_the_makefile_installs():
    # a run is '-dirty' when one of these is newer than the install; make reinstalls on the same
    text = (REPO / "Makefile").read_text()
    line = re.search(r"^SOURCES := (.*?)\$\(shell find (.*?) -type f", text, flags=re.M | re.S)
    makefile = set(line.group(1).split()) | set(line.group(2).split())
    assert set(PACKAGE_SOURCES) == makefile


def test_the_licence_and_the_citation_are_the_packages():
    assert "GNU GENERAL PUBLIC LICENSE\n                       Version 2, June 1991" in (
        REPO / "LICENSE").read_text()
    assert 'license = { text = "GPL-2.0-only" }' in (REPO / "pyproject.toml").read_text()
    citation = (REPO / "CITATION.cff").read_text()
    assert "license: GPL-2.0-only" in citation
    assert "Movable-bed simulator for fractional transport of graded sediment" in citation
    # the README points at the reproduction instead of quoting its numbers
    assert "results/paper/REPRODUCTION.md" in (REPO / "README.md").read_text()
