"""The output time grid shared by both solvers, and the checks on its step."""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

#: The paper's retained set: five modes per state. The output (and OpenSees') step must
#: resolve all of them whatever n_modes is, so that a peak read off the grid is a peak.
RESOLVED_MODES = 5
SAMPLES_PER_PERIOD = 4


@lru_cache(maxsize=64)
def coarsest_step(bridge) -> float:
    """The largest output step [s] allowed: a quarter of the shortest period among the five
    lowest modes of every state and direction (15.5 ms at the baseline, so 3.9 ms).

    The analytic time integration is exact at any step, but a peak read off a grid coarser
    than this misses the retained modes' extremes, and OpenSees' Newmark step loses them."""
    from .modes import periods
    shortest = min(float(np.min(periods(bridge, d, s, RESOLVED_MODES)))
                   for d in ("horizontal", "vertical") for s in ("contact", "separated"))
    return shortest / SAMPLES_PER_PERIOD


def check_step(bridge, motion, dt: float, name: str = "dt") -> None:
    """Refuse a step too coarse for the retained modes, or a motion shorter than one step."""
    limit = coarsest_step(bridge)
    if dt > limit * (1.0 + 1e-12):
        raise ValueError(f"{name} = {dt:.4g} s is too coarse: it must be <= {limit:.4g} s, a "
                         f"quarter of the shortest period of the {RESOLVED_MODES} lowest modes "
                         "of each state, or the grid misses their peaks")
    if motion.t_end < dt:
        raise ValueError(f"the motion ends at t_end = {motion.t_end:.4g} s, before one step of "
                         f"{name} = {dt:.4g} s")


def default_step(bridge, motion) -> float:
    """The output step [s] when none is given: the motion's (T/200 for a harmonic one, the
    sample interval of a record), refined to `coarsest_step` for a stiff bridge."""
    return min(motion.default_dt(), coarsest_step(bridge))


def output_times(t_end: float, dt: float) -> np.ndarray:
    """The output grid 0, dt, 2 dt, ... <= t_end [s], shared with the finite-element solver."""
    n = int(math.floor(t_end / dt + 1e-9))
    return dt * np.arange(n + 1)
