"""Locating switching instants on the exact solution (paper Eq 1-2 and 34).

A switching function is a linear combination of the modal coordinates (a bearing or a gap
deformation) minus a threshold. It is scanned on a grid fine enough for the modes that
carry it (`scan_step`), grazes between grid points are caught from its exact rate
(`candidates`), and each crossing is polished by Newton's method to about 1e-13 s
(`newton`, started from `hermite_root`); a function that has just switched is looked at
separately (`after_switch`, `short_excursion`). The pieces follow scipy's event handling
in `integrate._ivp` (find_active_events, solve_event_equation), on exact values instead of
an interpolant.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

from .pieces import pieces
from .propagate import ModalSystem

SCAN_WINDOW = 64          # check points evaluated at once when looking for the next switch ...
MAX_SCAN_WINDOW = 1024    # ... growing up to this many while no switch is found
#: a step in which a just-switched function dips and comes back is sampled this finely
EXCURSION_SAMPLES = 64


def scan_step(modes, t_out: np.ndarray) -> float:
    """Spacing [s] of the scan for sign changes of the gap: a tenth of the shortest period
    among the modes that carry the gap (|b_k| >= 5 % of the largest), and no coarser than
    the output step. The static-correction Ritz modes can carry most of the gap (a stiff
    bearing on a short span: periods of 2 ms with 3 exact modes reaching 19 ms), so the
    number of exact modes alone does not set it."""
    carrying = np.abs(modes.bearing) >= 0.05 * np.max(np.abs(modes.bearing))
    shortest = 2.0 * math.pi / np.max(modes.omega[carrying])
    dt_out = t_out[1] - t_out[0] if t_out.size > 1 else t_out[-1]
    return min(dt_out, shortest / 10.0)


@dataclass(frozen=True)
class Watch:
    """A switching function sign * (vector . q - level), watched for rising through zero.

    vector : (r,) modal coefficients of the watched quantity (a bearing deformation [m/m])
    level : its threshold [m]; sign : +1 or -1
    """

    vector: np.ndarray
    level: float
    sign: float


@dataclass(frozen=True, eq=False)
class Watched:
    """The watched functions and their exact rates on one piece of the ground motion,
    from the modal state z at the piece's start t0 [s]; times `tau` [s] are from t0."""

    system: ModalSystem
    observe: np.ndarray       # (2r, 2w) from `ModalSystem.observer`
    levels: np.ndarray
    signs: np.ndarray
    segment: object
    t0: float
    z: np.ndarray

    @classmethod
    def of(cls, system: ModalSystem, watches: list[Watch], segment, t0: float, z) -> "Watched":
        vectors = np.stack([w.vector for w in watches], axis=1)            # (r, w)
        return cls(system, system.observer(vectors), np.array([w.level for w in watches]),
                   np.array([w.sign for w in watches]), segment, t0, z)

    def values(self, taus: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The functions and their rates at `taus`, each (nt, w)."""
        x = (self.system.propagate(self.z, self.segment, self.t0, taus) @ self.observe).real
        nw = self.levels.size
        return self.signs * (x[:, :nw] - self.levels), self.signs * x[:, nw:]

    def at(self, j: int, tau: float) -> tuple[float, float]:
        """Function j and its rate at one instant."""
        v, r = self.values(np.array([tau]))
        return float(v[0, j]), float(r[0, j])


def hermite_root(a: float, b: float, fa: float, fb: float, da: float, db: float) -> float:
    """A root in [a, b] of the cubic Hermite interpolant of f (fa < 0 <= fb, rates da, db),
    within O((b - a)^4) of the true root: a start for Newton's method. Bisection of the
    cubic, cheap next to one evaluation of the exact solution."""
    h = b - a

    def cubic(s):
        h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
        h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
        return h00 * fa + h10 * h * da + h01 * fb + h11 * h * db

    lo, hi = 0.0, 1.0
    for _ in range(24):                 # 6e-8 of the bracket: finer than the cubic itself
        mid = 0.5 * (lo + hi)
        if cubic(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    return a + 0.5 * (lo + hi) * h


def newton(f: Watched, j: int, left: float, right: float, f_left: float, f_right: float,
           rate_left: float, rate_right: float) -> float:
    """The root of function j in [left, right] (f_left < 0 <= f_right): Newton's method
    with the exact rate, kept inside the shrinking bracket (bisection otherwise), from the
    root of the cubic Hermite interpolant of the scan's values and rates. It needs 2-3
    evaluations where Brent's method needs 10 or more."""
    t = hermite_root(left, right, f_left, f_right, rate_left, rate_right)
    for _ in range(100):
        v, r = f.at(j, t)
        if v < 0.0:
            left = t
        else:
            right = t
        step = v / r if r != 0.0 else math.inf
        t_new = t - step
        if not left < t_new < right:
            t_new = 0.5 * (left + right)
        if abs(t_new - t) <= 1e-13 or right - left <= 1e-13:
            return t_new
        t = t_new
    return t


def graze_root(f: Watched, j: int, left: float, right: float) -> float | None:
    """Where function j, negative at both ends of [left, right] with its rate changing
    sign inside, reaches zero at or before its maximum; None if the maximum stays below
    zero. Brent's method on the rate, then on the value."""
    peak = brentq(lambda t: f.at(j, t)[1], left, right, xtol=1e-13, rtol=1e-15, maxiter=200)
    if f.at(j, peak)[0] < 0.0:
        return None
    return brentq(lambda t: f.at(j, t)[0], left, peak, xtol=1e-13, rtol=1e-15, maxiter=200)


def short_excursion(f: Watched, j: int, left: float, right: float) -> float | None:
    """Where function j, zero at `left` and positive at `right`, rises back through zero
    after dipping below it inside the step; None if it does not dip (a tangency)."""
    fine = np.linspace(left, right, EXCURSION_SAMPLES + 1)
    v, r = f.values(fine)
    v, r = v[:, j], r[:, j]
    # v[0] is zero to round-off, so the dip is looked for from the first point after it
    rises = np.flatnonzero((v[1:-1] < 0.0) & (v[2:] >= 0.0)) + 1
    if rises.size == 0:
        return None
    i = rises[0]
    return newton(f, j, fine[i], fine[i + 1], v[i], v[i + 1], r[i], r[i + 1])


def candidates(taus: np.ndarray, vals: np.ndarray, rates: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """Masks (nt - 1, w) of the scan steps where a function crosses zero rising, and of
    those where it may graze zero between two negative values. Near a maximum f is
    concave, so it stays below both end tangents: only where both tangents reach 0 inside
    the step can f reach it."""
    crossing = (vals[:-1] < 0.0) & (vals[1:] >= 0.0)
    step = np.diff(taus)[:, None]
    graze = ((rates[:-1] > 0.0) & (rates[1:] < 0.0) & (vals[:-1] < 0.0) & (vals[1:] < 0.0)
             & (vals[:-1] + rates[:-1] * step >= 0.0)
             & (vals[1:] - rates[1:] * step >= 0.0))
    return crossing, graze


def after_switch(f: Watched, taus, vals) -> tuple[np.ndarray, tuple[float, int] | None]:
    """The functions zero at the scan's first point have just switched: look after it,
    unless one is already positive at the next point. Then either the switch that made it
    was a tangency (a landing without approach speed, say: the girder touches and lifts at
    once) and it switches back at once, or it dipped below zero and came back within the
    step (a lift-off so slow that the flight is shorter than a scan step), and the switch
    back is inside the step. Returns the mask of the just-switched functions and the
    earliest such switch back (tau, j), if any."""
    scale = np.maximum(np.abs(f.levels), np.max(np.abs(vals), axis=0))
    just = np.abs(vals[0]) <= 1e-9 * np.maximum(scale, 1e-300)
    best = None
    for j in np.flatnonzero(just & (vals[1] > 0.0)):
        t_back = short_excursion(f, int(j), taus[0], taus[1])
        if t_back is None:
            t_back = taus[0]
        if best is None or t_back < best[0]:
            best = (t_back, int(j))
    return just, best


def first_in_window(f: Watched, taus: np.ndarray, first: bool) -> tuple[float, int] | None:
    """The earliest switch (tau, j) within the scan points `taus` of one piece; `first`:
    the window starts where the search started, just after a switch."""
    vals, rates = f.values(taus)                                      # (nt, w)
    crossing, graze = candidates(taus, vals, rates)
    best = None
    if first:
        just, best = after_switch(f, taus, vals)
        if best is not None and best[0] == taus[0]:
            return best
        crossing[0] &= ~just
        graze[0] &= ~just
    for i, j in zip(*np.nonzero(crossing | graze)):
        left, right = taus[i], taus[i + 1]
        if best is not None and left >= best[0]:
            continue
        if crossing[i, j]:
            t_hit = newton(f, j, left, right, vals[i, j], vals[i + 1, j], rates[i, j],
                           rates[i + 1, j])
        else:
            t_hit = graze_root(f, j, left, right)
            if t_hit is None:
                continue
        if best is None or t_hit < best[0]:
            best = (t_hit, int(j))
    return best


def find_crossing(system: ModalSystem, watches: list[Watch], z, ta: float, t_end: float,
                  segments, h: float) -> tuple[float, int] | None:
    """First time after ta [s], and which watch, where a switching function reaches zero
    rising, before t_end [s]; None if none does. z is the modal state at ta, h [s] the
    scan spacing.

    The scan goes in windows, so the search stops at the next crossing instead of sampling
    the whole remaining record after every switch; a window without a crossing doubles the
    next one: few, large array operations where events are sparse, small ones where they
    are dense.
    """
    watched = Watched.of(system, watches, None, ta, z)
    for t0, t1, seg in pieces(segments, ta, t_end):
        f = replace(watched, segment=seg, t0=t0, z=z)
        npts = max(2, int(math.ceil((t1 - t0) / h)) + 1)
        grid = np.linspace(0.0, t1 - t0, npts)
        lo, window = 0, SCAN_WINDOW
        while lo < npts - 1:
            taus = grid[lo:lo + window + 1]
            hit = first_in_window(f, taus, first=lo == 0 and t0 == ta)
            lo, window = lo + window, min(2 * window, MAX_SCAN_WINDOW)
            if hit is not None:
                return t0 + hit[0], hit[1]
        z = system.propagate(z, seg, t0, np.array([t1 - t0]))[0]
    return None
