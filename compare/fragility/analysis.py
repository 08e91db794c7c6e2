"""A fragility study from records to fitted functions: run, then judge; no rendering here.

`run(study, bridge)` makes the runs (multiple stripes, the unscaled cloud, IDA's
bisections, the OpenSees checks) and returns a `Result`: the table of runs and, per limit
state, the fits with their bootstrap bands, the share of exceedances reached before each
run's horizon, and how OpenSees' verdicts, demands and fitted fragility compare with the
analytic solver's on the same runs. `compare.fragility.page` turns it into a page.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from bridge import Bridge

from compare.fragility import fit, intensity, runs, suite as suites
from compare.fragility.limits import DEMANDS, LimitState
from compare.fragility.study import DEFAULT_STRIPES, SMALL_SUITE, Study
from compare.run.paths import DEFAULT_CACHE
from compare.verify import gates

if TYPE_CHECKING:                     # the envelope's modules are imported where they run
    from compare.envelope.inside import Tally


@dataclass
class FitSummary:
    """One fragility fit: median [page unit of the IM], beta [-], the 90 % bootstrap band of
    each, the (median, beta) draws for the curve band, how it was fitted, or why not."""

    method: str
    median: float = math.nan
    beta: float = math.nan
    median_band: tuple = (math.nan, math.nan)
    beta_band: tuple = (math.nan, math.nan)
    draws: list = field(default_factory=list)
    counts: list = field(default_factory=list)
    note: str = ""
    error: str = ""
    #: the curve goes beyond what the runs show: its median past the largest IM run, or
    #: (a cloud regression) no run reached the limit state at all
    extrapolated: bool = False

    @property
    def fitted(self) -> bool:
        return not self.error


@dataclass
class Check:
    """OpenSees on a subset of the runs, for one limit state."""

    runs: int = 0
    agree: int = 0
    disagreements: list = field(default_factory=list)
    ratio_median: float = math.nan
    ratio_range: tuple = (math.nan, math.nan)
    analytic: FitSummary | None = None
    opensees: FitSummary | None = None


@dataclass
class LimitStateResult:
    name: str
    description: str
    demand: str
    threshold: float
    source: str
    fits: dict = field(default_factory=dict)
    exceedances: int = 0
    before_horizon: int = 0
    #: exceedances in the stripes reached only after the run's pier passed its moment
    #: capacity (DCR_M = 1), where the elastic pier of the model no longer holds
    past_capacity: int = 0
    check: Check = field(default_factory=Check)


@dataclass
class Result:
    """What a study found (module docstring); `runs` has one row per run, SI units, with
    `record_name` and the intensity measures of the scaled record."""

    study: Study
    bridge: Bridge
    suite: suites.Suite
    periods: dict
    levels: tuple
    runs: pd.DataFrame
    limit_states: list
    warnings: list
    refused: list
    #: where maps of the reduced model's validity reach the stripes' runs (None on a
    #: result made without `run`)
    validity: Tally | None = None

    def to_json(self) -> dict:
        """The result without its table of runs, for fragility.json."""
        study = self.study
        return {
            "suite": self.suite.name, "synthetic": self.suite.synthetic,
            "records": [r.name for r in self.suite.records],
            "unused_files": [list(u) for u in self.suite.unused],
            "bridge": self.bridge.variant,
            "vertical_damping_ratio": self.bridge.vertical_damping_ratio,
            "measure": study.measure, "unit": intensity.MEASURES[study.measure][2],
            "levels": list(self.levels), "methods": list(study.methods),
            "periods_s": self.periods, "fe_checks": study.fe_checks,
            "fe_discretisation_check": study.fe_check,
            "warnings": self.warnings, "refused_runs": self.refused,
            "limit_states": [_json_limit(ls) for ls in self.limit_states],
            "validity": None if self.validity is None else asdict(self.validity),
        }


def _json_limit(ls: LimitStateResult) -> dict:
    out = asdict(ls)
    for summary in [*out["fits"].values(), out["check"]["analytic"], out["check"]["opensees"]]:
        if summary is not None:
            summary.pop("draws")
    return out


def default_levels(im: np.ndarray, factor: float) -> tuple:
    """`DEFAULT_STRIPES` levels [page unit] from half the suite's smallest IM to 1.5 times
    its largest, geometrically, to 3 significant digits."""
    low, high = 0.5 * float(np.min(im)) * factor, 1.5 * float(np.max(im)) * factor
    return tuple(float(f"{v:.3g}") for v in np.geomspace(low, high, DEFAULT_STRIPES))


def load_suite(study: Study) -> suites.Suite:
    if study.records:
        return suites.files_suite("records", list(study.records), study.base, study.units)
    return suites.load(study.suite, study.units)


def run(study: Study, bridge: Bridge, executor=None, cache=DEFAULT_CACHE,
        progress: bool = True, suite: suites.Suite | None = None) -> Result:
    """Run and judge `study` on `bridge` (module docstring); `suite` : records of one's
    own (`suite.Suite`) instead of the study's."""
    suite = suite or load_suite(study)
    if study.vertical_damping_ratio is not None:
        # the bridge keeps its name: the page states the damping it ran with
        bridge = bridge.replace(vertical_damping_ratio=study.vertical_damping_ratio,
                                variant=bridge.variant)
    periods = intensity.bridge_periods(bridge)
    motions = [r.motion for r in suite.records]
    ims = pd.DataFrame([intensity.measures(m, periods) for m in motions])
    im = ims[study.measure].to_numpy()
    nothing = [suite.records[r].name for r in np.flatnonzero(~(im > 0.0))]
    if nothing:
        raise ValueError(
            f"measure = {study.measure!r} ({intensity.MEASURES[study.measure][0]}) is zero for "
            f"{len(nothing)} of the {len(im)} records ({', '.join(nothing[:5])}"
            f"{', ...' if len(nothing) > 5 else ''}): a record without that component cannot "
            "be scaled to a level of it; take a horizontal measure, or records with a "
            "vertical component")
    levels = study.levels or default_levels(im, study.im_factor)
    si = [level / study.im_factor for level in levels]
    analytic = {**runs.OPTIONS, "modal_check": study.modal_check}
    opensees = {**runs.OPTIONS, "discretisation_check": study.fe_check}
    measure = runs.Measure(study.limit_states, tuple(sorted(analytic.items())))

    def execute(plans, name):
        return runs.run(bridge, motions, plans, measure, analytic, opensees, executor, cache,
                        progress, name)

    plans = [runs.Plan(r, s / im[r], s, "stripe") for r in range(len(motions)) for s in si]
    if "cloud" in study.methods:
        plans += [runs.Plan(r, 1.0, float(im[r]), "cloud") for r in range(len(motions))]
    label = "fragility: stripes" + (" and cloud" if "cloud" in study.methods else "")
    table = _with_errors(execute(plans, label))
    if "ida" in study.methods:
        table = pd.concat([table, _ida(study, table, im, si, execute)], ignore_index=True)
    stripes = table[table.purpose == "stripe"]
    results = [_judge(study, ls, table, stripes) for ls in study.limit_states]
    checks = _select_checks(study, stripes, results, si)
    if checks:
        fe = _with_errors(execute(checks, "fragility: OpenSees checks"))
        table = pd.concat([table, fe], ignore_index=True)
        for ls, res in zip(study.limit_states, results):
            res.check = _check(study, ls, fe)
    table = _with_measures(table, suite, ims)
    for ls in study.limit_states:
        # reached, but first after the run's horizon: where the bounce sequence is chaotic
        table[f"after_horizon_{ls.name}"] = (table[f"t_{ls.name}_s"].to_numpy(dtype=float)
                                             >= table.horizon_s.to_numpy(dtype=float))
    refused = [{"record": r.record_name, "level": r.level * study.im_factor,
                "solver": r.solver, "error": r.error}
               for r in table.itertuples() if isinstance(getattr(r, "error", None), str)]
    return Result(study, bridge, suite, periods, tuple(levels), table, results,
                  _warnings(study, suite, bridge, results, refused), refused,
                  _validity(bridge, motions, stripes))


