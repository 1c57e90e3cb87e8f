/* ----------------------------------------------------------------------
   Known answers for the solved flow (mbs_flow_solved.h) and its drag
   rules: in a column of uniform U, one grain's drag by each rule is the
   paper's 0.5 rho C_D A2 d^2 |w| w (to round-off), in 2-D and 3-D; the
   cells receive that drag (action = reaction) and the grain's solid; the
   grid is laid from the grains' lowest point to bed + depth; a restart's
   state restores the column it was saved from.
------------------------------------------------------------------------- */

#include "checks.h"
#include "mbs_flow_keywords.h"
#include "mbs_flow_solved.h"

#include <cmath>
#include <string>
#include <vector>

using namespace MbsFlow;
using Checks::check;
using Checks::near;

namespace {

constexpr double RHO = 1000.0, S = 2.65, CD = 0.4, G = 9.81, NU = 1.0e-6, KAPPA = 0.4;
constexpr double U = 0.3;    // the column's uniform velocity, m/s

ColumnParameters parameters()
{
  ColumnParameters p;
  p.rho = RHO;
  p.nu = NU;
  p.kappa = KAPPA;
  p.phi_max = 0.6;
  p.hindrance = 0.0;
  p.mixing_length = true;
  return p;
}

// 40 cells of 0.5 mm from 0 to 0.02 m, U uniform, no solid (no hindrance, no packed bed)
void uniform_column(SolvedFlow &flow, int rule, double width)
{
  flow.column.set_parameters(parameters());
  flow.set_rule(rule);
  flow.column.make(40, 0.5e-3, 0.0, 0.01, 0.01, 0.01, width);
  flow.column.u_cell.assign(40, U);
  flow.column.update_closure();
}

const char *rule_name(int rule)
{ return rule == DRAG_CENTRE ? "centre" : rule == DRAG_FRONTAL ? "frontal" : "volume"; }

void test_one_grain_in_a_uniform_flow()
{
  Forcing forcing;
  forcing.set(RHO, CD, S, G);
  const double d = 1.7e-3, vx = 0.05, vy = -0.02;
  for (int dimension : {2, 3}) {
    for (int rule : {DRAG_FRONTAL, DRAG_CENTRE, DRAG_VOLUME}) {
      for (double y : {0.0101, 0.00523}) {    // cut by the cell faces differently
        SolvedFlow flow;
        uniform_column(flow, rule, dimension == 3 ? 0.01 : 1.0);
        Checks::GrainSet grains(dimension);
        const int i = grains.add(0.005, y, d);
        grains.velocities[i][0] = vx;
        grains.velocities[i][grains.vertical] = vy;
        Checks::Pass pass(grains, forcing);
        flow.forget();
        flow.profile(pass.step, true);    // drag frontal lays the slices here
        flow.forces(pass.step);

        const std::string name =
            std::to_string(dimension) + "-D, " + rule_name(rule) + ", y " + std::to_string(y);
        const double wx = U - vx, wy = -vy, w = std::sqrt(wx * wx + wy * wy);
        const double c = 0.5 * RHO * CD * A2 * d * d * w;    // the paper's drag / |w|
        const double weight = RHO * (S - 1.0) * A3 * d * d * d * G;
        const int vert = grains.vertical;
        // the volume rule reads U from prefix moments of the column: 1e-12 of U lost to their
        // differences 20 cells up (the others add the slices' or take the centre cell's U)
        const double round_off = (rule == DRAG_VOLUME) ? 1.0e-11 : 1.0e-14;
        near(grains.forces[i][0], c * wx, round_off * c * w, name + ": streamwise drag");
        near(grains.forces[i][vert] + weight, c * wy, round_off * c * w, name + ": vertical drag");
        near(grains.outputs[i][0], U, round_off * U, name + ": the fluid velocity at the grain");

        // action = reaction: the cells' drag is the grain's, per unit grain volume times the
        // grain's solid (spheres in a slab as thick as their volume per disc area, in 2-D)
        const Column &column = flow.column;
        const double grain_solid = dimension == 3 ? A3 * d * d * d : 0.25 * PI_CONST * d * d;
        double solid = 0.0, drag = 0.0;
        for (int k = 0; k < column.n; k++) {
          solid += column.phi_cell[k] * column.cell_size;
          drag += column.drag_cell[k] * column.cell_size;
        }
        near(solid, grain_solid, 1.0e-14 * grain_solid,
             name + ": the cells hold the grain's solid");
        const double per_volume = grain_solid / (A3 * d * d * d);
        near(drag, per_volume * c * wx, round_off * per_volume * c * w,
             name + ": the cells receive the grain's drag");
      }
    }
  }
}

void test_grid_and_restart()
{
  Checks::GrainSet grains(2);
  grains.add(0.002, 0.0030, 2.0e-3);
  grains.add(0.005, 0.0021, 1.2e-3);    // the lowest point, 1.5 mm, and the smallest grain
  const Grains view = grains.view();
  Checks::OneRank ranks;
  SolvedFlow flow;
  flow.column.set_parameters(parameters());
  flow.lay(view, ranks, 0.004, 0.01, 0.25, false, 0.0, 0.01, 1.0);
  const Column &column = flow.column;
  near(column.bottom, 0.0015, 1.0e-18, "the grid's bottom is the grains' lowest point");
  near(column.bottom + column.n * column.h, 0.014, 1.0e-15, "its top face is bed + depth");
  check(column.h <= 0.25 * 1.2e-3 && column.h > 0.24 * 1.2e-3,
        "cells of at most a quarter of the smallest diameter");
  // a bottom above the surface is refused, naming the bottom
  bool refused = false;
  try {
    flow.lay(view, ranks, 0.004, 0.01, 0.25, true, 0.02, 0.01, 1.0);
  } catch (const Refusal &refusal) {
    refused = std::string(refusal.what()).find("fix mbs_flow bottom") == 0;
  }
  check(refused, "a grid bottom above the free surface is refused");

  // save and restore: the same grid and state, closure included
  flow.lay(view, ranks, 0.004, 0.01, 0.25, false, 0.0, 0.01, 1.0);
  for (int k = 0; k < flow.column.n; k++) {
    flow.column.u_cell[k] = 0.01 * k;
    flow.column.phi_cell[k] = 0.5 / (1 + k);
    flow.column.drag_cell[k] = 3.0 * k;
  }
  flow.column.update_closure();
  flow.coupled_step = 120.0;
  std::vector<double> saved;
  flow.save(saved);
  SolvedFlow again;
  again.column.set_parameters(parameters());
  again.restore(saved.data(), 0.01, 0.01, 1.0);
  check(again.ready && again.coupled_step == 120.0, "restored: ready, at the saved step");
  check(again.column.n == flow.column.n && again.column.h == flow.column.h &&
            again.column.bottom == flow.column.bottom && again.column.bed == flow.column.bed,
        "restored: the saved grid");
  check(again.column.u_cell == flow.column.u_cell &&
            again.column.phi_cell == flow.column.phi_cell &&
            again.column.drag_cell == flow.column.drag_cell &&
            again.column.nut_face == flow.column.nut_face,
        "restored: the saved state and its closure");
  refused = false;
  try {
    again.restore(saved.data(), 0.02, 0.01, 1.0);
  } catch (const Refusal &refusal) {
    refused = std::string(refusal.what()).find("fix mbs_flow depth 0.02 differs") == 0;
  }
  check(refused, "a restart at another depth is refused");
}

}    // namespace

int main()
{
  test_one_grain_in_a_uniform_flow();
  test_grid_and_restart();
  return Checks::report();
}
