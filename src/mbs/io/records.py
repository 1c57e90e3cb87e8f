"""The records the stages hand each other, as frozen dataclasses: a run's run.json (RunRecord),
a packed bed's pack.json (PackRecord), a sweep's sweep.json (SweepRecord, one SweepEntry per
run), a run's summary.json (Summary, one ClassRate per size class), a study's set of cases
(cases.json, CaseSetRecord) and the paper's reproduction (reproduction.json, ReproductionRecord,
one StudySweep per sweep).

Each reads its file with from_json and writes it with to_json, field for field as the file
holds it: a key the file lacks (a record written before the key existed) stays absent, a key no
field names is kept in `extra`, and the keys keep the order the file gave them (a new key goes
last, as it did when the records were dicts updated in place). Field names are the files' keys,
except where the key is a Python keyword (JSON_NAMES).

from_json checks every field it reads: its type (the field's annotation: a float is a finite
number, an int no bool) and its range or form (RULES: a time step > 0, a status one of
mbs.io.rundir.Status's, a file a plain name inside the record's folder), and says in one line
which file and field are wrong (RecordError).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from .files import RecordError, is_plain_name, read_json, shown
from .rundir import (CASE_SET_RECORD, LOG_FILES, REPRODUCTION_RECORD, PackDir, RunDir, Status,
                     SweepDir, write_json_atomic)
from .validity import SUSPECT, VALID


class _Absent:
    """A key the record's file does not hold."""

    def __repr__(self) -> str:
        return "ABSENT"

    def __bool__(self) -> bool:
        return False


ABSENT: Any = _Absent()


# ---------------------------------------------------------------- what a field may hold

_TYPE_WORDS = {bool: "true or false", int: "an integer", float: "a number", str: "text",
               list: "a list", tuple: "a list", dict: "a table", type(None): "null"}


def _is_number(value) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value))


def _fits(value, hint) -> bool:
    """Whether a value read from JSON has the type `hint` (a field's annotation)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is Any:
        return True
    if origin in (types.UnionType, typing.Union):
        return any(_fits(value, a) for a in args)
    if origin is list:
        return isinstance(value, list) and all(_fits(v, args[0]) for v in value)
    if origin is dict:
        return isinstance(value, dict) and all(_fits(v, args[1]) for v in value.values())
    if hint is float:
        return _is_number(value)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if hint in (list, tuple):           # JSON's arrays; a tuple field holds records read from it
        return isinstance(value, list)
    if isinstance(hint, type) and issubclass(hint, _Record):
        return isinstance(value, dict)
    return isinstance(value, hint)


def _words(hint) -> str:
    """A type as an error names it: 'a number or null', 'a list of text'."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (types.UnionType, typing.Union):
        return " or ".join(_words(a) for a in args)
    if origin is list:
        return f"a list of {_words(args[0]).removeprefix('a ').removeprefix('an ')}s" \
            if args[0] is not str else "a list of text"
    if origin is dict:
        return "a table"
    if isinstance(hint, type) and issubclass(hint, _Record):
        return "a table"
    return _TYPE_WORDS.get(hint, getattr(hint, "__name__", str(hint)))


@dataclass(frozen=True)
class Rule:
    """What a field's value must be beyond its type: `test(value)` true, else RecordError
    '{where}: {key}: {value} is not {what}'. A rule does not judge null (the type does)."""
    test: Any
    what: str

    def __call__(self, value, where: str) -> None:
        if value is not None and not self.test(value):
            raise RecordError(f"{where}: {shown(value)} is not {self.what}")


def at_least(low: float, what: str = "") -> Rule:
    return Rule(lambda v: all(x >= low for x in (v if isinstance(v, list) else [v])),
                what or f"a number >= {low:g}")


def above(low: float, what: str = "") -> Rule:
    return Rule(lambda v: v > low, what or f"a number > {low:g}")


def one_of(values, what: str = "") -> Rule:
    values = tuple(values)
    return Rule(lambda v: v in values, what or f"one of {', '.join(map(str, values))}")


POSITIVE = above(0.0)
NON_NEGATIVE = at_least(0.0)
COUNT = at_least(1, "an integer >= 1")
STEPS = at_least(0, "an integer >= 0")
FRACTION = Rule(lambda v: 0.0 <= v <= 1.0, "a fraction in [0, 1]")
STATUS = one_of([getattr(Status, k) for k in vars(Status) if k.isupper()], "a status ("
                + ", ".join(getattr(Status, k) for k in vars(Status) if k.isupper()) + ")")
