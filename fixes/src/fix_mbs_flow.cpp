/* ----------------------------------------------------------------------
   fix mbs_flow: fluid forcing of the movable-bed simulator
   Gotoh, Harada & Sakai (2000); model restated in docs/model.md.

   Per step, for the grains of the group:
     1. bed level: y_top = highest centre (surface highest, the paper's rule)
        or highest centre in the packed bed (surface packed: a grain whose
        strip of the solid-fraction profile is at least packed_fraction, so
        saltating grains do not lift the bed); surface grains = centres within
        `band` below y_top; y_b = their mean centre height, k_s = their mean
        diameter (two or three MPI reductions);
     2. mean flow: rough-wall log law U(z) = u* (ln(z/k_s)/kappa + A_r),
        z = y - y_b, U = 0 where the law is not positive;
     3. turbulence: Gaussian u', v' with Nezu's rms 2.30 and 1.27 u* exp(-z/h),
        standard normals held for `interval` steps;
     4. sheltering of grains in the bed (keyword shelter);
     5. force: quadratic drag 0.5 rho C_D |w| w A2 d^2 on the relative
        velocity w, plus the submerged weight rho (s-1) A3 d^3 g.
   The inertial mass (added mass included) is the atom's rmass, set by the
   deck through the particle density rho (s + C_M).

   fluid rans replaces steps 1-4: the mean flow is solved on a 1-D vertical
   grid from the grains' solid fraction and drag (two-way coupling, see the
   block "fluid rans" below); fluctuations scale with the local shear velocity.
------------------------------------------------------------------------- */

#include "fix_mbs_flow.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "group.h"
#include "input.h"
#include "memory.h"
#include "modify.h"
#include "update.h"
#include "variable.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {

// constants of the model (model.md s2, s5); the keywords' defaults
constexpr double PI = 3.14159265358979323846;
constexpr double A2 = PI / 4.0;              // projected area = A2 d^2
constexpr double A3 = PI / 6.0;              // volume = A3 d^3
constexpr double NEZU_U = 2.30;              // u'_rms / u* at the bed (Nezu 1977)
constexpr double NEZU_V = 1.27;              // v'_rms / u* at the bed
constexpr double MASS_TOLERANCE = 1.0e-6;    // relative, for the added-mass check

const char *const KEYWORDS =
    "rho, s, cd, cm, kappa, ar, depth, g, turbulence, interval, seed, band, shelter, surface, "
    "packed_fraction, surface_every, fluid, nu, phi_max, grid, coupling_every, hindrance, "
    "mixing_length, bottom, roughness";
constexpr double STRIPS_PER_BAND = 4.0;    // strip height of the solid-fraction profile = band / 4
constexpr double MAX_STRIPS = 1.0e6;       // a profile larger than this is refused
constexpr double NO_LEVEL = -1.0e300;      // "no grain": below any height

// fluid rans (fixes/README.md, "fluid rans")
constexpr double NU_WATER = 1.0e-6;          // kinematic viscosity of water near 20 C, m^2/s
constexpr double PHI_MAX_2D = 0.82;          // random disc packing, measured on this project's beds
constexpr double PHI_MAX_3D = 0.60;          // random loose sphere packing
constexpr double GRID_FRACTION = 0.25;       // default cell height / smallest diameter
constexpr double GRID_FRACTION_MAX = 0.5;    // coarser cells blur the bed's phi profile
constexpr double MAX_CELLS = 1.0e6;
constexpr double SPINUP_TOLERANCE = 1.0e-6;    // steady residual / total driving force
constexpr int SPINUP_MAX_ITERATIONS = 2000;
constexpr double SPINUP_STEP = 0.5;    // longest pseudo-time step / (depth / (kappa u*))
constexpr int RESTART_HEADER = 9;      // doubles before the per-cell fluid state

// fraction of a sphere's volume below height u (in radii from its centre)
inline double sphere_below(double u)
{
  if (u <= -1.0) return 0.0;
  if (u >= 1.0) return 1.0;
  return 0.25 * (2.0 + 3.0 * u - u * u * u);
}

// fraction of a grain's solid below height u: a sphere's volume in 3-D, a disc's area in 2-D
// (the exact overlaps with slabs and strips)
inline double solid_below(double u, bool three_d)
{
  if (three_d || u <= -1.0 || u >= 1.0) return sphere_below(u);
  return 0.5 + (u * std::sqrt(1.0 - u * u) + std::asin(u)) / PI;
}

// index of the strip holding height t (in strip heights above the box floor), floor(t)
// without the libm call; exact for |t| < 2^31
inline int strip_of(double t)
{
  const int k = static_cast<int>(t);
  return (t < k) ? k - 1 : k;
}

/* Counter-based random numbers: a draw is a pure function of (seed, atom ID,
   draw number), so the forcing is the same on any number of ranks, needs no
   per-atom state to migrate, and continues across restarts. The mixer is the
   SplitMix64 finaliser (Steele, Lea & Flood 2014), applied to each key word in
   turn so that neighbouring keys give unrelated outputs. */
inline uint64_t mix64(uint64_t z)
{
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

inline double unit_open(uint64_t bits)    // uniform in (0,1), never 0
{ return (static_cast<double>(bits >> 11) + 0.5) * (1.0 / 9007199254740992.0); }

// two independent standard normals for (seed, id, draw), by Box-Muller
inline void gaussian_pair(uint64_t seed, uint64_t id, uint64_t draw, double &n1, double &n2)
{
  const uint64_t key = mix64(mix64(mix64(seed) ^ id) ^ draw);
  const double u1 = unit_open(mix64(key ^ 0x9e3779b97f4a7c15ULL));
  const double u2 = unit_open(mix64(key ^ 0x3c6ef372fe94f82aULL));
  const double r = std::sqrt(-2.0 * std::log(u1));
  n1 = r * std::cos(2.0 * PI * u2);
  n2 = r * std::sin(2.0 * PI * u2);
}

// a new draw into an atom's cache; out of line so that the per-step check inlines
#if defined(__GNUC__)
__attribute__((noinline))
#endif
void fresh_draw(uint64_t seed, int64_t id, int64_t window, double *normals, int64_t &key,
                int64_t &key_window)
{
  gaussian_pair(seed, static_cast<uint64_t>(id), static_cast<uint64_t>(window), normals[0],
                normals[1]);
  key = id;
  key_window = window;
}

std::string num(double value)
{
  char buf[32];
  snprintf(buf, sizeof(buf), "%g", value);
  return buf;
}

}    // namespace

/* ---------------------------------------------------------------------- */

