"""Transient OpenSees runs of the generated model, returning the shared `bridge.Response`.

Gravity is applied statically first; then the ground motion acts in Y and Z as the
effective earthquake loads -M iota a_g(t) (relative displacements, what UniformExcitation
applies, formed once: `inertia_loads`), Newmark average acceleration, on the output grid (cut at
each bearing switch, see `fem.stepping`). Damping mirrors the analytic options: "modal" puts
zeta on the horizontal (Y) modes of the current state and none on the vertical ones through
`ops.modalDamping` (docs/model.md §7); "dashpot" a viscous bearing c_h = 2 zeta K_h / omega_1 as
the analytic solver defines it, with this model's own omega_1. Nothing here comes from the
analytic solver: the step limit and omega_1 come from this model's eigen-analysis.
"""
from __future__ import annotations

import dataclasses
import math
import time as _time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import openseespy.opensees as ops

from bridge import GroundMotion, Response, checks
from bridge.contract import (ResolutionError, Solver, SolverOptions,
                             assemble_response, check_problem,
                             check_static_forces, same_separations, vertical_zeta)
from bridge.timegrid import RESOLVED_MODES, check_step, output_times, step_limit
from bridge.timegrid import default_step as _default_step

from .eigen import contact_period, modes as fe_modes
from .excitation import ground_series, inertia_loads
from .model import BEARINGS, GEOMETRIES, PHYSICS, PIERS, Mesh, Physics, apply_gravity, build, girder_positions
from .stepping import NOT_CHECKED, STEPS_PER_CONTACT_PERIOD, Stepper, run_transient


