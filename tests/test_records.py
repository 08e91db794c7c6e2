"""Real ground motions: record files, the near-fault pulse, sampled = closed form."""
from importlib import resources

import numpy as np
import pytest

import analytic
from bridge import GroundMotion
from bridge.records import STANDARD_GRAVITY, RecordError, mavroeidis_papageorgiou, read_at2, write_at2

DATA = resources.files("bridge") / "data"


def test_at2_round_trip(tmp_path):
    accel = 3.0 * np.sin(np.linspace(0, 20, 1234)) * np.exp(-np.linspace(0, 3, 1234))
    path = write_at2(tmp_path / "x.AT2", 0.005, accel)
    rec = read_at2(path)
    assert rec.dt == 0.005 and rec.accel.size == 1234
    np.testing.assert_allclose(rec.accel, accel, rtol=1e-9, atol=1e-12)


def test_old_style_npts_line(tmp_path):
    path = tmp_path / "old.AT2"
    path.write_text("PEER\nrecord\nACCELERATION IN UNITS OF G\n3    0.0100    NPTS, DT\n"
                    "0.1 0.2\n0.3\n")
    np.testing.assert_allclose(read_at2(path).accel, STANDARD_GRAVITY * np.array([0.1, 0.2, 0.3]))


@pytest.mark.parametrize("body, message", [
    ("PEER\nrecord\n", "4 header lines"),
    ("PEER\nrecord\nACCELERATION IN UNITS OF CM/S\nNPTS= 2, DT= 0.01 SEC\n0 1\n", "line 3"),
    ("PEER\nrecord\nUNITS OF G\nNPTS 2 DT 0.01\n0 1\n", "line 4"),
    ("PEER\nrecord\nUNITS OF G\nNPTS= 3, DT= 0.01 SEC\n0 1\n", "NPTS = 3 but the file holds 2"),
    ("PEER\nrecord\nUNITS OF G\nNPTS= 2, DT= 0.01 SEC\n0 nan\n", "line 5"),
    ("PEER\nrecord\nUNITS OF G\nNPTS= 2, DT= 0.01 SEC\n0 1\nx\n", "line 6: 'x' is not a number"),
])
def test_malformed_at2_files_name_file_and_line(tmp_path, body, message):
    path = tmp_path / "bad.AT2"
    path.write_text(body)
    with pytest.raises(RecordError, match=message) as err:
        read_at2(path)
    assert "bad.AT2" in str(err.value)


def test_mismatched_components_are_refused(tmp_path):
    h = write_at2(tmp_path / "h.AT2", 0.01, np.ones(10))
    v = write_at2(tmp_path / "v.AT2", 0.02, np.ones(10))
    with pytest.raises(RecordError, match="mismatched components"):
        GroundMotion.from_at2(h, v)


def test_table_reader_and_its_errors(tmp_path):
    good = tmp_path / "good.csv"
    good.write_text("# a record\ntime,h,v\n0,0,0\n0.1,1,2\n0.2,2,4\n")
    m = GroundMotion.from_table(good, units="cm/s2")
    np.testing.assert_allclose(m.ag_h, [0, 0.01, 0.02])
    np.testing.assert_allclose(m.ag_v, [0, 0.02, 0.04])
    uneven = tmp_path / "uneven.txt"
    uneven.write_text("0 0\n0.1 1\n0.25 2\n")
    with pytest.raises(RecordError, match="uneven.txt: line 3: .*non-uniform"):
        GroundMotion.from_table(uneven)
    ragged = tmp_path / "ragged.txt"
    ragged.write_text("0 0 0\n0.1 1\n")
    with pytest.raises(RecordError, match="line 2: .*mismatched"):
        GroundMotion.from_table(ragged)
    with pytest.raises(RecordError, match="units"):
        GroundMotion.from_table(good, units="furlongs")


def test_from_at2_delay_and_pga_scaling(tmp_path):
    h = write_at2(tmp_path / "h.AT2", 0.01, np.array([0.0, 1.0, -2.0, 0.5]))
    v = write_at2(tmp_path / "v.AT2", 0.01, np.array([0.0, 1.0, 1.0, 0.0]))
    m = GroundMotion.from_at2(h, v, vertical_delay=0.02, pga=4.0, t_end=0.1)
    assert np.max(np.abs(m.ag_h)) == pytest.approx(4.0)
    np.testing.assert_allclose(m.ag_v[:6], [0, 0, 0, 2.0, 2.0, 0.0], atol=1e-9)
    assert m.t_end == pytest.approx(0.1)


def test_shipped_records_are_what_the_generator_makes():
    import importlib.util
    from pathlib import Path
    spec = importlib.util.spec_from_file_location(
        "make_records", Path(__file__).resolve().parent.parent / "tools" / "make_records.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for name, (dt, accel, _) in module.records().items():
        rec = read_at2(DATA / name)
        assert rec.dt == pytest.approx(dt)
        np.testing.assert_allclose(rec.accel, accel, rtol=1e-9, atol=1e-12)


def test_pulse_acceleration_integrates_to_the_velocity_pulse():
    """The MP pulse's acceleration is the exact derivative of its velocity (Eq 1 of MP 2003)."""
    t = np.linspace(0.0, 2.0, 200001)
    a = mavroeidis_papageorgiou(t, 0.4, 0.5, gamma=2.5, phase=0.3, t0=1.0)
    v = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))])
    tau = t - 1.0
    f = 1 / 0.4
    exact = np.where(np.abs(tau) <= 2.5 / (2 * f),
                     0.25 * (1 + np.cos(2 * np.pi * f * tau / 2.5)) * np.cos(2 * np.pi * f * tau + 0.3),
                     0.0)
    exact = exact - exact[0]
    np.testing.assert_allclose(v, exact, atol=1e-6)


def test_sampled_harmonic_converges_to_the_closed_form_at_second_order(baseline):
    period = 0.3
    exact = analytic.solve(baseline, GroundMotion.harmonic(period, vh=0.0, t_end=1.0),
                           switching="none", dt=period / 200)
    errors = []
    for n in (25, 50, 100):
        ts = np.arange(0, n * 1.0 / period * 1.0 + 1) * period / n
        ts = ts[ts <= 1.0 + 1e-12]
        ag = np.where(ts < 2.0, 5.10 * np.sin(2 * np.pi * ts / period), 0.0)
        sampled = analytic.solve(baseline, GroundMotion.sampled(ts, ag), switching="none",
                                 dt=period / 200)
        common = np.intersect1d(np.round(exact.time, 9), np.round(sampled.time, 9))
        a = exact.frame.pier_top_y.to_numpy()[np.isin(np.round(exact.time, 9), common)]
        b = sampled.frame.pier_top_y.to_numpy()[np.isin(np.round(sampled.time, 9), common)]
        errors.append(np.max(np.abs(a - b)) / np.max(np.abs(a)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 1e-3
    assert np.all(orders > 1.8), orders


def test_pulse_case_agrees_with_opensees_within_2_percent(baseline):
    import fem
    motion = GroundMotion.pulse(0.25, 0.25, vh=0.65)
    an = analytic.solve(baseline, motion)
    fe = fem.solve(baseline, motion)
    assert sum(ev.kind == "separation" for ev in an.events) > 0
    for col in ("pier_top_y", "girder_y", "bearing_y"):
        assert fe.peak(col) == pytest.approx(an.peak(col), rel=0.02), col
    assert abs(fe.first_event("separation") - an.first_event("separation")) < 1e-3
