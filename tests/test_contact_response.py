"""Contact state throughout: physics checks and agreement with OpenSees."""
import numpy as np
import pytest

import analytic
from analytic import trial
import fem
from bridge import COLUMNS, GroundMotion


@pytest.mark.parametrize("period", [0.1, 0.2, 0.4])
def test_pier_top_peaks_agree_with_opensees_within_1_percent(baseline, period, run_cases):
    from compare.run.cases import Case
    motion = GroundMotion.harmonic(period, vh=0.0)
    an, fe = run_cases([Case(baseline, motion, solver, {"switching": "none"})
                        for solver in ("analytic", "opensees")])
    assert fe.peak("pier_top_y") == pytest.approx(an.peak("pier_top_y"), rel=0.01)
    # the histories, not only the peaks
    err = np.max(np.abs(fe.frame.pier_top_y - an.frame.pier_top_y)) / an.peak("pier_top_y")
    assert err < 0.01
    assert fe.peak("pier_base_moment") == pytest.approx(an.peak("pier_base_moment"), rel=0.01)
    assert np.corrcoef(fe.frame.pier_base_moment, an.frame.pier_base_moment)[0, 1] > 0.999


def test_dashpot_option_agrees_with_opensees(baseline):
    motion = GroundMotion.harmonic(0.2, vh=0.0)
    an = analytic.solve(baseline, motion, switching="none", damping="dashpot")
    fe = fem.solve(baseline, motion, switching="none", damping="dashpot")
    assert fe.peak("pier_top_y") == pytest.approx(an.peak("pier_top_y"), rel=0.01)
    # c_h = 2 zeta K_h / omega_1 damps the first contact mode by zeta times the share of its
    # strain energy in the bearing (K_h b_1^2 / omega_1^2): exact for the projected dashpot
    first = trial.state_modes(trial.trial_space(baseline, "horizontal", 5), (True,))
    b1, w1 = first.bearing[0, 0], first.omega[0]
    c_h = analytic.bearing_dashpots(baseline)[0]
    share = baseline.pier(1).bearing_kh * b1**2 / w1**2
    assert c_h * b1**2 / (2 * w1) == pytest.approx(baseline.bearing_damping_ratio * share,
                                                   rel=1e-12)
    # the damping it gives lies between none and the modal zeta on every mode
    undamped = analytic.solve(baseline, motion, switching="none", damping="none")
    modal = analytic.solve(baseline, motion, switching="none", damping="modal")
    assert modal.peak("pier_top_y") < an.peak("pier_top_y") < undamped.peak("pier_top_y")


def test_static_contact_force_equals_opensees_static_solve(baseline):
    motion = GroundMotion.harmonic(0.2, vh=0.0, t_end=0.01)
    an = analytic.solve(baseline, motion, switching="none")
    fe = fem.solve(baseline, motion, switching="none", elements_per_span=40)
    # two-span continuous girder: the middle reaction is 5/4 q L for a rigid support;
    # the bearing and pier flexibility lower it slightly
    qL = baseline.girder_mass_per_length * baseline.gravity * baseline.span[0]
    static = an.meta_at("static_contact_force_N")
    assert 1.15 * qL < static < 1.25 * qL
    assert static == pytest.approx(fe.meta_at("static_contact_force_N"), rel=1e-8)
    np.testing.assert_allclose(an.frame.contact_force, static, rtol=1e-9)


def test_contact_state_is_linear_in_the_motion(baseline):
    base = analytic.solve(baseline, GroundMotion.harmonic(0.3, amplitude=2.0, vh=0.0),
                          switching="none")
    scaled = analytic.solve(baseline, GroundMotion.harmonic(0.3, amplitude=5.0, vh=0.0),
                            switching="none")
    for col in ("girder_y", "pier_top_y", "pier_base_moment"):
        np.testing.assert_allclose(scaled.frame[col], 2.5 * base.frame[col],
                                   atol=1e-12 * scaled.peak(col))


def test_reversed_motion_reverses_the_response(baseline):
    """Left-right symmetry of the model: D''(t) -> -D''(t) mirrors the horizontal response."""
    t = np.linspace(0.0, 1.5, 1501)
    ag = 3.0 * np.sin(2 * np.pi * t / 0.25) * np.exp(-t)
    plus = analytic.solve(baseline, GroundMotion.sampled(t, ag), switching="none")
    minus = analytic.solve(baseline, GroundMotion.sampled(t, -ag), switching="none")
    for col in ("girder_y", "pier_top_y", "bearing_y", "pier_base_moment"):
        np.testing.assert_allclose(minus.frame[col], -plus.frame[col], atol=1e-12 * plus.peak(col))


def test_response_has_the_shared_columns(baseline):
    an = analytic.solve(baseline, GroundMotion.harmonic(0.2, vh=0.0, t_end=0.2))
    assert set(COLUMNS) <= set(an.frame.columns)
    assert an.frame.index.name == "time"
    assert not an.frame.drop(columns=["state", "coupling"]).isna().any().any()


def test_bad_solver_options_are_named(baseline):
    motion = GroundMotion.harmonic(0.2)
    with pytest.raises(ValueError, match="switching"):
        analytic.solve(baseline, motion, switching="sometimes")
    with pytest.raises(ValueError, match="damping"):
        analytic.solve(baseline, motion, damping="lots")
    with pytest.raises(ValueError, match="n_modes"):
        analytic.solve(baseline, motion, n_modes=0)
    with pytest.raises(ValueError, match="dt"):
        fem.solve(baseline, motion, dt=-1.0)
