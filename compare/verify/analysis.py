"""`make verify`: every case of a `VerifyPlan` (the baseline's Table 1 page, or a bridge
file's), run once each, analysed into a `VerifyResult`, which `compare.render.report.write`
renders (the command calls one, then the other)."""
from __future__ import annotations

import time
from dataclasses import dataclass

import pandas as pd

from bridge import Bridge

from compare.records import analysis as records
from compare.run.cases import run_unique
from compare.verify import chaos, contact, convergence, demands, gates, refine, separation, \
    table1
from compare.verify.exercised import Exercised, exercised
from compare.verify.plan import VerifyPlan


@dataclass
class VerifyResult:
    """What one verify run found, before any rendering.

    plan : what was run (`compare.verify.plan.VerifyPlan`)
    gated, budget : Table 1 rows of the gated studies and of the error budget
    contact : the contact-force rows of the gated studies (`compare.verify.contact`)
    refinements : a row per gated case whose OpenSees run parted from the analytic one
        before the end, and what refining its step did (`compare.verify.refine`)
    key_refinements : the same, per shear-key case whose collisions did not match
    statistics : per chaotic case left parted (its analytic solution parts from its own
        perturbed twins), bearing and statistic, OpenSees against the analytic ensemble
        after the horizon (`compare.verify.chaos`)
    convergence, separation, keys, records : the convergence, separation-survey, shear-key
        and record rows (empty where the plan has none)
    responses : (study name, period) -> (analytic, OpenSees) `Response`s of the Table 1 rows
    key_responses : ("keys", solver, T, V/H) -> `Response` of the shear-key rows
    record_responses : (record name, solver) -> `Response` of the record rows
    record_motions : record name -> the `GroundMotion` its rows ran
    exact_pct, acceptable_pct : the verdict levels used [%]
    wall_time_s : how long the run took [s]
    """

    bridge: Bridge
    plan: VerifyPlan
    gated: pd.DataFrame
    contact: pd.DataFrame
    refinements: pd.DataFrame
    key_refinements: pd.DataFrame
    statistics: pd.DataFrame
    budget: pd.DataFrame
    convergence: pd.DataFrame
    separation: pd.DataFrame
    keys: pd.DataFrame
    records: pd.DataFrame
    responses: dict
    key_responses: dict
    record_responses: dict
    record_motions: dict
    exact_pct: float
    acceptable_pct: float
    wall_time_s: float

    @property
    def gated_studies(self) -> tuple:
        return self.plan.gated

    @property
    def budget_studies(self) -> tuple:
        return self.plan.budget

    @property
    def failures(self) -> list[str]:
        """One sentence per failed check of the gate (`compare.verify.gates.failures`)."""
        found = gates.failures(self.gated, self.keys, self.contact) + \
            gates.statistics_failures(self.statistics)
        return found + (records.failures(self.records) if not self.records.empty else [])

    @property
    def passed(self) -> bool:
        return not self.failures

    @property
    def exercised(self) -> Exercised:
        """What the gated and shear-key rows exercised (`compare.verify.exercised`)."""
        return exercised(self.gated, self.keys)


def _convergence(plan: VerifyPlan, done: dict, conv_cases: dict, gated: pd.DataFrame,
                 responses: dict) -> pd.DataFrame:
    """The convergence rows of the plan's studies; `responses` the compared runs, whose
    analytic side says how many modes it used."""
    if not plan.converge:
        return pd.DataFrame(columns=["study", "period_s", "support", "quantity", "converged",
                                     "fe_step_gci_pct", "fe_mesh_error_pct"])
    return pd.concat([convergence.table(
        study, {k: done[k] for k in conv_cases}, gated[gated.study == study.name],
        {p: _modes_used(responses[(study.name, p)][0]) for p in study.periods})
        for study in plan.converge], ignore_index=True)


def _modes_used(an) -> int:
    """The modes per state an analytic response ran with (its modal check's choice)."""
    return int(an.meta.get("converged", {}).get("vertical_modes")
               or an.meta["options"]["n_modes"])


