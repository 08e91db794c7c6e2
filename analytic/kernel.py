"""The search for the next switching instant on an `analytic.expsum.ExpSum`, compiled.

This is `analytic.events`' search (scan, grazes, the step just after a switch, Newton's
method from the cubic Hermite start) written as loops over the ExpSum's arrays, which numba
compiles: the solver's inner loop, where numpy's per-call overhead and not arithmetic was
the cost. The scan marches the exponentials from point to point by one complex
multiplication each (re-anchored by a direct exp every `REANCHOR` points, which keeps
their round-off near 1e-15), and at each anchor skips the steps that a bound of the
function's rise proves stay below zero (`_steps_below`: the bearing, most of the time well
in contact or well lifted, is not evaluated point by point: at the baseline 1100 of 17000
scan points are); roots are polished on direct evaluations to about 1e-13 s. A secular
term (a mode forced at its own frequency: G(u) = u e^(lambda u) phi1, `secular`) is formed
from its two marched exponentials at each point and bounded as an exponential plus a part
that grows at most linearly (`_rise`). The compiled
loops are cached on disk per hash of this package's sources (`_cache_dir`).
The numpy functions of `analytic.events` are the reference it is tested against
(`tests/test_expsum.py`); `USE_COMPILED` (False without numba, or with BRIDGE_NUMBA=0 in
the environment) says which one the solver runs, for this search and for the compiled
loop built on it (`analytic.switched_kernel`).
"""
from __future__ import annotations

import hashlib
import importlib.util
import math
import os
import shutil
import sys
from collections import namedtuple
from pathlib import Path

import numpy as np

#: an ExpSum's arrays as the compiled search takes them: exps (K,) the exponents [1/s],
#: mus (K,) and secular (K,) a secular term's second exponent and its flag (a term k with
#: secular[k] has the basis G(u) of `secular`, from exps[k] and mus[k], in place of
#: e^(exps[k] u)), then start, coef, const and slope (`analytic.expsum.ExpSum`)
Terms = namedtuple("Terms", "exps mus secular start coef const slope")

#: marched exponentials are recomputed directly this often
REANCHOR = 32
#: a step in which a just-switched function dips and comes back is sampled this finely
#: (by both searches, this one and `analytic.events.short_excursion`)
EXCURSION_SAMPLES = 64
#: roots are polished to this [s]
TOLERANCE = 1e-13


def hermite_root(a: float, b: float, fa: float, fb: float, da: float, db: float) -> float:
    """`_hermite_root` for Python callers (`analytic.events.newton`), never compiled."""
    return _HERMITE(a, b, fa, fb, da, db)


def _piece(start, tau):
    """The piece holding tau (the first extends back, the last on)."""
    lo, hi = 0, start.size - 2
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if start[mid] <= tau:
            lo = mid
        else:
            hi = mid - 1
    return lo


def secular(lam, mu, u, e_lam, e_mu):
    """G(u) = int_0^u e^(lam (u - s)) e^(mu s) ds [s], from e_lam = e^(lam u) and e_mu =
    e^(mu u): the response of a mode of eigenvalue lam to a forcing term e^(mu t) at or
    near it, where the particular solution e^(mu t) / (mu - lam) does not exist (mu = lam,
    G = u e^(lam u)) or cancels. `analytic.expsum.exp_convolution`'s two forms with its
    switch-over: (e_mu - e_lam) / (mu - lam), or e_lam u phi1((mu - lam) u) where
    |(mu - lam) u| < 1, phi1(x) = (e^x - 1) / x by its series (to x^18 / 19!, whose
    remainder is below 1e-17 there). G' = lam G + e^(mu u)."""
    x = (mu - lam) * u
    if abs(x) >= 1.0:
        return (e_mu - e_lam) / (mu - lam)
    term, phi = 1.0 + 0.0j, 1.0 + 0.0j
    for n in range(2, 20):
        term *= x / n
        phi += term
    return e_lam * u * phi


