"""Renders the verification results into reports/: Markdown pages, CSV tables, JSON, PNGs."""
from __future__ import annotations

import json
import math
import platform
from dataclasses import asdict
from datetime import datetime, timezone
from importlib.metadata import version as _package_version
from pathlib import Path

import numpy as np
import pandas as pd

import bridge as problem
from bridge import Bridge

from compare.audit import paper
from compare.records.analysis import PERTURBATION, QUANTITIES as RECORD_QUANTITIES, \
    failures as record_failures, where as record_name
from compare.render import plots
from compare.run.paths import REPORTS
from compare.verify import budget as error_budget, chaos, convergence, demands, gates, \
    late_starts, metrics, separation
from compare.verify.budget import peak_before_separation
from compare.verify.table1 import GATED as GATED_STUDIES


def _fmt(x, digits=2) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if x is None:
        return "—"
    if isinstance(x, (float, np.floating)):
        return "—" if not math.isfinite(x) else f"{x:.{digits}f}"
    return str(x)


def markdown_table(df: pd.DataFrame, columns: dict[str, tuple[str, int]]) -> str:
    """columns: name -> (header, decimals)."""
    head = "| " + " | ".join(h for h, _ in columns.values()) + " |"
    rule = "|" + "|".join("---" for _ in columns) + "|"
    body = ["| " + " | ".join(_fmt(row[c], d) for c, (_, d) in columns.items()) + " |"
            for _, row in df.iterrows()]
    return "\n".join([head, rule, *body])


def parameter_table(bridge: Bridge) -> str:
    """The parameter set used, SI, with its source; assumed values flagged."""
    unit = problem.units()
    lines = ["| parameter | value | unit | source |", "|---|---|---|---|"]
    for name in bridge.to_dict():
        if name == "variant":
            continue
        value = bridge.compact(name)
        src = bridge.source(name)
        flag = " **(assumed)**" if src.startswith("assumed") else ""
        shown = (", ".join(f"{v:.6g}" for v in value) if isinstance(value, tuple)
                 else f"{value:.6g}")
        lines.append(f"| `{name}` | {shown} | {unit[name]} | {src}{flag} |")
    return "\n".join(lines)


ROW_COLUMNS = {
    "period_s": ("T [s]", 2), "quantity": ("peak of", 0),
    "analytic_mm": ("analytic [mm]", 2), "opensees_mm": ("OpenSees [mm]", 2),
    "opensees_step_s": ("FE step [s]", 6),
    "difference_pct": ("diff. [%]", 2), "signed_difference_pct": ("signed diff. [%]", 2),
    "tolerance_pct": ("tol. [%]", 0), "verdict_shown": ("verdict", 0),
    "u_num_opensees_pct": ("u_num FE [%]", 2), "u_num_analytic_pct": ("u_num an [%]", 2),
    "numerical_error_pct": ("u_num [%]", 2),
    "fe_discretisation_pct": ("FE discr. [%]", 2),
    "convergence": ("FE converged", 0), "history_error_pct": ("history err. [%]", 1),
    "sg_magnitude": ("S-G M", 3), "sg_phase": ("S-G P", 3), "sg_combined": ("S-G C", 3),
    "separations_analytic": ("sep. an", 0), "separations_opensees": ("sep. FE", 0),
    "first_separation_analytic_s": ("t1 an [s]", 5),
    "first_separation_difference_s": ("t1 FE - an [s]", 6),
    "horizon_s": ("horizon [s]", 3), "compared_over": ("peaks over", 0),
}
PAPER_COLUMNS = {
    "period_s": ("T [s]", 2), "analytic_mm": ("analytic [mm]", 2),
    "opensees_mm": ("OpenSees [mm]", 2), "difference_pct": ("diff. [%]", 2),
    "paper_analytic_mm": ("paper analytic [mm]", 2),
    "paper_opensees_mm": ("paper OpenSees [mm]", 2), "paper_error_pct": ("paper error [%]", 2),
}
CONV_COLUMNS = {
    "study": ("study", 0), "period_s": ("T [s]", 2), "quantity": ("peak of", 0),
    "fe_step_6.25e-05_mm": ("FE 6.25e-5 s", 3), "fe_step_0.000125_mm": ("FE 1.25e-4 s", 3),
    "fe_step_0.00025_mm": ("FE 2.5e-4 s", 3), "fe_step_observed_order": ("p (step)", 2),
    "fe_step_convergence_class": ("step class", 0), "fe_step_safety_factor": ("F_s step", 2),
    "fe_step_gci_pct": ("GCI step [%]", 3),
    "fe_mesh_10_mm": ("FE 10 el", 3), "fe_mesh_20_mm": ("FE 20 el", 3),
    "fe_mesh_40_mm": ("FE 40 el", 3), "fe_mesh_observed_order": ("p (mesh)", 2),
    "fe_mesh_convergence_class": ("mesh class", 0), "fe_mesh_safety_factor": ("F_s mesh", 2),
    "fe_mesh_error_pct": ("GCI mesh [%]", 3),
}
MODES_COLUMNS = {
    "study": ("study", 0), "period_s": ("T [s]", 2), "quantity": ("peak of", 0),
    "analytic_5_modes_mm": ("5 modes [mm]", 3), "analytic_10_modes_mm": ("10 modes [mm]", 3),
    "analytic_20_modes_mm": ("20 modes [mm]", 3),
    "analytic_modes": ("modes run", 0),
    "analytic_modes_error_pct": ("vs 20 [%]", 3), "difference_pct": ("an vs FE [%]", 2),
    "dominant_error": ("dominant error source", 0),
}
SEPARATION_COLUMNS = {
    "period_s": ("T [s]", 3), "separates": ("separates", 0), "separations": ("separations", 0),
    "first_separation_s": ("first at [s]", 4),
    "min_linear_contact_force_MN": ("min N, linear model [MN]", 2),
    "max_contact_force_MN": ("max N [MN]", 2),
    "girder_peak_mm": ("girder peak [mm]", 2),
    "girder_peak_no_vertical_mm": ("without vertical [mm]", 2),
    "bearing_peak_mm": ("bearing peak [mm]", 2),
    "bearing_peak_no_vertical_mm": ("without vertical [mm]", 2),
}

KEY_COLUMNS = {
    "period_s": ("T [s]", 2), "vh": ("V/H", 2),
    "collisions_analytic": ("collisions an", 0), "collisions_opensees": ("collisions FE", 0),
    "regrazes_opensees": ("re-grazes FE", 0),
    "first_impact_analytic_s": ("first impact an [s]", 4),
    "first_impact_within_step": ("first within a step", 0),
    "impacts_within_step": ("starts within a step", 0),
    "worst_impact_time_difference_s": ("worst start FE - an [s]", 6),
    "peak_force_analytic_MN": ("F_col an [MN]", 3), "peak_force_opensees_MN": ("F_col FE [MN]", 3),
    "force_difference_pct": ("diff. [%]", 2),
    "peak_moment_analytic_MN_m": ("M(0) an [MN m]", 2),
    "peak_moment_opensees_MN_m": ("M(0) FE [MN m]", 2), "moment_difference_pct": ("diff. [%]", 2),
    "dcr_moment_analytic": ("DCR_M an", 2),
    "dcr_moment_axial_analytic": ("DCR_M at N(t) an", 2),
    "dcr_shear_key_analytic": ("DCR_V an", 2),
    "dcr_shear_key_opensees": ("DCR_V FE", 2),
    "opensees_step_s": ("FE step [s]", 6),
}


