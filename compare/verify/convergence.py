"""Convergence of the Table 1 peaks: OpenSees over time step and mesh, analytic over modes.

OpenSees: three analysis steps (the default 2.5e-4 s and two finer, by factors of 2) and
three meshes (10, 20 and 40 elements per span, pier elements half as many), each with its
convergence class, observed order, factor of safety and the uncertainty of the default run
as the GCI's standard gives it (`metrics.discretisation_uncertainty`: Roache's GCI with
F_s = 1.25 only where the observed order lies within 10 % of the formal one, Newmark's 2
for the step and the Hermite elements' 4 for the mesh; F_s = 3 with the formal order
otherwise). Where the three values oscillate (the bouncing girder's peaks do: each halving
shifts the landings) or diverge, no order exists and the uncertainty is 3 times half their
range (Stern et al. 2001). Where such a study leaves a gated row unresolved, verify runs
one finer level of it (`finer_cases`: half the finest step, twice the finest mesh) and the
class, order and factor of safety come from the three finest levels: a coarse level outside
the asymptotic range no longer decides them (a drawn bridge's 10-element bearing peak was
28 % below its 20-, 40- and 80-element ones, which agree to 0.1 %). A row is converged
when both studies converge (monotone or to round-off) and both estimates are within
`gates.CONVERGED_SHARE` of the "exact" level. Analytic: 5, 10, 20 modes per state; its
time integration is exact, so modes are its only discretisation.

For the step study each row also says how the switching instants before its peak (in the
finest run) converge: their median observed order and their largest shift at the default
step (`metrics.event_convergence`), which tells a peak limited by the sequence's
sensitivity (instants at order 2, the peak not) from unresolved landings.

The peaks are the row's own: up to its agreement horizon where the two solvers' sequences
part (`compare.verify.table1.rows`), over the whole history otherwise. Each row then says which
error source dominates: the estimated numerical errors of the
default runs (FE step, FE mesh, analytic modes) against the observed difference between
the solvers. When the difference is larger than all of them together, the remainder is a
difference of the models, not of their discretisations.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from bridge import Bridge

from compare.run.cases import Case
from compare.verify import gates, metrics
from compare.verify.table1 import Study

#: fine -> coarse, ratio 2; the default 2.5e-4 s is the coarsest, its error estimated from
#: two finer runs: at T = 0.2 s the bouncing girder's bearing peak is out of the asymptotic
#: range at 5e-4 s (35.53 mm against 35.66 / 35.75 / 35.68 at 2.5e-4 / 1.25e-4 / 6.25e-5 s),
#: and at 1e-3 s the girder lands 29 times instead of 28
STEPS_S = (6.25e-5, 1.25e-4, 2.5e-4)
MESHES = ((40, 20), (20, 10), (10, 5))                 # (per span, pier), fine -> coarse
MODES = (5, 10, 20)
#: the finer level of each study that verify adds where a row is left unresolved by a
#: study out of its asymptotic range (`finer_cases`): half the finest step, twice the
#: finest mesh; the three finest levels then give the class and the order
FINER_STEP_S = STEPS_S[0] / 2.0
FINER_MESH = (2 * MESHES[0][0], 2 * MESHES[0][1])
#: the classes of a study in its asymptotic range
ASYMPTOTIC = ("monotone", "round-off")


def _step_case(bridge: Bridge, study: Study, period: float, h: float) -> Case:
    return Case(bridge, study.motion(period), "opensees", {**study.fem_options, "max_step": h})


def _mesh_case(bridge: Bridge, study: Study, period: float, mesh: tuple) -> Case:
    return Case(bridge, study.motion(period), "opensees",
                {**study.fem_options, "elements_per_span": mesh[0], "pier_elements": mesh[1]})


def cases(bridge: Bridge, study: Study) -> dict:
    """All cases of the study, keyed (study name, kind, level, period); the analytic ones
    at exactly `MODES` modes per state, without the modal check (which would refine a
    column's modes, so that it would no longer be its own number)."""
    out = {}
    for period in study.periods:
        for h in STEPS_S:
            out[(study.name, "step", h, period)] = _step_case(bridge, study, period, h)
        for mesh in MESHES:
            out[(study.name, "mesh", mesh[0], period)] = _mesh_case(bridge, study, period, mesh)
        for n in MODES:
            out[(study.name, "modes", n, period)] = Case(
                bridge, study.motion(period), "analytic",
                {**study.analytic_options, "n_modes": n, "modal_check": False})
    return out


def finer_cases(bridge: Bridge, study: Study, period: float, kinds) -> dict:
    """The finer level of each of `kinds` ("step", "mesh") at `period`, keyed as `cases`:
    what refines a study whose three levels are not in their asymptotic range."""
    out = {}
    if "step" in kinds:
        out[(study.name, "step", FINER_STEP_S, period)] = _step_case(bridge, study, period,
                                                                     FINER_STEP_S)
    if "mesh" in kinds:
        out[(study.name, "mesh", FINER_MESH[0], period)] = _mesh_case(bridge, study, period,
                                                                      FINER_MESH)
    return out


def to_refine(gated: pd.DataFrame, conv: pd.DataFrame) -> dict:
    """{(study name, period): kinds}: the studies ("step", "mesh") that leave a gated row
    unresolved (its numerical uncertainty beyond its tolerance, `table1.with_convergence`)
    while out of their asymptotic range (oscillatory or divergent), or whose own
    uncertainty alone exceeds half the row's tolerance."""
    out: dict = {}
    for r in gated.itertuples():
        if r.verdict != "unresolved" or getattr(r, "unresolved_cause", ""):
            continue
        found = conv[(conv.study == r.study) & (conv.period_s == r.period_s)
                     & (conv.quantity == r.quantity)]
        for c in found.itertuples():
            for kind, pct in (("step", c.fe_step_gci_pct), ("mesh", c.fe_mesh_error_pct)):
                if getattr(c, f"fe_{kind}_convergence_class") not in ASYMPTOTIC \
                        or pct > 0.5 * r.tolerance_pct:
                    out.setdefault((r.study, r.period_s), set()).add(kind)
    return out


def modes_error(modes: list[float], used: int) -> float:
    """The analytic uncertainty [-] of a peak computed at `used` modes per state, from its
    values at `MODES`: its change to the most modes studied; at that many or more, the
    change of the next fewer, which bounds it where the peaks converge with the modes."""
    finest = modes[-1]
    if used in MODES[:-1]:
        return abs(modes[MODES.index(used)] - finest) / abs(finest)
    return abs(modes[-2] - finest) / abs(finest)


def _fe_study(study: Study, results: dict, kind: str, period: float, column: str,
              until: float | None) -> tuple[dict, dict]:
    """OpenSees' `kind` study ("step" or "mesh") of one row's peak (up to `until` [s], or
    over the whole history): the default run's uncertainty
    (`metrics.discretisation_uncertainty`; the default is the coarsest step and the middle
    mesh of `cases`) and the peak [mm] at each level run, fine to coarse, a finer one
    where verify added one (`finer_cases`), keyed as the row's columns."""
    finest = FINER_STEP_S if kind == "step" else FINER_MESH[0]
    levels = (finest, *(STEPS_S if kind == "step" else (m for m, _ in MESHES)))
    levels = [level for level in levels if (study.name, kind, level, period) in results]
    peaks = [results[(study.name, kind, level, period)].peak(column, until)
             for level in levels]
    default = len(levels) - (1 if kind == "step" else 2)
    found = metrics.discretisation_uncertainty(peaks, metrics.FORMAL_ORDER[kind], default)
    return found, {f"fe_{kind}_{level:g}_mm": 1e3 * value for level, value in zip(levels, peaks)}


def _dominant(estimates: dict, difference_pct: float) -> str:
    """The error source that dominates a row: the largest of the numerical `estimates`
    [-], or the model difference where the solvers differ by more than twice their sum."""
    if abs(difference_pct) / 100.0 > 2.0 * sum(estimates.values()):
        return "model difference (beyond both discretisations)"
    return max(estimates, key=estimates.get)


def _unconverged(by_step: dict, by_mesh: dict) -> list[str]:
    """Why OpenSees' studies of a row are not converged (none: converged): an uncertainty
    above `gates.CONVERGED_PCT`, or a study out of its asymptotic range (oscillating or
    diverging), which has none to be converged in, whatever its uncertainty."""
    return [f"{name} {100 * found['uncertainty']:.2f} %"
            + ("" if found["convergence_class"] in ASYMPTOTIC
               else f" ({found['convergence_class']})")
            for name, found in (("step", by_step), ("mesh", by_mesh))
            if 100 * found["uncertainty"] > gates.CONVERGED_PCT
            or found["convergence_class"] not in ASYMPTOTIC]


def table(study: Study, results: dict, differences: pd.DataFrame,
          used_modes: dict | None = None) -> pd.DataFrame:
    """One row per row of `differences` (the study's Table 1 rows, `table1.rows`: a period,
    a support and a quantity, whose frame column each names), from responses keyed like
    `cases`; `used_modes`: period -> the modes per state of the analytic run the rows
    compare (its modal check may have doubled them; 5 where not given)."""
    rows = []
    for row in differences.itertuples():
        period, column, label = row.period_s, row.column, row.quantity
        # the peaks the row compares: up to its agreement horizon where the solvers'
        # sequences part, so that the estimate is the error of the compared number
        until = None if row.whole_history else float(row.horizon_s)
        runs = [results[(study.name, "step", h, period)] for h in STEPS_S]
        by_step, step_columns = _fe_study(study, results, "step", period, column, until)
        by_mesh, mesh_columns = _fe_study(study, results, "mesh", period, column, until)
        window = runs[0].time <= (runs[0].time[-1] if until is None else until)
        peak_time = float(runs[0].time[window][np.argmax(np.abs(
            runs[0].frame[column].to_numpy()[window]))])
        event_order, event_shift, events = metrics.event_convergence(
            *([e.time for e in r.events] for r in runs), until=peak_time)
        modes = [results[(study.name, "modes", n, period)].peak(column, until)
                 for n in MODES]
        err_step, err_mesh = by_step["uncertainty"], by_mesh["uncertainty"]
        used = (used_modes or {}).get(period, MODES[0])
        err_modes = modes_error(modes, used)
        diff = row.difference_pct
        dominant = _dominant({"OpenSees time step": err_step, "OpenSees mesh": err_mesh,
                              "analytic modes": err_modes}, diff)
        unconverged = _unconverged(by_step, by_mesh)
        rows.append({
            "study": study.name, "period_s": period, "support": row.support,
            "quantity": label,
            **step_columns,
            "fe_step_observed_order": by_step["observed_order"],
            "fe_step_convergence_class": by_step["convergence_class"],
            "fe_step_safety_factor": by_step["safety_factor"],
            "fe_step_gci_pct": 100.0 * err_step,
            **mesh_columns,
            "fe_mesh_observed_order": by_mesh["observed_order"],
            "fe_mesh_convergence_class": by_mesh["convergence_class"],
            "fe_mesh_safety_factor": by_mesh["safety_factor"],
            "fe_mesh_error_pct": 100.0 * err_mesh,
            "fe_peak_time_s": peak_time, "fe_events_before_peak": events,
            "fe_event_order": event_order, "fe_event_shift_s": event_shift,
            "converged": not unconverged,
            "not_converged_because": "; ".join(unconverged),
            **{f"analytic_{n}_modes_mm": 1e3 * v for n, v in zip(MODES, modes)},
            "analytic_modes": used, "analytic_modes_error_pct": 100.0 * err_modes,
            "difference_pct": diff, "dominant_error": dominant,
            "separations": int(row.separations_analytic),
        })
    return pd.DataFrame(rows)
