"""Two equal grains meeting head-on under a shipped config's contact law: the contact lines of
its rendered deck, and the linear spring-dashpot's collision in closed form.

With m_eff x'' = -(k x + c x') for the overlap x (x(0) = 0, x'(0) = v0 > 0) and an over-damped
pair (zeta = c / (2 sqrt(m_eff k)) > 1), x = v0 (e^{r1 t} - e^{r2 t}) / (r1 - r2) with
r1,2 = omega (-zeta +- sqrt(zeta^2 - 1)). The overlap never returns to zero: the contact force
k x + c x' = -m_eff x'' turns negative at t0 = 2 ln(r2/r1) / (r1 - r2) and pulls the pair
together ever after, most at t_min = 3 ln(r2/r1) / (r1 - r2). With the force clipped at zero the
pair leaves at t0 with the relative speed -x'(t0) and never touches again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mbs import physics
from mbs.workflow import config, contacts, render
from mbs.workflow.bed import box
from mbs.workflow.render import INPUTS_DIR

# the shipped calibration bed: uniform 5 mm grains, alpha_cn 1.3, a pair damping ratio of 1.84
CONFIG = INPUTS_DIR / "uniform_5mm.toml"
V0 = 0.1            # m/s, the grains' approach speed
DT = 5.0e-7         # s: omega dt ~ 8e-4; the dashpot's half-step lag errs by ~0.3 % in the release speed
STEPS = 12000       # 6 ms: t0 ~ 1 ms, t_min ~ 1.5 ms, the pulled pair still in contact at the end


@dataclass(frozen=True)
class Collision:
    """The closed-form collision of one pair (SI units)."""
    k: float
    c: float
    m_eff: float

    @property
    def zeta(self) -> float:
        return self.c / (2.0 * math.sqrt(self.m_eff * self.k))

    def _roots(self) -> tuple[float, float]:
        omega = math.sqrt(self.k / self.m_eff)
        root = math.sqrt(self.zeta ** 2 - 1.0)
        return omega * (-self.zeta + root), omega * (-self.zeta - root)

    def overlap_rate(self, t: float) -> float:
        r1, r2 = self._roots()
        return V0 * (r1 * math.exp(r1 * t) - r2 * math.exp(r2 * t)) / (r1 - r2)

    def force(self, t: float) -> float:
        """k x + c x' (positive: the grains pushed apart)."""
        r1, r2 = self._roots()
        return -self.m_eff * V0 * (r1 ** 2 * math.exp(r1 * t) - r2 ** 2 * math.exp(r2 * t)) / (r1 - r2)

    @property
    def release_time(self) -> float:
        r1, r2 = self._roots()
        return 2.0 * math.log(r2 / r1) / (r1 - r2)

    @property
    def strongest_pull(self) -> float:
        """The most negative contact force, N."""
        r1, r2 = self._roots()
        return self.force(3.0 * math.log(r2 / r1) / (r1 - r2))

    @property
    def release_speed(self) -> float:
        """The speed the clipped pair separates with, m/s."""
        return -self.overlap_rate(self.release_time)


def resolved(mode: str, limit_damping: bool):
    cfg = config.load(CONFIG, [f'contacts.mode="{mode}"',
                               f"contacts.limit_damping={str(limit_damping).lower()}"])
    return box.resolve(cfg, str(CONFIG))


def collision(mode: str) -> Collision:
    """The class-1 pair of the config's contact table."""
    pair = contacts.pair_table(resolved(mode, False).config)[0]
    return Collision(k=pair.k_n, c=pair.eta_n, m_eff=pair.m_eff)


def contact_lines(mode: str, limit_damping: bool, engine: str) -> str:
    """The pair_style / pair_coeff lines (LIGGGHTS: and the property/global fixes they read) of
    the config's rendered run deck."""
    deck = render.render_run(resolved(mode, limit_damping), 0.1, str(CONFIG), engine)
    return "".join(line + "\n" for line in deck.splitlines()
                   if line.startswith(("pair_style", "pair_coeff")) or " property/global " in line)


def grain_diameter() -> float:
    return config.load(CONFIG)["bed"]["classes"][0]["d"]


def grain_mass() -> float:
    return physics.inertial_mass(grain_diameter())