def key_refine_sentence(log: pd.DataFrame) -> list[str]:
    """What refining OpenSees did for the shear-key cases whose collisions did not match
    at its default step (`compare.verify.refine`), one clause per case."""
    if log is None or log.empty:
        return []

    def clause(r) -> str:
        where = f"T = {r.period_s:g} s, V/H = {r.vh:g}"
        if r.whole_history:
            mesh = "" if r.refined_mesh == "default" else f" on {r.refined_mesh} elements"
            return f"{where}: matched at a step of {r.refined_step_s:g} s{mesh}, compared below"
        return (f"{where}: no try matched (tried {r.steps_tried_s} s), the default run is "
                "compared below")
    return ["OpenSees refined where the collisions did not match at its default step (the "
            "step halved, then quartered, then quartered on twice the elements; the first "
            "run that matches kept): " + "; ".join(clause(r) for r in log.itertuples()) + ".",
            ""]


def _regraze_sentence(keys: pd.DataFrame) -> list[str]:
    """What the merged re-impacts were, from the rows."""
    rows = [r for r in keys.itertuples() if r.regrazes_opensees or r.regrazes_analytic]
    if not rows:
        return []
    text = "; ".join(f"{demands.where(r)}: {r.regrazes_opensees} in "
                     f"OpenSees, {r.regrazes_analytic} in the analytic solver" for r in rows)
    return [f"Re-grazes merged so: {text}. OpenSees' step predicts the cushion force's zero "
            "from its value, rate and acceleration, and near a tangency it can see a zero "
            "that the exact solution only touches.", ""]


def _paper_capacity(M_u: float, keys: pd.DataFrame) -> str:
    """The section and demand of the rows against the paper's Fig 11 pair, in words."""
    fig11 = paper.FIGURES["fig11"]
    implied = fig11["peak_moment_MN_m"] / fig11["dcr"]
    moment = keys.peak_moment_analytic_MN_m.max()
    section = _compared(M_u, implied, "stronger", "weaker")
    demand = _compared(moment, fig11["peak_moment_MN_m"], "larger", "smaller")
    comparable = section == demand == "about the same"
    return (f" The paper's pair {fig11['peak_moment_MN_m']} MN m at DCR_M = {fig11['dcr']} "
            f"implies M_u = {implied:.2f} MN m; the section here is {section}, and the peak "
            f"pier-base moment of these rows, {moment:.2f} MN m, is {demand} than the "
            f"paper's, so the DCR_M values {'are' if comparable else 'are not'} comparable "
            "with the paper's.")


def _no_collision_sentence(keys: pd.DataFrame) -> list[str]:
    """The rows where neither solver closes the gap, from the rows."""
    rows = [r for r in keys.itertuples() if r.collisions_analytic == r.collisions_opensees == 0]
    if not rows:
        return []
    where = "; ".join(demands.where(r) for r in rows)
    return [f"Neither solver closes the shear-key gap at {where}: those rows compare the "
            "pier-base moment and DCR_M only.", ""]


def _late_start_sentence(starts: list) -> list[str]:
    """What limits the collision starts that differ by more than a step
    (`compare.verify.late_starts.explain`), in words."""
    if not starts:
        return []
    parts = []
    for r in starts:
        where = f"{demands.where(r)}: the start at {r.start_s:.4f} s"
        if r.sensitive:
            parts.append(f"{where} moves by more than a step in the analytic solver itself "
                         f"when its input changes by a relative {r.sensitive_to:g}")
        else:
            parts.append(f"{where} stays within a step in the analytic solver under input "
                         f"changes up to a relative {r.max_change:g}")
    text = "; ".join(parts) + "."
    sensitive = [r for r in starts if r.sensitive]
    for r in sensitive:
        if r.fe_error_pct is None:
            continue
        at = f"at T = {r.period_s:g} s" if r.at_period else "over the studied rows"
        if r.limited_by_sensitivity:
            text += (f" OpenSees' discretisation error of the peaks {at} is up to "
                     f"{r.fe_error_pct:.2f} % (Convergence), more than that change: the start "
                     f"at {r.start_s:.4f} s is limited by how sensitive the bounce sequence "
                     "is there, not by a solver fault.")
        else:
            text += (f" OpenSees' discretisation error of the peaks {at}, up to "
                     f"{r.fe_error_pct:.2f} % (Convergence), is smaller than that change, so "
                     f"the sensitivity alone does not explain the start at {r.start_s:.4f} s.")
    if len(sensitive) < len(starts):
        which = "The other starts are" if sensitive else "Such a start is"
        text += (f" {which} not that sensitive: the difference is the solvers' (OpenSees' "
                 "step at the impacts), not the problem's.")
    return [f"Collision starts more than a step apart: {text}", ""]


def key_section(keys: pd.DataFrame, key_responses: dict, out: Path, figures: list,
                with_paper: bool = True, conv: pd.DataFrame | None = None,
                refined: pd.DataFrame | None = None) -> list[str]:
    """The shear-key and demand-capacity comparison (paper §3.2); a multi-span bridge's rows
    are per case and interior support, and so are its capacities and overlays."""
    M_u, V_N = keys.moment_capacity_MN_m.iloc[0], keys.shear_key_capacity_MN.iloc[0]
    supports = sorted(set(keys.support)) if several_supports(keys) else []
    capacities = (f"M_u = {M_u:.2f} MN m (Eq 32 at the static axial load), V_N = {V_N:.2f} MN "
                  "(Eq 37)" if not supports else "; ".join(
                      f"support {int(j)}: M_u = {r.moment_capacity_MN_m:.2f} MN m, V_N = "
                      f"{r.shear_key_capacity_MN:.2f} MN" for j, r in
                      keys.drop_duplicates("support").set_index("support").iterrows())
                  + " (Eq 32 at each pier's static axial load, Eq 37)")
    ok = not gates.key_failures(keys)
    lines = [
        "## Shear keys and demand-capacity ratios (paper §3.2)", "",
        "Both solvers with the shear keys on (gap d, cushion K_p, compression only, both "
        "sides; `shear_keys=True`), matched otherwise. Analytic: each key engaged is one more "
        "switched state of stiffness K_h + K_p or K_p, impact and release located on the "
        "exact solution (Eq 34; it replaces the paper's convolution equation, Eq 35-36). "
        f"Capacities from the assumed section (parameter table): {capacities}."
        + (_paper_capacity(M_u, keys) if with_paper else ""), "",
        f"Gate: **{'pass' if ok else 'FAIL'}** (the same number of collisions, peak collision "
        f"forces within {gates.KEY_FORCE_TOLERANCE_PCT:g} %, the first collision's start within "
        "one output step; how many of the later starts stay within a step is shown, not "
        "gated). A key that releases and strikes again within one output step is one "
        "collision whose force grazed zero.", "",
        *key_refine_sentence(refined), *_regraze_sentence(keys), *_no_collision_sentence(keys),
        *_late_start_sentence(late_starts.explain(
            keys, conv if conv is not None else pd.DataFrame())),
        markdown_table(keys, _per_support(keys, KEY_COLUMNS, after="vh")), "",
        *capacity_lines(keys, demands.where),
    ]
    for period, vh in demands.run_cases(key_responses):
        an = key_responses[("keys", "analytic", period, vh)]
        fe = key_responses[("keys", "opensees", period, vh)]
        for j in supports or [None]:
            at = "" if j is None else f"_support{int(j)}"
            name = f"keys_T{period:g}_vh{vh:g}{at}.png"
            plots.key_overlay([an, fe], out / name, f"Shear-key collisions, T = {period:g} s, "
                              f"V/H = {vh:g}" + ("" if j is None else f", interior support {j}"),
                              support=None if j is None else int(j))
            figures.append(name)
            alt = f"shear keys, T = {period:g} s" + ("" if j is None else f", support {j}")
            lines += [f"![{alt}]({name})", ""]
    return lines


def capacity_lines(df: pd.DataFrame, where) -> list[str]:
    """One line per row whose demand exceeds a capacity (`beyond_capacity`), named by
    where(row); nothing when none does."""
    flagged = [f"- **Beyond capacity**, {where(r)}: {r.beyond_capacity}."
               for r in df.itertuples() if getattr(r, "beyond_capacity", "")]
    return [*flagged, ""] if flagged else []