def _validity(bridge: Bridge, motions: list, stripes: pd.DataFrame):
    """Where maps of the reduced model's validity (`python -m compare envelope`) reach the
    stripes' runs, each its record at its scale (`compare.envelope.inside.tally`): a map
    is of one motion, so a record of the suite is mapped only where a map under that
    record exists (`envelope --record`)."""
    from compare.envelope.inside import inside, tally
    return tally([inside(bridge, motions[int(r)].scaled(float(s)))
                  for r, s in zip(stripes.record, stripes.scale)])


def _with_errors(rows: pd.DataFrame) -> pd.DataFrame:
    """The runs' rows with an `error` column (None where the run ran)."""
    rows["error"] = rows["error"].where(rows["error"].notna(), None) if "error" in rows \
        else None
    return rows


def _with_measures(table: pd.DataFrame, suite, ims: pd.DataFrame) -> pd.DataFrame:
    """The record's name and its intensity measures as scaled (every IM is linear in the
    scale factor)."""
    table = table.copy()
    table.insert(0, "record_name", [suite.records[int(i)].name for i in table.record])
    for name in intensity.MEASURES:
        table[f"im_{name}"] = ims[name].to_numpy()[table.record.astype(int)] * table.scale
    return table


def exceeded(rows: pd.DataFrame, ls: LimitState, prefix: str = "") -> np.ndarray:
    """Whether each run reached `ls` (NaN demand, a failed run: False; filter first)."""
    return (rows[prefix + ls.demand].to_numpy(dtype=float) >= ls.threshold)


