"""The horizontal switched problem of a multi-span bridge (analytic.horizontal):
each bearing's coupling follows its own vertical contact history, each pier's shear keys
impact and release on their own."""
import numpy as np
import pytest

from analytic.horizontal import coupling_schedules, solve_horizontal
from analytic.vertical import solve_vertical
from bridge import GroundMotion
from bridge.timegrid import output_times

T_OUT = output_times(1.5, 0.001)


@pytest.fixture
def three(baseline):
    return baseline.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                            cap_mass=(3.0e5, 5.0e5))


def test_each_bearing_couples_while_its_own_bearing_is_in_contact(three):
    motion = GroundMotion.harmonic(0.2, vh=1.0, t_end=1.5)
    vertical = solve_vertical(three, motion, 5, 0.0, "full", T_OUT)
    solved = solve_horizontal(three, motion, 5, "modal", False, "full", vertical.intervals,
                              T_OUT)
    out, coupled = solved.out, solved.coupled
    assert (coupled == vertical.in_contact).all()
    assert not (coupled[:, 0] == coupled[:, 1]).all()
    # an open bearing carries no horizontal force
    assert np.all(out["bearing_force_y"][~coupled] == 0.0)
    initial, changes = coupling_schedules(vertical.intervals, 2, "paper")
    assert initial == (True, True) and [j for _, (j, on) in changes] == [0, 1]
    assert not any(on for _, (_, on) in changes)


def test_each_piers_keys_impact_and_release_on_their_own(three):
    """A strong motion: both piers' keys are struck; a key pushes only (compression) and
    only while engaged, and each impact's deformation is at its gap (the girder lifted off
    both bearings slides out to the keys)."""
    motion = GroundMotion.harmonic(0.3, vh=1.5, t_end=1.5)
    vertical = solve_vertical(three, motion, 5, 0.0, "full", T_OUT)
    solved = solve_horizontal(three, motion, 5, "modal", True, "full", vertical.intervals,
                              T_OUT)
    out, events = solved.out, solved.events
    assert {e.support for e in events if e.kind == "impact"} == {1, 2}
    assert max(abs(e.residual_m) for e in events) < 1e-10
    assert np.all(out["shear_key_force"] >= -1e-6 * np.abs(out["shear_key_force"]).max())


def test_with_bilateral_bearings_the_sway_is_linear_in_the_motion(three):
    base = GroundMotion.harmonic(0.3, vh=0.5, t_end=1.0)
    t = output_times(1.0, 0.001)
    history = [(0.0, 1.0, (True, True))]
    one = solve_horizontal(three, base, 5, "modal", False, "none", history, t).out
    two = solve_horizontal(three, base.scaled(2.0), 5, "modal", False, "none", history,
                           t).out
    for name in ("girder_y", "pier_base_moment"):
        assert np.allclose(two[name], 2.0 * one[name], rtol=0.0,
                           atol=1e-10 * np.abs(one[name]).max())
