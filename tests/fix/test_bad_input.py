"""Every bad input gets a LAMMPS error that names the keyword and what is allowed, and lmp exits
non-zero."""

import pytest

from decks import grain, header, no_contacts

GOOD_GRAINS = grain(0.01, 0.01, 1.0e-3) + grain(0.02, 0.01, 1.0e-3) + no_contacts()


def deck_with(fix_line: str, before: str = "", prelude: str | None = None) -> str:
    start = header() + GOOD_GRAINS if prelude is None else prelude
    return start + before + fix_line + "\nrun 0\n"


CASES = [
    ("unknown keyword", "fix flow all mbs_flow ustar 0.05 speed 3",
     "Unknown fix mbs_flow keyword 'speed' (allowed: rho, s, c_d"),
    ("missing ustar", "fix flow all mbs_flow rho 1000",
     "expected 'fix ID group mbs_flow ustar U"),
    ("no arguments", "fix flow all mbs_flow", "expected 'fix ID group mbs_flow ustar U"),
    ("negative ustar", "fix flow all mbs_flow ustar -0.1", "ustar must be >= 0, got -0.1"),
    ("negative rho", "fix flow all mbs_flow ustar 0.05 rho -1000", "rho must be > 0, got '-1000'"),
    ("zero depth", "fix flow all mbs_flow ustar 0.05 depth 0", "depth must be > 0, got '0'"),
    ("negative c_d", "fix flow all mbs_flow ustar 0.05 c_d -0.4", "c_d must be >= 0, got '-0.4'"),
    ("the old name cd", "fix flow all mbs_flow ustar 0.05 cd 0.4", "Unknown fix mbs_flow keyword 'cd'"),
    ("light grains", "fix flow all mbs_flow ustar 0.05 s 0.9", "s must be > 1"),
    ("negative band", "fix flow all mbs_flow ustar 0.05 band -0.01", "band must be > 0"),
    ("negative interval", "fix flow all mbs_flow ustar 0.05 turbulence_interval -1",
     "turbulence_interval must be an integer >= 0, got '-1'"),
    ("interval not a number", "fix flow all mbs_flow ustar 0.05 turbulence_interval ten",
     "turbulence_interval: expected an integer, got 'ten'"),
    ("ustar not a number", "fix flow all mbs_flow ustar fast", "ustar: expected a number, got 'fast'"),
    ("value missing", "fix flow all mbs_flow ustar 0.05 seed", "keyword 'seed' needs a value"),
    ("bad seed", "fix flow all mbs_flow ustar 0.05 seed -3", "seed must be an integer >= 1, got '-3'"),
    ("bad turbulence", "fix flow all mbs_flow ustar 0.05 turbulence maybe",
     "turbulence must be 'yes' or 'no', got 'maybe'"),
    ("bad shelter", "fix flow all mbs_flow ustar 0.05 shelter some",
     "shelter must be 'none', 'below' or 'exposed', got 'some'"),
    ("bad surface", "fix flow all mbs_flow ustar 0.05 surface top",
     "surface must be 'highest' or 'packed', got 'top'"),
    ("packed fraction above one", "fix flow all mbs_flow ustar 0.05 packed_fraction 1.2",
     "packed_fraction must be between 0 and 1, got '1.2'"),
    ("surface_every zero", "fix flow all mbs_flow ustar 0.05 surface_every 0",
     "surface_every must be an integer >= 1, got '0'"),
    ("missing variable", "fix flow all mbs_flow ustar v_nothere fluid loglaw",
     "ustar: variable 'nothere' does not exist"),
    ("bad roughness", "fix flow all mbs_flow ustar 0.05 roughness mean",
     "roughness must be 'fraction' or 'number', got 'mean'"),
    ("bad fluid", "fix flow all mbs_flow ustar 0.05 fluid potential",
     "fluid must be 'loglaw' or 'rans', got 'potential'"),
    ("zero viscosity", "fix flow all mbs_flow ustar 0.05 fluid rans nu 0", "nu must be > 0, got '0'"),
    ("phi_max above one", "fix flow all mbs_flow ustar 0.05 fluid rans phi_max 1.5",
     "phi_max must be between 0 and 1, or 'measured', got '1.5'"),
    ("phi_max a word", "fix flow all mbs_flow ustar 0.05 fluid rans phi_max dense",
     "phi_max: expected a number, got 'dense'"),
    ("coarse grid", "fix flow all mbs_flow ustar 0.05 fluid rans grid 0.8",
     "grid must be > 0 and <= 0.5, got '0.8'"),
    ("coupling_every zero", "fix flow all mbs_flow ustar 0.05 fluid rans coupling_every 0",
     "coupling_every must be an integer >= 1, got '0'"),
    ("negative hindrance", "fix flow all mbs_flow ustar 0.05 fluid rans hindrance -1",
     "hindrance must be >= 0 and <= 10, got '-1'"),
    ("hindrance beyond Richardson-Zaki", "fix flow all mbs_flow ustar 0.05 fluid rans hindrance 1000",
     "hindrance must be >= 0 and <= 10, got '1000'"),
    ("bad drag", "fix flow all mbs_flow ustar 0.05 drag mean",
     "drag must be 'frontal', 'centre' or 'volume', got 'mean'"),
    ("bad mixing_length", "fix flow all mbs_flow ustar 0.05 fluid rans mixing_length maybe",
     "mixing_length must be 'yes' or 'no', got 'maybe'"),
    ("bottom above the surface", "fix flow all mbs_flow ustar 0.05 fluid rans bottom 0.5",
     "bottom: the grid bottom 0.5 m is not below the free surface"),
    ("bed too thin to measure phi_max",
     "fix flow all mbs_flow ustar 0.05 fluid rans phi_max measured",
     "phi_max measured: the bed is less than two bands"),
]