def _ok(rows: pd.DataFrame) -> pd.DataFrame:
    return rows[rows["error"].isna()] if "error" in rows else rows


def _stripe_groups(rows: pd.DataFrame, ls: LimitState, si: list, prefix: str = "") -> list:
    """Per record: the (level index, exceeded) pairs of its runs that ran."""
    rows = _ok(rows)
    hit = exceeded(rows, ls, prefix)
    index = {round(s, 12): i for i, s in enumerate(si)}
    groups: dict[int, list] = {}
    for record, level, h in zip(rows.record, rows.level, hit):
        groups.setdefault(int(record), []).append((index[round(float(level), 12)], bool(h)))
    return list(groups.values())


def _tally(groups: list, levels: int) -> tuple[np.ndarray, np.ndarray]:
    """(runs that reached it, runs) at each of `levels` levels, from `_stripe_groups`."""
    k, n = np.zeros(levels, int), np.zeros(levels, int)
    for group in groups:
        for i, h in group:
            k[i] += h
            n[i] += 1
    return k, n


def _stripe_fit(groups: list, si: list) -> fit.Lognormal:
    k, n = _tally(groups, len(si))
    keep = n > 0
    return fit.fit_lognormal(np.asarray(si)[keep], k[keep], n[keep])


def _summary(method: str, fitter, groups: list, draws: int, counts=None,
             note: str = "", largest: float = math.inf, reached: bool = True) -> FitSummary:
    """A fit of `groups` (IMs in the page unit) and its bootstrap band; `largest` : the
    largest IM of the data, beyond which a median is an extrapolation; `reached` : whether
    any run reached the limit state (a regression's curve without one extrapolates the
    demand model)."""
    out = FitSummary(method, counts=counts or [], note=note)
    try:
        best = fitter(groups)
    except fit.FitError as err:
        out.error = str(err)
        return out
    band = fit.bootstrap(fitter, groups, draws) if draws else {"median": (math.nan,) * 2,
                                                               "beta": (math.nan,) * 2,
                                                               "pairs": []}
    out.median, out.beta = best.median, best.beta
    out.median_band = band["median"]
    out.beta_band = band["beta"]
    out.draws = list(band["pairs"])
    remarks = [note] if note else []
    if best.beta <= 1.01 * fit.BETA_MIN:
        remarks.append("the outcomes are perfectly sorted by the IM (no overlap): beta is at "
                       "its lower bound and the median anywhere between the last level not "
                       "reaching it and the first reaching it")
    if best.median > largest:
        remarks.append(f"the median is extrapolated beyond the largest IM run ({largest:.3g})")
        out.extrapolated = True
    if not reached:
        remarks.append("no run reached the limit state: the curve extrapolates the demand "
                       "model beyond every run")
        out.extrapolated = True
    out.note = "; ".join(remarks)
    return out