def _compared(ours: float, theirs: float, more: str, less: str) -> str:
    """`more` or `less` by the numbers, or "about the same" within 1 %."""
    if abs(ours / theirs - 1.0) <= 0.01:
        return "about the same"
    return more if ours > theirs else less


def share(fraction: float) -> str:
    """A compared share of a history in per cent, rounded down: a part never reads as
    the whole (99.5 % is "99", not "100")."""
    return f"{math.floor(100.0 * fraction):.0f}"


def shown(df: pd.DataFrame) -> pd.DataFrame:
    """The rows as a page shows them: the verdict with the share of the history its peaks
    were compared over where that is not all of it, and that window in words."""
    def over(r):
        if r.whole_history:
            return "whole history" + (" (budget rule)" if r.window == "whole" else "")
        return f"0-{r.compared_to_s:.3f} s ({share(r.compared_fraction)} %)"

    def verdict(r):
        if r.whole_history:
            return r.verdict
        if getattr(r, "after_horizon", "") == "statistics":
            return (f"{r.verdict} to t = {r.compared_to_s:.3f} s, statistics after"
                    + ("" if r.statistics_within else " (outside the ensemble)"))
        return f"{r.verdict}, over {share(r.compared_fraction)} % of the history"
    out = df.copy()
    if "numerical_error_pct" not in out:
        out["numerical_error_pct"] = float("nan")
    out["compared_over"] = [over(r) for r in out.itertuples()]
    out["verdict_shown"] = [verdict(r) for r in out.itertuples()]
    return out


def _study_section(study, df, responses, out: Path, figures: list) -> list[str]:
    """A study's rows and an overlay per period: of the one pier where the bridge has one,
    else of the support whose row differs most at that period (the title says which)."""
    lines = [f"### {study.title}", ""]
    if study.note:
        lines += [study.note, ""]
    lines += [f"Analytic options: `{study.analytic_options}`; OpenSees options: "
              f"`{study.fem_options}`.", "", markdown_table(shown(df), ROW_COLUMNS), ""]
    for period in study.periods:
        an, fe = responses[(study.name, period)]
        name = f"table1_{study.name}_T{period:g}.png"
        row = df[df.period_s == period]
        parted = not row.empty and not bool(row.whole_history.iloc[0])
        title = f"{study.title}\nT = {period:g} s"
        support = an.supports[0]
        if len(an.supports) > 1 and not row.empty:
            support = int(row.loc[row.difference_pct.abs().idxmax(), "support"])
            title += f", support {support} (its rows differ most)"
        plots.overlay([an, fe], out / name, title,
                      horizon=float(row.horizon_s.iloc[0]) if parted else None,
                      **plots.rows_at(an, support))
        figures.append(name)
        lines += [f"![{study.name}, T = {period:g} s]({name})", ""]
    return lines


def conclusion(gated: pd.DataFrame, budget: pd.DataFrame, responses: dict) -> list[str]:
    """Plain sentences from the numbers; each claim is conditioned on them."""
    lines = []
    for name, df in gated.groupby("study", sort=False):
        worst = df.loc[df["difference_pct"].abs().idxmax()]
        failed = gates.row_failures(df)
        lines.append(
            f"- **{name}**: {_verdict_counts(df)}; "
            f"{'every row passes the gate' if not failed else _failed_checks(len(failed))}; "
            f"largest peak difference {worst['difference_pct']:+.2f} % ({worst['quantity']}, "
            f"T = {worst['period_s']:g} s); largest first-separation difference "
            f"{np.nanmax(np.abs(df['first_separation_difference_s'].to_numpy()), initial=0.0):.2e} s.")
    parted = gated[~gated.whole_history.astype(bool)].drop_duplicates(["study", "period_s"])
    if not parted.empty:
        where = "; ".join(f"{r.study} at T = {r.period_s:g} s from {r.horizon_s:.3f} s "
                          f"({share(r.compared_fraction)} % of the history)"
                          for r in parted.itertuples())
        lines.append(f"- The two solvers' event sequences part before the end of the history "
                     f"({where}): a chaotic case's rows compare their peaks up to that horizon "
                     "and its statistics after; any other's are unresolved, since nothing "
                     "compares the rest of its history.")
    if not budget.empty:
        lines += budget_conclusion(error_budget.judge(budget, responses))
    return lines


def _failed_checks(n: int) -> str:
    return f"{n} failed check{'s' if n != 1 else ''}"


def _verdict_counts(df: pd.DataFrame) -> str:
    """How many rows got each verdict, in words ("6 exact, 3 acceptable")."""
    counts = df["verdict"].value_counts()
    order = ("exact", "acceptable", "not acceptable", "unresolved", "n/a")
    return ", ".join(f"{counts[v]} {v}" for v in order if v in counts) or "no rows"


def budget_conclusion(found) -> list[str]:
    """The error budget's findings (`compare.verify.budget.BudgetFindings`) in words."""
    gaps = ", ".join(f"{d:+.1f} %" for d in found.gaps_pct)
    published = ", ".join(f"{v:+.2f} %" for v in found.published_pct)
    lines = [f"- **Error budget**: with OpenSees built the paper's way the pier-top differences "
             f"become {gaps} at T = {', '.join(f'{t:g}' for t in found.periods_s)} s (the "
             f"paper: {published})."]
    moved = " and ".join(
        f"the {m['quantity']} peak by {m['difference_pct']:+.1f} % (T = {m['period_s']:g} s: "
        f"{m['analytic_mm']:.2f} mm analytic, {m['opensees_mm']:.2f} mm OpenSees)"
        for m in found.moves)
    sentence = (f"  Changing only the damping (a bearing dashpot in OpenSees against the modal "
                f"damping of Eq 15 in the analytic model, as the paper's two models did) moves "
                f"the pier-top peaks by up to {found.damping_pct:.1f} %; changing only the "
                f"vertical model (a linear spring, no decoupling) moves them by up to "
                f"{found.linear_peak_pct:.2f} % and the histories by up to "
                f"{found.linear_history_pct:.0f} %"
                + (f", and over the whole history it moves {moved}." if moved else "."))
    if found.peak_before_separation:
        sentence += (" At T = 0.2 s the pier-top peak comes before the first separation, so "
                     "the vertical model changes the history after it, not the peak.")
    sentence += {
        "damping": " So most of the paper-style pier-top gap (the paper's Table 1 quantity) "
                   "comes from the two solvers damping different things, not from the "
                   "analytic method.",
        "vertical model": " So most of the paper-style pier-top gap comes from the vertical "
                          "model, not from the damping.",
        "together": f" Neither choice alone moves the pier-top peaks by half the paper-style "
                    f"gap of {found.gap_pct:.1f} %: the two act together."}[found.dominant]
    return lines + [sentence, *_girder_sentence(found.girder),
                    *_all_modes_sentence(found.all_modes)]


def _girder_sentence(girder: dict | None) -> list[str]:
    """Which single choice moves the girder and bearing peaks more, in words."""
    if girder is None:
        return []
    linear, damping = girder["vertical_model_pct"], girder["damping_pct"]
    if girder["both_small"]:
        return [f"  Neither choice alone moves the girder or bearing peaks by more than "
                f"{gates.EXACT_PCT:g} % (vertical model {linear:.2f} %, damping {damping:.2f} %)."]
    which, other = (("the vertical model", "the damping") if girder["larger"] == "vertical model"
                    else ("the damping", "the vertical model"))
    return [f"  For the girder and the bearing the larger single effect is {which}: up to "
            f"{max(linear, damping):.1f} % against {min(linear, damping):.1f} % for {other}."]


