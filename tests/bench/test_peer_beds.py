"""One bed for both codes of the peer comparison (bench/peer/beds.py): a project bed carried to
YADE's bed file and back is the same grain for grain (centres, diameters, atom types), a bed file
that does not fit the config is refused with nothing written, and an imported bed is one that
`mbs run --bed` runs on. The YADE side (the bed as YADE holds it) skips where YADE is not
installed."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from mbs.io.datafile import read_data_atoms, write_data
from mbs.io.records import PackRecord, read_pack, read_run
from mbs.io.rundir import PackDir, Status
from mbs.workflow import config as cfg
from mbs.workflow.bed import box, placement
from mbs.workflow.bed.check import check_bed
from mbs.workflow.render import INPUTS_DIR

from mbs_cli import run_mbs
from yade_side import YADE, run_yade, settings

import beds  # noqa: E402  (bench/peer, on the path yade_side set)

GRADED = INPUTS_DIR / "quick3d.toml"     # three classes: the atom types matter


def placed_pack(config: dict, where: Path) -> Path:
    """A pack directory holding the config's seeded random placement as its bed.data."""
    bed = box.resolve(config)
    types, positions = placement.random_placement(bed.config, bed.box)
    where.mkdir(parents=True)
    write_data(PackDir(where).bed, bed, types, positions, box.bottom_positions(bed.box))
    return where


def same_grains(a: Path, b: Path) -> None:
    one, two = read_data_atoms(PackDir(a).bed), read_data_atoms(PackDir(b).bed)
    for column in ("id", "type", "diameter", "x", "y", "z"):
        assert np.array_equal(one[column], two[column]), column


def test_a_graded_bed_exported_and_imported_is_the_same_grain_for_grain(tmp_path):
    config = cfg.load(GRADED)
    source = placed_pack(config, tmp_path / "project")
    written = beds.export_bed(source, tmp_path / "bed.json", config)
    assert len(written["mobile"]) == 440 and len(written["frozen"]) == box.box(config)["bottom"]["n"]
    assert sorted(set(written["mobile_d"])) == [1.5e-3, 2.0e-3, 3.0e-3]

    record = beds.import_bed(tmp_path / "bed.json", config, tmp_path / "imported", str(GRADED))
    same_grains(source, tmp_path / "imported")
    check_bed(config, tmp_path / "imported")          # what `mbs run --bed` checks first
    read = read_pack(tmp_path / "imported")
    assert record.status == read.status == Status.FINISHED and read.config == config
    assert read.bed == json.loads(json.dumps(record.bed))
    assert read.engine == "lammps" and read.extra["settled_by"] == "another code"
    assert read.extra["source"] == str(source.resolve())
    assert PackDir(tmp_path / "imported").picture.is_file()


def test_centres_outside_the_periodic_box_are_wrapped_into_it(tmp_path):
    config = cfg.load(GRADED)
    source = placed_pack(config, tmp_path / "project")
    bed = beds.export_bed(source, tmp_path / "bed.json", config)
    length, width = bed["length"], bed["width"]
    # YADE keeps a grain that crossed the periodic boundary at its unwrapped position
    bed["mobile"] = [[x + length, y - 2 * width, z] for x, y, z in bed["mobile"]]
    (tmp_path / "shifted.json").write_text(json.dumps(bed))
    beds.import_bed(tmp_path / "shifted.json", config, tmp_path / "imported")
    one, two = read_data_atoms(PackDir(source).bed), read_data_atoms(PackDir(tmp_path / "imported").bed)
    assert np.allclose(one["x"], two["x"], rtol=0, atol=1e-15)
    assert np.allclose(one["y"], two["y"], rtol=0, atol=1e-15)
    assert np.array_equal(one["z"], two["z"])


def drop_grain(bed: dict, index: int) -> None:
    del bed["mobile"][index], bed["mobile_d"][index]


@pytest.mark.parametrize("change, named", [
    (lambda b: drop_grain(b, b["mobile_d"].index(1.5e-3)), "class 1: 279 grains, the config has 280"),
    (lambda b: b.update(width=2 * b["width"]), "width 0.03 m, the config has 0.015 m"),
    (lambda b: b["mobile_d"].__setitem__(0, 2.5e-3), "mobile grain 0 has d = 0.0025 m"),
    (lambda b: b["mobile"][3].__setitem__(2, -1e-3), "outside the config's box"),
    (lambda b: b.pop("frozen"), "not a bed file (KeyError"),
])
def test_a_bed_that_does_not_fit_the_config_is_refused_with_nothing_written(tmp_path, change,
                                                                              named):
    config = cfg.load(GRADED)
    bed = beds.export_bed(placed_pack(config, tmp_path / "project"), tmp_path / "bed.json", config)
    change(bed)
    (tmp_path / "bad.json").write_text(json.dumps(bed))
    with pytest.raises(beds.BedError, match=str(tmp_path / "bad.json")) as refused:
        beds.import_bed(tmp_path / "bad.json", config, tmp_path / "imported")
    assert named in str(refused.value) and "\n" not in str(refused.value)
    assert not (tmp_path / "imported").exists()
    code = beds.main(["import", str(tmp_path / "bad.json"), str(GRADED), str(tmp_path / "cli")])
    assert code == 2 and not (tmp_path / "cli").exists()


def test_mbs_runs_on_an_imported_bed(tmp_path):
    config = cfg.load(GRADED)
    beds.export_bed(placed_pack(config, tmp_path / "project"), tmp_path / "bed.json", config)
    beds.import_bed(tmp_path / "bed.json", config, tmp_path / "imported", str(GRADED))
    dt = config["contacts"]["dt"]
    run_mbs("run", GRADED, "--bed", tmp_path / "imported", "--tau-star", "0.1",
            "-o", tmp_path / "run", "--set", "flow.fluid=loglaw", "--set", "run.spinup_time=0",
            "--set", f"run.run_time={20 * dt!r}", "--set", f"run.dump_time={10 * dt!r}",
            check=False)      # a loose placement settling is `suspect`; the run itself finishes
    record = read_run(tmp_path / "run")
    assert record.status == Status.FINISHED
    assert record.bed_source == str((tmp_path / "imported").resolve())
    assert record.bed_pack["engine"] == "lammps" and record.bed_pack["seed"] is None


@pytest.mark.skipif(YADE is None, reason="YADE not installed (apt-get install yade)")
def test_yade_holds_the_projects_bed_grain_for_grain_and_gives_it_back(tmp_path):
    schedule = settings.Schedule(spinup=0.0, window=1.0, sample=0.1)
    config = settings.project_config(settings.default_hindrance(), schedule)
    source = placed_pack(config, tmp_path / "project")
    beds.export_bed(source, tmp_path / "bed.json", config)
    spec = settings.yade_spec(config, schedule)
    spec.update(mode="bed", bed=str(tmp_path / "bed.json"), out=str(tmp_path / "yade_bed.json"))
    run_yade(spec, tmp_path)
    sent, held = beds.read_bed(tmp_path / "bed.json"), beds.read_bed(tmp_path / "yade_bed.json")
    for key in ("mobile", "frozen", "mobile_d", "frozen_d"):
        assert np.array_equal(sent[key], held[key]), key
    # and YADE's bed file, imported, is the project's bed again
    beds.import_bed(tmp_path / "yade_bed.json", config, tmp_path / "back")
    same_grains(source, tmp_path / "back")
    assert read_pack(tmp_path / "back").extra["settled_by"] == "yade"
    assert isinstance(read_pack(tmp_path / "back"), PackRecord)
