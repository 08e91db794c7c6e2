"""Fitting the unknown parameters to groups of reported numbers.

A `TargetGroup` (`compare.audit.paper`) is fitted by choosing its free parameters (bridge
parameters, or the excitation's `duration`) within bounds, on a log scale, to minimise the
mean squared log-ratio of model to target over its targets (a count n against N as
log((n + 1) / (N + 1)), so that zero counts are targets too; a target the model cannot give,
a failed case or no event at all, costs as much as a factor of `MISS`). The cost surface is
rough (separation counts and switching instants jump), so each fit is a multi-start
`scipy.optimize.differential_evolution` whose population is evaluated in one batch through
the sweep runner and its cache (`compare.run.sweep.run`): a rerun is read back, and any
executor (a Dask cluster) can take the load. The model's discrete choices (the switching
policy, the damping model) are tried as alternatives; the readings of a phrase
(`paper.RELATIVE`) per target.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import differential_evolution

from bridge import Bridge, GroundMotion

from compare.audit.paper import PEAK_PERIODS_S, PEAK_SPANS_M, SUMMARY_KEYS, Target, TargetGroup
from compare.run.cases import Case, input_key

#: Bounds [SI] of the parameters the paper does not give (docs/model.md §2), fitted on a log scale.
#: K_z stops at 1e10 N/m: stiffer landings need tens of modes (analytic.solver.MAX_MODES).
BOUNDS = {"pier_height": (3.0, 30.0), "cap_mass": (2.0e4, 2.0e6), "span": (20.0, 50.0),
          "girder_inertia_vertical": (2.0, 60.0), "bearing_kz": (2.0e8, 1.0e10),
          "shear_key_gap": (0.005, 0.2), "duration": (1.0, 3.0)}
#: Free parameters that belong to the excitation, not the bridge.
MOTION_FREE = ("duration",)
#: A target the model cannot give (a failed case, no event) costs a factor of this [-].
MISS = 10.0
#: Two fits reached one optimum when their costs agree within this (relative, or absolute
#: on the mean squared log-ratio) and every log-parameter within `SAME_PARAMETER`.
SAME_COST = 0.1
SAME_PARAMETER = 0.05


#: The local search that carries each start on to the targets' precision (`refine`): the
#: forward-difference step of its Jacobian in the log parameters (0.01 %, a tenth of the
#: default precision), and the dampings, relative to the start's current one, that each
#: of its steps tries at once (from nearly Gauss-Newton to nearly steepest descent)
REFINE_STEP_MIN = 1e-4
DAMPINGS = (0.01, 1.0, 100.0, 1e4)
#: A start is carried on only where the evolution brought every target within this [-]:
#: the local search finishes a fit near its targets; one that misses a target by more
#: is a model that does not meet them, which polishing would not change (the paper's
#: Table 1 groups miss by 20-60 %), and is said as such
REFINE_FROM = 0.1
#: ... and only while a step lowers the cost by at least this fraction [-]
REFINE_PROGRESS = 1e-3
#: A scaled J^T J of a condition number beyond this is singular to the forward
#: differences' round-off (the solver's peaks carry ~1e-10 of it over a 1e-4 step)
SINGULAR = 1e12


#: The search runs the analytic solver without its modal check (half the work of a
#: switching case); each optimum is then evaluated again with it (`FitResult.cost`).
SEARCH_OPTIONS = {"modal_check": False}


@dataclass(frozen=True)
class Budget:
    """How hard each fit searches: `starts` differential-evolution runs of `popsize` x
    (free parameters) members over `maxiter` generations; `polish` ends each with a local
    search (worth it on smooth targets only); a pair of groups is fitted jointly with one
    start of `pair_maxiter` generations from both groups' optima.

    A fit is not done when its starts end apart: an answer that depends on a budget nobody
    chose is not an answer. Until at least two starts reach the best optimum (`basin`), it
    runs `starts` more, each round with twice the generations of the last, up to `rounds`
    rounds in all (at most seven times the first round's work); a fit whose starts still
    disagree says so (`FitResult.agreed`).

    Nor is it done where the evolution stops short of targets it nearly meets: each start
    within `REFINE_FROM` of them is carried on by a local search (`refine`, up to
    `refine_steps` steps) until every target is met within `tolerance` (the targets'
    precision, relative: 0.1 %) or no step improves it; where the best fit meets them, the
    starts agree only where they meet them at one place, and only if the targets
    determine that place (`FitResult.reached`, `FitResult.determined`).
    """

    starts: int = 3
    popsize: int = 4
    maxiter: int = 8
    seed: int = 0
    polish: bool = False
    pair_maxiter: int = 4
    rounds: int = 3
    tolerance: float = 1e-3
    refine_steps: int = 40

    def __post_init__(self) -> None:
        for name in ("starts", "popsize", "maxiter", "pair_maxiter", "rounds"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"Budget.{name} must be an integer >= 1, got {value!r}")
        if isinstance(self.refine_steps, bool) or not isinstance(self.refine_steps, int) \
                or self.refine_steps < 0:
            raise ValueError(f"Budget.refine_steps must be an integer >= 0, got "
                             f"{self.refine_steps!r}")
        if not (isinstance(self.tolerance, (int, float)) and 0.0 < self.tolerance < 1.0):
            raise ValueError(f"Budget.tolerance must be a relative precision in (0, 1), got "
                             f"{self.tolerance!r}")


class Evaluator:
    """The targets' model values for many parameter sets at once.

    base : the bridge the free parameters modify; run : run(items) -> summary rows, for
    (parameters, Case) items (`compare.run.sweep.run` with its executor and cache bound)."""

    def __init__(self, base: Bridge, run, options: dict | None = None):
        self.base = base
        self.run = run
        self.options = dict(SEARCH_OPTIONS if options is None else options)
        self.evaluations = 0
        #: called after each batch of parameter sets (a progress display's update)
        self.on_batch = None

    def _bridge(self, params: dict, target: Target) -> Bridge:
        # a target's own parameters (a span study's span) win over the fitted ones
        changes = {k: v for k, v in params.items() if k not in MOTION_FREE}
        return self.base.replace(**{**changes, **target.bridge})

    def _cases(self, params: dict, target: Target) -> list[Case]:
        """The cases a target reads: one, or one per scanned period or span."""
        bridge = self._bridge(params, target)
        extra = {k: params[k] for k in MOTION_FREE if k in params}
        keywords = {**target.motion, **extra}
        options = {**self.options, **target.options}
        if target.quantity == "peak_period":
            return [Case(bridge, GroundMotion.harmonic(**{**keywords, "period": T}), "analytic",
                         options) for T in PEAK_PERIODS_S]
        motion = GroundMotion.harmonic(**keywords)
        if target.quantity == "peak_span":
            return [Case(bridge.replace(span=L), motion, "analytic", options)
                    for L in PEAK_SPANS_M]
        return [Case(bridge, motion, "analytic", options)]

    def values(self, targets, params_list: list[dict]) -> list[list]:
        """values[s][i]: target i's model value(s) under params_list[s]: one per reading
        (None where the model cannot give it)."""
        from analytic import periods
        self.evaluations += len(params_list)
        wanted: dict[tuple, Case] = {}
        plan = []
        for params in params_list:
            row = []
            for target in targets:
                if target.quantity == "period":
                    direction, state = target.columns
                    bridge = self._bridge(params, target)
                    row.append(("period", float(periods(bridge, direction, state, 1)[0])))
                    continue
                keys = []
                for case in self._cases(params, target):
                    key = input_key(case)
                    wanted.setdefault(key, case)
                    keys.append(key)
                row.append(("cases", keys))
            plan.append(row)
        order = list(wanted)
        rows = dict(zip(order, self.run([({}, wanted[k]) for k in order]))) if order else {}
        if self.on_batch is not None:
            self.on_batch()
        return [[_read(target, entry, rows) for target, entry in zip(targets, row)]
                for row in plan]


def _read(target: Target, entry, rows: dict) -> list:
    """A target's value(s) from its cases' summary rows."""
    kind, payload = entry
    if kind == "period":
        return [payload]
    found = [rows[k] for k in payload]
    if any("error" in r and isinstance(r.get("error"), str) for r in found):
        return [None] * max(1, len(target.columns))
    row = found[0]
    if target.quantity == "peak":
        return [row[SUMMARY_KEYS[c]] for c in target.columns]
    if target.quantity == "separations":
        return [row["separations"]]
    if target.quantity in ("first_separation", "first_impact", "first_release"):
        value = row[f"{target.quantity}_s"]
        return [None if value is None or math.isnan(value) else value]
    scan = PEAK_PERIODS_S if target.quantity == "peak_period" else PEAK_SPANS_M
    return [_peak_at([r[SUMMARY_KEYS[c]] for r in found], scan) for c in target.columns]


def _peak_at(values: list[float], scan=PEAK_PERIODS_S) -> float:
    """The value of the scanned period [s] or span [m] at the largest of `values`, refined by
    the parabola through it and its neighbours (so that a fit sees it move continuously)."""
    y = np.asarray(values, dtype=float)
    k = int(np.argmax(y))
    T = np.asarray(scan)
    if 0 < k < len(T) - 1:
        y0, y1, y2 = y[k - 1:k + 2]
        curvature = y0 - 2 * y1 + y2
        if curvature < 0:
            return float(T[k] + 0.5 * (T[1] - T[0]) * (y0 - y2) / curvature)
    return float(T[k])


def log_residual(target: Target, value) -> float:
    """log(model / target) [-]; counts as log((n + 1) / (N + 1)); a missing value costs
    log(MISS)."""
    if value is None or not np.isfinite(value) or (target.quantity != "separations"
                                                    and value <= 0):
        return math.log(MISS)
    if target.quantity == "separations":
        return math.log((value + 1.0) / (target.value + 1.0))
    return math.log(value / target.value)


def relative_residual(target: Target, value) -> float:
    """model / target - 1 [-] (a count: (n - N) / max(N, 1)); NaN where there is no value."""
    if value is None or not np.isfinite(value):
        return float("nan")
    if target.quantity == "separations":
        return (value - target.value) / max(target.value, 1.0)
    return value / target.value - 1.0


def largest_residual(targets, values: list) -> float:
    """The largest |model / target - 1| [-] over `targets` of one parameter set's values,
    each target's closest reading; inf where a target has no value."""
    worst = 0.0
    for target, vals in zip(targets, values):
        k, _ = best_reading(target, vals)
        r = relative_residual(target, vals[k])
        worst = max(worst, abs(r) if math.isfinite(r) else math.inf)
    return worst


def best_reading(target: Target, values: list) -> tuple[int, float]:
    """The reading (index into `target.columns`, 0 when there is one) closest to the target,
    and its log residual."""
    residuals = [abs(log_residual(target, v)) for v in values]
    k = int(np.argmin(residuals))
    return k, log_residual(target, values[k])


@dataclass
class FitResult:
    """best : free parameter -> fitted value (SI); cost : the mean squared log-ratio there;
    rms_pct : 100 (exp(sqrt(cost)) - 1), the typical miss [%]; values, residuals, readings :
    per target name, the model value, model / target - 1 and the column read; starts : each
    start's (cost, parameters); basin : how many starts reached the best optimum;
    alternative : the discrete choice fitted; evaluations : parameter sets tried; rounds :
    how many rounds of starts it took (`Budget`), `agreed` whether they agree; cost is
    that of the optimum evaluated with the modal check on, search_cost as the search saw it
    (without, `SEARCH_OPTIONS`); tolerance : the targets' precision [-] the search went
    on to (`Budget.tolerance`), `reached` whether the optimum meets every target within
    it; spread : per free parameter, how far [-, in its log] the targets leave it at
    spread_at [-] (`parameter_spread`: their precision, or the fit's miss where it misses
    them; inf where the targets do not determine it)."""

    targets: tuple
    free: dict
    best: dict
    cost: float
    values: dict
    residuals: dict
    readings: dict
    starts: list
    basin: int
    alternative: str = "as given"
    evaluations: int = 0
    search_cost: float = float("nan")
    rounds: int = 1
    tolerance: float = 1e-3
    spread: dict = field(default_factory=dict)
    spread_at: float = 1e-3

    @property
    def agreed(self) -> bool:
        """Whether the starts agree (`agreed`) on an optimum the targets determine."""
        return agreed(self.basin, len(self.starts)) and self.determined

    @property
    def determined(self) -> bool:
        """Whether the targets determine every free parameter: a change of `spread_at` (their
        precision, or the fit's miss) in the targets moves none by more than
        `SAME_PARAMETER` (`spread`; a line of optima, one period for a pier height and a cap
        mass, does not)."""
        return all(v <= SAME_PARAMETER for v in self.spread.values())

    @property
    def reached(self) -> bool:
        """Whether the optimum, evaluated with the modal check, meets every target within
        the targets' precision (`tolerance`)."""
        return all(math.isfinite(r) and abs(r) <= self.tolerance
                   for r in self.residuals.values())

    @property
    def largest_residual_pct(self) -> float:
        """The largest |model / target - 1| at the optimum [%]."""
        worst = [abs(r) for r in self.residuals.values()]
        return 100.0 * (max(worst) if worst and all(map(math.isfinite, worst)) else math.inf)

    @property
    def rms_pct(self) -> float:
        return 100.0 * (math.exp(math.sqrt(self.cost)) - 1.0)


def _cost(targets, values: list) -> float:
    """The mean squared log-ratio over `targets` of one parameter set's values, each
    target's closest reading."""
    return float(np.mean([best_reading(t, v)[1] ** 2 for t, v in zip(targets, values)]))


def _cost_function(evaluator: Evaluator, targets, names: list[str]):
    def cost(x):
        X = np.asarray(x, dtype=float)
        single = X.ndim == 1
        X = X.reshape(len(names), -1)
        params = [dict(zip(names, np.exp(X[:, s]))) for s in range(X.shape[1])]
        costs = np.array([_cost(targets, row) for row in evaluator.values(targets, params)])
        return float(costs[0]) if single else costs
    return cost


def fit(evaluator: Evaluator, targets, free: dict[str, tuple[float, float]],
        budget: Budget = Budget(), init: list[dict] | None = None,
        alternative: str = "as given") -> FitResult:
    """Fit `free` (name -> (lower, upper) bounds, SI) to `targets`; `init`: parameter sets
    put into the first start's population (e.g. the optima of two groups fitted apart)."""
    names = list(free)
    for name, (lo, hi) in free.items():
        if not 0 < lo < hi:
            raise ValueError(f"free parameter {name}: bounds must be 0 < lower < upper, got "
                             f"[{lo!r}, {hi!r}]")
    bounds = [(math.log(lo), math.log(hi)) for lo, hi in free.values()]
    cost = _cost_function(evaluator, targets, names)
    before = evaluator.evaluations
    starts, misses = [], []                  # each start's (cost, parameters), its residual
    for rounds in range(1, budget.rounds + 1):
        grow = 2 ** (rounds - 1)
        for k in range(budget.starts):
            population = "latinhypercube"
            if k == 0 and rounds == 1 and init:
                population = _population(init, names, bounds, budget, seed=budget.seed)
            result = differential_evolution(
                cost, bounds, popsize=budget.popsize, maxiter=budget.maxiter * grow,
                seed=budget.seed + len(starts), polish=budget.polish, init=population,
                tol=1e-4, vectorized=True, updating="deferred")
            starts.append((float(result.fun), dict(zip(names, np.exp(result.x)))))
        first = len(starts) - budget.starts
        starts[first:], misses = _refined(evaluator, targets, names, bounds, starts[first:],
                                          budget, misses)
        best_cost, best = min(starts, key=lambda s: s[0])
        spread, sigma = None, budget.tolerance
        if misses[starts.index((best_cost, best))] <= budget.tolerance:
            spread = parameter_spread(evaluator, targets, names, best, sigma)
            if max(spread.values()) > SAME_PARAMETER:
                break                 # more starts cannot determine what the targets do not
        if agreed(basin(starts, best_cost, best, misses, budget.tolerance), len(starts)):
            break
    if spread is None:
        # a fit that misses its targets pins its parameters only as well as it meets them
        sigma = max(budget.tolerance, math.sqrt(best_cost))
        spread = parameter_spread(evaluator, targets, names, best, sigma)
    # the optimum again with the modal check on: the numbers reported are vouched for
    values = Evaluator(evaluator.base, evaluator.run, options={}).values(targets, [best])[0]
    checked_cost = _cost(targets, values)
    out_values, residuals, readings = {}, {}, {}
    for target, vals in zip(targets, values):
        k, _ = best_reading(target, vals)
        out_values[target.name] = vals[k]
        residuals[target.name] = relative_residual(target, vals[k])
        readings[target.name] = target.columns[k] if target.columns else target.quantity
    return FitResult(tuple(targets), dict(free), best, checked_cost, out_values, residuals,
                     readings, starts,
                     basin(starts, best_cost, best, misses, budget.tolerance), alternative,
                     evaluator.evaluations - before, best_cost, rounds, budget.tolerance,
                     spread, sigma)


def parameter_spread(evaluator, targets, names: list[str], best: dict, tolerance: float
                     ) -> dict[str, float]:
    """Per free parameter, the standard deviation of its log [-] where each target's log
    is uncertain by `tolerance` (the targets' precision, or the fit's own miss where that
    is larger: the least-squares standard error), from the Jacobian J of the targets' log
    residuals at `best` by forward differences: tolerance sqrt(diag((J^T J)^-1)); inf for
    every parameter where J^T J is singular (fewer targets that move than free
    parameters)."""
    x = np.array([math.log(best[k]) for k in names])
    points = [x] + [x + REFINE_STEP_MIN * np.eye(len(names))[d] for d in range(len(names))]
    found = evaluator.values(targets, [dict(zip(names, np.exp(p))) for p in points])
    r = [np.array([best_reading(t, v)[1] for t, v in zip(targets, vals)]) for vals in found]
    J = np.array([(r[d + 1] - r[0]) / REFINE_STEP_MIN for d in range(len(names))]).T
    JtJ = J.T @ J
    scale = np.sqrt(np.diag(JtJ))
    if len(targets) < len(names) or np.any(scale == 0) or \
            np.linalg.cond(JtJ / np.outer(scale, scale)) > SINGULAR:
        return {k: math.inf for k in names}
    variance = np.diag(np.linalg.inv(JtJ))
    return {k: float(tolerance * math.sqrt(max(v, 0.0))) for k, v in zip(names, variance)}


def _refined(evaluator, targets, names, bounds, starts, budget, misses):
    """`refine` of this round's starts, their largest residuals appended to the earlier
    rounds' `misses`."""
    done = refine(evaluator, targets, names, bounds, starts, budget)
    return [(cost, params) for cost, params, _ in done], misses + [m for *_, m in done]


def refine(evaluator, targets, names: list[str], bounds, starts: list, budget: Budget
           ) -> list[tuple[float, dict, float]]:
    """Each start's (cost, parameters) carried on by Levenberg-Marquardt steps on the
    targets' log residuals in the log parameters, until its largest residual
    (`largest_residual`) is within `budget.tolerance`, no damping of the step lowers the
    cost by `REFINE_PROGRESS`, or `budget.refine_steps` steps are spent; a start whose
    largest residual is beyond `REFINE_FROM` is left as it is.

    The evolution stops where its generations run out, not where the targets are met (a
    pier height of 9.375 m and a cap of 1.95e5 kg fitted three peaks of a 9 m, 3e5 kg
    bridge to 1 %), and its optimum lies in a narrow curved valley (a taller pier with a
    lighter cap gives nearly the same peaks) that moves along one parameter at a time
    barely descend. The Jacobian is by forward differences (`REFINE_STEP_MIN` in the log
    parameter); each step tries `DAMPINGS` at once and keeps the best. Every start's trial
    points go to the evaluator in one batch per stage, so an executor takes them
    together. A count target jumps, so its Jacobian is mostly zero: such a fit stops where
    no step helps, and says it did not reach the precision. Returns (cost, parameters,
    largest residual) per start."""
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])

    def evaluate(points):
        found = evaluator.values(targets, [dict(zip(names, np.exp(x))) for x in points])
        return ([np.array([best_reading(t, v)[1] for t, v in zip(targets, vals)])
                 for vals in found], [largest_residual(targets, vals) for vals in found])

    X = np.array([[math.log(params[k]) for k in names] for _, params in starts])
    r, miss = evaluate(X)
    cost = np.array([float(np.mean(ri ** 2)) for ri in r])
    damping = np.full(len(X), 1e-3)
    active = [i for i in range(len(X)) if budget.tolerance < miss[i] <= REFINE_FROM]
    for _ in range(budget.refine_steps):
        if not active:
            break
        trials = _damped_steps(evaluate, X, r, damping, active, lo, hi)
        r_trial, miss_trial = evaluate([x for *_, x in trials])
        still = []
        for i in active:
            mine = [(float(np.mean(rt ** 2)), m, factor, x, rt)
                    for (j, factor, x), rt, m in zip(trials, r_trial, miss_trial) if j == i]
            best = min(mine, key=lambda t: t[0], default=None)
            if best is None or best[0] >= cost[i]:
                continue                  # no damped step lowers the cost: it stops here
            slow = best[0] > (1.0 - REFINE_PROGRESS) * cost[i]
            cost[i], miss[i], X[i], r[i] = best[0], best[1], best[3], best[4]
            damping[i] = max(damping[i] * best[2] / 3.0, 1e-9)
            if miss[i] > budget.tolerance and not slow:
                still.append(i)
        active = still
    return [(float(c), dict(zip(names, np.exp(x))), float(m))
            for c, x, m in zip(cost, X, miss)]


