"""Every number of a config has a physical range, stated in `mbs keys`; the quantities derived from
several keys (steps, bottom grains, neighbour bins, memory) are checked too. A value outside
them, a grading that cannot be met, a scalar where a table belongs and a key name or path made
to forge a line are each refused in one line per problem naming the key, exit 2, before
anything is written."""

import re

import pytest

from mbs.workflow import config
from mbs.workflow.bed.box import neighbour_bins, resolve

from mbs_cli import QUICK, cli_in_process, run_mbs

QUICK_3D = QUICK.with_name("quick3d.toml")


def test_every_number_has_a_range_in_mbs_keys():
    table = config.keys_markdown()
    keys = [(f"{s}.{n}", k) for s, keys in config.SCHEMA.items() for n, k in keys.items()]
    keys += [(f"bed.classes[].{n}", k) for n, k in config.CLASS_KEYS.items()]
    numeric = [(dotted, k) for dotted, k in keys if k.kind in (int, float)]
    assert len(numeric) > 40
    for dotted, key in numeric:
        interval = getattr(key.check, "interval", None)
        assert interval, f"{dotted} has no range"
        row = next(line for line in table.splitlines() if line.startswith(f"| `{dotted}` |"))
        assert row.endswith(f"; {interval} |") and re.search(r"(^|0 or )in [\[(]|2 or 3",
                                                            interval), row


# the values: each refused by its key's range, before anything is packed
EXTREMES = {
    "run.run_time=1e308": "run.run_time", "run.spinup_time=1e308": "run.spinup_time",
    "domain.length=1e308": "domain.length", "packing.max_time=1e308": "packing.max_time",
    "contacts.dt=5e-324": "contacts.dt", "contacts.constants_dt=1e308": "contacts.constants_dt",
    "material.rho=1e308": "material.rho", "material.s=1e308": "material.s",
    "contacts.tangential_damping=1e308": "contacts.tangential_damping",
    "domain.height=1e308": "domain.height", "material.mu=1e308": "material.mu",
    "domain.bottom_d=1e308": "domain.bottom_d",
    "bed.classes=[{d=1e-300,n=5},{d=3e-3,n=5}]": "bed.classes[0].d",
    "bed.classes=[{d=1e-3,n=99999999999}]": "bed.classes[0].n",
    "material.nu=-0.5": "material.nu", "material.c_m=1e308": "material.c_m",
    "material.alpha_cn=1e308": "material.alpha_cn", "packing.ke_tolerance=1e308":
    "packing.ke_tolerance", "packing.settle_speed=1e308": "packing.settle_speed",
    "packing.sorted_factor=1e308": "packing.sorted_factor", "packing.loose_fraction=0.9":
    "packing.loose_fraction", "run.replicates=2147483648": "run.replicates",
}


@pytest.mark.parametrize("command", ["pack", "run", "sweep"])
@pytest.mark.parametrize("value", EXTREMES)
def test_extreme_values_are_refused_by_their_range(tmp_path, capsys, command, value):
    out = tmp_path / "out"
    tau = [] if command == "pack" else ["--tau-star", "0.1"]
    code, err = cli_in_process(capsys, command, QUICK, *tau, "--set", value, "-o", out)
    assert code == 2, err
    assert re.search(rf": {re.escape(EXTREMES[value])}: must be (0 or )?in [\[(]", err), err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert not out.exists()


# quantities derived from several keys, each inside its range: (sets, key, reason)
DERIVED = {
    "run steps": (["run.run_time=1e5"], "run.run_time",
                  "5000100000 steps (total) at dt = 2e-05 s, beyond a C int"),
    "check steps": (["contacts.dt=1e-9", "packing.check_time=3", "packing.max_time=3"],
                    "packing.check_time",
                    "3000000000 check steps at dt = 1e-09 s, beyond a C int"),
    "bottom grains": (["domain.length=100", "domain.width=100"], "domain.bottom_d",
                      "a bottom layer of 2059525924 grains"),
    "bins": (["domain.height=100", "domain.width=1"], "domain.height",
             "neighbour bins of LAMMPS"),
    "memory": (["bed.classes=[{d=1.5e-3,n=9000000}]", "domain.length=100",
                "domain.width=10"], "bed.classes", "9000000 grains and 444468889 bottom grains "
                                                      "need about 1626.06 GiB"),
    "one bottom grain": (["domain.bottom_d=0.02"], "domain.bottom_d",
                         "fewer than two bottom grains a period"),
    "3-D placement": (["packing.loose_fraction=0.45"], "packing.loose_fraction",
                      "a random placement of spheres jams"),
    "replicate seeds": (["packing.seed=2147483000", "run.replicates=1000"], "packing.seed",
                        "the last replicate's seed is beyond 2147483647"),
}


@pytest.mark.parametrize("case", DERIVED)
def test_derived_quantities_are_checked_before_anything_is_written(tmp_path, capsys, case):
    sets, key, reason = DERIVED[case]
    out = tmp_path / "out"
    args = [a for s in sets for a in ("--set", s)]
    code, err = cli_in_process(capsys, "run", QUICK_3D, "--tau-star", "0.1", *args, "-o", out)
    assert code == 2, err
    assert f": {key}: " in err and reason in err, err
    assert "Traceback" not in err and not out.exists()


