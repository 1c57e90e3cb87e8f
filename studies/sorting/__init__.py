"""`mbs sorting`: the bed's composition over time in two studies.

  segregation  a layer of fines on a bed of coarse grains, 3-D, after Chassagne et al. (2020):
               the fines' descent, with its targets marked met or missed (segregation.py);
  vertical     the 150 mm Table-1 bed for 20 s at two Shields numbers: what sorted, how fast and
               how deep, against the exchange layer (vertical.py).

Both run their cases as one ensemble (cases.py), post-process each run (which adds the
composition by depth and over time, mbs/post/composition.py), print their cost first
(`--estimate` prints only that) and write their page from the runs.
"""
