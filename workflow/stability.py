"""Explicit-integration stability of every contact pair, checked before a run (model.md s4).

Velocity Verlet integrates a contact of reduced mass m, spring k and dashpot eta stably only if
  spring:   dt < 2 sqrt(m / k)      (omega dt < 2)
  dashpot:  dt < 2 m / eta          (the velocity is multiplied by 1 - dt eta/m each step)
and both in the normal direction (m = m_eff) and the tangential one, where the force also spins
both spheres, so the mass is m_eff / 3.5 (I = 0.4 m r^2). These are two-body bounds. In a packed
bed a grain holds z contacts at once, and the fastest mode of the contact network (neighbours
moving in antiphase) is z times as damped and sqrt(z) times as stiff as one pair, so the bounds
are divided by z (dashpots) and sqrt(z) (springs), with z = COORDINATION[dimension], the
typical contact number of a random packing. (Measured: the uniform 5 mm bed in mode paper passes
the two-body bound at 1e-4 s but never settles, its grains jittering at 2-5 cm/s; at 5e-5 s it
settles in 0.42 s.) A run uses at most `contacts.stability_margin` of the smallest bound.
The paper's absolute dashpot sized for the
largest grain makes the dashpot bound of the smallest pair tiny; this module finds it.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

from .config import ConfigError
from .contacts import PairContact, pair_table


@dataclass(frozen=True)
class Bound:
    """The largest stable time step of one pair, and which mechanism sets it."""
    pair: PairContact
    dt_max: float      # s, without margin
    mechanism: str     # e.g. "tangential dashpot"


COORDINATION = {2: 4, 3: 6}     # contacts per grain in a random packing of discs / spheres


def pair_bounds(pair: PairContact, contacts_per_grain: int = 1) -> list[Bound]:
    """The pair's bounds, for a grain holding `contacts_per_grain` such contacts at once."""
    m_n, m_t = pair.m_eff, pair.m_eff_tangential
    z = contacts_per_grain
    note = f", {z} contacts per grain" if z > 1 else ""
    spring, dashpot = 1.0 / math.sqrt(z), 1.0 / z
    bounds = [Bound(pair, spring * 2.0 * math.sqrt(m_n / pair.k_n), "normal spring" + note),
              Bound(pair, spring * 2.0 * math.sqrt(m_t / pair.k_t), "tangential spring" + note)]
    if pair.eta_n > 0:
        bounds.append(Bound(pair, dashpot * 2.0 * m_n / pair.eta_n, "normal dashpot" + note))
    if pair.eta_t > 0:
        bounds.append(Bound(pair, dashpot * 2.0 * m_t / pair.eta_t, "tangential dashpot" + note))
    return bounds


def critical_bound(config: dict) -> Bound:
    """The smallest bound over all pairs and mechanisms, in a packed bed."""
    z = COORDINATION[config["domain"]["dimension"]]
    return min((b for pair in pair_table(config) for b in pair_bounds(pair, z)),
               key=lambda b: b.dt_max)


def largest_stable_dt(config: dict) -> float:
    """margin x the critical bound, rounded down to two significant digits."""
    raw = config["contacts"]["stability_margin"] * critical_bound(config).dt_max
    exponent = math.floor(math.log10(raw)) - 1
    return math.floor(raw / 10.0 ** exponent) * 10.0 ** exponent


class UnstableTimestep(ConfigError):
    """The configured dt is above the stability bound of a pair and the policy is refuse."""


@dataclass(frozen=True)
class StabilityReport:
    dt: float                 # s, the step the run will use
    dt_requested: float       # s, the config's step
    critical: Bound
    shortened: bool

    def summary(self) -> str:
        b = self.critical
        text = (f"critical pair {b.pair.label}: {b.mechanism} bound {b.dt_max:.3g} s; "
                f"dt = {self.dt:.3g} s ({self.dt / b.dt_max:.2f} of the bound)")
        if self.shortened:
            text += f", shortened from {self.dt_requested:.3g} s"
        return text


def check(config: dict, source: str = "<config>") -> StabilityReport:
    """Check every pair at contacts.dt; refuse or shorten as contacts.dt_policy says.

    Raises UnstableTimestep naming the worst pair and the largest stable dt.
    """
    contacts = config["contacts"]
    dt = contacts["dt"]
    margin = contacts["stability_margin"]
    critical = critical_bound(config)
    if dt <= margin * critical.dt_max:
        return StabilityReport(dt, dt, critical, shortened=False)
    dt_ok = largest_stable_dt(config)
    if contacts["dt_policy"] == "shorten":
        return StabilityReport(dt_ok, dt, critical, shortened=True)
    raise UnstableTimestep(
        source, "contacts.dt",
        f"dt = {dt:.3g} s is unstable in mode '{contacts['mode']}' for the pair "
        f"{critical.pair.label} ({critical.mechanism}: bound {critical.dt_max:.3g} s, "
        f"margin {margin}); the largest stable dt is {dt_ok:.3g} s "
        f"(set contacts.dt <= {dt_ok:.3g} or contacts.dt_policy = \"shorten\")")


def with_stable_dt(config: dict, source: str = "<config>") -> tuple[dict, StabilityReport]:
    """A copy of the config whose contacts.dt is the step the run will use.

    constants_dt keeps the step the constants came from, so shortening dt never changes them.
    """
    report = check(config, source)
    stable = copy.deepcopy(config)
    stable["contacts"]["constants_dt"] = config["contacts"]["constants_dt"] or config["contacts"]["dt"]
    stable["contacts"]["dt"] = report.dt
    return stable, report


def steps_per_second(config: dict) -> float:
    """Cost of a mode: steps per simulated second at the largest stable dt."""
    return 1.0 / largest_stable_dt(config)