@pytest.mark.parametrize("name, fix_line, message", CASES, ids=[c[0] for c in CASES])
def test_bad_fix_arguments(lammps, name, fix_line, message):
    proc = lammps(deck_with(fix_line), check=False)
    assert proc.returncode != 0
    assert "ERROR" in proc.stdout and message in proc.stdout, proc.stdout[-1500:]


def test_atom_style_without_radius(lammps):
    prelude = """units si
atom_style atomic
region box block 0 1 0 1 0 1
create_box 1 box
create_atoms 1 single 0.5 0.5 0.5
mass 1 1.0
plugin load {plugin}
"""
    proc = lammps(prelude + "fix flow all mbs_flow ustar 0.05 fluid loglaw\nrun 0\n", check=False)
    assert proc.returncode != 0
    assert "requires per-atom radius and rmass (atom_style sphere)" in proc.stdout


def test_empty_group(lammps):
    proc = lammps(deck_with("fix flow nobody mbs_flow ustar 0.05 fluid loglaw", before="group nobody empty\n"),
                  check=False)
    assert proc.returncode != 0
    assert "fix mbs_flow group 'nobody' has no atoms" in proc.stdout


def test_variable_that_is_not_equal_style(lammps):
    proc = lammps(deck_with("fix flow all mbs_flow ustar v_peratom fluid loglaw",
                            before="variable peratom atom 0.01*x\n"), check=False)
    assert proc.returncode != 0
    assert "ustar: variable 'peratom' is not an equal-style variable" in proc.stdout


def test_variable_that_turns_negative(lammps):
    deck = deck_with("fix flow all mbs_flow ustar v_down fluid loglaw", before="variable down equal 0.01-step\n")
    proc = lammps(deck.replace("run 0", "run 2"), check=False)
    assert proc.returncode != 0
    assert "ustar: variable 'down' gave -0.99, must be >= 0" in proc.stdout


def test_units_other_than_si(lammps):
    deck = header().replace("units si", "units cgs") + GOOD_GRAINS
    proc = lammps(deck + "fix flow all mbs_flow ustar 0.05 fluid loglaw\nrun 0\n", check=False)
    assert proc.returncode != 0
    assert "fix mbs_flow requires 'units si', the deck uses 'cgs'" in proc.stdout


def test_added_mass_warning_once_when_density_lacks_added_mass(lammps):
    deck = header() + GOOD_GRAINS.replace("density 3150.0", "density 2650.0")
    proc = lammps(deck + "fix flow all mbs_flow ustar 0.05 fluid loglaw\nrun 0\nrun 0\n")
    assert proc.stdout.count("2 grains have rmass != rho (s + cm) V") == 1
    good = lammps(header() + GOOD_GRAINS + "fix flow all mbs_flow ustar 0.05 fluid loglaw\nrun 0\n", name="good")
    assert "rmass" not in good.stdout
