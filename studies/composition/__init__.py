"""`mbs composition`: what the sand does to the gravel, the composition study the paper left for
future work, against Wilcock & Crowe (2003).

  schedule  the beds (the Table-1 gravel with 0.92 mm sand), the target surface sand fractions,
            the shears on the gravel's d_m, replicates, run lengths (full and quick), the cost;
  survey    the packing survey that finds the bulk sand for each surface sand fraction;
  beds      a packed bed's surface: F_s, each class's share, D_sm, the gravel's protrusion;
  study     running it all (the cost first, resumable) and publishing the light results;
  analysis  W*_i against phi_i in Wilcock & Crowe's scaling, the mixture's tau*_rm by the
            project's threshold methods, composition.json's rows and the targets' verdicts;
  figures, page  the page (README.md), composition.json and the pictures;
  commands  `mbs composition`.
"""