FixMbsFlow::FixMbsFlow(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), ustar_const(0.0), ustar_ivar(-1), rho(1000.0), s(2.65), cd(0.4), cm(0.5),
    kappa(0.4), ar(8.5), depth(0.20), g(9.81), turbulence(1), interval(100), seed(12345),
    seed_given(0), band(0.0), band_given(0), shelter(SHELTER_EXPOSED), surface(SURFACE_PACKED),
    packed_fraction(0.2), surface_every(10), packed_level(0.0), packed_valid(0),
    roughness_rule(ROUGHNESS_FRACTION), vertical(1), fluid(FLUID_LOGLAW), nu(NU_WATER),
    phi_max(0.0), grid_fraction(GRID_FRACTION), coupling_every(10), hindrance(0.0),
    mixing_length(1), bottom_given(NO_LEVEL), grid(), fluid_ready(0), coupled_step(-1.0),
    bed_stress_fluid(0.0), bed_stress_total(0.0), bed_level(0.0), roughness(0.0), top_level(0.0),
    ustar_now(0.0), n_surface(0.0), flow(nullptr), xi(nullptr), xi_key(nullptr), xi_window(nullptr),
    nmax(0), mass_checked(0)
{
  if (narg < 5 || strcmp(arg[3], "ustar") != 0)
    fail("Illegal fix mbs_flow command: expected 'fix ID group mbs_flow ustar U [keyword value "
         "...]'");

  if (strncmp(arg[4], "v_", 2) == 0) {
    ustar_var = arg[4] + 2;
    if (ustar_var.empty()) fail("fix mbs_flow ustar: empty variable name in 'v_'");
  } else {
    ustar_const = parse_number("ustar", arg[4]);
    check_positive("ustar", ustar_const, true);
  }

  int iarg = 5;
  while (iarg < narg) {
    const char *key = arg[iarg];
    if (iarg + 1 >= narg) fail(std::string("fix mbs_flow keyword '") + key + "' needs a value");
    const char *value = arg[iarg + 1];
    if (strcmp(key, "rho") == 0) {
      rho = parse_number(key, value);
      check_positive(key, rho, false);
    } else if (strcmp(key, "s") == 0) {
      s = parse_number(key, value);
      if (s <= 1.0) fail("fix mbs_flow s must be > 1 (grains denser than water), got " + num(s));
    } else if (strcmp(key, "cd") == 0) {
      cd = parse_number(key, value);
      check_positive(key, cd, true);
    } else if (strcmp(key, "cm") == 0) {
      cm = parse_number(key, value);
      check_positive(key, cm, true);
    } else if (strcmp(key, "kappa") == 0) {
      kappa = parse_number(key, value);
      check_positive(key, kappa, false);
    } else if (strcmp(key, "ar") == 0) {
      ar = parse_number(key, value);
      check_positive(key, ar, true);
    } else if (strcmp(key, "depth") == 0) {
      depth = parse_number(key, value);
      check_positive(key, depth, false);
    } else if (strcmp(key, "g") == 0) {
      g = parse_number(key, value);
      check_positive(key, g, true);
    } else if (strcmp(key, "turbulence") == 0) {
      turbulence = parse_yes_no(key, value);
    } else if (strcmp(key, "interval") == 0) {
      interval = parse_steps(key, value);
    } else if (strcmp(key, "seed") == 0) {
      const int value_int = parse_int(key, value);
      if (value_int < 1)
        fail("fix mbs_flow seed must be a positive integer, got " + std::string(value));
      seed = static_cast<uint64_t>(value_int);
      seed_given = 1;
    } else if (strcmp(key, "band") == 0) {
      band = parse_number(key, value);
      check_positive(key, band, false);
      band_given = 1;
    } else if (strcmp(key, "shelter") == 0) {
      shelter = parse_choice(key, value, {"none", "below", "exposed"});
    } else if (strcmp(key, "surface") == 0) {
      surface = parse_choice(key, value, {"highest", "packed"});
    } else if (strcmp(key, "surface_every") == 0) {
      surface_every = parse_steps(key, value);
    } else if (strcmp(key, "packed_fraction") == 0) {
      packed_fraction = parse_number(key, value);
      if (!(packed_fraction > 0.0 && packed_fraction < 1.0))
        fail("fix mbs_flow packed_fraction must be between 0 and 1, got " + std::string(value));
    } else if (strcmp(key, "roughness") == 0) {
      roughness_rule = parse_choice(key, value, {"fraction", "number"});
    } else if (strcmp(key, "fluid") == 0) {
      fluid = parse_choice(key, value, {"loglaw", "rans"});
    } else if (strcmp(key, "nu") == 0) {
      nu = parse_number(key, value);
      check_positive(key, nu, false);
    } else if (strcmp(key, "phi_max") == 0) {
      if (strcmp(value, "measured") == 0)
        phi_max = -1.0;
      else {
        phi_max = parse_number(key, value);
        if (!(phi_max > 0.0 && phi_max < 1.0))
          fail("fix mbs_flow phi_max must be between 0 and 1 or 'measured', got " +
               std::string(value));
      }
    } else if (strcmp(key, "grid") == 0) {
      grid_fraction = parse_number(key, value);
      if (!(grid_fraction > 0.0 && grid_fraction <= GRID_FRACTION_MAX))
        fail("fix mbs_flow grid (cell height / smallest diameter) must be > 0 and <= " +
             num(GRID_FRACTION_MAX) + ", got " + std::string(value));
    } else if (strcmp(key, "coupling_every") == 0) {
      coupling_every = parse_steps(key, value);
    } else if (strcmp(key, "hindrance") == 0) {
      hindrance = parse_number(key, value);
      check_positive(key, hindrance, true);
    } else if (strcmp(key, "mixing_length") == 0) {
      mixing_length = parse_yes_no(key, value);
    } else if (strcmp(key, "bottom") == 0) {
      bottom_given = parse_number(key, value);
    } else {
      fail(std::string("Unknown fix mbs_flow keyword '") + key + "' (allowed: " + KEYWORDS + ")");
    }
    iarg += 2;
  }

  if (!atom->radius_flag || !atom->rmass_flag)
    fail("fix mbs_flow requires per-atom radius and rmass (atom_style sphere)");

  vertical = (domain->dimension == 2) ? 1 : 2;

  vector_flag = 1;
  size_vector = 8;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 4;
  peratom_freq = 1;
  restart_global = 1;

  // per-atom output exists from the start, zero until the first force call
  grow_per_atom();
  for (int i = 0; i < atom->nlocal; i++) flow[i][0] = flow[i][1] = flow[i][2] = flow[i][3] = 0.0;

  // fluid rans: the grid is laid over the bed as it is now (a restart file's grid replaces it),
  // so that its size is known to fix ave/time and other consumers of the global array
  if (fluid == FLUID_RANS) {
    if (phi_max == 0.0) phi_max = (vertical == 2) ? PHI_MAX_3D : PHI_MAX_2D;
    lay_grid();
    array_flag = 1;
    size_array_rows = grid.n;
    size_array_cols = 5;
    extarray = 0;
  }
}

/* ----------------------------------------------------------------------
   per-atom arrays follow atom->nmax; they are recomputed every step, so
   they need no migration with their atoms (the draw cache checks IDs)
------------------------------------------------------------------------- */

void FixMbsFlow::grow_per_atom()
{
  const int want = atom->nmax > 0 ? atom->nmax : 1;
  if (want <= nmax) return;
  memory->destroy(flow);
  memory->destroy(xi);
  memory->destroy(xi_key);
  memory->destroy(xi_window);
  nmax = want;
  memory->create(flow, nmax, 4, "mbs_flow:flow");
  memory->create(xi, nmax, 2, "mbs_flow:xi");
  memory->create(xi_key, nmax, "mbs_flow:xi_key");
  memory->create(xi_window, nmax, "mbs_flow:xi_window");
  for (int i = 0; i < nmax; i++) xi_key[i] = -1;
  array_atom = flow;
}

