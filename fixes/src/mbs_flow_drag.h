/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow: a grain's drag, free of LAMMPS (C++11): the force that
   the drag rules share (quadratic drag and submerged weight, Forcing), and
   the geometry of the rules. A grain is a sphere for its forces also in
   2-D (frontal area A2 d^2, volume A3 d^3). Heights u are in radii from the
   grain's centre.

   The drag rule (`drag`: frontal, centre, volume) is chosen once per run:
   the loops over the grains of the log law (mbs_flow_loglaw.h) and of the
   solved flow (mbs_flow_solved.h) are templates on it, so that no grain
   tests it. The drag coefficient is a constant C_D, the paper's; a law
   C_D(Re_p) of the particle Reynolds number |w| d / nu would enter where
   0.5 rho C_D multiplies |w| w: Forcing::quadratic for a grain, and per
   height (node or slice) in frontal_integral and slice_drag.

   The frontal rule integrates the quadratic drag over the grain's frontal
   disc, dF = 0.5 rho C_D |w(z)| w(z) dA, dA = w(z) dz, w(z) = 2 sqrt(r^2 -
   (z - z_c)^2), with w the relative velocity at each height; for a uniform
   w it is the paper's drag 0.5 rho C_D |w| w A2 d^2 exactly.
------------------------------------------------------------------------- */

#ifndef MBS_FLOW_DRAG_H
#define MBS_FLOW_DRAG_H

#include "mbs_flow_column.h"
#include "mbs_flow_grains.h"
#include "mbs_flow_turbulence.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace MbsFlow {

// fraction of a sphere's volume below height u
inline double sphere_below(double u)
{
  if (u <= -1.0) return 0.0;
  if (u >= 1.0) return 1.0;
  return 0.25 * (2.0 + 3.0 * u - u * u * u);
}

// fraction of a disc's area below height u: a disc's overlap with a strip in 2-D, and the
// frontal area of a sphere's slice in both
inline double disc_below(double u)
{
  if (u <= -1.0) return 0.0;
  if (u >= 1.0) return 1.0;
  return 0.5 + (u * std::sqrt(1.0 - u * u) + std::asin(u)) / PI_CONST;
}

// Gauss-Legendre nodes and weights on [-1, 1] (6 points: the frontal integral of a log law over
// a grain within 1e-3, fixes/tests/mbs_flow_column_test.cpp)
constexpr int NODES = 6;
static const double GAUSS_X[NODES] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                      0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
static const double GAUSS_W[NODES] = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                      0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
// the nodes of a grain wholly in moving water (the lower limit -1): their heights in radii and
// their frontal (sqrt(1 - u^2)) and volume (1 - u^2) weights with the weights' sums, as the
// general case computes them, to the bit (fixes/tests/mbs_flow_column_test.cpp)
static const double WHOLE_U[NODES] = {-0.93246951420315205, -0.66120938646626448,
                                      -0.23861918608319688, 0.23861918608319699,
                                      0.66120938646626448,  0.93246951420315205};
static const double WHOLE_FRONTAL[NODES] = {0.061890745841527373, 0.27064383877474624,
                                            0.45439740719771299,  0.45439740719771293,
                                            0.27064383877474624,  0.061890745841527373};
constexpr double WHOLE_FRONTAL_SUM = 1.5738639836279733;
static const double WHOLE_VOLUME[NODES] = {0.022357949920803293, 0.20303738795638548,
                                           0.44127132878947789,  0.44127132878947783,
                                           0.20303738795638548,  0.022357949920803293};
constexpr double WHOLE_VOLUME_SUM = 1.333333333333333;

// the drag integral of one grain in units of 0.5 rho C_D (m^4/s^2 per velocity component), and
// the fluid velocity averaged over its frontal area
struct DragIntegral {
  double x, y, lateral;    // int |w| w dA, per component
  double u_fluid, v_fluid;
};

/* ----------------------------------------------------------------------
   The fluid's force on grain i, added to the engine's forces, and the
   grain's per-atom outputs (u_fluid, v_fluid, drag_u, drag_v): the
   quadratic drag 0.5 rho C_D A2 d^2 |w| w on the relative velocity w (times
   `factor`: the hindrance), or a frontal integral in units of 0.5 rho C_D;
   plus the submerged weight rho (s - 1) A3 d^3 g.
------------------------------------------------------------------------- */

struct Forcing {
  double drag_area;    // 0.5 rho C_D A2 (times d^2 |w| w: a grain's drag)
  double drag_unit;    // 0.5 rho C_D (times a drag integral)
  double weight;       // rho (s - 1) A3 g (times d^3: the submerged weight)
  double **out;        // per-atom outputs, 4 per atom

  void set(double rho, double cd, double s, double g)
  {
    drag_area = 0.5 * rho * cd * A2;
    drag_unit = 0.5 * rho * cd;
    weight = rho * (s - 1.0) * A3 * g;
  }

