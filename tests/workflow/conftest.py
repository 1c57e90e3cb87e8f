"""Fixtures of the workflow tests: the quick config, a packed quick bed, a small tmpfs."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from mbs.workflow import config

from mbs_cli import QUICK, run_mbs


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
    if os.geteuid() != 0 or not shutil.which("mount"):
        pytest.skip("mounting a small tmpfs needs root and mount(8)")
    where = tmp_path / "disk"
    where.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(where)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.strip()}")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], check=False)
