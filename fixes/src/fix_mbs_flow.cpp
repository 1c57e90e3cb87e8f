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
        z = y - y_b, U = 0 below z0 where the law reaches zero;
     3. turbulence: Gaussian u', v' with Nezu's rms 2.30 and 1.27 u* exp(-z/h),
        standard normals held for `interval` steps;
     4. force: quadratic drag 0.5 rho C_D |w| w on the relative velocity w,
        by the rule `drag`: integrated over the grain's frontal area at each
        height (frontal, mbs_flow_drag.h), at its centre with the sheltering
        rule `shelter` (centre), or on U averaged over its volume (volume);
        plus the submerged weight rho (s-1) A3 d^3 g.
   The inertial mass (added mass included) is the atom's rmass, set by the
   deck through the particle density rho (s + C_M).

   fluid rans replaces steps 1-3: the mean flow is solved on a 1-D vertical
   grid (mbs_flow_column.h) from the grains' solid fraction and drag (two-way
   coupling); fluctuations scale with the local shear velocity.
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
using namespace MbsFlow;

namespace {

// constants of the model (model.md s2, s5)
constexpr double A2 = PI_CONST / 4.0;        // projected area = A2 d^2
constexpr double A3 = PI_CONST / 6.0;        // volume = A3 d^3
constexpr double NEZU_U = 2.30;              // u'_rms / u* at the bed (Nezu 1977)
constexpr double NEZU_V = 1.27;              // v'_rms / u* at the bed
constexpr double MASS_TOLERANCE = 1.0e-6;    // relative, for the added-mass check

constexpr double STRIPS_PER_BAND = 4.0;    // strip height of the solid-fraction profile = band / 4
constexpr double MAX_STRIPS = 1.0e6;       // a profile larger than this is refused

// fluid rans (fixes/README.md, "fluid rans")
constexpr double PHI_MAX_2D = 0.82;    // random disc packing, measured on this project's beds
constexpr double PHI_MAX_3D = 0.60;    // random loose sphere packing
constexpr double MAX_CELLS = 1.0e6;
constexpr double SPINUP_TOLERANCE = 1.0e-6;    // steady residual / total driving force
constexpr int SPINUP_MAX_ITERATIONS = 2000;
constexpr double SPINUP_STEP = 0.5;    // longest pseudo-time step / (depth / (kappa u*))
constexpr int RESTART_HEADER = 9;      // doubles before the per-cell fluid state

// fraction of a grain's solid below height u: a sphere's volume in 3-D, a disc's area in 2-D
// (the exact overlaps with slabs and strips)
inline double solid_below(double u, bool three_d)
{ return three_d ? sphere_below(u) : disc_below(u); }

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
  n1 = r * std::cos(2.0 * PI_CONST * u2);
  n2 = r * std::sin(2.0 * PI_CONST * u2);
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
    Fix(lmp, narg, arg), ustar_const(0.0), ustar_ivar(-1), seed(0), band_given(false),
    packed_level(0.0), packed_valid(0), vertical(1), fluid_ready(0), coupled_step(-1.0),
    bed_stress_fluid(0.0), bed_stress_total(0.0), slice_first(nullptr), slice_count(nullptr),
    slice_start(nullptr), slice_tag(nullptr), slice_dry(nullptr), slice_wet(nullptr),
    slice_moving(nullptr), slice_max(0), bed_level(0.0), roughness(0.0), top_level(0.0),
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
    char *end = nullptr;
    ustar_const = strtod(arg[4], &end);
    if (end == arg[4] || *end != '\0' || !std::isfinite(ustar_const))
      fail(std::string("fix mbs_flow ustar: expected a number, got '") + arg[4] + "'");
    if (ustar_const < 0.0) fail("fix mbs_flow ustar must be >= 0, got " + num(ustar_const));
  }

  const std::string error = parse_keywords(narg - 5, arg + 5, settings);
  if (!error.empty()) fail(error);
  seed = static_cast<uint64_t>(settings.seed);
  band_given = settings.was_given("band");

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
  if (settings.fluid == FLUID_RANS) {
    if (settings.phi_max == 0.0) settings.phi_max = (vertical == 2) ? PHI_MAX_3D : PHI_MAX_2D;
    ColumnParameters parameters;
    parameters.rho = settings.rho;
    parameters.nu = settings.nu;
    parameters.kappa = settings.kappa;
    parameters.phi_max = settings.phi_max;
    parameters.hindrance = settings.hindrance;
    parameters.mixing_length = settings.mixing_length != 0;
    column.set_parameters(parameters);
    lay_grid();
    array_flag = 1;
    size_array_rows = column.n;
    size_array_cols = 5;
    extarray = 0;
  }
}

