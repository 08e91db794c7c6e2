"""The horizontal problem of every bridge as a switched system: k bearings and k pairs of
shear keys (paper Eq 8-13, 27-28, 34), the paper's two spans the case k = 1.

A state gives, bearing by bearing, whether it couples girder and pier top, which of its
shear keys is engaged (0, +1 or -1) and the deformation at which it re-engaged (its
offset). Each bearing's coupling follows its own vertical contact history by the switching
policy (scheduled switches); each pier's keys impact and release where the bearing's
deformation b_j = y_girder - y_pier_top over that support reaches its gap +-d_j (watched).
The states' modes are Ritz modes in the shared trial space (`analytic.trial`), built
when the run first enters them: each bearing's coupling stiffness K_h,j [engaged] +
K_p,j [key engaged]; the springs' offsets and the keys' gaps are constant loads. Damping is
modal (2 zeta omega_k on every mode of the current state, Eq 15), a dashpot on each bearing
while it is engaged (`bearing_dashpots`, projected on the state's modes: a full modal
damping matrix, as the two-span model's) or none.

`analytic.switched.run` runs it on the compiled loop (the numpy driver without numba), the
kinds (a state up to its offsets) described as they are built (`extend`), the scheduled
changes coded 2 j + engaged.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from bridge.events import Event

from .driver import Description
from .events import Watch, scan_step
from .trial import Modes, coupled_modes, project, trial_space
from .pieces import Observed, motion_segments
from .propagate import ModalSystem
from .switched import run

OUTPUTS = ("girder_y", "pier_top_y", "pier_base_moment", "bearing_force_y", "shear_key_force")
#: the outputs of one value per output time (not per bearing): the energy [J]
TOTALS = ("energy",)


@dataclass(frozen=True)
class MultiHorizontalState:
    """Per bearing, left to right: engaged (it couples girder and pier top), key (0 none,
    +1 or -1 the key on that side engaged), offset [m] (the deformation it re-engaged at)."""

    engaged: tuple
    key: tuple
    offset: tuple

    @property
    def kind(self) -> tuple:
        return self.engaged, self.key

    @property
    def unstrained(self) -> "MultiHorizontalState":
        """The state's kind: its springs at zero offsets."""
        return replace(self, offset=(0.0,) * len(self.offset))


def _unloaded(bridge, n_modes: int, damping: str, kind: tuple) -> tuple[Modes, ModalSystem]:
    """A kind of state's Ritz modes and modal equations without its constant loads, built
    once per trial space and kind (`Space.derived_from`: they live as long as the space
    whose coordinates they are in)."""
    space = trial_space(bridge, "horizontal", n_modes)
    return space.derived_from(("horizontal", damping, kind),
                              lambda: _build_unloaded(bridge, space, damping, kind))


def _build_unloaded(bridge, space, damping: str, kind: tuple) -> tuple[Modes, ModalSystem]:
    engaged, key = kind
    kp = _key_stiffness(bridge)
    coupling = tuple(float(kh * e + p * (s != 0))
                     for kh, p, e, s in zip(space.stiffness, kp, engaged, key))
    modes = coupled_modes(space, coupling)
    r = modes.omega.size
    if damping == "modal":
        C = np.diag(2.0 * bridge.bearing_damping_ratio * modes.omega)
    elif damping == "dashpot":
        c = bearing_dashpots(bridge) * np.array(engaged, dtype=float)
        C = modes.bearing @ np.diag(c) @ modes.bearing.T
    else:
        C = np.zeros((r, r))
    return modes, ModalSystem.build(modes.omega, C, -modes.participation, np.zeros(r))


@lru_cache(maxsize=64)
def bearing_dashpots(bridge) -> np.ndarray:
    """Each bearing's dashpot c_h,j = 2 zeta K_h,j / omega_1 [N s/m] (`Bridge.bearing_supports`'
    order), omega_1 the bridge's first horizontal frequency a uniform motion excites with
    every bearing engaged (assumed; the paper gives only zeta): the loss factor of each
    Kelvin-Voigt bearing is 2 zeta at that frequency, as in OpenSees (its first excited
    mode). omega_1 is exact in the trial space, which holds the engaged state's
    exact modes."""
    space = trial_space(bridge, "horizontal", 1)
    modes = coupled_modes(space, tuple(float(k) for k in space.stiffness))
    excited = np.abs(modes.participation) > 1e-8 * np.abs(modes.participation).max()
    omega1 = float(modes.omega[np.argmax(excited)])
    return 2.0 * bridge.bearing_damping_ratio * np.array(space.stiffness) / omega1


