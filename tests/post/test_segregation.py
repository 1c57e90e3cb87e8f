"""The segregation benchmark's analysis: the descent velocity and its linearity from the fines'
centre of mass, and the targets as verdicts, on constructed descents with known answers and on
the synthetic sinking layer through `mbs post`."""

from __future__ import annotations

import numpy as np
import pytest

from mbs.post import post_run
from mbs.post.segregation import (count_verdict, depth_verdict, fit_descent, linear_verdict,
                                  ratio_verdict, read_descent, verdicts)
from mbs.post.synthetic import make_sinking_layer

T = np.linspace(0.0, 60.0, 121)
D_COARSE = 6e-3


def _descent(d_fine, n_fine, velocity, wobble=0.0, base=-0.01):
    """Fines falling fast to the exchange layer's base (10 mm) in 5 s, then at `velocity`."""
    z = np.where(T < 5.0, -0.002 * T, -0.01 - velocity * (T - 5.0))
    z = z + wobble * np.sin(2 * np.pi * T / 30.0)
    return fit_descent("run", d_fine, D_COARSE, n_fine, T, z, base)


def test_the_velocity_below_the_exchange_layer_is_recovered():
    d = _descent(4e-3, 129, 3e-4)
    assert d.velocity == pytest.approx(3e-4, rel=1e-9)
    assert d.r_squared == pytest.approx(1.0, abs=1e-12)
    assert d.fit_start == pytest.approx(5.5)         # the first frame below the base
    assert d.descended == pytest.approx(0.01 + 3e-4 * 55.0)


def test_verdicts_say_met_or_missed_by_how_much():
    a, b = _descent(4e-3, 129, 3e-4), _descent(4e-3, 258, 3.6e-4)
    fast = _descent(3e-3, 229, 5e-4)
    v = count_verdict(a, b)
    assert v.met and v.value == pytest.approx(0.6e-4 / 3.3e-4)
    v = count_verdict(a, _descent(4e-3, 258, 4.5e-4))
    assert not v.met and v.value == pytest.approx(1.5e-4 / 3.75e-4) and "15% over" in v.detail
    assert ratio_verdict(a, fast).met and ratio_verdict(a, fast).value == pytest.approx(5 / 3)
    assert not ratio_verdict(fast, a).met
    deep = depth_verdict(a)                   # 26.5 mm = 4.42 coarse diameters
    assert deep.met and deep.value == pytest.approx(26.5 / 6)
    shallow = depth_verdict(_descent(4e-3, 129, 0.0))
    assert not shallow.met and "short by 1.33" in shallow.detail
    wobbly = linear_verdict(_descent(4e-3, 129, 1e-5, wobble=2e-3))
    assert not wobbly.met and wobbly.value < 0.95
    names = [x.target for x in verdicts([a, b, fast])]
    assert len(names) == 3 + 3 + 1 + 1


def test_no_fit_when_the_fines_never_leave_the_exchange_layer():
    d = _descent(4e-3, 129, 3e-4, base=-0.1)
    assert d.velocity is None and "never reaches" in d.reason
    assert not linear_verdict(d).met and not count_verdict(d, d).met


def test_the_synthetic_sinking_layer_through_mbs_post(tmp_path):
    run_dir = make_sinking_layer(tmp_path / "run", 3, 21)
    post_run(run_dir)
    d = read_descent(run_dir)
    # nothing moves sideways: a measured-0 exchange layer, its base the initial bed level; the
    # fines' centre (2.5 mm - 0.1 mm a frame, 0.05 s a frame) is below it from frame 6 on
    assert d.exchange_base == 0.0 and d.fit_start == pytest.approx(0.3)
    assert d.velocity == pytest.approx(2e-3, rel=1e-6) and d.r_squared == pytest.approx(1.0)
    assert d.size_ratio == 2.0 and d.n_fine == 100