@dataclass(frozen=True)
class Options(SolverOptions):
    """Options of `fem.solve` (validated on construction).

    Those of `bridge.contract.SolverOptions` (switching, damping, dt, shear_keys; the step
    limit and the dashpot's omega_1 from this model's own eigen-analysis), and

    max_step : float
        Largest analysis step [s]; each output step is cut into equal sub-steps no longer
        than this. 2.5e-4 s by default: every landing of the girder on the stiff bearing is
        an impact, and at T = 0.2 s a 1e-3 s step changes the sequence of landings (63
        switches instead of the converged 55) and the peak contact force by -6 %.
    landing_substeps : int
        After each landing the step is cut into this many sub-steps, for
        `landing_periods` periods of the contact dynamics (`fem.eigen.contact_period`): a
        landing is an impact whose transient the step must follow. 2 by default: with the
        uniform step (1) the T = 0.2 s bearing peak moved by 1.3 % over 5e-4 / 2.5e-4 /
        1.25e-4 s, with the halving it is 35.68 / 35.75 / 35.66 mm at 6.25e-5 / 1.25e-4 /
        2.5e-4 s (`compare.verify.convergence`).
    landing_periods : float
        The length of that refinement in contact periods, 4 by default (2 periods, even
        at 4 sub-steps, left the bearing peak moving by 0.6 % between steps).
    modal_count : int or "all"
        Eigenmodes `ops.modalDamping` works on; the Y-dominant ones among them get zeta.
        40 by default; "all" damps every horizontal mode of the model (the error budget's
        variant: how much the modes beyond the analytic model's reach matter).
    elements_per_span, pier_elements, mass
        Mesh (see `fem.model.Mesh`).
    max_halvings : int
        How often a failing step is halved before the run stops with a `ConvergenceError`.
    bearing : {"switched", "friction"}
        "switched" (default): the bearing whose springs follow the switching policy, the
        analytic model's idealisation. "friction": a flatSliderBearing that sticks (Coulomb
        coefficient `friction`) while loaded and carries nothing horizontally when the girder
        lifts, with no switching logic; it steps with Newton iterations (about ten times
        slower) and needs `switching="full"`. It shows what the idealisation costs.
    friction : float
        Coulomb coefficient of the friction bearing [-], 10 by default (it sticks).
    geometry : {"linear", "pdelta"}
        "pdelta": the piers carry P-Delta, their geometric stiffness following the axial
        load at each instant (`fem.model.Physics`); each step then iterates. Off by default:
        the reduced model's linear geometry.
    shear_deformation : bool
        Timoshenko girder and piers (`fem.model.Physics`); off by default (Euler-Bernoulli,
        as the reduced model).
    pier : {"elastic", "fibre"}
        "fibre": reinforced-concrete piers on the bridge's own fibre section, which crack
        and yield (`fem.section`); each step then iterates. "elastic" by default.
    physics : {"reduced", "full"}
        "full": every option above on (P-Delta, shear deformation, fibre piers), whatever
        they are set to; "reduced" (default): each as set.
    discretisation_check : bool
        Test the run's discretisation instead of trusting the step rule: solve again at
        half the analysis step and again on twice the mesh, and compare each with this run
        on its separations (the same number, the first within one output step) and on its
        peaks (`check_agreement`, within `CHECK_TOLERANCE`); `meta["converged"]` then holds
        the verdict and what moved. Off by default (it costs about five runs), and then the
        verdict is None ("not checked"): the step rule alone proves nothing.
    """

    max_step: float = 2.5e-4
    landing_substeps: int = 2
    landing_periods: float = 4.0
    modal_count: int = 40
    elements_per_span: int = 20
    pier_elements: int = 10
    mass: str = "consistent"
    max_halvings: int = 6
    bearing: str = "switched"
    friction: float = 10.0
    geometry: str = "linear"
    shear_deformation: bool = False
    pier: str = "elastic"
    physics: str = "reduced"
    discretisation_check: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "max_step", checks.positive("Options", "max_step",
                                                             self.max_step, "s"))
        checks.integer("Options", "landing_substeps", self.landing_substeps, 1)
        object.__setattr__(self, "landing_periods", checks.non_negative(
            "Options", "landing_periods", self.landing_periods))
        if isinstance(self.modal_count, str):
            if self.modal_count != "all":
                raise ValueError("Options.modal_count must be an integer >= 1 or 'all', got "
                                 f"{self.modal_count!r}")
        else:
            checks.integer("Options", "modal_count", self.modal_count, 1)
        checks.integer("Options", "max_halvings", self.max_halvings, 0)
        self.mesh  # validates the mesh fields
        checks.choice("Options", "bearing", self.bearing, BEARINGS)
        if self.bearing == "friction" and self.switching != "full":
            raise ValueError("bearing='friction' opens and closes by itself: it needs "
                             f"switching='full', got {self.switching!r}")
        object.__setattr__(self, "friction", checks.positive("Options", "friction",
                                                             self.friction))
        checks.flag("Options", "discretisation_check", self.discretisation_check)
        checks.choice("Options", "geometry", self.geometry, GEOMETRIES)
        checks.flag("Options", "shear_deformation", self.shear_deformation)
        checks.choice("Options", "pier", self.pier, PIERS)
        checks.choice("Options", "physics", self.physics, PHYSICS)

    @property
    def mesh(self) -> Mesh:
        return Mesh(self.elements_per_span, self.pier_elements, self.mass)

    @property
    def carried(self) -> Physics:
        """What the model carries beyond the reduced model's physics (`fem.model.Physics`):
        the options one by one, or with physics="full" all of them."""
        if self.physics == "full":
            return Physics("pdelta", True, "fibre")
        return Physics(self.geometry, self.shear_deformation, self.pier)


@dataclass(frozen=True)
class Plan:
    """The time grids and derived constants of one run (shared with `fem.export`).

    dt : output step [s]; t_out : output times [s]; substeps : analysis steps per output
    step; series_grid : times [s] at which a harmonic motion is sampled (the finest step
    taken, so that every step sees the motion itself); dashpots : each bearing's dashpot
    [N s/m] (`Bridge.bearing_supports`' order; empty without damping="dashpot");
    converged : the resolution verdict (`analysis_step`); landing_window : how long [s]
    after each landing the step is cut into `landing_substeps` (0: never).
    """

    dt: float
    t_out: np.ndarray
    substeps: int
    series_grid: np.ndarray
    dashpots: tuple
    converged: dict
    landing_window: float = 0.0
    landing_substeps: int = 1

    @classmethod
    def of(cls, bridge, motion: GroundMotion, opts: Options) -> "Plan":
        if opts.bearing == "friction" and bridge.abutment_bearings:
            raise ValueError("bearing='friction' is modelled on the piers' bearings; the "
                             "abutment bearings (abutment_bearing_kh, _kz) are switched "
                             "springs: take bearing='switched', or pinned abutments")
        limit = coarsest_step(bridge, opts.mesh)
        dt = opts.dt if opts.dt is not None else _default_step(limit, motion)
        check_step(limit, motion, dt)
        check_step(limit, motion, opts.max_step, "max_step")
        step, converged = analysis_step(bridge, motion, opts)
        substeps = max(1, math.ceil(dt / step - 1e-9))
        dashpots = bearing_dashpots(bridge, opts.mesh) if opts.damping == "dashpot" else ()
        window = opts.landing_periods * converged.get("contact_period_s", 0.0)
        finest = substeps * (opts.landing_substeps if window > 0.0 else 1)
        return cls(dt, output_times(motion.t_end, dt), substeps,
                   output_times(motion.t_end, dt / finest), dashpots, converged, window,
                   opts.landing_substeps if window > 0.0 else 1)

    def stepper(self, bridge, model, opts: Options) -> Stepper:
        return Stepper(bridge, model, opts.switching,
                       bridge.bearing_damping_ratio if opts.damping == "modal" else None,
                       list(self.dashpots), opts.modal_count, opts.max_halvings,
                       landing_substeps=self.landing_substeps,
                       landing_window=self.landing_window,
                       vertical_zeta=vertical_zeta(bridge, opts))

