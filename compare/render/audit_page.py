"""`python -m compare audit`: the paper's numbers fitted group by group, the conflict matrix,
and the closed-form pre-checks, written to reports/audit.md and audit.json."""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm import tqdm

from bridge import Bridge, write_bridge

from compare.audit import fit as audit, paper, precheck
from compare.render.report import markdown_table
from compare.run.cases import process_pool
from compare.run.paths import DEFAULT_CACHE, REPORTS

#: A group is met when its typical miss (rms of the log-ratios, as a percentage) is within
#: this [%]; two groups conflict when fitting them jointly adds more than this to it.
MET_PCT = 5.0
CONFLICT_PCT = 5.0


@dataclass
class AuditResult:
    """groups : name -> `audit.GroupFit`; predictions : group -> target name -> model / target
    - 1 at that group's optimum, for the targets of the other groups (out of fit); pairs :
    (a, b) -> the joint `audit.FitResult`; prechecks : rows of the closed-form checks."""

    name: str
    base: Bridge
    groups: dict
    predictions: dict
    pairs: dict
    prechecks: list
    wall_time_s: float
    budget: audit.Budget
    joint: audit.FitResult | None = None
    files: dict = field(default_factory=dict)

    def met(self, name: str) -> bool:
        return self.groups[name].best.rms_pct <= MET_PCT

    def conflict(self, a: str, b: str) -> float:
        """What fitting a and b jointly adds to their typical miss [% points]."""
        joint = self.pairs[(a, b)]
        apart = audit.apart_cost(self.groups[a].best, self.groups[b].best)
        return audit.rms_pct(joint.cost) - audit.rms_pct(apart)


def _runner(executor, cache):
    from compare.run.sweep import run

    def run_items(items):
        return run(items, executor=executor, cache=cache, progress=False,
                   failures="keep").to_dict(orient="records")
    return run_items


