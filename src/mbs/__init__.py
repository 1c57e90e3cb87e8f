"""Movable-bed simulator: DEM of a graded river bed under flow, on LAMMPS.

Subpackages:
  mbs.workflow  configs, deck rendering, packing, runs and sweeps   (source: workflow/)
  mbs.post      reading dumps, fractional statistics, figures        (source: post/)
  mbs.physics   the model's constants and closed-form relations
  mbs.engine    where LAMMPS, mpirun and the fix plugin are
"""

__version__ = "0.1.0"
