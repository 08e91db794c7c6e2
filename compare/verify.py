"""`make verify`: every case of the report, run once each, then the report and its verdict."""
from __future__ import annotations

import time

from bridge import Bridge

from . import convergence, demands, report, separation, table1
from .cases import run_unique


def run(bridge: Bridge, progress: bool = True, exact_pct: float = 1.0,
        acceptable_pct: float = 5.0, command: str = "python -m compare verify") -> dict:
    """Run all studies, write reports/, return the summary (its "pass" gates the exit code)."""
    start = time.perf_counter()
    studies = {"gated": table1.GATED, "budget": table1.BUDGET}
    keyed = {}
    for study in (*table1.GATED, *table1.BUDGET):
        for period in study.periods:
            an, fe = study.cases(bridge, period)
            keyed[("an", study.name, period)] = an
            keyed[("fe", study.name, period)] = fe
    conv_cases = convergence.cases(bridge, table1.FIXED)
    sep_cases = separation.cases(bridge)
    key_cases = demands.cases(bridge)
    groups = (keyed, conv_cases, sep_cases, key_cases)
    everything = [case for group in groups for case in group.values()]
    results = run_unique(everything, progress=progress, desc="verify")
    done = dict(zip([key for group in groups for key in group], results))

    responses = {(s.name, p): (done[("an", s.name, p)], done[("fe", s.name, p)])
                 for s in (*table1.GATED, *table1.BUDGET) for p in s.periods}
    levels = dict(exact_pct=exact_pct, acceptable_pct=acceptable_pct)
    gated = table1.table(table1.GATED, responses, **levels)
    budget = table1.table(table1.BUDGET, responses, **levels)
    conv = convergence.table(table1.FIXED, {k: done[k] for k in conv_cases},
                             gated[gated.study == table1.FIXED.name])
    sep = separation.table({k: done[k] for k in sep_cases})
    keys = demands.table({k: done[k] for k in key_cases})
    key_responses = {k: done[k] for k in key_cases}
    return report.write(bridge, {"gated": gated, "budget": budget, "convergence": conv,
                                 "separation": sep, "keys": keys, "key_responses": key_responses,
                                 "responses": responses, "studies": studies},
                        command=command, wall_time_s=time.perf_counter() - start)