def _all_modes_sentence(found: dict | None) -> list[str]:
    """How much damping every OpenSees mode moves the rows at T = 0.2 s, in words."""
    if found is None:
        return []
    text = "; ".join(f"{m['quantity']} {m['matched_mm']:.2f} -> {m['all_modes_mm']:.2f} mm "
                     f"({m['difference_pct']:+.2f} %)" for m in found["moves"])
    verdict = (f"so damping the unretained modes moves the bearing row by "
               f"{found['bearing_pct']:.2f} %: a reference that damps every mode differs from "
               f"the matched models by about that much on this row for this reason alone")
    return [f"  Damping every horizontal mode of the OpenSees model (not only those among its "
            f"40 lowest) moves its T = 0.2 s peaks: {text}; {verdict} (the largest move is the "
            f"{found['largest']}'s).", ]


def _tolerances(studies) -> str:
    """The gate's tolerances as the studies use them, in words."""
    parts = []
    for study in studies:
        tol = study.tolerance_pct
        parts.append(f"{study.name}: pier top {tol['pier_top_y']:g} %, girder "
                     f"{tol['girder_y']:g} %, bearing {tol['bearing_y']:g} %")
    return "; ".join(parts)


def verdict_words(result) -> str:
    """The verdict in one phrase, as the page's first line and the command's last give it:
    PASS or FAIL, how many gated rows pass, and the records' and the shear keys' checks
    where the run had them."""
    rows = result.gated
    failed = {line.split(":")[0] for line in gates.row_failures(rows)}
    words = (f"{'PASS' if result.passed else 'FAIL'}: {len(rows) - len(failed)} of "
             f"{len(rows)} gated rows pass")
    contact = result.contact
    if not contact.empty:
        ok = len(contact) - len(gates.contact_failures(contact))
        words += f", {ok} of {len(contact)} contact-force rows pass"
    if not result.records.empty:
        n = result.records.record.nunique()
        words += (f", {n} record{'' if n == 1 else 's'} "
                  + ("within tolerance" if not record_failures(result.records) else "FAILED"))
    parted = result.gated[~result.gated.whole_history.astype(bool)].drop_duplicates(
        ["study", "period_s"])
    if "after_horizon" in parted:
        chaotic = int((parted.after_horizon == "statistics").sum())
        short = len(parted) - chaotic
        if chaotic:
            words += (f", {chaotic} chaotic case{'s' if chaotic != 1 else ''} compared to "
                      "the horizon, statistics after")
        if short:
            words += (f", {short} case{'s' if short != 1 else ''} unresolved (the solvers "
                      "part before the end, not chaotic)")
    done = result.exercised
    words += f", {len(done.switched)} of {len(done.cases)} cases switched"
    if not result.keys.empty:
        words += (", no shear key closed" if not done.keys_closed else
                  f", shear keys {'matched' if not gates.key_failures(result.keys) else 'FAILED'}")
    return words


def _cases(cases) -> str:
    return "; ".join(f"{study} at T = {period:g} s" for study, period in cases)


def exercised_section(result) -> list[str]:
    """What the run exercised (`compare.verify.exercised`), and what it did not, in words."""
    done = result.exercised
    lines = ["## What this run exercised", "",
             *[line for note in result.plan.notes for line in (note, "")]]
    if done.switched:
        lines.append(f"- **Switching**: {len(done.switched)} of {len(done.cases)} gated cases "
                     f"lift a bearing in both solvers ({_cases(done.switched)}); the others "
                     "compare the contact state only.")
    else:
        lines.append(f"- **Switching: not exercised.** None of the {len(done.cases)} gated "
                     "cases lifts a bearing in both solvers: every row compares the contact "
                     "state, and this page shows nothing about the switching.")
    if done.one_solver:
        lines.append(f"- Only one solver separates in {_cases(done.one_solver)}.")
    if len(done.supports) > 1 or done.never_lifted:
        lines.append(f"- **Bearings lifted**: supports "
                     f"{', '.join(map(str, done.lifted)) or 'none'}"
                     + (f"; never lifted: supports {', '.join(map(str, done.never_lifted))}"
                        if done.never_lifted else "") + ".")
    if done.key_cases:
        by_case: dict = {}
        for period, vh, support in done.keys_closed:
            by_case.setdefault((period, vh), []).append(str(support))
        if by_case:
            at = "; ".join(f"T = {t:g} s, V/H = {v:g} at support {', '.join(js)}"
                           for (t, v), js in by_case.items())
            lines.append(f"- **Shear keys**: a key closes in both solvers in {len(by_case)} of "
                         f"{len(done.key_cases)} cases ({at}).")
        else:
            lines.append(f"- **Shear keys: not exercised.** No key closes in both solvers in "
                         f"the {len(done.key_cases)} shear-key cases: their rows compare the "
                         "pier-base moment, not a collision.")
    return lines + [""]


def _title(result) -> str:
    if result.plan.paper:
        return "# Table 1 regenerated: the state-switching analytic model against OpenSees"
    bridge = result.bridge
    spans = " + ".join(f"{s:g}" for s in bridge.spans)
    return (f"# Bridge `{bridge.variant}`: {bridge.n_spans} spans ({spans} m), the "
            "state-switching analytic model against OpenSees")


def _header(result, command: str, stamp: str) -> list[str]:
    versions = (f"Python {platform.python_version()}, openseespy {_package_version('openseespy')}, "
                f"numpy {_package_version('numpy')}, scipy {_package_version('scipy')}")
    first = result.gated_studies[0]
    an, fe = result.responses[(first.name, first.periods[0])]
    ao, fo = an.meta["options"], fe.meta["options"]
    return [
        _title(result),
        "",
        f"**{verdict_words(result)}**" + ("." if result.passed else "; see the conclusion."),
        "",
        *exercised_section(result),
        f"Generated by `{command}` on {stamp} in {result.wall_time_s:.0f} s ({versions}). Every "
        "number on this page comes from that run" + (", except the paper's own values, which "
                                                     "are labelled." if result.plan.paper
                                                     else "."),
        "",
        "**How to read it.** Peaks are max |u(t)| of horizontal displacements relative to the "
        "ground, in mm. *diff.* is 100 (OpenSees / analytic - 1), the analytic result being the "
        "reference as in the paper; *signed diff.* the larger of the differences of the "
        "largest and of the smallest values, each relative to the analytic peak |u|, so that "
        "a history of the wrong sign cannot match. *History err.* is 100 max|u_FE - u_an| / "
        "max|u_an| over the whole history. *S-G M, P, C* are the Sprague-Geers magnitude, "
        "phase and combined metrics (0 is a perfect match). One rule decides a row (its "
        "verdict; the gate, the conclusion, table1.json and the exit code read it), in the "
        "terms of ASME V&V 20: the comparison error E is the larger of |diff.| and |signed "
        "diff.| (the analytic solution the reference), *u_num FE* OpenSees' numerical "
        "uncertainty (its step and mesh uncertainties, root sum of squares; see "
        "Convergence), *u_num an* the analytic solver's (its modes'), *u_num* both combined "
        "(root sum of squares), and the verdict is *exact* where |E| "
        f"+ u_num is at most {result.exact_pct:g} %, *acceptable* where |E| "
        "is within the row's tolerance *tol.* (the study's, capped at "
        f"{result.acceptable_pct:g} %), *unresolved* where u_num alone exceeds "
        "the tolerance (no agreement shown, whatever the difference), and *not acceptable* "
        "otherwise; a gated row that is not acceptable or unresolved fails the gate. *t1* is "
        "the first separation time (Eq 2); the *horizon* is the time up to which the two "
        "solvers' separations and re-contacts match one to one (start within one output "
        "step), the end of the history unless the bounce sequences part. *Peaks over* says "
        "what the peaks are taken over: the matched studies up to the horizon (the verdict "
        "says when that is less than the whole history), the error budget's rows over the "
        "whole history.",
        "",
        "**Matched models** mean the same physics on both sides: the same parameters, the "
        "vertical bearing compression-only in both (Eq 1), the horizontal bearing decoupled "
        "while the girder is lifted and re-engaged unstrained where it lands (`switching="
        f"\"{ao['switching']}\"`), and the same damping (zeta = "
        f"{100 * result.bridge.bearing_damping_ratio:g} % on the horizontal modes of the current "
        "state, " + (f"{100 * result.bridge.vertical_damping_ratio:g} % on its vertical ones"
                     if result.bridge.vertical_damping_ratio else "none vertically")
        + "). The analytic side keeps "
        f"{ao['n_modes']} exact modes per state; OpenSees has {fo['elements_per_span']} "
        f"elements per span and {fo['pier_elements']} in the pier, {fo['mass']} mass, and a "
        f"Newmark step of at most {fo['max_step']:g} s, cut into {fo['landing_substeps']} for "
        f"{fo['landing_periods']:g} contact periods after each landing. *FE discr.* is "
        "OpenSees' discretisation error estimate of the row (the larger of its step and "
        "mesh estimates, see Convergence) and *FE converged* whether it is within "
        f"{gates.CONVERGED_PCT:g} %.",
        "",
    ]


