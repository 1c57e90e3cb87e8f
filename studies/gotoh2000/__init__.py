"""`mbs reproduce`: the study of Gotoh, Harada & Sakai (2000) in one command.

  (a) calibration: the uniform 5-mm bed swept over tau* for each alpha_cn of the schedule,
      in both flow modes (rans: the fluid solved from the grains; loglaw: the paper's law);
  (b) the graded Table-1 bed (150 mm, 5 replicates) in both flow modes, each at the shears
      where its classes start to move (schedule.py says why each);
  (c) the open choices: the sheltering and bed-level rules (loglaw, where they act), each
      varied alone, and the three contact modes on the quick bed;
  then `mbs report` on every sweep and REPRODUCTION.md, the point-by-point comparison
  (page.py assembles it from outputs.py, criteria.py and sections.py).

Every sweep is resumable (the sweep machinery skips finished runs), so a killed reproduction
started again with the same command goes on where it stopped. `--quick` runs the same
pipeline on a shortened schedule in a few minutes: its numbers are not converged and
REPRODUCTION.md says so on its first line.
"""
