/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow: the Monte-Carlo turbulence, free of LAMMPS (C++11).
   A grain's fluctuation (u', v') is its rms pair times two standard
   normals, drawn once per window of `interval` steps and held. The rms are
   Nezu's 2.30 and 1.27 times a shear velocity: u* exp(-z/h) over the log
   law's bed level (fluid loglaw), the local l_m |dU/dz| of the solved
   column (fluid rans).

   Counter-based random numbers: a draw is a pure function of (seed, atom
   ID, window), so the forcing is the same on any number of ranks, needs no
   per-atom state to migrate, and continues across restarts. The mixer is
   the SplitMix64 finaliser (Steele, Lea & Flood 2014), applied to each key
   word in turn so that neighbouring keys give unrelated outputs.
------------------------------------------------------------------------- */

#ifndef MBS_FLOW_TURBULENCE_H
#define MBS_FLOW_TURBULENCE_H

#include "mbs_flow_grains.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace MbsFlow {

constexpr double NEZU_U = 2.30;    // u'_rms / u* at the bed (Nezu 1977)
constexpr double NEZU_V = 1.27;    // v'_rms / u* at the bed
// a draw is held 1 / DRAW_FREQUENCY s unless the deck names turbulence_interval: the paper's
// dominant fluctuation frequency (mbs.physics.TURBULENCE_FREQUENCY, model.md s5)
constexpr double DRAW_FREQUENCY = 50.0;    // Hz

// steps a draw is held: `interval` if given (> 0), else the steps of 1 / DRAW_FREQUENCY s at the
// time step dt, to the nearest (half to even, as mbs.physics.turbulence_interval rounds), >= 1
inline int draw_interval(int interval, double dt)
{
  if (interval > 0) return interval;
  const double steps = std::nearbyint(1.0 / (DRAW_FREQUENCY * dt));
  if (!(steps >= 1.0)) return 1;
  return (steps < 2147483647.0) ? static_cast<int>(steps) : 2147483647;
}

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

class Turbulence {
 public:
  uint64_t seed;

  Turbulence() : seed(0) {}
  // the draws' cache for atoms 0 .. nmax - 1 (the engine's per-atom arrays); a new entry holds
  // no draw. Entries need no migration with their atoms: each is keyed on its atom's ID.
  void grow(int nmax)
  {
    if (nmax <= static_cast<int>(key.size())) return;
    xi.resize(2 * static_cast<size_t>(nmax), 0.0);
    key.resize(nmax, -1);
    key_window.resize(nmax, -1);
  }
  double memory_usage() const { return xi.capacity() * 8.0 + 16.0 * key.capacity(); }

  // grain i (atom `id`) in draw window `window`: (u', v') = (rms_u, rms_v) times its two normals,
  // drawn at the grain's first call in the window and held
  MBS_INLINE void fluctuation(int i, int64_t id, int64_t window, double rms_u, double rms_v,
                              double &up, double &vp)
  {
    if (key[i] != id || key_window[i] != window) draw(i, id, window);
    up = rms_u * xi[2 * i];
    vp = rms_v * xi[2 * i + 1];
  }

 private:
  std::vector<double> xi;                  // two normals per atom ...
  std::vector<int64_t> key, key_window;    // ... of this atom ID and window

  // out of line, so that the per-step check inlines
#if defined(__GNUC__)
  __attribute__((noinline))
#endif
  void draw(int i, int64_t id, int64_t window)
  {
    gaussian_pair(seed, static_cast<uint64_t>(id), static_cast<uint64_t>(window), xi[2 * i],
                  xi[2 * i + 1]);
    key[i] = id;
    key_window[i] = window;
  }
};

}    // namespace MbsFlow

#endif