/* ---------------------------------------------------------------------- */

FixMbsFlow::~FixMbsFlow()
{
  memory->destroy(flow);
  memory->destroy(xi);
  memory->destroy(xi_key);
  memory->destroy(xi_window);
}

/* ---------------------------------------------------------------------- */

int FixMbsFlow::setmask()
{
  int mask = 0;
  mask |= POST_FORCE;
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixMbsFlow::init()
{
  if (strcmp(update->unit_style, "si") != 0)
    fail(std::string("fix mbs_flow requires 'units si', the deck uses '") + update->unit_style +
         "'");
  if (group->count(igroup) == 0)
    fail(std::string("fix mbs_flow group '") + group->names[igroup] + "' has no atoms");

  if (!ustar_var.empty()) {
#ifdef MBS_LIGGGHTS
    // LIGGGHTS's Variable::find takes a char * (it only reads it)
    ustar_ivar = input->variable->find(const_cast<char *>(ustar_var.c_str()));
#else
    ustar_ivar = input->variable->find(ustar_var.c_str());
#endif
    if (ustar_ivar < 0) fail("fix mbs_flow ustar: variable '" + ustar_var + "' does not exist");
    if (!input->variable->equalstyle(ustar_ivar))
      fail("fix mbs_flow ustar: variable '" + ustar_var + "' is not an equal-style variable");
  }

  // default band: the largest diameter in the group (model.md s5)
  if (!band_given) band = largest_diameter();

  if (!mass_checked) check_added_mass();
  mass_checked = 1;
}

/* ---------------------------------------------------------------------- */

double FixMbsFlow::largest_diameter()
{
  double dmax_local = 0.0, dmax = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) dmax_local = fmax(dmax_local, 2.0 * atom->radius[i]);
  MPI_Allreduce(&dmax_local, &dmax, 1, MPI_DOUBLE, MPI_MAX, world);
  if (dmax <= 0.0) fail("fix mbs_flow: grains of the group have zero radius");
  return dmax;
}

/* ----------------------------------------------------------------------
   warn once if rmass is not rho (s + cm) V: the fix applies the submerged
   weight from the radius and relies on rmass for the inertial mass
------------------------------------------------------------------------- */

void FixMbsFlow::check_added_mass()
{
  const double density = rho * (s + cm);
  double bad_local = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double r = atom->radius[i];
    const double expected = density * 4.0 / 3.0 * PI * r * r * r;
    if (fabs(atom->rmass[i] - expected) > MASS_TOLERANCE * expected) bad_local += 1.0;
  }
  double bad = 0.0;
  MPI_Allreduce(&bad_local, &bad, 1, MPI_DOUBLE, MPI_SUM, world);
  if (bad > 0.0 && comm->me == 0)
    error->warning(FLERR,
                   ("fix mbs_flow: " + num(bad) +
                    " grains have rmass != rho (s + cm) V = " + num(density) +
                    " kg/m^3 x sphere volume; the inertial mass then does not carry "
                    "the added mass (set the particle density to rho (s + cm))")
                       .c_str());
}

/* ---------------------------------------------------------------------- */

void FixMbsFlow::setup(int vflag)
{
  packed_valid = 0;    // a run (or a resumed run) profiles the bed at its first step
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

double FixMbsFlow::current_ustar()
{
  if (ustar_ivar < 0) return ustar_const;
  modify->clearstep_compute();
  const double value = input->variable->compute_equal(ustar_ivar);
  modify->addstep_compute(update->ntimestep + 1);
  if (!(value >= 0.0))
    fail("fix mbs_flow ustar: variable '" + ustar_var + "' gave " + num(value) + ", must be >= 0");
  return value;
}

/* ----------------------------------------------------------------------
   mean bed level y_b and roughness k_s from the surface band (model.md s5)
------------------------------------------------------------------------- */

void FixMbsFlow::detect_bed()
{
  double **x = atom->x;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;

  const int vert = vertical;
  const int bit = groupbit;

  // surface packed: the packed bed's top moves slowly, so it is profiled every surface_every
  // steps and at each setup; if no strip is packed (a few loose grains) the highest centre
  if (surface == SURFACE_PACKED && (!packed_valid || update->ntimestep % surface_every == 0)) {
    const Strips strips = strip_geometry();
    profile_solid(strips);
    packed_level = highest_centre(&strips);
    packed_valid = 1;
  }
  top_level = (surface == SURFACE_PACKED && packed_level > NO_LEVEL) ? packed_level
                                                                     : highest_centre(nullptr);

  // branch-free loop: the test below is unpredictable in a bed, and this runs every step
  const double floor_level = top_level - band;
  // k_s weights each grain by its share of the bed: d^2 (disc area) in 2-D, d^3 (volume) in
  // 3-D, so k_s = sum d^3 / sum d^2 or sum d^4 / sum d^3 (the paper's d_m = sum f_i d_i); or
  // the plain number mean (roughness number). y_b is the number mean of the centre heights.
  const bool by_fraction = (roughness_rule == ROUGHNESS_FRACTION);
  const bool three_d = (vert == 2);
  double count = 0.0, sum_y = 0.0, sum_d = 0.0, sum_w = 0.0, sum_wd = 0.0;
  for (int i = 0; i < nlocal; i++) {
    const double y = x[i][vert];
    const double in = ((mask[i] & bit) && y >= floor_level && y <= top_level) ? 1.0 : 0.0;
    count += in;
    sum_y += in * y;
    sum_d += in * radius[i];
    if (by_fraction) {
      const double d = 2.0 * radius[i];
      const double w = in * (three_d ? d * d * d : d * d);
      sum_w += w;
      sum_wd += w * d;
    }
  }
  // count, sum of heights, of diameters, of weights, of weighted diameters
  double sums_local[5] = {count, sum_y, 2.0 * sum_d, sum_w, sum_wd};
  double sums[5];
  MPI_Allreduce(sums_local, sums, by_fraction ? 5 : 3, MPI_DOUBLE, MPI_SUM, world);
  n_surface = sums[0];
  if (n_surface > 0.0) {
    bed_level = sums[1] / n_surface;
    roughness = by_fraction ? sums[4] / sums[3] : sums[2] / n_surface;
  }
}

/* ----------------------------------------------------------------------
   surface packed: the solid fraction is profiled in horizontal strips of
   height band/4 over the box; a grain is in the packed bed if the strip
   holding its centre has a solid fraction >= packed_fraction.
------------------------------------------------------------------------- */

FixMbsFlow::Strips FixMbsFlow::strip_geometry()
{
  const int vert = vertical;
  Strips strips;
  strips.lo = domain->boxlo[vert];
  strips.h = band / STRIPS_PER_BAND;
  strips.inv_h = 1.0 / strips.h;
  const double n_strips = ceil(domain->prd[vert] / strips.h);
  if (n_strips > MAX_STRIPS)
    fail("fix mbs_flow surface packed: the box is " + num(n_strips) +
         " strips of band/4 high; raise band or use surface highest");
  strips.n = static_cast<int>(n_strips);
  // a strip's area (2-D) or volume (3-D)
  strips.size = strips.h * domain->prd[0] * ((vert == 2) ? domain->prd[1] : 1.0);
  return strips;
}

/* ----------------------------------------------------------------------
   solid per strip, summed over ranks into strip_solid. Each grain's solid is
   spread over the strips it crosses with the sphere's cumulative volume
   (2 + 3u - u^3)/4, u = (height - centre)/r: exact in 3-D, within 0.04 of a
   disc's area fraction in 2-D, and free of transcendental functions.
------------------------------------------------------------------------- */

void FixMbsFlow::profile_solid(const Strips &strips)
{
  double **x = atom->x;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int vert = vertical;
  const bool three_d = (vert == 2);

  strip_local.assign(strips.n, 0.0);
  strip_solid.resize(strips.n);
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double r = radius[i];
    const double y = x[i][vert];
    const double solid = three_d ? 4.0 / 3.0 * PI * r * r * r : PI * r * r;
    const double inv_r = 1.0 / r;
    int k = strip_of((y - r - strips.lo) * strips.inv_h);
    const int k_last = strip_of((y + r - strips.lo) * strips.inv_h);
    double below = 0.0;    // cumulative fraction of the grain below the current strip's top
    for (; k <= k_last; k++) {
      const double strip_top = strips.lo + (k + 1) * strips.h;
      const double top = (strip_top < y + r) ? strip_top : y + r;
      const double u = (top - y) * inv_r;
      const double cumulative = 0.25 * (2.0 + 3.0 * u - u * u * u);
      if (k >= 0 && k < strips.n) strip_local[k] += solid * (cumulative - below);
      below = cumulative;
    }
  }
  MPI_Allreduce(strip_local.data(), strip_solid.data(), strips.n, MPI_DOUBLE, MPI_SUM, world);
}

