"""Analysis choices of the post-processing (not physics: the physics lives in mbs.physics).

Each number here is a definition the results depend on; docs/post.md states them.
"""

from __future__ import annotations

# --- profiles (model.md s7, Fig. 5) ---
PROFILE_BIN_WIDTH_DM = 0.5      # bin height in units of d_m
PROFILE_TOP_DM = 10.0           # profiles reach this far above the initial bed level (units of d_m)

# --- exchange layer (model.md s7, Fig. 6) ---
# The grain velocity "dies out" where the area-weighted mean streamwise grain velocity falls
# below this fraction of sqrt((s-1) g d_m). A cut-off fixed in units of the mixture's grain
# velocity scale (not of u*) keeps the definition the same at every tau* of a sweep.
EXCHANGE_CUTOFF_FRACTION = 0.01
# summary.json notes when the flow's bed level (the fix's surface band, model.md s5) sits this far
# (units of d_m) above the initial bed level on average over the window
FLOW_BED_RISE_NOTE_DM = 0.5

# --- steady window and its statistics ---
MIN_WINDOW_FRAMES = 16          # fewer frames in the steady window: no mean is reported
MIN_BLOCKS = 8                  # block averaging uses levels with at least this many blocks
MSER_BATCH = 5                  # MSER-5: the truncation rule works on means of 5 frames
STEADY_RELATIVE_DRIFT = 0.25    # a linear trend may change the mean by this fraction over the window ...
STEADY_DRIFT_SIGMAS = 3.0       # ... or by this many of its standard errors

# --- thresholds (model.md s7, Fig. 3) ---
REFERENCE_W_STAR = 0.002        # Parker / Wilcock reference transport rate W*_i = q*_i / tau*_i^1.5
MIN_FIT_POINTS = 3              # transport-law fit needs this many runs with q* > 0
BOOTSTRAP_DRAWS = 1000          # resamples of the replicates for a threshold's interval
BOOTSTRAP_LEVEL = 0.95          # central interval of the resampled thresholds
BOOTSTRAP_SEED = 12345          # fixed: the same sweep gives the same interval
# detection limit of a run, the smallest q* it tells from zero: the larger of this many block
# standard errors (the rate's noise) and the rate of one grain of the class stepping one of its own
# diameters in the window (a smaller mean rate is no grain moving, only the bed's jiggle)
DETECTION_SIGMAS = 2.0
DETECTION_STEP_DIAMETERS = 1.0

# --- dump checks (mbs.post.integrity) ---
# no grain of a bed moves faster than this many times the flow's surface velocity U(h) (or, in a
# still flow, the largest grain's settling velocity): a faster one is a corrupt or exploded frame
SPEED_LIMIT_FACTOR = 10.0

# --- class assignment ---
DIAMETER_TOLERANCE = 0.02       # a grain belongs to a class if |d/d_i - 1| < this

# --- run.json believed ---
# relative agreement of the numbers a run records twice (u* and tau*, the spin-up and the window
# and their steps x dt): the deck spells u* to 8 digits (5e-9 of it; the committed runs agree to
# 3e-8), a time is steps x dt to round-off; a record outside it was not written by a run
RECORD_AGREEMENT = 1e-6

# --- composition by depth and over time (post/composition.py) ---
COMPOSITION_MIN_FRAMES = 20     # a run is analysed for sorting from this many frames ...
COMPOSITION_MIN_SECONDS = 1.0   # ... over at least this much simulated time
COMPOSITION_FINAL_FRACTION = 0.1  # "final" values: the mean over this last fraction of frames
# the sorting's depth: the lowest bin where a class's share changed by more than this (absolute)
SORTING_SHARE_CHANGE = 0.05
SORTING_SMOOTH_FRAMES = 10      # running mean of a surface series before its half time is read
