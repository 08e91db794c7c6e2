"""The solver contract: what every solver of the workbench takes and returns.

Modelled on scipy's `integrate._ivp` (one `OdeSolver` base contract, a `METHODS` registry,
one `OdeResult`): a solver is a `Solver` descriptor — a name, its options class (a subclass
of `SolverOptions`, validated on construction), its `solve(bridge, motion, **options)` and
its resolution limit — and every `solve` returns a `bridge.Response` built by
`assemble_response`. The registry of the shipped solvers is `compare.run.solvers`; a new solver
plugs in by giving its package a `SOLVER` descriptor and naming it there.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from . import checks
from .capacity import pier_demands
from .events import Event
from .columns import ABUTMENT_COLUMNS, Layout
from .response import COLUMNS, Response

#: Switching policies of the horizontal bearing (see `SolverOptions.switching`).
SWITCHING = ("none", "paper", "full")
#: Horizontal damping models (see `SolverOptions.damping`).
DAMPING = ("modal", "dashpot", "none")


@dataclass(frozen=True)
class SolverOptions:
    """The options every solver takes, with one meaning (validated on construction).

    switching : {"full", "paper", "none"}
        How the horizontal coupling follows the vertical contact. "full" (the default):
        every separation decouples the bearing horizontally and every re-contact re-engages
        it, unstrained at the landing position (an unbonded bearing). It is the default
        because it is the only policy consistent with the vertical model, in which the girder
        always lands back on the bearing (Eq 1). "paper": after the first separation t_1
        (Eq 2) the system stays separated horizontally (the paper's §2.4 assumption).
        "none": the linear model, a bilateral vertical spring (N may become negative) and
        the horizontal bearing engaged throughout.
    damping : {"modal", "dashpot", "none"}
        Horizontal damping. "modal": zeta 2 omega_k on every mode of the current state
        (the paper's Eq 15). "dashpot": a bearing dashpot c_h = 2 zeta K_h / omega_1 (the
        solver's own first contact-state frequency), active only while the bearing is
        engaged. "none": undamped.
    dt : float or None
        Output time step [s]; None for the solver's `default_step` (the motion's step,
        refined for a stiff bridge). A step coarser than the solver's limit is refused.
    shear_keys : bool
        Model the shear-key collisions (Eq 34): cushions of stiffness K_p at gap d on both
        sides. Off by default, so that the Table 1 comparison isolates the bearing.
    """

    switching: str = "full"
    damping: str = "modal"
    dt: float | None = None
    shear_keys: bool = False

    def __post_init__(self) -> None:
        owner = type(self).__name__
        checks.choice(owner, "switching", self.switching, SWITCHING)
        checks.choice(owner, "damping", self.damping, DAMPING)
        if self.dt is not None:
            object.__setattr__(self, "dt", checks.positive(owner, "dt", self.dt, "s"))
        checks.flag(owner, "shear_keys", self.shear_keys)

    @classmethod
    def from_keywords(cls, options: dict[str, Any]):
        """`cls(**options)`, an unknown keyword refused with the known ones listed."""
        known = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(options) - set(known))
        if unknown:
            raise ValueError(f"unknown option(s) {unknown} of {cls.__module__}.{cls.__name__}; "
                             f"known: {known}")
        return cls(**options)


def events_horizon(ea: list[Event], eb: list[Event], tolerance: float, end: float) -> float:
    """The time [s] up to which two event sequences match one to one: the same kind and
    side in the same order, each start within `tolerance` [s]. It is the time of the first
    event that breaks the match (the earlier of the pair, or the unmatched extra one), and
    `end` [s] if nothing does. On a multi-span bridge each support's events (its bearing's
    and its keys') are matched on their own and the horizon is the earliest support's: two
    bearings switching within `tolerance` of each other in either order still match.

    A bouncing girder's landings are a chaotic sequence: a timing error grows from bounce to
    bounce until two sequences part, so counts over a whole record are not a fair test of
    two solutions; their events are comparable up to this horizon.
    """
    supports = {e.support for e in (*ea, *eb)}
    if len(supports) > 1:
        return min(_sequence_horizon([e for e in ea if e.support == j],
                                     [e for e in eb if e.support == j], tolerance, end)
                   for j in supports)
    return _sequence_horizon(ea, eb, tolerance, end)


def _sequence_horizon(ea: list[Event], eb: list[Event], tolerance: float, end: float
                      ) -> float:
    """`events_horizon` of one support's two sequences."""
    for x, y in zip(ea, eb):
        if x.label != y.label or abs(x.time - y.time) > tolerance:
            return float(min(x.time, y.time))
    if len(ea) != len(eb):
        return float((ea if len(ea) > len(eb) else eb)[min(len(ea), len(eb))].time)
    return float(end)


def same_separations(ta: list[float], tb: list[float], dt: float) -> bool:
    """Whether two runs' separation times [s] agree as a refinement check asks: the same
    number, the first within `dt` [s] (both solvers' own checks use it)."""
    return len(ta) == len(tb) and (not ta or abs(ta[0] - tb[0]) <= dt)


@dataclass(frozen=True)
class Solver:
    """A solver of the workbench behind the one call shape.

    name : its registry name ("analytic", "opensees")
    options : its options class, a `SolverOptions` subclass
    solve : solve(bridge, motion, **options) -> bridge.Response
    default_step : default_step(bridge, motion, options) -> the output step [s] used when
        `dt` is not given (`compare.run.cases.paired` puts solvers on one grid with it)
    cost : cost(bridge, motion, options) -> a relative estimate of the run's work [-], for
        scheduling only: runners start the costliest first, so that no long run is left
        to finish alone on one core (None: the motion's duration)
    """

    name: str
    options: type
    solve: Callable[..., Response]
    default_step: Callable[..., float]
    cost: Callable[..., float] | None = None

    def estimate(self, bridge, motion, options) -> float:
        """`cost`, or the motion's duration [s] without one."""
        return self.cost(bridge, motion, options) if self.cost else float(motion.t_end)


class ResolutionError(ValueError):
    """The solver's discretisation cannot resolve the physics asked for, even refined to its
    stated limit; the message names the limit and what would lift it."""


class OutsideModelError(ResolutionError):
    """The motion takes the bridge into a state the model cannot represent (a girder on
    abutment bearings tipping or in flight whose rigid-body motions the trial space does
    not hold to round-off); the message names the state and where it was reached."""


def check_problem(bridge, motion, options: SolverOptions) -> None:
    """What every solver refuses before it starts: arguments of the wrong type (named, not
    an AttributeError from inside), and a problem the model does not define.

    With no dead load (gravity = 0) a compression-only bearing carries zero force at rest,
    so the girder lifts at the first upward ground motion from t = 0, and where it first
    separates depends only on round-off and on each solver's own tolerance: refused, unless
    the bearing is bilateral (switching="none")."""
    from .motion import GroundMotion
    from .parameters import Bridge
    if not isinstance(bridge, Bridge):
        raise TypeError(f"solve(bridge, motion, **options): bridge must be a bridge.Bridge, got "
                        f"{type(bridge).__name__}")
    if not isinstance(motion, GroundMotion):
        raise TypeError(f"solve(bridge, motion, **options): motion must be a "
                        f"bridge.GroundMotion, got {type(motion).__name__}")
    if bridge.gravity == 0.0 and options.switching != "none":
        raise ValueError("Bridge.gravity = 0 with a compression-only bearing (switching="
                         f"{options.switching!r}): with no dead load the girder rests on the "
                         "bearing at zero force and lifts at the first upward motion, an "
                         "instant set by round-off; give gravity > 0, or switching='none' for "
                         "a bilateral bearing")
    if bridge.vertical_damping_ratio > 0.0 and options.damping != "modal":
        raise ValueError(f"Bridge.vertical_damping_ratio = {bridge.vertical_damping_ratio:g} "
                         "is modal damping of the vertical modes: it needs damping='modal', "
                         f"got damping={options.damping!r} (set the ratio to 0 to run it)")


def check_static_forces(forces, switching: str, bridge) -> None:
    """Each compression-only bearing must carry a compression at rest (docs/model.md §4:
    N_0 > 0), else the solver would start from a state the model does not define:
    `forces` [N] of `bridge`'s bearings from the solver's own statics
    (`Bridge.bearing_supports`' order: the interior supports', then the abutments' 0 and
    N), each named by its own support and its own cause. On the paper's bridge the force
    is the closed form's (`bridge.capacity.static_bearing_force`) to round-off."""
    if switching == "none":
        return
    ends = {0: "the left abutment (support 0)",
            bridge.n_spans: f"the right abutment (support {bridge.n_spans})"}
    tension = [(s, f) for s, f in zip(bridge.bearing_supports, forces) if f <= 0.0]
    piers = [(s, f) for s, f in tension if s not in ends]
    lifted = [(s, f) for s, f in tension if s in ends]
    parts = []
    if piers:
        parts.append(
            f"at interior support(s) {', '.join(str(s) for s, _ in piers)} "
            f"({', '.join(f'{f / 1e3:.4g} kN' for _, f in piers)}): there the pier shortens "
            "under its cap and its own weight more than the girder sags onto it")
    if lifted:
        parts.append(
            f"at {' and '.join(ends[s] for s, _ in lifted)} "
            f"({', '.join(f'{f / 1e3:.4g} kN' for _, f in lifted)}): there the girder end "
            "would lift off its bearing, the next span's weight tipping the end span up "
            "about the pier")
    if parts:
        raise ValueError(
            "the static bearing force is not compression " + "; and ".join(parts) + "; a "
            "compression-only bearing must carry the dead load at rest: change the spans or "
            "piers, or switching='none' for bilateral bearings")


def vertical_zeta(bridge, options: SolverOptions) -> float:
    """The damping ratio of the vertical modes a solver applies [-]: the bridge's with
    damping="modal", none otherwise (`check_problem` refuses a non-zero ratio there)."""
    return bridge.vertical_damping_ratio if options.damping == "modal" else 0.0


#: the per-support columns that are demands on a pier, and the capacity each is divided by
DEMANDS = (("dcr_moment", "pier_base_moment", "moment_capacity_N_m"),
           ("dcr_shear_key", "shear_key_force", "shear_key_capacity_N"))


def assemble_response(solver: str, bridge, motion, options: SolverOptions, dt: float,
                      time: np.ndarray, columns: dict[str, np.ndarray], events: list[Event],
                      static_force: np.ndarray, peaks: dict | None = None,
                      totals: dict | None = None, **meta) -> Response:
    """The `Response` of one run of any bridge, the same for every solver.

    `columns` are by quantity, each (times, k): one column per bearing in
    `Bridge.bearing_supports`' order (the interior supports left to right, then the
    abutments' on bearings; "state" and "coupling" too). They are named along the bridge's
    declared layout (`bridge.columns.Layout.of`: `girder_y_2` at a pier, `girder_y` on the
    paper's one bearing, `abutment_girder_y_0` at an abutment), with each pier's bearing
    deformation and demand-capacity ratios (Eq 30, 33; `bridge.capacity.pier_demands`, its
    bearing's `static_force` [N] setting its static axial load) derived the same way for
    every solver; `peaks`, per quantity a list of the supports' located peaks, likewise;
    the capacities and static forces in meta as lists, support by support. `totals` are the
    whole bridge's columns, each (times,), kept under their names (the energies). The meta
    every response carries (solver, options, bridge, motion, events in time order, layout)
    is followed by the solver's own `meta`."""
    layout = Layout.of(bridge)
    k = bridge.n_spans - 1
    columns = dict(columns, bearing_y=columns["girder_y"] - columns["pier_top_y"])
    flat, located, capacities = {}, {}, {}
    for j in range(k):
        dcr, capacity = pier_demands(bridge.pier(j + 1), bridge.gravity, float(static_force[j]),
                                     columns["pier_base_moment"][:, j],
                                     columns["shear_key_force"][:, j],
                                     columns["contact_force"][:, j])
        for name in COLUMNS:
            flat[layout.column(name, j + 1)] = (dcr[name][:] if name in dcr
                                                else columns[name][:, j])
        for name, value in capacity.items():
            capacities.setdefault(name, []).append(value)
        for name, found in (peaks or {}).items():
            located[layout.column(name, j + 1)] = found[j]
        for ratio, demand, limit in DEMANDS:
            if layout.column(demand, j + 1) in located:
                found = located[layout.column(demand, j + 1)]
                located[layout.column(ratio, j + 1)] = {
                    "times": list(found["times"]),
                    "values": [abs(v) / capacity[limit] for v in found["values"]]}
    # the bearings under the girder ends follow the piers' (`Bridge.bearing_supports`)
    for j, support in enumerate(bridge.bearing_supports[k:], start=k):
        for name in ABUTMENT_COLUMNS:
            flat[layout.column(name, support)] = columns[name][:, j]
        for name, found in (peaks or {}).items():
            if name in ABUTMENT_COLUMNS:
                located[layout.column(name, support)] = found[j]
    head = {"solver": solver, "options": {**dataclasses.asdict(options), "dt": dt},
            "bridge": bridge.to_dict(), "motion": motion.describe(),
            "events": sorted(events, key=lambda ev: ev.time), "supports": k,
            "layout": layout.as_meta(),
            "static_contact_force_N": [float(f) for f in static_force[:k]]}
    if bridge.abutment_bearings:
        head["static_abutment_force_N"] = [float(f) for f in static_force[k:]]
    if peaks:
        head["peaks"] = located
    return Response.from_arrays(time, {**head, **meta, **capacities}, **flat,
                                **(totals or {}))
