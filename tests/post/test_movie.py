"""`mbs movie`: an animated GIF of a run with one picture per shown dump frame; a 3-D run is
drawn as the sections of its spheres by the mid-width plane."""

import numpy as np
import pytest
from PIL import Image

from mbs.io.frame import GrainFrame
from mbs.post.movie import _slice, make_movie
from mbs.post.synthetic import make_run

from mbs_cli import run_mbs


def test_movie_of_a_run_has_one_picture_per_shown_frame(tmp_path):
    run = make_run(tmp_path / "run", n_frames=12)
    out = make_movie(run, tmp_path / "a.gif", max_frames=5)       # every 3rd frame: 4 shown
    with Image.open(out) as gif:
        assert gif.format == "GIF" and gif.n_frames == 4


def test_movie_command_colours_by_speed(tmp_path):
    run = make_run(tmp_path / "run", n_frames=3)
    proc = run_mbs("movie", run, "--colour", "speed", "-o", tmp_path / "s.gif")
    assert "wrote" in proc.stdout
    with Image.open(tmp_path / "s.gif") as gif:
        assert gif.n_frames == 3



@pytest.mark.parametrize("args, named", [(["--max-frames", "0"], "--max-frames 0"),
                                         (["--max-frames", "-5"], "--max-frames -5"),
                                         (["-o", "s.avi"], ".gif or an .mp4"),
                                         (["-o", "s"], ".gif or an .mp4")])
def test_movie_refuses_bad_requests_in_one_line(tmp_path, args, named):
    """Exit 2, one line naming the argument, no traceback, no matplotlib warning, no file."""
    run = make_run(tmp_path / "run", n_frames=3)
    bad = run_mbs("movie", run, *args, cwd=tmp_path, check=False)
    assert bad.returncode == 2, bad.stderr
    assert named in bad.stderr and len(bad.stderr.strip().splitlines()) == 1, bad.stderr
    assert not (run / "movie.gif").exists() and not (tmp_path / "s.avi").exists()


def test_three_d_slice_draws_the_sections_of_the_cut_spheres():
    d = np.array([2e-3, 2e-3, 2e-3])
    y = np.array([5e-3, 5e-3 + 0.5e-3, 5e-3 + 1.5e-3])   # on the plane, r/2 off, beyond r
    zeros = np.zeros(3)
    frame = GrainFrame(step=0, box_lo=np.zeros(3), box_hi=np.array([0.02, 0.01, 0.02]),
                       ids=np.arange(1, 4), types=np.ones(3, dtype=int), diameter=d, x=zeros,
                       y=y, vx=zeros, vy=zeros, u_fluid=zeros, v_fluid=zeros, drag_u=zeros,
                       drag_v=zeros, dimension=3, z=zeros, vz=zeros)
    shown, drawn = _slice(frame)
    assert shown.tolist() == [True, True, False]
    assert drawn == pytest.approx([2e-3, np.sqrt(3.0) * 1e-3])     # 2 sqrt(r^2 - (r/2)^2)
