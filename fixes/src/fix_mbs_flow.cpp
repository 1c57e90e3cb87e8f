/* ----------------------------------------------------------------------
   fix mbs_flow: fluid forcing of the movable-bed simulator
   Gotoh, Harada & Sakai (2000); model restated in shared/docs/model.md.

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
constexpr double A2 = PI / 4.0;    // projected area = A2 d^2
constexpr double A3 = PI / 6.0;    // volume = A3 d^3
constexpr double NEZU_U = 2.30;    // u'_rms / u* at the bed (Nezu 1977)
constexpr double NEZU_V = 1.27;    // v'_rms / u* at the bed
constexpr double MASS_TOLERANCE = 1.0e-6;    // relative, for the added-mass check

const char *const KEYWORDS =
    "rho, s, cd, cm, kappa, ar, depth, g, turbulence, interval, seed, band, shelter, surface, "
    "packed_fraction, surface_every";
constexpr double STRIPS_PER_BAND = 4.0;      // strip height of the solid-fraction profile = band / 4
constexpr double MAX_STRIPS = 1.0e6;         // a profile larger than this is refused
constexpr double NO_LEVEL = -1.0e300;        // "no grain": below any height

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
{
  return (static_cast<double>(bits >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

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

std::string num(double value)
{
  char buf[32];
  snprintf(buf, sizeof(buf), "%g", value);
  return buf;
}

}    // namespace

/* ---------------------------------------------------------------------- */

