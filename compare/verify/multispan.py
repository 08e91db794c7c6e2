"""The verify page of a multi-span bridge: both solvers on the harmonic (and pulse) studies
of its bridge file, each row one period, one quantity and one support (the abutments' too
where the girder rests on bearings there: `gated_columns`), under the
same gates as the two-span page (`compare.verify.gates`: the peak tolerances per quantity,
the verdict levels, the first separation of each bearing within one output step), and the
two-span page's convergence study of the first study's rows (`compare.verify.convergence`:
OpenSees over three steps and three meshes, the analytic solver over exactly 5, 10 and 20
modes, without its modal check, so that each column is its own number of modes),
support by support, where the [verify] table asks for it (`convergence = true`; off by
default here, as it costs about eight solves per period), the table's records through
both solvers (`compare.records.analysis`: a row per record and interior support, gated up
to the solvers' agreement horizon), and the shear-key and demand-capacity rows
(`compare.verify.demands`, per case and interior support, under the two-span page's key
gate) unless the table sets `shear_keys = false`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import pandas as pd

from bridge import Bridge, Response

from compare.records import analysis as records
from compare.run.cases import run_unique
from compare.verify import convergence, demands, gates, metrics, table1

QUANTITIES = {"pier_top_y": "pier top", "girder_y": "girder", "bearing_y": "bearing"}


def checked_table(table: dict) -> tuple[dict, list[str]]:
    """The [verify] table with the convergence study off unless asked for (it is on by
    default on a two-span page), and the note saying so where it is off."""
    converge = table.get("convergence") is True
    notes = [] if converge else [
        "No convergence study: this bridge file's [verify] table does not ask for one "
        "(`convergence = true`), so no row's discretisation error is estimated."]
    return {**table, "convergence": converge}, notes


def gated_columns(supports: int, abutments: tuple = ()) -> list[tuple[int, str, str, str]]:
    """(support, column, quantity, label) of every gated row of a page with `supports`
    interior supports (`QUANTITIES` at each) and bearings under the `abutments` (0, N): the
    girder end's displacement there, which is its bearing's deformation (the ground under
    it), under the girder's tolerance."""
    out = [(j, f"{column}_{j}", column, f"{label} {j}") for j in range(1, supports + 1)
           for column, label in QUANTITIES.items()]
    return out + [(j, f"abutment_girder_y_{j}", "girder_y", f"girder end {j}")
                  for j in abutments]


def support_quantities(supports: int, abutments: tuple = ()) -> dict:
    """Every gated column of a page and its rows' label (`rows`' quantity), for the
    convergence study."""
    return {column: label for _, column, _, label in gated_columns(supports, abutments)}


def rows(study: table1.Study, period: float, an: Response, fe: Response, supports: int,
         exact_pct: float, acceptable_pct: float, abutments: tuple = ()) -> list[dict]:
    """The rows of one period: per support and quantity (`gated_columns`) the peaks (each
    solver's located ones, up to the agreement horizon of every bearing's switches), the
    difference and its verdict (`metrics.verdict`), that bearing's separations and
    first-separation times, the history metrics."""
    dt = float(an.meta["options"]["dt"])
    horizon, _, whole = metrics.agreed_window(an, fe, dt)
    end = float(min(an.time[-1], fe.time[-1]))
    until = None if whole else horizon
    out = []
    for j, column, quantity, label in gated_columns(supports, abutments):
        first = {name: next((e.time for e in r.events if e.kind == "separation"
                             and e.support == j), float("nan"))
                 for name, r in (("an", an), ("fe", fe))}
        count = {name: sum(e.kind == "separation" and e.support == j for e in r.events)
                 for name, r in (("an", an), ("fe", fe))}
        a, f = an.frame[column].to_numpy(), fe.frame[column].to_numpy()
        peak_an, peak_fe = an.peak(column, until), fe.peak(column, until)
        diff = metrics.relative_pct(peak_an, peak_fe)
        level = min(study.tolerance_pct[quantity], acceptable_pct)
        m, p, c = metrics.sprague_geers(a, f)
        out.append({
            "study": study.name, "period_s": period, "support": j,
            "quantity": label, "analytic_mm": 1e3 * peak_an,
            "opensees_mm": 1e3 * peak_fe, "horizon_s": horizon,
            "compared_to_s": end if whole else horizon, "whole_history": whole,
            "difference_pct": diff, "tolerance_pct": level,
            "within_tolerance": bool(abs(diff) <= level),
            "verdict": metrics.verdict(diff, exact_pct, level),
            "history_error_pct": 100.0 * metrics.max_norm_error(a, f),
            "sg_magnitude": m, "sg_phase": p, "sg_combined": c,
            "separations_analytic": count["an"], "separations_opensees": count["fe"],
            "first_separation_analytic_s": first["an"],
            "first_separation_opensees_s": first["fe"],
            "first_separation_difference_s": first["fe"] - first["an"],
            "first_separation_within_step": metrics.same_time(first["an"], first["fe"],
                                                              dt)})
    return out


