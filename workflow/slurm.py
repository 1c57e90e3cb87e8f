"""A sweep on a Slurm cluster: one job-array task per prepared run directory, then a dependent
job that writes the report.

    mbs sweep CONFIG --tau-star ... -o SWEEP --slurm [--submit] [--partition P] [--time T]
                     [--ranks-per-run K] [--nodes N]

prepares the sweep exactly as a local sweep does (sweep.json, the packed bed, every run
directory with its deck), then writes SWEEP/slurm/:

    runs.txt        the run directories, one per line; array task i runs line i + 1
    array.sbatch    the job array: each task holds its run directory's lock and runs its deck on
                    K ranks started by `srun --mpi=pmi2` (Slurm's PMI-2 serves the MPICH of the
                    LAMMPS wheel and of tools/build_lammps.py); a finished run is skipped and an
                    interrupted one resumes from its newest restart file, as locally
    report.sbatch   after the whole array (afterany): sweep.json statuses, then `mbs report`
    jobs.json       the job ids, when submitted

Resubmitting the same command after a time-out or a node failure goes on where the runs stopped.
`mbs status SWEEP` reads the run directories (never their locks) to show what is done.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from mbs.errors import Failed
from mbs.io.files import RecordError, is_plain_name, read_json, refuse_links, write_atomic
from mbs.io.records import RunRecord, read_run, read_sweep, write_record
from mbs.io.rundir import RunDir, State, Status, SweepDir, write_json_atomic

from .progress import RunProgress
from .sweep import directory_lock, execute_runs


RUN_LIST = "runs.txt"
ARRAY_SCRIPT = "array.sbatch"
REPORT_SCRIPT = "report.sbatch"
JOBS_JSON = "jobs.json"
# srun's plugin for the MPICH programs (PMI-2 wire protocol); without it srun would start K
# unconnected singletons of size 1
SRUN = "srun --mpi=pmi2"
MODULE = __name__                # `python -m` target of the batch scripts


# the forms sbatch accepts for --time (man sbatch): minutes, minutes:seconds,
# hours:minutes:seconds, days-hours, days-hours:minutes, days-hours:minutes:seconds
TIME_FORMS = "minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS"
_TIME = re.compile(r"\d+(:\d+){0,2}|\d+-\d+(:\d+){0,2}|(?i:infinite|unlimited)", re.ASCII)
# a partition name (or a comma-separated list of them): no whitespace, quotes or shell syntax
_PARTITION = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+-]*(,[A-Za-z0-9_][A-Za-z0-9_.+-]*)*")
_NODES = re.compile(r"(\d+)(-(\d+))?", re.ASCII)


class SlurmError(ValueError):
    """A value cannot go into a batch script (not in Slurm's grammar, or not writable there)."""


def check_time(text: str) -> str:
    if not _TIME.fullmatch(text):
        raise SlurmError(f"--time {text!r}: not a Slurm time limit ({TIME_FORMS})")
    return text


def check_partition(text: str) -> str:
    if not _PARTITION.fullmatch(text):
        raise SlurmError(f"--partition {text!r}: not a Slurm partition name (letters, digits, "
                         "_ . + -, several separated by commas)")
    return text


# sbatch reads a node count as a C int: 2147483648 "is not a valid node count"
MAX_NODES = 2**31 - 1


def check_nodes(text: str) -> str:
    """N or MIN-MAX, each in 1..MAX_NODES (sbatch --nodes)."""
    found = _NODES.fullmatch(text)
    low, high = (int(found.group(1)), int(found.group(3) or found.group(1))) if found else (0, 0)
    if low < 1 or high < low or high > MAX_NODES:
        raise SlurmError(f"--nodes {text!r}: give a node count or a range MIN-MAX with "
                         f"1 <= MIN <= MAX <= {MAX_NODES} (sbatch reads a C int)")
    return text


def sbatch_value(value: str, what: str) -> str:
    """`value` quoted for an #SBATCH line (sbatch reads quotes there as a shell does). A control
    character (a newline ends the line: the rest would run as shell) or a backslash (sbatch's
    escape, and Slurm's switch that turns off %-patterns) cannot be written there at all."""
    if any(not ch.isprintable() or ch == "\\" for ch in value):
        raise SlurmError(f"{what} {value!r}: a control character or backslash cannot be written "
                         "into a Slurm batch script; choose another path")
    return shlex.quote(value)


@dataclass(frozen=True)
class SlurmOptions:
    partition: str | None = None
    time: str | None = None          # --time of each array task (and of the report job)
    ranks_per_run: int = 1           # MPI ranks (Slurm tasks) per run
    nodes: str | None = None         # nodes per array task, N or MIN-MAX (default: Slurm's)
    job_name: str = "mbs"

    def __post_init__(self):
        # each value goes into an #SBATCH line as it is: only Slurm's own grammar passes
        if self.partition is not None:
            check_partition(self.partition)
        if self.time is not None:
            check_time(self.time)
        if self.nodes is not None:
            check_nodes(self.nodes)
        if self.ranks_per_run < 1:
            raise SlurmError(f"--ranks-per-run must be >= 1, got {self.ranks_per_run}")
        sbatch_value(self.job_name, "job name")


def check_paths(sweep_dir: Path, workdir: Path | None = None) -> None:
    """Refuse, before anything is written, a sweep directory or submission directory that
    cannot go into a batch script."""
    sbatch_value(str(Path(workdir or os.getcwd()).resolve()), "the current directory")
    sbatch_value(str(Path(sweep_dir).resolve()), "-o")


def _limits(options: SlurmOptions) -> list[str]:
    """The partition and time limit of every job, as sbatch options."""
    return ([f"--partition={options.partition}"] if options.partition else []) + \
        ([f"--time={options.time}"] if options.time else [])


def _array_options(options: SlurmOptions, n_tasks: int) -> list[str]:
    """The job array's own options: one task a run, on ranks_per_run Slurm tasks."""
    return ([f"--array=0-{n_tasks - 1}", f"--ntasks={options.ranks_per_run}"]
            + ([f"--nodes={options.nodes}"] if options.nodes else []))


def _header(options: SlurmOptions, name: str, output: Path, extra: list[str]) -> list[str]:
    # %% : a literal % in the directory (Slurm expands %a, %j, ... in --output)
    folder = str(output.parent).replace("%", "%%")
    lines = ["#!/bin/bash", f"#SBATCH --job-name={sbatch_value(name, 'job name')}",
             f"#SBATCH --output={sbatch_value(folder + '/' + output.name, '-o')}"]
    return lines + [f"#SBATCH {e}" for e in (*_limits(options), *extra)]


def write_scripts(sweep_dir: Path, run_dirs: list[Path], options: SlurmOptions,
                  workdir: Path | None = None) -> dict[str, Path]:
    """Write SWEEP/slurm/{runs.txt, array.sbatch, report.sbatch}; their paths."""
    sweep_dir = Path(sweep_dir)
    workdir = Path(workdir or os.getcwd()).resolve()
    check_paths(sweep_dir, workdir)
    chdir = f"--chdir={sbatch_value(str(workdir), 'the current directory')}"
    out = SweepDir(sweep_dir.resolve()).slurm
    out.mkdir(parents=True, exist_ok=True)
    refuse_links(out)                   # the scripts are written whole, never through a link
    runs = out / RUN_LIST
    write_atomic(runs, "".join(f"{Path(d).resolve()}\n" for d in run_dirs))
    python = shlex.quote(sys.executable)
    k = options.ranks_per_run
    extra = [*_array_options(options, len(run_dirs)), chdir]
    array = _header(options, f"{options.job_name}-runs", out / "task_%a.out", extra) + [
        "set -euo pipefail",
        f"export MBS_MPIRUN={shlex.quote(SRUN)}",
        f"exec {python} -P -m {MODULE} task {shlex.quote(str(runs))} \"$SLURM_ARRAY_TASK_ID\" "
        f"--ranks {k}", ""]
    report = _header(options, f"{options.job_name}-report", out / "report.out",
                     ["--ntasks=1", chdir]) + [
        "set -euo pipefail",
        # the path as the user gave it, from the submission directory: summary.json records it
        f"{python} -P -m {MODULE} finish {shlex.quote(str(sweep_dir))}",
        f"exec {shlex.quote(str(Path(sys.executable).parent / 'mbs'))} report "
        f"{shlex.quote(str(sweep_dir))}", ""]
    paths = {"runs": runs, "array": out / ARRAY_SCRIPT, "report": out / REPORT_SCRIPT}
    write_atomic(paths["array"], "\n".join(array))
    write_atomic(paths["report"], "\n".join(report))
    return paths


SBATCH_TIMEOUT = 120.0              # s: sbatch waits for the controller, but not for ever


class SubmissionFailed(Failed):
    """sbatch is missing or refused a job: a failure of the cluster's (exit 1), in one line with
    sbatch's own message."""


NO_SBATCH = "--submit: sbatch is not on PATH (submit from a Slurm login node, or leave out --submit)"


def _sbatch_run(args: list[str]) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(["sbatch", *args], capture_output=True, text=True,
                              timeout=SBATCH_TIMEOUT)
    except FileNotFoundError:
        raise SubmissionFailed(NO_SBATCH) from None
    except subprocess.TimeoutExpired:
        raise SubmissionFailed(f"sbatch did not answer within {SBATCH_TIMEOUT:g} s") from None


def _said(r: subprocess.CompletedProcess) -> str:
    """sbatch's message, its lines joined into one."""
    lines = [line.strip() for line in (r.stderr or r.stdout or "").splitlines() if line.strip()]
    return "; ".join(lines) or f"exit status {r.returncode}, no message"


def check_submission(options: SlurmOptions, n_tasks: int) -> None:
    """Before anything is packed: sbatch is there and would take the job array as the scripts
    will ask for it (`sbatch --test-only`: the partition, time limit, node and task counts and
    the array's size against the cluster's limits), so a refusal comes before the beds."""
    if shutil.which("sbatch") is None:
        raise SubmissionFailed(NO_SBATCH)
    r = _sbatch_run(["--test-only", f"--job-name={options.job_name}-runs", *_limits(options),
                     *_array_options(options, n_tasks), "--wrap=true"])
    if r.returncode != 0:
        raise SubmissionFailed(f"sbatch refuses the job array (sbatch --test-only), nothing "
                               f"packed: {_said(r)}")


def _sbatch(args: list[str], after: str) -> str:
    """Submit; the job id. `after`: what is done already, for the message if sbatch refuses."""
    r = _sbatch_run(["--parsable", *args])
    if r.returncode != 0:
        raise SubmissionFailed(f"sbatch {' '.join(args)} failed: {_said(r)}; {after}")
    return r.stdout.strip().split(";")[0]


def submit(paths: dict[str, Path]) -> dict[str, str]:
    """Submit the array, then the report after it; the job ids (also in slurm/jobs.json)."""
    folder = paths["array"].parent
    array = _sbatch([str(paths["array"])], f"the runs are prepared and the scripts in {folder}: "
                    "run the same command again, or submit them by hand")
    write_json_atomic(folder / JOBS_JSON, {"array": array})
    report = _sbatch([f"--dependency=afterany:{array}", str(paths["report"])],
                     f"the job array {array} is submitted; submit the report after it by hand: "
                     f"sbatch --dependency=afterany:{array} {paths['report']}")
    jobs = {"array": array, "report": report}
    write_json_atomic(folder / JOBS_JSON, jobs)
    return jobs


# ------------------------------------------------------------------ inside the jobs

def run_task(run_list: Path, index: int, ranks: int) -> int:
    """Array task `index`: run line index + 1 of run_list on `ranks` ranks, holding the run
    directory's lock throughout (a local command or a second task on it stops at once)."""
    run_dir = Path(run_list.read_text().splitlines()[index])
    with directory_lock(run_dir):
        statuses = execute_runs([run_dir], ranks, ranks, retry_failed=False, log_dir=run_dir,
                                label=f"task {index}")
    status = statuses[run_dir]
    print(f"[mbs] {run_dir.name}: {status}", flush=True)
    return 0 if status == Status.FINISHED else 1


def finish(sweep_dir: Path) -> int:
    """The report job, before `mbs report`: bring sweep.json's statuses up to date."""
    sweep = SweepDir(sweep_dir)
    with directory_lock(sweep_dir):
        record = read_sweep(sweep_dir)
        if record is not None and record.to_json():
            runs = tuple(run.with_fields(status=(read_run(sweep.path / run.dir) or RunRecord())
                                         .get("status", run.status))
                         for run in record.get("runs", ()))
            write_record(sweep.record, record.with_fields(runs=runs))
    return 0


# ------------------------------------------------------------------ mbs status

class NotASweep(ValueError):
    """`mbs status` was given a folder that is not a sweep directory it can read."""


def _read_record(path: Path) -> tuple[dict | None, str | None]:
    """(the JSON object in path, None), (None, None) if there is no such file, or (None, why
    it cannot be read)."""
    try:
        data = read_json(path)          # a regular file only (a FIFO is not waited on)
    except FileNotFoundError:
        return None, None
    except (OSError, ValueError) as exc:        # truncated, garbage, not UTF-8, too deep
        return None, str(exc).removeprefix(f"{path}: ")
    return (data, None) if isinstance(data, dict) else (None, "not a JSON object")


def _sweep_runs(sweep_dir: Path) -> list[str]:
    """The run directories sweep.json lists; NotASweep if the folder is not a sweep."""
    sweep = SweepDir(sweep_dir)
    record, problem = _read_record(sweep.record)
    if record is None and problem is None:
        what = (f"a run directory ({RunDir.RECORD}), not a sweep directory"
                if RunDir(sweep_dir).is_run() else "not a sweep directory")
        raise NotASweep(f"{sweep_dir} is {what}: no {SweepDir.RECORD} there")
    runs = record.get("runs") if record is not None else None
    # each run a folder of the sweep: a plain name (not a path out of it)
    if not (isinstance(runs, list) and runs
            and all(isinstance(r, dict) and is_plain_name(r.get("dir")) for r in runs)):
        raise NotASweep(f"{sweep.record}: {problem or 'no list of runs'}; "
                        "not a sweep record mbs status can read")
    return [r["dir"] for r in runs]


def run_states(sweep_dir: Path) -> list[dict]:
    """Each run directory sweep.json lists, in its state from its files alone (no lock is
    taken or tested): done, failed, running (started, not finished), pending (not started),
    corrupt (run.json unreadable), missing (the directory is gone)."""
    sweep_dir = Path(sweep_dir)
    rows = []
    for name in _sweep_runs(sweep_dir):
        sub = sweep_dir / name
        record, problem = _read_record(RunDir(sub).record)
        row = {"run": name, "state": State.PENDING, "steps": 0, "total_steps": 0, "error": None}
        if not sub.is_dir():
            row.update(state=State.MISSING, error="the run directory is gone")
        elif problem:
            row.update(state=State.CORRUPT, error=f"{RunDir.RECORD}: {problem}")
        elif record is not None:
            try:        # a field of the wrong type: this run is corrupt, the others are shown
                record = RunRecord.from_json(record, RunDir.RECORD)
                total = int(record.get("total_steps") or 0)
                status, done = RunProgress(name, sub, total, record.get("dt") or 0.0).state()
            except (TypeError, ValueError) as exc:
                row.update(state=State.CORRUPT, error=str(exc) if isinstance(exc, RecordError)
                           else f"{RunDir.RECORD}: not a run record")
            else:
                row.update(state=State.of(status), steps=done, total_steps=total, error=record.get("error"))
        rows.append(row)
    if all(r["state"] == State.MISSING for r in rows):
        raise NotASweep(f"{sweep_dir}: none of the {len(rows)} run directories {SweepDir.RECORD} "
                        "lists is there")
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog=f"python -m {MODULE}")
    sub = parser.add_subparsers(dest="job", required=True)
    t = sub.add_parser("task")
    t.add_argument("run_list", type=Path)
    t.add_argument("index", type=int)
    t.add_argument("--ranks", type=int, default=1)
    f = sub.add_parser("finish")
    f.add_argument("sweep_dir", type=Path)
    args = parser.parse_args(argv)
    if args.job == "task":
        return run_task(args.run_list, args.index, args.ranks)
    return finish(args.sweep_dir)


if __name__ == "__main__":
    sys.exit(main())
