/* ----------------------------------------------------------------------
   fix mbs_flow, fluid loglaw: the grains' forces (mbs_flow_loglaw.h)
------------------------------------------------------------------------- */

#include "mbs_flow_loglaw.h"

#include "mbs_flow_keywords.h"    // DRAG_*, SHELTER_*

using namespace MbsFlow;

/* ----------------------------------------------------------------------
   per drag rule: frontal integrates the log law over the grain's frontal
   disc (mbs_flow_drag.h), volume takes it averaged over the grain's volume,
   centre at the centre times the exposure (`shelter`). A grain wholly below
   z0 (in water at rest) skips the draw and the quadrature; under drag
   centre, so does a sheltered grain.
------------------------------------------------------------------------- */

template <int RULE> void MbsFlow::loglaw_forces(const LogLawFlow &flow, const FluidStep &step)
{
  const Grains &grains = *step.grains;
  Turbulence &turbulence = *step.turbulence;
  const Forcing &forcing = *step.forcing;
  double **x = grains.x;
  double **v = grains.v;
  const double *radius = grains.radius;
  const int nlocal = grains.n;
  const int vert = grains.vertical;
  const bool three_d = (vert == 2);
  const bool fluctuate = step.fluctuate;
  const int64_t window = step.window;
  const double z_wet = flow.z_wet, bed_level = flow.level;

  for (int i = 0; i < nlocal; i++) {
    if (!grains.in(i)) continue;
    const double r = radius[i];
    const double d = 2.0 * r;
    const double z = x[i][vert] - bed_level;

    if (RULE != DRAG_CENTRE) {
      // water at rest below z0: a grain wholly below it skips the draw and the quadrature
      double u_prime = 0.0, v_prime = 0.0;
      if (fluctuate && z + r > z_wet) {
        const double decay = flow.decay(z);
        turbulence.fluctuation(i, grains.id[i], window, flow.u_rms0 * decay, flow.v_rms0 * decay,
                               u_prime, v_prime);
      }
      const double lateral = three_d ? v[i][1] : 0.0;
      if (RULE == DRAG_FRONTAL) {
        forcing.integral(grains, i,
                         frontal_integral(z, r, z_wet, flow.law, u_prime, v_prime, v[i][0],
                                          v[i][vert], lateral));
      } else {
        double wet = 0.0;
        const double u_mean = volume_average(z, r, z_wet, flow.law, wet);
        forcing.quadratic(grains, i, u_mean + wet * u_prime, wet * v_prime, 1.0);
      }
      continue;
    }

    // drag centre: the flow at the centre times the exposure, the fraction of the grain's
    // height above y_b, or a step (shelter below), or 1
    double exposure = 1.0;
    if (flow.shelter != SHELTER_NONE) {
      if (z <= -r)
        exposure = 0.0;
      else if (flow.shelter == SHELTER_EXPOSED && z < r)
        exposure = (z + r) / d;
    }

    // sheltered grains (most of a bed) skip the transcendental functions
    double u_fluid = 0.0, v_fluid = 0.0;
    if (exposure > 0.0) {
      if (z > flow.law.z0) u_fluid = flow.law(z);
      if (fluctuate) {
        const double decay = flow.decay(z);
        double u_prime = 0.0;
        turbulence.fluctuation(i, grains.id[i], window, flow.u_rms0 * decay, flow.v_rms0 * decay,
                               u_prime, v_fluid);
        u_fluid += u_prime;
      }
      u_fluid *= exposure;
      v_fluid *= exposure;
    }

    forcing.quadratic(grains, i, u_fluid, v_fluid, 1.0);
  }
}

template void MbsFlow::loglaw_forces<DRAG_FRONTAL>(const LogLawFlow &, const FluidStep &);
template void MbsFlow::loglaw_forces<DRAG_CENTRE>(const LogLawFlow &, const FluidStep &);
template void MbsFlow::loglaw_forces<DRAG_VOLUME>(const LogLawFlow &, const FluidStep &);

LogLawForces MbsFlow::loglaw_forces_of(int rule)
{
  if (rule == DRAG_CENTRE) return &loglaw_forces<DRAG_CENTRE>;
  if (rule == DRAG_VOLUME) return &loglaw_forces<DRAG_VOLUME>;
  return &loglaw_forces<DRAG_FRONTAL>;
}