def _pair(f, width, j, tau):
    """Function j of the `Terms` f, its rate and the rate's rate at tau."""
    p = _piece(f.start, tau)
    u = tau - f.start[p]
    v = f.const[p, j] + f.slope[p, j] * u
    r = f.const[p, width + j] + f.slope[p, width + j] * u
    dr = f.slope[p, width + j]
    for k in range(f.exps.size):
        e = np.exp(f.exps[k] * u)
        if f.secular[k]:
            e_mu = np.exp(f.mus[k] * u)
            b = secular(f.exps[k], f.mus[k], u, e, e_mu)
            v += (b * f.coef[p, k, j]).real
            r += (b * f.coef[p, k, width + j]).real
            dr += ((f.exps[k] * b + e_mu) * f.coef[p, k, width + j]).real
            continue
        v += (e * f.coef[p, k, j]).real
        er = e * f.coef[p, k, width + j]
        r += er.real
        dr += (er * f.exps[k]).real
    return v, r, dr


def _hermite_root(a, b, fa, fb, da, db):
    """A root in [a, b] of the cubic Hermite interpolant of f (fa < 0 <= fb, rates da, db),
    within O((b - a)^4) of the true root: a start for Newton's method. Bisection of the
    cubic, cheap next to one evaluation of the exact solution."""
    h = b - a
    c1, c2 = h * da, 3.0 * (fb - fa) - h * (2.0 * da + db)
    c3 = 2.0 * (fa - fb) + h * (da + db)
    lo, hi = 0.0, 1.0
    for _ in range(24):
        mid = 0.5 * (lo + hi)
        if fa + mid * (c1 + mid * (c2 + mid * c3)) < 0.0:
            lo = mid
        else:
            hi = mid
    return a + 0.5 * (lo + hi) * h


def _bracketed_newton(f, width, j, left, right, t, order, rising):
    """The zero in [left, right] of function j (order 0) or of its rate (order 1), which
    rises (or falls, `rising` False) through it: Newton's method with the exact
    derivative from t, kept inside the shrinking bracket (bisection otherwise), to
    `TOLERANCE`."""
    for _ in range(200):
        v, r, dr = _pair(f, width, j, t)
        g, dg = (v, r) if order == 0 else (r, dr)
        if (g < 0.0) == rising:
            left = t
        else:
            right = t
        t_new = t - g / dg if dg != 0.0 else math.inf
        if not left < t_new < right:
            t_new = 0.5 * (left + right)
        if abs(t_new - t) <= TOLERANCE or right - left <= TOLERANCE:
            return t_new
        t = t_new
    return t


def _newton(f, width, j, left, right, fl, fr, rl, rr):
    """`analytic.events.newton`: the root of function j in [left, right], fl < 0 <= fr,
    from the root of the cubic Hermite interpolant."""
    return _bracketed_newton(f, width, j, left, right,
                             _hermite_root(left, right, fl, fr, rl, rr), 0, True)


def _graze(f, width, j, left, right):
    """`analytic.events.graze_root`: where function j (negative at both ends, its rate
    falling through zero inside) reaches zero before its maximum, or -1 if it does not.
    The maximum by Newton's method on the rate inside its bracket, then the root."""
    peak = _bracketed_newton(f, width, j, left, right, 0.5 * (left + right), 1, False)
    vp, rp, _dr = _pair(f, width, j, peak)
    if vp < 0.0:
        return -1.0
    vl, rl, _dr = _pair(f, width, j, left)
    return _newton(f, width, j, left, peak, vl, vp, rl, rp)


def _excursion(f, width, j, left, right):
    """`analytic.events.short_excursion`: where function j, zero at left and positive at
    right, rises back through zero after a dip inside the step; -1 if it does not dip."""
    n = EXCURSION_SAMPLES
    h = (right - left) / n
    v_prev, r_prev, _dr = _pair(f, width, j, left + h)
    for i in range(1, n):
        t_next = right if i + 1 == n else left + (i + 1) * h
        v, r, _dr = _pair(f, width, j, t_next)
        if v_prev < 0.0 and v >= 0.0:
            return _newton(f, width, j, left + i * h, t_next, v_prev, v, r_prev, r)
        v_prev, r_prev = v, r
    return -1.0