def _key_stiffness(bridge) -> list[float]:
    """Each bearing's shear-key cushion K_p [N/m] (`Bridge.bearing_supports`' order): the
    piers' own; an abutment's bearing has no keys (0)."""
    piers = [bridge.pier(j + 1).shear_key_kp for j in range(bridge.n_spans - 1)]
    return piers + [0.0] * (len(bridge.bearing_supports) - len(piers))


def coupling_schedules(vertical_intervals, k: int, switching: str):
    """Each bearing's horizontal coupling from the vertical contact history (intervals of
    tuples of contact bools): its initial engagement and the (time [s], (bearing, engaged))
    changes in time order, by the switching policy applied bearing by bearing ("full":
    coupled while in contact, re-engaged unstrained where it lands; "paper": decoupled at
    its first separation for good, the paper's §2.4; "none": always coupled)."""
    if switching == "none":
        return (True,) * k, []
    changes = []
    for j in range(k):
        history = [(t0, state[j]) for t0, _, state in vertical_intervals]
        lifts = [t for (t, on), (_, before) in zip(history[1:], history[:-1]) if on != before]
        if switching == "paper":
            changes += [(lifts[0], (j, False))] if lifts else []
        else:
            changes += [(t, (j, on)) for (t, on), (_, before) in zip(history[1:], history[:-1])
                        if on != before]
    initial = tuple(bool(s) for s in vertical_intervals[0][2])
    return initial, sorted(changes, key=lambda change: change[0])


@lru_cache(maxsize=64)
def _reached(bridge, n_modes: int, damping: str) -> list:
    """The kinds earlier runs on this bridge have built (`_unloaded`), in the order first
    reached (the vertical system's `_reached`: this cache's own list, grown as kinds are
    built)."""
    return []


