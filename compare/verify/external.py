"""A user's own finite-element results against a workbench solver on the same bridge and
motion, with the Table 1 metrics: per quantity the peak difference, the history error and
the Sprague-Geers magnitude, phase and combined metrics; the separations matched one to
one within an output step, up to the agreement horizon. A row's verdict is the worse of its
signed peak difference's (the largest and the smallest values apart, so that a history
with its sign flipped cannot read exact) and its history error's up to the agreement
horizon (away from the switching instants, one and a half output steps either side, where a
quantity that jumps at a switch would count the instant's timing as an amplitude error), at
the verify levels (exact 1 %, acceptable 5 %).

Both are compared on the user's output times (the solver's histories interpolated there
where its grid differs, exact where it is the same), and the peaks are those of these
samples on both sides: a peak the solver located between its samples would otherwise
count the user's sampling as a model difference. A multi-span model's results compare
column by column per interior support (`girder_y_2`, ...), its separations bearing by
bearing.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from bridge import Response
from bridge.contract import events_horizon
from bridge.results import DIMENSIONS, quantity

from . import gates, metrics

#: report units per dimension: (name, factor from SI)
REPORT_UNITS = {"length": ("mm", 1e3), "force": ("MN", 1e-6), "moment": ("MN m", 1e-6)}


@dataclass(frozen=True)
class ExternalResult:
    """rows : one per quantity compared (`compare`'s columns); horizon : the time [s] up
    to which the separations match one to one; separations : (the file's, the solver's)
    counts, or None without a contact force; end : the last time compared [s]; zero :
    the quantities the file gives that are zero throughout on both sides (not compared)."""

    rows: pd.DataFrame
    horizon: float
    separations: tuple[int, int] | None
    end: float
    reference_solver: str
    zero: tuple[str, ...] = ()


def on_times(response: Response, column: str, times: np.ndarray) -> np.ndarray:
    """`column` of `response` at `times` [s]: its own samples where they are the same
    times, linear between them otherwise."""
    t = response.time
    values = response.frame[column].to_numpy(dtype=float)
    if t.size == times.size and np.array_equal(t, times):
        return values
    return np.interp(times, t, values)


def compare(given: Response, reference: Response) -> ExternalResult:
    """The user's results `given` against the solver's `reference` (module docstring).
    Results whose columns are of another bridge than the reference's (a three-span file
    against the two-span bridge, or the other way) are refused naming both."""
    given_columns = [c for c in given.frame.columns if quantity(c)
                     and not np.all(np.isnan(given.frame[c].to_numpy(dtype=float)))]
    foreign = [c for c in given_columns if c not in reference.frame.columns]
    if foreign:
        shape = (f"a bridge of {len(given.piers) + 1} spans" if given.multi_span
                 else "the two-span bridge")
        there = (f"{len(reference.piers) + 1} spans" if reference.multi_span else "two spans")
        raise ValueError(f"the results' columns {', '.join(foreign[:4])} are of {shape}, the "
                         f"bridge compared with has {there}: give the bridge they are of "
                         "(--bridge FILE)")
    motion_end = float(reference.time[-1])
    if given.time[-1] > 1.5 * motion_end:
        raise ValueError(
            f"{given.meta.get('source', 'the results')}: its times run to {given.time[-1]:g}, "
            f"the motion to {motion_end:g} s: times in seconds are expected (a header "
            "'time [ms]' says milliseconds)")
    end = float(min(given.time[-1], motion_end))
    keep = given.time <= end + 1e-12
    times = given.time[keep]
    if times.size < 2:
        raise ValueError(f"{given.meta.get('source', 'the results')}: fewer than two of its "
                         f"times lie within the motion's {motion_end:g} s")
    dt = float(np.median(np.diff(times)))
    separations = None
    horizon = end
    forces = [c for c in given.frame.columns if quantity(c) == "contact_force"]
    if not all(np.all(np.isnan(given.frame[c].to_numpy(dtype=float))) for c in forces):
        bearing = [[e for e in r.events if e.kind in ("separation", "recontact")
                    and e.time <= end] for r in (given, reference)]
        separations = tuple(sum(e.kind == "separation" for e in side) for side in bearing)
        horizon = events_horizon(bearing[0], bearing[1], dt, end)
    # the histories are compared where the bounce sequences are the same one: up to the
    # horizon (a chaotic bounce's later landings differ in any two models), and away from
    # the switching instants, where a quantity that jumps at a switch (the bearing force
    # as the bearing decouples) would count a timing difference far below the output step
    # as an amplitude error; the instants are compared as the separations
    matched = times <= horizon + 0.5 * dt
    for ev in (*given.events, *reference.events):
        matched &= np.abs(times - ev.time) > 1.5 * dt
    rows, zero = [], []
    for column in [c for c in given.frame.columns if quantity(c)]:
        mine = given.frame[column].to_numpy(dtype=float)[keep]
        if np.all(np.isnan(mine)):
            continue
        theirs = on_times(reference, column, times)
        if metrics.peak(mine) == 0.0 and metrics.peak(theirs) == 0.0:
            zero.append(column)
            continue
        rows.append(_row(column, mine, theirs, reference.solver, matched,
                         float(times[matched][-1])))
    return ExternalResult(pd.DataFrame(rows), float(horizon), separations, end,
                          reference.solver, tuple(zero))


def _row(column: str, mine: np.ndarray, theirs: np.ndarray, solver: str,
         matched: np.ndarray, to_s: float) -> dict:
    """One quantity's row: peaks in report units, the signed peak difference, the history
    error over the `matched` samples (up to `to_s` [s]), the Sprague-Geers metrics, and the
    worse of the two verdicts."""
    unit, factor = REPORT_UNITS[DIMENSIONS[quantity(column)]]
    difference = metrics.signed_difference_pct((np.min(theirs), np.max(theirs)),
                                               (np.min(mine), np.max(mine)))
    history = 100.0 * metrics.max_norm_error(theirs[matched], mine[matched])
    magnitude, phase, combined = metrics.sprague_geers(theirs, mine)
    verdicts = [metrics.verdict(d, gates.EXACT_PCT, gates.ACCEPTABLE_PCT)
                for d in (difference, history)]
    return {"quantity": column, "unit": unit,
            "peak_given": factor * metrics.peak(mine),
            f"peak_{solver}": factor * metrics.peak(theirs),
            "max_given": factor * float(np.max(mine)),
            f"max_{solver}": factor * float(np.max(theirs)),
            "min_given": factor * float(np.min(mine)),
            f"min_{solver}": factor * float(np.min(theirs)),
            "peak_difference_pct": difference,
            "history_error_pct": history, "history_to_s": to_s,
            "sg_magnitude": magnitude, "sg_phase": phase, "sg_combined": combined,
            "verdict": _worse(*verdicts)}


#: the verdicts from best to worst
_ORDER = ("exact", "acceptable", "n/a", "unresolved", "not acceptable")


def _worse(a: str, b: str) -> str:
    """The worse of two verdicts (`metrics.verdict`)."""
    return max(a, b, key=_ORDER.index)


def failures(result: ExternalResult) -> list[str]:
    """One sentence per row whose verdict is not "exact" or "acceptable" (empty when the
    results pass)."""
    return [f"{r.quantity}: {r.verdict} (peak difference {r.peak_difference_pct:+.3g} %, "
            f"history error {r.history_error_pct:.3g} % to t = {r.history_to_s:g} s; levels "
            f"{gates.EXACT_PCT:g} % and {gates.ACCEPTABLE_PCT:g} %)"
            for r in result.rows.itertuples() if r.verdict not in ("exact", "acceptable")]
