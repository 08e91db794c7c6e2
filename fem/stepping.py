"""Event-driven transient stepping of the OpenSees model with a unilateral bearing.

Between switches the model is linear, so each step is solved exactly by the `Linear`
algorithm on an operator factorised once (`-factorOnce`); that keeps the dense matrix of
`ops.modalDamping` in the operator and costs about 0.5 ms a step, where Newton iterations
cost ten times more. The vertical bearing obeys Eq 1: its spring K_z is switched off when
the girder lifts (the z-deformation g = w_girder - u_pier reaches 0 from below) and back on
when the gap closes. Each crossing is predicted inside the step from g, g' and g'' (a
quadratic, so the event lands within O(h^3) of the crossing), the step is cut there, the
bearing is switched through `ops.updateParameter`, and the operator is re-factorised. A
crossing the prediction misses is switched at the end of its step and counted as late.

The horizontal bearing follows the switching policy. Decoupling sets its E and eta to 0;
re-coupling first sets its initial strain to minus the current deformation, so it
re-engages unstrained at the landing position, then restores E and eta (updating the
material keeps displacement continuous and the dashpot right; removing and re-adding the
element would bias the dashpot). With modal damping, the modes of the new state are
computed and damped, as the analytic solver does.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import openseespy.opensees as ops

from bridge.contract import Event
from bridge.peaks import candidate_peaks

from .eigen import damped_modes
from .model import Model


#: Newmark steps per period of the contact dynamics: the average-acceleration rule's period
#: error is (omega h)^2 / 12, 1.3 % at 16 steps a period. (The baseline's 17 ms contact
#: period leaves every step of the convergence study, up to 2.5e-4 s, as it is.)
STEPS_PER_CONTACT_PERIOD = 16
#: what an OpenSees run's verdict says when no second solve tested it
NOT_CHECKED = ("not checked: the step follows a rule, which proves nothing about this run; "
               "discretisation_check=True compares it with half the step and twice the mesh")
class ConvergenceError(RuntimeError):
    """A transient step failed even after sub-stepping."""


def first_crossing(g: float, v: float, a: float, h: float, rising: bool) -> float | None:
    """Smallest tau in (0, h] where g + v tau + a tau^2 / 2 crosses 0 in the given sense."""
    roots = []
    if abs(a) < 1e-300:
        if v != 0.0:
            roots = [-g / v]
    else:
        disc = v * v - 2.0 * a * g
        if disc >= 0.0:
            s = math.sqrt(disc)
            # numerically stable pair of roots of a/2 tau^2 + v tau + g
            qq = -(v + math.copysign(s, v)) if v != 0.0 else s
            roots = [qq / a] + ([2.0 * g / qq] if qq != 0.0 else [])
    good = [r for r in roots if 1e-12 * h < r <= h and ((v + a * r > 0) == rising)]
    return min(good) if good else None


@dataclass
class Stepper:
    """Advances the OpenSees domain, switching the bearing as the policy says.

    switching : "none" (linear, never switches), "paper" or "full" (as in the analytic solver)
    modal_zeta : damping ratio of the horizontal modes, None for no modal damping
    vertical_zeta : damping ratio of the vertical modes (with modal damping only) [-]; when
        > 0 the damping follows every vertical switch, as the modes do
    dashpot : viscous coefficient of the horizontal bearing [N s/m]
    landing_substeps, landing_window : for landing_window [s] after each landing, every
        step is cut into landing_substeps (a landing is an impact whose transient the step
        must follow; `fem.solver.Options`)
    """

    bridge: object
    model: Model
    switching: str
    modal_zeta: float | None
    dashpot: float
    modal_count: int
    max_halvings: int = 6
    landing_substeps: int = 1
    landing_window: float = 0.0
    vertical_zeta: float = 0.0
    vertical: str = "contact"
    coupled: bool = True
    keys_engaged: dict = field(default_factory=lambda: {+1: False, -1: False})
    events: list = field(default_factory=list)
    refactorizations: int = 0
    late_switches: int = 0
    event_substeps: int = 0
    halvings: int = 0
    _h: float | None = None
    _dirty: bool = True
    _refined_until: float = -math.inf

    # ---- analysis objects -----------------------------------------------------------------
    def _rebuild(self) -> None:
        """(Re)create the analysis, so the next step factorises the current operator.

        A full re-creation is needed after `ops.eigen`: continuing the old analysis objects
        after an eigen-analysis corrupts the next step (openseespy 3.7.1).
        """
        ops.wipeAnalysis()
        ops.constraints("Plain")
        ops.numberer("RCM")
        ops.system("FullGeneral" if self.modal_zeta is not None else "BandGeneral")
        if self.model.bearing_kind == "friction":     # nonlinear element: iterate
            ops.test("NormDispIncr", 1e-9, 50, 0)
            ops.algorithm("Newton")
        else:
            ops.test("NormDispIncr", 1e-10, 10, 0)
            ops.algorithm("Linear", "-factorOnce")
        ops.integrator("Newmark", 0.5, 0.25)
        ops.analysis("Transient")
        self.refactorizations += 1
        self._dirty = False

    def apply_modal_damping(self) -> dict:
        """Damp the horizontal modes of the current state with zeta and its vertical ones
        with `vertical_zeta` (none on the others)."""
        if self.modal_zeta is None:
            return {}
        wanted = (6 * len(self.model.node_mass) if self.modal_count == "all"
                  else self.modal_count)
        count, horizontal, vertical = damped_modes(self.model, wanted)
        ops.modalDamping(*[self.modal_zeta if k in horizontal
                           else self.vertical_zeta if k in vertical else 0.0
                           for k in range(1, count + 1)])
        self._dirty = True
        return {"modal_damping_modes": count, "damped_horizontal_modes": len(horizontal),
                "damped_vertical_modes": len(vertical) if self.vertical_zeta else 0}

    # ---- bearing kinematics -----------------------------------------------------------------
    def relative(self, dof: int) -> tuple[float, float, float]:
        """Girder minus pier top in `dof` (2 = y, 3 = z) [m], and its two rates."""
        top, mid = self.model.pier_top, self.model.girder_mid
        return (ops.nodeDisp(mid, dof) - ops.nodeDisp(top, dof),
                ops.nodeVel(mid, dof) - ops.nodeVel(top, dof),
                ops.nodeAccel(mid, dof) - ops.nodeAccel(top, dof))

    def _switch_functions(self) -> list[tuple[str, float, float, float, bool]]:
        """(name, value, rate, acceleration, rising) of each function whose zero is a switch.

        The vertical gap (Eq 1) and, with shear keys, b - d and b + d (Eq 34): a key engages
        when |b| reaches d and releases when it falls back.
        """
        out = []
        if self.switching != "none" and self.model.bearing_kind == "switched":
            g, v, a = self.relative(3)      # the vertical gap w_girder - u_pier
            out.append(("vertical", g, v, a, self.vertical == "contact"))
        if self.model.shear_keys:
            b, v, a = self.relative(2)
            d = self.bridge.shear_key_gap
            for side in (+1, -1):
                engaged = self.keys_engaged[side]
                # +key: f = b - d, engage rising; -key: f = -(b + d), engage rising
                f, fv, fa = side * b - d, side * v, side * a
                out.append((f"key{side:+d}", f, fv, fa, not engaged))
        return out

    def _crossed(self, name: str, value: float) -> bool:
        if name == "vertical":
            return value >= 0.0 if self.vertical == "contact" else value <= 0.0
        engaged = self.keys_engaged[+1 if name == "key+1" else -1]
        return value <= 0.0 if engaged else value >= 0.0

    def _switch(self, name: str, t: float, late: bool) -> None:
        if name == "vertical":
            self._set_vertical("separated" if self.vertical == "contact" else "contact", t, late)
            return
        side = +1 if name == "key+1" else -1
        engage = not self.keys_engaged[side]
        ops.updateParameter(self.model.supports[0].parameters[f"key_E{side:+d}"],
                            self.bridge.shear_key_kp if engage else 0.0)
        self.keys_engaged[side] = engage
        self.events.append(Event("impact" if engage else "release", t, side=side, late=late))
        self._dirty = True

    def key_force(self) -> float:
        """Magnitude of the collision force on the shear keys, |F_col| [N] (Eq 33)."""
        return sum(abs(ops.eleResponse(tag, "basicForce")[0])
                   for tag in self.model.shear_keys.values())

    # ---- switching --------------------------------------------------------------------------
    def _set_vertical(self, state: str, t: float, late: bool) -> None:
        ops.updateParameter(self.model.supports[0].parameters["kz_E"],
                            self.bridge.bearing_kz if state == "contact" else 0.0)
        self.vertical = state
        if state == "contact":
            self._refined_until = t + self.landing_window
        self.events.append(Event("separation" if state == "separated" else "recontact", t,
                                 late=late))
        want = self.coupled
        if self.switching == "full":
            want = state == "contact"
        elif self.switching == "paper" and state == "separated":
            want = False
        if want != self.coupled:
            self._set_coupling(want)            # re-applies the modal damping
        elif self.vertical_zeta and self.modal_zeta is not None:
            self.apply_modal_damping()          # the vertical modes changed with the state
        self._dirty = True

    def _set_coupling(self, coupled: bool) -> None:
        parameter = self.model.supports[0].parameters
        if coupled:
            ops.updateParameter(parameter["kh_eps"], -self.relative(2)[0])
            ops.updateParameter(parameter["kh_E"], self.bridge.bearing_kh)
            ops.updateParameter(parameter["kh_eta"], self.dashpot)
        else:
            ops.updateParameter(parameter["kh_E"], 0.0)
            ops.updateParameter(parameter["kh_eta"], 0.0)
        self.coupled = coupled
        self.apply_modal_damping()

    # ---- stepping ---------------------------------------------------------------------------
    def _analyze(self, h: float, t: float) -> None:
        if self._dirty or self._h is None or h != self._h:
            self._rebuild()
            self._h = h
        for level in range(self.max_halvings + 1):
            n = 2**level
            if all(ops.analyze(1, h / n) == 0 for _ in range(n)):
                if level:
                    self.halvings += 1
                    self._h = None          # the operator was factorised for h / n
                return
            ops.revertToLastCommit()
            ops.setTime(t)
            self._h, self._dirty = None, True
            self._rebuild()
        raise ConvergenceError(f"OpenSees step at t = {t:.6f} s failed even with "
                               f"{2**self.max_halvings} sub-steps")

    def advance(self, t0: float, h_step: float) -> None:
        """One step of h_step [s] from t0: in `landing_substeps` equal sub-steps while a
        landing's refinement lasts, otherwise whole (`step`)."""
        if t0 < self._refined_until and self.landing_substeps > 1:
            h = h_step / self.landing_substeps
            for k in range(self.landing_substeps):
                self.step(t0 + k * h, h)
        else:
            self.step(t0, h_step)

    def step(self, t0: float, h_step: float) -> None:
        """One step of h_step [s] from t0, cut at every bearing switch inside it.

        The nominal h_step is used as given when no switch cuts the step, so the operator
        factorised for it is reused (t1 - t would differ from it by round-off).
        """
        t, t1 = t0, t0 + h_step
        while t < t1 - 1e-9 * h_step:
            h = h_step if t == t0 else t1 - t
            candidates = [(tau, name) for name, f, v, a, rising in self._switch_functions()
                          if (tau := first_crossing(f, v, a, h, rising)) is not None
                          and tau < h * (1.0 - 1e-9)]
            if candidates:
                tau, name = min(candidates)
                self._analyze(tau, t)
                t += tau
                self.event_substeps += 1
                self._switch(name, t, late=False)
                continue
            self._analyze(h, t)
            t = t1
            for name, f, *_ in self._switch_functions():
                if self._crossed(name, f):
                    self.late_switches += 1
                    self._switch(name, t, late=True)
            if self.model.bearing_kind == "friction":
                self._follow_friction_bearing(t)

    def _follow_friction_bearing(self, t: float) -> None:
        """The friction bearing opens and closes by itself: record its state at step ends."""
        state = "contact" if self.contact_force() > 0.0 else "separated"
        if state != self.vertical:
            self.vertical, self.coupled = state, state == "contact"
            # located at the step's end, which the late flag says
            self.events.append(Event("separation" if state == "separated" else "recontact", t,
                                     late=True))

    def contact_force(self) -> float:
        """Vertical bearing force N, compression positive [N]."""
        force = ops.eleResponse(self.model.bearing, "basicForce")
        return -force[0] if self.model.bearing_kind == "friction" else -force[1]

    def bearing_force_y(self) -> float:
        """Horizontal bearing force [N] (spring + dashpot, or friction)."""
        force = ops.eleResponse(self.model.bearing, "basicForce")
        return force[1] if self.model.bearing_kind == "friction" else force[0]

    def summary(self) -> dict:
        return {"refactorizations": self.refactorizations, "late_switches": self.late_switches,
                "event_substeps": self.event_substeps, "halved_steps": self.halvings}