def _gate_words(result) -> str:
    """The checks of this run's gate, in words."""
    parts = [f"every gated row within its tolerance ({_tolerances(result.gated_studies)})",
             "every first separation within one output step"]
    if not result.contact.empty:
        parts.append(f"every bearing's peak contact force and landing impulses within "
                     f"{gates.CONTACT_FORCE_TOLERANCE_PCT:g} %")
    if not result.records.empty:
        parts.append(f"every record's peaks within "
                     f"{gates.PULSE_TOLERANCE_PCT['pier_top_y']:g} % up to its horizon")
    if not result.keys.empty:
        parts.append(f"the shear-key collisions matched (same count, peak force within "
                     f"{gates.KEY_FORCE_TOLERANCE_PCT:g} %, first start within one step)")
    return ", ".join(parts[:-1]) + " and " + parts[-1]


def _conclusion_section(result) -> list[str]:
    failed = result.failures
    job = "`make verify`" if result.plan.paper else "Verify"
    return [
        "## Conclusion",
        "",
        f"{job} result: **{'pass' if not failed else 'FAIL'}**. The gate: "
        f"{_gate_words(result)}." + ("" if not failed else " Failed:"),
        "",
        *[f"- {line}" for line in failed],
        *([""] if failed else []),
        *conclusion(result.gated, result.budget, result.responses),
        "",
    ]


def _paper_section(result) -> list[str]:
    fixed = result.gated[result.gated.study == "fixed"]
    an, _ = result.responses[("fixed", 0.2)]
    before = peak_before_separation(an, "pier_top_y")
    lines = [
        "## The paper's Table 1 beside ours",
        "",
        "Pier-top peaks at V/H = 0.65, matched models. The paper's values are from its "
        "Table 1; its parameters differ from ours where ours are assumed (parameter table "
        "below), so the absolute peaks are not expected to agree — the differences are.",
        "",
        markdown_table(fixed[fixed.quantity == "pier top"], PAPER_COLUMNS),
        "",
    ]
    if before is not None:
        lines += [f"At T = 0.2 s the pier-top peak comes {'before' if before else 'after'} the "
                  "first separation; the girder and bearing rows of the full tables show what "
                  "the switching does.", ""]
    return lines


def _budget_section(result) -> list[str]:
    errors = [abs(v["error_pct"]) for v in paper.TABLE1.values()]
    lines = [f"## Error budget: why the paper's gaps are {min(errors):.0f}-{max(errors):.0f} %",
             "", "The same analytic rows against OpenSees models built as the paper's §4 "
             "describes them. Each variant changes one modelling choice of the finite-element "
             "side.", ""]
    lines += ["These rows compare different physics on purpose, so their event sequences "
              "part by design: their peaks are taken over the whole history (*peaks over*), "
              "not up to an agreement horizon, which would cut away the very difference "
              "each variant measures.", ""]
    for study in result.budget_studies:
        df = result.budget[result.budget.study == study.name]
        lines += [f"### {study.title}", "", study.note, "",
                  markdown_table(shown(df), ROW_COLUMNS), ""]
    return lines


def convergence_summary(conv: pd.DataFrame) -> list[str]:
    """What the convergence table shows, from its numbers."""
    limit = gates.CONVERGED_PCT
    bad = conv[~conv.converged.astype(bool)]
    unsteady = ("oscillatory", "divergent")
    oscillating = conv[conv.fe_step_convergence_class.isin(unsteady)
                       | conv.fe_mesh_convergence_class.isin(unsteady)]
    lines = []
    if bad.empty:
        worst = conv.loc[conv[["fe_step_gci_pct", "fe_mesh_error_pct"]].max(axis=1).idxmax()]
        lines.append(
            f"Every row is converged: its OpenSees step and mesh studies converge and their "
            f"error estimates are within {limit:g} % ({gates.CONVERGED_SHARE:g} of the "
            f"{gates.EXACT_PCT:g} % 'exact' level); the largest is "
            f"{max(worst.fe_step_gci_pct, worst.fe_mesh_error_pct):.2f} % ({worst.study} "
            f"{worst.quantity}, T = {worst.period_s:g} s).")
    else:
        rows = "; ".join(_unconverged(r) for _, r in bad.iterrows())
        lines.append(f"{len(bad)} of {len(conv)} rows are not converged (an estimate above "
                     f"{limit:g} %, or refinements that oscillate or diverge), and their "
                     f"Table 1 rows say so: {rows}.")
    lines.append(_safety_sentence(conv))
    if not oscillating.empty:
        rows = ", ".join(
            f"{r.study} {r.quantity} at T = {r.period_s:g} s ("
            + " and ".join(f"{k} {kind}" for k, kind in (
                ("step", r.fe_step_convergence_class), ("mesh", r.fe_mesh_convergence_class))
                if kind in unsteady) + ")"
            for r in oscillating.itertuples())
        cause = (" (each refinement shifts the landings of the bouncing girder a little, and "
                 "the peak follows them)" if (oscillating.separations > 0).all() else "")
        lines.append(
            f"The refinements of {rows} do not converge monotonically{cause}: no order is "
            f"observed there, such a row is not converged, and its uncertainty is "
            f"{metrics.SAFETY_UNCONFIRMED:g} times half the range of the three values "
            "(Stern et al. 2001).")
    return lines


def _safety_sentence(conv: pd.DataFrame) -> str:
    """How the factors of safety of the convergence table were chosen, with the counts of
    its studies that earned the lower one."""
    studies = [(conv[f"fe_{k}_safety_factor"] == metrics.SAFETY_CONFIRMED).sum()
               for k in ("step", "mesh")]
    return (f"The uncertainties follow the GCI's standard (Roache; Oberkampf and Roy, section "
            f"8.6): a factor of safety of {metrics.SAFETY_CONFIRMED:g} where the three runs "
            f"converge monotonically at an observed order within "
            f"{100 * metrics.ORDER_BAND:.0f} % of the formal one (Newmark's "
            f"{metrics.FORMAL_ORDER['step']:g} for the step, "
            f"{metrics.FORMAL_ORDER['mesh']:g} for the Hermite elements' frequencies) or to "
            f"round-off, {metrics.SAFETY_UNCONFIRMED:g} with the formal order otherwise: "
            f"{studies[0]} of {len(conv)} step studies and {studies[1]} of {len(conv)} mesh "
            f"studies earned {metrics.SAFETY_CONFIRMED:g}.")


