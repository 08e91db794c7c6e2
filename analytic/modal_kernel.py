"""Compiled pieces of the exact modal propagation that the compiled loop
(`analytic.switched_kernel`) runs.

Each is the loop form of a numpy step of `analytic.propagate.ModalSystem`, on the first of
each conjugate eigenpair (every system here is paired, `ModalSystem.paired`): the
particular solution's parts shifted to a start (`_particular_from`), the state from them
(`_propagate_particular`), and the fields [q, q'] of a modal state and back
(`displacement_velocity`, `to_modal`). `coefficients` lays out, once per solve, the
particular solutions of every piece of the motion for the drivers' arrays.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import kernel
from .pieces import pieces
from .events import RECORD_STRETCH
from . import filters
from .propagate import LinearRun


@dataclass(frozen=True)
class Fallback:
    """Why a compiled loop did not run a case: the numpy driver runs it instead, and the
    response's meta["backend"] says so with this reason."""

    reason: str


#: the reason where nothing is compiled at all
NOT_COMPILED = Fallback("numba is not installed, or BRIDGE_NUMBA=0")
#: what a loop's status code other than done means
STOPPED = {1: "more switches than the compiled loop's event arrays hold",
           2: "a state's switching scan over its point budget"}


def evaluate(lam, free, steady, ramp, d, mu, nterms, res, tau, z):
    """z(tau), first of each pair: e^(lam tau) free + steady + ramp tau + sum_j d_j e^(mu_j tau)
    (`ModalSystem._propagate_particular`), with d_ji G_ji(tau) (`kernel.secular`) in place of
    d_ji e^(mu_j tau) for the resonant pairs res[j, i] (`ModalSystem.split_coefficients`)."""
    for i in range(lam.size):
        z[i] = np.exp(lam[i] * tau) * free[i] + steady[i] + ramp[i] * tau
    for j in range(nterms):
        e = np.exp(mu[j] * tau)
        for i in range(lam.size):
            if res[j, i]:
                z[i] += d[j, i] * kernel.secular(lam[i], mu[j], tau, np.exp(lam[i] * tau), e)
            else:
                z[i] += d[j, i] * e


def fields(cols, vals, counts, z, x):
    """x = [q, q'] = Re(V z) of the full state, from the first of each pair: 2 Re(V_half z),
    over the non-zero entries of V_half's columns (`sparse_columns`: with modal damping
    each mode's eigenvectors touch its own q and q' only)."""
    for row in range(x.size):
        x[row] = 0.0
    for i in range(z.size):
        for t in range(counts[i]):
            v = vals[i, t]
            x[cols[i, t]] += 2.0 * (v.real * z[i].real - v.imag * z[i].imag)


def advance_piece(lam, is_run, R, GI, AB, run_t0, run_h, const, steady, ramp, d, mu, nterms,
                  res, shift, t0, t1, z, t_out, lo, hi, cols, vals, counts, Q, QD, free,
                  steady_s, d_s):
    """`analytic.pieces.advance` on one piece [t0, t1] [s] of the motion: the fields at
    the output times t_out[lo:hi] (rows of Q, QD) and z carried from t0 to t1 (first of
    each pair). A record's piece (`is_run`) by `run_state` with the constant load's steady
    state `const`; a closed-form one by its particular parts (steady with that load
    included, ramp, d, mu, nterms, res; `shift` from its segment's start to t0)."""
    if is_run:
        run_free(lam, R, GI, AB, run_t0, run_h, t0, z, const, free)
        if hi > lo:
            run_outputs(lam, R, GI, AB, run_t0, run_h, t0, free, const, t_out, lo, hi, cols,
                        vals, counts, Q, QD)
        run_state(lam, R, GI, AB, run_t0, run_h, t0, free, const, t1, z)
    else:
        start(lam, z, steady, ramp, d, mu, nterms, res, shift, free, steady_s, d_s)
        if hi > lo:
            outputs(lam, free, steady_s, ramp, d_s, mu, nterms, res, t0, t_out, lo, hi, cols,
                    vals, counts, Q, QD)
        evaluate(lam, free, steady_s, ramp, d_s, mu, nterms, res, t1 - t0, z)


