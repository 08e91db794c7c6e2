"""reports/studies.md: the paper's parametric studies, each computed
(`compare.studies.compute`), judged (`compare.studies.judge`), then drawn and worded here.

Every sentence is made from a `Judged` study's numbers and flags; every figure from the
study's table and histories. The judged findings go to studies.json beside the page, so
that what a verdict rests on can be read without the words.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from compare.render import plots
from compare.run.paths import REPORTS
from compare.studies import compute, judge
from compare.studies.compute import Context, StudyData
from compare.studies.judge import Judged

TITLES = {
    "fig5": "Fig 5: histories at T = 0.1, 0.2, 0.5 s",
    "fig6_7": "Figs 6-7: fixed vs dynamic V/H over excitation periods",
    "fig8": "Fig 8: arrival-time difference",
    "fig9_10": "Figs 9-10: girder span",
    "fig11": "Fig 11: pier-base moment over periods",
    "fig12": "Fig 12: DCR_M over amplitude",
    "fig13": "Fig 13: collision-force history at T = 0.2 s",
    "fig14": "Fig 14: collision force over periods",
    "fig15": "Fig 15: collision force vs V_N over amplitude",
}
STUDIES = compute.STUDIES


@dataclass(frozen=True)
class Claim:
    """One statement of the paper beside this project's result, in words."""

    paper: str
    ours: str
    verdict: str                        # "agrees", "differs" or "partly"


@dataclass
class StudyResult:
    """A study as its page shows it: the judged study, its claims in words, its note, and
    the figure and table files written."""

    name: str
    title: str
    figure: str
    table: str
    claims: list[Claim]
    notes: str
    judged: Judged


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def _spot(j: Judged) -> str:
    """The largest OpenSees-vs-analytic difference at the spot-check points, in words."""
    s = j.spot
    if s is None:
        return ""
    return (f"OpenSees spot checks at {s['points']} points: largest difference "
            f"{s['largest_pct']:+.2f} % ({s['x']} = {s['at']:g}).")


def _from(amplitude_g: float, largest_g: float) -> str:
    return (f"from {amplitude_g:g} g" if np.isfinite(amplitude_g)
            else f"nowhere up to {largest_g:g} g")


# ---- the claims in words, one function per study: (claims, note) ------------------------
def _fig5(j: Judged) -> tuple[list[Claim], str]:
    sep, amp = j.findings
    p, o = sep.paper, sep.ours
    claims = [
        Claim(f"Separation at T = 0.2 s ({p['separations_at_0.2']} times, F_min = 0), none "
              "at 0.1 s and 0.5 s.",
              f"Separations at 0.1/0.2/0.5 s: {o['separations_at_0.1']}/"
              f"{o['separations_at_0.2']}/{o['separations_at_0.5']}; F_min at 0.2 s = "
              f"{o['min_contact_force_MN_at_0.2']:.2f} MN.", sep.verdict),
        Claim(f"At T = 0.2 s the horizontal relative displacement grows from "
              f"{amp.paper['no_vertical_mm']} to {amp.paper['with_vertical_mm']} mm with the "
              f"vertical excitation (x {amp.paper['ratio']:.2f}).",
              f"{amp.ours['no_vertical_mm']:.2f} -> {amp.ours['with_vertical_mm']:.2f} mm "
              f"(x {amp.ours['ratio']:.2f}).", amp.verdict),
    ]
    f = j.facts
    note = ""
    if f["more_separations_than_paper"]:
        note = (f"{f['separations']} separations at T = 0.2 s against the paper's "
                f"{f['paper_separations']}: its count may be of separation episodes on its "
                "plotted resolution; ours counts every located opening (the shortest here "
                f"lasts {f['shortest_flight_ms']:.1f} ms).")
    return claims, note


