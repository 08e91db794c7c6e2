"""The OpenSees model of a multi-span bridge stepped through its vertical response, each
bearing switched on its own (`fem.stepping` for k bearings), so that the analytic solver's
`analytic.vertical_multispan` has its finite-element counterpart.

The model is the one `fem.model.build` generates for any number of spans; only the vertical
ground motion drives it (the horizontal and vertical motions of this linear model are
uncoupled, so the vertical response is the same with or without the horizontal one).
Each bearing's gap g_j = w_girder - u_pier_top over its support is watched as the two-span
stepper watches its one: the crossing predicted inside the step from g, g' and g'', the
step cut there and that bearing's K_z switched through its own parameter. The analysis
step resolves the stiffest bearing's contact dynamics (`fem.eigen.contact_period`), and
each landing is followed on sub-steps as in `fem.solve`. There is no damping: the vertical
modes of the paper's reading are undamped (`Bridge.vertical_damping_ratio` must be 0 here).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import openseespy.opensees as ops

from bridge.events import Event
from bridge.timegrid import output_times

from .eigen import contact_period
from .model import P_KZ_E, SUPPORT_TAGS, Mesh, apply_gravity, build
from .solver import STEPS_PER_CONTACT_PERIOD, inertia_loads
from .stepping import Stepper


@dataclass
class MultiStepper(Stepper):
    """`Stepper` with a vertical state per bearing (`states`, left to right); the
    horizontal bearings stay as built (coupled), since no horizontal motion drives them."""

    states: list = field(default_factory=list)

    def __post_init__(self) -> None:
        self.states = ["contact"] * len(self.model.supports)

    def gap(self, j: int) -> tuple[float, float, float]:
        """Bearing j's vertical gap, girder minus pier top [m], and its two rates."""
        at = self.model.supports[j]
        top, over = at.pier_nodes[-1], at.girder_node
        return (ops.nodeDisp(over, 3) - ops.nodeDisp(top, 3),
                ops.nodeVel(over, 3) - ops.nodeVel(top, 3),
                ops.nodeAccel(over, 3) - ops.nodeAccel(top, 3))

    def _switch_functions(self):
        if self.switching == "none":
            return []
        return [(f"vertical{j}", *self.gap(j), state == "contact")
                for j, state in enumerate(self.states)]

    def _crossed(self, name: str, value: float) -> bool:
        contact = self.states[int(name.removeprefix("vertical"))] == "contact"
        return value >= 0.0 if contact else value <= 0.0

    def _switch(self, name: str, t: float, late: bool) -> None:
        j = int(name.removeprefix("vertical"))
        state = "separated" if self.states[j] == "contact" else "contact"
        kz = self.bridge.pier(j).bearing_kz
        ops.updateParameter(P_KZ_E + SUPPORT_TAGS * j, kz if state == "contact" else 0.0)
        self.states[j] = state
        if state == "contact":
            self._refined_until = t + self.landing_window
        self.events.append(Event("separation" if state == "separated" else "recontact", t,
                                 late=late, support=j + 1))
        self._dirty = True

    def contact_forces(self) -> np.ndarray:
        """Each bearing's vertical force, compression positive [N]."""
        return np.array([-ops.eleResponse(s.bearing, "basicForce")[1]
                         for s in self.model.supports])


@dataclass
class FEVerticalResult:
    """The OpenSees vertical response on the output grid, per support as (times, k) arrays
    (as `analytic.vertical_multispan.MultiVerticalResult`): girder_z, pier_top_z from the
    static equilibrium [m], contact_force [N], in_contact; events; static_force (k,) [N];
    analysis_step_s and the stepper's counts in `stepping`."""

    events: list
    girder_z: np.ndarray
    pier_top_z: np.ndarray
    contact_force: np.ndarray
    in_contact: np.ndarray
    static_force: np.ndarray
    analysis_step_s: float
    stepping: dict


