"""Both solvers on multi-span bridges, vertically: the analytic k-bearing switched system
(analytic.vertical_multispan) against the OpenSees model stepped bearing by bearing
(fem.vertical_multispan), with separations at more than one bearing."""
import numpy as np
import pytest

from analytic.vertical_multispan import solve_vertical as analytic_vertical
from bridge import GroundMotion
from bridge.contract import events_horizon
from bridge.timegrid import output_times
from fem.vertical_multispan import solve_vertical as opensees_vertical

DT = 0.001


def _bridges(baseline):
    return {
        "three spans": (baseline.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                                         cap_mass=(3.0e5, 5.0e5)),
                        GroundMotion.harmonic(0.2, vh=1.0, t_end=1.5)),
        "four spans": (baseline.replace(span=(25.0, 35.0, 45.0, 30.0),
                                        pier_height=(7.0, 12.0, 9.0),
                                        bearing_kz=(2.0e9, 3.0e9, 1.5e9),
                                        pier_area=(2.5, 3.1, 2.8)),
                       GroundMotion.harmonic(0.25, vh=1.2, t_end=1.0)),
    }


@pytest.mark.parametrize("name", ["three spans", "four spans"])
def test_both_solvers_lift_each_bearing_off_at_the_same_instants(baseline, name):
    """Unequal spans and piers, separations at every bearing: the same separations and
    re-contacts bearing by bearing, one to one to the end, each within 5e-4 s (half an
    output step); the peak contact force and girder displacement over each support within
    0.5 % (Table 1's exact level is 1 %), and the same static forces."""
    bridge, motion = _bridges(baseline)[name]
    t_out = output_times(motion.t_end, DT)
    exact = analytic_vertical(bridge, motion, 10, 0.0, "full", t_out)
    fe = opensees_vertical(bridge, motion, DT, max_step=1.25e-4)
    supports = {e.support for e in exact.events}
    assert supports == set(range(1, bridge.n_spans))               # every bearing lifts off
    assert events_horizon(exact.events, fe.events, 5e-4, motion.t_end) == motion.t_end
    assert len(exact.events) == len(fe.events) and not any(e.late for e in fe.events)
    for column in ("contact_force", "girder_z"):
        a = np.abs(getattr(exact, column)).max(axis=0)
        f = np.abs(getattr(fe, column)).max(axis=0)
        assert np.allclose(a, f, rtol=5e-3, atol=0.0), column
    assert np.allclose(exact.static_force, fe.static_force, rtol=1e-9, atol=0.0)