def _polish(f, width, left, right, v0, v1, r0, r1, skip, best_t, best_j):
    """`analytic.events.first_in_window` on one step [left, right] with the functions'
    values v0, v1 and rates r0, r1 at its ends: the earliest switch in it, improving on
    (best_t, best_j); functions with skip[j] are left out."""
    h = right - left
    for j in range(width):
        if skip[j] or (best_j >= 0 and left >= best_t):
            continue
        t_hit = -1.0
        if v0[j] < 0.0 and v1[j] >= 0.0:
            t_hit = _newton(f, width, j, left, right, v0[j], v1[j], r0[j], r1[j])
        elif (r0[j] > 0.0 and r1[j] < 0.0 and v0[j] < 0.0 and v1[j] < 0.0
              and v0[j] + r0[j] * h >= 0.0 and v1[j] - r1[j] * h >= 0.0):
            t_hit = _graze(f, width, j, left, right)
        if t_hit >= 0.0 and (best_j < 0 or t_hit < best_t):
            best_t, best_j = t_hit, j
    return best_t, best_j


def _flagged(prev, cur, width, h):
    """`analytic.expsum.candidates` for one step of length h: whether any function crosses
    zero rising in it, or may graze zero, between the columns `prev` and `cur`."""
    for j in range(width):
        v0, v1, r0, r1 = prev[j], cur[j], prev[width + j], cur[width + j]
        if (v0 < 0.0 and v1 >= 0.0) or (
                r0 > 0.0 and r1 < 0.0 and v0 < 0.0 and v1 < 0.0
                and v0 + r0 * h >= 0.0 and v1 - r1 * h >= 0.0):
            return True
    return False


def _columns(e, coef, const, slope, p, u, out):
    """The columns of piece p at u from its terms' bases e (e^(exps u), or G(u) for a
    secular term)."""
    for c in range(const.shape[1]):
        acc = const[p, c] + slope[p, c] * u
        for k in range(e.size):
            acc += e[k].real * coef[p, k, c].real - e[k].imag * coef[p, k, c].imag
        out[c] = acc


def _bases(f, u, e, e_lam, e_mu):
    """The terms' bases at u into e, directly: e^(exps u), or for a secular term G(u),
    with e^(exps u) and e^(mus u) kept in e_lam, e_mu for the marching that follows."""
    for k in range(e.size):
        e[k] = np.exp(f.exps[k] * u)
        if f.secular[k]:
            e_lam[k] = e[k]
            e_mu[k] = np.exp(f.mus[k] * u)
            e[k] = secular(f.exps[k], f.mus[k], u, e_lam[k], e_mu[k])


def _columns_at(f, tau, out):
    p = _piece(f.start, tau)
    u = tau - f.start[p]
    K = f.exps.size
    e = np.empty(K, dtype=np.complex128)
    _bases(f, u, e, np.empty(K, dtype=np.complex128), np.empty(K, dtype=np.complex128))
    _columns(e, f.coef, f.const, f.slope, p, u, out)


def _exponentials(e, exps, marched, across, across_length, start, p, before, u, direct):
    """e^(exps u) at the next scan point, on piece p (the last point's piece `before`):
    directly, or marched from the last point by one factor, e^(exps step) within a piece
    and e^(exps step) e^(-exps length) into the next (u restarts there; one factor for
    equal pieces, a record's samples). Returns the piece length `across` is for."""
    if direct:
        for k in range(e.size):
            e[k] = np.exp(exps[k] * u)
    elif p == before + 1:
        length = start[p] - start[before]
        if length != across_length:
            for k in range(e.size):
                across[k] = marched[k] * np.exp(-exps[k] * length)
            across_length = length
        for k in range(e.size):
            e[k] *= across[k]
    else:
        for k in range(e.size):
            e[k] *= marched[k]
    return across_length


def _secular_bases(f, e, e_lam, e_mu, marched, marched_mu, u, direct):
    """The secular terms' bases G(u) at the next scan point (after `_exponentials`, whose
    values for them it replaces), from e^(exps u) and e^(mus u) formed directly or
    marched by one factor each from the last point (within a piece: a form with secular
    terms is evaluated directly at each new piece)."""
    for k in range(e.size):
        if f.secular[k]:
            if direct:
                e_lam[k] = np.exp(f.exps[k] * u)
                e_mu[k] = np.exp(f.mus[k] * u)
            else:
                e_lam[k] *= marched[k]
                e_mu[k] *= marched_mu[k]
            e[k] = secular(f.exps[k], f.mus[k], u, e_lam[k], e_mu[k])


