"""Render LAMMPS (or LIGGGHTS) decks from the Jinja2 templates in inputs/templates/.

The renderer turns a validated config into numbers (steps, contact coefficients, limits) and
hands them to the templates; the templates only format and comment them. A rendered deck is a
plain LAMMPS input with every number spelled out. With engine = "liggghts" the same numbers go
into inputs/templates/liggghts/, a plain LIGGGHTS 3.8 input (docs/liggghts.md).
"""

from __future__ import annotations

import functools
import unicodedata
from collections.abc import Mapping
from pathlib import Path

import jinja2

import mbs
from mbs import engines, physics
from mbs.io.records import ResolvedBed
from mbs.io.rundir import PackDir, RunDir

from .contacts import hooke_history_coefficients, pair_table, type_pair_matrices

INPUTS_DIR = Path(mbs.__file__).parent / "inputs"
TEMPLATES_DIR = INPUTS_DIR / "templates"

# neighbour skin of a one-class bed, in diameters: a whole diameter (the graded beds' rule, the
# smallest one) gives a 6 mm grain 17 neighbours for its ~5 contacts; 0.2-0.5 d is 27-41 % faster
UNIFORM_SKIN = 0.3

SETTLE_SPEED_NOTE = "every grain's KE below ke_tolerance x its own W(d) d"


class DeckTextError(ValueError):
    """A string cannot go into a deck: it could end a comment or a quoted word there."""

    def __init__(self, where: str, reason: str):
        self.where, self.reason = where, reason
        super().__init__(f"{where}: {reason}")


# LAMMPS reads a line ending in '&' together with the next one, keeps reading lines inside
# triple quotes, ends quoted words at ' or ", substitutes $ and cuts a command at #: any of
# these in a config string would let the text after it run as commands.
_DECK_UNSAFE = {'"': "a double quote", "'": "a single quote", "$": "a '$'", "#": "a '#'"}


def deck_text(value: str, where: str) -> str:
    """`value` as it may appear in a deck, or DeckTextError naming `where` (a config key, the
    config path). Every string of every deck goes through here."""
    for char in value:
        if unicodedata.category(char) in ("Cc", "Cf", "Zl", "Zp"):
            reason = f"a control character {char!r}"
        else:
            reason = _DECK_UNSAFE.get(char)
        if reason:
            raise DeckTextError(where, f"{value!r} holds {reason}, which a LAMMPS deck would "
                                "read as input syntax; remove it")
    if value.rstrip().endswith("&"):
        raise DeckTextError(where, f"{value!r} ends in '&', which a LAMMPS deck reads as "
                            "'continued on the next line'; remove it")
    return value


def check_deck_strings(value, where: str) -> None:
    """Every string inside `value` (dicts and lists walked, keys dotted onto `where`)."""
    if isinstance(value, str):
        deck_text(value, where)
    elif isinstance(value, Mapping):
        for key, item in value.items():
            check_deck_strings(item, f"{where}.{key}" if where else str(key))
    elif isinstance(value, (list, tuple)):
        for index, item in enumerate(value):
            check_deck_strings(item, f"{where}[{index}]")


def _finalize(value):
    """Jinja's last step for every {{ ... }}: strings pass deck_text (the context was already
    checked key by key; this catches what templates compute)."""
    return deck_text(value, "deck value") if isinstance(value, str) else value


def _render(context: dict) -> str:
    check_deck_strings({k: v for k, v in context.items() if k != "config_file"}, "")
    deck_text(context["config_file"], "config path")
    return _environment().get_template(context["template"]).render(context)


def _num(value) -> str:
    """A number as LAMMPS will read it: integers plain, floats to 8 significant digits."""
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, int):
        return str(value)
    return f"{value:.8g}"


def deck_ustar(bed: ResolvedBed, tau_star: float) -> float:
    """u* = sqrt(tau* (s-1) g d_m) as the deck spells it (the value LAMMPS really uses)."""
    return float(_num(physics.shear_velocity(tau_star, bed.d_m, s=bed.material.s)))


