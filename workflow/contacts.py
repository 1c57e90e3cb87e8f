"""Contact constants from the time step (model.md s4, the paper's eqs. 8, 10, 11) and the
three contact modes that turn them into LAMMPS pair coefficients.

Eq. 8 fixes the contact period of two equal grains of mass m at T = 20 dt:
    T = 2 pi sqrt(m / (2 k_n))   ->   k_n = (m/2) (2 pi / T)^2
    k_t = k_n / (2 (1 + nu)),   eta_n = alpha_cn 2 sqrt(m k_n),   eta_t = eta_n / sqrt(2 (1 + nu))

A pair (i, j) moves relative to each other with the reduced mass m_eff = m_i m_j / (m_i + m_j);
for equal grains m_eff = m/2, so "m" in eq. 8 reads 2 m_eff. The modes:

  paper          one set from the largest grain for every pair, absolute dashpots (N s/m):
                 pair_style granular, hooke + linear_history + damping velocity.
  scaled         the same k_n, k_t for every pair, but each class pair's dashpot sized for
                 its own m_eff so that every pair has the paper's damping ratio (per-type
                 pair_coeff lines); small-small contacts are no longer hugely over-damped.
  hooke_history  LAMMPS's gran/hooke/history: global k_n, k_t and mass-proportional damping
                 gamma = eta / m_eff, matched to the paper at the largest pair (fastest style).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mbs import physics
from mbs.io.records import Settings

# solid sphere (fix nve/sphere): I = 0.4 m r^2, so a tangential force at the contact point
# accelerates the relative surface velocity by (1 + r^2 m / I) / m_eff = 3.5 / m_eff
SPHERE_INERTIA_FACTOR = 0.4
TANGENTIAL_MOBILITY = 1.0 + 1.0 / SPHERE_INERTIA_FACTOR


@dataclass(frozen=True)
class ContactConstants:
    """Contact constants of eqs. 8, 10, 11 for one grain mass."""
    k_n: float     # N/m, normal spring
    k_t: float     # N/m, tangential spring
    eta_n: float   # N s/m, normal dashpot
    eta_t: float   # N s/m, tangential dashpot
    mass: float    # kg, the inertial mass m they were derived for


def constants_from_mass(mass: float, dt: float, alpha_cn: float = physics.DAMPING_ALPHA_CN,
                        nu: float = physics.POISSON_RATIO,
                        period_steps: int = physics.PERIOD_STEPS) -> ContactConstants:
    """Eqs. 8, 10, 11 for a grain of inertial mass `mass` (kg) at time step dt (s)."""
    if mass <= 0 or dt <= 0:
        raise ValueError(f"mass and dt must be > 0, got mass={mass}, dt={dt}")
    period = period_steps * dt
    k_n = 0.5 * mass * (2.0 * math.pi / period) ** 2
    k_t = k_n / (2.0 * (1.0 + nu))
    eta_n = alpha_cn * 2.0 * math.sqrt(mass * k_n)
    eta_t = eta_n / math.sqrt(2.0 * (1.0 + nu))
    return ContactConstants(k_n=k_n, k_t=k_t, eta_n=eta_n, eta_t=eta_t, mass=mass)


def constants_from_timestep(d: float, dt: float, alpha_cn: float = physics.DAMPING_ALPHA_CN,
                            s: float = physics.SPECIFIC_GRAVITY,
                            c_m: float = physics.ADDED_MASS_COEFF,
                            rho: float = physics.RHO_WATER, nu: float = physics.POISSON_RATIO,
                            period_steps: int = physics.PERIOD_STEPS) -> ContactConstants:
    """The paper's constants for a grain of diameter d (m) at time step dt (s) [model.md s4].

    The mass is the inertial one, added mass included: rho (s + C_M) pi d^3 / 6.
    """
    if d <= 0:
        raise ValueError(f"diameter must be > 0, got {d}")
    mass = physics.inertial_mass(d, s=s, c_m=c_m, rho=rho)
    return constants_from_mass(mass, dt, alpha_cn=alpha_cn, nu=nu, period_steps=period_steps)


def reduced_mass(m_i: float, m_j: float | None) -> float:
    """m_i m_j / (m_i + m_j); m_j None is a frozen grain (infinite mass), as LAMMPS treats it."""
    return m_i if m_j is None else m_i * m_j / (m_i + m_j)


@dataclass(frozen=True)
class PairContact:
    """The contact law of one pair of atom types, as the integrator sees it."""
    type_i: int
    type_j: int
    label: str          # e.g. "class 1 (0.35 mm) - class 1 (0.35 mm)"
    m_eff: float        # kg, reduced mass (normal direction)
    k_n: float          # N/m
    k_t: float          # N/m
    eta_n: float        # N s/m, normal dashpot at this pair's m_eff
    eta_t: float        # N s/m

    @property
    def m_eff_tangential(self) -> float:
        """Mass that the tangential force accelerates, rotation of both spheres included."""
        return self.m_eff / TANGENTIAL_MOBILITY

    @property
    def damping_ratio(self) -> float:
        return self.eta_n / (2.0 * math.sqrt(self.m_eff * self.k_n))


def reference_constants(config: dict) -> ContactConstants:
    """The paper's set: eqs. 8-11 for the largest grain at contacts.constants_dt."""
    settings = Settings(config)
    material, contacts = settings.material, settings.contacts
    d_max = settings.bed.classes[-1]["d"]
    return constants_from_timestep(
        d_max, contacts.constants_dt or contacts.dt, alpha_cn=material.alpha_cn,
        s=material.s, c_m=material.c_m, rho=material.rho, nu=material.nu)


