"""Every tolerance of the verify gate and every threshold of a study verdict, named, in one
place (as pvlib keeps its coefficients as named data). The report states them from here, so
a page never repeats a number that the gate does not use.
"""
from __future__ import annotations

import pandas as pd

# ---- the verify gate (Table 1 rows, the pulse row, the shear-key rows) -------------------
#: largest |peak difference| [%] of a matched Table 1 row, per quantity
PEAK_TOLERANCE_PCT = {"pier_top_y": 2.0, "girder_y": 5.0, "bearing_y": 5.0}
#: the same with the vertical excitation off (the contact state throughout: linear)
CONTACT_TOLERANCE_PCT = {"pier_top_y": 1.0, "girder_y": 1.0, "bearing_y": 1.0}
#: the same for the near-fault pulse record
PULSE_TOLERANCE_PCT = {"pier_top_y": 2.0, "girder_y": 2.0, "bearing_y": 2.0}
#: largest |peak collision force difference| [%] of a shear-key row
KEY_FORCE_TOLERANCE_PCT = 5.0
#: largest |difference| [%] of a bearing's peak contact force and of its landings' impulses
#: (`compare.verify.contact`): a force of short landings, as the key force
CONTACT_FORCE_TOLERANCE_PCT = 5.0
#: verdict levels of a difference [%]: "exact" (the solvers' own numerical error) and
#: "acceptable" (CSI-style); `python -m compare verify --exact --acceptable` overrides them
EXACT_PCT = 1.0
ACCEPTABLE_PCT = 5.0
#: a Table 1 row is converged when each OpenSees discretisation error estimate (time step,
#: mesh; `compare.verify.convergence`) is at most this share of the "exact" level, so that an
#: "exact" verdict is not within the discretisation's own error [-]
CONVERGED_SHARE = 0.5
#: that limit [%]
CONVERGED_PCT = CONVERGED_SHARE * EXACT_PCT

# ---- verdicts of the paper's claims (compare.studies.judge) ------------------------------------
#: a number "agrees" within this relative difference of the paper's
RELATIVE_AGREES = 0.10
#: a collision force "agrees" within this relative difference (Fig 13: one force peak of a
#: short impact, more sensitive to the unstated gap and cushion than a displacement)
FORCE_RELATIVE_AGREES = 0.20
#: a peak period agrees within one step of the period grids [s], partly within two
PERIOD_AGREES_S = 0.025
PERIOD_PARTLY_S = 0.05
#: a span agrees within one step of the span grid [m]
SPAN_AGREES_M = 2.5
#: an amplitude agrees within one step of the amplitude grid [g]
AMPLITUDE_AGREES_G = 0.05
#: slack on the bounds of the paper's d_max band (Fig 8) [-]
BAND_SLACK = 0.05
#: a ratio above this counts as an amplification by the vertical motion [-]
AMPLIFIED = 1.2
#: a max / min ratio below this is "an effect, but not a large one" [-]
SMALL_EFFECT = 1.5
#: the fraction of the points that makes a trend hold "partly" [-]
MOSTLY = 0.7
#: a value below this fraction of the largest is "small" (Fig 14) [-]
SMALL_FRACTION = 0.5

# ---- what the report concludes from the error budget -------------------------------------
#: the damping choice "explains" the paper's gaps when it moves the pier-top peaks by at
#: least this fraction of the paper-style variant's largest gap [-]
EXPLAINS_FRACTION = 0.5


def check_levels(exact_pct: float, acceptable_pct: float) -> None:
    """The verdict levels must be numbers with 0 < exact <= acceptable [%]."""
    for name, value in (("exact", exact_pct), ("acceptable", acceptable_pct)):
        if not isinstance(value, (int, float)) or not value > 0 or value == float("inf"):
            raise ValueError(f"--{name} must be a positive number of per cent, got {value!r}")
    if exact_pct > acceptable_pct:
        raise ValueError(f"--exact {exact_pct:g} % must not exceed --acceptable "
                         f"{acceptable_pct:g} %")


def verdict(ok: bool, partly: bool = False) -> str:
    """A claim's verdict: "agrees", "partly" or "differs"."""
    return "agrees" if ok else ("partly" if partly else "differs")


# ---- the gate's verdict, one sentence per failed check --------------------------------------
def _failed(df: pd.DataFrame, where, checks) -> list[str]:
    """For each row of `df`, `where(row): say(row)` for each (flag, say) of `checks` whose
    column `flag` is False."""
    return [f"{where(r)}: {say(r)}" for _, r in df.iterrows() for flag, say in checks
            if not r[flag]]


