/* ----------------------------------------------------------------------
   fix mbs_flow: fluid forcing of the movable-bed simulator
   Gotoh, Harada & Sakai (2000); model restated in docs/model.md.

   Per step, for the grains of the group:
     1. bed level (mbs_flow_bed.h): y_top, the surface band below it, its
        mean centre height y_b and roughness k_s;
     2. mean flow: the rough-wall log law over y_b (fluid loglaw,
        mbs_flow_loglaw.h), or the 1-D fluid solved from the grains' solid
        fraction and drag, two-way coupled (fluid rans, mbs_flow_solved.h and
        mbs_flow_column.h);
     3. turbulence: Gaussian u', v' of Nezu's rms, held for `interval` steps
        (mbs_flow_turbulence.h);
     4. force: quadratic drag 0.5 rho C_D |w| w on the relative velocity w by
        the rule `drag` (mbs_flow_drag.h), plus the submerged weight
        rho (s-1) A3 d^3 g.
   The inertial mass (added mass included) is the atom's rmass, set by the
   deck through the particle density rho (s + C_M).

   This file is the LAMMPS adapter: the keywords parsed into the settings,
   the per-atom output, the MPI reductions, the restart file, the global
   outputs, and each step's calls into the units, which know nothing of
   LAMMPS.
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
using namespace MbsFlow;

namespace {

constexpr double MASS_TOLERANCE = 1.0e-6;    // relative, for the added-mass check

// fluid rans (fixes/README.md, "fluid rans")
constexpr double PHI_MAX_2D = 0.82;    // random disc packing, measured on this project's beds
constexpr double PHI_MAX_3D = 0.60;    // random loose sphere packing
constexpr int RESTART_HEADER = 9;      // doubles before the per-cell fluid state

// atom IDs as the units read them: tagint itself where it is 64-bit (LAMMPS), else a copy (the
// int tags of LIGGGHTS and of LAMMPS's smallsmall build)
inline const int64_t *as_ids(const int64_t *tag, int, std::vector<int64_t> &)
{ return tag; }

template <class Tag> const int64_t *as_ids(const Tag *tag, int n, std::vector<int64_t> &copy)
{
  copy.assign(tag, tag + n);
  return copy.data();
}

}    // namespace

/* ---------------------------------------------------------------------- */

FixMbsFlow::FixMbsFlow(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), ustar_const(0.0), ustar_ivar(-1), ustar_now(0.0), vertical(1),
    mass_checked(0), smallest_d(0.0), integrated(false), loglaw(), loglaw_forces(nullptr),
    ranks(world), flow(nullptr), nmax(0)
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

  // the units, configured once: the drag rule's loops are chosen here
  turbulence.seed = static_cast<uint64_t>(settings.seed);
  // cd_law, lift and profile_bottom are the solved flow's: the log law keeps the paper's drag
  const bool rans = (settings.fluid == FLUID_RANS);
  forcing.set(settings.rho, settings.c_d, settings.s, settings.g,
              rans ? settings.cd_law : CD_CONSTANT, settings.nu, rans ? settings.lift : 0.0);
  solved.profile_bottom = rans && settings.profile_bottom;
  bed.rule.band = settings.band;
  bed.rule.surface = settings.surface;
  bed.rule.packed_fraction = settings.packed_fraction;
  bed.rule.surface_every = settings.surface_every;
  bed.rule.roughness = settings.roughness;
  loglaw.shelter = settings.shelter;
  loglaw_forces = loglaw_forces_of(settings.drag);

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
    solved.column.set_parameters(parameters);
    solved.set_rule(settings.drag);
    lay_grid();
    array_flag = 1;
    size_array_rows = solved.column.n;
    size_array_cols = 5;
    extarray = 0;
  }
}

/* ----------------------------------------------------------------------
   the per-atom output follows atom->nmax; it is recomputed every step, so
   it needs no migration with its atoms (nor do the units' per-atom caches:
   they check atom IDs)
------------------------------------------------------------------------- */

void FixMbsFlow::grow_per_atom()
{
  const int want = atom->nmax > 0 ? atom->nmax : 1;
  if (want <= nmax) return;
  memory->destroy(flow);
  nmax = want;
  memory->create(flow, nmax, 4, "mbs_flow:flow");
  array_atom = flow;
  turbulence.grow(nmax);
}