/* ----------------------------------------------------------------------
   per-atom arrays follow atom->nmax; they are recomputed every step (or, the
   frontal slices, every fluid step), so they need no migration with their
   atoms: the draw cache and the slices check atom IDs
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

// the slices' per-atom records keep their contents when they grow (the next fluid step reads
// them); a new record belongs to no atom
void FixMbsFlow::grow_slices()
{
  const int want = atom->nmax > 0 ? atom->nmax : 1;
  if (want <= slice_max) return;
  memory->grow(slice_first, want, "mbs_flow:slice_first");
  memory->grow(slice_count, want, "mbs_flow:slice_count");
  memory->grow(slice_start, want, "mbs_flow:slice_start");
  memory->grow(slice_tag, want, "mbs_flow:slice_tag");
  memory->grow(slice_dry, want, "mbs_flow:slice_dry");
  memory->grow(slice_wet, want, "mbs_flow:slice_wet");
  memory->grow(slice_moving, want, "mbs_flow:slice_moving");
  for (int i = slice_max; i < want; i++) slice_tag[i] = -1;
  slice_max = want;
}

/* ---------------------------------------------------------------------- */

FixMbsFlow::~FixMbsFlow()
{
  memory->destroy(flow);
  memory->destroy(xi);
  memory->destroy(xi_key);
  memory->destroy(xi_window);
  memory->destroy(slice_first);
  memory->destroy(slice_count);
  memory->destroy(slice_start);
  memory->destroy(slice_tag);
  memory->destroy(slice_dry);
  memory->destroy(slice_wet);
  memory->destroy(slice_moving);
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
  if (!band_given) settings.band = largest_diameter();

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
  const double density = settings.rho * (settings.s + settings.cm);
  double bad_local = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double r = atom->radius[i];
    const double expected = density * 4.0 / 3.0 * PI_CONST * r * r * r;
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
  packed_valid = 0;    // a run (or a resumed run) profiles the bed at its first step ...
  for (int i = 0; i < slice_max; i++) slice_tag[i] = -1;    // ... and lays the grains' slices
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
  const bool packed = (settings.surface == SURFACE_PACKED);
  if (packed && (!packed_valid || update->ntimestep % settings.surface_every == 0)) {
    const Strips strips = strip_geometry();
    profile_solid(strips);
    packed_level = highest_centre(&strips);
    packed_valid = 1;
  }
  top_level = (packed && packed_level > NO_LEVEL) ? packed_level : highest_centre(nullptr);

  // branch-free loop: the test below is unpredictable in a bed, and this runs every step
  const double floor_level = top_level - settings.band;
  // k_s weights each grain by its share of the bed: d^2 (disc area) in 2-D, d^3 (volume) in
  // 3-D, so k_s = sum d^3 / sum d^2 or sum d^4 / sum d^3 (the paper's d_m = sum f_i d_i); or
  // the plain number mean (roughness number). y_b is the number mean of the centre heights.
  const bool by_fraction = (settings.roughness == ROUGHNESS_FRACTION);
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
  strips.h = settings.band / STRIPS_PER_BAND;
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
    const double solid = three_d ? 4.0 / 3.0 * PI_CONST * r * r * r : PI_CONST * r * r;
    const double inv_r = 1.0 / r;
    int k = floor_index((y - r - strips.lo) * strips.inv_h);
    const int k_last = floor_index((y + r - strips.lo) * strips.inv_h);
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
  const double packed_solid = packed ? settings.packed_fraction * packed->size : 0.0;

  // branch-free: the tests are unpredictable in a bed
  double top_local = NO_LEVEL;
  for (int i = 0; i < nlocal; i++) {
    const double y = x[i][vert];
    bool in = (mask[i] & bit) != 0;
    if (packed) {
      int k = floor_index((y - packed->lo) * packed->inv_h);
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
  if (settings.fluid == FLUID_RANS)
    post_force_rans();
  else
    post_force_loglaw();
}

/* ----------------------------------------------------------------------
   grain i in a fluid moving at (u_fluid, v_fluid): the quadratic drag on the
   relative velocity (times `factor`, the hindrance) and the submerged weight
   added to its force, and its per-atom output (drag centre and volume)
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
  const double c =
      0.5 * settings.rho * settings.cd * A2 * d * d * sqrt(wu * wu + wv * wv + wl * wl) * factor;

  f[i][0] += c * wu;
  f[i][vert] += c * wv - settings.rho * (settings.s - 1.0) * A3 * settings.g * d * d * d;
  if (three_d) f[i][1] += c * wl;

  flow[i][0] = u_fluid;
  flow[i][1] = v_fluid;
  flow[i][2] = c * wu;
  flow[i][3] = c * wv;
}

/* grain i: the frontal integral of its drag (drag frontal) and the submerged weight */

inline void FixMbsFlow::apply_drag(int i, const DragIntegral &drag)
{
  double **f = atom->f;
  const int vert = vertical;
  const double d = 2.0 * atom->radius[i];
  const double c = 0.5 * settings.rho * settings.cd;
  f[i][0] += c * drag.x;
  f[i][vert] += c * drag.y - settings.rho * (settings.s - 1.0) * A3 * settings.g * d * d * d;
  if (vert == 2) f[i][1] += c * drag.lateral;

  flow[i][0] = drag.u_fluid;
  flow[i][1] = drag.v_fluid;
  flow[i][2] = c * drag.x;
  flow[i][3] = c * drag.y;
}

/* ---------------------------------------------------------------------- */

void FixMbsFlow::post_force_loglaw()
{
  detect_bed();

  double **x = atom->x;
  double **v = atom->v;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int vert = vertical;
  const bool three_d = (vert == 2);
  const double kappa = settings.kappa;

  const double ks = roughness;
  const double z0 = ks * exp(-kappa * settings.ar);    // where the log law reaches zero
  const double log_offset =
      settings.ar - log(ks > 0.0 ? ks : 1.0) / kappa;    // U = u* (ln z / kappa + this)
  const double inv_kappa = 1.0 / kappa;
  const double inv_depth = 1.0 / settings.depth;
  const int64_t window = static_cast<int64_t>(update->ntimestep / settings.interval);
  const bool fluctuate = settings.turbulence && ustar_now > 0.0;
  const double u_rms0 = NEZU_U * ustar_now, v_rms0 = NEZU_V * ustar_now;
  const int shelter = settings.shelter;
  const LogLaw law = {ustar_now, inv_kappa, log_offset, z0};
  // still water (u* = 0, as in the packing) is one uniform region: every grain in closed form
  const double z_wet = (ustar_now > 0.0) ? z0 : HUGE_VAL;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double r = radius[i];
    const double d = 2.0 * r;
    const double z = x[i][vert] - bed_level;

    if (settings.drag != DRAG_CENTRE) {
      // water at rest below z0: a grain wholly below it skips the draw and the quadrature
      double u_prime = 0.0, v_prime = 0.0;
      if (fluctuate && z + r > z_wet) {
        draw_normals(i, window);
        const double decay = (z > 0.0) ? exp(-z * inv_depth) : 1.0;    // Nezu's profile, z >= 0
        u_prime = u_rms0 * decay * xi[i][0];
        v_prime = v_rms0 * decay * xi[i][1];
      }
      const double lateral = three_d ? v[i][1] : 0.0;
      if (settings.drag == DRAG_FRONTAL) {
        apply_drag(
            i, frontal_integral(z, r, z_wet, law, u_prime, v_prime, v[i][0], v[i][vert], lateral));
      } else {
        double wet = 0.0;
        const double u_mean = volume_average(z, r, z_wet, law, wet);
        apply_fluid_force(i, u_mean + wet * u_prime, wet * v_prime, 1.0);
      }
      continue;
    }

    // drag centre: the flow at the centre times the exposure, the fraction of the grain's
    // height above y_b, or a step (shelter below), or 1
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
   fluid rans: the fix's side of the coupling (the column itself is
   mbs_flow_column.h): the grid laid over the bed, the grains' solid and
   drag profiled into the column's cells and summed over the ranks, the
   spin-up's drag, and the fluid's forces on the grains.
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
  if (!band_given) settings.band = largest_diameter();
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

  const double bed = bed_level, surface = bed + settings.depth;
  const double bottom = settings.was_given("bottom") ? settings.bottom : low;
  if (!(surface > bottom))
    fail("fix mbs_flow bottom: the grid bottom " + num(bottom) +
         " m is not below the free surface " + num(surface) + " m");
  const double width = (vertical == 2) ? domain->prd[1] : 1.0;
  if (column.lay(bottom, bed, settings.depth, settings.grid * dmin, domain->prd[0], width,
                 MAX_CELLS) == 0)
    fail("fix mbs_flow grid: " + num(ceil((surface - bottom) / (settings.grid * dmin))) +
         " cells of " + num(settings.grid) + " smallest diameters over the depth; raise grid");
  cell_sum.assign(3 * static_cast<size_t>(column.n), 0.0);
  fluid_ready = 0;
}

inline double FixMbsFlow::driving_acceleration() const
{
  // shear rho u*^2 at the initial bed level in clear water
  return ustar_now * ustar_now / settings.depth;
}

/* grain i's frontal slices from its position now, and their compact form for the per-step force
   on the column as it is (drag frontal, mbs_flow_drag.h); none if the grain lies below the
   packed bed's top: it takes the volume rule */

void FixMbsFlow::lay_slices(int i)
{
  const int start = static_cast<int>(slice_area.size());
  const double y = atom->x[i][vertical], r = atom->radius[i];
  slice_start[i] = start;
  slice_tag[i] = static_cast<int64_t>(atom->tag[i]);
  if (y + r <= column.packed_level()) {
    slice_count[i] = 0;
    return;
  }
  lay_frontal_slices(column, y, r, slice_area, slice_first[i], slice_count[i], slice_dry[i]);
  slice_flow.resize(2 * slice_area.size());
  compact_slices(column, slice_area.data() + start, slice_first[i], slice_count[i],
                 slice_flow.data() + 2 * start, slice_wet[i], slice_moving[i]);
}

/* the compact slices of every grain after a fluid step: U and the hindrance moved */

void FixMbsFlow::refresh_slices()
{
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || slice_tag[i] != static_cast<int64_t>(atom->tag[i])) continue;
    const int start = slice_start[i];
    compact_slices(column, slice_area.data() + start, slice_first[i], slice_count[i],
                   slice_flow.data() + 2 * start, slice_wet[i], slice_moving[i]);
  }
}