def _fig6_7(j: Judged) -> tuple[list[Claim], str]:
    force, disp, peak, split = j.findings
    p, o = force.paper, force.ours
    d, q = disp.paper, disp.ours
    claims = [
        Claim(f"Dynamic V/H raises the peak contact force from {p['fixed_MN']} "
              f"to {p['dynamic_MN']} MN (Fig 6; T not stated).",
              f"At T = {o['period_s']} s: {o['fixed_MN']:.1f} -> {o['dynamic_MN']:.1f} MN. "
              f"Largest over 0.05-0.6 s: {o['largest_fixed_MN']:.1f} MN fixed (T = "
              f"{o['largest_fixed_period_s']:g} s), {o['largest_dynamic_MN']:.1f} MN dynamic "
              f"(T = {o['largest_dynamic_period_s']:g} s); dynamic larger at "
              f"{o['dynamic_larger_at']} of {o['periods']} periods.", force.verdict),
        Claim(f"The peak horizontal relative displacement under dynamic V/H is "
              f"{d['dynamic_mm']} mm, x {d['ratio']} the fixed one.",
              f"At T = {q['period_s']} s: {q['dynamic_mm']:.1f} mm, x {q['ratio']:.2f}. "
              f"Closest over the range: {q['closest_mm']:.1f} mm at T = "
              f"{q['closest_period_s']:g} s, x {q['closest_ratio']:.2f}.", disp.verdict),
        Claim(f"Both V/H models peak at T = {peak.paper['peak_period_s']:g} s (Fig 7).",
              f"Fixed peaks at T = {peak.ours['fixed_peak_period_s']:g} s, dynamic at T = "
              f"{peak.ours['dynamic_peak_period_s']:g} s.", peak.verdict),
        Claim("For T < 0.3 s the dynamic V/H gives larger peaks; for T >= 0.3 s the fixed one "
              "is slightly larger.",
              f"Dynamic >= fixed at {split.ours['dynamic_larger_below']} of "
              f"{split.ours['periods_below']} periods below 0.3 s; fixed >= dynamic at "
              f"{split.ours['fixed_larger_from']} of {split.ours['periods_from']} from 0.3 s.",
              split.verdict),
    ]
    return claims, _spot(j)


def _fig8(j: Judged) -> tuple[list[Claim], str]:
    band, small = j.findings
    p, o = band.paper, band.ours
    claims = [
        Claim(f"The peaks stay within {p['band_low']}-{p['band_high']} d_max for t_cr = "
              f"0-0.2 s (d_max: no vertical excitation); t_cr = 0.1 / 0.15 s give "
              f"{p['t_cr_0.1_mm']} / {p['t_cr_0.15_mm']} mm.",
              f"{o['band_low']:.2f}-{o['band_high']:.2f} d_max (d_max = {o['d_max_mm']:.1f} "
              f"mm); t_cr = 0.1 / 0.15 s: {o['t_cr_0.1_mm']:.1f} / {o['t_cr_0.15_mm']:.1f} mm.",
              band.verdict),
        Claim("The arrival-time difference has an effect, but not a large one.",
              f"Peak range over t_cr: {small.ours['lowest_mm']:.1f}-"
              f"{small.ours['highest_mm']:.1f} mm ({small.ours['range_pct']:.0f} %).",
              small.verdict),
    ]
    return claims, _spot(j)


