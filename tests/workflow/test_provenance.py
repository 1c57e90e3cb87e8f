"""The revision a run records names the code that ran: a checkout whose sources changed after
the package was installed is not that revision's code, so it is recorded as '-dirty'."""

import subprocess

import pytest

from mbs.workflow import runner


def _checkout_clean() -> bool:
    out = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                         cwd=runner.Path(__file__).parent, capture_output=True, text=True)
    return out.returncode == 0 and not out.stdout.strip()


def test_sources_newer_than_the_install_make_the_revision_dirty(monkeypatch):
    revision = runner.git_revision()
    if revision is None:
        pytest.skip("the package was not installed from a git checkout")
    monkeypatch.setattr(runner, "_install_time", lambda: 0.0)   # installed before every file
    assert runner.git_revision().endswith("-dirty")


def test_a_clean_checkout_installed_after_its_sources_is_its_revision(monkeypatch):
    if runner.git_revision() is None or not _checkout_clean():
        pytest.skip("not a clean git checkout")
    monkeypatch.setattr(runner, "_install_time", lambda: float("inf"))
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=runner.Path(__file__).parent,
                          capture_output=True, text=True).stdout.strip()
    assert runner.git_revision() == head


def test_a_reproduction_is_from_one_clean_commit_only_if_every_run_says_so():
    from mbs.workflow.studies.gotoh2000.provenance import NO_REVISION, from_one_clean_commit
    assert from_one_clean_commit({"a1": 30})
    assert not from_one_clean_commit({"a1": 29, "b2": 1})       # a resumed run on new code
    assert not from_one_clean_commit({"a1-dirty": 30})
    assert not from_one_clean_commit({NO_REVISION: 30})
    assert not from_one_clean_commit({})