  MBS_INLINE void quadratic(const Grains &grains, int i, double u_fluid, double v_fluid,
                            double factor) const
  {
    double *v = grains.v[i];
    double *f = grains.f[i];
    const int vert = grains.vertical;
    const bool three_d = (vert == 2);
    const double d = 2.0 * grains.radius[i];
    const double wu = u_fluid - v[0];
    const double wv = v_fluid - v[vert];
    const double wl = three_d ? -v[1] : 0.0;    // lateral (3-D): relative motion only
    const double c = drag_area * d * d * std::sqrt(wu * wu + wv * wv + wl * wl) * factor;

    f[0] += c * wu;
    f[vert] += c * wv - weight * d * d * d;
    if (three_d) f[1] += c * wl;

    out[i][0] = u_fluid;
    out[i][1] = v_fluid;
    out[i][2] = c * wu;
    out[i][3] = c * wv;
  }

  MBS_INLINE void integral(const Grains &grains, int i, const DragIntegral &drag) const
  {
    double *f = grains.f[i];
    const int vert = grains.vertical;
    const double d = 2.0 * grains.radius[i];
    const double c = drag_unit;
    f[0] += c * drag.x;
    f[vert] += c * drag.y - weight * d * d * d;
    if (vert == 2) f[1] += c * drag.lateral;

    out[i][0] = drag.u_fluid;
    out[i][1] = drag.v_fluid;
    out[i][2] = c * drag.x;
    out[i][3] = c * drag.y;
  }
};

// what a pass over the grains needs from the adapter, fixed over a step
struct FluidStep {
  const Grains *grains;
  Ranks *ranks;
  Turbulence *turbulence;
  const Forcing *forcing;
  int64_t window;    // the draws' window, step / interval
  bool fluctuate;    // turbulence on and u* > 0
};

/* ----------------------------------------------------------------------
   The frontal integral over a grain of radius r centred at height t, in a
   profile U(z) of moving water above z_wet and water at rest below it:
   w = (U(z) + up - vx, vp - vy, -vl) above z_wet (the grain's one draw
   (up, vp) added at every height where there is flow), (-vx, -vy, -vl)
   below. The part below z_wet takes the closed form; the part above, 6
   Gauss-Legendre nodes in height whose weights are rescaled to the exact
   frontal area of that part, so that a uniform w gives the closed form to
   round-off. A grain wholly below z_wet takes no quadrature.
------------------------------------------------------------------------- */

template <class Profile>
MBS_INLINE DragIntegral frontal_integral(double t, double r, double z_wet, const Profile &U,
                                         double up, double vp, double vx, double vy, double vl)
{
  const double area = PI_CONST * r * r;
  DragIntegral out = {0.0, 0.0, 0.0, 0.0, 0.0};
  double dry = area;
  if (t + r > z_wet) {    // any of it in moving water (most of a bed is not: no division)
    const double lo = (z_wet - t) / r;
    double weight[NODES], height[NODES], wet = area, sum = WHOLE_FRONTAL_SUM;
    if (lo > -1.0) {    // the part above z_wet
      const double u0 = lo;
      wet = area * (1.0 - disc_below(u0));
      sum = 0.0;
      for (int j = 0; j < NODES; j++) {
        const double u = u0 + 0.5 * (1.0 - u0) * (1.0 + GAUSS_X[j]);
        height[j] = t + r * u;
        weight[j] = GAUSS_W[j] * std::sqrt(1.0 - u * u);
        sum += weight[j];
      }
    } else {    // the whole grain: the nodes' weights are constants
      for (int j = 0; j < NODES; j++) {
        height[j] = t + r * WHOLE_U[j];
        weight[j] = WHOLE_FRONTAL[j];
      }
    }
    const double scale = wet / sum;
    const double wy = vp - vy, cross = wy * wy + vl * vl;
    double ix = 0.0, im = 0.0, iu = 0.0;
    for (int j = 0; j < NODES; j++) {
      const double a = weight[j] * scale;
      const double u_flow = U(height[j]);
      const double wx = u_flow + up - vx;
      const double m = a * std::sqrt(wx * wx + cross);
      ix += m * wx;
      im += m;
      iu += a * u_flow;
    }
    out.x = ix;
    out.y = im * wy;
    out.lateral = -im * vl;
    out.u_fluid = (iu + wet * up) / area;
    out.v_fluid = wet * vp / area;
    dry = area - wet;
  }
  if (dry > 0.0) {
    const double m = dry * std::sqrt(vx * vx + vy * vy + vl * vl);
    out.x -= m * vx;
    out.y -= m * vy;
    out.lateral -= m * vl;
  }
  return out;
}

/* ----------------------------------------------------------------------
   The profile averaged over the volume of a grain of radius r centred at t,
   U = 0 below z_wet (the same nodes, weights (1 - u^2) rescaled to the
   exact volume fraction above z_wet); `wet` returns that fraction.
------------------------------------------------------------------------- */

