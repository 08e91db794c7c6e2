"""OpenSees shear keys: gap elements on both sides, events located in the step."""
import numpy as np
import pytest

from compare.verify import gates


@pytest.fixture(scope="module")
def keyed(keyed_runs):
    """(with keys, without) at T = 0.3 s (`conftest.keyed_runs`)."""
    return keyed_runs["opensees"], keyed_runs["opensees, no keys"]


def test_no_key_switch_is_taken_late(keyed):
    with_keys, _ = keyed
    assert with_keys.meta["stepping"]["late_switches"] == 0


def test_keys_are_off_by_default(keyed):
    _, without = keyed
    assert without.peak("bearing_y") > 0.1
    assert np.all(without.frame.shear_key_force == 0.0)


def test_analytic_collisions_match_opensees(keyed_runs):
    """The two solvers' peak collision forces within the gate's tolerance, every collision
    start within one output step (T = 0.3 s, V/H = 0.65: 10 collisions)."""
    an, fe = keyed_runs["analytic"], keyed_runs["opensees"]
    assert an.peak("shear_key_force") == pytest.approx(
        fe.peak("shear_key_force"), rel=gates.KEY_FORCE_TOLERANCE_PCT / 100.0)
    starts_an, starts_fe = an.event_times("impact"), fe.event_times("impact")
    assert len(starts_an) == len(starts_fe)
    dt = an.time[1] - an.time[0]
    assert np.max(np.abs(np.subtract(starts_an, starts_fe))) < dt


def test_each_key_state_gets_its_own_modal_damping(keyed):
    """A key engaged adds K_p: a state of its own, whose modes the analytic solver damps
    with 2 zeta omega (Eq 15). OpenSees computes the modes of each such state too (once at
    the start, once per coupling change and per key impact or release); with the damping
    of the state before the impact, the later collisions drifted apart by more than a step
    on a 27 m span over a 14 m pier."""
    with_keys, _ = keyed
    key_switches = sum(e.kind in ("impact", "release") for e in with_keys.events)
    couplings = sum(e.kind in ("separation", "recontact") for e in with_keys.events)
    assert key_switches > 0
    assert with_keys.meta["stepping"]["damped_states"] == 1 + key_switches + couplings