def test_a_tall_box_within_the_bins_passes():
    """The Table-1 bed in a 100 m tall box: 6e7 neighbour bins, below the 1e8 refused."""
    bed = resolve(config.load(QUICK.with_name("paper_table1.toml"), ["domain.height=100"]))
    assert 5e7 < neighbour_bins(bed) < 1e8


@pytest.mark.parametrize("text", ["grading = 5", "grading = [1, 2]", 'grading = "lognormal"'])
def test_a_scalar_where_the_grading_table_belongs_is_one_line(tmp_path, capsys, text):
    path = tmp_path / "scalar.toml"
    path.write_text(text + "\n" + QUICK.read_text())
    code, err = cli_in_process(capsys, "pack", path, "-o", tmp_path / "out")
    assert code == 2, err
    assert err == f"mbs pack: error: {path}: grading: expected a table [grading], got " \
                  f"{text.split(' = ')[1].replace(chr(34), chr(39))}\n"
    assert not (tmp_path / "out").exists()


LOGNORMAL = """
[bed]
name = "lognormal"

[grading]
d16 = 1.0e-3
d50 = 1.5e-3
d84 = 2.25e-3
n_classes = {n_classes}
n_grains = {n_grains}

[domain]
length = 0.05

[contacts]
dt = 1.0e-5
dt_policy = "shorten"
"""


@pytest.mark.parametrize("n_classes, n_grains, key, reason", [
    (400, 170, "grading.n_classes", "must be 0 or in [1, 100]"),
    (100000, 170, "grading.n_classes", "must be 0 or in [1, 100]"),
    (100, 80, "grading.n_classes", "100 classes cannot each hold a grain of "
                                   "grading.n_grains = 80"),
    (40, 170, "grading.n_grains", "170 grains give class 32 (3.02 mm, 0.00244 of the grains by "
                                  "number) 0.41 of a grain: 9 of the 40 classes cannot be met; "
                                  "give at least 8783 grains or fewer classes"),
])
def test_a_grading_that_cannot_be_met_is_refused(tmp_path, n_classes, n_grains, key, reason):
    path = tmp_path / "lognormal.toml"
    path.write_text(LOGNORMAL.format(n_classes=n_classes, n_grains=n_grains))
    proc = run_mbs("pack", path, "-o", tmp_path / "out", check=False, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert f"{path}: {key}: {reason}" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_the_least_grains_a_grading_asks_for_meet_it(tmp_path):
    """The count the refusal names gives every class at least half a grain: the classes sum to
    it, each rounded to the nearest grain."""
    path = tmp_path / "lognormal.toml"
    path.write_text(LOGNORMAL.format(n_classes=40, n_grains=8783) + "[run]\nspinup_time = 0\n"
                    "run_time = 0.1\ndump_time = 0.01\n")
    cfg = config.load(path)
    counts = [c["n"] for c in cfg["bed"]["classes"]]
    assert len(counts) == 40 and min(counts) >= 1 and sum(counts) == 8783
    path.write_text(LOGNORMAL.format(n_classes=40, n_grains=8782))
    with pytest.raises(config.ConfigError, match="grading.n_grains: 8782 grains give class 40 .* 0.5 of a grain"):
        config.load(path, unused=("run",))


@pytest.mark.parametrize("sieves, key", [
    ("[1e-300, 1e-3]", "grading.d[0]"), ("[1e-3, 1e308]", "grading.d[1]"),
    ("[" + ", ".join(f"{1e-3 * (1 + i / 100)!r}" for i in range(102)) + "]", "grading.d"),
])
def test_sieve_sizes_have_the_diameters_range(tmp_path, sieves, key):
    path = tmp_path / "sieves.toml"
    path.write_text(f"[grading]\nd = {sieves}\npercent_finer = [0, 100]\nn_grains = 10\n\n"
                    "[domain]\nlength = 0.05\n\n[contacts]\ndt = 1.0e-5\n")
    with pytest.raises(config.ConfigError) as err:
        config.load(path, unused=("run",))
    assert err.value.key == key, str(err.value)


FORGED = "mbs pack: error: FAKE"


@pytest.mark.parametrize("where", ["section", "key", "class key", "override"])
def test_names_cannot_forge_a_line(tmp_path, capsys, where):
    name = f'"x\\n{FORGED}"'
    text = QUICK.read_text()
    args = []
    if where == "section":
        text += f"\n[{name}]\na = 1\n"
    elif where == "key":
        text = text.replace("[domain]", f"[domain]\n{name} = 1")
    elif where == "class key":
        text = text.replace("{ d = 1.5e-3, n = 80 }", f"{{ d = 1.5e-3, n = 80, {name} = 1 }}")
    else:
        args = ["--set", f"domain.x\n{FORGED}=1"]
    path = tmp_path / "forged.toml"
    path.write_text(text)
    code, err = cli_in_process(capsys, "pack", path, *args, "-o", tmp_path / "out")
    assert code == 2
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"mbs pack: error: {path}"), err
    assert "'x\\nmbs pack: error: FAKE'" in lines[0] or "x\\nmbs pack" in lines[0], err
    assert not (tmp_path / "out").exists()


def test_a_missing_config_path_cannot_forge_a_line(tmp_path, capsys):
    path = tmp_path / f"none\n{FORGED}.toml"
    code, err = cli_in_process(capsys, "pack", path, "-o", tmp_path / "out")
    assert code == 2
    assert err.count("\n") == 1 and re.fullmatch(
        r"mbs pack: error: '.*none\\nmbs pack: error: FAKE.toml': -: file not found\n", err), err
