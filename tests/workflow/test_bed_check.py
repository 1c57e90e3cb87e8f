"""A bed given with --bed must hold the config's grains: classes, counts, diameters, the bottom
layer, dimension and box; any difference is refused before anything is written."""

import pytest

from mbs.workflow.bed import check
from mbs.workflow import config

from mbs_cli import QUICK, run_mbs

MISMATCHES = {
    "fewer fines": (["bed.classes=[{d=1.5e-3,n=40},{d=2.0e-3,n=60},{d=3.0e-3,n=30}]"],
                    "class 1: 80 grains, the config has 40"),
    "other diameter": (["bed.classes=[{d=1.5e-3,n=80},{d=2.2e-3,n=60},{d=3.0e-3,n=30}]"],
                       "class 2: d = 0.002..0.002 m, the config has 0.0022 m"),
    "one class more": (["bed.classes=[{d=1.5e-3,n=80},{d=2.0e-3,n=60},{d=3.0e-3,n=30},"
                        "{d=4e-3,n=5}]"], "class 4: 13 grains, the config has 5"),
    "3-D config": (["domain.dimension=3", "domain.width=0.01"], "a 2-D bed, the config is 3-D"),
    "longer box": (["domain.length=0.04"], "length 0.03 m, the config has 0.04 m"),
    "other bottom": (["domain.bottom_d=3e-3"], "the bottom layer"),
}


def test_the_bed_of_its_own_config_passes(quick_bed):
    check.check_bed(config.load(QUICK), quick_bed)
    # another packing seed or flow setting packs the same grains: reusable
    check.check_bed(config.load(QUICK, ["packing.seed=8", "flow.seed=3"]), quick_bed)


@pytest.mark.parametrize("case", list(MISMATCHES))
def test_a_bed_of_another_config_is_refused(quick_bed, case):
    overrides, message = MISMATCHES[case]
    with pytest.raises(check.BedMismatchError, match="not a bed of this config") as info:
        check.check_bed(config.load(QUICK, overrides), quick_bed)
    assert message in str(info.value)


def test_run_and_sweep_refuse_before_writing(quick_bed, tmp_path):
    overrides, message = MISMATCHES["fewer fines"]
    for command in (["run", "--tau-star", "0.1"], ["sweep", "--tau-star", "0.1,0.2"]):
        out = tmp_path / command[0]
        proc = run_mbs(command[0], QUICK, "--set", overrides[0], *command[1:], "--bed", quick_bed,
                       "-o", out, check=False)
        assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
        assert message in proc.stderr and "--bed" in proc.stderr
        assert not out.exists()
