"""Shear-key collisions and demand-capacity ratios, analytic against OpenSees (paper §3.2).

Both solvers run with the shear keys on and matched physics otherwise. The rows compare
what the paper's safety argument rests on: the peak collision force (Eq 33-36), when the
collisions start, the peak pier-base moment (Eq 31) and the two peak DCRs (Eq 30, 33).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from bridge import Bridge, GroundMotion, Response
from bridge.response import capacity_note

from compare.run.cases import paired, perturbed
from compare.verify import gates, metrics

#: (period T [s], V/H): the issue's named case, and the fixed-V/H period that collides most.
CASES = ((0.2, 1.5), (0.3, 0.65))
OPTIONS = dict(switching="full", damping="modal", shear_keys=True)
#: Relative changes of the input with which the analytic solver is run against itself, to
#: say how sensitive a late collision start is.
PERTURBATIONS = (1e-6, 1e-4)


def cases(bridge: Bridge, which: tuple = CASES) -> dict:
    """{("keys", solver, T, V/H): Case} for every row of `which` ((T [s], V/H) pairs, the
    paper's by default), and the analytic case with its input scaled by 1 + eps for each
    of `PERTURBATIONS` (solver "perturbed:<eps>")."""
    out = {}
    for period, vh in which:
        pair = paired(bridge, GroundMotion.harmonic(period, vh=vh),
                      {"analytic": OPTIONS, "opensees": OPTIONS})
        for case in pair:
            out[("keys", case.solver, period, vh)] = case
        for eps in PERTURBATIONS:
            out[("keys", f"perturbed:{eps:g}", period, vh)] = perturbed(pair[0], eps)
    return out


def collisions(response: Response, merge_s: float, support: int | None = None
               ) -> tuple[list[float], int]:
    """The start times [s] of the shear-key collisions (of the keys at interior `support` of
    a multi-span bridge), and how many re-impacts were merged: a key that releases and
    strikes again within `merge_s` [s] is one collision, its force having grazed zero (the
    time-stepping solver can see such a graze as a release and an impact one step apart
    where the exact solution stays in contact)."""
    starts, merged, released = [], 0, {}
    for ev in response.events:
        if support is not None and ev.support != support:
            continue
        if ev.kind == "release":
            released[ev.side] = ev.time
        elif ev.kind == "impact":
            if ev.time - released.get(ev.side, -np.inf) <= merge_s:
                merged += 1
            else:
                starts.append(ev.time)
    return starts, merged


def sensitivity(start: float, an: Response, twins: dict, dt: float) -> float:
    """The smallest relative input change (of `twins`: eps -> the analytic response to the
    input scaled by 1 + eps) that moves the analytic solver's own events by more than `dt`
    [s] at or before `start` [s]; NaN if none does."""
    for eps in sorted(twins):
        if metrics.agreement_horizon(an, twins[eps], dt) <= start + dt:
            return eps
    return float("nan")


def row(period: float, vh: float, an: Response, fe: Response, twins: dict | None = None,
        support: int | None = None) -> dict:
    """One comparison row; forces in MN, moments in MN m. With `twins` (eps -> perturbed
    analytic response), the first start that differs by more than a step says how sensitive
    it is (`sensitivity`). On a multi-span bridge one row per interior `support`: its keys'
    collisions, its pier's moment and ratios (its columns `<quantity>_<j>`) and capacities."""
    # support None on the paper's bridge: its one pier (`Response.column`)
    def peak(response, quantity):
        return response.peak(quantity, support=support)
    dt = float(an.meta["options"]["dt"])
    (t_an, merged_an), (t_fe, merged_fe) = (collisions(r, dt, support) for r in (an, fe))
    first_an = t_an[0] if t_an else float("nan")
    first_fe = t_fe[0] if t_fe else float("nan")
    force = metrics.peak_difference_pct(an.series("shear_key_force", support),
                                        fe.series("shear_key_force", support))
    moment = metrics.peak_difference_pct(an.series("pier_base_moment", support),
                                         fe.series("pier_base_moment", support))
    paired = min(len(t_an), len(t_fe))
    errors = np.abs(np.subtract(t_an[:paired], t_fe[:paired]))
    start_error = float(np.max(errors)) if paired else float("nan")
    late = [t for t, e in zip(t_an[:paired], errors) if e > dt]
    late_start = late[0] if late else float("nan")
    capacity = {key: an.meta_at(key, support)
                for key in ("moment_capacity_N_m", "shear_key_capacity_N")}
    return {
        "period_s": period, "vh": vh, "support": support,
        "collisions_analytic": len(t_an), "collisions_opensees": len(t_fe),
        "regrazes_analytic": merged_an, "regrazes_opensees": merged_fe,
        "first_impact_analytic_s": first_an, "first_impact_opensees_s": first_fe,
        "first_impact_within_step": bool(len(t_an) == len(t_fe)
                                         and (not paired or errors[0] <= dt)),
        "impacts_within_step": f"{int(np.sum(errors <= dt))} of {paired}",
        "worst_impact_time_difference_s": start_error,
        "late_start_s": late_start,
        "late_start_sensitive_to": (sensitivity(late_start, an, twins, dt)
                                    if late and twins else float("nan")),
        "peak_force_analytic_MN": 1e-6 * peak(an, "shear_key_force"),
        "peak_force_opensees_MN": 1e-6 * peak(fe, "shear_key_force"),
        "force_difference_pct": force,
        # no collision in either solver: the same answer, and no force to compare
        "force_within_tolerance": bool(abs(force) <= gates.KEY_FORCE_TOLERANCE_PCT
                                       or not (t_an or t_fe)),
        "peak_moment_analytic_MN_m": 1e-6 * peak(an, "pier_base_moment"),
        "peak_moment_opensees_MN_m": 1e-6 * peak(fe, "pier_base_moment"),
        "moment_difference_pct": moment,
        "dcr_moment_analytic": peak(an, "dcr_moment"),
        "dcr_moment_opensees": peak(fe, "dcr_moment"),
        "dcr_moment_axial_analytic": peak(an, "dcr_moment_axial"),
        "dcr_shear_key_analytic": peak(an, "dcr_shear_key"),
        "dcr_shear_key_opensees": peak(fe, "dcr_shear_key"),
        "beyond_capacity": beyond_capacity(an, fe, support=support),
        "moment_capacity_MN_m": 1e-6 * capacity["moment_capacity_N_m"],
        "shear_key_capacity_MN": 1e-6 * capacity["shear_key_capacity_N"],
        "opensees_step_s": float(fe.meta["options"].get("max_step", float("nan"))),
    }


def matched(an: Response, fe: Response) -> tuple[float, bool]:
    """How far two shear-key runs agree: the time [s] up to which their event sequences
    match within an output step (`metrics.agreement_horizon`), and whether every support's
    row passes the gate (`gates.key_failures`): what `compare.verify.refine` refines
    OpenSees until."""
    dt = float(an.meta["options"]["dt"])
    rows = pd.DataFrame([row(float("nan"), float("nan"), an, fe, support=j)
                         for j in an.piers])
    return metrics.agreement_horizon(an, fe, dt), not gates.key_failures(rows)


def failing(done: dict) -> list[tuple[float, float]]:
    """The (T [s], V/H) cases of responses keyed as in `cases` whose rows fail the gate."""
    return [(p, vh) for p, vh in run_cases(done)
            if not matched(done[("keys", "analytic", p, vh)],
                           done[("keys", "opensees", p, vh)])[1]]


def where(r) -> str:
    """A row's name in a sentence: its period and V/H, and its support on a multi-span
    bridge."""
    support = getattr(r, "support", None)
    return f"T = {r.period_s:g} s, V/H = {r.vh:g}" + (
        "" if support is None or support != support else f", support {int(support)}")


def beyond_capacity(*responses: Response, support: int | None = None) -> str:
    """Which peak demand-capacity ratios reach 1 in any of `responses`, in words ("" where
    none does), each solver's value named: both solvers model an elastic pier and key, so
    such a row is a demand the section would not carry, which a page must say beside the
    number. On a multi-span
    bridge, those of interior `support` alone (its columns `<ratio>_<j>`)."""
    found: dict[str, dict[str, float]] = {}
    ratios: dict[str, str] = {}
    for resp in responses:
        mine = resp.ratio_columns(support)
        ratios |= mine
        for column, value in resp.beyond_capacity().items():
            if column in mine:
                found.setdefault(column, {})[resp.solver] = value
    return "; ".join(capacity_note(c, ratios[c], v) for c, v in found.items())


def run_cases(done: dict) -> list[tuple[float, float]]:
    """The (T [s], V/H) cases of responses keyed as in `cases`, in their order."""
    return [(p, vh) for kind, solver, p, vh in done if solver == "analytic"]


def table(done: dict) -> pd.DataFrame:
    """Rows of every case from responses keyed as in `cases` (of a multi-span bridge, one
    per case and interior support)."""
    def twins(p, vh):
        return {eps: done[key] for eps in PERTURBATIONS
                if (key := ("keys", f"perturbed:{eps:g}", p, vh)) in done}
    rows = []
    for p, vh in run_cases(done):
        an, fe = done[("keys", "analytic", p, vh)], done[("keys", "opensees", p, vh)]
        rows += [row(p, vh, an, fe, twins(p, vh), support=j) for j in an.piers]
    return pd.DataFrame(rows)
