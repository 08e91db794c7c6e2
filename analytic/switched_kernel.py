"""One compiled loop for a switched linear system with any number of watched contacts
(paper §2.4-2.5), for both directions.

`analytic.driver.drive` is the reference: per state interval it scans the watched
functions (`analytic.events.find_crossing`), propagates the modal state to the output times
(`analytic.pieces.advance`) and carries it into the next state at the switch
(`basis.project`, paper Eq 28). Each of those steps is a handful of small numpy calls whose
overhead, not their arithmetic, was the solve's cost. Here the same steps, in the same
order and on the same grids, run as one numba loop over arrays prepared once per solve from
the system's `analytic.driver.Description`: per kind of state its eigenvalues and
eigenvectors (the first of each conjugate pair), the particular solutions of every piece of
the motion (`modal_kernel.coefficients`), its watched functions, which kind each watch and
each scheduled change leads to, the projections between kinds, and the springs whose
offset enters the constant load (a horizontal bearing re-engages unstrained at its landing
deformation, `HorizontalSystem.system`).

A kind is one state up to those offsets: the vertical system's two contact states (no
schedule, no springs), the horizontal one's six (bearing engaged or not, no key, the + or
the - key). Several contacts are several watched functions of one kind, each switch
changing the kind by the table `after_watch`; with k bearings that is 2^k kinds.

A forcing term at (or within `analytic.propagate.RESONANCE` of) a mode's eigenvalue has no
particular solution; the loop carries that mode's response to it as the convolution G(t)
(`kernel.secular`), a secular term of the scan's sums, and the other modes as before.
Where the loop does not apply (`Fallback`: numba absent or switched off, a motion of two
record runs, a system without conjugate pairs), it more switches
than its arrays hold or a kind's scan over budget, `analytic.switched.run` runs the numpy
driver instead, which refuses the last two with their reason. tests/test_expsum.py holds
the two paths to 1e-9 of the peaks and 1e-11 s on whole solves.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from . import kernel, modal_kernel
from .driver import MAX_EVENTS_PER_SECOND, MAX_SCAN_POINTS

#: status codes of `switched_loop`
DONE, TOO_MANY_EVENTS, OVER_BUDGET = 0, 1, 2

#: per kind s: lam[s] (m,) the eigenvalues, the eigenvectors' non-zero entries (cols, vals,
#: counts: `modal_kernel.sparse_columns`), Vinv[s] (2r, 2r), const[s] (m,) the constant
#: load's steady state -g0 / lam (on a record), unit[s, c] (m,) spring c's constant load per
#: metre of offset (zero where it is not engaged)
Modal = namedtuple("Modal", "lam cols vals counts Vinv const unit")
#: the pieces of the motion and their particular parts (`modal_kernel.coefficients`)
Forcing = namedtuple("Forcing", "breaks seg_t0 steady ramp d mu nterms res is_run run_t0 "
                                "run_h R GI AB")
#: per kind s: W[s] (m, 2w) the watched functions' and their rates' half observers,
#: signs[s], levels[s] (w,), width[s] how many it watches, h_scan[s] its scan step [s],
#: over_budget[s] that scan too fine to run (`analytic.driver.check_budget`), vectors[s, j]
#: (r,) watch j's quantity, whose value and rate an event records
Watching = namedtuple("Watching", "W signs levels width h_scan over_budget vectors")
#: proj[s, s'] (r, r) the projection from kind s into s'; after_watch[s, j] the kind after
#: watch j, after_schedule[s, c] the kind after scheduled change c; per kind the springs'
#: deformation vectors springs[s, c] (r,) and whether they are engaged[s, c]; resets[c]
#: the spring whose offset change c sets (-1 none): to its deformation if engaged, else 0
Moves = namedtuple("Moves", "proj after_watch after_schedule springs engaged resets")
#: the scheduled changes: their times [s] and codes (columns of `after_schedule`)
Schedule = namedtuple("Schedule", "times changes")
#: what the loop fills: Q, QD (nt, r) the fields at the output times, kind (nt,) and offset
#: (nt, nc) [m] there; per state interval i iv_t0, iv_t1 [s] and iv_kind; per watched switch
#: ev_t [s], ev_kind (before), ev_which, ev_value and ev_rate of its watch's quantity before
#: it; per scheduled switch snap (4, r) q, q' before and after, snap_offset (nc,) after and
#: snap_kind (2,) before and after
Filled = namedtuple("Filled", "Q QD kind offset iv_t0 iv_t1 iv_kind ev_t ev_kind ev_which "
                              "ev_value ev_rate snap snap_offset snap_kind")


def switched_loop(modal, forcing, watching, moves, schedule, kind0, x0, t_end, t_out, out):
    """`analytic.driver.drive` from kind0 with fields x0 = [q, q'] at t = 0 to t_end [s],
    over the scheduled and the watched switches (the records' fields above). Returns
    (watched switches, state intervals, status)."""
    f = forcing
    x = x0.copy()
    m = modal.lam.shape[1]
    z = np.empty(m, dtype=np.complex128)
    offset = np.zeros(moves.engaged.shape[1])
    extra = np.empty(m, dtype=np.complex128)
    run_loads = np.empty(m, dtype=np.complex128)
    s, t, oi, i, ne, ni = kind0, 0.0, 0, 0, 0, 0
    ns = schedule.times.size
    while t < t_end - 1e-12:
        if watching.over_budget[s]:
            return ne, ni, OVER_BUDGET
        # a change scheduled at or before t (a watched switch landed on it) applies at once
        t_stop = schedule.times[i] if i < ns else t_end
        modal_kernel.from_fields(modal.Vinv[s], x, z)
        _constant_loads(modal.lam[s], modal.unit[s], modal.const[s], offset, extra, run_loads)
        hit, j = -1.0, -1
        if watching.width[s] > 0 and t_stop > t:
            hit, j = modal_kernel.first_switch(
                modal.lam[s], f.breaks, f.seg_t0, f.steady[s], f.ramp[s], f.d[s], f.mu,
                f.nterms, f.res[s], f.is_run, f.run_t0, f.run_h, f.R[s], f.GI[s], f.AB, run_loads, extra,
                watching.W[s], watching.signs[s], watching.levels[s], watching.width[s],
                watching.h_scan[s], z, t, t_stop)
        tb = hit if j >= 0 else t_stop
        final = j < 0 and i >= ns
        lo, oi = modal_kernel.advance_interval(
            modal.lam[s], f.is_run, f.R[s], f.GI[s], f.AB, f.run_t0, f.run_h, run_loads, extra,
            f.breaks, f.seg_t0, f.steady[s], f.ramp[s], f.d[s], f.mu, f.nterms, f.res[s], t,
            tb, final, z, t_out, oi, modal.cols[s], modal.vals[s], modal.counts[s], out.Q,
            out.QD)
        out.kind[lo:oi] = s
        for c in range(offset.size):
            out.offset[lo:oi, c] = offset[c]
        modal_kernel.fields(modal.cols[s], modal.vals[s], modal.counts[s], z, x)
        out.iv_t0[ni], out.iv_t1[ni], out.iv_kind[ni] = t, tb, s
        ni += 1
        if final:
            return ne, ni, DONE
        if j >= 0:
            if ne >= out.ev_t.size:
                return ne, ni, TOO_MANY_EVENTS
            _record_event(out, ne, tb, s, j, watching.vectors[s, j], x)
            ne += 1
            new = moves.after_watch[s, j]
            x = modal_kernel.project(moves.proj[s, new], x)
        else:
            change = schedule.changes[i]
            new = moves.after_schedule[s, change]
            x = _scheduled_switch(moves.proj[s, new], moves.springs[new], moves.engaged[new],
                                  moves.resets[change], x, offset, out.snap[i])
            out.snap_offset[i, :] = offset
            out.snap_kind[i, 0], out.snap_kind[i, 1] = s, new
            i += 1
        s = new
        t = tb
    return ne, ni, DONE


def _record_event(out, n, t, s, j, vector, x):
    """Event n: watch j of kind s crossed at t [s], its quantity `vector` . q and its rate
    from the fields x before the switch."""
    value, rate = modal_kernel.pair(vector, x)
    out.ev_t[n], out.ev_kind[n], out.ev_which[n] = t, s, j
    out.ev_value[n], out.ev_rate[n] = value, rate


def _constant_loads(lam, unit, const, offset, extra, run_loads):
    """The springs' constant load K offset_c b_c as its steady state -offset_c unit_c / lam
    (`extra`, which the closed-form pieces' steady parts were formed without) and, with the
    kind's own constant load's, the record pieces' (`run_loads`)."""
    for i in range(lam.size):
        acc = 0.0j
        for c in range(offset.size):
            acc += -offset[c] * unit[c, i] / lam[i]
        extra[i] = acc
        run_loads[i] = const[i] + acc


def _scheduled_switch(P, springs, engaged, reset, x, offset, snap):
    """A scheduled change (`HorizontalSystem.on_schedule`): the fields x projected by P
    into the new kind, where the spring `reset` (if any), if `engaged` there, is unstrained
    at its deformation (its offset [m], else 0); snap (4, r) gets q, q' before and after.
    Returns the fields after."""
    r = P.shape[0]
    y = modal_kernel.project(P, x)
    if reset >= 0:
        offset[reset] = modal_kernel.pair(springs[reset], y)[0] if engaged[reset] else 0.0
    for c in range(r):
        snap[0, c], snap[1, c] = x[c], x[r + c]
        snap[2, c], snap[3, c] = y[c], y[r + c]
    return y


if kernel.USE_COMPILED:
    _record_event = modal_kernel.jit(_record_event)
    _constant_loads = modal_kernel.jit(_constant_loads)
    _scheduled_switch = modal_kernel.jit(_scheduled_switch)
_LOOP = modal_kernel.jit(switched_loop) if kernel.USE_COMPILED else None


def prepare(description, segments, t_end: float):
    """The loop's records (Modal, Forcing, Watching, Moves) of a system's
    `analytic.driver.Description` on `segments`, or a `Fallback` where the loop does not
    apply."""
    d = description
    parts = modal_kernel.coefficients(d.systems, segments, t_end)
    if isinstance(parts, modal_kernel.Fallback):
        return parts
    r = d.rotations[0].shape[1]
    half = [system.lam[0::2] for system in d.systems]
    unit = np.zeros((len(d.kinds), d.stiffness.size, half[0].size), dtype=complex)
    for s, system in enumerate(d.systems):
        for c, k in enumerate(d.stiffness):
            unit[s, c] = (system.Vinv @ np.concatenate([np.zeros(r), k * d.springs[s, c]])
                          )[0::2] * d.engaged[s, c]
    cols, vals, counts = modal_kernel.sparse_columns(
        np.stack([system.V[:, 0::2] for system in d.systems]))
    modal = Modal(np.stack(half), cols, vals, counts,
                  np.stack([system.Vinv for system in d.systems]),
                  np.stack([-system.g0[0::2] / lam for system, lam in zip(d.systems, half)]),
                  unit)
    size = max([len(w) for w in d.watches] + [1])
    watched = [modal_kernel.watched_arrays(system, w, size)
               for system, w in zip(d.systems, d.watches)]
    h_scan = np.array([h if w[3] else np.inf for h, w in zip(d.scan_steps, watched)])
    vectors = np.zeros((len(d.kinds), size, r))
    for s, watches in enumerate(d.watches):
        for j, watch in enumerate(watches):
            vectors[s, j] = watch.vector
    watching = Watching(np.stack([w[0] for w in watched]), np.stack([w[1] for w in watched]),
                        np.stack([w[2] for w in watched]),
                        np.array([w[3] for w in watched], dtype=np.int64), h_scan,
                        t_end / h_scan > MAX_SCAN_POINTS, vectors)
    moves = Moves(np.array([[target.T @ source for target in d.rotations]
                            for source in d.rotations]),
                  np.array([list(row) + [s] * (size - len(row))
                            for s, row in enumerate(d.after_watch)], dtype=np.int64),
                  np.asarray(d.after_schedule, dtype=np.int64).reshape(len(d.kinds), -1),
                  np.asarray(d.springs, dtype=float), np.asarray(d.engaged, dtype=np.bool_),
                  np.asarray(d.resets, dtype=np.int64))
    return modal, Forcing(**parts), watching, moves


#: what `drive` returns: the kinds of state, Q, QD (nt, r), the kind index and spring
#: offsets (nt, nc) [m] at each output time, the state intervals (t0, t1, kind index), the watched switches (time,
#: kind index before, which watch, its quantity's value and rate before) and the scheduled
#: ones (time, q, q', q_new, q'_new, offsets after, kind index before, after)
Raw = namedtuple("Raw", "kinds Q QD kind offset intervals watched scheduled")


def drive(model, segments, start, x0: np.ndarray, schedule, t_out: np.ndarray):
    """Run the loop for `model` (a system with `describe()`) from the kind `start` with
    fields x0 = [q, q'], over `schedule` ((time [s], change code) pairs): a `Raw`, or a
    `Fallback` where the loop does not apply (the module docstring)."""
    if _LOOP is None or not kernel.USE_COMPILED:
        return modal_kernel.NOT_COMPILED
    t_end = float(t_out[-1])
    description = model.describe()
    prepared = prepare(description, segments, t_end)
    if isinstance(prepared, modal_kernel.Fallback):
        return prepared
    modal, forcing, watching, moves = prepared
    nt, ns, r = t_out.size, len(schedule), x0.size // 2
    nc = moves.engaged.shape[1]
    events = int(MAX_EVENTS_PER_SECOND * max(t_end, 1.0))
    out = Filled(np.full((nt, r), np.nan), np.full((nt, r), np.nan),
                 np.full(nt, -1, dtype=np.int64), np.zeros((nt, nc)),
                 np.empty(events + ns + 1), np.empty(events + ns + 1),
                 np.empty(events + ns + 1, dtype=np.int64),
                 np.empty(events), np.empty(events, dtype=np.int64),
                 np.empty(events, dtype=np.int64), np.empty(events), np.empty(events),
                 np.empty((ns, 4, r)), np.empty((ns, nc)), np.empty((ns, 2), dtype=np.int64))
    plan = Schedule(np.array([t for t, _ in schedule], dtype=float),
                    np.array([c for _, c in schedule], dtype=np.int64))
    ne, ni, status = _LOOP(modal, forcing, watching, moves, plan,
                           description.kinds.index(start), np.asarray(x0, dtype=float), t_end,
                           t_out, out)
    if status != DONE:
        return modal_kernel.Fallback(modal_kernel.STOPPED[status])
    intervals = [(float(out.iv_t0[n]), float(out.iv_t1[n]), int(out.iv_kind[n]))
                 for n in range(ni)]
    watched = [(float(out.ev_t[n]), int(out.ev_kind[n]), int(out.ev_which[n]),
                float(out.ev_value[n]), float(out.ev_rate[n])) for n in range(ne)]
    scheduled = [(float(t), *out.snap[n], out.snap_offset[n].copy(), int(out.snap_kind[n, 0]),
                  int(out.snap_kind[n, 1])) for n, (t, _) in enumerate(schedule)]
    return Raw(description.kinds, out.Q, out.QD, out.kind, out.offset, intervals, watched,
               scheduled)
