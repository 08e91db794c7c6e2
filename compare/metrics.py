"""Agreement metrics between a reference history (analytic) and a test history (OpenSees).

All functions take plain arrays sampled on the same time grid and are unit-free unless said.
"""
from __future__ import annotations

import numpy as np


def peak(u) -> float:
    """max |u| over the history (unit of u)."""
    return float(np.max(np.abs(np.asarray(u, dtype=float))))


def peak_difference_pct(reference, test) -> float:
    """100 (peak(test) / peak(reference) - 1) [%], the paper's Table 1 error with sign."""
    ref = peak(reference)
    return float("nan") if ref == 0.0 else 100.0 * (peak(test) / ref - 1.0)


def max_norm_error(reference, test) -> float:
    """max |test - reference| / max |reference| [-], the normalized history error."""
    ref = peak(reference)
    diff = np.max(np.abs(np.asarray(test, dtype=float) - np.asarray(reference, dtype=float)))
    return float("nan") if ref == 0.0 else float(diff / ref)