def _damped_steps(evaluate, X: np.ndarray, r: list, damping: np.ndarray, active: list,
                  lo: np.ndarray, hi: np.ndarray) -> list[tuple[int, float, np.ndarray]]:
    """The Levenberg-Marquardt trial points of the `active` starts (their log parameters
    rows of X, their log residuals r): each start's Jacobian by forward differences (one
    batch through `evaluate`), then per damping factor of `DAMPINGS` the point (J^T J +
    lambda diag(J^T J)) delta = -J^T r leads to, within the bounds: (start, factor,
    point)."""
    n = X.shape[1]
    h = np.where(X[active] + REFINE_STEP_MIN <= hi, REFINE_STEP_MIN, -REFINE_STEP_MIN)
    probes = [X[i] + np.eye(n)[d] * h[a, d] for a, i in enumerate(active) for d in range(n)]
    r_probe, _ = evaluate(probes)
    trials = []
    for a, i in enumerate(active):
        J = np.array([(r_probe[a * n + d] - r[i]) / h[a, d] for d in range(n)]).T
        JtJ, g = J.T @ J, J.T @ r[i]
        for factor in DAMPINGS:
            try:
                delta = np.linalg.solve(
                    JtJ + damping[i] * factor * np.diag(np.diag(JtJ) + 1e-12), -g)
            except np.linalg.LinAlgError:
                continue
            trials.append((i, factor, np.clip(X[i] + delta, lo, hi)))
    return trials


