/* ----------------------------------------------------------------------
   fix mbs_flow, fluid rans: the solved mean flow (mbs_flow_solved.h)
------------------------------------------------------------------------- */

#include "mbs_flow_solved.h"

#include "mbs_flow_keywords.h"    // DRAG_*

#include <cmath>

using namespace MbsFlow;

namespace {

constexpr double MAX_CELLS = 1.0e6;
constexpr int SPINUP_MAX_ITERATIONS = 2000;
constexpr double SPINUP_STEP = 0.5;    // longest pseudo-time step / (depth / (kappa u*))
constexpr int SAVED_HEADER = 6;        // n, h, bottom, bed, coupled_step, phi_max

// fraction of a grain's solid below height u: a sphere's volume in 3-D, a disc's area in 2-D
// (the exact overlaps with slabs and strips)
inline double solid_below(double u, bool three_d)
{ return three_d ? sphere_below(u) : disc_below(u); }

// the grains' drag in the spin-up: profiled at each pseudo-time step, without fluctuations
class SpinUpDrag : public Column::Sources {
 public:
  SpinUpDrag(SolvedFlow *flow, const FluidStep &step) : flow(flow), step(step) {}
  void profile(Column &) override { flow->profile(step, false); }

 private:
  SolvedFlow *flow;
  const FluidStep &step;
};

}    // namespace

SolvedFlow::SolvedFlow() :
    ready(false), coupled_step(-1.0), stress_fluid(0.0), stress_total(0.0), rule(DRAG_FRONTAL),
    profile_pass(&SolvedFlow::profile_as<DRAG_FRONTAL>),
    forces_pass(&SolvedFlow::forces_as<DRAG_FRONTAL>)
{
}

void SolvedFlow::set_rule(int drag_rule)
{
  rule = drag_rule;
  if (rule == DRAG_CENTRE) {
    profile_pass = &SolvedFlow::profile_as<DRAG_CENTRE>;
    forces_pass = &SolvedFlow::forces_as<DRAG_CENTRE>;
  } else if (rule == DRAG_VOLUME) {
    profile_pass = &SolvedFlow::profile_as<DRAG_VOLUME>;
    forces_pass = &SolvedFlow::forces_as<DRAG_VOLUME>;
  } else {
    profile_pass = &SolvedFlow::profile_as<DRAG_FRONTAL>;
    forces_pass = &SolvedFlow::forces_as<DRAG_FRONTAL>;
  }
}

/* ----------------------------------------------------------------------
   the grid over the bed as it is when the fix is defined: from the lowest
   point of the group's grains (or `bottom`) to the free surface at the
   initial bed level (the bed rule on the bed at rest) plus depth
------------------------------------------------------------------------- */

void SolvedFlow::lay(const Grains &grains, Ranks &ranks, double bed, double depth, double grid,
                     bool bottom_given, double bottom, double length, double width)
{
  double local[2] = {1.0e300, 1.0e300}, lowest[2] = {0.0, 0.0};    // lowest point, diameter
  for (int i = 0; i < grains.n; i++) {
    if (!grains.in(i)) continue;
    local[0] = fmin(local[0], grains.x[i][grains.vertical] - grains.radius[i]);
    local[1] = fmin(local[1], 2.0 * grains.radius[i]);
  }
  ranks.min(local, lowest, 2);
  const double low = lowest[0], dmin = lowest[1];

  const double surface = bed + depth;
  const double grid_bottom = bottom_given ? bottom : low;
  if (!(surface > grid_bottom))
    throw Refusal("fix mbs_flow bottom: the grid bottom " + num(grid_bottom) +
                  " m is not below the free surface " + num(surface) + " m");
  if (column.lay(grid_bottom, bed, depth, grid * dmin, length, width, MAX_CELLS) == 0)
    throw Refusal("fix mbs_flow grid: " + num(ceil((surface - grid_bottom) / (grid * dmin))) +
                  " cells of " + num(grid) + " smallest diameters over the depth; raise grid");
  cell_sum.assign(3 * static_cast<size_t>(column.n), 0.0);
  ready = false;
}