ENGINE = one_of(LOG_FILES, f"an engine ({', '.join(LOG_FILES)})")
# a file a record names: a plain name inside the record's own folder (mbs.io.rundir's file())
FILE_NAME = Rule(is_plain_name, "a plain file name inside the record's folder")
# a bed a sweep names: one of its own folders, or the absolute path a --bed was given as
BED_FOLDER = Rule(lambda v: is_plain_name(v) or (v.startswith("/") and "\0" not in v),
                  "a folder of the sweep (a plain name) or an absolute path")


def _check_table(value: dict, where: str, rules: dict) -> None:
    """A table's keys by rules (key -> (type, rule or None)); keys without a rule are free."""
    for key, (hint, rule) in rules.items():
        if key in value:
            item = value[key]
            if not _fits(item, hint):
                raise RecordError(f"{where}.{key}: {shown(item)} is not {_words(hint)}")
            if rule is not None:
                rule(item, f"{where}.{key}")


def _check_classes(value: list, where: str) -> None:
    """run.json's classes: tables {type, d, n, f0}, each class (type, diameter) once."""
    seen_types, seen_d = {}, {}
    for i, c in enumerate(value):
        if not isinstance(c, dict) or "d" not in c:
            raise RecordError(f"{where}: {shown(c)} is not a class {{d, n, ...}}")
        at = f"{where}[{i}]"
        _check_table(c, at, {"d": (float, above(0.0, "a diameter (> 0)")),
                             "type": (int, COUNT), "n": (int, STEPS), "f0": (float, FRACTION)})
        for seen, key in ((seen_types, "type"), (seen_d, "d")):
            if key in c and c[key] in seen:
                raise RecordError(f"{at}.{key}: {shown(c[key])} is {where.split(': ')[-1]}"
                                  f"[{seen[c[key]]}]'s too (a class listed twice)")
            if key in c:
                seen[c[key]] = i


@functools.lru_cache(maxsize=None)
def _hints_of(cls) -> dict:
    return typing.get_type_hints(cls)


@dataclass(frozen=True, kw_only=True)
class _Record:
    """to_json / from_json for a flat record: its fields in declaration order, `extra` after."""
    extra: dict = field(default_factory=dict, repr=False)
    # the keys' order, as read or as set (with_fields); empty: the fields' order
    keys_read: tuple = field(default=(), compare=False, repr=False)

    JSON_NAMES: ClassVar[dict] = {}     # field -> key, where the key is not a Python name
    RULES: ClassVar[dict] = {}          # field -> what its value must be beyond its type
    WHAT: ClassVar[dict] = {}           # field -> how an error names its type, where not plain
    FILE: ClassVar[str] = ""            # the file the record is, for its errors

    @classmethod
    def _fields(cls) -> list[tuple[str, str]]:
        """(field, JSON key) of the record's own fields, in order."""
        return [(f.name, cls.JSON_NAMES.get(f.name, f.name)) for f in dataclasses.fields(cls)
                if f.name not in ("extra", "keys_read")]

    @classmethod
    def _hints(cls) -> dict:
        return _hints_of(cls)

    @classmethod
    def _value_from_json(cls, name: str, value, where: str, key: str):
        """The field's value from its JSON (a nested record read here, named `where`: `key`)."""
        return value

    def _value_to_json(self, name: str, value):
        return value

    @classmethod
    def _checked(cls, name: str, key: str, value, where: str):
        """The value of field `name` read from JSON, its type and rule checked."""
        hint = cls._hints()[name]
        at = f"{where}: {key}"
        if not _fits(value, hint):
            raise RecordError(f"{at}: {shown(value)} is not {cls.WHAT.get(name) or _words(hint)}")
        rule = cls.RULES.get(name)
        if rule is not None:
            rule(value, at)
        return cls._value_from_json(name, value, where, key)

    @classmethod
    def from_json(cls, data: dict, where: str = "", prefix: str = ""):
        """The record of a JSON object, every field checked; RecordError naming `where` (the
        file, default FILE) and the field (after `prefix`, a nested record's place) otherwise."""
        where = where or cls.FILE or cls.__name__
        if not isinstance(data, dict):
            raise RecordError(f"{where}: {prefix.rstrip('.') + ': ' if prefix else ''}"
                              f"{shown(data)} is not a record (a JSON object)")
        known = {key: name for name, key in cls._fields()}
        values = {known[k]: cls._checked(known[k], f"{prefix}{k}", v, where)
                  for k, v in data.items() if k in known}
        extra = {k: v for k, v in data.items() if k not in known}
        return cls(**values, extra=extra, keys_read=tuple(data))

    @classmethod
    def of(cls, parts: dict):
        """The record of `parts`, keyed as the file is, each value already of its field's type
        (a stage's typed parts); the file's keys in the order of `parts`."""
        known = {key: name for name, key in cls._fields()}
        return cls(**{known[k]: v for k, v in parts.items() if k in known},
                   extra={k: v for k, v in parts.items() if k not in known}, keys_read=tuple(parts))

    def to_json(self) -> dict:
        out = {key: self._value_to_json(name, getattr(self, name)) for name, key in self._fields()
               if getattr(self, name) is not ABSENT}
        out.update(self.extra)
        if not self.keys_read:
            return out
        first = {k: out[k] for k in self.keys_read if k in out}
        return {**first, **{k: v for k, v in out.items() if k not in first}}

    def get(self, key: str, default=None):
        """The value of a key (a field's or an extra one), `default` where absent."""
        names = {k: n for n, k in self._fields()}
        value = getattr(self, names[key]) if key in names else self.extra.get(key, ABSENT)
        return default if value is ABSENT else value

    def with_fields(self, **changes):
        """A copy with `changes`: a field's key sets the field, any other key goes to `extra`
        (where a key already there keeps its place); a value ABSENT removes the key."""
        names = {k: n for n, k in self._fields()}
        fields = {names[k]: v for k, v in changes.items() if k in names}
        extra = dict(self.extra)
        for key, value in changes.items():
            if key not in names:
                if value is ABSENT:
                    extra.pop(key, None)
                else:
                    extra[key] = value
        # the keys in the order a dict updated in place would hold them: those there keep
        # their place, a new one (or one removed and set again) goes last
        order = [k for k in self.to_json() if changes.get(k, None) is not ABSENT]
        order += [k for k, v in changes.items() if v is not ABSENT and k not in order]
        return dataclasses.replace(self, **fields, extra=extra, keys_read=tuple(order))

    def number(self, key: str) -> float:
        """A number of the record as a float, NaN where it is missing (None or absent)."""
        value = self.get(key)
        return math.nan if value is None else float(value)


