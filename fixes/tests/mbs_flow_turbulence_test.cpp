/* ----------------------------------------------------------------------
   Known answers for the turbulence draw (mbs_flow_turbulence.h): the
   normals of (seed, id, window) are the generator's (fixed values: a change
   of the generator moves every result), standard normal over many keys
   (mean 0, variance 1, kurtosis 3, the pair uncorrelated), held within a
   window and drawn anew in the next, the same at any local index, and
   scaled by the rms pair it is given; a draw held 0.02 s by default.
------------------------------------------------------------------------- */

#include "checks.h"
#include "mbs_flow_turbulence.h"

#include <cmath>
#include <string>

using namespace MbsFlow;
using Checks::check;
using Checks::near;

namespace {

void test_fixed_values()
{
  // (seed 12345, id 1, window 0) and (seed 99, id 7, window 3), as the generator drew them
  // before the fix was split into units
  double n1 = 0.0, n2 = 0.0;
  gaussian_pair(12345, 1, 0, n1, n2);
  near(n1, 1.3854957703185691, 0.0, "normal 1 of (12345, 1, 0)");
  near(n2, -0.52993523862522574, 0.0, "normal 2 of (12345, 1, 0)");
  gaussian_pair(99, 7, 3, n1, n2);
  near(n1, -0.36569869696483248, 0.0, "normal 1 of (99, 7, 3)");
  near(n2, 0.34475444811827333, 0.0, "normal 2 of (99, 7, 3)");
}

void test_moments()
{
  const int count = 400000;
  double m1 = 0.0, m2 = 0.0, m4 = 0.0, cross = 0.0;
  for (int k = 0; k < count; k++) {
    double a = 0.0, b = 0.0;
    gaussian_pair(7, static_cast<uint64_t>(k / 20) + 1, static_cast<uint64_t>(k % 20), a, b);
    m1 += a + b;
    m2 += a * a + b * b;
    m4 += a * a * a * a + b * b * b * b;
    cross += a * b;
  }
  const double n = 2.0 * count;
  near(m1 / n, 0.0, 5.0 / std::sqrt(n), "mean 0 (5 standard errors)");
  near(m2 / n, 1.0, 5.0 * std::sqrt(2.0 / n), "variance 1");
  near(m4 / n, 3.0, 5.0 * std::sqrt(96.0 / n), "kurtosis 3");
  near(cross / count, 0.0, 5.0 / std::sqrt(static_cast<double>(count)), "the pair uncorrelated");
}

void test_held_within_a_window()
{
  Turbulence turbulence;
  turbulence.seed = 5;
  turbulence.grow(3);
  double u1 = 0.0, v1 = 0.0, u2 = 0.0, v2 = 0.0;
  turbulence.fluctuation(0, 42, 10, 1.0, 1.0, u1, v1);
  turbulence.fluctuation(0, 42, 10, 1.0, 1.0, u2, v2);
  check(u1 == u2 && v1 == v2, "held within its window");
  double n1 = 0.0, n2 = 0.0;
  gaussian_pair(5, 42, 10, n1, n2);
  check(u1 == n1 && v1 == n2, "the draw is the generator's for (seed, id, window)");
  // another atom at this index (a sort, a migration), and the same atom at another index
  turbulence.fluctuation(0, 43, 10, 1.0, 1.0, u2, v2);
  gaussian_pair(5, 43, 10, n1, n2);
  check(u2 == n1 && v2 == n2, "another atom at the index: its own draw");
  turbulence.fluctuation(2, 42, 10, 1.0, 1.0, u2, v2);
  check(u1 == u2 && v1 == v2, "the same atom at another index: the same draw");
  turbulence.fluctuation(2, 42, 11, 1.0, 1.0, u2, v2);
  check(u1 != u2 && v1 != v2, "the next window: a new draw");
  // the rms pair scales the normals
  turbulence.fluctuation(1, 42, 10, 2.30 * 0.05, 1.27 * 0.05, u2, v2);
  near(u2, 2.30 * 0.05 * u1, 0.0, "u' = rms_u xi_u");
  near(v2, 1.27 * 0.05 * v1, 0.0, "v' = rms_v xi_v");
}

void test_draw_interval()
{
  // a given interval is kept; 0 holds a draw 0.02 s (50 Hz) at the time step, at least 1 step
  check(draw_interval(7, 4.0e-6) == 7, "a given interval");
  check(draw_interval(0, 4.0e-6) == 5000, "0.02 s at dt 4e-6 s: 5000 steps");
  check(draw_interval(0, 2.0e-5) == 1000, "0.02 s at dt 2e-5 s: 1000 steps");
  check(draw_interval(0, 0.1) == 1, "a step longer than 0.02 s: every step");
  check(draw_interval(0, 1.0e-15) == 2147483647, "a tiny step: the largest interval");
}

}    // namespace

int main()
{
  test_fixed_values();
  test_moments();
  test_held_within_a_window();
  test_draw_interval();
  return Checks::report();
}
