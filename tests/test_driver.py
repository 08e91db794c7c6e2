"""`analytic.driver.drive` on a toy switched system with closed-form answers: one mode whose
frequency changes at a scheduled instant, and a watched switch back."""
import math

import numpy as np
import pytest

from analytic.driver import drive
from analytic.events import Watch
from analytic.propagate import ModalSystem
from bridge import Event

OMEGA = {"slow": 10.0, "fast": 20.0}      # [rad/s]


class Toy:
    """q'' + w_state^2 q = 0; the field q is the same coordinate in both states."""

    def __init__(self, t_out, watch_level=None):
        self.t_out, self.level = t_out, watch_level
        self.q = np.full(t_out.size, np.nan)

    def system(self, state):
        return ModalSystem.build(np.array([OMEGA[state]]), np.zeros((1, 1)), np.array([0.0]),
                                 np.array([0.0]))

    def watches(self, state):
        if self.level is None or state != "fast":
            return []
        return [Watch(np.array([1.0]), self.level, -1.0)]       # q falling through level

    def scan_step(self, state):
        return 0.005

    def record(self, state):
        def record(mask, q, qd):
            self.q[mask] = q[:, 0]
        return record

    def on_watch(self, state, which, t, q, qd):
        return "slow", q, qd, Event("separation", t)

    def on_schedule(self, state, change, q, qd):
        return change, q, qd


def closed_form(t, switch):
    """q = 0.01 cos(10 t), then the 20 rad/s oscillation from its state at `switch`."""
    q0, v0 = 0.01 * math.cos(10 * switch), -0.1 * math.sin(10 * switch)
    w, s = OMEGA["fast"], np.asarray(t) - switch
    return np.where(s < 0, 0.01 * np.cos(10 * np.asarray(t)),
                    q0 * np.cos(w * s) + v0 / w * np.sin(w * s))


def test_a_scheduled_switch_changes_the_state_at_its_instant():
    t_out = np.linspace(0.0, 1.0, 201)
    toy, seen = Toy(t_out), []
    intervals, events = drive(toy, "slow", np.array([0.01]), np.array([0.0]), 0.0, 1.0, [],
                              t_out, schedule=[(0.3, "fast")], observers=(seen.append,))
    assert [(a, b, s) for a, b, s in intervals] == [(0.0, 0.3, "slow"), (0.3, 1.0, "fast")]
    assert events == [] and len(seen) == 1 and seen[0].cause == "schedule"
    np.testing.assert_allclose(toy.q, closed_form(t_out, 0.3), atol=1e-14)


def test_a_watched_switch_ends_the_interval_where_the_function_crosses():
    t_out = np.linspace(0.0, 1.0, 201)
    toy = Toy(t_out, watch_level=-0.005)
    intervals, events = drive(toy, "slow", np.array([0.01]), np.array([0.0]), 0.0, 1.0, [],
                              t_out, schedule=[(0.3, "fast")])
    t_hit = events[0].time
    np.testing.assert_allclose(closed_form(t_hit, 0.3), -0.005, atol=1e-15)
    assert intervals[1] == (0.3, pytest.approx(t_hit), "fast")
    assert intervals[2][2] == "slow" and intervals[2][1] == 1.0
    assert np.all(np.isfinite(toy.q))          # every output time recorded, t_end too
