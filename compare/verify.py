"""`make verify`: every case of the report, run once each, then the report and its verdict."""
from __future__ import annotations

import time

from bridge import Bridge

from . import convergence, report, separation, table1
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
    everything = list(keyed.values()) + list(conv_cases.values()) + list(sep_cases.values())
    results = run_unique(everything, progress=progress, desc="verify")
    done = dict(zip(list(keyed) + list(conv_cases) + list(sep_cases), results))

    responses = {(s.name, p): (done[("an", s.name, p)], done[("fe", s.name, p)])
                 for s in (*table1.GATED, *table1.BUDGET) for p in s.periods}
    levels = dict(exact_pct=exact_pct, acceptable_pct=acceptable_pct)
    gated = table1.table(table1.GATED, responses, **levels)
    budget = table1.table(table1.BUDGET, responses, **levels)
    conv = convergence.table(table1.FIXED, {k: done[k] for k in conv_cases},
                             gated[gated.study == table1.FIXED.name])
    sep = separation.table({k: done[k] for k in sep_cases})
    return report.write(bridge, {"gated": gated, "budget": budget, "convergence": conv,
                                 "separation": sep, "responses": responses,
                                 "studies": studies},
                        command=command, wall_time_s=time.perf_counter() - start)