def advance_interval(lam, is_run, R, GI, AB, run_t0, run_h, const, extra, breaks, seg_t0,
                     steady, ramp, d, mu, nterms, res, t, tb, final, z, t_out, oi, cols, vals,
                     counts, Q, QD):
    """`analytic.pieces.advance` over a state interval [t, tb] [s], piece by piece
    (`advance_piece`): the fields at its output times from index oi on, and z carried to
    tb. The closed-form pieces' steady parts are steady[p] + `extra` (a constant load they
    were formed without), a record's constant load's steady state `const`; `final`: tb
    ends the run. Returns the output rows [first, last) it wrote."""
    m = lam.size
    free = np.empty(m, dtype=np.complex128)
    steady_s = np.empty(m, dtype=np.complex128)
    d_s = np.empty((mu.shape[1], m), dtype=np.complex128)
    loaded = np.empty(m, dtype=np.complex128)
    k0 = piece_of(breaks, t)
    k, first = k0, -1
    while True:
        t0 = t if k == k0 else breaks[k]
        t1 = min(breaks[k + 1], tb) if k + 2 < breaks.size else tb
        lo, oi = output_range(t_out, oi, t0, t1, final and t1 == tb)
        if first < 0:
            first = lo
        for c in range(m):
            loaded[c] = steady[k, c] + extra[c]
        advance_piece(lam, is_run[k], R, GI, AB, run_t0, run_h, const, loaded, ramp[k], d[k],
                      mu[k], nterms[k], res[k], t0 - seg_t0[k], t0, t1, z, t_out, lo, oi, cols,
                      vals, counts, Q, QD, free, steady_s, d_s)
        if t1 >= tb:
            return first, oi
        k += 1


def pair(vector, x):
    """(vector . q, vector . q') of the fields x = [q, q']: the bearing's deformation and
    its rate at a switch."""
    r = vector.size
    value, rate = 0.0, 0.0
    for c in range(r):
        value += x[c] * vector[c]
        rate += x[r + c] * vector[c]
    return value, rate


def project(P, x):
    """[P q, P q'] of the fields x = [q, q'] (`analytic.trial.project`, paper Eq 28: P the
    rotation between the states' modes)."""
    r = P.shape[0]
    y = np.zeros(2 * r)
    for a in range(r):
        for b in range(r):
            y[a] += P[a, b] * x[b]
            y[r + a] += P[a, b] * x[r + b]
    return y


def sparse_columns(Vh: np.ndarray):
    """The non-zero entries of each column of the half eigenvector matrices Vh (S, 2r, m):
    rows (S, m, n) and values (S, m, n), and their counts (S, m)."""
    columns = np.swapaxes(Vh, 1, 2)                                  # (S, m, 2r)
    nonzero = columns != 0.0
    counts = nonzero.sum(axis=2).astype(np.int64)
    n = max(int(counts.max()), 1)
    # the non-zero rows first, in ascending order (a stable sort of the zero flags)
    rows = np.argsort(~nonzero, axis=2, kind="stable")[:, :, :n].astype(np.int64)
    values = np.take_along_axis(columns, rows, axis=2)
    values[np.arange(n)[None, None, :] >= counts[:, :, None]] = 0.0
    return rows, values, counts


