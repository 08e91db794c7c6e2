"""A chaotic bounce compared by its statistics after the predictability horizon.

Where the girder bounces chaotically, a change of the input by one part in a million moves
its later landings: the analytic solution parts from its own perturbed twin before the end,
and no second solver can follow one sequence further than the physics allows. Up to the
solvers' agreement horizon the rows compare the histories; after it, what is reproducible
is the bounce's statistics. An ensemble of analytic runs with the input scaled by 1 + eps
(`EPSILONS`) says how far they spread: per bearing, the separations per second, the
fraction of the time open and the peak contact force after the horizon
(`compare.records.analysis.beyond`), and OpenSees' value must lie within the ensemble's
5-95 % range, widened by one separation and one output step (the resolution of a count and
of a fraction). A case whose analytic solution matches every twin to the end is not
chaotic: there a parted OpenSees run is OpenSees' error (`compare.verify.refine`), not the
physics', and no statistics stand in for the history.
"""
from __future__ import annotations

import numpy as np

from compare.records.analysis import beyond
from compare.run.cases import Case, perturbed
from compare.verify import metrics

#: the ensemble's relative input changes [-]
EPSILONS = tuple(sign * eps for eps in (1e-6, 3e-6, 1e-5, 3e-5, 1e-4) for sign in (1, -1))
#: the statistics compared after the horizon (`beyond`'s names)
STATISTICS = ("rate_per_s", "open_fraction", "peak_contact_MN")
#: the ensemble's range [-]
QUANTILES = (0.05, 0.95)


def cases(case: Case) -> list[Case]:
    """The ensemble of the analytic `case`: its input scaled by 1 + eps, each of `EPSILONS`."""
    return [perturbed(case, eps) for eps in EPSILONS]


def predictability(an, twins) -> float:
    """The analytic solution's predictability horizon [s]: the earliest time at which it
    parts from one of its perturbed `twins` (one output step tolerance); the end of the
    history where it matches them all."""
    dt = float(an.meta["options"]["dt"])
    return float(min(metrics.agreement_horizon(an, twin, dt) for twin in twins))


def rows(study: str, period: float, an, fe, twins, horizon: float) -> list[dict]:
    """Per bearing (every support of the layout) and statistic, after `horizon` [s]: the
    analytic, OpenSees and ensemble values, the ensemble's range and whether OpenSees lies
    in it (`within`)."""
    end = float(an.time[-1])
    span = end - horizon
    dt = float(an.meta["options"]["dt"])
    slack = {"rate_per_s": 1.0 / span if span > 0 else 0.0,
             "open_fraction": dt / span if span > 0 else 0.0, "peak_contact_MN": 0.0}
    layout = an.layout
    out = []
    for support in layout.supports:
        where = dict(support=support, abutment=support in layout.abutments)
        ours, theirs = beyond(an, horizon, **where), beyond(fe, horizon, **where)
        ensemble = [beyond(twin, horizon, **where) for twin in twins] + [ours]
        for name in STATISTICS:
            values = np.array([member[name] for member in ensemble], dtype=float)
            low, high = np.quantile(values, QUANTILES)
            low, high = low - slack[name], high + slack[name]
            out.append({"study": study, "period_s": period, "support": support,
                        "statistic": name, "from_s": horizon, "analytic": ours[name],
                        "opensees": theirs[name], "ensemble_low": low, "ensemble_high": high,
                        "members": len(ensemble),
                        "within": bool(low <= theirs[name] <= high)})
    return out
