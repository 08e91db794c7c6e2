"""Renders the verification results into reports/: Markdown pages, CSV tables, JSON, PNGs."""
from __future__ import annotations

import json
import math
import platform
from datetime import datetime, timezone
from importlib.metadata import version as _package_version
from pathlib import Path

import numpy as np
import pandas as pd

import bridge as problem
from bridge import Bridge

from . import demands, paper, plots, separation

REPORTS = Path(__file__).resolve().parent.parent / "reports"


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
    src, unit = problem.sources(), problem.units()
    lines = ["| parameter | value | unit | source |", "|---|---|---|---|"]
    for name, value in bridge.to_dict().items():
        if name == "variant":
            continue
        flag = " **(assumed)**" if src[name].startswith("assumed") else ""
        lines.append(f"| `{name}` | {value:.6g} | {unit[name]} | {src[name]}{flag} |")
    return "\n".join(lines)


ROW_COLUMNS = {
    "period_s": ("T [s]", 2), "quantity": ("peak of", 0),
    "analytic_mm": ("analytic [mm]", 2), "opensees_mm": ("OpenSees [mm]", 2),
    "difference_pct": ("diff. [%]", 2), "tolerance_pct": ("tol. [%]", 0),
    "verdict": ("verdict", 0), "history_error_pct": ("history err. [%]", 1),
    "sg_magnitude": ("S-G M", 3), "sg_phase": ("S-G P", 3), "sg_combined": ("S-G C", 3),
    "separations_analytic": ("sep. an", 0), "separations_opensees": ("sep. FE", 0),
    "first_separation_analytic_s": ("t1 an [s]", 5),
    "first_separation_difference_s": ("t1 FE - an [s]", 6),
}
PAPER_COLUMNS = {
    "period_s": ("T [s]", 2), "analytic_mm": ("analytic [mm]", 2),
    "opensees_mm": ("OpenSees [mm]", 2), "difference_pct": ("diff. [%]", 2),
    "paper_analytic_mm": ("paper analytic [mm]", 2),
    "paper_opensees_mm": ("paper OpenSees [mm]", 2), "paper_error_pct": ("paper error [%]", 2),
}
CONV_COLUMNS = {
    "period_s": ("T [s]", 2), "quantity": ("peak of", 0),
    "fe_step_0.001_mm": ("FE 1e-3 s", 3), "fe_step_0.0005_mm": ("FE 5e-4 s", 3),
    "fe_step_0.00025_mm": ("FE 2.5e-4 s", 3), "fe_step_order": ("p (step)", 2),
    "fe_step_gci_pct": ("GCI step [%]", 3),
    "fe_mesh_10_mm": ("FE 10 el", 3), "fe_mesh_20_mm": ("FE 20 el", 3),
    "fe_mesh_40_mm": ("FE 40 el", 3), "fe_mesh_order": ("p (mesh)", 2),
    "fe_mesh_error_pct": ("mesh err. [%]", 3),
}
MODES_COLUMNS = {
    "period_s": ("T [s]", 2), "quantity": ("peak of", 0),
    "analytic_5_modes_mm": ("5 modes [mm]", 3), "analytic_10_modes_mm": ("10 modes [mm]", 3),
    "analytic_20_modes_mm": ("20 modes [mm]", 3),
    "analytic_modes_error_pct": ("5 vs 20 [%]", 3), "difference_pct": ("an vs FE [%]", 2),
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
}


