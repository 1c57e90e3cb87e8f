"""Explicit-integration stability of every contact pair, checked before a run (model.md s4).

LAMMPS's velocity Verlet evaluates a contact's dashpot on the half-step velocity, so a contact
of mass m, spring k and dashpot eta is a leapfrog map of (x, v) with trace 2 - a - w^2 and
determinant 1 - a (w = omega dt, omega^2 = k/m, a = eta dt / m): it is stable exactly when
    (k/m) dt^2 + 2 (eta/m) dt < 4,
i.e. dt < (2/omega) (sqrt(1 + zeta^2) - zeta), zeta = eta / (2 sqrt(m k)). Its two limits are
the spring bound 2 sqrt(m/k) and the dashpot bound 2 m / eta; at the paper's damping ratios
(1.8 normal, 3.4-4.9 tangential) the joint bound is 2-7 % below the dashpot one. This holds in the
normal direction (m = m_eff) and the tangential one, where the force also spins both spheres, so
the mass is m_eff / 3.5 (I = 0.4 m r^2). A real contact pair blows up within +-2 % of this bound
(tests/workflow/test_stability_bounds.py).

In a packed bed a grain holds several contacts at once and the fastest mode of the contact
network (neighbours moving or spinning in antiphase) is lambda times as stiff and as damped as
one pair: lambda (k/m dt^2 + 2 eta/m dt) < 4. Bounding lambda by the contact number z (every
contact aligned with the mode) is conservative: packed beds at rest stay bounded up to 1.3-2.0x
that bound and blow up just above it (bench/timestep.py: quick bed 1.32x in hooke_history, 1.64x
in paper and scaled; Table-1 bed 1.42x and 2.04x; uniform 6 mm 3-D bed 1.77x), i.e. an
effective lambda of 1.4-2.9 (2-D, z = 4) and 3.1-3.4 (3-D, z = 6); with the tangential dashpot
off the normal one caps at lambda 2.3-2.4 and 2.9-3.1. NETWORK_FACTOR takes the largest measured
lambda of each dimension, rounded up. A run uses at most `contacts.stability_margin` of the smallest bound.
The paper's absolute dashpot sized for the largest grain makes the dashpot bound of the
smallest pair tiny; this module finds it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mbs.io.records import Settings

from .config import ConfigError, with_values
from .contacts import PairContact, pair_table


@dataclass(frozen=True)
class Bound:
    """The largest stable time step of one pair, and which mechanism sets it."""
    pair: PairContact
    dt_max: float      # s, without margin
    mechanism: str     # e.g. "tangential dashpot"


# effective network factor lambda of a packed bed, measured (module docstring, bench/timestep.py)
NETWORK_FACTOR = {2: 3.0, 3: 3.5}


def joint_bound(mass: float, k: float, eta: float, network: float = 1.0) -> float:
    """Largest dt with network (k/m dt^2 + 2 eta/m dt) < 4, the root of that quadratic."""
    w2, g = k / mass, eta / mass
    # written as 4 / (network (g + sqrt(g^2 + 4 w2 / network))): no cancellation when g >> omega
    return 4.0 / (network * (g + math.sqrt(g * g + 4.0 * w2 / network)))


def pair_bounds(pair: PairContact, network: float = 1.0) -> list[Bound]:
    """The pair's normal and tangential bounds, in a contact network of factor `network`
    (1: two bodies). Each bound's mechanism names the term that dominates it."""
    note = f", network factor {network:g}" if network != 1.0 else ""
    bounds = []
    for direction, m, k, eta in (("normal", pair.m_eff, pair.k_n, pair.eta_n),
                                 ("tangential", pair.m_eff_tangential, pair.k_t, pair.eta_t)):
        dt = joint_bound(m, k, eta, network)
        # at the bound k/m dt^2 + 2 eta/m dt = 4/network: which term is the larger
        mechanism = "dashpot" if 2.0 * eta * dt > k * dt * dt else "spring"
        bounds.append(Bound(pair, dt, f"{direction} {mechanism}{note}"))
    return bounds


def critical_bound(config: dict) -> Bound:
    """The smallest bound over all pairs and mechanisms, in a packed bed."""
    network = NETWORK_FACTOR[Settings(config).dimension]
    return min((b for pair in pair_table(config) for b in pair_bounds(pair, network)),
               key=lambda b: b.dt_max)


def largest_stable_dt(config: dict) -> float:
    """margin x the critical bound, rounded down to two significant digits."""
    raw = Settings(config).contacts.stability_margin * critical_bound(config).dt_max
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
    contacts = Settings(config).contacts
    dt = contacts.dt
    margin = contacts.stability_margin
    critical = critical_bound(config)
    if dt <= margin * critical.dt_max:
        return StabilityReport(dt, dt, critical, shortened=False)
    dt_ok = largest_stable_dt(config)
    if contacts.dt_policy == "shorten":
        return StabilityReport(dt_ok, dt, critical, shortened=True)
    raise UnstableTimestep(
        source, "contacts.dt",
        f"dt = {dt:.3g} s is unstable in mode '{contacts.mode}' for the pair "
        f"{critical.pair.label} ({critical.mechanism}: bound {critical.dt_max:.3g} s, "
        f"margin {margin}); the largest stable dt is {dt_ok:.3g} s "
        f"(set contacts.dt <= {dt_ok:.3g} or contacts.dt_policy = \"shorten\")")


def with_stable_dt(config: dict, source: str = "<config>") -> tuple[dict, StabilityReport]:
    """A copy of the config whose contacts.dt is the step the run will use.

    constants_dt keeps the step the constants came from, so shortening dt never changes them.
    """
    report = check(config, source)
    contacts = Settings(config).contacts
    stable = with_values(config, {"contacts.constants_dt": contacts.constants_dt or contacts.dt,
                                  "contacts.dt": report.dt})
    return stable, report


def steps_per_second(config: dict) -> float:
    """Cost of a mode: steps per simulated second at the largest stable dt."""
    return 1.0 / largest_stable_dt(config)
