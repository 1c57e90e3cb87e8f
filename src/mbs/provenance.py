"""Which code a run was made by: the git revision of the checkout the package was installed
from, '-dirty' where the installed code is not that revision's."""

from __future__ import annotations

import subprocess
from importlib import metadata
from pathlib import Path

DISTRIBUTION = "movable-bed-simulator"    # pyproject.toml's project name
# the checkout's files the installed package is built from (the Makefile's SOURCES: a test keeps
# the two equal)
PACKAGE_SOURCES = ("src", "workflow", "post", "studies", "fixes", "inputs", "pyproject.toml",
                   "CMakeLists.txt")


def git_revision() -> str | None:
    """Revision of the source tree this package was installed from (its .venv sits in the
    checkout); '-dirty' if tracked files changed, or if a tracked source file is newer than the
    installed package (the code that runs is not that revision's: reinstall); None if that is not
    a git checkout."""
    here = Path(__file__).resolve()
    checkout = next((p for p in here.parents if (p / ".git").exists()), None)
    if checkout is None:
        return None
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=checkout, capture_output=True,
                              text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=checkout, capture_output=True, text=True, timeout=10).stdout
        tracked = subprocess.run(["git", "ls-files", "-z", "--", *PACKAGE_SOURCES], cwd=checkout,
                                 capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    installed = _install_time()
    stale = installed is not None and any(
        (checkout / name).stat().st_mtime > installed
        for name in tracked.split("\0") if name and (checkout / name).is_file())
    return head.stdout.strip() + ("-dirty" if dirty.strip() or stale else "")


def _install_time() -> float | None:
    """When this package was installed (its dist-info RECORD), None if unknown."""
    try:
        record = next((f for f in metadata.distribution(DISTRIBUTION).files or ()
                       if f.name == "RECORD"), None)
        return Path(record.locate()).stat().st_mtime if record else None
    except (metadata.PackageNotFoundError, OSError):
        return None
