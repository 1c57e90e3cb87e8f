/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow: the bed level, free of LAMMPS (C++11; fixes/README.md,
   "Bed level"; model.md s5). From the grains of the group: y_top, the
   highest centre (surface highest, the paper's rule) or the highest centre
   in the packed bed (surface packed: a grain whose strip of the
   solid-fraction profile is at least packed_fraction, so that grains in
   flight do not lift the bed); the surface grains, centres within `band`
   below y_top; y_b their mean centre height and k_s their mean diameter,
   weighted by size fraction or by number. Two or three reductions a step.

   A rule for y_top is a function of the grains (their positions, and
   their velocities for a rule that asks which grains rest) chosen in
   detect(); the band mean below it is the same for every rule.
------------------------------------------------------------------------- */

#ifndef MBS_FLOW_BED_H
#define MBS_FLOW_BED_H

#include "mbs_flow_grains.h"

#include <cstdint>
#include <vector>

namespace MbsFlow {

struct BedRule {
  double band;               // thickness of the surface band below y_top, m
  int surface;               // what y_top is: SURFACE_HIGHEST or SURFACE_PACKED
  double packed_fraction;    // solid fraction of a strip in the packed bed (surface packed)
  int surface_every;         // steps between solid-fraction profiles (surface packed)
  int roughness;             // k_s by ROUGHNESS_FRACTION or ROUGHNESS_NUMBER
};

// the box the grains are in: its floor and height on the vertical axis, its length and width
// (width 1 in 2-D)
struct Box {
  double floor, height, length, width;
};

class BedLevel {
 public:
  BedRule rule;
  // the last detection: y_b, k_s, y_top (m) and the number of surface grains
  double level, roughness, top, count;

  BedLevel();
  // the bed of the grains now, at `step` (surface packed profiles the solid every surface_every
  // steps and at the first detection after forget()); throws Refusal if the box holds more
  // than a million strips of band/4
  void detect(const Grains &grains, Ranks &ranks, int64_t step, const Box &box);
  void forget() { packed_valid = false; }
  double memory_usage() const { return 8.0 * (strip_local.capacity() + strip_solid.capacity()); }

 private:
  double packed_level;    // y_top of the packed bed at the last profile (surface packed)
  bool packed_valid;
  std::vector<double> strip_local, strip_solid;    // solid per horizontal strip

  struct Strips {           // geometry of the solid-fraction profile (surface packed)
    double lo, h, inv_h;    // box floor and strip height, m
    int n;                  // strips over the box height
    double size;            // a strip's area (2-D, m^2) or volume (3-D, m^3)
  };
  Strips strip_geometry(const Box &box) const;
  void profile_solid(const Grains &grains, Ranks &ranks, const Strips &strips);
  double highest_centre(const Grains &grains, Ranks &ranks, const Strips *packed) const;
};

// the largest diameter of the group's grains over the ranks; throws Refusal if it is zero
double largest_diameter(const Grains &grains, Ranks &ranks);

}    // namespace MbsFlow

#endif