def key_section(keys: pd.DataFrame, key_responses: dict, out: Path, figures: list) -> list[str]:
    """The shear-key and demand-capacity comparison (issue 6)."""
    M_u, V_N = keys.moment_capacity_MN_m.iloc[0], keys.shear_key_capacity_MN.iloc[0]
    ok = demands.passed(keys)
    lines = [
        "## Shear keys and demand-capacity ratios (paper §3.2)", "",
        "Both solvers with the shear keys on (gap d, cushion K_p, compression only, both "
        "sides; `shear_keys=True`), matched otherwise. Analytic: each key engaged is one more "
        "switched state of stiffness K_h + K_p or K_p, impact and release located on the "
        "exact solution (Eq 34; it replaces the paper's convolution equation, Eq 35-36). "
        f"Capacities from the assumed section (parameter table): M_u = {M_u:.2f} MN m "
        f"(Eq 32 at the static axial load), V_N = {V_N:.2f} MN (Eq 37). The paper's pair "
        "8.38 MN m at DCR_M = 1.73 implies M_u = 4.84 MN m; the code-typical section here "
        "is stronger, and the baseline pier's moments are larger than the paper's (its "
        "reported moment and displacements imply a taller or more flexible pier than the "
        "assumed H = 6 m), so the DCR_M values are not comparable with the paper's.", "",
        f"Gate: **{'pass' if ok else 'FAIL'}** (the same number of collisions, peak collision "
        f"forces within {demands.FORCE_TOLERANCE_PCT:g} %, the first collision's start within "
        "one output step; how many of the later starts stay within a step is shown, not "
        "gated: after tens of separations the late impacts drift by a few steps).", "",
        markdown_table(keys, KEY_COLUMNS), "",
    ]
    for period, vh in demands.CASES:
        an = key_responses[("keys", "analytic", period, vh)]
        fe = key_responses[("keys", "opensees", period, vh)]
        name = f"keys_T{period:g}_vh{vh:g}.png"
        plots.key_overlay([an, fe], out / name, f"Shear-key collisions, T = {period:g} s, "
                          f"V/H = {vh:g}")
        figures.append(name)
        lines += [f"![shear keys, T = {period:g} s]({name})", ""]
    return lines


def _study_section(study, df, responses, out: Path, figures: list) -> list[str]:
    lines = [f"### {study.title}", ""]
    if study.note:
        lines += [study.note, ""]
    lines += [f"Analytic options: `{study.analytic_options}`; OpenSees options: "
              f"`{study.fem_options}`.", "", markdown_table(df, ROW_COLUMNS), ""]
    for period in study.periods:
        an, fe = responses[(study.name, period)]
        name = f"table1_{study.name}_T{period:g}.png"
        plots.overlay([an, fe], out / name, f"{study.title}\nT = {period:g} s")
        figures.append(name)
        lines += [f"![{study.name}, T = {period:g} s]({name})", ""]
    return lines


def row_failures(gated: pd.DataFrame) -> list[str]:
    """One sentence per failed check of the Table 1 rows (empty when all pass)."""
    out = []
    for _, r in gated.iterrows():
        where = f"{r['study']}, T = {r['period_s']:g} s, {r['quantity']}"
        if not r["within_tolerance"]:
            out.append(f"{where}: peak difference {r['difference_pct']:+.2f} % "
                       f"(tolerance {r['tolerance_pct']:g} %)")
        if not r["first_separation_within_step"]:
            out.append(f"{where}: {r['separations_analytic']:.0f} analytic against "
                       f"{r['separations_opensees']:.0f} OpenSees separations, first-separation "
                       f"time difference {r['first_separation_difference_s']:.3g} s "
                       "(more than one output step, or one solver alone separates)")
    return out


def failures(gated: pd.DataFrame, keys: pd.DataFrame) -> list[str]:
    """One sentence per failed check of the verify gate: the Table 1 rows, then the
    shear-key rows (`compare.demands.failures`); empty when it passes."""
    return row_failures(gated) + demands.failures(keys)


