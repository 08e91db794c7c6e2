"""The paper's Table 1 regenerated: peak horizontal displacements, analytic vs OpenSees.

One row per excitation period and response quantity. The analytic result is the reference,
as in the paper: difference = 100 (OpenSees / analytic - 1) [%].

Studies that gate `make verify` use the matched options of both solvers (same physics);
the error-budget studies rebuild the OpenSees model the paper's way (paper §4: a linear
vertical spring, a Kelvin-Voigt bearing with 2 % viscous damping, no decoupling) to see
how much of the paper's 4-9 % gaps such choices explain.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd

from bridge import Bridge, GroundMotion, Response, checks

from compare.audit import paper
from compare.run.cases import Case, paired
from compare.verify import gates, metrics

PERIODS_S = (0.1, 0.2, 0.4)
#: what a study's peaks are taken over (`Study.window`)
WINDOWS = ("horizon", "whole")
QUANTITIES = {"pier_top_y": "pier top", "girder_y": "girder at x = 0", "bearing_y": "bearing"}


@dataclass(frozen=True)
class Study:
    """One Table 1 study: the excitation and the solver options of both sides.

    vh : V/H ratio of the vertical excitation, or "dynamic" (Eq 29); 0 switches it off
    bridge_changes : parameters the study changes on the bridge it is given (`Bridge.replace`)
    tolerance_pct : largest |peak difference| counted as agreement, per quantity [%]
    gate : whether a row out of tolerance makes `make verify` fail
    window : what the peaks are taken over. "horizon": up to the two solvers' agreement
        horizon (`metrics.agreed_window`), for studies whose two sides model the same
        switching, so that a chaotic bounce sequence is compared only while it is the same
        sequence; "whole": the whole history, for studies that compare different physics on
        purpose (the error budget), whose event sequences part by design and whose horizon
        would cut the very difference they measure.
    """

    name: str
    title: str
    vh: float | str
    analytic_options: dict = field(default_factory=dict)
    fem_options: dict = field(default_factory=dict)
    tolerance_pct: dict = field(default_factory=lambda: dict(gates.PEAK_TOLERANCE_PCT))
    gate: bool = True
    periods: tuple[float, ...] = PERIODS_S
    note: str = ""
    pulse: dict | None = None
    bridge_changes: dict = field(default_factory=dict)
    window: str = "horizon"

    def __post_init__(self) -> None:
        checks.choice("Study", "window", self.window, WINDOWS)

    def motion(self, period: float) -> GroundMotion:
        """The excitation of one row: harmonic of period T, or a pulse of period T_p [s]."""
        if self.pulse is not None:
            return GroundMotion.pulse(period, vh=self.vh, **self.pulse)
        return GroundMotion.harmonic(period, vh=self.vh)

    def cases(self, bridge: Bridge, period: float) -> tuple[Case, Case]:
        """The (analytic, OpenSees) cases of one row, on one output grid."""
        if self.bridge_changes:
            bridge = bridge.replace(**self.bridge_changes)
        an, fe = paired(bridge, self.motion(period), {"analytic": self.analytic_options,
                                                      "opensees": self.fem_options})
        return an, fe


MATCHED = dict(switching="full", damping="modal")
FIXED = Study("fixed", "V/H = 0.65 (the paper's Table 1 excitation), matched models", 0.65,
              MATCHED, MATCHED)
DYNAMIC = Study("dynamic", "Dynamic V/H of Eq 29, matched models", "dynamic", MATCHED, MATCHED)
CONTACT = Study("contact", "Vertical excitation off: contact state throughout", 0.0,
                dict(switching="none"), dict(switching="none"),
                tolerance_pct=dict(gates.CONTACT_TOLERANCE_PCT))
PAPER_STYLE = Study(
    "paper_fe", "Error budget: OpenSees built the paper's way (V/H = 0.65)", 0.65, MATCHED,
    dict(switching="none", damping="dashpot"), gate=False, window="whole",
    note="OpenSees: linear vertical spring (no uplift), bearing dashpot as the only damping, "
         "no horizontal decoupling; analytic: matched (full switching, modal damping).")
LINEAR_ONLY = Study(
    "paper_fe_linear", "Error budget: linear vertical spring and no decoupling only", 0.65,
    MATCHED, dict(switching="none", damping="modal"), gate=False, window="whole",
    note="OpenSees: linear vertical spring, no decoupling, modal damping as the analytic side.")
DASHPOT_ONLY = Study(
    "paper_fe_dashpot", "Error budget: bearing dashpot instead of modal damping only", 0.65,
    MATCHED, dict(switching="full", damping="dashpot"), gate=False, window="whole",
    note="OpenSees: switching as the analytic side, but the bearing dashpot as its only damping.")

ALL_MODES = Study(
    "fe_all_modes", "Error budget: OpenSees damps every horizontal mode, not its first 40 only",
    0.65, MATCHED, {**MATCHED, "modal_count": "all"}, gate=False, window="whole", periods=(0.2,),
    note="OpenSees: zeta on every Y-dominant mode of the current state instead of those among "
         "its 40 lowest; the analytic side damps every mode it has (5 exact modes per member "
         "and the static shapes). At T = 0.2 s, where the landings excite the high modes.")

PULSE = Study(
    "pulse", "Near-fault velocity pulse (Mavroeidis-Papageorgiou), matched models", 0.65,
    MATCHED, MATCHED, periods=(0.25,), pulse=dict(peak_velocity=0.25, gamma=2.0),
    tolerance_pct=dict(gates.PULSE_TOLERANCE_PCT),
    note="T is the pulse period T_p; peak velocity 0.25 m/s (PGA 5.7 m/s2), gamma = 2, "
         "nu = 0, centred at 0.6 s, vertical = 0.65 x horizontal; a record sampled at 1 ms, "
         "linear between samples in both solvers.")

VERTICAL_DAMPED = Study(
    "vertical_damped", "Vertical modes damped (V/H = 0.65), matched models", 0.65, MATCHED,
    MATCHED, periods=(0.2,), bridge_changes=dict(vertical_damping_ratio=0.02),
    note="Both solvers damp the vertical modes of the current contact state by 2 % "
         "(`vertical_damping_ratio = 0.02`; the paper's reading, and every other row, has "
         "none). At T = 0.2 s, where the undamped girder bounces most.")

GATED = (FIXED, DYNAMIC, CONTACT, PULSE, VERTICAL_DAMPED)
BUDGET = (PAPER_STYLE, LINEAR_ONLY, DASHPOT_ONLY, ALL_MODES)


#: the label of a quantity's rows at a support, where a page has several piers (on one
#: pier, `QUANTITIES`: the paper's wording)
SUPPORT_LABELS = {"pier_top_y": "pier top", "girder_y": "girder", "bearing_y": "bearing"}


def gated_columns(layout) -> list[tuple[int, str, str, str]]:
    """(support, column, quantity, label) of every gated row of a response's `layout`
    (`bridge.columns.Layout`), along the bridge: at each pier the pier top, the girder and
    the bearing; at an abutment on bearings the girder end's displacement, which is its
    bearing's deformation (the ground under it), under the girder's tolerance. Labels
    carry the support where there is more than one pier ("pier top 2"); on one pier they
    are the paper's ("pier top", "girder at x = 0")."""
    numbered = len(layout.piers) > 1
    out = [(j, layout.column(q, j), q, f"{SUPPORT_LABELS[q]} {j}" if numbered else label)
           for j in layout.piers for q, label in QUANTITIES.items()]
    ends = [(j, layout.column("girder_y", j), "girder_y", f"girder end {j}")
            for j in layout.abutments]
    return sorted(out + ends, key=lambda row: row[0])