def outputs(lam, free, steady, ramp, d, mu, nterms, res, t0, t_out, lo, hi, cols, vals,
            counts, Q, QD):
    """The fields q, q' (rows of Q, QD) at the output times t_out[lo:hi] [s] of a state
    whose particular parts (`start`) hold from t0 [s]: `evaluate` then `fields`, with the
    exponentials marched from one output to the next by one complex multiplication where
    the outputs are evenly spaced, re-anchored directly every `kernel.REANCHOR` outputs
    (as the switching scan does), which keeps their round-off near 1e-15; a resonant
    pair's term from them (`evaluate`)."""
    m, r = lam.size, Q.shape[1]
    e_lam = np.empty(m, dtype=np.complex128)
    e_mu = np.empty(max(nterms, 1), dtype=np.complex128)
    f_lam = np.empty(m, dtype=np.complex128)
    f_mu = np.empty(max(nterms, 1), dtype=np.complex128)
    z = np.empty(m, dtype=np.complex128)
    x = np.empty(2 * r)
    h = t_out[lo + 1] - t_out[lo] if hi - lo > 1 else 0.0
    for i in range(m):
        f_lam[i] = np.exp(lam[i] * h)
    for j in range(nterms):
        f_mu[j] = np.exp(mu[j] * h)
    since = kernel.REANCHOR
    for oi in range(lo, hi):
        tau = t_out[oi] - t0
        even = oi > lo and abs((t_out[oi] - t_out[oi - 1]) - h) <= 1e-9 * h
        if since >= kernel.REANCHOR or not even:
            for i in range(m):
                e_lam[i] = np.exp(lam[i] * tau)
            for j in range(nterms):
                e_mu[j] = np.exp(mu[j] * tau)
            since = 0
        else:
            for i in range(m):
                e_lam[i] *= f_lam[i]
            for j in range(nterms):
                e_mu[j] *= f_mu[j]
            since += 1
        for i in range(m):
            z[i] = e_lam[i] * free[i] + steady[i] + ramp[i] * tau
        for j in range(nterms):
            for i in range(m):
                if res[j, i]:
                    z[i] += d[j, i] * kernel.secular(lam[i], mu[j], tau, e_lam[i], e_mu[j])
                else:
                    z[i] += d[j, i] * e_mu[j]
        fields(cols, vals, counts, z, x)
        for c in range(r):
            Q[oi, c] = x[c]
            QD[oi, c] = x[r + c]


def output_range(t_out, oi, t0, t1, is_last):
    """The output indices [lo, hi) in [t0, t1) (and t1 itself when it ends the run), from
    oi on: `analytic.pieces.output_mask` on a sorted grid."""
    eps = 1e-12 * max(1.0, t1)
    nt = t_out.size
    while oi < nt and t_out[oi] < t0 - eps:
        oi += 1
    hi = oi
    while hi < nt and (t_out[hi] < t1 - eps or (is_last and abs(t_out[hi] - t1) <= eps)):
        hi += 1
    return oi, hi


def from_fields(Vinv, x, z):
    """The first of each pair of V^-1 x."""
    for i in range(z.size):
        acc = 0.0j
        for c in range(x.size):
            acc += Vinv[2 * i, c] * x[c]
        z[i] = acc


def start(lam, z0, steady, ramp, d, mu, nterms, res, shift, free, steady_s, d_s):
    """`ModalSystem._particular_from`: the parts shifted from the segment's start to t0.
    A resonant pair's term d G(t0 - seg.t0 + tau) is e^(lam tau) d G(shift) + d e^(mu shift)
    G(tau) (G(0) = 0): a free vibration, already in z0, and d_s = d e^(mu shift), which
    is zero at t0 and so leaves the free vibration as it is."""
    for i in range(lam.size):
        steady_s[i] = steady[i] + ramp[i] * shift
        free[i] = z0[i] - steady_s[i]
    for j in range(nterms):
        e = np.exp(mu[j] * shift)
        for i in range(lam.size):
            d_s[j, i] = d[j, i] * e
            if not res[j, i]:
                free[i] -= d_s[j, i]


def piece_of(breaks, t):
    """The piece [breaks[k], breaks[k + 1]) holding t (the last one at its end)."""
    k = 0
    while k + 2 < breaks.size and breaks[k + 1] <= t:
        k += 1
    return k


def _watched_terms(c, width, signs, levels):
    """Column c's sign and the threshold it subtracts: the functions sign_j (x_j - level_j)
    come first, their rates sign_j x_j' after (`analytic.events.Watched.form`)."""
    j = c % width
    return signs[j], (signs[j] * levels[j] if c < width else 0.0)


