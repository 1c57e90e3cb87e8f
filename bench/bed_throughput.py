"""Throughput of the project's graded bed (Table 1, 870 grains) in transport, with the fluid fix
and without it, and the fix's own share of the step.

The measurements, all from the deck `mbs run` renders:
  with fix      the transport run at tau* (after a spin-up that sets the bed moving);
  gravity only  the same deck with fix mbs_flow replaced by fix gravity giving the same submerged
                weight (same contacts, no flow): the bed rests, so this is the engine's floor;
  fix share     from a restart of the moving bed, the same N force evaluations with grains held
                still (no integrator), once with the fix and once with the gravity fix; the
                difference of LAMMPS's "Modify" time (the fixes; the pair time is the same work
                in both and only adds noise) is the fix's cost per step on the real transport
                configuration, reported as a fraction of the step time of the moving run in the
                same flow mode. The held runs are repeated, alternating, and the fastest of each
                kept: the machine is shared.
  moving share  the same from the same restart with the integrator on (the bed goes on moving
                under the fix, coasts under gravity): the Modify difference per step over the
                step time of the moving run with the fix; and once more with the fix's
                `surface highest` (no strip profile of the packed bed), to price that option.
Every run of the fix names its flow mode (`fluid loglaw`, the imposed log law; `fluid rans`, the
1-D fluid solved from the grains), appended to the fix line of the rendered deck, whose own
mode is the config's: a row reads "fluid loglaw" only where the log law ran.
"""

from __future__ import annotations

import re
from pathlib import Path

from mbs import physics
from mbs.io.rundir import RunDir
from mbs.workflow import config as cfg
from mbs.workflow import runner

from bed_cache import cached_pack
from lammps_timing import Timing, run_deck

FIX_LINE = re.compile(r"^fix\s+flow\s+mobile\s+mbs_flow\s.*$", re.M)


def gravity_equivalent(config: dict) -> float:
    """Acceleration that makes fix gravity apply the submerged weight to the inertial mass."""
    m = config["material"]
    return physics.GRAVITY * (m["s"] - 1.0) / (m["s"] + m["c_m"])


def without_fix(deck: str, config: dict) -> str:
    """The deck with fix mbs_flow swapped for fix gravity and its outputs dropped."""
    if not FIX_LINE.search(deck):
        raise RuntimeError("rendered deck has no 'fix flow mobile mbs_flow' line")
    down = "0 -1 0" if config["domain"]["dimension"] == 2 else "0 0 -1"     # the vertical axis
    deck = FIX_LINE.sub(f"fix             flow mobile gravity {gravity_equivalent(config):.9g} vector {down}", deck)
    deck = re.sub(r" f_flow\[\d\]", "", deck)
    deck = re.sub(r" colname (u_fluid|v_fluid|drag_u|drag_v|y_b|k_s|y_top|ustar|n_surf)", "", deck)
    return re.sub(r"colname f_flow\[\d\] ", "", deck)


def bare_deck(deck: str, read: str, steps: int, integrate: bool = True) -> str:
    """The deck's system (styles, fixes, thermo) reading `read` (a read_data or read_restart
    line), then one `run steps`: no segments, dumps, restart files or prints. Without
    `integrate` the grains are held still (no integrator): force evaluations only."""
    lines = []
    for line in deck.splitlines():
        word = line.split()[:1]
        if word and word[0] in ("run", "if", "dump", "dump_modify", "restart", "write_restart",
                                "label", "jump", "print"):
            continue   # also drops the deck's read_data/read_restart choice, made below
        if not integrate and re.match(r"^fix\s+integrate\s", line):
            continue
        lines.append(line)
    text = "\n".join(lines)
    # the data must come before the first command needing a box
    anchor = re.search(r"^(group|pair_style|neighbor)\s", text, re.M)
    text = text[:anchor.start()] + f"{read}\n" + text[anchor.start():]
    return text + f"\nthermo {steps}\nrun {steps}\n"


FLUIDS = ("loglaw", "rans")


def with_keywords(deck: str, keywords: str) -> str:
    """The deck with `keywords` appended to fix mbs_flow's line (the last of a keyword wins)."""
    return FIX_LINE.sub(lambda m: m.group(0) + " " + keywords, deck)


