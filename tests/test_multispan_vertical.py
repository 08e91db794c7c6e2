"""The vertical switched problem of a multi-span bridge (analytic.vertical): each
bearing separates and lands on its own, compression-only, from the exact static state."""
import numpy as np
import pytest

from analytic.continuous import static_reactions
from analytic.vertical import solve_vertical
from bridge import GroundMotion
from bridge.timegrid import output_times

T_OUT = output_times(2.0, 0.001)


@pytest.fixture
def three(baseline):
    return baseline.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                            cap_mass=(3.0e5, 5.0e5))


def test_each_bearing_separates_and_lands_on_its_own(three):
    """A strong vertical harmonic: both bearings of a three-span bridge lift off, each at
    the instants its own gap crosses zero; a bearing in contact pushes, an open one carries
    nothing, never a pull."""
    result = solve_vertical(three, GroundMotion.harmonic(0.2, vh=1.0, t_end=2.0), 5, 0.0,
                            "full", T_OUT)
    supports = [e.support for e in result.events]
    assert supports.count(1) > 5 and supports.count(2) > 5
    for j in (1, 2):
        kinds = [e.kind for e in result.events if e.support == j]
        assert kinds == ["separation", "recontact"] * (len(kinds) // 2) + \
            ["separation"] * (len(kinds) % 2)
    assert max(abs(e.residual_m) for e in result.events) < 1e-10
    force, contact = result.contact_force, result.in_contact
    assert np.all(force[~contact] == 0.0)
    assert np.all(force[contact] >= -1e-6 * result.static_force.max())
    assert not np.all(contact[:, 0] == contact[:, 1])          # they part one at a time


def test_at_rest_the_bearings_carry_the_exact_static_forces(three):
    """From the static equilibrium under gravity, the bearings' forces are those of the
    continuous girder on its piers (continuous.static_reactions)."""
    result = solve_vertical(three, GroundMotion.harmonic(0.2, vh=1.0, t_end=0.01), 5, 0.0,
                            "full", output_times(0.01, 0.001))
    assert np.allclose(result.static_force, static_reactions(three)[0], rtol=1e-12, atol=0.0)
    assert np.allclose(result.contact_force[0], result.static_force, rtol=1e-12, atol=0.0)


def test_with_bilateral_bearings_the_response_is_linear_in_the_motion(three):
    """switching = "none": the bearings never open, and the motion's response (about the
    static state) doubles with the motion."""
    base = GroundMotion.harmonic(0.2, vh=1.0, t_end=1.0)
    t = output_times(1.0, 0.001)
    one = solve_vertical(three, base, 5, 0.0, "none", t)
    two = solve_vertical(three, base.scaled(2.0), 5, 0.0, "none", t)
    assert not one.events and one.in_contact.all()
    change = one.contact_force - one.static_force
    assert np.allclose(two.contact_force - two.static_force, 2.0 * change, rtol=0.0,
                       atol=1e-9 * np.abs(change).max())
    assert change.min() < -one.static_force.min()              # with the bearings unilateral
                                                               # they would have opened