/* ----------------------------------------------------------------------
   solid fraction phi, drag per unit volume F_p and its derivative in U per
   cell, from the grains' drag at the current profile, summed over ranks in
   one reduction. A grain's solid in a cell is its exact overlap (disc and
   strip in 2-D, sphere and slab in 3-D). F_p is the grain's drag per unit
   grain volume times its share in the cell, so in 2-D the grains are
   spheres in a slab as thick as their volume per disc area, consistently
   with phi. The share is by the rule `drag`:
   - frontal: the drag of each slice of the frontal disc, on that cell's U
     and hindrance; its derivative in that U is the cell's Jacobian. A grain
     below the packed bed's top (the slow pore flow) takes the volume rule;
   - volume: the grain's drag on U averaged over its volume, c (sum_k w_k U_k
     + u' - u_p) with the slice weights w_k of the volume average: cell k
     takes w_k c (U_k + u' - u_p), linear in its own U_k;
   - centre: the drag on the centre cell's U, all of it in that cell (spread
     over the grain's cells, it would depend on a U the implicit step cannot
     take: the spin-up diverged). The cells between rows of centres then carry
     no drag, and U oscillates from cell to cell inside a packed bed.
   The slices of drag frontal are laid here, at the grains' positions now.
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
  const int n = column.n;
  const double drag_coeff = 0.5 * settings.rho * settings.cd * A2;
  const double half_rho_cd = 0.5 * settings.rho * settings.cd;
  const int64_t window = static_cast<int64_t>(update->ntimestep / settings.interval);
  fluctuate = fluctuate && settings.turbulence && ustar_now > 0.0;
  const int rule = settings.drag;
  const double *u_cell = column.u_cell.data();
  const double *hinder = column.hinder_cell.data();
  if (rule == DRAG_FRONTAL) {
    grow_slices();
    slice_area.clear();
    slice_flow.clear();
  }

  column.clear_sources();
  double *solid = column.sources.data(), *drag = solid + n, *jac = drag + n;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double r = radius[i];
    const double d = 2.0 * r;
    const double y = x[i][vert];
    if (rule == DRAG_FRONTAL) lay_slices(i);
    if (y + r <= column.bottom || y - r >= column.surface) continue;

    double u_prime = 0.0, v_fluid = 0.0;
    if (fluctuate) {
      draw_normals(i, window);
      const double u_shear = column.shear_velocity_at(y);
      u_prime = NEZU_U * u_shear * xi[i][0];
      v_fluid = NEZU_V * u_shear * xi[i][1];
    }
    const double grain_solid = three_d ? A3 * d * d * d
                                       : PI_CONST * r * r;    // sphere, or disc area
    const double per_volume = grain_solid / (A3 * d * d * d);
    const double inv_r = 1.0 / r;
    const int k_first = column.cell_of(y - r), k_last = column.cell_of(y + r);
    const double u_first = (column.bottom + k_first * column.h - y) * inv_r;
    double below = solid_below(u_first, three_d);

    if (rule == DRAG_FRONTAL && slice_count[i] > 0) {
      const double *area = slice_area.data() + slice_start[i];
      int k = k_first;
      if (!three_d) {
        // in 2-D the solid in a cell is the grain's frontal slice there (the same disc overlap),
        // but in the top cell, whose slice also holds the part above the free surface
        const int k_end = (k_last < n - 1) ? k_last + 1 : k_last;
        for (; k < k_end; k++) solid[k] += area[k - k_first];
        if (k <= k_last) below = disc_below((column.bottom + k * column.h - y) * inv_r);
      }
      for (; k <= k_last; k++) {
        const double above = solid_below((column.bottom + (k + 1) * column.h - y) * inv_r, three_d);
        solid[k] += grain_solid * (above - below);
        below = above;
      }
      const int start = slice_start[i];
      slice_drag<true>(slice_flow.data() + 2 * start, slice_first[i], slice_count[i], slice_dry[i],
                       slice_wet[i], slice_moving[i], u_prime, v_fluid, v[i][0], v[i][vert],
                       three_d ? v[i][1] : 0.0, half_rho_cd * per_volume, drag, jac);
      continue;
    }

    // drag frontal: a grain below the packed bed's top takes the volume rule (the pore flow)
    const bool by_volume = (rule != DRAG_CENTRE);
    const double u_grain = by_volume ? column.volume_velocity(y, r) : column.velocity_at(y);
    const double wu = u_grain + u_prime - v[i][0];
    const double wv = v_fluid - v[i][vert];
    const double wl = three_d ? -v[i][1] : 0.0;
    const double w2 = wu * wu + wv * wv + wl * wl;
    const int k_centre = column.cell_of(y);
    const double c = drag_coeff * d * d * sqrt(w2) * hinder[k_centre];
    // d(c wu)/dU for the quadratic drag: c (1 + wu^2/|w|^2)
    const double dc = (w2 > 0.0) ? c * (1.0 + wu * wu / w2) : 0.0;

    const double slip = u_prime - v[i][0];
    double below_weight = sphere_below(u_first);
    for (int k = k_first; k <= k_last; k++) {
      const double u_top = (column.bottom + (k + 1) * column.h - y) * inv_r;
      const double above = solid_below(u_top, three_d), above_weight = sphere_below(u_top);
      const double weight = (above_weight - below_weight) * per_volume;
      solid[k] += grain_solid * (above - below);
      if (by_volume) {
        drag[k] += weight * c * (u_cell[k] + slip);
        jac[k] += weight * dc;
      }
      below = above;
      below_weight = above_weight;
    }
    if (rule == DRAG_CENTRE) {
      drag[k_centre] += per_volume * c * wu;
      jac[k_centre] += per_volume * dc;
    }
  }
  MPI_Allreduce(column.sources.data(), cell_sum.data(), 3 * n, MPI_DOUBLE, MPI_SUM, world);
  column.set_sources(cell_sum.data());
}

/* ----------------------------------------------------------------------
   the clear-water profile over the bed as it is (grains not moved, mean
   drag, no fluctuations): pseudo-time steps of growing length until the
   steady residual is below SPINUP_TOLERANCE
------------------------------------------------------------------------- */