@dataclass(frozen=True, kw_only=True)
class _Outcome(_Record):
    """A record of a job that runs: its status (mbs.io.rundir.Status) and error first."""
    status: str = ABSENT
    error: str | None = ABSENT


def _check_domain(value: dict, where: str) -> None:
    _check_table(value, where, {"length": (float, above(0.0, "a length (> 0)")),
                                "dimension": (int, one_of((2, 3), "2 or 3")),
                                "width": (float | None, NON_NEGATIVE)})


def _check_material(value: dict, where: str) -> None:
    """Every material constant a finite number; s > 1 (the grains sink: s - 1 divides every
    Shields number), the densities and coefficients not negative."""
    for key, item in value.items():
        if not _is_number(item):
            raise RecordError(f"{where}.{key}: {shown(item)} is not a number")
    _check_table(value, where, {"s": (float, above(1.0, "a specific gravity (> 1)")),
                                "rho": (float, POSITIVE), "c_m": (float, NON_NEGATIVE),
                                "c_d": (float, NON_NEGATIVE)})


SHARE_KEYS = ("class", "d", "top", "band", "bulk")


def _check_shares(value: list, where: str) -> None:
    """A bed's surface shares (mbs.workflow.sorting.bed_shares): per class {class, d, top, band,
    bulk}, each share a fraction."""
    for i, entry in enumerate(value):
        missing = [k for k in SHARE_KEYS if k not in entry]
        if missing:
            raise RecordError(f"{where}[{i}]: {shown(entry)} lacks {', '.join(missing)} (a "
                              f"class's shares {{{', '.join(SHARE_KEYS)}}})")
        _check_table(entry, f"{where}[{i}]", {"class": (int, COUNT), "d": (float, POSITIVE),
                                              "top": (float, FRACTION), "band": (float, FRACTION),
                                              "bulk": (float, FRACTION)})


def _check_config(value: dict, where: str) -> None:
    """A config as a record keeps it: each section a table."""
    for key, item in value.items():
        if not isinstance(item, dict):
            raise RecordError(f"{where}.{key}: {shown(item)} is not a table (a config section)")


RANGE_RULES = {"dt": POSITIVE, "dt_requested": POSITIVE, "d_m": POSITIVE, "wall_time": NON_NEGATIVE}


