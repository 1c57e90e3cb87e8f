/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow: fluid forcing of the movable-bed simulator
   (Gotoh, Harada & Sakai 2000). Documentation: fixes/README.md.

   The files of fixes/src (this fix, the LAMMPS adapter, and the LAMMPS-free
   units it hands the physics to: keyword table, bed level, log law, solved
   flow and its column, drag, turbulence) build three ways: as a LAMMPS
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
#include "mbs_flow_bed.h"
#include "mbs_flow_drag.h"
#include "mbs_flow_grains.h"
#include "mbs_flow_keywords.h"
#include "mbs_flow_loglaw.h"
#include "mbs_flow_solved.h"
#include "mbs_flow_turbulence.h"

#include <cstdint>
#include <mpi.h>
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
  double ustar_now;     // u* of the current step
  int vertical;         // index of the vertical axis: 1 in 2-D, 2 in 3-D
  int mass_checked;     // the added-mass warning is given once
  double smallest_d;    // the group's smallest diameter when the grid was laid (fluid rans)
  bool integrated;      // a time integrator moves some of the group's atoms

  // the units (LAMMPS-free), and what they see of LAMMPS
  MbsFlow::BedLevel bed;
  MbsFlow::LogLawFlow loglaw;
  MbsFlow::LogLawForces loglaw_forces;    // the log law's loop of the drag rule
  MbsFlow::SolvedFlow solved;             // fluid rans
  MbsFlow::Turbulence turbulence;
  MbsFlow::Forcing forcing;
  std::vector<int64_t> ids;    // atom IDs as 64-bit integers, where tagint is not

  class Reductions : public MbsFlow::Ranks {    // MPI over the fix's communicator
   public:
    explicit Reductions(MPI_Comm comm) : comm(comm) {}
    void sum(const double *local, double *global, int count) override;
    void max(const double *local, double *global, int count) override;
    void min(const double *local, double *global, int count) override;

   private:
    MPI_Comm comm;
  };
  Reductions ranks;

  double **flow;    // per-atom output: u_fluid, v_fluid, drag_u, drag_v
  int nmax;

  [[noreturn]] void fail(const std::string &message);
  MbsFlow::Grains grains();
  MbsFlow::FluidStep fluid_step(const MbsFlow::Grains &grains);
  MbsFlow::Box box() const;
  double current_ustar();
  int interval() const;
  void detect_bed(const MbsFlow::Grains &grains);
  void check_added_mass();
  void lay_grid();
  void post_force_rans(const MbsFlow::FluidStep &step);
  void check_column();
  void check_drag_stiffness();
  void grow_per_atom();
};

}    // namespace LAMMPS_NS

#endif
#endif