def _after_switch(f, levels, width, t1, skip):
    """`analytic.events.after_switch` and `first_in_window` on the grid's first step
    [0, t1], which starts just after a switch: the earliest switch in it (tau, j), or
    (-1, -1); the functions that have just switched are marked in `skip`."""
    C = 2 * width
    prev = np.empty(C)
    cur = np.empty(C)
    _columns_at(f, 0.0, prev)
    _columns_at(f, t1, cur)
    best_t, best_j = -1.0, -1
    for j in range(width):
        scale = max(abs(levels[j]), abs(prev[j]), abs(cur[j]))
        skip[j] = abs(prev[j]) <= 1e-9 * max(scale, 1e-300)
        if skip[j] and cur[j] > 0.0:
            t_back = _excursion(f, width, j, 0.0, t1)
            if t_back < 0.0:
                t_back = 0.0
            if best_j < 0 or t_back < best_t:
                best_t, best_j = t_back, j
    if best_j >= 0 and best_t == 0.0:
        return best_t, best_j
    return _polish(f, width, 0.0, t1, prev[:width], cur[:width], prev[width:], cur[width:],
                   skip, best_t, best_j)


def _rise(amp, rate, speed, slope, s, lin_amp, lin_rate):
    """The most a function can rise within s [s] on one piece, from a point where its
    exponential terms k have the amplitude bounds amp[k], rates rate[k] and |lambda_k|
    speed[k], and its polynomial part the slope `slope`.

    A slow term (|lambda_k| s <= 1) is bounded by its Taylor expansion, rate[k] s plus
    half its curvature bound |lambda_k|^2 amp[k] s^2; the slow terms' rates are summed
    before they are bounded, because the large slow terms of a switched state cancel
    (after a separation the girder's free mode and the ground's response are each a
    hundred times the gap they sum to). A fast term is bounded by the lesser of its swing,
    2 amp[k], and its rate bound |lambda_k| amp[k] s: a fast mode of small amplitude
    counts by its swing, not by its rate. Every part grows with s, so the bound holds on
    all of [0, s].

    A secular term c G(u + v) = c e^(lambda v) G(u) + c e^(mu u) G(v) (`secular`) is an
    exponential term (amp, rate as above, speed[k] = max(|lambda|, |mu|)) plus a part b G(v)
    that starts at zero with rate lin_rate[k] = Re b and grows at most linearly, |b G(v)| <=
    lin_amp[k] v (lin_amp[k] = |b| and its growth): slow, by its Taylor expansion with
    |G''| <= 3 speed lin_amp (|lambda|^2 v <= |lambda| there); fast, by lin_amp[k] s."""
    taylor, curvature, fast = slope, 0.0, 0.0
    for k in range(amp.size):
        if speed[k] * s <= 1.0:
            taylor += rate[k]
            curvature += speed[k] * speed[k] * amp[k]
        else:
            fast += min(2.0, speed[k] * s) * amp[k]
        # the round-off of the values the terms cancel to
        fast += 1e-9 * amp[k]
        if lin_amp[k] > 0.0:
            if speed[k] * s <= 1.0:
                taylor += lin_rate[k]
                curvature += 3.0 * speed[k] * lin_amp[k]
            else:
                fast += lin_amp[k] * s
            fast += 1e-9 * lin_amp[k] * s
    return max(0.0, taylor * s + 0.5 * curvature * s * s) + fast


def _modulus(z):
    """|z| as sqrt(re^2 + im^2): the bounds' magnitudes, which carry a 1 % margin and need
    neither hypot's guard against overflow nor its last bit (hypot was a tenth of a
    scan's time)."""
    return math.sqrt(z.real * z.real + z.imag * z.imag)


def speeds(f):
    """Each term's |lambda_k| [1/s], and for a secular term the larger of its two
    exponents' (`_rise`): fixed for a form, so made once per search."""
    K = f.exps.size
    speed = np.empty(K)
    for k in range(K):
        speed[k] = _modulus(f.exps[k])
        if f.secular[k]:
            speed[k] = max(speed[k], _modulus(f.mus[k]))
    return speed