@dataclass(frozen=True, kw_only=True)
class RunRecord(_Outcome):
    """run.json: what a transport run is (its bed, flow, schedule, engine, provenance) and how
    far it got. The status goes running -> finished | failed (mbs.io.rundir.Status)."""
    started: bool = ABSENT              # the engine has run the deck (a resume uses its restarts)
    tau_star: float | None = ABSENT
    ustar: float | None = ABSENT        # m/s, as the deck spells it
    seed: int = ABSENT                  # flow.seed (turbulence)
    d_m: float = ABSENT                 # m
    classes: list = ABSENT              # [{type, d, n, f0}], diameters ascending
    domain: dict = ABSENT               # {length, dimension[, width]}
    dt: float = ABSENT                  # s, the step the run uses
    dt_requested: float = ABSENT        # s, the config's step
    dump_interval: int = ABSENT         # steps
    spinup_time: float = ABSENT         # s
    run_time: float = ABSENT            # s, the averaging window
    spinup_steps: int = ABSENT
    total_steps: int = ABSENT
    thermo_interval: int = ABSENT
    restart_interval: int = ABSENT
    turbulence_interval: int = ABSENT
    material: dict = ABSENT
    contact_mode: str = ABSENT
    stability: str = ABSENT             # the stability check's summary line
    bed_surface_shares: list[dict] = ABSENT
    deck: str = ABSENT
    bed_file: str = ABSENT
    bed_source: str = ABSENT
    bed_pack: dict | None = ABSENT      # the bed's own pack.json provenance
    dump_file: str = ABSENT
    log_file: str = ABSENT
    engine: str = ABSENT
    lammps_version: str | None = ABSENT
    plugin: str | None = ABSENT
    plugin_version: str = ABSENT
    git_revision: str = ABSENT
    wall_time: float = ABSENT           # s, summed over resumes
    config: dict = ABSENT
    config_file: str = ABSENT
    # written as the run goes
    resumed_from: str | None = ABSENT   # the restart file of the last start (None: from the start)
    exit_status: int = ABSENT           # a crashed engine process's return code
    log_tail: list[str] = ABSENT        # a failed run's last log lines
    final_step: int = ABSENT
    validity: str = ABSENT              # valid | suspect (mbs.io.validity)
    validity_reasons: list[str] = ABSENT

    FILE: ClassVar[str] = RunDir.RECORD
    WHAT: ClassVar[dict] = {"classes": "a list of classes"}
    RULES: ClassVar[dict] = {
        **RANGE_RULES, "status": STATUS, "tau_star": at_least(0.0, "a Shields number (>= 0)"),
        "ustar": at_least(0.0, "a shear velocity (>= 0)"), "classes": _check_classes,
        "domain": _check_domain, "material": _check_material, "config": _check_config,
        "dump_interval": COUNT, "thermo_interval": COUNT, "restart_interval": COUNT,
        "turbulence_interval": COUNT, "spinup_steps": STEPS, "total_steps": STEPS,
        "bed_surface_shares": _check_shares,
        "final_step": STEPS, "spinup_time": NON_NEGATIVE, "run_time": NON_NEGATIVE,
        "deck": FILE_NAME, "bed_file": FILE_NAME, "dump_file": FILE_NAME, "log_file": FILE_NAME,
        "resumed_from": FILE_NAME, "engine": ENGINE,
        "validity": one_of((VALID, SUSPECT))}

    @property
    def engine_name(self) -> str:
        """The engine that runs the deck (LAMMPS for a record older than the choice)."""
        return self.engine or "lammps"

    @property
    def log_name(self) -> str:
        return self.log_file or LOG_FILES[self.engine_name]

    @property
    def dimension(self) -> int:
        return (self.domain or {}).get("dimension", 2)

    @property
    def flow(self) -> dict:
        """The run's [flow] config section ({} for a run recorded without one)."""
        return (self.config or {}).get("flow") or {}


@dataclass(frozen=True, kw_only=True)
class PackRecord(_Outcome):
    """pack.json: how a bed was placed and settled, and the settled bed's numbers."""
    seed: int | None = ABSENT           # packing.seed (None: a bed made elsewhere, e.g. imported)
    dt: float = ABSENT
    stability: str = ABSENT
    ke_tolerance: float = ABSENT
    settle: dict = ABSENT               # the settling criterion (render.settle_criterion)
    geometry: dict = ABSENT             # the box and the bottom layer
    data_file: str = ABSENT
    picture: str = ABSENT
    deck: str = ABSENT
    log_file: str = ABSENT
    engine: str = ABSENT
    config: dict = ABSENT
    config_file: str = ABSENT
    # written when the bed has settled
    wall_time: float = ABSENT
    settle_time: float = ABSENT         # s simulated
    settle_steps: int = ABSENT
    ke_per_grain: float = ABSENT
    ke_ratio_max: float = ABSENT
    lammps_version: str | None = ABSENT
    liggghts_version: str | None = ABSENT
    bed: dict = ABSENT                  # surface and thickness (packing.bed_statistics)
    surface_shares: list[dict] = ABSENT  # each class's share of the surface and of the bed

    FILE: ClassVar[str] = PackDir.RECORD
    RULES: ClassVar[dict] = {
        **RANGE_RULES, "status": STATUS, "ke_tolerance": NON_NEGATIVE, "config": _check_config,
        "settle_time": NON_NEGATIVE, "settle_steps": STEPS, "data_file": FILE_NAME,
        "surface_shares": _check_shares,
        "picture": FILE_NAME, "deck": FILE_NAME, "log_file": FILE_NAME, "engine": ENGINE}

    @property
    def engine_name(self) -> str:
        return self.engine or "lammps"


