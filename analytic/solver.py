"""The state-switching semi-analytical solver (paper §2.2-2.5, docs/model.md §4-6).

Data flow: the vertical problem is solved first (`analytic.vertical`), because it does not
depend on the horizontal one. Its contact force N(t) decides the contact state (Eq 1-2);
each switching instant is located inside the step on the exact solution
(`analytic.events`). The horizontal response (`analytic.horizontal`) is then integrated
state by state, the bearing's coupling following the contact history by the switching
policy and the shear-key impacts and releases (Eq 34) as further switches, the fields
carried across each switch by the mass-weighted projection of Eq 27-28 (lossless here, see
`analytic.basis`). Both directions run on one driver, `analytic.driver.drive`.

Between switches each state is linear and its modal equations are integrated exactly
(`analytic.propagate`, driven piece by piece of the ground motion by `analytic.pieces`),
so the only approximations are the number of modes and the switching model itself.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass
from functools import lru_cache, partial

import numpy as np

from bridge import GroundMotion, Response
from bridge import checks
from bridge.contract import (ResolutionError, Solver, SolverOptions, assemble_response,
                             check_problem, events_horizon, same_separations,
                             vertical_zeta)
from bridge.timegrid import RESOLVED_MODES, check_step, output_times, step_limit
from bridge.timegrid import default_step as _default_step

from . import peaks, solve_multispan
from .solve_multispan import peaks_change, span_peaks
from .horizontal import solve_horizontal
from .members import members
from .modes import contact_frequencies, periods
from .vertical import solve_vertical


#: The most exact modes per state and member the solver takes.
MAX_MODES = 60
#: The vertical contact dynamics are resolved with n modes when 2n modes give the same
#: number of separations, the first within one output step, and a peak contact force
#: within this relative difference [-].
MODAL_TOLERANCE = 0.02
#: A solution without separations whose contact force never falls below this fraction of
#: the static one is linear in contact throughout and needs no check [-].
CONTACT_MARGIN = 0.1


@dataclass(frozen=True)
class Options(SolverOptions):
    """Options of `analytic.solve` (validated on construction): those of
    `bridge.contract.SolverOptions` (switching, damping, dt, shear_keys) and

    n_modes : int
        Exact modes per state and member, 5 by default as in the paper. With the static
        shapes in the trial space that is converged: at the baseline, T = 0.2 s, every peak
        is within 0.2 % of the 20-mode result and the switching instants within 1e-4 s
        (reports/convergence_modes.md).
    modal_check : bool
        Check that the vertical contact dynamics are resolved (`resolve_vertical`): every
        landing is an impact, and a stiff bearing puts it beyond the retained modes. On by
        default; False skips the check, and `meta["converged"]` says it was not made.

    The "dashpot" damping projects c_h (`bearing_dashpot`) onto the modes of each state.
    Switching instants are located independently of the output step `dt`.
    """

    n_modes: int = 5
    modal_check: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        checks.integer("Options", "n_modes", self.n_modes, 1, MAX_MODES)
        checks.flag("Options", "modal_check", self.modal_check)


@lru_cache(maxsize=64)
def bearing_dashpot(bridge) -> float:
    """Bearing dashpot c_h [N s/m]: 2 zeta K_h / omega_1 (assumed; the paper gives only zeta).

    The loss factor of the Kelvin-Voigt bearing equals 2 zeta at the first horizontal
    contact-state frequency omega_1 (the exact one, Eq 13).
    """
    girder, pier, K = members(bridge, "horizontal")
    omega1 = contact_frequencies(girder, pier, K, 1)[0]
    return 2.0 * bridge.bearing_damping_ratio * bridge.bearing_kh / omega1


@lru_cache(maxsize=64)
def coarsest_step(bridge) -> float:
    """The largest output step [s]: a quarter of the shortest period among the five lowest
    exact modes of every state and direction (`bridge.timegrid.step_limit`)."""
    return step_limit(min(float(np.min(periods(bridge, d, s, RESOLVED_MODES)))
                          for d in ("horizontal", "vertical") for s in ("contact", "separated")))


def default_step(bridge, motion: GroundMotion, options: Options | None = None) -> float:
    """The output step [s] when none is given (`bridge.timegrid.default_step`); it does
    not depend on the `options`."""
    return _default_step(coarsest_step(bridge), motion)


def _separations(solution) -> list[float]:
    """The separation times [s] of a vertical solution."""
    return [ev.time for ev in solution.events if ev.kind == "separation"]


def landing_peaks(solution, t_out: np.ndarray, until: float) -> np.ndarray:
    """The peak contact force [N] of each contact interval of a vertical solution that
    starts before `until` [s], in order (the first interval, from rest, included); NaN for
    an interval shorter than `analytic.solve_multispan.RESOLVED_LANDING_STEPS` output
    steps (`span_peaks`)."""
    spans = [(t0, t1) for t0, t1, state in solution.intervals if state == "contact"]
    return span_peaks(solution.contact_force, spans, t_out, until)


def landing_change(a, b, t_out: np.ndarray, until: float) -> float:
    """The largest change of a landing's peak contact force between two vertical solutions,
    landing by landing up to `until` [s] (those the grid resolves in both), relative to the
    larger peak of the two [-] (`peaks_change`). One landing too weak in one solution and
    another too strong would leave the overall peak the same: each landing is compared with
    its own."""
    return peaks_change(landing_peaks(a, t_out, until), landing_peaks(b, t_out, until))


def _agreement(a, b, t_out: np.ndarray) -> tuple[bool, float]:
    """Whether two vertical solutions agree (`MODAL_TOLERANCE`): the same separations, the
    first within one output step, and every landing's peak contact force up to their
    agreement horizon within the tolerance (`landing_change`, also returned) [-]."""
    dt = float(t_out[1] - t_out[0]) if t_out.size > 1 else float(t_out[0])
    sa, sb = _separations(a), _separations(b)
    horizon = events_horizon(a.events, b.events, dt, float(t_out[-1]))
    change = max(abs(np.max(b.contact_force) / np.max(a.contact_force) - 1.0),
                 landing_change(a, b, t_out, horizon))
    return same_separations(sa, sb, dt) and change <= MODAL_TOLERANCE, float(change)


def resolve_vertical(bridge, motion: GroundMotion, opts: Options, t_out: np.ndarray):
    """The vertical response with modes enough to resolve its landings, and the verdict.

    Each landing on the bearing is an impact; its force and the bounce that follows are
    carried by the modes near the bearing's contact frequency, which a stiff bearing puts
    beyond the retained ones. So the solution with n modes is checked against one with 2n
    (unless it never lands: no separation, and the contact force above `CONTACT_MARGIN` of
    the static one): the same separations, the first within one step, and the overall peak
    contact force and every landing's the grid resolves (`landing_change`) within
    `MODAL_TOLERANCE`; where the whole-history counts differ, up to the two solutions'
    agreement horizon instead (`_agreement_to_horizon`, for chaotic bounce sequences). If
    they differ, n is doubled, up to `MAX_MODES`, and beyond that the case is refused
    (`ResolutionError`, naming which criterion failed). The solution returned is the one
    with n modes that passed, so a resolved case keeps its n.
    Returns (vertical solution, `meta["converged"]` verdict).
    """
    n, change = opts.n_modes, float("nan")
    solution = solve_vertical(bridge, motion, n, vertical_zeta(bridge, opts), opts.switching,
                              t_out)
    if opts.switching == "none" or not opts.modal_check:
        why = ("linear vertical model (no landings)" if opts.switching == "none"
               else "not checked (modal_check=False)")
        # no comparison was made, so no verdict: None, and the reason says why
        return solution, {"verdict": None, "vertical_modes": n, "reason": why}
    margin = float(np.min(solution.contact_force)) / solution.static_force
    if not solution.events and margin >= CONTACT_MARGIN:
        return solution, {"verdict": None, "vertical_modes": n, "reason": (
            f"not needed: no landings (the bearing stays in contact with at least "
            f"{100 * margin:.0f} % of its static force), a linear problem the modes and static "
            "shapes resolve")}
    parted = None
    while True:
        richer = min(2 * n, MAX_MODES)
        if richer == n:
            raise ResolutionError(_unresolved(bridge, change, parted))
        check = solve_vertical(bridge, motion, richer, vertical_zeta(bridge, opts), opts.switching,
                               t_out)
        agree, change = _agreement(solution, check, t_out)
        if agree:
            return solution, {
                "verdict": True, "vertical_modes": n, "check_modes": richer,
                "contact_force_change": change,
                "reason": f"{n} modes per state resolve the landings: {richer} give the same "
                          f"{len(_separations(check))} "
                          f"separations and every landing's peak contact force within "
                          f"{100 * change:.2f} %"}
        found, parted = _agreement_to_horizon(bridge, motion, opts, (n, solution),
                                              (richer, check), t_out)
        if found["agree"]:
            return solution, {"verdict": True, "vertical_modes": n, "check_modes": richer,
                              **{k: v for k, v in found.items() if k != "agree"}}
        n, solution = richer, check


#: the relative input change with which the modal check measures how far ahead a vertical
#: solution is predictable at all (its bounce sequence against itself) [-]
PERTURBATION = 1e-6


def _agreement_to_horizon(bridge, motion: GroundMotion, opts: Options, first: tuple,
                          second: tuple, t_out: np.ndarray) -> tuple[dict, dict]:
    """Whether n modes and 2n (`first`, `second`: (modes, vertical solution)) agree up to
    their own agreement horizon, where their whole-history counts differ.

    An undamped girder's bounces are a chaotic sequence: after a few seconds of a real
    record a relative change of 1e-6 in the input parts the solution from itself, so n and
    2n modes can never give the same whole-record count, whatever n. What more modes must
    not change is the part of the history that is predictable at all: so the two agree when
    their events match one to one (`bridge.contract.events_horizon`) at least as far as the
    n-mode solution matches itself under the input scaled by 1 + `PERTURBATION` (its
    predictability horizon), past at least one landing, with the peak contact force up to
    there within `MODAL_TOLERANCE`. Returns (the verdict's fields with "agree", and what
    parted them, for a refusal's message)."""
    (n, a), (richer, b) = first, second
    dt = float(t_out[1] - t_out[0])
    end = float(t_out[-1])
    horizon = events_horizon(a.events, b.events, dt, end)
    twin = solve_vertical(bridge, motion.scaled(1.0 + PERTURBATION), n,
                          vertical_zeta(bridge, opts), opts.switching, t_out)
    predictable = events_horizon(a.events, twin.events, dt, end)
    upto = t_out <= horizon + 0.5 * dt
    change = max(abs(np.max(b.contact_force[upto]) / np.max(a.contact_force[upto]) - 1.0),
                 landing_change(a, b, t_out, horizon))
    landed = any(ev.kind == "recontact" and ev.time < horizon for ev in a.events)
    agree = bool(horizon >= predictable - dt and landed and change <= MODAL_TOLERANCE)
    fields = {"agree": agree, "contact_force_change": float(change), "horizon_s": horizon,
              "predictability_s": predictable,
              "reason": (f"{n} modes per state resolve the landings up to {horizon:.3f} "
                         f"s of {end:g} s: {richer} give the same events to there and a "
                         f"peak contact force within {100 * change:.2f} %; the solution parts "
                         f"from itself under a {PERTURBATION:g} input change at "
                         f"{predictable:.3f} s, so beyond it the bounce sequence is chaotic, "
                         "not under-resolved, and no number of modes gives the same "
                         "whole-record count")}
    return fields, {"horizon_s": horizon, "predictability_s": predictable,
                    "change": float(change), "landed": landed}


def _unresolved(bridge, change: float, parted: dict | None) -> str:
    """A refusal's message: what the last refinement changed, and its true cause."""
    head = (f"the landings on the bearing are not resolved with up to {MAX_MODES} modes per "
            f"state (analytic.solver.MAX_MODES): ")
    if parted is not None and parted["landed"] and \
            parted["horizon_s"] >= parted["predictability_s"]:
        return (head + f"up to their agreement horizon ({parted['horizon_s']:.3f} s) the last "
                f"two refinements' peak contact forces differ by {100 * parted['change']:.1f} % "
                f"(tolerance {100 * MODAL_TOLERANCE:g} %): the impacts of the landings are "
                f"beyond the modal model at K_z = {bridge.bearing_kz:.3g} N/m; use a softer "
                "bearing, or modal_check=False to accept the result unchecked")
    where = (f"their events part at {parted['horizon_s']:.3f} s, before the solution parts "
             f"from itself under a {PERTURBATION:g} input change "
             f"({parted['predictability_s']:.3f} s)" if parted is not None else
             f"the peak contact force changed by {100 * change:.1f} %")
    return (head + f"between the last two refinements {where}: the landings need modes beyond "
            f"them (K_z = {bridge.bearing_kz:.3g} N/m is too stiff for the modal model); use a "
            "softer bearing, or modal_check=False to accept the result unchecked")


#: the modal check's limits by name, as `analytic.solve_multispan` takes them
MODAL_CHECK = dict(MODAL_TOLERANCE=MODAL_TOLERANCE, MAX_MODES=MAX_MODES,
                   CONTACT_MARGIN=CONTACT_MARGIN, PERTURBATION=PERTURBATION)


def solve(bridge, motion: GroundMotion, **options) -> Response:
    """Response of `bridge` to `motion` by the state-switching semi-analytical method.

    Parameters
    ----------
    bridge : bridge.Bridge
    motion : bridge.GroundMotion
    **options
        Keywords of `Options`: switching ("full"), damping ("modal"), dt, shear_keys
        (False), n_modes (5), modal_check (True). The vertical modes are damped by
        `bridge.vertical_damping_ratio` (closed form, as the horizontal ones) with
        damping="modal".

    A multi-span bridge (`Bridge.multi_span`) is solved by `analytic.solve_multispan`:
    its response has each of those columns per interior support (`<quantity>_<j>`).

    Returns
    -------
    bridge.Response
        Columns of `bridge.COLUMNS` (and `horizontal_energy` [J], `vertical_energy` [J]
        and `vertical_damping_power` [W], `analytic.vertical.VerticalResult`) on the grid 0, dt, ...
        t_end; meta["events"] lists the separations, re-contacts and shear-key impacts and
        releases (`bridge.contract.Event`), each located to about 1e-12 s;
        meta["backend"] says per direction which path ran: "compiled", "numpy: <why>"
        (numba absent or switched off) or "numpy, compiled search: <why the compiled loop
        did not run it>" (a motion of two record runs, ...), `analytic.switched.SwitchedRun`.
    """
    opts = Options.from_keywords(options)
    start = _time.perf_counter()
    check_problem(bridge, motion, opts)
    dt = opts.dt if opts.dt is not None else default_step(bridge, motion)
    check_step(coarsest_step(bridge), motion, dt)
    if bridge.multi_span:
        return solve_multispan.solve(bridge, motion, opts, dt, MODAL_CHECK)
    t_out = output_times(motion.t_end, dt)
    vertical, converged = resolve_vertical(bridge, motion, opts, t_out)
    dashpot = bearing_dashpot(bridge)
    horizontal, coupling, switches, key_events, backend = solve_horizontal(
        bridge, motion, opts.n_modes, opts.damping, dashpot, opts.shear_keys, opts.switching,
        vertical.intervals, t_out)
    columns = dict(
        girder_y=horizontal["girder_y"], pier_top_y=horizontal["pier_top_y"],
        girder_z=vertical.girder_z, pier_top_z=vertical.pier_top_z,
        contact_force=vertical.contact_force, pier_base_moment=horizontal["pier_base_moment"],
        shear_key_force=horizontal["shear_key_force"], state=vertical.state,
        coupling=coupling, bearing_force_y=horizontal["bearing_force_y"],
        horizontal_energy=horizontal["energy"], vertical_energy=vertical.energy,
        vertical_damping_power=vertical.damping_power)
    located = peaks.locate(t_out, _located_columns(vertical, horizontal), vertical.intervals,
                           partial(_observe, bridge, motion, opts, converged["vertical_modes"],
                                   dashpot, vertical.intervals))
    return assemble_response(
        "analytic", bridge, motion, opts, dt, t_out, columns, vertical.events + key_events,
        peaks=located,
        static_contact_force_N=vertical.static_force, bearing_dashpot_N_s_per_m=dashpot,
        contact_intervals=[(float(a), float(b), s) for a, b, s in vertical.intervals],
        horizontal_switches=switches, converged=converged,
        backend={"vertical": vertical.backend, "horizontal": backend},
        wall_time_s=_time.perf_counter() - start)


def _located_columns(vertical, horizontal: dict) -> dict[str, np.ndarray]:
    """The columns whose peaks are located (`analytic.peaks.LOCATED`), from the two
    directions' outputs on one grid."""
    return {**{k: horizontal[k] for k in ("girder_y", "pier_top_y", "pier_base_moment",
                                          "shear_key_force")},
            "bearing_y": horizontal["girder_y"] - horizontal["pier_top_y"],
            "girder_z": vertical.girder_z, "pier_top_z": vertical.pier_top_z,
            "contact_force": vertical.contact_force}


def _observe(bridge, motion: GroundMotion, opts: Options, n: int, dashpot: float,
             intervals, grid: np.ndarray) -> dict[str, np.ndarray]:
    """The located columns on `grid`: the same solution (the n vertical modes that passed
    the check, and its switches, which do not depend on the output grid) observed at other
    times."""
    vertical = solve_vertical(bridge, motion, n, vertical_zeta(bridge, opts), opts.switching,
                              grid)
    horizontal = solve_horizontal(bridge, motion, opts.n_modes, opts.damping, dashpot,
                                  opts.shear_keys, opts.switching, intervals, grid)[0]
    return _located_columns(vertical, horizontal)


SOLVER = Solver("analytic", Options, solve, default_step)
