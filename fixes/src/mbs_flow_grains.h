/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow: what the LAMMPS-free units of the fix see of the engine
   (C++11): the grains of one rank in the engine's own arrays, the sums
   over the ranks, and a refusal. The adapter (fix_mbs_flow.cpp) fills
   them from LAMMPS or LIGGGHTS; a unit test fills them by hand.
------------------------------------------------------------------------- */

#ifndef MBS_FLOW_GRAINS_H
#define MBS_FLOW_GRAINS_H

#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

// the per-grain helpers run for every grain and step: inlined, also where the compiler would not
// (in a plugin, a shared library, a call that is not inlined goes through the PLT)
#if defined(__GNUC__)
#define MBS_INLINE inline __attribute__((always_inline))
#else
#define MBS_INLINE inline
#endif

namespace MbsFlow {

constexpr double PI_CONST = 3.14159265358979323846;
constexpr double A2 = PI_CONST / 4.0;    // projected area = A2 d^2
constexpr double A3 = PI_CONST / 6.0;    // volume = A3 d^3

// the grains of this rank (x streamwise; vertical = y in 2-D, z in 3-D): the engine's arrays,
// read and added to in place; only those whose mask has `bit` are the fix's
struct Grains {
  int n;                   // local atoms
  double **x, **v, **f;    // position, velocity, force
  const double *radius;    // m
  const int *mask;         // group masks
  const int64_t *id;       // atom IDs: the draws are keyed on them
  int bit;                 // the fix's group bit
  int vertical;            // index of the vertical axis: 1 in 2-D, 2 in 3-D
  bool in(int i) const { return (mask[i] & bit) != 0; }
  bool three_d() const { return vertical == 2; }
};

// sums, maxima and minima over the ranks (the adapter's MPI reductions): once per quantity and
// step, never per grain
class Ranks {
 public:
  virtual void sum(const double *local, double *global, int count) = 0;
  virtual void max(const double *local, double *global, int count) = 0;
  virtual void min(const double *local, double *global, int count) = 0;
  virtual ~Ranks() {}
};

// a unit refuses what it cannot do (a grid too fine, a bed too thin): the adapter stops the run
// with the message. A unit refuses on every rank alike (from values summed over the ranks).
class Refusal : public std::runtime_error {
 public:
  explicit Refusal(const std::string &message) : std::runtime_error(message) {}
};

// a number in a message, as %g
inline std::string num(double value)
{
  char buf[32];
  snprintf(buf, sizeof(buf), "%g", value);
  return buf;
}

}    // namespace MbsFlow

#endif
