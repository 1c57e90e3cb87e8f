/* ----------------------------------------------------------------------
   Known answers for the LAMMPS-free parts of fix mbs_flow: the fluid
   column (laminar half-Poiseuille film, clear-water momentum balance, the
   mixing-length log layer), the drag geometry (the frontal integral of a
   uniform flow is the paper's drag; slices sum to the frontal disc; the
   cells receive what the grain feels) and the keyword table.
   A plain main(): prints each failed check, exits 1 if any failed.
------------------------------------------------------------------------- */

#include "mbs_flow_column.h"
#include "mbs_flow_drag.h"
#include "mbs_flow_keywords.h"
#include "mbs_flow_loglaw.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace MbsFlow;

namespace {

int failures = 0, checks = 0;

void check(bool ok, const std::string &what)
{
  checks++;
  if (ok) return;
  failures++;
  printf("FAILED: %s\n", what.c_str());
}

// |got - want| <= tolerance, reported with both values
void near(double got, double want, double tolerance, const std::string &what)
{
  char buf[160];
  snprintf(buf, sizeof(buf), " (got %.17g, want %.17g, tolerance %.3g)", got, want, tolerance);
  check(std::fabs(got - want) <= tolerance, what + buf);
}

// clear water: the grains' sums are zero
class ClearWater : public Column::Sources {
 public:
  void profile(Column &column) override
  {
    const std::vector<double> zero(3 * column.n, 0.0);
    column.set_sources(zero.data());
  }
};

constexpr double RHO = 1000.0, NU = 1.0e-6, KAPPA = 0.4;
constexpr double TOLERANCE = 1.0e-6;    // the fix's spin-up tolerance

Column clear_column(bool mixing_length, double depth, int cells)
{
  Column column;
  ColumnParameters parameters;
  parameters.rho = RHO;
  parameters.nu = NU;
  parameters.kappa = KAPPA;
  parameters.phi_max = 0.6;
  parameters.hindrance = 0.0;
  parameters.mixing_length = mixing_length;
  column.set_parameters(parameters);
  const int n = column.lay(0.0, 0.0, depth, depth / cells, 1.0, 1.0, 1.0e6);
  check(n == cells, "the grid has the cells asked for");
  return column;
}

double spin_up(Column &column, double depth, double ustar)
{
  ClearWater water;
  int steps = 0;
  const double G = ustar * ustar / depth;
  const double residual =
      column.spin_up(G, 0.5 * depth / (KAPPA * ustar), TOLERANCE, 2000, water, steps);
  check(residual <= TOLERANCE, "the spin-up converges");
  return G;
}

void test_laminar_film()
{
  // U(z) = G/nu (H z - z^2/2), U = 0 at the bottom, dU/dz = 0 at the surface
  const double depth = 5.0e-3, ustar = 2.0e-3;
  Column column = clear_column(false, depth, 100);
  const double G = spin_up(column, depth, ustar);
  const double u_max = G * depth * depth / (2.0 * NU);
  for (int k = 0; k < column.n; k++) {
    const double z = (k + 0.5) * column.h;
    // the wall's half cell offsets the discrete profile by G h^2 / (8 nu) = (h/H)^2 / 4 of u_max
    near(column.u_cell[k], G / NU * (depth * z - 0.5 * z * z), 1.0e-4 * u_max,
         "laminar film U at cell " + std::to_string(k));
  }
  // every face carries the weight of the water above it, the wall all of it
  for (int f = 0; f <= column.n; f++)
    near(column.tau_face[f], RHO * G * (depth - f * column.h), 2.0 * TOLERANCE * RHO * G * depth,
         "laminar film stress at face " + std::to_string(f));
}

void test_clear_water_balance_and_log_layer()
{
  const double depth = 0.2, ustar = 0.05;
  Column column = clear_column(true, depth, 400);
  const double G = spin_up(column, depth, ustar);
  const double wall = RHO * ustar * ustar;
  // the clear-water momentum balance: the stress at the bed is rho G depth = rho u*^2, at every
  // face rho G times the depth above it
  near(column.tau_face[0], wall, 2.0 * TOLERANCE * wall, "total stress at the bed = rho G depth");
  for (int f = 1; f <= column.n; f++)
    near(column.tau_face[f], RHO * G * (depth - f * column.h), 2.0 * TOLERANCE * wall,
         "clear-water stress at face " + std::to_string(f));

  // the mixing length grows as kappa z over clear water; each face's gradient g solves the
  // closure (nu + l_m^2 g) g = tau / rho; the log layer's local slope z dU/dz is u*/kappa
  // (times sqrt(1 - z/depth), the stress's decline) where nu_t >> nu
  for (int f = 1; f < column.n; f++) {
    const double z = f * column.h, lm = KAPPA * z;
    near(column.lm_face[f], lm, 1.0e-12 * depth, "l_m = kappa z at face " + std::to_string(f));
    const double stress = G * (depth - z);
    const double root = (-NU + std::sqrt(NU * NU + 4.0 * lm * lm * stress)) / (2.0 * lm * lm);
    const double gradient = (column.u_cell[f] - column.u_cell[f - 1]) / column.h;
    near(gradient, root, 1.0e-5 * ustar / (KAPPA * column.h),
         "mixing-length gradient at face " + std::to_string(f));
    if (z < 0.05 * depth || z > 0.2 * depth) continue;
    const double slope = z * (column.u_cell[f] - column.u_cell[f - 1]) / column.h;
    const double law = ustar / KAPPA * std::sqrt(1.0 - z / depth);
    near(slope / law, 1.0, 0.01,
         "log-layer slope z dU/dz / (u*/kappa) at face " + std::to_string(f));
  }
  // the same over a decade: U(z2) - U(z1) = (u*/kappa) int sqrt(1 - z/depth) dz / z, which is
  // (u*/kappa) [2 s + ln((1 - s)/(1 + s))] between s = sqrt(1 - z/depth) at z1 and z2
  const int k1 = static_cast<int>(0.03 * depth / column.h), k2 = 10 * k1;
  const double s1 = std::sqrt(1.0 - (k1 + 0.5) * column.h / depth);
  const double s2 = std::sqrt(1.0 - (k2 + 0.5) * column.h / depth);
  const double law = ustar / KAPPA *
      (2.0 * (s2 - s1) + std::log((1.0 - s2) / (1.0 + s2)) - std::log((1.0 - s1) / (1.0 + s1)));
  near((column.u_cell[k2] - column.u_cell[k1]) / law, 1.0, 0.01,
       "the log layer over a decade: slope 1/kappa");
}

struct Uniform {
  double u;
  double operator()(double) const { return u; }
};

void test_whole_grain_nodes()
{
  // the constants of a grain wholly in moving water are the general case's at the limit -1
  double frontal = 0.0, volume = 0.0;
  for (int j = 0; j < NODES; j++) {
    const double u0 = -1.0, u = u0 + 0.5 * (1.0 - u0) * (1.0 + GAUSS_X[j]);
    check(WHOLE_U[j] == u, "whole-grain node height " + std::to_string(j));
    check(WHOLE_FRONTAL[j] == GAUSS_W[j] * std::sqrt(1.0 - u * u),
          "whole-grain frontal weight " + std::to_string(j));
    check(WHOLE_VOLUME[j] == GAUSS_W[j] * (1.0 - u * u),
          "whole-grain volume weight " + std::to_string(j));
    frontal += GAUSS_W[j] * std::sqrt(1.0 - u * u);
    volume += GAUSS_W[j] * (1.0 - u * u);
  }
  check(WHOLE_FRONTAL_SUM == frontal && WHOLE_VOLUME_SUM == volume, "the weights' sums");
}

void test_frontal_integral()
{
  const double r = 1.0e-3, area = PI_CONST * r * r;
  // a uniform relative velocity gives the paper's drag |w| w A2 d^2, dry or wet, to round-off
  const double vx = 0.03, vy = -0.02, vl = 0.01;
  const double heights[] = {-2.0 * r, -0.5 * r, 0.0, 0.3 * r, 0.99 * r, 3.0 * r};
  for (double t : heights) {
    // water at rest everywhere (U = 0 above z_wet = 0, no draw): w = -v on both parts
    const DragIntegral still = frontal_integral(t, r, 0.0, Uniform{0.0}, 0.0, 0.0, vx, vy, vl);
    const double speed = std::sqrt(vx * vx + vy * vy + vl * vl);
    near(still.x, -area * speed * vx, 1.0e-14 * area * speed * speed, "still water, x");
    near(still.y, -area * speed * vy, 1.0e-14 * area * speed * speed, "still water, y");
    near(still.lateral, -area * speed * vl, 1.0e-14 * area * speed * speed, "still water, lateral");
    // a grain wholly in moving water: w = (U + up - vx, vp - vy, -vl)
    const double U = 0.4, up = 0.05, vp = 0.02;
    const DragIntegral wet = frontal_integral(t, r, t - 2.0 * r, Uniform{U}, up, vp, vx, vy, vl);
    const double wx = U + up - vx, wy = vp - vy, m = std::sqrt(wx * wx + wy * wy + vl * vl);
    near(wet.x, area * m * wx, 1.0e-14 * area * m * m, "uniform flow, x");
    near(wet.y, area * m * wy, 1.0e-14 * area * m * m, "uniform flow, y");
    near(wet.u_fluid, U + up, 1.0e-14 * U, "uniform flow, mean fluid velocity");
  }
  // the frontal integral of the log law against a fine midpoint sum: within 1e-3
  const double ustar = 0.05, ks = 2.0 * r, z0 = ks * std::exp(-KAPPA * 8.5);
  const LogLaw law = {ustar, 1.0 / KAPPA, 8.5 - std::log(ks) / KAPPA, z0};
  for (double t : heights) {
    const DragIntegral quad = frontal_integral(t, r, z0, law, 0.0, 0.0, 0.0, 0.0, 0.0);
    const int m = 200000;
    double fine = 0.0;
    for (int j = 0; j < m; j++) {
      const double u = -1.0 + (j + 0.5) * 2.0 / m, z = t + r * u;
      const double U = (z > z0) ? law(z) : 0.0;
      fine += U * U * 2.0 * r * std::sqrt(1.0 - u * u) * 2.0 * r / m;
    }
    near(quad.x, fine, 1.0e-3 * fine + 1.0e-18,
         "log-law frontal integral, t/r " + std::to_string(t / r));
    // the volume average of a uniform flow is that flow, over the wet volume fraction
    double wet = 0.0;
    const double mean = volume_average(t, r, t - 2.0 * r, Uniform{0.7}, wet);
    near(mean, 0.7, 1.0e-15, "volume average of a uniform flow");
    near(wet, 1.0, 0.0, "wholly wet");
  }
}

// a grain's drag from its slices on the column as it is (lay_frontal_slices, compact_slices)
DragIntegral drag_from_slices(const Column &column, double y, double r, const double *motion,
                              double sink_scale, double *drag, double *jac)
{
  std::vector<double> areas;
  int first = 0, count = 0;
  double dry = 0.0, wet = 0.0, moving = 0.0;
  lay_frontal_slices(column, y, r, areas, first, count, dry);
  std::vector<double> flow(2 * areas.size());
  compact_slices(column, areas.data(), first, count, flow.data(), wet, moving);
  if (drag)
    return slice_drag<true>(flow.data(), first, count, dry, wet, moving, motion[0], motion[1],
                            motion[2], motion[3], motion[4], sink_scale, drag, jac);
  return slice_drag<false>(flow.data(), first, count, dry, wet, moving, motion[0], motion[1],
                           motion[2], motion[3], motion[4], 0.0, nullptr, nullptr);
}

void test_slices()
{
  // a column of 10 cells of 1 mm from 0.01 m; grains across the bottom, inside, across the top
  Column column;
  ColumnParameters parameters = {RHO, NU, KAPPA, 0.6, 0.0, true};
  column.set_parameters(parameters);
  column.make(10, 1.0e-3, 0.01, 0.015, 0.01, 1.0, 1.0);
  for (int k = 0; k < column.n; k++) {
    column.u_cell[k] = 0.1 + 0.03 * k;
    column.hinder_cell[k] = 1.0 + 0.1 * k;
  }
  const double r = 1.7e-3;
  const double centres[] = {0.0095, 0.0102, 0.0143, 0.0187, 0.0199, 0.025};
  // (up, vp, vx, vy, vl): the draw and the grain's velocity
  const double motion[5] = {0.02, -0.01, 0.05, 0.01, 0.003};
  const double vx = motion[2], vy = motion[3], vl = motion[4];
  for (double y : centres) {
    std::vector<double> areas;
    int first = 0, count = 0;
    double dry = 0.0;
    lay_frontal_slices(column, y, r, areas, first, count, dry);
    double sum = dry;
    for (double a : areas) sum += a;
    near(sum, PI_CONST * r * r, 1.0e-15 * PI_CONST * r * r, "slices sum to the frontal disc");

    // action = reaction: the cells' sinks sum to the grain's streamwise drag (less the dry
    // part's, which the wall takes), each cell's Jacobian is its sink's derivative in its own U,
    // and the per-step force (no sinks) is the same integral
    std::vector<double> drag(column.n, 0.0), jac(column.n, 0.0);
    const double scale = 7.0;
    const DragIntegral force =
        drag_from_slices(column, y, r, motion, scale, drag.data(), jac.data());
    const DragIntegral plain = drag_from_slices(column, y, r, motion, 0.0, nullptr, nullptr);
    check(force.x == plain.x && force.y == plain.y && force.lateral == plain.lateral,
          "the per-step force is the profile's, to the bit");
    const double dry_part = -dry * std::sqrt(vx * vx + vy * vy + vl * vl) * vx;
    double sinks = 0.0;
    for (double f : drag) sinks += f;
    near(sinks, scale * (force.x - dry_part), 1.0e-14 * std::fabs(scale * force.x),
         "the cells' sinks are the grain's drag");
    for (int j = 0; j < count; j++) {
      const int k = first + j;
      const double du = 1.0e-7;
      std::vector<double> bumped(column.n, 0.0), jac_unused(column.n, 0.0);
      column.u_cell[k] += du;
      drag_from_slices(column, y, r, motion, scale, bumped.data(), jac_unused.data());
      column.u_cell[k] -= du;
      near((bumped[k] - drag[k]) / du, jac[k], 1.0e-5 * std::fabs(jac[k]) + 1.0e-12,
           "the Jacobian of cell " + std::to_string(k));
    }
  }
  // a uniform column and no hindrance: the slices give the paper's drag to round-off
  for (int k = 0; k < column.n; k++) column.u_cell[k] = 0.2, column.hinder_cell[k] = 1.0;
  const double still[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  const DragIntegral force = drag_from_slices(column, 0.0151, r, still, 0.0, nullptr, nullptr);
  near(force.x, PI_CONST * r * r * 0.2 * 0.2, 1.0e-15 * PI_CONST * r * r * 0.04, "uniform column");
  near(force.u_fluid, 0.2, 1.0e-15, "uniform column, mean fluid velocity");
}

void test_keywords()
{
  const Settings defaults;
  check(defaults.rho == 1000.0 && defaults.s == 2.65 && defaults.c_d == 0.4,
        "the table's defaults: rho, s, c_d");
  check(defaults.drag == DRAG_FRONTAL && defaults.fluid == FLUID_RANS &&
            defaults.shelter == SHELTER_EXPOSED && defaults.turbulence == 1 &&
            defaults.turbulence_interval == 0 && defaults.seed == 1,
        "the table's defaults: drag, fluid, shelter, turbulence, its interval and seed");
  check(defaults.band == 0.0 && defaults.phi_max == 0.0 && defaults.bottom == NO_LEVEL,
        "derived defaults are left to the fix");
  for (int k = 0; k < N_KEYWORDS; k++) {
    Settings settings;
    const std::string error = KEYWORDS[k].derived_default
        ? ""
        : parse_value(KEYWORDS[k], KEYWORDS[k].default_value, settings);
    check(error.empty(), std::string("the default of ") + KEYWORDS[k].name + " parses: " + error);
    check(!defaults.was_given(KEYWORDS[k].name), std::string(KEYWORDS[k].name) + " not given");
  }
  check(value_text(*find_keyword("rho"), '`', true) == "> 0 (kg/m^3)", "value text of rho");
  check(value_text(*find_keyword("phi_max"), '`', true) == "between 0 and 1, or `measured`",
        "value text of phi_max");
  check(value_text(*find_keyword("grid"), '`', true) == "> 0 and <= 0.5", "value text of grid");
  check(value_text(*find_keyword("drag"), '`', true) == "`frontal`, `centre` or `volume`",
        "value text of drag");

  const char *deck[] = {"hindrance", "3.1", "drag", "volume", "phi_max", "measured"};
  Settings settings;
  check(parse_keywords(6, const_cast<char **>(deck), settings).empty(), "a good deck parses");
  check(settings.hindrance == 3.1 && settings.drag == DRAG_VOLUME && settings.phi_max == MEASURED,
        "parsed values");
  check(settings.was_given("drag") && !settings.was_given("band"), "given keywords");
  const char *overflow[] = {"hindrance", "1000"};
  check(parse_keywords(2, const_cast<char **>(overflow), settings) ==
            "fix mbs_flow hindrance must be >= 0 and <= 10, got '1000'",
        "hindrance 1000 is refused");
  const char *unknown[] = {"speed", "3"};
  check(parse_keywords(2, const_cast<char **>(unknown), settings).find(keyword_names()) !=
            std::string::npos,
        "an unknown keyword lists every keyword");
}

}    // namespace

int main()
{
  test_laminar_film();
  test_clear_water_balance_and_log_layer();
  test_whole_grain_nodes();
  test_frontal_integral();
  test_slices();
  test_keywords();
  printf("%d of %d checks passed\n", checks - failures, checks);
  return failures ? 1 : 0;
}