def segment_scan(lam, free, steady, ramp, d, mu, nterms, res, W, signs, levels, width, step,
                 span, first):
    """`analytic.events.Watched.next_crossing` on a closed-form piece: the `width` watched
    functions (W (m, 2 width) their and their rates' half observers, `signs`, thresholds
    `levels` [m]) as the ExpSum of `ModalSystem.exponential_form` from the parts at its
    start (`start`), one term per mode and forcing term and one secular term per resonant
    pair res[j, i], scanned by `analytic.kernel`; (tau [s], j) of the first switch, or
    (-1, -1)."""
    m = lam.size
    nsec = 0
    for j in range(nterms):
        for i in range(m):
            if res[j, i]:
                nsec += 1
    K = m + nterms + nsec
    C = 2 * width
    exps = np.empty(K, dtype=np.complex128)
    mus = np.zeros(K, dtype=np.complex128)
    secular = np.zeros(K, dtype=np.bool_)
    coef = np.empty((1, K, C), dtype=np.complex128)
    const = np.empty((1, C))
    slope = np.empty((1, C))
    for i in range(m):
        exps[i] = lam[i]
    for j in range(nterms):
        exps[m + j] = mu[j]
    k = m + nterms
    for j in range(nterms):
        for i in range(m):
            if res[j, i]:
                exps[k], mus[k], secular[k] = lam[i], mu[j], True
                k += 1
    for c in range(C):
        sign, shift = _watched_terms(c, width, signs, levels)
        acc_c, acc_s = 0.0, 0.0
        for i in range(m):
            coef[0, i, c] = sign * free[i] * W[i, c]
            acc_c += (steady[i] * W[i, c]).real
            acc_s += (ramp[i] * W[i, c]).real
        k = m + nterms
        for j in range(nterms):
            acc = 0.0j
            for i in range(m):
                if res[j, i]:
                    coef[0, k, c] = sign * (d[j, i] * W[i, c])
                    k += 1
                else:
                    acc += d[j, i] * W[i, c]
            coef[0, m + j, c] = sign * acc
        const[0, c] = sign * acc_c - shift
        slope[0, c] = sign * acc_s
    last = int(round(span / step))
    form = kernel.Terms(exps, mus, secular, np.array([0.0, np.inf]), coef, const, slope)
    return kernel._KERNEL(form, levels[:width], width, step, span, 0, last, first)


def run_sample(t, run_t0, run_h, K):
    """`LinearRun.sample`: the record sample holding t [s]."""
    k = int(math.floor((t - run_t0) / run_h + 1e-9))
    return min(max(k, 0), K - 1)


def run_parts(R, GI, AB, k, i):
    """Mode i's ground parts on record sample k: R_k - S_k, S_k and D_k, from the state
    from rest R_k (`filters.ground_states`), the mode's g and 1 / lam (GI) and the sample's
    acceleration a_k and its slope b_k (AB): the ramp D_k = -b_k g / lam and steady part
    S_k = (D_k - a_k g) / lam of the particular solution (`propagate._ground_parts`'
    operations in its order, so equal to its arrays to the last bit). Formed where used
    rather than stored: three (K, m) arrays less a state, whose fresh pages cost more than
    the arithmetic."""
    g, inv = GI[0, i], GI[1, i]
    ramp = -(AB[1, k] * (g * inv))
    steady = (ramp - AB[0, k] * g) * inv
    return R[k, i] - steady, steady, ramp


def run_state(lam, R, GI, AB, run_t0, run_h, t0, free, const, t, z):
    """z(t) on a record (first of each pair) from the free vibration `free` at t0 [s]:
    e^(lam (t - t0)) free + R(t) + const, R the ground's response from rest, on its sample
    k written as e^(lam u) A_k + S_k + u D_k (u = t - t_k; A = R_k - S_k, S and D the
    particular solution of the sample's linear piece, `run_parts`), const = -g0 / lam the
    constant load's steady state."""
    k = run_sample(t, run_t0, run_h, R.shape[0])
    u = t - (run_t0 + k * run_h)
    for i in range(lam.size):
        a, st, rp = run_parts(R, GI, AB, k, i)
        z[i] = (np.exp(lam[i] * (t - t0)) * free[i] + np.exp(lam[i] * u) * a + st
                + u * rp + const[i])


def run_free(lam, R, GI, AB, run_t0, run_h, t0, z0, const, free):
    """The free vibration at t0 [s] of the state z0 there: z0 - R(t0) - const."""
    run_state(lam, R, GI, AB, run_t0, run_h, t0, np.zeros(lam.size, dtype=np.complex128), const,
              t0, free)
    for i in range(lam.size):
        free[i] = z0[i] - free[i]