void FixMbsFlow::spin_up()
{
  const double G = driving_acceleration();
  // pseudo-time steps up to a fraction of the outer flow's relaxation time depth / (kappa u*):
  // longer ones overshoot (the drag's derivative vanishes where the water is still)
  const double dt_max = SPINUP_STEP * settings.depth / (settings.kappa * ustar_now);
  SpinUpDrag grains(this);
  int steps = 0;
  const double residual =
      column.spin_up(G, dt_max, SPINUP_TOLERANCE, SPINUP_MAX_ITERATIONS, grains, steps);
  check_column();
  if (G <= 0.0) return;
  if (comm->me == 0) {
    const std::string report = "fix mbs_flow fluid rans: clear-water profile over " +
        std::to_string(column.n) + " cells, steady residual " + num(residual) + " after " +
        std::to_string(steps) + " pseudo-time steps";
    if (residual > SPINUP_TOLERANCE)
      error->warning(FLERR, (report + " (not converged)").c_str());
    else if (screen)
      fprintf(screen, "%s\n", report.c_str());
    if (logfile) fprintf(logfile, "%s\n", report.c_str());
  }
}

/* a column that is not finite stops the run with its likeliest cause, before the grains
   carry it into the engine (a NaN position crashes the neighbour lists) */

void FixMbsFlow::check_column()
{
  if (column.finite()) return;
  double factor = 1.0;
  for (int k = 0; k < column.n; k++) factor = fmax(factor, column.hinder_cell[k]);
  fail("fix mbs_flow fluid rans: the fluid velocity is not finite at step " +
       std::to_string(static_cast<long long>(update->ntimestep)) +
       "; the largest drag factor (1 - phi)^-hindrance in the column is " + num(factor) +
       " (hindrance " + num(settings.hindrance) + "), the other coefficients are nu " +
       num(settings.nu) + ", kappa " + num(settings.kappa) + ", cd " + num(settings.cd));
}

