"""The state-switching semi-analytical solver (paper §2.2-2.5, DESIGN.md §4-6).

Data flow: the vertical problem is solved first, because it does not depend on the
horizontal one. Its contact force N(t) decides the contact state (Eq 1-2); each switching
instant is located inside the step on the exact solution (`analytic.events`). The
horizontal response is then integrated state by state, with the shear-key impacts and
releases (Eq 34) as further switches, the fields carried across each switch by the
mass-weighted projection of Eq 27-28 (lossless here, see `analytic.basis`).

Between switches each state is linear and its modal equations are integrated exactly
(`analytic.propagate`, driven piece by piece of the ground motion by `analytic.pieces`),
so the only approximations are the number of modes and the switching model itself.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import asdict, dataclass

import numpy as np

from bridge import GroundMotion, Response
from bridge.capacity import demand_columns

from .basis import coupled_modes, project, state_modes, trial_space
from .events import Watch, find_crossing, scan_step
from .pieces import advance, merge_runs
from .propagate import ModalSystem
from .timegrid import check_step, default_step, output_times

SWITCHING = ("none", "paper", "full")
DAMPING = ("modal", "dashpot", "none")


@dataclass(frozen=True)
class Options:
    """Options of `analytic.solve` (validated on construction).

    switching : {"full", "paper", "none"}
        How the horizontal coupling follows the vertical contact. "full" (the default):
        every separation decouples the bearing horizontally and every re-contact re-engages
        it, unstrained at the landing position (an unbonded bearing). It is the default
        because it is the only policy consistent with the vertical model, in which the girder
        always lands back on the bearing (Eq 1). "paper": after the first separation t_1
        (Eq 2) the system stays separated horizontally (the paper's §2.4 assumption).
        "none": the linear model, a bilateral vertical spring (N may become negative) and
        the horizontal bearing engaged throughout.
    n_modes : int
        Exact modes per state and member, 5 by default as in the paper. With the static
        shapes in the trial space that is converged: at the baseline, T = 0.2 s, every peak
        is within 0.2 % of the 20-mode result and the switching instants within 1e-4 s
        (reports/convergence_modes.md).
    damping : {"modal", "dashpot", "none"}
        Horizontal damping. "modal": zeta 2 omega_k on every mode of the current state
        (the paper's Eq 15). "dashpot": a bearing dashpot c_h = 2 zeta K_h / omega_1 (see
        `bearing_dashpot`), projected onto the modes, active only while the bearing is
        engaged. "none": undamped.
    dt : float or None
        Output time step [s]; default `default_step` (T/200 for harmonic motions, finer for a
        stiff bridge). A step coarser than `coarsest_step` is refused. Switching instants
        are located independently of it.
    vertical_damping : float
        Modal damping ratio of the vertical modes [-]; 0 by default (DESIGN.md §4).
    shear_keys : bool
        Model the shear-key collisions (Eq 34-36): cushions of stiffness K_p at gap d on both
        sides. Off by default, as in `fem.solve`, so that the Table 1 comparison isolates the
        bearing's switching; `shear_key_force` is 0 without them.
    """

    switching: str = "full"
    n_modes: int = 5
    damping: str = "modal"
    dt: float | None = None
    vertical_damping: float = 0.0
    shear_keys: bool = False

    def __post_init__(self) -> None:
        if self.switching not in SWITCHING:
            raise ValueError(f"switching must be one of {SWITCHING}, got {self.switching!r}")
        if self.damping not in DAMPING:
            raise ValueError(f"damping must be one of {DAMPING}, got {self.damping!r}")
        if isinstance(self.n_modes, bool) or not isinstance(self.n_modes, int) \
                or not 1 <= self.n_modes <= 60:
            raise ValueError(f"n_modes must be an integer in [1, 60], got {self.n_modes!r}")
        if self.dt is not None and not (isinstance(self.dt, (int, float)) and self.dt > 0
                                        and math.isfinite(self.dt)):
            raise ValueError(f"dt must be a number > 0 [s], got {self.dt!r}")
        if not (isinstance(self.vertical_damping, (int, float))
                and 0.0 <= self.vertical_damping < 1.0):
            raise ValueError(f"vertical_damping must be in [0, 1), got {self.vertical_damping!r}")
        if not isinstance(self.shear_keys, bool):
            raise ValueError(f"shear_keys must be True or False, got {self.shear_keys!r}")


def bearing_dashpot(bridge) -> float:
    """Bearing dashpot c_h [N s/m]: 2 zeta K_h / omega_1 (assumed; the paper gives only zeta).

    The loss factor of the Kelvin-Voigt bearing equals 2 zeta at the first horizontal
    contact-state frequency omega_1.
    """
    from .modes import contact_frequencies
    from .members import members
    girder, pier, K = members(bridge, "horizontal")
    omega1 = contact_frequencies(girder, pier, K, 1)[0]
    return 2.0 * bridge.bearing_damping_ratio * bridge.bearing_kh / omega1


def make_options(cls, options: dict):
    """`cls(**options)`, with an unknown keyword reported as a ValueError naming it."""
    from dataclasses import fields
    known = [f.name for f in fields(cls)]
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise ValueError(f"unknown option(s) {unknown}; known: {known}")
    return cls(**options)


# ---- vertical ---------------------------------------------------------------------------------
@dataclass
class _Vertical:
    intervals: list          # (t0, t1, state)
    events: list             # {"time", "kind"}
    girder_z: np.ndarray
    pier_top_z: np.ndarray
    contact_force: np.ndarray
    state: np.ndarray
    static_force: float


def _vertical(bridge, motion: GroundMotion, opts: Options, t_out: np.ndarray) -> _Vertical:
    n = opts.n_modes
    direction = "vertical"
    space = trial_space(bridge, direction, n)
    modes = {s: state_modes(bridge, direction, s, n) for s in ("contact", "separated")}
    Kz, g = bridge.bearing_kz, bridge.gravity
    systems = {}
    for s, m in modes.items():
        C = np.diag(2.0 * opts.vertical_damping * m.omega)
        # Gravity is a constant uniform load -g (DESIGN.md §4), the ground one -B''(t).
        systems[s] = ModalSystem.build(m.omega, C, -m.participation, -g * m.participation)
    segments = merge_runs(motion.segments(direction))

    # start at rest in the static equilibrium of the contact state (exact: V holds it)
    c = modes["contact"]
    q_static = -g * c.participation / c.omega**2
    ref_girder = float(c.fields.girder_mid @ q_static)
    ref_pier = float(c.fields.pier_top @ q_static)
    static_force = float(-Kz * (c.bearing @ q_static))

    out = {k: np.full(t_out.size, np.nan) for k in ("girder_z", "pier_top_z", "contact_force")}
    state_col = np.empty(t_out.size, dtype=object)

    def recorder(state):
        fm = modes[state].fields

        def record(m, q, qd):
            out["girder_z"][m] = q @ fm.girder_mid - ref_girder
            out["pier_top_z"][m] = q @ fm.pier_top - ref_pier
            gap = q @ fm.bearing
            out["contact_force"][m] = -Kz * gap if state == "contact" else 0.0
            state_col[m] = state
        return record

    t_end = t_out[-1]
    state = "contact"
    z = systems[state].to_modal(q_static, np.zeros_like(q_static))
    t = 0.0
    intervals, events = [], []
    while t < t_end - 1e-12:
        if opts.switching == "none":
            t_switch = None
        else:
            t_switch = _find_switch(systems[state], modes[state], z, t, t_end, segments, state,
                                    scan_step(modes[state], t_out))
        tb = t_end if t_switch is None else t_switch
        z_b = advance(systems[state], z, t, tb, segments, t_out, recorder(state),
                       last=t_switch is None)
        intervals.append((t, tb, state))
        if t_switch is None:
            break
        q, qd = systems[state].displacement_velocity(z_b[None, :])
        new = "separated" if state == "contact" else "contact"
        # gap / gap rate at the located instant is its timing error [s]
        events.append({"time": float(t_switch),
                       "kind": "separation" if new == "separated" else "recontact",
                       "gap_m": float(q[0] @ modes[state].bearing),
                       "gap_rate_m_s": float(qd[0] @ modes[state].bearing)})
        q_new = project(space, modes[state], modes[new], q[0])
        qd_new = project(space, modes[state], modes[new], qd[0])
        state, t = new, t_switch
        z = systems[state].to_modal(q_new, qd_new)
    return _Vertical(intervals, events, out["girder_z"], out["pier_top_z"], out["contact_force"],
                     state_col, static_force)


def _find_switch(system: ModalSystem, modes, z, ta: float, t_end: float, segments, state: str,
                 h: float) -> float | None:
    """First time after ta where the gap b(t) = w_girder(0) - u_pier(H) crosses zero.

    In contact N = -K_z b > 0, so separation is b rising through 0; separated, the gap b > 0
    and re-contact is b falling through 0 (Eq 1).
    """
    sign = 1.0 if state == "contact" else -1.0
    hit = find_crossing(system, [Watch(modes.bearing, 0.0, sign)], z, ta, t_end, segments, h)
    return None if hit is None else hit[0]


# ---- horizontal -------------------------------------------------------------------------------
def _coupling_intervals(vertical: _Vertical, switching: str, t_end: float):
    """Horizontal coupling per interval, (t0, t1, state), from the vertical contact history."""
    if switching == "none":
        return [(0.0, t_end, "contact")]
    if switching == "paper":
        first = next((ev["time"] for ev in vertical.events if ev["kind"] == "separation"), None)
        if first is None:
            return [(0.0, t_end, "contact")]
        return [(0.0, first, "contact"), (first, t_end, "separated")]
    return [(t0, t1, s) for t0, t1, s in vertical.intervals]


def _key_watches(modes, key: int, d: float) -> list[Watch]:
    """Switching functions of the shear keys (Eq 34): with no key engaged, b - d and -b - d
    rising (impact on the + or - key); with key s engaged, its cushion force K_p (s b - d)
    falling to zero (release; the cushion is compression-only)."""
    if key == 0:
        return [Watch(modes.bearing, d, 1.0), Watch(modes.bearing, -d, -1.0)]
    return [Watch(modes.bearing, key * d, -float(key))]


def _horizontal(bridge, motion: GroundMotion, opts: Options, t_out: np.ndarray, intervals):
    """Horizontal response over the bearing's coupling intervals, with shear-key events.

    A state is (bearing engaged, key engaged: 0, +1 or -1). Bearing and key act on the same
    relative displacement b = y_girder(0) - y_pier(H), so each state is the coupled problem
    of Eq 8-13 with stiffness K = K_h [bearing] + K_p [key] and a constant load from the
    springs' offsets (the bearing's re-engagement deformation s0, the key's gap +-d). The
    key-engaged states' exact modes join the trial space, so impact and release are switches
    like the vertical ones: located on the exact solution, the fields projected losslessly.
    This replaces the paper's convolution integral equation (Eq 35-36), which it solves
    exactly in the limit of a fine time step.
    """
    n = opts.n_modes
    direction = "horizontal"
    Kh, zeta = bridge.bearing_kh, bridge.bearing_damping_ratio
    Kp, d = bridge.shear_key_kp, bridge.shear_key_gap
    extra = (Kp, Kh + Kp) if opts.shear_keys else ()
    space = trial_space(bridge, direction, n, extra)
    c_h = bearing_dashpot(bridge)
    segments = merge_runs(motion.segments(direction))

    def modes_of(on: bool, key: int):
        return coupled_modes(bridge, direction, Kh * on + Kp * (key != 0), n, extra)

    unloaded = {}

    def system_for(on: bool, key: int, offset: float) -> ModalSystem:
        m = modes_of(on, key)
        if (on, key) not in unloaded:
            if opts.damping == "modal":
                C = np.diag(2.0 * zeta * m.omega)
            elif opts.damping == "dashpot" and on:
                C = c_h * np.outer(m.bearing, m.bearing)
            else:
                C = np.zeros((m.omega.size, m.omega.size))
            unloaded[(on, key)] = ModalSystem.build(m.omega, C, -m.participation,
                                                    np.zeros(m.omega.size))
        # A spring engaged at deformation s pulls back only from there: K s b_k. The bearing
        # re-engages at its landing deformation s0, a key at its gap +-d.
        return unloaded[(on, key)].with_constant((Kh * offset * on + Kp * key * d) * m.bearing)

    names = ("girder_y", "pier_top_y", "pier_base_moment", "bearing_force_y", "energy",
             "shear_key_force")
    out = {k: np.full(t_out.size, np.nan) for k in names}
    coupling = np.empty(t_out.size, dtype=object)

    def energy(on, key, offset, q, qd):
        """Kinetic, beam strain and spring (bearing + key) strain energy [J] of modal states."""
        m = modes_of(on, key)
        kinetic = 0.5 * np.sum(qd**2, axis=-1)
        strain = 0.5 * np.sum(m.omega**2 * q**2, axis=-1)
        b = q @ m.bearing
        # the state's stiffness holds K b^2 / 2 about b = 0; each spring's own energy is
        # measured from its offset
        beam = strain - 0.5 * m.coupling * b**2
        springs = 0.5 * Kh * on * (b - offset) ** 2 + 0.5 * Kp * (key != 0) * (b - key * d) ** 2
        return kinetic, beam, springs

    def recorder(on, key, offset):
        fm = modes_of(on, key)

        def record(m, q, qd):
            b = q @ fm.bearing
            out["girder_y"][m] = q @ fm.fields.girder_mid
            out["pier_top_y"][m] = q @ fm.fields.pier_top
            out["pier_base_moment"][m] = q @ fm.fields.pier_base
            spring = Kh * (b - offset) if on else 0.0
            dash = c_h * (qd @ fm.bearing) if (on and opts.damping == "dashpot") else 0.0
            out["bearing_force_y"][m] = spring + dash
            out["shear_key_force"][m] = Kp * (key * b - d) if key else 0.0
            out["energy"][m] = sum(energy(on, key, offset, q, qd))
            coupling[m] = "coupled" if on else "decoupled"
        return record

    def snapshot(on, key, offset, q, qd):
        f = modes_of(on, key).fields
        kinetic, beam, springs = energy(on, key, offset, q, qd)
        return {"state": "contact" if on else "separated", "key": key,
                "girder_u": float(q @ f.girder_mid), "girder_v": float(qd @ f.girder_mid),
                "pier_top_u": float(q @ f.pier_top), "pier_top_v": float(qd @ f.pier_top),
                "kinetic_J": float(kinetic), "beam_strain_J": float(beam),
                "bearing_strain_J": float(springs)}

    def moved(old, new, q, qd):
        return (project(space, modes_of(*old), modes_of(*new), q),
                project(space, modes_of(*old), modes_of(*new), qd))

    r0 = modes_of(intervals[0][2] == "contact", 0).omega.size
    q, qd = np.zeros(r0), np.zeros(r0)
    prev, key, offset = None, 0, 0.0
    switches, key_events = [], []
    for k, (t0, t1, state) in enumerate(intervals):
        on = state == "contact"
        if prev is not None and prev != on:
            before = snapshot(prev, key, offset, q, qd)
            q, qd = moved((prev, key), (on, key), q, qd)
            offset = float(q @ modes_of(on, key).bearing) if on else 0.0
            switches.append({"time": float(t0), "before": before,
                             "after": snapshot(on, key, offset, q, qd)})
        t, last_interval = t0, k == len(intervals) - 1
        while True:
            system = system_for(on, key, offset)
            z = system.to_modal(q, qd)
            hit = None
            if opts.shear_keys:
                m = modes_of(on, key)
                hit = find_crossing(system, _key_watches(m, key, d), z, t, t1, segments,
                                     scan_step(m, t_out))
            tb = t1 if hit is None else hit[0]
            z = advance(system, z, t, tb, segments, t_out, recorder(on, key, offset),
                         last=last_interval and hit is None)
            qq, qqd = system.displacement_velocity(z[None, :])
            q, qd = qq[0], qqd[0]
            if hit is None:
                break
            new_key = (1 if hit[1] == 0 else -1) if key == 0 else 0
            side = "+" if (new_key or key) > 0 else "-"
            b_k = modes_of(on, key).bearing
            # |b| - d and its rate at the located instant: their ratio is the timing error [s]
            key_events.append({"time": float(tb),
                               "kind": f"key{side} {'impact' if new_key else 'release'}",
                               "gap_m": float(abs(q @ b_k) - d),
                               "gap_rate_m_s": float(np.sign(q @ b_k) * (qd @ b_k))})
            q, qd = moved((on, key), (on, new_key), q, qd)
            key, t = new_key, tb
        prev = on
    return out, coupling, switches, key_events


# ---- public entry point -----------------------------------------------------------------------
def solve(bridge, motion: GroundMotion, **options) -> Response:
    """Response of `bridge` to `motion` by the state-switching semi-analytical method.

    Parameters
    ----------
    bridge : bridge.Bridge
    motion : bridge.GroundMotion
    **options
        Keywords of `Options`: switching ("full"), n_modes (5), damping ("modal"), dt,
        vertical_damping (0), shear_keys (False).

    Returns
    -------
    bridge.Response
        Columns of `bridge.COLUMNS` on the grid 0, dt, ... t_end; meta["events"] lists the
        separations and re-contacts, each located to about 1e-12 s.
    """
    opts = make_options(Options, options)
    start = _time.perf_counter()
    dt = opts.dt if opts.dt is not None else default_step(bridge, motion)
    check_step(bridge, motion, dt)
    t_out = output_times(motion.t_end, dt)
    vertical = _vertical(bridge, motion, opts, t_out)
    intervals = _coupling_intervals(vertical, opts.switching, float(t_out[-1]))
    horizontal, coupling, switches, key_events = _horizontal(bridge, motion, opts, t_out,
                                                             intervals)
    dcr, capacities = demand_columns(bridge, horizontal["pier_base_moment"],
                                     horizontal["shear_key_force"], vertical.contact_force)
    meta = {
        "solver": "analytic",
        "options": {**asdict(opts), "dt": dt},
        "bridge": bridge.to_dict(),
        "motion": motion.describe(),
        "events": sorted(vertical.events + key_events, key=lambda ev: ev["time"]),
        "static_contact_force_N": vertical.static_force,
        "bearing_dashpot_N_s_per_m": bearing_dashpot(bridge),
        "coupling_intervals": [(float(a), float(b), s) for a, b, s in intervals],
        "horizontal_switches": switches,
        **capacities,
        "wall_time_s": _time.perf_counter() - start,
    }
    return Response.from_arrays(
        t_out, meta,
        girder_y=horizontal["girder_y"], pier_top_y=horizontal["pier_top_y"],
        bearing_y=horizontal["girder_y"] - horizontal["pier_top_y"],
        girder_z=vertical.girder_z, pier_top_z=vertical.pier_top_z,
        contact_force=vertical.contact_force, pier_base_moment=horizontal["pier_base_moment"],
        shear_key_force=horizontal["shear_key_force"], state=vertical.state,
        coupling=coupling, bearing_force_y=horizontal["bearing_force_y"],
        horizontal_energy=horizontal["energy"], **dcr,
    )