FixMbsFlow::~FixMbsFlow()
{ memory->destroy(flow); }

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
  try {
    if (!settings.was_given("band")) settings.band = largest_diameter(grains(), ranks);
  } catch (const Refusal &refusal) {
    fail(refusal.what());
  }
  bed.rule.band = settings.band;

  if (!mass_checked) check_added_mass();
  mass_checked = 1;

  // the drag's stiffness matters only to grains a time integrator moves (a frozen test bed has
  // none): a fix that integrates any of the group's atoms
  integrated = false;
  for (int i = 0; i < modify->nfix; i++)
    if (modify->fix[i]->time_integrate && (modify->fix[i]->groupbit & groupbit)) integrated = true;
}

/* ----------------------------------------------------------------------
   warn once if rmass is not rho (s + cm) V: the fix applies the submerged
   weight from the radius and relies on rmass for the inertial mass
------------------------------------------------------------------------- */

void FixMbsFlow::check_added_mass()
{
  const double density = settings.rho * (settings.s + settings.c_m);
  double bad_local = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double r = atom->radius[i];
    const double expected = density * 4.0 / 3.0 * PI_CONST * r * r * r;
    if (fabs(atom->rmass[i] - expected) > MASS_TOLERANCE * expected) bad_local += 1.0;
  }
  double bad = 0.0;
  ranks.sum(&bad_local, &bad, 1);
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
  bed.forget();       // a run (or a resumed run) profiles the bed at its first step ...
  solved.forget();    // ... and lays the grains' slices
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

/* the steps a draw is held: turbulence_interval, or with 0 (the default, as the workflow's
   flow.turbulence_interval) 0.02 s at the current time step */

int FixMbsFlow::interval() const
{ return draw_interval(settings.turbulence_interval, update->dt); }

/* ---------------------------------------------------------------------- */

Grains FixMbsFlow::grains()
{
  Grains view;
  view.n = atom->nlocal;
  view.n_all = atom->nlocal + atom->nghost;
  view.x = atom->x;
  view.v = atom->v;
  view.f = atom->f;
  view.radius = atom->radius;
  view.mask = atom->mask;
  view.id = as_ids(atom->tag, atom->nlocal, ids);
  view.bit = groupbit;
  view.vertical = vertical;
  return view;
}

FluidStep FixMbsFlow::fluid_step(const Grains &view)
{
  forcing.out = flow;
  FluidStep step;
  step.grains = &view;
  step.ranks = &ranks;
  step.turbulence = &turbulence;
  step.forcing = &forcing;
  step.window = static_cast<int64_t>(update->ntimestep / interval());
  step.fluctuate = settings.turbulence && ustar_now > 0.0;
  return step;
}

Box FixMbsFlow::box() const
{
  Box box;
  box.floor = domain->boxlo[vertical];
  box.height = domain->prd[vertical];
  box.length = domain->prd[0];
  box.width = (vertical == 2) ? domain->prd[1] : 1.0;
  return box;
}

void FixMbsFlow::detect_bed(const Grains &view)
{
  try {
    bed.detect(view, ranks, static_cast<int64_t>(update->ntimestep), box());
  } catch (const Refusal &refusal) {
    fail(refusal.what());
  }
}

/* ---------------------------------------------------------------------- */

void FixMbsFlow::post_force(int /*vflag*/)
{
  grow_per_atom();
  ustar_now = current_ustar();
  const Grains view = grains();
  const FluidStep step = fluid_step(view);
  if (settings.fluid == FLUID_RANS) {
    post_force_rans(step);
    return;
  }
  detect_bed(view);
  loglaw.set(ustar_now, bed.level, bed.roughness, settings.kappa, settings.ar, settings.depth);
  loglaw_forces(loglaw, step);
}

/* ----------------------------------------------------------------------
   fluid rans, per step: every coupling_every steps the fluid is advanced by
   coupling_every * dt from the grains' drag at the current profile, then
   every grain gets the (new) profile by the rule `drag`. A step is coupled
   once: the setup of a later run at the same step (or of a resumed run)
   only applies the forces. The first call converges the clear-water profile
   over the bed as it is (not after a restart file that carries the fluid).
------------------------------------------------------------------------- */

