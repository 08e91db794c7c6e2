"""`analytic.solve` for every bridge, the paper's two spans the case of one bearing: the
vertical problem with k bearings (`analytic.vertical`) resolved by the modal check, then the
horizontal one (`analytic.horizontal`), their peaks located between the samples, assembled
into one response (the paper's two-span columns, or a column per support,
`bridge.columns.Layout.column`).

The modal check (`resolve_vertical`) is made bearing by bearing: the solution with n modes
per state against one with 2n, the same separations and re-contacts at every bearing (each
within one output step) and every landing's peak contact force within `MODAL_TOLERANCE`,
n doubled up to `MAX_MODES` while they differ and the case refused beyond; a chaotic bounce
sequence whose whole-record counts differ is compared up to its horizon (`_to_horizon`).
"""
from __future__ import annotations

import time as _time

import numpy as np

from bridge.contract import (ResolutionError, assemble_response,
                             check_static_forces, events_horizon, same_separations)
from bridge.timegrid import output_times

from . import peaks
from .horizontal import bearing_dashpots, solve_horizontal
from .vertical import solve_vertical

#: the horizontal outputs of `solve_horizontal` a response carries, by column
HORIZONTAL = ("girder_y", "pier_top_y", "pier_base_moment", "shear_key_force",
              "bearing_force_y")


#: a landing whose contact lasts at least this many output steps has its peak contact force
#: on the grid to within 0.5 % (a half-sine of 16 samples), so it is compared landing by
#: landing; a shorter one only through the overall peak, which its sampling blurs
RESOLVED_LANDING_STEPS = 16


def span_peaks(force: np.ndarray, spans, t_out: np.ndarray, until: float) -> np.ndarray:
    """The peak of `force` [N] on the output times `t_out` over each (t0, t1) of `spans` that
    starts before `until` [s], in order; NaN for a span shorter than
    `RESOLVED_LANDING_STEPS` output steps."""
    dt = float(t_out[1] - t_out[0]) if t_out.size > 1 else 0.0
    out = []
    for t0, t1 in spans:
        if t0 > until:
            break
        inside = (t_out >= t0) & (t_out <= t1)
        resolved = inside.any() and t1 - t0 >= RESOLVED_LANDING_STEPS * dt
        out.append(float(np.max(force[inside])) if resolved else float("nan"))
    return np.array(out)


def peaks_change(pa: np.ndarray, pb: np.ndarray) -> float:
    """The largest change between two sequences of landing peaks, landing by landing (those
    resolved in both), relative to the larger peak of the two [-]; 0 where none is."""
    k = min(pa.size, pb.size)
    both = np.isfinite(pa[:k]) & np.isfinite(pb[:k])
    if not both.any():
        return 0.0
    pa, pb = pa[:k][both], pb[:k][both]
    return float(np.max(np.abs(pa - pb)) / max(pb.max(), pa.max()))


def landing_peaks(solution, t_out: np.ndarray, until: float, j: int) -> np.ndarray:
    """The peak contact force [N] of each contact interval of bearing column j of a vertical
    solution that starts before `until` [s], in order (the first, from rest, included),
    its intervals from that bearing's own events (`span_peaks`)."""
    support = solution.supports[j]
    spans, start = [], 0.0
    for e in solution.events:
        if e.support != support:
            continue
        if e.kind == "separation" and start is not None:
            spans.append((start, e.time))
            start = None
        elif e.kind == "recontact":
            start = e.time
    if start is not None:
        spans.append((start, float(t_out[-1])))
    return span_peaks(solution.contact_force[:, j], spans, t_out, until)


def landing_change(a, b, t_out: np.ndarray, until: float) -> float:
    """The largest change of a landing's peak contact force between two vertical solutions,
    bearing by bearing and landing by landing up to `until` [s] (`peaks_change`): one
    landing too weak and another too strong would leave the overall peak the same, so each
    is compared with its own."""
    return max(peaks_change(landing_peaks(a, t_out, until, j), landing_peaks(b, t_out, until, j))
               for j in range(a.contact_force.shape[1]))


