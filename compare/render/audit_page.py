"""`python -m compare audit`'s page: the audit (`compare.audit.analysis.AuditResult`: the
paper's numbers fitted group by group, the conflict matrix, the closed-form pre-checks)
worded and written to reports/audit.md and audit.json, with a bridge file per group's
optimum."""
from __future__ import annotations

import json
from dataclasses import asdict
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd

from bridge import write_bridge

from compare.audit import fit as audit
from compare.audit.analysis import MET_PCT, AuditResult, Precheck
from compare.render.report import json_default, markdown_table

def _compared(numbers: dict, more: str, less: str, what: str) -> str:
    """"agrees with <what>" (the check's `agrees` flag), else "<ratio> times, <more|less>
    <what>"."""
    if numbers["agrees"]:
        return f"agrees with {what}"
    ratio = numbers["ratio"]
    return f"{ratio:.2f} times: {more if ratio > 1 else less} {what}"


def _table1_pair(n: dict) -> dict:
    roots = n["roots_s"]
    return {"check": f"Table 1 rows T = {n['a_s']:g} and {n['b_s']:g} s, one damped mode",
            "implied": ", ".join(f"T_n = {r:.3f} s" for r in roots) or "none",
            "verdict": ("shares the common period" if n["shared"] else
                        "no period in common with the other pairs" if roots else
                        "no single mode gives this ratio")}


def _table1_all(n: dict) -> dict:
    common = n["common_s"]
    if common is None:
        return {"check": "Table 1, all three pairs", "implied": "no common T_n",
                "verdict": "no single dominant mode gives every pair of rows"}
    steady, rows = n["steady_m"], n["paper_m"]
    level = (f"; at that period a_H = {n['amplitude_m_s2']:.2f} m/s2 gives " + ", ".join(
        f"{1e3 * steady[T]:.1f} mm at {T:g} s (paper {1e3 * rows[T]:.2f})" for T in rows))
    level += (": the level agrees too" if n["level_agrees"] else
              f": the rows are {n['scale_low']:.1f}-{n['scale_high']:.1f} times a single "
              "mode's steady response")
    return {"check": "Table 1, all three pairs", "implied": f"T_n = {common:.3f} s",
            "verdict": f"consistent with one dominant mode of period {common:.3f} s" + level}


def _pier_height(n: dict) -> dict:
    return {"check": f"Fig 11's {1e-6 * n['moment_N_m']:g} MN m with Table 1's pier top at "
                     f"T = {n['period_s']:g} s (M = 3 E I u / H^2)",
            "implied": f"H = {n['height_m']:.1f} m",
            "verdict": _compared(n, "a taller pier than", "a shorter pier than",
                                 f"this bridge's {n['pier_height_m']:g} m")}


def _bearing(n: dict) -> dict:
    label = ("the printed K_z = 2e6 N/m" if n["printed"]
             else f"this bridge's K_z = {n['kz_N_m']:.3g} N/m")
    return {"check": f"The girder on {label}",
            "implied": f"N = {1e-6 * n['force_N']:.2f} MN "
                       f"({100 * n['force_N'] / n['rigid_force_N']:.0f} % of a rigid support's "
                       f"{1e-6 * n['rigid_force_N']:.2f} MN), compression "
                       f"{1e3 * n['compression_m']:.1f} mm, T_1v = {n['period_s']:.3f} s",
            "verdict": _compared(n, "longer than", "shorter than",
                                 f"the paper's T_1v = {n['paper_period_s']:g} s")}


def _kz_for_period(n: dict) -> dict:
    return {"check": f"The K_z that gives T_1v = {n['period_s']:g} s",
            "implied": f"K_z = {n['kz_N_m']:.3g} N/m",
            "verdict": f"{n['kz_N_m'] / n['printed_kz_N_m']:.0f} times the printed 2e6 N/m"}


