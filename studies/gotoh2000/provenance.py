"""Which code made a reproduction: the git revisions its runs recorded."""

from __future__ import annotations

from pathlib import Path

from mbs.io.files import RecordError
from mbs.io.records import RunRecord, read_record
from mbs.io.rundir import RunDir, SweepDir

NO_REVISION = "no git revision"     # a run made outside a git checkout
UNREADABLE = f"an unreadable {RunDir.RECORD}"   # a run whose record cannot name its code


def from_one_clean_commit(made_by: dict[str, int]) -> bool:
    """Whether the runs counted by revisions() all come from one clean commit."""
    return len(made_by) == 1 and not any(r in (NO_REVISION, UNREADABLE) or r.endswith("-dirty")
                                         for r in made_by)


def revisions(out_dir: Path) -> dict[str, int]:
    """How many runs of the reproduction each recorded git revision made (a resumed
    reproduction can mix revisions)."""
    counts: dict[str, int] = {}
    for run_json in Path(out_dir).glob(f"**/{SweepDir.RUNS}/{RunDir.RECORD}"):
        try:
            revision = (read_record(run_json, RunRecord) or RunRecord()).git_revision or NO_REVISION
        except RecordError:
            revision = UNREADABLE
        counts[revision] = counts.get(revision, 0) + 1
    return counts


def provenance_text(made_by: dict[str, int]) -> str:
    """'<revision> (N runs)' for each revision, most runs first."""
    return ", ".join(f"{r} ({k} runs)" for r, k in sorted(made_by.items(), key=lambda rk: -rk[1]))



def clean_commit_warning(out_dir: Path, label: str) -> str | None:
    """The warning a publish prints when out_dir's runs do not come from one clean commit, or
    None when they do."""
    made_by = revisions(out_dir)
    if from_one_clean_commit(made_by):
        return None
    return (f"[{label}] warning: these runs do not come from one clean commit "
            f"({provenance_text(made_by)}); rerun from a clean checkout before committing them")
