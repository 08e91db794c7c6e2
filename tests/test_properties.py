"""Property tests over random but valid bridges (hypothesis): invariants of the physics.

Each example is kept small (3 modes, short records) so that the whole module runs in
about a minute; the invariants do not depend on the size.
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

import analytic
from closed_form import exact_modes, members, metric_for
from bridge import Bridge, GroundMotion

BASE = Bridge.baseline()

bridges = st.builds(
    lambda span, height, cap, kh, kz, ibz: BASE.replace(
        span=span, pier_height=height, cap_mass=cap, bearing_kh=kh, bearing_kz=kz,
        girder_inertia_vertical=ibz),
    span=st.floats(20.0, 50.0), height=st.floats(4.0, 10.0), cap=st.floats(0.0, 4e5),
    kh=st.floats(1e7, 1e10), kz=st.floats(1e8, 1e10), ibz=st.floats(5.0, 30.0))

# the number of examples comes from the profile (tests/conftest.py): 20 by default
EXAMPLES = settings().max_examples
FAST = settings(max_examples=EXAMPLES, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(bridges, st.sampled_from(["horizontal", "vertical"]))
def test_contact_roots_lie_between_member_poles(bridge, direction):
    girder, pier, K = members(bridge, direction)
    omega = 2 * math.pi / analytic.periods(bridge, direction, "contact", 4)
    poles = np.sort(np.concatenate([girder.frequencies(5), pier.frequencies(5)]))
    for j, w in enumerate(omega):
        assert poles[j] <= w <= poles[j + 1]
        f = 1.0 + K * (girder.receptance(w) + pier.receptance(w))
        assert abs(f) < 1e-6 * (1.0 + K * (abs(girder.receptance(w)) + abs(pier.receptance(w))))


@FAST
@given(bridges, st.sampled_from(["horizontal", "vertical"]),
       st.sampled_from(["contact", "separated"]))
def test_exact_modes_are_mass_orthonormal(bridge, direction, state):
    metric = metric_for(bridge, direction, 4)
    modes = exact_modes(bridge, direction, state, 4, metric)
    gram = metric.gram(modes.fields, modes.fields)
    np.testing.assert_allclose(gram, np.eye(gram.shape[0]), atol=1e-9)


@FAST
@given(bridges, st.floats(0.08, 0.6), st.floats(0.5, 8.0))
def test_contact_state_is_linear_in_the_amplitude(bridge, period, amplitude):
    kw = dict(vh=0.0, duration=0.4, t_end=0.5)
    one = analytic.solve(bridge, GroundMotion.harmonic(period, amplitude=1.0, **kw),
                         switching="none", n_modes=3)
    many = analytic.solve(bridge, GroundMotion.harmonic(period, amplitude=amplitude, **kw),
                          switching="none", n_modes=3)
    for col in ("girder_y", "pier_top_y", "pier_base_moment"):
        np.testing.assert_allclose(many.frame[col], amplitude * one.frame[col],
                                   atol=1e-10 * max(many.peak(col), 1e-30))


@FAST
@given(bridges, st.floats(0.1, 0.4))
def test_mirrored_motion_mirrors_the_horizontal_response(bridge, period):
    t = np.linspace(0.0, 0.5, 501)
    ag = 2.0 * np.sin(2 * np.pi * t / period)
    plus = analytic.solve(bridge, GroundMotion.sampled(t, ag), switching="none", n_modes=3)
    minus = analytic.solve(bridge, GroundMotion.sampled(t, -ag), switching="none", n_modes=3)
    for col in ("girder_y", "pier_top_y", "bearing_y"):
        np.testing.assert_allclose(minus.frame[col], -plus.frame[col],
                                   atol=1e-10 * max(plus.peak(col), 1e-30))


@settings(max_examples=2 * EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(bridges, st.floats(0.12, 0.4), st.floats(0.65, 2.0))
# found by CI: a landing without approach speed that lifts again at once (N went negative)
@example(BASE.replace(span=39.31084288030213, pier_height=6.796875, cap_mass=0.0,
                      bearing_kh=1e7, bearing_kz=9999999992.0, girder_inertia_vertical=27.0),
         0.17438765692685582, 1.90625)
# found by `make explore`: a lift-off at 0.4 mm/s, a 55 us flight inside one scan step
@example(BASE.replace(span=20.0, pier_height=5.802734375, cap_mass=0.0, bearing_kh=1e7,
                      bearing_kz=9320815570.0, girder_inertia_vertical=6.0), 0.12, 0.65)
def test_switching_keeps_complementarity_and_finite_values(bridge, period, vh):
    resp = analytic.solve(bridge, GroundMotion.harmonic(period, vh=vh, duration=0.8, t_end=1.0),
                          switching="full", n_modes=3)
    frame = resp.frame
    numeric = frame.drop(columns=["state", "coupling"]).to_numpy(dtype=float)
    assert not np.any(np.isnan(numeric))
    # only the DCR at the time-varying axial load may be infinite (a landing beyond the
    # squash load leaves no flexural capacity)
    assert np.all(np.isfinite(frame.drop(columns=["state", "coupling", "dcr_moment_axial"])
                              .to_numpy(dtype=float)))
    assert frame.contact_force.min() >= 0.0                      # Eq 1: N never negative
    assert np.all(frame.contact_force[frame.state == "separated"] == 0.0)
    times = [ev.time for ev in resp.events]
    assert times == sorted(times)


@FAST
@given(bridges)
# found by CI: a girder pole 4e-5 below the third tied root
@example(BASE.replace(span=29.75, pier_height=4.0, cap_mass=0.0, bearing_kh=1e7,
                      bearing_kz=1e8, girder_inertia_vertical=5.0))
def test_soft_and_stiff_bearing_limits(bridge):
    """K_h -> 0: the contact modes become the separated ones. K_h -> infinity: girder and
    pier top move together, the roots of alpha_g + alpha_p = 0 (a pinned mid-support
    that itself moves with the pier)."""
    soft = bridge.replace(bearing_kh=1e-3)
    np.testing.assert_allclose(analytic.periods(soft, "horizontal", "contact", 3),
                               analytic.periods(soft, "horizontal", "separated", 3), rtol=1e-8)
    girder, pier, _ = members(bridge, "horizontal")
    poles = np.concatenate([girder.frequencies(6), pier.frequencies(6)])
    stiff = bridge.replace(bearing_kh=1e16)
    for omega in 2 * math.pi / analytic.periods(stiff, "horizontal", "contact", 3):
        # a member pole can sit within 1e-4 of the root (CI found one 4e-5 away); the
        # bracket must stop short of it or both ends take the same sign
        half = min(1e-4 * omega, 0.5 * np.min(np.abs(poles - omega)))
        tied = brentq(lambda w: girder.receptance(w) + pier.receptance(w),
                      omega - half, omega + half, xtol=1e-14)
        # what is left is the finite stiffness: the roots shift by (1/K) / |d alpha / d omega|
        assert omega == pytest.approx(tied, rel=1e-6)


@FAST
@given(bridges, st.floats(0.15, 0.4))
def test_undamped_energy_is_constant_between_switches(bridge, period):
    """Free vibration without damping, with every switch (bearing and shear keys) on: the
    horizontal energy is constant on each interval between events (exact integration), so
    its spread there is round-off."""
    motion = GroundMotion.harmonic(period, amplitude=8.0, vh=1.2, duration=0.4, t_end=1.0)
    resp = analytic.solve(bridge, motion, switching="full", damping="none", n_modes=3,
                          shear_keys=True)
    events = [0.4] + [ev.time for ev in resp.events if ev.time > 0.4] + [1.0]
    energy = resp.frame.horizontal_energy
    scale = energy.loc[0.4:].abs().max()
    for a, b in zip(events[:-1], events[1:]):
        inside = energy.loc[a + 1e-9:b - 1e-9].to_numpy()
        if inside.size > 1:
            assert np.ptp(inside) <= 1e-8 * scale


# ---- records and stiff bearings -------------------------------------------------
records = st.builds(
    lambda n_h, n_v, dt, delay, seed: (n_h, n_v, dt, delay, seed),
    # the step as an AT2 file states it: DT to 7 decimals
    n_h=st.integers(5, 120), n_v=st.integers(5, 120),
    dt=st.floats(0.002, 0.02).map(lambda x: round(x, 7)),
    delay=st.floats(0.0, 0.05), seed=st.integers(0, 2**16))


def _record(n_h, n_v, dt, delay, seed, scale=3.0):
    """A random two-component record written as AT2 files, read back as a motion."""
    import tempfile
    from pathlib import Path

    from bridge.records import write_at2
    rng = np.random.default_rng(seed)
    h, v = scale * rng.normal(size=n_h), scale * rng.normal(size=n_v)
    h[0] = v[0] = 0.0
    folder = Path(tempfile.mkdtemp())
    motion = GroundMotion.from_at2(write_at2(folder / "h.AT2", dt, h),
                                   write_at2(folder / "v.AT2", dt, v), vertical_delay=delay)
    # AT2 keeps 10 digits: compare against what was written
    return motion, h, v


@FAST
@given(records)
def test_a_record_is_followed_exactly_whatever_its_lengths_and_delay(rec):
    n_h, n_v, dt, delay, seed = rec
    motion, h, v = _record(*rec)
    end = max((n_h - 1) * dt, delay + (n_v - 1) * dt)
    assert motion.t_end == pytest.approx(end, rel=1e-9, abs=1e-9 * dt)
    t = np.linspace(0.0, motion.t_end, 997)

    def padded(start, values):
        """A component on its own samples, then zero one sample later (linear between)."""
        own = start + dt * np.arange(values.size + 1)
        return lambda x: np.interp(x, own, np.append(values, 0.0), right=0.0)

    np.testing.assert_allclose(motion.acceleration("horizontal", t), padded(0.0, h)(t),
                               atol=1e-8 * np.abs(h).max())
    after = t >= delay
    np.testing.assert_allclose(motion.acceleration("vertical", t[after]),
                               padded(delay, v)(t[after]), atol=1e-8 * np.abs(v).max())
    resp = analytic.solve(BASE, motion, switching="none", n_modes=3)
    assert resp.time[-1] == pytest.approx(motion.t_end, abs=1e-12)
    assert np.all(np.isfinite(resp.frame.girder_y.to_numpy()))


# OpenSees takes seconds an example: a few by default, at most 12 in `make explore`
@settings(max_examples=min(12, max(2, EXAMPLES // 5)), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(records)
def test_both_solvers_agree_on_a_random_record(rec):
    """Matched models on a random record: the Table 1 tolerances (pier top 2 %, girder and
    bearing 5 %), or a refusal by either solver that names its limit. The record lasts at
    least the fundamental period (0.33 s): a shorter analysis is an impulse response whose
    bearing peak lies in modes beyond the analytic five (an 8 ms record: 1.41e-7 m with 5
    modes, 1.50e-7 m with 20 and 40; the modal check of the landings covers records)."""
    import fem
    from bridge import ResolutionError
    n_h, n_v, dt, delay, _ = rec
    assume(max(n_h - 1, n_v - 1) * dt + delay >= 0.35)
    motion, _, _ = _record(*rec, scale=2.0)
    try:
        an = analytic.solve(BASE, motion)
        fe = fem.solve(BASE, motion)
    except ResolutionError as err:
        assert "limit" in str(err) or "MAX_" in str(err)
        return
    for column, tol in (("pier_top_y", 0.02), ("girder_y", 0.05), ("bearing_y", 0.05)):
        assert fe.peak(column) == pytest.approx(an.peak(column), rel=tol), column


# each example runs a full eigen-analysis of the finite-element model (about 1 s)
@settings(max_examples=min(30, max(3, EXAMPLES // 4)), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.floats(9.0, 12.0))
def test_both_solvers_see_the_same_contact_dynamics(log_kz):
    """Over stiff bearings (K_z = 1e9-1e12 N/m) the two solvers' periods of the contact
    dynamics (the flexibility-weighted mean of each model's own modes) agree within 10 %, so
    their resolution checks judge the same physics (the gap grows with K_z: the contact
    mode deforms the girder locally, which 20 elements a span resolve to 6 % at 7e11 N/m);
    OpenSees' step resolves it or the run is refused."""
    import fem
    from analytic import trial
    from bridge import ResolutionError
    bridge = BASE.replace(bearing_kz=10.0**log_kz)
    exact = 2 * np.pi / analytic.periods(bridge, "vertical", "contact", 60)
    modes = trial.state_modes(trial.trial_space(bridge, "vertical", 60), (True,))
    is_exact = np.array([np.min(np.abs(w / exact - 1)) < 1e-6 for w in modes.omega])
    flex = (modes.bearing[:, 0]**2 / modes.omega**2)[is_exact]
    omega_c = np.sqrt(np.sum(flex * modes.omega[is_exact] ** 2) / np.sum(flex))
    try:
        plan = fem.solver.Plan.of(bridge, GroundMotion.harmonic(0.2, t_end=0.5), fem.Options())
    except ResolutionError as err:
        assert "MAX_ELEMENT_STEPS" in str(err)
        return
    assert plan.converged["contact_period_s"] == pytest.approx(2 * np.pi / omega_c, rel=0.10)
    per_period = fem.solver.STEPS_PER_CONTACT_PERIOD
    assert plan.dt / plan.substeps <= plan.converged["contact_period_s"] / per_period * (1 + 1e-9)


# ---- verdicts: every disagreement is flagged or explained -----------------------------
#: the bridges users bring: spans 25-55 m, piers 5-16 m, cap mass x0.5-2, K_z 3e8-3e10 N/m
#: (log-uniform), K_h x0.5-2, each shaken at its own first vertical period
USERS = st.builds(
    lambda span, height, cap, log_kz, kh: BASE.replace(
        span=span, pier_height=height, cap_mass=cap * BASE.cap_mass, bearing_kz=10.0**log_kz,
        bearing_kh=kh * BASE.bearing_kh),
    span=st.floats(25.0, 55.0), height=st.floats(5.0, 16.0), cap=st.floats(0.5, 2.0),
    log_kz=st.floats(math.log10(3e8), math.log10(3e10)), kh=st.floats(0.5, 2.0))
#: the largest peak difference [%] that needs no explanation, per quantity: Table 1's matched
#: tolerances, and the girder's for the contact force
AGREED_PCT = {"pier_top_y": 2.0, "girder_y": 5.0, "bearing_y": 5.0, "contact_force": 5.0}


@pytest.mark.slow
@settings(max_examples=min(12, max(1, EXAMPLES // 20)), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(USERS)
@example(BASE.replace(span=35.0, pier_height=12.0, bearing_kz=2e10))
def test_every_disagreement_is_flagged_by_a_verdict_or_explained_by_a_horizon(bridge):
    """Both solvers on a bridge users bring (OpenSees with its discretisation check): a peak
    that differs by more than the gate up to the agreement horizon must come with a verdict
    that is not True (a solver not settled), and one that differs over the whole history
    with such a verdict or a horizon short of the end (the bounce sequences part: chaos).
    The pinned example is one where both once said "converged" and the contact forces
    differed by 5 %: the analytic check now refines it, OpenSees' check flags itself."""
    import fem
    from compare.verify import metrics
    period = float(analytic.periods(bridge, "vertical", "contact", 1)[0])
    motion = GroundMotion.harmonic(period, vh=0.65, t_end=1.5)
    an = analytic.solve(bridge, motion)
    dt = an.meta["options"]["dt"]
    fe = fem.solve(bridge, motion, dt=dt, discretisation_check=True)
    horizon, upto, whole = metrics.agreed_window(an, fe, dt)
    flagged = an.meta["converged"]["verdict"] is False or fe.meta["converged"]["verdict"] is False
    for column, tolerance in AGREED_PCT.items():
        a, f = an.frame[column].to_numpy(), fe.frame[column].to_numpy()
        before = metrics.peak_difference_pct(a[upto], f[upto])
        overall = metrics.peak_difference_pct(a, f)
        assert abs(before) <= tolerance or flagged, (column, before, fe.meta["converged"])
        assert abs(overall) <= tolerance or flagged or not whole, (column, overall, horizon)
