"""Analytic shear-key collisions (Eq 34-36 as switched states)."""
import numpy as np
import pytest

import analytic
import rounding
from bridge import GroundMotion


@pytest.fixture(scope="module")
def keyed(keyed_runs):
    return keyed_runs["analytic"]


def test_impacts_are_located_to_the_exact_solution(keyed):
    for ev in keyed.events:
        if ev.kind in ("impact", "release"):
            assert abs(ev.residual_m / ev.rate_m_s) < 1e-9      # timing error [s]


def test_keys_off_by_default_and_limit_the_deformation(baseline, keyed):
    free = analytic.solve(baseline, GroundMotion.harmonic(0.3))
    assert np.all(free.frame.shear_key_force == 0.0)
    assert keyed.peak("bearing_y") < free.peak("bearing_y")


def test_undamped_collisions_conserve_energy(baseline):
    """Without damping and with the vertical switching off, the cushions are elastic: the
    mechanical energy is constant through every impact and release in free vibration. With
    the bearing engaged throughout it takes 2 g to reach the gap (60 mm)."""
    motion = GroundMotion.harmonic(0.3, amplitude=20.0, duration=1.0, t_end=2.0)
    resp = analytic.solve(baseline, motion, shear_keys=True, damping="none", switching="none")
    free = resp.frame.loc[1.0 + 1e-9:]
    assert any(1.0 < ev.time for ev in resp.events)          # impacts in free vibration
    energy = free.horizontal_energy.to_numpy()
    # each impact and release projects the state, rounding the field by the trial space's
    # round-off and the energy by twice it (1.7e-13 seen alone; a fixed 1e-10 failed once
    # on two test workers, in another BLAS state)
    switches = sum(1 for ev in resp.events if ev.time > 1.0)
    bound = 2.0 * switches * rounding.trial_space_rounding(baseline, 5, "horizontal")
    assert np.ptp(energy) / energy.mean() < bound
