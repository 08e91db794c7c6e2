"""The bearings' vertical contact force, gated: what the girder's landings press into each
bearing, which the displacement rows of Table 1 do not see.

Per study, period and bearing (every pier's, and the abutments' where the girder rests on
bearings there), two numbers of each solver over the row's window (up to the agreement
horizon of every bearing's switches, as the displacement rows): the peak compression
(located between samples, `Response.maximum`) and the impulse of each landing, the
contact force's integral over each contact phase that a landing starts and a separation
ends (Eq 1's force while the bearing is closed). The phases are the analytic solver's
(its landing and separation instants, located on the exact solution) and both solvers'
forces are integrated over the same phases on the shared output grid, so that a landing
is compared with the same landing; its difference is taken relative to the largest
analytic landing impulse, as a grazing landing's impulse near zero would make any
relative difference large. The row's verdict (`metrics.verdict`) takes the larger of the
two differences against `gates.CONTACT_FORCE_TOLERANCE_PCT`.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from bridge import Response

from compare.verify import gates, metrics


def bearings(layout) -> list[tuple[int, str, str]]:
    """(support, contact-force column, label) of every bearing of a response's `layout`,
    along the bridge; the label names the support where there is more than one."""
    supports = layout.supports
    return [(j, layout.column("contact_force", j),
             "contact force" if len(supports) == 1 else
             (f"contact force, abutment {j}" if j in layout.abutments
              else f"contact force {j}"))
            for j in supports]


def contact_phases(response: Response, support: int, until: float) -> list[tuple[float, float]]:
    """(landing, next separation) instants [s] of each contact phase of `support`'s bearing
    that ends by `until` [s]."""
    separations = response.event_times("separation", support)
    phases = []
    for landing in response.event_times("recontact", support):
        ends = [t for t in separations if t > landing]
        if ends and ends[0] <= until:
            phases.append((landing, ends[0]))
    return phases


def impulses(response: Response, column: str, phases) -> np.ndarray:
    """The integral of `column` [N] over each (start, end) of `phases` [N s], by the
    trapezoid rule on the output samples inside it."""
    t, force = response.time, response.frame[column].to_numpy()
    out = []
    for start, end in phases:
        inside = (t >= start) & (t <= end)
        out.append(float(np.trapezoid(force[inside], t[inside])) if inside.sum() > 1 else 0.0)
    return np.array(out)


def rows(study, period: float, an: Response, fe: Response,
         exact_pct: float = gates.EXACT_PCT, acceptable_pct: float = gates.ACCEPTABLE_PCT
         ) -> list[dict]:
    """The contact-force rows of one period (`study` a `table1.Study`), forces in MN and
    impulses in kN s."""
    dt = float(an.meta["options"]["dt"])
    horizon, _, whole = metrics.agreed_window(an, fe, dt)
    end = float(min(an.time[-1], fe.time[-1]))
    until = end if whole else horizon
    level = min(gates.CONTACT_FORCE_TOLERANCE_PCT, acceptable_pct)
    out = []
    for support, column, label in bearings(an.layout):
        peak_an = an.extremes(column, until=until)[1]
        peak_fe = fe.extremes(column, until=until)[1]
        diff = metrics.relative_pct(peak_an, peak_fe)
        phases = contact_phases(an, support, until)
        mine, theirs = impulses(an, column, phases), impulses(fe, column, phases)
        if phases and np.max(np.abs(mine)) > 0.0:
            scale = float(np.max(np.abs(mine)))
            worst = int(np.argmax(np.abs(theirs - mine)))
            impulse_diff = 100.0 * float(theirs[worst] - mine[worst]) / scale
        else:
            scale, worst, impulse_diff = float("nan"), -1, float("nan")
        gated = metrics.gated_difference_pct(diff, impulse_diff)
        out.append({
            "study": study.name, "period_s": period, "support": support, "column": column,
            "quantity": label, "analytic_MN": 1e-6 * peak_an, "opensees_MN": 1e-6 * peak_fe,
            "difference_pct": diff, "landings": len(phases),
            "largest_impulse_analytic_kNs": 1e-3 * scale,
            "worst_landing": worst + 1 if worst >= 0 else float("nan"),
            "impulse_difference_pct": impulse_diff, "gated_difference_pct": gated,
            "compared_to_s": until, "whole_history": whole,
            "tolerance_pct": level, "within_tolerance": bool(abs(gated) <= level),
            "verdict": metrics.verdict(gated, exact_pct, level)})
    return out


def table(studies, responses: dict, **levels) -> pd.DataFrame:
    """The contact-force rows of every study and period, from responses keyed
    (study name, period) -> (analytic, OpenSees); `levels` as `rows` takes them."""
    return pd.DataFrame([row for study in studies for period in study.periods
                         for row in rows(study, period, *responses[(study.name, period)],
                                         **levels)])
