"""Fixtures of the workflow tests: the quick config, a packed quick bed, a small tmpfs."""

from __future__ import annotations

from pathlib import Path

import pytest

from mbs.workflow import config

from mbs_cli import QUICK, run_mbs
from mounts import small_tmpfs


@pytest.fixture(scope="session")
def quick_config() -> dict:
    return config.load(QUICK)


@pytest.fixture(scope="session")
def quick_bed(tmp_path_factory) -> Path:
    """The quick bed packed once per session (a few seconds)."""
    pack_dir = tmp_path_factory.mktemp("quick") / "pack"
    run_mbs("pack", QUICK, "-o", pack_dir)
    return pack_dir


@pytest.fixture
def small_disk(tmp_path):
    """A 2 MiB tmpfs: a quick run fills it in about a simulated second."""
    with small_tmpfs(tmp_path / "disk", "2m") as where:
        yield where