def _population(init: list[dict], names: list[str], bounds, budget: Budget, seed: int):
    """A first population: the given parameter sets (each missing name at its bounds' log
    midpoint), then Latin-hypercube members."""
    size = max(budget.popsize * len(names), len(init) + 2)
    rows = [[math.log(p[n]) if n in p else 0.5 * (lo + hi) for n, (lo, hi) in zip(names, bounds)]
            for p in init]
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    # imported here: scipy.stats costs half a second of every command's start-up (the
    # command line reads this module's Budget defaults), and only a fit draws a population
    from scipy.stats import qmc
    cells = qmc.LatinHypercube(d=len(names), seed=seed).random(size - len(rows))
    rows += list(lo + cells * (hi - lo))
    return np.clip(np.array(rows), lo, hi)


def basin(starts: list, best_cost: float, best: dict, misses: list | None = None,
          tolerance: float = 0.0) -> int:
    """How many starts reached the best optimum (`SAME_COST`, `SAME_PARAMETER`); where the
    best meets the targets within `tolerance` (its largest residual in `misses`, one per
    start), only those that meet them too: starts agree at the targets' precision, not at
    whatever cost their search stopped."""
    at_precision = misses is not None and min(misses, default=math.inf) <= tolerance
    count = 0
    for n, (cost, params) in enumerate(starts):
        same_cost = (misses[n] <= tolerance if at_precision
                     else cost <= best_cost + max(SAME_COST * best_cost, 1e-4))
        same_place = all(abs(math.log(params[k] / best[k])) <= SAME_PARAMETER for k in best)
        count += bool(same_cost and same_place)
    return count


