"""The output time grid shared by both solvers, and the checks on its step.

Each solver knows the shortest period its own discretisation must resolve (the analytic one
from its exact modes, OpenSees from an eigen-analysis of its model) and passes it here as
`limit`, the coarsest step it accepts; the grid itself is the same for both.
"""
from __future__ import annotations

import math

import numpy as np

#: The most output rows a run may ask for (a frame of about 2 GB); `output_times` refuses
#: more, naming this limit. Raise it here for a longer or finer run.
MAX_ROWS = 10_000_000

#: The paper's retained set: five modes per state. The output (and OpenSees') step must
#: resolve all of them whatever the number of modes kept, so that a peak read off the grid
#: is a peak.
RESOLVED_MODES = 5
SAMPLES_PER_PERIOD = 4


def step_limit(shortest_period: float) -> float:
    """The largest output step [s] allowed: a quarter of `shortest_period` [s], the shortest
    period among the `RESOLVED_MODES` lowest modes of every state and direction (15.5 ms
    at the baseline, so 3.9 ms). A peak read off a coarser grid misses the retained modes'
    extremes, and a Newmark step that coarse loses them."""
    return shortest_period / SAMPLES_PER_PERIOD


def check_step(limit: float, motion, dt: float, name: str = "dt") -> None:
    """Refuse a step coarser than `limit` [s], or a motion shorter than one step."""
    if dt > limit * (1.0 + 1e-12):
        raise ValueError(f"{name} = {dt:.4g} s is too coarse: it must be <= {limit:.4g} s, a "
                         f"quarter of the shortest period of the {RESOLVED_MODES} lowest modes "
                         "of each state, or the grid misses their peaks")
    if motion.t_end < dt:
        raise ValueError(f"the motion ends at t_end = {motion.t_end:.4g} s, before one step of "
                         f"{name} = {dt:.4g} s")


def default_step(limit: float, motion) -> float:
    """The output step [s] when none is given: the motion's (T/200 for a harmonic one, the
    sample interval of a record), divided by the smallest integer that brings it within
    `limit` [s] for a stiff bridge, so that a record's samples stay on the grid."""
    natural = motion.default_dt()
    return natural / max(1, math.ceil(natural / limit - 1e-9))


def output_times(t_end: float, dt: float) -> np.ndarray:
    """The output grid 0, dt, 2 dt, ... [s], the same for every solver, ending at t_end
    itself: when t_end is not a whole number of steps, it is appended as a shorter last
    step. More than `MAX_ROWS` points are refused."""
    rows = t_end / dt + 1.0
    if rows > MAX_ROWS:
        raise ValueError(f"the output grid would have {rows:.3g} rows (t_end = {t_end:.4g} s at "
                         f"dt = {dt:.3g} s), over the limit of {MAX_ROWS:.3g} "
                         "(bridge.timegrid.MAX_ROWS): give a coarser dt or a shorter motion")
    n = int(math.floor(t_end / dt + 1e-9))
    times = dt * np.arange(n + 1)
    if t_end - times[-1] > 1e-9 * dt:
        times = np.append(times, t_end)
    return times