/* ----------------------------------------------------------------------
   the highest centre of the group's grains over all ranks; with `packed`,
   only of those in the packed bed (strip_solid of that profile). NO_LEVEL if
   there is none.
------------------------------------------------------------------------- */

double FixMbsFlow::highest_centre(const Strips *packed)
{
  double **x = atom->x;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int vert = vertical;
  const int bit = groupbit;
  const double packed_solid = packed ? packed_fraction * packed->size : 0.0;

  // branch-free: the tests are unpredictable in a bed
  double top_local = NO_LEVEL;
  for (int i = 0; i < nlocal; i++) {
    const double y = x[i][vert];
    bool in = (mask[i] & bit) != 0;
    if (packed) {
      int k = strip_of((y - packed->lo) * packed->inv_h);
      k = (k < 0) ? 0 : ((k >= packed->n) ? packed->n - 1 : k);
      in = in && strip_solid[k] >= packed_solid;
    }
    const double candidate = in ? y : NO_LEVEL;
    top_local = (candidate > top_local) ? candidate : top_local;
  }
  double top = NO_LEVEL;
  MPI_Allreduce(&top_local, &top, 1, MPI_DOUBLE, MPI_MAX, world);
  return top;
}

/* ----------------------------------------------------------------------
   the draw of atom i in this window, computed once per window: atoms keep
   their local index between reneighborings, and a moved atom fails the key.
   This and the other per-grain helpers are inline: in the plugin (a shared
   library) an out-of-line member is called through the PLT, never inlined.
------------------------------------------------------------------------- */

inline void FixMbsFlow::draw_normals(int i, int64_t window)
{
  const int64_t id = static_cast<int64_t>(atom->tag[i]);
  if (xi_key[i] != id || xi_window[i] != window)
    fresh_draw(seed, id, window, xi[i], xi_key[i], xi_window[i]);
}

/* ---------------------------------------------------------------------- */

void FixMbsFlow::post_force(int /*vflag*/)
{
  grow_per_atom();
  ustar_now = current_ustar();
  if (fluid == FLUID_RANS)
    post_force_rans();
  else
    post_force_loglaw();
}

/* ----------------------------------------------------------------------
   grain i in a fluid moving at (u_fluid, v_fluid): the quadratic drag on the
   relative velocity (times `factor`, the hindrance) and the submerged weight
   added to its force, and its per-atom output
------------------------------------------------------------------------- */

inline void FixMbsFlow::apply_fluid_force(int i, double u_fluid, double v_fluid, double factor)
{
  double **v = atom->v;
  double **f = atom->f;
  const int vert = vertical;
  const bool three_d = (vert == 2);
  const double d = 2.0 * atom->radius[i];
  const double wu = u_fluid - v[i][0];
  const double wv = v_fluid - v[i][vert];
  const double wl = three_d ? -v[i][1] : 0.0;    // lateral (3-D): relative motion only
  const double c = 0.5 * rho * cd * A2 * d * d * sqrt(wu * wu + wv * wv + wl * wl) * factor;

  f[i][0] += c * wu;
  f[i][vert] += c * wv - rho * (s - 1.0) * A3 * g * d * d * d;
  if (three_d) f[i][1] += c * wl;

  flow[i][0] = u_fluid;
  flow[i][1] = v_fluid;
  flow[i][2] = c * wu;
  flow[i][3] = c * wv;
}

/* ---------------------------------------------------------------------- */

void FixMbsFlow::post_force_loglaw()
{
  detect_bed();

  double **x = atom->x;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int vert = vertical;

  const double ks = roughness;
  const double z0 = ks * exp(-kappa * ar);    // where the log law reaches zero
  const double log_offset =
      ar - log(ks > 0.0 ? ks : 1.0) / kappa;    // U = u* (ln z / kappa + this)
  const double inv_kappa = 1.0 / kappa;
  const double inv_depth = 1.0 / depth;
  const int64_t window = static_cast<int64_t>(update->ntimestep / interval);
  const bool fluctuate = turbulence && ustar_now > 0.0;
  const double u_rms0 = NEZU_U * ustar_now, v_rms0 = NEZU_V * ustar_now;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double r = radius[i];
    const double d = 2.0 * r;
    const double z = x[i][vert] - bed_level;

    // exposure: the fraction of the grain's height above y_b, or a step (shelter below), or 1
    double exposure = 1.0;
    if (shelter != SHELTER_NONE) {
      if (z <= -r)
        exposure = 0.0;
      else if (shelter == SHELTER_EXPOSED && z < r)
        exposure = (z + r) / d;
    }

    // sheltered grains (most of a bed) skip the transcendental functions
    double u_fluid = 0.0, v_fluid = 0.0;
    if (exposure > 0.0) {
      if (z > z0) u_fluid = ustar_now * (log(z) * inv_kappa + log_offset);
      if (fluctuate) {
        draw_normals(i, window);
        const double decay = (z > 0.0) ? exp(-z * inv_depth) : 1.0;    // Nezu's profile, z >= 0
        u_fluid += u_rms0 * decay * xi[i][0];
        v_fluid = v_rms0 * decay * xi[i][1];
      }
      u_fluid *= exposure;
      v_fluid *= exposure;
    }

    apply_fluid_force(i, u_fluid, v_fluid, 1.0);
  }
}

/* ======================================================================
   fluid rans: horizontally averaged streamwise momentum of the fluid on a
   1-D vertical grid (fixes/README.md, "fluid rans"; Revil-Baudard &
   Chauchat 2013, Maurin et al. 2015):
     rho eps dU/dt = d/dz[rho eps (nu + nu_t) dU/dz] + rho eps G - F_p,
     eps = 1 - phi, nu_t = l_m^2 |dU/dz|, l_m = kappa int (phi_max - phi)/phi_max dz,
   U = 0 at the grid bottom, dU/dz = 0 at the free surface. Finite volumes:
   U, phi, F_p per cell, nu_t and the shear stress per face.
   ====================================================================== */