def run(groups, base: Bridge, budget: audit.Budget = audit.Budget(), bounds: dict | None = None,
        executor=None, cache=DEFAULT_CACHE / "audit", progress: bool = True, out=REPORTS,
        name: str = "audit", pairs: bool = True, with_prechecks: bool = True,
        command: str = "python -m compare audit", joint: bool = False,
        with_alternatives: bool = True) -> AuditResult:
    """Fit each group, predict every other target from each optimum, fit every pair jointly
    (`pairs`) and everything together (`joint`), and write `out`/audit.md, audit.json and one
    bridge file per group's optimum."""
    start = time.perf_counter()
    bounds = {**audit.BOUNDS, **(bounds or {})}
    own = executor is None
    pool = executor or process_pool()
    try:
        evaluator = audit.Evaluator(base, _runner(pool, cache))
        names = [g.name for g in groups]
        todo = len(groups) + (len(groups) * (len(groups) - 1) // 2 if pairs else 0) + joint
        fits, joined, predictions = {}, {}, {}
        with tqdm(total=todo, desc=name, unit="fit", disable=not progress) as bar:
            for group in groups:
                fits[group.name] = audit.fit_group(evaluator, group, budget, bounds,
                                                   with_alternatives)
                bar.update()
            if pairs:
                # a group the model cannot meet alone says nothing new jointly: only the
                # pairs of groups met apart are fitted together
                met = [n for n in names if fits[n].best.rms_pct <= MET_PCT]
                bar.total = len(groups) + len(met) * (len(met) - 1) // 2 + joint
                bar.refresh()
                for i, a in enumerate(met):
                    for b in met[i + 1:]:
                        joined[(a, b)] = audit.fit_pair(evaluator, fits[a], fits[b], budget,
                                                        bounds)
                        bar.update()
            everything = None
            if joint:
                free = {n: bounds[n] for g in groups for n in g.free}
                targets = tuple(t for g in groups for t in g.targets)
                everything = audit.fit(evaluator, targets, free, budget,
                                       init=[f.best.best for f in fits.values()])
                bar.update()
        for group in groups:
            others = tuple(t for g in groups if g is not group for t in g.targets)
            predictions[group.name] = _predict(evaluator, fits[group.name].best, others)
    finally:
        if own:
            pool.shutdown(cancel_futures=True)
    checks = prechecks(base) if with_prechecks else []
    result = AuditResult(name, base, fits, predictions, joined, checks,
                         time.perf_counter() - start, budget, everything)
    write(result, Path(out), command)
    return result


def _predict(evaluator: audit.Evaluator, best: audit.FitResult, targets) -> dict:
    """model / target - 1 of `targets` at a group's optimum (the closest reading of each)."""
    if not targets:
        return {}
    values = evaluator.values(targets, [best.best])[0]
    return {t.name: audit.relative_residual(t, v[audit.best_reading(t, v)[0]])
            for t, v in zip(targets, values)}


# ---- the closed-form pre-checks --------------------------------------------------------------
def prechecks(bridge: Bridge) -> list[dict]:
    """The closed-form checks of `compare.audit.precheck` on the paper's numbers, each with its
    verdict computed from them."""
    from bridge.capacity import moment_capacity
    rows = {T: 1e-3 * v["analytic_mm"] for T, v in paper.TABLE1.items()}
    zeta = bridge.bearing_damping_ratio
    periods = precheck.table1_periods(rows, zeta)
    amplitude = 5.10
    out = []
    for (a, b), roots in periods.pairs.items():
        shared = periods.common is not None and any(
            abs(r / periods.common - 1) <= precheck.AGREE for r in roots)
        out.append({"check": f"Table 1 rows T = {a:g} and {b:g} s, one damped mode",
                    "implied": ", ".join(f"T_n = {r:.3f} s" for r in roots) or "none",
                    "verdict": ("shares the common period" if shared else
                                "no period in common with the other pairs" if roots else
                                "no single mode gives this ratio")})
    level = ""
    if periods.common is not None:
        steady = {T: precheck.steady_amplitude(periods.common, T, amplitude, zeta)
                  for T in rows}
        level = "; at that period a_H = 5.10 m/s2 gives " + ", ".join(
            f"{1e3 * steady[T]:.1f} mm at {T:g} s (paper {1e3 * rows[T]:.2f})" for T in rows)
        scale = np.array([rows[T] / steady[T] for T in rows])
        level += (f": the rows are {scale.min():.1f}-{scale.max():.1f} times a single mode's "
                  "steady response" if scale.max() > 1 + precheck.AGREE or
                  scale.min() < 1 - precheck.AGREE else ": the level agrees too")
    out.append({"check": "Table 1, all three pairs", "implied": (
        f"T_n = {periods.common:.3f} s" if periods.common is not None else "no common T_n"),
        "verdict": periods.verdict + level})
    fig11 = paper.FIGURES["fig11"]
    EI = (bridge.pier_modulus, bridge.pier_inertia)
    for T in (0.2, 0.4):
        H = precheck.pier_height_from_moment(1e6 * fig11["peak_moment_MN_m"], rows[T], *EI)
        out.append({"check": f"Fig 11's {fig11['peak_moment_MN_m']} MN m with Table 1's "
                             f"pier top at T = {T:g} s (M = 3 E I u / H^2)",
                    "implied": f"H = {H:.1f} m",
                    "verdict": _compared(H, bridge.pier_height, "a taller pier than",
                                         "a shorter pier than", "m")})
    for K, label in ((2.0e6, "the printed K_z = 2e6 N/m"),
                     (bridge.bearing_kz, f"this bridge's K_z = {bridge.bearing_kz:.3g} N/m")):
        c = precheck.bearing_static(bridge, K)
        out.append({"check": f"The girder on {label}",
                    "implied": f"N = {1e-6 * c.force:.2f} MN ({100 * c.force / c.rigid_force:.0f} "
                               f"% of a rigid support's {1e-6 * c.rigid_force:.2f} MN), "
                               f"compression {1e3 * c.compression:.1f} mm, T_1v = "
                               f"{c.period:.3f} s",
                    "verdict": _compared(c.period, 0.23, "longer than", "shorter than", "s",
                                         "the paper's T_1v = 0.23 s")})
    needed = precheck.stiffness_for_period(bridge, 0.23)
    out.append({"check": "The K_z that gives T_1v = 0.23 s", "implied": f"K_z = {needed:.3g} N/m",
                "verdict": f"{needed / 2.0e6:.0f} times the printed 2e6 N/m"})
    M_u = precheck.implied_capacity(1e6 * fig11["peak_moment_MN_m"], fig11["dcr"])
    section = moment_capacity(bridge)
    out.append({"check": f"Fig 11's DCR_M = {fig11['dcr']} at {fig11['peak_moment_MN_m']} MN m",
                "implied": f"M_u = {1e-6 * M_u:.2f} MN m",
                "verdict": _compared(M_u, section, "stronger than", "weaker than", "N m",
                                     f"this bridge's section (M_u = {1e-6 * section:.2f} MN m)")})
    return out


def _compared(value: float, reference: float, more: str, less: str, unit: str,
              what: str | None = None) -> str:
    """"agrees with" within `precheck.AGREE`, else "<ratio> times, <more|less> <what>"."""
    what = what or f"this bridge's {reference:g} {unit}"
    ratio = value / reference
    if abs(ratio - 1) <= precheck.AGREE:
        return f"agrees with {what}"
    return f"{ratio:.2f} times: {more if ratio > 1 else less} {what}"


# ---- rendering ---------------------------------------------------------------------------------
def _fmt_params(params: dict) -> str:
    return ", ".join(f"{k} = {v:.4g}" for k, v in params.items())


def findings(result: AuditResult) -> list[str]:
    """What the audit concludes, each sentence conditioned on the run's numbers."""
    lines = []
    for name, gf in result.groups.items():
        best = gf.best
        worst = max(best.residuals, key=lambda k: abs(np.nan_to_num(best.residuals[k], nan=9)))
        if result.met(name):
            lines.append(f"- **{name}** can be met: typical miss {best.rms_pct:.1f} %, the "
                         f"worst target within {100 * abs(best.residuals[worst]):.1f} % "
                         f"({best.alternative}; {_fmt_params(best.best)}).")
        else:
            lines.append(f"- **{name}** cannot be met within {MET_PCT:g} % by any bridge the search "
                         f"found within the bounds: the best fit misses by "
                         f"{best.rms_pct:.1f} % typically, '{worst}' by "
                         f"{100 * best.residuals[worst]:+.1f} % ({best.alternative}).")
    loose = [n for n, gf in result.groups.items() if not gf.best.agreed]
    if loose:
        lines.append(f"- The search budget was spent before the starts agreed for "
                     f"{', '.join(loose)} ({result.budget.rounds} rounds of "
                     f"{result.budget.starts} starts, the generations doubled each round; "
                     "each group's section says how many reached its best): those parameters "
                     "are not pinned down by their targets, or the search needs more "
                     "(`--starts`, `--maxiter`, `--rounds`).")
    for (a, b), joint in result.pairs.items():
        excess = result.conflict(a, b)
        if result.met(a) and result.met(b) and excess > CONFLICT_PCT:
            lines.append(f"- **{a}** cannot be met together with **{b}**: jointly the typical "
                         f"miss is {joint.rms_pct:.1f} %, apart "
                         f"{result.groups[a].best.rms_pct:.1f} % and "
                         f"{result.groups[b].best.rms_pct:.1f} %.")
    return lines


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
            f"{'agreed' if best.agreed else 'budget spent before the starts agreed'}; "
            f"alternatives: {alternatives}). Bridge file: "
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


def write(result: AuditResult, out: Path, command: str) -> None:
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
                  markdown_table(pd.DataFrame(result.prechecks), {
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
                                                         default=_json_default))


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
            "prechecks": result.prechecks, "findings": findings(result),
            "base": result.base.variant,
            "best": top.best if top else None,
            "best_alternative": top.alternative if top else None,
            "agreed": top.agreed if top else None,
            "residuals": top.residuals if top else None}


def _json_default(x):
    if isinstance(x, (np.floating, np.integer)):
        value = x.item()
        return None if isinstance(value, float) and not math.isfinite(value) else value
    if isinstance(x, np.bool_):
        return bool(x)
    raise TypeError(type(x))
