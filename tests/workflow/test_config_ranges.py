"""Every numeric flow key has a range in config.SCHEMA: a value outside it is refused with the key
and the reason before anything is packed (exit 2), and the extremes inside it run to the end
through `mbs run`. A `--set` value is exactly one TOML value; a config's errors come all at once,
and `mbs pack` does not ask for the run.* keys it never uses."""

import json

import pytest

from mbs.workflow import config

from mbs_cli import QUICK, cli_in_process, run_mbs

C_INT_MAX = 2**31 - 1

# key: (values refused, why the message says so)
REFUSED = {
    "flow.hindrance": ([-0.1, 5.5, 8, 1000], "Richardson-Zaki"),
    "flow.phi_max": ([1, 2, -0.1], "must be in [0, 1) (0: the fix's default"),
    "flow.grid": ([0, 1e-6, 0.6, 1000], "must be in [0.01, 0.5]"),
    "flow.coupling_every": ([0, -3, C_INT_MAX + 1], "steps"),
    "flow.surface_every": ([0, C_INT_MAX + 1], "steps"),
    "flow.turbulence_interval": ([-1, C_INT_MAX + 1], "steps"),
    "flow.depth": ([0, -0.1, 101], "a river's depth"),
    "flow.kappa": ([0, 0.05, 1.5], "von Karman"),
    "flow.ar": ([-1, 31], "log-law constant"),
    "flow.packed_fraction": ([0, 1], "must be in (0, 1) (a solid fraction)"),
    "flow.seed": ([0, C_INT_MAX + 1], "must be in [1, 2147483647]"),
    "material.c_d": ([-0.1, 11], "quadratic drag"),
}


@pytest.mark.parametrize("key", REFUSED)
def test_out_of_range_flow_values_are_refused(key):
    values, why = REFUSED[key]
    for value in values:
        with pytest.raises(config.ConfigError) as err:
            config.load(QUICK, [f"{key}={value!r}"])
        assert err.value.key == key, (value, str(err.value))
        assert why in err.value.reason, (value, err.value.reason)


def test_depth_at_the_roughness_height_is_refused():
    # quick bed: d_m (by area) = (80 1.5^3 + 60 2^3 + 30 3^3) / (80 1.5^2 + 60 2^2 + 30 3^2) mm
    d_m = (80 * 1.5**3 + 60 * 2**3 + 30 * 3**3) / (80 * 1.5**2 + 60 * 2**2 + 30 * 3**2) * 1e-3
    with pytest.raises(config.ConfigError, match=r"flow.depth: 0.002 m is not above .* k_s = "
                                                 f"{d_m:.4g} m"):
        config.load(QUICK, ["flow.depth=0.002"])
    config.load(QUICK, [f"flow.depth={d_m * 1.01!r}"])       # just above: accepted
    n_mean = (80 * 1.5 + 60 * 2 + 30 * 3) / 170 * 1e-3           # roughness = number
    with pytest.raises(config.ConfigError, match=f"k_s = {n_mean:.4g} m"):
        config.load(QUICK, ['flow.roughness="number"', f"flow.depth={n_mean * 0.999!r}"])


def test_a_fluid_grid_beyond_the_fix_cell_limit_is_refused():
    # 0.01 of a 1.5 mm grain over 50 m of depth: 3.3e6 cells, more than the fix's 1e6
    with pytest.raises(config.ConfigError, match="flow.grid: .* 3.33e\\+06 fluid cells"):
        config.load(QUICK, ['flow.fluid="rans"', "flow.grid=0.01", "flow.depth=50"])
    config.load(QUICK, ['flow.fluid="loglaw"', "flow.grid=0.01", "flow.depth=50"])  # no grid


