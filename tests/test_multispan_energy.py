"""Energy balance of a multi-span bridge through its switches (both directions): the
vertical energy (kinetic, strain, gravity's potential) is constant in free vibration across
every landing and lift-off, and what the vertical damping dissipates is what it loses; the
horizontal energy is constant between switches, loses the released spring's energy where a
bearing lets go and gains nothing where one re-engages unstrained or a key strikes."""
import numpy as np
import pytest

import analytic
import rounding
from analytic.horizontal import solve_horizontal
from analytic.vertical import solve_vertical
from bridge import Bridge, GroundMotion
from bridge.timegrid import output_times

THREE = Bridge.baseline().replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                                  cap_mass=(3.0e5, 5.0e5))
#: 0.6 s of strong shaking, then free vibration to 1.5 s
MOTION = GroundMotion.harmonic(0.3, vh=1.5, duration=0.6, t_end=1.5)
T = output_times(1.5, 0.001)
FREE = T > 0.6 + 1e-9


@pytest.fixture(scope="module")
def vertical():
    return solve_vertical(THREE, MOTION, 10, 0.0, "full", T)


def test_the_vertical_energy_is_constant_through_free_landings(vertical):
    """Every bearing switches at zero gap, where its spring holds nothing: the energy is
    continuous across each of the free vibration's switches and constant (to 1e-9)."""
    assert sum(e.time > 0.6 for e in vertical.events) >= 10
    assert {e.support for e in vertical.events if e.time > 0.6} == {1, 2}
    energy = vertical.energy[FREE]
    assert np.ptp(energy) <= 1e-9 * energy.max()
    assert abs(vertical.energy[0]) <= 1e-12 * energy.max()    # at rest in contact


def test_the_vertical_damping_dissipates_what_the_energy_loses():
    damped = solve_vertical(THREE, MOTION, 10, 0.05, "full", T)
    energy = damped.energy[FREE]
    lost = energy[0] - energy[-1]
    dissipated = np.trapezoid(damped.damping_power[FREE], T[FREE])
    assert lost > 0.1 * energy[0]
    assert dissipated == pytest.approx(lost, rel=1e-3)      # the trapezoid rule's error


@pytest.mark.parametrize("shear_keys", [False, True], ids=["bearings", "shear keys"])
def test_the_horizontal_energy_is_constant_between_switches_and_never_gained(vertical,
                                                                              shear_keys):
    # a 20 mm gap: the keys strike in the free vibration too
    bridge = THREE.replace(shear_key_gap=0.02) if shear_keys else THREE
    solved = solve_horizontal(bridge, MOTION, 5, "none", shear_keys, "full",
                              vertical.intervals, T)
    out, coupled, events = solved.out, solved.coupled, solved.events
    energy = out["energy"]
    changed = np.any(coupled[1:] != coupled[:-1], axis=1)
    struck = np.zeros(T.size - 1, dtype=bool)
    for e in events:
        struck[np.searchsorted(T, e.time) - 1] = True
    switch = np.flatnonzero((changed | struck) & FREE[1:])
    assert switch.size >= 10
    if shear_keys:
        assert any(e.kind == "impact" and e.time > 0.6 for e in events)
    scale = np.abs(energy[FREE]).max()
    for start, stop in zip(switch[:-1] + 1, switch[1:]):
        if stop - start >= 2:
            assert np.ptp(energy[start:stop + 1]) <= 1e-9 * scale
    # a switch's projection rounds the state by the trial space's round-off, the energy
    # (quadratic in it) by twice that: 5.7e-8 here, where a re-engagement was seen to gain
    # 1.5e-9 of the energy on one machine, more than the 1e-9 this once allowed
    gain = 2.0 * rounding.trial_space_rounding(bridge, 5, "horizontal")
    assert np.all(energy[switch + 1] <= energy[switch] + gain * scale)


def test_a_response_carries_the_whole_bridge_energies():
    resp = analytic.solve(THREE, GroundMotion.harmonic(0.2, vh=1.0, t_end=0.5))
    for name in ("horizontal_energy", "vertical_energy", "vertical_damping_power"):
        assert name in resp.frame and np.isfinite(resp.frame[name]).all()
