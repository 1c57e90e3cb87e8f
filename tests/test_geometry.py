"""The plane section of spheres against its closed form (a 3-4-5 triangle)."""

import numpy as np

from mbs.geometry import plane_section


def test_plane_section_is_the_chord_of_each_cut_sphere():
    # radius 5 at offsets 0, 3, 5, 6 from the plane: sections 10, 8, none (tangent), none
    cut, d = plane_section(np.array([0.0, -3.0, 5.0, 6.0]), np.full(4, 10.0))
    assert cut.tolist() == [True, True, False, False]
    assert np.allclose(d, [10.0, 8.0])
