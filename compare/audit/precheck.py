"""Closed-form pre-checks of the paper's numbers, before any fit.

Each check asks what a pair of the paper's numbers implies by hand-calculation, with its
verdict computed from the numbers:

* `single_mode_periods`: the natural period a single dominant mode must have for two
  Table 1 rows to stand in the ratio they do (steady-state amplitude of a damped oscillator
  under harmonic ground acceleration; the rows' 2 s of input are mostly steady state);
* `pier_height_from_moment`: the cantilever height for which a pier-top displacement gives a
  pier-base moment, M = 3 E I u / H^2;
* `bearing_static`: the compression and the vertical period a bearing stiffness implies for
  the two-span girder on it (exact Euler-Bernoulli statics, Rayleigh's quotient on the static
  shape for the period);
* `implied_capacity`: the M_u a moment and its DCR imply, M_u = M / DCR (Eq 30).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from bridge import Bridge

#: Implied periods [s] searched by `single_mode_periods`.
PERIOD_RANGE_S = (0.02, 3.0)
#: Two implied values agree within this relative difference [-].
AGREE = 0.10


def steady_amplitude(natural_period: float, period: float, amplitude: float,
                     zeta: float) -> float:
    """Steady-state relative-displacement amplitude [m] of an oscillator of natural period
    T_n [s] and damping ratio zeta under ground acceleration amplitude * sin(2 pi t / T)."""
    wn, w = 2 * math.pi / natural_period, 2 * math.pi / period
    return amplitude / math.sqrt((wn**2 - w**2) ** 2 + (2 * zeta * wn * w) ** 2)


def single_mode_periods(rows: dict[float, float], first: float, second: float,
                        zeta: float) -> list[float]:
    """The natural periods T_n [s] in `PERIOD_RANGE_S` for which one damped mode gives the
    two rows' ratio: rows maps excitation period [s] -> peak [m]."""
    target = rows[first] / rows[second]

    def mismatch(log_tn):
        tn = math.exp(log_tn)
        return math.log(steady_amplitude(tn, first, 1.0, zeta)
                        / steady_amplitude(tn, second, 1.0, zeta) / target)
    grid = np.linspace(math.log(PERIOD_RANGE_S[0]), math.log(PERIOD_RANGE_S[1]), 4000)
    f = np.array([mismatch(g) for g in grid])
    roots = []
    for k in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
        # a sign change across an excitation period is the resonance pole, not a root
        a, b = grid[k], grid[k + 1]
        if any(a <= math.log(p) <= b for p in (first, second)):
            continue
        roots.append(math.exp(brentq(mismatch, a, b, xtol=1e-12)))
    return roots


@dataclass
class PeriodCheck:
    """Per pair of rows, the periods implied; `common`: a period every pair implies within
    `AGREE` (None if there is none)."""

    pairs: dict
    common: float | None

    @property
    def verdict(self) -> str:
        if self.common is not None:
            return f"consistent with one dominant mode of period {self.common:.3f} s"
        return "no single dominant mode gives every pair of rows"


def table1_periods(rows: dict[float, float], zeta: float) -> PeriodCheck:
    """`single_mode_periods` for each pair of rows, and a period common to all pairs."""
    periods = sorted(rows)
    pairs = {(a, b): single_mode_periods(rows, a, b, zeta)
             for i, a in enumerate(periods) for b in periods[i + 1:]}
    common = None
    candidates = [t for roots in pairs.values() for t in roots]
    for t in sorted(candidates):
        if all(any(abs(r / t - 1) <= AGREE for r in roots) for roots in pairs.values()):
            common = t
            break
    return PeriodCheck(pairs, common)


def pier_height_from_moment(moment: float, top_displacement: float, modulus: float,
                            inertia: float) -> float:
    """H [m] with M = 3 E I u / H^2: a cantilever's base moment under a tip displacement u
    [m], M [N m], E [Pa], I [m4]."""
    return math.sqrt(3.0 * modulus * inertia * top_displacement / moment)


@dataclass
class BearingCheck:
    """What a vertical bearing stiffness implies (SI): the bearing's static force and
    compression, the girder's midspan deflection, the first vertical period (Rayleigh) and
    the stiffness that period would need to be `target_period`."""

    bearing_kz: float
    force: float
    compression: float
    deflection: float
    period: float
    rigid_force: float


def _deflections(x: np.ndarray, length: float, w: float, EI: float, R: float) -> np.ndarray:
    """Deflection [m] (down positive) of a simply supported beam of `length` under a uniform
    load w [N/m] and an upward point force R [N] at midspan, at x from one end."""
    udl = w * x * (length**3 - 2 * length * x**2 + x**3) / (24 * EI)
    a = np.minimum(x, length - x)                 # symmetric about midspan
    point = R * a * (3 * length**2 - 4 * a**2) / (48 * EI)
    return udl - point


def bearing_static(bridge: Bridge, bearing_kz: float | None = None) -> BearingCheck:
    """The girder (two spans L, hinged at the abutments) on the bearing at midspan, the
    bearing in series with the pier's axial stiffness; the cap mass and the pier's own
    mass are left out (they do not load the bearing)."""
    pier = bridge.pier(1)
    K = pier.bearing_kz if bearing_kz is None else bearing_kz
    length = 2.0 * bridge.span[0]
    w = bridge.girder_mass_per_length * bridge.gravity
    EI = bridge.girder_modulus * bridge.girder_inertia_vertical
    support = 1.0 / (1.0 / K + pier.pier_height / (pier.pier_modulus * pier.pier_area))
    free = 5 * w * length**4 / (384 * EI)           # midspan, no bearing
    flexibility = length**3 / (48 * EI)             # midspan, per unit point force
    force = free / (flexibility + 1.0 / support)
    x = np.linspace(0.0, length, 2001)
    shape = _deflections(x, length, w, EI, force)
    # Rayleigh on the static shape (uniform mass): omega^2 = g int y / int y^2; the midspan
    # deflection is the support's compression (compatibility)
    omega2 = bridge.gravity * np.trapezoid(shape, x) / np.trapezoid(shape**2, x)
    return BearingCheck(K, force, force / K, float(shape[len(x) // 2]),
                        2 * math.pi / math.sqrt(omega2), 1.25 * w * bridge.span[0])


def stiffness_for_period(bridge: Bridge, period: float) -> float:
    """The bearing stiffness K_z [N/m] that gives `bearing_static`'s period `period` [s],
    or NaN if no stiffness between 1e5 and 1e13 N/m does."""
    def mismatch(log_k):
        return math.log(bearing_static(bridge, math.exp(log_k)).period / period)
    lo, hi = math.log(1e5), math.log(1e13)
    if mismatch(lo) * mismatch(hi) > 0:
        return float("nan")
    return math.exp(brentq(mismatch, lo, hi, xtol=1e-10))


def implied_capacity(moment: float, dcr: float) -> float:
    """M_u [N m] = M / DCR (Eq 30)."""
    return moment / dcr
