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
// two grains touch when their centres are closer than (r_i + r_j)(1 + CONTACT_SLACK): a grain
// resting on another overlaps it by its weight's compression (1e-4 - 1e-3 d), one placed exactly
// touching (a constructed bed) is within round-off of the sum
constexpr double CONTACT_SLACK = 1.0e-9;
constexpr double CELLS_PER_ATOM = 4.0;    // the contact search's cell list: at most this many cells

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
  // surface contact: the bed's grains (touching another atom) change on the same time scale,
  // searched as often
  const bool packed = (rule.surface == SURFACE_PACKED);
  const bool contact = (rule.surface == SURFACE_CONTACT);
  if ((packed || contact) && (!packed_valid || step % rule.surface_every == 0)) {
    if (packed) {
      const Strips strips = strip_geometry(box);
      profile_solid(grains, ranks, strips);
      packed_level = highest_centre(grains, ranks, &strips);
    } else {
      packed_level = contact_top(grains, ranks);
    }
    packed_valid = true;
  }
  top = ((packed || contact) && packed_level > NO_LEVEL) ? packed_level
                                                         : highest_centre(grains, ranks, nullptr);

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

/* ----------------------------------------------------------------------
   surface contact: which local grains of the group touch another atom
   (local or ghost, of any group: the frozen bottom too), by a cell list
   over every atom this rank sees, cells at least one largest diameter
   wide; the highest centre of those over all ranks, NO_LEVEL if none (every
   grain in flight)
------------------------------------------------------------------------- */

double BedLevel::contact_top(const Grains &grains, Ranks &ranks)
{
  double **x = grains.x;
  const double *radius = grains.radius;
  const int n_all = grains.n_all > grains.n ? grains.n_all : grains.n;
  const int vert = grains.vertical;
  touch.assign(grains.n, 0);
  double lo[3] = {1.0e300, 1.0e300, 1.0e300}, hi[3] = {-1.0e300, -1.0e300, -1.0e300};
  double r_max = 0.0;
  for (int j = 0; j < n_all; j++) {
    r_max = std::fmax(r_max, radius[j]);
    for (int a = 0; a < 3; a++) {
      lo[a] = std::fmin(lo[a], x[j][a]);
      hi[a] = std::fmax(hi[a], x[j][a]);
    }
  }
  double top_local = NO_LEVEL;
  if (n_all > 1 && r_max > 0.0) {
    // cells of at least 2 r_max: the atoms a grain can touch are in its cell and the next ones
    double size = 2.0 * r_max * (1.0 + CONTACT_SLACK);
    int count[3];
    for (;;) {
      double cells = 1.0;
      for (int a = 0; a < 3; a++) {
        count[a] = static_cast<int>((hi[a] - lo[a]) / size) + 1;
        cells *= count[a];
      }
      if (cells <= CELLS_PER_ATOM * n_all + 27.0) break;
      size *= 2.0;    // a sparse spread of atoms (grains far in flight): coarser cells
    }
    const double inv = 1.0 / size;
    auto cell_of = [&](int j, int *c) {
      for (int a = 0; a < 3; a++) {
        const int k = static_cast<int>((x[j][a] - lo[a]) * inv);
        c[a] = (k < count[a]) ? k : count[a] - 1;
      }
    };
    cell_head.assign(static_cast<size_t>(count[0]) * count[1] * count[2], -1);
    cell_next.assign(n_all, -1);
    for (int j = 0; j < n_all; j++) {
      int c[3];
      cell_of(j, c);
      int &head = cell_head[(static_cast<size_t>(c[2]) * count[1] + c[1]) * count[0] + c[0]];
      cell_next[j] = head;
      head = j;
    }
    for (int i = 0; i < grains.n; i++) {
      if (!grains.in(i)) continue;
      int c[3];
      cell_of(i, c);
      bool found = false;
      for (int dz = -1; dz <= 1 && !found; dz++)
        for (int dy = -1; dy <= 1 && !found; dy++)
          for (int dx = -1; dx <= 1 && !found; dx++) {
            const int cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
            if (cx < 0 || cy < 0 || cz < 0 || cx >= count[0] || cy >= count[1] || cz >= count[2])
              continue;
            for (int j = cell_head[(static_cast<size_t>(cz) * count[1] + cy) * count[0] + cx];
                 j >= 0 && !found; j = cell_next[j]) {
              if (j == i) continue;
              const double reach = (radius[i] + radius[j]) * (1.0 + CONTACT_SLACK);
              double d2 = 0.0;
              for (int a = 0; a < 3; a++) {
                const double delta = x[i][a] - x[j][a];
                d2 += delta * delta;
              }
              found = d2 < reach * reach;
            }
          }
      touch[i] = found ? 1 : 0;
      if (found && x[i][vert] > top_local) top_local = x[i][vert];
    }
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
