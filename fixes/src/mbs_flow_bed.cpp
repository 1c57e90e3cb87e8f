/* ----------------------------------------------------------------------
   fix mbs_flow: the bed level (mbs_flow_bed.h)
------------------------------------------------------------------------- */

#include "mbs_flow_bed.h"

#include "mbs_flow_column.h"      // floor_index
#include "mbs_flow_keywords.h"    // the rules' values, NO_LEVEL

#include <cmath>

using namespace MbsFlow;

namespace {

constexpr double STRIPS_PER_BAND = 4.0;    // strip height of the solid-fraction profile = band / 4
constexpr double MAX_STRIPS = 1.0e6;       // a profile larger than this is refused

}    // namespace

BedLevel::BedLevel() :
    rule(), level(0.0), roughness(0.0), top(0.0), count(0.0), packed_level(0.0), packed_valid(false)
{
}

/* ----------------------------------------------------------------------
   mean bed level y_b and roughness k_s from the surface band (model.md s5)
------------------------------------------------------------------------- */

void BedLevel::detect(const Grains &grains, Ranks &ranks, int64_t step, const Box &box)
{
  double **x = grains.x;
  const double *radius = grains.radius;
  const int *mask = grains.mask;
  const int nlocal = grains.n;
  const int vert = grains.vertical;
  const int bit = grains.bit;

  // surface packed: the packed bed's top moves slowly, so it is profiled every surface_every
  // steps and at each setup; if no strip is packed (a few loose grains) the highest centre
  const bool packed = (rule.surface == SURFACE_PACKED);
  if (packed && (!packed_valid || step % rule.surface_every == 0)) {
    const Strips strips = strip_geometry(box);
    profile_solid(grains, ranks, strips);
    packed_level = highest_centre(grains, ranks, &strips);
    packed_valid = true;
  }
  top = (packed && packed_level > NO_LEVEL) ? packed_level : highest_centre(grains, ranks, nullptr);

  // branch-free loop: the test below is unpredictable in a bed, and this runs every step
  const double floor_level = top - rule.band;
  // k_s weights each grain by its share of the bed: d^2 (disc area) in 2-D, d^3 (volume) in
  // 3-D, so k_s = sum d^3 / sum d^2 or sum d^4 / sum d^3 (the paper's d_m = sum f_i d_i); or
  // the plain number mean (roughness number). y_b is the number mean of the centre heights.
  const bool by_fraction = (rule.roughness == ROUGHNESS_FRACTION);
  const bool three_d = (vert == 2);
  double n_in = 0.0, sum_y = 0.0, sum_d = 0.0, sum_w = 0.0, sum_wd = 0.0;
  for (int i = 0; i < nlocal; i++) {
    const double y = x[i][vert];
    const double in = ((mask[i] & bit) && y >= floor_level && y <= top) ? 1.0 : 0.0;
    n_in += in;
    sum_y += in * y;
    sum_d += in * radius[i];
    if (by_fraction) {
      const double d = 2.0 * radius[i];
      const double w = in * (three_d ? d * d * d : d * d);
      sum_w += w;
      sum_wd += w * d;
    }
  }
  // count, sum of heights, of diameters, of weights, of weighted diameters
  double sums_local[5] = {n_in, sum_y, 2.0 * sum_d, sum_w, sum_wd};
  double sums[5];
  ranks.sum(sums_local, sums, by_fraction ? 5 : 3);
  count = sums[0];
  if (count > 0.0) {
    level = sums[1] / count;
    roughness = by_fraction ? sums[4] / sums[3] : sums[2] / count;
  }
}

/* ----------------------------------------------------------------------
   surface packed: the solid fraction is profiled in horizontal strips of
   height band/4 over the box; a grain is in the packed bed if the strip
   holding its centre has a solid fraction >= packed_fraction.
------------------------------------------------------------------------- */

