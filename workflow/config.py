"""Bed configs: a TOML file describing one graded bed, its contacts, packing and runs.

A config is read, checked key by key against SCHEMA and completed with defaults (the physics
defaults come from mbs.physics). Every problem is a ConfigError naming the file, the key and
the reason, raised before any LAMMPS work starts; a config with several problems raises one
ConfigError that lists them all (`errors`), so a new config needs one try, not one per key.

All lengths are in metres and all times in seconds (the decks use `units si`).
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from mbs import physics
from mbs.io.files import MAX_NESTING, nesting

from . import grading

CONTACT_MODES = ("paper", "scaled", "hooke_history")
DT_POLICIES = ("refuse", "shorten")
SHELTER_RULES = ("none", "below", "exposed")
SURFACE_RULES = ("packed", "highest", "contact")
FLUID_MODELS = ("loglaw", "rans")
DRAG_RULES = ("frontal", "centre", "volume")
CD_LAWS = ("constant", "newton_stokes")
ROUGHNESS_RULES = ("fraction", "number")
SETTLE_METHODS = ("alike", "drag")
SORTED_SHARES = ("band", "top")
SORTED_ACTIONS = ("warn", "refuse")
PACKING_LAYOUTS = ("mixed", "layered")


def _printable(text: str) -> str:
    """text as it is, or quoted with escapes if it holds a line break or another control
    character (an error message stays one line)."""
    return text if text.isprintable() else repr(text)


class ConfigError(ValueError):
    """A config value is missing, unknown, of the wrong type or out of range.

    source, key and reason are those of the first problem; `errors` holds every problem found
    in the config (this one alone when there was one), each naming its file, key and reason."""

    def __init__(self, source: str, key: str, reason: str):
        # a file name or a key name from the user, escaped as values are: a line break in either
        # would print a line of its own (a forged error)
        self.source, self.key, self.reason = _printable(str(source)), _printable(str(key)), reason
        self.errors: tuple[ConfigError, ...] = (self,)
        super().__init__(f"{self.source}: {self.key}: {reason}")

    @classmethod
    def of(cls, errors: list["ConfigError"]) -> "ConfigError":
        """One error for all of `errors` (their messages one per line)."""
        if len(errors) == 1:
            return errors[0]
        first = errors[0]
        combined = cls(first.source, first.key, first.reason)
        combined.errors = tuple(errors)
        combined.args = ("\n".join(str(e) for e in errors),)
        return combined


@dataclass(frozen=True)
class Key:
    """One config key: its type, its default (None = required) and an extra check."""
    kind: type | tuple[type, ...]
    default: Any = None
    check: Callable[[Any], str | None] | None = None   # returns the reason it is bad, or None
    doc: str = ""


def _one_of(choices) -> Callable[[Any], str | None]:
    def check(value):
        return None if value in choices else f"unknown value {value!r} (allowed: {', '.join(choices)})"
    return check


# LAMMPS reads a seed or a step count as a C int; a larger one stops the deck after the bed is
# packed
C_INT_MAX = 2**31 - 1
SEED_MAX = C_INT_MAX


def _bound(x) -> str:
    return str(x) if isinstance(x, int) else f"{x:g}"


def _within(low, high, why: str, low_open: bool = False, high_open: bool = False,
            zero: bool = False) -> Callable[[Any], str | None]:
    """A check that the value lies in [low, high] (open at either end with low_open, high_open;
    also 0, a key's 'use the default' value, with zero); `why` says where the bounds come
    from."""
    interval = (f"{'(' if low_open else '['}{_bound(low)}, {_bound(high)}{')' if high_open else ']'}")
    shown = f"{'0 or ' if zero else ''}in {interval}"

    def check(value):
        inside = ((low < value if low_open else low <= value)
                  and (value < high if high_open else value <= high))
        return None if inside or (zero and value == 0) else \
            f"must be {shown} ({why}), got {value}"
    check.interval = shown           # keys_markdown shows it
    return check


def _file_name(value) -> str | None:
    """A name that is one plain file-name component: the default output paths are built from it
    (runs/NAME/...), so a '/', '..' or a leading '.' or '-' could put them elsewhere."""
    if value == "" or (value[0] not in ".-" and all(ch.isalnum() or ch in "._+-" for ch in value)):
        return None
    return ("must be a plain file name (letters, digits and . _ + -, not starting with . or -), "
            f"got {value!r}")


def _dimension(value) -> str | None:
    return None if value in (2, 3) else f"must be 2 or 3, got {value}"


_dimension.interval = "2 or 3"


# Ranges of every numeric key: values the model was written for, so that no accepted value can
# drive the workflow's arithmetic, a deck or the fix out of range (a hindrance of 1000 overflows
# (1 - phi)^-n; a 1e308 m box, a 5e-324 s step or a 1e308 kg/m^3 fluid overflow a count, a
# step number or a mass before LAMMPS starts). The quantities derived from several keys (steps,
# grains, cells, bytes) are checked by bed.box.check_derived.
DIAMETER_RANGE = (1.0e-5, 1.0)  # m: 10 um silt to a 1 m boulder
MAX_GRAINS = 10**7              # a bed packs on one rank at ~25 ms a grain: 3 days at 10^7
MAX_CLASSES = 100               # atom types; the contact pairs and the checks grow as n^2
LENGTH_MAX = 100.0              # m, a box side
TIME_MAX = 1.0e5                # s simulated; a run's step count is bounded by a C int too
DT_RANGE = (1.0e-9, 1.0e-2)     # s
DEPTH_MAX = 100.0               # m
KAPPA_RANGE = (0.1, 1.0)
AR_RANGE = (0.0, 30.0)
GRID_RANGE = (0.01, 0.5)        # cell height / smallest diameter; the fix's own maximum is 0.5
HINDRANCE_RANGE = (0.0, 5.0)    # 8 throws the quick bed apart (lost atoms) within 0.01 s
DRAG_COEFF_RANGE = (0.0, 10.0)
MAX_FLUID_CELLS = 1.0e6         # the fix refuses a grid of more cells
PACK_TIME_MAX = 100.0           # s simulated: the shipped beds settle within 1 s

_DIAMETER_WHY = "a grain from 10 um silt to a 1 m boulder"
_DIAMETER = _within(*DIAMETER_RANGE, _DIAMETER_WHY)
_DIAMETER_OR_ZERO = _within(*DIAMETER_RANGE, _DIAMETER_WHY, zero=True)
_GRAINS_WHY = "a bed packs on one rank at ~25 ms a grain"
_CLASSES_WHY = "atom types: the contact pairs grow as n^2"
_BOX_WHY = "a flume's or a reach's box side"
_DT_WHY = "a DEM step"
_TIME_WHY = "simulated time"
_RUN_TIME = _within(0.0, TIME_MAX, _TIME_WHY, low_open=True)
_PACK_WHY = "simulated settling time"
_STEPS_WHY = "steps; LAMMPS reads a step count as a C int"
_STEPS = _within(1, C_INT_MAX, _STEPS_WHY)
_SEED = _within(1, SEED_MAX, "LAMMPS reads a seed as a C int")
# section -> key -> Key. Classes are checked separately (a list of tables).
SCHEMA: dict[str, dict[str, Key]] = {
    "bed": {
        "name": Key(str, "", _file_name, "short name, a plain file name: runs/NAME/ by "
                                         "default (default: the file's stem)"),
        "description": Key(str, "", doc="free text"),
        "classes": Key(list, doc="grain classes, diameters ascending: [{d = m, n = count}, ...] "
                                 "(or give [grading] instead)"),
    },
    # instead of bed.classes: a sieve curve (d + percent_finer) or a lognormal (d16, d50, d84
    # + n_classes); mbs.workflow.grading turns it into classes
    "grading": {
        "d": Key(list, [], None, "sieve sizes, m, ascending (with percent_finer)"),
        "percent_finer": Key(list, [], None, "percent finer than each sieve of grading.d"),
        "basis": Key(str, "mass", _one_of(("mass", "number")),
                     "percent_finer by mass (2-D: taken as area fractions) or by number"),
        "d16": Key(float, 0.0, _DIAMETER_OR_ZERO, "lognormal grading: 16 % finer by mass, m"),
        "d50": Key(float, 0.0, _DIAMETER_OR_ZERO, "lognormal grading: median diameter, m"),
        "d84": Key(float, 0.0, _DIAMETER_OR_ZERO, "lognormal grading: 84 % finer by mass, m"),
        "n_classes": Key(int, 0, _within(1, MAX_CLASSES, _CLASSES_WHY, zero=True),
                         "lognormal grading: number of classes"),
        "spacing": Key(str, "phi", _one_of(("phi", "linear")),
                       "lognormal grading: class intervals equal in phi or in d"),
        "n_grains": Key(int, 0, _within(1, MAX_GRAINS, _GRAINS_WHY, zero=True),
                        "grains in the bed (with [grading])"),
    },
    "material": {
        "rho": Key(float, physics.RHO_WATER,
                   _within(500.0, 2000.0, "a liquid within a factor 2 of water's density: the "
                           "drag and added mass are water's"),
                   "water density, kg/m^3"),
        "s": Key(float, physics.SPECIFIC_GRAVITY,
                 _within(1.0, 25.0, "grains denser than the fluid; quartz 2.65, gold 19.3",
                         low_open=True),
                 "specific gravity sigma/rho"),
        "c_m": Key(float, physics.ADDED_MASS_COEFF,
                   _within(0.0, 2.0, "0.5 for a sphere, 1 for a cylinder"),
                   "added-mass coefficient C_M"),
        "c_d": Key(float, physics.DRAG_COEFF,
                   _within(*DRAG_COEFF_RANGE, "a quadratic drag coefficient, 0.4 for a sphere"),
                   "drag coefficient C_D"),
        "mu": Key(float, physics.FRICTION_COEFF,
                  _within(0.0, 2.0, "Coulomb friction of grains, 0.3-1 for sediment"),
                  "Coulomb friction coefficient"),
        "nu": Key(float, physics.POISSON_RATIO,
                  _within(0.0, 0.5, "an isotropic solid's Poisson ratio is at most 0.5"),
                  "Poisson ratio (k_s = k_n/(2(1+nu)))"),
        "alpha_cn": Key(float, physics.DAMPING_ALPHA_CN,
                        _within(0.0, 10.0, "the paper's 1.3; far above it the dashpot alone "
                                "caps dt", low_open=True),
                        "normal damping as a fraction of 2 sqrt(m k_n)"),
    },
    "domain": {
        "dimension": Key(int, 2, _dimension, "2 (discs in x-y, y up) or 3 (x-y-z, z up)"),
        "length": Key(float, None, _within(0.0, LENGTH_MAX, _BOX_WHY, low_open=True),
                      "streamwise period, m"),
        "width": Key(float, 0.0, _within(0.0, LENGTH_MAX, _BOX_WHY),
                     "spanwise period, m (3-D only)"),
        "bottom_d": Key(float, 0.0, _DIAMETER_OR_ZERO,
                        "diameter of the frozen bottom grains, m (0: the mean diameter d_m; at "
                        "most half the length and width)"),
        "height": Key(float, 0.0, _within(0.0, LENGTH_MAX, _BOX_WHY),
                      "box height, m (0: loose column + 20 largest diameters)"),
    },
    "contacts": {
        "mode": Key(str, "hooke_history", _one_of(CONTACT_MODES),
                    "contact model: paper, scaled or hooke_history"),
        "dt": Key(float, None, _within(*DT_RANGE, _DT_WHY), "time step, s"),
        "constants_dt": Key(float, 0.0, _within(*DT_RANGE, _DT_WHY, zero=True),
                            "step whose T = 20 dt sets the contact constants, s (0: dt)"),
        "dt_policy": Key(str, "refuse", _one_of(DT_POLICIES),
                         "if dt is unstable: refuse (stop with the bound) or shorten"),
        "stability_margin": Key(float, 0.8, _within(0.0, 1.0, "a fraction of the stability "
                                                    "bound", low_open=True),
                                "use at most this fraction of the bound"),
        "tangential_damping": Key(float, 1.0,
                                  _within(0.0, 10.0, "a multiple of the paper's tangential "
                                          "dashpot"),
                                  "tangential dashpot as a multiple of the paper's eta_t (1: the "
                                  "paper; 0: none); it alone caps dt in most beds"),
        "limit_damping": Key(bool, True, None,
                             "normal force clipped at zero, so a dashpot never pulls a "
                             "separating pair together (LAMMPS limit_damping, LIGGGHTS "
                             "limitForce on); false: the spring-dashpot force as it is"),
    },
    "packing": {
        "seed": Key(int, 1, _SEED, "random placement seed"),
        "loose_fraction": Key(float, 0.25,
                              _within(0.0, 0.5, "a random placement of discs jams at 0.547, of "
                                      "spheres at 0.38", low_open=True),
                              "solid fraction of the random placement"),
        "layout": Key(str, "mixed", _one_of(PACKING_LAYOUTS),
                      "mixed: every class placed at random in one loose column; layered: each "
                      "class in a loose column of its own, stacked by size with the finest on "
                      "top (fines over coarse grains: a segregation test's start)"),
        "ke_tolerance": Key(float, 1.0e-4,
                            _within(0.0, 1.0, "1: a grain as fast as falling its own diameter "
                                    "freely", low_open=True),
                            "settled when every grain's KE < this x its own W(d) d"),
        "check_time": Key(float, 0.02, _within(0.0, PACK_TIME_MAX, _PACK_WHY, low_open=True),
                          "simulated time between KE checks, s"),
        "max_time": Key(float, 3.0, _within(0.0, PACK_TIME_MAX, _PACK_WHY, low_open=True),
                        "give up settling after this simulated time, s"),
        "settle": Key(str, "alike", _one_of(SETTLE_METHODS),
                      "alike: the fix's drag off, every grain falls at one terminal speed (linear "
                      "damping proportional to its mass), so the bed does not sort; drag: the "
                      "fix's quadratic drag (fall speed grows as sqrt(d): fines arrive last)"),
        "settle_speed": Key(float, 0.0,
                            _within(0.0, 10.0, "a 1 m boulder sinks in water at ~5 m/s"),
                            "terminal speed of every grain with settle = alike, m/s (0: the "
                            "smallest class's own quadratic-drag settling velocity)"),
        "sorted_share": Key(str, "band", _one_of(SORTED_SHARES),
                            "surface share the sorting check compares with the bulk share: band "
                            "(solid share in the surface band) or top (seen from above)"),
        "sorted_factor": Key(float, 2.0,
                             _within(1.0, 1.0e9, "a factor between two shares; 1e9 flags no "
                                     "class", low_open=True),
                             "a class is sorted if its surface share is off its bulk share by "
                             "more than this factor"),
        "on_sorted": Key(str, "warn", _one_of(SORTED_ACTIONS),
                         "a sorted bed before a run: warn (log) or refuse"),
    },
    "flow": {
        "turbulence": Key(bool, True, None, "Nezu turbulence on/off"),
        "turbulence_interval": Key(int, 0, _within(1, C_INT_MAX, _STEPS_WHY, zero=True),
                                   "steps a draw is held (0: 1/(50 Hz dt))"),
        "shelter": Key(str, "exposed", _one_of(SHELTER_RULES),
                       "sheltering rule of fix mbs_flow: none, below or exposed (drag = centre "
                       "only)"),
        "surface": Key(str, "contact", _one_of(SURFACE_RULES),
                       "y_top of fix mbs_flow: packed (highest centre in the packed bed), "
                       "highest (the paper's literal rule) or contact (highest centre of a "
                       "grain touching another: the bed's grains, a grain in flight touches "
                       "none)"),
        "packed_fraction": Key(float, 0.2,
                               _within(0.0, 1.0, "a solid fraction", low_open=True,
                                       high_open=True),
                               "solid fraction that counts as packed bed (surface = packed)"),
        "surface_every": Key(int, 10, _STEPS, "steps between packed-bed profiles"),
        "seed": Key(int, 1, _SEED, "turbulence seed"),
        "depth": Key(float, physics.FLOW_DEPTH,
                     _within(0.0, DEPTH_MAX, "a river's depth in m", low_open=True),
                     "flow depth h of Nezu's profile, m (above k_s; validity wants >= 10 largest "
                     "diameters)"),
        "kappa": Key(float, physics.KARMAN,
                     _within(*KAPPA_RANGE, "von Karman's constant, measured near 0.4"),
                     "von Karman constant"),
        "ar": Key(float, physics.LOG_LAW_AR,
                  _within(*AR_RANGE, "rough-wall log-law constant, 8.5 for sand roughness"),
                  "rough-wall log-law constant A_r"),
        "roughness": Key(str, "fraction", _one_of(ROUGHNESS_RULES),
                         "k_s of fix mbs_flow: fraction (mean diameter weighted by area in 2-D, "
                         "volume in 3-D, the paper's d_m) or number (number mean)"),
        # rans by default: of the calibration's and the graded reproduction's targets it meets
        # more (results/paper: the hiding ratios, the finer classes' thresholds and tau*_cm,
        # where loglaw meets the calibration band and the 4.47 mm class's detection); loglaw,
        # the paper's model, moves every class by tau*_m 0.04. Over packed random beds (frozen,
        # clear water) the solved fluid is a rough wall's above the crests: U/u* 6.4, 9.0, 11.8
        # (2-D) and 7.8, 10.2, 12.9 (3-D) at 1, 3 and 10 d above the crest envelope with the
        # frontal rule, inside the rough-wall band; the modes differ in what the top row feels
        # (docs/model.md s9)
        "fluid": Key(str, "rans", _one_of(FLUID_MODELS),
                     "mean flow of fix mbs_flow: rans (1-D mixing-length fluid solved from the "
                     "grains, two-way coupled) or loglaw (imposed over y_b, the paper's)"),
        "drag": Key(str, "frontal", _one_of(DRAG_RULES),
                    "drag rule of fix mbs_flow: frontal (integrated over the grain's frontal "
                    "area, the flow at each height), centre (the flow at its centre, with "
                    "shelter) or volume (the flow averaged over its volume)"),
        "phi_max": Key(float, 0.0,
                       _within(0.0, 1.0, "0: the fix's default; else a packed solid fraction",
                               high_open=True),
                       "fluid rans: packed solid fraction of the mixing length (0: the fix's "
                       "default, 0.82 in 2-D, 0.6 in 3-D)"),
        "grid": Key(float, 0.25,
                    _within(*GRID_RANGE, "finer cells resolve nothing more, coarser ones blur "
                            "the bed's solid-fraction profile"),
                    "fluid rans: cell height / smallest diameter"),
        "coupling_every": Key(int, 10, _STEPS, "fluid rans: DEM steps per fluid step"),
        "hindrance": Key(float, 0.0,
                         _within(*HINDRANCE_RANGE, "Richardson-Zaki exponents are 2.4-4.65; "
                                 "a larger one makes the packed bed's drag too stiff for the "
                                 "time step"),
                         "fluid rans: drag factor (1 - phi)^-hindrance (0: the paper's drag)"),
        "cd_law": Key(str, "newton_stokes", _one_of(CD_LAWS),
                      "fluid rans: drag coefficient: constant (material.c_d, the paper's) or "
                      "newton_stokes (0.44 + 24.4/Re_p, Re_p = |w| d / nu: YADE's "
                      "HydroForceEngine)"),
        "lift": Key(float, physics.LIFT_COEFF,
                    _within(0.0, 2.0, "measured lift coefficients of bed grains are 0.1-0.5"),
                    "fluid rans: shear lift coefficient C_L, lift 0.5 rho C_L A2 d^2 (w_top^2 "
                    "- w_bottom^2) (Wiberg & Smith 1985: 0.2; 0: none)"),
        "profile_bottom": Key(bool, True, None,
                              "fluid rans: the frozen bottom counts in the column's solid "
                              "fraction (as YADE's HydroForceEngine counts it)"),
    },
    "run": {
        "spinup_time": Key(float, None, _within(0.0, TIME_MAX, _TIME_WHY),
                           "flow time before averaging, s"),
        "run_time": Key(float, None, _RUN_TIME, "averaging window, s"),
        "dump_time": Key(float, None, _RUN_TIME, "time between dump frames, s"),
        "thermo_time": Key(float, 0.0, _within(0.0, TIME_MAX, _TIME_WHY),
                           "time between thermo rows, s (0: dump_time)"),
        "restart_time": Key(float, 0.0, _within(0.0, TIME_MAX, _TIME_WHY),
                            "time between restart files, s (0: run_time / 4)"),
        "profile_time": Key(float, 0.0, _within(0.0, TIME_MAX, _TIME_WHY),
                            "fluid rans: time between rows of the solved flow's profile over "
                            "the window (each cell's height, U, phi, F_p, nu_t; the run "
                            "directory's fluid profile file), s (0: none)"),
        "replicates": Key(int, 1, _within(1, SEED_MAX, "a replicate's seeds are the "
                                          "config's raised by its number"),
                          "independent beds per tau* in a sweep (packing.seed and flow.seed "
                          "raised by 0 .. N-1)"),
    },
}

CLASS_KEYS = {"d": Key(float, None, _DIAMETER, "diameter, m"),
              "n": Key(int, None, _within(1, MAX_GRAINS, _GRAINS_WHY), "number of grains")}


def _type_name(kind) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    return " or ".join({float: "a number", int: "an integer", str: "a string", bool: "a boolean",
                        list: "an array", dict: "a table"}[k] for k in kinds)


def _check_value(source: str, dotted: str, key: Key, value):
    """The value converted to the key's type; ConfigError if it has the wrong type or range."""
    ok = False
    if key.kind is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if ok:
            value = float(value)
            if not math.isfinite(value):
                raise ConfigError(source, dotted, f"must be finite, got {value}")
    elif key.kind is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    else:
        ok = isinstance(value, key.kind)
    if not ok:
        raise ConfigError(source, dotted,
                          f"expected {_type_name(key.kind)}, got {type(value).__name__} {value!r}")
    if key.check is not None:
        reason = key.check(value)
        if reason:
            raise ConfigError(source, dotted, reason)
    return value


class _Problems:
    """Every ConfigError found in one config, raised together at the end (ConfigError.of)."""

    def __init__(self, source: str):
        self.source = source
        self.errors: list[ConfigError] = []

    def add(self, key: str, reason: str) -> None:
        self.errors.append(ConfigError(self.source, key, reason))

    def attempt(self, check: Callable, *args):
        """check(*args), or BAD with its errors kept."""
        try:
            return check(*args)
        except ConfigError as exc:
            self.errors.extend(exc.errors)
            return BAD

    def raise_any(self) -> None:
        if self.errors:
            raise ConfigError.of(self.errors)


BAD = object()          # a value that failed its check (its error is recorded)


def _check_classes(source: str, raw) -> list[dict]:
    if not raw:
        raise ConfigError(source, "bed.classes", "needs at least one class {d = ..., n = ...}")
    if len(raw) > MAX_CLASSES:
        raise ConfigError(source, "bed.classes", f"{len(raw)} classes, more than {MAX_CLASSES} "
                          f"({_CLASSES_WHY})")
    problems = _Problems(source)
    classes = []
    for index, entry in enumerate(raw):
        where = f"bed.classes[{index}]"
        if not isinstance(entry, dict):
            problems.add(where, f"expected a table {{d = ..., n = ...}}, got {entry!r}")
            continue
        for name in entry:
            if name not in CLASS_KEYS:
                problems.add(f"{where}.{name}", f"unknown key (allowed: {', '.join(CLASS_KEYS)})")
        grain = {}
        for name, key in CLASS_KEYS.items():
            if name not in entry:
                problems.add(f"{where}.{name}", "missing (required)")
                continue
            value = problems.attempt(_check_value, source, f"{where}.{name}", key, entry[name])
            if value is not BAD:
                grain[name] = value
        classes.append(grain)
    for index in range(1, len(classes)):
        d, before = classes[index].get("d"), classes[index - 1].get("d")
        if d is not None and before is not None and d <= before:
            problems.add(f"bed.classes[{index}].d",
                         "diameters must be strictly ascending (class i is atom type i), "
                         f"got {d} after {before}")
    total = sum(c.get("n", 0) for c in classes)
    if total > MAX_GRAINS:
        problems.add("bed.classes", f"{total} grains in all, more than {MAX_GRAINS} "
                     f"({_GRAINS_WHY})")
    problems.raise_any()
    return classes


def validate(raw: dict, source: str = "<config>", unused: tuple[str, ...] = ()) -> dict:
    """A complete config dict (defaults filled in) from a parsed TOML dict; ConfigError (listing
    every problem) if bad. Sections in `unused` are not used by the command: their required keys
    may be missing (the keys given are still checked)."""
    raw = copy.deepcopy(raw)
    problems = _Problems(source)
    for section in raw:
        if section not in SCHEMA:
            problems.add(section, f"unknown section (allowed: {', '.join(SCHEMA)})")
        elif not isinstance(raw[section], dict):
            problems.add(section, f"expected a table [{section}], got {raw[section]!r}")
    config: dict[str, dict] = {}
    # a [grading] that is not a table (reported above) gives no classes and asks for none
    graded = isinstance(raw.get("grading"), dict)
    for section in SCHEMA:
        given = raw.get(section, {})
        config[section] = (_check_section(section, given, graded or "grading" in raw,
                                          section not in unused, problems)
                           if isinstance(given, dict) else {})
    if graded:
        problems.attempt(_fill_graded_classes, raw, config, source)
    for key, reason in [*_consistency_problems(config), *_packing_problems(config)]:
        problems.add(key, reason)
    problems.raise_any()
    return config


def _check_section(section: str, given: dict, graded: bool, required: bool,
                   problems: _Problems) -> dict:
    """The checked keys of one section with defaults filled in; a bad or missing key is left
    out and its problem recorded (a required key only if `required`)."""
    keys = SCHEMA[section]
    for name in given:
        if name not in keys:
            problems.add(f"{section}.{name}",
                         f"unknown key (allowed in [{section}]: {', '.join(keys)})")
    checked = {}
    for name, key in keys.items():
        dotted = f"{section}.{name}"
        if name == "classes":
            if "classes" not in given:
                if not graded:
                    problems.add(dotted, "missing (required, or give [grading])")
                continue
            if not isinstance(given["classes"], list):
                problems.add(dotted, f"expected an array of tables, got {given['classes']!r}")
                continue
            value = problems.attempt(_check_classes, problems.source, given["classes"])
        elif name in given:
            value = problems.attempt(_check_value, problems.source, dotted, key, given[name])
        elif key.default is not None:
            value = key.default
        else:
            if required:
                problems.add(dotted, "missing (required)")
            continue
        if value is not BAD:
            checked[name] = value
    return checked


def _fill_graded_classes(raw: dict, config: dict, source: str) -> None:
    """bed.classes from [grading] when the config gives a grading instead of classes."""
    graded = bool(raw.get("grading", {}).get("d") or raw.get("grading", {}).get("d50"))
    if graded and "classes" in raw.get("bed", {}):
        raise ConfigError(source, "grading", "give either bed.classes or a grading, not both")
    if "classes" not in config["bed"]:
        made = _graded_classes(config, source)
        try:
            config["bed"]["classes"] = _check_classes(source, made)
        except ConfigError as exc:          # a class of the curve's tails out of range
            raise ConfigError.of([ConfigError(source, "grading", f"the classes made from it: "
                                              f"{e.key}: {e.reason}") for e in exc.errors]
                                  ) from None



def _graded_classes(config: dict, source: str) -> list[dict]:
    spec = config["grading"]
    if len(spec) < len(SCHEMA["grading"]):
        raise ConfigError(source, "grading", "has bad keys (above); no classes made from it")
    curve, lognormal = bool(spec["d"]), bool(spec["d50"])
    if curve == lognormal:
        raise ConfigError(source, "grading", "give either d + percent_finer (a sieve curve) or "
                          "d16, d50, d84 + n_classes (a lognormal)")
    if spec["n_grains"] <= 0:
        raise ConfigError(source, "grading.n_grains", "required (> 0): the number of grains")
    if lognormal and (spec["n_classes"] < 1 or not spec["d16"] or not spec["d84"]):
        raise ConfigError(source, "grading", "a lognormal grading needs d16, d50, d84 and "
                          "n_classes >= 1")
    for name in ("d", "percent_finer"):
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in spec[name]):
            raise ConfigError(source, f"grading.{name}", "must be an array of numbers")
        if len(spec[name]) > MAX_CLASSES + 1:
            raise ConfigError(source, f"grading.{name}", f"{len(spec[name])} sieves, more than "
                              f"the {MAX_CLASSES + 1} of {MAX_CLASSES} classes ({_CLASSES_WHY})")
    for index, d in enumerate(spec["d"]):
        reason = _DIAMETER(d)
        if reason:
            raise ConfigError(source, f"grading.d[{index}]", reason)
    try:
        return grading.classes_from_grading(spec, config["domain"].get("dimension", 2))
    except grading.GradingError as exc:
        raise ConfigError(source, exc.key, exc.reason) from None


