"""What a verify run exercised, from its rows: which cases switched in both solvers, which
bearings lifted, which shear keys closed.

A gate passes what its cases test. A row whose case never lifts the girder compares the
linear contact state, and a shear-key row without a collision compares two zeros; both
pass, and neither shows the state switching the workbench exists to verify. The page and
the command's last line say what was exercised and claim nothing about what was not
(`compare.render.report.verdict_words`).
"""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd


@dataclass(frozen=True)
class Exercised:
    """cases : the gated (study, period) cases
    switched : those at which a bearing separates in both solvers
    one_solver : those at which only one solver separates (a failed row says so)
    supports : every support with a gated bearing, along the bridge
    lifted : the supports whose bearing separates in both solvers in some case
    key_cases : the shear-key (T [s], V/H) cases run
    keys_closed : the (T [s], V/H, support) at which a key closes in both solvers
    """

    cases: tuple
    switched: tuple
    one_solver: tuple
    supports: tuple
    lifted: tuple
    key_cases: tuple
    keys_closed: tuple

    @property
    def never_lifted(self) -> tuple:
        """The supports whose bearing no case lifted."""
        return tuple(j for j in self.supports if j not in self.lifted)


def exercised(gated: pd.DataFrame, keys: pd.DataFrame) -> Exercised:
    """What the Table 1 rows `gated` (`table1.rows`: a row per study, period, support and
    quantity, with that support's separations) and the shear-key rows `keys`
    (`demands.table`) exercised."""
    per_support = gated.drop_duplicates(["study", "period_s", "support"])
    both = per_support[(per_support.separations_analytic > 0)
                       & (per_support.separations_opensees > 0)]
    either = per_support[(per_support.separations_analytic > 0)
                         != (per_support.separations_opensees > 0)]

    def cases(df):
        return tuple(dict.fromkeys(zip(df.study, df.period_s)))
    key_cases, closed = (), ()
    if not keys.empty:
        key_cases = tuple(dict.fromkeys(zip(keys.period_s, keys.vh)))
        hit = keys[(keys.collisions_analytic > 0) & (keys.collisions_opensees > 0)]
        closed = tuple(zip(hit.period_s, hit.vh, (int(j) for j in hit.support)))
    return Exercised(
        cases=cases(per_support), switched=cases(both), one_solver=cases(either),
        supports=tuple(sorted({int(j) for j in per_support.support})),
        lifted=tuple(sorted({int(j) for j in both.support})), key_cases=key_cases,
        keys_closed=closed)