def run_outputs(lam, R, GI, AB, run_t0, run_h, t0, free, const, t_out, lo, hi, cols, vals,
                counts, Q, QD):
    """`outputs` on a record: `run_state` at each output time t_out[lo:hi] [s], with
    e^(lam (t - t0)) marched from one output to the next where they are evenly spaced
    (re-anchored as `outputs` does) and e^(lam u) kept while u, the time into the sample,
    repeats to 1e-15 s (outputs on the samples: about 1e-11 of the term's size)."""
    m, r, K = lam.size, Q.shape[1], R.shape[0]
    z = np.empty(m, dtype=np.complex128)
    x = np.empty(2 * r)
    e_t = np.empty(m, dtype=np.complex128)
    e_u = np.empty(m, dtype=np.complex128)
    h = t_out[lo + 1] - t_out[lo] if hi - lo > 1 else 0.0
    f_t = np.exp(lam * h)
    since, u_kept = kernel.REANCHOR, math.nan
    for oi in range(lo, hi):
        t = t_out[oi]
        even = oi > lo and abs((t - t_out[oi - 1]) - h) <= 1e-9 * h
        if since >= kernel.REANCHOR or not even:
            for i in range(m):
                e_t[i] = np.exp(lam[i] * (t - t0))
            since = 0
        else:
            for i in range(m):
                e_t[i] *= f_t[i]
            since += 1
        k = run_sample(t, run_t0, run_h, K)
        u = t - (run_t0 + k * run_h)
        if not abs(u - u_kept) <= 1e-15:
            for i in range(m):
                e_u[i] = np.exp(lam[i] * u)
            u_kept = u
        for i in range(m):
            a, st, rp = run_parts(R, GI, AB, k, i)
            z[i] = e_t[i] * free[i] + e_u[i] * a + st + u * rp + const[i]
        fields(cols, vals, counts, z, x)
        for c in range(r):
            Q[oi, c] = x[c]
            QD[oi, c] = x[r + c]


def run_scan(lam, R, GI, AB, run_t0, run_h, t0, free, const, W, signs, levels, width, step,
             span, first):
    """`analytic.events.Watched.next_crossing` on a record: the watched functions (as in
    `segment_scan`) as an ExpSum over the samples, formed a stretch of `RECORD_STRETCH`
    scan points at a time, doubling while nothing is found (`ModalSystem.run_form`);
    (tau [s], j) of the first switch, or (-1, -1)."""
    m = lam.size
    C = 2 * width
    last = int(round(span / step))
    K = R.shape[0]
    e = np.empty(m, dtype=np.complex128)
    marched = np.exp(lam * run_h)
    no_mus = np.zeros(m, dtype=np.complex128)
    no_secular = np.zeros(m, dtype=np.bool_)
    lo, stretch = 0, RECORD_STRETCH
    while lo < last:
        top = min(lo + stretch, last)
        tau_lo = span if lo == last else lo * step
        tau_hi = span if top == last else top * step
        k_first = run_sample(t0 + tau_lo, run_t0, run_h, K)
        k_last = run_sample(t0 + tau_hi, run_t0, run_h, K)
        P = k_last - k_first + 1
        start = np.empty(P + 1)
        coef = np.empty((P, m, C), dtype=np.complex128)
        const_p = np.empty((P, C))
        slope = np.empty((P, C))
        for p in range(P):
            k = k_first + p
            t_k = run_t0 + k * run_h
            start[p] = t_k - t0
            # e^(lam (t_k - t0)) from sample to sample, re-anchored as the scan's are
            for i in range(m):
                if p % kernel.REANCHOR == 0:
                    e[i] = np.exp(lam[i] * (t_k - t0))
                else:
                    e[i] *= marched[i]
            for c in range(C):
                const_p[p, c] = 0.0
                slope[p, c] = 0.0
            for i in range(m):
                a, st, rp = run_parts(R, GI, AB, k, i)
                for c in range(C):
                    sign = signs[c % width]
                    coef[p, i, c] = sign * (e[i] * free[i] + a) * W[i, c]
                    const_p[p, c] += ((st + const[i]) * W[i, c]).real
                    slope[p, c] += (rp * W[i, c]).real
            for c in range(C):
                sign, shift = _watched_terms(c, width, signs, levels)
                const_p[p, c] = sign * const_p[p, c] - shift
                slope[p, c] *= sign
        start[P] = run_t0 + k_last * run_h + run_h - t0
        form = kernel.Terms(lam, no_mus, no_secular, start, coef, const_p, slope)
        tau, j = kernel._KERNEL(form, levels[:width], width, step, span, lo, top,
                                first and lo == 0)
        if j >= 0:
            return tau, j
        lo, stretch = top, 2 * stretch
    return -1.0, -1