@dataclass
class MultiSpanResult:
    """bridge, plan; gated : the rows (with their convergence verdicts,
    `table1.with_convergence`); convergence : the convergence study's rows (empty where not
    run); responses : (study, period) -> (analytic, OpenSees); notes : what the page says
    it did not run; wall_time_s [s]; records : a row per record and support
    (`compare.records.analysis.table`, empty without records), record_responses (record,
    solver) -> Response, record_motions record -> its GroundMotion; keys : the shear-key
    rows per case and support (`compare.verify.demands.table`, empty where not run),
    key_responses their responses keyed as `demands.cases`."""

    bridge: Bridge
    plan: object
    gated: pd.DataFrame
    convergence: pd.DataFrame
    responses: dict
    notes: list
    wall_time_s: float
    records: pd.DataFrame = field(default_factory=pd.DataFrame)
    record_responses: dict = field(default_factory=dict)
    record_motions: dict = field(default_factory=dict)
    keys: pd.DataFrame = field(default_factory=pd.DataFrame)
    key_responses: dict = field(default_factory=dict)

    @property
    def failures(self) -> list[str]:
        return gates.failures(self.gated, self.keys) + (
            records.failures(self.records) if not self.records.empty else [])

    @property
    def passed(self) -> bool:
        return not self.failures


def analyse(bridge: Bridge, plan, notes: list[str], progress: bool = True,
            exact_pct: float = gates.EXACT_PCT, acceptable_pct: float = gates.ACCEPTABLE_PCT,
            cache=None) -> MultiSpanResult:
    """Both solvers on every gated study and period of `plan` (a `VerifyPlan`), the
    convergence study of `plan.converge`, the plan's records and, with `plan.shear_keys`,
    the keyed cases, all in one run of `run_unique`."""
    start = time.perf_counter()
    keys = [(s, p) for s in plan.gated for p in s.periods]
    cases = [case for s, p in keys for case in s.cases(bridge, p)]
    studied = {k: c for study in plan.converge
               for k, c in convergence.cases(bridge, study, fixed_modes=True).items()}
    record_cases = records.cases(bridge, list(plan.records))
    key_cases = demands.cases(bridge) if plan.shear_keys else {}
    groups = (studied, record_cases, key_cases)
    done = run_unique(cases + [case for group in groups for case in group.values()],
                      progress=progress, desc="verify", cache=cache)
    responses = {(s.name, p): (done[2 * i], done[2 * i + 1]) for i, (s, p) in enumerate(keys)}
    supports = bridge.n_spans - 1
    abutments = tuple(bridge.bearing_supports[supports:])
    found = pd.DataFrame([row for s, p in keys
                          for row in rows(s, p, *responses[(s.name, p)], supports, exact_pct,
                                          acceptable_pct, abutments)])
    rest = iter(done[len(cases):])
    results, record_done, key_done = ({key: next(rest) for key in group} for group in groups)
    conv = pd.concat([convergence.table(study, results, found[found.study == study.name],
                                        support_quantities(supports, abutments))
                      for study in plan.converge], ignore_index=True) if plan.converge else \
        pd.DataFrame(columns=["study", "period_s", "quantity"])
    return MultiSpanResult(
        bridge, plan, table1.with_convergence(found, conv, exact_pct), conv, responses,
        list(plan.notes) + notes, time.perf_counter() - start,
        records.table(list(plan.records), record_done) if plan.records else pd.DataFrame(),
        record_done, records.motions(record_cases),
        demands.table(key_done) if key_done else pd.DataFrame(), key_done)
