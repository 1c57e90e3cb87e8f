"""The analysis pattern of MDAnalysis's AnalysisBase over a DumpSource: the data source given to
__init__, _prepare / _single_frame / _conclude, the frames and times an analysis saw recorded by
the base class, the outputs in a dict-like Results. Several analyses can share one pass over the
file (run_together), because reading the text dump is what costs time."""

from __future__ import annotations

import numpy as np

from mbs.io.frame import GrainFrame

from .reader import DumpSource


class Results(dict):
    """An analysis's outputs: a dict whose keys are also attributes (as MDAnalysis's Results)."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"no result {name!r}") from None

    def __setattr__(self, name, value):
        self[name] = value


class FrameAnalysis:
    """Subclasses define _prepare(), _single_frame(frame) and _conclude().

    source: the DumpSource run() reads (run_together may feed frames of another source).
    window: optional (t_start, t_end) in seconds; frames outside it are skipped, so an analysis
    averaged over the steady window can ride along a pass over the whole file.
    After a run, frames and times hold the index and time of every frame the analysis used.
    """

    def __init__(self, source: DumpSource | None = None,
                 window: tuple[float, float] | None = None):
        self._source = source
        self.window = window
        self.results = Results()
        self.frames = np.zeros(0, dtype=int)
        self.times = np.zeros(0)

    @property
    def n_frames_seen(self) -> int:
        return len(self.frames)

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

    def run(self, start: int = 0, stop: int | None = None, step: int = 1) -> "FrameAnalysis":
        if self._source is None:
            raise ValueError(f"{type(self).__name__} was made without a data source")
        run_together(self._source, [self], start, stop, step)
        return self


def run_together(source: DumpSource, analyses: list[FrameAnalysis], start: int = 0,
                 stop: int | None = None, step: int = 1) -> list[FrameAnalysis]:
    """One pass over the dump feeding every analysis the frames it wants."""
    seen: dict[int, tuple[list[int], list[float]]] = {id(a): ([], []) for a in analyses}
    for analysis in analyses:
        analysis._prepare()
    for index, frame in source.frames(start, stop, step):
        for analysis in analyses:
            if analysis.wants(frame):
                frames, times = seen[id(analysis)]
                frames.append(index)
                times.append(frame.time)
                analysis._single_frame(frame)
    for analysis in analyses:
        frames, times = seen[id(analysis)]
        analysis.frames, analysis.times = np.array(frames, dtype=int), np.array(times)
        analysis._conclude()
    return analyses
