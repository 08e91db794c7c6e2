"""The state-switching solver: located events, lossless projection, energy, policies."""
import numpy as np
import pytest

import analytic
import fem
from bridge import GroundMotion


@pytest.fixture(scope="module")
def separating(baseline):
    """The baseline at T = 0.2 s, V/H = 0.65, full switching: the paper's separating case."""
    return analytic.solve(baseline, GroundMotion.harmonic(0.2), switching="full")


def test_baseline_separates_at_0p2_s_not_at_0p1_or_0p5(baseline, separating):
    """Paper §3.1.1: separation at T = 0.2 s, none at T = 0.1 s and 0.5 s."""
    assert any(ev.kind == "separation" for ev in separating.events)
    for period in (0.1, 0.5):
        quiet = analytic.solve(baseline, GroundMotion.harmonic(period), switching="full")
        assert quiet.events == []
        assert quiet.frame.contact_force.min() > 0.0


def test_events_alternate_and_are_located_to_1e9_s(separating):
    kinds = [ev.kind for ev in separating.events]
    assert kinds[0] == "separation"
    assert all(a != b for a, b in zip(kinds, kinds[1:]))
    times = np.array([ev.time for ev in separating.events])
    assert np.all(np.diff(times) > 0)
    for ev in separating.events:
        # the gap b = w_girder(0) - u_pier(H) vanishes at the instant: |b / b'| is the timing error
        assert abs(ev.residual_m / ev.rate_m_s) < 1e-9


def test_contact_force_obeys_complementarity(separating):
    """Eq 1: N >= 0 always, N = 0 exactly while separated, N > 0 in contact between events."""
    frame = separating.frame
    assert frame.contact_force.min() >= 0.0
    assert np.all(frame.contact_force[frame.state == "separated"] == 0.0)
    assert np.all(frame.contact_force[frame.state == "contact"] > 0.0)


def test_horizontal_fields_are_continuous_across_every_switch(separating):
    """Eq 27: displacement and velocity at girder x = 0 and pier top carry over to 1e-6."""
    switches = separating.meta["horizontal_switches"]
    assert len(switches) == len(separating.events)
    for key in ("girder_u", "girder_v", "pier_top_u", "pier_top_v"):
        # each switch's fields per bearing, the paper's one
        scale = max(abs(s["before"][key][0]) for s in switches)
        for s in switches:
            assert abs(s["after"][key][0] - s["before"][key][0]) <= 1e-6 * scale, \
                (key, s["time"])


def test_energy_is_conserved_across_a_separation_without_damping(baseline):
    """Free vibration after a short horizontal input, undamped: kinetic and beam strain energy
    carry across each switch; the bearing's strain energy is released when it decouples and
    starts from zero when it re-engages; between switches the total is constant."""
    motion = GroundMotion.harmonic(0.2, duration=0.3)   # horizontal input ends before t_1
    resp = analytic.solve(baseline, motion, switching="full", damping="none")
    switches = resp.meta["horizontal_switches"]
    assert switches and switches[0]["time"] > 0.3
    for s in switches:
        b, a = s["before"], s["after"]
        # 1e-6: the projection round-off, amplified by the near-dependent trial functions
        assert a["kinetic_J"] == pytest.approx(b["kinetic_J"], rel=1e-6)
        assert a["beam_strain_J"] == pytest.approx(b["beam_strain_J"], rel=1e-6)
        assert a["bearing_strain_J"] == pytest.approx(0.0, abs=1e-9 * b["kinetic_J"])
    energy = resp.frame.horizontal_energy
    edges = [0.3 + 1e-9] + [s["time"] for s in switches] + [resp.time[-1] + 1.0]
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = energy[(energy.index > lo) & (energy.index < hi)]
        if len(inside) > 1:
            assert np.ptp(inside) <= 1e-8 * inside.abs().max()


def test_paper_policy_stays_separated_after_first_separation(baseline, separating):
    paper = analytic.solve(baseline, GroundMotion.harmonic(0.2), switching="paper")
    t1 = paper.first_event("separation")
    assert t1 == pytest.approx(separating.first_event("separation"), abs=1e-12)
    after = paper.frame.index >= t1 + 1e-9
    assert set(paper.frame.coupling[after]) == {"decoupled"}
    assert set(paper.frame.coupling[~after]) == {"coupled"}
    # the vertical contact still obeys Eq 1 under every policy
    assert any(ev.kind == "recontact" for ev in paper.events)
    assert paper.frame.contact_force.min() >= 0.0


def test_none_policy_is_the_linear_model(baseline):
    linear = analytic.solve(baseline, GroundMotion.harmonic(0.2), switching="none")
    assert linear.events == []
    assert linear.frame.contact_force.min() < 0.0      # a bilateral spring goes into tension
    assert set(linear.frame.coupling) == {"coupled"}


def test_vertical_contact_force_matches_opensees_when_it_never_separates(baseline):
    """N(t) of a case that keeps contact against OpenSees' vertical spring, 1 %."""
    motion = GroundMotion.harmonic(0.4)
    # dt = T/800: the undamped higher vertical modes carry Newmark's period error, which at
    # T/200 alone reaches 1.7 % of the dynamic force by t = 3 s (0.23 % at T/800)
    an = analytic.solve(baseline, motion, switching="full", dt=0.0005)
    assert an.events == []
    fe = fem.solve(baseline, motion, switching="none", dt=0.0005)
    dynamic_an = an.frame.contact_force - an.meta_at("static_contact_force_N")
    dynamic_fe = fe.frame.contact_force - fe.meta_at("static_contact_force_N")
    assert fe.frame.contact_force.max() == pytest.approx(an.frame.contact_force.max(), rel=0.01)
    assert fe.frame.contact_force.min() == pytest.approx(an.frame.contact_force.min(), rel=0.01)
    assert np.max(np.abs(dynamic_fe - dynamic_an)) < 0.01 * np.max(np.abs(dynamic_an))


def test_peaks_converge_as_modes_are_added(baseline):
    motion = GroundMotion.harmonic(0.2)
    peaks = {n: analytic.solve(baseline, motion, switching="full", n_modes=n) for n in (5, 10, 20)}
    for col in ("pier_top_y", "girder_y", "contact_force"):
        p5, p10, p20 = (peaks[n].peak(col) for n in (5, 10, 20))
        assert abs(p10 - p20) <= max(abs(p5 - p20), 1e-6 * p20)
        assert abs(p10 / p20 - 1) < 0.01
