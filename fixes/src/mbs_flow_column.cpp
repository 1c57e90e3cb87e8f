/* ----------------------------------------------------------------------
   fix mbs_flow, fluid rans: the 1-D fluid column (mbs_flow_column.h)
------------------------------------------------------------------------- */

#include "mbs_flow_column.h"

#include <algorithm>
#include <cmath>

using namespace MbsFlow;

Column::Column() :
    n(0), h(0.0), inv_h(0.0), bottom(0.0), bed(0.0), surface(0.0), cell_size(0.0), par(),
    finite_u(true), packed_top(-1)
{
}

void Column::set_parameters(const ColumnParameters &parameters)
{ par = parameters; }

int Column::lay(double bottom_level, double bed_level, double depth, double cell_height,
                double length, double width, double max_cells)
{
  const double top = bed_level + depth;
  const double cells = ceil((top - bottom_level) / cell_height);
  if (!(cells <= max_cells)) return 0;
  const int count = static_cast<int>(cells);
  make(count, (top - bottom_level) / count, bottom_level, bed_level, depth, length, width);
  return count;
}

/* per-cell and per-face storage for `cells` cells; U starts at rest */

void Column::make(int cells, double height, double bottom_level, double bed_level, double depth,
                  double length, double width)
{
  n = cells;
  h = height;
  bottom = bottom_level;
  bed = bed_level;
  surface = bed_level + depth;
  inv_h = 1.0 / h;
  cell_size = h * length * width;
  const size_t count = static_cast<size_t>(n);
  u_cell.assign(count, 0.0);
  phi_cell.assign(count, 0.0);
  drag_cell.assign(count, 0.0);
  jac_cell.assign(count, 0.0);
  hinder_cell.assign(count, 1.0);
  nut_face.assign(count + 1, 0.0);
  ushear_face.assign(count + 1, 0.0);
  lm_face.assign(count + 1, 0.0);
  tau_face.assign(count + 1, 0.0);
  moment_cell.assign(3 * (count + 1), 0.0);
  sources.assign(3 * count, 0.0);
  tri_c.assign(count, 0.0);
  tri_d.assign(count, 0.0);
  finite_u = true;
  packed_top = -1;
}

void Column::clear_sources()
{ std::fill(sources.begin(), sources.end(), 0.0); }

void Column::set_sources(const double *sums)
{
  const double inv_size = 1.0 / cell_size;
  for (int k = 0; k < n; k++) {
    phi_cell[k] = sums[k] * inv_size;
    drag_cell[k] = sums[n + k] * inv_size;
    jac_cell[k] = sums[2 * n + k] * inv_size;
  }
}

/* ----------------------------------------------------------------------
   mixing length and hindrance from phi; eddy viscosity, local shear velocity
   and shear stress per face from U. phi counts as phi_max below the highest
   cell that reaches phi_max: turbulence is fully damped in the packed bed.
   A coupled step changes phi first (the mixing length, the hindrance), then
   U (its prefix moments).
------------------------------------------------------------------------- */

