"""Analytic shear-key collisions (Eq 34-36 as switched states)."""
import numpy as np
import pytest

import analytic
from bridge import GroundMotion


@pytest.fixture(scope="module")
def keyed(baseline):
    """T = 0.3 s: without keys the bearing deforms up to 136 mm, the gap is 50 mm."""
    return analytic.solve(baseline, GroundMotion.harmonic(0.3), shear_keys=True)


def test_key_force_follows_the_cushion_law(baseline, keyed):
    frame = keyed.frame
    d, kp = baseline.shear_key_gap, baseline.shear_key_kp
    expected = kp * np.clip(np.abs(frame.bearing_y) - d, 0.0, None)
    np.testing.assert_allclose(frame.shear_key_force, expected, atol=1e-9 * expected.max())
    assert frame.shear_key_force.max() > 0.0


def test_impacts_are_located_and_alternate_with_releases(keyed):
    key_events = [ev for ev in keyed.events if ev.kind in ("impact", "release")]
    assert key_events
    for side in (+1, -1):
        kinds = [ev.kind for ev in key_events if ev.side == side]
        assert all(a != b for a, b in zip(kinds, kinds[1:]))
        assert not kinds or kinds[0] == "impact"
    for ev in key_events:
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
    assert np.ptp(energy) / energy.mean() < 1e-10