@dataclass(frozen=True, kw_only=True)
class SweepEntry(_Record):
    """One run of sweep.json: its tau*, replicate, directory name and last known status."""
    tau_star: float = ABSENT
    replicate: int = ABSENT
    dir: str = ABSENT
    status: str = ABSENT

    RULES: ClassVar[dict] = {"tau_star": at_least(0.0, "a Shields number (>= 0)"),
                             "replicate": COUNT, "dir": FILE_NAME, "status": STATUS}


@dataclass(frozen=True, kw_only=True)
class SweepRecord(_Record):
    """sweep.json: the sweep's config, its tau* and beds, and each run's status."""
    config: dict = ABSENT
    config_file: str = ABSENT
    tau_star: list[float] = ABSENT
    engine: str = ABSENT
    pack_dir: str = ABSENT
    pack_dirs: list[str] = ABSENT
    replicates: int = ABSENT
    runs: tuple = ABSENT                # SweepEntry

    FILE: ClassVar[str] = SweepDir.RECORD
    WHAT: ClassVar[dict] = {"tau_star": "a list of Shields numbers", "runs": "a list of runs"}
    RULES: ClassVar[dict] = {
        "config": _check_config, "tau_star": at_least(0.0, "a list of Shields numbers (>= 0)"),
        "engine": ENGINE, "pack_dir": BED_FOLDER,
        "pack_dirs": Rule(lambda v: all(BED_FOLDER.test(p) for p in v), BED_FOLDER.what),
        "replicates": COUNT}

    @classmethod
    def _value_from_json(cls, name: str, value, where: str, key: str):
        if name == "runs":
            return tuple(SweepEntry.from_json(r, where, f"{key}[{i}].")
                         for i, r in enumerate(value))
        return value

    def _value_to_json(self, name: str, value):
        if name == "runs":
            return [r.to_json() if isinstance(r, SweepEntry) else r for r in value]
        return value


@dataclass(frozen=True, kw_only=True)
class ClassRate(_Record):
    """One size class of summary.json: its grains, Shields number and transport rate over the
    steady window (None where it could not be measured; summary.json's `missing` says why)."""
    index: int = ABSENT                 # 1-based class number ("class" in the file)
    type: int = ABSENT
    d: float = ABSENT                   # m
    d_over_dm: float = ABSENT
    f0: float = ABSENT
    n_run: int = ABSENT                 # grains the run was built with
    tau_star_i: float | None = ABSENT
    n_grains: int = ABSENT              # grains of the class in the dump
    q: float | None = ABSENT            # m^2/s
    q_se: float | None = ABSENT
    q_star: float | None = ABSENT
    q_star_se: float | None = ABSENT
    q_star_detection: float | None = ABSENT
    n_blocks: int | None = ABSENT

    JSON_NAMES: ClassVar[dict] = {"index": "class"}
    RULES: ClassVar[dict] = {"index": COUNT, "type": COUNT, "d": POSITIVE, "d_over_dm": POSITIVE,
                             "f0": FRACTION, "n_run": STEPS, "n_grains": STEPS,
                             "tau_star_i": NON_NEGATIVE, "q_se": NON_NEGATIVE,
                             "q_star_se": NON_NEGATIVE, "n_blocks": STEPS}


@dataclass(frozen=True, kw_only=True)
class MixtureRate(_Record):
    """summary.json's `total`: the mixture's transport over the steady window."""
    q: float | None = ABSENT
    q_se: float | None = ABSENT
    q_star: float | None = ABSENT
    q_star_se: float | None = ABSENT
    n_blocks: int | None = ABSENT
    q_star_detection: float | None = ABSENT

    RULES: ClassVar[dict] = {"q_se": NON_NEGATIVE, "q_star_se": NON_NEGATIVE, "n_blocks": STEPS}


def _check_missing(value: list, where: str) -> None:
    """summary.json's missing: each entry a table {quantity, reason} of text."""
    for i, entry in enumerate(value):
        if not (isinstance(entry, dict) and isinstance(entry.get("quantity"), str)
                and isinstance(entry.get("reason"), str)):
            raise RecordError(f"{where}[{i}]: {shown(entry)} is not a table {{quantity, reason}} "
                              "of text")


