/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow, fluid rans: the solved mean flow, free of LAMMPS (C++11;
   fixes/README.md, "fluid rans"). The grains' side of the two-way coupling
   with the 1-D column (mbs_flow_column.h): the grid laid over the bed, the
   grains' solid and drag profiled into its cells and summed over the
   ranks, the clear-water spin-up, the fluid steps, and the fluid's forces
   on the grains; both passes over the grains are templates on the drag
   rule, chosen once (set_rule).
------------------------------------------------------------------------- */

#ifndef MBS_FLOW_SOLVED_H
#define MBS_FLOW_SOLVED_H

#include "mbs_flow_column.h"
#include "mbs_flow_drag.h"
#include "mbs_flow_grains.h"

#include <cstdint>
#include <vector>

namespace MbsFlow {

constexpr double SPINUP_TOLERANCE = 1.0e-6;    // steady residual / total driving force

class SolvedFlow {
 public:
  Column column;
  bool ready;             // the clear-water profile is converged (or read from a restart)
  double coupled_step;    // last step the fluid was advanced (a double, for the restart)
  double stress_fluid, stress_total;    // at the initial bed level, Pa (Column::bed_stresses)

  SolvedFlow();
  void set_rule(int drag_rule);    // DRAG_*: the passes over the grains of this rule

  // the grid over the grains as they are: from their lowest point (or `bottom` if given) to the
  // free surface at bed + depth, cells of at most `grid` smallest diameters; throws Refusal
  void lay(const Grains &grains, Ranks &ranks, double bed, double depth, double grid,
           bool bottom_given, double bottom, double length, double width);
  // the grid and fluid state of a restart file (n, h, bottom, bed, coupled_step, phi_max, then
  // U, phi, F_p per cell), for this depth; throws Refusal if the grid does not end at its surface
  void restore(const double *saved, double depth, double length, double width);
  // the state a restart file carries, in restore()'s order
  void save(std::vector<double> &list) const;

  // per-atom slice records (drag frontal) for atoms 0 .. nmax - 1; forget() has every grain lay
  // its slices anew (a run's setup)
  void grow(int nmax);
  void forget();

  // phi, F_p and its Jacobian per cell from the grains now (with their draws if `fluctuate`),
  // summed over the ranks; drag frontal lays every grain's slices here
  void profile(const FluidStep &step, bool fluctuate) { (this->*profile_pass)(step, fluctuate); }
  // the clear-water profile over the bed as it is (grains held, mean drag, no fluctuations):
  // pseudo-time steps until the steady residual is below SPINUP_TOLERANCE; the residual, and
  // the steps taken in `steps`
  double spin_up(const FluidStep &step, double ustar, double depth, int &steps);
  // one fluid step of dt from the grains' drag now, with the driving acceleration G; then the
  // bed stresses and (drag frontal) the slices' U and hindrance. False if a velocity of the
  // column is not finite.
  bool advance(const FluidStep &step, double dt, double G);
  // the fluid's force on every grain of the group, from the profile as it is
  void forces(const FluidStep &step) { (this->*forces_pass)(step); }

  double memory_usage() const;

 private:
  int rule;
  std::vector<double> cell_sum;    // the column's sources summed over the ranks

  // drag frontal: each grain's frontal area per cell, laid at the fluid steps (and at the setup
  // of a run, and for a grain that has none) and used at every step until the next one
  struct Slices {
    int first, count, start;    // first cell, cells, offset into slice_area
    int64_t id;                 // the atom they belong to (-1: none)
    double dry;                 // frontal area below the grid bottom
    double wet;                 // frontal area in the grid
    double moving;              // sum of area x U over the slices
  };
  std::vector<Slices> slices;
  std::vector<double> slice_area;    // per slice: its frontal area
  std::vector<double> slice_flow;    // per slice: U and area x hindrance (compact_slices)

  void (SolvedFlow::*profile_pass)(const FluidStep &, bool);
  void (SolvedFlow::*forces_pass)(const FluidStep &);
  template <int RULE> void profile_as(const FluidStep &step, bool fluctuate);
  template <int RULE> void forces_as(const FluidStep &step);
  void lay_slices(const Grains &grains, int i);
  void refresh_slices(const Grains &grains);
};

}    // namespace MbsFlow

#endif
