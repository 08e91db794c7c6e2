"""The piecewise driver: a time span cut where the ground-motion expression changes, each
piece propagated exactly (`analytic.propagate`), outputs recorded on the way."""
from __future__ import annotations

import bisect

import numpy as np

from .propagate import LinearRun, ModalSystem


def pieces(segments, ta: float, tb: float):
    """Split [ta, tb] where the ground-acceleration expression changes: (t0, t1, segment|None).

    `segments` are sorted and do not overlap (bridge.GroundMotion.segments); a record has
    one per sample interval, so they are found by bisection.
    """
    starts = [seg.t0 for seg in segments]
    first = max(0, bisect.bisect_right(starts, ta) - 1)
    last = bisect.bisect_left(starts, tb)
    cuts = {ta, tb}
    for seg in segments[first:last + 1]:
        for t in (seg.t0, seg.t1):
            if ta < t < tb:
                cuts.add(t)
    edges = sorted(cuts)
    out = []
    for t0, t1 in zip(edges[:-1], edges[1:]):
        mid = 0.5 * (t0 + t1)
        i = bisect.bisect_right(starts, mid) - 1
        seg = segments[i] if i >= 0 and segments[i].t0 <= mid < segments[i].t1 else None
        out.append((t0, t1, seg))
    return out


def motion_segments(motion, direction: str) -> list:
    """The pieces of one component for `advance` and `analytic.events.find_crossing`: a
    record sampled at a constant interval as one `LinearRun` made from its samples at
    once (what `merge_runs` makes of its segments, without a segment per sample), any
    other motion by `merge_runs`."""
    samples = motion.linear_samples(direction)
    if samples is not None and samples[0].size >= 3:
        time, values = samples
        steps = np.diff(time)
        h = float(steps[0])
        if np.all(np.abs(steps - h) <= 1e-9 * h) and np.any(values != 0.0):
            return [LinearRun(float(time[0]), h, values[:-1].astype(float),
                              np.diff(values) / steps)]
    return merge_runs(motion.segments(direction))


def merge_runs(segments) -> list:
    """The motion's segments with each stretch of consecutive linear pieces of equal length
    (a record's samples) merged into one `LinearRun`, which `ModalSystem.propagate` marches
    through at once instead of piece by piece (done once per solve)."""
    out, group = [], []

    def flush():
        if len(group) >= 2:
            run = LinearRun(group[0].t0, group[0].t1 - group[0].t0,
                            np.array([seg.const for seg in group]),
                            np.array([seg.slope for seg in group]))
            out.append(run)
        else:
            out.extend(group)
        group.clear()

    for seg in segments:
        if seg.terms:
            flush()
            out.append(seg)
            continue
        if group:
            h = group[-1].t1 - group[-1].t0
            if not (abs(seg.t0 - group[-1].t1) <= 1e-12 * max(1.0, seg.t0)
                    and abs((seg.t1 - seg.t0) - h) <= 1e-9 * h):
                flush()
        group.append(seg)
    flush()
    return out


def output_mask(t_out: np.ndarray, ta: float, tb: float, last: bool) -> np.ndarray:
    """Output times in [ta, tb), and tb itself when it ends the record."""
    eps = 1e-12 * max(1.0, tb)
    m = (t_out >= ta - eps) & (t_out < tb - eps)
    if last:
        m |= np.abs(t_out - tb) <= eps
    return m


class Observed:
    """A recorder that needs only linear combinations of the fields: `weights` (2r, m)
    over [q; q'], and store(mask, values) with values (nt, m) at the output times `mask`.
    `advance` forms them from the modal state directly, (z V^T) weights, without q and q'
    for every mode and output time (the multi-span systems' many modes and fine grids)."""

    def __init__(self, weights: np.ndarray, store) -> None:
        self.weights, self.store = weights, store
        self._mapped = None

    def mapped(self, system: ModalSystem) -> np.ndarray:
        """V^T weights: from modal-state rows to the values (one system per recorder)."""
        if self._mapped is None:
            self._mapped = system.V.T @ self.weights
        return self._mapped


def advance(system: ModalSystem, z: np.ndarray, ta: float, tb: float, segments,
             t_out: np.ndarray, record, last: bool) -> np.ndarray:
    """Propagate z from ta to tb, calling record(mask, q, qdot) at the output times inside
    (or, for an `Observed` recorder, its store(mask, values))."""
    for t0, t1, seg in pieces(segments, ta, tb):
        is_last = last and t1 == tb
        m = output_mask(t_out, t0, t1, is_last)
        # the output times and the end of the piece in one evaluation
        zs = system.propagate(z, seg, t0, np.append(t_out[m] - t0, t1 - t0))
        if np.any(m):
            if isinstance(record, Observed):
                record.store(m, (zs[:-1] @ record.mapped(system)).real)
            else:
                q, qd = system.displacement_velocity(zs[:-1])
                record(m, q, qd)
        z = zs[-1]
    return z
