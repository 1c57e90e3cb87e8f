"""The shipped configs pack representative beds with their own seeds: every class is at the
surface within the packing's own sorted-bed check (its share of the surface band within
packing.sorted_factor, 2, of its bulk share either way) and is seen from above (a share of the
surface seen from above above zero), so `mbs pack` does not warn. inputs/paper_table1.toml's
former seed 2000 buried its 16 grains of 4.47 mm (0.000 of the band, 0.000 from above against
0.237 of the bed). Not packed here: the layered segregation beds (sorted by design) and the 3-D
Table-1 bed (12 000 grains, an hour to settle on 2 cores)."""

import json

import pytest

from mbs.io.records import Settings
from mbs.workflow import config, sorting
from mbs.workflow.render import INPUTS_DIR

from mbs_cli import run_mbs

CHECKED = ["quick", "quick3d", "uniform_5mm", "paper_table1",
           pytest.param("paper_table1_long", marks=pytest.mark.slow)]       # 2610 grains, ~1 min
NOT_PACKED = {"paper_table1_3d"}


def test_every_shipped_mixed_bed_is_checked():
    mixed = {p.stem for p in INPUTS_DIR.glob("*.toml")
             if Settings(config.load(p)).packing.layout == "mixed"}
    names = {c if isinstance(c, str) else c.values[0] for c in CHECKED}
    assert mixed == names | NOT_PACKED


@pytest.mark.parametrize("name", CHECKED)
def test_a_shipped_config_packs_a_representative_bed(tmp_path, name):
    path = INPUTS_DIR / f"{name}.toml"
    packing = Settings(config.load(path)).packing
    out = tmp_path / "pack"
    proc = run_mbs("pack", path, "-o", out, timeout=900)
    record = json.loads((out / "pack.json").read_text())
    assert record["seed"] == packing.seed
    shares = record["surface_shares"]
    assert sorting.sorted_classes(shares, packing.sorted_factor, packing.sorted_share) == [], \
        sorting.describe(shares)
    assert all(s["top"] > 0 for s in shares), sorting.shares_table(shares)
    assert "sorted bed surface" not in proc.stderr
