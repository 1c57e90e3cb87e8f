/* ----------------------------------------------------------------------
   Known answers for the bed level (mbs_flow_bed.h): on a constructed bed
   of three hexagonal rows the band mean is the mean centre of the rows
   within one band below the top row; a grain in flight above the bed is
   the surface under `surface highest` (the paper's rule) and leaves y_b
   unchanged under `surface packed`; k_s is the fraction-weighted mean
   diameter, sum d^3 / sum d^2 in 2-D and sum d^4 / sum d^3 in 3-D, or the
   number mean.
------------------------------------------------------------------------- */

#include "checks.h"
#include "mbs_flow_bed.h"
#include "mbs_flow_keywords.h"

#include <cmath>
#include <string>

using namespace MbsFlow;
using Checks::check;
using Checks::near;

namespace {

constexpr double D = 2.0e-3;                    // grain diameter, m
constexpr int PER_ROW = 10;                     // grains per row; the box is PER_ROW d long
const double ROW = D * std::sqrt(3.0) / 2.0;    // hexagonal row spacing

// three rows of touching grains on the floor, each shifted by half a grain
void three_rows(Checks::GrainSet &grains)
{
  for (int row = 0; row < 3; row++)
    for (int k = 0; k < PER_ROW; k++) grains.add((k + 0.5 * (row % 2)) * D, 0.5 * D + row * ROW, D);
}

BedRule rule_of(int surface, int roughness)
{
  BedRule rule;
  rule.band = D;
  rule.surface = surface;
  rule.packed_fraction = 0.2;
  rule.surface_every = 10;
  rule.roughness = roughness;
  return rule;
}

Box box_2d()
{
  Box box;
  box.floor = 0.0;
  box.height = 50.0 * D;
  box.length = PER_ROW * D;
  box.width = 1.0;
  return box;
}

// the bed of `grains` by the rule `surface` in the 2-D box
BedLevel detected(Checks::GrainSet &grains, int surface)
{
  Checks::OneRank ranks;
  BedLevel bed;
  bed.rule = rule_of(surface, ROUGHNESS_FRACTION);
  bed.detect(grains.view(), ranks, 0, box_2d());
  return bed;
}

void test_band_mean_of_a_constructed_bed()
{
  const double top_row = 0.5 * D + 2.0 * ROW, second_row = 0.5 * D + ROW;
  for (int surface : {SURFACE_HIGHEST, SURFACE_PACKED}) {
    const std::string name = surface == SURFACE_HIGHEST ? "highest" : "packed";
    Checks::GrainSet grains(2);
    three_rows(grains);
    const BedLevel bed = detected(grains, surface);
    // the band of one d below the top row holds the top two rows (the third is 1.73 d below)
    near(bed.top, top_row, 1.0e-15, name + ": y_top is the top row's centre");
    near(bed.count, 2.0 * PER_ROW, 0.0, name + ": the band holds the top two rows");
    near(bed.level, 0.5 * (top_row + second_row), 1.0e-15, name + ": y_b is their mean centre");
    near(bed.roughness, D, 1.0e-15, name + ": k_s of a uniform bed is d");
  }
}

void test_a_grain_in_flight()
{
  const double top_row = 0.5 * D + 2.0 * ROW, second_row = 0.5 * D + ROW;
  const double flight = top_row + 5.0 * D;
  // the paper's rule: the grain in flight is the surface, alone in its band
  {
    Checks::GrainSet grains(2);
    three_rows(grains);
    grains.add(3.3 * D, flight, D);
    const BedLevel bed = detected(grains, SURFACE_HIGHEST);
    near(bed.top, flight, 0.0, "highest: y_top is the grain in flight");
    near(bed.count, 1.0, 0.0, "highest: the band holds it alone");
    near(bed.level, flight, 0.0, "highest: y_b is its centre");
  }
  // the packed bed's top: a strip holding one grain is not packed, y_b is the bed's
  {
    Checks::GrainSet grains(2);
    three_rows(grains);
    grains.add(3.3 * D, flight, D);
    const BedLevel bed = detected(grains, SURFACE_PACKED);
    near(bed.top, top_row, 1.0e-15, "packed: y_top stays the top row's");
    near(bed.level, 0.5 * (top_row + second_row), 1.0e-15, "packed: y_b unchanged by the flight");
  }
  // no strip packed (grains in flight only): the highest centre
  {
    Checks::GrainSet grains(2);
    grains.add(3.3 * D, 0.02, D);
    grains.add(6.1 * D, 0.03, D);
    near(detected(grains, SURFACE_PACKED).top, 0.03, 0.0,
         "packed, no packed strip: the highest centre");
  }
}

void test_roughness_weights()
{
  // one row of alternating 1 mm and 3 mm grains resting on the floor, and only they in the band
  for (int dimension : {2, 3}) {
    for (int roughness : {ROUGHNESS_FRACTION, ROUGHNESS_NUMBER}) {
      Checks::GrainSet grains(dimension);
      double sum_2 = 0.0, sum_3 = 0.0, sum_4 = 0.0, sum_1 = 0.0;
      int n = 0;
      for (int k = 0; k < 8; k++) {
        const double d = (k % 2) ? 3.0e-3 : 1.0e-3;
        grains.add(k * 3.0e-3, 1.5e-3, d, 0.001 * k);    // centres at one height
        sum_1 += d;
        sum_2 += d * d;
        sum_3 += d * d * d;
        sum_4 += d * d * d * d;
        n++;
      }
      Checks::OneRank ranks;
      BedLevel bed;
      bed.rule = rule_of(SURFACE_HIGHEST, roughness);
      bed.rule.band = 3.0e-3;
      Box box = box_2d();
      box.width = (dimension == 3) ? 0.01 : 1.0;
      bed.detect(grains.view(), ranks, 0, box);
      const double want = roughness == ROUGHNESS_NUMBER
          ? sum_1 / n
          : (dimension == 2 ? sum_3 / sum_2 : sum_4 / sum_3);
      near(bed.roughness, want, 1.0e-15,
           std::to_string(dimension) + "-D k_s, " +
               (roughness == ROUGHNESS_NUMBER ? "number mean" : "by size fraction"));
    }
  }
}

void test_refusals()
{
  Checks::GrainSet grains(2);
  three_rows(grains);
  Checks::OneRank ranks;
  near(largest_diameter(grains.view(), ranks), D, 0.0, "the largest diameter");
  BedLevel bed;
  bed.rule = rule_of(SURFACE_PACKED, ROUGHNESS_FRACTION);
  bed.rule.band = 1.0e-9;    // strips of 0.25 nm over a 0.1 m box: 4e8 of them
  bool refused = false;
  try {
    bed.detect(grains.view(), ranks, 0, box_2d());
  } catch (const Refusal &refusal) {
    refused = std::string(refusal.what()).find("raise band") != std::string::npos;
  }
  check(refused, "a profile of more than a million strips is refused, naming band");
}

}    // namespace

int main()
{
  test_band_mean_of_a_constructed_bed();
  test_a_grain_in_flight();
  test_roughness_weights();
  test_refusals();
  return Checks::report();
}
