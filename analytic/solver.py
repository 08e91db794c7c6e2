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
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from bridge import GroundMotion, Response
from bridge.capacity import demand_columns

from .basis import coupled_modes, project, state_modes, trial_space
from .propagate import LinearRun, ModalSystem

SWITCHING = ("none", "paper", "full")
DAMPING = ("modal", "dashpot", "none")
SCAN_WINDOW = 64          # check points evaluated at once when looking for the next switch ...
MAX_SCAN_WINDOW = 1024    # ... growing up to this many while no switch is found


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


#: The paper's retained set: five modes per state. The output (and OpenSees') step must
#: resolve all of them whatever n_modes is, so that a peak read off the grid is a peak.
RESOLVED_MODES = 5
SAMPLES_PER_PERIOD = 4


@lru_cache(maxsize=64)
def coarsest_step(bridge) -> float:
    """The largest output step [s] allowed: a quarter of the shortest period among the five
    lowest modes of every state and direction (15.5 ms at the baseline, so 3.9 ms).

    The analytic time integration is exact at any step, but a peak read off a grid coarser
    than this misses the retained modes' extremes, and OpenSees' Newmark step loses them."""
    from .modes import periods
    shortest = min(float(np.min(periods(bridge, d, s, RESOLVED_MODES)))
                   for d in ("horizontal", "vertical") for s in ("contact", "separated"))
    return shortest / SAMPLES_PER_PERIOD


def check_step(bridge, motion, dt: float, name: str = "dt") -> None:
    """Refuse a step too coarse for the retained modes, or a motion shorter than one step."""
    limit = coarsest_step(bridge)
    if dt > limit * (1.0 + 1e-12):
        raise ValueError(f"{name} = {dt:.4g} s is too coarse: it must be <= {limit:.4g} s, a "
                         f"quarter of the shortest period of the {RESOLVED_MODES} lowest modes "
                         "of each state, or the grid misses their peaks")
    if motion.t_end < dt:
        raise ValueError(f"the motion ends at t_end = {motion.t_end:.4g} s, before one step of "
                         f"{name} = {dt:.4g} s")


def default_step(bridge, motion) -> float:
    """The output step [s] when none is given: the motion's (T/200 for a harmonic one, the
    sample interval of a record), refined to `coarsest_step` for a stiff bridge."""
    return min(motion.default_dt(), coarsest_step(bridge))


def make_options(cls, options: dict):
    """`cls(**options)`, with an unknown keyword reported as a ValueError naming it."""
    from dataclasses import fields
    known = [f.name for f in fields(cls)]
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise ValueError(f"unknown option(s) {unknown}; known: {known}")
    return cls(**options)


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


def merge_runs(segments) -> list:
    """The motion's segments with each stretch of consecutive linear pieces of equal length
    (a record's samples) merged into one `LinearRun`, which `ModalSystem.propagate` marches
    through at once instead of piece by piece (done once per solve)."""
    out, group = [], []

    def flush():
        if len(group) >= 2:
            run = LinearRun(group[0].t0, group[0].t1 - group[0].t0,
                            np.array([seg.const for seg in group]),
                            np.array([seg.slope for seg in group]))
            out.append(run)
        else:
            out.extend(group)
        group.clear()

    for seg in segments:
        if seg.terms:
            flush()
            out.append(seg)
            continue
        if group:
            h = group[-1].t1 - group[-1].t0
            if not (abs(seg.t0 - group[-1].t1) <= 1e-12 * max(1.0, seg.t0)
                    and abs((seg.t1 - seg.t0) - h) <= 1e-9 * h):
                flush()
        group.append(seg)
    flush()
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
        # the output times and the end of the piece in one evaluation
        zs = system.propagate(z, seg, t0, np.append(t_out[m] - t0, t1 - t0))
        if np.any(m):
            q, qd = system.displacement_velocity(zs[:-1])
            record(m, q, qd)
        z = zs[-1]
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


