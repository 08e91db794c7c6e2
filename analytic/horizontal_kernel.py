"""The horizontal problem without shear keys (paper Eq 8-13, 27-28) in one compiled loop.

Without keys nothing is watched: the bearing's coupling follows the vertical contact
history (`analytic.horizontal.coupling_schedule`), so the state intervals are known in
advance and each is a propagation to its output times and a projection at its end.
`analytic.driver.drive` with `analytic.horizontal.HorizontalSystem` is the reference; this
loop runs the same steps over arrays prepared once per solve (`analytic.modal_kernel`):
the two kinds of state (bearing engaged or not), their particular solutions without the
bearing's constant load, and that load per unit offset, which enters them linearly (an
engaged bearing pulls back from the deformation at which it re-engaged,
`HorizontalSystem.system`). It returns the modal coordinates at the output times, the
kind and offset there, and the fields on both sides of every switch.

Runs with shear keys (watched impacts) or near a resonance go through the numpy driver,
as does every run without numba (`drive` returns None); records run here, as in
`analytic.vertical_kernel`.
tests/test_expsum.py holds the two to 1e-9 of the peaks (whole solves).
"""
from __future__ import annotations

import numpy as np

from . import kernel, modal_kernel


def scheduled_loop(lam, cols, vals, counts, Vinv, breaks, seg_t0, steady, ramp, d, mu,
                   nterms, is_run, run_t0, run_h, R, GI, AB, unit, proj, bearing, engaged,
                   kind0, sched_t, sched_kind, q0, t_end, t_out, Q, QD, kind_out,
                   offset_out, snap, snap_offset):
    """`analytic.driver.drive` over the scheduled switches (times sched_t [s], to kinds
    sched_kind) from kind0 with (q0, 0) at t = 0 to t_end [s]. Per kind s: lam[s] (m,),
    the eigenvectors' non-zero entries (cols, vals, counts: `modal_kernel.sparse_columns`),
    Vinv[s] (2r, 2r), the unloaded particular parts steady[s, p], ramp[s, p]
    (m,), d[s, p] (J, m) per piece p (breaks .. AB as in `modal_kernel.coefficients`, a
    record's pieces among them), unit[s] (m,) the modal constant load per metre of offset
    (first of each pair of V^-1 [0, K_h b]), proj[s, s'] (r, r), bearing[s] (r,),
    engaged[s]. Fills Q, QD (nt, r), kind_out and offset_out [m] at the output times and
    snap (n, 4, r): q, q' before and after each switch, snap_offset (n,) the bearing's
    offset [m] after it."""
    r = q0.size
    x = np.zeros(2 * r)
    x[:r] = q0
    z = np.empty(lam.shape[1], dtype=np.complex128)
    s, t, offset, oi = kind0, 0.0, 0.0, 0
    ns = sched_t.size
    for i in range(ns + 1):
        tb = sched_t[i] if i < ns else t_end
        modal_kernel.from_fields(Vinv[s], x, z)
        # the constant load K_h offset b_k: -g0 / lam more in the steady parts
        const = -offset * unit[s] / lam[s]
        lo, oi = modal_kernel.advance_interval(
            lam[s], is_run, R[s], GI[s], AB, run_t0, run_h, const, const, breaks, seg_t0,
            steady[s], ramp[s], d[s], mu, nterms, t, tb, i == ns, z, t_out, oi, cols[s],
            vals[s], counts[s], Q, QD)
        kind_out[lo:oi] = s
        offset_out[lo:oi] = offset
        modal_kernel.fields(cols[s], vals[s], counts[s], z, x)
        if i == ns:
            break
        new = sched_kind[i]
        y = modal_kernel.project(proj[s, new], x)
        offset = 0.0
        if engaged[new]:
            for a in range(r):
                offset += y[a] * bearing[new, a]
        for c in range(r):
            snap[i, 0, c], snap[i, 1, c] = x[c], x[r + c]
            snap[i, 2, c], snap[i, 3, c] = y[c], y[r + c]
        snap_offset[i] = offset
        x = y
        s = new
        t = tb

_LOOP = modal_kernel.jit(scheduled_loop) if kernel.USE_COMPILED else None


def drive(model, segments, engaged0: bool, schedule, t_end: float, t_out: np.ndarray):
    """Run the loop for `model` (a `HorizontalSystem` without keys): (Q, QD, engaged and
    offset [m] at each output time, [(time, q, q', q_new, q'_new, offset after)] at each
    switch), or None where it does not apply (see the module docstring)."""
    from .horizontal import HorizontalState
    if _LOOP is None or not kernel.USE_COMPILED or model.shear_keys:
        return None
    kinds = (HorizontalState(False), HorizontalState(True))
    systems = [model.system(kind) for kind in kinds]       # unloaded: offset 0
    parts = modal_kernel.coefficients(systems, segments, t_end)
    if parts is None:
        return None
    modes = [model.modes(kind) for kind in kinds]
    r = modes[0].omega.size
    unit = np.stack([(system.Vinv @ np.concatenate([np.zeros(r), model.kh * md.bearing]))[0::2]
                     * kind.engaged for system, md, kind in zip(systems, modes, kinds)])
    proj = np.array([[target.rotation.T @ source.rotation for target in modes]
                     for source in modes])
    nt = t_out.size
    Q, QD = np.full((nt, r), np.nan), np.full((nt, r), np.nan)
    kind_out = np.full(nt, -1, dtype=np.int64)
    offset_out = np.zeros(nt)
    snap = np.empty((len(schedule), 4, r))
    snap_offset = np.empty(len(schedule))
    _LOOP(np.stack([system.lam[0::2] for system in systems]),
          *modal_kernel.sparse_columns(np.stack([system.V[:, 0::2] for system in systems])),
          np.stack([system.Vinv for system in systems]), **parts, unit=unit, proj=proj,
          bearing=np.stack([md.bearing for md in modes]),
          engaged=np.array([False, True]), kind0=int(engaged0),
          sched_t=np.array([t for t, _ in schedule], dtype=float),
          sched_kind=np.array([int(on) for _, on in schedule], dtype=np.int64),
          q0=np.zeros(r), t_end=float(t_end), t_out=t_out, Q=Q, QD=QD, kind_out=kind_out,
          offset_out=offset_out, snap=snap, snap_offset=snap_offset)
    switches = [(float(t), *snap[i], float(snap_offset[i])) for i, (t, _) in enumerate(schedule)]
    return Q, QD, kind_out.astype(bool), offset_out, switches
