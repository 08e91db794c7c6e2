"""Watched functions as sums of exponentials, and the scan for their first zero crossing.

Between switches the exact solution of a state's modal equations is, on each piece of the
ground motion, a sum of exponentials plus a straight line (`analytic.propagate`: free modes
e^(lambda t), harmonic terms e^(mu t), a piecewise-linear record's steady part). A watched
function (a bearing or key deformation minus its threshold) and its exact rate are fixed
linear combinations of the modal state, so they are such sums too:

    F_c(tau) = Re sum_k coef[p, k, c] e^(exps_k u) + const[p, c] + slope[p, c] u,
    u = tau - start[p] on piece p,

for columns c = the w functions, then their w rates. `ExpSum` holds these coefficients
and evaluates them; `first_candidate` scans them on a uniform grid for the first step in
which a function crosses zero rising or may graze it (the rule of
`analytic.events.candidates`). The scan is the solver's inner loop, thousands of points
per switch: it runs compiled (numba) where numba is installed, marching the exponentials
by one complex multiplication per point, and otherwise in numpy windows of direct
exponentials (`first_candidate_numpy`, the reference the compiled kernel is tested
against). Set BRIDGE_NUMBA=0 in the environment for the numpy path.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

#: the numpy scan evaluates this many grid points at once, growing to MAX_WINDOW
WINDOW, MAX_WINDOW = 64, 1024
#: the compiled scan re-anchors its marched exponentials with a direct exp this often,
#: which keeps their round-off near 1e-15 whatever the length of the scan
REANCHOR = 32


@dataclass(frozen=True, eq=False)
class ExpSum:
    """F(tau) on consecutive pieces (see the module docstring).

    exps : (K,) complex exponents [1/s]
    start : (P + 1,) piece breakpoints [s]; the first piece extends back and the last on
    coef : (P, K, C) complex; const, slope : (P, C) real, [m] and [m/s] (rates: [m/s], [m/s2])
    """

    exps: np.ndarray
    start: np.ndarray
    coef: np.ndarray
    const: np.ndarray
    slope: np.ndarray

    @property
    def columns(self) -> int:
        return self.const.shape[1]

    def piece(self, taus: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self.start, taus, side="right") - 1, 0,
                       self.coef.shape[0] - 1)

    def evaluate(self, taus: np.ndarray) -> np.ndarray:
        """F at `taus` [s] -> (nt, C)."""
        taus = np.asarray(taus, dtype=float)
        p = self.piece(taus)
        u = taus - self.start[p]
        e = np.exp(np.outer(u, self.exps))
        if self.coef.shape[0] == 1:
            summed = (e @ self.coef[0]).real
        else:
            summed = np.einsum("nk,nkc->nc", e, self.coef[p]).real
        return summed + self.const[p] + u[:, None] * self.slope[p]

    def pair(self, j: int, tau: float) -> tuple[float, float]:
        """Function j and its rate (columns j and w + j) at one instant."""
        p = 0
        if self.coef.shape[0] > 1:
            p = min(max(int(np.searchsorted(self.start, tau, side="right")) - 1, 0),
                    self.coef.shape[0] - 1)
        u = tau - self.start[p]
        w = self.columns // 2
        value, rate = (np.exp(self.exps * u) @ self.coef[p][:, (j, w + j)]).real
        return (float(value + self.const[p, j] + u * self.slope[p, j]),
                float(rate + self.const[p, w + j] + u * self.slope[p, w + j]))


def grid(step: float, span: float, i: np.ndarray) -> np.ndarray:
    """Scan points i * step [s], the last (index round(span / step)) exactly at span, as
    numpy's linspace(0, span, n) places them."""
    taus = np.asarray(i, dtype=float) * step
    last = int(round(span / step)) if step > 0.0 else 0
    return np.where(np.asarray(i) == last, span, taus)


