"""Movable-bed simulator: DEM of a graded river bed under flow, on LAMMPS.

Subpackages (the dependency rule between them: docs/architecture.md):
  mbs.physics       the model's constants and closed-form relations
  mbs.geometry      the section a plane cuts through spheres (3-D beds drawn as a slice)
  mbs.installation  where LAMMPS, mpirun, the fix plugin and the LIGGGHTS binary are
  mbs.io            our readers and writers of run-directory files (logs, dumps, data, run.json)
  mbs.engines       the Engine interface and its LAMMPS and LIGGGHTS engines
  mbs.workflow      configs, deck rendering, packing, runs, sweeps, the paper's study (source: workflow/)
  mbs.post          analyses of run directories, thresholds, figures, reports  (source: post/)
"""

__version__ = "0.1.0"
