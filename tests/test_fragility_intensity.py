"""Intensity measures: the exact spectral acceleration against a closed form, an independent
time stepping and pyrotd; the synthetic suite's make-up."""
import math

import numpy as np
import pytest

from bridge import Bridge, GroundMotion
from compare.fragility import intensity
from compare.fragility.suite import Suite, SuiteRecord, synthetic_record, synthetic_suite


def newmark_peak(t, accel, period, damping=0.05, substeps=40):
    """Peak |u| of the oscillator by average-acceleration Newmark on the record linearly
    interpolated to `substeps` per sample (an independent, converging reference), followed
    by one period at rest input as `spectral_acceleration` does."""
    dt0 = t[1] - t[0]
    tail = int(np.ceil(period / dt0)) + 1
    tt = np.arange((t.size + tail - 1) * substeps + 1) * dt0 / substeps
    a = np.interp(tt, t, accel, right=0.0)
    w = 2 * math.pi / period
    h = tt[1] - tt[0]
    k_eff = w ** 2 + 2 * damping * w * 2 / h + 4 / h ** 2
    u = v = 0.0
    acc = -a[0]
    peak = 0.0
    for p in -a[1:]:
        rhs = p + (4 / h ** 2) * u + (4 / h) * v + acc + 2 * damping * w * (2 / h * u + v)
        un = rhs / k_eff
        vn = 2 / h * (un - u) - v
        acc = 4 / h ** 2 * (un - u) - 4 / h * v - acc
        u, v = un, vn
        peak = max(peak, abs(u))
    return peak


def test_a_step_of_acceleration_has_its_closed_form_spectrum():
    # a constant a0 from rest: u peaks at a0 / w^2 (1 + exp(-zeta pi / sqrt(1 - zeta^2)))
    t = np.linspace(0.0, 10.0, 1001)
    for period in (0.2, 0.5, 1.3):
        sa = intensity.spectral_acceleration(t, np.full(t.size, 2.0), period)
        overshoot = math.exp(-0.05 * math.pi / math.sqrt(1 - 0.05 ** 2))
        assert sa == pytest.approx(2.0 * (1 + overshoot), rel=3e-4)


def test_spectral_acceleration_matches_fine_time_stepping():
    t, a = synthetic_record(0).motion.linear_samples("horizontal")
    for period in (0.05, 0.23, 0.33, 1.0, 3.0):
        w2 = (2 * math.pi / period) ** 2
        assert intensity.spectral_acceleration(t, a, period) == pytest.approx(
            w2 * newmark_peak(t, a, period), rel=2e-3)


def test_spectral_acceleration_agrees_with_pyrotd_in_the_band_both_resolve():
    pyrotd = pytest.importorskip("pyrotd")
    t, a = synthetic_record(1).motion.linear_samples("horizontal")
    periods = np.array([0.1, 0.23, 0.33, 0.5, 1.0])
    theirs = pyrotd.calc_spec_accels(t[1] - t[0], a, 1 / periods, 0.05).spec_accel
    # pyrotd reads the samples band-limited (FFT), the solvers linear between them: the
    # two readings part at periods near the sample step, not here
    np.testing.assert_allclose(intensity.spectrum(t, a, periods), theirs, rtol=0.03)


def test_a_rigid_oscillator_feels_the_peak_ground_acceleration():
    t, a = synthetic_record(2).motion.linear_samples("horizontal")
    # 100 Hz against a record of up to 25 Hz
    assert intensity.spectral_acceleration(t, a, 0.01) == pytest.approx(
        np.max(np.abs(a)), rel=1e-2)


def test_peak_velocity_of_a_constant_acceleration():
    t = np.linspace(0.0, 2.0, 201)
    assert intensity.peak_velocity(t, np.full(t.size, 3.0)) == pytest.approx(6.0)


def test_every_measure_is_linear_in_the_scale_factor():
    motion = synthetic_record(3).motion
    periods = intensity.bridge_periods(Bridge.baseline())
    one, two = (intensity.measures(m, periods) for m in (motion, motion.scaled(2.5)))
    for name in intensity.MEASURES:
        assert two[name] == pytest.approx(2.5 * one[name], rel=1e-9)


def test_bridge_periods_are_the_first_contact_periods():
    from closed_form import periods
    bridge = Bridge.baseline()
    found = intensity.bridge_periods(bridge)
    assert found["t1h"] == pytest.approx(periods(bridge, "horizontal", "contact", 1)[0])
    assert found["t1v"] == pytest.approx(periods(bridge, "vertical", "contact", 1)[0])


def test_a_harmonic_motion_has_measures_too():
    motion = GroundMotion.harmonic(0.3, amplitude=2.0, vh=0.5, duration=1.2, t_end=2.0)
    found = intensity.measures(motion, {"t1h": 0.33, "t1v": 0.23})
    assert found["pga"] == pytest.approx(2.0, rel=1e-3)
    assert found["pga_v"] == pytest.approx(1.0, rel=1e-3)


def test_the_synthetic_suite_is_seeded_and_near_fault_like():
    suite = synthetic_suite()
    assert suite.synthetic and len(suite.records) >= 20
    again = synthetic_record(5)
    np.testing.assert_array_equal(suite.records[5].motion.ag_h, again.motion.ag_h)
    names = [r.name for r in suite.records]
    assert len(set(names)) == len(names)
    for record in suite.records:
        motion = record.motion
        assert motion.t_end == pytest.approx(20.0)
        assert "synthetic" in record.source
        # the vertical arrives earlier: its energy reaches 5 % before the horizontal's
        energy = {d: np.cumsum(motion.linear_samples(d)[1] ** 2) for d in ("horizontal",
                                                                         "vertical")}
        t5 = {d: motion.time[np.searchsorted(e, 0.05 * e[-1])] for d, e in energy.items()}
        assert t5["vertical"] < t5["horizontal"]
    # and is richer in high frequencies: more of its spectrum above 10 Hz
    def high_share(x):
        spectrum = np.abs(np.fft.rfft(x)) ** 2
        freq = np.fft.rfftfreq(x.size, 0.01)
        return spectrum[freq > 10].sum() / spectrum.sum()
    shares = [(high_share(r.motion.ag_v), high_share(r.motion.ag_h)) for r in suite.records]
    assert all(v > h for v, h in shares)


def test_a_suite_refuses_repeated_names_and_no_records():
    record = synthetic_record(0)
    with pytest.raises(ValueError, match="repeat"):
        Suite("x", (record, SuiteRecord(record.name, record.motion, "copy")))
    with pytest.raises(ValueError, match="no records"):
        Suite("x", ())
