"""Corrupt dumps, killed runs and repeated shear stresses give messages and a report built from
the good runs, never a traceback."""

import json
import shutil

import numpy as np
import pytest

from mbs.cli import main
from mbs.post import post_run
from mbs.post.synthetic import make_sweep
from mbs.post.thresholds import fitted_law_threshold, reference_threshold

N_PER = (20, 10, 8, 6, 3)
ATOMS = sum(N_PER)


def _break_dump(run, how):
    path = run / "dump.lammpstrj"
    lines = path.read_text().splitlines(keepends=True)
    target = (ATOMS + 9) + 9 + 5                        # frame 1, its sixth atom row
    if how == "token":
        words = lines[target].split()
        words[3] = "nan?x"
        lines[target] = " ".join(words) + "\n"
    else:
        del lines[target]
    path.write_text("".join(lines))
    return target + 1                                   # 1-based line number


@pytest.mark.parametrize("how", ["token", "deleted line"])
def test_corrupt_dump_is_a_message(run_factory, capsys, how):
    run = run_factory(n_frames=6)
    line = _break_dump(run, how)
    assert main(["post", str(run)]) == 1
    err = capsys.readouterr().err
    data = json.loads((run / "summary.json").read_text())
    assert data["ok"] is False
    reason = " ".join(m["reason"] for m in data["missing"])
    assert "dump.lammpstrj" in reason
    if how == "token":
        assert f"line {line}: not a row of numbers" in reason
    else:
        assert f"frame 1 (line {ATOMS + 10}) has {ATOMS - 1} atom rows, not {ATOMS}" in reason
    assert "could not analyse" in err


def test_atom_count_change_names_the_line(run_factory):
    run = run_factory(n_frames=4)
    path = run / "dump.lammpstrj"
    lines = path.read_text().splitlines(keepends=True)
    per = ATOMS + 9
    frame = lines[per:2 * per]
    frame[3] = f"{ATOMS - 1}\n"
    del frame[-1]
    path.write_text("".join(lines[:per] + frame + lines[2 * per:]))
    data = post_run(run)
    assert any(f"line {per + 4}" in m["reason"] and "atom count" in m["reason"]
               for m in data["missing"])
    assert not any("truncated" in text for text in data["messages"])   # not the cause


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    return make_sweep(tmp_path_factory.mktemp("bad") / "sweep", n_frames=16)


def test_report_builds_from_the_good_runs(sweep, tmp_path, capsys):
    work = tmp_path / "sweep"
    shutil.copytree(sweep, work)
    _break_dump_any(work / "tau_0.1000")
    killed = json.loads((work / "tau_0.2000" / "run.json").read_text())
    (work / "tau_0.2000" / "run.json").write_text(json.dumps(dict(killed, status="running")))
    assert main(["report", str(work)]) == 1
    err = capsys.readouterr().err
    assert "tau_0.1000" in err and "tau_0.2000" in err and "not finished" in err
    assert "built from 5 of 7 runs" in err
    assert (work / "report" / "report.md").is_file()
    th = json.loads((work / "report" / "thresholds.json").read_text())
    assert th["n_runs"] == 5                  # the killed run's partial window is not a result


def _break_dump_any(run):
    path = run / "dump.lammpstrj"
    lines = path.read_text().splitlines(keepends=True)
    lines[30] = "1 2 x y\n"
    path.write_text("".join(lines))


def test_repeated_tau_star_does_not_break_the_fit():
    q = np.array([0.01, 0.011, 0.012])
    for taus in ([0.1, 0.1, 0.1], [0.1, 0.1, 0.1, 0.1]):
        fit = fitted_law_threshold(taus, np.resize(q, len(taus)))
        assert fit.value is None and "all at tau*" in fit.reason
        assert reference_threshold(taus, np.resize(q, len(taus))).value is None
    # replicates at two shear stresses still fit: q*^(2/3) linear through (0.1, 0.2) -> tau_c
    fit = fitted_law_threshold([0.1, 0.1, 0.2, 0.2], [1e-3, 1e-3, 8e-3, 8e-3])
    a = (8e-3 ** (2 / 3) - 1e-3 ** (2 / 3)) / 0.1
    assert fit.value == pytest.approx(0.1 - 1e-3 ** (2 / 3) / a)


@pytest.mark.parametrize("window", [("1.0", "0.5"), ("nan", "1"), ("-1", "1"), ("0", "inf")])
def test_bad_window_leaves_summary_alone(run_factory, capsys, window):
    run = run_factory(n_frames=6)
    assert main(["post", str(run)]) == 0
    before = (run / "summary.json").read_bytes()
    assert main(["post", str(run), "--window", *window]) == 2
    assert "--window" in capsys.readouterr().err
    assert (run / "summary.json").read_bytes() == before


GARBLED = {
    "classes null": ("classes", None, "run.json: classes: null is not a list of classes"),
    "classes of strings": ("classes", ["big"], "run.json: classes: 'big' is not a class"),
    "class d a word": ("classes", [{"d": "big", "n": 3}], "run.json: classes[0].d: 'big'"),
    "tau_star a word": ("tau_star", "abc", "run.json: tau_star: 'abc' is not a number"),
    "dt a list": ("dt", [1], "run.json: dt: [1] is not a number"),
    "domain a number": ("domain", 5, "run.json: domain: 5 is not a table"),
    "material.s a word": ("material", {"s": "x"}, "run.json: material.s: 'x' is not a number"),
}


@pytest.mark.parametrize("case", GARBLED)
def test_a_garbled_run_json_field_is_a_message(run_factory, capsys, case):
    key, value, message = GARBLED[case]
    run = run_factory(n_frames=6)
    info = json.loads((run / "run.json").read_text())
    info[key] = value
    (run / "run.json").write_text(json.dumps(info))
    assert main(["post", str(run)]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    assert json.loads((run / "summary.json").read_text())["ok"] is False


def test_one_garbled_run_does_not_abort_the_report(sweep, tmp_path, capsys):
    work = tmp_path / "sweep"
    shutil.copytree(sweep, work)
    for name, key, value in (("tau_0.1000", "classes", None), ("tau_0.2000", "tau_star", "abc")):
        info = json.loads((work / name / "run.json").read_text())
        (work / name / "run.json").write_text(json.dumps(dict(info, **{key: value})))
    (work / "tau_0.0600" / "summary.json").write_text("{garbled")     # re-analysed
    assert main(["report", str(work)]) == 1
    err = capsys.readouterr().err
    assert "tau_0.1000: not analysed" in err and "classes: null" in err
    assert "tau_0.2000: not analysed" in err and "tau_star: 'abc'" in err
    assert "built from 5 of 7 runs" in err
    assert (work / "report" / "report.md").is_file()
