"""Locating switching instants on the exact solution (paper Eq 1-2 and 34).

A switching function is a linear combination of the modal coordinates (a bearing or a gap
deformation) minus a threshold. It is scanned on a grid fine enough for the modes that
carry it, grazes between grid points are caught from its exact rate, and each crossing is
polished by Newton's method to about 1e-13 s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .pieces import pieces
from .propagate import ModalSystem

SCAN_WINDOW = 64          # check points evaluated at once when looking for the next switch ...
MAX_SCAN_WINDOW = 1024    # ... growing up to this many while no switch is found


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


def find_crossing(system: ModalSystem, watches: list[Watch], z, ta: float, t_end: float,
                   segments, h: float) -> tuple[float, int] | None:
    """First time after ta, and which watch, where a switching function reaches zero rising.

    Besides sign changes on the scan grid of spacing h, each extremum of a function between
    two grid points (a sign change of its rate, which is exact too) is checked, so a crossing
    that goes and comes back within one scan step, a graze, is found as well. A crossing is
    polished by Newton's method, a graze by Brent's (on the rate, then the value), both on
    the exact solution to about 1e-13 s.
    """
    vectors = np.stack([w.vector for w in watches], axis=1)            # (r, w)
    levels = np.array([w.level for w in watches])
    signs = np.array([w.sign for w in watches])
    observe = system.observer(vectors)
    nw = len(watches)

    def values(seg, t0, zs, taus):
        x = (system.propagate(zs, seg, t0, taus) @ observe).real
        return signs * (x[:, :nw] - levels), signs * x[:, nw:]

    def value(seg, t0, zs, which, j):
        return lambda tt: float(values(seg, t0, zs, np.array([tt]))[which][0, j])

    def polish(seg, t0, zs, which, j, left, right):
        return brentq(value(seg, t0, zs, which, j), left, right, xtol=1e-13, rtol=1e-15,
                      maxiter=200)

    def newton(seg, t0, zs, j, left, right, f_left, f_right, rate_left, rate_right):
        """The root of watch j in [left, right] (f_left < 0 <= f_right): Newton's method
        with the exact rate, kept inside the shrinking bracket (bisection otherwise), from
        the root of the cubic Hermite interpolant of the scan's values and rates. It needs
        2-3 evaluations where Brent's method needs 10 or more."""
        t = hermite_root(left, right, f_left, f_right, rate_left, rate_right)
        for _ in range(100):
            v, r = values(seg, t0, zs, np.array([t]))
            v, r = float(v[0, j]), float(r[0, j])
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

    def short_excursion(seg, t0, zs, j, left, right):
        """Where watch j, zero at `left` and positive at `right`, rises back through zero
        after dipping below it inside the step; None if it does not dip (a tangency)."""
        fine = np.linspace(left, right, 65)
        v, r = values(seg, t0, zs, fine)
        v, r = v[:, j], r[:, j]
        # v[0] is zero to round-off, so the dip is looked for from the first point after it
        rises = np.flatnonzero((v[1:-1] < 0.0) & (v[2:] >= 0.0)) + 1
        if rises.size == 0:
            return None
        i = rises[0]
        return newton(seg, t0, zs, j, fine[i], fine[i + 1], v[i], v[i + 1], r[i], r[i + 1])

    for t0, t1, seg in pieces(segments, ta, t_end):
        # scan in windows, so the search stops at the next crossing instead of sampling
        # the whole remaining record after every switch
        npts = max(2, int(math.ceil((t1 - t0) / h)) + 1)
        grid = np.linspace(0.0, t1 - t0, npts)
        lo, window = 0, SCAN_WINDOW
        while lo < npts - 1:
            taus = grid[lo:lo + window + 1]
            first = lo == 0
            # a window without a crossing doubles the next one: few, large array operations
            # where events are sparse, small ones where they are dense
            lo, window = lo + window, min(2 * window, MAX_SCAN_WINDOW)
            vals, rates = values(seg, t0, z, taus)                       # (nt, w)
            crossing = (vals[:-1] < 0.0) & (vals[1:] >= 0.0)
            # near a maximum f is concave, so it stays below both end tangents: only where
            # both tangents reach 0 inside the step can f reach it
            step = np.diff(taus)[:, None]
            graze = ((rates[:-1] > 0.0) & (rates[1:] < 0.0) & (vals[:-1] < 0.0) & (vals[1:] < 0.0)
                     & (vals[:-1] + rates[:-1] * step >= 0.0)
                     & (vals[1:] - rates[1:] * step >= 0.0))
            best = None
            if first and t0 == ta:
                # a function that is zero at ta has just switched: look after it, unless it
                # is already positive at the next point. Then either the switch that made it
                # was a tangency (a landing without approach speed, say: the girder touches
                # and lifts at once) and it switches back at ta itself, or it dipped below
                # zero and came back within the step (a lift-off so slow that the flight is
                # shorter than a scan step), and the switch back is inside the step.
                scale = np.maximum(np.abs(levels), np.max(np.abs(vals), axis=0))
                just = np.abs(vals[0]) <= 1e-9 * np.maximum(scale, 1e-300)
                for j in np.flatnonzero(just & (vals[1] > 0.0)):
                    t_back = short_excursion(seg, t0, z, int(j), taus[0], taus[1])
                    if t_back is None:
                        return ta, int(j)
                    if best is None or t_back < best[0]:
                        best = (t_back, int(j))
                crossing[0] &= ~just
                graze[0] &= ~just
            for i, j in zip(*np.nonzero(crossing | graze)):
                left, right = taus[i], taus[i + 1]
                if best is not None and left >= best[0]:
                    continue
                if crossing[i, j]:
                    t_hit = newton(seg, t0, z, j, left, right, vals[i, j], vals[i + 1, j],
                                   rates[i, j], rates[i + 1, j])
                else:
                    peak = polish(seg, t0, z, 1, j, left, right)
                    if value(seg, t0, z, 0, j)(peak) < 0.0:
                        continue
                    t_hit = polish(seg, t0, z, 0, j, left, peak)
                if best is None or t_hit < best[0]:
                    best = (t_hit, int(j))
            if best is not None:
                return t0 + best[0], best[1]
        z = system.propagate(z, seg, t0, np.array([t1 - t0]))[0]
    return None
