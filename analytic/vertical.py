"""The vertical problem as a switched system (paper Eq 1-2, docs/model.md §4).

The girder in vertical bending rests on the compression-only bearing spring K_z on the
axial pier with the cap mass, under gravity and the vertical ground motion. Two states:
"contact" (the spring joins girder and pier) and "separated" (it carries nothing). In
contact N = -K_z b > 0 with b = w_girder(0) - u_pier(H) the gap, so separation is b rising
through 0; separated, b > 0 and re-contact is b falling through 0 (Eq 1). The vertical
problem does not depend on the horizontal one, so it is solved first.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from bridge.contract import Event

from . import modal_kernel
from .basis import project, state_modes, trial_space
from .driver import Description
from .events import Watch, scan_step
from .pieces import motion_segments
from .propagate import ModalSystem
from .switched import run

STATES = ("contact", "separated")
OUTPUTS = ("girder_z", "pier_top_z", "contact_force", "energy", "damping_power")


@dataclass
class VerticalResult:
    """The vertical response on the output grid, SI units.

    intervals : (t0, t1, state) of the contact history
    events : the separations and re-contacts
    girder_z, pier_top_z : displacements from the static equilibrium [m]
    contact_force : N(t), compression positive [N]
    state : the contact state at each output time
    static_force : N_0, the contact force at rest under gravity [N]
    energy : the vibration energy about the current state's static equilibrium [J],
        1/2 sum(qd_k^2 + omega_k^2 (q_k - q_rest,k)^2) in its mass-normalised modes
    damping_power : what the vertical modal damping dissipates, sum 2 zeta omega_k qd_k^2 [W]
    backend : "compiled", or "numpy: <why the compiled loop did not run it>"
    """

    intervals: list
    events: list[Event]
    girder_z: np.ndarray
    pier_top_z: np.ndarray
    contact_force: np.ndarray
    state: np.ndarray
    static_force: float
    energy: np.ndarray
    damping_power: np.ndarray
    backend: str = "compiled"


@lru_cache(maxsize=64)
def _systems(bridge, n_modes: int, damping_ratio: float) -> dict[str, ModalSystem]:
    """The modal equations of both states, diagonalised once per bridge: gravity is a
    constant uniform load -g (docs/model.md §4), the ground one -B''(t)."""
    out = {}
    for state in STATES:
        m = state_modes(bridge, "vertical", state, n_modes)
        out[state] = ModalSystem.build(m.omega, np.diag(2.0 * damping_ratio * m.omega),
                                       -m.participation, -bridge.gravity * m.participation)
    return out


class VerticalSystem:
    """The two vertical states, their watches and switches, for `analytic.driver.drive`."""

    def __init__(self, bridge, n_modes: int, damping_ratio: float, switching: str,
                 t_out: np.ndarray):
        self.space = trial_space(bridge, "vertical", n_modes)
        self.modes = {s: state_modes(bridge, "vertical", s, n_modes) for s in STATES}
        self.kz, g = bridge.bearing_kz, bridge.gravity
        # each solve gets its own copies: the systems cache their work on its motion
        self.systems = {s: system.fresh() for s, system in
                        _systems(bridge, n_modes, damping_ratio).items()}
        self.watching = switching != "none"
        self.t_out = t_out
        c = self.modes["contact"]
        # at rest in the static equilibrium of the contact state (exact: V holds it)
        self.q_static = -g * c.participation / c.omega**2
        self.reference = (float(c.fields.girder_mid @ self.q_static),
                          float(c.fields.pier_top @ self.q_static))
        self.static_force = float(-self.kz * (c.bearing @ self.q_static))
        # each state's own static equilibrium, about which its vibration energy is counted
        self.q_rest = {s: -g * m.participation / m.omega**2 for s, m in self.modes.items()}
        self.zeta = damping_ratio
        self.out = {k: np.full(t_out.size, np.nan) for k in OUTPUTS}
        self.state_column = np.empty(t_out.size, dtype=object)

    def system(self, state: str) -> ModalSystem:
        return self.systems[state]

    def watches(self, state: str) -> list[Watch]:
        if not self.watching:
            return []
        return [Watch(self.modes[state].bearing, 0.0, 1.0 if state == "contact" else -1.0)]

    def scan_step(self, state: str) -> float:
        return scan_step(self.modes[state], self.t_out)

    def record(self, state: str):
        fields, out = self.modes[state].fields, self.out
        ref_girder, ref_pier = self.reference

        def record(m, q, qd):
            out["girder_z"][m] = q @ fields.girder_mid - ref_girder
            out["pier_top_z"][m] = q @ fields.pier_top - ref_pier
            out["contact_force"][m] = -self.kz * (q @ fields.bearing) if state == "contact" \
                else 0.0
            omega = self.modes[state].omega
            out["energy"][m] = 0.5 * np.sum(qd**2 + (omega * (q - self.q_rest[state]))**2,
                                            axis=-1)
            out["damping_power"][m] = np.sum(2.0 * self.zeta * omega * qd**2, axis=-1)
            self.state_column[m] = state
        return record

    def observers(self):
        """`record`'s outputs as `modal_kernel.observe`'s weights, per state: the linear
        ones girder_mid, pier_top, bearing (on q), the quadratic ones the energy (about
        the state's rest) and the damping power."""
        linear, zero = [], np.zeros(self.q_static.size)
        weights, centres, rates = [], [], []
        for state in STATES:
            m = self.modes[state]
            linear.append([m.fields.girder_mid, m.fields.pier_top, m.fields.bearing])
            weights.append([0.5 * m.omega**2, zero])
            centres.append([self.q_rest[state], zero])
            rates.append([np.full(zero.size, 0.5), 2.0 * self.zeta * m.omega])
        Oq = np.array(linear)
        return Oq, np.zeros_like(Oq), np.array(weights), np.array(centres), np.array(rates)

    def record_all(self, index: np.ndarray, offsets, Q: np.ndarray, QD: np.ndarray) -> None:
        """`record` of every output time at once, each in its state STATES[index] (the
        compiled loop's fields; no springs, so no `offsets`), by `modal_kernel.observed`."""
        lin, quad = modal_kernel.observed(Q, QD, index, *self.observers())
        out = self.out
        out["girder_z"][:] = lin[0] - self.reference[0]
        out["pier_top_z"][:] = lin[1] - self.reference[1]
        out["contact_force"][:] = np.where(index == STATES.index("contact"), -self.kz * lin[2],
                                           0.0)
        out["energy"][:], out["damping_power"][:] = quad
        self.state_column[:] = np.array(STATES, dtype=object)[index]

    @staticmethod
    def after_watch(state: str) -> str:
        """The state a switch leads to: the bearing lets go or lands (Eq 1)."""
        return "separated" if state == "contact" else "contact"

    def event(self, state: str, which: int, t: float, value: float, rate: float) -> Event:
        """A separation or re-contact at t [s], the gap b [m] and its rate [m/s] there
        (zero and its timing error's numerator on an exact location)."""
        return Event("separation" if state == "contact" else "recontact", t,
                     residual_m=value, rate_m_s=rate)

    def on_watch(self, state: str, which: int, t: float, q, qd):
        new = self.after_watch(state)
        bearing = self.modes[state].bearing
        event = self.event(state, which, t, float(q @ bearing), float(qd @ bearing))
        return (new, project(self.space, self.modes[state], self.modes[new], q),
                project(self.space, self.modes[state], self.modes[new], qd), event)

    def on_schedule(self, state, change, q, qd):
        raise AssertionError("the vertical problem has no scheduled switches")

    def state_of(self, state: str, offsets) -> str:
        return state

    def describe(self) -> Description:
        """The two contact states, each watching its gap (none with switching "none"), no
        schedule and no springs with an offset."""
        r = self.q_static.size
        watched = [self.watches(s) for s in STATES]
        return Description(
            kinds=list(STATES), systems=[self.system(s) for s in STATES],
            rotations=[self.modes[s].rotation for s in STATES], watches=watched,
            scan_steps=[self.scan_step(s) for s in STATES],
            after_watch=[[STATES.index(self.after_watch(s))] * len(w)
                         for s, w in zip(STATES, watched)],
            after_schedule=np.zeros((2, 0)), springs=np.zeros((2, 0, r)),
            stiffness=np.zeros(0), engaged=np.zeros((2, 0), dtype=bool), resets=np.zeros(0))


def solve_vertical(bridge, motion, n_modes: int, damping_ratio: float, switching: str,
                   t_out: np.ndarray) -> VerticalResult:
    """The vertical response from rest in the static equilibrium, to t_out[-1] [s]."""
    model = VerticalSystem(bridge, n_modes, damping_ratio, switching, t_out)
    q0 = model.q_static
    done = run(model, motion_segments(motion, "vertical"), "contact", q0, np.zeros_like(q0),
               (), t_out)
    return VerticalResult(done.intervals, done.events, model.out["girder_z"],
                          model.out["pier_top_z"], model.out["contact_force"],
                          model.state_column, model.static_force, model.out["energy"],
                          model.out["damping_power"], done.backend)