def _converged(bridge: Bridge, plan: VerifyPlan, done: dict, conv_cases: dict,
               gated: pd.DataFrame, responses: dict, run) -> pd.DataFrame:
    """The convergence rows, with one finer level run (by `run`) of each study that leaves
    a gated row unresolved out of its asymptotic range (`convergence.to_refine`): the
    study's budget is one level more."""
    conv = _convergence(plan, done, conv_cases, gated, responses)
    if conv.empty:
        return conv
    wanted = convergence.to_refine(table1.with_convergence(gated, conv), conv)
    studies = {study.name: study for study in plan.converge}
    finer = {key: case for (name, period), kinds in wanted.items()
             for key, case in convergence.finer_cases(bridge, studies[name], period,
                                                      kinds).items()}
    if not finer:
        return conv
    done = {**done, **dict(zip(finer, run(list(finer.values()))))}
    return _convergence(plan, done, {**conv_cases, **finer}, gated, responses)


def _statistics(parted: list, keyed: dict, responses: dict, progress: bool, cache
                ) -> pd.DataFrame:
    """The statistics rows (`chaos.rows`) of the `parted` cases (study, period) whose
    analytic solution parts from its own ensemble before the end (`chaos.predictability`),
    after the solvers' horizon."""
    if not parted:
        return pd.DataFrame()
    ensembles = {key: chaos.cases(keyed[("an", *key)]) for key in parted}
    runs = iter(run_unique([c for group in ensembles.values() for c in group],
                           progress=progress, desc="ensemble", cache=cache))
    found = []
    for key, group in ensembles.items():
        twins = [next(runs) for _ in group]
        an, fe = responses[key]
        if chaos.predictability(an, twins) < float(an.time[-1]):
            found += chaos.rows(*key, an, fe, twins, refine.whole(an, fe)[0])
    return pd.DataFrame(found)


def _after_horizon(gated: pd.DataFrame, statistics: pd.DataFrame) -> pd.DataFrame:
    """`gated` with what each row compares after its horizon (`after_horizon`): "" where
    it compares the whole history, "statistics" where its case is chaotic and its
    statistics were compared (`statistics_within` whether they all lie in the ensemble),
    "not compared" otherwise. A row whose window ends before the history does and whose
    case is not chaotic proves nothing of the rest: its solvers part where neither's
    refinement within the budget (`refine.TRIES`) nor chaos explains it, so its verdict
    is "unresolved", with that cause (`unresolved_cause`), whatever its peaks over the
    part compared."""
    out = gated.copy()
    chaotic = ({} if statistics.empty else
               statistics.groupby(["study", "period_s"]).within.all().to_dict())
    out["after_horizon"] = ["" if r.whole_history else
                            ("statistics" if (r.study, r.period_s) in chaotic else "not compared")
                            for r in out.itertuples()]
    out["statistics_within"] = [chaotic.get((r.study, r.period_s)) for r in out.itertuples()]
    parted = out.after_horizon == "not compared"
    out["unresolved_cause"] = ""
    out.loc[parted, "unresolved_cause"] = [
        f"the two solvers' event sequences part at {r.horizon_s:.3f} s of "
        f"{r.horizon_s / r.compared_fraction:.3g} s and OpenSees refined within the budget "
        f"({len(refine.TRIES)} runs) does not match to the end, while the analytic solution "
        "matches its own perturbed twins (not chaotic): the rest of the history is not "
        "compared" for r in out[parted].itertuples()]
    out.loc[parted, "verdict"] = "unresolved"
    return out


def refined_keys(done: dict, cases: dict, run) -> tuple[dict, pd.DataFrame]:
    """The shear-key responses `done` (keyed as their `cases`, `demands.cases`) with
    OpenSees refined where a case's collisions do not match the analytic ones
    (`refine.refine` to `demands.matched`; `run` runs a list of cases), and the
    refinements' log (empty where none was needed)."""
    failing = demands.failing(done) if done else []
    if not failing:
        return done, pd.DataFrame()
    pairs = {("keys", p, vh): (done[("keys", "analytic", p, vh)],
                               done[("keys", "opensees", p, vh)]) for p, vh in failing}
    refined, log = refine.refine({key: cases[("keys", "opensees", *key[1:])] for key in pairs},
                                 pairs, run, matches=demands.matched)
    out = dict(done)
    for (_, p, vh), (_, fe) in refined.items():
        out[("keys", "opensees", p, vh)] = fe
    return out, log


