"""Watched functions as sums of exponentials, and the scan for their first zero crossing.

Between switches the exact solution of a state's modal equations is, on each piece of the
ground motion, a sum of exponentials plus a straight line (`analytic.propagate`: free modes
e^(lambda t), harmonic terms e^(mu t), a piecewise-linear record's steady part). A watched
function (a bearing or key deformation minus its threshold) and its exact rate are fixed
linear combinations of the modal state, so they are such sums too:

    F_c(tau) = Re sum_k coef[p, k, c] e^(exps_k u) + const[p, c] + slope[p, c] u,
    u = tau - start[p] on piece p,

for columns c = the w functions, then their w rates. Exactly at (or within
`analytic.propagate.RESONANCE` of) a mode's eigenvalue lambda a forcing term e^(mu t) has
no particular solution of that form; its term k is then secular, e^(exps_k u) replaced by
G(u) = int_0^u e^(lambda (u - s)) e^(mu s) ds (lambda = exps_k, mu = mus_k;
`exp_convolution`),
which is u e^(lambda u) at resonance. `ExpSum` holds these coefficients
and evaluates them; `first_candidate_numpy` scans them on a uniform grid, in windows of
direct exponentials, for the first step in which a function crosses zero rising or may
graze it (`candidates`). `analytic.kernel` is the compiled search on the same arrays.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the numpy scan evaluates this many grid points at once, growing to MAX_WINDOW
WINDOW, MAX_WINDOW = 64, 1024


@dataclass(frozen=True, eq=False)
class ExpSum:
    """F(tau) on consecutive pieces (see the module docstring).

    exps : (K,) complex exponents [1/s]
    start : (P + 1,) piece breakpoints [s]; the first piece extends back and the last on
    coef : (P, K, C) complex; const, slope : (P, C) real, [m] and [m/s] (rates: [m/s], [m/s2])
    mus, secular : (K,) complex [1/s] and bool, or None: the secular terms (the module
        docstring) and their forcing exponents
    """

    exps: np.ndarray
    start: np.ndarray
    coef: np.ndarray
    const: np.ndarray
    slope: np.ndarray
    mus: np.ndarray | None = None
    secular: np.ndarray | None = None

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
        e = self.bases(u)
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
        value, rate = (self.bases(np.array([u]))[0] @ self.coef[p][:, (j, w + j)]).real
        return (float(value + self.const[p, j] + u * self.slope[p, j]),
                float(rate + self.const[p, w + j] + u * self.slope[p, w + j]))


    def bases(self, u: np.ndarray) -> np.ndarray:
        """The terms' bases at u [s] from their pieces' starts -> (nt, K): e^(exps u), or
        G(u) for a secular term."""
        e = np.exp(np.outer(u, self.exps))
        if self.secular is not None and self.secular.any():
            for k in np.flatnonzero(self.secular):
                e[:, k] = exp_convolution(self.exps[k:k + 1], self.mus[k], u,
                                          e[:, k:k + 1])[:, 0]
        return e


def phi1(x: np.ndarray) -> np.ndarray:
    """(exp(x) - 1) / x, 1 at x = 0."""
    x = np.asarray(x, dtype=complex)
    out = np.ones_like(x)
    nz = x != 0
    out[nz] = np.expm1(x[nz]) / x[nz]
    return out


def exp_convolution(lam: np.ndarray, mu: complex, tau: np.ndarray,
                    e_lam: np.ndarray | None = None) -> np.ndarray:
    """int_0^tau exp(lam (tau - s)) exp(mu s) ds for tau (nt,) and lam (m,) -> (nt, m).

    (exp(mu tau) - exp(lam tau)) / (mu - lam), or exp(lam tau) tau phi1((mu - lam) tau)
    where |(mu - lam) tau| < 1 and the first form would cancel (at resonance it is 0/0).
    `e_lam` = exp(lam tau) if the caller has it.
    """
    tau = np.asarray(tau, dtype=float)
    lam = np.asarray(lam)
    if e_lam is None:
        e_lam = np.exp(np.outer(tau, lam))
    diff = mu - lam
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        out = (np.exp(mu * tau)[:, None] - e_lam) / diff[None, :]
    d = np.outer(tau, diff)
    near = np.abs(d) < 1.0
    if np.any(near):
        rows, cols = np.nonzero(near)
        out[rows, cols] = e_lam[rows, cols] * tau[rows] * phi1(d[rows, cols])
    return out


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