def _capacity(n: dict) -> dict:
    moment = 1e-6 * n["moment_N_m"]
    return {"check": f"Fig 11's DCR_M = {n['dcr']} at {moment:g} MN m",
            "implied": f"M_u = {1e-6 * n['implied_N_m']:.2f} MN m",
            "verdict": _compared(n, "stronger than", "weaker than",
                                 f"this bridge's section (M_u = {1e-6 * n['section_N_m']:.2f} "
                                 "MN m)")}


PRECHECK_WORDS = {"table1_pair": _table1_pair, "table1_all": _table1_all,
                  "pier_height": _pier_height, "bearing": _bearing,
                  "kz_for_period": _kz_for_period, "capacity": _capacity}


def precheck_rows(checks: list[Precheck]) -> list[dict]:
    """Each pre-check as its table row: the check, what it implies, its verdict, in words."""
    return [PRECHECK_WORDS[c.kind](c.numbers) for c in checks]


# ---- rendering ---------------------------------------------------------------------------------
def _fmt_params(params: dict) -> str:
    return ", ".join(f"{k} = {v:.4g}" for k, v in params.items())


def findings(result: AuditResult) -> list[str]:
    """What the audit concludes, each sentence conditioned on the run's numbers."""
    lines = []
    for name, gf in result.groups.items():
        best = gf.best
        worst = result.worst_target(name)
        if result.met(name):
            lines.append(f"- **{name}** can be met: typical miss {best.rms_pct:.1f} %, the "
                         f"worst target within {100 * abs(best.residuals[worst]):.1f} % "
                         f"({best.alternative}; {_fmt_params(best.best)}).")
        else:
            lines.append(f"- **{name}** cannot be met within {MET_PCT:g} % by any bridge the search "
                         f"found within the bounds: the best fit misses by "
                         f"{best.rms_pct:.1f} % typically, '{worst}' by "
                         f"{100 * best.residuals[worst]:+.1f} % ({best.alternative}).")
    loose = result.loose()
    if loose:
        lines.append(f"- The search budget was spent before the starts agreed for "
                     f"{', '.join(loose)} ({result.budget.rounds} rounds of "
                     f"{result.budget.starts} starts, the generations doubled each round; "
                     "each group's section says how many reached its best): those parameters "
                     "are not pinned down by their targets, or the search needs more "
                     "(`--starts`, `--maxiter`, `--rounds`).")
    for name in result.undetermined():
        spread = result.groups[name].best.spread
        loose_ones = [k for k, v in spread.items() if v > audit.SAME_PARAMETER]
        best = result.groups[name].best
        at = (f"at their precision ({100 * best.tolerance:g} %)" if best.reached else
              f"at the fit's miss ({100 * best.spread_at:.2g} %)")
        lines.append(f"- **{name}**: its targets do not determine {', '.join(loose_ones)} "
                     f"{at}: "
                     + ("fewer targets move than parameters are free"
                        if all(np.isinf(spread[k]) for k in loose_ones) else
                        "a change of the targets within it moves "
                        + ", ".join(f"{k} by {100 * spread[k]:.0f} %" for k in loose_ones))
                     + "; the fit is one of many.")
    for a, b in result.conflicts():
        lines.append(f"- **{a}** cannot be met together with **{b}**: jointly the typical "
                     f"miss is {result.pairs[(a, b)].rms_pct:.1f} %, apart "
                     f"{result.groups[a].best.rms_pct:.1f} % and "
                     f"{result.groups[b].best.rms_pct:.1f} %.")
    return lines


def _agreement(best: audit.FitResult) -> str:
    """Whether a fit met its targets at their precision and whether its starts agree on
    parameters the targets determine, in words."""
    precision = (f"every target met within {100 * best.tolerance:g} %" if best.reached else
                 f"the targets' precision ({100 * best.tolerance:g} %) not reached: the "
                 f"largest residual is {best.largest_residual_pct:.2g} %")
    if not best.determined:
        return f"{precision}; the targets do not determine the parameters"
    return f"{precision}; " + ("agreed" if best.agreed else
                               "budget spent before the starts agreed")


