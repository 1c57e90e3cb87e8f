"""`mbs post` believes no run.json value a run could not have written and no log or dump row it
could not have printed: tau* and u* that disagree (tau* 1e300 beside the run's u*), a u* < 0,
a negative length, a step longer than the one asked for or than its times say (dt 1e300), a
class listed twice; a NaN in one thermo row, a dump TIMESTEP beyond LAMMPS's 64-bit steps.
Each gives ok: false with the reason naming the file and the field, never the good run's q*;
`mbs report` leaves such a run out and goes on. A --window reaching past the frames is cut to
them and said."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from mbs.cli import main
from mbs.post import post_run
from mbs.post import synthetic as syn
from mbs.post.synthetic import make_sweep

STEPS = np.arange(40) * syn.DUMP_EVERY


def _edit(path, **changes):
    data = json.loads(path.read_text())
    data.update(changes)
    path.write_text(json.dumps(data))


def _reasons(data) -> str:
    return " | ".join(m["reason"] for m in data["missing"])


@pytest.fixture
def run(run_factory):
    """A run of 40 frames 100 steps apart (dt 1e-5 s) whose record says so: no spin-up, a
    window of 3900 steps, the config's step dt."""
    run = run_factory(spinup_steps=0, total_steps=3900, run_time=3900 * syn.DT,
                      dt_requested=syn.DT)
    assert post_run(run, write=False)["ok"]
    return run


IMPOSSIBLE = {   # run.json changes -> what the reason says
    "tau* 1e300": ({"tau_star": 1e300}, "tau_star 1e+300 and ustar"),
    "u* < 0": ({"ustar": -0.05}, "ustar: -0.05 is not a shear velocity (>= 0)"),
    "u* 1e200": ({"ustar": 1e200}, "ustar: 1e+200 m/s gives no finite Shields number"),
    "a negative length": ({"domain": {"length": -0.05, "dimension": 2}},
                          "domain.length: -0.05 is not a length (> 0)"),
    "dt 1e300": ({"dt": 1e300}, "dt: 1e+300 s is longer than dt_requested 1e-05 s"),
    "dt of other times": ({"dt": 2e-5, "dt_requested": 2e-5},
                          "run_time: 0.039 s is not the 3900 steps of dt = 2e-05 s"),
}


@pytest.mark.parametrize("case", IMPOSSIBLE)
def test_an_impossible_record_is_no_result(run, capsys, case):
    changes, reason = IMPOSSIBLE[case]
    _edit(run / "run.json", **changes)
    assert main(["post", str(run)]) == 1
    err = capsys.readouterr().err
    data = json.loads((run / "summary.json").read_text())
    assert data["ok"] is False and reason in _reasons(data), _reasons(data)
    assert "run.json" in _reasons(data) and "Traceback" not in err
    assert "classes" not in data            # no q* of the good run


def test_a_class_listed_twice_is_refused(run):
    classes = json.loads((run / "run.json").read_text())["classes"]
    _edit(run / "run.json", classes=classes + [dict(classes[-1], type=6)])
    data = post_run(run)
    assert data["ok"] is False
    assert f"classes[5].d: {classes[-1]['d']!r} is classes[4]'s too (a class listed twice)" \
        in _reasons(data), _reasons(data)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    return make_sweep(tmp_path_factory.mktemp("impossible") / "sweep", n_frames=16)


def test_report_leaves_out_a_run_of_other_classes(sweep, tmp_path, capsys):
    """A class listed twice (refused) and a run of another bed's three classes put into the
    sweep (left out): the report is built from the rest, no IndexError."""
    work = tmp_path / "sweep"
    shutil.copytree(sweep, work)
    classes = json.loads((work / "tau_0.1000" / "run.json").read_text())["classes"]
    _edit(work / "tau_0.1000" / "run.json", classes=classes + [dict(classes[0], type=6)])
    shutil.rmtree(work / "tau_0.2000")
    syn.make_run(work / "tau_0.2000", n_per_class=(20, 10, 8), diameters=(1e-3, 2e-3, 3e-3),
                 speeds=(0.05, 0.04, 0.03), n_frames=16, tau_star=0.2)
    assert main(["report", str(work)]) == 1
    err = capsys.readouterr().err
    assert "tau_0.1000: not analysed" in err and "listed twice" in err
    assert "tau_0.2000: not used (its classes, d = 1, 2, 3 mm, are not the sweep's" in err, err
    assert "built from 5 of 7 runs" in err and "Traceback" not in err
    assert (work / "report" / "report.md").is_file()


def test_a_nan_in_one_thermo_row(run):
    """y_b NaN at step 1500: the log's numbers are not used (it moved y_b_rise before)."""
    y_b = np.full(40, 0.006)
    y_b[15] = np.nan
    syn.write_log(run / "log.lammps", [{"Step": STEPS, "Time": STEPS * syn.DT, "y_b": y_b,
                                        "k_s": np.full(40, 0.003)}])
    data = post_run(run)
    assert data["ok"] is False
    assert data["bed"]["y_b_final"] is None and data["bed"]["y_b_rise_window_over_dm"] is None
    assert "log.lammps: the thermo row of step 1500 holds y_b = nan" in _reasons(data)


def test_a_timestep_beyond_int64(run, capsys):
    path = run / "dump.lammpstrj"
    lines = path.read_text().splitlines(keepends=True)
    per_frame = len(lines) // 40
    lines[2 * per_frame + 1] = f"{2 ** 63}\n"
    path.write_text("".join(lines))
    assert main(["post", str(run)]) == 1
    err = capsys.readouterr().err
    assert (f"frame 2 (line {2 * per_frame + 1}): TIMESTEP {2 ** 63} is outside the steps LAMMPS "
            "counts") in err and "Traceback" not in err, err


def test_a_window_past_the_frames_is_cut_and_said(run, capsys):
    assert main(["post", str(run), "--window", "0.01", "1e308"]) == 0
    err = capsys.readouterr().err
    assert ("--window 0.01 1e+308 reaches beyond the run's frames (0 to 0.039 s): the window is "
            "cut to 0.01 to 0.039 s") in err, err
    data = json.loads((run / "summary.json").read_text())
    assert data["window"]["t_end"] == pytest.approx(0.039)
    assert any("reaches beyond" in m for m in data["messages"])