def _agreement(a, b, t_out: np.ndarray, tolerance: float) -> tuple[bool, float]:
    """Whether two vertical solutions agree bearing by bearing over the whole history: the
    same separations at each (the first within an output step), every event matched one to
    one within an output step to the end (`events_horizon`: a late landing that more modes
    move by more than a step is not resolved, though the counts agree), each one's peak
    contact force and every landing's (`landing_change`) within `tolerance`; and the
    largest relative change of those peaks [-]."""
    k = a.contact_force.shape[1]
    dt, end = float(t_out[1] - t_out[0]), float(t_out[-1])
    same = all(same_separations(*[[e.time for e in s.events if e.kind == "separation"
                                   and e.support == a.supports[j]] for s in (a, b)], dt)
               for j in range(k))
    horizon = events_horizon(a.events, b.events, dt, end)
    change = max(float(np.max(np.abs(b.contact_force.max(axis=0)
                                     / a.contact_force.max(axis=0) - 1.0))),
                 landing_change(a, b, t_out, horizon))
    return same and horizon >= end - 0.5 * dt and change <= tolerance, change


def _to_horizon(bridge, motion, opts, zeta: float, first: tuple, second: tuple,
                t_out: np.ndarray, limits: dict) -> dict:
    """Whether n and 2n modes (`first`, `second`: (modes, solution)) agree up to their own
    agreement horizon, where their whole-history counts differ, bearing by bearing. A
    bouncing girder's landings are chaotic, so what more modes must not change is the part
    of the history that is predictable at all: their events match one to one (every
    bearing's, `events_horizon`) at least as far as the n-mode solution matches itself
    under the input scaled by 1 + PERTURBATION, past at least one landing, and each
    bearing's peak contact force up to there is within the tolerance. The forces are
    compared up to the agreement horizon or, where they part there, up to where the
    solution parts from itself, if that comes first: a landing the solution cannot predict
    under a change of the input's last digits is not one more modes must reproduce (under
    one BLAS kernel the landing at the horizon matched in time and differed by 4 % in
    force). Returns the verdict's fields with "agree" (NaN predictability where no landing
    comes before the horizon)."""
    (n, a), (richer, b) = first, second
    dt, end = float(t_out[1] - t_out[0]), float(t_out[-1])
    horizon = events_horizon(a.events, b.events, dt, end)
    compared, change = horizon, _change_to(a, b, t_out, horizon)
    predictable = float("nan")
    if any(e.kind == "recontact" and e.time < horizon for e in a.events):
        # the verdict asks only whether the solution parts from itself by the horizon, so
        # the perturbed twin runs to just past it (a mismatch its end makes comes later)
        grid = t_out[t_out <= min(end, horizon + 3.0 * dt) + 0.5 * dt]
        twin = solve_vertical(bridge, motion.scaled(1.0 + limits["PERTURBATION"]), n, zeta,
                              opts.switching, grid, energies=False)
        predictable = events_horizon([e for e in a.events if e.time <= grid[-1]],
                                     twin.events, dt, float(grid[-1]))
        if change > limits["MODAL_TOLERANCE"] and predictable < horizon:
            compared, change = predictable, _change_to(a, b, t_out, predictable)
    landed = any(e.kind == "recontact" and e.time < compared for e in a.events)
    agree = bool(landed and change <= limits["MODAL_TOLERANCE"]
                 and horizon >= predictable - dt)
    to = "" if compared == horizon else f" to {compared:.3f} s"
    return {"agree": agree, "contact_force_change": change, "horizon_s": horizon,
            "predictability_s": predictable,
            "reason": (f"{n} modes per state resolve the landings up to {horizon:.3f} s of "
                       f"{end:g} s: {richer} give the same events at every bearing to there "
                       f"and every landing's peak contact force{to} within "
                       f"{100 * change:.2f} %; the solution parts from itself under a "
                       f"{limits['PERTURBATION']:g} input change at {predictable:.3f} s, so "
                       "beyond it the bounce sequence is chaotic, not under-resolved")}