def analyse(bridge: Bridge, plan: VerifyPlan | None = None, progress: bool = True,
            exact_pct: float = gates.EXACT_PCT, acceptable_pct: float = gates.ACCEPTABLE_PCT,
            cache=None) -> VerifyResult:
    """Run every case of `plan` (default: the baseline's page, `VerifyPlan.baseline()`)
    once, or read it from the response `cache` folder, and tabulate the comparison."""
    plan = plan or VerifyPlan.baseline()
    gates.check_levels(exact_pct, acceptable_pct)
    start = time.perf_counter()
    studies = (*plan.gated, *plan.budget)
    keyed = {}
    for study in studies:
        for period in study.periods:
            an, fe = study.cases(bridge, period)
            keyed[("an", study.name, period)] = an
            keyed[("fe", study.name, period)] = fe
    conv_cases = {k: c for study in plan.converge
                  for k, c in convergence.cases(bridge, study).items()}
    sep_cases = separation.cases(bridge) if plan.paper else {}
    key_cases = demands.cases(bridge, plan.key_cases) if plan.key_cases else {}
    record_cases = records.cases(bridge, list(plan.records))
    groups = (keyed, conv_cases, sep_cases, key_cases, record_cases)
    everything = [case for group in groups for case in group.values()]
    results = run_unique(everything, progress=progress, desc="verify", cache=cache)
    done = dict(zip([key for group in groups for key in group], results))

    responses = {(s.name, p): (done[("an", s.name, p)], done[("fe", s.name, p)])
                 for s in studies for p in s.periods}
    parted = {(s.name, p): keyed[("fe", s.name, p)] for s in plan.gated
              if s.window == "horizon" for p in s.periods
              if not refine.whole(*responses[(s.name, p)])[1]}
    def runner(desc):
        return lambda todo: run_unique(todo, progress=progress, desc=desc, cache=cache)
    responses, refinements = refine.refine(parted, responses, runner("refine"))
    statistics = _statistics([key for key in parted if not refine.whole(*responses[key])[1]],
                             keyed, responses, progress, cache)
    keys, key_refinements = refined_keys({k: done[k] for k in key_cases}, key_cases,
                                         runner("refine keys"))
    levels = dict(exact_pct=exact_pct, acceptable_pct=acceptable_pct,
                  paper_values=plan.paper)
    gated = _after_horizon(table1.table(plan.gated, responses, **levels), statistics)
    conv = _converged(bridge, plan, done, conv_cases, gated, responses,
                      runner("refine the convergence study"))
    budget = table1.table(plan.budget, responses, **levels) if plan.budget else \
        gated.iloc[0:0]
    return VerifyResult(
        bridge=bridge, plan=plan, gated=table1.with_convergence(gated, conv, exact_pct),
        contact=contact.table(plan.gated, responses, exact_pct=exact_pct,
                              acceptable_pct=acceptable_pct), refinements=refinements,
        statistics=statistics,
        budget=table1.with_convergence(budget, conv, exact_pct), convergence=conv,
        separation=separation.table({k: done[k] for k in sep_cases}) if sep_cases
        else pd.DataFrame(),
        keys=demands.table(keys) if keys else pd.DataFrame(),
        key_refinements=key_refinements,
        records=records.table(list(plan.records), {k: done[k] for k in record_cases})
        if plan.records else pd.DataFrame(),
        responses=responses, key_responses=keys,
        record_responses={k: done[k] for k in record_cases},
        record_motions=records.motions(record_cases), exact_pct=exact_pct,
        acceptable_pct=acceptable_pct, wall_time_s=time.perf_counter() - start)

