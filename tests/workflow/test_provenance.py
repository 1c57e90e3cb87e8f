"""The revision a run records names the code that ran: a checkout whose sources changed after
the package was installed is not that revision's code, so it is recorded as '-dirty'."""

import subprocess
import tomllib
from pathlib import Path

import pytest

from mbs import provenance
from mbs.provenance import PACKAGE_SOURCES
from mbs.studies.gotoh2000.provenance import NO_REVISION, from_one_clean_commit

REPO = Path(__file__).resolve().parents[2]


def _checkout_clean() -> bool:
    out = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                         cwd=Path(__file__).parent, capture_output=True, text=True)
    return out.returncode == 0 and not out.stdout.strip()


def test_sources_newer_than_the_install_make_the_revision_dirty(monkeypatch):
    revision = provenance.git_revision()
    if revision is None:
        pytest.skip("the package was not installed from a git checkout")
    monkeypatch.setattr(provenance, "_install_time", lambda: 0.0)   # installed before every file
    assert provenance.git_revision().endswith("-dirty")


def test_a_clean_checkout_installed_after_its_sources_is_its_revision(monkeypatch):
    if provenance.git_revision() is None or not _checkout_clean():
        pytest.skip("not a clean git checkout")
    monkeypatch.setattr(provenance, "_install_time", lambda: float("inf"))
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                          capture_output=True, text=True).stdout.strip()
    assert provenance.git_revision() == head


def test_every_folder_the_package_installs_is_watched():
    # a changed file in any folder mapped under mbs (studies/ among them) makes the revision dirty
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text())
    mapped = {Path(folder).parts[0] for folder in pyproject["tool"]["scikit-build"]["wheel"]["packages"].values()}
    assert "studies" in mapped and mapped <= set(PACKAGE_SOURCES)
    assert all((REPO / name).exists() for name in PACKAGE_SOURCES)


def test_a_reproduction_is_from_one_clean_commit_only_if_every_run_says_so():
    assert from_one_clean_commit({"a1": 30})
    assert not from_one_clean_commit({"a1": 29, "b2": 1})       # a resumed run on new code
    assert not from_one_clean_commit({"a1-dirty": 30})
    assert not from_one_clean_commit({NO_REVISION: 30})
    assert not from_one_clean_commit({})
