"""Agreement metrics between a reference history (analytic) and a test history (OpenSees).

All functions take plain arrays sampled on the same time grid and are unit-free unless said.

References
----------
.. [1] Sprague M.A., Geers T.L. (2004) A spectral-element method for modelling cavitation in
   transient fluid-structure interaction. Int J Numer Meth Eng 60:2467-2499 (the M, P, C
   comparison metrics).
.. [2] Schwer L.E. (2007) Validation metrics for response histories: perspectives and case
   studies. Engineering with Computers 23:295-309.
.. [3] Roache P.J. (1994) Perspective: a method for uniform reporting of grid refinement
   studies. J Fluids Eng 116:405-413 (grid convergence index, F_s = 1.25 for three grids).
.. [4] Oberkampf W.L., Roy C.J. (2010) Verification and Validation in Scientific Computing,
   Cambridge University Press, section 8.6 (the factor of safety 1.25 only where the observed
   order confirms the asymptotic range, 3 otherwise; the convergence ratio R = e21 / e32).
"""
from __future__ import annotations

import math

import numpy as np

from bridge.contract import events_horizon


def peak(u) -> float:
    """max |u| over the history (unit of u)."""
    return float(np.max(np.abs(np.asarray(u, dtype=float))))


def peak_difference_pct(reference, test) -> float:
    """100 (peak(test) / peak(reference) - 1) [%], the paper's Table 1 error with sign."""
    return relative_pct(peak(reference), peak(test))


def relative_pct(reference: float, test: float) -> float:
    """100 (test / reference - 1) [%] of two peaks; NaN where the reference is 0."""
    return float("nan") if reference == 0.0 else 100.0 * (test / reference - 1.0)


def max_norm_error(reference, test) -> float:
    """max |test - reference| / max |reference| [-], the normalized history error."""
    ref = peak(reference)
    diff = np.max(np.abs(np.asarray(test, dtype=float) - np.asarray(reference, dtype=float)))
    return float("nan") if ref == 0.0 else float(diff / ref)


def sprague_geers(reference, test) -> tuple[float, float, float]:
    """Sprague-Geers magnitude, phase and combined metrics (M, P, C) [-] ([1], [2]).

    With psi_rr = sum r^2, psi_tt = sum t^2, psi_rt = sum r t on a uniform grid:
    M = sqrt(psi_tt / psi_rr) - 1, P = arccos(psi_rt / sqrt(psi_rr psi_tt)) / pi,
    C = sqrt(M^2 + P^2). M is insensitive to phase, P to magnitude; 0 is a perfect match.
    """
    r = np.asarray(reference, dtype=float)
    t = np.asarray(test, dtype=float)
    rr, tt, rt = float(r @ r), float(t @ t), float(r @ t)
    if rr == 0.0 or tt == 0.0:
        return float("nan"), float("nan"), float("nan")
    magnitude = math.sqrt(tt / rr) - 1.0
    phase = math.acos(max(-1.0, min(1.0, rt / math.sqrt(rr * tt)))) / math.pi
    return magnitude, phase, math.hypot(magnitude, phase)


def signed_difference_pct(reference: tuple[float, float], test: tuple[float, float]
                          ) -> float:
    """The larger of the differences of the largest and of the smallest values [%], signed,
    each relative to the reference's peak |value|, from (smallest, largest) of each side
    (`Response.extremes`): a history with its sign flipped has the same peak |value| and
    reads -100 % here, not 0. NaN where the reference is zero throughout."""
    scale = max(abs(reference[0]), abs(reference[1]))
    if not scale > 0.0:
        return float("nan")
    ups = (test[1] - reference[1]) / scale
    downs = (test[0] - reference[0]) / scale
    return 100.0 * float(ups if abs(ups) >= abs(downs) else -downs)


def gated_difference_pct(difference_pct: float, signed_pct: float) -> float:
    """The difference a row's verdict takes [%]: the peak |value|'s or the signed one
    (`signed_difference_pct`), whichever is larger in magnitude."""
    if not math.isfinite(signed_pct):
        return difference_pct
    return signed_pct if abs(signed_pct) > abs(difference_pct) else difference_pct