def rows(study: Study, period: float, an: Response, fe: Response,
         exact_pct: float = gates.EXACT_PCT, acceptable_pct: float = gates.ACCEPTABLE_PCT,
         paper_values: bool = False) -> list[dict]:
    """Table rows of one period, per support and quantity (`gated_columns`), displacements
    in mm. The peaks are taken over the study's `window` (up to the solvers' agreement
    horizon of every bearing's switches, or the whole history); the history metrics over
    the whole history; the separations and first separations are the row's support's
    bearing's. One rule decides a row (`metrics.verdict`) on the larger of the peak
    |value|'s difference (Table 1's number, `difference_pct`) and the signed one (the
    largest and the smallest values apart, `signed_difference_pct`), so that a history of
    the wrong sign cannot read exact: its acceptable level is the study's tolerance capped
    by `acceptable_pct`, and `within_tolerance` is the verdict's own test;
    `with_convergence` then folds the solvers' numerical error into the verdict.
    `paper_values` puts the paper's published Table 1 beside the pier-top rows (the
    paper's own bridge only)."""
    dt = float(an.meta["options"]["dt"])
    horizon, _, whole = metrics.agreed_window(an, fe, dt)
    end = float(min(an.time[-1], fe.time[-1]))
    if study.window == "whole":
        whole = True
    until = None if whole else horizon
    out = []
    for support, column, quantity, label in gated_columns(an.layout):
        a, f = an.frame[column].to_numpy(), fe.frame[column].to_numpy()
        # the peaks each solver located (between samples), up to the window's end
        peak_an, peak_fe = an.peak(column, until), fe.peak(column, until)
        diff = metrics.relative_pct(peak_an, peak_fe)
        signed = metrics.signed_difference_pct(an.extremes(column, until=until),
                                               fe.extremes(column, until=until))
        gated = metrics.gated_difference_pct(diff, signed)
        m, p, c = metrics.sprague_geers(a, f)
        level = min(study.tolerance_pct[quantity], acceptable_pct)
        out.append({
            "study": study.name,
            "period_s": period,
            "reference": "analytic",
            "support": support,
            "column": column,
            "quantity": label,
            "analytic_mm": 1e3 * peak_an,
            "opensees_mm": 1e3 * peak_fe,
            "opensees_step_s": float(fe.meta["options"].get("max_step", float("nan"))),
            "horizon_s": horizon,
            "window": study.window,
            "compared_to_s": end if whole else horizon,
            "compared_fraction": 1.0 if whole else horizon / end,
            "whole_history": whole,
            "difference_pct": diff,
            "signed_difference_pct": signed,
            "gated_difference_pct": gated,
            "tolerance_pct": level,
            "within_tolerance": bool(abs(gated) <= level),
            "verdict": metrics.verdict(gated, exact_pct, level),
            "history_error_pct": 100.0 * metrics.max_norm_error(a, f),
            "sg_magnitude": m, "sg_phase": p, "sg_combined": c,
            **_separations(an, fe, support, dt),
            **_published(period if paper_values and quantity == "pier_top_y" else None),
        })
    return out


