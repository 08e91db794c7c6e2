"""The search for the next switching instant on an `analytic.expsum.ExpSum`, compiled.

This is `analytic.events`' search (scan, grazes, the step just after a switch, Newton's
method from the cubic Hermite start) written as loops over the ExpSum's arrays, which numba
compiles: the solver's inner loop, where numpy's per-call overhead and not arithmetic was
the cost. The scan marches the exponentials from point to point by one complex
multiplication each (re-anchored by a direct exp every `REANCHOR` points, which keeps
their round-off near 1e-15), and at each anchor skips the steps that a bound of the
function's rise proves stay below zero (`_steps_below`: the bearing, most of the time well
in contact or well lifted, is not evaluated point by point: at the baseline 1100 of 17000
scan points are); roots are polished on direct evaluations to about 1e-13 s. The compiled
loops are cached on disk per hash of this package's sources (`_cache_dir`).
The numpy functions of `analytic.events` are the reference it is tested against
(`tests/test_expsum.py`); `USE_COMPILED` (False without numba, or with BRIDGE_NUMBA=0 in
the environment) says which one the solver runs, for this search and for the compiled
loop built on it (`analytic.switched_kernel`).
"""
from __future__ import annotations

import hashlib
import math
import os
import shutil
from pathlib import Path

import numpy as np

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


def _pair(exps, start, coef, const, slope, width, j, tau):
    """Function j, its rate and the rate's rate at tau."""
    p = _piece(start, tau)
    u = tau - start[p]
    v = const[p, j] + slope[p, j] * u
    r = const[p, width + j] + slope[p, width + j] * u
    dr = slope[p, width + j]
    for k in range(exps.size):
        e = np.exp(exps[k] * u)
        v += (e * coef[p, k, j]).real
        er = e * coef[p, k, width + j]
        r += er.real
        dr += (er * exps[k]).real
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


def _bracketed_newton(exps, start, coef, const, slope, width, j, left, right, t, order,
                      rising):
    """The zero in [left, right] of function j (order 0) or of its rate (order 1), which
    rises (or falls, `rising` False) through it: Newton's method with the exact
    derivative from t, kept inside the shrinking bracket (bisection otherwise), to
    `TOLERANCE`."""
    for _ in range(200):
        v, r, dr = _pair(exps, start, coef, const, slope, width, j, t)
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


def _newton(exps, start, coef, const, slope, width, j, left, right, fl, fr, rl, rr):
    """`analytic.events.newton`: the root of function j in [left, right], fl < 0 <= fr,
    from the root of the cubic Hermite interpolant."""
    return _bracketed_newton(exps, start, coef, const, slope, width, j, left, right,
                             _hermite_root(left, right, fl, fr, rl, rr), 0, True)


def _graze(exps, start, coef, const, slope, width, j, left, right):
    """`analytic.events.graze_root`: where function j (negative at both ends, its rate
    falling through zero inside) reaches zero before its maximum, or -1 if it does not.
    The maximum by Newton's method on the rate inside its bracket, then the root."""
    peak = _bracketed_newton(exps, start, coef, const, slope, width, j, left, right,
                             0.5 * (left + right), 1, False)
    vp, rp, _dr = _pair(exps, start, coef, const, slope, width, j, peak)
    if vp < 0.0:
        return -1.0
    vl, rl, _dr = _pair(exps, start, coef, const, slope, width, j, left)
    return _newton(exps, start, coef, const, slope, width, j, left, peak, vl, vp, rl, rp)


def _excursion(exps, start, coef, const, slope, width, j, left, right):
    """`analytic.events.short_excursion`: where function j, zero at left and positive at
    right, rises back through zero after a dip inside the step; -1 if it does not dip."""
    n = EXCURSION_SAMPLES
    h = (right - left) / n
    v_prev, r_prev, _dr = _pair(exps, start, coef, const, slope, width, j, left + h)
    for i in range(1, n):
        t_next = right if i + 1 == n else left + (i + 1) * h
        v, r, _dr = _pair(exps, start, coef, const, slope, width, j, t_next)
        if v_prev < 0.0 and v >= 0.0:
            return _newton(exps, start, coef, const, slope, width, j, left + i * h, t_next,
                           v_prev, v, r_prev, r)
        v_prev, r_prev = v, r
    return -1.0


