"""`mbs reproduce --quick` end to end on real LAMMPS: the structure and sanity of its outputs
(not converged physics)."""

import json

import pytest

from mbs_cli import run_mbs

from mbs.studies.gotoh2000.schedule import QUICK


@pytest.mark.slow
def test_quick_reproduction_writes_every_part_with_a_number_or_a_reason(tmp_path):
    out = tmp_path / "repro"
    proc = run_mbs("reproduce", "--quick", "--np", "2", "-o", out, "--publish",
                   tmp_path / "published", timeout=900)
    assert "wrote" in proc.stdout and "REPRODUCTION.md" in proc.stdout

    record = json.loads((out / "reproduction.json").read_text())
    assert record["schedule"] == "quick" and record["converged"] is False
    assert set(record["sweeps"]) == {p.name for p in QUICK.sweeps}
    for name, entry in record["sweeps"].items():
        assert entry["status"] == 0, name
        assert entry["runs"] and all(r["status"] == "finished" for r in entry["runs"])
        assert all(r["wall_time"] > 0 and r["steps"] > 0 for r in entry["runs"])

    text = (out / "REPRODUCTION.md").read_text()
    assert text.startswith("**NOT CONVERGED")
    for finding in ("follows Egiazaroff", "agree with Ashida", "velocity profiles",
                    "exchange layer thickens"):
        line = next(ln for ln in text.splitlines() if finding in ln)
        assert any(f"**{mark}**" in line for mark in ("agreed", "partly", "not"))
    # the ordering of the extreme classes is stated, whichever way it came out
    assert "Ordering" in text

    # the two flow modes side by side: a column each in the findings and the checks against
    # Ashida–Michiue, the calibration's slope and every graded section once per mode
    header = next(ln for ln in text.splitlines() if ln.startswith("| finding"))
    assert "flow rans" in header and "flow loglaw" in header
    done = text.split("## Thresholds and rates against Ashida–Michiue")[1].split("\n## ")[0]
    criteria = [ln for ln in done.splitlines() if ln.startswith("| ") and "criterion" not in ln]
    assert len(criteria) == 7
    for line in criteria:
        assert sum(line.count(f"**{m}**") for m in ("met", "not met", "no data")) == 2, line
    for mode in ("rans", "loglaw"):
        assert f"flow {mode}, alpha_cn = 1.3:" in text and "log-log slope" in text
        assert text.count(f"### flow {mode}") == 5      # Figs. 3-6 and the discussion

    # the rates split at the threshold, per class, with the spread of the two rans beds a shear
    rates = text.split("## Fractional transport rates (Fig. 4)")[1].split("### flow loglaw")[0]
    assert "| class | d_i/d_m | above the threshold | near the threshold |" in rates
    for tau in ("0.03", "0.06", "0.2", "0.6"):
        assert f"| {tau} | 2" in rates
    assert rates.count("| tau_0.") == 8

    # every class of the graded bed has a threshold or the reason it has none, by each method
    for mode in ("rans", "loglaw"):
        thresholds = json.loads((out / "graded" / mode / "report" / "thresholds.json").read_text())
        for method, result in thresholds["methods"].items():
            assert len(result["classes"]) == 5
            for row in result["classes"]:
                value = row["tau_star_ci"]
                assert value["value"] is not None or value["reason"], (mode, method, row["class"])

    # the uniform calibration: q* grows with tau* at the two ends of the sweep, in both modes
    for mode in ("rans", "loglaw"):
        q = []
        for tau in ("0.0500", "0.8000"):
            summary = json.loads((out / f"calibration/{mode}/alpha_1.3/tau_{tau}/summary.json")
                                 .read_text())
            q.append(summary["classes"][0]["q_star"])
        assert q[1] > q[0], mode
    assert (out / "calibration.png").read_bytes()[:4] == b"\x89PNG"

    published = tmp_path / "published"
    assert (published / "REPRODUCTION.md").read_text() == text
    for mode in ("rans", "loglaw"):
        assert (published / "graded" / mode / "report" / "fig4_fractional_transport.png").is_file()
    assert not list(published.rglob("*.lammpstrj")) and not list(published.rglob("*.restart"))

    # the page names the code that made its runs; --page-only writes the same page from them
    assert "runs made by git" in text.split("\n## ")[0]
    (out / "REPRODUCTION.md").unlink()
    # ... and a publish replaces what an older one left (a sweep the schedule no longer has)
    stale = published / "graded" / "old_sweep" / "report" / "report.md"
    stale.parent.mkdir(parents=True)
    stale.write_text("an older schedule's sweep")
    (published / "notes.txt").write_text("not a published file")
    run_mbs("reproduce", "--quick", "-o", out, "--page-only", "--publish", published)
    assert (out / "REPRODUCTION.md").read_text() == text
    assert not (published / "graded" / "old_sweep").exists()
    assert (published / "notes.txt").is_file() and (published / "REPRODUCTION.md").read_text() == text