@dataclass(frozen=True, kw_only=True)
class Summary(_Record):
    """summary.json: a run analysed by `mbs post`. A number that could not be computed is None,
    with the reason in `missing`; `ok` is false when the run's numbers are not a result."""
    run_dir: str = ABSENT
    ok: bool = ABSENT
    missing: list = ABSENT              # [{quantity, reason}]
    messages: list[str] = ABSENT
    status: str = ABSENT                # run.json's
    tau_star: float | None = ABSENT
    ustar: float | None = ABSENT
    d_m: float = ABSENT
    seed: int | None = ABSENT
    reader: str = ABSENT
    classes: tuple = ABSENT             # ClassRate
    n_frames: int = ABSENT
    dump_truncated: bool = ABSENT
    length: float = ABSENT
    dimension: int = ABSENT
    width: float | None = ABSENT
    bed: dict = ABSENT                  # bed levels: initial, final, the flow's over the window
    dump_checks: dict = ABSENT
    validity: dict = ABSENT
    window: dict = ABSENT               # the steady window (post/steady.py)
    total: MixtureRate | None = ABSENT
    exchange_layer: dict = ABSENT
    composition: dict | None = ABSENT
    profiles: dict = ABSENT
    surface: dict = ABSENT
    files: list[str] = ABSENT

    FILE: ClassVar[str] = RunDir.SUMMARY
    WHAT: ClassVar[dict] = {"classes": "a list of classes"}
    RULES: ClassVar[dict] = {
        "missing": _check_missing, "status": STATUS, "tau_star": NON_NEGATIVE,
        "ustar": NON_NEGATIVE, "d_m": POSITIVE, "n_frames": STEPS, "length": POSITIVE,
        "dimension": one_of((2, 3), "2 or 3"), "width": NON_NEGATIVE,
        "files": Rule(lambda v: all(is_plain_name(f) for f in v), FILE_NAME.what)}

    @classmethod
    def _value_from_json(cls, name: str, value, where: str, key: str):
        if name == "classes":
            return tuple(ClassRate.from_json(c, where, f"{key}[{i}].")
                         for i, c in enumerate(value))
        if name == "total" and isinstance(value, dict):
            return MixtureRate.from_json(value, where, f"{key}.")
        return value

    def _value_to_json(self, name: str, value):
        if name == "classes":
            return [c.to_json() for c in value]
        if name == "total" and isinstance(value, MixtureRate):
            return value.to_json()
        return value

    @property
    def n_classes(self) -> int:
        return len(self.classes or ())

    def unreadable(self) -> str | None:
        """Why the run could not be analysed at all (run.json missing or garbled), or None."""
        return next((m["reason"] for m in self.missing or [] if m.get("quantity") == "everything"),
                    None)


@dataclass(frozen=True, kw_only=True)
class CaseSetRecord(_Record):
    """cases.json of a set of study cases (studies/sorting): the cases, the overrides every case
    ran with, the ranks, the revision and LAMMPS of the runs, the cost estimate printed before
    them and the wall time they took (summed over resumes)."""
    cases: list[dict] = ABSENT          # each case as a dict of its fields
    extra_overrides: list[str] = ABSENT  # `--set` items added to every case
    np: int = ABSENT
    git_revision: str | None = ABSENT
    lammps_version: str | None = ABSENT
    estimated_seconds: float = ABSENT
    estimated: dict = ABSENT            # case name -> its estimated cost
    wall_time: float = ABSENT           # s

    FILE: ClassVar[str] = CASE_SET_RECORD
    RULES: ClassVar[dict] = {"np": COUNT, "estimated_seconds": NON_NEGATIVE,
                             "wall_time": NON_NEGATIVE}


@dataclass(frozen=True, kw_only=True)
class StudySweep(_Record):
    """One sweep of reproduction.json: what it ran (config, overrides, tau*), why, its exit
    status, its wall time (summed over resumes) and each run's cost row."""
    config: str = ABSENT
    overrides: list[str] = ABSENT
    tau_star: list[float] = ABSENT
    purpose: str = ABSENT
    status: int = ABSENT
    wall_time: float = ABSENT           # s
    runs: list[dict] = ABSENT           # a dict a run: its tau*, steps, simulated time, dt, ...

    WHAT: ClassVar[dict] = {"tau_star": "a list of Shields numbers"}
    RULES: ClassVar[dict] = {"tau_star": at_least(0.0, "a list of Shields numbers (>= 0)"),
                             "wall_time": NON_NEGATIVE}