def roughness_height(config: dict) -> float:
    """k_s of the bed at rest by the flow.roughness rule: d_m (area- or volume-weighted mean)
    or the number mean diameter."""
    if config["flow"]["roughness"] == "number":
        classes = config["bed"]["classes"]
        return sum(c["n"] * c["d"] for c in classes) / sum(c["n"] for c in classes)
    return mean_diameter(config)


# a random placement of spheres jams at a solid fraction of 0.38 (discs: 0.547, the key's range)
LOOSE_FRACTION_MAX_3D = 0.38


def _packing_problems(config: dict) -> list[tuple[str, str]]:
    """(key, reason) of each problem between the packing's keys, the bottom layer's and the
    replicates' seeds; a check whose keys are missing or bad (already reported) is skipped."""
    domain, packing, run, flow = config["domain"], config["packing"], config["run"], config["flow"]
    problems = []
    if domain.get("dimension") == 3 and packing.get("loose_fraction", 0) > LOOSE_FRACTION_MAX_3D:
        problems.append(("packing.loose_fraction", f"{packing['loose_fraction']} is beyond the "
                         f"{LOOSE_FRACTION_MAX_3D} at which a random placement of spheres jams"))
    for side in ("length", "width"):
        if domain.get("bottom_d", 0) > 0.5 * domain.get(side, math.inf) > 0:
            problems.append(("domain.bottom_d", f"{domain['bottom_d']} m is more than half of "
                             f"domain.{side} = {domain[side]} m: fewer than two bottom grains "
                             "a period, no rough bottom"))
    replicates = run.get("replicates", 1)
    for section, seeds in (("packing", packing), ("flow", flow)):
        if "seed" in seeds and seeds["seed"] + replicates - 1 > SEED_MAX:
            problems.append((f"{section}.seed", f"{seeds['seed']} + run.replicates - 1 = "
                             f"{seeds['seed'] + replicates - 1}: the last replicate's seed is "
                             f"beyond {SEED_MAX}"))
    return problems


