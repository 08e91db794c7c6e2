"""Compiled pieces of the exact modal propagation shared by the compiled drivers
(`analytic.vertical_kernel`, `analytic.horizontal_kernel`).

Each is the loop form of a numpy step of `analytic.propagate.ModalSystem`, on the first of
each conjugate eigenpair (every system here is paired, `ModalSystem.paired`): the
particular solution's parts shifted to a start (`_particular_from`), the state from them
(`_propagate_particular`), and the fields [q, q'] of a modal state and back
(`displacement_velocity`, `to_modal`). `coefficients` lays out, once per solve, the
particular solutions of every piece of the motion for the drivers' arrays.
"""
from __future__ import annotations

import numpy as np

from . import kernel
from .pieces import pieces
from .propagate import LinearRun


def evaluate(lam, free, steady, ramp, d, mu, nterms, tau, z):
    """z(tau), first of each pair: e^(lam tau) free + steady + ramp tau + sum_j d_j e^(mu_j tau)
    (`ModalSystem._propagate_particular`)."""
    for i in range(lam.size):
        z[i] = np.exp(lam[i] * tau) * free[i] + steady[i] + ramp[i] * tau
    for j in range(nterms):
        e = np.exp(mu[j] * tau)
        for i in range(lam.size):
            z[i] += d[j, i] * e


def fields(Vh, z, x):
    """x = [q, q'] = Re(V z) of the full state, from the first of each pair: 2 Re(V_half z)."""
    for row in range(Vh.shape[0]):
        acc = 0.0
        for i in range(z.size):
            acc += Vh[row, i].real * z[i].real - Vh[row, i].imag * z[i].imag
        x[row] = 2.0 * acc


def outputs(lam, free, steady, ramp, d, mu, nterms, t0, t_out, lo, hi, Vh, Q, QD):
    """The fields q, q' (rows of Q, QD) at the output times t_out[lo:hi] [s] of a state
    whose particular parts (`start`) hold from t0 [s]: `evaluate` then `fields`, with the
    exponentials marched from one output to the next by one complex multiplication where
    the outputs are evenly spaced, re-anchored directly every `kernel.REANCHOR` outputs
    (as the switching scan does), which keeps their round-off near 1e-15."""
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
                z[i] += d[j, i] * e_mu[j]
        fields(Vh, z, x)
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


def start(lam, z0, steady, ramp, d, mu, nterms, shift, free, steady_s, d_s):
    """`ModalSystem._particular_from`: the parts shifted from the segment's start to t0."""
    for i in range(lam.size):
        steady_s[i] = steady[i] + ramp[i] * shift
        free[i] = z0[i] - steady_s[i]
    for j in range(nterms):
        e = np.exp(mu[j] * shift)
        for i in range(lam.size):
            d_s[j, i] = d[j, i] * e
            free[i] -= d_s[j, i]


def piece_of(breaks, t):
    """The piece [breaks[k], breaks[k + 1]) holding t (the last one at its end)."""
    k = 0
    while k + 2 < breaks.size and breaks[k + 1] <= t:
        k += 1
    return k


def coefficients(systems, segments, t_end: float):
    """The pieces of the motion over [0, t_end] [s] and, per system and piece, the
    particular solution's parts (first of each pair), as arrays: breaks (P + 1,), seg_t0
    (P,) the start of each piece's segment [s], steady and ramp (S, P, m), d (S, P, J, m),
    mu (P, J), nterms (P,); None if a piece is a record run or near a resonance (no
    particular solution), or a system is not paired."""
    if any(isinstance(seg, LinearRun) for seg in segments) \
            or not all(system.paired for system in systems):
        return None
    cuts = pieces(segments, 0.0, t_end)
    breaks = np.array([c[0] for c in cuts] + [cuts[-1][1]])
    segs = [c[2] for c in cuts]
    J = max([len(seg.terms) if seg is not None else 0 for seg in segs] + [1])
    S, m, P = len(systems), systems[0].size, len(segs)
    steady = np.zeros((S, P, m), dtype=complex)
    ramp = np.zeros((S, P, m), dtype=complex)
    d = np.zeros((S, P, J, m), dtype=complex)
    mu = np.zeros((P, J), dtype=complex)
    nterms = np.zeros(P, dtype=np.int64)
    for s, system in enumerate(systems):
        for p, seg in enumerate(segs):
            found = system._coefficients(seg)
            if found is None:
                return None
            st, rp, terms = found
            steady[s, p], ramp[s, p] = st[0::2], rp[0::2]
            for j, (dj, rate) in enumerate(terms):
                d[s, p, j] = dj[0::2]
                mu[p, j] = rate
            nterms[p] = len(terms)
    seg_t0 = np.array([seg.t0 if seg is not None else 0.0 for seg in segs])
    return dict(breaks=breaks, seg_t0=seg_t0, steady=steady, ramp=ramp, d=d, mu=mu,
                nterms=nterms)


def jit(function):
    """numba's compilation of `function` as the drivers use it (cached on disk)."""
    import numba
    return numba.njit(cache=True, nogil=True)(function)


def _compile() -> None:
    global evaluate, fields, from_fields, start, piece_of, outputs, output_range
    if kernel.USE_COMPILED:
        evaluate, fields, from_fields = jit(evaluate), jit(fields), jit(from_fields)
        start, piece_of = jit(start), jit(piece_of)
        outputs, output_range = jit(outputs), jit(output_range)


_compile()
