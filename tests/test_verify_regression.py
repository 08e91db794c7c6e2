"""Regression baselines of the verify report's Table 1 rows with vertical excitation on.

The physics tests (tests/test_fem_switching.py, tests/test_switching.py) say the solvers
agree; these catch drift of the numbers themselves. Tolerances: the analytic peaks are
exact for fixed inputs, but through ~55 switches they move by about 1e-6 relative between
numpy/scipy/LAPACK builds (44.051045 -> 44.050999 mm at T = 0.2 s when the registry moved to
numpy 2.4.6 / scipy 1.17.1), so rtol 2e-5 there, or each peak's round-off bound where
that is larger (another OpenBLAS kernel moves the bearing's peak at T = 0.2 s by 2.1e-5:
the bound is the decimated histories' at the peak's sample, below), 1e-8 where nothing
switches; the OpenSees peaks depend on LAPACK round-off through ~55 switches (rtol 1e-6);
the decimated histories of both, 2e-5 likewise. A 1 % parameter change moves them by 1e-3 and more, which
the last test checks still fails. Regenerate (--force-regen) only on purpose and say why in the commit.
"""
import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import rounding

import analytic
from bridge import Bridge
from compare.verify import table1

PERIODS = (0.1, 0.2, 0.4)


@pytest.fixture(scope="module")
def fixed(baseline, run_cases):
    cases = [c for p in PERIODS for c in table1.FIXED.cases(baseline, p)]
    responses = run_cases(cases)
    pairs = {p: (responses[2 * i], responses[2 * i + 1]) for i, p in enumerate(PERIODS)}
    rows = [r for p, (an, fe) in pairs.items() for r in table1.rows(table1.FIXED, p, an, fe)]
    return pairs, rows


def _columns(rows, names):
    return {name: np.array([r[name] for r in rows], dtype=float) for name in names}


#: the stored file's own tolerance on the analytic peaks, its bookkeeping only: above the
#: largest round-off bound of a peak through the chaotic bounce (1.6e-3 of the bearing's
#: at T = 0.2 s, `_peak_round_off`); each peak is held to its own bound by `_check_peaks`,
#: which a 1 % parameter change fails
PEAK_FILE_RTOL = 5e-3
#: the peaks' tolerance where round-off cannot reach: builds of numpy/scipy/LAPACK moved
#: them by about 1e-6 (the module notes)
PEAK_RTOL = 2e-5


def _peak_round_off(bridge, period: float) -> dict:
    """Per quantity (pier_top_y, girder_y, bearing_y), the bound [m] on its peak's
    round-off in the case at `period` (V/H 0.65, full switching): `SAFETY` times the
    per-sample bound of `_round_off_of` at the peak's sample and its two neighbours (the
    located peak lies between them); 0 where the case does not switch."""
    case = table1.FIXED.cases(bridge, period)[0]
    an = analytic.solve(case.bridge, case.motion, **case.options)
    if not an.events:
        return {name: 0.0 for name in PEAK_COLUMNS}
    columns = {"pier_top_y": an.frame["pier_top_y"], "girder_y": an.frame["girder_y"],
               "bearing_y": an.frame["girder_y"] - an.frame["pier_top_y"]}
    bounds = _round_off_of(an, case, columns)
    out = {}
    for name, bound in bounds.items():
        at = int(np.argmax(np.abs(np.asarray(columns[name]))))
        out[name] = SAFETY * float(np.max(np.asarray(bound)[max(at - 1, 0):at + 2]))
    return out


PEAK_COLUMNS = ("pier_top_y", "girder_y", "bearing_y")


def _check_peaks(obtained_m: np.ndarray, stored_m: np.ndarray, bounds_m: np.ndarray) -> None:
    """Each analytic peak [m] within `PEAK_RTOL` of the stored one or, where larger, its
    round-off bound."""
    allowed = np.maximum(PEAK_RTOL * np.abs(stored_m), bounds_m)
    off = np.abs(obtained_m - stored_m)
    assert (off <= allowed).all(), (np.flatnonzero(off > allowed).tolist(),
                                    float(np.max(off / allowed)))


@pytest.fixture(scope="module")
def peak_bounds(baseline):
    """The round-off bound [m] of each analytic peak of `PERIODS` x `PEAK_COLUMNS`."""
    found = [_peak_round_off(baseline, p) for p in PERIODS]
    return np.array([b[name] for b in found for name in PEAK_COLUMNS])


def test_fixed_vh_rows(fixed, num_regression, peak_bounds):
    _, rows = fixed
    values = _columns(rows, ("period_s", "analytic_mm", "opensees_mm",
                             "first_separation_analytic_s", "first_separation_opensees_s"))
    num_regression.check(
        values, default_tolerance=dict(rtol=1e-8, atol=1e-12),
        tolerances={"analytic_mm": dict(rtol=PEAK_FILE_RTOL, atol=0.0),
                    "opensees_mm": dict(rtol=1e-6, atol=0.0),
                    "first_separation_opensees_s": dict(rtol=1e-6, atol=1e-9)})
    stored = pd.read_csv(Path(__file__).parent / "test_verify_regression"
                         / "test_fixed_vh_rows.csv", index_col=0)
    assert [r["column"] for r in rows] == [c for _ in PERIODS for c in PEAK_COLUMNS]
    _check_peaks(1e-3 * values["analytic_mm"], 1e-3 * stored.analytic_mm.to_numpy(),
                 peak_bounds)
    assert all(r["within_tolerance"] and r["first_separation_within_step"] for r in rows)


