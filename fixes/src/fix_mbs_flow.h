/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow: fluid forcing of the movable-bed simulator
   (Gotoh, Harada & Sakai 2000). Documentation: fixes/README.md.

   The files of fixes/src (this fix, and the LAMMPS-free keyword table,
   drag geometry and fluid column it uses) build three ways: as a LAMMPS
   plugin (fixes/plugin), in-tree in LAMMPS src/GRANULAR/, and in-tree in
   LIGGGHTS 3.8 src/ (detected through version_liggghts.h).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(mbs_flow,FixMbsFlow)
// clang-format on
#else

#ifndef LMP_FIX_MBS_FLOW_H
#define LMP_FIX_MBS_FLOW_H

#include "fix.h"
#include "mbs_flow_column.h"
#include "mbs_flow_drag.h"
#include "mbs_flow_keywords.h"

#include <cstdint>
#include <string>
#include <vector>

#if defined(__has_include)
#if __has_include("version_liggghts.h")
#define MBS_LIGGGHTS 1
#endif
#endif

#ifdef MBS_LIGGGHTS
#define MBS_OVERRIDE
#else
#define MBS_OVERRIDE override
#endif

namespace LAMMPS_NS {

class FixMbsFlow : public Fix {
 public:
  FixMbsFlow(class LAMMPS *, int, char **);
  ~FixMbsFlow() MBS_OVERRIDE;
  int setmask() MBS_OVERRIDE;
  void init() MBS_OVERRIDE;
  void setup(int) MBS_OVERRIDE;
  void post_force(int) MBS_OVERRIDE;
  double compute_vector(int) MBS_OVERRIDE;
  double compute_array(int, int) MBS_OVERRIDE;
  double memory_usage() MBS_OVERRIDE;
  void write_restart(FILE *) MBS_OVERRIDE;
  void restart(char *) MBS_OVERRIDE;

 private:
  MbsFlow::Settings settings;    // the keywords (mbs_flow_keywords.h); defaults are the paper's
  double ustar_const;            // shear velocity u* when given as a number
  std::string ustar_var;         // name of an equal-style variable for u*, else empty
  int ustar_ivar;
  uint64_t seed;
  bool band_given;
  double packed_level;    // y_top of the packed bed at the last profile (surface packed)
  int packed_valid;
  std::vector<double> strip_local, strip_solid;    // solid per horizontal strip

  int vertical;    // index of the vertical axis: 1 in 2-D, 2 in 3-D

  // fluid rans: the 1-D column (mbs_flow_column.h), two-way coupled to the grains
  MbsFlow::Column column;
  int fluid_ready;        // 1 once the clear-water profile is converged (or read from a restart)
  double coupled_step;    // last step the fluid was advanced (a double, for the restart list)
  std::vector<double> cell_sum;                 // the column's sources summed over ranks
  double bed_stress_fluid, bed_stress_total;    // at the initial bed level, Pa

  // fluid rans, drag frontal: each grain's frontal area per cell, laid at the fluid steps (and
  // at the setup of a run) and used at every step until the next one
  std::vector<double> slice_area;    // per slice: its frontal area
  std::vector<double> slice_flow;    // per slice: U and area x hindrance (compact_slices)
  int *slice_first, *slice_count, *slice_start;    // first cell, cells, offset into slice_area
  int64_t *slice_tag;                              // the atom the slices belong to
  double *slice_dry;                               // frontal area below the grid bottom
  double *slice_wet;                               // frontal area in the grid
  double *slice_moving;                            // sum of area x U over the slices
  int slice_max;

  // bed state of the current step (global vector output)
  double bed_level, roughness, top_level, ustar_now, n_surface;

  double **flow;      // per-atom output: u_fluid, v_fluid, drag_u, drag_v
  double **xi;        // per-atom cache of the current draw (two standard normals) ...
  int64_t *xi_key;    // ... valid while xi_key[i] == atom ID and xi_window[i] == window
  int64_t *xi_window;
  int nmax;
  int mass_checked;    // the added-mass warning is given once

  [[noreturn]] void fail(const std::string &message);
  double current_ustar();
  void detect_bed();
  struct Strips {           // geometry of the solid-fraction profile (surface packed)
    double lo, h, inv_h;    // box floor and strip height, m
    int n;                  // strips over the box height
    double size;            // a strip's area (2-D, m^2) or volume (3-D, m^3)
  };
  Strips strip_geometry();
  void profile_solid(const Strips &strips);
  double highest_centre(const Strips *packed);
  void check_added_mass();
  double largest_diameter();
  void post_force_loglaw();
  void apply_fluid_force(int i, double u_fluid, double v_fluid, double factor);
  void apply_drag(int i, const MbsFlow::DragIntegral &drag);
  void post_force_rans();
  void rans_frontal_forces(bool fluctuate, int64_t window);
  void lay_grid();
  void measure_phi_max();
  void profile_fluid(bool fluctuate);
  void lay_slices(int i);
  void refresh_slices();
  void spin_up();
  void check_column();
  double driving_acceleration() const;
  void grow_per_atom();
  void grow_slices();
  void draw_normals(int i, int64_t window);

  class SpinUpDrag : public MbsFlow::Column::Sources {    // the grains' drag in the spin-up
   public:
    explicit SpinUpDrag(FixMbsFlow *fix) : fix(fix) {}
    void profile(MbsFlow::Column &) override { fix->profile_fluid(false); }

   private:
    FixMbsFlow *fix;
  };
};

}    // namespace LAMMPS_NS

#endif
#endif
