"""What every figure of the post-processing shares: one colour per size class, and figures made
without pyplot's global state. matplotlib is loaded when a figure is drawn, so that analyses
which draw (the composition over time in `mbs post`) do not load it at import."""

from __future__ import annotations

COLOUR_MAP = "viridis"


def class_colour(i: int, n: int):
    """The colour of class i of n, finest dark, coarsest light."""
    import matplotlib
    return matplotlib.colormaps[COLOUR_MAP](0.9 * i / max(n - 1, 1))


def subplots(*grid, figsize, **kwargs):
    """A figure and its axes, like pyplot.subplots but without pyplot's global state."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(*grid, **kwargs)
