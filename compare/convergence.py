"""Convergence of the Table 1 peaks: OpenSees over time step and mesh, analytic over modes.

OpenSees: three analysis steps (the default 2.5e-4 s and two coarser by factors of 2) and
three meshes (10, 20 and 40 elements per span, pier elements half as many) with observed
order and the grid convergence index (Roache, F_s = 1.25). Analytic: 5, 10, 20 modes per
state; its time integration is exact, so modes are its only discretisation.

Each row then says which error source dominates: the estimated numerical errors of the
default runs (FE step, FE mesh, analytic modes) against the observed difference between
the solvers. When the difference is larger than all of them together, the remainder is a
difference of the models, not of their discretisations.
"""
from __future__ import annotations

import pandas as pd

from bridge import Bridge

from . import metrics
from .cases import Case
from .table1 import QUANTITIES, Study

STEPS_S = (2.5e-4, 5e-4, 1e-3)                       # fine -> coarse, ratio 2
MESHES = ((40, 20), (20, 10), (10, 5))                 # (per span, pier), fine -> coarse
MODES = (5, 10, 20)


def cases(bridge: Bridge, study: Study) -> dict:
    """All cases of the study, keyed (kind, level, period)."""
    out = {}
    for period in study.periods:
        motion = study.motion(period)
        for h in STEPS_S:
            out[("step", h, period)] = Case(bridge, motion, "opensees",
                                            {**study.fem_options, "max_step": h})
        for per_span, pier in MESHES:
            out[("mesh", per_span, period)] = Case(
                bridge, motion, "opensees",
                {**study.fem_options, "elements_per_span": per_span, "pier_elements": pier})
        for n in MODES:
            out[("modes", n, period)] = Case(bridge, motion, "analytic",
                                             {**study.analytic_options, "n_modes": n})
    return out


def table(study: Study, results: dict, differences: pd.DataFrame) -> pd.DataFrame:
    """One row per period and quantity, from responses keyed like `cases`."""
    rows = []
    for period in study.periods:
        for column, label in QUANTITIES.items():
            step = [results[("step", h, period)].peak(column) for h in STEPS_S]
            mesh = [results[("mesh", m, period)].peak(column) for m, _ in MESHES]
            modes = [results[("modes", n, period)].peak(column) for n in MODES]
            p_step = metrics.observed_order(*step, ratio=2.0)
            p_mesh = metrics.observed_order(*mesh, ratio=2.0)
            # the default OpenSees run is the finest step and the middle mesh
            err_step = metrics.gci_fine(step[0], step[1], 2.0, p_step)
            err_mesh = metrics.gci_coarse(mesh[0], mesh[1], 2.0, p_mesh)
            err_modes = abs(modes[0] - modes[2]) / abs(modes[2])
            diff = differences.loc[(differences.period_s == period)
                                   & (differences.quantity == label), "difference_pct"].iloc[0]
            estimates = {"OpenSees time step": err_step, "OpenSees mesh": err_mesh,
                         "analytic modes": err_modes}
            numerical = sum(estimates.values())
            dominant = max(estimates, key=estimates.get)
            if abs(diff) / 100.0 > 2.0 * numerical:
                dominant = "model difference (beyond both discretisations)"
            rows.append({
                "study": study.name, "period_s": period, "quantity": label,
                **{f"fe_step_{h:g}_mm": 1e3 * v for h, v in zip(STEPS_S, step)},
                "fe_step_order": p_step, "fe_step_gci_pct": 100.0 * err_step,
                **{f"fe_mesh_{m}_mm": 1e3 * v for (m, _), v in zip(MESHES, mesh)},
                "fe_mesh_order": p_mesh, "fe_mesh_error_pct": 100.0 * err_mesh,
                **{f"analytic_{n}_modes_mm": 1e3 * v for n, v in zip(MODES, modes)},
                "analytic_modes_error_pct": 100.0 * err_modes,
                "difference_pct": diff, "dominant_error": dominant,
            })
    return pd.DataFrame(rows)