def _group_section(name: str, gf: audit.GroupFit, result: AuditResult) -> list[str]:
    best = gf.best
    def sig(x):
        return "—" if x is None or not np.isfinite(x) else f"{x:.4g}"
    rows = [{"target": t.name, "place": t.place, "value": sig(t.value),
             "model": sig(best.values[t.name]), "residual_pct": 100 * best.residuals[t.name],
             "reading": best.readings[t.name]} for t in best.targets]
    table = markdown_table(pd.DataFrame(rows), {
        "target": ("target", 0), "place": ("where", 0), "value": ("reported (SI)", 0),
        "model": ("best fit (SI)", 0), "residual_pct": ("residual [%]", 1),
        "reading": ("reading", 0)})
    alternatives = "; ".join(f"{f.alternative}: {f.rms_pct:.1f} %" for f in gf.fits)
    predicted = result.predictions.get(name, {})
    worst = sorted(predicted.items(), key=lambda kv: -abs(np.nan_to_num(kv[1], nan=9)))[:3]
    return [f'<a id="{name}"></a>', "", f"### {name}: {gf.group.title}", "",
            f"Free: {', '.join(gf.group.free)}. Best: {_fmt_params(best.best)} "
            f"(typical miss {best.rms_pct:.1f} %, {best.basin} of {len(best.starts)} starts "
            f"there after {best.rounds} round{'s' if best.rounds > 1 else ''}, "
            f"{_agreement(best)}; alternatives: {alternatives}). Bridge file: "
            f"[`{result.files.get(name, '')}`]({result.files.get(name, '')}).", "",
            table, "",
            "Out of fit, at this optimum, the other groups' targets furthest off: "
            + ("; ".join(f"{k} {100 * v:+.0f} %" for k, v in worst) if worst else "none")
            + ".", ""]


def _conflict_table(result: AuditResult) -> list[str]:
    names = list(result.groups)
    head = "| | " + " | ".join(names) + " |"
    rule = "|---|" + "|".join("---" for _ in names) + "|"
    body = []
    for a in names:
        cells = []
        for b in names:
            if a == b:
                cells.append(f"**{result.groups[a].best.rms_pct:.1f}**")
            else:
                key = (a, b) if (a, b) in result.pairs else (b, a)
                cells.append(f"{result.conflict(*key):+.1f}" if key in result.pairs else "·")
        body.append(f"| {a} | " + " | ".join(cells) + " |")
    return [head, rule, *body]