/* ----------------------------------------------------------------------
   phi_max measured: the mean solid fraction of the cells one band above the
   bottom to one band below the initial bed level (the packed bed's plateau)
------------------------------------------------------------------------- */

void FixMbsFlow::measure_phi_max()
{
  if (!column.measure_phi_max(settings.band))
    fail("fix mbs_flow phi_max measured: the bed is less than two bands (" +
         num(2.0 * settings.band) + " m) deep; give phi_max a value");
  settings.phi_max = column.parameters().phi_max;
}

/* ----------------------------------------------------------------------
   fluid rans, per step: every coupling_every steps the fluid is advanced by
   coupling_every * dt from the grains' drag at the current profile, then
   every grain gets the (new) profile by the rule `drag`. A step is coupled
   once: the setup of a later run at the same step (or of a resumed run)
   only applies the forces.
------------------------------------------------------------------------- */

void FixMbsFlow::post_force_rans()
{
  if (!fluid_ready) {
    profile_fluid(false);
    if (settings.phi_max < 0.0) measure_phi_max();
    spin_up();
    fluid_ready = 1;
  }
  const bigint step = update->ntimestep;
  if (step % settings.coupling_every == 0 && static_cast<double>(step) != coupled_step) {
    detect_bed();    // the bed outputs follow the grains at the coupled steps
    profile_fluid(true);
    // the prefix moments of U are those of the last fluid step
    column.update_closure(Column::CHANGED_PHI);
    column.advance(settings.coupling_every * update->dt, driving_acceleration());
    check_column();
    column.bed_stresses(bed_stress_fluid, bed_stress_total);
    if (settings.drag == DRAG_FRONTAL) refresh_slices();
    coupled_step = static_cast<double>(step);
  }

  const int64_t window = static_cast<int64_t>(update->ntimestep / settings.interval);
  const bool fluctuate = settings.turbulence && ustar_now > 0.0;
  if (settings.drag == DRAG_FRONTAL) {
    rans_frontal_forces(fluctuate, window);
    return;
  }

  double **x = atom->x;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int vert = vertical;
  const bool volume = (settings.drag == DRAG_VOLUME);

  // two passes, the fluid velocity at each grain, then the forces: shorter loop bodies, whose
  // grains the processor overlaps better than one long chain per grain
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double r = radius[i];
    const double y = x[i][vert];
    double u_fluid = volume ? column.volume_velocity(y, r) : column.velocity_at(y), v_fluid = 0.0;
    if (fluctuate) {
      draw_normals(i, window);
      const double u_shear = column.shear_velocity_at(y);
      u_fluid += NEZU_U * u_shear * xi[i][0];
      v_fluid = NEZU_V * u_shear * xi[i][1];
    }
    flow[i][0] = u_fluid;
    flow[i][1] = v_fluid;
  }
  const bool hinder = settings.hindrance > 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double factor = hinder ? column.hinder_cell[column.cell_of(x[i][vert])] : 1.0;
    apply_fluid_force(i, flow[i][0], flow[i][1], factor);
  }
}

