"""Shear-key physics every solver of the registry must show, on one keyed case
(`conftest.keyed_runs`: T = 0.3 s, the bearing would deform 136 mm, the gap is 50 mm)."""
import numpy as np
import pytest

from compare.run.solvers import SOLVERS

#: how closely each solver's key force follows the cushion law of its own deformation,
#: relative to the peak force: the analytic one to round-off, OpenSees to its gap
#: element's convergence tolerance
LAW_TOLERANCE = {"analytic": 1e-9, "opensees": 1e-6}


@pytest.mark.parametrize("solver", list(SOLVERS))
def test_key_force_follows_the_cushion_law(baseline, keyed_runs, solver):
    frame = keyed_runs[solver].frame
    pier = baseline.pier(1)
    d, kp = pier.shear_key_gap, pier.shear_key_kp
    expected = kp * np.clip(np.abs(frame.bearing_y) - d, 0.0, None)
    np.testing.assert_allclose(frame.shear_key_force, expected,
                               atol=LAW_TOLERANCE[solver] * expected.max())
    assert frame.shear_key_force.max() > 0.0
    assert np.all(frame.shear_key_force[np.abs(frame.bearing_y) < d] == 0.0)


@pytest.mark.parametrize("solver", list(SOLVERS))
def test_impacts_and_releases_alternate_per_key(keyed_runs, solver):
    events = [ev for ev in keyed_runs[solver].events if ev.kind in ("impact", "release")]
    assert events
    for side in (+1, -1):
        kinds = [ev.kind for ev in events if ev.side == side]
        assert all(a != b for a, b in zip(kinds, kinds[1:]))
        assert not kinds or kinds[0] == "impact"


@pytest.mark.parametrize("solver", list(SOLVERS))
def test_keys_limit_the_bearing_deformation(keyed_runs, solver):
    # the gap is closed and the cushion compressed, but far less than the free 136 mm
    peak = keyed_runs[solver].peak("bearing_y")
    assert 0.05 < peak < keyed_runs["opensees, no keys"].peak("bearing_y")