def agreed(basin_size: int, starts: int) -> bool:
    """Whether a search's starts agree: two or more reached the best optimum (one start
    agrees with itself only where it was the only one)."""
    return basin_size >= min(2, starts)


def alternatives(targets) -> list[tuple[str, tuple]]:
    """The model's discrete choices to try, one changed at a time: the targets as given;
    where some use full switching, the paper's policy (separated for good after the first
    separation, §2.4); where some use modal damping, the bearing dashpot instead (what the
    paper's OpenSees model had, §4)."""
    out = [("as given", tuple(targets))]

    def changed(label, key, old, new):
        if any(t.options.get(key, "modal" if key == "damping" else None) == old
               for t in targets if t.quantity != "period"):
            out.append((label, tuple(
                replace(t, options={**t.options, key: new})
                if t.quantity != "period" and t.options.get(
                    key, "modal" if key == "damping" else None) == old else t
                for t in targets)))
    changed("switching 'paper' (§2.4)", "switching", "full", "paper")
    changed("bearing dashpot damping (§4)", "damping", "modal", "dashpot")
    return out


@dataclass
class GroupFit:
    """A group's fits under each alternative, and the best."""

    group: TargetGroup
    fits: list = field(default_factory=list)

    @property
    def best(self) -> FitResult:
        return min(self.fits, key=lambda f: f.cost)


