"""`mbs reproduce`: the study of Gotoh, Harada & Sakai (2000) in one command.

  (a) calibration: the uniform 5-mm bed swept over tau* for each alpha_cn of the schedule;
  (b) the graded Table-1 bed swept from tau* = 0.005 to 0.6, dense near the thresholds (all
      five fall near tau*_m 0.04-0.08 if the mixture follows Egiazaroff: equal mobility; the
      low end is for the fines, which move far earlier in the simulation);
  (c) the open choices: the contact-constant mode and the sheltering rule, each varied alone
      at two shear stresses of the graded bed;
  then `mbs report` on every sweep and REPRODUCTION.md, the point-by-point comparison
  (page.py).

Every sweep is resumable (the sweep machinery skips finished runs), so a killed reproduction
started again with the same command goes on where it stopped. `--quick` runs the same
pipeline on a shortened schedule in a few minutes: its numbers are not converged and
REPRODUCTION.md says so on its first line.
"""
