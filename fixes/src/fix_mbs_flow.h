/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow: fluid forcing of the movable-bed simulator
   (Gotoh, Harada & Sakai 2000). Documentation: fixes/README.md.

   One source pair (this header and fix_mbs_flow.cpp) builds three ways:
   as a LAMMPS plugin (fixes/plugin), in-tree in LAMMPS src/GRANULAR/, and
   in-tree in LIGGGHTS 3.8 src/ (detected through version_liggghts.h).
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(mbs_flow,FixMbsFlow)
// clang-format on
#else

#ifndef LMP_FIX_MBS_FLOW_H
#define LMP_FIX_MBS_FLOW_H

#include "fix.h"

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

  enum Shelter { SHELTER_NONE, SHELTER_BELOW, SHELTER_EXPOSED };
  enum Surface { SURFACE_HIGHEST, SURFACE_PACKED };
  enum Fluid { FLUID_LOGLAW, FLUID_RANS };
  enum Roughness { ROUGHNESS_FRACTION, ROUGHNESS_NUMBER };

 private:
  // flow and material parameters (SI units); defaults are the paper's
  double ustar_const;       // shear velocity u* when given as a number
  std::string ustar_var;    // name of an equal-style variable for u*, else empty
  int ustar_ivar;
  double rho, s, cd, cm, kappa, ar, depth, g;
  int turbulence;    // 1 = Monte-Carlo fluctuations on
  int interval;      // steps a turbulence draw is held
  uint64_t seed;
  int seed_given;    // 1 if the deck named the seed (wins over a restart file's)
  double band;       // thickness of the surface band below y_top
  int band_given;
  int shelter;
  int surface;               // what y_top is: the highest centre, or that of the packed bed
  double packed_fraction;    // solid fraction that counts as packed bed (surface packed)
  int surface_every;         // steps between profiles of the packed bed
  double packed_level;       // y_top of the packed bed at the last profile
  int packed_valid;
  std::vector<double> strip_local, strip_solid;    // solid per horizontal strip
  int roughness_rule;    // k_s: size-fraction-weighted (default) or number mean diameter

  int vertical;    // index of the vertical axis: 1 in 2-D, 2 in 3-D

  // fluid rans: 1-D mixing-length RANS on a vertical grid, two-way coupled
  int fluid;
  double nu;               // kinematic viscosity, m^2/s
  double phi_max;          // packed solid fraction of the mixing length (< 0: measure at setup)
  double grid_fraction;    // cell height / smallest diameter
  int coupling_every;      // DEM steps per fluid step
  double hindrance;        // exponent xi of the drag factor (1 - phi)^-xi
  int mixing_length;       // 0: laminar (nu_t = 0)
  double bottom_given;     // grid bottom from the deck (NO_LEVEL: the group's lowest point)
  struct FluidGrid {
    int n;               // cells
    double h;            // cell height, m
    double inv_h;        // 1 / h
    double bottom;       // grid bottom (U = 0), m
    double bed;          // initial bed level y_b (paper's rule on the bed at rest), m
    double surface;      // free surface bed + depth (dU/dz = 0), m
    double cell_size;    // a cell's area (2-D, m^2) or volume (3-D, m^3)
  } grid;
  int fluid_ready;        // 1 once the clear-water profile is converged (or read from a restart)
  double coupled_step;    // last step the fluid was advanced (a double, for the restart list)
  std::vector<double> u_cell, phi_cell, drag_cell, jac_cell;    // per cell: U, phi, F_p, dF_p/dU
  std::vector<double> hinder_cell;                              // per cell: (1 - phi)^-xi
  std::vector<double> nut_face, ushear_face;    // per face: nu_t, sqrt(nu_t |dU/dz|)
  std::vector<double> lm_face, tau_face;        // per face: l_m, fluid shear stress
  std::vector<double> moment_cell;              // prefix moments of U, 3 per face (grain_velocity)
  std::vector<double> cell_local, cell_sum;     // reduction buffers (3 per cell)
  std::vector<double> tri_c, tri_d;             // Thomas algorithm scratch
  double bed_stress_fluid, bed_stress_total;    // at the initial bed level, Pa

  // bed state of the current step (global vector output)
  double bed_level, roughness, top_level, ustar_now, n_surface;

  double **flow;      // per-atom output: u_fluid, v_fluid, drag_u, drag_v
  double **xi;        // per-atom cache of the current draw (two standard normals) ...
  int64_t *xi_key;    // ... valid while xi_key[i] == atom ID and xi_window[i] == window
  int64_t *xi_window;
  int nmax;
  int mass_checked;    // the added-mass warning is given once

  double parse_number(const char *keyword, const char *value);
  int parse_int(const char *keyword, const char *value);
  int parse_steps(const char *keyword, const char *value);
  int parse_yes_no(const char *keyword, const char *value);
  int parse_choice(const char *keyword, const char *value,
                   const std::vector<const char *> &choices);
  void check_positive(const char *keyword, double value, bool allow_zero);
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
  void post_force_rans();
  void lay_grid();
  void make_grid();
  void measure_phi_max();
  void profile_fluid(bool fluctuate);
  enum { CHANGED_PHI = 1, CHANGED_U = 2 };
  void update_closure(int changed = CHANGED_PHI | CHANGED_U);
  double advance_fluid(double dt_fluid, double G);
  double steady_residual(double G);
  void spin_up();
  void bed_stresses();
  double driving_acceleration() const;
  double grain_velocity(double y, double r) const;
  void velocity_moments(double t, double *moment) const;
  double shear_velocity_at(double y) const;
  int cell_of(double y) const;
  void grow_per_atom();
  void draw_normals(int i, int64_t window);
};

}    // namespace LAMMPS_NS

#endif
#endif