def fit_group(evaluator: Evaluator, group: TargetGroup, budget: Budget,
              bounds: dict | None = None, with_alternatives: bool = True) -> GroupFit:
    """Fit one group under each of its alternatives (only as given, without
    `with_alternatives`: the targets were made with the model's choices as they stand)."""
    bounds = bounds or BOUNDS
    free = {name: bounds[name] for name in group.free}
    out = GroupFit(group)
    tried = alternatives(group.targets) if with_alternatives else \
        [("as given", tuple(group.targets))]
    for label, targets in tried:
        out.fits.append(fit(evaluator, targets, free, budget, alternative=label))
    return out


def fit_pair(evaluator: Evaluator, a: GroupFit, b: GroupFit, budget: Budget,
             bounds: dict | None = None) -> FitResult:
    """The two groups fitted jointly, under the alternative that suits both best apart,
    starting from both groups' optima."""
    bounds = bounds or BOUNDS
    labels = [f.alternative for f in a.fits if f.alternative in
              {g.alternative for g in b.fits}]

    def apart(label):
        fa = next(f for f in a.fits if f.alternative == label)
        fb = next(f for f in b.fits if f.alternative == label)
        return len(fa.targets) * fa.cost + len(fb.targets) * fb.cost, fa, fb
    _, fa, fb = min((apart(label) for label in labels), key=lambda x: x[0])
    free = {name: bounds[name] for name in dict.fromkeys((*a.group.free, *b.group.free))}
    init = [{**fb.best, **fa.best}, {**fa.best, **fb.best}]
    return fit(evaluator, fa.targets + fb.targets, free,
               replace(budget, starts=1, maxiter=budget.pair_maxiter), init=init,
               alternative=fa.alternative)


def apart_cost(a: FitResult, b: FitResult) -> float:
    """The cost of two groups fitted apart, as one cost over both groups' targets."""
    return (len(a.targets) * a.cost + len(b.targets) * b.cost) / (len(a.targets)
                                                                   + len(b.targets))


def rms_pct(cost: float) -> float:
    """A mean squared log-ratio as the typical relative miss [%]."""
    return 100.0 * (math.exp(math.sqrt(max(cost, 0.0))) - 1.0)
