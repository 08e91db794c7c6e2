"""One driver for a switched linear system (paper §2.4-2.5), used by both directions.

Between switches the system is linear in its current state and is propagated exactly
(`analytic.pieces.advance`); the state changes where a watched switching function crosses
zero (located on the exact solution by `analytic.events.find_crossing`) or at instants given
in advance (the horizontal coupling follows the vertical contact history). What a state is,
which functions it watches and what a switch does are the direction's business: it hands the
driver a `SwitchedSystem`. The driver owns the loop and nothing else; recording, energy and
diagnostics are the system's recorders and the driver's observers.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Protocol

import numpy as np

from bridge.contract import Event

from .events import Watch, find_crossing
from .pieces import advance
from .propagate import ModalSystem


class SwitchedSystem(Protocol):
    """What a direction tells the driver about its states (any hashable frozen value)."""

    def system(self, state) -> ModalSystem:
        """The modal equations of `state` (with its constant loads)."""

    def watches(self, state) -> list[Watch]:
        """The switching functions `state` watches; empty for none."""

    def scan_step(self, state) -> float:
        """The scan spacing [s] for the watched functions of `state`."""

    def record(self, state) -> Callable[[np.ndarray, np.ndarray, np.ndarray], None]:
        """record(mask, q, qdot): store the outputs at the output times `mask`."""

    def on_watch(self, state, which: int, t: float, q: np.ndarray, qd: np.ndarray
                 ) -> tuple[Any, np.ndarray, np.ndarray, Event]:
        """Watch `which` crossed at t with fields (q, qd): the new state, the fields
        carried into it, and the event."""

    def on_schedule(self, state, change, q: np.ndarray, qd: np.ndarray
                    ) -> tuple[Any, np.ndarray, np.ndarray]:
        """A scheduled `change`: the new state and the fields carried into it."""

    def describe(self) -> "Description":
        """Its kinds of state and their switches as data (for the compiled loop): all of
        them, or those built so far, a switch into another one marked -1."""

    def extend(self, kind, which: int, t: float) -> None:
        """Build the kind that watch `which` (>= 0) or scheduled change -1 - which of
        `kind` leads to at t [s], so that `describe` holds it next (the compiled loop calls
        it where it reaches a kind marked -1; a system that describes all its kinds never
        gets it)."""

    def event(self, kind, which: int, t: float, value: float, rate: float) -> Event:
        """The event of watch `which` of `kind` crossing at t [s], its watched quantity
        (`Watch.vector` . q) at `value` [m] and `rate` [m/s]: the one place both paths
        turn a switch into an `Event`."""

    def state_of(self, kind, offsets: np.ndarray):
        """The state of `kind` with its springs at `offsets` [m]."""

    def record_all(self, kinds: list, index: np.ndarray, offsets: np.ndarray, Q: np.ndarray,
                   QD: np.ndarray) -> None:
        """`record` of every output time at once, each in its kind kinds[index] with the
        springs' `offsets` [m] there (the compiled loop's fields)."""


@dataclass(frozen=True)
class Description:
    """A switched system as data: what `analytic.switched_kernel` runs.

    kinds : its kinds of state (a state up to its springs' offsets), S of them
    systems : each kind's `ModalSystem` with its constant load at zero offsets
    rotations : each kind's modes in the shared trial space (r, r), for the projections
    watches : each kind's watched functions (`Watch`)
    scan_steps : each kind's scan step [s]
    after_watch : per kind s, the index of the kind after each of its watches j
    after_schedule : (S, C) the index of the kind after scheduled change c
    springs : (S, nc, r) the deformation vectors of the springs that re-engage at an
        offset, stiffness (nc,) theirs [N/m], engaged (S, nc) whether each acts in a kind
    resets : (C,) the spring whose offset change c sets (-1 none)
    """

    kinds: list
    systems: list
    rotations: list
    watches: list
    scan_steps: list
    after_watch: list
    after_schedule: np.ndarray
    springs: np.ndarray
    stiffness: np.ndarray
    engaged: np.ndarray
    resets: np.ndarray


#: The most switches per second of motion a run may have; more are refused (a bridge or a
#: motion outside what the model is for, which would otherwise run on without an answer).
MAX_EVENTS_PER_SECOND = 5_000
#: The most scan points a watched state may need over the motion (its scan step against
#: t_end); more are refused, naming the mode that sets the step.
MAX_SCAN_POINTS = 20_000_000


def check_budget(model, state, t0: float, t_end: float, events: int) -> None:
    """Refuse a run that would not come to an answer: too fine a scan, or too many switches."""
    span = max(t_end - t0, 1e-12)
    if model.watches(state):
        h = model.scan_step(state)
        if span / h > MAX_SCAN_POINTS:
            raise ValueError(
                f"the switching scan would need {span / h:.3g} points ({span:.3g} s at "
                f"{h:.3g} s, a tenth of the shortest period of the modes carrying the bearing's "
                f"gap), over the limit of {MAX_SCAN_POINTS:.3g} "
                "(analytic.driver.MAX_SCAN_POINTS): the bridge's members or bearing are so stiff "
                "that its modes are far outside a bridge's (check the span and the stiffnesses)")
    if events > MAX_EVENTS_PER_SECOND * max(t_end, 1.0):
        raise ValueError(
            f"{events} switches by t = {t0:.4g} s, over the limit of {MAX_EVENTS_PER_SECOND} per "
            "second of motion (analytic.driver.MAX_EVENTS_PER_SECOND): the contact chatters "
            "(a bearing far stiffer than the girder, or an excitation far beyond the model's "
            "range)")


@dataclass(frozen=True)
class Switch:
    """What an observer sees at a switch: the instant [s], the cause ("watch" or
    "schedule"), the states and the modal fields before and after."""

    time: float
    cause: str
    before: Any
    after: Any
    q_before: np.ndarray
    qd_before: np.ndarray
    q_after: np.ndarray
    qd_after: np.ndarray


def drive(model: SwitchedSystem, state, q: np.ndarray, qd: np.ndarray, t0: float,
          t_end: float, segments, t_out: np.ndarray, schedule=(), observers=()
          ) -> tuple[list[tuple[float, float, Any]], list[Event]]:
    """Integrate `model` from (state, q, qd) at t0 [s] to t_end [s].

    schedule : (time [s], change) pairs in time order, applied by `model.on_schedule`
    observers : callables observer(Switch), told of every switch

    Returns the state intervals (t_start, t_stop, state) and the located events.
    """
    schedule = list(schedule)
    intervals, events, checked = [], [], set()
    t = t0
    while t < t_end - 1e-12:
        if state not in checked or len(events) % 100 == 99:
            check_budget(model, state, t, t_end, len(events))
            checked.add(state)
        # a change scheduled at or before t (a watched switch landed on it) applies at once
        t_stop = schedule[0][0] if schedule else t_end
        system = model.system(state)
        z = system.to_modal(q, qd)
        watches = model.watches(state)
        hit = (find_crossing(system, watches, z, t, t_stop, segments, model.scan_step(state))
               if watches else None)
        tb = t_stop if hit is None else hit[0]
        z = advance(system, z, t, tb, segments, t_out, model.record(state),
                    last=hit is None and not schedule)
        rows_q, rows_qd = system.displacement_velocity(z[None, :])
        q, qd = rows_q[0], rows_qd[0]
        if hit is None and not schedule:
            intervals.append((t, tb, state))
            break
        if hit is not None:
            cause = "watch"
            new, q_new, qd_new, event = model.on_watch(state, hit[1], tb, q, qd)
            events.append(event)
        else:
            cause = "schedule"
            new, q_new, qd_new = model.on_schedule(state, schedule.pop(0)[1], q, qd)
        intervals.append((t, tb, state))
        for observe in observers:
            observe(Switch(tb, cause, state, new, q, qd, q_new, qd_new))
        state, q, qd, t = new, q_new, qd_new, tb
    return intervals, events
