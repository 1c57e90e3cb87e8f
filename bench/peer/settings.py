"""The one set of settings both codes of the peer comparison run with: the project's config of
the uniform 6 mm 3-D bed with the comparison's overrides, and the same numbers as the spec that
bench/peer/yade_rans.py hands to YADE's HydroForceEngine.

Everything YADE gets is derived here from the project's config (contact constants from
mbs.workflow.contacts, the time step from the stability check, the bottom lattice from the
packing geometry), so a change of the project's defaults reaches both codes alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from mbs.workflow.bed import box
from mbs import physics
from mbs.workflow import config as cfg
from mbs.workflow import contacts, stability

HERE = Path(__file__).resolve().parent
CONFIG = HERE.parent / "configs" / "uniform_6mm_3d.toml"
YADE_SCRIPT = HERE / "yade_rans.py"

# YADE's fluid substep inside one coupling period: its example's 1e-5 s (the eddy viscosity is
# lagged within fluidResolution, so the step is kept short); the spin-up takes longer ones
YADE_FLUID_DT = 1.0e-5
YADE_SPINUP_FLUID_DT = 1.0e-3     # the spin-up's profile history is the same as at 1e-4 s
# YADE's step as a fraction of the project's: at the project's 3.6e-5 s a grain in a pocket of
# the frozen bottom kept jiggling at 2 cm/s in YADE (its deposition never settled; the
# over-damped tangential dashpots of four frozen contacts), at 3.0e-5 s and 2.5e-5 s it settled
YADE_DT_FACTOR = 0.7
# YADE's deposition: a makeCloud cloud at this solid fraction (denser clouds do not fit) settling
# with Newton's numerical damping 0.2, as YADE's sediment-transport example deposits
YADE_LOOSE_FRACTION = 0.15
YADE_DEPOSIT_DAMPING = 0.2
# the fix's defaults where the config has no key (fixes/README.md: phi_max in 3-D, nu)
FIX_PHI_MAX_3D = 0.60
FIX_NU = 1.0e-6


@dataclass(frozen=True)
class Schedule:
    """Times of every run of the comparison, s."""
    spinup: float
    window: float
    sample: float

    @property
    def total(self) -> float:
        return self.spinup + self.window


def overrides(hindrance: float, schedule: Schedule) -> list[str]:
    """--set overrides of the project's runs: the solved fluid, no fluctuations (YADE's are off
    too), the common hindrance exponent, the comparison's times."""
    return ["flow.fluid=rans", "flow.turbulence=false", f"flow.hindrance={hindrance!r}",
            f"run.spinup_time={schedule.spinup!r}", f"run.run_time={schedule.window!r}",
            f"run.dump_time={schedule.sample!r}"]


def project_config(hindrance: float, schedule: Schedule) -> dict:
    return cfg.load(CONFIG, overrides(hindrance, schedule))


def default_hindrance() -> float:
    """The project's own default exponent xi of (1 - phi)^-xi, given to YADE as expoRZ."""
    return float(cfg.SCHEMA["flow"]["hindrance"].default)


def drag_rule(config: dict) -> str:
    """The project's drag rule in this run: its flow.drag key where the schema has one, else the
    rule `fluid rans` had before the key existed (the grain's volume average of U)."""
    return str(config["flow"].get("drag", "volume (the rans rule, no flow.drag key)"))


def yade_dt(config: dict) -> float:
    """YADE's step: YADE_DT_FACTOR of the step the project runs the config at."""
    stable, _ = stability.with_stable_dt(config, str(CONFIG))
    return YADE_DT_FACTOR * stable["contacts"]["dt"]


def yade_spec(config: dict, schedule: Schedule) -> dict:
    """The numbers of bench/peer/yade_rans.py's SPEC (without mode and file names)."""
    stable, _ = stability.with_stable_dt(config, str(CONFIG))
    material, flow = stable["material"], stable["flow"]
    (grain,) = stable["bed"]["classes"]
    d = grain["d"]
    mass = physics.inertial_mass(d, s=material["s"], c_m=material["c_m"], rho=material["rho"])
    hh = contacts.hooke_history_coefficients(stable)
    pair_mass = contacts.reduced_mass(mass, mass)       # gran/hooke/history: force = m_eff gamma v
    geom = box.box(stable)
    pack = stable["packing"]
    return {
        "grain": {"d": d, "n": grain["n"], "length": geom["length"], "width": geom["width"],
                  "d_bottom": geom["bottom"]["d"], "n_x": geom["bottom"]["n_x"],
                  "n_y": geom["bottom"]["n_y"]},
        "material": {"rho": material["rho"], "s": material["s"], "c_m": material["c_m"],
                     "mu": material["mu"], "g": physics.GRAVITY, "nu": FIX_NU},
        "contact": {"k_n": hh["k_n"], "k_t": hh["k_t"], "eta_n": hh["gamma_n"] * pair_mass,
                    "eta_t": hh["gamma_t"] * pair_mass,
                    "dt": yade_dt(config)},
        "deposit": {"seed": pack["seed"], "loose_fraction": YADE_LOOSE_FRACTION,
                    "ke_tolerance": pack["ke_tolerance"], "check_time": pack["check_time"],
                    "max_time": pack["max_time"], "damping": YADE_DEPOSIT_DAMPING},
        "flow": {"depth": flow["depth"], "grid": flow["grid"],
                 "coupling_every": flow["coupling_every"], "fluid_dt": YADE_FLUID_DT,
                 "spinup_fluid_dt": YADE_SPINUP_FLUID_DT,
                 "phi_max": flow["phi_max"] or FIX_PHI_MAX_3D, "kappa": flow["kappa"],
                 "hindrance": flow["hindrance"], "band": d,
                 "packed_fraction": flow["packed_fraction"]},
        "run": {"spinup_time": schedule.spinup, "run_time": schedule.window,
                "sample_time": schedule.sample},
    }


