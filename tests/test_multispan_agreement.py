"""Both solvers on multi-span bridges: the analytic k-bearing switched systems
(analytic.vertical, analytic.horizontal) against the OpenSees model
stepped bearing by bearing (fem.solve), with separations at more than one bearing."""
from types import SimpleNamespace

import numpy as np
import pytest

from analytic.horizontal import solve_horizontal
from analytic.vertical import solve_vertical
from bridge import Bridge, GroundMotion
from bridge.contract import events_horizon
from bridge.timegrid import output_times
import fem

DT = 0.001
BASE = Bridge.baseline()
PULSE = GroundMotion.from_at2("bridge/data/pulse_H.AT2", "bridge/data/pulse_V.AT2")
CASES = {
    "three spans": (BASE.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                                 cap_mass=(3.0e5, 5.0e5)),
                    GroundMotion.harmonic(0.2, vh=1.0, t_end=1.5), False),
    "four spans": (BASE.replace(span=(25.0, 35.0, 45.0, 30.0), pier_height=(7.0, 12.0, 9.0),
                                bearing_kz=(2.0e9, 3.0e9, 1.5e9), pier_area=(2.5, 3.1, 2.8)),
                   GroundMotion.harmonic(0.25, vh=1.2, t_end=1.0), False),
    "three spans, shear keys": (BASE.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                                             cap_mass=(3.0e5, 5.0e5)),
                                GroundMotion.harmonic(0.3, vh=1.5, t_end=1.5), True),
    # the shipped near-fault pulse record (both components, as read): separations at every
    # bearing of both bridges
    "three spans, record": (BASE.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                                         cap_mass=(3.0e5, 5.0e5)), PULSE, False),
    "four spans, record": (BASE.replace(span=(25.0, 35.0, 45.0, 30.0),
                                        pier_height=(7.0, 12.0, 9.0),
                                        bearing_kz=(2.0e9, 3.0e9, 1.5e9),
                                        pier_area=(2.5, 3.1, 2.8)), PULSE, False),
}


#: the cases `make test-all` adds (OpenSees-heavy; the three-span harmonic and both
#: records stay in `make test`)
SLOW = ("four spans", "three spans, shear keys")


@pytest.fixture(scope="module", params=[pytest.param(name, marks=pytest.mark.slow)
                                        if name in SLOW else name for name in CASES])
def runs(request):
    """Both solvers on one case: the analytic one with 10 modes, OpenSees at an analysis
    step of 1.25e-4 s."""
    bridge, motion, keys = CASES[request.param]
    t_out = output_times(motion.t_end, DT)
    vertical = solve_vertical(bridge, motion, 10, 0.0, "full", t_out)
    solved = solve_horizontal(bridge, motion, 10, "modal", keys, "full", vertical.intervals,
                              t_out)
    horizontal, coupled, key_events = solved.out, solved.coupled, solved.events
    fe = _per_support(fem.solve(bridge, motion, dt=DT, max_step=1.25e-4, shear_keys=keys))
    events = sorted(vertical.events + key_events, key=lambda e: e.time)
    return request.param, bridge, motion, t_out, vertical, horizontal, coupled, events, fe


def _per_support(response):
    """`response`'s interior supports' columns as (times, k) arrays, as the analytic
    systems give theirs: columns by quantity, coupled, static_force [N] and events."""
    k = len(response.piers)
    def stacked(name):
        return np.column_stack([response.frame[f"{name}_{j}"].to_numpy()
                                for j in range(1, k + 1)])
    return SimpleNamespace(
        events=response.events, coupled=stacked("coupling") == "coupled",
        columns={name: stacked(name) for name in (
            "contact_force", "girder_z", "girder_y", "pier_top_y", "pier_base_moment",
            "bearing_force_y", "shear_key_force")},
        static_force=np.array(response.meta["static_contact_force_N"]))


def test_both_solvers_switch_each_bearing_at_the_same_instants(runs):
    """Unequal spans and piers, harmonics and a record, separations at every bearing: the
    same separations, re-contacts (and key impacts and releases) bearing by bearing, one to
    one, each within 5e-4 s (half an output step): to the end without keys; with keys up to
    a horizon past two thirds of the motion (the bouncing girder's keys, as Table 1's rows,
    part later)."""
    name, bridge, motion, _, vertical, _, coupled, events, fe = runs
    assert {e.support for e in vertical.events} == set(range(1, bridge.n_spans))
    horizon = events_horizon(events, fe.events, 5e-4, motion.t_end)
    if "keys" in name:
        assert horizon > 0.66 * motion.t_end
        assert {e.support for e in events if e.kind == "impact" and e.time < horizon} == {1, 2}
    else:
        assert horizon == motion.t_end and len(events) == len(fe.events)
    assert not any(e.late for e in fe.events if e.time < horizon)
    assert (coupled == fe.coupled).mean() > 0.995


