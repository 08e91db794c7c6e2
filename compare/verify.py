"""`make verify`: every case of the report, run once each, analysed into a `VerifyResult`,
which `compare.report` renders."""
from __future__ import annotations

import time
from dataclasses import dataclass

import pandas as pd

from bridge import Bridge

from . import convergence, demands, gates, report, separation, table1
from .cases import run_unique


@dataclass
class VerifyResult:
    """What one verify run found, before any rendering.

    gated, budget : Table 1 rows of the gated studies and of the error budget
    convergence, separation, keys : the convergence, separation-survey and shear-key rows
    responses : (study name, period) -> (analytic, OpenSees) `Response`s of the Table 1 rows
    key_responses : ("keys", solver, T, V/H) -> `Response` of the shear-key rows
    exact_pct, acceptable_pct : the verdict levels used [%]
    wall_time_s : how long the run took [s]
    """

    bridge: Bridge
    gated: pd.DataFrame
    budget: pd.DataFrame
    convergence: pd.DataFrame
    separation: pd.DataFrame
    keys: pd.DataFrame
    responses: dict
    key_responses: dict
    exact_pct: float
    acceptable_pct: float
    wall_time_s: float
    gated_studies: tuple = table1.GATED
    budget_studies: tuple = table1.BUDGET

    @property
    def failures(self) -> list[str]:
        """One sentence per failed check of the gate (`compare.gates.failures`)."""
        return gates.failures(self.gated, self.keys)

    @property
    def passed(self) -> bool:
        return not self.failures


def analyse(bridge: Bridge, progress: bool = True, exact_pct: float = gates.EXACT_PCT,
            acceptable_pct: float = gates.ACCEPTABLE_PCT, cache=None,
            converge: tuple = (table1.FIXED,)) -> VerifyResult:
    """Run every case of the report once (or read it from the response `cache` folder)
    and tabulate the comparison; `converge`: the gated studies whose rows get the
    convergence study (the V/H = 0.65 one by default, `table1.GATED` for all)."""
    start = time.perf_counter()
    keyed = {}
    for study in (*table1.GATED, *table1.BUDGET):
        for period in study.periods:
            an, fe = study.cases(bridge, period)
            keyed[("an", study.name, period)] = an
            keyed[("fe", study.name, period)] = fe
    conv_cases = {k: c for study in converge for k, c in convergence.cases(bridge, study).items()}
    sep_cases = separation.cases(bridge)
    key_cases = demands.cases(bridge)
    groups = (keyed, conv_cases, sep_cases, key_cases)
    everything = [case for group in groups for case in group.values()]
    results = run_unique(everything, progress=progress, desc="verify", cache=cache)
    done = dict(zip([key for group in groups for key in group], results))

    responses = {(s.name, p): (done[("an", s.name, p)], done[("fe", s.name, p)])
                 for s in (*table1.GATED, *table1.BUDGET) for p in s.periods}
    levels = dict(exact_pct=exact_pct, acceptable_pct=acceptable_pct)
    gated = table1.table(table1.GATED, responses, **levels)
    conv = pd.concat([convergence.table(study, {k: done[k] for k in conv_cases},
                                        gated[gated.study == study.name])
                      for study in converge], ignore_index=True)
    return VerifyResult(
        bridge=bridge, gated=table1.with_convergence(gated, conv),
        budget=table1.with_convergence(table1.table(table1.BUDGET, responses, **levels), conv),
        convergence=conv,
        separation=separation.table({k: done[k] for k in sep_cases}),
        keys=demands.table({k: done[k] for k in key_cases}), responses=responses,
        key_responses={k: done[k] for k in key_cases}, exact_pct=exact_pct,
        acceptable_pct=acceptable_pct, wall_time_s=time.perf_counter() - start)


def run(bridge: Bridge, progress: bool = True, exact_pct: float = gates.EXACT_PCT,
        acceptable_pct: float = gates.ACCEPTABLE_PCT,
        command: str = "python -m compare verify", cache=None,
        converge: tuple = (table1.FIXED,)) -> VerifyResult:
    """`analyse`, then write reports/ from the result; returns it (`passed` gates the exit)."""
    result = analyse(bridge, progress, exact_pct, acceptable_pct, cache, converge)
    report.write(result, command=command)
    return result
