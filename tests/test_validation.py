"""Twenty-odd malformed inputs at the public entry points: each is refused with
one clear message that names the field and what is allowed, never a traceback from inside
numpy or OpenSees. The CLI turns the same messages into exit status 2."""
import math

import numpy as np
import pytest

import analytic
import fem
from bridge import Bridge, GroundMotion
from compare.cli import main
from compare.run.sweep import Sweep

B = Bridge.baseline()
M = GroundMotion.harmonic(0.2, t_end=0.5)
T = np.linspace(0.0, 1.0, 101)

MALFORMED = {
    "negative span": (lambda: B.replace(span=-40.0), r"Bridge\.span must be > 0"),
    "text modulus": (lambda: B.replace(girder_modulus="12e9"),
                     r"Bridge\.girder_modulus must be a number"),
    "NaN cap mass": (lambda: B.replace(cap_mass=math.nan), r"Bridge\.cap_mass must be finite"),
    "damping ratio 1.5": (lambda: B.replace(bearing_damping_ratio=1.5),
                          r"Bridge\.bearing_damping_ratio must be in \[0, 1\)"),
    "zero gap": (lambda: B.replace(shear_key_gap=0.0), r"Bridge\.shear_key_gap must be > 0"),
    "steel ratio 20 %": (lambda: B.replace(pier_steel_ratio=0.2),
                         r"Bridge\.pier_steel_ratio must be in \[0, 0\.1\)"),
    "cover beyond the radius": (lambda: B.replace(pier_steel_cover=1.5),
                                r"Bridge\.pier_steel_cover must be < the pier radius"),
    "unknown parameter": (lambda: B.replace(spam=1.0), r"unknown Bridge parameters \['spam'\]"),
    "unknown variant": (lambda: Bridge.baseline("no-such"), r"unknown variant 'no-such'"),
    "negative period": (lambda: GroundMotion.harmonic(-0.2),
                        r"GroundMotion\.period must be > 0"),
    "V/H as a word": (lambda: GroundMotion.harmonic(0.2, vh="strong"),
                      r"GroundMotion\.vh must be a number or 'dynamic'"),
    "negative delay": (lambda: GroundMotion.harmonic(0.2, delay=-0.1),
                       r"GroundMotion\.delay must be >= 0"),
    "record not increasing": (lambda: GroundMotion.sampled(T[::-1], np.zeros(101)),
                              r"GroundMotion\.time must be finite and start at 0"),
    "record lengths differ": (lambda: GroundMotion.sampled(T, np.zeros(50)),
                              r"GroundMotion\.ag_h has 50 samples, time has 101"),
    "record with NaN": (lambda: GroundMotion.sampled(T, np.full(101, np.nan)),
                        r"GroundMotion\.ag_h contains NaN"),
    "switching policy": (lambda: analytic.solve(B, M, switching="sometimes"),
                         r"switching must be one of \('none', 'paper', 'full'\)"),
    "zero modes": (lambda: analytic.solve(B, M, n_modes=0), r"n_modes must be an integer in"),
    "negative dt": (lambda: analytic.solve(B, M, dt=-0.001), r"Options\.dt must be > 0 \[s\]"),
    "misspelt option": (lambda: analytic.solve(B, M, n_mode=5), r"unknown option\(s\) \['n_mode'\]"),
    "dt too coarse": (lambda: analytic.solve(B, M, dt=0.01),
                      r"dt = 0\.01 s is too coarse: it must be <= 0\.00388"),
    "motion shorter than a step": (
        lambda: analytic.solve(B, GroundMotion.harmonic(0.2, t_end=0.0005), dt=0.001),
        r"the motion ends at t_end = 0\.0005 s, before one step"),
    "OpenSees step too coarse": (lambda: fem.solve(B, M, max_step=0.02),
                                 r"max_step = 0\.02 s is too coarse"),
    "OpenSees one element": (lambda: fem.solve(B, M, elements_per_span=1),
                             r"Mesh\.elements_per_span must be an integer >= 2"),
    "OpenSees friction with paper policy": (
        lambda: fem.solve(B, M, bearing="friction", switching="paper"),
        r"bearing='friction' opens and closes by itself"),
    "sweep without periods": (lambda: Sweep("x", motion={"vh": [0.65]}),
                              r"Sweep\.motion must list 'period'"),
    "sweep scalar axis": (lambda: Sweep("x", motion={"period": 0.2}),
                          r"Sweep\.motion\.period must be a non-empty list"),
}


@pytest.mark.parametrize("name", list(MALFORMED))
def test_malformed_input_gives_its_clear_message(name):
    call, message = MALFORMED[name]
    with pytest.raises(ValueError, match=message):
        call()


@pytest.mark.parametrize("solve", [analytic.solve, fem.solve])
@pytest.mark.parametrize("option, value, message", [
    ("shear_keys", "false", r"shear_keys must be True or False, got 'false'"),
    ("switching", "FULL", r"switching must be one of"),
    ("dt", math.inf, r"dt must be finite"),
])
def test_both_solvers_validate_the_shared_options_alike(solve, option, value, message):
    with pytest.raises(ValueError, match=message):
        solve(B, M, **{option: value})


def test_opensees_options_refuse_what_they_cannot_model():
    with pytest.raises(ValueError, match=r"Options\.friction must be finite"):
        fem.Options(friction=math.inf)
    with pytest.raises(ValueError, match=r"Options\.modal_count must be an integer >= 1"):
        fem.Options(modal_count=2.5)
    with pytest.raises(ValueError, match=r"Options\.modal_count must be an integer >= 1 or "
                                         r"'all', got 'every'"):
        fem.Options(modal_count="every")
    assert fem.Options(modal_count="all").modal_count == "all"
    with pytest.raises(ValueError, match=r"Options\.landing_substeps must be an integer"):
        fem.Options(landing_substeps=0)
    with pytest.raises(ValueError, match=r"Options\.landing_periods must be"):
        fem.Options(landing_periods=-1.0)


def test_any_real_number_type_is_accepted():
    b = B.replace(span=np.int64(40), cap_mass=np.float32(2e5))
    assert b.span == (40.0, 40.0) and type(b.span[0]) is float
    assert GroundMotion.harmonic(np.float64(0.2), vh=np.int32(0)).vh == 0.0
    assert analytic.Options(n_modes=np.int64(5)).n_modes == 5


@pytest.mark.parametrize("argv, fragment", [
    (["case", "--period", "-0.2"], "GroundMotion.period"),
    (["case", "--period", "0.2", "--vh", "lots"], "--vh must be a number or 'dynamic'"),
    (["--variant", "paper-literal", "case", "--period", "0.2", "--n-modes", "0"], "n_modes"),
    (["sweep", "/no/such/file.toml"], "No such file"),
])
def test_cli_exits_2_with_the_message(argv, fragment, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and fragment in err
    assert "Traceback" not in err
