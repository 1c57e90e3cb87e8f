"""Whether a run stayed inside the model's validity: a bed thick enough to be a bed, enough
grains to fill the surface band the fluid forces are scaled in, a flow deep enough over the
grains for its log law and Nezu's profile, and no grain held at the box top (a reflecting wall
below the flow surface: a grain there is pinned, not transported)."""

from __future__ import annotations

import math

import numpy as np

from .frame import GrainFrame

# a bed at least this many largest diameters thick (solid-equivalent: grain area over the
# period length); thinner, the bed level and the exchange layer are the grains themselves
MIN_BED_LAYERS = 2.0
# a grain whose top is within this fraction of its diameter of the box top touches the wall
TOP_CONTACT = 0.05
# a flow at least this many largest diameters deep: the log law and Nezu's turbulence profile
# describe a flow deep over its roughness (shallower, the grains are the flow's own obstacles)
MIN_DEPTH_DIAMETERS = 10.0

VALID, SUSPECT = "ok", "suspect"


def bed_problems(classes: list[dict], dimension: int, length: float, width: float = 0.0) -> list[str]:
    """Reasons a bed of these classes ({d, n}) is outside the model, from the counts alone."""
    d_max = max(c["d"] for c in classes)
    n = sum(c["n"] for c in classes)
    if dimension == 2:
        solid = sum(math.pi / 4.0 * c["d"] ** 2 * c["n"] for c in classes) / length
        band = length / d_max                       # one row of the largest grains
    else:
        solid = sum(math.pi / 6.0 * c["d"] ** 3 * c["n"] for c in classes) / (length * width)
        band = (length / d_max) * (width / d_max)
    problems = []
    if solid < MIN_BED_LAYERS * d_max:
        problems.append(f"the bed is {solid / d_max:.2g} largest diameters thick (solid "
                        f"equivalent), thinner than {MIN_BED_LAYERS:g}")
    if n < band:
        problems.append(f"{n} grains cannot fill the surface band (one layer of the largest "
                        f"grains needs {math.ceil(band)})")
    return problems


def depth_problem(depth: float, d_max: float) -> str | None:
    """A reason if the flow depth h is below MIN_DEPTH_DIAMETERS largest diameters d_max."""
    if depth < MIN_DEPTH_DIAMETERS * d_max:
        return (f"the flow depth h = {depth:.4g} m is {depth / d_max:.2g} largest diameters, "
                f"shallower than {MIN_DEPTH_DIAMETERS:g} largest diameters: the log law and "
                "Nezu's profile assume a flow deep over its grains")
    return None


def top_problem(frame: GrainFrame, top: float | None = None) -> str | None:
    """A reason if grains of this frame touch the box top (along the run's vertical axis)."""
    top = float(frame.box_hi[frame.vertical]) if top is None else top
    reach = frame.height + 0.5 * frame.diameter * (1.0 + 2.0 * TOP_CONTACT)
    at_top = int(np.count_nonzero(reach >= top))
    if at_top:
        return (f"{at_top} grains reach the box top ({'yz'[frame.vertical - 1]} = {top:.4g} m, a reflecting wall below "
                f"the flow surface) at step {frame.step}: they are pinned, not transported")
    return None