def candidates(taus: np.ndarray, vals: np.ndarray, rates: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """Masks (nt - 1, w) of the scan steps where a function crosses zero rising, and of
    those where it may graze zero between two negative values. Near a maximum f is
    concave, so it stays below both end tangents: only where both tangents reach 0 inside
    the step can f reach it."""
    crossing = (vals[:-1] < 0.0) & (vals[1:] >= 0.0)
    step = np.diff(taus)[:, None]
    graze = ((rates[:-1] > 0.0) & (rates[1:] < 0.0) & (vals[:-1] < 0.0) & (vals[1:] < 0.0)
             & (vals[:-1] + rates[:-1] * step >= 0.0) & (vals[1:] - rates[1:] * step >= 0.0))
    return crossing, graze


def first_candidate_numpy(evaluate, width: int, step: float, span: float, lo: int,
                          hi: int) -> int:
    """The first step i in [lo, hi) (between scan points i and i + 1) with a `candidates`
    flag, or -1. `evaluate(taus)` -> (nt, 2 width) gives the functions then their rates; the scan
    goes in windows that double while nothing is found."""
    window = WINDOW
    while lo < hi:
        top = min(lo + window, hi)
        taus = grid(step, span, np.arange(lo, top + 1))
        f = evaluate(taus)
        crossing, graze = candidates(taus, f[:, :width], f[:, width:])
        hits = np.flatnonzero(np.any(crossing | graze, axis=1))
        if hits.size:
            return lo + int(hits[0])
        lo, window = top, min(2 * window, MAX_WINDOW)
    return -1


def _first_candidate_loop(exps, start, coef, const, slope, width, step, span, lo, hi):
    """`first_candidate_numpy` for an `ExpSum`'s arrays, as a loop that numba compiles: the
    exponentials at scan point i + 1 are those at i times exp(exps step)."""
    K, C = exps.size, const.shape[1]
    last = int(round(span / step))
    pieces = coef.shape[0]
    marched = np.exp(exps * step)
    e = np.empty(K, dtype=np.complex128)
    prev = np.empty(C)
    cur = np.empty(C)
    p, since, prev_tau = 0, REANCHOR, 0.0
    for i in range(lo, hi + 1):
        tau = span if i == last else i * step
        moved = False
        while p + 1 < pieces and tau >= start[p + 1]:
            p += 1
            moved = True
        u = tau - start[p]
        if moved or since >= REANCHOR or i == lo or i == last:
            for k in range(K):
                e[k] = np.exp(exps[k] * u)
            since = 0
        else:
            for k in range(K):
                e[k] *= marched[k]
            since += 1
        for c in range(C):
            acc = const[p, c] + slope[p, c] * u
            for k in range(K):
                acc += e[k].real * coef[p, k, c].real - e[k].imag * coef[p, k, c].imag
            cur[c] = acc
        if i > lo:
            h = tau - prev_tau
            for j in range(width):
                v0, v1, r0, r1 = prev[j], cur[j], prev[width + j], cur[width + j]
                if v0 < 0.0 and v1 >= 0.0:
                    return i - 1
                if (r0 > 0.0 and r1 < 0.0 and v0 < 0.0 and v1 < 0.0
                        and v0 + r0 * h >= 0.0 and v1 - r1 * h >= 0.0):
                    return i - 1
        for c in range(C):
            prev[c] = cur[c]
        prev_tau = tau
    return -1


def _compiled():
    """The numba-compiled scan loop, or None (numba absent, or BRIDGE_NUMBA=0)."""
    if os.environ.get("BRIDGE_NUMBA", "1") == "0":
        return None
    try:
        import numba
    except ImportError:
        return None
    return numba.njit(cache=True, nogil=True)(_first_candidate_loop)


_KERNEL = _compiled()
#: whether `first_candidate` runs compiled (numba found and not switched off); tests set
#: it to False to compare the two paths
USE_COMPILED = _KERNEL is not None


def first_candidate(form: ExpSum, width: int, step: float, span: float, lo: int,
                    hi: int) -> int:
    """The first flagged step in [lo, hi) of `form`'s scan (see `first_candidate_numpy`),
    compiled while `USE_COMPILED`."""
    if USE_COMPILED and _KERNEL is not None:
        return int(_KERNEL(form.exps, form.start, form.coef, form.const, form.slope, width,
                           step, span, lo, hi))
    return first_candidate_numpy(form.evaluate, width, step, span, lo, hi)
