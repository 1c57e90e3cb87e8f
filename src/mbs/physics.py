"""Physical constants of the movable-bed model and the closed-form relations built on them.

Every number the project uses for the physics lives here, with its source. The C++ fix
(`fixes/src/fix_mbs_flow.cpp`) carries the same defaults for its keywords; the decks pass them
explicitly from this module, so a rendered deck never depends on the fix's defaults.

Sources:
  [G2000] Gotoh, Harada & Sakai (2000), Movable-bed simulator for fractional transport of
          graded sediment, Annual J. Hydraulic Eng. JSCE. English restatement in
          docs/model.md (sections in brackets below).
  [N1977] Nezu (1977), turbulence intensities in open-channel flow (universal functions).
  [WC2003] Wilcock & Crowe (2003), Surface-based transport model for mixed-size sediment,
          J. Hydraul. Eng. 129(2), 120-128, fitted to flume runs of five sand-gravel
          mixtures; D_sm is the surface's mean size, F_i each class's share of the surface.
"""

from __future__ import annotations

import math

# --- fluid and grain material [G2000, model.md s2] ---
RHO_WATER = 1000.0          # kg/m^3, water density
SPECIFIC_GRAVITY = 2.65     # s = sigma/rho, quartz sand
ADDED_MASS_COEFF = 0.5      # C_M, sphere
DRAG_COEFF = 0.4            # C_D, quadratic drag
# drag coefficient of cd_law newton_stokes, C_D = NEWTON_CD + STOKES_CD / Re_p with Re_p = |w| d /
# nu: Newton's quadratic and Stokes's linear limits added, the law YADE's HydroForceEngine uses
# (pkg/common/HydroForceEngine.cpp; its comment names Dallavalle 1948, whose law is (0.63 +
# 4.8/sqrt(Re_p))^2: 0.61 against 0.46 at Re_p 1000)
NEWTON_CD = 0.44
STOKES_CD = 24.4
WATER_VISCOSITY = 1.0e-6    # m^2/s, kinematic, water near 20 C (fix mbs_flow's nu)
# shear lift coefficient of Wiberg & Smith (1985, J. Geophys. Res. 90(C4), 7341: F_L = 0.5 rho C_L
# A (u_top^2 - u_bottom^2), C_L = 0.2 from Chepil's 1958 measurements), YADE's Cl default
LIFT_COEFF = 0.2
GRAVITY = 9.81              # m/s^2
A2 = math.pi / 4.0          # projected-area factor of a sphere (area = A2 d^2)
A3 = math.pi / 6.0          # volume factor of a sphere (volume = A3 d^3)

# --- mean flow: rough-wall log law [G2000, model.md s5] ---
KARMAN = 0.4                # kappa
LOG_LAW_AR = 8.5            # A_r, rough-wall constant

# --- turbulence: Nezu's universal functions [N1977, model.md s5] ---
NEZU_U_RMS = 2.30           # u'_rms / u* = 2.30 exp(-z/h)
NEZU_V_RMS = 1.27           # v'_rms / u* = 1.27 exp(-z/h)
FLOW_DEPTH = 0.20           # m, h assumed by the paper
TURBULENCE_FREQUENCY = 50.0  # Hz, dominant fluctuation: draws held 0.02 s [model.md s5]

# --- contacts [G2000, model.md s3-4] ---
FRICTION_COEFF = 0.577      # mu, Coulomb sliding (tan 30 deg)
POISSON_RATIO = 0.3         # nu, sets k_t = k_n / (2 (1 + nu))
DAMPING_ALPHA_CN = 1.3      # alpha_cn, tuned by the paper on uniform sediment
PERIOD_STEPS = 20           # contact period T = 20 dt (eq. 8)

# --- reference values for comparisons [model.md s8] ---
TAU_STAR_CM = 0.05          # critical Shields number of the mean diameter (Ashida-Michiue)

# --- Wilcock & Crowe's surface-based model of sand-gravel mixtures [WC2003] ---
# reference Shields number of the surface mean size D_sm against the surface sand fraction F_s:
# tau*_rm = 0.021 + 0.015 exp(-20 F_s)
WC_TAU_STAR_RM_SANDY = 0.021      # its value on a sandy surface (F_s of about 0.3 and above)
WC_TAU_STAR_RM_SAND_FREE = 0.015  # what a surface without sand adds to it (0.036 at F_s = 0)
WC_SAND_DECAY = 20.0              # how fast the sand takes that away
WC_SAND_LIMIT = 2.0e-3            # m: sand is finer than 2 mm
# hiding: tau_ri / tau_rm = (D_i/D_sm)^b, b = 0.67 / (1 + exp(1.5 - D_i/D_sm))
WC_HIDING_SCALE = 0.67
WC_HIDING_OFFSET = 1.5
# transport: W*_i = 0.002 phi^7.5 below phi = 1.35, 14 (1 - 0.894 / phi^0.5)^4.5 above,
# phi = tau / tau_ri; W*_i = (s - 1) g q_Bi / (F_i u*^3)
WC_W_STAR_REFERENCE = 0.002
WC_LOW_EXPONENT = 7.5
WC_PHI_BREAK = 1.35
WC_HIGH_COEFF = 14.0
WC_HIGH_OFFSET = 0.894
WC_HIGH_EXPONENT = 4.5


