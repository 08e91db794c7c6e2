"""Tolerances for two runs that differ only in round-off, derived from the run itself.

Two paths of the same algorithm (the compiled loop and the numpy driver, one BLAS kernel
and another) differ at first by the last bits of their arithmetic. A contact switch turns
such a difference into a shift of the switch instant, and a bouncing system amplifies
the shift from one landing to the next: after a hundred landings the two paths' instants
are some hundred times further apart than after the first. A fixed tolerance is therefore
either loose enough for the last landing of the longest test on the least favourable
machine (and proves nothing about the first) or too tight somewhere.

The bound here follows the numerics instead:

* every located instant is polished to `LOCATE_S` (Newton's stopping step in
  `analytic.events`), so each switch may move the state by `LOCATE_S` times the gap rate
  there, relative to the response's scale: the injected error `injected`;
* the system's amplification of a small change of state is read off a *twin*, the same
  run from an initial state scaled by 1 + `KICK`: `KICK` is far above round-off, so the
  twin's differences are its amplification alone (they scale with `KICK`, checked from
  1e-10 to 1e-8 on the coupled-contact system) and far below the size at which a landing
  would come or go;
* up to the k-th switch at most k injections, each amplified by no more than the twin's
  largest amplification so far: bound_k = k * injected / KICK * max_{i<=k} |twin shift_i|,
  plus the two runs' own polish tolerance.

The history bound is the same sum over all switches applied to the twin's largest
history difference. A wrong projection, a missed landing or an integration error moves an
instant by micro- to milliseconds, orders of magnitude above these bounds.
"""
import numpy as np

#: how finely a switch instant is located [s] (analytic.events: Newton stops below it)
LOCATE_S = 1e-13
#: the twin's relative change of the initial state: far above round-off (1e-16), far
#: below a change that would add or remove a landing
KICK = 1e-9


def injected(rates_m_s, scale_m: float) -> float:
    """The relative change of state one switch may inject: `LOCATE_S` times the largest
    gap rate [m/s] of the run, over the response's scale [m]."""
    return LOCATE_S * float(np.max(np.abs(rates_m_s))) / scale_m


def event_bounds(times_s, twin_times_s, per_switch: float) -> np.ndarray:
    """The bound [s] on each switch instant's difference between two round-off-distinct
    runs: k switches' injections of `per_switch`, amplified as the twin's shifts
    (`twin_times_s` against `times_s`) up to that switch, plus twice `LOCATE_S`."""
    shifts = np.abs(np.asarray(twin_times_s) - np.asarray(times_s))
    k = np.arange(1, shifts.size + 1)
    return k * per_switch / KICK * np.maximum.accumulate(shifts) + 2.0 * LOCATE_S


def history_bound(history, twin_history, n_switches: int, per_switch: float) -> float:
    """The bound on the largest history difference of two round-off-distinct runs, in the
    history's unit: every switch's injection amplified as the twin's largest difference."""
    change = float(np.max(np.abs(np.asarray(twin_history) - np.asarray(history))))
    return max(n_switches, 1) * per_switch / KICK * change


# ---- the trial space's round-off, for a history through a chaotic bounce -------------

def trial_space_rounding(bridge, n_modes: int, direction: str = "vertical") -> float:
    """The relative round-off of one direction's modes [-]: m eps sqrt(kappa).

    The trial space (analytic.trial) is ill-conditioned on purpose: it holds the exact
    modes of both states, nearly parallel at high order, and keeps Gram directions down to
    1e-14 of the largest. Its orthonormal coordinates T = V Lambda^-1/2 amplify round-off
    by up to sqrt(kappa), kappa the ratio of the largest to the smallest kept Gram
    eigenvalue, and each of its length-m dot products rounds by at most m eps (the
    deterministic bound gamma_m of Higham's Accuracy and Stability of Numerical
    Algorithms, section 3.1). This is what another BLAS kernel changes (its summation
    order), and every switch's projection injects it afresh: 4e-9 at the baseline's 5
    modes, where Haswell, Zen, Prescott and Sandybridge part by about 1e-9 of the contact
    force's dynamic part before the first landing; 2.8e-8 for the horizontal modes, where
    the kernels part by about 1e-10 of the field's largest value in one projection."""
    from analytic.trial import trial_space
    gram = trial_space(bridge, direction, n_modes).gram
    evals = np.linalg.eigvalsh(gram)
    kept = evals[evals > 1e-14 * evals.max()]
    return float(np.finfo(float).eps * gram.shape[0] * np.sqrt(evals.max() / kept.min()))


def history_bounds(times_s, histories, twins, switch_times_s, per_switch: float) -> dict:
    """Per history, the bound on each sample's difference between two round-off-distinct
    runs, in the history's unit. The switches up to a sample each inject `per_switch` [-]
    of the state; the state's amplification is the twin's (an input changed by `KICK`)
    largest relative difference so far over all the histories (a state's error does not
    keep to the one column the twin happened to move most), scaled by each history's peak."""
    relative = np.max([np.maximum.accumulate(np.abs(np.asarray(twins[name])
                                                    - np.asarray(history)))
                       / np.max(np.abs(history)) for name, history in histories.items()],
                      axis=0) / KICK
    switches = np.searchsorted(np.sort(switch_times_s), np.asarray(times_s), side="right")
    grown = np.maximum(switches, 1) * per_switch * relative
    return {name: grown * np.max(np.abs(history)) for name, history in histories.items()}


def systematic_bounds(times_s, histories, twins: list, rounding: float) -> dict:
    """Per history, the bound on each sample's difference between two runs whose trial
    spaces differ by round-off of relative size `rounding` [-] (`trial_space_rounding`).

    That round-off is not a kick at each switch: it changes every mode a little, for the
    whole run, as a change of the members' stiffness would, so the history drifts in phase
    from the start and a bounce amplifies the drift. Its amplification is read off twins
    whose girder and pier moduli are changed by `KICK` (each moves its own members'
    modes): the largest relative difference so far of any twin in any history, times
    `rounding` / `KICK`, scaled by each history's peak. (Run in a worker whose trial space
    was built under another BLAS thread count, the T = 0.2 s history differed from the
    stored one by 219 times the switch-injection bound and by at most 0.9 times this one.)"""
    relative = np.max([np.maximum.accumulate(np.abs(np.asarray(twin[name])
                                                    - np.asarray(history)))
                       / np.max(np.abs(history))
                       for twin in twins for name, history in histories.items()],
                      axis=0) / KICK
    return {name: rounding * relative * np.max(np.abs(history))
            for name, history in histories.items()}