def _unconverged(r) -> str:
    """Why one convergence row (a Series) is not converged, what it means for its verdict,
    and what its switching instants say about the cause."""
    steps = [c for c in CONV_COLUMNS if c.startswith("fe_step_") and c.endswith("_mm")]
    values = " / ".join(f"{r[c]:.3f}" for c in steps)
    text = (f"{r.study} {r.quantity} at T = {r.period_s:g} s ({r.not_converged_because}; "
            f"{values} mm")
    order = r.fe_step_observed_order
    if math.isfinite(order) and not 1.5 <= order <= 2.5:
        text += f", observed order {order:.2f} where Newmark's is 2"
    text += ")"
    if abs(r.difference_pct) < max(r.fe_step_gci_pct, r.fe_mesh_error_pct):
        text += (f", so its {r.difference_pct:+.2f} % difference between the solvers is within "
                 "OpenSees' own discretisation error")
    if r.fe_events_before_peak and math.isfinite(r.fe_event_order):
        text += (f"; its peak, at {r.fe_peak_time_s:.2f} s, comes after "
                 f"{r.fe_events_before_peak} switches whose instants converge at order "
                 f"{r.fe_event_order:.1f} (median) and move by up to "
                 f"{r.fe_event_shift_s:.1e} s at the default step")
        if 1.5 <= r.fe_event_order <= 2.5:
            text += (": the landings are resolved, and the peak follows the accumulated "
                     "shift of the sequence, which no fixed order governs")
    return text


def _studied(conv: pd.DataFrame, studies=GATED_STUDIES) -> str:
    """Which studies' rows the convergence study covers, and how to cover the rest."""
    names = list(dict.fromkeys(conv.study))
    rest = [s.name for s in studies if s.name not in names]
    text = f"Rows of the studies {', '.join(names)}."
    if rest and studies is GATED_STUDIES:
        text += (f" The rows of {', '.join(rest)} are not studied ('not studied' in Table 1): "
                 "`python -m compare verify --convergence all` studies every gated row.")
    return text


#: the finer levels verify adds where a study leaves a row unresolved, shown where run,
#: with what each is in words
FINER_CONV_COLUMNS = {
    f"fe_step_{convergence.FINER_STEP_S:g}_mm": (f"FE {convergence.FINER_STEP_S:g} s", 3),
    f"fe_mesh_{convergence.FINER_MESH[0]}_mm": (f"FE {convergence.FINER_MESH[0]} el", 3)}
FINER_WORDS = (f"the step {convergence.FINER_STEP_S:g} s",
               f"{convergence.FINER_MESH[0]} elements per span")


def _conv_columns(conv: pd.DataFrame) -> dict:
    """`CONV_COLUMNS`, with a finer level's column beside its study's finest where any row
    has one (`compare.verify.convergence.finer_cases`; steps run fine to coarse, meshes
    coarse to fine)."""
    def run(column):
        return column in conv.columns and conv[column].notna().any()
    step, mesh = FINER_CONV_COLUMNS
    out = {}
    for name, header in CONV_COLUMNS.items():
        if name == "fe_step_6.25e-05_mm" and run(step):
            out[step] = FINER_CONV_COLUMNS[step]
        out[name] = header
        if name == "fe_mesh_40_mm" and run(mesh):
            out[mesh] = FINER_CONV_COLUMNS[mesh]
    return out


def _finer_sentence(conv: pd.DataFrame) -> list[str]:
    """Which rows' studies were refined by a level (`compare.verify.convergence.to_refine`)."""
    found = []
    for column, what in zip(FINER_CONV_COLUMNS, FINER_WORDS):
        if column in conv.columns:
            rows = conv[conv[column].notna()].drop_duplicates(["study", "period_s"])
            found += [f"{r.study} at T = {r.period_s:g} s ({what})" for r in rows.itertuples()]
    if not found:
        return []
    return [f"Where a study's three levels, out of their asymptotic range (oscillatory or "
            f"divergent) or with an uncertainty above half the row's tolerance, left a gated "
            f"row unresolved, verify ran one finer level and took the class, order and F_s "
            f"from the three finest (the budget: one level more per study): "
            f"{'; '.join(found)}.", ""]


def convergence_section(conv: pd.DataFrame, studies=GATED_STUDIES) -> list[str]:
    return [
        "## Convergence",
        "",
        "OpenSees peaks at three analysis steps (default mesh; the default 2.5e-4 s is the "
        "coarsest) and three meshes (default step), with each study's convergence class "
        "(from R = e21 / e32: monotone, oscillatory, divergent, or round-off), observed "
        "order p, factor of safety F_s and the uncertainty of the default run: Roache's grid "
        "convergence index for monotone refinements, three times half the range of the "
        "three values for the others (the rule for F_s follows the table). After each "
        "landing OpenSees halves its step for four contact periods (`landing_substeps`, "
        "`landing_periods`). " + _studied(conv, studies),
        "",
        *convergence_summary(conv),
        "",
        *_finer_sentence(conv),
        markdown_table(conv, _conv_columns(conv)),
        "",
        "Analytic peaks over the number of modes per state (its time integration is exact), "
        "and the source that dominates the difference between the two solvers:",
        "",
        markdown_table(conv, MODES_COLUMNS),
        "",
    ]


STATISTICS_COLUMNS = {
    "study": ("study", 0), "period_s": ("T [s]", 2), "support": ("bearing", 0),
    "statistic": ("statistic", 0), "from_s": ("after [s]", 3), "analytic": ("analytic", 4),
    "opensees": ("OpenSees", 4), "ensemble_low": ("ensemble from", 4),
    "ensemble_high": ("to", 4), "within": ("within", 0),
}


def statistics_section(df: pd.DataFrame) -> list[str]:
    """The chaotic cases' statistics after the horizon (`compare.verify.chaos`)."""
    cases = df.drop_duplicates(["study", "period_s"])
    outside = df[~df.within.astype(bool)]
    return ["## After the horizon: a chaotic bounce's statistics", "",
            f"{len(cases)} case{'s' if len(cases) != 1 else ''} stayed parted after "
            "refinement, and the analytic solution parts there from its own twins (its "
            f"input scaled by 1 + eps, {len(chaos.EPSILONS)} values from 1e-6 to 1e-4): the "
            "bounce is chaotic, and after the solvers' horizon its statistics are compared "
            "instead of its history. Per bearing, OpenSees' separations per second, fraction "
            "of the time open and peak contact force [MN] must lie within the ensemble's "
            "5-95 % range, widened by one separation and one output step: "
            + ("all do." if outside.empty else f"{len(outside)} do not (listed above)."), "",
            markdown_table(df, STATISTICS_COLUMNS), ""]


REFINE_COLUMNS = {
    "study": ("study", 0), "period_s": ("T [s]", 2),
    "default_horizon_s": ("parted at [s]", 3), "steps_tried_s": ("steps tried [s]", 0),
    "refined_step_s": ("step used [s]", 6), "refined_mesh": ("mesh used", 0),
    "horizon_s": ("horizon reached [s]", 3),
    "whole_history": ("to the end", 0),
}


def refine_section(df: pd.DataFrame, fem_step_s: float) -> list[str]:
    """The cases whose OpenSees run was refined (`compare.verify.refine`), in words."""
    reached = df[df.whole_history.astype(bool)]
    left = df[~df.whole_history.astype(bool)]
    lines = ["## OpenSees refined where the solvers parted", "",
             f"{len(df)} gated case{'s' if len(df) != 1 else ''} parted from the analytic "
             f"event sequence before the end at OpenSees' default step ({fem_step_s:g} s). "
             "Each was re-run with the step halved, then quartered, then quartered on "
             "twice the elements (the budget: three refined runs per case, the first that "
             "matches to the end kept): "
             f"{len(reached)} matched to the end and their rows compare that run over the "
             "whole history" + (f"; {len(left)} did not, and their rows compare the default "
                                "run up to the horizon, as their verdicts say"
                                if not left.empty else "") + ".", "",
             markdown_table(df, REFINE_COLUMNS), ""]
    return lines


