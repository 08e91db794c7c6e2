"""The runs of a fragility study: each (record, scale factor, solver) a case, each turned in
its worker into one row of demands (`Measure`), cached as rows (`compare.run.sweep.run`).

A row holds the run's demands (`limits.demands`), the time each limit state was first
reached, the solver's own verdict and the run's **horizon**: for the analytic solver its
predictability horizon (its events against its own with the input scaled by
1 + `compare.records.analysis.PERTURBATION`; the whole record where the girder never lifts, since
the contact problem is then linear), for OpenSees its agreement horizon with the analytic
solver on the same output grid, whose demands the row carries too (prefixed analytic_).
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from bridge import Bridge

from compare.fragility.limits import DEMANDS, PIER_CAPACITY, demands, first_exceedance
from compare.records.analysis import PERTURBATION
from compare.run import sweep
from compare.run.cases import Case, paired, perturbed
from compare.verify.metrics import agreement_horizon

#: the matched models of the gated comparisons, with the shear keys on (DCR_V is a demand)
OPTIONS = {"switching": "full", "damping": "modal", "shear_keys": True}


def _verdict(resp) -> float:
    verdict = resp.meta["converged"]["verdict"]
    return math.nan if verdict is None else float(bool(verdict))


@dataclass(frozen=True)
class Measure:
    """Turns a case into its row (module docstring). `reference` : the analytic options an
    OpenSees row is compared with."""

    limit_states: tuple
    reference: tuple = ()
    twin: bool = True

    @property
    def keys(self) -> tuple:
        return (*DEMANDS, *(f"t_{ls.name}_s" for ls in self.limit_states),
                "t_past_capacity_s", "horizon_s", "t_end_s", "verdict")

    def row(self, resp) -> dict:
        return {**demands(resp),
                **{f"t_{ls.name}_s": first_exceedance(resp, ls) for ls in self.limit_states},
                # when the elastic pier first reached its capacity (NaN: never)
                "t_past_capacity_s": first_exceedance(resp, PIER_CAPACITY),
                "t_end_s": float(resp.time[-1]), "verdict": _verdict(resp)}

    def __call__(self, case: Case) -> dict:
        resp = case.run()
        out = self.row(resp)
        dt = float(resp.meta["options"]["dt"])
        if case.solver != "analytic":
            options = {**dict(self.reference), "dt": case.options["dt"]}
            ref = Case(case.bridge, case.motion, "analytic", options).run()
            out.update({f"analytic_{k}": v for k, v in self.row(ref).items()
                        if k in DEMANDS or k.startswith("t_")})
            out["horizon_s"] = agreement_horizon(ref, resp, tolerance=dt)
        elif self.twin and out["separations"] > 0:
            out["horizon_s"] = agreement_horizon(resp, perturbed(case, PERTURBATION).run(),
                                                 tolerance=dt)
        else:
            out["horizon_s"] = out["t_end_s"]
        return out

    def digest(self) -> str:
        """Names the cache folder of this measure's rows: its limit states, options and the
        source of the code that makes a row (this module and `limits`), so that a change
        to how a demand is read recomputes the rows."""
        text = json.dumps([[ls.name, ls.demand, ls.threshold] for ls in self.limit_states]
                          + [sorted(self.reference), self.twin], default=repr)
        digest = hashlib.sha256(text.encode())
        for name in ("runs.py", "limits.py"):
            digest.update((Path(__file__).parent / name).read_bytes())
        return digest.hexdigest()[:12]


@dataclass(frozen=True)
class Plan:
    """One run to make: record index, scale factor [-] of its unscaled motion, the IM level
    it reaches [SI], what it is for ("stripe", "cloud", "ida", "check") and the solver."""

    record: int
    scale: float
    level: float
    purpose: str
    solver: str = "analytic"


def cases(bridge: Bridge, motions: list, plans: list[Plan], analytic: dict,
          opensees: dict) -> list[tuple[dict, Case]]:
    """The sweep items of `plans`: OpenSees runs on the output grid the analytic solver
    would share with them (`compare.run.cases.paired`)."""
    out = []
    for plan in plans:
        motion = motions[plan.record].scaled(plan.scale)
        if plan.solver == "analytic":
            case = Case(bridge, motion, "analytic", dict(analytic))
        else:
            case = paired(bridge, motion, {"analytic": analytic, "opensees": opensees})[1]
        out.append(({"record": plan.record, "scale": plan.scale, "level": plan.level,
                     "purpose": plan.purpose}, case))
    return out


def run(bridge: Bridge, motions: list, plans: list[Plan], measure: Measure, analytic: dict,
        opensees: dict, executor=None, cache: Path | None = None, progress: bool = True,
        name: str = "fragility") -> pd.DataFrame:
    """One row a plan (a failed run has its message in `error`), in the plans' order."""
    if not plans:
        return pd.DataFrame()
    items = cases(bridge, motions, plans, analytic, opensees)
    folder = None if cache is None else Path(cache) / f"fragility-{measure.digest()}"
    return sweep.run(items, executor=executor, cache=folder, progress=progress,
                     failures="keep", measure=measure, required=measure.keys, name=name)

