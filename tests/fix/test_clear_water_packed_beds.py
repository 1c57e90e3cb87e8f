"""Clear water over packed random beds of the project's own packing, 2-D (inputs/uniform_5mm.toml)
and 3-D (bench/configs/uniform_6mm_3d.toml), frozen, fluid rans, turbulence off, drag frontal:
above the crest envelope (the mean over bins one diameter wide, d x d cells in 3-D, of the
highest grain top in each bin) the solved profile is a rough wall's. U/u* at 1, 3 and 10 d above
the envelope lies inside the band of the rough-wall law U/u* = (1/kappa) ln((z - z_d)/k_s) + 8.5
with the zero plane z_d between the envelope and half a diameter below it and k_s between 0.5 d
and 3 d."""

import math
from pathlib import Path

import pytest

from frozen_bed import frozen_run
from mbs import physics
from mbs_cli import run_mbs

REPO = Path(__file__).resolve().parents[2]
BEDS = {2: REPO / "inputs" / "uniform_5mm.toml", 3: REPO / "bench" / "configs" / "uniform_6mm_3d.toml"}
USTAR = 0.05
HEIGHTS = (1, 3, 10)        # above the crest envelope, in diameters


@pytest.fixture(scope="module")
def packed_beds(tmp_path_factory):
    """Both beds packed once for the module (about 10 s)."""
    beds = {}
    for dimension, config in BEDS.items():
        beds[dimension] = tmp_path_factory.mktemp(f"bed{dimension}d") / "pack"
        run_mbs("pack", config, "-o", beds[dimension])
    return beds


def rough_wall_band(height: float) -> tuple[float, float]:
    """U/u* bounds at `height` diameters above the crest envelope."""
    def law(above_zero_plane: float, k_s: float) -> float:
        return math.log(above_zero_plane / k_s) / physics.KARMAN + physics.LOG_LAW_AR
    return law(height, 3.0), law(height + 0.5, 0.5)


def test_the_band_at_1_3_and_10_diameters():
    bands = [v for h in HEIGHTS for v in rough_wall_band(h)]
    assert bands == pytest.approx([5.75, 11.25, 8.5, 13.4, 11.5, 16.1], abs=0.05)


@pytest.mark.parametrize("dimension", [2, 3])
def test_clear_water_over_a_packed_bed_is_a_rough_wall(lammps, packed_beds, tmp_path, dimension):
    run = frozen_run(packed_beds[dimension], tmp_path / "run", dimension, USTAR, "rans", "frontal",
                     run=lambda deck, folder: lammps(deck, name=folder.name))
    assert len(run.crest_grains) == (20 if dimension == 2 else 100)    # one per bin
    for height in HEIGHTS:
        low, high = rough_wall_band(height)
        seen = run.velocity_at(height * run.d) / USTAR
        assert low <= seen <= high, f"U/u* {seen:.2f} at {height} d: band [{low:.2f}, {high:.2f}]"
