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
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from . import kernel
from .kernel import EXCURSION_SAMPLES, hermite_root
from .expsum import ExpSum, candidates, first_candidate_numpy, grid
from .pieces import pieces
from .propagate import LinearRun, ModalSystem

#: scan points of a record formed at once when looking for the next switch (doubling)
RECORD_STRETCH = 256


def scan_step(modes, t_out: np.ndarray) -> float:
    """Spacing [s] of the scan for sign changes of the gap: a tenth of the shortest period
    among the modes that carry the gap (|b_k| >= 5 % of the largest), and no coarser than
    the output step. The static-correction Ritz modes can carry most of the gap (a stiff
    bearing on a short span: periods of 2 ms with 3 exact modes reaching 19 ms), so the
    number of exact modes alone does not set it. With several bearings (`modes.bearing`
    (r, k)) a mode carries a gap when it carries any bearing's, each against its own
    largest."""
    size = np.abs(modes.bearing).reshape(modes.omega.size, -1)
    carrying = np.any(size >= 0.05 * size.max(axis=0), axis=1)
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


class Watched:
    """The watched functions and their exact rates on one piece of the ground motion,
    from the modal state z at the piece's start t0 [s]; times `tau` [s] are from t0.

    Evaluated as an `analytic.expsum.ExpSum` (built once per piece; on a record, for the
    samples asked about), or, near a resonance where it does not exist, by
    `ModalSystem.propagate` itself."""

    def __init__(self, system: ModalSystem, watches: list[Watch], segment, t0: float, z):
        vectors = np.stack([w.vector for w in watches], axis=1)            # (r, w)
        self.system, self.segment, self.t0, self.z = system, segment, t0, z
        self.observe = system.observer(vectors)
        self.levels = np.array([w.level for w in watches])
        self.signs = np.array([w.sign for w in watches])
        self.width = self.levels.size
        self._record = isinstance(segment, LinearRun)
        self._W = system.half_observer(self.observe)
        self._free = system.run_free(z, segment, t0) if self._record else None
        self._form, self._covers = None, (np.inf, -np.inf)
        self._exact = self._record or self.form(0.0, 0.0) is not None

    @classmethod
    def from_form(cls, form: ExpSum, levels: np.ndarray) -> "Watched":
        """Functions given directly as an `ExpSum` (signs and levels applied; `levels`
        their thresholds [m]), as the search sees them: for tests of the search alone."""
        f = cls.__new__(cls)
        f.levels, f.width = np.asarray(levels, dtype=float), len(levels)
        f._record, f._exact = False, True
        f._form, f._covers = form, (-np.inf, np.inf)
        return f

    def form(self, lo: float, hi: float) -> ExpSum | None:
        """The functions and rates as an `ExpSum` valid for tau in [lo, hi], signs and
        levels applied; None near a resonance."""
        if self._form is not None and self._covers[0] <= lo and hi <= self._covers[1]:
            return self._form
        if self._record:
            raw = self.system.run_form(self._free, self.segment, self.t0, self._W, lo, hi)
        else:
            raw = self.system.exponential_form(self.z, self.segment, self.t0, self._W)
        if raw is None:
            return None
        scale = np.concatenate([self.signs, self.signs])
        offset = np.concatenate([self.signs * self.levels, np.zeros(self.width)])
        self._form = ExpSum(raw.exps, raw.start, raw.coef * scale, raw.const * scale - offset,
                            raw.slope * scale)
        self._covers = (raw.start[0], raw.start[-1]) if self._record else (-np.inf, np.inf)
        return self._form

    def _columns(self, taus: np.ndarray) -> np.ndarray:
        """(nt, 2w): the functions, then their rates, at `taus`."""
        if self._exact:
            return self.form(float(np.min(taus)), float(np.max(taus))).evaluate(taus)
        x = (self.system.propagate(self.z, self.segment, self.t0, taus) @ self.observe).real
        w = self.width
        return np.concatenate([self.signs * (x[:, :w] - self.levels), self.signs * x[:, w:]],
                              axis=1)

    def values(self, taus: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The functions and their rates at `taus`, each (nt, w)."""
        f = self._columns(np.asarray(taus, dtype=float))
        return f[:, :self.width], f[:, self.width:]

    def at(self, j: int, tau: float) -> tuple[float, float]:
        """Function j and its rate at one instant."""
        if self._exact:
            return self.form(tau, tau).pair(j, tau)
        v, r = self.values(np.array([tau]))
        return float(v[0, j]), float(r[0, j])

    def next_crossing(self, step: float, span: float, first: bool
                      ) -> tuple[float, int] | None:
        """The earliest switch (tau [s], j) on the scan grid i * step (the last point at
        span [s]), or None; `first`: the grid starts just after a switch. Compiled where
        `analytic.kernel.USE_COMPILED`, a record formed a stretch at a time (doubling while
        nothing is found); otherwise `search`."""
        last = int(round(span / step))
        if not (self._exact and kernel.USE_COMPILED):
            return search(self, step, span, first)
        if not self._record:
            return kernel.next_crossing(self.form(0.0, 0.0), self.levels, step, span, 0,
                                        last, first)
        lo, stretch = 0, RECORD_STRETCH
        while lo < last:
            top = min(lo + stretch, last)
            taus = grid(step, span, np.array([lo, top]))
            hit = kernel.next_crossing(self.form(taus[0], taus[1]), self.levels, step, span,
                                       lo, top, first and lo == 0)
            if hit is not None:
                return hit
            lo, stretch = top, 2 * stretch
        return None

    def first_candidate(self, step: float, span: float, lo: int, hi: int) -> int:
        """The first scan step in [lo, hi) flagged by `analytic.expsum.candidates`, or -1
        (numpy)."""
        return first_candidate_numpy(self._columns, self.width, step, span, lo, hi)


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


def search(f: Watched, step: float, span: float, first: bool) -> tuple[float, int] | None:
    """`Watched.next_crossing` in numpy (the reference of `analytic.kernel`): the grid's
    first step looked at closely if it starts just after a switch, then the scan
    (`Watched.first_candidate`) and a close look (`first_in_window`: Newton's method, or a
    graze found to stay below zero, and the scan goes on) at each step it flags."""
    last = int(round(span / step))
    lo = 0
    if first:
        hit = first_in_window(f, grid(step, span, np.arange(2)), first=True)
        if hit is not None:
            return hit
        lo = 1
    while lo < last:
        i = f.first_candidate(step, span, lo, last)
        if i < 0:
            return None
        hit = first_in_window(f, grid(step, span, np.arange(i, i + 2)), first=False)
        if hit is not None:
            return hit
        lo = i + 1
    return None


def find_crossing(system: ModalSystem, watches: list[Watch], z, ta: float, t_end: float,
                  segments, h: float) -> tuple[float, int] | None:
    """First time after ta [s], and which watch, where a switching function reaches zero
    rising, before t_end [s]; None if none does. z is the modal state at ta, h [s] the
    scan spacing: each piece of the motion is searched on a uniform grid of spacing at
    most h (`Watched.next_crossing`)."""
    for t0, t1, seg in pieces(segments, ta, t_end):
        f = Watched(system, watches, seg, t0, z)
        span = t1 - t0
        step = span / (max(2, int(math.ceil(span / h)) + 1) - 1)
        hit = f.next_crossing(step, span, first=t0 == ta)
        if hit is not None:
            return t0 + hit[0], hit[1]
        z = system.propagate(z, seg, t0, np.array([span]))[0]
    return None
