"""Which samples of a history can hold its peak: shared by both solvers' located peaks."""
from __future__ import annotations

import numpy as np

#: a local maximum within this fraction of the range of |u| seen before it, below the
#: running maximum, is a candidate (sampling can hide that much of a peak) [-]
CANDIDATE_MARGIN = 0.05
#: a history whose |u| spans less than this fraction of its largest value is at rest [-]
FLAT = 1e-9


def record_setting(u: np.ndarray) -> np.ndarray:
    """Indices of the record-setting local maxima of |u|: each that comes within
    `CANDIDATE_MARGIN` of the range of the samples before it of their maximum (the largest
    value up to any time is one of them). The range, not the maximum itself: a contact
    force that swings a little about its dead load would make every swing a candidate."""
    a = np.abs(u)
    if a.size < 3:
        return np.arange(a.size)
    if np.ptp(a) <= FLAT * np.max(a):
        # a column at rest (a dead load, or round-off about zero): one candidate
        return np.array([int(np.argmax(a))])
    inner = np.flatnonzero((a[1:-1] >= a[:-2]) & (a[1:-1] >= a[2:]) & (a[1:-1] > 0.0)) + 1
    ends = [i for i in (0, a.size - 1) if a[i] > 0.0]
    index = np.unique(np.concatenate([inner, ends]).astype(int))
    high = np.concatenate([[0.0], np.maximum.accumulate(a)[:-1]])
    low = np.concatenate([[0.0], np.minimum.accumulate(a)[:-1]])
    return index[a[index] >= high[index] - CANDIDATE_MARGIN * (high[index] - low[index])]


def candidate_peaks(t: np.ndarray, u: np.ndarray) -> dict[str, list]:
    """The times [s] and signed values of the record-setting local maxima of |u| on the
    times t: what `bridge.Response.peak` takes the peak from, up to any time."""
    index = record_setting(u)
    return {"times": [float(x) for x in t[index]], "values": [float(x) for x in u[index]]}
