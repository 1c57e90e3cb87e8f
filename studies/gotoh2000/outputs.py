"""What a reproduction's sweeps left, as the page reads it: each sweep's analysed runs, its
report's thresholds.json, the flow modes and variants its sweep names say, and the stability
check's answer for the graded bed that the page quotes."""

from __future__ import annotations

from pathlib import Path

from mbs.io.files import read_json

from mbs.io.records import ReproductionRecord, SweepRecord
from mbs.io.rundir import SweepDir
from mbs.post.sweep import SweepRun, load_sweep
from mbs.workflow import config as cfg
from mbs.workflow.bed.box import resolve
from mbs.workflow.render import INPUTS_DIR

from .schedule import FLUID_MODES, GRADED_CONFIG


def json_or_empty(path: Path) -> dict:
    """A JSON object's content, {} where it is missing, unreadable or not an object (read as
    mbs.io.files reads a record: a regular file, no link followed, nesting limited)."""
    try:
        data = read_json(path)
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def load_runs(sweep_dir: Path) -> list[SweepRun]:
    """The sweep's runs by tau* (`mbs report` has already made their summaries current)."""
    if not Path(sweep_dir).is_dir():
        return []
    return load_sweep(Path(sweep_dir), reader="numpy", log=lambda _text: None)[0]


def analysed(runs: list[SweepRun]) -> list[SweepRun]:
    return [r for r in runs if r.summary.ok]


def sweep_modes(record: ReproductionRecord, part: str) -> list[str]:
    """The flow modes of the sweeps named part/<mode>/..., in FLUID_MODES order."""
    found = {n.split("/")[1] for n in record.get("sweeps", {})
             if n.startswith(part + "/") and n.count("/") >= 1}
    return [m for m in FLUID_MODES if m in found]


def variant_mode(name: str) -> str | None:
    """The flow mode in a sweep name part/<mode>/variant (None if it names none)."""
    parts = name.split("/")
    return parts[1] if len(parts) > 2 and parts[1] in FLUID_MODES else None


def graded_alpha_cn(out_dir: Path, mode: str) -> float | None:
    """alpha_cn of the graded sweep of a flow mode's config, as the sweep recorded it."""
    record = SweepRecord.from_json(json_or_empty(SweepDir(Path(out_dir) / "graded" / mode).record))
    return (record.config or {}).get("material", {}).get("alpha_cn")


def sweeps_of(record: ReproductionRecord, part: str) -> list[str]:
    """The names of the reproduction's sweeps under part/ (e.g. choices), sorted."""
    return sorted(n for n in record.get("sweeps", {}) if n.startswith(part + "/"))


def paper_mode_cost() -> tuple[float, float, str, float]:
    """(dt of contact mode paper, dt and mode of the graded config, its smallest diameter): the
    stability check's answer for the graded bed, which the page quotes."""
    path = INPUTS_DIR / GRADED_CONFIG
    graded = resolve(cfg.load(path), str(path))
    paper = resolve(cfg.load(path, ['contacts.mode="paper"', 'contacts.dt_policy="shorten"']),
                    str(path))
    return paper.dt, graded.dt, graded.contacts.mode, graded.d_min


def default_fluid() -> str:
    """The flow mode a config that names none runs (the graded config's, resolved): the mode
    the rate target is set for."""
    path = INPUTS_DIR / GRADED_CONFIG
    return resolve(cfg.load(path), str(path)).flow.fluid