/* ----------------------------------------------------------------------
   the grid over the bed as it is when the fix is defined: from the lowest
   point of the group's grains (or `bottom`) to the free surface at the
   initial bed level (the bed rule on the bed at rest) plus depth
------------------------------------------------------------------------- */

void FixMbsFlow::lay_grid()
{
  if (group->count(igroup) == 0)
    fail("fix mbs_flow fluid rans: the group has no atoms; define the fix after the grains");
  if (!band_given) band = largest_diameter();
  detect_bed();
  if (n_surface <= 0.0) fail("fix mbs_flow fluid rans: no surface grains to set the bed level");

  double low_local = 1.0e300, dmin_local = 1.0e300, low = 0.0, dmin = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    low_local = fmin(low_local, atom->x[i][vertical] - atom->radius[i]);
    dmin_local = fmin(dmin_local, 2.0 * atom->radius[i]);
  }
  MPI_Allreduce(&low_local, &low, 1, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(&dmin_local, &dmin, 1, MPI_DOUBLE, MPI_MIN, world);

  grid.bed = bed_level;
  grid.surface = grid.bed + depth;
  grid.bottom = (bottom_given > NO_LEVEL) ? bottom_given : low;
  if (!(grid.surface > grid.bottom))
    fail("fix mbs_flow bottom: the grid bottom " + num(grid.bottom) +
         " m is not below the free surface " + num(grid.surface) + " m");
  const double cells = ceil((grid.surface - grid.bottom) / (grid_fraction * dmin));
  if (cells > MAX_CELLS)
    fail("fix mbs_flow grid: " + num(cells) + " cells of " + num(grid_fraction) +
         " smallest diameters over the depth; raise grid");
  grid.n = static_cast<int>(cells);
  grid.h = (grid.surface - grid.bottom) / grid.n;    // the top face is the free surface
  make_grid();
  fluid_ready = 0;
}

/* per-cell and per-face storage for grid.n cells; U starts at rest */

void FixMbsFlow::make_grid()
{
  const size_t n = static_cast<size_t>(grid.n);
  grid.inv_h = 1.0 / grid.h;
  grid.cell_size = grid.h * domain->prd[0] * ((vertical == 2) ? domain->prd[1] : 1.0);
  u_cell.assign(n, 0.0);
  phi_cell.assign(n, 0.0);
  drag_cell.assign(n, 0.0);
  jac_cell.assign(n, 0.0);
  hinder_cell.assign(n, 1.0);
  nut_face.assign(n + 1, 0.0);
  ushear_face.assign(n + 1, 0.0);
  lm_face.assign(n + 1, 0.0);
  tau_face.assign(n + 1, 0.0);
  moment_cell.assign(3 * (n + 1), 0.0);
  cell_local.assign(3 * n, 0.0);
  cell_sum.assign(3 * n, 0.0);
  tri_c.assign(n, 0.0);
  tri_d.assign(n, 0.0);
}

/* ---------------------------------------------------------------------- */

inline int FixMbsFlow::cell_of(double y) const
{
  int k = strip_of((y - grid.bottom) * grid.inv_h);
  return (k < 0) ? 0 : ((k >= grid.n) ? grid.n - 1 : k);
}

/* ----------------------------------------------------------------------
   the fluid velocity a grain of radius r centred at y sees: U averaged over
   the grain's volume with the sphere's slice weights (3/4)(1 - u^2) du. U is
   0 below the bottom and the top cell's above the free surface. Averaging,
   rather than sampling U at the centre, makes every cell's U act on the
   drag of the solid in it: sampled at centres, the cells between two rows of
   centres decouple from the grains and the profile oscillates cell to cell
   inside the bed. The weight is a quadratic in height and U is constant per
   cell, so the average is a combination of the first three moments of U
   over the grain, read from prefix sums in O(1) (a big grain spans tens of
   cells of the smallest grain's grid).
------------------------------------------------------------------------- */

inline double FixMbsFlow::grain_velocity(double y, double r) const
{
  const double inv_h = grid.inv_h;
  const double c = (y - grid.bottom) * inv_h, rho = r * inv_h;    // in cell heights
  double hi[3], lo[3];
  velocity_moments(c + rho, hi);
  velocity_moments(c - rho, lo);
  const double m0 = hi[0] - lo[0], m1 = hi[1] - lo[1], m2 = hi[2] - lo[2];
  const double a2 = 1.0 / (rho * rho);
  // (3 / 4 rho) int U (1 - (s - c)^2 / rho^2) ds over [c - rho, c + rho]
  return 0.75 / rho * ((1.0 - c * c * a2) * m0 + 2.0 * c * a2 * m1 - a2 * m2);
}

/* int_0^t U(s) s^p ds, p = 0, 1, 2, in cell heights s from the bottom */

inline void FixMbsFlow::velocity_moments(double t, double *moment) const
{
  const int n = grid.n;
  if (t <= 0.0) {
    moment[0] = moment[1] = moment[2] = 0.0;
    return;
  }
  int k = static_cast<int>(t);
  if (k > n) k = n;
  const double u = u_cell[(k < n) ? k : n - 1];
  const double t2 = t * t, k1 = k, k2 = k1 * k1;
  moment[0] = moment_cell[3 * k] + u * (t - k1);
  moment[1] = moment_cell[3 * k + 1] + u * (t2 - k2) * 0.5;
  moment[2] = moment_cell[3 * k + 2] + u * (t2 * t - k2 * k1) * (1.0 / 3.0);
}

/* local shear velocity sqrt(nu_t |dU/dz|) = l_m |dU/dz|, linear between faces */

inline double FixMbsFlow::shear_velocity_at(double y) const
{
  const double t = (y - grid.bottom) * grid.inv_h;
  if (t <= 0.0 || t >= grid.n) return 0.0;
  const int f = static_cast<int>(t);
  return ushear_face[f] + (t - f) * (ushear_face[f + 1] - ushear_face[f]);
}

inline double FixMbsFlow::driving_acceleration() const
{
  return ustar_now * ustar_now / depth;    // shear rho u*^2 at the initial bed level in clear water
}

/* ----------------------------------------------------------------------
   solid fraction phi, drag per unit volume F_p and its derivative in U per
   cell, from the grains' drag at the current profile (summed over ranks in
   one reduction). A grain's share of a cell is its exact overlap (disc and
   strip in 2-D, sphere and slab in 3-D); F_p is the grain's drag per unit
   grain volume times that share of solid, so in 2-D the grains are spheres
   in a slab as thick as their volume per disc area, consistently with phi.
------------------------------------------------------------------------- */

