"""Nothing reaches a generated Slurm script that could run there: --time, --partition and
--nodes pass only in Slurm's own grammar; a path with a control character (a newline would end
the #SBATCH line and start a shell line) is refused before anything is written; any other path
is quoted, so a hostile but legal name gives scripts that `bash -n` accepts and whose #SBATCH
lines read back, as sbatch reads them (shell quoting), to the path itself. tests/cluster
submits such scripts to a real Slurm."""

import shlex
import subprocess

import pytest


from mbs.workflow import slurm

from mbs_cli import cli_in_process, HOSTILE_NAME as HOSTILE, QUICK, run_mbs

SHORT = ("--set", "run.spinup_time=0.01", "--set", "run.run_time=0.02")


REFUSED = {
    "-o newline (the issue's payload)": (["-o", "s7\ntouch PWNED #"], "-o"),
    "-o carriage return": (["-o", "s7\rtouch PWNED"], "-o"),
    "-o line separator": (["-o", "s7\u2028touch PWNED"], "-o"),
    "-o tab": (["-o", "s7\ttouch"], "-o"),
    "-o backslash": (["-o", "s7\\ntouch"], "-o"),
    "--partition newline": (["-o", "s", "--partition", "compute\ntouch PWNED"], "--partition"),
    "--partition space": (["-o", "s", "--partition", "a b"], "--partition"),
    "--partition semicolon": (["-o", "s", "--partition", "a;touch PWNED"], "--partition"),
    "--partition empty": (["-o", "s", "--partition", ""], "--partition"),
    "--time newline": (["-o", "s", "--time", "10\ntouch PWNED"], "--time"),
    "--time garbage": (["-o", "s", "--time", "garbage"], "--time"),
    "--time 1:2:3:4": (["-o", "s", "--time", "1:2:3:4"], "--time"),
    "--time negative": (["-o", "s", "--time", "-5"], "--time"),
    "--nodes 0": (["-o", "s", "--nodes", "0"], "--nodes"),
    "--nodes -1": (["-o", "s", "--nodes", "-1"], "--nodes"),
    "--nodes 3-2": (["-o", "s", "--nodes", "3-2"], "--nodes"),
    "--nodes newline": (["-o", "s", "--nodes", "2\ntouch PWNED"], "--nodes"),
    # sbatch reads a C int: "2147483648 is not a valid node count"
    "--nodes 10^20": (["-o", "s", "--nodes", "99999999999999999999"], "--nodes"),
    "--nodes 2^31": (["-o", "s", "--nodes", "2147483648"], "--nodes"),
    "--nodes range to 2^31": (["-o", "s", "--nodes", "1-2147483648"], "--nodes"),
    "--ranks-per-run 2^31": (["-o", "s", "--ranks-per-run", "2147483648"], "--ranks-per-run"),
}


@pytest.mark.parametrize("case", list(REFUSED))
def test_value_that_cannot_go_into_a_script_is_refused_before_anything_is_written(
        tmp_path, monkeypatch, capsys, case):
    args, named = REFUSED[case]
    monkeypatch.chdir(tmp_path)
    code, err = cli_in_process(capsys, "sweep", QUICK, "--tau-star", "0.1", "--slurm", *args)
    assert code == 2, err
    assert err.startswith(f"mbs sweep: error: {named} ") and err.count("\n") == 1, err
    assert list(tmp_path.iterdir()) == []           # nothing packed, nothing written


def test_current_directory_with_a_newline_is_refused(tmp_path, monkeypatch, capsys):
    here = tmp_path / "d\ntouch PWNED #"
    here.mkdir()
    monkeypatch.chdir(here)
    code, err = cli_in_process(capsys, "sweep", QUICK, "--tau-star", "0.1", "--slurm", "-o", "s")
    assert code == 2 and "error: the current directory " in err, err
    assert list(here.iterdir()) == []


def _sbatch_options(script: str) -> dict[str, str]:
    """The #SBATCH options as sbatch reads them (quotes and escapes as in a shell)."""
    options = {}
    for line in script.splitlines():
        if line.startswith("#SBATCH "):
            (word,) = shlex.split(line[len("#SBATCH "):])
            name, _, value = word.partition("=")
            options[name] = value
    return options


def test_hostile_but_legal_paths_are_quoted(quick_bed, tmp_path):
    here = tmp_path / f"cwd {HOSTILE}"
    here.mkdir()
    out = here / HOSTILE
    proc = run_mbs("sweep", QUICK, "--tau-star", "0.1", *SHORT, "--bed", quick_bed, "-o",
                   HOSTILE, "--slurm", "--partition", "debug,long", "--time", "1-02:30:00",
                   "--nodes", "1-2", cwd=here)
    assert "1 runs prepared" in proc.stdout
    for name in ("array.sbatch", "report.sbatch"):
        script = (out / "slurm" / name).read_text()
        check = subprocess.run(["bash", "-n", str(out / "slurm" / name)], capture_output=True,
                               text=True)
        assert check.returncode == 0, check.stderr
        options = _sbatch_options(script)
        assert options["--chdir"] == str(here)
        log = "task_%a.out" if name == "array.sbatch" else "report.out"
        # %% is Slurm's literal %: the directory's %j stays %j
        assert options["--output"] == str(out / "slurm").replace("%", "%%") + "/" + log
    options = _sbatch_options((out / "slurm" / "array.sbatch").read_text())
    assert (options["--partition"], options["--time"], options["--nodes"]) == \
        ("debug,long", "1-02:30:00", "1-2")
    assert not list(tmp_path.rglob("PWNED*"))


def test_the_largest_node_count_sbatch_reads_passes_the_grammar():
    assert slurm.check_nodes("2147483647") == "2147483647"
    assert slurm.check_nodes("1-2147483647") == "1-2147483647"


def test_submit_without_sbatch_is_one_line_before_anything_is_packed(tmp_path):
    """No sbatch on PATH: --submit is refused before the bed is packed, exit 1, one line."""
    out = tmp_path / "sweep"
    proc = run_mbs("sweep", QUICK, "--tau-star", "0.1", "-o", out, "--slurm", "--submit",
                   cwd=tmp_path, env={"PATH": str(tmp_path / "no-bin")}, check=False,
                   timeout=120)
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr == ("mbs sweep: error: --submit: sbatch is not on PATH (submit from a "
                           "Slurm login node, or leave out --submit)\n")
    assert not out.exists()