def _consistency_problems(config: dict) -> list[tuple[str, str]]:
    """(key, reason) of each problem between keys; a check whose keys are missing or bad (already
    reported) is skipped."""
    domain, run, flow = config["domain"], config["run"], config["flow"]
    problems = []
    dimension, width = domain.get("dimension"), domain.get("width")
    if dimension == 3 and width is not None and width <= 0:
        problems.append(("domain.width", "required (> 0) for dimension = 3"))
    if dimension == 2 and width is not None and width > 0:
        problems.append(("domain.width", "only for dimension = 3 (a 2-D bed has no width)"))
    if "dump_time" in run and "run_time" in run and run["dump_time"] > run["run_time"]:
        problems.append(("run.dump_time", f"{run['dump_time']} s is longer than run.run_time = "
                                          f"{run['run_time']} s"))
    classes = config["bed"].get("classes")
    if not classes or any(set(c) != set(CLASS_KEYS) for c in classes) or dimension is None:
        return problems
    d_max = classes[-1]["d"]
    if "length" in domain and domain["length"] < 2 * d_max:
        problems.append(("domain.length", f"{domain['length']} m is shorter than two largest "
                                          f"grains ({2 * d_max} m)"))
    if dimension == 3 and width is not None and 0 < width < 2 * d_max:
        problems.append(("domain.width", f"{width} m is narrower than two largest grains "
                                         f"({2 * d_max} m)"))
    if "depth" in flow and "roughness" in flow:
        k_s = roughness_height(config)
        if flow["depth"] <= k_s:
            problems.append(("flow.depth", f"{flow['depth']} m is not above the bed's roughness "
                                           f"height k_s = {k_s:.4g} m: the log law has no flow "
                                           "there"))
    if flow.get("fluid") == "rans" and "depth" in flow and "grid" in flow:
        cells = flow["depth"] / (flow["grid"] * classes[0]["d"])
        if cells > MAX_FLUID_CELLS:
            problems.append(("flow.grid", f"{flow['grid']} smallest diameters over "
                                          f"flow.depth = {flow['depth']} m is at least "
                                          f"{cells:.3g} fluid cells; the fix takes at most "
                                          f"{MAX_FLUID_CELLS:.0e}"))
    return problems