def analysis_step(bridge, mesh: Mesh, max_step: float) -> tuple[float, float]:
    """The analysis step [s]: `max_step`, or less so that the stiffest bearing's contact
    period (the shortest of the supports') has `STEPS_PER_CONTACT_PERIOD` steps; and that
    period [s]."""
    period = min(contact_period(bridge, mesh, j) for j in range(bridge.n_spans - 1))
    return min(max_step, period / STEPS_PER_CONTACT_PERIOD), period


def solve_vertical(bridge, motion, dt: float, mesh: Mesh = Mesh(), switching: str = "full",
                   max_step: float = 2.5e-4, landing_substeps: int = 4,
                   landing_periods: float = 1.0) -> FEVerticalResult:
    """The vertical response of the OpenSees model of the multi-span `bridge` to the
    vertical component of `motion`, from the static equilibrium under gravity, on the
    output grid of step `dt` [s]. Each landing is followed for `landing_periods` contact
    periods on `landing_substeps` sub-steps (`fem.solver.Options`)."""
    if bridge.vertical_damping_ratio:
        raise ValueError("fem.vertical_multispan.solve_vertical has no damping: "
                         "Bridge.vertical_damping_ratio must be 0")
    step, period = analysis_step(bridge, mesh, max_step)
    substeps = max(1, math.ceil(dt / step - 1e-9))
    t_out = output_times(motion.t_end, dt)
    loads = inertia_loads(bridge, mesh)
    model = build(bridge, mesh)
    try:
        apply_gravity(bridge, model)
        static = [(ops.nodeDisp(s.girder_node, 3), ops.nodeDisp(s.pier_nodes[-1], 3))
                  for s in model.supports]
        stepper = MultiStepper(bridge, model, switching, None, 0.0, 0,
                               landing_substeps=landing_substeps,
                               landing_window=landing_periods * period)
        _vertical_series(motion, output_times(motion.t_end, dt / (substeps * landing_substeps)),
                         loads)
        columns = _run(stepper, model, t_out, substeps, static)
    finally:
        ops.wipe()
    return FEVerticalResult(stepper.events, *columns, columns[2][0].copy(), step,
                            stepper.summary())


def _vertical_series(motion, t_grid: np.ndarray, loads: dict) -> None:
    """The vertical ground motion as a load pattern (`fem.solver.ground_series`' way)."""
    t, a = motion.samples("vertical", t_grid)
    steps = np.diff(t)
    if np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
        ops.timeSeries("Path", 12, "-dt", float(steps[0]), "-values", *a.tolist())
    else:
        ops.timeSeries("Path", 12, "-time", *t.tolist(), "-values", *a.tolist())
    ops.pattern("Plain", 12, 12)
    for node, force in loads["vertical"]:
        ops.load(node, *force)


def _run(stepper: MultiStepper, model, t_out: np.ndarray, substeps: int, static):
    """Step over `t_out` with `substeps` steps an output step; the per-support columns."""
    k = len(model.supports)
    girder, top, force = (np.empty((t_out.size, k)) for _ in range(3))
    contact = np.empty((t_out.size, k), dtype=bool)

    def record(i: int) -> None:
        for j, s in enumerate(model.supports):
            girder[i, j] = ops.nodeDisp(s.girder_node, 3) - static[j][0]
            top[i, j] = ops.nodeDisp(s.pier_nodes[-1], 3) - static[j][1]
        force[i] = stepper.contact_forces()
        contact[i] = [state == "contact" for state in stepper.states]

    record(0)
    h = (t_out[1] - t_out[0]) / substeps if t_out.size > 1 else 0.0
    for i in range(1, t_out.size):
        span = t_out[i] - t_out[i - 1]
        # the nominal step wherever the grid is uniform, so that the factorised operator is
        # reused (`fem.stepping.run_transient`)
        step = h if abs(span - h * substeps) <= 1e-9 * span else span / substeps
        for n in range(substeps):
            stepper.advance(t_out[i - 1] + n * step, step)
        record(i)
    return girder, top, force, contact
