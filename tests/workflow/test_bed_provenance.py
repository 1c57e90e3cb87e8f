"""A run from a bed packed elsewhere (--bed) records that bed's own packing seed and the hash of
the config it was packed from, not the run config's."""

import json

from mbs.io.rundir import config_hash

from mbs_cli import QUICK, run_mbs

TINY = ["--set", "run.spinup_time=0", "--set", "run.run_time=0.004", "--set",
        "run.dump_time=0.002"]


def test_run_records_the_beds_own_seed_and_config_hash(tmp_path):
    bed = tmp_path / "bed3"
    run_mbs("pack", QUICK, "--set", "packing.seed=3", "-o", bed, timeout=120)
    packed = json.loads((bed / "pack.json").read_text())
    out = tmp_path / "run"
    run_mbs("run", QUICK, "--tau-star", "0.1", *TINY, "--bed", bed, "-o", out, timeout=120)
    record = json.loads((out / "run.json").read_text())
    assert record["config"]["packing"]["seed"] == 7               # the run's config says 7 ...
    assert record["bed_pack"]["seed"] == 3                        # ... its bed was packed from 3
    assert record["bed_pack"]["config_hash"] == config_hash(packed["config"])
    assert record["bed_pack"]["config_hash"] != config_hash(record["config"])
    assert record["bed_source"] == str(bed.resolve())


def test_the_hash_is_of_the_content_not_the_key_order():
    assert config_hash({"a": 1, "b": {"c": 2}}) == config_hash({"b": {"c": 2}, "a": 1})
    assert config_hash({"a": 1}) != config_hash({"a": 2})