def _change_to(a, b, t_out: np.ndarray, until: float) -> float:
    """The largest relative change [-] between two vertical solutions of each bearing's
    peak contact force over t <= `until` [s] and of every landing's (`landing_change`)."""
    upto = t_out <= until + 0.5 * float(t_out[1] - t_out[0])
    return max(float(np.max(np.abs(b.contact_force[upto].max(axis=0)
                                   / a.contact_force[upto].max(axis=0) - 1.0))),
               landing_change(a, b, t_out, until))


def _parted(found: dict, perturbation: float) -> str:
    """How n and 2n modes differ where `_to_horizon` found them not to agree, for a
    refusal's message."""
    return (f"their events part at {found['horizon_s']:.3f} s, each bearing's peak contact "
            f"force up to there {100 * found['contact_force_change']:.2f} % apart"
            + ("" if np.isnan(found["predictability_s"]) else
               f", before the solution parts from itself under a {perturbation:g} input "
               f"change (not before {found['predictability_s']:.3f} s)"))


def resolve_vertical(bridge, motion, opts, t_out: np.ndarray, limits: dict):
    """The vertical response with modes enough to resolve its landings at every bearing,
    and the verdict (module docstring); `limits` `analytic.solver`'s MODAL_TOLERANCE,
    MAX_MODES, CONTACT_MARGIN and PERTURBATION by name. Returns (solution, `meta["converged"]`)."""
    MODAL_TOLERANCE, MAX_MODES = limits["MODAL_TOLERANCE"], limits["MAX_MODES"]
    CONTACT_MARGIN = limits["CONTACT_MARGIN"]
    zeta = bridge.vertical_damping_ratio if opts.damping == "modal" else 0.0
    n = opts.n_modes
    solution = solve_vertical(bridge, motion, n, zeta, opts.switching, t_out)
    check_static_forces(solution.static_force, opts.switching, bridge)
    if opts.switching == "none" or not opts.modal_check:
        why = ("linear vertical model (no landings)" if opts.switching == "none"
               else "not checked (modal_check=False)")
        return solution, {"verdict": None, "vertical_modes": n, "reason": why}
    margin = float(np.min(solution.contact_force.min(axis=0) / solution.static_force))
    if not solution.events and margin >= CONTACT_MARGIN:
        return solution, {"verdict": None, "vertical_modes": n, "reason": (
            f"not needed: no landings (every bearing stays in contact with at least "
            f"{100 * margin:.0f} % of its static force)")}
    change, parted = float("nan"), ""
    while True:
        richer = min(2 * n, MAX_MODES)
        if richer == n:
            raise ResolutionError(
                f"the landings on the bearings are not resolved with up to {MAX_MODES} modes "
                f"per state (analytic.solver.MAX_MODES): the last two refinements' separations "
                f"differ at some bearing, or a bearing's peak contact force by "
                f"{100 * change:.1f} % (tolerance {100 * MODAL_TOLERANCE:g} %), also up to "
                "their agreement horizon: shorten the motion, or modal_check=False to accept "
                "it unchecked")
        try:
            check = solve_vertical(bridge, motion, richer, zeta, opts.switching, t_out,
                                   energies=False)
        except ArithmeticError as err:
            moved = parted or f"a peak contact force changes by {100 * change:.1f} %"
            raise ResolutionError(
                f"the landings on the bearings are not resolved with {n} modes per state "
                f"(with twice as many {moved}), and the multi-span trial space with "
                f"{richer} modes per state does not hold its defining relations ({err}); "
                "shorten the motion, or modal_check=False to accept it unchecked") from None
        agree, change = _agreement(solution, check, t_out, MODAL_TOLERANCE)
        if agree:
            separations = sum(e.kind == "separation" for e in check.events)
            return solution, {
                "verdict": True, "vertical_modes": n, "check_modes": richer,
                "contact_force_change": change,
                "reason": f"{n} modes per state resolve the landings: {richer} give the same "
                          f"{separations} separations bearing by bearing and every landing's "
                          f"peak contact force within {100 * change:.2f} %"}
        found = _to_horizon(bridge, motion, opts, zeta, (n, solution), (richer, check), t_out,
                            limits)
        if found.pop("agree"):
            return solution, {"verdict": True, "vertical_modes": n, "check_modes": richer,
                              **found}
        parted = _parted(found, limits["PERTURBATION"])
        # the richer solution becomes the response: observed again with its energies, on
        # its own switches (the same solution to the last bit)
        n, solution = richer, solve_vertical(bridge, motion, richer, zeta, opts.switching,
                                             t_out, check.replay)


