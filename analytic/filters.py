"""The modal states from rest under a record's linear pieces: one first-order recursive
filter per mode, R_{k+1} = E R_k + (c1 g a_k + c2 g b_k) (the exact one-step recursion of
`analytic.propagate.LinearRun`). A leaf of the package: the numpy path
(`analytic.propagate`) and the compiled loops (`analytic.modal_kernel`) both take it from
here, so that neither imports the other.
"""
from __future__ import annotations

import numpy as np

from . import kernel


def ground_states(E, c1g, c2g, const, slope, states):
    """The states from rest at a record's samples into `states` (K, m): the loop form,
    compiled where numba runs."""
    K, m = const.size, E.size
    for i in range(m):
        states[0, i] = 0.0
    for k in range(K - 1):
        for i in range(m):
            states[k + 1, i] = E[i] * states[k, i] + (const[k] * c1g[i] + slope[k] * c2g[i])


def states_from_rest(E, c1g, c2g, const, slope) -> np.ndarray:
    """`ground_states` as an array (K, m): compiled where numba runs, else a numpy filter
    per mode (`scipy.signal.lfilter`), the reference the compiled loop is tested against."""
    if kernel.USE_COMPILED:
        kernel.prepare()
        states = np.empty((const.size, E.size), dtype=complex)
        ground_states(E, c1g, c2g, const, slope, states)
        return states
    # imported here: scipy.signal costs about a second of start-up, and only this
    # reference path (numba absent or switched off) uses it
    from scipy.signal import lfilter
    forcing = (np.outer(const, c1g) + np.outer(slope, c2g))[:-1]
    states = np.zeros((const.size, E.size), dtype=complex)
    for m in range(E.size):
        states[1:, m] = lfilter([1.0], [1.0, -E[m]], forcing[:, m])
    return states