def _term_bounds(f, e, e_mu, q, p, j, stretch, amp, rate, lin_amp, lin_rate):
    """`_rise`'s bounds of function j's terms on piece q over `stretch` [s] from the point
    whose bases are e (and e^(mus u), e_mu) on piece p, or from piece q's start (u = 0:
    e = 1, G = 0) if q is a later one; |e^(lambda v)| <= 1 for a decaying or oscillating
    exponential, its growth over the stretch otherwise."""
    for k in range(f.exps.size):
        lam = f.exps[k]
        if q == p:
            ce = f.coef[q, k, j] * e[k]
        else:
            ce = 0.0j if f.secular[k] else f.coef[q, k, j]
        grow = math.exp(lam.real * stretch) if lam.real > 0.0 else 1.0
        amp[k] = 1.01 * _modulus(ce) * grow
        rate[k] = (ce * lam).real
        lin_amp[k], lin_rate[k] = 0.0, 0.0
        if f.secular[k]:
            b = f.coef[q, k, j] * (e_mu[k] if q == p else 1.0)
            mu = f.mus[k]
            lin_amp[k] = 1.01 * _modulus(b) * math.exp(max(lam.real, mu.real, 0.0) * stretch)
            lin_rate[k] = b.real


def _steps_below(f, e, e_mu, p, tau, cur, width, step, room, speed, work):
    """How many scan steps from the point tau just evaluated (values `cur`, bases `e`
    there and e^(mus u) `e_mu`, on piece p) every function provably stays below zero, up
    to `room`; `speed` the terms' `speeds`, `work` (4, K) room for their bounds.

    On each piece, from its value at tau (or at the piece's start) the function rises by
    no more than `_rise`, from its terms' bounds (`_term_bounds`), their rates there and
    the polynomial part's slope; the values' columns alone are used, the rates' columns
    not. While that stays below zero a step past, no step can cross zero, nor can a graze
    flagged in it (`_flagged`) reach zero, and those steps need not be evaluated. Each
    piece starts from its own value, so a discontinuous ExpSum is bounded too. 0 when a
    function is not below zero."""
    L = room * step
    end = tau + L
    pieces = f.coef.shape[0]
    K = f.exps.size
    amp, rate, lin_amp, lin_rate = work[0], work[1], work[2], work[3]
    best = room
    for j in range(width):
        upper, t_c, q = cur[j], tau, p
        while t_c < end and upper < 0.0:
            piece_end = min(f.start[q + 1], end) if q + 1 < pieces else end
            stretch = piece_end - t_c
            _term_bounds(f, e, e_mu, q, p, j, stretch, amp, rate, lin_amp, lin_rate)
            if upper + _rise(amp, rate, speed, f.slope[q, j], stretch + step, lin_amp,
                             lin_rate) >= 0.0:
                # the last whole step from t_c that the bound leaves below zero
                lo_n, hi_n = 0, int(stretch / step) + 1
                while hi_n - lo_n > 1:
                    mid = (lo_n + hi_n) // 2
                    if upper + _rise(amp, rate, speed, f.slope[q, j], (mid + 1) * step,
                                     lin_amp, lin_rate) < 0.0:
                        lo_n = mid
                    else:
                        hi_n = mid
                t_c += lo_n * step
                break
            t_c = piece_end
            q += 1
            if q >= pieces or t_c >= end:
                break
            # the next piece from its own value at its start (u = 0 there, where G = 0)
            upper = f.const[q, j]
            for k in range(K):
                if not f.secular[k]:
                    upper += f.coef[q, k, j].real
        steps = int((t_c - tau) / step) - 1
        if steps < best:
            best = steps
    return max(best, 0)


#: the most scan steps one bound may clear (`_steps_below`)
SKIP_MAX = 256


