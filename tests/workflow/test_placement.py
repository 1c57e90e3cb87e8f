"""Random placement with cell lists: no two grains overlap (minimum image across the periodic
sides), every grain lies in the loose column, the same seed gives the same bed, the tries drawn
and tested in blocks give exactly the bed of one try at a time against every placed grain, and
a bed too large for this machine's memory is refused before any work with its estimate. A
layered bed stacks each class in a column of its own, the finest on top, and packs the same
settled bed from the same seed."""

import json

import numpy as np
import pytest

from mbs.workflow.bed import box, placement
from mbs.workflow import config
from mbs.workflow.render import INPUTS_DIR


def overlaps(pos, radius, period):
    """Pairs closer than the sum of their radii, by brute force over all pairs."""
    delta = pos[:, None, :] - pos[None, :, :]
    for axis, p in enumerate(period):
        if p > 0:
            delta[..., axis] -= p * np.round(delta[..., axis] / p)
    dist2 = np.einsum("ijk,ijk->ij", delta, delta)
    contact = (radius[:, None] + radius[None, :]) ** 2
    np.fill_diagonal(dist2, np.inf)
    return int(np.sum(dist2 < contact * (1 - 1e-12)) // 2)


@pytest.mark.parametrize("name", ["quick3d.toml", "paper_table1.toml"])
def test_placement_has_no_overlaps_and_stays_in_the_column(name):
    cfg = config.load(INPUTS_DIR / name)
    geom = box.box(cfg)
    types, pos = placement.random_placement(cfg, geom)
    d = {c["type"]: c["d"] for c in config.class_table(cfg)}
    radius = 0.5 * np.array([d[t] for t in types])
    dim = cfg["domain"]["dimension"]
    period = (geom["length"], geom["width"] if dim == 3 else 0.0, 0.0)
    assert overlaps(pos, radius, period) == 0
    vert = 1 if dim == 2 else 2
    assert np.all(pos[:, vert] - radius >= geom["loose_bottom"] - 1e-15)
    assert np.all(pos[:, vert] + radius <= geom["loose_top"] + 1e-15)
    again = placement.random_placement(cfg, geom)
    assert np.array_equal(again[1], pos)


def one_at_a_time(cfg, geom):
    """The placement rule itself: for each grain, largest first, draw rng.uniform for x, (y,)
    the vertical until the try overlaps none of the grains placed so far; the positions, or the
    number of the first grain that PLACEMENT_ATTEMPTS tries could not place."""
    rng = np.random.default_rng(cfg["packing"]["seed"])
    dim = geom["dimension"]
    vert = 1 if dim == 2 else 2
    classes = config.class_table(cfg)
    diameters = [c["d"] for c in reversed(classes) for _ in range(c["n"])]
    period = (geom["length"], geom["width"] if dim == 3 else 0.0)
    column = {c["d"]: geom["class_columns"][c["type"] - 1] for c in classes}
    pos, radius = np.zeros((0, 3)), np.zeros(0)
    for k, d in enumerate(diameters):
        r = 0.5 * d
        lo, hi = column[d]          # the loose column, or the class's own in a layered bed
        for _ in range(placement.PLACEMENT_ATTEMPTS):
            p = np.zeros(3)
            p[0] = rng.uniform(0.0, geom["length"])
            if dim == 3:
                p[1] = rng.uniform(0.0, geom["width"])
            p[vert] = rng.uniform(lo + r, hi - r)
            delta = pos - p
            for axis in range(dim - 1):
                delta[:, axis] -= period[axis] * np.round(delta[:, axis] / period[axis])
            if np.all(np.einsum("ij,ij->i", delta, delta) >= (radius + r) ** 2):
                break
        else:
            return k + 1
        pos, radius = np.vstack([pos, p]), np.append(radius, r)
    return pos


@pytest.mark.parametrize("name, sets", [("quick3d.toml", []), ("quick.toml", []),
                                        ("quick3d.toml", ['packing.layout="layered"'])])
def test_blocked_placement_is_the_one_at_a_time_placement(name, sets):
    cfg = config.load(INPUTS_DIR / name, sets)
    geom = box.box(cfg)
    _, pos = placement.random_placement(cfg, geom)
    assert np.array_equal(pos, one_at_a_time(cfg, geom))


def test_a_column_too_full_fails_at_the_grain_one_at_a_time_placement_fails_at(monkeypatch):
    monkeypatch.setattr(placement, "PLACEMENT_ATTEMPTS", 300)     # fewer tries: a quicker failure
    # beyond the 0.38 at which spheres jam: refused by the config's checks, so set past them
    cfg = config.with_values(config.load(INPUTS_DIR / "quick3d.toml"),
                             {"packing.loose_fraction": 0.45})
    geom = box.box(cfg)
    grain = one_at_a_time(cfg, geom)
    assert isinstance(grain, int)
    with pytest.raises(RuntimeError, match=f"could not place grain {grain} of 440 .* after 300 tries"):
        placement.random_placement(cfg, geom)


def test_a_bed_beyond_the_machine_memory_is_refused_with_its_estimate():
    cfg = config.load(INPUTS_DIR / "quick3d.toml")
    est = box.resource_estimate(cfg)
    assert est["bytes"] == est["n_grains"] * box.BYTES_PER_GRAIN
    huge = dict(cfg, bed=dict(cfg["bed"], classes=[{"d": 1e-3, "n": 10 ** 10}]))
    with pytest.raises(config.ConfigError, match="GiB") as err:
        box.check_resources(huge)
    assert err.value.key == "bed.classes"
    million = dict(cfg, bed=dict(cfg["bed"], classes=[{"d": 1e-3, "n": 10 ** 6}]))
    assert box.check_resources(million)["bytes"] < est["machine_bytes"]


LAYERED = INPUTS_DIR / "sorting" / "segregation_r1.5_n1.toml"


@pytest.mark.parametrize("name, sets", [("quick3d.toml", ['packing.layout="layered"']),
                                        ("quick.toml", ['packing.layout="layered"']),
                                        ("sorting/segregation_r1.5_n1.toml", [])])
def test_a_layered_placement_stacks_the_classes_finest_on_top(name, sets):
    cfg = config.load(INPUTS_DIR / name, sets)
    geom = box.box(cfg)
    types, pos = placement.random_placement(cfg, geom)
    d = {c["type"]: c["d"] for c in config.class_table(cfg)}
    radius = 0.5 * np.array([d[t] for t in types])
    dim = cfg["domain"]["dimension"]
    vert = 1 if dim == 2 else 2
    assert overlaps(pos, radius, (geom["length"], geom["width"] if dim == 3 else 0.0, 0.0)) == 0
    for t in range(1, len(d)):
        # every grain of a class lies wholly above every grain of the next coarser class
        fine, coarse = types == t, types == t + 1
        assert (pos[fine, vert] - radius[fine]).min() >= (pos[coarse, vert] + radius[coarse]).max()
    assert geom["class_columns"][0][1] == geom["loose_top"]
    assert geom["class_columns"][-1][0] == geom["loose_bottom"]
    # the same seed gives the same bed, another seed another
    assert np.array_equal(placement.random_placement(cfg, geom)[1], pos)
    other = config.load(INPUTS_DIR / name, sets + ["packing.seed=2"])
    assert not np.array_equal(placement.random_placement(other, geom)[1], pos)


def test_a_layered_bed_settles_fines_over_coarse_and_the_same_seed_packs_it_again(tmp_path):
    from mbs.io.datafile import read_data_atoms
    from mbs_cli import run_mbs
    beds = {}
    for name, seed in (("a", 1), ("b", 1), ("c", 2)):
        run_mbs("pack", LAYERED, "-o", tmp_path / name, "--set", f"packing.seed={seed}")
        beds[name] = (tmp_path / name / "bed.data").read_text()
    assert beds["a"] == beds["b"] and beds["a"] != beds["c"]
    atoms = read_data_atoms(tmp_path / "a" / "bed.data")
    fine, coarse = atoms[atoms["type"] == 1], atoms[atoms["type"] == 2]
    # the fines stay on the coarse bed (its pores pass only grains 6.5 times smaller): none
    # below the coarse grains' median height, and they cover most of the surface seen from above
    assert fine["z"].min() > np.median(coarse["z"])
    shares = json.loads((tmp_path / "a" / "pack.json").read_text())["surface_shares"]
    assert shares[0]["top"] > 0.5 > 0.2 > shares[0]["bulk"]
