"""Ground motions: the harmonic form of docs/model.md §3, Eq 29, sampled records."""
import math

import numpy as np
import pytest

from bridge import EXCITATION, GroundMotion, dynamic_vh


def test_harmonic_defaults_come_from_the_baseline_file():
    gm = GroundMotion.harmonic(0.2)
    assert gm.amplitude == EXCITATION["amplitude"] == 5.10
    assert gm.vh == 0.65 and gm.duration == 2.0 and gm.t_end == 3.0


def test_harmonic_values_delay_and_end():
    gm = GroundMotion.harmonic(0.2, amplitude=2.0, vh=0.5, duration=1.0, delay=0.1, t_end=2.0)
    t = np.array([0.05, 0.15, 0.99, 1.05, 1.15])
    np.testing.assert_allclose(gm.acceleration("horizontal", t),
                               [2.0 * math.sin(2 * math.pi * 0.05 / 0.2),
                                2.0 * math.sin(2 * math.pi * 0.15 / 0.2),
                                2.0 * math.sin(2 * math.pi * 0.99 / 0.2), 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(gm.acceleration("vertical", t),
                               [0.0, 1.0 * math.sin(2 * math.pi * 0.05 / 0.2),
                                1.0 * math.sin(2 * math.pi * 0.89 / 0.2),
                                1.0 * math.sin(2 * math.pi * 0.95 / 0.2), 0.0], atol=1e-12)


@pytest.mark.parametrize("period, expected", [(0.05, 1.5), (0.1, 1.5), (0.2, 1.0), (0.29, 0.55),
                                              (0.3, 0.5), (0.6, 0.5)])
def test_dynamic_vh_eq29(period, expected):
    assert dynamic_vh(period) == pytest.approx(expected)
    assert GroundMotion.harmonic(period, vh="dynamic").vh == pytest.approx(expected)


def test_zero_vh_switches_vertical_off():
    gm = GroundMotion.harmonic(0.2, vh=0.0)
    assert not gm.has("vertical") and gm.has("horizontal")
    assert gm.segments("vertical") == []


def test_sampled_motion_is_linear_between_samples():
    t = np.linspace(0.0, 1.0, 11)
    gm = GroundMotion.sampled(t, np.sin(t), 0.5 * t)
    mid = np.array([0.05, 0.55])
    np.testing.assert_allclose(gm.acceleration("horizontal", mid),
                               np.interp(mid, t, np.sin(t)), rtol=1e-12)
    np.testing.assert_allclose(gm.acceleration("vertical", mid), 0.5 * mid, rtol=1e-12)


@pytest.mark.parametrize("kwargs, field", [({"period": -0.1}, "period"),
                                           ({"period": 0.0}, "period"),
                                           ({"period": 0.2, "vh": -1.0}, "vh"),
                                           ({"period": 0.2, "vh": "big"}, "vh"),
                                           ({"period": 0.2, "duration": 0.0}, "duration"),
                                           ({"period": 0.2, "delay": -0.1}, "delay"),
                                           ({"period": float("nan")}, "period")])
def test_bad_harmonic_inputs_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=rf"GroundMotion\.{field}"):
        GroundMotion.harmonic(**kwargs)


def test_bad_samples():
    with pytest.raises(ValueError, match="strictly increasing"):
        GroundMotion.sampled([0.0, 0.2, 0.1], [0, 0, 0])
    with pytest.raises(ValueError, match="NaN"):
        GroundMotion.sampled([0.0, 0.1], [0.0, np.nan])
    with pytest.raises(ValueError, match="ag_v has 3 samples"):
        GroundMotion.sampled([0.0, 0.1], [0.0, 1.0], [0, 1, 2])