@dataclass(frozen=True, kw_only=True)
class ReproductionRecord(_Record):
    """reproduction.json of the paper's study (studies/gotoh2000): the schedule, the ranks, the
    revision and LAMMPS of the runs, each sweep (StudySweep, by name, in the order run) and the
    whole schedule's estimated cost."""
    schedule: str = ABSENT
    converged: bool = ABSENT
    np: int = ABSENT
    lammps_version: str | None = ABSENT
    git_revision: str | None = ABSENT
    sweeps: dict = ABSENT               # sweep name -> StudySweep
    estimated_cost: dict[str, dict] = ABSENT  # sweep name -> its PlanCost's fields
    wall_time_this_call: float = ABSENT  # s

    FILE: ClassVar[str] = REPRODUCTION_RECORD
    WHAT: ClassVar[dict] = {"sweeps": "a table of sweeps"}
    RULES: ClassVar[dict] = {"np": COUNT, "wall_time_this_call": NON_NEGATIVE}

    @classmethod
    def _value_from_json(cls, name: str, value, where: str, key: str):
        if name == "sweeps":
            return {k: StudySweep.from_json(v, where, f"{key}.{k}.") for k, v in value.items()}
        return value

    def _value_to_json(self, name: str, value):
        if name == "sweeps":
            return {k: v.to_json() if isinstance(v, StudySweep) else v for k, v in value.items()}
        return value


@dataclass(frozen=True, kw_only=True)
class CompositionStudyRecord(_Record):
    """study.json of the composition study (studies/composition) in its run directory: the
    schedule, the ranks, the revision and LAMMPS of the runs, the packing survey that chose each
    bed's sand, the beds (each target F_s, its bulk sand fraction, sand count and shears), the
    cost estimate printed before the runs and the wall time they took (summed over resumes)."""
    schedule: str = ABSENT
    converged: bool = ABSENT
    np: int = ABSENT
    git_revision: str | None = ABSENT
    lammps_version: str | None = ABSENT
    surface_measure: str = ABSENT       # the share F_s is read from: top or band
    survey: list = ABSENT               # a dict a survey bed: sand_bulk, n_sand, its surface
    beds: list = ABSENT                 # a dict a target: name, f_s_target, sand_bulk, n_sand,
                                        # tau_star_m, packs (each bed's surface)
    tau_star_g: list = ABSENT           # the shears on the gravel's d_m
    estimated_seconds: float = ABSENT
    estimated: dict = ABSENT            # bed name -> its estimated cost
    wall_time: float = ABSENT           # s


@dataclass(frozen=True, kw_only=True)
class CompositionRow(_Record):
    """One surface sand fraction of composition.json: the sand as packed, the mixture's
    reference shear by the project's methods and by Wilcock & Crowe, and the gravel's W* at the
    study's fixed shear over that of the bed without sand, measured and by Wilcock & Crowe."""
    f_s_target: float = ABSENT
    f_s: float = ABSENT                 # as packed, the mean over the target's beds
    f_s_beds: list = ABSENT             # each bed's
    n_sand: int = ABSENT
    d_sm: float = ABSENT                # m, the surface's geometric mean, mean over the beds
    tau_star_rm: dict = ABSENT          # value, low, high (its interval), method, reason
    tau_star_rm_wc: float = ABSENT      # 0.021 + 0.015 exp(-20 f_s)
    tau_star_rm_ratio: float | None = ABSENT        # over the row of F_s = 0
    tau_star_rm_ratio_wc: float = ABSENT
    gravel_w_star: float | None = ABSENT            # at the fixed tau*_g
    gravel_w_star_se: float | None = ABSENT         # between the beds
    gravel_w_star_wc: float = ABSENT
    gravel_w_star_ratio: float | None = ABSENT      # over the row of F_s = 0
    gravel_w_star_ratio_wc: float = ABSENT


@dataclass(frozen=True, kw_only=True)
class CompositionRecord(_Record):
    """composition.json of the composition study: how it was made (schedule, flow mode, the
    revisions of its runs), the sand's definition and surface measure, the fixed shear of the
    gravel's W*, one CompositionRow per surface sand fraction and the targets' verdicts."""
    schedule: str = ABSENT
    converged: bool = ABSENT
    fluid: str = ABSENT
    made_by: dict = ABSENT              # git revision -> runs
    sand_limit: float = ABSENT          # m
    surface_measure: str = ABSENT
    tau_star_g: list = ABSENT
    tau_star_g_fixed: float | None = ABSENT
    rows: tuple = ABSENT                # CompositionRow
    targets: list = ABSENT              # a dict a target: target, met, figure, by

    WHAT: ClassVar[dict] = {"rows": "a list of rows, one a surface sand fraction"}

    @classmethod
    def _value_from_json(cls, name: str, value, where: str, key: str):
        if name == "rows":
            return tuple(CompositionRow.from_json(r, where, f"{key}[{i}].")
                         for i, r in enumerate(value))
        return value

    def _value_to_json(self, name: str, value):
        if name == "rows":
            return [r.to_json() if isinstance(r, CompositionRow) else r for r in value]
        return value