void FixMbsFlow::profile_fluid(bool fluctuate)
{
  double **x = atom->x;
  double **v = atom->v;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int vert = vertical;
  const bool three_d = (vert == 2);
  const int n = grid.n;
  const double drag_coeff = 0.5 * rho * cd * A2;
  const int64_t window = static_cast<int64_t>(update->ntimestep / interval);
  fluctuate = fluctuate && turbulence && ustar_now > 0.0;

  std::fill(cell_local.begin(), cell_local.end(), 0.0);
  double *solid = cell_local.data(), *drag = solid + n, *jac = drag + n;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double r = radius[i];
    const double d = 2.0 * r;
    const double y = x[i][vert];
    if (y + r <= grid.bottom || y - r >= grid.surface) continue;

    double u_prime = 0.0, v_fluid = 0.0;
    if (fluctuate) {
      draw_normals(i, window);
      const double u_shear = shear_velocity_at(y);
      u_prime = NEZU_U * u_shear * xi[i][0];
      v_fluid = NEZU_V * u_shear * xi[i][1];
    }
    const double wu = grain_velocity(y, r) + u_prime - v[i][0];
    const double wv = v_fluid - v[i][vert];
    const double wl = three_d ? -v[i][1] : 0.0;
    const double w2 = wu * wu + wv * wv + wl * wl;
    const double c = drag_coeff * d * d * sqrt(w2) * hinder_cell[cell_of(y)];
    // d(c wu)/dU for the quadratic drag: c (1 + wu^2/|w|^2)
    const double dc = (w2 > 0.0) ? c * (1.0 + wu * wu / w2) : 0.0;

    // the grain's drag is c (sum_k w_k U_k + u' - u_p) with the slice weights w_k of
    // grain_velocity; cell k takes the part w_k c (U_k + u' - u_p), linear in its own U_k, so
    // the cells sum to the grain's drag and each cell's U acts on the drag in it
    const double grain_solid = three_d ? A3 * d * d * d : PI * r * r;    // sphere, or disc area
    const double per_volume = grain_solid / (A3 * d * d * d);
    const double slip = u_prime - v[i][0];
    const double inv_r = 1.0 / r;
    const int k_first = cell_of(y - r), k_last = cell_of(y + r);
    const double u_first = (grid.bottom + k_first * grid.h - y) * inv_r;
    double below = solid_below(u_first, three_d), below_weight = sphere_below(u_first);
    for (int k = k_first; k <= k_last; k++) {
      const double u_top = (grid.bottom + (k + 1) * grid.h - y) * inv_r;
      const double above = solid_below(u_top, three_d), above_weight = sphere_below(u_top);
      const double weight = (above_weight - below_weight) * per_volume;
      solid[k] += grain_solid * (above - below);
      drag[k] += weight * c * (u_cell[k] + slip);
      jac[k] += weight * dc;
      below = above;
      below_weight = above_weight;
    }
  }
  MPI_Allreduce(cell_local.data(), cell_sum.data(), 3 * n, MPI_DOUBLE, MPI_SUM, world);
  const double inv_size = 1.0 / grid.cell_size;
  for (int k = 0; k < n; k++) {
    phi_cell[k] = cell_sum[k] * inv_size;
    drag_cell[k] = cell_sum[n + k] * inv_size;
    jac_cell[k] = cell_sum[2 * n + k] * inv_size;
  }
}

/* ----------------------------------------------------------------------
   mixing length and hindrance from phi; eddy viscosity, local shear velocity
   and shear stress per face from U. phi counts as phi_max below the highest
   cell that reaches phi_max: turbulence is fully damped in the packed bed.
   `changed` says what moved since the last call: a coupled step changes phi
   first (the mixing length, the hindrance), then U (its prefix moments).
------------------------------------------------------------------------- */

void FixMbsFlow::update_closure(int changed)
{
  const int n = grid.n;
  const double h = grid.h;
  if (changed & CHANGED_PHI) {
    int packed_top = -1;
    for (int k = 0; k < n; k++)
      if (phi_cell[k] >= phi_max) packed_top = k;
    lm_face[0] = 0.0;
    for (int k = 0; k < n; k++) {
      const double phi = (k <= packed_top) ? phi_max : phi_cell[k];
      lm_face[k + 1] = lm_face[k] + (mixing_length ? kappa * (phi_max - phi) / phi_max * h : 0.0);
      const double eps = 1.0 - phi_cell[k];
      hinder_cell[k] = (hindrance > 0.0 && eps > 0.0) ? pow(eps, -hindrance) : 1.0;
    }
  }
  // prefix moments of U for grain_velocity: int_0^k U s^p ds, s in cell heights
  if (changed & CHANGED_U) {
    moment_cell[0] = moment_cell[1] = moment_cell[2] = 0.0;
    for (int k = 0; k < n; k++) {
      const double k1 = k, k2 = k1 * k1, j1 = k + 1.0, j2 = j1 * j1;
      moment_cell[3 * k + 3] = moment_cell[3 * k] + u_cell[k];
      moment_cell[3 * k + 4] = moment_cell[3 * k + 1] + u_cell[k] * (j2 - k2) * 0.5;
      moment_cell[3 * k + 5] =
          moment_cell[3 * k + 2] + u_cell[k] * (j2 * j1 - k2 * k1) * (1.0 / 3.0);
    }
  }
  nut_face[0] = nut_face[n] = ushear_face[0] = ushear_face[n] = tau_face[n] = 0.0;
  tau_face[0] = rho * (1.0 - phi_cell[0]) * nu * u_cell[0] / (0.5 * h);
  for (int f = 1; f < n; f++) {
    const double gradient = (u_cell[f] - u_cell[f - 1]) / h;
    const double lm = lm_face[f];
    nut_face[f] = lm * lm * fabs(gradient);
    ushear_face[f] = lm * fabs(gradient);
    const double eps = 1.0 - 0.5 * (phi_cell[f - 1] + phi_cell[f]);
    tau_face[f] = rho * eps * (nu + nut_face[f]) * gradient;
  }
}

/* ----------------------------------------------------------------------
   one implicit step of dt_fluid (backward Euler; dt_fluid <= 0: the steady
   equation). The drag is linearised about the current profile with its
   derivative in U (implicit drag), the eddy viscosity is lagged and
   linearised about the current profile (Newton's flux
   rho eps [(nu + 2 nu_t) dU_new/dz - nu_t dU_old/dz], which converges where
   plain lagging oscillates). One tridiagonal solve (Thomas algorithm).
   Returns the largest change of U.
------------------------------------------------------------------------- */

double FixMbsFlow::advance_fluid(double dt_fluid, double G)
{
  const int n = grid.n;
  const double h = grid.h;
  std::vector<double> &c = tri_c, &d = tri_d;

  double below_coeff = rho * (1.0 - phi_cell[0]) * nu / (0.5 * h), below_explicit = 0.0;
  for (int k = 0; k < n; k++) {
    const double eps = 1.0 - phi_cell[k];
    double above_coeff = 0.0, above_explicit = 0.0;
    if (k < n - 1) {
      const double eps_face = 1.0 - 0.5 * (phi_cell[k] + phi_cell[k + 1]);
      const double nut = nut_face[k + 1];
      above_coeff = rho * eps_face * (nu + 2.0 * nut) / h;
      above_explicit = rho * eps_face * nut * (u_cell[k + 1] - u_cell[k]) / h;
    }
    const double mass = (dt_fluid > 0.0) ? rho * eps * h / dt_fluid : 0.0;
    const double diag = mass + below_coeff + above_coeff + jac_cell[k] * h;
    const double rhs = mass * u_cell[k] +
        h * (rho * eps * G - drag_cell[k] + jac_cell[k] * u_cell[k]) - above_explicit +
        below_explicit;
    const double lower = (k > 0) ? -below_coeff : 0.0;
    const double denom = diag - ((k > 0) ? lower * c[k - 1] : 0.0);    // forward sweep
    c[k] = -above_coeff / denom;
    d[k] = (rhs - ((k > 0) ? lower * d[k - 1] : 0.0)) / denom;
    below_coeff = above_coeff;
    below_explicit = above_explicit;
  }
  double change = 0.0;
  for (int k = n - 1; k >= 0; k--) {
    const double u_new = d[k] - ((k < n - 1) ? c[k] * u_cell[k + 1] : 0.0);
    const double du = u_new - u_cell[k];
    drag_cell[k] += jac_cell[k] * du;    // F_p at the new profile, as the solve balanced it
    change = (fabs(du) > change) ? fabs(du) : change;    // fmax, without the libm call
    u_cell[k] = u_new;
  }
  update_closure(CHANGED_U);
  return change;
}