void FixMbsFlow::post_force_rans(const FluidStep &step)
{
  // shear rho u*^2 at the initial bed level in clear water
  const double G = ustar_now * ustar_now / settings.depth;
  if (!solved.ready) {
    solved.profile(step, false);
    if (settings.phi_max < 0.0) {
      // phi_max measured: the mean solid fraction of the cells one band above the bottom to
      // one band below the initial bed level (the packed bed's plateau)
      if (!solved.column.measure_phi_max(settings.band))
        fail("fix mbs_flow phi_max measured: the bed is less than two bands (" +
             num(2.0 * settings.band) + " m) deep; give phi_max a value");
      settings.phi_max = solved.column.parameters().phi_max;
    }
    int steps = 0;
    const double residual = solved.spin_up(step, ustar_now, settings.depth, steps);
    check_column();
    check_drag_stiffness();
    if (G > 0.0 && comm->me == 0) {
      const std::string report = "fix mbs_flow fluid rans: clear-water profile over " +
          std::to_string(solved.column.n) + " cells, steady residual " + num(residual) + " after " +
          std::to_string(steps) + " pseudo-time steps";
      if (residual > SPINUP_TOLERANCE)
        error->warning(FLERR, (report + " (not converged)").c_str());
      else if (screen)
        fprintf(screen, "%s\n", report.c_str());
      if (logfile) fprintf(logfile, "%s\n", report.c_str());
    }
    solved.ready = true;
  }
  const bigint now = update->ntimestep;
  if (now % settings.coupling_every == 0 && static_cast<double>(now) != solved.coupled_step) {
    detect_bed(*step.grains);    // the bed outputs follow the grains at the coupled steps
    solved.advance(step, settings.coupling_every * update->dt, G);
    check_column();
    check_drag_stiffness();
    solved.coupled_step = static_cast<double>(now);
  }
  solved.forces(step);
}

/* ----------------------------------------------------------------------
   the grid over the bed as it is when the fix is defined (SolvedFlow::lay),
   at the initial bed level: the bed rule on the bed at rest
------------------------------------------------------------------------- */

void FixMbsFlow::lay_grid()
{
  if (group->count(igroup) == 0)
    fail("fix mbs_flow fluid rans: the group has no atoms; define the fix after the grains");
  const Grains view = grains();
  try {
    if (!settings.was_given("band")) settings.band = largest_diameter(view, ranks);
    bed.rule.band = settings.band;
    detect_bed(view);
    if (bed.count <= 0.0) fail("fix mbs_flow fluid rans: no surface grains to set the bed level");
    double d_local = 1.0e300;
    for (int i = 0; i < view.n; i++)
      if (view.in(i)) d_local = fmin(d_local, 2.0 * view.radius[i]);
    ranks.min(&d_local, &smallest_d, 1);
    solved.lay(view, ranks, bed.level, settings.depth, settings.grid, settings.was_given("bottom"),
               settings.bottom, domain->prd[0], (vertical == 2) ? domain->prd[1] : 1.0);
  } catch (const Refusal &refusal) {
    fail(refusal.what());
  }
}

/* a column that is not finite stops the run with its likeliest cause, before the grains
   carry it into the engine (a NaN position crashes the neighbour lists) */

void FixMbsFlow::check_column()
{
  if (solved.column.finite()) return;
  double factor = 1.0;
  for (int k = 0; k < solved.column.n; k++) factor = fmax(factor, solved.column.hinder_cell[k]);
  fail("fix mbs_flow fluid rans: the fluid velocity is not finite at step " +
       std::to_string(static_cast<long long>(update->ntimestep)) +
       "; the largest drag factor (1 - phi)^-hindrance in the column is " + num(factor) +
       " (hindrance " + num(settings.hindrance) + "), the other coefficients are nu " +
       num(settings.nu) + ", kappa " + num(settings.kappa) + ", c_d " + num(settings.c_d));
}

/* the drag as a dashpot: on a grain resting in cell k (slip U_k) its derivative in the slip is
   0.5 rho C A2 d^2 (2 |U_k| + lambda) (1 - phi_k)^-hindrance (C = c_d, or 0.44 with lambda the
   Stokes term of cd_law newton_stokes), and the explicit step is stable below 2 m / that, as a
   contact's dashpot is (workflow/stability.py). The smallest grain in the stiffest cell bounds
   it: a step above stops the run before the grains blow up (a dense cell and a large
   hindrance: 5 on the quick bed). Without hindrance the bound is far above any contact's. */

void FixMbsFlow::check_drag_stiffness()
{
  if (!integrated) return;
  const Column &column = solved.column;
  const double d = smallest_d;
  const double lambda = forcing.lambda(d);
  double stiffest = 0.0, factor = 1.0;
  for (int k = 0; k < column.n; k++) {
    const double stiffness = column.hinder_cell[k] * (2.0 * fabs(column.u_cell[k]) + lambda);
    if (stiffness > stiffest) {
      stiffest = stiffness;
      factor = column.hinder_cell[k];
    }
  }
  const double mass = settings.rho * (settings.s + settings.c_m) * A3 * d * d * d;
  const double dt_max = 2.0 * mass / (forcing.drag_area * d * d * stiffest);
  if (!(stiffest > 0.0) || update->dt <= dt_max) return;
  fail("fix mbs_flow hindrance " + num(settings.hindrance) + ": the drag of the smallest grain (" +
       num(d) + " m) at rest in the column's stiffest cell (drag factor " + num(factor) +
       ", cd_law " + (settings.cd_law == CD_NEWTON_STOKES ? "newton_stokes" : "constant") +
       ") is a dashpot whose stable time step is " + num(dt_max) + " s, below the run's " +
       num(update->dt) + " s; lower hindrance or the time step");
}

