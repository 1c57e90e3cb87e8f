"""Movable-bed simulator: DEM of a graded river bed under flow, on LAMMPS.

Subpackages (the dependency rule between them: docs/architecture.md):
  mbs.physics       the model's constants and closed-form relations
  mbs.geometry      the section a plane cuts through spheres (3-D beds drawn as a slice)
  mbs.errors        how a command reports what it refuses (one line, exit status 2)
  mbs.installation  where LAMMPS, mpirun, the fix plugin and the LIGGGHTS binary are
  mbs.provenance    the git revision a run records
  mbs.io            our readers and writers of run-directory files (logs, dumps, data, run.json)
  mbs.engines       the Engine interface and its LAMMPS and LIGGGHTS engines
  mbs.workflow      configs, deck rendering, packing, runs, sweeps, Slurm  (source: workflow/)
  mbs.post          analyses of run directories, thresholds, figures, reports  (source: post/)
  mbs.commands      the `mbs` subcommands of the workflow and the post-processing
  mbs.studies       the paper's study, `mbs reproduce`  (source: studies/)
"""

__version__ = "0.1.0"