/* ----------------------------------------------------------------------
   drag frontal: every grain's drag from its slices (laid at the last fluid
   step, or now for a grain that has none: a run's first step, or an atom
   that changed its local index), each slice on its cell's U and hindrance,
   the part below the grid bottom on still water
------------------------------------------------------------------------- */

void FixMbsFlow::rans_frontal_forces(bool fluctuate, int64_t window)
{
  double **x = atom->x;
  double **v = atom->v;
  int *mask = atom->mask;
  auto *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const int vert = vertical;
  const bool three_d = (vert == 2);
  const bool hinder = settings.hindrance > 0.0;
  grow_slices();

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (slice_tag[i] != static_cast<int64_t>(tag[i])) lay_slices(i);
    const double y = x[i][vert];
    double u_prime = 0.0, v_prime = 0.0;
    if (fluctuate) {
      draw_normals(i, window);
      const double u_shear = column.shear_velocity_at(y);
      u_prime = NEZU_U * u_shear * xi[i][0];
      v_prime = NEZU_V * u_shear * xi[i][1];
    }
    if (slice_count[i] == 0) {    // below the packed bed's top: the volume rule
      const double factor = hinder ? column.hinder_cell[column.cell_of(y)] : 1.0;
      apply_fluid_force(i, column.volume_velocity(y, atom->radius[i]) + u_prime, v_prime, factor);
      continue;
    }
    const int start = slice_start[i];
    apply_drag(i,
               slice_drag<false>(slice_flow.data() + 2 * start, slice_first[i], slice_count[i],
                                 slice_dry[i], slice_wet[i], slice_moving[i], u_prime, v_prime,
                                 v[i][0], v[i][vert], three_d ? v[i][1] : 0.0, 0.0, nullptr,
                                 nullptr));
  }
}

