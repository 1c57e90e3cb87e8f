"""A bed that starts late, or not within its run, and how a sweep counts it.

A run's incubation is the time from the start of its flow to where its bed moves steadily: the
start of its window from the spin-up on where that window is steady with the mixture's rate
beyond its detection limit, else of its first steady block (the earliest start after the spin-up
whose window to the last frame is: post/steady.py). summary.json's window holds it
(`incubation`, None where there is none), the time of the last frame (`observed`) and whether the
mixture's mean over the window the rates are taken over beats its detection limit (`moving`).

A run with no steady window, no first steady block and no motion beyond its detection limit has
not started moving within T = observed. It is evidence about the threshold, not a missing
number: along a sweep (the replicates' mean and spread at a shear, both threshold methods, the
onset brackets, Fig. 4) it counts as a bed whose rate is at or below its detection limit, q* = 0
for every class and the mixture with a standard error of 0. A run that moves but never steadily
stays without a rate.
"""

from __future__ import annotations

from typing import NamedTuple

from mbs.io.records import MixtureRate, Summary


class Counted(NamedTuple):
    """A rate as a sweep counts it: the summary's, or 0 for a bed that has not started."""
    q_star: float | None
    q_star_se: float | None
    q_star_detection: float | None
    not_started: bool


def window(summary: Summary) -> dict:
    return summary.get("window") or {}


def incubation(summary: Summary) -> float | None:
    """Where the run's bed moves steadily from [s] (None: nowhere, or a summary made before it
    was recorded)."""
    return window(summary).get("incubation")


def observed(summary: Summary) -> float | None:
    """The time of the run's last frame [s]."""
    return window(summary).get("observed")


def not_started(summary: Summary) -> bool:
    """Whether the run's bed has not started moving within its run (see the module docstring):
    analysed, no steady window, no first steady block, no motion beyond its detection limit."""
    w = window(summary)
    return (bool(summary.get("ok")) and "incubation" in w and w["incubation"] is None
            and not w.get("steady") and not w.get("moving") and w.get("observed") is not None)


def class_rate(summary: Summary, i: int) -> Counted:
    """Class i (0-based) of the run as a sweep counts it."""
    if not_started(summary):
        return Counted(0.0, 0.0, None, True)
    c = summary.classes[i]
    return Counted(c.get("q_star"), c.get("q_star_se"), c.get("q_star_detection"), False)


def mixture_rate(summary: Summary) -> Counted:
    """The run's mixture rate q*_m as a sweep counts it."""
    if not_started(summary):
        return Counted(0.0, 0.0, None, True)
    t = summary.get("total") or MixtureRate()
    return Counted(t.get("q_star"), t.get("q_star_se"), t.get("q_star_detection"), False)