def _counts(groups: list, levels: list) -> list:
    """[level, exceeded, runs] at each level with runs."""
    k, n = _tally(groups, len(levels))
    return [[s, int(a), int(b)] for s, a, b in zip(levels, k, n) if b > 0]


def _judge(study: Study, ls: LimitState, table: pd.DataFrame,
           stripes: pd.DataFrame) -> LimitStateResult:
    """The fits of one limit state and its exceedances against the runs' horizons."""
    si = sorted(set(float(v) for v in stripes.level))
    out = LimitStateResult(ls.name, ls.describe(), ls.demand, ls.threshold, ls.source)
    groups = _stripe_groups(stripes, ls, si)
    shown = [s * study.im_factor for s in si]
    out.fits["stripes"] = _summary("stripes", lambda g: _stripe_fit(g, shown), groups,
                                   study.bootstrap, _counts(groups, shown), largest=shown[-1])
    if "cloud" in study.methods:
        out.fits["cloud"] = _cloud(study, ls, _ok(table[table.purpose == "cloud"]))
    if "ida" in study.methods:
        out.fits["ida"] = _ida_fit(study, ls, _ok(table[table.purpose.isin(["stripe", "ida"])]))
    ok = _ok(stripes)
    hit = exceeded(ok, ls)
    first = ok[f"t_{ls.name}_s"].to_numpy(dtype=float)[hit]
    out.exceedances = int(hit.sum())
    out.before_horizon = int(np.sum(first < ok.horizon_s.to_numpy(dtype=float)[hit]))
    out.past_capacity = past_capacity(first, ok.t_past_capacity_s.to_numpy(dtype=float)[hit])
    return out


def past_capacity(first_s: np.ndarray, capacity_s: np.ndarray) -> int:
    """How many exceedances (their first times [s]) came after their run's pier reached its
    moment capacity (times [s], NaN: never): such an exceedance is of an elastic pier the
    bridge would not have, outside the reduced model's validity."""
    return int(np.sum(np.isfinite(capacity_s) & (first_s > capacity_s)))


def _cloud(study: Study, ls: LimitState, cloud: pd.DataFrame) -> FitSummary:
    """Regression of the demand on the IM where every record has a demand > 0 (a count of
    separations excepted); else the probit MLE of the records' outcomes."""
    im = cloud.level.to_numpy(dtype=float) * study.im_factor
    demand = cloud[ls.demand].to_numpy(dtype=float)
    groups = list(zip(im, demand))
    if ls.demand != "separations" and np.all(demand > 0):
        def fitter(g):
            x, d = np.array(g).T
            return fit.fit_cloud(x, d).fragility(ls.threshold)
        note = "regression of ln demand on ln IM (Cornell et al. 2002)"
    else:
        def fitter(g):
            x, d = np.array(g).T
            return fit.fit_lognormal(x, d >= ls.threshold, 1)
        note = ("probit maximum likelihood of the records' outcomes (some demands are 0, "
                "which a log regression cannot take)" if ls.demand != "separations" else
                "probit maximum likelihood of the records' outcomes (a count)")
    return _summary("cloud", fitter, groups, study.bootstrap, note=note,
                    largest=float(im.max()) if im.size else math.inf,
                    reached=bool(np.any(demand >= ls.threshold)))


def _brackets(rows: pd.DataFrame, ls: LimitState) -> dict[int, tuple]:
    """Per record: (highest level run below its first exceedance, first level reached),
    hi None where never reached, lo 0 where reached at its lowest level."""
    out = {}
    for record, runs_ in rows.groupby("record"):
        runs_ = runs_.sort_values("level")
        hit = exceeded(runs_, ls)
        levels = runs_.level.to_numpy(dtype=float)
        if not hit.any():
            out[int(record)] = (float(levels[-1]), None)
            continue
        first = int(np.argmax(hit))
        out[int(record)] = (float(levels[first - 1]) if first else 0.0, float(levels[first]))
    return out