/* ----------------------------------------------------------------------
   global array (fluid rans), one row per cell: height of the centre, U, phi,
   F_p, nu_t (mean of the cell's faces)
------------------------------------------------------------------------- */

double FixMbsFlow::compute_array(int i, int j)
{
  if (settings.fluid != FLUID_RANS || i < 0 || i >= column.n) return 0.0;
  switch (j) {
    case 0:
      return column.bottom + (i + 0.5) * column.h;
    case 1:
      return column.u_cell[i];
    case 2:
      return column.phi_cell[i];
    case 3:
      return column.drag_cell[i];
    default:
      return 0.5 * (column.nut_face[i] + column.nut_face[i + 1]);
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
      return (settings.fluid == FLUID_RANS) ? column.bed : 0.0;
  }
}

/* ---------------------------------------------------------------------- */

double FixMbsFlow::memory_usage()
{
  return nmax * (6.0 * sizeof(double) + 2.0 * sizeof(int64_t)) +
      slice_max * (3.0 * sizeof(int) + sizeof(int64_t) + sizeof(double)) +
      slice_area.capacity() * sizeof(double) + 2.0 * strip_solid.size() * sizeof(double) +
      22.0 * column.n * sizeof(double);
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
  std::vector<double> list = {static_cast<double>(seed), static_cast<double>(settings.interval),
                              static_cast<double>(settings.fluid)};
  if (settings.fluid == FLUID_RANS) {
    const double header[RESTART_HEADER - 3] = {
        static_cast<double>(column.n), column.h, column.bottom, column.bed, coupled_step,
        column.parameters().phi_max};
    list.insert(list.end(), header, header + RESTART_HEADER - 3);
    list.insert(list.end(), column.u_cell.begin(), column.u_cell.end());
    list.insert(list.end(), column.phi_cell.begin(), column.phi_cell.end());
    list.insert(list.end(), column.drag_cell.begin(), column.drag_cell.end());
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
  if (!settings.was_given("seed"))
    seed = saved_seed;
  else if (seed != saved_seed && comm->me == 0)
    error->warning(FLERR,
                   ("fix mbs_flow: seed " + std::to_string(seed) +
                    " differs from the restart file's " + std::to_string(saved_seed) +
                    "; the turbulence sequence does not continue")
                       .c_str());
  if (saved_interval != settings.interval && comm->me == 0)
    error->warning(FLERR,
                   ("fix mbs_flow: interval " + std::to_string(settings.interval) +
                    " differs from the restart file's " + std::to_string(saved_interval))
                       .c_str());

  if (settings.fluid != FLUID_RANS) return;
  if (static_cast<int>(list[2]) != FLUID_RANS) {
    if (comm->me == 0)
      error->warning(FLERR,
                     "fix mbs_flow fluid rans: the restart file has no fluid state; the "
                     "clear-water profile is converged afresh over the current bed");
    return;
  }
  double header[RESTART_HEADER];
  memcpy(header, buf, sizeof(header));
  const int n = static_cast<int>(header[3]);
  const double h = header[4], bottom = header[5], bed = header[6];
  const double depth = settings.depth;
  coupled_step = header[7];
  const double saved_surface = bottom + n * h;
  if (fabs(saved_surface - (bed + depth)) > 1.0e-9 * (fabs(saved_surface) + depth))
    fail("fix mbs_flow depth " + num(depth) + " differs from the restart file's " +
         num(saved_surface - bed) + ": its fluid grid ends at the free surface");
  ColumnParameters parameters = column.parameters();
  parameters.phi_max = settings.phi_max = header[8];
  column.set_parameters(parameters);
  std::vector<double> state(3 * static_cast<size_t>(n));
  memcpy(state.data(), buf + sizeof(header), state.size() * sizeof(double));
  // the saved geometry, buffers for its size
  column.make(n, h, bottom, bed, depth, domain->prd[0], (vertical == 2) ? domain->prd[1] : 1.0);
  cell_sum.assign(3 * static_cast<size_t>(n), 0.0);
  column.u_cell.assign(state.begin(), state.begin() + n);
  column.phi_cell.assign(state.begin() + n, state.begin() + 2 * n);
  column.drag_cell.assign(state.begin() + 2 * n, state.end());
  size_array_rows = n;
  column.update_closure();
  fluid_ready = 1;
}

void FixMbsFlow::fail(const std::string &message)
{
  error->all(FLERR, message.c_str());
  std::abort();    // not reached; Error::all is not declared noreturn in older LAMMPS and LIGGGHTS
}
