"""A set of cases (a config, its overrides and one tau*), their estimated cost, and running them
as one ensemble: each case's bed packed in its own directory, every run on the ranks at once,
then `mbs post` on each (which adds the composition over time)."""

from __future__ import annotations

import contextlib
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from mbs import installation
from mbs.io.files import copy_into, no_link_below
from mbs.io.rundir import CASE_SET_RECORD, PackDir, RunDir, Status, SweepDir
from mbs.post import composition_figures
from mbs.post.summary import analyse_run
from mbs.provenance import git_revision
from mbs.workflow import config as cfg
from mbs.io.records import CaseSetRecord, ResolvedBed, read_record, write_record
from mbs.workflow import render
from mbs.workflow.bed.box import PACK_SECONDS_PER_GRAIN, resolve
from mbs.workflow.render import INPUTS_DIR
from mbs.workflow.sweep import WorkflowError, directory_lock, execute_runs, prepare_sweep

from ..gotoh2000.schedule import step_seconds

CASES_JSON = CASE_SET_RECORD    # the set's record: revision, ranks, estimate, wall time
# what a page's directory gets of each run (no dumps, restart files or logs): a few hundred kB
LIGHT_FILES = (RunDir.RECORD, RunDir.SUMMARY, RunDir.CLASSES_CSV, RunDir.COMPOSITION_CSV,
               RunDir.EXCHANGE_FLUX_CSV, *(f"{name}.png" for name in composition_figures.NAMES))
LIGHT_PACK_FILES = (PackDir.RECORD, PackDir.PICTURE)

# Cost of a 3-D step per grain, CPU-seconds, from bench/fluid_cost.py on the segregation bed of
# 716 grains (inputs/sorting/segregation_r1.5_n2.toml, 10 000 steps at tau* 0.2, 1 rank,
# rank-seconds x LAMMPS's CPU use at load 4.4-4.9): rans 1.74-2.18e-7, loglaw 1.98-2.22e-7; the
# two are alike in 3-D (the fluid column is cheap beside the contacts). A 3 s run of the 3 mm
# case at tau*_coarse 0.1 took 1.83e-7 s per grain-step by its loop time at load 2. Taken at the
# largest, rounded up, for both modes; the 2-D figures are the reproduction's (schedule.py).
STEP_SECONDS_3D = 2.3e-7


@dataclass(frozen=True)
class Case:
    name: str
    config: str                     # file under inputs/
    tau_star: float                 # the mixture's Shields number tau*_m
    overrides: tuple[str, ...] = ()
    purpose: str = ""
    directory: str = ""             # the sweep directory under the output (default: name);
                                    # cases that share one share its packed bed

    @property
    def sweep_dir(self) -> str:
        return self.directory or self.name

    def run_dir(self, out_dir: Path) -> Path:
        return SweepDir(Path(out_dir) / self.sweep_dir).run(self.tau_star).path


@dataclass(frozen=True)
class CaseCost:
    name: str
    grains: int
    steps: int
    dimension: int
    fluid: str
    run_seconds: float              # one rank, a core of its own
    pack_seconds: float

    def line(self) -> str:
        return (f"{self.name}: {self.grains} grains, {self.dimension}-D, {self.fluid}, "
                f"{self.steps} steps ~ {self.run_seconds / 60:.1f} min on one rank, packing "
                f"~ {self.pack_seconds / 60:.1f} min")


def inputs_dir() -> Path:
    return INPUTS_DIR


def case_bed(case: Case, extra: tuple[str, ...] = ()) -> ResolvedBed:
    """The case's config (its overrides, then `extra`), checked and resolved."""
    path = inputs_dir() / case.config
    return resolve(cfg.load(path, (*case.overrides, *extra)), str(path))


def case_config(case: Case, extra: tuple[str, ...] = ()) -> dict:
    """The case's config (its overrides, then `extra`), checked, at the stability check's dt."""
    return case_bed(case, extra).config


def case_cost(case: Case, bed: ResolvedBed, packs: bool = True) -> CaseCost:
    """packs: the case packs its bed (the first case of its directory)."""
    grains = bed.n_grains
    steps = render.run_schedule(bed)["total_steps"]
    dim, fluid = bed.dimension, bed.flow.fluid
    per_step = STEP_SECONDS_3D * grains if dim == 3 else step_seconds(fluid, grains)
    return CaseCost(case.name, grains, steps, dim, fluid, per_step * steps,
                    PACK_SECONDS_PER_GRAIN * grains if packs else 0.0)


