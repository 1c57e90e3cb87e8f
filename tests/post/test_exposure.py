"""The per-grain exposure analysis on a constructed 2-D frame with known answers: a coarse disc
standing on a row of resting fine discs, one fine disc upstream of it and one in flight."""

import numpy as np

from mbs import physics
from mbs.io.frame import GrainFrame
from mbs.post.exposure import ClassExposure, local_rest_top, overlaps, upstream_top
from mbs.post.runinfo import SizeClass

D_FINE, D_COARSE = 2.0e-3, 4.0e-3
USTAR = 0.05
LENGTH = 0.04


def frame(step=0, coarse_x=0.020):
    # a row of touching fine discs on y = 1 mm (centres), the coarse disc resting on two of them
    xs = list(np.arange(0.001, LENGTH, D_FINE))
    ys = [0.001] * len(xs)
    types = [1] * len(xs)
    vx = [0.0] * len(xs)
    # coarse disc on the two fines at x = 19 and 21 mm: centre height from the contact geometry
    half = 0.5 * D_FINE
    reach = 0.5 * (D_FINE + D_COARSE)
    y_coarse = 0.001 + np.sqrt(reach ** 2 - half ** 2)
    xs.append(coarse_x), ys.append(y_coarse), types.append(2), vx.append(0.0)
    # a fine disc resting upstream on the row, its top 1 mm above the row's top
    xs.append(0.016), ys.append(0.001 + np.sqrt(D_FINE ** 2 - half ** 2)), types.append(1)
    vx.append(0.0)
    # a fine disc in flight high above, fast
    xs.append(0.010), ys.append(0.020), types.append(1), vx.append(10 * USTAR)
    n = len(xs)
    d = np.array([D_COARSE if t == 2 else D_FINE for t in types])
    drag = np.zeros(n)
    drag[-3] = 0.25 * (physics.SPECIFIC_GRAVITY - 1) * physics.RHO_WATER * physics.GRAVITY \
        * physics.A3 * D_COARSE ** 3
    u_fluid = np.zeros(n)
    u_fluid[-3] = 2.0 * USTAR
    zeros = np.zeros(n)
    return GrainFrame(step=step, box_lo=np.array([0.0, 0.0, -0.001]),
                      box_hi=np.array([LENGTH, 0.05, 0.001]), ids=np.arange(1, n + 1),
                      types=np.array(types), diameter=d, x=np.array(xs), y=np.array(ys),
                      vx=np.array(vx), vy=zeros.copy(), u_fluid=u_fluid, v_fluid=zeros.copy(),
                      drag_u=drag, drag_v=zeros.copy(), dimension=2)


class _Run:
    """The parts of RunInfo the analysis reads."""
    classes = [SizeClass(1, 1, D_FINE, 0, 0.5), SizeClass(2, 2, D_COARSE, 1, 0.5)]
    ustar = USTAR
    s = physics.SPECIFIC_GRAVITY
    g = physics.GRAVITY
    run_dir = "constructed"


class _Source:
    def __init__(self, frames):
        self._frames = frames

    def frames(self, start=0, stop=None, step=1):
        for i, f in enumerate(self._frames[start:stop:step]):
            f.time = 0.01 * i
            yield i, f


def test_heights_against_the_resting_bed_and_the_upstream_grain():
    f = frame()
    coarse = int(np.flatnonzero(f.types == 2)[0])
    resting = np.hypot(f.vx, f.vy) < 0.1 * USTAR
    # the highest resting top within one coarse diameter: the upstream fine disc's
    upstream_fine_top = f.height[-2] + 0.5 * D_FINE
    assert local_rest_top(f, coarse, resting) == upstream_fine_top
    assert upstream_top(f, coarse) == upstream_fine_top
    # the disc in flight is 10 mm upstream: outside one diameter, so it shelters nothing
    assert abs(f.x[coarse] - f.x[-1]) > D_COARSE


def test_contacts_are_the_overlapping_discs():
    f = frame()
    coarse = int(np.flatnonzero(f.types == 2)[0])
    # resting exactly on its two supports it touches them to round-off; a contact is an
    # overlap, so lowered by 1 um it overlaps both
    f.y[coarse] -= 1e-6
    contacts = overlaps(f)
    assert contacts[coarse] == 2
    assert contacts[-1] == 0                    # the disc in flight touches nothing


def test_the_analysis_reports_drag_ratio_fluid_velocity_and_travel():
    frames = [frame(step=i, coarse_x=0.020 + 0.001 * i) for i in range(3)]
    analysis = ClassExposure(_Run(), 2, source=_Source(frames)).run()
    r = analysis.results
    assert r.drag_ratio.shape == (3, 1)
    np.testing.assert_allclose(r.drag_ratio, 0.25)
    np.testing.assert_allclose(r.u_fluid, 2.0)
    np.testing.assert_allclose(r.travel, [0.002])
    expected = frames[0].height[-3] + 0.5 * D_COARSE - (frames[0].height[-2] + 0.5 * D_FINE)
    np.testing.assert_allclose(r.top_above_rest[0, 0], expected)
