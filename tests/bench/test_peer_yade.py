"""The peer comparison's YADE side (bench/peer/yade_rans.py) gets the project's model: one step
of the real YADE on three grains over the frozen bottom, in still water, compared with the
project's own contact constants and submerged weight. Skips where YADE is not installed."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mbs import physics

from yade_side import YADE, run_yade, settings

import bed_rule  # noqa: E402  (bench/peer, on the path yade_side set)
pytestmark = pytest.mark.skipif(YADE is None, reason="YADE not installed (apt-get install yade)")


def three_grains(spec: dict) -> dict:
    """Grain 0 in the pocket of four frozen grains, grain 1 on top of it, grain 2 alone in the
    water far above: each contact overlaps by 1 % of d."""
    g = spec["grain"]
    d = g["d"]
    frozen = [((i + 0.5) * d, (j + 0.5) * d, 0.5 * d) for i in range(g["n_x"]) for j in range(g["n_y"])]
    x, y = 2 * d, 2 * d                        # the pocket between frozen grains (1, 1) .. (2, 2)
    z0 = 0.5 * d + math.sqrt((0.99 * d) ** 2 - 2 * (0.5 * d) ** 2)
    mobile = [(x, y, z0), (x, y, z0 + 0.99 * d), (5 * d, 5 * d, 20 * d)]
    return {"length": g["length"], "width": g["width"], "d": d, "d_bottom": g["d_bottom"],
            "frozen": frozen, "mobile": mobile}


def test_yade_gets_the_projects_contacts_inertia_and_submerged_weight(tmp_path):
    schedule = settings.Schedule(spinup=0.0, window=1.0, sample=0.1)
    config = settings.project_config(settings.default_hindrance(), schedule)
    spec = settings.yade_spec(config, schedule)
    (tmp_path / "bed.json").write_text(json.dumps(three_grains(spec)))
    spec["grain"]["n"] = 3
    spec.update(mode="check", bed=str(tmp_path / "bed.json"), out=str(tmp_path / "check.json"))
    out = run_yade(spec, tmp_path)

    c, m = spec["contact"], spec["material"]
    pairs = [p for p in out["pairs"] if p["frozen"] < 2]     # frozen-frozen pairs never act
    assert sorted(p["frozen"] for p in pairs) == [0, 1, 1, 1, 1]
    for p in pairs:
        # LAMMPS's mass-proportional dashpot: a frozen partner has infinite mass, m_eff = m
        factor = 2.0 if p["frozen"] else 1.0
        assert p["kn"] == pytest.approx(c["k_n"], rel=1e-12)
        assert p["ks"] == pytest.approx(c["k_t"], rel=1e-12)
        assert p["cn"] == pytest.approx(factor * c["eta_n"], rel=1e-12)
        assert p["cs"] == pytest.approx(factor * c["eta_t"], rel=1e-12)
        assert p["tan_friction"] == pytest.approx(m["mu"], rel=1e-12)
    mass = physics.inertial_mass(spec["grain"]["d"], s=m["s"], c_m=m["c_m"], rho=m["rho"])
    assert out["mass"] == pytest.approx([mass] * 3, rel=1e-12)
    assert out["inertia"][0] == pytest.approx(0.4 * mass * (spec["grain"]["d"] / 2) ** 2, rel=1e-12)
    # the lone grain in still water: submerged weight over inertial mass, nothing sideways
    ax, ay, az = out["acceleration"][2]
    assert az == pytest.approx(-m["g"] * (m["s"] - 1.0) / (m["s"] + m["c_m"]), rel=1e-9)
    assert ax == 0.0 and ay == 0.0
    assert out["dt"] == pytest.approx(c["dt"], rel=1e-12)


def lattice_bed(spec: dict, layers: int) -> dict:
    """Square layers of touching grains stacked on the frozen lattice: each layer's equator
    plane is solid over pi/4 of the area, a packed cell."""
    g = spec["grain"]
    d = g["d"]
    frozen = [((i + 0.5) * d, (j + 0.5) * d, 0.5 * d) for i in range(g["n_x"]) for j in range(g["n_y"])]
    mobile = [(x, y, z + (k + 1) * d) for k in range(layers) for x, y, z in frozen]
    return {"length": g["length"], "width": g["width"], "d": d, "d_bottom": g["d_bottom"],
            "frozen": frozen, "mobile": mobile}


@pytest.mark.parametrize("past_end", [0.0, 0.7])
def test_yade_s_mixing_length_hangs_on_the_value_one_past_the_last_cell(tmp_path, past_end):
    # HydroForceEngine's packed-cell search starts one past the last cell: with an even nCell
    # that slot is stale heap memory, and a value >= phiMax there (0.7) counts the whole column
    # as packed, with no eddy viscosity anywhere; the bench keeps it 0 (yade_rans.initialise)
    schedule = settings.Schedule(spinup=0.0, window=1.0, sample=0.1)
    config = settings.project_config(settings.default_hindrance(), schedule)
    spec = settings.yade_spec(config, schedule)
    bed = lattice_bed(spec, layers=6)
    z = np.array(bed["mobile"])[:, 2]
    area = spec["grain"]["length"] * spec["grain"]["width"]
    depth = next(depth for depth in np.arange(0.2, 0.21, 1e-3)
                 if bed_rule.fluid_grid(z, 0.5 * spec["grain"]["d"], area,
                                        {**spec["flow"], "depth": depth})["cells"] % 2 == 1)
    (tmp_path / "bed.json").write_text(json.dumps(bed))
    spec["grain"]["n"] = len(bed["mobile"])
    spec["flow"].update(depth=depth, tau_star=0.4)
    spec.update(mode="column", steps=3, past_end=past_end, bed=str(tmp_path / "bed.json"),
                out=str(tmp_path / "column.json"))
    out = run_yade(spec, tmp_path)
    assert out["grid"]["n_cell"] % 2 == 0
    phi, nut = np.array(out["phi"]), np.array(out["eddy_viscosity"])
    packed = np.nonzero(phi >= spec["flow"]["phi_max"])[0]
    grid, d = out["grid"], spec["grain"]["d"]
    layer = np.floor((grid["z_ref"] + (packed + 0.5) * grid["dz"] - 0.5 * d) / d + 0.5)
    assert sorted(set(layer)) == list(range(1, 7))      # the cells through each layer's equator
    top = packed[-1]
    if past_end >= spec["flow"]["phi_max"]:
        assert np.all(nut == 0.0) and max(out["u"]) > 0.0      # laminar: accelerating freely
        return
    # no eddy viscosity up to the highest packed cell (the project's rule too), some above it
    assert np.all(nut[:top + 1] == 0.0)
    assert nut[top + 2:].max() > 0.0
