"""A read-only file system for tests of what a command says when it cannot write: a small tmpfs
mounted, filled, then remounted read-only (as root: a chmod'ed directory blocks nothing there)."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
from pathlib import Path

import pytest


def _mount(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["mount", *args], capture_output=True, text=True, timeout=30)


@contextlib.contextmanager
def small_tmpfs(where: Path, size: str = "2m"):
    """A tmpfs of `size` at `where` while the block runs; the test skips, with the reason, where
    one cannot be mounted (it needs root and mount(8))."""
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a small tmpfs needs root and mount(8)")
    where.mkdir(parents=True, exist_ok=True)
    made = _mount("-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where))
    if made.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {made.stderr.strip()}")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], check=False, timeout=30)


@contextlib.contextmanager
def read_only_tmpfs(where: Path, contents: dict[str, Path] | None = None):
    """A tmpfs at `where` holding copies of `contents` (name -> directory), read-only while the
    block runs; the test skips, with the reason, where a tmpfs cannot be mounted."""
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a read-only tmpfs needs root and mount(8)")
    where.mkdir(parents=True, exist_ok=True)
    made = _mount("-t", "tmpfs", "-o", "size=64m", "tmpfs", str(where))
    if made.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {made.stderr.strip()}")
    try:
        for name, source in (contents or {}).items():
            shutil.copytree(source, where / name)
        frozen = _mount("-o", "remount,ro", str(where))
        if frozen.returncode != 0:
            pytest.skip(f"cannot remount the tmpfs read-only: {frozen.stderr.strip()}")
        yield where
    finally:
        unmounted = subprocess.run(["umount", str(where)], capture_output=True, text=True,
                                   timeout=30)
        assert unmounted.returncode == 0, unmounted.stderr
