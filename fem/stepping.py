"""Event-driven transient stepping of the OpenSees model with its unilateral bearings.

One stepper serves every bridge: the paper's two spans have one bearing, an N-span bridge
one per support, and each bearing switches on its own.

Between switches the model is linear, so each step is solved exactly by the `Linear`
algorithm on an operator factorised once (`-factorOnce`); that keeps the dense matrix of
`ops.modalDamping` in the operator and costs about 0.5 ms a step, where Newton iterations
cost ten times more. Each vertical bearing obeys Eq 1: its spring K_z is switched off when
the girder lifts (the z-deformation g = w_girder - u_pier reaches 0 from below) and back on
when the gap closes. Each crossing is predicted inside the step from g, g' and g'' (a
quadratic, so the event lands within O(h^3) of the crossing), the step is cut there, the
bearing is switched through `ops.updateParameter`, and the operator is re-factorised. A
crossing the prediction misses is switched at the end of its step and counted as late.

Each horizontal bearing follows the switching policy. Decoupling sets its E and eta to 0;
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
    """Advances the OpenSees domain, switching each bearing as the policy says.

    Every bridge has the same stepper: k bearings (`Model.bearings`, `Bridge.bearing_supports`'
    order: the interior supports left to right, then the abutments' on abutment bearings;
    the paper's bridge has one), each with its own vertical state, horizontal coupling and
    shear keys, switched on its own.

    switching : "none" (linear, never switches), "paper" or "full" (as in the analytic solver)
    modal_zeta : damping ratio of the horizontal modes, None for no modal damping
    dashpots : each bearing's horizontal viscous coefficient [N s/m] (none if empty)
    modal_count : eigenmodes the modal damping works on, or "all"
    vertical_zeta : damping ratio of the vertical modes (with modal damping only) [-]; when
        > 0 the damping follows every vertical switch, as the modes do
    landing_substeps, landing_window : for landing_window [s] after each landing, every
        step is cut into landing_substeps (a landing is an impact whose transient the step
        must follow; `fem.solver.Options`)
    states, couplings, keys : each bearing's vertical state ("contact", "separated"),
        horizontal coupling and engaged keys by side (set on construction)
    damped_states : how many states' modes the modal damping was computed for (the first,
        then one per coupling change, key engaged or released, and vertical switch where
        the vertical modes are damped)
    """

    bridge: object
    model: Model
    switching: str
    modal_zeta: float | None
    dashpots: list
    modal_count: int
    max_halvings: int = 6
    landing_substeps: int = 1
    landing_window: float = 0.0
    vertical_zeta: float = 0.0
    states: list = field(default_factory=list)
    couplings: list = field(default_factory=list)
    keys: list = field(default_factory=list)
    events: list = field(default_factory=list)
    refactorizations: int = 0
    damped_states: int = 0
    late_switches: int = 0
    event_substeps: int = 0
    halvings: int = 0
    _h: float | None = None
    _dirty: bool = True
    _refined_until: float = -math.inf

    def __post_init__(self) -> None:
        k = len(self.model.bearings)
        self.states, self.couplings = ["contact"] * k, [True] * k
        self.keys = [{+1: False, -1: False} for _ in range(k)]
        self.supports = self.bridge.bearing_supports
        piers = [self.bridge.pier(j + 1) for j in range(self.bridge.n_spans - 1)]
        ends = ([self.bridge.abutment(end) for end in (0, self.bridge.n_spans)]
                if self.bridge.abutment_bearings else [])
        self.kh = [p.bearing_kh for p in piers] + [kh for kh, _ in ends]
        self.kz = [p.bearing_kz for p in piers] + [kz for _, kz in ends]
        self.dashpots = list(self.dashpots) or [0.0] * k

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
        if self.model.nonlinear:      # a friction bearing, the piers' P-Delta: iterate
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
        self.damped_states += 1
        ops.modalDamping(*[self.modal_zeta if k in horizontal
                           else self.vertical_zeta if k in vertical else 0.0
                           for k in range(1, count + 1)])
        self._dirty = True
        return {"modal_damping_modes": count, "damped_horizontal_modes": len(horizontal),
                "damped_vertical_modes": len(vertical) if self.vertical_zeta else 0}

    # ---- bearing kinematics -----------------------------------------------------------------
    def relative(self, j: int, dof: int) -> tuple[float, float, float]:
        """Bearing j's girder minus pier top (the ground under an abutment's) in `dof`
        (2 = y, 3 = z) [m] and its two rates."""
        at = self.model.bearings[j]
        top, over = at.pier_nodes[-1], at.girder_node
        return (ops.nodeDisp(over, dof) - ops.nodeDisp(top, dof),
                ops.nodeVel(over, dof) - ops.nodeVel(top, dof),
                ops.nodeAccel(over, dof) - ops.nodeAccel(top, dof))

    def _switch_functions(self) -> list[tuple[str, float, float, float, bool]]:
        """(name, value, rate, acceleration, rising) of each function whose zero is a switch.

        Per bearing j, the vertical gap w_girder - u_pier (Eq 1) and, with shear keys,
        b - d and -(b + d) (Eq 34): a key engages when |b| reaches d and releases when it
        falls back. A friction bearing opens and closes by itself
        (`_follow_friction_bearing`)."""
        out = []
        watched = self.switching != "none" and self.model.bearing_kind != "friction"
        for j, state in enumerate(self.states):
            if watched:
                out.append((f"vertical {j}", *self.relative(j, 3), state == "contact"))
            if self.model.bearings[j].shear_keys:
                b, v, a = self.relative(j, 2)
                d = self.bridge.pier(j + 1).shear_key_gap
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

    # ---- switching --------------------------------------------------------------------------
    def _switch(self, name: str, t: float, late: bool) -> None:
        what, j, *side = name.split()
        j = int(j)
        parameter = self.model.bearings[j].parameters
        if what == "key":
            side = int(side[0])
            engage = not self.keys[j][side]
            ops.updateParameter(parameter[f"key_E{side:+d}"],
                                self.bridge.pier(j + 1).shear_key_kp if engage else 0.0)
            self.keys[j][side] = engage
            self.events.append(Event("impact" if engage else "release", t, side=side,
                                     late=late, support=self.supports[j]))
            # a key engaged is a state of its own, whose modes the analytic solver damps
            self.apply_modal_damping()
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
            ops.updateParameter(parameter["kh_eps"], -self.relative(j, 2)[0])
            ops.updateParameter(parameter["kh_E"], self.kh[j])
            ops.updateParameter(parameter["kh_eta"], self.dashpots[j])
        else:
            ops.updateParameter(parameter["kh_E"], 0.0)
            ops.updateParameter(parameter["kh_eta"], 0.0)
        self.couplings[j] = coupled
        self.apply_modal_damping()

    def _follow_friction_bearing(self, t: float) -> None:
        """Each friction bearing opens and closes by itself: its state (and its horizontal
        coupling, which its friction gives) recorded at step ends."""
        for j, s in enumerate(self.model.bearings):
            state = "contact" if -ops.eleResponse(s.bearing, "basicForce")[0] > 0.0 \
                else "separated"
            if state != self.states[j]:
                self.states[j], self.couplings[j] = state, state == "contact"
                # located at the step's end, which the late flag says
                self.events.append(Event("separation" if state == "separated" else
                                         "recontact", t, late=True, support=self.supports[j]))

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

    # ---- what is recorded -------------------------------------------------------------------
    def sample(self, stepped: bool = False) -> dict[str, np.ndarray]:
        """Every column's value now (`COLUMNS`), one per bearing (an abutment's pier top is
        the ground, its base moment and key force 0) [m, N, N m]. With `stepped`, only the
        `STEPPED` columns, and a switched bearing's contact force from its nodes, K_z times
        its compression while in contact (its element's own response costs as much as the
        rest of the sample, and this runs at every analysis step)."""
        names = STEPPED if stepped else COLUMNS
        out = {name: np.zeros(len(self.model.bearings)) for name in names}
        # a zeroLength's basic forces are (y, z); a flatSliderBearing's (axial, shear)
        friction = self.model.bearing_kind == "friction"
        axial, shear = (0, 1) if friction else (1, 0)
        for j, s in enumerate(self.model.bearings):
            over, top = ops.nodeDisp(s.girder_node), ops.nodeDisp(s.pier_nodes[-1])
            out["girder_y"][j], out["pier_top_y"][j] = over[1], top[1]
            out["girder_z"][j], out["pier_top_z"][j] = over[2], top[2]
            if stepped and not friction:
                out["contact_force"][j] = (self.kz[j] * (top[2] - over[2])
                                           if self.states[j] == "contact" else 0.0)
            else:
                force = ops.eleResponse(s.bearing, "basicForce")
                out["contact_force"][j] = -force[axial]
                if not stepped:
                    out["bearing_force_y"][j] = force[shear]
            # global end forces of the base element at its base node: Mx is the moment of
            # the pier bending in the Y-Z plane, positive as E_c I_c y''(0) (checked in the
            # tests)
            if s.pier_elements:
                out["pier_base_moment"][j] = ops.eleResponse(s.pier_elements[0], "force")[3]
            out["shear_key_force"][j] = sum(abs(ops.eleResponse(tag, "basicForce")[0])
                                            for tag in s.shear_keys.values())
        return out

    def summary(self) -> dict:
        return {"refactorizations": self.refactorizations, "damped_states": self.damped_states,
                "late_switches": self.late_switches,
                "event_substeps": self.event_substeps, "halved_steps": self.halvings}


#: the columns of a run, each (times, k): one per bearing
COLUMNS = ("girder_y", "pier_top_y", "girder_z", "pier_top_z", "contact_force",
           "pier_base_moment", "bearing_force_y", "shear_key_force")
#: the columns sampled at every analysis step for the located peaks (bearing_y derived)
STEPPED = ("girder_y", "pier_top_y", "girder_z", "pier_top_z", "contact_force",
           "pier_base_moment", "shear_key_force")


@dataclass
class Run:
    """A transient run on the output grid: `columns` by name (`COLUMNS`), each (times, k),
    column j bearing j (`Bridge.bearing_supports`' order), vertical displacements from the
    static equilibrium [m, N, N m]; in_contact, coupled (times, k); peaks: per stepped
    column and the bearing deformation, each bearing's record-setting extremes over every
    analysis step (`bridge.peaks.candidate_peaks`)."""

    columns: dict
    in_contact: np.ndarray
    coupled: np.ndarray
    peaks: dict


def run_transient(stepper: Stepper, t_out: np.ndarray, substeps: int, static: dict) -> Run:
    """Step the domain over the output grid `t_out` [s] (uniform but for a shorter last
    step) with `substeps` steps per output step, from the static equilibrium `static`
    (`Stepper.sample` under gravity): the columns on the grid and the peaks every analysis
    step saw (a landing's short impact between two output samples)."""
    k = len(stepper.model.bearings)
    columns = {name: np.empty((t_out.size, k)) for name in COLUMNS}
    contact = np.empty((t_out.size, k), dtype=bool)
    coupled = np.empty((t_out.size, k), dtype=bool)
    steps, samples = [], []

    def from_rest(now: dict) -> dict:
        for name in ("girder_z", "pier_top_z"):
            now[name] = now[name] - static[name]
        return now

    def stepped(t: float) -> None:
        steps.append(t)
        samples.append(from_rest(stepper.sample(stepped=True)))

    def record(i: int) -> None:
        for name, values in from_rest(stepper.sample()).items():
            columns[name][i] = values
        contact[i] = [state == "contact" for state in stepper.states]
        coupled[i] = stepper.couplings

    record(0)
    stepped(float(t_out[0]))
    h = (t_out[1] - t_out[0]) / substeps if t_out.size > 1 else 0.0
    for i in range(1, t_out.size):
        span = t_out[i] - t_out[i - 1]
        # the nominal step wherever the grid is uniform (the factorised operator is reused);
        # a shorter last step where t_end is not a whole number of steps
        step = h if abs(span - h * substeps) <= 1e-9 * span else span / substeps
        for n in range(substeps):
            stepper.advance(t_out[i - 1] + n * step, step)
            stepped(float(t_out[i - 1] + (n + 1) * step))
        record(i)
    times = np.array(steps)
    history = {name: np.array([row[name] for row in samples]) for name in STEPPED}
    history["bearing_y"] = history["girder_y"] - history["pier_top_y"]
    located = {name: [candidate_peaks(times, values[:, j]) for j in range(k)]
               for name, values in history.items()}
    return Run(columns, contact, coupled, located)
