"""Intensity measures of a ground motion, SI units: accelerations [m/s2], velocity [m/s].

The spectral acceleration is the 5 %-damped pseudo-acceleration omega^2 max|u| of a linear
oscillator, computed exactly for the record as both solvers read it (linear between
samples): `scipy.signal.lsim` with linear interpolation integrates the state equations with
the matrix exponential of a first-order hold (the Nigam-Jennings 1969 scheme), with no
time-step error; on a uniform grid the same discrete system runs as a recursive filter.
tests/test_fragility_intensity.py checks it against closed forms, fine time stepping and
pyrotd's frequency-domain spectrum.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.signal import cont2discrete, lfilter, lsim, ss2tf

from bridge import Bridge, GroundMotion

#: intensity measure -> (description, SI unit, unit shown on pages, factor SI -> shown)
MEASURES = {
    "pga": ("peak horizontal ground acceleration", "m/s2", "g", 1.0 / 9.80665),
    "pgv": ("peak horizontal ground velocity", "m/s", "m/s", 1.0),
    "sa_t1h": ("5 %-damped spectral acceleration at the first horizontal period", "m/s2",
               "g", 1.0 / 9.80665),
    "sa_t1v": ("5 %-damped spectral acceleration of the vertical component at the first "
               "vertical period", "m/s2", "g", 1.0 / 9.80665),
    "pga_v": ("peak vertical ground acceleration", "m/s2", "g", 1.0 / 9.80665),
}
DAMPING = 0.05
#: the oscillator's phase advance between output points [rad]
PEAK_PHASE = 0.05


def check_measure(name: str) -> str:
    if name not in MEASURES:
        raise ValueError(f"intensity measure must be one of {sorted(MEASURES)}, got {name!r}")
    return name


def component(motion: GroundMotion, direction: str) -> tuple[np.ndarray, np.ndarray]:
    """(t [s], a [m/s2]) of one component, linear between the points."""
    samples = motion.linear_samples(direction)
    if samples is not None:
        return samples
    t = np.arange(0.0, motion.t_end + 0.5 * motion.default_dt(), motion.default_dt())
    return t, motion.acceleration(direction, t)


def spectral_acceleration(t, accel, period: float, damping: float = DAMPING) -> float:
    """Pseudo-spectral acceleration omega^2 max|u| [m/s2] of a SDOF oscillator of `period`
    [s] and `damping` [-] under base acceleration `accel` [m/s2] at times `t` [s], exact for
    an acceleration linear between samples (module docstring). The oscillator is followed
    for one period after the record (at rest input): a long-period oscillator's peak can
    come in its free vibration, as frequency-domain codes such as pyrotd find too."""
    if not period > 0.0:
        raise ValueError(f"period must be > 0 s, got {period!r}")
    omega = 2.0 * math.pi / period
    system = ([[0.0, 1.0], [-omega ** 2, -2.0 * damping * omega]], [[0.0], [-1.0]],
              [[1.0, 0.0]], [[0.0]])
    t, accel = np.asarray(t, dtype=float), np.asarray(accel, dtype=float)
    step = float(np.min(np.diff(t)))
    tail = t[-1] + step * np.arange(1, int(np.ceil(period / step)) + 2)
    t, accel = np.concatenate([t, tail]), np.concatenate([accel, np.zeros(tail.size)])
    # output points close enough that the peak between them is missed by < 3e-4 relative
    # (1 - cos(w h / 2) at w h <= PEAK_PHASE); the input stays the same piecewise line
    sub = max(1, int(np.ceil(omega * step / PEAK_PHASE)))
    if sub > 1:
        fine = np.linspace(0.0, 1.0, sub + 1)[:-1]
        grid = np.concatenate([(t[:-1, None] + np.diff(t)[:, None] * fine).ravel(), t[-1:]])
        t, accel = grid, np.interp(grid, t, accel)
    return float(omega ** 2 * np.max(np.abs(_first_order_hold(system, t, accel))))


def _first_order_hold(system, t: np.ndarray, accel: np.ndarray) -> np.ndarray:
    """The output of `system` at `t` (uniform steps) for an input linear between them:
    the state equations discretised exactly for that input (`cont2discrete`, "foh") and run
    as a recursive filter (`lfilter`), which is what `lsim(..., interp=True)` computes
    step by step."""
    step = float(t[1] - t[0])
    if not np.allclose(np.diff(t), step, rtol=1e-6, atol=0.0):
        _, out, _ = lsim(system, accel, t, interp=True)
        return out
    ad, bd, cd, dd, _ = cont2discrete(tuple(np.asarray(m, float) for m in system), step,
                                      method="foh")
    b, a = ss2tf(ad, bd, cd, dd)
    return lfilter(b[0], a, accel)


def spectrum(t, accel, periods, damping: float = DAMPING) -> np.ndarray:
    """`spectral_acceleration` at each of `periods` [s] -> [m/s2]."""
    return np.array([spectral_acceleration(t, accel, p, damping) for p in periods])


def peak_velocity(t, accel) -> float:
    """Peak |v| [m/s] of the velocity from rest, integrated exactly at the samples (the
    trapezoid rule is exact for a linear acceleration)."""
    t, accel = np.asarray(t, dtype=float), np.asarray(accel, dtype=float)
    v = np.concatenate([[0.0], np.cumsum(0.5 * (accel[1:] + accel[:-1]) * np.diff(t))])
    return float(np.max(np.abs(v)))


def bridge_periods(bridge: Bridge) -> dict[str, float]:
    """The bridge's first horizontal and first vertical periods [s] in the contact state
    (`analytic.periods`), at which Sa(T1h) and Sa(T1v) are taken."""
    from analytic import periods
    return {"t1h": float(periods(bridge, "horizontal", "contact", 1)[0]),
            "t1v": float(periods(bridge, "vertical", "contact", 1)[0])}


def measures(motion: GroundMotion, periods: dict[str, float]) -> dict[str, float]:
    """Every intensity measure of `MEASURES` for `motion` (SI), with the bridge `periods`
    of `bridge_periods`."""
    th, ah = component(motion, "horizontal")
    tv, av = component(motion, "vertical")
    return {"pga": float(np.max(np.abs(ah))), "pgv": peak_velocity(th, ah),
            "sa_t1h": spectral_acceleration(th, ah, periods["t1h"]),
            "sa_t1v": spectral_acceleration(tv, av, periods["t1v"]),
            "pga_v": float(np.max(np.abs(av)))}