def _ida(study: Study, table: pd.DataFrame, im: np.ndarray, si: list, execute) -> pd.DataFrame:
    """Hunt and fill (Vamvatsikos and Cornell 2002) on the stripes: each record's bracket of
    each limit state's capacity halved (geometrically) `ida_bisections` times."""
    stripes = table[table.purpose == "stripe"]
    done = _ok(stripes)
    # a refused run is asked for once: its bracket stays as it was
    known = set(zip(stripes.record.astype(int), stripes.level.round(12)))
    extra = []
    for round_ in range(study.ida_bisections):
        wanted = set()
        for ls in study.limit_states:
            for record, (lo, hi) in _brackets(done, ls).items():
                if hi is not None and lo > 0:
                    wanted.add((record, float(np.sqrt(lo * hi))))
        plans = [runs.Plan(r, s / im[r], s, "ida") for r, s in sorted(wanted)
                 if (r, round(s, 12)) not in known]
        if not plans:
            break
        known |= {(p.record, round(p.level, 12)) for p in plans}
        rows = _with_errors(execute(plans, f"fragility: IDA {round_ + 1}"))
        extra.append(rows)
        done = pd.concat([done, _ok(rows)], ignore_index=True)
    return pd.concat(extra, ignore_index=True) if extra else pd.DataFrame()


def _ida_fit(study: Study, ls: LimitState, rows: pd.DataFrame) -> FitSummary:
    """The lognormal of the records' capacities (the lowest level found to reach `ls`);
    records that never did are censored at the largest level run."""
    brackets = _brackets(rows, ls)
    groups = [((hi if hi is not None else lo) * study.im_factor, hi is None)
              for lo, hi in brackets.values()]
    lowest = sum(1 for lo, hi in brackets.values() if hi is not None and lo == 0.0)

    def fitter(g):
        c, cut = np.array(g, dtype=float).T
        return fit.fit_capacities(c, cut.astype(bool))
    note = (f"{sum(1 for _, cut in groups if cut)} of {len(groups)} records censored at the "
            "largest level" + (f"; {lowest} reached it at the lowest level, taken as their "
                               "capacity" if lowest else ""))
    return _summary("ida", fitter, groups, study.bootstrap, note=note)


