"""An animation of a run: the grains in side view (x against height, to scale), coloured by
class or by streamwise speed, with the fix's bed level y_b from the log and the time. A 3-D run
is shown as a slice: the sections of the spheres cut by the vertical plane at mid-width. GIF through matplotlib's Pillow writer; MP4 where ffmpeg is installed."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from mbs import drawing
from mbs.io.files import replaced
from mbs.io.rundir import RunDir
from mbs.io.thermo import LogError, read_thermo

from .plotting import class_colour
from .reader import DumpSource
from .runinfo import assign_classes, load_run_info

log = logging.getLogger(__name__)

COLOURINGS = ("class", "speed")
FRAME_SECONDS = 0.1         # shown per dump frame


def _bed_level(run) -> tuple[np.ndarray, np.ndarray] | None:
    """(times, y_b) of the log, or None without a log or a y_b column."""
    try:
        thermo = read_thermo(run.log_path)
    except (LogError, FileNotFoundError, OSError):
        return None
    if "y_b" not in thermo or "Step" not in thermo:
        return None
    return thermo["Step"] * run.dt, thermo["y_b"]


class MovieRequestError(ValueError):
    """A movie that cannot be made as asked (file type, frame count, colouring): refused before
    anything is read or drawn."""


def check_request(out: Path, max_frames: int, colour: str) -> None:
    """MovieRequestError naming the argument if the movie cannot be made as asked."""
    from matplotlib import animation
    if colour not in COLOURINGS:
        raise MovieRequestError(f"--colour {colour!r}: one of {', '.join(COLOURINGS)}")
    if max_frames < 1:
        raise MovieRequestError(f"--max-frames {max_frames}: a movie shows at least one frame")
    suffix = Path(out).suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise MovieRequestError(f"{out}: the movie must be a .gif or an .mp4")
    if suffix == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise MovieRequestError(f"{out}: MP4 needs ffmpeg, which is not installed; write a .gif")


def _writer(path: Path, fps: float):
    from matplotlib import animation
    if path.suffix.lower() == ".mp4":
        return animation.FFMpegWriter(fps=fps)
    return animation.PillowWriter(fps=fps)


def _slice(frame) -> tuple[np.ndarray, np.ndarray]:
    """(grains shown, their drawn diameters): every disc in 2-D; in 3-D the spheres the plane
    at mid-width cuts, drawn as their sections."""
    if frame.dimension == 2:
        return np.ones(len(frame.x), dtype=bool), frame.diameter
    return drawing.mid_width_section(frame.y, frame.diameter, frame.box_lo[1], frame.box_hi[1])


def make_movie(run_dir: str | Path, out: str | Path | None = None, colour: str = "class",
               max_frames: int = 80, dpi: int = 80) -> Path:
    """Write the animation of run_dir's dump (at most max_frames, evenly strided) to out."""
    from matplotlib import animation
    from matplotlib.figure import Figure

    out = Path(out) if out else RunDir(run_dir).movie
    check_request(out, max_frames, colour)     # before a figure exists (no unrendered animation)
    run = load_run_info(run_dir)
    source = DumpSource(run.dump_path, run.dt, dimension=run.dimension)
    stride = max(1, -(-source.n_frames // max_frames))
    frames = [f for _, f in source.frames(0, None, stride)]
    first = frames[0]
    class_of = assign_classes(first.diameter, run.classes)
    colours = np.array([class_colour(i, len(run.classes)) for i in range(len(run.classes))])
    bed = _bed_level(run)
    top = max(float(np.max(f.height + 0.5 * f.diameter)) for f in frames)
    bottom = min(float(np.min(f.height - 0.5 * f.diameter)) for f in frames)
    length = first.length
    speed_max = max(float(np.percentile(np.abs(f.vx), 99)) for f in frames) or 1.0

    height_mm = (top - bottom) * 1e3 + 2.0
    fig = Figure(figsize=(8.0, max(2.5, 8.0 * height_mm / (length * 1e3) + 0.9)))
    ax = fig.subplots()
    ax.set_xlim(0.0, length * 1e3)
    ax.set_ylim(bottom * 1e3 - 0.5, top * 1e3 + 1.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (streamwise, periodic) [mm]")
    ax.set_ylabel(f"{'yz'[run.dimension - 2]} (vertical) [mm]")
    view = "" if run.dimension == 2 else ", section at y = W/2"
    title = ax.set_title("")
    grains = drawing.discs(ax, [], [], [], edgecolors="none")
    (level,) = ax.plot([], [], color="C3", lw=1.0, ls="--", label="bed level y_b (log)")
    if bed is not None:
        ax.legend(loc="upper right", fontsize=7)
    if colour == "speed":
        import matplotlib
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize
        norm, cmap = Normalize(0.0, speed_max), matplotlib.colormaps["plasma"]
        fig.colorbar(ScalarMappable(norm, cmap), ax=ax, label="u_p [m/s]", shrink=0.8)
    fig.tight_layout()

    def draw(frame):
        shown, d = _slice(frame)
        drawing.move_discs(grains, (frame.x[shown] - frame.box_lo[0]) * 1e3,
                           frame.height[shown] * 1e3, d * 1e3,
                           colours[class_of[shown]] if colour == "class"
                           else cmap(norm(np.abs(frame.vx[shown]))))
        text = f"t = {frame.time:.4g} s"
        if bed is not None:
            y_b = float(np.interp(frame.time, *bed))
            level.set_data([0.0, length * 1e3], [y_b * 1e3, y_b * 1e3])
            text += f", y_b = {y_b * 1e3:.2f} mm"
        title.set_text(f"{run.run_dir.name}: {text}{view}")
        return grains, level, title

    movie = animation.FuncAnimation(fig, draw, frames=frames, blit=False)
    # into a temporary file renamed over `out`: a full disk leaves no empty movie
    with replaced(out) as tmp:
        movie.save(tmp, writer=_writer(out, 1.0 / FRAME_SECONDS), dpi=dpi)
    log.info("wrote %s (%d frames of %d, every %d)", out, len(frames), source.n_frames, stride)
    return out
