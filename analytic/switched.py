"""Run a switched system on one backend, chosen here: the compiled loop
(`analytic.switched_kernel`) where it applies, the numpy driver (`analytic.driver.drive`,
the reference) otherwise, with the reason. Either way the result is the same record: the
system's outputs filled, the state intervals, the events (made by the system's one
`event` method) and the scheduled switches with the fields on both sides.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernel, modal_kernel, switched_kernel
from .driver import Switch, drive


@dataclass
class SwitchedRun:
    """intervals : (t_start [s], t_stop [s], state) of the run (on the compiled path the
    kinds of state, up to the springs' offsets); events : the watched switches
    (`bridge.contract.Event`); scheduled : the scheduled switches (`analytic.driver.Switch`);
    replay : on the compiled path, what observing the same run on other output times needs
    (`analytic.switched_kernel.Replay`: its switches and each state interval's start);
    None on the numpy driver's;
    backend : "compiled"; else "numpy: <why the compiled loop did not run it>" (numba
    absent or switched off), or "numpy, compiled search: <why>" (the numpy driver with the
    compiled switching search: a motion of two record runs, more switches than the loop's
    arrays hold, ...)."""

    intervals: list
    events: list
    scheduled: list
    backend: str
    replay: switched_kernel.Replay | None = None


def run(model, segments, start, q0: np.ndarray, qd0: np.ndarray, schedule,
        t_out: np.ndarray, replay: switched_kernel.Replay | None = None) -> SwitchedRun:
    """Integrate `model` (an `analytic.driver.SwitchedSystem`) from `start` with fields
    (q0, qd0) at t = 0 to t_out[-1] [s] over `schedule` ((time [s], change) pairs), its
    outputs recorded at t_out. `replay` (`SwitchedRun.replay` of a run of the same system,
    motion, start and schedule to the same end) observes that run on t_out instead of
    running it again (`analytic.switched_kernel.observe`); the numpy driver runs it again
    regardless, to the same switches (tests/test_expsum.py holds the two paths together)."""
    raw = switched_kernel.drive(model, segments, start, np.concatenate([q0, qd0]),
                                schedule, t_out, replay)
    if isinstance(raw, modal_kernel.Fallback):
        scheduled = []

        def keep(switch: Switch) -> None:
            if switch.cause == "schedule":
                scheduled.append(switch)

        intervals, events = drive(model, start, q0, qd0, 0.0, float(t_out[-1]), segments,
                                  t_out, schedule, observers=(keep,))
        # the numpy driver still locates each switch with the compiled search where numba
        # runs (`analytic.events.Watched.next_crossing`): the name says which ran
        driver = "numpy, compiled search" if kernel.USE_COMPILED else "numpy"
        return SwitchedRun(intervals, events, scheduled, f"{driver}: {raw.reason}")
    kinds = raw.kinds
    model.record_all(kinds, raw.kind, raw.offset, raw.Q, raw.QD)
    events = [model.event(kinds[k], which, t, value, rate)
              for t, k, which, value, rate in raw.watched]
    scheduled, before = [], np.zeros(raw.offset.shape[1])
    for t, q, qd, q_new, qd_new, after, k0, k1 in raw.scheduled:
        scheduled.append(Switch(t, "schedule", model.state_of(kinds[k0], before),
                                model.state_of(kinds[k1], after), q, qd, q_new, qd_new))
        before = after
    intervals = [(t0, t1, kinds[k]) for t0, t1, k in raw.intervals]
    return SwitchedRun(intervals, events, scheduled, "compiled", raw.replay)