def first_switch(lam, breaks, seg_t0, steady, ramp, d, mu, nterms, res, is_run, run_t0, run_h,
                 R, GI, AB, const, extra, W, signs, levels, width, h_scan, z, t, t_end):
    """`analytic.events.find_crossing` of one state from its modal state z (first of each
    pair) at t [s]: the first switch before t_end [s] of its `width` watched functions
    (`segment_scan`), piece by piece of the motion (arrays as `coefficients`' for one
    system; `const` the record's constant-load steady state, `extra` one the closed-form
    pieces' steady parts were formed without), on a grid of spacing at most h_scan [s]:
    (time [s], j), or (-1, -1)."""
    m = lam.size
    zp = z.copy()
    free = np.empty(m, dtype=np.complex128)
    loaded = np.empty(m, dtype=np.complex128)
    steady_s = np.empty(m, dtype=np.complex128)
    d_s = np.empty((mu.shape[1], m), dtype=np.complex128)
    k0 = piece_of(breaks, t)
    k = k0
    while True:
        t0 = t if k == k0 else breaks[k]
        t1 = min(breaks[k + 1], t_end)
        span = t1 - t0
        step = span / (max(2, int(math.ceil(span / h_scan)) + 1) - 1)
        if is_run[k]:
            run_free(lam, R, GI, AB, run_t0, run_h, t0, zp, const, free)
            tau, j = run_scan(lam, R, GI, AB, run_t0, run_h, t0, free, const, W, signs,
                              levels, width, step, span, k == k0)
        else:
            for c in range(m):
                loaded[c] = steady[k, c] + extra[c]
            start(lam, zp, loaded, ramp[k], d[k], mu[k], nterms[k], res[k], t0 - seg_t0[k],
                  free, steady_s, d_s)
            tau, j = segment_scan(lam, free, steady_s, ramp[k], d_s, mu[k], nterms[k], res[k],
                                  W, signs, levels, width, step, span, k == k0)
        if j >= 0:
            return t0 + tau, j
        if t1 >= t_end or k + 2 >= breaks.size:
            return -1.0, -1
        if is_run[k]:
            run_state(lam, R, GI, AB, run_t0, run_h, t0, free, const, t1, zp)
        else:
            evaluate(lam, free, steady_s, ramp[k], d_s, mu[k], nterms[k], res[k], span, zp)
        k += 1


def watched_arrays(system, watches, size: int):
    """`first_switch`'s watched functions of a state, `analytic.events.Watched`'s for the
    compiled loops: W (m, 2 size) their and their rates' half observers, signs and levels
    (size,), padded past their number, which is returned with them (the width)."""
    W = np.zeros((system.lam[0::2].size, 2 * size), dtype=complex)
    signs, levels = np.ones(size), np.zeros(size)
    w = len(watches)
    if w:
        W[:, :2 * w] = system.half_observer(
            system.observer(np.stack([x.vector for x in watches], axis=1)))
        signs[:w] = [x.sign for x in watches]
        levels[:w] = [x.level for x in watches]
    return W, signs, levels, w


