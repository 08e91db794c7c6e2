"""What the error budget says about the paper's gaps, judged from its rows.

The budget rebuilds the OpenSees model the paper's way (`compare.verify.table1`: its
damping, its linear vertical spring) and changes one choice at a time. `judge` reads the
pier-top rows of those variants into a `BudgetFindings`: the paper-style gaps, how far
each single choice moves the peaks and the histories, and which choice explains most of
the gap (`gates.EXPLAINS_FRACTION`); the girder and bearing rows likewise; and how much
damping every OpenSees mode moves the T = 0.2 s rows. `compare.render.report` words it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from compare.audit import paper
from compare.verify import gates


@dataclass(frozen=True)
class BudgetFindings:
    """periods_s, gaps_pct : the paper-style pier-top differences per period [s, %];
    published_pct : the paper's own Table 1 errors [%]; gap_pct : the largest |gap|;
    damping_pct : the most the damping choice alone moves the pier-top peaks [%];
    linear_peak_pct, linear_history_pct : the same of the vertical model's choice for the
    peaks and the histories [%]; moves : per quantity (girder, bearing) the vertical
    model's largest peak move and where; peak_before_separation : at T = 0.2 s the
    pier-top peak precedes the first separation while the histories move far more than the
    peak; dominant : "damping", "vertical model" or "together" (neither alone moves the
    peaks by `gates.EXPLAINS_FRACTION` of the gap); girder : the girder and bearing rows'
    largest move per choice and which is larger (None without those rows); all_modes : the
    moves of damping every OpenSees mode at T = 0.2 s (None without that variant)."""

    periods_s: list
    gaps_pct: list
    published_pct: list
    gap_pct: float
    damping_pct: float
    linear_peak_pct: float
    linear_history_pct: float
    moves: list
    peak_before_separation: bool
    dominant: str
    girder: dict | None
    all_modes: dict | None


def peak_before_separation(resp, column: str) -> bool | None:
    """Whether the peak of `column` comes before the first separation (None: no separation)."""
    first = resp.first_event("separation")
    if math.isnan(first):
        return None
    values = np.abs(resp.frame[column].to_numpy())
    return bool(resp.time[int(np.argmax(values))] < first)


def _pier(budget: pd.DataFrame, name: str) -> pd.DataFrame:
    return budget[(budget.study == name) & (budget.quantity == "pier top")]


def _largest_moves(rows: pd.DataFrame) -> list[dict]:
    """The largest |difference| per quantity (girder, bearing) of some budget rows, and
    where."""
    out = []
    for label in ("girder at x = 0", "bearing"):
        of = rows[rows.quantity == label]
        if of.empty:
            continue
        worst = of.loc[of.difference_pct.abs().idxmax()]
        out.append({"quantity": label, "difference_pct": worst.difference_pct,
                    "period_s": worst.period_s, "analytic_mm": worst.analytic_mm,
                    "opensees_mm": worst.opensees_mm})
    return out


def _girder(budget: pd.DataFrame) -> dict | None:
    """Which single choice moves the girder and bearing peaks more, from their rows."""
    def largest(name):
        rows = budget[(budget.study == name) & (budget.quantity != "pier top")]
        return rows.difference_pct.abs().max() if not rows.empty else float("nan")
    linear, damping = largest("paper_fe_linear"), largest("paper_fe_dashpot")
    if not (math.isfinite(linear) and math.isfinite(damping)):
        return None
    return {"vertical_model_pct": linear, "damping_pct": damping,
            "both_small": max(linear, damping) <= gates.EXACT_PCT,
            "larger": "vertical model" if linear > damping else "damping"}


def _all_modes(budget: pd.DataFrame, responses: dict) -> dict | None:
    """How much damping every OpenSees mode moves the rows at T = 0.2 s, against the
    matched (40-mode) OpenSees run."""
    variant = budget[budget.study == "fe_all_modes"]
    if variant.empty or ("fixed", 0.2) not in responses:
        return None
    matched = responses[("fixed", 0.2)][1]
    moves = []
    for row in variant.itertuples():
        base = 1e3 * matched.peak(row.column)
        moves.append({"quantity": row.quantity, "matched_mm": base,
                      "all_modes_mm": row.opensees_mm,
                      "difference_pct": 100.0 * (row.opensees_mm / base - 1)})
    bearing = next(m for m in moves if m["quantity"] == "bearing")
    largest = max(moves, key=lambda m: abs(m["difference_pct"]))
    return {"moves": moves, "bearing_pct": abs(bearing["difference_pct"]),
            "largest": largest["quantity"]}


def judge(budget: pd.DataFrame, responses: dict) -> BudgetFindings:
    """The budget's findings from its rows (`BudgetFindings`); `responses` the matched
    Table 1 runs, (study, period) -> (analytic, OpenSees)."""
    style = _pier(budget, "paper_fe")
    gap = style.difference_pct.abs().max()
    damping = _pier(budget, "paper_fe_dashpot").difference_pct.abs().max()
    linear = _pier(budget, "paper_fe_linear")
    linear_peak, linear_history = linear.difference_pct.abs().max(), linear.history_error_pct.max()
    an, _ = responses.get(("fixed", 0.2), (None, None))
    before = bool(an is not None and peak_before_separation(an, "pier_top_y")
                  and linear_history > 10 * linear_peak)
    explains = gates.EXPLAINS_FRACTION * gap
    if damping >= explains and damping > linear_peak:
        dominant = "damping"
    elif linear_peak >= explains:
        dominant = "vertical model"
    else:
        dominant = "together"
    return BudgetFindings(
        list(style.period_s), list(style.difference_pct),
        [v["error_pct"] for v in paper.TABLE1.values()], gap, damping, linear_peak,
        linear_history, _largest_moves(budget[budget.study == "paper_fe_linear"]), before,
        dominant, _girder(budget), _all_modes(budget, responses))
