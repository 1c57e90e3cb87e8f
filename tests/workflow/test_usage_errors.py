"""Bad arguments are refused before anything is packed: a message naming the argument, exit 2,
no traceback, no directory written."""

import math

import pytest

from mbs.io.rundir import SweepDir
from mbs.workflow import arguments
from mbs.workflow.arguments import tau_stars as parse_tau_stars

from mbs_cli import QUICK, cli_in_process


CASES = {
    "ranks per run 0": (["sweep", "--tau-star", "0.1", "--ranks-per-run", "0"], "--ranks-per-run"),
    "np 0 sweep": (["sweep", "--tau-star", "0.1", "--np", "0"], "--np"),
    "np 0 run": (["run", "--tau-star", "0.1", "--np", "0"], "--np"),
    "np -2 run": (["run", "--tau-star", "0.1", "--np", "-2"], "--np"),
    "tau nan": (["run", "--tau-star", "nan"], "--tau-star"),
    "tau inf": (["run", "--tau-star", "inf"], "--tau-star"),
    "range nan": (["sweep", "--tau-star", "nan:1:3"], "--tau-star"),
    "range Infinity": (["sweep", "--tau-star", "0.1:Infinity:3"], "--tau-star"),
    "range repeats": (["sweep", "--tau-star", "0.1:0.1:3"], "repeated"),
    "list inf": (["sweep", "--tau-star", "0.1,inf"], "--tau-star"),
    "names collide range": (["sweep", "--tau-star", "0.0001:0.0005:5"], "share the run directory"),
    "names collide list": (["sweep", "--tau-star", "0.1,0.10000001"], "share the run directory"),
    "huge flow seed": (["run", "--tau-star", "0.1", "--set", "flow.seed=99999999999999999999"],
                       "flow.seed"),
    "huge packing seed": (["sweep", "--tau-star", "0.1", "--set", "packing.seed=2147483648"],
                          "packing.seed"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_refused_before_packing(tmp_path, capsys, case):
    args, named = CASES[case]
    out = tmp_path / "out"
    code, err = cli_in_process(capsys, args[0], QUICK, *args[1:], "-o", out)
    assert code == 2, err
    assert named in err
    assert not out.exists()


def test_range_form_passes_the_list_checks():
    assert parse_tau_stars("0.1:0.4:3") == [0.1, 0.2, 0.4]
    assert parse_tau_stars("0.05") == [0.05]
    with pytest.raises(ValueError, match="repeated"):
        parse_tau_stars("0.1,0.2,0.1")


@pytest.mark.parametrize("extra", [[], ["--page-only"], ["--estimate"]])
def test_reproduce_refuses_a_file_as_its_folder(tmp_path, capsys, extra):
    target = tmp_path / "FILE"
    target.write_text("kept\n")
    code, err = cli_in_process(capsys, "reproduce", "--quick", *extra, "-o", target)
    assert code == 2 and f"-o {target}: a file is in the way" in err, err
    assert target.read_text() == "kept\n"


@pytest.mark.parametrize("np", ["0", "-1"])
def test_reproduce_np_below_one_is_refused_before_its_output(tmp_path, capsys, np):
    out = tmp_path / "out"
    code, err = cli_in_process(capsys, "reproduce", "--quick", "--np", np, "-o", out)
    assert (code, err) == (2, f"mbs reproduce: error: --np must be >= 1, got {np}\n")
    assert not out.exists()


# every command that takes them reads --tau-star, --np and --ranks-per-run through one parser
# (mbs.workflow.arguments): the same value is refused the same way, before any config is read
TAU_COMMANDS = {"run": ["run", QUICK], "sweep": ["sweep", QUICK],
                "sorting": ["sorting", "vertical"]}
NP_COMMANDS = {**TAU_COMMANDS, "reproduce": ["reproduce", "--quick"]}
HOSTILE_TAU = {"nan": "not a number", "inf": "not a number", "-inf": "not a number",
               "abc": "not a number", "1_0": "not a number", "\u0663": "not a number",
               "0x1p-3": "not a number", "-1": "must be a number in [0, 100]",
               "1e308": "must be a number in [0, 100]", "1e-400": "below the smallest float",
               "1e400": "beyond the largest float"}
HOSTILE_NP = {"0": "must be >= 1", "-3": "must be >= 1", "abc": "not an integer",
              "1_0": "not an integer", "2.0": "not an integer", "1e3": "not an integer",
              "99999999999999999999": "must be at most"}


@pytest.mark.parametrize("command", TAU_COMMANDS)
@pytest.mark.parametrize("value", HOSTILE_TAU)
def test_every_command_refuses_the_same_tau_star(tmp_path, capsys, command, value):
    out = tmp_path / "out"
    code, err = cli_in_process(capsys, *TAU_COMMANDS[command], f"--tau-star={value}", "-o", out)
    assert code == 2, err
    assert err.startswith(f"mbs {TAU_COMMANDS[command][0]}: error: --tau-star")
    assert HOSTILE_TAU[value] in err and len(err.splitlines()) == 1, err
    assert not out.exists()


@pytest.mark.parametrize("command", ["sweep", "sorting"])
@pytest.mark.parametrize("value", ["0.1,0.1", "0.1,0.2,0.1", "0.1,", "0.1:0.1:3", "0.1:1:1_0"])
def test_every_list_of_tau_stars_is_checked_alike(tmp_path, capsys, command, value):
    out = tmp_path / "out"
    code, err = cli_in_process(capsys, *TAU_COMMANDS[command], f"--tau-star={value}", "-o", out)
    assert code == 2 and "--tau-star" in err and len(err.splitlines()) == 1, err
    assert not out.exists()


@pytest.mark.parametrize("command", NP_COMMANDS)
@pytest.mark.parametrize("value", HOSTILE_NP)
def test_every_command_refuses_the_same_rank_count(tmp_path, capsys, command, value):
    out = tmp_path / "out"
    tau = [] if command == "reproduce" else ["--tau-star", "0.1"]
    code, err = cli_in_process(capsys, *NP_COMMANDS[command], *tau, f"--np={value}", "-o", out)
    assert code == 2, err
    assert err.startswith(f"mbs {NP_COMMANDS[command][0]}: error: --np")
    assert HOSTILE_NP[value] in err and len(err.splitlines()) == 1, err
    assert not out.exists()


def test_a_local_rank_count_is_bounded_by_the_cores(tmp_path, capsys):
    cores = arguments.usable_cores()
    too_many = str(arguments.MAX_RANKS_PER_CORE * cores + 1)
    for command in NP_COMMANDS:
        tau = [] if command == "reproduce" else ["--tau-star", "0.1"]
        code, err = cli_in_process(capsys, *NP_COMMANDS[command], *tau, "--np", too_many,
                                   "-o", tmp_path / "out")
        assert code == 2 and f"--np {too_many}: more than 4 MPI ranks a core" in err, err
    assert not (tmp_path / "out").exists()


def test_minus_zero_is_zero_and_spelled_as_zero():
    """-0 is read as 0: its run directory is tau_0.0000, never tau_-0.0000."""
    value = arguments.tau_star("-0")
    assert math.copysign(1.0, value) == 1.0
    assert SweepDir.run_name(value) == "tau_0.0000"
    assert arguments.tau_stars("-0,0.1") == [0.0, 0.1]
    assert SweepDir.run_name(arguments.tau_stars("-0.0,0.1")[0]) == "tau_0.0000"
    with pytest.raises(ValueError, match="repeated"):
        arguments.tau_stars("0,-0")
    assert arguments.number("+2", "--x") == 2.0 and arguments.number(".5e1", "--x") == 5.0


@pytest.mark.parametrize("value", ["1_000", "١٠", " 2", "2 ", "+"])
def test_replicates_and_seeds_take_plain_integers(tmp_path, capsys, value):
    code, err = cli_in_process(capsys, "sweep", QUICK, "--tau-star", "0.1", "--replicates",
                               value, "-o", tmp_path / "out")
    assert code == 2 and "--replicates" in err and "not an integer" in err, err
    if value.strip() == value:          # a list of seeds may have blanks around its parts
        code, err = cli_in_process(capsys, "pack", QUICK, "--seeds", value, "-o",
                                   tmp_path / "out")
        assert code == 2 and "--seeds" in err, err
    assert not (tmp_path / "out").exists()