def next_crossing_loop(f, levels, width, step, span, lo, hi, first):
    """The earliest switch (tau [s], j) of the `Terms` f in scan steps [lo, hi) of the grid
    i * step (the last point at span), (-1, -1) if none; `first`: step lo = 0 starts just
    after a switch (`_after_switch`)."""
    C, K = 2 * width, f.exps.size
    last = int(round(span / step))
    skip = np.zeros(width, dtype=np.bool_)
    prev, cur = np.empty(C), np.empty(C)
    i = lo
    if first and lo == 0 and hi > 0:
        best_t, best_j = _after_switch(f, levels, width, span if last == 1 else step, skip)
        if best_j >= 0:
            return best_t, best_j
        skip[:] = False
        i = 1
    if i >= hi:
        return -1.0, -1
    marched = np.exp(f.exps * step)
    marched_mu = np.exp(f.mus * step)
    has_secular = np.any(f.secular)
    across = np.empty(K, dtype=np.complex128)
    across_length = -1.0
    e = np.empty(K, dtype=np.complex128)
    e_lam = np.empty(K, dtype=np.complex128)
    e_mu = np.empty(K, dtype=np.complex128)
    speed = speeds(f)
    work = np.empty((4, K))
    p, since, prev_tau = 0, REANCHOR, 0.0
    pieces = f.coef.shape[0]
    n, jumped = i, False
    while n <= hi:
        tau = span if n == last else n * step
        before = p
        while p + 1 < pieces and tau >= f.start[p + 1]:
            p += 1
        u = tau - f.start[p]
        direct = (jumped or since >= REANCHOR or n == i or n == last or p > before + 1
                  or (has_secular and p != before))
        across_length = _exponentials(e, f.exps, marched, across, across_length, f.start, p,
                                      before, u, direct)
        if has_secular:
            _secular_bases(f, e, e_lam, e_mu, marched, marched_mu, u, direct)
        since = 0 if direct else since + 1
        _columns(e, f.coef, f.const, f.slope, p, u, cur)
        # after a jump the steps in between were cleared by the bound (`_steps_below`)
        if n > i and not jumped and _flagged(prev, cur, width, tau - prev_tau):
            best_t, best_j = _polish(f, width, prev_tau, tau, prev[:width], cur[:width],
                                     prev[width:], cur[width:], skip, -1.0, -1)
            if best_j >= 0:
                return best_t, best_j
        for c in range(C):
            prev[c] = cur[c]
        prev_tau = tau
        ahead = 0
        if since == 0 and n + 2 < hi:
            ahead = _steps_below(f, e, e_mu, p, tau, cur, width, step,
                                 min(SKIP_MAX, hi - n), speed, work)
        # a clearance of one step saves nothing: the next point is evaluated either way
        jumped = ahead >= 2
        n += ahead if jumped else 1
    return -1.0, -1


_HERMITE = _hermite_root          # the plain function, kept before any compilation


def _cache_dir() -> Path:
    """Where numba keeps the compiled loops of this package: one directory per hash of
    the package's sources.

    numba re-compiles a cached function when its own file changes, not when one it
    calls in another module does, nor a module constant it read: with its default
    cache, a change to this search would leave `analytic.switched_kernel`'s loop running
    the old one. Under a directory per source hash every change starts a fresh cache;
    the directories of older sources are removed (by `prepare`, on first use)."""
    package = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(package.glob("*.py")):
        digest.update(path.name.encode() + path.read_bytes())
    return package / "__pycache__" / "numba" / digest.hexdigest()[:16]


#: whether the solver searches compiled (numba installed and not switched off by
#: BRIDGE_NUMBA=0); found without importing numba. Tests set it to False to compare with
#: the numpy functions of `analytic.events`.
USE_COMPILED = (os.environ.get("BRIDGE_NUMBA", "1") != "0"
                and importlib.util.find_spec("numba") is not None)