# the hostile values of the issue: refused before packing, exit 2, nothing written
BEFORE_PACKING = {
    "phi_max 1": (["--set", "flow.phi_max=1"], "flow.phi_max"),
    "phi_max 2": (["--set", "flow.phi_max=2"], "flow.phi_max"),
    "grid 1000": (["--set", "flow.grid=1000"], "flow.grid"),
    "grid 1e-6": (["--set", "flow.grid=1e-6"], "flow.grid"),
    "hindrance 1000": (["--set", 'flow.fluid="rans"', "--set", "flow.hindrance=1000"],
                       "flow.hindrance"),
    "depth 0.001": (["--set", "flow.depth=0.001"], "flow.depth"),
    "tau* 1e308": (["--tau-star", "1e308"], "--tau-star"),
    "tau* 101": (["--tau-star", "101"], "--tau-star"),
}


@pytest.mark.parametrize("case", BEFORE_PACKING)
@pytest.mark.parametrize("command", ["run", "sweep"])
def test_refused_before_packing(tmp_path, capsys, case, command):
    args, named = BEFORE_PACKING[case]
    if "--tau-star" not in args:
        args = ["--tau-star", "0.1", *args]
    out = tmp_path / "out"
    code, err = cli_in_process(capsys, command, QUICK, *args, "-o", out)
    assert code == 2, err
    assert named in err and "Traceback" not in err
    assert not out.exists()


# the extremes inside the ranges, in four runs (each run combines keys that do not stack up)
EXTREMES = {
    "loglaw low": ["flow.turbulence_interval=1", "flow.surface_every=1",
                   "flow.packed_fraction=0.01", "flow.kappa=0.1", "flow.ar=0", "flow.seed=1",
                   "flow.depth=0.0023", "material.c_d=0"],
    "loglaw high": [f"flow.turbulence_interval={C_INT_MAX}", f"flow.surface_every={C_INT_MAX}",
                    "flow.packed_fraction=0.99", "flow.kappa=1", "flow.ar=30",
                    f"flow.seed={C_INT_MAX}", "flow.depth=100", "material.c_d=10"],
    "rans low": ['flow.fluid="rans"', "flow.phi_max=0", "flow.grid=0.01", "flow.coupling_every=1",
                 "flow.hindrance=0", "flow.kappa=0.1", "flow.depth=0.0023"],
    # hindrance at its top, 5, makes the drag in the bed's densest cells a dashpot too stiff for
    # the quick bed's step: refused by the fix (the next test); 3.1 is Richardson-Zaki's
    "rans high": ['flow.fluid="rans"', "flow.phi_max=0.99", "flow.grid=0.5",
                  f"flow.coupling_every={C_INT_MAX}", "flow.hindrance=3.1", "flow.kappa=1",
                  "flow.depth=100"],
}
TINY = ["run.spinup_time=0", "run.run_time=0.002", "run.dump_time=0.001",
        "run.restart_time=0.002"]