COLUMNS = ("girder_y", "pier_top_y", "girder_z", "pier_top_z", "contact_force",
           "pier_base_moment", "bearing_force_y", "shear_key_force")


#: the columns sampled at every analysis step for the located peaks (bearing_y derived)
STEPPED = ("girder_y", "pier_top_y", "girder_z", "pier_top_z", "contact_force",
           "pier_base_moment", "shear_key_force")


class StepPeaks:
    """Every analysis step's values of the `STEPPED` columns, so that a peak between two
    output samples (a landing's short impact) is reported as the step saw it; call it after
    each step with the time [s] reached."""

    def __init__(self, stepper: Stepper, static_z) -> None:
        self.stepper, self.static_z = stepper, static_z
        self.times: list[float] = []
        self.values: dict[str, list] = {k: [] for k in STEPPED}

    def __call__(self, t: float) -> None:
        model, stepper, values = self.stepper.model, self.stepper, self.values
        self.times.append(t)
        girder, pier = ops.nodeDisp(model.girder_mid), ops.nodeDisp(model.pier_top)
        values["girder_y"].append(girder[1])
        values["pier_top_y"].append(pier[1])
        values["girder_z"].append(girder[2] - self.static_z[0])
        values["pier_top_z"].append(pier[2] - self.static_z[1])
        # the switched bearing's spring force from the nodes (its element's own response
        # costs as much as the rest of the sample): K_z times its compression, in contact
        if model.bearing_kind == "friction":
            values["contact_force"].append(stepper.contact_force())
        else:
            values["contact_force"].append(
                stepper.bridge.bearing_kz * (pier[2] - girder[2])
                if stepper.vertical == "contact" else 0.0)
        values["pier_base_moment"].append(ops.eleResponse(model.base_element, "force")[3])
        values["shear_key_force"].append(stepper.key_force() if model.shear_keys else 0.0)

    def peaks(self) -> dict[str, dict]:
        """Per column (and the bearing's deformation) the record-setting extremes over
        the steps (`bridge.peaks.candidate_peaks`)."""
        times = np.array(self.times)
        values = {k: np.array(v) for k, v in self.values.items()}
        values["bearing_y"] = values["girder_y"] - values["pier_top_y"]
        return {k: candidate_peaks(times, v) for k, v in values.items()}