def conclusion(gated: pd.DataFrame, budget: pd.DataFrame) -> list[str]:
    """Plain sentences from the numbers."""
    lines = []
    for name, df in gated.groupby("study", sort=False):
        worst = df.loc[df["difference_pct"].abs().idxmax()]
        ok = not row_failures(df)
        lines.append(
            f"- **{name}**: {'all rows within tolerance' if ok else 'rows out of tolerance'}; "
            f"largest peak difference {worst['difference_pct']:+.2f} % ({worst['quantity']}, "
            f"T = {worst['period_s']:g} s); largest first-separation difference "
            f"{np.nanmax(np.abs(df['first_separation_difference_s'].to_numpy()), initial=0.0):.2e} s.")
    if not budget.empty:
        pier = budget[(budget.study == "paper_fe") & (budget.quantity == "pier top")]
        gaps = ", ".join(f"{d:+.1f} %" for d in pier.difference_pct)
        published = ", ".join(f"{v['error_pct']:+.2f} %" for v in paper.TABLE1.values())
        lines.append(
            f"- **Error budget**: with OpenSees built the paper's way the pier-top differences "
            f"become {gaps} at T = {', '.join(f'{t:g}' for t in pier.period_s)} s (the paper: "
            f"{published}).")
        parts = {}
        for name in ("paper_fe_linear", "paper_fe_dashpot"):
            rows = budget[(budget.study == name) & (budget.quantity == "pier top")]
            parts[name] = (rows.difference_pct.abs().max(), rows.history_error_pct.max())
        damping, linear = parts["paper_fe_dashpot"], parts["paper_fe_linear"]
        lines.append(
            f"  Changing only the damping (a bearing dashpot in OpenSees against the modal "
            f"damping of Eq 15 in the analytic model, as the paper's two models did) moves the "
            f"pier-top peaks by up to {damping[0]:.1f} %; changing only the vertical model "
            f"(a linear spring, no decoupling) moves them by up to {linear[0]:.2f} % but the "
            f"histories by up to {linear[1]:.0f} %, because the pier-top peak comes before the "
            f"first separation. So the gaps of the paper's size come from its two solvers "
            f"damping different things, not from the analytic method.")
    return lines


