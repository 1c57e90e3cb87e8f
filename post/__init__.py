"""Post-processing of fractional transport: dump and log readers, per-class
transport rates, steady windows, profiles, exchange layer, thresholds, reference formulas,
figures and reports. `mbs post RUN_DIR`, `mbs report SWEEP_DIR`."""

from .base import FrameAnalysis, run_together
from mbs.io.dump import DumpError, scan_dump
from .exchange import exchange_layer_thickness
from mbs.io.thermo import read_thermo
from .profiles import ClassProfiles
from .reader import DumpSource
from .runinfo import RunInfo, load_run_info
from .steady import block_average, find_steady_window
from .summary import post_run
from .surface import BedSurface
from .transport import ClassTransport

__all__ = ["FrameAnalysis", "run_together", "DumpError", "scan_dump", "exchange_layer_thickness",
           "read_thermo", "ClassProfiles", "DumpSource", "RunInfo", "load_run_info",
           "block_average", "find_steady_window", "post_run", "BedSurface", "ClassTransport"]