def _fig9_10(j: Judged) -> tuple[list[Claim], str]:
    grows, diverge, resonance = j.findings
    claims = [
        Claim(f"Peak relative displacement {grows.paper['L30_mm']} mm at L = 30 m and "
              f"{grows.paper['L50_mm']} mm at L = 50 m: it grows with the span.",
              f"{grows.ours['L30_mm']:.1f} mm at 30 m, {grows.ours['L50_mm']:.1f} mm at 50 m.",
              grows.verdict),
        Claim(f"With and without vertical excitation the peaks part from L = "
              f"{diverge.paper['diverges_from_span_m']:g} m.",
              f"Ratio with/without first above {diverge.ours['ratio_above']:g} at L = "
              f"{diverge.ours['diverges_from_span_m']:g} m.", diverge.verdict),
        Claim(f"Without vertical excitation the peak is largest at L = "
              f"{resonance.paper['no_vertical_peak_span_m']:g} m (resonance), then decreases.",
              f"Largest at L = {resonance.ours['no_vertical_peak_span_m']:g} m.",
              resonance.verdict),
    ]
    f = j.facts
    L_paper = f["paper_span_m"]
    note = (f"The first horizontal contact-state period is {f['resonant_T1_s']:.3f} s at "
            f"L = {f['resonant_span_m']:g} m and {f['paper_span_T1_s']:.3f} s at {L_paper:g} m "
            "(column T1_horizontal_s); without vertical excitation the peak is largest at "
            f"L = {f['no_vertical_peak_span_m']:g} m.")
    if f["paper_span_off_resonance"]:
        note += (f" The paper's resonance at {L_paper:g} m needs a first period near 0.2 s "
                 f"there; this bridge has {f['paper_span_T1_s']:.3f} s.")
        if f["paper_span_near_fig7"]:
            note += (f" That is close to the {f['fig7_peak_period_s']:g} s at which the "
                     "paper's Fig 7 peaks: the pier that reproduces Fig 7 cannot also give "
                     f"Fig 10's resonance at {L_paper:g} m under T = 0.2 s, so the two "
                     "figures cannot both hold for one bridge unless the span study used "
                     "another period.")
    return claims, note + " " + _spot(j)


def _fig11(j: Judged) -> tuple[list[Claim], str]:
    (peak,) = j.findings
    p, o = peak.paper, peak.ours
    claims = [
        Claim(f"The flexural demand grows with the period; peak {p['peak_moment_MN_m']} "
              f"MN m at T = {p['peak_period_s']} s, DCR_M = {p['dcr']}.",
              f"Peak {o['peak_moment_MN_m']:.1f} MN m at T = {o['peak_period_s']:g} s, "
              f"DCR_M = {o['dcr']:.2f} (M_u = {o['moment_capacity_MN_m']:.2f} MN m); rising "
              f"up to 0.3 s: {_yes(o['rising_to_0.3_s'])}.", peak.verdict),
    ]
    f = j.facts
    note = (f"The peak moment is {f['times_paper']:.1f} times the paper's. With M = 3 E_c I_c "
            f"u_top / H^2, the paper's own {f['u_top_low_mm']:.0f}-{f['u_top_high_mm']:.0f} mm "
            f"pier-top displacements (Table 1) give {f['paper_moment_MN_m']} MN m for H = "
            f"{f['height_low_m']:.0f}-{f['height_high_m']:.0f} m; this bridge has H = "
            f"{f['pier_height_m']:g} m. ")
    return claims, note + _spot(j)


def _fig12(j: Judged) -> tuple[list[Claim], str]:
    monotone, larger = j.findings
    o = larger.ours
    claims = [
        Claim("Peak DCR_M rises about monotonically with the amplitude, with and without "
              "vertical motion.",
              f"Monotone with vertical: {_yes(monotone.ours['with_vertical'])}; "
              f"without: {_yes(monotone.ours['without'])}.", monotone.verdict),
        Claim("With vertical motion DCR_M is consistently larger.",
              f"Larger or equal at {o['larger_at']} of {o['amplitudes']} amplitudes; at 0.5 g "
              f"{o['with_vertical_at_0.5_g']:.2f} vs {o['without_at_0.5_g']:.2f}.",
              larger.verdict),
    ]
    return claims, _spot(j)


def _fig13(j: Judged) -> tuple[list[Claim], str]:
    (collision,) = j.findings
    p = collision.paper

    def said(row):
        if not row["collisions"]:
            return f"V/H = {row['vh']:.2f}: no collision"
        return (f"V/H = {row['vh']:.2f}: {row['collisions']} collisions, the first "
                f"{row['first_impact_s']:.3f}-{row['first_release_s']:.3f} s, peak "
                f"{row['peak_force_MN']:.2f} MN")

    claims = [
        Claim(f"At T = 0.2 s (V/H = 0.65) the girder hits the shear key at t = "
              f"{p['onset_s']} s, the force peaks at {p['peak_MN']} MN, contact ends "
              f"at {p['end_s']} s.", "; ".join(said(r) for r in collision.ours["ratios"]) + ".",
              collision.verdict),
    ]
    f = j.facts

    def reach(row):
        return ("never reaches the key" if not row["collisions"]
                else f"reaches the key {row['collisions']} times")

    fixed, strong = f["fixed"], f["strong"]
    note = (f"Gap d = {f['gap_mm']:g} mm is assumed (the paper gives none): at V/H = "
            f"{fixed['vh']:.2f} the bearing deforms at most {fixed['bearing_peak_mm']:.0f} mm "
            f"at T = 0.2 s and {reach(fixed)}; at V/H = {strong['vh']:.2f} it deforms "
            f"{strong['bearing_peak_mm']:.0f} mm and {reach(strong)}.")
    return claims, note