def inertial_density(s: float = SPECIFIC_GRAVITY, c_m: float = ADDED_MASS_COEFF,
                     rho: float = RHO_WATER) -> float:
    """Particle density that makes LAMMPS's rmass the paper's inertial mass rho (s + C_M)."""
    return rho * (s + c_m)


def inertial_mass(d: float, s: float = SPECIFIC_GRAVITY, c_m: float = ADDED_MASS_COEFF,
                  rho: float = RHO_WATER) -> float:
    """Inertial mass of a grain of diameter d, added mass included: rho (s + C_M) A3 d^3."""
    return inertial_density(s, c_m, rho) * A3 * d ** 3


def submerged_weight(d: float, s: float = SPECIFIC_GRAVITY, rho: float = RHO_WATER,
                     g: float = GRAVITY) -> float:
    """Submerged weight rho (s - 1) A3 d^3 g, in N."""
    return rho * (s - 1.0) * A3 * d ** 3 * g


def settling_velocity(d: float, s: float = SPECIFIC_GRAVITY, cd: float = DRAG_COEFF,
                      g: float = GRAVITY) -> float:
    """Terminal settling velocity in still water with quadratic drag [model.md s2].

    Balance of submerged weight and 0.5 rho C_D w^2 A2 d^2:
    w_s = sqrt(2 (s - 1) g d A3 / (A2 C_D)).
    """
    return math.sqrt(2.0 * (s - 1.0) * g * d * A3 / (A2 * cd))


def newton_stokes_cd(re_p: float) -> float:
    """C_D of cd_law newton_stokes at the particle Reynolds number Re_p = |w| d / nu."""
    return NEWTON_CD + STOKES_CD / re_p


def settling_velocity_newton_stokes(d: float, s: float = SPECIFIC_GRAVITY, g: float = GRAVITY,
                                    nu: float = WATER_VISCOSITY) -> float:
    """Terminal settling velocity with C_D = NEWTON_CD + STOKES_CD nu / (w d): the drag
    0.5 rho A2 d^2 (NEWTON_CD w^2 + STOKES_CD nu w / d) balances the submerged weight, a
    quadratic in w with the positive root."""
    a = 0.5 * A2 * d * d * NEWTON_CD
    b = 0.5 * A2 * d * d * STOKES_CD * nu / d
    c = (s - 1.0) * g * A3 * d ** 3
    return (-b + math.sqrt(b * b + 4.0 * a * c)) / (2.0 * a)


def log_law_velocity(z: float, ustar: float, ks: float, kappa: float = KARMAN,
                     ar: float = LOG_LAW_AR) -> float:
    """Mean streamwise velocity at height z above the bed level; 0 where the law is not positive."""
    if z <= 0.0 or ks <= 0.0:
        return 0.0
    u = ustar * (math.log(z / ks) / kappa + ar)
    return max(u, 0.0)


def surface_velocity(ustar: float, depth: float, ks: float, kappa: float = KARMAN,
                     ar: float = LOG_LAW_AR) -> float:
    """U(h), the log law at the free surface: u* (ln(h/k_s)/kappa + A_r), i.e.
    u* (2.5 ln(h/k_s) + 8.5) with the paper's constants [G2000, model.md s5]; no grain of a
    bed under this flow moves much faster."""
    return log_law_velocity(depth, ustar, ks, kappa, ar)


def frontal_drag(z_c: float, r: float, velocity, cd: float = DRAG_COEFF, rho: float = RHO_WATER,
                 points: int = 4000) -> tuple[float, float]:
    """Streamwise drag on a grain at rest in a sheared flow, integrated over its frontal disc.

    F = 0.5 rho C_D int |U(z)| U(z) w(z) dz over the grain's height, w(z) = 2 sqrt(r^2 - (z -
    z_c)^2) (a sphere's frontal width, also in 2-D), by a midpoint sum of `points` slices;
    `velocity(z)` is the mean flow at height z. For a uniform U it is the paper's drag
    0.5 rho C_D U^2 A2 d^2 (Wiberg & Smith 1987, Water Resour. Res. 23, 1471, built their
    critical-shear model on this integral). Returns the force and its moment about the centre,
    int (z - z_c) dF (N m), the torque a distributed drag would add.
    """
    force = moment = 0.0
    dz = 2.0 * r / points
    for k in range(points):
        offset = -r + (k + 0.5) * dz
        u = velocity(z_c + offset)
        slice_force = 0.5 * rho * cd * abs(u) * u * 2.0 * math.sqrt(r * r - offset * offset) * dz
        force += slice_force
        moment += offset * slice_force
    return force, moment


def shields_number(ustar: float, d: float, s: float = SPECIFIC_GRAVITY,
                   g: float = GRAVITY) -> float:
    """tau* = u*^2 / ((s - 1) g d)."""
    return ustar ** 2 / ((s - 1.0) * g * d)


def shear_velocity(tau_star: float, d: float, s: float = SPECIFIC_GRAVITY,
                   g: float = GRAVITY) -> float:
    """u* = sqrt(tau* (s - 1) g d), the inverse of shields_number."""
    if tau_star < 0.0:
        raise ValueError(f"tau* must be >= 0, got {tau_star}")
    return math.sqrt(tau_star * (s - 1.0) * g * d)


def turbulence_interval(dt: float, frequency: float = TURBULENCE_FREQUENCY) -> int:
    """Steps between fresh turbulence draws so that a draw is held 1/frequency seconds."""
    return max(1, int(round(1.0 / (frequency * dt))))
