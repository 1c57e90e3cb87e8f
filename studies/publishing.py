"""What a study's --publish does: the files of its run directory that match its patterns
copied to the page's directory, in place of those an earlier publish left there."""

from __future__ import annotations

import shutil
from pathlib import Path


def publish_set(out_dir: Path, dest: Path, patterns) -> int:
    """Copy the files of out_dir that match the glob patterns to dest, in the same layout, after
    removing those of dest that match them (a published set is one set: the runs of an older
    schedule must not stay beside it; other files in dest are left alone, empty folders
    removed); how many were copied."""
    out_dir, dest = Path(out_dir), Path(dest)
    for pattern in patterns:
        for old in dest.glob(pattern):
            if old.is_file():
                old.unlink()
    for folder in sorted((p for p in dest.glob("**/*") if p.is_dir()), reverse=True):
        if not any(folder.iterdir()):
            folder.rmdir()
    copied = 0
    for pattern in patterns:
        for src in sorted(out_dir.glob(pattern)):
            if src.is_file():
                target = dest / src.relative_to(out_dir)
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, target)
                copied += 1
    return copied