CONTACT_COLUMNS = {
    "study": ("study", 0), "period_s": ("T [s]", 2), "quantity": ("bearing", 0),
    "analytic_MN": ("N max an [MN]", 3), "opensees_MN": ("N max FE [MN]", 3),
    "difference_pct": ("diff. [%]", 3), "landings": ("landings", 0),
    "largest_impulse_analytic_kNs": ("largest impulse an [kN s]", 1),
    "impulse_difference_pct": ("worst impulse diff. [%]", 3),
    "worst_landing": ("at landing", 0), "compared_to_s": ("up to [s]", 3),
    "verdict": ("verdict", 0),
}


def _contact_section(df: pd.DataFrame) -> list[str]:
    """The contact-force rows (`compare.verify.contact`) with what they show."""
    failed = gates.contact_failures(df)
    peak = df.loc[df.difference_pct.abs().idxmax()]
    landed = df[df.landings > 0]
    impulse = ("" if landed.empty else
               (lambda r: f"; the largest landing-impulse difference "
                          f"{r.impulse_difference_pct:+.3f} % ({r.study}, T = "
                          f"{r.period_s:g} s, {r.quantity}, landing {r.worst_landing} of "
                          f"{r.landings})")(
                   landed.loc[landed.impulse_difference_pct.abs().idxmax()]))
    return [
        "## Contact force", "",
        "Each bearing's vertical contact force (Eq 1, compression positive) over the row's "
        "window (up to the horizon, as the displacement rows): each solver's peak "
        "compression, and the impulse of each landing, the force's integral over each "
        "contact phase that a landing starts and a separation ends (the analytic solver's "
        "phases, both forces integrated over them on the shared output grid), its "
        "difference taken relative to the largest analytic landing impulse. The verdict "
        "takes the larger of the two differences; a row passes within "
        f"{gates.CONTACT_FORCE_TOLERANCE_PCT:g} %.", "",
        f"{len(df) - len(failed)} of {len(df)} rows pass; the largest peak difference "
        f"{peak.difference_pct:+.3f} % ({peak.study}, T = {peak.period_s:g} s, "
        f"{peak.quantity}){impulse}.", "",
        markdown_table(df, CONTACT_COLUMNS), ""]


def _separation_section(sep: pd.DataFrame, out: Path, figures: list) -> list[str]:
    fig5 = paper.FIGURES["fig5"]
    plots.separation_survey(sep, out / "separation.png")
    figures.append("separation.png")
    return [
        "## Where the bearing separates (V/H = 0.65, a_H = 0.5 g)",
        "",
        separation.summary(sep),
        "",
        f"At T = 0.2 s the paper reports {fig5['separations_at_0.2']} separations and a "
        f"horizontal relative displacement of {fig5['no_vertical_mm']} mm without and "
        f"{fig5['with_vertical_mm']} mm with the vertical excitation (a factor of "
        f"{fig5['with_vertical_mm'] / fig5['no_vertical_mm']:.2f}), without saying relative to "
        "what. Below are both readings: the girder relative to the ground, and the bearing "
        "deformation (girder minus pier top).",
        "",
        markdown_table(sep, SEPARATION_COLUMNS),
        "",
        "![separation survey](separation.png)",
        "",
    ]


#: the result's tables written beside the page and into table1.json: name -> the
#: `VerifyResult` attribute (table1.csv holds the gated and budget rows)
TABLES = {"contact_force": "contact", "refinements": "refinements",
          "key_refinements": "key_refinements",
          "statistics": "statistics", "convergence": "convergence",
          "separation": "separation", "shear_keys": "keys", "records": "records"}


def _page(result, command: str, stamp: str, out: Path, figures: list) -> list[str]:
    """table1.md's lines, the figures drawn into `out` and named in `figures`."""
    paper_page = result.plan.paper
    lines = [*_header(result, command, stamp), *_conclusion_section(result),
             *(_paper_section(result) if paper_page else []), "## Matched models", ""]
    for study in result.gated_studies:
        lines += _study_section(study, result.gated[result.gated.study == study.name],
                                result.responses, out, figures)
    if not result.refinements.empty:
        # the unrefined rows' step, the largest
        lines += refine_section(result.refinements, float(max(result.gated.opensees_step_s)))
    if not result.statistics.empty:
        lines += statistics_section(result.statistics)
    if not result.contact.empty:
        lines += _contact_section(result.contact)
    if not result.budget.empty:
        lines += _budget_section(result)
    if not result.convergence.empty:
        lines += convergence_section(result.convergence, result.gated_studies)
    else:
        lines += ["## Convergence", "",
                  "No convergence study ran (a bridge file's [verify] table with "
                  "`convergence = false`): no row's discretisation error is estimated, and "
                  "every row's *FE converged* reads \"not studied\".", ""]
    if not result.separation.empty:
        lines += _separation_section(result.separation, out, figures)
    if not result.records.empty:
        lines += records_section(result.records, result.record_responses,
                                 result.record_motions, out, figures)
    if not result.keys.empty:
        lines += key_section(result.keys, result.key_responses, out, figures, paper_page,
                             result.convergence, result.key_refinements)
    return lines + ["## Parameter set", "", parameter_table(result.bridge), ""]


def _summary(result, command: str, stamp: str, figures: list) -> dict:
    """table1.json: the verdict, the bridge, every table, and what the page's sentences
    about the budget and the late starts rest on."""
    first = result.gated_studies[0]
    tables = {"gated": "gated", "budget": "budget", **TABLES}
    return {
        "generated": stamp, "command": command, "wall_time_s": result.wall_time_s,
        "pass": result.passed, "verdict": verdict_words(result), "failures": result.failures,
        "bridge": result.bridge.to_dict(),
        "supports": list(result.responses[(first.name, first.periods[0])][0].supports),
        "figures": figures,
        **{name: getattr(result, attr).to_dict(orient="records")
           for name, attr in tables.items()},
        "budget_findings": (asdict(error_budget.judge(result.budget, result.responses))
                            if not result.budget.empty else None),
        "late_starts": [asdict(x) for x in late_starts.explain(result.keys, result.convergence)]
        if not result.keys.empty else [],
    }


def write(result, command: str, out: Path = REPORTS) -> dict:
    """Render a `compare.verify.analysis.VerifyResult` into `out`: table1.md, convergence.md,
    the CSV tables, the figures and table1.json (its summary, returned). Sections the plan
    did not run (the paper's columns, the budget, the survey, records, shear keys) are left
    out."""
    out.mkdir(parents=True, exist_ok=True)
    pd.concat([result.gated, result.budget], ignore_index=True).to_csv(
        out / "table1.csv", index=False, float_format="%.6g")
    for name, attr in TABLES.items():
        df = getattr(result, attr)
        if not df.empty:
            df.to_csv(out / f"{name}.csv", index=False, float_format="%.6g")
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    figures: list[str] = []
    (out / "table1.md").write_text("\n".join(_page(result, command, stamp, out, figures)))
    if not result.convergence.empty:
        (out / "convergence.md").write_text("\n".join([
            "# Convergence of the Table 1 peaks", "", f"Generated by `{command}` on {stamp}.",
            "", "## OpenSees: time step and mesh", "",
            markdown_table(result.convergence, _conv_columns(result.convergence)), "",
            "## Analytic: modes per state", "",
            markdown_table(result.convergence, MODES_COLUMNS), ""]))
    summary = _summary(result, command, stamp, figures)
    (out / "table1.json").write_text(json.dumps(summary, indent=2, default=json_default))
    return summary