@functools.lru_cache(maxsize=None)
def _environment() -> jinja2.Environment:
    """One environment per process: its compiled templates are reused by every deck of a sweep
    (compiling them for each deck was 0.3 s of a sweep's start-up)."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES_DIR)),
                             undefined=jinja2.StrictUndefined, trim_blocks=True,
                             lstrip_blocks=True, keep_trailing_newline=True,
                             finalize=_finalize)
    env.filters["num"] = _num
    return env


def steps(duration: float, dt: float) -> int:
    """Whole steps in `duration` (at least one)."""
    return max(1, int(round(duration / dt)))


def neighbour_settings(bed: ResolvedBed) -> dict:
    """LAMMPS's neighbour list of a bed: skin (m), style (multi: per-size bins for a bed whose
    diameters span more than a factor 2) and what the skin is, for the deck's comment."""
    d_min, d_max = bed.d_min, bed.d_max
    graded = len(bed.classes) > 1
    return {"skin": d_min if graded else UNIFORM_SKIN * d_min,
            "skin_note": ("the smallest diameter" if graded
                          else f"{UNIFORM_SKIN:g} of the diameter") + " (bench/PERFORMANCE.md)",
            "neighbor_style": "multi" if d_max / d_min > 2.0 else "bin"}


def run_schedule(bed: ResolvedBed) -> dict:
    """Step counts of a run; spin-up and window are whole numbers of dump intervals so the
    first frame falls exactly at the start of the averaging window."""
    run, dt = bed.run, bed.dt
    dump_steps = steps(run.dump_time, dt)
    spinup_steps = dump_steps * int(round(run.spinup_time / (dump_steps * dt)))
    window_steps = dump_steps * max(1, int(round(run.run_time / (dump_steps * dt))))
    thermo_steps = steps(run.thermo_time or run.dump_time, dt)
    restart_steps = steps(run.restart_time or run.run_time / 4.0, dt)
    # the solved flow's profile, over the window (the log law has no column to write)
    profile_steps = (steps(run.profile_time, dt)
                     if run.profile_time > 0.0 and bed.flow.fluid == "rans" else 0)
    return {"profile_steps": profile_steps,
            "dump_steps": dump_steps, "spinup_steps": spinup_steps, "window_steps": window_steps,
            "total_steps": spinup_steps + window_steps, "thermo_steps": thermo_steps,
            "restart_steps": restart_steps}


def turbulence_interval(bed: ResolvedBed) -> int:
    return bed.flow.turbulence_interval or physics.turbulence_interval(bed.dt)


def _submerged_gravity(material) -> float:
    """g' = g (s - 1) / (s + C_M): gravity on a grain that carries its added mass."""
    return physics.GRAVITY * (material.s - 1.0) / (material.s + material.c_m)


def settle_criterion(bed: ResolvedBed) -> dict:
    """Settling test of the pack deck: every grain's KE / (W d) below packing.ke_tolerance.

    KE / (W d) = v^2 / (2 g' d) with g' = g (s - 1) / (s + C_M) (inertial mass carries the added
    mass), so the tolerance is a grain speed that scales with sqrt(d); the slowest class to come
    to rest decides, not the mean (a mean let still-falling fines through).
    """
    g_sub = _submerged_gravity(bed.material)
    tol = bed.packing.ke_tolerance
    d_min, d_max = bed.d_min, bed.d_max
    return {"g_sub": g_sub, "d_min": d_min, "d_max": d_max,
            "v_min": (2.0 * tol * g_sub * d_min) ** 0.5, "v_max": (2.0 * tol * g_sub * d_max) ** 0.5}


def settle_alike(bed: ResolvedBed) -> dict | None:
    """Settling with every grain falling alike (packing.settle = alike), or None (drag).

    The fix's drag is off and each grain gets a linear damping force -gamma_i v with gamma_i
    proportional to its inertial mass m_i: the terminal speed g' m_i / gamma_i is then one speed
    for every class, so no class arrives after another and the bed does not sort by size. The
    default speed is the smallest class's own quadratic-drag settling velocity (no grain falls
    faster than the slowest did under drag).
    """
    packing, m = bed.packing, bed.material
    if packing.settle != "alike":
        return None
    g_sub = _submerged_gravity(m)
    speed = packing.settle_speed or physics.settling_velocity(
        bed.d_min, s=m.s, cd=m.c_d or physics.DRAG_COEFF)
    rate = g_sub / speed                    # gamma_i / m_i, 1/s
    masses = [c.mass for c in bed.classes]
    return {"speed": speed, "rate": rate, "gamma": rate * masses[0],
            "scales": [mass / masses[0] for mass in masses]}


def template_name(engine_name: str, name: str) -> str:
    """The template of deck `name` (pack.lmp.j2, run.lmp.j2) for an engine."""
    return engines.get(engine_name).template(name)