def verdict(difference_pct: float, exact_pct: float = 1.0, acceptable_pct: float = 5.0,
            numerical_pct: float = 0.0) -> str:
    """CSI-style level of a difference, with the solvers' own numerical error taken into
    account: "exact", "acceptable", "not acceptable" or "unresolved".

    "unresolved": the numerical error estimate `numerical_pct` [%] (the discretisation
    errors of both solvers, `numerical_error_pct`) exceeds `acceptable_pct`, so the
    comparison cannot tell agreement from disagreement at that level, whatever the
    difference; "exact": |d| + numerical_pct <= exact_pct (a difference inside the
    solvers' own error is not exact agreement unless that error is too); "acceptable":
    |d| <= acceptable_pct; otherwise "not acceptable". NaN: not estimated, taken as 0.
    """
    d = abs(difference_pct)
    if not math.isfinite(d):
        return "n/a"
    error = numerical_pct if math.isfinite(numerical_pct) else 0.0
    if error > acceptable_pct:
        return "unresolved"
    if d + error <= exact_pct:
        return "exact"
    if d <= acceptable_pct:
        return "acceptable"
    return "not acceptable"


def numerical_error_pct(*estimates_pct: float) -> float:
    """The combined numerical uncertainty [%] of a comparison from independent error
    estimates [%] (OpenSees' time step and mesh, the analytic modes): their root sum of
    squares, as ASME V&V 20-2009 combines the numerical uncertainties of a validation
    comparison. NaN where none is finite."""
    finite = [e for e in estimates_pct if math.isfinite(e)]
    return math.sqrt(sum(e * e for e in finite)) if finite else float("nan")


def observed_order(f_fine: float, f_medium: float, f_coarse: float, ratio: float) -> float:
    """Observed order of convergence p from three solutions refined by a constant ratio r."""
    e21, e32 = f_medium - f_fine, f_coarse - f_medium
    if e21 == 0.0 or e32 == 0.0 or e32 / e21 <= 0.0:
        return float("nan")      # converged to round-off, or not monotone
    return math.log(e32 / e21) / math.log(ratio)


#: the formal orders of OpenSees' discretisations: the average-acceleration Newmark rule
#: (2) and the cubic Hermite beam elements with their consistent mass, whose frequencies,
#: and so the peaks of a response, converge as h^4
FORMAL_ORDER = {"step": 2.0, "mesh": 4.0}
#: Roache's factor of safety where three solutions confirm the asymptotic range (their
#: observed order near the formal one), and where they do not [4]
SAFETY_CONFIRMED, SAFETY_UNCONFIRMED = 1.25, 3.0
#: "near the formal order": |p - p_formal| <= this share of p_formal. Within 10 % the
#: leading error term dominates the next one by about the refinement ratio to the gap
#: between the orders, so Richardson's estimate holds; beyond it (an order of 9 where the
#: formal one is 4) the changes are not in that range, and a high observed order would
#: shrink the estimate below what the coarser change allows [4]
ORDER_BAND = 0.1


def gci_coarse(f_fine: float, f_medium: float, ratio: float, order: float,
               safety: float = SAFETY_CONFIRMED) -> float:
    """Grid convergence index of the coarser solution f_medium [-] (Roache [3]): F_s
    |(f_medium - f_fine) / f_medium| r^p / (r^p - 1), a band that holds the converged value
    with about 95 % confidence. Where p is not defined, the theoretical order 2 of the
    Newmark and Hermite discretisations is used instead."""
    p = _order_or_theoretical(order)
    if f_medium == 0.0:
        return float("nan")
    return safety * abs((f_medium - f_fine) / f_medium) * ratio**p / (ratio**p - 1.0)


#: refinements that move a value by less than this relative amount are converged to the
#: noise of the run (event timing, round-off); their sign pattern means nothing [-]
NOISE_FLOOR = 1e-4


def convergence_kind(f_fine: float, f_medium: float, f_coarse: float) -> str:
    """The convergence class of three solutions refined by a constant ratio, from R =
    e21 / e32 (e21 = f_medium - f_fine, e32 = f_coarse - f_medium) [4]: "monotone" (0 < R <
    1: each refinement moves the value less, the same way), "oscillatory" (-1 < R < 0:
    less, the other way), "divergent" (|R| >= 1: the finer refinement moves it as much or
    more) or "round-off" (both changes within `NOISE_FLOOR` of the value, where their signs
    mean nothing)."""
    e21, e32 = f_medium - f_fine, f_coarse - f_medium
    scale = max(abs(f_fine), abs(f_medium), abs(f_coarse))
    if max(abs(e21), abs(e32)) <= NOISE_FLOOR * scale or e21 == 0.0 or e32 == 0.0:
        return "round-off"
    R = e21 / e32
    if abs(R) >= 1.0:
        return "divergent"
    return "monotone" if R > 0.0 else "oscillatory"


