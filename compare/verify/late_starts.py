"""What limits a collision start that differs between the solvers by more than a step.

From the shear-key rows (`compare.verify.demands`: the late start and the smallest
relative input change that moves the analytic solver's own events there) and the
convergence rows (OpenSees' discretisation error at the same period): a start whose
sensitivity is below OpenSees' own error is limited by the problem (how sensitive the
bounce sequence is there), one above it is not explained by the sensitivity, and an
insensitive one is the solvers' difference. `compare.render.report` words it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import pandas as pd

from compare.verify import demands


@dataclass(frozen=True)
class LateStart:
    """period_s, vh : the row; start_s [s] : the collision start more than a step apart;
    sensitive_to : the smallest relative input change that moves it in the analytic
    solver (NaN: none up to max_change); fe_error_pct : OpenSees' largest discretisation
    error of the peaks at that period (over the studied rows if that period has none;
    None without convergence rows or for an insensitive start) and at_period whether it
    is that period's; limited_by_sensitivity : that error reaches the change (None where
    there is no error to compare); support : the row's interior support on a multi-span
    bridge (None: the two-span model's one pier)."""

    period_s: float
    vh: float
    start_s: float
    sensitive_to: float
    max_change: float
    fe_error_pct: float | None = None
    at_period: bool = True
    limited_by_sensitivity: bool | None = None
    support: int | None = None

    @property
    def sensitive(self) -> bool:
        return math.isfinite(self.sensitive_to)


def explain(keys: pd.DataFrame, conv: pd.DataFrame) -> list[LateStart]:
    """One `LateStart` per shear-key row whose collision start is more than a step apart."""
    out = []
    for r in keys.itertuples():
        if not math.isfinite(r.late_start_s):
            continue
        error, at_period, limited = None, True, None
        if math.isfinite(r.late_start_sensitive_to) and not conv.empty:
            # OpenSees' discretisation error at the same period: how far its solution is
            # from the exact one, against the input change that moves this start
            same = conv[conv.period_s == r.period_s]
            errors = (same if not same.empty else conv)[["fe_step_gci_pct",
                                                          "fe_mesh_error_pct"]].max(axis=1)
            error, at_period = float(errors.max()), not same.empty
            limited = error / 100.0 >= r.late_start_sensitive_to
        support = getattr(r, "support", None)
        out.append(LateStart(r.period_s, r.vh, r.late_start_s, r.late_start_sensitive_to,
                             max(demands.PERTURBATIONS), error, at_period, limited,
                             None if support is None else int(support)))
    return out