/* ----------------------------------------------------------------------
   residual of the steady equation at the current profile, summed |R_k| over
   the cells, relative to the total driving force rho G int eps dz
------------------------------------------------------------------------- */

double FixMbsFlow::steady_residual(double G)
{
  double residual = 0.0, forcing = 0.0;
  for (int k = 0; k < grid.n; k++) {
    const double source = rho * (1.0 - phi_cell[k]) * G * grid.h;
    residual += fabs(tau_face[k + 1] - tau_face[k] + source - drag_cell[k] * grid.h);
    forcing += source;
  }
  return (forcing > 0.0) ? residual / forcing : 0.0;
}

/* ----------------------------------------------------------------------
   the clear-water profile over the bed as it is (grains not moved, mean
   drag, no fluctuations): pseudo-time steps of growing length until the
   steady residual is below SPINUP_TOLERANCE
------------------------------------------------------------------------- */

void FixMbsFlow::spin_up()
{
  const double G = driving_acceleration();
  std::fill(u_cell.begin(), u_cell.end(), 0.0);
  profile_fluid(false);
  update_closure();
  if (G <= 0.0) return;
  // pseudo-time steps up to a fraction of the outer flow's relaxation time depth / (kappa u*):
  // longer ones overshoot (the drag's derivative vanishes where the water is still)
  const double dt_max = SPINUP_STEP * depth / (kappa * ustar_now);
  double dt_pseudo = 1.0e-3 * dt_max;
  double residual = steady_residual(G), last = residual;
  int iteration = 0;
  for (; iteration < SPINUP_MAX_ITERATIONS && residual > SPINUP_TOLERANCE; iteration++) {
    advance_fluid(dt_pseudo, G);
    profile_fluid(false);    // drag at the new profile
    update_closure();
    residual = steady_residual(G);
    dt_pseudo = (residual < last) ? fmin(2.0 * dt_pseudo, dt_max) : 0.5 * dt_pseudo;
    last = residual;
  }
  if (comm->me == 0) {
    const std::string report = "fix mbs_flow fluid rans: clear-water profile over " +
        std::to_string(grid.n) + " cells, steady residual " + num(residual) + " after " +
        std::to_string(iteration) + " pseudo-time steps";
    if (residual > SPINUP_TOLERANCE)
      error->warning(FLERR, (report + " (not converged)").c_str());
    else if (screen)
      fprintf(screen, "%s\n", report.c_str());
    if (logfile) fprintf(logfile, "%s\n", report.c_str());
  }
}

/* ----------------------------------------------------------------------
   phi_max measured: the mean solid fraction of the cells one band above the
   bottom to one band below the initial bed level (the packed bed's plateau)
------------------------------------------------------------------------- */

void FixMbsFlow::measure_phi_max()
{
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k < grid.n; k++) {
    const double z = grid.bottom + (k + 0.5) * grid.h;
    if (z < grid.bottom + band || z > grid.bed - band) continue;
    sum += phi_cell[k];
    count++;
  }
  if (count == 0 || !(sum > 0.0))
    fail("fix mbs_flow phi_max measured: the bed is less than two bands (" + num(2.0 * band) +
         " m) deep; give phi_max a value");
  phi_max = fmin(sum / count, 0.99);
}

/* ----------------------------------------------------------------------
   fluid shear stress at the initial bed level (faces interpolated), and the
   total: plus the drag on the grains above that level
------------------------------------------------------------------------- */

void FixMbsFlow::bed_stresses()
{
  const double t = (grid.bed - grid.bottom) / grid.h;
  const int f = (t < 0.0) ? 0 : ((t >= grid.n) ? grid.n - 1 : static_cast<int>(t));
  const double part = fmin(fmax(t - f, 0.0), 1.0);
  bed_stress_fluid = tau_face[f] + part * (tau_face[f + 1] - tau_face[f]);
  double drag_above = drag_cell[f] * (1.0 - part) * grid.h;
  for (int k = f + 1; k < grid.n; k++) drag_above += drag_cell[k] * grid.h;
  bed_stress_total = bed_stress_fluid + drag_above;
}

/* ----------------------------------------------------------------------
   fluid rans, per step: every coupling_every steps the fluid is advanced by
   coupling_every * dt from the grains' drag at the current profile, then
   every grain gets the (new) profile at its centre. A step is coupled once:
   the setup of a later run at the same step (or of a resumed run) only
   applies the forces.
------------------------------------------------------------------------- */

void FixMbsFlow::post_force_rans()
{
  if (!fluid_ready) {
    profile_fluid(false);
    if (phi_max < 0.0) measure_phi_max();
    spin_up();
    fluid_ready = 1;
  }
  const bigint step = update->ntimestep;
  if (step % coupling_every == 0 && static_cast<double>(step) != coupled_step) {
    detect_bed();    // the bed outputs follow the grains at the coupled steps
    profile_fluid(true);
    update_closure(CHANGED_PHI);    // the prefix moments of U are those of the last fluid step
    advance_fluid(coupling_every * update->dt, driving_acceleration());
    bed_stresses();
    coupled_step = static_cast<double>(step);
  }

  double **x = atom->x;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int vert = vertical;
  const int64_t window = static_cast<int64_t>(update->ntimestep / interval);
  const bool fluctuate = turbulence && ustar_now > 0.0;

  // two passes, the fluid velocity at each grain, then the forces: shorter loop bodies, whose
  // grains the processor overlaps better than one long chain per grain
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double r = radius[i];
    const double y = x[i][vert];
    double u_fluid = grain_velocity(y, r), v_fluid = 0.0;
    if (fluctuate) {
      draw_normals(i, window);
      const double u_shear = shear_velocity_at(y);
      u_fluid += NEZU_U * u_shear * xi[i][0];
      v_fluid = NEZU_V * u_shear * xi[i][1];
    }
    flow[i][0] = u_fluid;
    flow[i][1] = v_fluid;
  }
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double factor = (hindrance > 0.0) ? hinder_cell[cell_of(x[i][vert])] : 1.0;
    apply_fluid_force(i, flow[i][0], flow[i][1], factor);
  }
}

/* ----------------------------------------------------------------------
   global array (fluid rans), one row per cell: height of the centre, U, phi,
   F_p, nu_t (mean of the cell's faces)
------------------------------------------------------------------------- */

