"""A folder of records through both solvers, as one typed result: the rows of the records
both solvers ran (`compare.records.analysis.row`), the failures, the records a solver
refused with the reason, and the folder's files that are not records.
`compare.render.records_page` writes it as a page, a CSV and overlays.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from bridge import Bridge

from compare.records import analysis as records
from compare.run.cases import Refused, run_unique


@dataclass
class RecordsRun:
    """folder : the folder read; survey : what it holds (`analysis.survey`); table : one row
    per record that both solvers ran; responses : (record, solver) -> the run's `Response`
    (or `Refused`); failures : one sentence per record out of tolerance up to its horizon
    or refused by a solver; motions : record -> the `GroundMotion` it ran;
    refused : (record, reason) of the records a solver refused;
    unused : (file, reason) of the folder's files that are not records; wall_time_s [s]."""

    folder: Path
    survey: records.Survey
    table: pd.DataFrame
    responses: dict
    failures: list[str]
    motions: dict = field(default_factory=dict)
    refused: list = field(default_factory=list)
    unused: list = field(default_factory=list)
    wall_time_s: float = 0.0

    @property
    def ran(self) -> bool:
        """Whether any record has a row."""
        return not self.table.empty


#: the cases of a record that must all run for its row
SOLVER_KEYS = ("analytic", "opensees", "perturbed")


def _refusal(done: dict, name: str) -> str | None:
    """The first solver's refusal among a record's cases (`SOLVER_KEYS`), None if all ran."""
    return next((done[(name, s)].error for s in SOLVER_KEYS
                 if isinstance(done[(name, s)], Refused)), None)


def run(folder, bridge: Bridge, units: str = "m/s2", pga: float | None = None, cache=None,
        progress: bool = True, modal_check: bool = True, fe_check: bool = False
        ) -> RecordsRun:
    """Run every record of `folder` (`analysis.survey`) through both solvers on `bridge`. A
    record a solver refuses, or that cannot be read, is kept with the reason and counts as
    a failure; every other record still runs."""
    start = time.perf_counter()
    found = records.survey(folder, units=units, pga=pga)
    cases, refused = {}, []
    for record in found.records:
        try:
            cases.update(records.cases(bridge, [record], modal_check=modal_check,
                                       fe_check=fe_check))
        except ValueError as err:           # a file that cannot be read, named by its reader
            refused.append((record.name, f"cannot be read: {err}"))
    done = dict(zip(cases, run_unique(list(cases.values()), progress=progress,
                                      desc="records", cache=cache, keep_failures=True)))
    refused += [(r.name, why) for r in found.records if (r.name, "analytic") in cases
                and (why := _refusal(done, r.name))]
    ran = [r for r in found.records if r.name not in dict(refused)]
    df = records.table(ran, done) if ran else pd.DataFrame(columns=["record"])
    failures = (records.failures(df) if ran else []) + [
        f"record {name}: refused ({why})" for name, why in refused]
    return RecordsRun(Path(folder), found, df, done, failures, records.motions(cases),
                      refused, found.unused, time.perf_counter() - start)