def write(result: AuditResult, out: Path, command: str) -> Path:
    """`out`/<name>.md and .json, and a bridge file per group's optimum in
    `out`/<name>_bridges/ (their paths kept in result.files). Returns the page."""
    out.mkdir(parents=True, exist_ok=True)
    folder = out / f"{result.name}_bridges"
    folder.mkdir(exist_ok=True)
    for name, gf in result.groups.items():
        changes = {k: v for k, v in gf.best.best.items() if k not in audit.MOTION_FREE}
        bridge = result.base.replace(**changes, variant=f"{result.name}-{name}")
        path = folder / f"{name}.toml"
        write_bridge(bridge, path)
        result.files[name] = f"{folder.name}/{path.name}"
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    b = result.budget
    lines = [f"# Audit of the reported numbers ({result.name})", "",
             f"Generated by `{command}` on {stamp} in {result.wall_time_s:.0f} s. Every number "
             "here comes from that run, except the reported targets, which are labelled.", "",
             "**How it works.** Each group of reported numbers is fitted by its free "
             "parameters (bounds below, on a log scale) to the mean squared log-ratio of model "
             "to target, with the analytic solver (5 modes, modal damping) through the cached "
             f"sweep runner: differential evolution, {b.starts} starts of {b.popsize} x "
             f"(free parameters) members over {b.maxiter} generations each, and while fewer "
             f"than two starts reach the best optimum {b.starts} more with twice the "
             f"generations, up to {b.rounds} rounds. Base bridge: `{result.base.variant}`. "
             "The *typical "
             "miss* is 100 (exp(rms log-ratio) - 1). The model's discrete choices are tried "
             "one at a time as alternatives (the paper's switching policy, the bearing "
             "dashpot for the modal damping), and the paper's 'relative displacement' both "
             "as the girder "
             "relative to the ground and as the bearing deformation; the search runs without "
             "the analytic modal check and each optimum is evaluated again with it. The "
             "conflict matrix "
             "gives each group's own typical miss on the diagonal and, off it, what fitting "
             "the two groups jointly adds to their typical miss fitted apart [% points]: "
             "large entries are numbers that contradict each other.", "",
             "## Findings", "", *findings(result), ""]
    if result.prechecks:
        lines += ["## Closed-form pre-checks", "",
                  markdown_table(pd.DataFrame(precheck_rows(result.prechecks)), {
                      "check": ("check", 0), "implied": ("implies", 0),
                      "verdict": ("verdict", 0)}), ""]
    if len(result.groups) > 1:
        unmet = [n for n in result.groups if not result.met(n)]
        lines += ["## Conflict matrix", "", *_conflict_table(result), "",
                  "Diagonal: each group's own typical miss [%]; off it, what the joint fit adds "
                  "[% points]. A dot: not fitted jointly, because "
                  + (f"{', '.join(unmet)} cannot be met within {MET_PCT:g} % even alone"
                     if unmet else "no pair was asked for") + ".", ""]
    lines += ["## Groups", ""]
    for name, gf in result.groups.items():
        lines += _group_section(name, gf, result)
    (out / f"{result.name}.md").write_text("\n".join(lines))
    (out / f"{result.name}.json").write_text(json.dumps(summary(result), indent=2,
                                                         default=json_default))
    return out / f"{result.name}.md"


def summary(result: AuditResult) -> dict:
    """The machine-readable audit: per group the best parameters, residuals, predictions,
    basin and alternatives; the conflict matrix; and, at the top, `best` and `residuals` of
    the joint fit (or of the only group)."""
    groups = {}
    for name, gf in result.groups.items():
        best = gf.best
        groups[name] = {"title": gf.group.title, "best": best.best, "cost": best.cost,
                        "rms_pct": best.rms_pct, "met": result.met(name),
                        "residuals": best.residuals, "values": best.values,
                        "readings": best.readings, "basin": best.basin,
                        "agreed": best.agreed, "rounds": best.rounds,
                        "reached": best.reached, "tolerance": best.tolerance,
                        "determined": best.determined, "spread": best.spread,
                        "spread_at": best.spread_at,
                        "starts": [{"cost": c, "parameters": p} for c, p in best.starts],
                        "alternative": best.alternative,
                        "alternatives": {f.alternative: f.rms_pct for f in gf.fits},
                        "predictions": result.predictions.get(name, {}),
                        "bridge_file": result.files.get(name), "claims": list(gf.group.claims)}
    top = result.joint or (next(iter(result.groups.values())).best
                           if len(result.groups) == 1 else None)
    return {"name": result.name, "wall_time_s": result.wall_time_s, "groups": groups,
            "conflicts": {f"{a}|{b}": {"joint_rms_pct": j.rms_pct,
                                       "added_pct": result.conflict(a, b), "best": j.best}
                          for (a, b), j in result.pairs.items()},
            "prechecks": [asdict(c) | row for c, row in zip(result.prechecks,
                                                             precheck_rows(result.prechecks))],
            "findings": findings(result),
            "base": result.base.variant,
            "best": top.best if top else None,
            "best_alternative": top.alternative if top else None,
            "agreed": top.agreed if top else None,
            "reached": top.reached if top else None,
            "residuals": top.residuals if top else None}
