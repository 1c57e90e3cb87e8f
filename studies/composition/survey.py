"""The packing survey: how much sand in the bed puts how much at its surface. One bed is packed
at each of the schedule's bulk sand fractions, as the study packs its own beds, and its surface
sand fraction F_s measured (beds.py); the bulk fraction of each target F_s is read off the
measured curve, made non-decreasing (pool-adjacent-violators: where a bed with more sand shows
less, the two are pooled) and interpolated linearly from (0, 0), a bed without sand."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs.workflow import config as cfg
from mbs.workflow.render import INPUTS_DIR
from mbs.workflow.sweep import WorkflowError, ensure_pack

from .beds import packed_surface
from .schedule import CONFIG, SURVEY_SEED_OFFSET, Schedule, bed_overrides, sand_count

SURVEY_DIR = "survey"


def survey_name(bulk: float) -> str:
    return f"bulk_{bulk:g}"


def survey_configs(schedule: Schedule) -> list[tuple[float, int, dict]]:
    """(bulk fraction, sand grains, config) of each survey bed, seeds apart from the study's."""
    out = []
    for k, bulk in enumerate(schedule.survey):
        n_sand = sand_count(schedule, bulk)
        overrides = bed_overrides(schedule, n_sand, SURVEY_SEED_OFFSET + k, replicates=1)
        out.append((bulk, n_sand, cfg.load(INPUTS_DIR / CONFIG, overrides)))
    return out


def run_survey(schedule: Schedule, out_dir: Path, say=print) -> list[dict]:
    """Pack the survey's beds under out_dir/survey (a finished one is kept) and measure them;
    a dict a bed: its bulk sand fraction (sand_bulk), n_sand and its PackedSurface's fields."""
    out_dir = Path(out_dir)
    found = []
    for bulk, n_sand, config in survey_configs(schedule):
        pack_dir = out_dir / SURVEY_DIR / survey_name(bulk)
        ensure_pack(config, pack_dir, str(INPUTS_DIR / CONFIG), say=say)
        surface = packed_surface(pack_dir, out_dir)
        say(f"[composition] survey: bulk sand {bulk:g} ({n_sand} grains) -> F_s {surface.f_s:.3f}")
        found.append({"sand_bulk": bulk, "n_sand": n_sand, **surface.as_dict()})
    return found


def non_decreasing(values) -> np.ndarray:
    """The least-squares non-decreasing fit of a sequence (pool-adjacent-violators, equal
    weights)."""
    blocks: list[list[float]] = []          # [sum, count]
    for v in values:
        blocks.append([float(v), 1])
        while len(blocks) > 1 and blocks[-2][0] / blocks[-2][1] > blocks[-1][0] / blocks[-1][1]:
            total, count = blocks.pop()
            blocks[-1][0] += total
            blocks[-1][1] += count
    return np.array([total / count for total, count in blocks for _ in range(int(count))])


def bulk_for(points: list[tuple[float, float]], target: float) -> float:
    """The bulk sand fraction that gives the surface sand fraction `target`, from the survey's
    (bulk, F_s) points and (0, 0); WorkflowError if the survey does not reach the target."""
    if target <= 0:
        return 0.0
    pts = sorted([(0.0, 0.0), *points])
    bulk = np.array([p[0] for p in pts])
    f_s = non_decreasing([p[1] for p in pts])
    if target > f_s[-1]:
        raise WorkflowError(f"the packing survey's beds reach F_s {f_s[-1]:.3f} at most (bulk "
                            f"{bulk[-1]:g}): F_s {target:g} lies beyond them; add larger bulk "
                            "fractions to the schedule's survey")
    # a flat stretch of the fitted curve: its bulk fractions pooled to their mean
    levels, where = np.unique(f_s, return_inverse=True)
    pooled = np.array([bulk[where == k].mean() for k in range(len(levels))])
    return float(np.interp(target, levels, pooled))


def survey_points(survey: list[dict]) -> list[tuple[float, float]]:
    return [(s["sand_bulk"], s["f_s"]) for s in survey]

