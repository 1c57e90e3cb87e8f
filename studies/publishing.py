"""What a study's --publish does: the files of its run directory that match its patterns
copied to the page's directory, in place of those an earlier publish left there, never through
a symbolic link (a link would bring another folder's files in, or write outside the page's)."""

from __future__ import annotations

from pathlib import Path

from mbs.io.files import copy_into, no_link_below
from mbs.io.rundir import check_folder


def publish_set(out_dir: Path, dest: Path, patterns, record: str) -> int:
    """Copy the files of out_dir that match the glob patterns to dest, in the same layout, after
    removing those of dest that match them (a published set is one set: the runs of an older
    schedule must not stay beside it; other files in dest are left alone, empty folders
    removed); how many were copied. dest must be a folder of the study's kind (its `record`) or
    of none."""
    out_dir, dest = Path(out_dir), Path(dest)
    check_folder(dest, record, "--publish")
    for pattern in patterns:
        for old in dest.glob(pattern):
            if old.is_file() and no_link_below(old, dest):
                old.unlink()
    for folder in sorted((p for p in dest.glob("**/*") if p.is_dir() and not p.is_symlink()),
                         reverse=True):
        if not any(folder.iterdir()):
            folder.rmdir()
    copied = 0
    for pattern in patterns:
        for src in sorted(out_dir.glob(pattern)):
            if src.is_file() and no_link_below(src, out_dir):    # no file a link brings in
                copy_into(src, dest / src.relative_to(out_dir), dest)
                copied += 1
    return copied