void Column::update_closure(int changed)
{
  const double rho = par.rho, nu = par.nu, kappa = par.kappa, phi_max = par.phi_max;
  const double hindrance = par.hindrance;
  if (changed & CHANGED_PHI) {
    packed_top = -1;
    for (int k = 0; k < n; k++)
      if (phi_cell[k] >= phi_max) packed_top = k;
    lm_face[0] = 0.0;
    for (int k = 0; k < n; k++) {
      const double phi = (k <= packed_top) ? phi_max : phi_cell[k];
      lm_face[k + 1] =
          lm_face[k] + (par.mixing_length ? kappa * (phi_max - phi) / phi_max * h : 0.0);
      const double eps = 1.0 - phi_cell[k];
      hinder_cell[k] = (hindrance > 0.0 && eps > 0.0) ? pow(eps, -hindrance) : 1.0;
    }
  }
  // prefix moments of U for volume_velocity: int_0^k U s^p ds, s in cell heights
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
  nut_face[0] = nut_face[n] = 0.0;
  if (changed & VISCOSITY_ONLY) {
    for (int f = 1; f < n; f++) {
      const double gradient = (u_cell[f] - u_cell[f - 1]) / h;
      const double lm = lm_face[f];
      nut_face[f] = lm * lm * fabs(gradient);
    }
    return;
  }
  ushear_face[0] = ushear_face[n] = tau_face[n] = 0.0;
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

double Column::advance(double dt_fluid, double G)
{
  const double rho = par.rho, nu = par.nu;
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
  double change = 0.0, total = 0.0;
  for (int k = n - 1; k >= 0; k--) {
    const double u_new = d[k] - ((k < n - 1) ? c[k] * u_cell[k + 1] : 0.0);
    const double du = u_new - u_cell[k];
    drag_cell[k] += jac_cell[k] * du;    // F_p at the new profile, as the solve balanced it
    change = (fabs(du) > change) ? fabs(du) : change;    // fmax, without the libm call
    total += u_new;
    u_cell[k] = u_new;
  }
  finite_u = std::isfinite(total);
  update_closure(CHANGED_U);
  return change;
}

bool Column::finite() const
{ return finite_u; }

double Column::steady_residual(double G) const
{
  double residual = 0.0, forcing = 0.0;
  for (int k = 0; k < n; k++) {
    const double source = par.rho * (1.0 - phi_cell[k]) * G * h;
    residual += fabs(tau_face[k + 1] - tau_face[k] + source - drag_cell[k] * h);
    forcing += source;
  }
  return (forcing > 0.0) ? residual / forcing : 0.0;
}

/* ----------------------------------------------------------------------
   the clear-water profile over the bed as it is (the caller holds the grains
   and gives their mean drag): pseudo-time steps of growing length, up to
   dt_max, longer after a step that lowered the residual and shorter after
   one that did not
------------------------------------------------------------------------- */

double Column::spin_up(double G, double dt_max, double tolerance, int max_steps, Sources &grains,
                       int &steps)
{
  std::fill(u_cell.begin(), u_cell.end(), 0.0);
  grains.profile(*this);
  update_closure();
  steps = 0;
  if (G <= 0.0) return 0.0;
  double dt_pseudo = 1.0e-3 * dt_max;
  double residual = steady_residual(G), last = residual;
  for (; steps < max_steps && residual > tolerance; steps++) {
    advance(dt_pseudo, G);
    if (!finite_u) return residual;
    grains.profile(*this);    // drag at the new profile
    update_closure();
    residual = steady_residual(G);
    dt_pseudo = (residual < last) ? fmin(2.0 * dt_pseudo, dt_max) : 0.5 * dt_pseudo;
    last = residual;
  }
  return residual;
}

bool Column::measure_phi_max(double band)
{
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k < n; k++) {
    const double z = bottom + (k + 0.5) * h;
    if (z < bottom + band || z > bed - band) continue;
    sum += phi_cell[k];
    count++;
  }
  if (count == 0 || !(sum > 0.0)) return false;
  par.phi_max = fmin(sum / count, 0.99);
  return true;
}

/* ----------------------------------------------------------------------
   fluid shear stress at the initial bed level (faces interpolated), and the
   total: plus the drag on the grains above that level
------------------------------------------------------------------------- */

void Column::bed_stresses(double &fluid, double &total) const
{
  const double t = (bed - bottom) / h;
  const int f = (t < 0.0) ? 0 : ((t >= n) ? n - 1 : static_cast<int>(t));
  const double part = fmin(fmax(t - f, 0.0), 1.0);
  fluid = tau_face[f] + part * (tau_face[f + 1] - tau_face[f]);
  double drag_above = drag_cell[f] * (1.0 - part) * h;
  for (int k = f + 1; k < n; k++) drag_above += drag_cell[k] * h;
  total = fluid + drag_above;
}