def safety_factor(kind: str, order: float, formal: float) -> float:
    """Roache's factor of safety for a study of class `kind` with observed order `order`:
    1.25 where the refinements converge monotonically at an order within `ORDER_BAND` of
    the formal one `formal` (or are converged to round-off), 3 otherwise [4]."""
    if kind == "round-off":
        return SAFETY_CONFIRMED
    near = kind == "monotone" and math.isfinite(order) and \
        abs(order - formal) <= ORDER_BAND * formal
    return SAFETY_CONFIRMED if near else SAFETY_UNCONFIRMED


def discretisation_uncertainty(values, formal: float, default: int, ratio: float = 2.0
                               ) -> dict:
    """The numerical uncertainty [-] of the run values[default] among three or more
    solutions fine to coarse by `ratio`, as the GCI's standard gives it [3, 4]: the class,
    the observed order, the factor of safety and the uncertainty, the first three from the
    three finest solutions (a coarser one may lie outside the asymptotic range that a
    finer one reaches). Monotone near the formal order: Roache's GCI with the observed
    order and 1.25; monotone elsewhere: the GCI with the formal order and 3 (an observed
    order far above it would shrink the estimate); round-off: the GCI at the formal order
    and 1.25 (each GCI of values[default] against the next finer one); oscillatory or
    divergent: 3 times half the range of the values down to values[default] (Stern et al.
    2001), since no order exists."""
    finest = values[:3]
    kind = convergence_kind(*finest)
    order = observed_order(*finest, ratio=ratio)
    safety = safety_factor(kind, order, formal)
    if kind in ("oscillatory", "divergent"):
        error = oscillatory_uncertainty(values[:max(3, default + 1)], values[default], safety)
    else:
        p = order if safety == SAFETY_CONFIRMED and kind == "monotone" else formal
        error = gci_coarse(values[default - 1], values[default], ratio, p, safety)
    return {"convergence_class": kind, "observed_order": order, "safety_factor": safety,
            "uncertainty": error}


def oscillatory_uncertainty(values, reference: float, safety: float = SAFETY_CONFIRMED
                            ) -> float:
    """Uncertainty [-] of a solution whose refinements oscillate: F_s times half the range
    of the three values (Stern et al. 2001, "oscillatory convergence"), relative to
    `reference`. No order can be observed, so Roache's GCI does not apply."""
    if reference == 0.0:
        return float("nan")
    return safety * 0.5 * (max(values) - min(values)) / abs(reference)


def event_convergence(fine: list[float], medium: list[float], coarse: list[float],
                      until: float) -> tuple[float, float, int]:
    """How the switching instants [s] of three runs refined by a ratio of 2 converge, over
    the events of the finest run up to `until` [s]: (the median observed order of the
    event times, the largest shift between the two coarsest runs [s], the number of
    events). The order is NaN where the runs do not have the same number of events up
    there, or no event moves."""
    n = sum(1 for t in fine if t <= until)
    if n == 0 or min(len(medium), len(coarse)) < n:
        return float("nan"), float("nan"), n
    e21 = np.abs(np.subtract(medium[:n], fine[:n]))
    e32 = np.abs(np.subtract(coarse[:n], medium[:n]))
    moved = (e21 > 0.0) & (e32 > 0.0)
    order = float(np.median(np.log2(e32[moved] / e21[moved]))) if moved.any() \
        else float("nan")
    return order, float(np.max(e32)), n


def _order_or_theoretical(order: float) -> float:
    """The observed order, or 2 (Newmark, Hermite elements) where it is not defined."""
    return order if math.isfinite(order) and order > 0 else 2.0


def agreement_horizon(a, b, tolerance: float) -> float:
    """The time [s] up to which two responses' event sequences match one to one
    (`bridge.contract.events_horizon`: same kind and side in order, each start within
    `tolerance` [s]), the end of the shorter record if nothing breaks the match."""
    return events_horizon(a.events, b.events, tolerance, min(a.time[-1], b.time[-1]))


def agreed_window(a, b, dt: float) -> tuple[float, np.ndarray, bool]:
    """The agreement horizon of two responses on one output grid of step dt [s] (events
    within a step), the mask of the output times up to it, and whether it is the whole
    history: what a comparison gates its peaks on."""
    horizon = agreement_horizon(a, b, tolerance=dt)
    end = float(min(a.time[-1], b.time[-1]))
    return horizon, a.time <= horizon + 0.5 * dt, bool(horizon >= end - 0.5 * dt)


def same_time(ta: float, tb: float, dt: float) -> bool:
    """Whether two event times [s] agree within dt: both NaN (neither has the event) or
    within dt of each other."""
    return bool(np.isnan(ta) and np.isnan(tb) or abs(tb - ta) <= dt)