def _polish(exps, start, coef, const, slope, width, left, right, v0, v1, r0, r1, skip,
            best_t, best_j):
    """`analytic.events.first_in_window` on one step [left, right] with the functions'
    values v0, v1 and rates r0, r1 at its ends: the earliest switch in it, improving on
    (best_t, best_j); functions with skip[j] are left out."""
    h = right - left
    for j in range(width):
        if skip[j] or (best_j >= 0 and left >= best_t):
            continue
        t_hit = -1.0
        if v0[j] < 0.0 and v1[j] >= 0.0:
            t_hit = _newton(exps, start, coef, const, slope, width, j, left, right, v0[j],
                            v1[j], r0[j], r1[j])
        elif (r0[j] > 0.0 and r1[j] < 0.0 and v0[j] < 0.0 and v1[j] < 0.0
              and v0[j] + r0[j] * h >= 0.0 and v1[j] - r1[j] * h >= 0.0):
            t_hit = _graze(exps, start, coef, const, slope, width, j, left, right)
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
    """The columns of piece p at u from its exponentials e = e^(exps u)."""
    for c in range(const.shape[1]):
        acc = const[p, c] + slope[p, c] * u
        for k in range(e.size):
            acc += e[k].real * coef[p, k, c].real - e[k].imag * coef[p, k, c].imag
        out[c] = acc


def _columns_at(exps, start, coef, const, slope, tau, out):
    p = _piece(start, tau)
    u = tau - start[p]
    _columns(np.exp(exps * u), coef, const, slope, p, u, out)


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


def _after_switch(exps, start, coef, const, slope, levels, width, t1, skip):
    """`analytic.events.after_switch` and `first_in_window` on the grid's first step
    [0, t1], which starts just after a switch: the earliest switch in it (tau, j), or
    (-1, -1); the functions that have just switched are marked in `skip`."""
    C = 2 * width
    prev = np.empty(C)
    cur = np.empty(C)
    _columns_at(exps, start, coef, const, slope, 0.0, prev)
    _columns_at(exps, start, coef, const, slope, t1, cur)
    best_t, best_j = -1.0, -1
    for j in range(width):
        scale = max(abs(levels[j]), abs(prev[j]), abs(cur[j]))
        skip[j] = abs(prev[j]) <= 1e-9 * max(scale, 1e-300)
        if skip[j] and cur[j] > 0.0:
            t_back = _excursion(exps, start, coef, const, slope, width, j, 0.0, t1)
            if t_back < 0.0:
                t_back = 0.0
            if best_j < 0 or t_back < best_t:
                best_t, best_j = t_back, j
    if best_j >= 0 and best_t == 0.0:
        return best_t, best_j
    return _polish(exps, start, coef, const, slope, width, 0.0, t1, prev[:width],
                   cur[:width], prev[width:], cur[width:], skip, best_t, best_j)