template <class Profile>
MBS_INLINE double volume_average(double t, double r, double z_wet, const Profile &U, double &wet)
{
  wet = 0.0;
  if (t + r <= z_wet) return 0.0;
  const double lo = (z_wet - t) / r;
  double weight[NODES], height[NODES], sum = WHOLE_VOLUME_SUM;
  wet = 1.0;
  if (lo > -1.0) {    // the part above z_wet
    const double u0 = lo;
    wet = 1.0 - sphere_below(u0);
    sum = 0.0;
    for (int j = 0; j < NODES; j++) {
      const double u = u0 + 0.5 * (1.0 - u0) * (1.0 + GAUSS_X[j]);
      height[j] = t + r * u;
      weight[j] = GAUSS_W[j] * (1.0 - u * u);
      sum += weight[j];
    }
  } else {    // the whole grain: the nodes' weights are constants
    for (int j = 0; j < NODES; j++) {
      height[j] = t + r * WHOLE_U[j];
      weight[j] = WHOLE_VOLUME[j];
    }
  }
  double mean = 0.0;
  for (int j = 0; j < NODES; j++) mean += weight[j] * U(height[j]);
  return mean * wet / sum;
}

/* ----------------------------------------------------------------------
   The frontal areas of a grain of radius r centred at y in the cells of a
   column (fluid rans): the exact disc-strip overlaps of its frontal disc,
   appended to `areas` for the cells first .. first + count - 1; the part
   below the grid bottom apart in `dry` (it faces the wall, U = 0), the part
   above the free surface in the top cell.
------------------------------------------------------------------------- */

inline void lay_frontal_slices(const Column &column, double y, double r, std::vector<double> &areas,
                               int &first, int &count, double &dry)
{
  const double area = PI_CONST * r * r, inv_r = 1.0 / r;
  const int k_first = column.cell_of(y - r), k_last = column.cell_of(y + r);
  double below = disc_below((column.bottom + k_first * column.h - y) * inv_r);
  first = k_first;
  count = k_last - k_first + 1;
  dry = (k_first == 0) ? area * below : 0.0;
  for (int k = k_first; k <= k_last; k++) {
    const double above =
        (k == column.n - 1) ? 1.0 : disc_below((column.bottom + (k + 1) * column.h - y) * inv_r);
    areas.push_back(area * (above - below));
    below = above;
  }
}

/* ----------------------------------------------------------------------
   A grain's slices in the form the force reads them (fluid rans): per
   slice, U_k and a_k (1 - phi_k)^-xi from the column as it is; `wet` is the
   slices' area and `moving` their sum of a_k U_k. Refreshed after each
   fluid step: between fluid steps U and the hindrance are fixed.
------------------------------------------------------------------------- */

inline void compact_slices(const Column &column, const double *area, int first, int count,
                           double *flow, double &wet, double &moving)
{
  wet = moving = 0.0;
  for (int j = 0; j < count; j++) {
    const double u = column.u_cell[first + j];
    flow[2 * j] = u;
    flow[2 * j + 1] = area[j] * column.hinder_cell[first + j];
    wet += area[j];
    moving += area[j] * u;
  }
}

/* ----------------------------------------------------------------------
   The drag integral of a grain over its slices (fluid rans): each slice on
   its cell's U and hindrance, w_k = (U_k + up - vx, vp - vy, -vl), the dry
   part (below the grid bottom) on w = (-vx, -vy, -vl). With SINKS, each
   slice's streamwise force times sink_scale (0.5 rho C_D per unit grain
   volume) is added to the drag of its cell (first + its index), and its
   derivative in that cell's U to the cell's Jacobian: the cells receive
   what the grain feels (action = reaction). Two partial sums, so that the
   slices' square roots overlap (the loop runs for every grain and step).
------------------------------------------------------------------------- */

template <bool SINKS>
MBS_INLINE DragIntegral slice_drag(const double *flow, int first, int count, double dry, double wet,
                                   double moving, double up, double vp, double vx, double vy,
                                   double vl, double sink_scale, double *drag, double *jac)
{
  const double wx0 = up - vx, wy = vp - vy, cross = wy * wy + vl * vl;
  double ix[2] = {0.0, 0.0}, im[2] = {0.0, 0.0};
  for (int j = 0; j < count; j++) {
    const double wx = flow[2 * j] + wx0, w2 = wx * wx + cross;
    const double m = flow[2 * j + 1] * std::sqrt(w2);
    ix[j & 1] += m * wx;
    im[j & 1] += m;
    if (SINKS) {
      drag[first + j] += sink_scale * m * wx;
      jac[first + j] += (w2 > 0.0) ? sink_scale * m * (1.0 + wx * wx / w2) : 0.0;
    }
  }
  const double sx = ix[0] + ix[1], sm = im[0] + im[1];
  const double m_dry = dry * std::sqrt(vx * vx + vy * vy + vl * vl);
  DragIntegral out;
  out.x = sx - m_dry * vx;
  out.y = sm * wy - m_dry * vy;
  out.lateral = -sm * vl - m_dry * vl;
  out.u_fluid = (moving + wet * up) / (wet + dry);
  out.v_fluid = wet * vp / (wet + dry);
  return out;
}

}    // namespace MbsFlow

#endif
