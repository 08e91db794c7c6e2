"""The vertical problem of every bridge as a switched system: k compression-only bearings
(paper Eq 1-2 at each of them, docs/model.md §4), the paper's two spans the case k = 1.

A state says which bearings are in contact (a tuple of bools, left to right): up to 2^k of
them, each one's Ritz modes in the shared trial space (`analytic.trial`) built when the
run first enters it and kept per bridge. Each bearing has its own switching function, its
gap b_j = w_girder - u_pier_top over support j: in contact its force N_j = -K_z,j b_j > 0,
and it separates when b_j rises through 0; open, it lands when b_j falls through 0. A switch
changes that bearing's state alone, the fields carried across by the lossless projection.

`analytic.switched.run` runs it on the compiled loop (the numpy driver without numba): the
system describes the states it has built, and the loop has the next one built
(`extend`) when it first reaches it.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from bridge.contract import OutsideModelError
from bridge.events import Event

from .driver import Description
from .events import Watch, scan_step
from .trial import Modes, project, state_modes, trial_space
from .pieces import Observed, motion_segments
from .propagate import ModalSystem
from .switched import run

OUTPUTS = ("girder_z", "pier_top_z", "contact_force")
#: the outputs of one value per output time (not per bearing)
TOTALS = ("energy", "damping_power")


@dataclass
class MultiVerticalResult:
    """The vertical response of a bridge on the output grid, SI units; each
    per-support array is (times, k), column j the bearing of support
    `Bridge.bearing_supports[j]` (the interior supports, then the abutments' on bearings,
    where the pier top is the ground: 0).

    intervals : (t0, t1, state) of the contact history, a state a tuple of bools
    events : the separations and re-contacts (`Event.support` says which bearing)
    girder_z, pier_top_z : displacements from the static equilibrium [m]
    contact_force : N_j(t), compression positive [N]
    in_contact : (times, k) bools, each bearing's state at each output time
    static_force : (k,) N_0,j, the contact forces at rest under gravity [N]
    backend : which loop ran
    energy : (times,) the vibration energy [J]: kinetic, strain (the bearings' springs in
        contact included) and gravity's potential, 1/2 |q'|^2 + 1/2 q^T Omega^2 q + g Gamma^T q
        in the current state's mass-normalised modes, less its value at rest in contact
        (so 0 there); continuous across a switch (a bearing switches at zero gap, where its
        spring holds no energy) and constant without damping and ground motion
    damping_power : (times,) what the vertical modal damping dissipates, sum 2 zeta omega_k
        q'_k^2 [W]
    supports : (k,) each column's support (`Bridge.bearing_supports`)
    replay : what observing the same solution on other output times needs
        (`analytic.switched.SwitchedRun.replay`; None on the numpy driver)
    """

    intervals: list
    events: list
    girder_z: np.ndarray
    pier_top_z: np.ndarray
    contact_force: np.ndarray
    in_contact: np.ndarray
    static_force: np.ndarray
    backend: str
    energy: np.ndarray = None
    damping_power: np.ndarray = None
    supports: tuple = ()
    replay: object = None


def _state(bridge, n_modes: int, damping_ratio: float, engaged: tuple[bool, ...]
           ) -> tuple[Modes, ModalSystem]:
    """A state's Ritz modes and modal equations (gravity a constant load -g, the ground
    one -B''(t)), built once per trial space and state (`Space.derived_from`: they live
    as long as the space whose coordinates they are in)."""
    space = trial_space(bridge, "vertical", n_modes)

    def build():
        modes = state_modes(space, engaged)
        system = ModalSystem.build(modes.omega, np.diag(2.0 * damping_ratio * modes.omega),
                                   -modes.participation, -bridge.gravity * modes.participation)
        return modes, system
    return space.derived_from(("vertical", damping_ratio, engaged), build)


@lru_cache(maxsize=64)
def _reached(bridge, n_modes: int, damping_ratio: float) -> list:
    """The states earlier runs on this bridge have built (`_state`), in the order first
    reached: a run describes them from its start, so that the compiled loop stops only for
    a state no run has entered yet (the list is this cache's own, grown by `extend`)."""
    return [(True,) * len(bridge.bearing_supports)]


class MultiVerticalSystem:
    """The vertical states of a bridge, their watches and switches, for
    `analytic.driver.drive`."""

    def __init__(self, bridge, n_modes: int, damping_ratio: float, switching: str,
                 t_out: np.ndarray, energies: bool = True):
        self.bridge, self.n, self.zeta = bridge, n_modes, damping_ratio
        self.energies = energies
        self.supports = bridge.bearing_supports
        self.k = len(self.supports)
        self.kz = np.array(trial_space(bridge, "vertical", n_modes).stiffness)
        self.watching = switching != "none"
        self.t_out = t_out
        self.systems: dict = {}
        self.steps: dict = {}                         # each kind's scan step [s]
        # the states built (by this run or an earlier one), in the order reached
        self.kinds = list(_reached(bridge, n_modes, damping_ratio))
        contact = self.modes(self.all_contact)
        g = bridge.gravity
        self.q_static = -g * contact.participation / contact.omega**2
        self.reference = (contact.functions.girder.T @ self.q_static,
                          contact.functions.top.T @ self.q_static)
        self.static_force = -self.kz * (contact.bearing.T @ self.q_static)
        self.rest_energy = 0.5 * g * float(contact.participation @ self.q_static)
        self.out = {name: np.full((t_out.size, self.k), np.nan) for name in OUTPUTS}
        self.out |= {name: np.full(t_out.size, np.nan) for name in TOTALS}
        self.in_contact = np.zeros((t_out.size, self.k), dtype=bool)

    @property
    def all_contact(self) -> tuple[bool, ...]:
        return (True,) * self.k

    def modes(self, state) -> Modes:
        return _state(self.bridge, self.n, self.zeta, state)[0]

    def system(self, state) -> ModalSystem:
        # each solve gets its own copy: a system caches its work on the motion
        if state not in self.systems:
            self.systems[state] = _state(self.bridge, self.n, self.zeta, state)[1].fresh()
        return self.systems[state]

    def watches(self, state) -> list[Watch]:
        if not self.watching:
            return []
        bearing = self.modes(state).bearing
        return [Watch(bearing[:, j], 0.0, 1.0 if engaged else -1.0)
                for j, engaged in enumerate(state)]

    def scan_step(self, state) -> float:
        """The scan spacing of `analytic.events.scan_step`, every bearing's deformation
        watched [s]."""
        if state not in self.steps:
            self.steps[state] = scan_step(self.modes(state), self.t_out)
        return self.steps[state]

    def record(self, state) -> Observed:
        """The outputs at the output times, from the girder and pier-top values over each
        support and the modal state itself, for the energies (linear in q and q':
        `analytic.pieces.Observed`)."""
        modes, k = self.modes(state), self.k
        f = modes.functions
        r = f.girder.shape[0]
        weights = np.block([[f.girder, f.top, np.eye(r), np.zeros((r, r))],
                            [np.zeros((r, 2 * k + r)), np.eye(r)]])

        def store(m, values):
            self._store(state, m, values[:, :k], values[:, k:2 * k],
                        values[:, 2 * k:2 * k + r], values[:, 2 * k + r:])
        return Observed(weights, store)

    def _store(self, state, mask, girder, top, q, qd) -> None:
        """The outputs at the output times `mask` in `state`, from the girder and pier top
        over each bearing [m] and the modal coordinates q, q'."""
        out, modes = self.out, self.modes(state)
        engaged = np.array(state)
        out["girder_z"][mask] = girder - self.reference[0]
        out["pier_top_z"][mask] = top - self.reference[1]
        out["contact_force"][mask] = np.where(engaged, -self.kz * (girder - top), 0.0)
        self.in_contact[mask] = engaged
        if not self.energies:
            return
        omega, g = modes.omega, self.bridge.gravity
        out["energy"][mask] = (0.5 * np.sum(qd**2 + (omega * q)**2, axis=-1)
                               + g * q @ modes.participation - self.rest_energy)
        out["damping_power"][mask] = np.sum(2.0 * self.zeta * omega * qd**2, axis=-1)

    def event(self, state, which: int, t: float, value: float, rate: float) -> Event:
        """Bearing `which` (0-based) separating or landing at t [s], its gap [m] and rate
        [m/s] there."""
        return Event("separation" if state[which] else "recontact", t, residual_m=value,
                     rate_m_s=rate, support=self.supports[which])

    def record_all(self, kinds: list, index: np.ndarray, offsets: np.ndarray, Q, QD) -> None:
        """`record` of every output time at once (the compiled loop's fields), each in its
        state kinds[index]."""
        for n, state in enumerate(kinds):
            rows = index == n
            if np.any(rows):
                f = self.modes(state).functions
                q = Q[rows]
                self._store(state, rows, q @ f.girder, q @ f.top, q, QD[rows])

    @staticmethod
    def after_watch(state, which: int) -> tuple[bool, ...]:
        """The state after bearing `which` separates or lands."""
        return tuple(not e if j == which else e for j, e in enumerate(state))

    @staticmethod
    def state_of(kind, offsets: np.ndarray):
        return kind

    def extend(self, state, which: int, t: float) -> None:
        """Build the state that watch `which` of `state` leads to at t [s] (for
        `describe`), or refuse it, saying when and at which bearing, where its modes cannot
        be built (`analytic.trial.coupled_modes`)."""
        new = self.after_watch(state, which)
        try:
            self.modes(new)
        except OutsideModelError as err:
            raise OutsideModelError(f"at t = {t:.4f} s, bearing {self.supports[which]} "
                                    f"{'separating' if state[which] else 'landing'}: "
                                    f"{err}") from None
        self.kinds.append(new)
        known = _reached(self.bridge, self.n, self.zeta)
        if new not in known:
            known.append(new)

    def describe(self) -> Description:
        """The states built so far, each watching every bearing's gap; a switch into one
        not built yet is -1 (`analytic.switched_kernel.drive` has it built); no schedule
        and no springs with an offset."""
        kinds, r = self.kinds, self.q_static.size
        index = {state: n for n, state in enumerate(kinds)}
        watched = [self.watches(state) for state in kinds]
        S = len(kinds)
        return Description(
            kinds=list(kinds), systems=[self.system(state) for state in kinds],
            rotations=[self.modes(state).rotation for state in kinds], watches=watched,
            scan_steps=[self.scan_step(state) for state in kinds],
            after_watch=[[index.get(self.after_watch(state, j), -1) for j in range(len(w))]
                         for state, w in zip(kinds, watched)],
            after_schedule=np.zeros((S, 0), dtype=int), springs=np.zeros((S, 0, r)),
            stiffness=np.zeros(0), engaged=np.zeros((S, 0), dtype=bool),
            resets=np.zeros(0, dtype=int))

    def on_watch(self, state, which: int, t: float, q, qd):
        new = self.after_watch(state, which)
        source, target = self.modes(state), self.modes(new)
        gap = source.bearing[:, which]
        return (new, project(source, target, q), project(source, target, qd),
                self.event(state, which, t, float(q @ gap), float(qd @ gap)))

    def on_schedule(self, state, change, q, qd):
        raise AssertionError("the vertical problem has no scheduled switches")


def solve_vertical(bridge, motion, n_modes: int, damping_ratio: float, switching: str,
                   t_out: np.ndarray, replay=None, energies: bool = True
                   ) -> MultiVerticalResult:
    """The vertical response of `bridge` from rest in the static equilibrium
    (every bearing in contact), to t_out[-1] [s]; `replay`, the `replay` of a solution of
    the same case on other output times (or on the same ones: then the same solution to
    the last bit), observes that solution without rescanning for its switches.
    `energies` False leaves the energy and the damping power NaN, where only the contact
    history and the displacements are wanted (the modal check's richer solve, the located
    peaks' pass), which need not pay for them."""
    model = MultiVerticalSystem(bridge, n_modes, damping_ratio, switching, t_out, energies)
    q0 = model.q_static
    done = run(model, motion_segments(motion, "vertical"), model.all_contact, q0,
               np.zeros_like(q0), (), t_out, replay)
    return MultiVerticalResult(done.intervals, done.events, model.out["girder_z"],
                               model.out["pier_top_z"], model.out["contact_force"],
                               model.in_contact, model.static_force, done.backend,
                               model.out["energy"], model.out["damping_power"],
                               model.supports, done.replay)