def scan_step(modes, t_out: np.ndarray) -> float:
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
    and re-contact is b falling through 0 (Eq 1).
    """
    sign = 1.0 if state == "contact" else -1.0
    hit = _find_crossing(system, [Watch(modes.bearing, 0.0, sign)], z, ta, t_end, segments, h)
    return None if hit is None else hit[0]


@dataclass(frozen=True)
class Watch:
    """A switching function sign * (vector . q - level), watched for rising through zero.

    vector : (r,) modal coefficients of the watched quantity (a bearing deformation [m/m])
    level : its threshold [m]; sign : +1 or -1
    """

    vector: np.ndarray
    level: float
    sign: float


def hermite_root(a: float, b: float, fa: float, fb: float, da: float, db: float) -> float:
    """A root in [a, b] of the cubic Hermite interpolant of f (fa < 0 <= fb, rates da, db),
    within O((b - a)^4) of the true root: a start for Newton's method. Bisection of the
    cubic, cheap next to one evaluation of the exact solution."""
    h = b - a

    def cubic(s):
        h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
        h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
        return h00 * fa + h10 * h * da + h01 * fb + h11 * h * db

    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if cubic(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    return a + 0.5 * (lo + hi) * h


def _find_crossing(system: ModalSystem, watches: list[Watch], z, ta: float, t_end: float,
                   segments, h: float) -> tuple[float, int] | None:
    """First time after ta, and which watch, where a switching function reaches zero rising.

    Besides sign changes on the scan grid of spacing h, each extremum of a function between
    two grid points (a sign change of its rate, which is exact too) is checked, so a crossing
    that goes and comes back within one scan step, a graze, is found as well. Every instant
    is polished by Brent's method on the exact solution to about 1e-13 s.
    """
    vectors = np.stack([w.vector for w in watches], axis=1)            # (r, w)
    levels = np.array([w.level for w in watches])
    signs = np.array([w.sign for w in watches])
    observe = system.observer(vectors)
    nw = len(watches)

    def values(seg, t0, zs, taus):
        x = (system.propagate(zs, seg, t0, taus) @ observe).real
        return signs * (x[:, :nw] - levels), signs * x[:, nw:]

    def value(seg, t0, zs, which, j):
        return lambda tt: float(values(seg, t0, zs, np.array([tt]))[which][0, j])

    def polish(seg, t0, zs, which, j, left, right):
        return brentq(value(seg, t0, zs, which, j), left, right, xtol=1e-13, rtol=1e-15,
                      maxiter=200)

    def newton(seg, t0, zs, j, left, right, f_left, f_right, rate_left, rate_right):
        """The root of watch j in [left, right] (f_left < 0 <= f_right): Newton's method
        with the exact rate, kept inside the shrinking bracket (bisection otherwise), from
        the root of the cubic Hermite interpolant of the scan's values and rates. It needs
        2-3 evaluations where Brent's method needs 10 or more."""
        t = hermite_root(left, right, f_left, f_right, rate_left, rate_right)
        for _ in range(100):
            v, r = values(seg, t0, zs, np.array([t]))
            v, r = float(v[0, j]), float(r[0, j])
            if v < 0.0:
                left = t
            else:
                right = t
            step = v / r if r != 0.0 else math.inf
            t_new = t - step
            if not left < t_new < right:
                t_new = 0.5 * (left + right)
            if abs(t_new - t) <= 1e-13 or right - left <= 1e-13:
                return t_new
            t = t_new
        return t

    for t0, t1, seg in _pieces(segments, ta, t_end):
        # scan in windows, so the search stops at the next crossing instead of sampling
        # the whole remaining record after every switch
        npts = max(2, int(math.ceil((t1 - t0) / h)) + 1)
        grid = np.linspace(0.0, t1 - t0, npts)
        lo, window = 0, SCAN_WINDOW
        while lo < npts - 1:
            taus = grid[lo:lo + window + 1]
            first = lo == 0
            # a window without a crossing doubles the next one: few, large array operations
            # where events are sparse, small ones where they are dense
            lo, window = lo + window, min(2 * window, MAX_SCAN_WINDOW)
            vals, rates = values(seg, t0, z, taus)                       # (nt, w)
            crossing = (vals[:-1] < 0.0) & (vals[1:] >= 0.0)
            # near a maximum f is concave, so it stays below both end tangents: only where
            # both tangents reach 0 inside the step can f reach it
            step = np.diff(taus)[:, None]
            graze = ((rates[:-1] > 0.0) & (rates[1:] < 0.0) & (vals[:-1] < 0.0) & (vals[1:] < 0.0)
                     & (vals[:-1] + rates[:-1] * step >= 0.0)
                     & (vals[1:] - rates[1:] * step >= 0.0))
            if first and t0 == ta:
                # a function that is zero at ta has just switched: look after it
                scale = np.maximum(np.abs(levels), np.max(np.abs(vals), axis=0))
                just = np.abs(vals[0]) <= 1e-9 * np.maximum(scale, 1e-300)
                crossing[0] &= ~just
                graze[0] &= ~just
            best = None
            for i, j in zip(*np.nonzero(crossing | graze)):
                left, right = taus[i], taus[i + 1]
                if best is not None and left >= best[0]:
                    continue
                if crossing[i, j]:
                    t_hit = newton(seg, t0, z, j, left, right, vals[i, j], vals[i + 1, j],
                                   rates[i, j], rates[i + 1, j])
                else:
                    peak = polish(seg, t0, z, 1, j, left, right)
                    if value(seg, t0, z, 0, j)(peak) < 0.0:
                        continue
                    t_hit = polish(seg, t0, z, 0, j, left, peak)
                if best is None or t_hit < best[0]:
                    best = (t_hit, int(j))
            if best is not None:
                return t0 + best[0], best[1]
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
                hit = _find_crossing(system, _key_watches(m, key, d), z, t, t1, segments,
                                     scan_step(m, t_out))
            tb = t1 if hit is None else hit[0]
            z = _advance(system, z, t, tb, segments, t_out, recorder(on, key, offset),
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