def _toml_literal(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return f'"{value}"' if isinstance(value, str) else repr(value)


def keys_markdown() -> str:
    """The config keys as a markdown table (`mbs keys`; docs/workflow.md holds this output)."""
    rows = ["| key | type | default | meaning |", "|---|---|---|---|"]
    for section, keys in SCHEMA.items():
        for name, key in keys.items():
            if section == "bed" and name == "classes":
                for cname, ckey in CLASS_KEYS.items():
                    rows.append(f"| `bed.classes[].{cname}` | {_type_name(ckey.kind)} | "
                                f"required | {ckey.doc}; {ckey.check.interval} |")
                continue
            default = "required" if key.default is None else f"`{_toml_literal(key.default)}`"
            interval = getattr(key.check, "interval", None)
            meaning = key.doc.replace('|', '/') + (f"; {interval}" if interval else "")
            rows.append(f"| `{section}.{name}` | {_type_name(key.kind)} | {default} | {meaning} |")
    return "\n".join(rows) + "\n"


def parse_override(text: str) -> tuple[str, str, Any]:
    """'section.key=value' (value one TOML value, bare words taken as strings) -> parts."""
    if "=" not in text or "." not in text.split("=", 1)[0]:
        raise ValueError(f"--set expects section.key=value, got {text!r}")
    dotted, value_text = text.split("=", 1)
    section, name = dotted.strip().split(".", 1)
    value_text = value_text.strip()
    try:
        parsed = tomllib.loads(f"v = {value_text}")
    except tomllib.TOMLDecodeError:
        parsed = None
    if parsed is not None and set(parsed) != {"v"}:
        # TOML after the value (another key, a [table]) would be dropped without a word
        raise ValueError(f"the value must be one TOML value, got {value_text!r} (it also sets "
                         f"{', '.join(k for k in parsed if k != 'v')})")
    if parsed is None and any(c in value_text for c in "\n\r"):
        raise ValueError(f"the value must be one TOML value on one line, got {value_text!r}")
    return section, name, value_text if parsed is None else parsed["v"]


def source_text(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> str:
    """How a config's errors name it: the file, and the --set overrides applied to it."""
    if overrides:
        return f"{path} (with --set {' '.join(map(_printable, overrides))})"
    return str(path)


NESTED = f"nested deeper than {MAX_NESTING} levels of arrays and tables; not a config"


def load(path: str | Path, overrides: list[str] | tuple[str, ...] = (),
         unused: tuple[str, ...] = ()) -> dict:
    """Read, override (['contacts.dt=1e-6', ...]) and validate a config file; `unused`: the
    sections the command does not use (validate)."""
    path = Path(path)
    source = str(path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(source, "-", "file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(source, "-", f"not valid TOML: {exc}") from None
    except RecursionError:              # tomllib parses nested arrays by recursion
        raise ConfigError(source, "-", NESTED) from None
    except UnicodeDecodeError:
        raise ConfigError(source, "-", "not a text file (not valid UTF-8)") from None
    except OSError as exc:
        raise ConfigError(source, "-", f"cannot be read: {exc.strerror or exc}") from None
    if nesting(raw) > MAX_NESTING:
        raise ConfigError(source, "-", NESTED)
    problems = _Problems(source)
    for text in overrides:
        try:
            section, name, value = parse_override(text)
        except ValueError as exc:
            problems.add(_printable(text), str(exc))
            continue
        raw.setdefault(section, {})
        if not isinstance(raw[section], dict):
            problems.add(section, "is not a table")
            continue
        raw[section][name] = value
    problems.raise_any()
    source = source_text(path, overrides)
    config = validate(raw, source, unused)
    if not config["bed"]["name"]:
        reason = _file_name(path.stem) if path.stem else "the file's stem is empty"
        if reason:
            raise ConfigError(source, "bed.name", f"not given, and the file's stem cannot be "
                              f"the name: {reason}")
        config["bed"]["name"] = path.stem
    return config


# ----- derived quantities every consumer needs -----

def class_table(config: dict) -> list[dict]:
    """Classes with their atom type and initial fraction f0: by disc area n d^2 / sum n d^2 in
    2-D, by volume n d^3 / sum n d^3 in 3-D [model.md s6]."""
    classes = config["bed"]["classes"]
    power = config["domain"]["dimension"]
    total = sum(c["n"] * c["d"] ** power for c in classes)
    return [{"type": i + 1, "d": c["d"], "n": c["n"], "f0": c["n"] * c["d"] ** power / total}
            for i, c in enumerate(classes)]


def mean_diameter(config: dict) -> float:
    """d_m = sum f0_i d_i, the reference diameter of tau* [model.md s5-6]."""
    return sum(c["f0"] * c["d"] for c in class_table(config))


def bottom_diameter(config: dict) -> float:
    return config["domain"]["bottom_d"] or mean_diameter(config)


def bottom_type(config: dict) -> int:
    """Atom type of the frozen bottom layer: one past the last class."""
    return len(config["bed"]["classes"]) + 1


def with_values(config: dict, values: dict[str, object]) -> dict:
    """A copy of a config with {"section.key": value, ...} set (the copy shares nothing with
    the config, so the config itself is never changed)."""
    out = copy.deepcopy(config)
    for dotted, value in values.items():
        section, key = dotted.split(".", 1)
        out[section][key] = value
    return out