void SolvedFlow::save(std::vector<double> &list) const
{
  const double header[SAVED_HEADER] = {
      static_cast<double>(column.n), column.h, column.bottom, column.bed, coupled_step,
      column.parameters().phi_max};
  list.insert(list.end(), header, header + SAVED_HEADER);
  list.insert(list.end(), column.u_cell.begin(), column.u_cell.end());
  list.insert(list.end(), column.phi_cell.begin(), column.phi_cell.end());
  list.insert(list.end(), column.drag_cell.begin(), column.drag_cell.end());
}

void SolvedFlow::restore(const double *saved, double depth, double length, double width)
{
  const int n = static_cast<int>(saved[0]);
  const double h = saved[1], bottom = saved[2], bed = saved[3];
  coupled_step = saved[4];
  const double saved_surface = bottom + n * h;
  if (fabs(saved_surface - (bed + depth)) > 1.0e-9 * (fabs(saved_surface) + depth))
    throw Refusal("fix mbs_flow depth " + num(depth) + " differs from the restart file's " +
                  num(saved_surface - bed) + ": its fluid grid ends at the free surface");
  ColumnParameters parameters = column.parameters();
  parameters.phi_max = saved[5];
  column.set_parameters(parameters);
  const double *state = saved + SAVED_HEADER;
  // the saved geometry, buffers for its size
  column.make(n, h, bottom, bed, depth, length, width);
  cell_sum.assign(3 * static_cast<size_t>(n), 0.0);
  column.u_cell.assign(state, state + n);
  column.phi_cell.assign(state + n, state + 2 * n);
  column.drag_cell.assign(state + 2 * n, state + 3 * n);
  column.update_closure();
  ready = true;
}

// the slices' per-atom records keep their contents when they grow (the next fluid step reads
// them); a new record belongs to no atom
void SolvedFlow::grow(int nmax)
{
  if (nmax <= static_cast<int>(slices.size())) return;
  Slices none = {0, 0, 0, -1, 0.0, 0.0, 0.0};
  slices.resize(nmax, none);
}

void SolvedFlow::forget()
{
  for (Slices &record : slices) record.id = -1;
}

double SolvedFlow::memory_usage() const
{
  return slices.capacity() * sizeof(Slices) +
      8.0 * (slice_area.capacity() + slice_flow.capacity()) + 8.0 * cell_sum.capacity() +
      22.0 * column.n * sizeof(double);
}

/* grain i's frontal slices from its position now, and their compact form for the per-step force
   on the column as it is (drag frontal, mbs_flow_drag.h); none if the grain lies below the
   packed bed's top: it takes the volume rule */

void SolvedFlow::lay_slices(const Grains &grains, int i)
{
  Slices &record = slices[i];
  const int start = static_cast<int>(slice_area.size());
  const double y = grains.x[i][grains.vertical], r = grains.radius[i];
  record.start = start;
  record.id = grains.id[i];
  if (y + r <= column.packed_level()) {
    record.count = 0;
    return;
  }
  lay_frontal_slices(column, y, r, slice_area, record.first, record.count, record.dry);
  slice_flow.resize(2 * slice_area.size());
  compact_slices(column, slice_area.data() + start, record.first, record.count,
                 slice_flow.data() + 2 * start, record.wet, record.moving);
}

/* the compact slices of every grain after a fluid step: U and the hindrance moved */