def read_record(path, kind: type):
    """The record of class `kind` in the JSON file at path; None if there is no such file;
    RecordError naming the file (and the field) if it is not such a record: unreadable, not a
    JSON object, a field of the wrong type or outside its range (read without following a
    link, a FIFO refused: mbs.io.files.read_json)."""
    try:
        data = read_json(path)
    except FileNotFoundError:
        return None
    return kind.from_json(data, str(path))


def write_record(path, record: _Record) -> None:
    """Write a record atomically (mbs.io.rundir.write_json_atomic)."""
    write_json_atomic(path, record.to_json())


class Section(Mapping):
    """A section of a validated config, read-only, its keys also attributes (bed.flow.depth):
    the keys are config.SCHEMA's, every one present after validation."""

    def __init__(self, values: Mapping):
        object.__setattr__(self, "_values", dict(values))

    def __getattr__(self, name: str):
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        raise AttributeError("a config section is read-only")

    def __getitem__(self, key):
        return self._values[key]

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"Section({self._values!r})"

    def as_dict(self) -> dict:
        return dict(self._values)


@dataclass(frozen=True)
class BedClass:
    """A size class of a bed as the decks and the analyses use it."""
    type: int           # LAMMPS atom type (1-based, diameters ascending)
    d: float            # m
    n: int              # grains
    f0: float           # initial fraction: by area n d^2 (2-D) or volume n d^3 (3-D)
    mass: float         # inertial mass, grain plus added mass (mbs.physics.inertial_mass), kg

    def as_dict(self) -> dict:
        """run.json's entry of the class."""
        return {"type": self.type, "d": self.d, "n": self.n, "f0": self.f0}


@dataclass(frozen=True)
class Settings:
    """A validated config (workflow/config.py), read through its sections: read-only, their
    keys also attributes (settings.flow.depth, settings.bed.classes)."""
    config: dict

    def _section(self, name: str) -> Section:
        return Section(self.config[name])

    bed = property(lambda self: self._section("bed"))
    grading = property(lambda self: self._section("grading"))
    material = property(lambda self: self._section("material"))
    domain = property(lambda self: self._section("domain"))
    contacts = property(lambda self: self._section("contacts"))
    packing = property(lambda self: self._section("packing"))
    flow = property(lambda self: self._section("flow"))
    run = property(lambda self: self._section("run"))

    @property
    def dimension(self) -> int:
        return self.domain.dimension

    @property
    def n_grains(self) -> int:
        return sum(c["n"] for c in self.bed.classes)


@dataclass(frozen=True)
class ResolvedBed(Settings):
    """A validated config resolved once for a stage (packing, preparing runs): its classes, d_m,
    the box, the time step the stability check chose and the check's report. `config` is the
    config with that step (the decks' numbers; its sections read as Settings'); `requested` the
    config as given, which the records keep."""
    requested: dict
    source: str                     # the config file, or "<config>"
    classes: tuple                  # BedClass, diameters ascending
    d_m: float                      # m, sum f0_i d_i
    box: dict                       # the box and the bottom layer (workflow/bed/box.py)
    dt: float                       # s, the step the run uses
    stability: Any                  # the stability check's report (workflow.stability)

    @property
    def bottom_type(self) -> int:
        """Atom type of the frozen bottom layer: one past the last class."""
        return len(self.classes) + 1

    @property
    def d_min(self) -> float:
        return self.classes[0].d

    @property
    def d_max(self) -> float:
        return self.classes[-1].d

    def class_table(self) -> list[dict]:
        """run.json's classes."""
        return [c.as_dict() for c in self.classes]


def read_run(run_dir) -> RunRecord | None:
    """A run directory's run.json, None if it has none (RecordError if it is not a run
    record: read_record)."""
    return read_record(RunDir(run_dir).record, RunRecord)


def read_pack(pack_dir) -> PackRecord | None:
    return read_record(PackDir(pack_dir).record, PackRecord)


def read_sweep(sweep_dir) -> SweepRecord | None:
    return read_record(SweepDir(sweep_dir).record, SweepRecord)


def read_summary(run_dir) -> Summary:
    """A run directory's summary.json; RecordError naming it if there is none (`mbs post` has
    not analysed the run) or it is not a summary (read_record)."""
    path = RunDir(run_dir).summary
    summary = read_record(path, Summary)
    if summary is None:
        raise RecordError(f"{path}: not there; run `mbs post {run_dir}` first")
    return summary