def write(bridge: Bridge, results: dict, command: str, wall_time_s: float,
          out: Path = REPORTS) -> dict:
    """Write the verify report. `results` holds the studies, tables and responses."""
    out.mkdir(parents=True, exist_ok=True)
    gated, budget = results["gated"], results["budget"]
    conv, sep = results["convergence"], results["separation"]
    responses, studies = results["responses"], results["studies"]
    pd.concat([gated, budget], ignore_index=True).to_csv(out / "table1.csv", index=False,
                                                         float_format="%.6g")
    conv.to_csv(out / "convergence.csv", index=False, float_format="%.6g")
    sep.to_csv(out / "separation.csv", index=False, float_format="%.6g")

    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    versions = (f"Python {platform.python_version()}, openseespy {_package_version('openseespy')}, "
                f"numpy {_package_version('numpy')}, scipy {_package_version('scipy')}")
    figures: list[str] = []
    fixed = gated[gated.study == "fixed"]
    failed = failures(gated, results["keys"])
    ok = not failed
    L = [
        "# Table 1 regenerated: the state-switching analytic model against OpenSees",
        "",
        f"Generated by `{command}` on {stamp} in {wall_time_s:.0f} s ({versions}). Every number "
        "on this page comes from that run, except the paper's own values, which are labelled.",
        "",
        "**How to read it.** Peaks are max |u(t)| of horizontal displacements relative to the "
        "ground, in mm. *diff.* is 100 (OpenSees / analytic - 1), the analytic result being the "
        "reference as in the paper. *History err.* is 100 max|u_FE - u_an| / max|u_an| over "
        "the whole 3 s. *S-G M, P, C* are the Sprague-Geers magnitude, phase and combined "
        "metrics (0 is a perfect match). The verdict is *exact* (|diff.| <= 1 %, the solvers' "
        "own numerical error), *acceptable* (<= 5 %) or *not acceptable*. *t1* is the first "
        "separation time (Eq 2).",
        "",
        "**Matched models** mean the same physics on both sides: the same parameters, the "
        "vertical bearing compression-only in both (Eq 1), the horizontal bearing decoupled "
        "while the girder is lifted and re-engaged unstrained where it lands (`switching="
        "\"full\"`), and the same damping (zeta = 2 % on the horizontal modes of the current "
        "state, none vertically). The analytic side keeps 5 exact modes per state (the "
        "paper's choice); OpenSees has 20 elements per span and 10 in the pier, consistent "
        "mass, and a Newmark step of at most 2.5e-4 s.",
        "",
        "## Conclusion",
        "",
        f"`make verify` result: **{'pass' if ok else 'FAIL'}**. The gate: every gated row "
        "within its tolerance (pier top 2 %, girder and bearing 5 %, contact state 1 %, "
        "near-fault pulse 2 %), every first separation within one output step, and the "
        "shear-key collisions matched (same count, peak force within 5 %, first start within "
        "one step)." + ("" if ok else " Failed:"),
        "",
        *[f"- {line}" for line in failed],
        *([""] if failed else []),
        *conclusion(gated, budget),
        "",
        "## The paper's Table 1 beside ours",
        "",
        "Pier-top peaks at V/H = 0.65, matched models. The paper's values are from its "
        "Table 1; its parameters differ from ours where ours are assumed (parameter table "
        "below), so the absolute peaks are not expected to agree — the differences are.",
        "",
        markdown_table(fixed[fixed.quantity == "pier top"], PAPER_COLUMNS),
        "",
        "At T = 0.2 s the pier-top peak comes before the first separation; the girder and "
        "bearing rows of the full tables show what the switching does.",
        "",
        "## Matched models",
        "",
    ]
    for study in studies["gated"]:
        L += _study_section(study, gated[gated.study == study.name], responses, out, figures)
    L += ["## Error budget: why the paper's gaps are 4-9 %", "",
          "The same analytic rows against OpenSees models built as the paper's §4 describes "
          "them. Each variant changes one modelling choice of the finite-element side.", ""]
    for study in studies["budget"]:
        df = budget[budget.study == study.name]
        L += [f"### {study.title}", "", study.note, "", markdown_table(df, ROW_COLUMNS), ""]
    L += [
        "## Convergence",
        "",
        "OpenSees peaks at three analysis steps (default mesh) and three meshes (default "
        "step), with the observed order p and the grid convergence index (Roache, F_s = "
        "1.25) of the default run; V/H = 0.65, matched models. Where p is undefined (the "
        "three values are not monotone, or equal to round-off) the theoretical order 2 is used.",
        "",
        markdown_table(conv, CONV_COLUMNS),
        "",
        "Analytic peaks over the number of modes per state (its time integration is exact), "
        "and the source that dominates the difference between the two solvers:",
        "",
        markdown_table(conv, MODES_COLUMNS),
        "",
        "## Where the bearing separates (V/H = 0.65, a_H = 0.5 g)",
        "",
        separation.summary(sep),
        "",
        "At T = 0.2 s the paper reports seven separations and a horizontal relative "
        "displacement of 44.98 mm without and 77.15 mm with the vertical excitation (a factor "
        "of 1.72), without saying relative to what. Below are both readings: the girder "
        "relative to the ground, and the bearing deformation (girder minus pier top).",
        "",
        markdown_table(sep, SEPARATION_COLUMNS),
        "",
    ]
    plots.separation_survey(sep, out / "separation.png")
    figures.append("separation.png")
    L += ["![separation survey](separation.png)", ""]
    keys = results["keys"]
    keys.to_csv(out / "shear_keys.csv", index=False, float_format="%.6g")
    L += key_section(keys, results["key_responses"], out, figures)
    L += [
          "## Parameter set", "", parameter_table(bridge), ""]
    (out / "table1.md").write_text("\n".join(L))
    (out / "convergence.md").write_text("\n".join([
        "# Convergence of the Table 1 peaks", "", f"Generated by `{command}` on {stamp}.", "",
        "## OpenSees: time step and mesh", "", markdown_table(conv, CONV_COLUMNS), "",
        "## Analytic: modes per state", "", markdown_table(conv, MODES_COLUMNS), ""]))

    summary = {
        "generated": stamp, "command": command, "wall_time_s": wall_time_s,
        "pass": ok, "failures": failed, "bridge": bridge.to_dict(), "figures": figures,
        "gated": gated.to_dict(orient="records"), "budget": budget.to_dict(orient="records"),
        "convergence": conv.to_dict(orient="records"),
        "separation": sep.to_dict(orient="records"),
        "shear_keys": results["keys"].to_dict(orient="records"),
    }
    (out / "table1.json").write_text(json.dumps(summary, indent=2, default=_json_default))
    return summary


def _json_default(x):
    if isinstance(x, (np.floating, np.integer)):
        return None if isinstance(x, np.floating) and not np.isfinite(x) else x.item()
    if isinstance(x, np.bool_):
        return bool(x)
    raise TypeError(type(x))
