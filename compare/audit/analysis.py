"""The audit as an analysis: the paper's numbers fitted group by group, the conflicts between
groups, and the closed-form pre-checks, as one typed `AuditResult` with its
classifications (which groups are met, which searches did not agree, which pairs
conflict). `compare.render.audit_page` words it and writes audit.md and audit.json.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from bridge import Bridge

from compare.audit import fit as audit, paper, precheck
from compare.run.cases import own_pool
from compare.run.paths import DEFAULT_CACHE

#: A group is met when its typical miss (rms of the log-ratios, as a percentage) is within
#: this [%]; two groups conflict when fitting them jointly adds more than this to it.
MET_PCT = 5.0
CONFLICT_PCT = 5.0


@dataclass
class AuditResult:
    """groups : name -> `audit.GroupFit`; predictions : group -> target name -> model / target
    - 1 at that group's optimum, for the targets of the other groups (out of fit); pairs :
    (a, b) -> the joint `audit.FitResult`; prechecks : the closed-form checks (`Precheck`);
    files : group -> the bridge file of its optimum, once written."""

    name: str
    base: Bridge
    groups: dict
    predictions: dict
    pairs: dict
    prechecks: list
    wall_time_s: float
    budget: audit.Budget
    joint: audit.FitResult | None = None
    files: dict = field(default_factory=dict)

    def met(self, name: str) -> bool:
        return self.groups[name].best.rms_pct <= MET_PCT

    def conflict(self, a: str, b: str) -> float:
        """What fitting a and b jointly adds to their typical miss [% points]."""
        joint = self.pairs[(a, b)]
        apart = audit.apart_cost(self.groups[a].best, self.groups[b].best)
        return audit.rms_pct(joint.cost) - audit.rms_pct(apart)

    def loose(self) -> list[str]:
        """The groups whose search spent its budget before its starts agreed on an optimum
        their targets determine."""
        return [n for n, gf in self.groups.items()
                if gf.best.determined and not gf.best.agreed]

    def undetermined(self) -> list[str]:
        """The groups whose targets do not determine their free parameters at the targets'
        precision (`FitResult.determined`)."""
        return [n for n, gf in self.groups.items() if not gf.best.determined]

    def conflicts(self) -> list[tuple[str, str]]:
        """The pairs of groups each met alone that cannot be met together: the joint fit
        adds more than `CONFLICT_PCT` to their typical miss."""
        return [(a, b) for a, b in self.pairs
                if self.met(a) and self.met(b) and self.conflict(a, b) > CONFLICT_PCT]

    def worst_target(self, name: str) -> str:
        """The target of group `name` its best fit misses most (NaN counts as far off)."""
        best = self.groups[name].best
        return max(best.residuals, key=lambda k: abs(np.nan_to_num(best.residuals[k], nan=9)))


def _runner(executor, cache):
    from compare.run.sweep import run

    def run_items(items):
        return run(items, executor=executor, cache=cache, progress=False,
                   failures="keep").to_dict(orient="records")
    return run_items


def analyse(groups, base: Bridge, budget: audit.Budget = audit.Budget(),
            bounds: dict | None = None, executor=None, cache=DEFAULT_CACHE / "audit",
            progress: bool = True, name: str = "audit", pairs: bool = True,
            with_prechecks: bool = True, joint: bool = False,
            with_alternatives: bool = True) -> AuditResult:
    """Fit each group, predict every other target from each optimum, fit every pair of
    groups met alone jointly (`pairs`) and everything together (`joint`)."""
    start = time.perf_counter()
    bounds = {**audit.BOUNDS, **(bounds or {})}
    with own_pool(executor) as pool:
        evaluator = audit.Evaluator(base, _runner(pool, cache))
        todo = len(groups) + (len(groups) * (len(groups) - 1) // 2 if pairs else 0) + joint
        with tqdm(total=todo, desc=name, unit="fit", disable=not progress) as bar:
            # a fit takes minutes: the bar says what it fits and how far it has come
            fitting = [""]
            evaluator.on_batch = lambda: bar.set_postfix_str(
                f"{fitting[0]}: {evaluator.evaluations} parameter sets so far")
            fits = {}
            for group in groups:
                fitting[0] = group.name
                fits[group.name] = audit.fit_group(evaluator, group, budget, bounds,
                                                   with_alternatives)
                bar.update()
            joined = _pairs(evaluator, groups, fits, budget, bounds, joint, bar) if pairs else {}
            everything = None
            if joint:
                free = {n: bounds[n] for g in groups for n in g.free}
                targets = tuple(t for g in groups for t in g.targets)
                everything = audit.fit(evaluator, targets, free, budget,
                                       init=[f.best.best for f in fits.values()])
                bar.update()
        predictions = {}
        for group in groups:
            others = tuple(t for g in groups if g is not group for t in g.targets)
            predictions[group.name] = _predict(evaluator, fits[group.name].best, others)
    checks = prechecks(base) if with_prechecks else []
    return AuditResult(name, base, fits, predictions, joined, checks,
                       time.perf_counter() - start, budget, everything)


def _pairs(evaluator, groups, fits: dict, budget, bounds, joint: bool, bar) -> dict:
    """The joint fits of the pairs of groups met apart: a group the model cannot meet alone
    says nothing new jointly."""
    met = [g.name for g in groups if fits[g.name].best.rms_pct <= MET_PCT]
    bar.total = len(groups) + len(met) * (len(met) - 1) // 2 + joint
    bar.refresh()
    joined = {}
    for i, a in enumerate(met):
        for b in met[i + 1:]:
            bar.set_postfix_str(f"{a} with {b}")
            joined[(a, b)] = audit.fit_pair(evaluator, fits[a], fits[b], budget, bounds)
            bar.update()
    return joined


def _predict(evaluator: audit.Evaluator, best: audit.FitResult, targets) -> dict:
    """model / target - 1 of `targets` at a group's optimum (the closest reading of each)."""
    if not targets:
        return {}
    values = evaluator.values(targets, [best.best])[0]
    return {t.name: audit.relative_residual(t, v[audit.best_reading(t, v)[0]])
            for t, v in zip(targets, values)}