RECORD_COLUMNS = {
    "record": ("record", 0), "duration_s": ("length [s]", 2), "horizon_s": ("horizon [s]", 3),
    "predictability_s": ("predictable [s]", 3),
    "pier_top_y_analytic_mm": ("pier top an [mm]", 2), "pier_top_y_difference_pct": ("diff. [%]", 2),
    "girder_y_analytic_mm": ("girder an [mm]", 2), "girder_y_difference_pct": ("diff. [%]", 2),
    "bearing_y_analytic_mm": ("bearing an [mm]", 2), "bearing_y_difference_pct": ("diff. [%]", 2),
    "first_separation_analytic_s": ("t1 an [s]", 4),
    "first_separation_difference_s": ("t1 FE - an [s]", 6),
    "worst_start_difference_s": ("worst start FE - an [s]", 6),
    "analytic_vertical_modes": ("modes an", 0),
    "analytic_verdict": ("modal check an", 0), "opensees_verdict": ("discr. check FE", 0),
    "dcr_moment_analytic": ("DCR_M an", 2), "dcr_moment_opensees": ("DCR_M FE", 2),
    "within_tolerance": ("peaks within tol.", 0),
}
BEYOND_COLUMNS = {
    "record": ("record", 0), "horizon_s": ("from [s]", 3),
    "separations_analytic": ("sep. an (all)", 0), "separations_opensees": ("sep. FE (all)", 0),
    "rate_per_s_analytic": ("sep./s an", 2), "rate_per_s_opensees": ("sep./s FE", 2),
    "open_fraction_analytic": ("open an", 3), "open_fraction_opensees": ("open FE", 3),
    "peak_lift_mm_analytic": ("lift an [mm]", 2), "peak_lift_mm_opensees": ("lift FE [mm]", 2),
    "peak_contact_MN_analytic": ("N max an [MN]", 2),
    "peak_contact_MN_opensees": ("N max FE [MN]", 2),
}


def records_summary(df: pd.DataFrame) -> list[str]:
    """What the record rows show, from their numbers (a multi-span bridge's rows are per
    record and support: a record's horizon and modes are every support's)."""
    records = df.drop_duplicates("record")
    whole = records[records.whole_record.astype(bool)]
    cut = records[~records.whole_record.astype(bool)]
    failed = set(df[~df.within_tolerance.astype(bool)].record)
    differences = df[[f"{c}_difference_pct" for c in RECORD_QUANTITIES]].abs().max(axis=1)
    worst = df.loc[differences.idxmax()]
    at = f", support {int(worst.support)}" if several_supports(df) else ""
    lines = [f"{len(records) - len(failed)} of {len(records)} records have every peak within "
             f"{gates.PULSE_TOLERANCE_PCT['pier_top_y']:g} % up to their horizon; the largest "
             f"difference is {differences.max():.2f} % ({worst.record}{at})."]
    refined = records[records.analytic_vertical_modes > records.analytic_n_modes]
    if not refined.empty:
        lines.append("The analytic solver's modal check refined the vertical modes for "
                     + "; ".join(f"{r.record} ({r.analytic_modal_check})"
                                 for r in refined.itertuples()) + ".")
    if not whole.empty:
        lines.append(f"The two solvers' events match one to one over the whole record for "
                     f"{', '.join(whole.record)}.")
    if not cut.empty:
        parts = ", ".join(f"{r.record} at {r.horizon_s:.3f} s of {r.duration_s:.2f} s"
                          for r in cut.itertuples())
        lines.append(f"The event sequences part before the end of {parts}: the peaks are "
                     "compared up to there, and the statistics after it are shown, not gated.")
        physics = cut[cut.at_predictability.astype(bool)]
        solvers = cut[~cut.at_predictability.astype(bool)]
        if not physics.empty:
            lines.append(
                "For " + ", ".join(f"{r.record} ({r.horizon_s:.3f} s against "
                                   f"{r.predictability_s:.3f} s)" for r in physics.itertuples())
                + " the solvers' horizon reaches the analytic solver's own predictability "
                "horizon (its events against its own with the input scaled by 1 + "
                f"{PERTURBATION:g}): the solvers agree as well as the physics allows.")
        if not solvers.empty:
            lines.append(
                "For " + ", ".join(f"{r.record} ({r.horizon_s:.3f} s against "
                                   f"{r.predictability_s:.3f} s)" for r in solvers.itertuples())
                + " the solvers part before the analytic solver's predictability horizon "
                f"(input scaled by 1 + {PERTURBATION:g}): there the difference between the "
                "two solvers sets the horizon, not the physics.")
    return lines


def records_section(df: pd.DataFrame, responses: dict, motions: dict, out: Path,
                    figures: list) -> list[str]:
    """The record rows (`compare.records.analysis`), with an overlay for each record that
    separates, its ground motion (`motions`: record name -> `GroundMotion`) above."""
    lines = ["## Records", "",
             "Each record through both solvers (matched models). The *horizon* is the time up "
             "to which their separations and re-contacts match one to one (same kind, start "
             "within one output step); *predictable* is the analytic solver's horizon with "
             "itself when the input is scaled by 1 + "
             f"{PERTURBATION:g}, how far ahead the bouncing is predictable at all. The peaks "
             "(analytic, and the OpenSees difference) are taken up to the horizon and gated.",
             "", " ".join(records_summary(df)), "",
             markdown_table(df, _per_support(df, RECORD_COLUMNS)), "",
             *capacity_lines(df, record_name),
             "After the horizon, not gated: the separations per second, the fraction of the "
             "time the bearing is open, the peak lift of the girder off the bearing and the "
             "peak contact force (the separation counts are over the whole record).", "",
             markdown_table(df, _per_support(df, BEYOND_COLUMNS)), ""]
    for r in df.itertuples():
        if r.separations_analytic == 0 and r.separations_opensees == 0:
            continue
        support, end = int(r.support), getattr(r, "abutment", False) is True
        named = several_supports(df)
        at = f"_{'abutment' if end else 'support'}{support}" if named else ""
        name = f"record_{r.record}{at}.png"
        parted = not r.whole_record
        where = "" if not named else (f", abutment {support}" if end
                                      else f", interior support {support}")
        rows = plots.rows_at(responses[(r.record, "analytic")], support) if named else {}
        plots.overlay([responses[(r.record, "analytic")], responses[(r.record, "opensees")]],
                      out / name, f"Record {r.record}{where}",
                      horizon=r.horizon_s if parted else None, motion=motions.get(r.record),
                      **rows)
        figures.append(name)
        lines += [f"![{record_name(r)}]({name})", ""]
    return lines


def _per_support(df: pd.DataFrame, columns: dict, after: str | None = None) -> dict:
    """`columns` with the support after the column `after` (default the first) where the
    rows are of several supports (`several_supports`), and whether it is an abutment where
    they say."""
    if not several_supports(df):
        return columns
    items = list(columns.items())
    at = 1 if after is None else [name for name, _ in items].index(after) + 1
    # on abutment bearings, whether the row's support is an abutment (0 or N)
    place = [("abutment", ("abutment", 0))] if "abutment" in df.columns else []
    return dict(items[:at] + [("support", ("support", 0))] + place + items[at:])


def several_supports(df: pd.DataFrame) -> bool:
    """Whether rows (each carrying its `support`) are of more than one bearing: only then
    does a table show the support, a sentence name it, a figure's name carry it (the
    paper's bridge has one, support 1)."""
    return "support" in df.columns and (df.support.nunique() > 1 or "abutment" in df.columns)


def json_default(x):
    """numpy scalars for `json.dumps` (`default=`): as Python numbers, NaN and inf as null."""
    if isinstance(x, (np.floating, np.integer)):
        return None if isinstance(x, np.floating) and not np.isfinite(x) else x.item()
    if isinstance(x, np.bool_):
        return bool(x)
    raise TypeError(type(x))


def output_folder(plan) -> Path:
    """Where a plan's page goes: reports/ for the paper's, reports/<bridge name>/ otherwise."""
    return REPORTS if plan.paper else REPORTS / plan.name