def _fig14(j: Judged) -> tuple[list[Claim], str]:
    (peak,) = j.findings
    o = peak.ours
    claims = [
        Claim(f"The collision force is largest at T = {peak.paper['peak_period_s']} s and "
              "small at T = 0.1 s and 0.4 s.",
              f"Largest at T = {o['peak_period_s']:g} s ({o['peak_MN']:.2f} MN); at 0.1 / "
              f"0.4 s: {o['at_0.1_s_MN']:.2f} / {o['at_0.4_s_MN']:.2f} MN.", peak.verdict),
    ]
    return claims, _spot(j)


def _fig15(j: Judged) -> tuple[list[Claim], str]:
    exceeds, larger = j.findings
    o = exceeds.ours
    largest = o["largest_amplitude_g"]
    claims = [
        Claim(f"With vertical motion the collision force exceeds V_N from about "
              f"{exceeds.paper['exceeds_capacity_at_g']} g; without it only at stronger "
              "shaking.",
              f"V_N = {o['capacity_MN']:.2f} MN exceeded "
              f"{_from(o['with_vertical_from_g'], largest)} with vertical motion, "
              f"{_from(o['without_from_g'], largest)} without.", exceeds.verdict),
        Claim("With vertical motion the peak collision force is consistently larger.",
              f"Larger or equal at {larger.ours['larger_at']} of {larger.ours['amplitudes']} "
              "amplitudes.", larger.verdict),
    ]
    return claims, _spot(j)


WORDS = {"fig5": _fig5, "fig6_7": _fig6_7, "fig8": _fig8, "fig9_10": _fig9_10,
         "fig11": _fig11, "fig12": _fig12, "fig13": _fig13, "fig14": _fig14, "fig15": _fig15}


# ---- the figures, one function per study -------------------------------------------------
def _draw_fig5(data: StudyData, j: Judged, path: Path) -> None:
    n = len(compute.FIG5_PERIODS)
    first = data.histories[0]
    # on N spans, the pier whose bearing separates most at the first period
    busiest = max(first.piers, key=lambda k: len(first.event_times("separation", k)))
    plots.fig5(compute.FIG5_PERIODS, data.histories[:n], data.histories[n:], path,
               support=busiest)


def _draw_fig6_7(data: StudyData, j: Judged, path: Path) -> None:
    plots.versus(data.table, "period", "vh",
                 {"girder_y_m": ("peak girder displacement [mm]", 1e3),
                  "max_contact_force_N": ("peak contact force [MN]", 1e-6)},
                 path, "Figs 6-7: fixed V/H = 0.65 vs dynamic V/H (Eq 29)",
                 "excitation period T [s]")


def _draw_fig8(data: StudyData, j: Judged, path: Path) -> None:
    plots.versus(data.table, "delay", None,
                 {"girder_y_m": ("peak girder displacement [mm]", 1e3)}, path,
                 "Fig 8: arrival-time difference, T = 0.2 s, dynamic V/H", "t_cr [s]",
                 hlines={"d_max (no vertical)": 1e3 * data.bridge["d_max_m"]})


def _draw_fig9_10(data: StudyData, j: Judged, path: Path) -> None:
    plots.versus(data.table, "span", "vh", {"girder_y_m": ("peak girder displacement [mm]",
                                                          1e3)},
                 path, "Figs 9-10: span, T = 0.2 s, dynamic V/H vs none", "span L [m]")


