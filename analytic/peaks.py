"""Peaks located between the output samples, so that no peak depends on the output step.

The solver has the exact solution between switches, so a peak need not be the largest
output sample: a landing's contact-force peak on a stiff bearing lasts a fraction of a
millisecond, and a displacement peak falls between two samples. Each candidate peak is
located on the exact solution evaluated on a grid refined around it (`refined_grid`): the
samples around every record-setting local maximum of |u| (the only ones that can be the
largest up to some time), and every contact interval too short for the output grid to see
its impact. The located value is the largest on the refined grid, polished by the vertex
of the parabola through it and its neighbours (the root of the rate, to O(h^3) on a grid
of step h = dt / `REFINE`).
"""
from __future__ import annotations

import numpy as np

from bridge.peaks import record_setting

#: the columns whose peaks are located [SI units of each]
LOCATED = ("girder_y", "pier_top_y", "bearing_y", "girder_z", "pier_top_z", "contact_force",
           "pier_base_moment", "shear_key_force")
#: refined points per output step around a candidate peak
REFINE = 8
#: a contact interval shorter than this many output steps gets a refined grid of its own:
#: its impact can fall between two samples
SHORT_CONTACT_STEPS = 8
#: the displacement columns, whose scale is shared: one that stays a round-off fraction of
#: the largest displacement is at rest, and its wiggles are no peaks
DISPLACEMENTS = ("girder_y", "pier_top_y", "bearing_y", "girder_z", "pier_top_z")
#: that fraction [-]
AT_REST = 1e-9


def windows(t_out: np.ndarray, columns: dict, intervals) -> dict[str, list]:
    """Per located column, the time windows [s] (t0, t1) that may hold a peak."""
    n = t_out.size
    scale = max(float(np.max(np.abs(columns[c]))) for c in DISPLACEMENTS)
    out = {}
    for name in LOCATED:
        u = columns[name]
        if name in DISPLACEMENTS and np.max(np.abs(u)) <= AT_REST * scale:
            out[name] = []
            continue
        out[name] = [(t_out[max(k - 1, 0)], t_out[min(k + 1, n - 1)])
                     for k in record_setting(u)]
    dt = float(t_out[1] - t_out[0]) if n > 1 else 0.0
    short = [(float(a), float(b)) for a, b, state in intervals
             if state == "contact" and 0.0 < b - a < SHORT_CONTACT_STEPS * dt]
    out["contact_force"] = out["contact_force"] + short
    return out


def refined_grid(t_out: np.ndarray, spans: dict) -> np.ndarray:
    """`REFINE` points per output step inside every window, and the grid's two ends (the
    solution runs from the first time to the last; only these times are observed)."""
    dt = float(t_out[1] - t_out[0]) if t_out.size > 1 else 1.0
    ends = np.array([(a, b) for found in spans.values() for a, b in found], dtype=float)
    if ends.size == 0:
        return np.unique(t_out[[0, -1]])
    a, b = ends[:, 0], ends[:, 1]
    # each window's points as np.linspace(a, b, count) gives them, all windows at once:
    # k (b - a) / (count - 1) + a, the last one b itself
    count = np.maximum(np.ceil((b - a) / dt * REFINE).astype(int), 2) + 1
    last = np.cumsum(count) - 1
    window = np.repeat(np.arange(a.size), count)
    k = np.arange(window.size) - np.repeat(last - count + 1, count)
    points = k * ((b - a) / (count - 1))[window] + a[window]
    points[last] = b
    grid = np.concatenate([t_out[[0, -1]], points])
    return np.unique(grid[(grid >= t_out[0]) & (grid <= t_out[-1])])


def located(grid: np.ndarray, values: np.ndarray, spans: list) -> dict[str, list]:
    """The located peak of each window: its time [s] and signed value (the extreme of |u|
    on the refined `grid`, at the vertex of the parabola through it and its neighbours
    where that lies between them)."""
    times, peaks = [], []
    for a, b in spans:
        lo, hi = np.searchsorted(grid, a, "left"), np.searchsorted(grid, b, "right")
        if hi <= lo:
            continue
        k = int(lo + np.argmax(np.abs(values[lo:hi])))
        t, v = float(grid[k]), float(values[k])
        # the parabola only through the window's own fine points: at a window's edge the
        # next grid point may be another window's, a gap of many output steps away, through
        # which a parabola extrapolates a peak the solution never reaches
        reach = b - a
        if 0 < k < grid.size - 1 and grid[k - 1] >= a - reach and grid[k + 1] <= b + reach:
            t, v = _vertex(grid[k - 1:k + 2], values[k - 1:k + 2], t, v)
        times.append(t)
        peaks.append(v)
    return {"times": times, "values": peaks}


def _vertex(t: np.ndarray, u: np.ndarray, t_best: float, u_best: float) -> tuple[float, float]:
    """The extreme of the parabola through three points (Newton's divided differences),
    where it lies between the outer two and exceeds the middle one in magnitude; the
    middle point otherwise (a kink: a switch, or the contact force leaving zero)."""
    (t0, t1, t2), (u0, u1, u2) = (float(x) for x in t), (float(x) for x in u)
    if not t0 < t1 < t2:
        return t_best, u_best
    d01, d12 = (u1 - u0) / (t1 - t0), (u2 - u1) / (t2 - t1)
    c2 = (d12 - d01) / (t2 - t0)
    if c2 == 0.0:
        return t_best, u_best
    # u(t) = u1 + c1 (t - t1) + c2 (t - t1)^2 with c1 the slope at t1
    c1 = d01 + c2 * (t1 - t0)
    s = -c1 / (2.0 * c2)
    if not t0 - t1 < s < t2 - t1:
        return t_best, u_best
    value = u1 - c1 * c1 / (4.0 * c2)
    if abs(value) < abs(u_best) or value * u_best < 0.0:
        return t_best, u_best
    return t1 + s, value