def settings_rows(config: dict, spec: dict) -> list[tuple[str, str, str]]:
    """(setting, project, YADE) for the README's side-by-side table."""
    m, c, f, g = spec["material"], spec["contact"], spec["flow"], spec["grain"]
    g_yade = m["g"] * (m["s"] - 1.0) / (m["s"] + m["c_m"] - 1.0)
    density = m["rho"] * (m["s"] + m["c_m"])
    ustar_note = "u*^2 = G depth, G = u*^2/depth on the fluid, no streamwise force on the grains"
    return [
        ("bed", f"{g['n']} mobile spheres of {g['d'] * 1e3:g} mm over {g['n_x']} x {g['n_y']} "
                f"frozen ones, {g['length'] * 1e3:g} x {g['width'] * 1e3:g} mm periodic",
         "the same numbers"),
        ("deposition", "`mbs pack` (random placement, settling alike in still water, "
                       f"KE criterion {spec['deposit']['ke_tolerance']:g})",
         f"makeCloud at solid fraction {YADE_LOOSE_FRACTION:g}, settling in still water "
         f"(HydroForceEngine) with Newton damping {YADE_DEPOSIT_DAMPING:g}, the same KE criterion"),
        ("inertia and weight", f"mass rho (s + C_M) V = {density:g} kg/m^3 x V, submerged weight "
                               f"(s - 1) rho V g, s = {m['s']:g}, C_M = {m['c_m']:g}",
         f"density {density:g} kg/m^3, gravity {g_yade:.4g} m/s^2 so that weight - buoyancy = "
         "(s - 1) rho V g (YADE has no added mass)"),
        ("contacts", f"gran/hooke/history: k_n {c['k_n']:.4g} N/m, k_t {c['k_t']:.4g} N/m, "
                     f"pair dashpots {c['eta_n']:.4g} / {c['eta_t']:.4g} N s/m (twice that on "
                     f"the frozen bottom), mu {m['mu']:g}",
         "ViscElMat kn, ks, cn, cs giving the same pair values (frozen material cn = cs = 0: "
         "twice a mobile pair's dashpot), friction angle atan(mu)"),
        ("time step", f"{c['dt'] / YADE_DT_FACTOR:.3g} s (0.8 of the stability check's bound)",
         f"{c['dt']:.3g} s = {YADE_DT_FACTOR:g} of the project's (set, no "
         "GlobalStiffnessTimeStepper): at the project's step a grain in a pocket of the frozen "
         "bottom jiggled at 2 cm/s and YADE's bed never settled"),
        ("drag", f"0.5 rho C_D A |w| w, C_D = {config['material']['c_d']:g} constant; "
                 f"rule: {drag_rule(config)}",
         "0.5 rho C_D A |w| w, C_D = 0.44 + 24.4/Re_p (fixed in the source, whose comment calls "
         "it Dallavalle's), fluid velocity of the cell holding the centre"),
        ("hindrance", f"(1 - phi)^-{f['hindrance']:g} (flow.hindrance)", f"expoRZ = {f['hindrance']:g}"),
        ("lift", "none", "lift = False"),
        ("fluctuations", "flow.turbulence = false", "velFluct = False (zero fluctuations)"),
        ("fluid model", f"mixing length kappa int (phi_max - phi)/phi_max dz, kappa "
                        f"{f['kappa']:g}, phi_max {f['phi_max']:g}, nu 1e-6 m^2/s",
         f"ilm = 2 (Li & Sawamoto), kappa {f['kappa']:g}, phiMax {f['phi_max']:g}, "
         "viscoDyn 1e-3 Pa s, irheolf 0"),
        ("driving", ustar_note, "dpdx = -rho u*^2/depth, gravity[0] = 0 (no slope)"),
        ("fluid grid", f"lowest point of the mobile grains to y_b + {f['depth']:g} m, cells "
                       f"<= {f['grid']:g} d", "the same rule, computed on YADE's bed"),
        ("coupling", f"every {f['coupling_every']} steps, one implicit step of "
                     f"{f['coupling_every']} dt", f"every {f['coupling_every']} steps, "
                     f"fluidResolution over {f['coupling_every']} dt in steps of "
                     f"{YADE_FLUID_DT:g} s"),
        ("q", "sum V v_x / (L W) over the mobile grains, every sample",
         "the same, every sample"),
    ]


def shear_velocity(tau_star: float, config: dict) -> float:
    (grain,) = config["bed"]["classes"]
    return physics.shear_velocity(tau_star, grain["d"], s=config["material"]["s"])


def q_scale(config: dict) -> float:
    """sqrt((s - 1) g d^3): q* = q / this."""
    (grain,) = config["bed"]["classes"]
    return math.sqrt((config["material"]["s"] - 1.0) * physics.GRAVITY * grain["d"] ** 3)