def _draw_fig11(data: StudyData, j: Judged, path: Path) -> None:
    plots.versus(data.table, "period", None,
                 {"pier_base_moment_N_m": ("peak pier-base moment [MN m]", 1e-6)}, path,
                 "Fig 11: pier-base moment, V/H = 0.65", "excitation period T [s]",
                 hlines={"M_u (Eq 32)": 1e-6 * data.bridge["moment_capacity_N_m"]})


def _draw_fig12(data: StudyData, j: Judged, path: Path) -> None:
    plots.versus(data.table, "amplitude_g", "vh", {"dcr_moment": ("peak DCR_M [-]", 1.0)},
                 path, "Fig 12: peak DCR_M over amplitude, T = 0.25 s",
                 "horizontal amplitude a_H [g]", hlines={"DCR = 1": 1.0})


def _draw_fig13(data: StudyData, j: Judged, path: Path) -> None:
    rows = j.findings[0].ours["ratios"]
    labels = [f"V/H = {r['vh']:.2f}" + (" (Eq 29)" if dynamic else "")
              for r, dynamic in zip(rows, j.facts["dynamic_labels"])]
    first = data.histories[0]
    # on N spans, the pier whose keys strike hardest at V/H = 1.5
    hardest = max(first.piers, key=lambda k: first.peak("shear_key_force", support=k))
    at = "" if len(first.piers) == 1 else f", pier {hardest}"
    plots.key_overlay(data.histories, path,
                      f"Fig 13: shear-key collisions at T = 0.2 s{at} (analytic; grey: V/H = "
                      "1.5 separated)", labels=labels,
                      support=None if len(first.piers) == 1 else hardest)


def _draw_fig14(data: StudyData, j: Judged, path: Path) -> None:
    plots.versus(data.table, "period", "vh",
                 {"shear_key_force_N": ("peak collision force [MN]", 1e-6)}, path,
                 "Fig 14: peak collision force, V/H = 0.65 vs none", "excitation period T [s]")


def _draw_fig15(data: StudyData, j: Judged, path: Path) -> None:
    plots.versus(data.table, "amplitude_g", "vh",
                 {"shear_key_force_N": ("peak collision force [MN]", 1e-6)}, path,
                 "Fig 15: peak collision force vs V_N, T = 0.2 s", "horizontal amplitude a_H [g]",
                 hlines={"V_N (Eq 37)": 1e-6 * data.bridge["shear_key_capacity_N"]})


DRAW = {"fig5": _draw_fig5, "fig6_7": _draw_fig6_7, "fig8": _draw_fig8,
        "fig9_10": _draw_fig9_10, "fig11": _draw_fig11, "fig12": _draw_fig12,
        "fig13": _draw_fig13, "fig14": _draw_fig14, "fig15": _draw_fig15}


# ---- one study: compute, judge, draw, word -----------------------------------------------
def study(name: str, ctx: Context) -> StudyResult:
    """Run study `name` and write its PNG and CSV into ctx.out."""
    data = compute.STUDIES[name](ctx)
    judged = judge.JUDGES[name](data)
    ctx.out.mkdir(parents=True, exist_ok=True)
    DRAW[name](data, judged, ctx.out / f"{name}.png")
    data.table.to_csv(ctx.out / f"{name}.csv", index=False, float_format="%.6g")
    claims, note = WORDS[name](judged)
    return StudyResult(name, TITLES[name], f"{name}.png", f"{name}.csv", claims, note, judged)


def run(names: list[str] | None = None, **context) -> tuple[list[StudyResult], Path]:
    """Run the named studies (all by default) and write reports/studies.md and
    studies.json (a subset: studies_<names>.md and .json). Returns the results and the
    page written."""
    names = list(STUDIES) if names is None else names
    unknown = [n for n in names if n not in STUDIES]
    if unknown:
        raise ValueError(f"unknown studies {unknown}; known: {list(STUDIES)}")
    ctx = Context(**context)
    if (ctx.variant or ctx.base is not None) and "out" not in context:
        # a variant's or a bridge file's studies beside, not over, the baseline's
        ctx.out = REPORTS / ctx.bridge.variant
        ctx.out.mkdir(parents=True, exist_ok=True)
    results = [study(name, ctx) for name in names]
    return results, write_report(results, ctx)


