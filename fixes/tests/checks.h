/* ----------------------------------------------------------------------
   The unit tests' shared parts: checks that print what failed, one rank's
   reductions, and a set of grains held as the engine holds them.
------------------------------------------------------------------------- */

#ifndef MBS_FLOW_CHECKS_H
#define MBS_FLOW_CHECKS_H

#include "mbs_flow_drag.h"
#include "mbs_flow_grains.h"
#include "mbs_flow_turbulence.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace Checks {

inline int &failures()
{
  static int count = 0;
  return count;
}

inline int &checks()
{
  static int count = 0;
  return count;
}

inline void check(bool ok, const std::string &what)
{
  checks()++;
  if (ok) return;
  failures()++;
  printf("FAILED: %s\n", what.c_str());
}

// |got - want| <= tolerance, reported with both values
inline void near(double got, double want, double tolerance, const std::string &what)
{
  char buf[160];
  snprintf(buf, sizeof(buf), " (got %.17g, want %.17g, tolerance %.3g)", got, want, tolerance);
  check(std::fabs(got - want) <= tolerance, what + buf);
}

// the summary line and the exit status of a test program
inline int report()
{
  printf("%d of %d checks passed\n", checks() - failures(), checks());
  return failures() ? 1 : 0;
}

// one rank: the reductions are copies
class OneRank : public MbsFlow::Ranks {
 public:
  void sum(const double *local, double *global, int count) override { copy(local, global, count); }
  void max(const double *local, double *global, int count) override { copy(local, global, count); }
  void min(const double *local, double *global, int count) override { copy(local, global, count); }

 private:
  static void copy(const double *local, double *global, int count)
  {
    for (int k = 0; k < count; k++) global[k] = local[k];
  }
};

// grains placed by hand, in arrays laid out as LAMMPS's (x[i][3], v[i][3], f[i][3]); all in the
// group (bit 1) unless placed with in_group false
class GrainSet {
 public:
  explicit GrainSet(int dimension) : vertical(dimension == 2 ? 1 : 2) {}

  // a grain of diameter d with its centre at (x, lateral, height): lateral is z in 2-D, y in 3-D
  int add(double x, double height, double d, double lateral = 0.0, bool in_group = true)
  {
    std::vector<double> position(3, 0.0);
    position[0] = x;
    position[vertical] = height;
    position[3 - vertical] = lateral;
    positions.push_back(position);
    velocities.push_back(std::vector<double>(3, 0.0));
    forces.push_back(std::vector<double>(3, 0.0));
    outputs.push_back(std::vector<double>(4, 0.0));
    radii.push_back(0.5 * d);
    masks.push_back(in_group ? 1 : 0);
    ids.push_back(static_cast<int64_t>(ids.size()) + 1);
    return static_cast<int>(radii.size()) - 1;
  }

  // the engine's view of the grains as they are now (valid until the next add)
  MbsFlow::Grains view()
  {
    rows(positions, x_rows);
    rows(velocities, v_rows);
    rows(forces, f_rows);
    rows(outputs, out_rows);
    MbsFlow::Grains grains;
    grains.n = static_cast<int>(radii.size());
    grains.x = x_rows.data();
    grains.v = v_rows.data();
    grains.f = f_rows.data();
    grains.radius = radii.data();
    grains.mask = masks.data();
    grains.id = ids.data();
    grains.bit = 1;
    grains.vertical = vertical;
    return grains;
  }
  double **out() { return out_rows.data(); }
  void clear_forces()
  {
    for (std::vector<double> &f : forces) f.assign(3, 0.0);
  }

  int vertical;
  std::vector<std::vector<double>> positions, velocities, forces, outputs;
  std::vector<double> radii;
  std::vector<int> masks;
  std::vector<int64_t> ids;

 private:
  std::vector<double *> x_rows, v_rows, f_rows, out_rows;
  static void rows(std::vector<std::vector<double>> &table, std::vector<double *> &pointers)
  {
    pointers.clear();
    for (std::vector<double> &row : table) pointers.push_back(row.data());
  }
};

// what a pass over `grains` needs: their view, one rank, a turbulence cache, the per-atom outputs
// into `forcing` (not copyable: the step points into it)
class Pass {
 public:
  Pass(GrainSet &grains, MbsFlow::Forcing &forcing, bool fluctuate = false, int64_t window = 0) :
      view(grains.view())
  {
    turbulence.grow(view.n);
    forcing.out = grains.out();
    step.grains = &view;
    step.ranks = &ranks;
    step.turbulence = &turbulence;
    step.forcing = &forcing;
    step.window = window;
    step.fluctuate = fluctuate;
  }
  Pass(const Pass &) = delete;
  Pass &operator=(const Pass &) = delete;

  MbsFlow::Grains view;
  OneRank ranks;
  MbsFlow::Turbulence turbulence;
  MbsFlow::FluidStep step;
};

}    // namespace Checks

#endif
