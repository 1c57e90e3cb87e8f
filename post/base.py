"""The analysis pattern of MDAnalysis's AnalysisBase (prepare, single_frame, conclude), over a
DumpSource. Several analyses can share one pass over the file (run_together), because reading
the text dump is what costs time."""

from __future__ import annotations

from types import SimpleNamespace

from .frame import GrainFrame
from .reader import DumpSource


class Results(SimpleNamespace):
    """Attribute bag for an analysis's outputs (like MDAnalysis's Results)."""


class FrameAnalysis:
    """Subclasses define _prepare(), _single_frame(frame) and _conclude().

    window: optional (t_start, t_end) in seconds; frames outside it are skipped, so an analysis
    averaged over the steady window can ride along a pass over the whole file.
    """

    def __init__(self, window: tuple[float, float] | None = None):
        self.window = window
        self.results = Results()
        self.n_frames_seen = 0

    def wants(self, frame: GrainFrame) -> bool:
        if self.window is None:
            return True
        t0, t1 = self.window
        eps = 1e-9 * max(1.0, abs(t1))
        return t0 - eps <= frame.time <= t1 + eps

    def _prepare(self) -> None:
        pass

    def _single_frame(self, frame: GrainFrame) -> None:
        raise NotImplementedError

    def _conclude(self) -> None:
        pass

    def run(self, source: DumpSource, start: int = 0, stop: int | None = None,
            step: int = 1) -> "FrameAnalysis":
        run_together(source, [self], start, stop, step)
        return self


def run_together(source: DumpSource, analyses: list[FrameAnalysis], start: int = 0,
                 stop: int | None = None, step: int = 1) -> list[FrameAnalysis]:
    """One pass over the dump feeding every analysis the frames it wants."""
    for analysis in analyses:
        analysis.n_frames_seen = 0
        analysis._prepare()
    for _, frame in source.frames(start, stop, step):
        for analysis in analyses:
            if analysis.wants(frame):
                analysis.n_frames_seen += 1
                analysis._single_frame(frame)
    for analysis in analyses:
        analysis._conclude()
    return analyses
