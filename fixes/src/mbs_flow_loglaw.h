/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow, fluid loglaw: the imposed mean flow over the bed level,
   free of LAMMPS (C++11; fixes/README.md, "Mean flow"; model.md s5). The
   rough-wall log law U(z) = u* (ln(z/k_s)/kappa + A_r) at z = y - y_b,
   zero below z0 = k_s exp(-kappa A_r) where it reaches zero; turbulence
   rms 2.30 and 1.27 u* exp(-z/h) (Nezu), 1 below y_b. Each grain's force
   by the drag rule, in one loop per rule (forces_of).
------------------------------------------------------------------------- */

#ifndef MBS_FLOW_LOGLAW_H
#define MBS_FLOW_LOGLAW_H

#include "mbs_flow_drag.h"

#include <cmath>

namespace MbsFlow {

// the rough-wall log law over the bed level: U = u* (ln(z)/kappa + offset) above z0, else 0
struct LogLaw {
  double ustar, inv_kappa, log_offset, z0;
  double operator()(double z) const { return ustar * (std::log(z) * inv_kappa + log_offset); }
};

struct LogLawFlow {
  LogLaw law;
  double level;             // y_b, m
  double z_wet;             // the water moves above this z: z0, or nowhere in still water (u* = 0)
  double inv_depth;         // 1 / h
  double u_rms0, v_rms0;    // the turbulence's rms at the bed, 2.30 u* and 1.27 u*
  int shelter;              // the sheltering rule of drag centre (SHELTER_*)

  // the law of this step: u*, the bed level and k_s of the bed rule, the constants
  void set(double ustar, double bed_level, double ks, double kappa, double ar, double depth)
  {
    law.ustar = ustar;
    law.z0 = ks * std::exp(-kappa * ar);    // where the log law reaches zero
    law.log_offset = ar - std::log(ks > 0.0 ? ks : 1.0) / kappa;    // U = u* (ln z / kappa + this)
    law.inv_kappa = 1.0 / kappa;
    level = bed_level;
    inv_depth = 1.0 / depth;
    u_rms0 = NEZU_U * ustar;
    v_rms0 = NEZU_V * ustar;
    // still water (u* = 0, as in the packing) is one uniform region: every grain in closed form
    z_wet = (ustar > 0.0) ? law.z0 : HUGE_VAL;
  }

  // U at height z above y_b
  MBS_INLINE double velocity(double z) const { return (z > law.z0) ? law(z) : 0.0; }
  // Nezu's decay of the rms with height, exp(-z/h) above the bed level
  MBS_INLINE double decay(double z) const { return (z > 0.0) ? std::exp(-z * inv_depth) : 1.0; }
};

// the force on every grain of the group by drag rule RULE (DRAG_*), for one step
template <int RULE> void loglaw_forces(const LogLawFlow &flow, const FluidStep &step);

typedef void (*LogLawForces)(const LogLawFlow &, const FluidStep &);
// the loop of a drag rule, chosen once per run
LogLawForces loglaw_forces_of(int rule);

}    // namespace MbsFlow

#endif
