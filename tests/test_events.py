"""The root-finding pieces of `analytic.events` alone, on one undamped mode whose
switching instants are known in closed form (free vibration q = A cos(w t) and friends)."""
import math

import numpy as np
import pytest

from analytic.events import (Watch, Watched, candidates, find_crossing, graze_root,
                             hermite_root, newton, short_excursion)
from analytic.propagate import ModalSystem

OMEGA = 10.0            # [rad/s]


def oscillator(q0: float, v0: float, load: float = 0.0):
    """One undamped mode q'' + w^2 q = load [m/s2], and its modal state at t = 0."""
    system = ModalSystem.build(np.array([OMEGA]), np.zeros((1, 1)), np.array([0.0]),
                               np.array([load]))
    return system, system.to_modal(np.array([q0]), np.array([v0]))


def test_hermite_root_is_exact_for_a_cubic():
    f = lambda t: (t - 0.3) * (t + 1.0) * (t + 2.0)       # noqa: E731
    df = lambda t: (t + 1) * (t + 2) + (t - 0.3) * (t + 2) + (t - 0.3) * (t + 1)  # noqa: E731
    root = hermite_root(0.0, 1.0, f(0.0), f(1.0), df(0.0), df(1.0))
    assert root == pytest.approx(0.3, abs=1e-7)            # 24 bisections of the cubic


def test_newton_polishes_a_bracketed_crossing_to_1e13_s():
    system, z = oscillator(0.01, 0.0)                     # q = 0.01 cos(10 t)
    f = Watched(system, [Watch(np.array([1.0]), 0.005, 1.0)], None, 0.0, z)
    exact = (2 * math.pi - math.acos(0.5)) / OMEGA         # q rising through 5 mm
    left, right = exact - 0.01, exact + 0.02
    (vl, vr), (rl, rr) = f.values(np.array([left, right]))
    root = newton(f, 0, left, right, vl[0], vr[0], rl[0], rr[0])
    assert root == pytest.approx(exact, abs=1e-13)


def test_candidates_flag_crossings_and_possible_grazes():
    taus = np.array([0.0, 1.0, 2.0, 3.0])
    vals = np.array([[-1.0], [-0.1], [-0.1], [0.5]])
    rates = np.array([[0.1], [1.0], [-1.0], [1.0]])
    crossing, graze = candidates(taus, vals, rates)
    assert crossing[:, 0].tolist() == [False, False, True]
    # step 1-2: rate falls through zero and both tangents reach zero inside the step
    assert graze[:, 0].tolist() == [False, True, False]


def test_a_graze_between_scan_points_is_found():
    system, z = oscillator(0.01, 0.0)
    level = 0.01 * (1.0 - 1e-7)                             # 1 nm below the crest
    watch = Watch(np.array([1.0]), level, 1.0)
    exact = (2 * math.pi - math.acos(level / 0.01)) / OMEGA
    assert graze_root(Watched(system, [watch], None, 0.0, z), 0, 0.6, 0.66) \
        == pytest.approx(exact, abs=1e-9)
    # the scan (10 ms between points) sees the function negative at every point
    hit = find_crossing(system, [watch], z, 0.0, 1.0, [], 0.01)
    assert hit[1] == 0 and hit[0] == pytest.approx(exact, abs=1e-9)


def test_a_dip_shorter_than_a_scan_step_is_found_after_a_switch():
    system, z = oscillator(0.0, 0.1)                        # q = 0.01 sin(10 t)
    watch = Watch(np.array([1.0]), 0.0, -1.0)               # -q: zero, dips, rises at pi/10
    f = Watched(system, [watch], None, 0.0, z)
    assert short_excursion(f, 0, 0.0, 0.5) == pytest.approx(math.pi / OMEGA, abs=1e-12)
    hit = find_crossing(system, [watch], z, 0.0, 1.0, [], 0.5)
    assert hit == (pytest.approx(math.pi / OMEGA, abs=1e-12), 0)


def test_a_tangency_switches_back_at_once():
    system, z = oscillator(0.0, 0.0, load=OMEGA**2 * 0.01)  # q = 0.01 (1 - cos 10 t) >= 0
    watch = Watch(np.array([1.0]), 0.0, 1.0)
    assert short_excursion(Watched(system, [watch], None, 0.0, z), 0, 0.0, 0.5) is None
    assert find_crossing(system, [watch], z, 0.0, 1.0, [], 0.5) == (0.0, 0)


def test_no_crossing_gives_none_and_the_earliest_of_two_watches_wins():
    system, z = oscillator(0.01, 0.0)
    assert find_crossing(system, [Watch(np.array([1.0]), 0.02, 1.0)], z, 0.0, 1.0, [],
                         0.01) is None
    watches = [Watch(np.array([1.0]), 0.005, 1.0), Watch(np.array([1.0]), 0.005, -1.0)]
    t, which = find_crossing(system, watches, z, 0.0, 1.0, [], 0.01)
    # -(q - 5 mm) rises first, when q falls through 5 mm at w t = pi/3
    assert which == 1 and t == pytest.approx(math.acos(0.5) / OMEGA, abs=1e-12)