def row_failures(gated: pd.DataFrame) -> list[str]:
    """One sentence per failed check of the Table 1 rows (empty when all pass). A row fails
    where its verdict (`compare.verify.metrics.verdict`) is "not acceptable" (`within_tolerance`
    is its test) or "unresolved" (the solvers' own numerical error exceeds the row's
    tolerance, so no agreement was shown), or where its first separations part."""
    unresolved = [v == "unresolved" for v in gated["verdict"]] if "verdict" in gated \
        else [False] * len(gated)
    causes = (list(gated["unresolved_cause"]) if "unresolved_cause" in gated
              else [""] * len(gated))
    # an unresolved row gets that sentence alone: its difference shows nothing either way
    gated = gated.assign(resolved=[not u for u in unresolved],
                         within=[bool(w) or u for w, u in zip(gated["within_tolerance"],
                                                              unresolved)],
                         cause=causes)
    return _failed(gated, lambda r: f"{r['study']}, T = {r['period_s']:g} s, {r['quantity']}", (
        ("within", lambda r: f"not acceptable: peak difference {r['difference_pct']:+.2f} %, "
                             f"signed {r['signed_difference_pct']:+.2f} % (tolerance "
                             f"{r['tolerance_pct']:g} %)"),
        ("resolved", lambda r: f"unresolved: {r['cause']}" if r["cause"] else
         f"unresolved: the solvers' numerical error estimate "
         f"{r['numerical_error_pct']:.2f} % exceeds the tolerance "
         f"{r['tolerance_pct']:g} % (OpenSees converged: {r['convergence']})"),
        ("first_separation_within_step",
         lambda r: f"{r['separations_analytic']:.0f} analytic against "
                   f"{r['separations_opensees']:.0f} OpenSees separations, first-separation "
                   f"time difference {r['first_separation_difference_s']:.3g} s (more than "
                   "one output step, or one solver alone separates)")))


def failures(gated: pd.DataFrame, keys: pd.DataFrame,
             contact: pd.DataFrame | None = None) -> list[str]:
    """One sentence per failed check of the verify gate: the Table 1 rows, the
    contact-force rows, then the shear-key rows; empty when it passes."""
    return row_failures(gated) + contact_failures(contact) + key_failures(keys)


def statistics_failures(df: pd.DataFrame) -> list[str]:
    """One sentence per statistic of a chaotic case (`compare.verify.chaos`) whose OpenSees
    value lies outside the analytic ensemble's range after the horizon."""
    if df.empty:
        return []
    return _failed(df, lambda r: f"{r['study']}, T = {r['period_s']:g} s, bearing "
                                 f"{r['support']:.0f}", (
        ("within", lambda r: f"after {r['from_s']:.3f} s OpenSees' {r['statistic']} "
                             f"{r['opensees']:.4g} lies outside the analytic ensemble's range "
                             f"[{r['ensemble_low']:.4g}, {r['ensemble_high']:.4g}]"),))


def contact_failures(df: pd.DataFrame | None) -> list[str]:
    """One sentence per contact-force row (`compare.verify.contact`) that is not within
    its tolerance: its peak compression's and its worst landing impulse's differences."""
    if df is None or df.empty:
        return []
    return _failed(df, lambda r: f"{r['study']}, T = {r['period_s']:g} s, {r['quantity']}", (
        ("within_tolerance",
         lambda r: f"not acceptable: peak contact force difference "
                   f"{r['difference_pct']:+.2f} %, worst landing impulse difference "
                   f"{r['impulse_difference_pct']:+.2f} % (landing {r['worst_landing']:.0f} "
                   f"of {r['landings']:.0f}; tolerance {r['tolerance_pct']:g} %)"),))


def key_failures(df: pd.DataFrame) -> list[str]:
    """The shear-key gate, one sentence per failed check: the same number of collisions,
    peak collision forces within `KEY_FORCE_TOLERANCE_PCT`, the first collision's start
    within one output step. Later starts are reported, not gated: after tens of separations
    the two solvers' small differences move the late impacts by a few steps (the report
    shows how many stay within one)."""
    return _failed(df, lambda r: f"shear keys, T = {r['period_s']:g} s, V/H = {r['vh']:g}"
                   + (f", support {int(r['support'])}" if "support" in r else ""), (
        ("force_within_tolerance",
         lambda r: f"peak collision force difference {r['force_difference_pct']:+.2f} % "
                   f"(tolerance {KEY_FORCE_TOLERANCE_PCT:g} %)"),
        ("first_impact_within_step",
         lambda r: f"{r['collisions_analytic']} analytic against {r['collisions_opensees']} "
                   f"OpenSees collisions, first start {r['first_impact_analytic_s']:.6f} s "
                   f"against {r['first_impact_opensees_s']:.6f} s")))