def pair_table(config: dict) -> list[PairContact]:
    """Every pair of atom types (classes 1..n and the frozen bottom n+1) with its contact law."""
    settings = Settings(config)
    material, contacts = settings.material, settings.contacts
    mode = contacts.mode
    ref = reference_constants(config)
    m_ref_eff = reduced_mass(ref.mass, ref.mass)          # the largest-largest pair
    gamma_n = ref.eta_n / m_ref_eff                       # hooke_history: 1/s
    gamma_s = ref.eta_t / m_ref_eff

    classes = settings.bed.classes
    masses = [physics.inertial_mass(c["d"], s=material.s, c_m=material.c_m,
                                    rho=material.rho) for c in classes]
    names = [f"class {i + 1} ({c['d'] * 1e3:.3g} mm)" for i, c in enumerate(classes)]
    n = len(classes)
    pairs = []
    for i in range(n):
        for j in range(i, n + 1):    # j == n is the frozen bottom
            frozen = j == n
            m_eff = reduced_mass(masses[i], None if frozen else masses[j])
            if mode == "paper":
                eta_n, eta_t = ref.eta_n, ref.eta_t
            elif mode == "scaled":
                # eta = alpha 2 sqrt(2 m_eff k_n): the paper's ratio at every pair
                eta_n = material.alpha_cn * 2.0 * math.sqrt(2.0 * m_eff * ref.k_n)
                eta_t = eta_n / math.sqrt(2.0 * (1.0 + material.nu))
            else:  # hooke_history: force = -m_eff gamma v
                eta_n, eta_t = gamma_n * m_eff, gamma_s * m_eff
            label = f"{names[i]} - {'frozen bottom' if frozen else names[j]}"
            eta_t *= contacts.tangential_damping
            pairs.append(PairContact(i + 1, j + 1, label, m_eff, ref.k_n, ref.k_t, eta_n, eta_t))
    return pairs


def hooke_history_coefficients(config: dict) -> dict:
    """Global coefficients of pair_style gran/hooke/history (Kn, Kt, gamma_n, gamma_t)."""
    ref = reference_constants(config)
    m_ref_eff = reduced_mass(ref.mass, ref.mass)
    return {"k_n": ref.k_n, "k_t": ref.k_t, "gamma_n": ref.eta_n / m_ref_eff,
            "gamma_t": Settings(config).contacts.tangential_damping * ref.eta_t / m_ref_eff}


def type_pair_matrices(config: dict) -> dict[str, list[list[float]]]:
    """The pair table as LIGGGHTS's peratomtypepair matrices (types 1..n+1, row-major).

    LIGGGHTS `model hooke/stiffness tangential history absolute_damping on` takes the absolute
    dashpots eta (N s/m) of every type pair, so every mode maps exactly: hooke_history's
    mass-proportional -m_eff gamma v becomes the pair's own eta = m_eff gamma (pair_table).
    The frozen-frozen pair never acts (excluded from the neighbour lists); it gets the largest
    class's bottom values because LIGGGHTS wants a full matrix.
    """
    pairs = pair_table(config)
    settings = Settings(config)
    n_types = len(settings.bed.classes) + 1
    by_types = {(p.type_i, p.type_j): p for p in pairs}
    by_types[(n_types, n_types)] = by_types[(n_types - 1, n_types)]
    mu = settings.material.mu
    values = {"kn": lambda p: p.k_n, "kt": lambda p: p.k_t, "gamman_abs": lambda p: p.eta_n,
              "gammat_abs": lambda p: p.eta_t, "coefficientFriction": lambda p: mu}
    return {name: [[get(by_types[(min(i, j), max(i, j))]) for j in range(1, n_types + 1)]
                   for i in range(1, n_types + 1)] for name, get in values.items()}