def run_transient(stepper: Stepper, t_out, substeps: int, static_z) -> dict:
    """Step the domain over the output grid `t_out` [s] (uniform but for a shorter last
    step) with `substeps` steps per output step; returns the recorded columns (SI), "state" and "coupling"."""
    model = stepper.model
    n = len(t_out)
    cols = {k: np.empty(n) for k in COLUMNS}
    state, coupling = [None] * n, [None] * n

    def record(i: int) -> None:
        cols["girder_y"][i] = ops.nodeDisp(model.girder_mid, 2)
        cols["pier_top_y"][i] = ops.nodeDisp(model.pier_top, 2)
        cols["girder_z"][i] = ops.nodeDisp(model.girder_mid, 3) - static_z[0]
        cols["pier_top_z"][i] = ops.nodeDisp(model.pier_top, 3) - static_z[1]
        cols["bearing_force_y"][i] = stepper.bearing_force_y()
        cols["contact_force"][i] = stepper.contact_force()
        # global end forces of the base element at its base node: Mx is the moment of the
        # pier bending in the Y-Z plane, positive as E_c I_c y''(0) (checked in the tests)
        cols["pier_base_moment"][i] = ops.eleResponse(model.base_element, "force")[3]
        cols["shear_key_force"][i] = stepper.key_force()
        state[i] = stepper.vertical
        coupling[i] = "coupled" if stepper.coupled else "decoupled"

    sample = StepPeaks(stepper, static_z)
    record(0)
    sample(float(t_out[0]))
    h = (t_out[1] - t_out[0]) / substeps if n > 1 else 0.0
    for i in range(1, n):
        span = t_out[i] - t_out[i - 1]
        # the nominal step wherever the grid is uniform (the factorised operator is reused);
        # a shorter last step where t_end is not a whole number of steps
        step = h if abs(span - h * substeps) <= 1e-9 * span else span / substeps
        for k in range(substeps):
            stepper.advance(t_out[i - 1] + k * step, step)
            sample(float(t_out[i - 1] + (k + 1) * step))
        record(i)
    return {**cols, "state": np.array(state, dtype=object),
            "coupling": np.array(coupling, dtype=object), "peaks": sample.peaks()}
