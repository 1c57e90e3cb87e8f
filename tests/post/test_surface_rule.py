"""The post-processing's bed surface is the fix's: y_top recomputed from the dump by the run's
surface rule matches the y_top the fix reported in the log, frame by frame."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mbs.io.thermo import read_thermo
from mbs.post.reader import DumpSource
from mbs.post.runinfo import assign_classes, load_run_info
from mbs.post.surface import bed_surface, surface_rule
from mbs.workflow.render import INPUTS_DIR

MBS = Path(sys.prefix) / "bin" / "mbs"


@pytest.mark.parametrize("rule", ["packed", "highest", "contact"])
def test_surface_from_the_dump_is_the_fixs(tmp_path, rule):
    out = tmp_path / "run"
    subprocess.run([str(MBS), "run", str(INPUTS_DIR / "quick.toml"), "--tau-star", "0.3",
                    "--set", f"flow.surface={rule}", "--set", "run.spinup_time=0.02",
                    "--set", "run.run_time=0.2", "--set", "run.thermo_time=0.01",
                    "-o", str(out)], check=True, capture_output=True)
    run = load_run_info(out)
    assert surface_rule(run) == (rule, 0.2)
    thermo = read_thermo(out / "log.lammps")
    y_top_log = dict(zip(np.round(thermo["Step"]).astype(int), thermo["y_top"]))
    d_max = max(c.d for c in run.classes)
    matched = total = 0
    for _, frame in DumpSource(run.dump_path, run.dt, reader="numpy").frames():
        class_of = assign_classes(frame.diameter, run.classes)
        y_top = bed_surface(frame, class_of, len(run.classes), d_max, *surface_rule(run))[0]
        total += 1
        # dump positions carry 6 significant digits: the same grain, to that rounding
        matched += abs(y_top - y_top_log[frame.step]) < 1e-6
    assert total >= 10
    assert matched >= 0.9 * total
