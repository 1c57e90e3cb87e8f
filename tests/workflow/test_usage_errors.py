"""Bad arguments are refused before anything is packed: a message naming the argument, exit 2,
no traceback, no directory written."""

import pytest

from mbs.workflow.sweep import parse_tau_stars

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