class MultiHorizontalSystem:
    """The horizontal states of a bridge, their watches and switches, for
    `analytic.driver.drive`."""

    def __init__(self, bridge, n_modes: int, damping: str, shear_keys: bool,
                 t_out: np.ndarray, energies: bool = True):
        self.bridge, self.n, self.damping, self.shear_keys = bridge, n_modes, damping, shear_keys
        self.energies = energies
        self.supports = bridge.bearing_supports
        self.k = len(self.supports)
        self.piers = bridge.n_spans - 1               # the bearings with shear keys
        self.kh = np.array(trial_space(bridge, "horizontal", n_modes).stiffness)
        self.kp = np.array(_key_stiffness(bridge))
        self.dashpot = bearing_dashpots(bridge) if damping == "dashpot" else np.zeros(self.k)
        # an abutment's bearing has no keys (none watched, none engaged)
        self.gap = np.array([bridge.pier(j + 1).shear_key_gap for j in range(self.piers)]
                            + [0.0] * (self.k - self.piers))
        self.t_out = t_out
        self.systems: dict = {}
        self.steps: dict = {}                         # each kind's scan step [s]
        # the kinds built (by this run or an earlier one), in the order reached
        self.kinds: list = list(_reached(bridge, n_modes, damping))
        self.targets: dict = {}                       # per kind, the kinds its switches reach
        self.out = {name: np.full((t_out.size, self.k), np.nan) for name in OUTPUTS}
        self.out |= {name: np.full(t_out.size, np.nan) for name in TOTALS}
        self.coupled = np.zeros((t_out.size, self.k), dtype=bool)

    def modes(self, state: MultiHorizontalState) -> Modes:
        return _unloaded(self.bridge, self.n, self.damping, state.kind)[0]

    def system(self, state: MultiHorizontalState) -> ModalSystem:
        if state.kind not in self.systems:
            # each solve gets its own copy: a system caches its work on the motion
            self.systems[state.kind] = _unloaded(self.bridge, self.n, self.damping,
                                                 state.kind)[1].fresh()
        # a spring engaged at deformation s pulls back only from there: K s b; a key at
        # its gap +-d
        load = (self.kh * np.array(state.offset) * np.array(state.engaged)
                + self.kp * np.array(state.key) * self.gap)
        return self.systems[state.kind].with_constant(self.modes(state).bearing @ load)

    def _watched(self, state: MultiHorizontalState) -> list[tuple[int, int]]:
        """(bearing, the key it would engage: +1, -1, or 0 for a release) per watch."""
        if not self.shear_keys:
            return []
        return [(j, side) for j, key in enumerate(state.key[:self.piers])
                for side in ((1, -1) if key == 0 else (0,))]

    def watches(self, state: MultiHorizontalState) -> list[Watch]:
        """Each pier's keys (Eq 34): with none engaged, b_j - d_j and -b_j - d_j rising
        (impact); with key s engaged, its cushion's compression s b_j - d_j falling to zero
        (release)."""
        b = self.modes(state).bearing
        out = []
        for j, side in self._watched(state):
            d = self.gap[j]
            if side:
                out.append(Watch(b[:, j], side * d, float(side)))
            else:
                key = state.key[j]
                out.append(Watch(b[:, j], key * d, -float(key)))
        return out

    def scan_step(self, state) -> float:
        """The scan spacing of `analytic.events.scan_step`, every bearing's deformation
        watched [s]."""
        if state.kind not in self.steps:
            self.steps[state.kind] = scan_step(self.modes(state), self.t_out)
        return self.steps[state.kind]

    def record(self, state: MultiHorizontalState) -> Observed:
        """The outputs at the output times, from the girder, pier-top and pier-base values
        over each support, each bearing's deformation rate and the modal state itself, for
        the energy (linear in q and q': `analytic.pieces.Observed`)."""
        modes, k = self.modes(state), self.k
        f = modes.functions
        r = f.girder.shape[0]
        weights = np.block([[f.girder, f.top, f.base, np.zeros((r, k)), np.eye(r),
                             np.zeros((r, r))],
                            [np.zeros((r, 3 * k)), modes.bearing, np.zeros((r, r)),
                             np.eye(r)]])

        def store(mask, values, offset=np.array(state.offset)):
            self._store(state, mask, values[:, :k], values[:, k:2 * k], values[:, 2 * k:3 * k],
                        values[:, 3 * k:4 * k], values[:, 4 * k:4 * k + r],
                        values[:, 4 * k + r:], offset)
        return Observed(weights, store)

    def _store(self, state: MultiHorizontalState, mask, girder, top, base, rate, q, qd,
               offset) -> None:
        """The outputs at the output times `mask` in `state` (its kind), from the girder,
        pier top and pier base over each support, each bearing's deformation rate, the
        modal coordinates q, q' and the bearings' offsets [m]; the energy is `energy_parts`'
        sum (NaN left where the system is not to observe the energies)."""
        out = self.out
        engaged, key = np.array(state.engaged), np.array(state.key)
        b = girder - top
        out["girder_y"][mask], out["pier_top_y"][mask] = girder, top
        out["pier_base_moment"][mask] = base
        out["bearing_force_y"][mask] = (self.kh * engaged * (b - offset)
                                        + self.dashpot * engaged * rate)
        keyed = key != 0
        out["shear_key_force"][mask] = np.where(keyed, self.kp * (key * b - self.gap), 0.0)
        if self.energies:
            out["energy"][mask] = sum(self.energy_parts(state, q, qd, b, offset))
        self.coupled[mask] = engaged

    def energy_parts(self, state: MultiHorizontalState, q, qd, b, offset):
        """Kinetic, the members' strain and the springs' (bearings' and keys') energy [J]
        of modal coordinates q, q' (rows) in `state`'s kind, its bearings' deformations b
        and offsets [m] (rows): the state's stiffness holds K b^2 / 2 about b = 0 for every
        engaged spring, whose own energy is measured from its offset (a bearing re-engaged
        where it landed, a key from its gap)."""
        engaged, key = np.array(state.engaged), np.array(state.key)
        keyed = key != 0
        omega = self.modes(state).omega
        coupling = self.kh * engaged + self.kp * keyed
        kinetic = 0.5 * np.sum(qd**2, axis=-1)
        beam = 0.5 * np.sum((omega * q)**2, axis=-1) - 0.5 * np.sum(coupling * b**2, axis=-1)
        springs = 0.5 * np.sum(self.kh * engaged * (b - offset)**2
                               + self.kp * keyed * (b - key * self.gap)**2, axis=-1)
        return kinetic, beam, springs

    def snapshots(self, states: list, qs: list, qds: list) -> list[dict]:
        """The fields over each bearing and the energies at switches, one per state of
        `states` with its modal coordinates q, q' (in `qs`, `qds`; for
        `Response.meta["horizontal_switches"]`): girder_u, girder_v, pier_top_u, pier_top_v
        [m, m/s] per bearing, kinetic_J, beam_strain_J, bearing_strain_J; the states of one
        kind evaluated at once."""
        out = [None] * len(states)
        for kind in {state.kind for state in states}:
            rows = [i for i, state in enumerate(states) if state.kind == kind]
            first = states[rows[0]]
            f = self.modes(first).functions
            q, qd = np.array([qs[i] for i in rows]), np.array([qds[i] for i in rows])
            offsets = np.array([states[i].offset for i in rows])
            girder, top = q @ f.girder, q @ f.top
            energy = np.array(self.energy_parts(first, q, qd, girder - top, offsets)).T.tolist()
            fields = zip(girder.tolist(), (qd @ f.girder).tolist(), top.tolist(),
                         (qd @ f.top).tolist())
            for i, (u, u_dot, v, v_dot), (kinetic, beam, springs) in zip(rows, fields, energy):
                out[i] = {"state": ["contact" if e else "separated" for e in first.engaged],
                          "key": list(first.key), "girder_u": u, "girder_v": u_dot,
                          "pier_top_u": v, "pier_top_v": v_dot, "kinetic_J": kinetic,
                          "beam_strain_J": beam, "bearing_strain_J": springs}
        return out

    def record_all(self, kinds: list, index: np.ndarray, offsets: np.ndarray, Q, QD) -> None:
        """`record` of every output time at once (the compiled loop's fields), each in its
        kind kinds[index] with the bearings' offsets [m] there."""
        for n, kind in enumerate(kinds):
            rows = index == n
            if np.any(rows):
                modes = self.modes(kind)
                f, q, qd = modes.functions, Q[rows], QD[rows]
                self._store(kind, rows, q @ f.girder, q @ f.top, q @ f.base,
                            qd @ modes.bearing, q, qd, offsets[rows])

    def after_watch(self, state: MultiHorizontalState, which: int) -> MultiHorizontalState:
        """The state after watch `which`: pier j's key on its side engages, or releases."""
        j, side = self._watched(state)[which]
        return replace(state, key=tuple(side if i == j else s for i, s in enumerate(state.key)))

    @staticmethod
    def after_schedule(state: MultiHorizontalState, change: int) -> MultiHorizontalState:
        """The state after scheduled change 2 j + on: bearing j engages (on = 1) or lets go,
        its offset not yet set."""
        j, on = divmod(change, 2)
        return replace(state, engaged=tuple(bool(on) if i == j else e
                                            for i, e in enumerate(state.engaged)))

    @staticmethod
    def state_of(kind: MultiHorizontalState, offsets: np.ndarray) -> MultiHorizontalState:
        """The kind with the bearings at `offsets` [m]."""
        # built directly: `dataclasses.replace` was most of a run's bookkeeping at switches
        return MultiHorizontalState(kind.engaged, kind.key, tuple(offsets.tolist()))

    def extend(self, state: MultiHorizontalState, which: int, t: float) -> None:
        """Build the kind that watch `which` (>= 0) or scheduled change -1 - which of
        `state` leads to at t [s] (for `describe`)."""
        new = self.after_watch(state, which) if which >= 0 else \
            self.after_schedule(state, -1 - which)
        self.add_kind(new.unstrained)

    def add_kind(self, kind: MultiHorizontalState) -> None:
        """Describe `kind` from now on, in this run and the next ones on this bridge."""
        if kind not in self.kinds:
            self.kinds.append(kind)
        known = _reached(self.bridge, self.n, self.damping)
        if kind not in known:
            known.append(kind)

    def describe(self) -> Description:
        """The kinds built so far, the keys' watches and where they lead, the scheduled
        changes (2 j + 1 bearing j engages, 2 j it lets go: each sets bearing j's offset),
        the bearings the springs with an offset; a switch into a kind not built yet is -1
        (`analytic.switched_kernel.drive` has it built)."""
        kinds, k = self.kinds, self.k
        index = {kind: n for n, kind in enumerate(kinds)}
        modes = [self.modes(kind) for kind in kinds]
        watched = [self.watches(kind) for kind in kinds]
        for kind, w in zip(kinds, watched):
            if kind not in self.targets:              # where each of its switches leads
                self.targets[kind] = ([self.after_watch(kind, j) for j in range(len(w))],
                                      [self.after_schedule(kind, c) for c in range(2 * k)])
        return Description(
            kinds=list(kinds), systems=[self.system(kind) for kind in kinds],
            rotations=[m.rotation for m in modes], watches=watched,
            scan_steps=[self.scan_step(kind) for kind in kinds],
            after_watch=[[index.get(new, -1) for new in self.targets[kind][0]]
                         for kind in kinds],
            after_schedule=np.array([[index.get(new, -1) for new in self.targets[kind][1]]
                                     for kind in kinds]),
            springs=np.stack([m.bearing.T for m in modes]), stiffness=self.kh,
            engaged=np.array([kind.engaged for kind in kinds]),
            resets=np.repeat(np.arange(k), 2))

    def event(self, state, which: int, t: float, value: float, rate: float) -> Event:
        """An impact or release of pier j's key at t [s]: |b_j| - d_j [m] and its rate."""
        j, side = self._watched(state)[which]
        return Event("impact" if side else "release", t, side=side or state.key[j],
                     residual_m=abs(value) - self.gap[j],
                     rate_m_s=float(np.sign(value) * rate), support=self.supports[j])

    def on_watch(self, state, which: int, t: float, q, qd):
        j, _ = self._watched(state)[which]
        b = self.modes(state).bearing[:, j]
        event = self.event(state, which, t, float(q @ b), float(qd @ b))
        new = self.after_watch(state, which)
        source, target = self.modes(state), self.modes(new)
        return new, project(source, target, q), project(source, target, qd), event

    def on_schedule(self, state, change, q, qd):
        """Change 2 j + on: bearing j engages (at its current deformation: unstrained) or
        lets go."""
        j, on = divmod(change, 2)
        moving = self.after_schedule(state, change)
        source, target = self.modes(state), self.modes(moving)
        q_new, qd_new = project(source, target, q), project(source, target, qd)
        offset = float(q_new @ target.bearing[:, j]) if on else 0.0
        return (replace(moving, offset=tuple(offset if i == j else s
                                             for i, s in enumerate(state.offset))),
                q_new, qd_new)