# ---- the closed-form pre-checks --------------------------------------------------------------
@dataclass(frozen=True)
class Precheck:
    """One closed-form check of the paper's numbers (`compare.audit.precheck`): which check
    (`kind`), and the numbers it found, with the flags its verdict is read from (SI units,
    named with their unit)."""

    kind: str
    numbers: dict


#: the paper's first vertical period [s] (§3.1) and the printed bearing K_z [N/m]
PAPER_T1V_S, PRINTED_KZ_N_M = 0.23, 2.0e6
#: Table 1's horizontal amplitude [m/s2]
TABLE1_AMPLITUDE = 5.10


def _ratio(value: float, reference: float) -> dict:
    """value / reference and whether it agrees within `precheck.AGREE`."""
    ratio = value / reference
    return {"ratio": ratio, "agrees": abs(ratio - 1) <= precheck.AGREE}


def _table1_checks(bridge: Bridge) -> list[Precheck]:
    """Per pair of Table 1's rows the single-mode periods they imply, then whether one
    period serves all pairs and how a single mode's steady response at it compares."""
    rows = {T: 1e-3 * v["analytic_mm"] for T, v in paper.TABLE1.items()}
    zeta = bridge.bearing_damping_ratio
    periods = precheck.table1_periods(rows, zeta)
    out = []
    for (a, b), roots in periods.pairs.items():
        shared = periods.common is not None and any(
            abs(r / periods.common - 1) <= precheck.AGREE for r in roots)
        out.append(Precheck("table1_pair", {"a_s": a, "b_s": b, "roots_s": list(roots),
                                            "shared": shared}))
    numbers = {"common_s": periods.common}
    if periods.common is not None:
        steady = {T: precheck.steady_amplitude(periods.common, T, TABLE1_AMPLITUDE, zeta)
                  for T in rows}
        scale = np.array([rows[T] / steady[T] for T in rows])
        numbers |= {"amplitude_m_s2": TABLE1_AMPLITUDE, "steady_m": steady, "paper_m": rows,
                    "scale_low": scale.min(), "scale_high": scale.max(),
                    "level_agrees": not (scale.max() > 1 + precheck.AGREE
                                         or scale.min() < 1 - precheck.AGREE)}
    out.append(Precheck("table1_all", numbers))
    return out


def prechecks(bridge: Bridge) -> list[Precheck]:
    """The closed-form checks of `compare.audit.precheck` on the paper's numbers, each with
    the numbers its verdict is read from."""
    from bridge.capacity import moment_capacity
    out = _table1_checks(bridge)
    rows = {T: 1e-3 * v["analytic_mm"] for T, v in paper.TABLE1.items()}
    fig11 = paper.FIGURES["fig11"]
    moment = 1e6 * fig11["peak_moment_MN_m"]
    pier = bridge.pier(1)
    for T in (0.2, 0.4):
        H = precheck.pier_height_from_moment(moment, rows[T], pier.pier_modulus,
                                             pier.pier_inertia)
        out.append(Precheck("pier_height", {"period_s": T, "moment_N_m": moment,
                                            "height_m": H, "pier_height_m": pier.pier_height}
                            | _ratio(H, pier.pier_height)))
    for K, printed in ((PRINTED_KZ_N_M, True), (pier.bearing_kz, False)):
        c = precheck.bearing_static(bridge, K)
        out.append(Precheck("bearing", {"kz_N_m": K, "printed": printed, "force_N": c.force,
                                        "rigid_force_N": c.rigid_force,
                                        "compression_m": c.compression, "period_s": c.period,
                                        "paper_period_s": PAPER_T1V_S}
                            | _ratio(c.period, PAPER_T1V_S)))
    needed = precheck.stiffness_for_period(bridge, PAPER_T1V_S)
    out.append(Precheck("kz_for_period", {"period_s": PAPER_T1V_S, "kz_N_m": needed,
                                          "printed_kz_N_m": PRINTED_KZ_N_M}))
    M_u = precheck.implied_capacity(moment, fig11["dcr"])
    section = moment_capacity(bridge)
    out.append(Precheck("capacity", {"dcr": fig11["dcr"], "moment_N_m": moment,
                                     "implied_N_m": M_u, "section_N_m": section}
                        | _ratio(M_u, section)))
    return out