@pytest.mark.parametrize("case", EXTREMES)
def test_extremes_run_to_the_end(tmp_path, quick_bed, case):
    sets = [a for s in [*EXTREMES[case], *TINY] for a in ("--set", s)]
    out = tmp_path / "run"
    proc = run_mbs("run", QUICK, "--tau-star", "0.1", *sets, "--bed", quick_bed, "-o", out,
                   check=False, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "finished", (proc.stdout[-2000:], proc.stderr[-2000:])
    # a flow only 0.77 largest diameters deep is outside the model: said, exit 1
    shallow = "flow.depth=0.0023" in EXTREMES[case]
    assert proc.returncode == (1 if shallow else 0), proc.stdout + proc.stderr
    assert any("shallower than 10 largest diameters" in r
               for r in record["validity_reasons"]) == shallow


def test_a_drag_too_stiff_for_the_step_stops_the_run_naming_it(tmp_path, quick_bed):
    """hindrance 5: the smallest grain's drag in the bed's densest cell relaxes faster than the
    step can follow, and the fix stops the run before the grains blow up (exit 1, the run failed
    with the fix's line naming hindrance and the steps)."""
    sets = [a for s in ['flow.fluid="rans"', "flow.hindrance=5", *TINY] for a in ("--set", s)]
    out = tmp_path / "run"
    proc = run_mbs("run", QUICK, "--tau-star", "0.1", *sets, "--bed", quick_bed, "-o", out,
                   check=False, timeout=120)
    record = json.loads((out / "run.json").read_text())
    assert proc.returncode == 1 and record["status"] == "failed"
    assert "fix mbs_flow hindrance 5: the drag of the smallest grain" in record["error"]
    assert "stable time step is" in record["error"] and "Lost atoms" not in record["error"]


@pytest.mark.parametrize("value", ["2e-5\n[flow]\nseed=5", "2e-5\nseed = 5", "2e-5 \r\n x = 1"])
def test_a_set_value_is_one_toml_value(tmp_path, capsys, value):
    out = tmp_path / "out"
    code, err = cli_in_process(capsys, "run", QUICK, "--tau-star", "0.1", "--set", f"contacts.dt={value}",
                     "-o", out)
    assert code == 2 and "contacts.dt" in err and "one TOML value" in err, err
    assert not out.exists()
    # one value, even a table or an array, is taken as it is
    assert config.parse_override("bed.classes=[{d=3e-3,n=30}]")[2] == [{"d": 3e-3, "n": 30}]
    assert config.parse_override("contacts.mode=paper")[2] == "paper"


SIEVE_CONFIG = """
[grading]
d = [1.0e-3, 2.0e-3, 3.0e-3, 4.0e-3]
percent_finer = [0, 30, 80, 100]
n_grains = 120

[domain]
length = 0.03

[contacts]
mode = "hooke_history"
constants_dt = 2.0e-4
"""


def test_every_error_of_a_config_at_once(tmp_path, capsys):
    path = tmp_path / "sieve.toml"
    path.write_text(SIEVE_CONFIG + "dt_policy = \"ignore\"\n\n[flow]\nhindrance = 20\n")
    with pytest.raises(config.ConfigError) as err:
        config.load(path)
    found = {e.key: e.reason for e in err.value.errors}
    assert set(found) == {"contacts.dt", "contacts.dt_policy", "flow.hindrance",
                          "run.spinup_time", "run.run_time", "run.dump_time"}
    assert all(e.source == str(path) for e in err.value.errors)
    assert found["contacts.dt"] == "missing (required)"
    # the first error is the exception's own (as a single error is)
    assert (err.value.key, err.value.reason) == ("contacts.dt", "missing (required)")
    code, text = cli_in_process(capsys, "run", path, "--tau-star", "0.1", "-o", tmp_path / "out")
    assert code == 2
    lines = text.strip().splitlines()
    assert len(lines) == 6 and all(line.startswith(f"mbs run: error: {path}: ") for line in lines)


def test_pack_needs_no_run_keys(tmp_path):
    """The sieve curve above: classes at sqrt(1 x 2), sqrt(2 x 3), sqrt(3 x 4) mm holding 30, 50
    and 20 % of the mass, by area in 2-D n_i ~ p_i / d_i^2: 15 : 8.33 : 1.67 of 120 grains."""
    path = tmp_path / "sieve.toml"
    path.write_text(SIEVE_CONFIG + "dt = 2.0e-5\n")
    with pytest.raises(config.ConfigError) as err:          # a run needs them ...
        config.load(path)
    assert {e.key for e in err.value.errors} == {"run.spinup_time", "run.run_time",
                                                 "run.dump_time"}
    cfg = config.load(path, unused=("run",))                 # ... packing does not
    assert [c["n"] for c in cfg["bed"]["classes"]] == [72, 40, 8]
    out = tmp_path / "pack"
    run_mbs("pack", path, "-o", out, timeout=120)
    record = json.loads((out / "pack.json").read_text())
    assert record["status"] == "finished" and "spinup_time" not in record["config"]["run"]