void SolvedFlow::refresh_slices(const Grains &grains)
{
  const int nlocal = grains.n;
  for (int i = 0; i < nlocal; i++) {
    Slices &record = slices[i];
    if (!grains.in(i) || record.id != grains.id[i]) continue;
    const int start = record.start;
    compact_slices(column, slice_area.data() + start, record.first, record.count,
                   slice_flow.data() + 2 * start, record.wet, record.moving);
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

template <int RULE> void SolvedFlow::profile_as(const FluidStep &step, bool fluctuate)
{
  const Grains &grains = *step.grains;
  Turbulence &turbulence = *step.turbulence;
  double **x = grains.x;
  double **v = grains.v;
  const double *radius = grains.radius;
  const int nlocal = grains.n;
  const int vert = grains.vertical;
  const bool three_d = (vert == 2);
  const int n = column.n;
  const double drag_coeff = step.forcing->drag_area;
  const double half_rho_cd = step.forcing->drag_unit;
  const int64_t window = step.window;
  fluctuate = fluctuate && step.fluctuate;
  const double *u_cell = column.u_cell.data();
  const double *hinder = column.hinder_cell.data();
  if (RULE == DRAG_FRONTAL) {
    grow(nlocal);
    slice_area.clear();
    slice_flow.clear();
  }

  column.clear_sources();
  double *solid = column.sources.data(), *drag = solid + n, *jac = drag + n;
  for (int i = 0; i < nlocal; i++) {
    if (!grains.in(i)) continue;
    const double r = radius[i];
    const double d = 2.0 * r;
    const double y = x[i][vert];
    if (RULE == DRAG_FRONTAL) lay_slices(grains, i);
    if (y + r <= column.bottom || y - r >= column.surface) continue;

    double u_prime = 0.0, v_fluid = 0.0;
    if (fluctuate) {
      const double u_shear = column.shear_velocity_at(y);
      turbulence.fluctuation(i, grains.id[i], window, NEZU_U * u_shear, NEZU_V * u_shear, u_prime,
                             v_fluid);
    }
    const double grain_solid = three_d ? A3 * d * d * d
                                       : PI_CONST * r * r;    // sphere, or disc area
    const double per_volume = grain_solid / (A3 * d * d * d);
    const double inv_r = 1.0 / r;
    const int k_first = column.cell_of(y - r), k_last = column.cell_of(y + r);
    const double u_first = (column.bottom + k_first * column.h - y) * inv_r;
    double below = solid_below(u_first, three_d);

    if (RULE == DRAG_FRONTAL && slices[i].count > 0) {
      const Slices &record = slices[i];
      const double *area = slice_area.data() + record.start;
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
      slice_drag<true>(slice_flow.data() + 2 * record.start, record.first, record.count, record.dry,
                       record.wet, record.moving, u_prime, v_fluid, v[i][0], v[i][vert],
                       three_d ? v[i][1] : 0.0, half_rho_cd * per_volume, drag, jac);
      continue;
    }

    // drag frontal: a grain below the packed bed's top takes the volume rule (the pore flow)
    const bool by_volume = (RULE != DRAG_CENTRE);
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
    if (RULE == DRAG_CENTRE) {
      drag[k_centre] += per_volume * c * wu;
      jac[k_centre] += per_volume * dc;
    }
  }
  cell_sum.resize(3 * static_cast<size_t>(n));
  step.ranks->sum(column.sources.data(), cell_sum.data(), 3 * n);
  column.set_sources(cell_sum.data());
}

/* ----------------------------------------------------------------------
   the clear-water profile over the bed as it is (grains not moved, mean
   drag, no fluctuations): pseudo-time steps of growing length until the
   steady residual is below SPINUP_TOLERANCE
------------------------------------------------------------------------- */

double SolvedFlow::spin_up(const FluidStep &step, double ustar, double depth, int &steps)
{
  const double G = ustar * ustar / depth;
  // pseudo-time steps up to a fraction of the outer flow's relaxation time depth / (kappa u*):
  // longer ones overshoot (the drag's derivative vanishes where the water is still)
  const double dt_max = SPINUP_STEP * depth / (column.parameters().kappa * ustar);
  SpinUpDrag grains(this, step);
  steps = 0;
  return column.spin_up(G, dt_max, SPINUP_TOLERANCE, SPINUP_MAX_ITERATIONS, grains, steps);
}

/* ----------------------------------------------------------------------
   a fluid step: the grains' drag at the current profile, then one implicit
   step of the column (the prefix moments of U are those of the last fluid
   step), the bed stresses, and the slices' U and hindrance
------------------------------------------------------------------------- */

bool SolvedFlow::advance(const FluidStep &step, double dt, double G)
{
  profile(step, true);
  column.update_closure(Column::CHANGED_PHI | Column::VISCOSITY_ONLY);
  column.advance(dt, G);
  if (!column.finite()) return false;
  column.bed_stresses(stress_fluid, stress_total);
  if (rule == DRAG_FRONTAL) refresh_slices(*step.grains);
  return true;
}

/* ----------------------------------------------------------------------
   the fluid's force on every grain. drag frontal: every grain's drag from
   its slices (laid at the last fluid step, or now for a grain that has
   none: a run's first step, or an atom that changed its local index), each
   slice on its cell's U and hindrance, the part below the grid bottom on
   still water; a grain below the packed bed's top by the volume rule.
   volume, centre: two passes, the fluid velocity at each grain, then the
   forces: shorter loop bodies, whose grains the processor overlaps better
   than one long chain per grain.
------------------------------------------------------------------------- */

template <int RULE> void SolvedFlow::forces_as(const FluidStep &step)
{
  const Grains &grains = *step.grains;
  Turbulence &turbulence = *step.turbulence;
  const Forcing &forcing = *step.forcing;
  double **x = grains.x;
  double **v = grains.v;
  double **out = forcing.out;
  const double *radius = grains.radius;
  const int nlocal = grains.n;
  const int vert = grains.vertical;
  const bool three_d = (vert == 2);
  const bool hinder = column.parameters().hindrance > 0.0;
  const bool fluctuate = step.fluctuate;
  const int64_t window = step.window;

  if (RULE == DRAG_FRONTAL) {
    grow(nlocal);
    for (int i = 0; i < nlocal; i++) {
      if (!grains.in(i)) continue;
      if (slices[i].id != grains.id[i]) lay_slices(grains, i);
      const double y = x[i][vert];
      double u_prime = 0.0, v_prime = 0.0;
      if (fluctuate) {
        const double u_shear = column.shear_velocity_at(y);
        turbulence.fluctuation(i, grains.id[i], window, NEZU_U * u_shear, NEZU_V * u_shear, u_prime,
                               v_prime);
      }
      const Slices &record = slices[i];
      if (record.count == 0) {    // below the packed bed's top: the volume rule
        const double factor = hinder ? column.hinder_cell[column.cell_of(y)] : 1.0;
        forcing.quadratic(grains, i, column.volume_velocity(y, radius[i]) + u_prime, v_prime,
                          factor);
        continue;
      }
      forcing.integral(grains, i,
                       slice_drag<false>(slice_flow.data() + 2 * record.start, record.first,
                                         record.count, record.dry, record.wet, record.moving,
                                         u_prime, v_prime, v[i][0], v[i][vert],
                                         three_d ? v[i][1] : 0.0, 0.0, nullptr, nullptr));
    }
    return;
  }

  for (int i = 0; i < nlocal; i++) {
    if (!grains.in(i)) continue;
    const double r = radius[i];
    const double y = x[i][vert];
    double u_fluid = (RULE == DRAG_VOLUME) ? column.volume_velocity(y, r) : column.velocity_at(y);
    double v_fluid = 0.0;
    if (fluctuate) {
      const double u_shear = column.shear_velocity_at(y);
      double u_prime = 0.0;
      turbulence.fluctuation(i, grains.id[i], window, NEZU_U * u_shear, NEZU_V * u_shear, u_prime,
                             v_fluid);
      u_fluid += u_prime;
    }
    out[i][0] = u_fluid;
    out[i][1] = v_fluid;
  }
  for (int i = 0; i < nlocal; i++) {
    if (!grains.in(i)) continue;
    const double factor = hinder ? column.hinder_cell[column.cell_of(x[i][vert])] : 1.0;
    forcing.quadratic(grains, i, out[i][0], out[i][1], factor);
  }
}