def _common_context(bed: ResolvedBed, kind: str, name: str, deck_name: str, config_file: str,
                    engine_name: str) -> dict:
    material, dim, report, geometry = bed.material, bed.dimension, bed.stability, bed.box
    template = template_name(engine_name, name)
    classes = [dict(c.as_dict(), mass=c.mass) for c in bed.classes]
    d_max = bed.d_max
    contacts = bed.contacts.as_dict()
    contacts["summary"] = {
        "paper": "one set from the largest grain, absolute dashpots",
        "scaled": "k from the largest grain, dashpots per class pair at a constant damping ratio",
        "hooke_history": "global k_n, k_t, mass-proportional damping",
    }[contacts["mode"]]
    dt_note = ""
    if report.shortened:
        dt_note = f", shortened from {report.dt_requested:.6g} s by dt_policy = shorten"
    return {
        "kind": kind, "template": template, "deck_name": deck_name, "config_file": config_file,
        "mbs_version": mbs.__version__,
        "plugin": engines.get(engine_name).deck_plugin(),
        "colname": engines.get(engine_name).deck_colname(),
        "bed": bed.bed, "classes": classes, "n_classes": len(classes),
        "bottom_type": bed.bottom_type, "bottom": geometry["bottom"],
        "d_m": bed.d_m, "dimension": dim,
        "boundary": "p f p" if dim == 2 else "p p f", "vertical_axis": "y" if dim == 2 else "z",
        "boundary_liggghts": "p fm p" if dim == 2 else "p p fm",
        "bottom_mass": physics.inertial_mass(geometry["bottom"]["d"], s=material.s,
                                             c_m=material.c_m, rho=material.rho),
        "type_pairs": type_pair_matrices(bed.config),
        "top": geometry["top"],
        **neighbour_settings(bed),
        "contacts": contacts, "mu": material.mu, "pairs": pair_table(bed.config),
        "hh": hooke_history_coefficients(bed.config), "stability": report.summary(),
        "dt": bed.dt, "dt_note": dt_note,
        "material": material, "flow": bed.flow, "g": physics.GRAVITY,
        "density": physics.inertial_density(material.s, material.c_m, material.rho),
        "c_d": material.c_d, "alike": None,
        "band": d_max, "turbulence_interval": turbulence_interval(bed),
        "settle": None,           # thermo_steps: each deck's own (run.* only for a run)
        "log_file": engines.get(engine_name).log_file,
    }


def pack_schedule(bed: ResolvedBed) -> dict:
    """Step counts of the settling: a KE check every check_steps, at most max_checks checks."""
    dt, packing = bed.dt, bed.packing
    check_steps = steps(packing.check_time, dt)
    return {"check_steps": check_steps,
            "max_checks": max(1, int(round(packing.max_time / (check_steps * dt))))}


def render_pack(bed: ResolvedBed, config_file: str = "", engine_name: str = "lammps") -> str:
    """The settling deck: reads init.data, writes bed.data."""
    packing = bed.packing
    context = _common_context(bed, "Packing", "pack.lmp.j2", PackDir.DECK, config_file,
                              engine_name)
    schedule = pack_schedule(bed)
    check_steps = schedule["check_steps"]
    context.update({
        "data_file": PackDir.PLACEMENT, "output_file": PackDir.BED,
        "ustar": 0.0, "tau_star": 0.0, "turbulence": "no",
        "ke_tolerance": packing.ke_tolerance, "settle": settle_criterion(bed),
        "alike": settle_alike(bed), **schedule,
    })
    context["thermo_steps"] = check_steps
    if context["alike"]:
        context["c_d"] = 0.0
    return _render(context)


def render_run(bed: ResolvedBed, tau_star: float, config_file: str = "",
               engine_name: str = "lammps") -> str:
    """The transport deck at tau* (on d_m): reads bed.data (or a restart file), dumps, restarts."""
    context = _common_context(bed, "Transport run", "run.lmp.j2", RunDir.DECK, config_file,
                              engine_name)
    context.update(run_schedule(bed))
    context.update({
        "data_file": RunDir.BED, "dump_file": RunDir.DUMP, "restart_pattern": RunDir.RESTARTS,
        "profile_file": RunDir.PROFILE, "tau_star": tau_star,
        "ustar": deck_ustar(bed, tau_star),
        "turbulence": "yes" if bed.flow.turbulence else "no",
    })
    return _render(context)