FixMbsFlow::FixMbsFlow(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), ustar_const(0.0), ustar_ivar(-1), rho(1000.0), s(2.65), cd(0.4),
    cm(0.5), kappa(0.4), ar(8.5), depth(0.20), g(9.81), turbulence(1), interval(100),
    seed(12345), seed_given(0), band(0.0), band_given(0), shelter(SHELTER_EXPOSED),
    surface(SURFACE_PACKED), packed_fraction(0.2), surface_every(10), packed_level(0.0),
    packed_valid(0), vertical(1),
    bed_level(0.0), roughness(0.0), top_level(0.0), ustar_now(0.0), n_surface(0.0),
    flow(nullptr), xi(nullptr), xi_key(nullptr), xi_window(nullptr), nmax(0), mass_checked(0)
{
  if (narg < 5 || strcmp(arg[3], "ustar") != 0)
    fail("Illegal fix mbs_flow command: expected 'fix ID group mbs_flow ustar U [keyword value ...]'");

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
      if (strcmp(value, "yes") == 0) turbulence = 1;
      else if (strcmp(value, "no") == 0) turbulence = 0;
      else fail(std::string("fix mbs_flow turbulence must be 'yes' or 'no', got '") + value + "'");
    } else if (strcmp(key, "interval") == 0) {
      interval = parse_int(key, value);
      if (interval < 1)
        fail("fix mbs_flow interval must be >= 1 step, got " + std::to_string(interval));
    } else if (strcmp(key, "seed") == 0) {
      const int value_int = parse_int(key, value);
      if (value_int < 1) fail("fix mbs_flow seed must be a positive integer, got " + std::string(value));
      seed = static_cast<uint64_t>(value_int);
      seed_given = 1;
    } else if (strcmp(key, "band") == 0) {
      band = parse_number(key, value);
      check_positive(key, band, false);
      band_given = 1;
    } else if (strcmp(key, "shelter") == 0) {
      if (strcmp(value, "none") == 0) shelter = SHELTER_NONE;
      else if (strcmp(value, "below") == 0) shelter = SHELTER_BELOW;
      else if (strcmp(value, "exposed") == 0) shelter = SHELTER_EXPOSED;
      else
        fail(std::string("fix mbs_flow shelter must be 'none', 'below' or 'exposed', got '") +
             value + "'");
    } else if (strcmp(key, "surface") == 0) {
      if (strcmp(value, "highest") == 0) surface = SURFACE_HIGHEST;
      else if (strcmp(value, "packed") == 0) surface = SURFACE_PACKED;
      else
        fail(std::string("fix mbs_flow surface must be 'highest' or 'packed', got '") + value + "'");
    } else if (strcmp(key, "surface_every") == 0) {
      surface_every = parse_int(key, value);
      if (surface_every < 1)
        fail("fix mbs_flow surface_every must be >= 1 step, got " + std::to_string(surface_every));
    } else if (strcmp(key, "packed_fraction") == 0) {
      packed_fraction = parse_number(key, value);
      if (!(packed_fraction > 0.0 && packed_fraction < 1.0))
        fail("fix mbs_flow packed_fraction must be between 0 and 1, got " + std::string(value));
    } else {
      fail(std::string("Unknown fix mbs_flow keyword '") + key + "' (allowed: " + KEYWORDS + ")");
    }
    iarg += 2;
  }

  if (!atom->radius_flag || !atom->rmass_flag)
    fail("fix mbs_flow requires per-atom radius and rmass (atom_style sphere)");

  vertical = (domain->dimension == 2) ? 1 : 2;

  vector_flag = 1;
  size_vector = 5;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 4;
  peratom_freq = 1;
  restart_global = 1;

  // per-atom output exists from the start, zero until the first force call
  grow_per_atom();
  for (int i = 0; i < atom->nlocal; i++) flow[i][0] = flow[i][1] = flow[i][2] = flow[i][3] = 0.0;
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
    fail(std::string("fix mbs_flow requires 'units si', the deck uses '") + update->unit_style + "'");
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
  if (!band_given) {
    double dmax_local = 0.0;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) dmax_local = fmax(dmax_local, 2.0 * atom->radius[i]);
    MPI_Allreduce(&dmax_local, &band, 1, MPI_DOUBLE, MPI_MAX, world);
    if (band <= 0.0) fail("fix mbs_flow: grains of the group have zero radius");
  }

  if (!mass_checked) check_added_mass();
  mass_checked = 1;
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
                   ("fix mbs_flow: " + num(bad) + " grains have rmass != rho (s + cm) V = " +
                    num(density) + " kg/m^3 x sphere volume; the inertial mass then does not carry "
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
  double count = 0.0, sum_y = 0.0, sum_d = 0.0;
  for (int i = 0; i < nlocal; i++) {
    const double y = x[i][vert];
    const double in = ((mask[i] & bit) && y >= floor_level && y <= top_level) ? 1.0 : 0.0;
    count += in;
    sum_y += in * y;
    sum_d += in * radius[i];
  }
  double sums_local[3] = {count, sum_y, 2.0 * sum_d};    // count, sum of heights, of diameters
  double sums[3];
  MPI_Allreduce(sums_local, sums, 3, MPI_DOUBLE, MPI_SUM, world);
  n_surface = sums[0];
  if (n_surface > 0.0) {
    bed_level = sums[1] / n_surface;
    roughness = sums[2] / n_surface;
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
   their local index between reneighborings, and a moved atom fails the key
------------------------------------------------------------------------- */

void FixMbsFlow::draw_normals(int i, int64_t window)
{
  const int64_t id = static_cast<int64_t>(atom->tag[i]);
  if (xi_key[i] == id && xi_window[i] == window) return;
  gaussian_pair(seed, static_cast<uint64_t>(id), static_cast<uint64_t>(window), xi[i][0], xi[i][1]);
  xi_key[i] = id;
  xi_window[i] = window;
}

/* ---------------------------------------------------------------------- */

void FixMbsFlow::post_force(int /*vflag*/)
{
  grow_per_atom();

  ustar_now = current_ustar();
  detect_bed();

  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int vert = vertical;
  const int three_d = (vert == 2);

  const double ks = roughness;
  const double z0 = ks * exp(-kappa * ar);    // where the log law reaches zero
  const double log_offset = ar - log(ks > 0.0 ? ks : 1.0) / kappa;    // U = u* (ln z / kappa + this)
  const double inv_kappa = 1.0 / kappa;
  const double inv_depth = 1.0 / depth;
  const double weight_coeff = rho * (s - 1.0) * A3 * g;
  const double drag_coeff = 0.5 * rho * cd * A2;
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
      if (z <= -r) exposure = 0.0;
      else if (shelter == SHELTER_EXPOSED && z < r) exposure = (z + r) / d;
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

    const double wu = u_fluid - v[i][0];
    const double wv = v_fluid - v[i][vert];
    const double wl = three_d ? -v[i][1] : 0.0;    // lateral (3-D): relative motion only
    const double c = drag_coeff * d * d * sqrt(wu * wu + wv * wv + wl * wl);

    f[i][0] += c * wu;
    f[i][vert] += c * wv - weight_coeff * d * d * d;
    if (three_d) f[i][1] += c * wl;

    flow[i][0] = u_fluid;
    flow[i][1] = v_fluid;
    flow[i][2] = c * wu;
    flow[i][3] = c * wv;
  }
}

/* ---------------------------------------------------------------------- */

double FixMbsFlow::compute_vector(int n)
{
  switch (n) {
    case 0: return bed_level;
    case 1: return roughness;
    case 2: return top_level;
    case 3: return ustar_now;
    default: return n_surface;
  }
}

/* ---------------------------------------------------------------------- */

double FixMbsFlow::memory_usage()
{
  return nmax * (6.0 * sizeof(double) + 2.0 * sizeof(int64_t)) +
         2.0 * strip_solid.size() * sizeof(double);
}

/* ----------------------------------------------------------------------
   restart: the draws are a function of (seed, id, step / interval), so the
   seed and interval are all the state there is
------------------------------------------------------------------------- */

void FixMbsFlow::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  double list[2] = {static_cast<double>(seed), static_cast<double>(interval)};
  int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 2, fp);
}

void FixMbsFlow::restart(char *buf)
{
  double list[2];
  memcpy(list, buf, sizeof(list));
  const uint64_t saved_seed = static_cast<uint64_t>(list[0]);
  const int saved_interval = static_cast<int>(list[1]);
  if (!seed_given) seed = saved_seed;
  else if (seed != saved_seed && comm->me == 0)
    error->warning(FLERR, ("fix mbs_flow: seed " + std::to_string(seed) +
                           " differs from the restart file's " + std::to_string(saved_seed) +
                           "; the turbulence sequence does not continue")
                              .c_str());
  if (saved_interval != interval && comm->me == 0)
    error->warning(FLERR, ("fix mbs_flow: interval " + std::to_string(interval) +
                           " differs from the restart file's " + std::to_string(saved_interval))
                              .c_str());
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