def _select_checks(study: Study, stripes: pd.DataFrame, results: list, si: list) -> list:
    """`fe_checks` OpenSees runs, stratified: for each fitted limit state in turn, the two
    stripes nearest its median, and at each the records whose analytic demand is nearest
    the threshold; where nothing was fitted, the middle stripes."""
    if not study.fe_checks:
        return []
    ok = _ok(stripes)
    queues = []
    for ls, res in zip(study.limit_states, results):
        stripe = res.fits["stripes"]
        if not stripe.fitted:
            continue
        median = stripe.median / study.im_factor
        nearest = sorted(si, key=lambda s: abs(math.log(s / median)))[:2]
        for level in nearest:
            at = ok[np.isclose(ok.level, level)]
            ratio = at[ls.demand].to_numpy(dtype=float) / ls.threshold
            distance = np.abs(np.log(np.maximum(ratio, 1e-9)))
            queues.append([(int(r), level) for r in at.record.to_numpy()[np.argsort(distance)]])
    if not queues:
        middle = si[len(si) // 2 - 1: len(si) // 2 + 1]
        queues = [[(int(r), s) for r in ok[np.isclose(ok.level, s)].record] for s in middle]
    chosen: list = []
    while len(chosen) < study.fe_checks and any(queues):
        for queue in queues:
            while queue and queue[0] in chosen:
                queue.pop(0)
            if queue and len(chosen) < study.fe_checks:
                chosen.append(queue.pop(0))
    scale = {(int(r), round(float(s), 12)): float(c)
             for r, s, c in zip(ok.record, ok.level, ok.scale)}
    return [runs.Plan(r, scale[(r, round(s, 12))], s, "check", "opensees") for r, s in chosen]


def _check(study: Study, ls: LimitState, fe: pd.DataFrame) -> Check:
    """OpenSees against the analytic solver on the same runs and output grid."""
    ok = _ok(fe)
    out = Check(runs=len(ok))
    if not len(ok):
        return out
    a, f = exceeded(ok, ls, "analytic_"), exceeded(ok, ls)
    out.agree = int(np.sum(a == f))
    da, df = (ok[f"analytic_{ls.demand}"].to_numpy(dtype=float),
              ok[ls.demand].to_numpy(dtype=float))
    out.disagreements = [_disagreement(study, ls, row) for (_, row), same
                         in zip(ok.iterrows(), a == f) if not same]
    positive = da > 0
    if positive.any():
        ratio = df[positive] / da[positive]
        out.ratio_median = float(np.median(ratio))
        out.ratio_range = (float(ratio.min()), float(ratio.max()))
    si = sorted(set(float(v) for v in ok.level))
    shown = [s * study.im_factor for s in si]
    for prefix, name in (("analytic_", "analytic"), ("", "opensees")):
        groups = _stripe_groups(ok, ls, si, prefix)
        setattr(out, name, _summary("stripes", lambda g: _stripe_fit(g, shown), groups,
                                    study.bootstrap, _counts(groups, shown),
                                    largest=shown[-1]))
    return out


def _disagreement(study: Study, ls: LimitState, row) -> dict:
    """One run on which the solvers disagree whether `ls` was reached, and why: the demands
    within `compare.verify.gates.ACCEPTABLE_PCT` of each other either side of the threshold, or
    the limit state first reached after the run's agreement horizon (where the solvers'
    bounce sequences part); "unexplained" otherwise."""
    a, f = float(row[f"analytic_{ls.demand}"]), float(row[ls.demand])
    first = np.nanmin([row[f"analytic_t_{ls.name}_s"], row[f"t_{ls.name}_s"]])
    if a > 0 and abs(f / a - 1.0) * 100.0 <= gates.ACCEPTABLE_PCT:
        why = f"the demands differ by {100.0 * (f / a - 1.0):+.2f} %, across the threshold"
    elif first >= float(row.horizon_s):
        why = (f"first reached at {first:.2f} s, after the solvers' agreement horizon "
               f"{float(row.horizon_s):.2f} s")
    else:
        why = "unexplained"
    return {"record": int(row.record), "level": float(row.level) * study.im_factor,
            "analytic": a, "opensees": f, "why": why}


def unexplained(result: Result) -> list[str]:
    """One sentence per OpenSees disagreement that neither tolerance nor horizon explains."""
    names = [r.name for r in result.suite.records]
    unit = intensity.MEASURES[result.study.measure][2]
    return [f"{ls.name}: {names[d['record']]} at {d['level']:.3g} {unit}: analytic "
            f"{d['analytic']:.4g}, OpenSees {d['opensees']:.4g} ({DEMANDS[ls.demand][0]})"
            for ls in result.limit_states for d in ls.check.disagreements
            if d["why"] == "unexplained"]


def _warnings(study: Study, suite, bridge: Bridge, results: list, refused: list) -> list:
    out = []
    n = len(suite.records)
    if n < SMALL_SUITE:
        out.append(f"the suite has {n} records: a fragility from fewer than {SMALL_SUITE} "
                   "is a rough estimate, and its bootstrap band says how rough")
    if bridge.vertical_damping_ratio == 0:
        out.append("the vertical modes are undamped (vertical_damping_ratio = 0, the paper's "
                   "reading): a girder that lifts off keeps bouncing to the end of the "
                   "record; set vertical_damping_ratio in the study file for a damped one")
    if refused:
        out.append(f"{len(refused)} runs were refused by their solver and left out of the "
                   "fits (listed below)")
    for res in results:
        if res.exceedances and res.before_horizon < res.exceedances:
            out.append(f"{res.name}: {res.exceedances - res.before_horizon} of "
                       f"{res.exceedances} exceedances were first reached after their run's "
                       "predictability horizon, where the bounce sequence is chaotic")
    return out
