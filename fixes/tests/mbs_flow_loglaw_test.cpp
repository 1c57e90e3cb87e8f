/* ----------------------------------------------------------------------
   Known answers for the log-law flow (mbs_flow_loglaw.h) and its drag
   rules: U(z) = u* (ln(z/k_s)/kappa + A_r) at a height, zero below z0 =
   k_s exp(-kappa A_r); Nezu's decay exp(-z/h); and one grain held in the
   flow: under drag centre its drag is the paper's 0.5 rho C_D A2 d^2 |w| w
   on the log law at its centre, under frontal and volume the log law over
   its frontal disc and its volume (against fine midpoint sums), with the
   submerged weight rho (s - 1) A3 d^3 g, in 2-D and 3-D.
------------------------------------------------------------------------- */

#include "checks.h"
#include "mbs_flow_keywords.h"
#include "mbs_flow_loglaw.h"

#include <cmath>
#include <string>

using namespace MbsFlow;
using Checks::check;
using Checks::near;

namespace {

constexpr double RHO = 1000.0, S = 2.65, CD = 0.4, G = 9.81;
constexpr double KAPPA = 0.4, AR = 8.5, DEPTH = 0.2;
constexpr double USTAR = 0.05, KS = 2.0e-3, BED = 0.01;

LogLawFlow flow_of(double ustar)
{
  LogLawFlow flow;
  flow.shelter = SHELTER_NONE;
  flow.set(ustar, BED, KS, KAPPA, AR, DEPTH);
  return flow;
}

void test_the_law_at_a_height()
{
  const LogLawFlow flow = flow_of(USTAR);
  near(flow.velocity(KS), USTAR * AR, 1.0e-15, "U(k_s) = u* A_r");
  near(flow.velocity(std::exp(1.0) * KS), USTAR * (1.0 / KAPPA + AR), 1.0e-14,
       "U(e k_s) = u* (1/kappa + A_r)");
  near(flow.velocity(0.05), USTAR * (std::log(0.05 / KS) / KAPPA + AR), 1.0e-14, "U at 5 cm");
  const double z0 = KS * std::exp(-KAPPA * AR);
  near(flow.law.z0, z0, 1.0e-20, "z0 = k_s exp(-kappa A_r)");
  near(flow.velocity(1.001 * z0), USTAR * std::log(1.001) / KAPPA, 1.0e-15, "U just above z0");
  check(flow.velocity(0.5 * z0) == 0.0 && flow.velocity(-1.0e-3) == 0.0, "U = 0 below z0");
  near(flow.decay(DEPTH), std::exp(-1.0), 1.0e-16, "Nezu's decay at z = h");
  check(flow.decay(-1.0e-3) == 1.0, "the decay is 1 below the bed level");
  near(flow.u_rms0, NEZU_U * USTAR, 1.0e-17, "u' rms at the bed 2.30 u*");
  near(flow.v_rms0, NEZU_V * USTAR, 1.0e-17, "v' rms at the bed 1.27 u*");
  check(std::isinf(flow_of(0.0).z_wet), "still water: no grain is wet");
}

// the log law's frontal integral int U |U| dA and its volume mean over a grain at height z
// above y_b, by midpoint sums (frontal width 2 sqrt(r^2 - s^2), volume weight pi (r^2 - s^2))
void fine_sums(const LogLawFlow &flow, double z, double r, double vx, double &frontal,
               double &volume_mean)
{
  const int m = 200000;
  frontal = volume_mean = 0.0;
  double volume = 0.0;
  for (int j = 0; j < m; j++) {
    const double s = -r + (j + 0.5) * 2.0 * r / m, ds = 2.0 * r / m;
    const double w = flow.velocity(z + s) - vx;
    frontal += std::fabs(w) * w * 2.0 * std::sqrt(r * r - s * s) * ds;
    volume_mean += flow.velocity(z + s) * (r * r - s * s) * ds;
    volume += (r * r - s * s) * ds;
  }
  volume_mean /= volume;
}

void test_one_grain_in_the_flow()
{
  const LogLawFlow flow = flow_of(USTAR);
  Forcing forcing;
  forcing.set(RHO, CD, S, G);
  const double d = 2.0e-3, r = 0.5 * d;
  const double weight = RHO * (S - 1.0) * A3 * d * d * d * G;
  for (int dimension : {2, 3}) {
    for (double z : {2.0 * r, 0.6 * r, 5.0 * r}) {
      for (int rule : {DRAG_CENTRE, DRAG_FRONTAL, DRAG_VOLUME}) {
        // under drag centre the grain moves downstream, slower than the flow (exact for any w);
        // the others are held (a w changing sign within the grain is no smooth integrand)
        const double vx = (rule == DRAG_CENTRE) ? 0.1 : 0.0;
        Checks::GrainSet grains(dimension);
        const int i = grains.add(0.01, BED + z, d);
        grains.velocities[i][0] = vx;
        Checks::Pass pass(grains, forcing);
        loglaw_forces_of(rule)(flow, pass.step);
        const double *f = grains.forces[i].data();
        const int vert = grains.vertical;
        const std::string name = std::to_string(dimension) + "-D, z/r " + std::to_string(z / r) +
            (rule == DRAG_CENTRE        ? ", centre"
                 : rule == DRAG_FRONTAL ? ", frontal"
                                        : ", volume");
        double frontal = 0.0, mean = 0.0;
        fine_sums(flow, z, r, vx, frontal, mean);
        double want = 0.0, tolerance = 0.0;
        if (rule == DRAG_CENTRE) {
          // the paper's drag on the flow at the centre: 0.5 rho C_D A2 d^2 |w| w
          const double w = flow.velocity(z) - vx;
          want = 0.5 * RHO * CD * A2 * d * d * std::fabs(w) * w;
          tolerance = 1.0e-14 * std::fabs(want);
        } else if (rule == DRAG_FRONTAL) {
          want = 0.5 * RHO * CD * frontal;
          tolerance = 1.0e-3 * std::fabs(want);
        } else {
          const double w = mean - vx;
          want = 0.5 * RHO * CD * A2 * d * d * std::fabs(w) * w;
          tolerance = 1.0e-3 * std::fabs(want);
        }
        near(f[0], want, tolerance, name + ": streamwise drag");
        near(f[vert], -weight, 1.0e-14 * weight, name + ": the submerged weight, no lift");
        near(grains.outputs[i][2], f[0], 0.0, name + ": the per-atom drag output");
      }
    }
  }
}

void test_still_water_and_shelter()
{
  // u* = 0: every grain feels only its own motion through still water
  const LogLawFlow still = flow_of(0.0);
  Forcing forcing;
  forcing.set(RHO, CD, S, G);
  const double d = 2.0e-3, vy = -0.05;
  for (int rule : {DRAG_CENTRE, DRAG_FRONTAL, DRAG_VOLUME}) {
    Checks::GrainSet grains(2);
    const int i = grains.add(0.01, BED + 0.05, d);
    grains.velocities[i][1] = vy;    // falling
    Checks::Pass pass(grains, forcing);
    loglaw_forces_of(rule)(still, pass.step);
    const double drag = 0.5 * RHO * CD * A2 * d * d * vy * vy;    // upward, on w = -v
    near(grains.forces[i][1], drag - RHO * (S - 1.0) * A3 * d * d * d * G, 1.0e-14 * drag,
         "still water: a falling grain's drag and weight, rule " + std::to_string(rule));
  }
  // drag centre with shelter below: a grain whose top is below y_b feels no flow
  LogLawFlow sheltered = flow_of(USTAR);
  sheltered.shelter = SHELTER_BELOW;
  Checks::GrainSet grains(2);
  const int i = grains.add(0.01, BED - 1.5e-3, d);
  Checks::Pass pass(grains, forcing, true);
  loglaw_forces_of(DRAG_CENTRE)(sheltered, pass.step);
  check(grains.forces[i][0] == 0.0 && grains.outputs[i][0] == 0.0,
        "shelter below: a grain below the bed level feels no flow");
}

}    // namespace

int main()
{
  test_the_law_at_a_height();
  test_one_grain_in_the_flow();
  test_still_water_and_shelter();
  return Checks::report();
}
