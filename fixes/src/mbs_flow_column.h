/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow, fluid rans: the 1-D fluid column, free of LAMMPS (C++11).
   Horizontally averaged streamwise momentum of the fluid on a vertical grid
   (fixes/README.md, "fluid rans"; Revil-Baudard & Chauchat 2013, Maurin et
   al. 2015):
     rho eps dU/dt = d/dz[rho eps (nu + nu_t) dU/dz] + rho eps G - F_p,
     eps = 1 - phi, nu_t = l_m^2 |dU/dz|, l_m = kappa int (phi_max - phi)/phi_max dz,
   U = 0 at the grid bottom, dU/dz = 0 at the free surface. Finite volumes:
   U, phi, F_p per cell, nu_t and the shear stress per face. The column is
   fed, per cell, the grains' solid, drag and drag derivative in U (summed by
   the caller over its ranks); it knows nothing of atoms or MPI.
------------------------------------------------------------------------- */

#ifndef MBS_FLOW_COLUMN_H
#define MBS_FLOW_COLUMN_H

#include "mbs_flow_grains.h"    // MBS_INLINE

#include <vector>

namespace MbsFlow {

struct ColumnParameters {
  double rho;            // fluid density, kg/m^3
  double nu;             // kinematic viscosity, m^2/s
  double kappa;          // von Karman constant of the mixing length
  double phi_max;        // packed solid fraction of the mixing length
  double hindrance;      // exponent xi of the drag factor (1 - phi)^-xi
  bool mixing_length;    // false: laminar (nu_t = 0)
};

class Column {
 public:
  // the grid: n cells of height h from `bottom` (U = 0) to `surface` (dU/dz = 0); `bed` is the
  // initial bed level (the bed stresses are read there); a cell's area (2-D) or volume (3-D)
  int n;
  double h, inv_h, bottom, bed, surface, cell_size;
  // per cell: U, phi, F_p, dF_p/dU, (1 - phi)^-xi
  std::vector<double> u_cell, phi_cell, drag_cell, jac_cell, hinder_cell;
  // per face: nu_t, sqrt(nu_t |dU/dz|), l_m, fluid shear stress
  std::vector<double> nut_face, ushear_face, lm_face, tau_face;
  // the caller's local per-cell sums (solid, drag, its derivative), 3 n values
  std::vector<double> sources;

  Column();
  void set_parameters(const ColumnParameters &parameters);
  const ColumnParameters &parameters() const { return par; }

  // uniform cells of at most `cell_height` from bottom to bed + depth (the top face is the
  // surface) under a box of horizontal `length` and `width` (1 in 2-D); U starts at rest.
  // Returns the number of cells, or 0 if that would be more than max_cells.
  int lay(double bottom_level, double bed_level, double depth, double cell_height, double length,
          double width, double max_cells);
  // storage for `cells` cells of `height` from `bottom_level` (also a restart file's grid)
  void make(int cells, double height, double bottom_level, double bed_level, double depth,
            double length, double width);

  // `sums` (3 n values: the solid in m^2 or m^3 per cell, the drag, its derivative in U, each
  // summed over the grains of every rank) become phi, F_p and dF_p/dU
  void set_sources(const double *sums);
  void clear_sources();    // zeroes `sources`, the caller's local sums

  enum { CHANGED_PHI = 1, CHANGED_U = 2, VISCOSITY_ONLY = 4 };
  // mixing length and hindrance from phi; nu_t, the local shear velocity and the shear stress
  // per face from U; `changed` says which moved since the last call. VISCOSITY_ONLY: of the
  // faces only nu_t, for an implicit step whose end updates the rest
  void update_closure(int changed = CHANGED_PHI | CHANGED_U);
  // one implicit step of dt_fluid with the driving acceleration G; the largest change of U
  double advance(double dt_fluid, double G);
  // sum |R_k| of the steady equation over the total driving force rho G int eps dz
  double steady_residual(double G) const;
  // phi_max as the mean phi of the cells one band above the bottom to one band below the bed;
  // false if there are none
  bool measure_phi_max(double band);
  // fluid shear stress at the initial bed level, and it plus the drag above that level
  void bed_stresses(double &fluid, double &total) const;
  // every U finite (a column that is not stops the run rather than the grains)
  bool finite() const;
  // the top of the packed bed: the top face of the highest cell that reaches phi_max (below it
  // the closure has no eddy viscosity), or the bottom if there is none
  double packed_level() const { return bottom + (packed_top + 1) * h; }