MAX_ELEMENT_STEPS = 20_000_000


def analysis_step(bridge, motion: GroundMotion, opts: Options) -> tuple[float, dict]:
    """The analysis step [s] and its verdict: `max_step`, refined where the landings need it.

    Each landing is an impact whose force rises and falls over about half the period of the
    contact dynamics (`fem.eigen.contact_period`); at `STEPS_PER_CONTACT_PERIOD` steps a period
    Newmark resolves it. The stiffest bearing's (the shortest period of the bearings', the
    abutments' too) sets the step. A stiff bearing (K_z = 2e11 N/m: 1.7 ms) needs a step
    below the default 2.5e-4 s: the step is refined automatically, and a run that would take
    more than `MAX_ELEMENT_STEPS` is refused (`check_work`). A linear vertical model
    (switching="none") has no landings."""
    if opts.switching == "none":
        check_work(opts.max_step, motion, opts, "max_step", bridge)
        return opts.max_step, {"verdict": None, "analysis_step_s": opts.max_step,
                               "rule": f"max_step = {opts.max_step:g} s, a linear vertical "
                                       "model (no landings)",
                               "reason": NOT_CHECKED}
    periods = [contact_period(bridge, opts.mesh, j)
               for j in range(len(bridge.bearing_supports))]
    stiffest = int(np.argmin(periods))
    period = periods[stiffest]
    needed = period / STEPS_PER_CONTACT_PERIOD
    step = min(opts.max_step, needed)
    whose = ("" if len(periods) == 1 else
             f" of the bearing at support {bridge.bearing_supports[stiffest]}")
    check_work(step, motion, opts, "max_step" if step == opts.max_step else (
        f"the landings: 1/{STEPS_PER_CONTACT_PERIOD} of the {period:.3g} s contact period"
        f"{whose} at K_z = {bearing_kz(bridge)[stiffest]:.3g} N/m"), bridge)
    refined = step < opts.max_step
    return step, {"verdict": None, "analysis_step_s": step, "contact_period_s": period,
                  "rule": (f"analysis step refined from max_step = {opts.max_step:g} s to "
                           f"{step:.3g} s, 1/{STEPS_PER_CONTACT_PERIOD} of the {period:.3g} s "
                           f"contact period{whose}"
                           if refined else f"max_step = {opts.max_step:g} s, "
                           f"{period / step:.0f} steps of the {period:.3g} s contact "
                           f"period{whose}"),
                  "reason": NOT_CHECKED}


def bearing_kz(bridge) -> list[float]:
    """Each bearing's K_z [N/m] (`Bridge.bearing_supports`' order)."""
    piers = [bridge.pier(j + 1).bearing_kz for j in range(bridge.n_spans - 1)]
    ends = [bridge.abutment(end)[1] for end in (0, bridge.n_spans)] if bridge.abutment_bearings else []
    return piers + ends

def check_work(step: float, motion: GroundMotion, opts: Options, why: str, bridge) -> None:
    """Refuse a run of analysis step `step` [s] over `motion` whose work (elements times
    steps) exceeds `MAX_ELEMENT_STEPS`, naming the limit and what set the step (`why`); the
    elements are `bridge`'s (every span's and pier's)."""
    mesh = opts.mesh
    elements = sum(girder_positions(bridge, mesh)[2]) + (bridge.n_spans - 1) * mesh.pier_elements
    steps = motion.t_end / step
    if elements * steps > MAX_ELEMENT_STEPS:
        raise ResolutionError(
            f"an analysis step of {step:.3g} s (set by {why}) over {motion.t_end:g} s is "
            f"{steps:.3g} steps of {elements} elements, {elements * steps:.3g} element-steps, "
            f"over the limit of {MAX_ELEMENT_STEPS:.3g} (fem.solver.MAX_ELEMENT_STEPS): use a "
            "softer bearing, a shorter motion or a coarser mesh")