/* ----------------------------------------------------------------------
   global array (fluid rans), one row per cell: height of the centre, U, phi,
   F_p, nu_t (mean of the cell's faces)
------------------------------------------------------------------------- */

double FixMbsFlow::compute_array(int i, int j)
{
  const Column &column = solved.column;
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
      return bed.level;
    case 1:
      return bed.roughness;
    case 2:
      return bed.top;
    case 3:
      return ustar_now;
    case 4:
      return bed.count;
    case 5:
      return solved.stress_fluid;
    case 6:
      return solved.stress_total;
    default:
      return (settings.fluid == FLUID_RANS) ? solved.column.bed : 0.0;
  }
}

/* ---------------------------------------------------------------------- */

double FixMbsFlow::memory_usage()
{
  return nmax * 4.0 * sizeof(double) + turbulence.memory_usage() + bed.memory_usage() +
      solved.memory_usage() + ids.capacity() * sizeof(int64_t);
}

/* ----------------------------------------------------------------------
   restart: the draws are a function of (seed, id, step / interval), so the
   seed and the interval are all the turbulence state there is (the
   interval as it was resolved: turbulence_interval, or 0.02 s of steps);
   fluid rans adds
   its grid, the last coupled step and the per-cell U, phi and F_p:
   seed, interval, fluid, n, h, bottom, bed, coupled_step, phi_max, U[n], phi[n], F_p[n]
------------------------------------------------------------------------- */

void FixMbsFlow::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  std::vector<double> list = {static_cast<double>(turbulence.seed), static_cast<double>(interval()),
                              static_cast<double>(settings.fluid)};
  if (settings.fluid == FLUID_RANS) solved.save(list);
  int size = static_cast<int>(list.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list.data(), sizeof(double), list.size(), fp);
}

void FixMbsFlow::restart(char *buf)
{
  double list[RESTART_HEADER];
  memcpy(list, buf, 3 * sizeof(double));
  const uint64_t saved_seed = static_cast<uint64_t>(list[0]);
  const int saved_interval = static_cast<int>(list[1]);
  if (!settings.was_given("seed"))
    turbulence.seed = saved_seed;
  else if (turbulence.seed != saved_seed && comm->me == 0)
    error->warning(FLERR,
                   ("fix mbs_flow: seed " + std::to_string(turbulence.seed) +
                    " differs from the restart file's " + std::to_string(saved_seed) +
                    "; the turbulence sequence does not continue")
                       .c_str());
  if (saved_interval != interval() && comm->me == 0)
    error->warning(FLERR,
                   ("fix mbs_flow: turbulence_interval " + std::to_string(interval()) +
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
  memcpy(list, buf, sizeof(list));
  const size_t cells = static_cast<size_t>(list[3]);
  std::vector<double> saved((RESTART_HEADER - 3) + 3 * cells);
  memcpy(saved.data(), buf + 3 * sizeof(double), saved.size() * sizeof(double));
  try {
    solved.restore(saved.data(), settings.depth, domain->prd[0],
                   (vertical == 2) ? domain->prd[1] : 1.0);
  } catch (const Refusal &refusal) {
    fail(refusal.what());
  }
  settings.phi_max = solved.column.parameters().phi_max;
  size_array_rows = solved.column.n;
}

/* ---------------------------------------------------------------------- */

void FixMbsFlow::Reductions::sum(const double *local, double *global, int count)
{ MPI_Allreduce(const_cast<double *>(local), global, count, MPI_DOUBLE, MPI_SUM, comm); }

void FixMbsFlow::Reductions::max(const double *local, double *global, int count)
{ MPI_Allreduce(const_cast<double *>(local), global, count, MPI_DOUBLE, MPI_MAX, comm); }

void FixMbsFlow::Reductions::min(const double *local, double *global, int count)
{ MPI_Allreduce(const_cast<double *>(local), global, count, MPI_DOUBLE, MPI_MIN, comm); }

void FixMbsFlow::fail(const std::string &message)
{
  error->all(FLERR, message.c_str());
  std::abort();    // not reached; Error::all is not declared noreturn in older LAMMPS and LIGGGHTS
}