def with_fluid(deck: str, fluid: str) -> str:
    """The deck with fix mbs_flow's mean flow named: `fluid loglaw` or `fluid rans`."""
    return with_keywords(deck, f"fluid {fluid}")


def held_still(deck: str, restart: Path, steps: int) -> str:
    """Force evaluations only: read the moving bed's restart, no integrator, no output."""
    return bare_deck(deck, f"read_restart    {restart}", steps, integrate=False)


def run_bed(config_path: Path, workdir: Path, tau_star: float = 0.3, spinup_time: float = 0.1,
            window_time: float = 0.04, held_steps: int = 5000,
            repeats: int = 3) -> dict[str, Timing]:
    """Timings: with_fix and gravity_only (the transport run as rendered, in the config's mode),
    held_<fluid> and moving_<fluid> for both modes, moving_loglaw_highest, held_gravity and
    moving_gravity."""
    overrides = [f"run.spinup_time={spinup_time}", f"run.run_time={window_time}",
                 f"run.restart_time={spinup_time}", f"run.dump_time={window_time / 4}"]
    config = cfg.load(config_path, overrides)
    # packed once per config (the run section does not change the bed), cached
    pack_dir = cached_pack(cfg.load(config_path), str(config_path), say=lambda text: None)

    results: dict[str, Timing] = {}
    fix_dir = workdir / "with_fix"
    runner.prepare_run(config, fix_dir, tau_star, pack_dir, str(config_path))
    deck = (fix_dir / RunDir.DECK).read_text()
    results["with_fix"] = run_deck(deck, fix_dir)

    gravity_dir = workdir / "gravity_only"
    gravity_dir.mkdir(parents=True, exist_ok=True)
    (gravity_dir / RunDir.BED).write_text((fix_dir / RunDir.BED).read_text())
    results["gravity_only"] = run_deck(without_fix(deck, config), gravity_dir)

    moving = moving_restart(workdir)
    read = f"read_restart    {moving}"
    held = {"held_gravity": held_still(without_fix(deck, config), moving, held_steps),
            "moving_gravity": bare_deck(without_fix(deck, config), read, held_steps),
            "moving_loglaw_highest": bare_deck(with_keywords(deck, "fluid loglaw surface highest"),
                                               read, held_steps)}
    for fluid in FLUIDS:
        held[f"held_{fluid}"] = held_still(with_fluid(deck, fluid), moving, held_steps)
        held[f"moving_{fluid}"] = bare_deck(with_fluid(deck, fluid), read, held_steps)
    for _ in range(repeats):
        for name, text in held.items():
            timing = run_deck(text, workdir / name)
            if name not in results or modify_time(timing) < modify_time(results[name]):
                results[name] = timing
    return results


def moving_restart(workdir: Path) -> Path:
    """The restart file of the moving bed written by run_bed(..., workdir) (end of the spin-up)."""
    restarts = RunDir(workdir / "with_fix").restart_files()
    if not restarts:
        raise RuntimeError(f"no restart file in {workdir / 'with_fix'}: run run_bed first")
    return restarts[-1][1].resolve()


def modify_time(timing: Timing) -> float:
    """Seconds of the run spent in fixes (LAMMPS's Modify section)."""
    return timing.loop_time * timing.sections.get("Modify", 0.0) / 100.0


def fix_share(results: dict[str, Timing], kind: str = "held", variant: str = "loglaw") -> float:
    """Fix cost per step on the moving bed / step time of the moving run of `variant` ("loglaw",
    "rans", or "loglaw_highest": the log law with `surface highest`). kind "held": the held-bed
    difference; "moving": the moving-bed difference."""
    fix, gravity = results[f"{kind}_{variant}"], results[f"{kind}_gravity"]
    per_step = modify_time(fix) / fix.steps - modify_time(gravity) / gravity.steps
    base = results[f"moving_{variant}"]
    return per_step / (base.loop_time / base.steps)


def rans_over_loglaw(results: dict[str, Timing]) -> float:
    """A moving `fluid rans` step over a moving `fluid loglaw` step, from the same restart."""
    rans, loglaw = results["moving_rans"], results["moving_loglaw"]
    return (rans.loop_time / rans.steps) / (loglaw.loop_time / loglaw.steps)