def test_both_solvers_peaks_agree_at_every_support(runs):
    """Up to the horizon, per support: the peak contact force, girder and pier-top
    displacements, pier-base moment and bearing force within 0.5 % (Table 1's exact level is
    1 %), the shear-key force within 3 % (its impacts last a few output steps); the same
    static forces."""
    name, bridge, motion, t_out, vertical, horizontal, _, events, fe = runs
    until = t_out <= events_horizon(events, fe.events, 5e-4, motion.t_end)
    analytic = {"contact_force": vertical.contact_force, "girder_z": vertical.girder_z,
                **horizontal}
    for column, tolerance in (("contact_force", 5e-3), ("girder_z", 5e-3), ("girder_y", 5e-3),
                              ("pier_top_y", 5e-3), ("pier_base_moment", 5e-3),
                              ("bearing_force_y", 5e-3), ("shear_key_force", 3e-2)):
        a = np.abs(analytic[column][until]).max(axis=0)
        f = np.abs(fe.columns[column][until]).max(axis=0)
        assert np.allclose(a, f, rtol=tolerance, atol=0.0), column
    assert np.allclose(vertical.static_force, fe.static_force, rtol=1e-9, atol=0.0)


def test_both_solvers_behind_one_call_shape_give_one_column_per_support():
    """analytic.solve and fem.solve take a multi-span bridge: `<quantity>_<j>` columns, each
    bearing's events named, the peaks located between samples within 0.5 % of each other,
    the demand-capacity ratios from each pier's own section, and what was checked said."""
    import analytic
    bridge, motion, _ = CASES["three spans"]
    an = analytic.solve(bridge, motion, dt=DT, n_modes=10)
    fe = fem.solve(bridge, motion, dt=DT, max_step=1.25e-4)
    for response in (an, fe):
        assert response.piers == (1, 2) and "girder_y_2" in response.frame.columns
        assert "girder_y" not in response.frame.columns
        assert {e.support for e in response.events} == {1, 2}
        assert len(response.meta["moment_capacity_N_m"]) == 2
    for name in ("girder_y", "pier_top_y", "bearing_y", "contact_force", "pier_base_moment",
                 "dcr_moment"):
        for j in (1, 2):
            column = f"{name}_{j}"
            assert fe.peak(column) == pytest.approx(an.peak(column), rel=5e-3), column
    assert an.meta["converged"]["verdict"] is True
    assert "20 give the same" in an.meta["converged"]["reason"]
    assert fe.meta["converged"]["verdict"] is None


def test_vertically_damped_both_solvers_switch_and_peak_alike():
    """5 % on the vertical modes of every state (each solver re-damps its modes at every
    switch of a bearing): the switches matched one to one, each within 5e-4 s, up to a
    horizon past half the motion (there OpenSees alone sees a 1 ms graze of a contact force
    near zero), the peaks per support within 0.1 %, and the damping lowering them."""
    import analytic
    three = CASES["three spans"][0]
    damped = three.replace(vertical_damping_ratio=0.05)
    motion = GroundMotion.harmonic(0.2, vh=1.0, t_end=1.5)
    an = analytic.solve(damped, motion, dt=DT)
    fe = fem.solve(damped, motion, dt=DT, max_step=1.25e-4)
    horizon = events_horizon(an.events, fe.events, 5e-4, motion.t_end)
    assert horizon > 0.5 * motion.t_end
    assert {e.support for e in an.events if e.time < horizon} == {1, 2}
    for column in ("girder_y_1", "pier_top_y_2", "contact_force_1", "contact_force_2",
                   "pier_base_moment_2"):
        assert fe.peak(column) == pytest.approx(an.peak(column), rel=1e-3), column
    undamped = analytic.solve(three, motion, dt=DT)
    assert an.peak("contact_force_1") < 0.8 * undamped.peak("contact_force_1")


def test_ten_spans_run_in_both_solvers_and_agree():
    """Ten spans (nine piers, as many bearings and key pairs as OpenSees tags could not
    hold when each support's were offsets from fixed bases): both solvers run, and the
    pier tops agree within 0.1 % over the first 0.3 s on a coarse mesh."""
    import analytic
    ten = BASE.replace(span=(30.0,) * 10, pier_height=8.0)
    motion = GroundMotion.harmonic(0.2, vh=0.65, t_end=0.3)
    an = analytic.solve(ten, motion)
    fe = fem.solve(ten, motion, elements_per_span=4, pier_elements=4)
    for j in range(1, 10):
        assert fe.peak(f"pier_top_y_{j}") == pytest.approx(an.peak(f"pier_top_y_{j}"),
                                                           rel=1e-3)