BedLevel::Strips BedLevel::strip_geometry(const Box &box) const
{
  Strips strips;
  strips.lo = box.floor;
  strips.h = rule.band / STRIPS_PER_BAND;
  strips.inv_h = 1.0 / strips.h;
  const double n_strips = ceil(box.height / strips.h);
  if (n_strips > MAX_STRIPS)
    throw Refusal("fix mbs_flow surface packed: the box is " + num(n_strips) +
                  " strips of band/4 high; raise band or use surface highest");
  strips.n = static_cast<int>(n_strips);
  // a strip's area (2-D) or volume (3-D)
  strips.size = strips.h * box.length * box.width;
  return strips;
}

/* ----------------------------------------------------------------------
   solid per strip, summed over ranks into strip_solid. Each grain's solid is
   spread over the strips it crosses with the sphere's cumulative volume
   (2 + 3u - u^3)/4, u = (height - centre)/r: exact in 3-D, within 0.04 of a
   disc's area fraction in 2-D, and free of transcendental functions.
------------------------------------------------------------------------- */

void BedLevel::profile_solid(const Grains &grains, Ranks &ranks, const Strips &strips)
{
  double **x = grains.x;
  const double *radius = grains.radius;
  const int nlocal = grains.n;
  const int vert = grains.vertical;
  const bool three_d = (vert == 2);

  strip_local.assign(strips.n, 0.0);
  strip_solid.resize(strips.n);
  for (int i = 0; i < nlocal; i++) {
    if (!grains.in(i)) continue;
    const double r = radius[i];
    const double y = x[i][vert];
    const double solid = three_d ? 4.0 / 3.0 * PI_CONST * r * r * r : PI_CONST * r * r;
    const double inv_r = 1.0 / r;
    int k = floor_index((y - r - strips.lo) * strips.inv_h);
    const int k_last = floor_index((y + r - strips.lo) * strips.inv_h);
    double below = 0.0;    // cumulative fraction of the grain below the current strip's top
    for (; k <= k_last; k++) {
      const double strip_top = strips.lo + (k + 1) * strips.h;
      const double top_here = (strip_top < y + r) ? strip_top : y + r;
      const double u = (top_here - y) * inv_r;
      const double cumulative = 0.25 * (2.0 + 3.0 * u - u * u * u);
      if (k >= 0 && k < strips.n) strip_local[k] += solid * (cumulative - below);
      below = cumulative;
    }
  }
  ranks.sum(strip_local.data(), strip_solid.data(), strips.n);
}

/* ----------------------------------------------------------------------
   the highest centre of the group's grains over all ranks; with `packed`,
   only of those in the packed bed (strip_solid of that profile). NO_LEVEL if
   there is none.
------------------------------------------------------------------------- */

double BedLevel::highest_centre(const Grains &grains, Ranks &ranks, const Strips *packed) const
{
  double **x = grains.x;
  const int *mask = grains.mask;
  const int nlocal = grains.n;
  const int vert = grains.vertical;
  const int bit = grains.bit;
  const double packed_solid = packed ? rule.packed_fraction * packed->size : 0.0;

  // branch-free: the tests are unpredictable in a bed
  double top_local = NO_LEVEL;
  for (int i = 0; i < nlocal; i++) {
    const double y = x[i][vert];
    bool in = (mask[i] & bit) != 0;
    if (packed) {
      int k = floor_index((y - packed->lo) * packed->inv_h);
      k = (k < 0) ? 0 : ((k >= packed->n) ? packed->n - 1 : k);
      in = in && strip_solid[k] >= packed_solid;
    }
    const double candidate = in ? y : NO_LEVEL;
    top_local = (candidate > top_local) ? candidate : top_local;
  }
  double highest = NO_LEVEL;
  ranks.max(&top_local, &highest, 1);
  return highest;
}

double MbsFlow::largest_diameter(const Grains &grains, Ranks &ranks)
{
  double dmax_local = 0.0, dmax = 0.0;
  for (int i = 0; i < grains.n; i++)
    if (grains.in(i)) dmax_local = fmax(dmax_local, 2.0 * grains.radius[i]);
  ranks.max(&dmax_local, &dmax, 1);
  if (dmax <= 0.0) throw Refusal("fix mbs_flow: grains of the group have zero radius");
  return dmax;
}