def _columns(vertical, horizontal: dict, coupled: np.ndarray) -> dict[str, np.ndarray]:
    """The response's quantities, each (times, k)."""
    return {**{name: horizontal[name] for name in HORIZONTAL},
            "girder_z": vertical.girder_z, "pier_top_z": vertical.pier_top_z,
            "contact_force": vertical.contact_force,
            "state": np.where(vertical.in_contact, "contact", "separated").astype(object),
            "coupling": np.where(coupled, "coupled", "decoupled").astype(object)}


def _locate(bridge, motion, opts, n: int, t_out: np.ndarray, columns: dict, vertical,
            horizontal):
    """Each support's located peaks of the `analytic.peaks.LOCATED` quantities: the
    candidate windows per support, one refined grid for them all and the same solution
    (`vertical`, `horizontal`) observed on it from its state intervals' starts
    (`analytic.switched_kernel.observe`: nothing is scanned for or prepared again)."""
    k = columns["girder_y"].shape[1]
    windows = []
    for j in range(k):
        at = {name: (columns[name][:, j] if name != "bearing_y" else
                     columns["girder_y"][:, j] - columns["pier_top_y"][:, j])
              for name in peaks.LOCATED}
        intervals = [(t0, t1, "contact" if state[j] else "separated")
                     for t0, t1, state in vertical.intervals]
        windows.append(peaks.windows(t_out, at, intervals))
    grid = peaks.refined_grid(t_out, {f"{j} {name}": spans for j, w in enumerate(windows)
                                      for name, spans in w.items()})
    zeta = bridge.vertical_damping_ratio if opts.damping == "modal" else 0.0
    fine_vertical = solve_vertical(bridge, motion, n, zeta, opts.switching, grid,
                                   vertical.replay, energies=False)
    fine = solve_horizontal(bridge, motion, opts.n_modes, opts.damping, opts.shear_keys,
                            opts.switching, vertical.intervals, grid, horizontal.replay,
                            snapshots=False, energies=False)
    fine = _columns(fine_vertical, fine.out, fine.coupled)
    fine["bearing_y"] = fine["girder_y"] - fine["pier_top_y"]
    return {name: [peaks.located(grid, fine[name][:, j], windows[j][name]) for j in range(k)]
            for name in peaks.LOCATED}


def solve(bridge, motion, opts, dt: float, limits: dict):
    """The response (`bridge.Response`) of `bridge` to `motion` with `opts`
    (`analytic.solver.Options`) on the output step `dt` [s], the modal check's `limits` as
    `resolve_vertical` takes them."""
    start = _time.perf_counter()
    t_out = output_times(motion.t_end, dt)
    vertical, converged = resolve_vertical(bridge, motion, opts, t_out, limits)
    horizontal = solve_horizontal(bridge, motion, opts.n_modes, opts.damping, opts.shear_keys,
                                  opts.switching, vertical.intervals, t_out)
    columns = _columns(vertical, horizontal.out, horizontal.coupled)
    located = _locate(bridge, motion, opts, converged["vertical_modes"], t_out, columns,
                      vertical, horizontal)
    return assemble_response(
        "analytic", bridge, motion, opts, dt, t_out, columns,
        vertical.events + horizontal.events,
        vertical.static_force, peaks=located, converged=converged,
        totals={"horizontal_energy": horizontal.out["energy"],
                "vertical_energy": vertical.energy,
                "vertical_damping_power": vertical.damping_power},
        bearing_dashpot_N_s_per_m=(bearing_dashpots(bridge).tolist()
                                   if opts.damping == "dashpot" else None),
        contact_intervals=[(float(a), float(b), list(s)) for a, b, s in vertical.intervals],
        horizontal_switches=horizontal.switches,
        backend={"vertical": vertical.backend, "horizontal": horizontal.backend},
        wall_time_s=_time.perf_counter() - start)