double FixMbsFlow::compute_array(int i, int j)
{
  if (fluid != FLUID_RANS || i < 0 || i >= grid.n) return 0.0;
  switch (j) {
    case 0:
      return grid.bottom + (i + 0.5) * grid.h;
    case 1:
      return u_cell[i];
    case 2:
      return phi_cell[i];
    case 3:
      return drag_cell[i];
    default:
      return 0.5 * (nut_face[i] + nut_face[i + 1]);
  }
}

/* ---------------------------------------------------------------------- */

double FixMbsFlow::compute_vector(int n)
{
  switch (n) {
    case 0:
      return bed_level;
    case 1:
      return roughness;
    case 2:
      return top_level;
    case 3:
      return ustar_now;
    case 4:
      return n_surface;
    case 5:
      return bed_stress_fluid;
    case 6:
      return bed_stress_total;
    default:
      return (fluid == FLUID_RANS) ? grid.bed : 0.0;
  }
}

/* ---------------------------------------------------------------------- */

double FixMbsFlow::memory_usage()
{
  return nmax * (6.0 * sizeof(double) + 2.0 * sizeof(int64_t)) +
      2.0 * strip_solid.size() * sizeof(double) + 19.0 * u_cell.size() * sizeof(double);
}

/* ----------------------------------------------------------------------
   restart: the draws are a function of (seed, id, step / interval), so the
   seed and interval are all the turbulence state there is; fluid rans adds
   its grid, the last coupled step and the per-cell U, phi and F_p:
   seed, interval, fluid, n, h, bottom, bed, coupled_step, phi_max, U[n], phi[n], F_p[n]
------------------------------------------------------------------------- */

void FixMbsFlow::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  std::vector<double> list = {static_cast<double>(seed), static_cast<double>(interval),
                              static_cast<double>(fluid)};
  if (fluid == FLUID_RANS) {
    const double header[RESTART_HEADER - 3] = {
        static_cast<double>(grid.n), grid.h, grid.bottom, grid.bed, coupled_step, phi_max};
    list.insert(list.end(), header, header + RESTART_HEADER - 3);
    list.insert(list.end(), u_cell.begin(), u_cell.end());
    list.insert(list.end(), phi_cell.begin(), phi_cell.end());
    list.insert(list.end(), drag_cell.begin(), drag_cell.end());
  }
  int size = static_cast<int>(list.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list.data(), sizeof(double), list.size(), fp);
}

void FixMbsFlow::restart(char *buf)
{
  double list[3];
  memcpy(list, buf, sizeof(list));
  const uint64_t saved_seed = static_cast<uint64_t>(list[0]);
  const int saved_interval = static_cast<int>(list[1]);
  if (!seed_given)
    seed = saved_seed;
  else if (seed != saved_seed && comm->me == 0)
    error->warning(FLERR,
                   ("fix mbs_flow: seed " + std::to_string(seed) +
                    " differs from the restart file's " + std::to_string(saved_seed) +
                    "; the turbulence sequence does not continue")
                       .c_str());
  if (saved_interval != interval && comm->me == 0)
    error->warning(FLERR,
                   ("fix mbs_flow: interval " + std::to_string(interval) +
                    " differs from the restart file's " + std::to_string(saved_interval))
                       .c_str());

  if (fluid != FLUID_RANS) return;
  if (static_cast<int>(list[2]) != FLUID_RANS) {
    if (comm->me == 0)
      error->warning(FLERR,
                     "fix mbs_flow fluid rans: the restart file has no fluid state; the "
                     "clear-water profile is converged afresh over the current bed");
    return;
  }
  double header[RESTART_HEADER];
  memcpy(header, buf, sizeof(header));
  grid.n = static_cast<int>(header[3]);
  grid.h = header[4];
  grid.bottom = header[5];
  grid.bed = header[6];
  grid.surface = grid.bed + depth;
  coupled_step = header[7];
  phi_max = header[8];
  const double saved_surface = grid.bottom + grid.n * grid.h;
  if (fabs(saved_surface - grid.surface) > 1.0e-9 * (fabs(saved_surface) + depth))
    fail("fix mbs_flow depth " + num(depth) + " differs from the restart file's " +
         num(saved_surface - grid.bed) + ": its fluid grid ends at the free surface");
  const int n = grid.n;
  std::vector<double> state(3 * static_cast<size_t>(n));
  memcpy(state.data(), buf + sizeof(header), state.size() * sizeof(double));
  make_grid();    // buffers for the saved size; keeps the saved geometry
  u_cell.assign(state.begin(), state.begin() + n);
  phi_cell.assign(state.begin() + n, state.begin() + 2 * n);
  drag_cell.assign(state.begin() + 2 * n, state.end());
  size_array_rows = n;
  update_closure();
  fluid_ready = 1;
}

/* ----------------------------------------------------------------------
   argument helpers: our own parsing, so that an error names the keyword
   and the same code compiles in LAMMPS and LIGGGHTS
------------------------------------------------------------------------- */

double FixMbsFlow::parse_number(const char *keyword, const char *value)
{
  char *end = nullptr;
  const double result = strtod(value, &end);
  if (end == value || *end != '\0' || !std::isfinite(result))
    fail(std::string("fix mbs_flow ") + keyword + ": expected a number, got '" + value + "'");
  return result;
}

int FixMbsFlow::parse_int(const char *keyword, const char *value)
{
  char *end = nullptr;
  const long result = strtol(value, &end, 10);
  if (end == value || *end != '\0' || result > 2147483647L || result < -2147483647L)
    fail(std::string("fix mbs_flow ") + keyword + ": expected an integer, got '" + value + "'");
  return static_cast<int>(result);
}

// a step count >= 1
int FixMbsFlow::parse_steps(const char *keyword, const char *value)
{
  const int steps = parse_int(keyword, value);
  if (steps < 1)
    fail(std::string("fix mbs_flow ") + keyword + " must be >= 1 step, got " +
         std::to_string(steps));
  return steps;
}

int FixMbsFlow::parse_yes_no(const char *keyword, const char *value)
{ return 1 - parse_choice(keyword, value, {"yes", "no"}); }

// the index of value among the keyword's words (the enums follow their order)
int FixMbsFlow::parse_choice(const char *keyword, const char *value,
                             const std::vector<const char *> &choices)
{
  std::string allowed;
  for (size_t k = 0; k < choices.size(); k++) {
    if (strcmp(value, choices[k]) == 0) return static_cast<int>(k);
    allowed +=
        std::string(k == 0 ? "'" : (k + 1 < choices.size() ? ", '" : " or '")) + choices[k] + "'";
  }
  fail(std::string("fix mbs_flow ") + keyword + " must be " + allowed + ", got '" + value + "'");
  return 0;
}

void FixMbsFlow::check_positive(const char *keyword, double value, bool allow_zero)
{
  if (value < 0.0 || (!allow_zero && value == 0.0))
    fail(std::string("fix mbs_flow ") + keyword + " must be " + (allow_zero ? ">= 0" : "> 0") +
         ", got " + num(value));
}

void FixMbsFlow::fail(const std::string &message)
{
  error->all(FLERR, message.c_str());
  std::abort();    // not reached; Error::all is not declared noreturn in older LAMMPS and LIGGGHTS
}
