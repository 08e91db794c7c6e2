"""The OpenSees model of a multi-span bridge stepped through a ground motion, each bearing
switched on its own (`fem.stepping` for k bearings), so that the analytic solver's
`analytic.vertical` and `analytic.horizontal` have their
finite-element counterpart.

The model is the one `fem.model.build` generates for any number of spans. Each bearing's
vertical gap g_j = w_girder - u_pier_top over its support is watched as the two-span
stepper watches its one: the crossing predicted inside the step from g, g' and g'', the
step cut there and that bearing's K_z switched through its own parameter. Its horizontal
spring follows its own vertical state by the switching policy ("full": coupled while in
contact, re-engaged unstrained at the landing; "paper": decoupled at its first separation
for good); each pier's shear keys impact and release where |b_j| reaches d_j. The analysis
step resolves the stiffest bearing's contact period (`fem.eigen.contact_period`) and each
landing is followed on sub-steps, as in `fem.solve`; the horizontal modes of each state are
damped with zeta and the vertical ones with `Bridge.vertical_damping_ratio` (modal damping,
re-applied at every switch of a bearing, whose state changes the modes), as the two-span
stepper does.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import openseespy.opensees as ops

from bridge.events import Event
from bridge.peaks import candidate_peaks
from bridge.timegrid import output_times

from .eigen import contact_period, modes as fe_modes
from .model import Mesh, \
    apply_gravity, build
from .excitation import ground_series, inertia_loads
from .stepping import STEPS_PER_CONTACT_PERIOD, Stepper

#: the columns of a multi-span run, each (times, k): one per interior support
COLUMNS = ("girder_y", "pier_top_y", "girder_z", "pier_top_z", "contact_force",
           "pier_base_moment", "bearing_force_y", "shear_key_force")


@dataclass
class MultiStepper(Stepper):
    """`Stepper` with a vertical state, a horizontal coupling and shear keys per bearing
    (`states`, `couplings`, `keys`: left to right) and each bearing's dashpot [N s/m]
    (`dashpots`, `Bridge.bearing_supports`' order; none by default)."""

    dashpots: list = field(default_factory=list)
    states: list = field(default_factory=list)
    couplings: list = field(default_factory=list)
    keys: list = field(default_factory=list)

    def __post_init__(self) -> None:
        k = len(self.model.bearings)
        self.states, self.couplings = ["contact"] * k, [True] * k
        self.keys = [{+1: False, -1: False} for _ in range(k)]
        self.supports = self.bridge.bearing_supports
        piers = [self.bridge.pier(j) for j in range(self.bridge.n_spans - 1)]
        ends = ([self.bridge.abutment(side) for side in (0, 1)]
                if self.bridge.abutment_bearings else [])
        self.kh = [p.bearing_kh for p in piers] + [kh for kh, _ in ends]
        self.kz = [p.bearing_kz for p in piers] + [kz for _, kz in ends]
        self.dashpots = list(self.dashpots) or [0.0] * k

    def relative_at(self, j: int, dof: int) -> tuple[float, float, float]:
        """Bearing j's girder minus pier top (the ground under an abutment's) in `dof`
        (2 = y, 3 = z) [m] and its rates."""
        at = self.model.bearings[j]
        top, over = at.pier_nodes[-1], at.girder_node
        return (ops.nodeDisp(over, dof) - ops.nodeDisp(top, dof),
                ops.nodeVel(over, dof) - ops.nodeVel(top, dof),
                ops.nodeAccel(over, dof) - ops.nodeAccel(top, dof))

    def _switch_functions(self):
        out = []
        # a friction bearing opens and closes by itself (`_follow_friction_bearing`)
        watched = self.switching != "none" and self.model.bearing_kind != "friction"
        for j, state in enumerate(self.states):
            if watched:
                out.append((f"vertical {j}", *self.relative_at(j, 3), state == "contact"))
            if self.model.bearings[j].shear_keys:
                b, v, a = self.relative_at(j, 2)
                d = self.bridge.pier(j).shear_key_gap
                for side in (+1, -1):
                    out.append((f"key {j} {side:+d}", side * b - d, side * v, side * a,
                                not self.keys[j][side]))
        return out

    def _crossed(self, name: str, value: float) -> bool:
        what, j, *side = name.split()
        if what == "vertical":
            return value >= 0.0 if self.states[int(j)] == "contact" else value <= 0.0
        engaged = self.keys[int(j)][int(side[0])]
        return value <= 0.0 if engaged else value >= 0.0

    def _switch(self, name: str, t: float, late: bool) -> None:
        what, j, *side = name.split()
        j = int(j)
        parameter = self.model.bearings[j].parameters
        if what == "key":
            side = int(side[0])
            engage = not self.keys[j][side]
            ops.updateParameter(parameter[f"key_E{side:+d}"],
                                self.bridge.pier(j).shear_key_kp if engage else 0.0)
            self.keys[j][side] = engage
            self.events.append(Event("impact" if engage else "release", t, side=side,
                                     late=late, support=self.supports[j]))
            self._dirty = True
            return
        state = "separated" if self.states[j] == "contact" else "contact"
        ops.updateParameter(parameter["kz_E"], self.kz[j] if state == "contact" else 0.0)
        self.states[j] = state
        if state == "contact":
            self._refined_until = t + self.landing_window
        self.events.append(Event("separation" if state == "separated" else "recontact", t,
                                 late=late, support=self.supports[j]))
        want = self.couplings[j]
        if self.switching == "full":
            want = state == "contact"
        elif self.switching == "paper" and state == "separated":
            want = False
        if want != self.couplings[j]:
            self._couple(j, want)               # re-applies the modal damping
        elif self.vertical_zeta and self.modal_zeta is not None:
            self.apply_modal_damping()          # the vertical modes changed with the state
        self._dirty = True

    def _couple(self, j: int, coupled: bool) -> None:
        """Bearing j's horizontal spring engaged (unstrained at its current deformation)
        or let go; the modes of the new state damped."""
        parameter = self.model.bearings[j].parameters
        if coupled:
            ops.updateParameter(parameter["kh_eps"], -self.relative_at(j, 2)[0])
            ops.updateParameter(parameter["kh_E"], self.kh[j])
            ops.updateParameter(parameter["kh_eta"], self.dashpots[j])
        else:
            ops.updateParameter(parameter["kh_E"], 0.0)
            ops.updateParameter(parameter["kh_eta"], 0.0)
        self.couplings[j] = coupled
        self.apply_modal_damping()

    def _follow_friction_bearing(self, t: float) -> None:
        """Each friction bearing opens and closes by itself: its state (and its horizontal
        coupling, which its friction gives) recorded at step ends, as the two-span
        stepper's."""
        for j, s in enumerate(self.model.bearings):
            state = "contact" if -ops.eleResponse(s.bearing, "basicForce")[0] > 0.0 \
                else "separated"
            if state != self.states[j]:
                self.states[j], self.couplings[j] = state, state == "contact"
                # located at the step's end, which the late flag says
                self.events.append(Event("separation" if state == "separated" else
                                         "recontact", t, late=True, support=self.supports[j]))

    def sample(self) -> dict[str, np.ndarray]:
        """Every column's value now, one per bearing (an abutment's pier top is the
        ground, its base moment and key force 0)."""
        out = {name: np.zeros(len(self.model.bearings)) for name in COLUMNS}
        # a zeroLength's basic forces are (y, z); a flatSliderBearing's (axial, shear)
        axial, shear = (0, 1) if self.model.bearing_kind == "friction" else (1, 0)
        for j, s in enumerate(self.model.bearings):
            over, top = ops.nodeDisp(s.girder_node), ops.nodeDisp(s.pier_nodes[-1])
            force = ops.eleResponse(s.bearing, "basicForce")
            out["girder_y"][j], out["pier_top_y"][j] = over[1], top[1]
            out["girder_z"][j], out["pier_top_z"][j] = over[2], top[2]
            out["contact_force"][j] = -force[axial]
            out["bearing_force_y"][j] = force[shear]
            # global end forces of the base element at its base node: Mx bends the pier in
            # the Y-Z plane, positive as E_c I_c y''(0) (as fem.stepping.run_transient)
            if s.pier_elements:
                out["pier_base_moment"][j] = ops.eleResponse(s.pier_elements[0], "force")[3]
            out["shear_key_force"][j] = sum(abs(ops.eleResponse(tag, "basicForce")[0])
                                            for tag in s.shear_keys.values())
        return out


@dataclass
class FEMultiResult:
    """The OpenSees response on the output grid: `columns` by name (`COLUMNS`), each
    (times, k), column j the interior support j + 1 (vertical displacements from the static
    equilibrium) [m, N, N m]; in_contact, coupled (times, k); events (`Event.support`
    names the bearing); static_force (k,) [N]; analysis_step_s; the stepper's counts;
    peaks: per column and bearing deformation, each support's record-setting extremes over
    every analysis step (`bridge.peaks.candidate_peaks`); dashpots: each bearing's [N s/m]
    (empty without the dashpot)."""

    columns: dict
    in_contact: np.ndarray
    coupled: np.ndarray
    events: list
    static_force: np.ndarray
    analysis_step_s: float
    stepping: dict
    peaks: dict = field(default_factory=dict)
    dashpots: list = field(default_factory=list)


def bearing_dashpots(bridge, mesh: Mesh) -> list[float]:
    """Each bearing's dashpot c_h,j = 2 zeta K_h,j / omega_1 [N s/m] (`Bridge.bearing_supports`'
    order), omega_1 this model's first excited horizontal frequency with every bearing
    engaged: the analytic solver's definition (`analytic.horizontal.bearing_dashpots`)
    and the two-span `fem.solver.bearing_dashpot`, bearing by bearing."""
    omega1 = float(fe_modes(bridge, "horizontal", "contact", 1, mesh).omega[0])
    ops.wipe()
    piers = [bridge.pier(j).bearing_kh for j in range(bridge.n_spans - 1)]
    ends = [bridge.abutment(side)[0] for side in (0, 1)] if bridge.abutment_bearings else []
    return [2.0 * bridge.bearing_damping_ratio * kh / omega1 for kh in piers + ends]


def analysis_step(bridge, mesh: Mesh, max_step: float) -> tuple[float, float]:
    """The analysis step [s]: `max_step`, or less so that the stiffest bearing's contact
    period (the shortest of the bearings', the abutments' too) has `STEPS_PER_CONTACT_PERIOD` steps; and that
    period [s]."""
    period = min(contact_period(bridge, mesh, j) for j in range(len(bridge.bearing_supports)))
    return min(max_step, period / STEPS_PER_CONTACT_PERIOD), period


def substeps_of(dt: float, step: float) -> int:
    """Analysis steps per output step `dt` [s], each at most `step` [s]."""
    return max(1, math.ceil(dt / step - 1e-9))


def solve(bridge, motion, dt: float, mesh: Mesh = Mesh(), switching: str = "full",
          shear_keys: bool = False, max_step: float = 2.5e-4, landing_substeps: int = 2,
          landing_periods: float = 4.0, modal_count: int = 40, damping: str = "modal",
          bearing: str = "switched", friction: float = 10.0) -> FEMultiResult:
    """The response of the OpenSees model of the multi-span `bridge` to `motion` from the
    static equilibrium under gravity, on the output grid of step `dt` [s]. Each landing
    is followed for `landing_periods` contact periods on `landing_substeps` sub-steps;
    with damping "modal" `modal_count` modes are damped (the vertical ones with the
    bridge's `vertical_damping_ratio`), with "dashpot" each bearing has its dashpot
    (`bearing_dashpots`), with "none" none; `bearing` "friction" puts a flatSliderBearing
    of Coulomb coefficient `friction` on every pier (`fem.solver.Options`)."""
    if bearing == "friction" and bridge.abutment_bearings:
        raise ValueError("bearing='friction' is modelled on the piers' bearings; the abutment "
                         "bearings (abutment_bearing_kh, _kz) are switched springs: take "
                         "bearing='switched', or pinned abutments")
    step, period = analysis_step(bridge, mesh, max_step)
    substeps = substeps_of(dt, step)
    t_out = output_times(motion.t_end, dt)
    loads = inertia_loads(bridge, mesh)
    dashpots = bearing_dashpots(bridge, mesh) if damping == "dashpot" else []
    model = build(bridge, mesh, shear_keys=shear_keys, dashpot=dashpots or 0.0,
                  bearing_kind=bearing, friction=friction)
    try:
        apply_gravity(bridge, model)
        zeta = bridge.bearing_damping_ratio if damping == "modal" else None
        stepper = MultiStepper(bridge, model, switching, zeta, 0.0,
                               modal_count, dashpots=dashpots,
                               landing_substeps=landing_substeps,
                               landing_window=landing_periods * period,
                               vertical_zeta=bridge.vertical_damping_ratio if zeta is not None
                               else 0.0)
        stepper.apply_modal_damping()
        static = stepper.sample()
        ground_series(motion, output_times(motion.t_end, dt / (substeps * landing_substeps)),
                      loads)
        columns, contact, coupled, located = _run(stepper, t_out, substeps, static)
    finally:
        ops.wipe()
    return FEMultiResult(columns, contact, coupled, stepper.events,
                         columns["contact_force"][0].copy(), step, stepper.summary(), located,
                         dashpots)


def _run(stepper: MultiStepper, t_out: np.ndarray, substeps: int, static: dict):
    """Step over `t_out` with `substeps` steps an output step: the columns, in_contact,
    coupled and the located peaks (every analysis step sampled)."""
    k = len(stepper.model.bearings)
    columns = {name: np.empty((t_out.size, k)) for name in COLUMNS}
    contact = np.empty((t_out.size, k), dtype=bool)
    coupled = np.empty((t_out.size, k), dtype=bool)
    steps, samples = [], []

    def sampled(t: float) -> dict:
        now = stepper.sample()
        for name in ("girder_z", "pier_top_z"):
            now[name] = now[name] - static[name]
        steps.append(t)
        samples.append(now)
        return now

    def record(i: int, now: dict) -> None:
        for name, values in now.items():
            columns[name][i] = values
        contact[i] = [state == "contact" for state in stepper.states]
        coupled[i] = stepper.couplings

    record(0, sampled(float(t_out[0])))
    h = (t_out[1] - t_out[0]) / substeps if t_out.size > 1 else 0.0
    for i in range(1, t_out.size):
        span = t_out[i] - t_out[i - 1]
        # the nominal step wherever the grid is uniform, so that the factorised operator is
        # reused (`fem.stepping.run_transient`)
        step = h if abs(span - h * substeps) <= 1e-9 * span else span / substeps
        for n in range(substeps):
            stepper.advance(t_out[i - 1] + n * step, step)
            now = sampled(float(t_out[i - 1] + (n + 1) * step))
        record(i, now)
    times = np.array(steps)
    history = {name: np.array([row[name] for row in samples]) for name in COLUMNS}
    history["bearing_y"] = history["girder_y"] - history["pier_top_y"]
    located = {name: [candidate_peaks(times, values[:, j]) for j in range(k)]
               for name, values in history.items() if name != "bearing_force_y"}
    return columns, contact, coupled, located


def response(bridge, motion, opts, dt: float):
    """`fem.solve` for a multi-span bridge: `solve` with the options `opts`
    (`fem.solver.Options`) on the output step `dt` [s], as a `bridge.Response` with a
    column per interior support; its discretisation check (`Options.discretisation_check`)
    is `fem.solve`'s, on this response."""
    from bridge.contract import assemble_multispan_response, check_static_forces
    start = time.perf_counter()
    found = solve(bridge, motion, dt, opts.mesh, opts.switching, opts.shear_keys,
                  opts.max_step, opts.landing_substeps, opts.landing_periods,
                  opts.modal_count, opts.damping, opts.bearing, opts.friction)
    check_static_forces(found.static_force, opts.switching, bridge)
    columns = dict(found.columns,
                   state=np.where(found.in_contact, "contact", "separated").astype(object),
                   coupling=np.where(found.coupled, "coupled", "decoupled").astype(object))
    return assemble_multispan_response(
        "opensees", bridge, motion, opts, dt, output_times(motion.t_end, dt), columns,
        found.events, found.static_force, peaks=found.peaks,
        stepping={**found.stepping, "analysis_step_s": found.analysis_step_s},
        bearing_dashpot_N_s_per_m=found.dashpots or None,
        converged={"verdict": None, "reason": (
            "not checked: the step follows a rule, which proves nothing about this run "
            "(discretisation_check=True solves it again at half the step and on twice the "
            "mesh)")},
        wall_time_s=time.perf_counter() - start)
