"""Each bad config is reported with the file, the key and the reason, before anything runs."""

import pytest

from mbs.workflow import config
from mbs.workflow.render import INPUTS_DIR

from mbs_cli import QUICK, run_mbs

GOOD = QUICK.read_text()


def _write(tmp_path, text):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return path


BAD = {
    "unknown key": (GOOD.replace("[domain]", "[domain]\nlenght = 0.03"),
                    "domain.lenght", "unknown key"),
    "unknown section": (GOOD + "\n[pump]\npower = 1\n", "pump", "unknown section"),
    "wrong type": (GOOD.replace("length = 0.030", 'length = "30 mm"'),
                   "domain.length", "expected a number, got str"),
    "negative diameter": (GOOD.replace("{ d = 1.5e-3, n = 80 }", "{ d = -1.5e-3, n = 80 }"),
                          "bed.classes[0].d", "must be in [1e-05, 1]"),
    "count zero": (GOOD.replace("{ d = 2.0e-3, n = 60 }", "{ d = 2.0e-3, n = 0 }"),
                   "bed.classes[1].n", "must be in [1, 10000000]"),
    "count not integer": (GOOD.replace("{ d = 2.0e-3, n = 60 }", "{ d = 2.0e-3, n = 60.5 }"),
                          "bed.classes[1].n", "expected an integer"),
    "unknown mode": (GOOD.replace('mode = "hooke_history"', 'mode = "hertz"'),
                     "contacts.mode", "unknown value 'hertz'"),
    "unknown dt policy": (GOOD.replace('dt_policy = "refuse"', 'dt_policy = "ignore"'),
                          "contacts.dt_policy", "unknown value 'ignore'"),
    "classes not ascending": (GOOD.replace("{ d = 3.0e-3, n = 30 }", "{ d = 1.0e-3, n = 30 }"),
                              "bed.classes[2].d", "strictly ascending"),
    "missing dt": (GOOD.replace("dt = 2.0e-5\n", ""), "contacts.dt", "missing"),
    "not toml": ("[bed\nclasses = 1", "-", "not valid TOML"),
}


@pytest.mark.parametrize("case", BAD, ids=list(BAD))
def test_bad_config_names_file_key_and_reason(tmp_path, case):
    text, key, reason = BAD[case]
    path = _write(tmp_path, text)
    with pytest.raises(config.ConfigError) as err:
        config.load(path)
    assert err.value.source == str(path)
    assert err.value.key == key
    assert reason in err.value.reason
    assert str(err.value).startswith(f"{path}: {key}: ")


def test_the_command_reports_a_bad_config_and_runs_nothing(tmp_path):
    path = _write(tmp_path, BAD["count zero"][0])
    out = tmp_path / "out"
    proc = run_mbs("sweep", path, "--tau-star", "0.1,0.2", "-o", out, check=False)
    assert proc.returncode == 2
    assert f"{path}: bed.classes[1].n: must be in [1, 10000000] (a bed packs on one rank at ~25 " \
        "ms a grain), got 0" in proc.stderr
    assert not out.exists()


def test_the_command_refuses_an_unstable_step_before_packing(tmp_path):
    out = tmp_path / "out"
    proc = run_mbs("run", INPUTS_DIR / "paper_table1.toml", "--set", "contacts.mode=paper",
                   "--tau-star", "0.1", "-o", out, check=False)
    assert proc.returncode == 2
    assert "class 1 (0.35 mm) - class 1 (0.35 mm)" in proc.stderr
    # two-body tangential dashpot bound 7.66e-8 s, / network factor 3 (2-D), x 0.8 margin
    assert "largest stable dt is 2e-08 s" in proc.stderr
    assert not out.exists()


def test_overrides_are_validated_like_the_file():
    with pytest.raises(config.ConfigError, match=r"contacts.dt: must be in \[1e-09, 0.01\]"):
        config.load(QUICK, ["contacts.dt=-1e-5"])
    cfg = config.load(QUICK, ["contacts.mode=scaled", "packing.seed=3"])
    assert cfg["contacts"]["mode"] == "scaled" and cfg["packing"]["seed"] == 3


@pytest.mark.parametrize("path", sorted(INPUTS_DIR.glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_configs_validate(path):
    cfg = config.load(path)
    assert cfg["bed"]["name"] == path.stem


def test_table1_reproduces_the_papers_fractions_and_mean_diameter():
    cfg = config.load(INPUTS_DIR / "paper_table1.toml")
    table = config.class_table(cfg)
    assert sum(c["n"] for c in table) == 870
    assert [round(c["f0"], 4) for c in table] == [0.0448, 0.0967, 0.2638, 0.3577, 0.2371]
    assert config.mean_diameter(cfg) == pytest.approx(2.48e-3, abs=5e-6)
