"""A sweep refused for its output directory leaves that directory as it was: no pack_rK,
tau_X_rK or other directory made before the refusal (the locks make the directories they
hold, so every check comes before them)."""

import pytest

from mbs_cli import QUICK, cli_in_process, run_mbs


def _tree(root):
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.fixture
def one_replicate_sweep(quick_bed, tmp_path):
    out = tmp_path / "sweep"
    run_mbs("sweep", QUICK, "--tau-star", "0.1", "--bed", quick_bed, "-o", out, "--slurm")
    return out


REFUSED = {
    "two replicates": (["--tau-star", "0.1,0.2", "--replicates", "2"], "of another config"),
    "a clashing run name": (["--tau-star", "0.10001"], "would share the run directory"),
}


@pytest.mark.parametrize("slurm", [False, True], ids=["local", "slurm"])
@pytest.mark.parametrize("case", list(REFUSED))
def test_refused_sweep_leaves_the_directory_as_it_was(one_replicate_sweep, tmp_path, capsys,
                                                      case, slurm):
    before = _tree(tmp_path)
    args, said = REFUSED[case]
    code, err = cli_in_process(capsys, "sweep", QUICK, *args, "-o", one_replicate_sweep,
                               *(["--slurm"] if slurm else []))
    assert code == 2 and said in err, err
    assert _tree(tmp_path) == before


def test_refused_bed_for_replicates_makes_no_directory(quick_bed, tmp_path, capsys):
    out = tmp_path / "fresh"
    code, err = cli_in_process(capsys, "sweep", QUICK, "--tau-star", "0.1", "--replicates", "2",
                               "--bed", quick_bed, "-o", out)
    assert code == 2 and "replicates need their own beds" in err, err
    assert not out.exists()