CHECK_TOLERANCE = 0.01
#: the peaks a discretisation check compares
CHECKED_PEAKS = ("pier_top_y", "girder_y", "bearing_y", "contact_force")


def check_agreement(run: Response, finer: Response, dt: float) -> dict:
    """How `finer` (a refined solve of the same case) differs from `run`: the largest
    relative change of the `CHECKED_PEAKS` [-] (at every interior support of a multi-span
    bridge, `<quantity>_<j>`, and at each abutment's bearing its girder_y and
    contact_force) and which, and whether their separations match bearing by bearing (the
    same number, the first within `dt` [s]); the separations counted over all bearings."""
    columns = [run.column(c, j) for j in run.piers for c in CHECKED_PEAKS] + [
        run.column(c, j) for j in run.abutment_numbers for c in ("girder_y", "contact_force")]
    changes = {c: abs(finer.peak(c) / run.peak(c) - 1.0) if run.peak(c) > 0.0 else 0.0
               for c in columns}
    worst = max(changes, key=changes.get)
    bearings = {e.support for r in (run, finer) for e in r.events if e.kind == "separation"}
    same = all(same_separations(*([e.time for e in r.events
                                   if e.kind == "separation" and e.support == j]
                                  for r in (run, finer)), dt) for j in bearings)
    sa, sb = run.event_times("separation"), finer.event_times("separation")
    return {"agree": bool(same and changes[worst] <= CHECK_TOLERANCE),
            "largest_change": float(changes[worst]), "of": worst,
            "separations": (len(sa), len(sb))}


def _checked(bridge, motion: GroundMotion, opts: Options, run: Response) -> dict:
    """The verdict of `run` from two refined solves: half the analysis step, twice the
    mesh (`Options.discretisation_check`)."""
    base = dataclasses.asdict(opts) | {"discretisation_check": False, "dt": run.meta["options"]["dt"]}
    step = run.meta["stepping"]["analysis_step_s"]
    finer = {"step": {**base, "max_step": 0.5 * step},
             "mesh": {**base, "elements_per_span": 2 * opts.elements_per_span,
                      "pier_elements": 2 * opts.pier_elements}}
    dt = float(run.meta["options"]["dt"])
    found = {name: check_agreement(run, solve(bridge, motion, **o), dt)
             for name, o in finer.items()}
    failed = [f"{name}: {c['of']} peak moves {100 * c['largest_change']:.2f} %"
              + (f", separations {c['separations'][0]} -> {c['separations'][1]}"
                 if c["separations"][0] != c["separations"][1] else "")
              for name, c in found.items() if not c["agree"]]
    converged = dict(run.meta["converged"])
    converged.update({
        "verdict": not failed,
        "step_check": found["step"], "mesh_check": found["mesh"],
        "reason": (f"not converged ({'; '.join(failed)}; half the step and twice the mesh "
                   f"must agree within {100 * CHECK_TOLERANCE:g} % and on the separations)"
                   if failed else
                   f"half the step and twice the mesh agree: peaks within "
                   f"{100 * max(c['largest_change'] for c in found.values()):.2f} % "
                   f"(tolerance {100 * CHECK_TOLERANCE:g} %), the same "
                   f"{found['step']['separations'][0]} separations")})
    return converged


@lru_cache(maxsize=64)
def coarsest_step(bridge, mesh: Mesh = Mesh()) -> float:
    """The largest output and analysis step [s]: a quarter of the shortest period among the
    five lowest excited modes of this model, in every state and direction
    (`bridge.timegrid.step_limit`). OpenSees' Newmark step must resolve its own modes."""
    shortest = min(float(np.min(fe_modes(bridge, d, s, RESOLVED_MODES, mesh).periods))
                   for d in ("horizontal", "vertical") for s in ("contact", "separated"))
    ops.wipe()
    return step_limit(shortest)