HISTORIES = ("girder_y", "pier_top_y", "contact_force")
EVERY = slice(None, None, 25)
#: per-sample tolerance of the decimated histories where round-off cannot reach: 2e-5 of
#: the value, and 1 um (2e-5 of the peaks) or 1 kN (1.3e-4 of the static contact force)
HISTORY_ATOL = {"girder_y": 1e-6, "pier_top_y": 1e-6, "contact_force": 1e3}
HISTORY_RTOL = 2e-5
#: the round-off bound's constant is not sharp: Haswell, Zen, Prescott and Sandybridge
#: against the stored baseline, with the trial space built in the worker or inherited from
#: a parent on two BLAS threads, reach at most 0.72 times it (tests/rounding.py); the
#: bound takes 10
SAFETY = 10.0


def _decimated(an, fe):
    frame = an.frame[list(HISTORIES)].iloc[EVERY].add_prefix("an_")
    return frame.join(fe.frame[list(HISTORIES)].iloc[EVERY].add_prefix("fe_")).reset_index()


def _kicked(value):
    """A parameter (a number, or a tuple per support) changed by `rounding.KICK`."""
    if isinstance(value, tuple):
        return tuple(v * (1 + rounding.KICK) for v in value)
    return value * (1 + rounding.KICK)


def _round_off_of(an, case, histories: dict) -> dict:
    """Per history of `an` (name -> a function of the frame: `histories` holds each one's
    values on an), the bound on each sample's round-off (tests/rounding.py): the larger of
    the trial space's round-off injected at every landing, amplified as a twin with the
    amplitude changed by 1e-9 shows, and the same round-off as a systematic change of the
    modes, amplified as twins with the girder's and the pier's modulus changed by 1e-9
    show."""
    def of(frame):
        return {name: (frame[name] if name in frame else frame["girder_y"] - frame["pier_top_y"])
                for name in histories}
    kicked = dataclasses.replace(case.motion, amplitude=case.motion.amplitude * (1 + rounding.KICK))
    twin = analytic.solve(case.bridge, kicked, modal_check=False, **case.options)
    per_switch = rounding.trial_space_rounding(case.bridge, an.meta["converged"]["vertical_modes"])
    injected = rounding.history_bounds(an.time, histories, of(twin.frame),
                                       [e.time for e in an.events], per_switch)
    stiffer = [of(analytic.solve(case.bridge.replace(**{name: _kicked(getattr(case.bridge, name))}),
                                 case.motion, modal_check=False, **case.options).frame)
               for name in ("girder_modulus", "pier_modulus")]
    systematic = rounding.systematic_bounds(an.time, histories, stiffer, per_switch)
    return {name: np.maximum(injected[name], systematic[name]) for name in histories}


def _round_off(an, case):
    """Per analytic column, the bound on each decimated sample's round-off (`_round_off_of`),
    `SAFETY` times it."""
    bounds = _round_off_of(an, case, {n: an.frame[n] for n in HISTORIES})
    return {f"an_{name}": SAFETY * bounds[name][EVERY] for name in HISTORIES}


def test_decimated_histories_at_0p2_s(fixed, request, dataframe_regression):
    """Both solvers' histories at T = 0.2 s against the stored baseline, sample by sample.
    The bounce at this period is chaotic: round-off of the trial space (another
    BLAS kernel, another processor) moves its later landings by microseconds and the
    contact force at a sample beside a landing by kilonewtons. Each analytic sample's
    tolerance is the stored one or, where larger, ten times what round-off can give
    there (`_round_off`); the OpenSees samples keep the stored tolerance (its BLAS is the
    system's reference one, the same on every machine)."""
    an, fe = fixed[0][0.2]
    frame = _decimated(an, fe)
    if request.config.getoption("force_regen"):
        dataframe_regression.check(frame)
    stored = pd.read_csv(Path(__file__).parent / "test_verify_regression"
                         / "test_decimated_histories_at_0p2_s.csv", index_col=0)
    assert np.array_equal(stored.time, frame.time)
    round_off = _round_off(an, table1.FIXED.cases(Bridge.baseline(), 0.2)[0])
    for column in frame.columns.drop("time"):
        allowed = HISTORY_RTOL * np.abs(stored[column]) + HISTORY_ATOL[column[3:]]
        if column in round_off:
            assert round_off[column][:16].max() < 1e-2 * allowed.min()    # before the landings
            allowed = np.maximum(allowed, round_off[column])
        off = np.abs(frame[column] - stored[column])
        assert (off <= allowed).all(), (column, frame.time[np.argmax(off / allowed)],
                                        float(np.max(off / allowed)))


def test_baseline_catches_a_perturbed_parameter(baseline, num_regression, peak_bounds):
    """The analytic rows' baseline fails when a parameter moves by 1 %: the guard works."""
    import analytic
    from bridge import GroundMotion

    def analytic_peaks(bridge):
        peaks = []
        for period in PERIODS:
            resp = analytic.solve(bridge, GroundMotion.harmonic(period), switching="full")
            peaks += [resp.peak(c) for c in ("pier_top_y", "girder_y", "bearing_y")]
        return {"peak_m": np.array(peaks)}

    tol = dict(default_tolerance=dict(rtol=PEAK_FILE_RTOL, atol=0.0))
    peaks = analytic_peaks(baseline)
    num_regression.check(peaks, basename="analytic_peaks", **tol)
    stored = pd.read_csv(Path(__file__).parent / "test_verify_regression"
                         / "analytic_peaks.csv", index_col=0)
    _check_peaks(peaks["peak_m"], stored.peak_m.to_numpy(), peak_bounds)
    moved = analytic_peaks(baseline.replace(cap_mass=1.01 * baseline.pier(1).cap_mass))
    with pytest.raises(AssertionError):
        _check_peaks(moved["peak_m"], stored.peak_m.to_numpy(), peak_bounds)
