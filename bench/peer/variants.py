"""The peer ablation's variants of the project: one switch a model difference with YADE's
HydroForceEngine, each the config overrides that set the project as YADE is (a row of SWITCHES),
and the variants run from them: the project as the comparison found it (the model of the
committed reproduction of 25bab0e: BEFORE), every switch as YADE has it, each switch alone, and
the project's defaults as they are now.

A new switch is one row of SWITCHES. Its overrides are --set strings (or a function of the
comparison's config giving them, for a value derived from it); a key the config schema does not
know yet stops the ablation before anything runs, with the config's one-line error.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from mbs.workflow import config as cfg

import settings

BEDS = ("project", "yade")       # packed by `mbs pack` / deposited by YADE
PROJECT_BED, YADE_BED = BEDS


@dataclass(frozen=True)
class Switch:
    """One model difference: what YADE does, and the overrides that make the project do it."""
    name: str
    yade: str                   # what YADE does, for the README
    overrides: tuple[str, ...] | Callable[[dict], tuple[str, ...]]
    # False: YADE's setting here is the project's default (the switch alone is the project as
    # today, not run; the every-switch variant still sets it)
    alone: bool = True

    def sets(self, config: dict) -> tuple[str, ...]:
        """The --set strings for the comparison's config (the project as it was)."""
        return tuple(self.overrides(config) if callable(self.overrides) else self.overrides)


# the model the comparison started from, key by key (the defaults of c407ee1), so that the
# ablation's baseline stays that model whatever the defaults become
BEFORE = ("contacts.limit_damping=false", 'flow.cd_law="constant"', "flow.lift=0.0",
          "flow.profile_bottom=false", 'flow.drag="frontal"', 'flow.surface="packed"')


def _yade_step(config: dict) -> tuple[str, ...]:
    # the contact constants stay those of contacts.constants_dt (the comparison's config sets it),
    # as YADE keeps the project's k_n, k_t, eta at its shorter step
    return (f"contacts.dt={settings.yade_dt(config)!r}",)


SWITCHES: tuple[Switch, ...] = (
    Switch("limit_damping", "a normal contact force that never pulls: Law2_ScGeom_ViscElPhys_Basic "
           "sets a negative spring-dashpot force to zero", ("contacts.limit_damping=true",)),
    Switch("cd_law", "C_D = 0.44 + 24.4/Re_p at the grain's relative speed",
           ('flow.cd_law="newton_stokes"',)),
    Switch("drag_centre", "the fluid velocity of the cell holding the grain's centre",
           ('flow.drag="centre"',)),
    Switch("profile_bottom", "the frozen bottom's caps counted in the solid-fraction profile",
           ("flow.profile_bottom=true",)),
    Switch("lift", "no lift (HydroForceEngine lift = False, as the comparison runs it)",
           ("flow.lift=0.0",), alone=False),
    Switch("dt", f"a time step {settings.YADE_DT_FACTOR:g} of the project's", _yade_step),
)


@dataclass(frozen=True)
class Variant:
    """The project run with `switches` set as YADE has them on top of `base`, on `beds`."""
    name: str
    label: str
    switches: tuple[Switch, ...]
    beds: tuple[str, ...]
    base: tuple[str, ...] = BEFORE

    def sets(self, config: dict) -> tuple[str, ...]:
        """The variant's --set strings on top of the comparison's (settings.overrides)."""
        return self.base + tuple(text for s in self.switches for text in s.sets(config))


TODAY = Variant("today", "as the comparison found it", (), BEDS)
ALL = Variant("yade_all", "every switch as YADE has it", SWITCHES, BEDS)
DEFAULTS = Variant("defaults", "the project's defaults now", (), (PROJECT_BED,), base=())


def all_variants() -> tuple[Variant, ...]:
    """As found, every switch as YADE's and the defaults on both beds, then each switch alone on
    the project's."""
    alone = tuple(Variant(s.name, f"{s.name} alone", (s,), (PROJECT_BED,))
                  for s in SWITCHES if s.alone)
    return (TODAY, ALL, DEFAULTS) + alone


def select(names: list[str] | None) -> tuple[Variant, ...]:
    """The variants named (all without names), in the table's order; ValueError naming an
    unknown one."""
    known = all_variants()
    if not names:
        return known
    unknown = [n for n in names if n not in {v.name for v in known}]
    if unknown:
        raise ValueError(f"unknown variant {unknown[0]!r} (known: "
                         f"{', '.join(v.name for v in known)})")
    return tuple(v for v in known if v.name in names)


def check(variants: tuple[Variant, ...], base: list[str], config: dict) -> None:
    """Every variant's config loads (a key the schema lacks: cfg.ConfigError, one line, naming
    the variant and the key)."""
    for v in variants:
        try:
            cfg.load(settings.CONFIG, [*base, *v.sets(config)])
        except cfg.ConfigError as exc:
            first, *more = exc.errors
            reason = "; ".join([first.reason] + [f"{e.key}: {e.reason}" for e in more])
            raise cfg.ConfigError(f"variant {v.name} of {settings.CONFIG.name}", first.key,
                                  reason) from None