def _rise(amp, rate, speed, slope, s):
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
    all of [0, s]."""
    taylor, curvature, fast = slope, 0.0, 0.0
    for k in range(amp.size):
        if speed[k] * s <= 1.0:
            taylor += rate[k]
            curvature += speed[k] * speed[k] * amp[k]
        else:
            fast += min(2.0, speed[k] * s) * amp[k]
        # the round-off of the values the terms cancel to
        fast += 1e-9 * amp[k]
    return max(0.0, taylor * s + 0.5 * curvature * s * s) + fast


def _steps_below(e, exps, coef, const, slope, start, p, tau, cur, width, step, room):
    """How many scan steps from the point tau just evaluated (values `cur`, exponentials
    `e` there, on piece p) every function provably stays below zero, up to `room`.

    On each piece, from its value at tau (or at the piece's start) the function rises by
    no more than `_rise`, from its terms' amplitude bounds A_k = |coef_k e_k| (with
    |e_k| <= 1 on a later piece of a decaying or oscillating exponential, and its growth
    over the stretch otherwise), their rates there and the polynomial part's slope; the
    values' columns alone are used, the rates' columns not. While that stays below zero
    a step past, no step can cross zero, nor can a graze flagged in it (`_flagged`) reach
    zero, and those steps need not be evaluated. Each piece starts from its own value, so
    a discontinuous ExpSum is bounded too. 0 when a function is not below zero."""
    L = room * step
    end = tau + L
    pieces = coef.shape[0]
    K = exps.size
    amp = np.empty(K)
    rate = np.empty(K)
    speed = np.empty(K)
    for k in range(K):
        speed[k] = abs(exps[k])
    best = room
    for j in range(width):
        upper, t_c, q = cur[j], tau, p
        while t_c < end and upper < 0.0:
            piece_end = min(start[q + 1], end) if q + 1 < pieces else end
            stretch = piece_end - t_c
            for k in range(K):
                ce = coef[q, k, j] * e[k] if q == p else coef[q, k, j]
                grow = math.exp(exps[k].real * stretch) if exps[k].real > 0.0 else 1.0
                amp[k] = 1.01 * abs(ce) * grow
                rate[k] = (ce * exps[k]).real
            if upper + _rise(amp, rate, speed, slope[q, j], stretch + step) >= 0.0:
                # the last whole step from t_c that the bound leaves below zero
                lo_n, hi_n = 0, int(stretch / step) + 1
                while hi_n - lo_n > 1:
                    mid = (lo_n + hi_n) // 2
                    if upper + _rise(amp, rate, speed, slope[q, j], (mid + 1) * step) < 0.0:
                        lo_n = mid
                    else:
                        hi_n = mid
                t_c += lo_n * step
                break
            t_c = piece_end
            q += 1
            if q >= pieces or t_c >= end:
                break
            # the next piece from its own value at its start (u = 0 there)
            upper = const[q, j]
            for k in range(K):
                upper += coef[q, k, j].real
        steps = int((t_c - tau) / step) - 1
        if steps < best:
            best = steps
    return max(best, 0)


#: the most scan steps one bound may clear (`_steps_below`)
SKIP_MAX = 256


def next_crossing_loop(exps, start, coef, const, slope, levels, width, step, span, lo, hi,
                       first):
    """The earliest switch (tau [s], j) in scan steps [lo, hi) of the grid i * step (the
    last point at span), (-1, -1) if none; `first`: step lo = 0 starts just after a
    switch (`_after_switch`)."""
    C = 2 * width
    K = exps.size
    last = int(round(span / step))
    skip = np.zeros(width, dtype=np.bool_)
    prev = np.empty(C)
    cur = np.empty(C)
    i = lo
    if first and lo == 0 and hi > 0:
        best_t, best_j = _after_switch(exps, start, coef, const, slope, levels, width,
                                       span if last == 1 else step, skip)
        if best_j >= 0:
            return best_t, best_j
        skip[:] = False
        i = 1
    if i >= hi:
        return -1.0, -1
    marched = np.exp(exps * step)
    across = np.empty(K, dtype=np.complex128)
    across_length = -1.0
    e = np.empty(K, dtype=np.complex128)
    p, since, prev_tau = 0, REANCHOR, 0.0
    pieces = coef.shape[0]
    n, jumped = i, False
    while n <= hi:
        tau = span if n == last else n * step
        before = p
        while p + 1 < pieces and tau >= start[p + 1]:
            p += 1
        u = tau - start[p]
        direct = jumped or since >= REANCHOR or n == i or n == last or p > before + 1
        across_length = _exponentials(e, exps, marched, across, across_length, start, p,
                                      before, u, direct)
        since = 0 if direct else since + 1
        _columns(e, coef, const, slope, p, u, cur)
        # after a jump the steps in between were cleared by the bound (`_steps_below`)
        if n > i and not jumped and _flagged(prev, cur, width, tau - prev_tau):
            best_t, best_j = _polish(exps, start, coef, const, slope, width, prev_tau, tau,
                                     prev[:width], cur[:width], prev[width:], cur[width:],
                                     skip, -1.0, -1)
            if best_j >= 0:
                return best_t, best_j
        for c in range(C):
            prev[c] = cur[c]
        prev_tau = tau
        ahead = 0
        if since == 0 and n + 2 < hi:
            ahead = _steps_below(e, exps, coef, const, slope, start, p, tau, cur, width, step,
                                 min(SKIP_MAX, hi - n))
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
    the directories of older sources are removed."""
    package = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(package.glob("*.py")):
        digest.update(path.name.encode() + path.read_bytes())
    root = package / "__pycache__" / "numba"
    here = root / digest.hexdigest()[:16]
    if root.is_dir():
        for old in root.iterdir():
            if old != here:
                shutil.rmtree(old, ignore_errors=True)
    return here


def _compiled():
    """The compiled `next_crossing_loop`, or None (numba absent, or BRIDGE_NUMBA=0)."""
    if os.environ.get("BRIDGE_NUMBA", "1") == "0":
        return None
    try:
        import numba
    except ImportError:
        return None
    # read by every numba.njit(cache=True) that follows, here and in the drivers
    numba.config.CACHE_DIR = str(_cache_dir())
    jit = numba.njit(cache=True, nogil=True)
    # the helpers are module globals: compiled in place, the loop calls their compiled forms
    for name in ("_piece", "_pair", "_hermite_root", "_bracketed_newton", "_newton",
                 "_graze", "_excursion", "_polish", "_columns", "_columns_at",
                 "_after_switch", "_flagged", "_rise", "_steps_below", "_exponentials"):
        globals()[name] = jit(globals()[name])
    return jit(next_crossing_loop)


_KERNEL = _compiled()
#: whether the solver searches compiled (numba found and not switched off); tests set it
#: to False to compare with the numpy functions of `analytic.events`
USE_COMPILED = _KERNEL is not None


def next_crossing(form, levels: np.ndarray, step: float, span: float, lo: int, hi: int,
                  first: bool) -> tuple[float, int] | None:
    """The compiled search on `form` (an `ExpSum` whose columns are w functions then their
    rates; `levels` their thresholds' sizes [m], which scale the just-switched test):
    (tau [s], j) of the earliest switch in scan steps [lo, hi), or None."""
    tau, j = _KERNEL(form.exps, form.start, form.coef, form.const, form.slope, levels,
                     levels.size, step, span, lo, hi, first)
    return None if j < 0 else (float(tau), int(j))
