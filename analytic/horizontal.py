"""The horizontal problem as a switched system (paper Eq 8-13, 27-28, 34).

A state is (bearing engaged, key engaged: 0, +1 or -1, the bearing's offset). Bearing and
key act on the same relative displacement b = y_girder(0) - y_pier(H), so each state is the
coupled problem of Eq 8-13 with stiffness K = K_h [bearing] + K_p [key] and a constant load
from the springs' offsets (the bearing's re-engagement deformation s0, the key's gap +-d).
The bearing follows the vertical contact history (scheduled switches, by the switching
policy); the keys' impacts and releases are watched. The key-engaged states' exact modes
join the trial space, so impact and release are switches like the vertical ones: located on
the exact solution, the fields projected losslessly. This replaces the paper's convolution
integral equation (Eq 35-36), which it solves exactly in the limit of a fine time step.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from bridge.contract import Event

from . import modal_kernel
from .basis import coupled_modes, project, trial_space
from .driver import Description
from .events import Watch, scan_step
from .pieces import motion_segments
from .propagate import ModalSystem
from .switched import run

SNAPSHOT_VALUES = ("girder_u", "girder_v", "pier_top_u", "pier_top_v", "kinetic_J",
                   "beam_strain_J", "bearing_strain_J")
OUTPUTS = ("girder_y", "pier_top_y", "pier_base_moment", "bearing_force_y", "energy",
           "shear_key_force")


@dataclass(frozen=True)
class HorizontalState:
    """engaged : the bearing couples girder and pier; key : the shear key engaged (0 none,
    +1 or -1 the key on that side); offset : the bearing deformation [m] at which it
    re-engaged (it pulls back only from there)."""

    engaged: bool
    key: int = 0
    offset: float = 0.0


@lru_cache(maxsize=256)
def _unloaded_system(bridge, n_modes: int, extra: tuple, damping: str, dashpot: float,
                     engaged: bool, keyed: bool) -> ModalSystem:
    """The modal equations of one kind of state without its constant loads, diagonalised
    once per bridge: damping "modal" puts 2 zeta omega_k on every mode (Eq 15), "dashpot"
    c_h on the engaged bearing, projected on the modes."""
    coupling = bridge.bearing_kh * engaged + bridge.shear_key_kp * keyed
    m = coupled_modes(bridge, "horizontal", coupling, n_modes, extra)
    if damping == "modal":
        C = np.diag(2.0 * bridge.bearing_damping_ratio * m.omega)
    elif damping == "dashpot" and engaged:
        C = dashpot * np.outer(m.bearing, m.bearing)
    else:
        C = np.zeros((m.omega.size, m.omega.size))
    return ModalSystem.build(m.omega, C, -m.participation, np.zeros(m.omega.size))


class HorizontalSystem:
    """The horizontal states, their watches and switches, for `analytic.driver.drive`.

    damping : "modal" (zeta 2 omega_k on every mode of the current state, Eq 15),
    "dashpot" (c_h on the bearing while engaged, projected on the modes) or "none".
    """

    def __init__(self, bridge, n_modes: int, damping: str, dashpot: float, shear_keys: bool,
                 t_out: np.ndarray):
        self.bridge, self.n = bridge, n_modes
        self.kh, self.zeta = bridge.bearing_kh, bridge.bearing_damping_ratio
        self.kp, self.gap = bridge.shear_key_kp, bridge.shear_key_gap
        self.damping, self.dashpot, self.shear_keys = damping, dashpot, shear_keys
        self.extra = (self.kp, self.kh + self.kp) if shear_keys else ()
        self.space = trial_space(bridge, "horizontal", n_modes, self.extra)
        self.t_out = t_out
        self._unloaded: dict[tuple[bool, int], ModalSystem] = {}
        self.out = {k: np.full(t_out.size, np.nan) for k in OUTPUTS}
        self.coupling = np.empty(t_out.size, dtype=object)

    def kinds(self) -> list[HorizontalState]:
        """The kinds of state (`HorizontalState`s at offset 0): the bearing disengaged, then
        engaged; each with no key, then (with keys) the + and the - key."""
        keys = (0, 1, -1) if self.shear_keys else (0,)
        return [HorizontalState(on, key) for on in (False, True) for key in keys]

    def modes(self, state: HorizontalState):
        coupling = self.kh * state.engaged + self.kp * (state.key != 0)
        return coupled_modes(self.bridge, "horizontal", coupling, self.n, self.extra)

    def system(self, state: HorizontalState) -> ModalSystem:
        m = self.modes(state)
        kind = (state.engaged, state.key)
        if kind not in self._unloaded:
            # each solve gets its own copy: the system caches its work on the motion
            self._unloaded[kind] = _unloaded_system(
                self.bridge, self.n, self.extra, self.damping, self.dashpot, state.engaged,
                state.key != 0).fresh()
        # a spring engaged at deformation s pulls back only from there: K s b_k; the
        # bearing re-engages at its landing deformation, a key at its gap +-d
        load = self.kh * state.offset * state.engaged + self.kp * state.key * self.gap
        return self._unloaded[kind].with_constant(load * m.bearing)

    def watches(self, state: HorizontalState) -> list[Watch]:
        """The shear keys' switching functions (Eq 34): with no key engaged, b - d and
        -b - d rising (impact on the + or - key); with key s engaged, its cushion force
        K_p (s b - d) falling to zero (release; the cushion is compression-only)."""
        if not self.shear_keys:
            return []
        b, d = self.modes(state).bearing, self.gap
        if state.key == 0:
            return [Watch(b, d, 1.0), Watch(b, -d, -1.0)]
        return [Watch(b, state.key * d, -float(state.key))]

    def scan_step(self, state: HorizontalState) -> float:
        return scan_step(self.modes(state), self.t_out)

    def energy(self, state: HorizontalState, q, qd, offset=None):
        """Kinetic, beam strain and spring (bearing + key) strain energy [J] of modal states
        q, qd (one or many rows); `offset` [m], one per row, in place of state.offset."""
        m = self.modes(state)
        offset = state.offset if offset is None else offset
        kinetic = 0.5 * np.sum(qd**2, axis=-1)
        strain = 0.5 * np.sum(m.omega**2 * q**2, axis=-1)
        b = q @ m.bearing
        # the state's stiffness holds K b^2 / 2 about b = 0; each spring's own energy is
        # measured from its offset
        beam = strain - 0.5 * m.coupling * b**2
        springs = 0.5 * self.kh * state.engaged * (b - offset) ** 2 \
            + 0.5 * self.kp * (state.key != 0) * (b - state.key * self.gap) ** 2
        return kinetic, beam, springs

    def record(self, state: HorizontalState):
        """record(mask, q, qd): the outputs at the output times `mask` of rows in `state`
        (the numpy driver's; the compiled loop's fields go to `record_all`)."""
        m, out = self.modes(state), self.out
        dashpot = self.dashpot if (state.engaged and self.damping == "dashpot") else 0.0

        def record(mask, q, qd):
            offset = state.offset
            b = q @ m.bearing
            out["girder_y"][mask] = q @ m.fields.girder_mid
            out["pier_top_y"][mask] = q @ m.fields.pier_top
            out["pier_base_moment"][mask] = q @ m.fields.pier_base
            spring = self.kh * (b - offset) if state.engaged else 0.0
            out["bearing_force_y"][mask] = spring + (dashpot * (qd @ m.bearing) if dashpot
                                                     else 0.0)
            out["shear_key_force"][mask] = self.kp * (state.key * b - self.gap) \
                if state.key else 0.0
            out["energy"][mask] = sum(self.energy(state, q, qd, offset))
            self.coupling[mask] = "coupled" if state.engaged else "decoupled"
        return record

    def record_all(self, index: np.ndarray, offsets: np.ndarray, Q, QD) -> None:
        """`record` of every output time at once (the compiled loop's fields), each in its
        kind kinds()[index] with the bearing's offset offsets[:, 0] [m] there, by
        `modal_kernel.observed`: girder_mid, pier_top, pier_base and the bearing's b and
        rate linear, the kinetic plus modal strain energy quadratic; the springs' terms
        of `energy` and their forces from b."""
        kinds = self.kinds()
        offset = offsets[:, 0]
        modes = [self.modes(kind) for kind in kinds]
        zero = np.zeros(modes[0].omega.size)
        Oq = np.array([[m.fields.girder_mid, m.fields.pier_top, m.fields.pier_base,
                        m.bearing, zero] for m in modes])
        Oqd = np.array([[zero, zero, zero, zero, m.bearing] for m in modes])
        Wq = np.array([[0.5 * m.omega**2] for m in modes])
        lin, quad = modal_kernel.observed(Q, QD, index, Oq, Oqd, Wq, np.zeros_like(Wq),
                                          np.full_like(Wq, 0.5))
        b, rate = lin[3], lin[4]
        coupling = np.array([m.coupling for m in modes])[index]
        engaged = np.array([k.engaged for k in kinds])[index]
        key = np.array([k.key for k in kinds])[index]
        dashpot = self.dashpot * engaged if self.damping == "dashpot" else 0.0
        cushion = key * b - self.gap                   # the key's compression, where engaged
        out = self.out
        out["girder_y"][:], out["pier_top_y"][:], out["pier_base_moment"][:] = lin[:3]
        out["bearing_force_y"][:] = self.kh * engaged * (b - offset) + dashpot * rate
        out["shear_key_force"][:] = np.where(key != 0, self.kp * cushion, 0.0)
        out["energy"][:] = (quad[0] - 0.5 * coupling * b**2
                            + 0.5 * self.kh * engaged * (b - offset) ** 2
                            + 0.5 * self.kp * (key != 0) * (b - key * self.gap) ** 2)
        self.coupling[:] = np.where(engaged, "coupled", "decoupled").astype(object)

    def _moved(self, old: HorizontalState, new: HorizontalState, q, qd):
        source, target = self.modes(old), self.modes(new)
        return project(self.space, source, target, q), project(self.space, source, target, qd)

    @staticmethod
    def after_watch(state: HorizontalState, which: int) -> HorizontalState:
        """The state after watch `which` (Eq 34): with no key engaged, the + key (watch 0)
        or the - key (watch 1) impacts; an engaged key releases."""
        key = (1 if which == 0 else -1) if state.key == 0 else 0
        return HorizontalState(state.engaged, key, state.offset)

    def event(self, state: HorizontalState, which: int, t: float, value: float,
              rate: float) -> Event:
        """An impact or release at t [s], the bearing's deformation b [m] and its rate
        [m/s] there: |b| - d and its rate, whose ratio is the timing error [s]."""
        key = self.after_watch(state, which).key
        return Event("impact" if key else "release", t, side=key or state.key,
                     residual_m=abs(value) - self.gap, rate_m_s=float(np.sign(value) * rate))

    def on_watch(self, state: HorizontalState, which: int, t: float, q, qd):
        b = self.modes(state).bearing
        event = self.event(state, which, t, float(q @ b), float(qd @ b))
        new = self.after_watch(state, which)
        return (new, *self._moved(state, new, q, qd), event)

    @staticmethod
    def after_schedule(state: HorizontalState, change: int) -> HorizontalState:
        """The kind after a scheduled change: the bearing engages (change 1) or lets go
        (change 0), its offset not yet set."""
        return HorizontalState(bool(change), state.key, 0.0)

    def on_schedule(self, state: HorizontalState, change: int, q, qd):
        """The bearing engages (change 1, at the current deformation: unstrained) or lets
        go (change 0)."""
        moving = self.after_schedule(state, change)
        q_new, qd_new = self._moved(state, moving, q, qd)
        offset = float(q_new @ self.modes(moving).bearing) if moving.engaged else 0.0
        return replace(moving, offset=offset), q_new, qd_new

    @staticmethod
    def state_of(kind: HorizontalState, offsets: np.ndarray) -> HorizontalState:
        """The kind with the bearing at offsets[0] [m]."""
        return replace(kind, offset=offsets[0])

    def describe(self) -> Description:
        """The kinds (`kinds`), the keys' watches and where they lead, the scheduled
        changes (0 the bearing lets go, 1 it engages: each sets its offset), the bearing
        the one spring with an offset."""
        kinds = self.kinds()
        index = {k: n for n, k in enumerate(kinds)}
        modes = [self.modes(kind) for kind in kinds]
        watched = [self.watches(kind) for kind in kinds]
        return Description(
            kinds=kinds, systems=[self.system(kind) for kind in kinds],
            rotations=[m.rotation for m in modes], watches=watched,
            scan_steps=[self.scan_step(kind) for kind in kinds],
            after_watch=[[index[self.after_watch(k, j)] for j in range(len(w))]
                         for k, w in zip(kinds, watched)],
            after_schedule=np.array([[index[self.after_schedule(k, c)] for c in (0, 1)]
                                     for k in kinds]),
            springs=np.stack([[m.bearing] for m in modes]), stiffness=np.array([self.kh]),
            engaged=np.array([[k.engaged] for k in kinds]), resets=np.array([0, 0]))

    def snapshot(self, state: HorizontalState, q, qd) -> dict:
        """The fields and energies at a switch (for `Response.meta["horizontal_switches"]`)."""
        return self.snapshots([state], q[None, :], qd[None, :])[0]

    def snapshots(self, states: list[HorizontalState], q, qd) -> list[dict]:
        """`snapshot` of many switches at once: states (n,) and their rows q, qd (n, r),
        evaluated per kind of state in one product each."""
        out = [None] * len(states)
        for kind in {(s.engaged, s.key) for s in states}:
            rows = [i for i, s in enumerate(states) if (s.engaged, s.key) == kind]
            state = HorizontalState(*kind)
            f = self.modes(state).fields
            qk, qdk = q[rows], qd[rows]
            kinetic, beam, springs = self.energy(
                state, qk, qdk, np.array([states[i].offset for i in rows]))
            values = np.stack([qk @ f.girder_mid, qdk @ f.girder_mid, qk @ f.pier_top,
                               qdk @ f.pier_top, kinetic, beam, springs], axis=1)
            for i, row in zip(rows, values.tolist()):
                out[i] = {"state": "contact" if kind[0] else "separated", "key": kind[1],
                          **dict(zip(SNAPSHOT_VALUES, row))}
        return out


def coupling_schedule(vertical_intervals, switching: str, t_end: float):
    """The bearing's horizontal coupling from the vertical contact history: its initial
    engagement and the (time [s], engaged) changes, by the switching policy."""
    if switching == "none":
        return True, []
    if switching == "paper":
        first = next((t1 for _, t1, s in vertical_intervals[:-1] if s == "contact"), None)
        return True, ([] if first is None else [(first, False)])
    states = [(t0, s == "contact") for t0, _, s in vertical_intervals]
    changes = [(t, on) for (t, on), (_, before) in zip(states[1:], states[:-1]) if on != before]
    return states[0][1], changes


def solve_horizontal(bridge, motion, n_modes: int, damping: str, dashpot: float,
                     shear_keys: bool, switching: str, vertical_intervals, t_out: np.ndarray):
    """The horizontal response from rest: (outputs, coupling column, the coupling switches'
    snapshots, the shear-key events, the backend: "compiled" or "numpy: <why>")."""
    model = HorizontalSystem(bridge, n_modes, damping, dashpot, shear_keys, t_out)
    engaged, schedule = coupling_schedule(vertical_intervals, switching, float(t_out[-1]))
    start = HorizontalState(engaged)
    r = model.modes(start).omega.size
    done = run(model, motion_segments(motion, "horizontal"), start, np.zeros(r), np.zeros(r),
               [(t, int(on)) for t, on in schedule], t_out)
    switches = []
    if done.scheduled:
        moves = done.scheduled
        rows = model.snapshots([s.before for s in moves], np.array([s.q_before for s in moves]),
                               np.array([s.qd_before for s in moves]))
        rows_after = model.snapshots([s.after for s in moves],
                                     np.array([s.q_after for s in moves]),
                                     np.array([s.qd_after for s in moves]))
        switches = [{"time": float(s.time), "before": b, "after": a}
                    for s, b, a in zip(moves, rows, rows_after)]
    return model.out, model.coupling, switches, done.events, done.backend