  // the caller profiles the grains' solid and drag into `sources` at the current U
  class Sources {
   public:
    virtual void profile(Column &column) = 0;
    virtual ~Sources() {}
  };
  // the steady profile from rest: pseudo-time steps of growing length up to dt_max until the
  // residual is below `tolerance` or max_steps; the residual and the steps taken
  double spin_up(double G, double dt_max, double tolerance, int max_steps, Sources &grains,
                 int &steps);

  // per-grain reads, inline (the fix calls them for every grain and step)
  inline int cell_of(double y) const;
  inline double velocity_at(double y) const;                  // U of the cell holding y; 0 below
  inline double volume_velocity(double y, double r) const;    // U averaged over a sphere
  inline double shear_velocity_at(double y) const;

 private:
  ColumnParameters par;
  bool finite_u;                       // every U finite after the last step
  int packed_top;                      // the highest cell at phi_max, -1 if none
  std::vector<double> moment_cell;     // prefix moments of U, 3 per face (volume_velocity)
  std::vector<double> tri_c, tri_d;    // Thomas algorithm scratch
  inline void velocity_moments(double t, double *moment) const;
};

// floor(t) without the libm call; exact for |t| < 2^31
inline int floor_index(double t)
{
  const int k = static_cast<int>(t);
  return (t < k) ? k - 1 : k;
}

MBS_INLINE int Column::cell_of(double y) const
{
  int k = floor_index((y - bottom) * inv_h);
  return (k < 0) ? 0 : ((k >= n) ? n - 1 : k);
}

MBS_INLINE double Column::velocity_at(double y) const
{ return (y <= bottom) ? 0.0 : u_cell[cell_of(y)]; }

/* ----------------------------------------------------------------------
   U averaged over the volume of a sphere of radius r centred at y, with the
   slice weights (3/4)(1 - u^2) du. U is 0 below the bottom and the top
   cell's above the free surface. The weight is a quadratic in height and U
   is constant per cell, so the average is a combination of the first three
   moments of U over the grain, read from prefix sums in O(1).
------------------------------------------------------------------------- */

MBS_INLINE double Column::volume_velocity(double y, double r) const
{
  const double c = (y - bottom) * inv_h, rho = r * inv_h;    // in cell heights
  double hi[3], lo[3];
  velocity_moments(c + rho, hi);
  velocity_moments(c - rho, lo);
  const double m0 = hi[0] - lo[0], m1 = hi[1] - lo[1], m2 = hi[2] - lo[2];
  const double a2 = 1.0 / (rho * rho);
  // (3 / 4 rho) int U (1 - (s - c)^2 / rho^2) ds over [c - rho, c + rho]
  return 0.75 / rho * ((1.0 - c * c * a2) * m0 + 2.0 * c * a2 * m1 - a2 * m2);
}

/* int_0^t U(s) s^p ds, p = 0, 1, 2, in cell heights s from the bottom */

MBS_INLINE void Column::velocity_moments(double t, double *moment) const
{
  if (!(t > 0.0)) {
    moment[0] = moment[1] = moment[2] = 0.0;
    return;
  }
  int k = (t < n) ? static_cast<int>(t) : n;
  const double u = u_cell[(k < n) ? k : n - 1];
  const double t2 = t * t, k1 = k, k2 = k1 * k1;
  moment[0] = moment_cell[3 * k] + u * (t - k1);
  moment[1] = moment_cell[3 * k + 1] + u * (t2 - k2) * 0.5;
  moment[2] = moment_cell[3 * k + 2] + u * (t2 * t - k2 * k1) * (1.0 / 3.0);
}

/* local shear velocity sqrt(nu_t |dU/dz|) = l_m |dU/dz|, linear between faces */

MBS_INLINE double Column::shear_velocity_at(double y) const
{
  const double t = (y - bottom) * inv_h;
  if (!(t > 0.0) || t >= n) return 0.0;
  const int f = static_cast<int>(t);
  return ushear_face[f] + (t - f) * (ushear_face[f + 1] - ushear_face[f]);
}

}    // namespace MbsFlow

#endif
