"""The state-switching semi-analytical solver (paper §2.2-2.5, DESIGN.md §4-6).

Data flow: the vertical problem is solved first, because it does not depend on the
horizontal one. Its contact force N(t) decides the contact state (Eq 1-2); each switching
instant is located inside the step by Brent's method on the exact solution. The horizontal
response is then integrated state by state, the fields carried across each switch by the
mass-weighted projection of Eq 27-28 (lossless here, see `analytic.basis`).

Between switches each state is linear and its modal equations are integrated exactly
(`analytic.propagate`), so the only approximations are the number of modes and the
switching model itself.
"""
from __future__ import annotations

import bisect
import math
import time as _time
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq

from bridge import GroundMotion, Response

from .basis import project, state_modes, trial_space
from .propagate import ModalSystem

SWITCHING = ("none", "paper", "full")
DAMPING = ("modal", "dashpot", "none")
SCAN_WINDOW = 64          # check points evaluated at once when looking for the next switch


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
        Output time step [s]; default `motion.default_dt()` (T/200 for harmonic motions).
        Switching instants are located independently of it.
    vertical_damping : float
        Modal damping ratio of the vertical modes [-]; 0 by default (DESIGN.md §4).
    """

    switching: str = "full"
    n_modes: int = 5
    damping: str = "modal"
    dt: float | None = None
    vertical_damping: float = 0.0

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


def output_times(t_end: float, dt: float) -> np.ndarray:
    """The output grid 0, dt, 2 dt, ... <= t_end [s], shared with the finite-element solver."""
    n = int(math.floor(t_end / dt + 1e-9))
    return dt * np.arange(n + 1)


# ---- piecewise driver -------------------------------------------------------------------------
def _pieces(segments, ta: float, tb: float):
    """Split [ta, tb] where the ground-acceleration expression changes: (t0, t1, segment|None).

    `segments` are sorted and do not overlap (bridge.GroundMotion.segments); a record has
    one per sample interval, so they are found by bisection.
    """
    starts = [seg.t0 for seg in segments]
    first = max(0, bisect.bisect_right(starts, ta) - 1)
    last = bisect.bisect_left(starts, tb)
    cuts = {ta, tb}
    for seg in segments[first:last + 1]:
        for t in (seg.t0, seg.t1):
            if ta < t < tb:
                cuts.add(t)
    edges = sorted(cuts)
    out = []
    for t0, t1 in zip(edges[:-1], edges[1:]):
        mid = 0.5 * (t0 + t1)
        i = bisect.bisect_right(starts, mid) - 1
        seg = segments[i] if i >= 0 and segments[i].t0 <= mid < segments[i].t1 else None
        out.append((t0, t1, seg))
    return out


def _output_mask(t_out: np.ndarray, ta: float, tb: float, last: bool) -> np.ndarray:
    """Output times in [ta, tb), and tb itself when it ends the record."""
    eps = 1e-12 * max(1.0, tb)
    m = (t_out >= ta - eps) & (t_out < tb - eps)
    if last:
        m |= np.abs(t_out - tb) <= eps
    return m


def _advance(system: ModalSystem, z: np.ndarray, ta: float, tb: float, segments,
             t_out: np.ndarray, record, last: bool) -> np.ndarray:
    """Propagate z from ta to tb, calling record(mask, q, qdot) at the output times inside."""
    for t0, t1, seg in _pieces(segments, ta, tb):
        is_last = last and t1 == tb
        m = _output_mask(t_out, t0, t1, is_last)
        if np.any(m):
            q, qd = system.displacement_velocity(system.propagate(z, seg, t0, t_out[m] - t0))
            record(m, q, qd)
        z = system.propagate(z, seg, t0, np.array([t1 - t0]))[0]
    return z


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
    segments = motion.segments(direction)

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
                                    check_step(modes[state], t_out))
        tb = t_end if t_switch is None else t_switch
        z_b = _advance(systems[state], z, t, tb, segments, t_out, recorder(state),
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


def check_step(modes, t_out: np.ndarray) -> float:
    """Spacing [s] of the scan for sign changes of the gap: a tenth of the shortest period
    among the modes that carry the gap (|b_k| >= 5 % of the largest), and no coarser than
    the output step. The static-correction Ritz modes can carry most of the gap (a stiff
    bearing on a short span: periods of 2 ms with 3 exact modes reaching 19 ms), so the
    number of exact modes alone does not set it."""
    carrying = np.abs(modes.bearing) >= 0.05 * np.max(np.abs(modes.bearing))
    shortest = 2.0 * math.pi / np.max(modes.omega[carrying])
    dt_out = t_out[1] - t_out[0] if t_out.size > 1 else t_out[-1]
    return min(dt_out, shortest / 10.0)


def _find_switch(system: ModalSystem, modes, z, ta: float, t_end: float, segments, state: str,
                 h: float) -> float | None:
    """First time after ta where the gap b(t) = w_girder(0) - u_pier(H) crosses zero.

    In contact N = -K_z b > 0, so separation is b rising through 0; separated, the gap b > 0
    and re-contact is b falling through 0 (Eq 1). Besides sign changes of b on the scan
    grid, each extremum of b between two grid points (a sign change of its rate, which is
    exact too) is checked, so a crossing that goes and comes back within one scan step, a
    graze, is found as well.
    """
    sign = 1.0 if state == "contact" else -1.0   # look for sign * b >= 0

    def gap_at(seg, t0, zs, taus):
        q, qd = system.displacement_velocity(system.propagate(zs, seg, t0, taus))
        return sign * (q @ modes.bearing), sign * (qd @ modes.bearing)

    def value(seg, t0, zs, which):
        return lambda tt: float(gap_at(seg, t0, zs, np.array([tt]))[which][0])

    for t0, t1, seg in _pieces(segments, ta, t_end):
        # scan in windows, so the search stops at the next crossing instead of sampling
        # the whole remaining record after every switch
        npts = max(2, int(math.ceil((t1 - t0) / h)) + 1)
        grid = np.linspace(0.0, t1 - t0, npts)
        for lo in range(0, npts - 1, SCAN_WINDOW):
            taus = grid[lo:lo + SCAN_WINDOW + 1]
            vals, rates = gap_at(seg, t0, z, taus)
            skip = 1 if (lo == 0 and t0 == ta) else 0   # at a switch b = 0: look after it
            crossing = (vals[:-1] < 0.0) & (vals[1:] >= 0.0)
            # near a maximum b is concave, so it stays below both end tangents: only where
            # both tangents reach 0 inside the step can b reach it
            step = np.diff(taus)
            graze = ((rates[:-1] > 0.0) & (rates[1:] < 0.0) & (vals[:-1] < 0.0) & (vals[1:] < 0.0)
                     & (vals[:-1] + rates[:-1] * step >= 0.0) & (vals[1:] - rates[1:] * step >= 0.0))
            for i in np.flatnonzero(crossing | graze):
                if i < skip:
                    continue
                left, right = taus[i], taus[i + 1]
                if crossing[i]:
                    return t0 + brentq(value(seg, t0, z, 0), left, right, xtol=1e-13,
                                       rtol=1e-15, maxiter=200)
                if rates[i] > 0.0 > rates[i + 1] and vals[i] < 0.0 and vals[i + 1] < 0.0:
                    peak = brentq(value(seg, t0, z, 1), left, right, xtol=1e-13, rtol=1e-15,
                                  maxiter=200)
                    if value(seg, t0, z, 0)(peak) >= 0.0:
                        return t0 + brentq(value(seg, t0, z, 0), left, peak, xtol=1e-13,
                                           rtol=1e-15, maxiter=200)
        z = system.propagate(z, seg, t0, np.array([t1 - t0]))[0]
    return None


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


def _horizontal(bridge, motion: GroundMotion, opts: Options, t_out: np.ndarray, intervals):
    n = opts.n_modes
    direction = "horizontal"
    space = trial_space(bridge, direction, n)
    modes = {s: state_modes(bridge, direction, s, n) for s in ("contact", "separated")}
    Kh, zeta = bridge.bearing_kh, bridge.bearing_damping_ratio
    c_h = bearing_dashpot(bridge)
    segments = motion.segments(direction)

    def system_for(state: str, offset: float) -> ModalSystem:
        m = modes[state]
        if opts.damping == "modal":
            C = np.diag(2.0 * zeta * m.omega)
        elif opts.damping == "dashpot" and state == "contact":
            C = c_h * np.outer(m.bearing, m.bearing)
        else:
            C = np.zeros((m.omega.size, m.omega.size))
        # A bearing re-engaged at deformation s0 pulls back only from there: K_h s0 b_k.
        constant = Kh * offset * m.bearing if state == "contact" else np.zeros(m.omega.size)
        return ModalSystem.build(m.omega, C, -m.participation, constant)

    names = ("girder_y", "pier_top_y", "pier_base_moment", "bearing_force_y", "energy")
    out = {k: np.full(t_out.size, np.nan) for k in names}
    coupling = np.empty(t_out.size, dtype=object)

    def energy(state, offset, q, qd):
        """Kinetic, beam strain and bearing strain energy [J] of modal states (rows)."""
        m = modes[state]
        kinetic = 0.5 * np.sum(qd**2, axis=-1)
        strain = 0.5 * np.sum(m.omega**2 * q**2, axis=-1)
        if state == "contact":
            b = q @ m.bearing
            # the contact stiffness holds K_h b^2 / 2 about b = 0; the bearing's own energy
            # is measured from its re-engagement offset
            return kinetic, strain - 0.5 * Kh * b**2, 0.5 * Kh * (b - offset) ** 2
        return kinetic, strain, np.zeros_like(kinetic)

    def recorder(state, offset):
        fm = modes[state]

        def record(m, q, qd):
            out["girder_y"][m] = q @ fm.fields.girder_mid
            out["pier_top_y"][m] = q @ fm.fields.pier_top
            out["pier_base_moment"][m] = q @ fm.fields.pier_base
            if state == "contact":
                spring = Kh * (q @ fm.bearing - offset)
                dash = c_h * (qd @ fm.bearing) if opts.damping == "dashpot" else 0.0
                out["bearing_force_y"][m] = spring + dash
            else:
                out["bearing_force_y"][m] = 0.0
            out["energy"][m] = sum(energy(state, offset, q, qd))
            coupling[m] = "coupled" if state == "contact" else "decoupled"
        return record

    def snapshot(state, offset, q, qd):
        f = modes[state].fields
        kinetic, beam, bearing = energy(state, offset, q, qd)
        return {"state": state, "girder_u": float(q @ f.girder_mid),
                "girder_v": float(qd @ f.girder_mid), "pier_top_u": float(q @ f.pier_top),
                "pier_top_v": float(qd @ f.pier_top), "kinetic_J": float(kinetic),
                "beam_strain_J": float(beam), "bearing_strain_J": float(bearing)}

    r0 = modes[intervals[0][2]].omega.size
    q, qd = np.zeros(r0), np.zeros(r0)
    prev, offset = None, 0.0
    switches = []
    for k, (t0, t1, state) in enumerate(intervals):
        if prev is not None and prev != state:
            before = snapshot(prev, offset, q, qd)
            q = project(space, modes[prev], modes[state], q)
            qd = project(space, modes[prev], modes[state], qd)
            offset = float(q @ modes[state].bearing) if state == "contact" else 0.0
            switches.append({"time": float(t0), "before": before,
                             "after": snapshot(state, offset, q, qd)})
        system = system_for(state, offset)
        z = system.to_modal(q, qd)
        z = _advance(system, z, t0, t1, segments, t_out, recorder(state, offset),
                     last=k == len(intervals) - 1)
        qq, qqd = system.displacement_velocity(z[None, :])
        q, qd, prev = qq[0], qqd[0], state
    return out, coupling, switches


# ---- public entry point -----------------------------------------------------------------------
def solve(bridge, motion: GroundMotion, **options) -> Response:
    """Response of `bridge` to `motion` by the state-switching semi-analytical method.

    Parameters
    ----------
    bridge : bridge.Bridge
    motion : bridge.GroundMotion
    **options
        Keywords of `Options`: switching ("full"), n_modes (5), damping ("modal"), dt,
        vertical_damping (0).

    Returns
    -------
    bridge.Response
        Columns of `bridge.COLUMNS` on the grid 0, dt, ... t_end; meta["events"] lists the
        separations and re-contacts, each located to about 1e-12 s.
    """
    opts = Options(**options)
    start = _time.perf_counter()
    dt = opts.dt if opts.dt is not None else motion.default_dt()
    t_out = output_times(motion.t_end, dt)
    if t_out.size < 2:
        raise ValueError(f"dt = {dt} s leaves less than one step before t_end = {motion.t_end} s")
    vertical = _vertical(bridge, motion, opts, t_out)
    intervals = _coupling_intervals(vertical, opts.switching, float(t_out[-1]))
    horizontal, coupling, switches = _horizontal(bridge, motion, opts, t_out, intervals)
    meta = {
        "solver": "analytic",
        "options": {**asdict(opts), "dt": dt},
        "bridge": bridge.to_dict(),
        "motion": motion.describe(),
        "events": vertical.events,
        "static_contact_force_N": vertical.static_force,
        "bearing_dashpot_N_s_per_m": bearing_dashpot(bridge),
        "coupling_intervals": [(float(a), float(b), s) for a, b, s in intervals],
        "horizontal_switches": switches,
        "wall_time_s": _time.perf_counter() - start,
    }
    return Response.from_arrays(
        t_out, meta,
        girder_y=horizontal["girder_y"], pier_top_y=horizontal["pier_top_y"],
        bearing_y=horizontal["girder_y"] - horizontal["pier_top_y"],
        girder_z=vertical.girder_z, pier_top_z=vertical.pier_top_z,
        contact_force=vertical.contact_force, pier_base_moment=horizontal["pier_base_moment"],
        shear_key_force=np.zeros(t_out.size), state=vertical.state,
        coupling=coupling, bearing_force_y=horizontal["bearing_force_y"],
        horizontal_energy=horizontal["energy"],
    )