@lru_cache(maxsize=64)
def bearing_dashpots(bridge, mesh: Mesh = Mesh()) -> tuple[float, ...]:
    """Each bearing's dashpot c_h,j = 2 zeta K_h,j / omega_1 [N s/m] (`Bridge.bearing_supports`'
    order), omega_1 this model's first excited horizontal frequency with every bearing
    engaged: the analytic solver's definition (`analytic.bearing_dashpots`), bearing by
    bearing."""
    omega1 = float(fe_modes(bridge, "horizontal", "contact", 1, mesh).omega[0])
    ops.wipe()
    piers = [bridge.pier(j + 1).bearing_kh for j in range(bridge.n_spans - 1)]
    ends = [bridge.abutment(end)[0] for end in (0, bridge.n_spans)] if bridge.abutment_bearings else []
    return tuple(2.0 * bridge.bearing_damping_ratio * kh / omega1 for kh in piers + ends)


def default_step(bridge, motion: GroundMotion, options: Options | None = None) -> float:
    """The output step [s] when none is given (`bridge.timegrid.default_step`), for the
    mesh of `options` (the default one if None)."""
    mesh = options.mesh if options is not None else Mesh()
    return _default_step(coarsest_step(bridge, mesh), motion)


def solve(bridge, motion: GroundMotion, **options) -> Response:
    """Response of the OpenSees model of `bridge` to `motion`, in the shared `Response` form.

    Parameters
    ----------
    bridge : bridge.Bridge
    motion : bridge.GroundMotion
    **options
        Keywords of `fem.solver.Options`.

    Every bridge is built by `fem.model.build` and stepped by one `fem.stepping.Stepper`,
    each bearing switched on its own. The response's columns follow the bridge's layout
    (`bridge.columns.Layout.of`: per support, `<quantity>_<j>`, and per abutment bearing on
    several bearings; under the plain names on one, the paper's).

    Returns
    -------
    bridge.Response
        meta["events"] lists the bearing switches (time [s], kind, and whether the step
        prediction missed it and it was switched late, at the end of its step).
    """
    opts = Options.from_keywords(options)
    start = _time.perf_counter()
    check_problem(bridge, motion, opts)
    plan = Plan.of(bridge, motion, opts)
    loads = inertia_loads(bridge, opts.mesh)
    model = build(bridge, opts.mesh, dashpot=list(plan.dashpots) or 0.0,
                  shear_keys=opts.shear_keys, bearing_kind=opts.bearing, friction=opts.friction,
                  physics=opts.carried)
    try:
        apply_gravity(bridge, model)
        stepper = plan.stepper(bridge, model, opts)
        damping_info = stepper.apply_modal_damping()
        static = stepper.sample()
        check_static_forces(static["contact_force"], opts.switching, bridge)
        ground_series(motion, plan.series_grid, loads)
        run = run_transient(stepper, plan.t_out, plan.substeps, static)
    finally:
        ops.wipe()
    meta = dict(stepping={**stepper.summary(), "substeps": plan.substeps,
                          "analysis_step_s": plan.dt / plan.substeps,
                          "landing_substeps": plan.landing_substeps,
                          "landing_window_s": plan.landing_window},
                converged=plan.converged, **damping_info)
    columns = dict(run.columns,
                   state=np.where(run.in_contact, "contact", "separated").astype(object),
                   coupling=np.where(run.coupled, "coupled", "decoupled").astype(object))
    response = assemble_response(
        "opensees", bridge, motion, opts, plan.dt, plan.t_out, columns, stepper.events,
        static["contact_force"], peaks=run.peaks,
        bearing_dashpot_N_s_per_m=list(plan.dashpots) or None, **meta,
        wall_time_s=_time.perf_counter() - start)
    if opts.discretisation_check:
        response.meta["converged"] = _checked(bridge, motion, opts, response)
        response.meta["wall_time_s"] = _time.perf_counter() - start
    return response


def cost(bridge, motion: GroundMotion, options: Options) -> float:
    """Relative work of a run (for scheduling): degrees of freedom times steps at
    `max_step` [-]; the refinement for stiff bearings and the eigen-analyses at switches
    are left out (they scale alike)."""
    mesh = options.mesh
    elements = sum(girder_positions(bridge, mesh)[2]) + (bridge.n_spans - 1) * mesh.pier_elements
    return elements * motion.t_end / options.max_step


SOLVER = Solver("opensees", Options, solve, default_step, cost)