def ensemble_seconds(costs: list[CaseCost], ranks: int) -> float:
    """Wall seconds of the runs on `ranks` ranks, one rank a run, each run started on the first
    rank free (the longest first), after the beds are packed one by one."""
    free = [0.0] * max(1, ranks)
    for c in sorted(costs, key=lambda c: -c.run_seconds):
        k = free.index(min(free))
        free[k] += c.run_seconds
    return max(free) + sum(c.pack_seconds for c in costs)


def estimate(cases: list[Case], ranks: int, extra: tuple[str, ...] = (),
             say=print, label: str = "sorting") -> tuple[list[CaseCost], float]:
    """Check every case's config and print each case's cost and the total; (costs, seconds)."""
    first = {}
    for c in cases:
        first.setdefault(c.sweep_dir, c.name)
    costs = [case_cost(c, case_bed(c, extra), first[c.sweep_dir] == c.name) for c in cases]
    for c in costs:
        say(f"[{label}] cost of {c.line()}")
    total = ensemble_seconds(costs, ranks)
    say(f"[{label}] estimated total: {total / 60:.1f} min on {ranks} rank(s), packing included "
        "(on cores of their own: a shared machine's load adds to it)")
    return costs, total


def run_cases(cases: list[Case], out_dir: Path, ranks: int, extra: tuple[str, ...] = (),
              say=print, label: str = "sorting") -> dict[str, Path]:
    """Pack and run every case (resumable: finished runs are kept), then post-process each;
    {case name: run directory}. WorkflowError if a run did not finish."""

    out_dir = Path(out_dir)
    configs = {c.name: case_config(c, extra) for c in cases}     # every config checked first
    costs, total = estimate(cases, ranks, extra, say, label)
    started = time.time()
    runs: dict[str, Path] = {}
    groups: dict[str, list[Case]] = {}
    for case in cases:
        groups.setdefault(case.sweep_dir, []).append(case)
    for name, group in groups.items():
        if any(configs[c.name] != configs[group[0].name] for c in group):
            raise WorkflowError(f"cases {', '.join(c.name for c in group)} share the directory "
                                f"{name} but not their config")
    with directory_lock(out_dir, record=CASES_JSON), contextlib.ExitStack() as held:
        for name in groups:
            held.enter_context(directory_lock(out_dir / name))
        for name, group in groups.items():
            prepare_sweep(configs[group[0].name], out_dir / name, [c.tau_star for c in group],
                          str(inputs_dir() / group[0].config), say=say)
            runs.update({c.name: c.run_dir(out_dir) for c in group})
        statuses = execute_runs(list(runs.values()), ranks, 1, False, out_dir, label=label)
        record = read_case_set(out_dir)
        record = record.with_fields(
            cases=[asdict(c) for c in cases], extra_overrides=list(extra), np=ranks,
            git_revision=git_revision(), lammps_version=installation.lammps_version(),
            estimated_seconds=total, estimated={c.name: asdict(c) for c in costs},
            wall_time=record.get("wall_time", 0.0) + time.time() - started)
        write_record(out_dir / CASES_JSON, record)
    failed = [d.name for d, s in statuses.items() if s != Status.FINISHED]
    if failed:
        raise WorkflowError(f"{out_dir}: runs not finished: {', '.join(failed)} (run the same "
                            "command again to resume)")
    for name, run_dir in runs.items():
        summary = analyse_run(run_dir)
        say(f"[{label}] post {name}: " + ("ok" if summary.ok else f"not ok, see {RunDir.SUMMARY}"))
    return runs


def read_case_set(out_dir) -> CaseSetRecord:
    """The set's cases.json in out_dir (an empty record where there is none)."""
    return read_record(Path(out_dir) / CASES_JSON, CaseSetRecord) or CaseSetRecord()


def publish_runs(cases: list[Case], out_dir: Path, dest: Path) -> int:
    """Copy each case's light files (LIGHT_FILES, its bed's LIGHT_PACK_FILES) and the set's
    record from out_dir to dest, in the same layout; how many were copied."""
    out_dir, dest = Path(out_dir), Path(dest)
    wanted = [Path(CASES_JSON)]
    for case in cases:
        run = case.run_dir(out_dir).relative_to(out_dir)
        wanted += [run / name for name in LIGHT_FILES]
        wanted += [Path(case.sweep_dir) / SweepDir.pack_name() / name for name in LIGHT_PACK_FILES]
    copied = 0
    for rel in dict.fromkeys(wanted):
        if (out_dir / rel).is_file() and no_link_below(out_dir / rel, out_dir):
            copy_into(out_dir / rel, dest / rel, dest)
            copied += 1
    return copied
