"""OpenSees shear keys: gap elements on both sides, events located in the step."""
import numpy as np
import pytest

from bridge import GroundMotion


@pytest.fixture(scope="module")
def keyed(baseline):
    """T = 0.3 s: the bearing deformation reaches about 136 mm without keys, d = 50 mm."""
    from compare.cases import Case, run_all
    motion = GroundMotion.harmonic(0.3)
    return tuple(run_all([Case(baseline, motion, "opensees", {"shear_keys": True}),
                          Case(baseline, motion, "opensees")], progress=False))


def test_key_force_follows_the_cushion_law(baseline, keyed):
    with_keys, _ = keyed
    frame = with_keys.frame
    d, kp = baseline.shear_key_gap, baseline.shear_key_kp
    expected = kp * np.clip(np.abs(frame.bearing_y) - d, 0.0, None)
    np.testing.assert_allclose(frame.shear_key_force, expected, atol=1e-6 * expected.max())
    assert frame.shear_key_force.max() > 0.0
    assert np.all(frame.shear_key_force[np.abs(frame.bearing_y) < d] == 0.0)


def test_impacts_and_releases_alternate_per_key(keyed):
    with_keys, _ = keyed
    for side in (+1, -1):
        kinds = [ev.kind for ev in with_keys.events if ev.side == side]
        assert all(a != b for a, b in zip(kinds, kinds[1:]))
        assert not kinds or kinds[0] == "impact"
    assert with_keys.meta["stepping"]["late_switches"] == 0


def test_keys_limit_the_bearing_deformation(keyed):
    with_keys, without = keyed
    assert without.peak("bearing_y") > 0.1
    assert with_keys.peak("bearing_y") < without.peak("bearing_y")
    assert np.all(without.frame.shear_key_force == 0.0)      # off by default


def test_analytic_collisions_match_opensees(baseline, keyed):
    """Issue 6: the two solvers' peak collision forces within 5 %, every collision start
    within one output step (T = 0.3 s, V/H = 0.65: 10 collisions)."""
    import analytic
    fe, _ = keyed
    an = analytic.solve(baseline, GroundMotion.harmonic(0.3), shear_keys=True)
    assert an.peak("shear_key_force") == pytest.approx(fe.peak("shear_key_force"), rel=0.05)
    starts_an, starts_fe = an.event_times("impact"), fe.event_times("impact")
    assert len(starts_an) == len(starts_fe)
    dt = an.time[1] - an.time[0]
    assert np.max(np.abs(np.subtract(starts_an, starts_fe))) < dt