def _audit_findings(ctx: Context) -> dict[str, str]:
    """Per study, what the audit (reports/audit.json, `python -m compare audit`) found for
    the groups of reported numbers its claims belong to: whether any bridge within the
    bounds meets them, from the audit's numbers."""
    path = REPORTS / "audit.json"
    if ctx.out != REPORTS:
        return {}
    if not path.exists():
        return {name: "not audited yet (`python -m compare audit`)" for name in STUDIES}
    groups = json.loads(path.read_text())["groups"]
    out: dict[str, list[str]] = {}
    for group, g in groups.items():
        if g["met"]:
            text = (f"[{group}](audit.md#{group}) met (typical miss {g['rms_pct']:.1f} %) "
                    "with " + ", ".join(f"{k} = {v:.3g}" for k, v in g["best"].items()))
        else:
            text = (f"[{group}](audit.md#{group}): the search found no bridge within the bounds "
                    f"that meets these numbers (typical miss {g['rms_pct']:.0f} %)")
        for name in g["claims"]:
            out.setdefault(name, []).append(text)
    return {k: "; ".join(v) for k, v in out.items()}


def _plain(value):
    """`value` with numpy scalars as Python ones and NaN as None, for JSON."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def write_json(results: list[StudyResult], path: Path) -> Path:
    """The judged studies (findings with the paper's and the run's numbers and the
    verdict, and the facts of their notes) as JSON."""
    path.write_text(json.dumps({r.name: _plain(asdict(r.judged)) for r in results}, indent=1))
    return path


def write_report(results: list[StudyResult], ctx: Context) -> Path:
    """reports/studies.md: each study's figure, table file and claims with verdicts; its
    judged findings in studies.json beside it."""
    claims = [(r, c) for r in results for c in r.claims]
    counts = {v: sum(c.verdict == v for _, c in claims) for v in ("agrees", "partly", "differs")}
    where = ("reports/table1.md" if ctx.out == REPORTS
             else "table1.md beside this page, once verified,")
    lines = [
        "# The paper's parametric studies, regenerated", "",
        "Generated by `make figures` (`python -m compare figures`). Every number here comes "
        "from that run: analytic solver, 5 exact modes per state, full switching, modal "
        f"damping; bridge `{ctx.bridge.variant}` ({where} lists its parameters, the "
        "assumed ones flagged)."
        + (" OpenSees spot checks are drawn as markers." if ctx.opensees else ""), "",
        "Peaks of the horizontal relative displacement are the girder's over the pier, "
        "relative to the ground. Where a verdict says *differs*, the paper's number is not "
        "reproduced by this bridge, and the last column says what the audit "
        "(`python -m compare audit`, reports/audit.md) found for those numbers: whether any "
        "bridge within the bounds of the unknown parameters meets them, and with which.", "",
        f"Verdicts: {counts['agrees']} agree, {counts['partly']} partly, "
        f"{counts['differs']} differ.", "",
        "| figure | the paper says | this project finds | verdict | the audit |",
        "|---|---|---|---|---|",
    ]
    audit = _audit_findings(ctx)
    for r, c in claims:
        found = audit.get(r.name, "") if c.verdict == "differs" else ""
        lines.append(f"| {r.name} | {c.paper} | {c.ours} | **{c.verdict}** | {found} |")
    lines.append("")
    for r in results:
        lines += [f"## {r.title}", "", f"![{r.name}]({r.figure})", "",
                  f"Table: [`{r.table}`]({r.table}).", ""]
        if r.notes:
            lines += [r.notes, ""]
    names = [r.name for r in results]
    # a partial run gets its own page, so it never replaces the full one
    stem = "studies" if names == list(STUDIES) else f"studies_{'_'.join(names)}"
    path = ctx.out / f"{stem}.md"
    path.write_text("\n".join(lines))
    write_json(results, ctx.out / f"{stem}.json")
    return path
