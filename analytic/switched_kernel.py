"""One compiled loop for a switched linear system with any number of watched contacts
(paper §2.4-2.5), for both directions.

`analytic.driver.drive` is the reference: per state interval it scans the watched
functions (`analytic.events.find_crossing`), propagates the modal state to the output times
(`analytic.pieces.advance`) and carries it into the next state at the switch
(`trial.project`, paper Eq 28). Each of those steps is a handful of small numpy calls whose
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
changing the kind by the table `after_watch`; with k bearings that is 2^k kinds. A system
need not build them all up front (a multi-span bridge's): it describes those it has, a
switch into another is -1 in the tables, and there the loop stops (`NEW_KIND`, its
`Position` saved at the start of that interval), `drive` has the system build the kind
(`extend`) and calls the loop again on the grown arrays, which runs that interval from its
switch found, so the run is the one it would be with every kind described up front.

A forcing term at (or within `analytic.propagate.RESONANCE` of) a mode's eigenvalue has no
particular solution; the loop carries that mode's response to it as the convolution G(t)
(`kernel.secular`), a secular term of the scan's sums, and the other modes as before.
Where the loop does not apply (`Fallback`: numba absent or switched off, a motion of two
record runs, a system without conjugate pairs; or it stops at more switches than its
arrays hold or a kind's scan over budget), `analytic.switched.run` runs the numpy
driver instead, which refuses the last two with their reason. tests/test_expsum.py holds
the two paths to 1e-9 of the peaks and 1e-11 s on whole solves.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from . import kernel, modal_kernel
from .driver import MAX_EVENTS_PER_SECOND, MAX_SCAN_POINTS

#: status codes of `switched_loop`: NEW_KIND asks for a kind not built yet
DONE, TOO_MANY_EVENTS, OVER_BUDGET, NEW_KIND = 0, 1, 2, 3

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
#: proj[s, s'] (r, r) the projection from kind s into s' (zero where no switch leads from s
#: to s'); after_watch[s, j] the kind after
#: watch j, after_schedule[s, c] the kind after scheduled change c (-1 either where that kind
#: is not built yet: the loop stops with NEW_KIND and is called again); per kind the springs'
#: deformation vectors springs[s, c] (r,) and whether they are engaged[s, c]; resets[c]
#: the spring whose offset change c sets (-1 none): to its deformation if engaged, else 0
Moves = namedtuple("Moves", "proj after_watch after_schedule springs engaged resets")
#: the scheduled changes: their times [s] and codes (columns of `after_schedule`)
Schedule = namedtuple("Schedule", "times changes")
#: a run's state intervals as the loop made them: per interval i its start and end t0[i],
#: t1[i] [s], its kind[i], the fields x[i] = [q, q'] at its start and the springs' offsets
#: offset[i] [m] during it; n of them. The solution between switches depends on nothing
#: else, so `observe_loop` evaluates it from these on any output times
Starts = namedtuple("Starts", "t0 t1 kind x offset n")
#: what a run leaves for observing the same solution on other output times (`drive`): the
#: grid-independent part of its `Raw` (kinds, intervals, watched and scheduled switches),
#: its kinds' arrays (`Modal`, `Forcing`) and its `Starts`
Replay = namedtuple("Replay", "kinds intervals watched scheduled modal forcing starts")
#: what the loop fills: Q, QD (nt, r) the fields at the output times, kind (nt,) and offset
#: (nt, nc) [m] there; per state interval i iv_t0, iv_t1 [s], iv_kind, iv_which (the
#: watch that ends it, -1 none), iv_x (2r,) the fields at its start and iv_offset (nc,)
#: the springs' offsets [m] during it; per watched switch
#: ev_t [s], ev_kind (before), ev_which, ev_value and ev_rate of its watch's quantity before
#: it; per scheduled switch snap (4, r) q, q' before and after, snap_offset (nc,) after and
#: snap_kind (2,) before and after
Filled = namedtuple("Filled", "Q QD kind offset iv_t0 iv_t1 iv_kind iv_which iv_x iv_offset "
                              "ev_t ev_kind ev_which ev_value ev_rate snap snap_offset "
                              "snap_kind")
#: where the loop stands, read at its start and written where it stops: counters (kind,
#: next output index, next scheduled change, watched switches, intervals, and 1 where the
#: interval's first switch is found already: watch counters[6] at t[1]), t [s] and the
#: fields x = [q, q'] and the springs' offsets [m] there; on NEW_KIND `wanted` holds the
#: kind and the switch that leads to the unbuilt one (a watch j >= 0, scheduled change c as
#: -1 - c), the position the start of that interval, which the next call runs on from its
#: switch found
Position = namedtuple("Position", "counters t x offset wanted")


def switched_loop(modal, forcing, watching, moves, schedule, t_end, t_out, out, at):
    """`analytic.driver.drive` from the `Position` at to t_end [s], over the scheduled and
    the watched switches (the records' fields above), each interval's watched one scanned
    for. Returns (watched switches, state intervals, status)."""
    f = forcing
    x = at.x.copy()
    m = modal.lam.shape[1]
    z = np.empty(m, dtype=np.complex128)
    offset = at.offset.copy()
    extra = np.empty(m, dtype=np.complex128)
    run_loads = np.empty(m, dtype=np.complex128)
    s, oi, i, ne, ni = at.counters[0], at.counters[1], at.counters[2], at.counters[3], \
        at.counters[4]
    found = at.counters[5] == 1
    t = at.t[0]
    ns = schedule.times.size
    while t < t_end - 1e-12:
        if watching.over_budget[s]:
            return ne, ni, OVER_BUDGET
        # a change scheduled at or before t (a watched switch landed on it) applies at once
        t_stop = schedule.times[i] if i < ns else t_end
        modal_kernel.from_fields(modal.Vinv[s], x, z)
        _constant_loads(modal.lam[s], modal.unit[s], modal.const[s], offset, extra, run_loads)
        hit, j = -1.0, -1
        if found:                       # where the last call stopped: its scan's result
            hit, j, found = at.t[1], at.counters[6], False
        elif watching.width[s] > 0 and t_stop > t:
            hit, j = _first_watched(modal, f, watching, s, run_loads, extra, z, t, t_stop)
        tb = hit if j >= 0 else t_stop
        final = j < 0 and i >= ns
        new, switch = _next_kind(moves, schedule, s, j, i, final)
        if new < 0:
            _stop(at, s, oi, i, ne, ni, t, hit, j, x, offset, switch)
            return ne, ni, NEW_KIND
        lo, oi = modal_kernel.advance_interval(
            modal.lam[s], f.is_run, f.R[s], f.GI[s], f.AB, f.run_t0, f.run_h, run_loads, extra,
            f.breaks, f.seg_t0, f.steady[s], f.ramp[s], f.d[s], f.mu, f.nterms, f.res[s], t,
            tb, final, z, t_out, oi, modal.cols[s], modal.vals[s], modal.counts[s], out.Q,
            out.QD)
        _record_interval(out, lo, oi, ni, s, j, x, offset, t, tb)
        modal_kernel.fields(modal.cols[s], modal.vals[s], modal.counts[s], z, x)
        ni += 1
        if final:
            return ne, ni, DONE
        if j >= 0:
            if ne >= out.ev_t.size:
                return ne, ni, TOO_MANY_EVENTS
            _record_event(out, ne, tb, s, j, watching.vectors[s, j], x)
            ne += 1
            x = modal_kernel.project(moves.proj[s, new], x)
        else:
            change = schedule.changes[i]
            x = _scheduled_switch(moves.proj[s, new], moves.springs[new], moves.engaged[new],
                                  moves.resets[change], x, offset, out.snap[i])
            out.snap_offset[i, :] = offset
            out.snap_kind[i, 0], out.snap_kind[i, 1] = s, new
            i += 1
        s = new
        t = tb
    return ne, ni, DONE


def _first_watched(modal, f, watching, s, run_loads, extra, z, t, t_stop):
    """The first watched switch of kind s from modal state z at t [s] before t_stop [s]
    (`modal_kernel.first_switch` on that kind's arrays): (time [s], watch), or (-1, -1)."""
    return modal_kernel.first_switch(
        modal.lam[s], f.breaks, f.seg_t0, f.steady[s], f.ramp[s], f.d[s], f.mu, f.nterms,
        f.res[s], f.is_run, f.run_t0, f.run_h, f.R[s], f.GI[s], f.AB, run_loads, extra,
        watching.W[s], watching.signs[s], watching.levels[s], watching.width[s],
        watching.h_scan[s], z, t, t_stop)


def _record_interval(out, lo, oi, n, s, j, x, offset, t0, t1):
    """Interval n, [t0, t1] [s] in kind s from the fields x, ended by watch j (-1 none):
    its output rows lo..oi get the kind and the springs' offsets [m]."""
    out.kind[lo:oi] = s
    for c in range(offset.size):
        out.offset[lo:oi, c] = offset[c]
        out.iv_offset[n, c] = offset[c]
    out.iv_x[n, :] = x
    out.iv_t0[n], out.iv_t1[n], out.iv_kind[n], out.iv_which[n] = t0, t1, s, j


def observe_loop(modal, forcing, starts, t_out, Q, QD, kind, offset):
    """The run whose intervals are `starts` (`Starts`) observed on t_out: each interval's
    fields from its start by the same steps as `switched_loop`'s (`advance_interval` from
    the same modal state, so on the run's own output times the same values to the last
    bit), an interval without output times skipped; Q, QD (nt, r), kind (nt,) and offset
    (nt, nc) [m] filled."""
    f = forcing
    m = modal.lam.shape[1]
    z = np.empty(m, dtype=np.complex128)
    extra = np.empty(m, dtype=np.complex128)
    run_loads = np.empty(m, dtype=np.complex128)
    oi = 0
    for n in range(starts.n):
        s, t, tb, final = starts.kind[n], starts.t0[n], starts.t1[n], n == starts.n - 1
        lo, hi = modal_kernel.output_range(t_out, oi, t, tb, final)
        if hi == lo:
            oi = lo
            continue
        modal_kernel.from_fields(modal.Vinv[s], starts.x[n], z)
        _constant_loads(modal.lam[s], modal.unit[s], modal.const[s], starts.offset[n], extra,
                        run_loads)
        lo, oi = modal_kernel.advance_interval(
            modal.lam[s], f.is_run, f.R[s], f.GI[s], f.AB, f.run_t0, f.run_h, run_loads, extra,
            f.breaks, f.seg_t0, f.steady[s], f.ramp[s], f.d[s], f.mu, f.nterms, f.res[s], t,
            tb, final, z, t_out, lo, modal.cols[s], modal.vals[s], modal.counts[s], Q, QD)
        kind[lo:oi] = s
        for c in range(offset.shape[1]):
            offset[lo:oi, c] = starts.offset[n, c]


def _next_kind(moves, schedule, s, j, i, final):
    """The kind after this interval's switch (s itself if it ends the run; -1 if not built
    yet) and the switch: watch j >= 0, or scheduled change c as -1 - c."""
    if final:
        return s, 0
    if j >= 0:
        return moves.after_watch[s, j], j
    change = schedule.changes[i]
    return moves.after_schedule[s, change], -1 - change


def _stop(at, s, oi, i, ne, ni, t, hit, j, x, offset, switch):
    """Save the loop's `Position` at the start of an interval whose `switch` (a watch j >= 0,
    scheduled change c as -1 - c) leads from kind s to a kind not built yet, with the
    interval's first watched switch (hit [s], j; j = -1 none) found by its scan."""
    at.counters[0], at.counters[1], at.counters[2], at.counters[3], at.counters[4] = \
        s, oi, i, ne, ni
    at.counters[5], at.counters[6] = 1, j
    at.t[0], at.t[1] = t, hit
    at.x[:] = x
    at.offset[:] = offset
    at.wanted[0], at.wanted[1] = s, switch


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




#: the parts of `modal_kernel.coefficients` that are per system (their first axis)
PER_SYSTEM = ("steady", "ramp", "d", "res", "R", "GI")


class Prepared:
    """Each kind's arrays for the loop, made once per run and kind (a system whose kinds
    grow as the loop reaches them has each new kind's made, the others' kept), and the
    projections between kinds: `prepare` stacks them."""

    def __init__(self) -> None:
        self.kinds: list = []
        self.proj: dict = {}

    def add(self, d, s: int, segments, t_end: float):
        """Kind s of the description d: its forcing parts (`modal_kernel.coefficients`),
        modal arrays, watched functions; a `Fallback` where the loop does not apply."""
        system = d.systems[s]
        parts = modal_kernel.coefficients([system], segments, t_end)
        if isinstance(parts, modal_kernel.Fallback):
            return parts
        watches = d.watches[s]
        # what the motion-free arrays depend on besides the system: its watches and springs
        key = (tuple((w.sign, w.level, w.vector.tobytes()) for w in watches),
               d.stiffness.tobytes(), np.asarray(d.springs[s]).tobytes(),
               np.asarray(d.engaged[s]).tobytes())
        if key not in system._loop:
            system._loop[key] = _motion_free(d, s)
        self.kinds.append(dict(parts=parts, h_scan=d.scan_steps[s] if watches else np.inf,
                               **system._loop[key]))
        return None

    def projection(self, d, source: int, target: int) -> np.ndarray:
        key = (source, target)
        if key not in self.proj:
            self.proj[key] = d.rotations[target].T @ d.rotations[source]
        return self.proj[key]


def _motion_free(d, s: int) -> dict:
    """The arrays of kind s of the description d that the motion does not change: its
    eigenvalues (first of each pair), V^-1, the constant load's steady state, each spring's
    unit offset load, the eigenvectors' non-zero entries and the watched functions'
    arrays; made once per system and kept on it (`ModalSystem._loop`)."""
    system, r = d.systems[s], d.rotations[0].shape[1]
    lam = system.lam[0::2]
    unit = np.zeros((d.stiffness.size, lam.size), dtype=complex)
    for c, k in enumerate(d.stiffness):
        unit[c] = (system.Vinv @ np.concatenate([np.zeros(r), k * d.springs[s, c]])
                   )[0::2] * d.engaged[s, c]
    watches = d.watches[s]
    W, signs, levels, width = modal_kernel.watched_arrays(system, watches,
                                                          max(len(watches), 1))
    vectors = np.array([watch.vector for watch in watches]).reshape(-1, r)
    return dict(lam=lam, Vinv=system.Vinv, const=-system.g0[0::2] / lam, unit=unit,
                sparse=modal_kernel.sparse_columns(system.V[None, :, 0::2]), W=W,
                signs=signs, levels=levels, width=width, vectors=vectors)


def _padded(arrays, axis: int, value=0):
    """Stack `arrays` (one per kind), each padded with `value` along `axis` (of the stacked
    array, past the kind axis) to the longest."""
    shape = list(arrays[0].shape)
    shape[axis - 1] = max(a.shape[axis - 1] for a in arrays)
    out = np.full((len(arrays), *shape), value, dtype=arrays[0].dtype)
    for s, a in enumerate(arrays):
        index = [s] + [slice(None)] * a.ndim
        index[axis] = slice(0, a.shape[axis - 1])
        out[tuple(index)] = a
    return out


def prepare(description, segments, t_end: float, cache: Prepared | None = None):
    """The loop's records (Modal, Forcing, Watching, Moves) of a system's
    `analytic.driver.Description` on `segments`, or a `Fallback` where the loop does not
    apply; `cache` holds the kinds made on an earlier call of the same run."""
    d = description
    cache = Prepared() if cache is None else cache
    for s in range(len(cache.kinds), len(d.kinds)):
        fallback = cache.add(d, s, segments, t_end)
        if fallback is not None:
            return fallback
    kinds = cache.kinds
    parts = {**kinds[0]["parts"], **{key: np.concatenate([k["parts"][key] for k in kinds])
                                     for key in PER_SYSTEM}}
    rows = _padded([k["sparse"][0][0] for k in kinds], 2)
    modal = Modal(np.stack([k["lam"] for k in kinds]), rows,
                  _padded([k["sparse"][1][0] for k in kinds], 2),
                  np.stack([k["sparse"][2][0] for k in kinds]),
                  np.stack([k["Vinv"] for k in kinds]), np.stack([k["const"] for k in kinds]),
                  np.stack([k["unit"] for k in kinds]))
    size = max(len(k["signs"]) for k in kinds)
    h_scan = np.array([k["h_scan"] for k in kinds])
    watching = Watching(_padded([k["W"] for k in kinds], 2), _padded([k["signs"] for k in kinds], 1, 1.0),
                        _padded([k["levels"] for k in kinds], 1),
                        np.array([k["width"] for k in kinds], dtype=np.int64), h_scan,
                        t_end / h_scan > MAX_SCAN_POINTS,
                        _padded([k["vectors"] for k in kinds], 1))
    S = len(kinds)
    after_watch = np.array([list(row) + [s] * (size - len(row))
                            for s, row in enumerate(d.after_watch)], dtype=np.int64)
    after_schedule = np.asarray(d.after_schedule, dtype=np.int64).reshape(S, -1)
    # only the pairs a switch joins: with k bearings there are 2^k kinds, and all pairs
    # of them were most of a three-span solve's preparation
    proj = np.zeros((S, S, *d.rotations[0].shape))
    for source in range(S):
        for target in {*after_watch[source].tolist(), *after_schedule[source].tolist()}:
            if target >= 0:
                proj[source, target] = cache.projection(d, source, target)
    moves = Moves(proj, after_watch, after_schedule, np.asarray(d.springs, dtype=float),
                  np.asarray(d.engaged, dtype=np.bool_), np.asarray(d.resets, dtype=np.int64))
    return modal, Forcing(**parts), watching, moves


#: what `drive` returns: the kinds of state, Q, QD (nt, r), the kind index and spring
#: offsets (nt, nc) [m] at each output time, the state intervals (t0, t1, kind index), the
#: watched switches (time, kind index before, which watch, its quantity's value and rate
#: before), the scheduled ones (time, q, q', q_new, q'_new, offsets after, kind index
#: before, after) and the run's `Replay`
Raw = namedtuple("Raw", "kinds Q QD kind offset intervals watched scheduled replay")


def drive(model, segments, start, x0: np.ndarray, schedule, t_out: np.ndarray,
          replay: Replay | None = None):
    """Run the loop for `model` (a system with `describe()`) from the kind `start` with
    fields x0 = [q, q'], over `schedule` ((time [s], change code) pairs): a `Raw`, or a
    `Fallback` where the loop does not apply (the module docstring). `replay`, the `Raw.replay`
    of a run of the same system, motion, start and schedule to the same end, observes that
    run on `t_out` instead (`observe`).

    A system may describe only the kinds it has built: where the loop reaches another, it
    stops, `model.extend` builds that kind, and the loop runs on from where it stopped with
    the description grown (kinds keep their indices)."""
    if not kernel.USE_COMPILED:
        return modal_kernel.NOT_COMPILED
    kernel.prepare()
    if replay is not None:
        return observe(replay, t_out)
    t_end = float(t_out[-1])
    description = model.describe()
    cache = Prepared()
    nt, ns, r = t_out.size, len(schedule), x0.size // 2
    nc = len(description.stiffness)
    events = int(MAX_EVENTS_PER_SECOND * max(t_end, 1.0))
    most = events + ns + 1                  # state intervals the loop can fill
    out = Filled(np.full((nt, r), np.nan), np.full((nt, r), np.nan),
                 np.full(nt, -1, dtype=np.int64), np.zeros((nt, nc)),
                 np.empty(most), np.empty(most),
                 np.empty(most, dtype=np.int64), np.empty(most, dtype=np.int64),
                 np.empty((most, 2 * r)), np.empty((most, nc)),
                 np.empty(events), np.empty(events, dtype=np.int64),
                 np.empty(events, dtype=np.int64), np.empty(events), np.empty(events),
                 np.empty((ns, 4, r)), np.empty((ns, nc)), np.empty((ns, 2), dtype=np.int64))
    plan = Schedule(np.array([t for t, _ in schedule], dtype=float),
                    np.array([c for _, c in schedule], dtype=np.int64))
    at = Position(np.array([description.kinds.index(start), 0, 0, 0, 0, 0, -1],
                           dtype=np.int64), np.zeros(2), np.asarray(x0, dtype=float).copy(),
                  np.zeros(nc), np.zeros(2, dtype=np.int64))
    while True:
        prepared = prepare(description, segments, t_end, cache)
        if isinstance(prepared, modal_kernel.Fallback):
            return prepared
        modal, forcing, watching, moves = prepared
        ne, ni, status = switched_loop(modal, forcing, watching, moves, plan, t_end, t_out,
                                       out, at)
        if status != NEW_KIND:
            break
        model.extend(description.kinds[at.wanted[0]], int(at.wanted[1]), float(at.t[1]))
        description = model.describe()
    if status != DONE:
        return modal_kernel.Fallback(modal_kernel.STOPPED[status])
    intervals = [(float(out.iv_t0[n]), float(out.iv_t1[n]), int(out.iv_kind[n]))
                 for n in range(ni)]
    watched = [(float(out.ev_t[n]), int(out.ev_kind[n]), int(out.ev_which[n]),
                float(out.ev_value[n]), float(out.ev_rate[n])) for n in range(ne)]
    scheduled = [(float(t), *out.snap[n], out.snap_offset[n].copy(), int(out.snap_kind[n, 0]),
                  int(out.snap_kind[n, 1])) for n, (t, _) in enumerate(schedule)]
    starts = Starts(out.iv_t0[:ni].copy(), out.iv_t1[:ni].copy(), out.iv_kind[:ni].copy(),
                    out.iv_x[:ni].copy(), out.iv_offset[:ni].copy(), ni)
    kinds = list(description.kinds)
    return Raw(kinds, out.Q, out.QD, out.kind, out.offset, intervals, watched, scheduled,
               Replay(kinds, intervals, watched, scheduled, modal, forcing, starts))


def observe(replay: Replay, t_out: np.ndarray):
    """The run of `replay` observed on t_out (within the run's span): a `Raw` with its
    fields there (`observe_loop`) and the run's own switches. Nothing is scanned for and
    no kind's arrays are made again, so this costs the output evaluation alone; on the
    run's own output times it is that run to the last bit."""
    starts = replay.starts
    nt, r, nc = t_out.size, starts.x.shape[1] // 2, starts.offset.shape[1]
    Q, QD = np.full((nt, r), np.nan), np.full((nt, r), np.nan)
    kind, offset = np.full(nt, -1, dtype=np.int64), np.zeros((nt, nc))
    observe_loop(replay.modal, replay.forcing, starts, t_out, Q, QD, kind, offset)
    return Raw(replay.kinds, Q, QD, kind, offset, replay.intervals, replay.watched,
               replay.scheduled, replay)