def _separations(an: Response, fe: Response, support: int, dt: float) -> dict:
    """Each solver's separations of `support`'s bearing and its first separation [s],
    their difference and whether it is within one output step `dt` [s]."""
    t1_an = an.first_event("separation", support)
    t1_fe = fe.first_event("separation", support)
    return {"separations_analytic": len(an.event_times("separation", support)),
            "separations_opensees": len(fe.event_times("separation", support)),
            "first_separation_analytic_s": t1_an,
            "first_separation_opensees_s": t1_fe,
            "first_separation_difference_s": t1_fe - t1_an,
            "first_separation_within_step": metrics.same_time(t1_an, t1_fe, dt)}


def _published(period: float | None) -> dict:
    """The paper's Table 1 at `period` [s] (NaN where it has none, or for None)."""
    found = paper.TABLE1.get(period) if period is not None else None
    return {f"paper_{key}": found[key] if found else float("nan")
            for key in ("analytic_mm", "opensees_mm", "error_pct")}


def with_convergence(rows_df: pd.DataFrame, conv: pd.DataFrame,
                     exact_pct: float = gates.EXACT_PCT) -> pd.DataFrame:
    """`rows_df` with the discretisation verdict of each row the convergence study covers
    (`compare.verify.convergence.table`): `fe_discretisation_pct`, the larger of OpenSees' step
    and mesh error estimates [%], `converged`, `convergence`, what the Table 1 page prints
    ("yes", "no: step 0.72 %", or "not studied"), and the numerical uncertainties in ASME
    V&V 20's terms: `u_num_opensees_pct` (OpenSees' step and mesh uncertainties, root sum of
    squares), `u_num_analytic_pct` (the analytic modes') and `numerical_error_pct`, u_num,
    all three combined (`metrics.numerical_error_pct`), which the row's verdict takes into
    account beside the comparison error E, `gated_difference_pct` (`metrics.verdict`)."""
    out = rows_df.copy()
    out["fe_discretisation_pct"] = float("nan")
    out["u_num_opensees_pct"] = float("nan")
    out["u_num_analytic_pct"] = float("nan")
    out["numerical_error_pct"] = float("nan")
    out["converged"] = None
    out["convergence"] = "not studied"
    for _, c in conv.iterrows():
        at = ((out.study == c.study) & (out.period_s == c.period_s)
              & (out.quantity == c.quantity))
        error = max(c.fe_step_gci_pct, c.fe_mesh_error_pct)
        out.loc[at, "fe_discretisation_pct"] = error
        out.loc[at, "u_num_opensees_pct"] = metrics.numerical_error_pct(
            c.fe_step_gci_pct, c.fe_mesh_error_pct)
        out.loc[at, "u_num_analytic_pct"] = c.analytic_modes_error_pct
        out.loc[at, "numerical_error_pct"] = metrics.numerical_error_pct(
            c.fe_step_gci_pct, c.fe_mesh_error_pct, c.analytic_modes_error_pct)
        out.loc[at, "converged"] = bool(c.converged)
        out.loc[at, "convergence"] = ("yes" if c.converged
                                      else f"no: {c.not_converged_because}")
    if not out.empty:
        # a row its window leaves unresolved (`unresolved_cause`) stays so
        out["verdict"] = ["unresolved" if getattr(r, "unresolved_cause", "") else
                          metrics.verdict(r.gated_difference_pct, exact_pct, r.tolerance_pct,
                                          r.numerical_error_pct) for r in out.itertuples()]
    return out


def table(studies, responses: dict, **options) -> pd.DataFrame:
    """All rows of `studies` from responses keyed (study name, period) -> (analytic, fe);
    `options` as `rows` takes them."""
    out = []
    for study in studies:
        for period in study.periods:
            an, fe = responses[(study.name, period)]
            out.extend(rows(study, period, an, fe, **options))
    return pd.DataFrame(out)
