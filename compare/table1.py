"""The paper's Table 1 regenerated: peak horizontal displacements, analytic vs OpenSees.

One row per excitation period and response quantity. The analytic result is the reference,
as in the paper: difference = 100 (OpenSees / analytic - 1) [%].
"""
from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd
from tqdm import tqdm

import analytic
import fem
from bridge import Bridge, GroundMotion, Response

from . import metrics, paper

PERIODS_S = (0.1, 0.2, 0.4)
QUANTITIES = {"pier_top_y": "pier top", "girder_y": "girder at x = 0", "bearing_y": "bearing"}


@dataclass(frozen=True)
class Study:
    """One Table 1 study: the excitation and the solver options of both sides.

    vh : V/H ratio of the vertical excitation, or "dynamic" (Eq 29); 0 switches it off
    switching : switching policy, the same for both solvers
    tolerance_pct : largest |peak difference| of a row counted as agreement [%]
    """

    name: str
    title: str
    vh: float | str = 0.0
    switching: str = "none"
    periods: tuple[float, ...] = PERIODS_S
    tolerance_pct: float = 1.0
    analytic_options: dict = field(default_factory=dict)
    fem_options: dict = field(default_factory=dict)


CONTACT_STUDY = Study(
    name="contact",
    title="Contact state throughout (vertical excitation off)",
    vh=0.0, switching="none", tolerance_pct=1.0,
)


def run_case(bridge: Bridge, study: Study, period: float) -> tuple[Response, Response]:
    """(analytic, OpenSees) responses of one row's excitation."""
    motion = GroundMotion.harmonic(period, vh=study.vh)
    an = analytic.solve(bridge, motion, switching=study.switching, **study.analytic_options)
    fe = fem.solve(bridge, motion, switching=study.switching, **study.fem_options)
    return an, fe


def rows(study: Study, period: float, an: Response, fe: Response) -> list[dict]:
    """Table rows of one period, displacements in mm."""
    out = []
    for column, label in QUANTITIES.items():
        a, f = an.frame[column].to_numpy(), fe.frame[column].to_numpy()
        diff = metrics.peak_difference_pct(a, f)
        row = {
            "study": study.name,
            "period_s": period,
            "quantity": label,
            "analytic_mm": 1e3 * metrics.peak(a),
            "opensees_mm": 1e3 * metrics.peak(f),
            "difference_pct": diff,
            "history_error_pct": 100.0 * metrics.max_norm_error(a, f),
            "within_tolerance": bool(abs(diff) <= study.tolerance_pct),
        }
        published = paper.TABLE1.get(period) if column == "pier_top_y" else None
        row["paper_analytic_mm"] = published["analytic_mm"] if published else float("nan")
        row["paper_opensees_mm"] = published["opensees_mm"] if published else float("nan")
        row["paper_error_pct"] = published["error_pct"] if published else float("nan")
        out.append(row)
    return out


def run_study(bridge: Bridge, study: Study, progress: bool = True):
    """All rows of a study and the responses behind them, keyed by period [s]."""
    table, responses = [], {}
    for period in tqdm(study.periods, desc=study.name, disable=not progress, unit="case"):
        an, fe = run_case(bridge, study, period)
        responses[period] = (an, fe)
        table.extend(rows(study, period, an, fe))
    return pd.DataFrame(table), responses