@dataclass
class MultiHorizontalResult:
    """The horizontal response of a bridge on the output grid, SI units.

    out : the outputs by name (`OUTPUTS`, each (times, k), column j the bearing of support
        `Bridge.bearing_supports[j]`; the energy (times,) [J])
    coupled : (times, k) bools, whether each bearing couples girder and pier top
    events : the shear keys' impacts and releases (`bridge.contract.Event`)
    backend : which loop ran
    switches : each coupling switch's time [s] and fields and energies on both sides
        (`MultiHorizontalSystem.snapshots`)
    replay : what observing the same solution on other output times needs
        (`analytic.switched.SwitchedRun.replay`; None on the numpy driver)
    """

    out: dict
    coupled: np.ndarray
    events: list
    backend: str
    switches: list
    replay: object = None


def solve_horizontal(bridge, motion, n_modes: int, damping: str, shear_keys: bool,
                     switching: str, vertical_intervals, t_out: np.ndarray, replay=None,
                     snapshots: bool = True, energies: bool = True) -> MultiHorizontalResult:
    """The horizontal response of `bridge` from rest, its bearings' coupling following
    `vertical_intervals` by `switching`. `replay`, the `replay` of a solution of the same
    case on other output times, observes that solution without rescanning for the keys'
    switches; `snapshots` False leaves the coupling switches' fields out (`switches` empty)
    and `energies` False the energy NaN, where only the outputs are wanted."""
    model = MultiHorizontalSystem(bridge, n_modes, damping, shear_keys, t_out, energies)
    engaged, schedule = coupling_schedules(vertical_intervals, model.k, switching)
    start = MultiHorizontalState(engaged, (0,) * model.k, (0.0,) * model.k)
    model.add_kind(start)
    r = model.modes(start).omega.size
    done = run(model, motion_segments(motion, "horizontal"), start, np.zeros(r), np.zeros(r),
               [(t, 2 * j + int(on)) for t, (j, on) in schedule], t_out, replay)
    switches = []
    if snapshots:
        before = model.snapshots([s.before for s in done.scheduled],
                                 [s.q_before for s in done.scheduled],
                                 [s.qd_before for s in done.scheduled])
        after = model.snapshots([s.after for s in done.scheduled],
                                [s.q_after for s in done.scheduled],
                                [s.qd_after for s in done.scheduled])
        switches = [{"time": float(s.time), "before": b, "after": a}
                    for s, b, a in zip(done.scheduled, before, after)]
    return MultiHorizontalResult(model.out, model.coupled, done.events, done.backend,
                                 switches, done.replay)
