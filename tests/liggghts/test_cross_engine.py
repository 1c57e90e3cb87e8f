"""The quick bed in both engines from the same LAMMPS-packed bed, at tau* = 0.1 and 0.3, two
turbulence seeds each: transport rates q* from `mbs post` (summary.json, block-averaged errors).

The engines cannot agree run for run: oblique collisions differ by 3-8% between them
(docs/liggghts.md), so the trajectories part within a few collisions and only statistics can
agree. The mixture rate does, within its combined error. The class rates of this 170-grain bed
scatter from run to run by more than one run's block-averaged error says (at tau* = 0.1 two
seeds of one engine differ by a factor 2.5 for the 1.5 mm class and 20 for the 3 mm class, which
moves by rare events there), so for them the test asserts what holds in every measurement: each
class's seed mean rising in tau*, the same fastest class at tau* = 0.3 in both engines, and at tau* = 0.3 every class
rate within a factor 1.75 (LIGGGHTS/LAMMPS measured with 10 s windows: 0.92, 1.42, 0.87; the
2 mm class is faster in LIGGGHTS in every run; docs/liggghts.md).
A run whose rate has no steady window (it can decay over the whole run at tau* = 0.1: the bed
armours) is left out of the means, as `mbs post` leaves it without a rate.
"""

import json

import numpy as np
import pytest

from mbs_cli import QUICK, run_mbs

pytestmark = pytest.mark.usefixtures("liggghts_built")

TAU_STARS = (0.1, 0.3)
SEEDS = (1, 2)
ENGINES = ("lammps", "liggghts")
# under the imposed log law, where the measurements above were made: under rans this bed does not
# move at tau* 0.1 (docs/model.md s9), and the ordering in tau* would have nothing to order; and
# with the contacts and bed rule of those measurements (the factors above are theirs; the
# dashpot that does not pull is tested in both engines by test_liggghts_no_pull.py)
WINDOW = ("run.spinup_time=0.5", "run.run_time=5", 'flow.fluid="loglaw"',
          "contacts.limit_damping=false", 'flow.surface="packed"')
MIXTURE_FACTOR = 1.25
CLASS_FACTOR = 1.75


@pytest.fixture(scope="module")
def rates(tmp_path_factory, lammps_quick_bed) -> dict:
    """{(engine, seed, tau*): summary.json} of the eight runs."""
    root = tmp_path_factory.mktemp("cross_engine")
    out = {}
    for engine in ENGINES:
        for seed in SEEDS:
            sweep = root / f"{engine}_seed{seed}"
            sets = [a for s in (*WINDOW, f"flow.seed={seed}") for a in ("--set", s)]
            run_mbs("sweep", QUICK, "--engine", engine, "--tau-star",
                    ",".join(map(str, TAU_STARS)), "--np", "2", "--bed", lammps_quick_bed,
                    *sets, "-o", sweep, timeout=1200)
            for tau in TAU_STARS:
                run_dir = sweep / f"tau_{tau:.4f}"
                run_mbs("post", run_dir)
                out[(engine, seed, tau)] = json.loads((run_dir / "summary.json").read_text())
    return out


def analysed(rates, engine, tau) -> list[dict]:
    """The summaries of the seeds whose run has a steady window (a rate)."""
    runs = [rates[(engine, s, tau)] for s in SEEDS]
    runs = [r for r in runs if r["total"] and r["total"].get("q_star") is not None]
    assert runs, f"no {engine} run at tau* {tau} reached a steady window"
    return runs


def combined(rates, engine, tau, i=None) -> tuple[float, float]:
    """(mean over the seeds, its standard error from the runs' block-averaged errors) of the
    mixture rate, or of class i."""
    rows = [r["total"] if i is None else r["classes"][i] for r in analysed(rates, engine, tau)]
    mean = float(np.mean([r["q_star"] for r in rows]))
    se = float(np.sqrt(sum(r["q_star_se"] ** 2 for r in rows)) / len(rows))
    return mean, se


def test_both_engines_order_the_rates_the_same_way(rates):
    # each class's mean over the seeds rises from tau* 0.1 to 0.3 (a single run of this bed can
    # take a late-starting bed's rate from its first steady block at 0.1: the seeds' mean orders)
    for engine in ENGINES:
        for i in range(3):
            low, high = combined(rates, engine, 0.1, i)[0], combined(rates, engine, 0.3, i)[0]
            assert high > low > 0, (engine, i + 1, low, high)
    # the fastest class at tau* = 0.3 (mean over the seeds) is the same in both engines (the
    # other two lie within one standard error of each other in either: measured 1.03 +- 0.10 and
    # 0.90 +- 0.05 in LAMMPS, 0.94 +- 0.08 and 1.06 +- 0.05 in LIGGGHTS)
    fastest = {engine: int(np.argmax([combined(rates, engine, 0.3, i)[0] for i in range(3)]))
               for engine in ENGINES}
    assert fastest["lammps"] == fastest["liggghts"], fastest


def test_engines_give_the_same_mixture_rate_within_the_combined_errors(rates):
    for tau in TAU_STARS:
        (lmp, se_lmp), (lig, se_lig) = (combined(rates, e, tau) for e in ENGINES)
        z = (lig - lmp) / np.hypot(se_lmp, se_lig)
        print(f"tau* {tau}: mixture q* LAMMPS {lmp:.3f} +- {se_lmp:.3f}, LIGGGHTS {lig:.3f} +- "
              f"{se_lig:.3f}: ratio {lig / lmp:.3f}, {z:+.1f} combined errors")
        assert abs(z) < 3.0
        assert 1.0 / MIXTURE_FACTOR < lig / lmp < MIXTURE_FACTOR


def test_engines_give_the_class_rates_within_the_stated_factor(rates):
    """Every class at tau* = 0.3, where all are well above threshold."""
    for i in range(3):
        (lmp, se_lmp), (lig, se_lig) = (combined(rates, e, 0.3, i) for e in ENGINES)
        print(f"tau* 0.3 class {i + 1}: q*_B LAMMPS {lmp:.3f} +- {se_lmp:.3f}, LIGGGHTS "
              f"{lig:.3f} +- {se_lig:.3f}: ratio {lig / lmp:.3f}, "
              f"{(lig - lmp) / np.hypot(se_lmp, se_lig):+.1f} combined errors")
        assert 1.0 / CLASS_FACTOR < lig / lmp < CLASS_FACTOR