def coefficients(systems, segments, t_end: float):
    """The pieces of the motion over [0, t_end] [s] and, per system and piece, the
    particular solution's parts (first of each pair), as arrays: breaks (P + 1,), seg_t0
    (P,) the start of each piece's segment [s], steady and ramp (S, P, m), d (S, P, J, m),
    mu (P, J), nterms (P,), res (S, P, J, m) the resonant pairs whose d is a secular term's
    (`ModalSystem.split_coefficients`); is_run (P,) marks the piece of a record
    (`LinearRun`), whose samples start at run_t0 [s] every run_h [s]: per system its ground
    states from rest R (S, K, m) and factors GI (S, 2, m), and the samples' acceleration
    and slope AB (2, K), from which `run_parts` forms the particular parts.
    A `Fallback` with more than one record run, or if a system is not paired."""
    runs = [seg for seg in segments if isinstance(seg, LinearRun)]
    if len(runs) > 1:
        return Fallback("a motion of more than one record run")
    if not all(system.paired for system in systems):
        return Fallback("a modal system without conjugate pairs")
    cuts = pieces(segments, 0.0, t_end)
    breaks = np.array([c[0] for c in cuts] + [cuts[-1][1]])
    segs = [c[2] for c in cuts]
    J = max([len(seg.terms) if seg is not None else 0 for seg in segs] + [1])
    S, m, P = len(systems), systems[0].size, len(segs)
    steady = np.zeros((S, P, m), dtype=complex)
    ramp = np.zeros((S, P, m), dtype=complex)
    d = np.zeros((S, P, J, m), dtype=complex)
    res = np.zeros((S, P, J, m), dtype=np.bool_)
    mu = np.zeros((P, J), dtype=complex)
    nterms = np.zeros(P, dtype=np.int64)
    is_run = np.array([isinstance(seg, LinearRun) for seg in segs])
    for s, system in enumerate(systems):
        for p, seg in enumerate(segs):
            if is_run[p]:
                continue
            st, rp, terms = system.split_coefficients(seg)
            steady[s, p], ramp[s, p] = st[0::2], rp[0::2]
            for j, (dj, rate, resonant) in enumerate(terms):
                d[s, p, j] = dj[0::2]
                res[s, p, j] = resonant[0::2]
                mu[p, j] = rate
            nterms[p] = len(terms)
    seg_t0 = np.array([seg.t0 if seg is not None else 0.0 for seg in segs])
    if runs:
        run = runs[0]
        AB = np.stack([run.const, run.slope])
        R = np.empty((S, AB.shape[1], m), dtype=complex)
        GI = np.empty((S, 2, m), dtype=complex)
        for s, system in enumerate(systems):
            E, c1g, c2g, GI[s, 0], GI[s, 1] = system._record_factors(run, slice(0, None, 2))
            filters.ground_states(E, c1g, c2g, AB[0], AB[1], R[s])
        run_t0, run_h = run.t0, run.h
    else:                                           # placeholders of the same types
        R, GI, AB = np.zeros((S, 1, m), dtype=complex), np.ones((S, 2, m), dtype=complex), \
            np.zeros((2, 1))
        run_t0, run_h = 0.0, 1.0
    return dict(breaks=breaks, seg_t0=seg_t0, steady=steady, ramp=ramp, d=d, mu=mu,
                nterms=nterms, res=res, is_run=is_run, run_t0=float(run_t0), run_h=float(run_h),
                R=R, GI=GI, AB=AB)


def observe(Q, QD, index, Oq, Oqd, Wq, Cq, Wqd, lin, quad):
    """The outputs of the fields q, q' (rows of Q, QD) at each output time t in its
    state s = index[t], in one pass: lin[c, t] = Oq[s, c] . q + Oqd[s, c] . q' (the
    displacements, forces and rates) and quad[c, t] = sum_k Wq[s, c, k] (q_k - Cq[s, c,
    k])^2 + Wqd[s, c, k] q'_k^2 (the energies, diagonal in a state's modes; Cq the
    modal coordinates they are counted from). What the numpy driver's `record` callbacks
    form per state with masks (`VerticalSystem.record_all`, `HorizontalSystem.record_all`)."""
    r = Q.shape[1]
    for t in range(Q.shape[0]):
        s = index[t]
        for c in range(Oq.shape[1]):
            acc = 0.0
            for k in range(r):
                acc += Oq[s, c, k] * Q[t, k] + Oqd[s, c, k] * QD[t, k]
            lin[c, t] = acc
        for c in range(Wq.shape[1]):
            acc = 0.0
            for k in range(r):
                dq = Q[t, k] - Cq[s, c, k]
                acc += Wq[s, c, k] * dq * dq + Wqd[s, c, k] * QD[t, k] * QD[t, k]
            quad[c, t] = acc


def jit(function):
    """numba's compilation of `function` as the drivers use it (cached on disk; only once
    `analytic.kernel.prepare` has set the cache directory)."""
    import numba
    return numba.njit(cache=True, nogil=True)(function)