#: the compiled `next_crossing_loop`, once `prepare` has run
_KERNEL = None
_PREPARED = False
#: the compiled loops' names per module: compiled in place as module globals, so that the
#: loops call each other's compiled forms
COMPILED = {
    "analytic.kernel": ("_piece", "secular", "_pair", "_hermite_root", "_bracketed_newton",
                        "_newton", "_graze", "_excursion", "_polish", "_columns", "_bases",
                        "_columns_at", "_after_switch", "_flagged", "_rise", "_term_bounds",
                        "_modulus", "speeds", "_steps_below", "_exponentials",
                        "_secular_bases"),
    "analytic.modal_kernel": ("evaluate", "fields", "from_fields", "start", "piece_of",
                              "outputs", "output_range", "run_sample", "run_state", "run_free",
                              "run_outputs", "run_scan", "segment_scan", "advance_piece",
                              "advance_interval", "pair", "project", "observe", "run_parts",
                              "_watched_terms", "first_switch"),
    "analytic.filters": ("ground_states",),
    "analytic.switched_kernel": ("_first_watched", "_record_interval", "_next_kind", "_stop",
                                 "_record_event", "_constant_loads", "_scheduled_switch",
                                 "switched_loop", "observe_loop"),
}

#: the compiled loops that Python calls (the solver, and the tests that check a loop
#: against its closed form); every other one of `COMPILED` is called from compiled code only
FROM_PYTHON = ("switched_loop", "observe_loop", "ground_states", "secular", "speeds",
               "_steps_below")

#: whether this process has said that the loops are being compiled
_ANNOUNCED = False


def announce_compilation() -> None:
    """Say once per process, on stderr, that the compiled loops' cache is empty for these
    sources (a fresh copy, or changed sources), so that the first solve waits about half a
    minute for numba. A runner that hands solves to worker processes calls it before it
    does: there the compiling happens in the workers, which stay silent."""
    global _ANNOUNCED
    if _ANNOUNCED or not USE_COMPILED or any(_cache_dir().rglob("*.nbi")):
        return
    _ANNOUNCED = True
    print("analytic: compiling the solver's loops (once for these sources, about half a "
          "minute)", file=sys.stderr)


def prepare() -> None:
    """Set up the compiled loops, once per process, on the first solve that runs them:
    numba's cache directory for these sources (older sources' directories removed), every
    loop of `COMPILED` wrapped for compilation in place. Nothing of it happens at import.
    Where the cache is empty (a fresh copy, or changed sources) the main process says once
    on stderr that the loops are being compiled, which takes about half a minute."""
    global _KERNEL, _PREPARED
    if _PREPARED or not USE_COMPILED:
        return
    import importlib

    import numba
    here = _cache_dir()
    if here.parent.is_dir():
        for old in here.parent.iterdir():
            if old != here:
                shutil.rmtree(old, ignore_errors=True)
    import multiprocessing
    if multiprocessing.parent_process() is None:
        announce_compilation()
    # read by every numba.njit(cache=True) that follows
    numba.config.CACHE_DIR = str(here)
    jit = numba.njit(cache=True, nogil=True)
    # a loop only the compiled loops call needs no wrapper that converts Python objects:
    # numba builds one per function, a sizeable share of a cold compile (`make bench`
    # times the first solve in a fresh copy)
    inner = numba.njit(cache=True, nogil=True, no_cpython_wrapper=True, no_cfunc_wrapper=True)
    for module_name, names in COMPILED.items():
        module = importlib.import_module(module_name)
        for name in names:
            wrap = jit if name in FROM_PYTHON else inner
            setattr(module, name, wrap(getattr(module, name)))
    _KERNEL = jit(next_crossing_loop)
    _PREPARED = True


def next_crossing(form, levels: np.ndarray, step: float, span: float, lo: int, hi: int,
                  first: bool) -> tuple[float, int] | None:
    """The compiled search on `form` (an `ExpSum` whose columns are w functions then their
    rates; `levels` their thresholds' sizes [m], which scale the just-switched test):
    (tau [s], j) of the earliest switch in scan steps [lo, hi), or None."""
    prepare()
    tau, j = _KERNEL(terms(form), levels, levels.size, step, span, lo, hi, first)
    return None if j < 0 else (float(tau), int(j))


def terms(form) -> Terms:
    """The `Terms` of an `analytic.expsum.ExpSum` (no secular term where it has none)."""
    K = form.exps.size
    mus = np.zeros(K, dtype=complex) if form.mus is None else form.mus
    secular = np.zeros(K, dtype=np.bool_) if form.secular is None else form.secular
    return Terms(form.exps, mus, secular, form.start, form.coef, form.const, form.slope)
