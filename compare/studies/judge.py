"""Each study's claims judged: the paper's numbers (`compare.audit.paper.FIGURES`) beside the
ones its run gave (`compare.studies.compute.StudyData`), with a verdict (agrees / partly /
differs, `compare.verify.gates.verdict`, the thresholds in `gates`).

A `Judged` study holds only numbers, flags and verdicts, no sentence:
`compare.render.studies_page` words them and writes them to studies.json beside the page.
Every judge is a pure function of the study's data.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import pandas as pd

from compare.audit import paper
from compare.studies.compute import AMPLITUDES_15_G, FIG13_RATIOS, SPANS_M, StudyData
from compare.verify import gates
from compare.verify.gates import verdict


@dataclass(frozen=True)
class Finding:
    """One claim of the paper judged. key : which claim of its study; paper : the paper's
    numbers it states; ours : the run's numbers it was judged on; verdict : "agrees",
    "partly" or "differs". Units are in the keys (mm, MN, s, g)."""

    key: str
    verdict: str
    paper: dict
    ours: dict


@dataclass
class Judged:
    """A study judged: its findings, the facts its notes are made of (numbers and the flags
    that say which note applies), and the OpenSees spot check's largest difference (None
    without OpenSees rows)."""

    name: str
    findings: list[Finding]
    facts: dict = field(default_factory=dict)
    spot: dict | None = None


def _analytic(table: pd.DataFrame) -> pd.DataFrame:
    return table[table.solver == "analytic"]


def spot_check(table: pd.DataFrame, x: str, y: str, by: list[str] | None = None
               ) -> dict | None:
    """The largest OpenSees-vs-analytic difference of column y at the spot-check points:
    {"points", "largest_pct", "x", "at"}, or None without OpenSees rows."""
    fe = table[table.solver == "opensees"]
    if fe.empty:
        return None
    keys = [x] + (by or [])
    merged = fe.merge(_analytic(table), on=keys, suffixes=("_fe", "_an"))
    diff = 100.0 * (merged[f"{y}_fe"] / merged[f"{y}_an"] - 1.0)
    worst = diff.abs().idxmax()
    return {"points": len(merged), "largest_pct": float(diff[worst]), "x": x,
            "at": merged[x][worst]}


# ---- §3.1 --------------------------------------------------------------------------------
def fig5(data: StudyData) -> Judged:
    r = data.table.set_index("period_s")
    claim = paper.FIGURES["fig5"]
    sep_ok = r.separations[0.2] > 0 and r.separations[0.1] == 0 and r.separations[0.5] == 0
    ratio_paper = claim["with_vertical_mm"] / claim["no_vertical_mm"]
    ratio = r.girder_peak_mm[0.2] / r.girder_peak_no_vertical_mm[0.2]
    count, stated = int(r.separations[0.2]), claim["separations_at_0.2"]
    findings = [
        Finding("separations", verdict(sep_ok and r.separations[0.2] == stated, sep_ok),
                {"separations_at_0.2": stated},
                {f"separations_at_{T:g}": int(r.separations[T]) for T in (0.1, 0.2, 0.5)}
                | {"min_contact_force_MN_at_0.2": r.min_contact_force_MN[0.2]}),
        Finding("amplification",
                verdict(abs(ratio / ratio_paper - 1) < gates.RELATIVE_AGREES,
                        ratio > gates.AMPLIFIED),
                {"no_vertical_mm": claim["no_vertical_mm"],
                 "with_vertical_mm": claim["with_vertical_mm"], "ratio": ratio_paper},
                {"no_vertical_mm": r.girder_peak_no_vertical_mm[0.2],
                 "with_vertical_mm": r.girder_peak_mm[0.2], "ratio": ratio}),
    ]
    return Judged("fig5", findings, {
        "more_separations_than_paper": count > stated, "separations": count,
        "paper_separations": stated, "shortest_flight_ms": 1e3 * r.shortest_flight_s[0.2]})


def fig6_7(data: StudyData) -> Judged:
    table = data.table
    an = _analytic(table)
    fixed = an[an.vh == 0.65].set_index("period")
    dyn = an[an.vh == "dynamic"].set_index("period")
    claim = paper.FIGURES["fig6"]
    at = 0.2
    nf, nd = fixed.max_contact_force_N[at] / 1e6, dyn.max_contact_force_N[at] / 1e6
    ratio = dyn.girder_y_m[at] / fixed.girder_y_m[at]
    peak_f, peak_d = fixed.girder_y_m.idxmax(), dyn.girder_y_m.idxmax()
    T7 = paper.FIGURES["fig7"]["peak_period_s"]
    short = [T for T in fixed.index if T < 0.3]
    larger = sum(dyn.girder_y_m[T] >= fixed.girder_y_m[T] for T in short)
    long_ = [T for T in fixed.index if T >= 0.3]
    fixed_larger = sum(fixed.girder_y_m[T] >= dyn.girder_y_m[T] for T in long_)
    # the paper's Fig 6 does not say its period: judge T = 0.2 s (its running example) and
    # the whole range, and say which period comes closest
    above = int((dyn.max_contact_force_N > fixed.max_contact_force_N).sum())
    ratios = dyn.girder_y_m / fixed.girder_y_m
    closest = (dyn.girder_y_m * 1e3 - claim["dynamic_mm"]).abs().idxmin()
    match = (abs(1e3 * dyn.girder_y_m[closest] / claim["dynamic_mm"] - 1) < gates.RELATIVE_AGREES
             and abs(ratios[closest] / claim["dynamic_over_fixed"] - 1) < gates.RELATIVE_AGREES)
    findings = [
        Finding("contact_force",
                verdict(nd > nf and dyn.max_contact_force_N.max() > fixed.max_contact_force_N.max(),
                        above >= len(fixed) // 2),
                {"fixed_MN": claim["contact_force_fixed_MN"],
                 "dynamic_MN": claim["contact_force_dynamic_MN"]},
                {"period_s": at, "fixed_MN": nf, "dynamic_MN": nd,
                 "largest_fixed_MN": 1e-6 * fixed.max_contact_force_N.max(),
                 "largest_fixed_period_s": fixed.max_contact_force_N.idxmax(),
                 "largest_dynamic_MN": 1e-6 * dyn.max_contact_force_N.max(),
                 "largest_dynamic_period_s": dyn.max_contact_force_N.idxmax(),
                 "dynamic_larger_at": above, "periods": len(fixed)}),
        Finding("displacement",
                verdict(abs(ratio / claim["dynamic_over_fixed"] - 1) < gates.RELATIVE_AGREES,
                        match),
                {"dynamic_mm": claim["dynamic_mm"], "ratio": claim["dynamic_over_fixed"]},
                {"period_s": at, "dynamic_mm": 1e3 * dyn.girder_y_m[at], "ratio": ratio,
                 "closest_mm": 1e3 * dyn.girder_y_m[closest], "closest_period_s": closest,
                 "closest_ratio": ratios[closest]}),
        Finding("peak_period",
                verdict(max(abs(peak_f - T7), abs(peak_d - T7)) <= gates.PERIOD_AGREES_S,
                        min(abs(peak_f - T7), abs(peak_d - T7)) <= gates.PERIOD_PARTLY_S),
                {"peak_period_s": T7},
                {"fixed_peak_period_s": peak_f, "dynamic_peak_period_s": peak_d}),
        Finding("short_and_long",
                verdict(larger == len(short) and fixed_larger == len(long_),
                        larger >= gates.MOSTLY * len(short)),
                {"split_period_s": 0.3},
                {"dynamic_larger_below": larger, "periods_below": len(short),
                 "fixed_larger_from": fixed_larger, "periods_from": len(long_)}),
    ]
    return Judged("fig6_7", findings, spot=spot_check(table, "period", "girder_y_m", ["vh"]))


def fig8(data: StudyData) -> Judged:
    table, d_max = data.table, data.bridge["d_max_m"]
    an = _analytic(table).set_index("delay")
    band = an.girder_y_m / d_max
    claim = paper.FIGURES["fig8"]
    lo, hi = claim["band_over_dmax"]
    spread = an.girder_y_m.max() / an.girder_y_m.min()
    findings = [
        Finding("band",
                verdict(band.min() >= lo - gates.BAND_SLACK and band.max() <= hi + gates.BAND_SLACK,
                        band.max() / band.min() < gates.SMALL_EFFECT),
                {"band_low": lo, "band_high": hi, "t_cr_0.1_mm": claim["t_cr_0.1_mm"],
                 "t_cr_0.15_mm": claim["t_cr_0.15_mm"]},
                {"band_low": band.min(), "band_high": band.max(), "d_max_mm": 1e3 * d_max,
                 "t_cr_0.1_mm": 1e3 * an.girder_y_m[0.1],
                 "t_cr_0.15_mm": 1e3 * an.girder_y_m[0.15]}),
        Finding("small_effect", verdict(spread < gates.SMALL_EFFECT), {},
                {"lowest_mm": 1e3 * an.girder_y_m.min(), "highest_mm": 1e3 * an.girder_y_m.max(),
                 "range_pct": 100 * (spread - 1)}),
    ]
    return Judged("fig8", findings, spot=spot_check(table, "delay", "girder_y_m"))


def fig9_10(data: StudyData) -> Judged:
    table = data.table
    first = table.drop_duplicates("span").set_index("span").T1_horizontal_s
    an = _analytic(table)
    dyn = an[an.vh == "dynamic"].set_index("span").girder_y_m
    hor = an[an.vh == 0.0].set_index("span").girder_y_m
    claim9, claim10 = paper.FIGURES["fig9"], paper.FIGURES["fig10"]
    gap = dyn / hor
    diverge = next((L for L in SPANS_M if gap[L] > gates.AMPLIFIED), float("nan"))
    findings = [
        Finding("grows", verdict(dyn[50.0] > dyn[30.0]),
                {"L30_mm": claim9["L30_mm"], "L50_mm": claim9["L50_mm"]},
                {"L30_mm": 1e3 * dyn[30.0], "L50_mm": 1e3 * dyn[50.0]}),
        Finding("diverge",
                verdict(abs(diverge - claim10["diverges_from_span_m"]) <= gates.SPAN_AGREES_M),
                {"diverges_from_span_m": claim10["diverges_from_span_m"]},
                {"diverges_from_span_m": diverge, "ratio_above": gates.AMPLIFIED}),
        Finding("resonance",
                verdict(abs(hor.idxmax() - claim10["no_vertical_peak_span_m"])
                        <= gates.SPAN_AGREES_M),
                {"no_vertical_peak_span_m": claim10["no_vertical_peak_span_m"]},
                {"no_vertical_peak_span_m": hor.idxmax()}),
    ]
    resonant = min(SPANS_M, key=lambda L: abs(first[L] - 0.2))
    L_paper = claim10["no_vertical_peak_span_m"]
    T7 = paper.FIGURES["fig7"]["peak_period_s"]
    facts = {"resonant_span_m": resonant, "resonant_T1_s": first[resonant],
             "paper_span_m": L_paper, "paper_span_T1_s": first[L_paper],
             "no_vertical_peak_span_m": hor.idxmax(), "fig7_peak_period_s": T7,
             "paper_span_off_resonance": abs(first[L_paper] - 0.2) > gates.PERIOD_AGREES_S,
             "paper_span_near_fig7": abs(first[L_paper] - T7) <= gates.PERIOD_PARTLY_S}
    return Judged("fig9_10", findings, facts, spot_check(table, "span", "girder_y_m", ["vh"]))


# ---- §3.2 --------------------------------------------------------------------------------
def fig11(data: StudyData) -> Judged:
    table, M_u = data.table, data.bridge["moment_capacity_N_m"]
    an = _analytic(table).set_index("period")
    claim = paper.FIGURES["fig11"]
    T_peak = an.pier_base_moment_N_m.idxmax()
    rising = bool(an.pier_base_moment_N_m[an.index <= 0.3].is_monotonic_increasing)
    findings = [
        Finding("peak",
                verdict(abs(T_peak - claim["peak_period_s"]) <= gates.PERIOD_AGREES_S and rising,
                        rising or abs(T_peak - claim["peak_period_s"]) <= gates.PERIOD_PARTLY_S),
                {"peak_moment_MN_m": claim["peak_moment_MN_m"],
                 "peak_period_s": claim["peak_period_s"], "dcr": claim["dcr"]},
                {"peak_moment_MN_m": 1e-6 * an.pier_base_moment_N_m.max(),
                 "peak_period_s": T_peak, "dcr": an.dcr_moment.max(),
                 "moment_capacity_MN_m": 1e-6 * M_u, "rising_to_0.3_s": rising}),
    ]
    times = an.pier_base_moment_N_m.max() / (1e6 * claim["peak_moment_MN_m"])
    # M = 3 E_c I_c u_top / H^2 (a cantilever): the pier height the paper's own pier-top
    # displacements (Table 1) and its moment imply, from Table 1's rows at T = 0.2 and
    # 0.4 s, on either side of Fig 11's peak period
    below = max(T for T in paper.TABLE1 if T <= claim["peak_period_s"])
    above = min(T for T in paper.TABLE1 if T > claim["peak_period_s"])
    u_top = [1e-3 * paper.TABLE1[T]["analytic_mm"] for T in (below, above)]
    heights = [np.sqrt(3.0 * data.bridge["pier_EI_N_m2"] * u / (1e6 * claim["peak_moment_MN_m"]))
               for u in u_top]
    facts = {"times_paper": times, "u_top_low_mm": 1e3 * min(u_top),
             "u_top_high_mm": 1e3 * max(u_top), "paper_moment_MN_m": claim["peak_moment_MN_m"],
             "height_low_m": min(heights), "height_high_m": max(heights),
             "pier_height_m": data.bridge["pier_height_m"]}
    return Judged("fig11", findings, facts,
                  spot_check(table, "period", "pier_base_moment_N_m"))


def fig12(data: StudyData) -> Judged:
    an = _analytic(data.table)
    with_v = an[an.vh == 0.65].set_index("amplitude_g").dcr_moment
    without = an[an.vh == 0.0].set_index("amplitude_g").dcr_moment
    larger = int((with_v >= without - 1e-12).sum())
    findings = [
        Finding("monotone",
                verdict(with_v.is_monotonic_increasing and without.is_monotonic_increasing,
                        without.is_monotonic_increasing), {},
                {"with_vertical": bool(with_v.is_monotonic_increasing),
                 "without": bool(without.is_monotonic_increasing)}),
        Finding("larger", verdict(larger == len(with_v), larger >= len(with_v) // 2), {},
                {"larger_at": larger, "amplitudes": len(with_v),
                 "with_vertical_at_0.5_g": with_v[0.5], "without_at_0.5_g": without[0.5]}),
    ]
    return Judged("fig12", findings, spot=spot_check(data.table, "amplitude", "dcr_moment",
                                                      ["vh"]))


def fig13(data: StudyData) -> Judged:
    table = data.table
    claim = paper.FIGURES["fig13"]
    an = table[table.solver == "analytic"].reset_index(drop=True)
    fixed, strong = an.iloc[1], an.iloc[0]
    rows = [{"vh": float(r.vh), "collisions": int(r.collisions),
             "first_impact_s": r.first_impact_s, "first_release_s": r.first_release_s,
             "peak_force_MN": r.peak_force_MN} for _, r in an.iterrows()]
    findings = [
        Finding("collision",
                verdict(fixed.collisions > 0
                        and abs(fixed.peak_force_MN / claim["peak_MN"] - 1)
                        < gates.FORCE_RELATIVE_AGREES, fixed.collisions > 0),
                dict(claim), {"ratios": rows}),
    ]
    facts = {"gap_mm": 1e3 * data.bridge["shear_key_gap_m"],
             "fixed": {"vh": float(fixed.vh), "bearing_peak_mm": fixed.bearing_peak_mm,
                       "collisions": int(fixed.collisions)},
             "strong": {"vh": float(strong.vh), "bearing_peak_mm": strong.bearing_peak_mm,
                        "collisions": int(strong.collisions)},
             "dynamic_labels": [vh == "dynamic" for vh in FIG13_RATIOS]}
    return Judged("fig13", findings, facts)


def fig14(data: StudyData) -> Judged:
    an = _analytic(data.table)
    with_v = an[an.vh == 0.65].set_index("period").shear_key_force_N
    claim = paper.FIGURES["fig14"]
    T_peak = with_v.idxmax()
    findings = [
        Finding("peak_period",
                verdict(abs(T_peak - claim["peak_period_s"]) <= gates.PERIOD_AGREES_S,
                        with_v[0.1] < gates.SMALL_FRACTION * with_v.max()),
                {"peak_period_s": claim["peak_period_s"]},
                {"peak_period_s": T_peak, "peak_MN": 1e-6 * with_v.max(),
                 "at_0.1_s_MN": 1e-6 * with_v[0.1], "at_0.4_s_MN": 1e-6 * with_v[0.4]}),
    ]
    return Judged("fig14", findings, spot=spot_check(data.table, "period", "shear_key_force_N",
                                                      ["vh"]))


def fig15(data: StudyData) -> Judged:
    V_N = data.bridge["shear_key_capacity_N"]
    an = _analytic(data.table)
    with_v = an[an.vh == 0.65].set_index("amplitude_g").shear_key_force_N
    without = an[an.vh == 0.0].set_index("amplitude_g").shear_key_force_N
    first = lambda s: next((a for a, f in s.items() if f > V_N), float("nan"))  # noqa: E731
    a_with, a_without = first(with_v), first(without)
    claim = paper.FIGURES["fig15"]
    findings = [
        Finding("exceeds",
                verdict(abs(a_with - claim["exceeds_capacity_at_g"]) <= gates.AMPLITUDE_AGREES_G
                        and (np.isnan(a_without) or a_without > a_with),
                        not np.isnan(a_with) and (np.isnan(a_without) or a_without > a_with)),
                {"exceeds_capacity_at_g": claim["exceeds_capacity_at_g"]},
                {"capacity_MN": 1e-6 * V_N, "with_vertical_from_g": a_with,
                 "without_from_g": a_without, "largest_amplitude_g": AMPLITUDES_15_G[-1]}),
        Finding("larger", verdict(bool((with_v >= without).all())), {},
                {"larger_at": int((with_v >= without).sum()), "amplitudes": len(with_v)}),
    ]
    return Judged("fig15", findings, spot=spot_check(data.table, "amplitude",
                                                      "shear_key_force_N", ["vh"]))


JUDGES: dict[str, Callable[[StudyData], Judged]] = {
    "fig5": fig5, "fig6_7": fig6_7, "fig8": fig8, "fig9_10": fig9_10, "fig11": fig11,
    "fig12": fig12, "fig13": fig13, "fig14": fig14, "fig15": fig15,
}
