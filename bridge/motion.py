"""Ground motions shared by both solvers (docs/model.md §3).

A `GroundMotion` gives the horizontal (y) and vertical (z) ground accelerations [m/s2] as
functions of time [s]. Besides point values, it describes itself as a list of `Segment`s on
which each component is an exact closed-form expression (constant + ramp + complex
exponentials). The analytic solver integrates those expressions exactly; the finite-element
solver samples them on its own time grid.
"""
from __future__ import annotations

import dataclasses

import hashlib
import math
from dataclasses import dataclass, field
from typing import ClassVar, Literal

import numpy as np

from . import checks
from .parameters import EXCITATION

Direction = Literal["horizontal", "vertical"]
DIRECTIONS: tuple[str, str] = ("horizontal", "vertical")


def dynamic_vh(period: float, alpha: float = EXCITATION["vh_alpha"],
               beta: float = EXCITATION["vh_beta"]) -> float:
    """Period-dependent V/H ratio of the paper's Eq 29 (near-field, hard soil).

    Parameters
    ----------
    period : float
        Excitation period T [s].
    alpha : float
        Peak V/H ratio [-] (paper: 1.5).
    beta : float
        Linear attenuation coefficient [1/s] (paper: 5).

    Notes
    -----
    lambda = alpha for T < 0.1 s; alpha - beta (T - 0.1) for 0.1 <= T < 0.3 s; 0.5 for T >= 0.3 s.
    """
    if period < 0.1:
        return alpha
    if period < 0.3:
        return alpha - beta * (period - 0.1)
    return 0.5


@dataclass(frozen=True)
class Segment:
    """One interval [t0, t1) on which a ground acceleration is a closed-form expression.

    a(t0 + tau) = const + slope * tau + sum_j Re-paired coef_j * exp(rate_j * tau),
    where the exponential terms come in complex-conjugate pairs so the sum is real.
    Units: const [m/s2], slope [m/s3], coef [m/s2], rate [1/s].
    """

    t0: float
    t1: float
    const: float = 0.0
    slope: float = 0.0
    terms: tuple[tuple[complex, complex], ...] = ()

    def value(self, t: np.ndarray) -> np.ndarray:
        tau = np.asarray(t, dtype=float) - self.t0
        out = self.const + self.slope * tau + 0.0j
        for coef, rate in self.terms:
            out = out + coef * np.exp(rate * tau)
        return out.real


def _sine_terms(amplitude: float, omega: float, phase: float) -> tuple[tuple[complex, complex], ...]:
    """amplitude * sin(omega tau + phase) as two complex exponentials in tau."""
    c = amplitude * np.exp(1j * phase) / 2j
    return ((complex(c), complex(1j * omega)), (complex(np.conj(c)), complex(-1j * omega)))


@dataclass(frozen=True)
class GroundMotion:
    """Uniform bidirectional ground acceleration: horizontal D''(t) in y, vertical B''(t) in z.

    The interface both solvers use; one subclass per kind holds what that kind needs
    (`HarmonicMotion`, `SampledMotion`). Build one with `GroundMotion.harmonic(...)`,
    `.sampled(...)`, `.pulse(...)`, `.from_at2(...)` or `.from_table(...)`.

    Attributes
    ----------
    t_end : float
        End of the analysis [s].
    kind : str
        "harmonic" or "sampled" (a class attribute, for descriptions).
    """

    kind: ClassVar[str] = "abstract"
    t_end: float

    # ---- construction -------------------------------------------------------------------
    @classmethod
    def harmonic(
        cls,
        period: float,
        amplitude: float = EXCITATION["amplitude"],
        vh: float | str = EXCITATION["vh"],
        duration: float = EXCITATION["duration"],
        delay: float = 0.0,
        t_end: float = EXCITATION["t_end"],
    ) -> "GroundMotion":
        """Harmonic bidirectional motion of docs/model.md §3.

        D''(t) = amplitude sin(2 pi t / T) for 0 <= t < duration;
        B''(t) = vh amplitude sin(2 pi (t - delay) / T) for delay <= t < delay + duration.

        Parameters
        ----------
        period : float
            Excitation period T [s], > 0.
        amplitude : float
            Horizontal peak acceleration a_H [m/s2], >= 0 (paper: 5.10).
        vh : float or "dynamic"
            V/H ratio [-], >= 0 (paper: 0.65), or "dynamic" for the paper's Eq 29 at `period`.
            0 switches the vertical excitation off.
        duration : float
            Length of the harmonic input [s], > 0.
        delay : float
            Arrival-time difference t_cr of the vertical component [s], >= 0.
        t_end : float
            End of the analysis [s], > 0.
        """
        _check_positive("period", period)
        _check_non_negative("amplitude", amplitude)
        _check_positive("duration", duration)
        _check_non_negative("delay", delay)
        _check_positive("t_end", t_end)
        if isinstance(vh, str):
            if vh != "dynamic":
                raise ValueError(f"GroundMotion.vh must be a number or 'dynamic', got {vh!r}")
            ratio, model = dynamic_vh(period), "dynamic"
        else:
            _check_non_negative("vh", vh)
            ratio, model = float(vh), "fixed"
        return HarmonicMotion(t_end=float(t_end), period=float(period),
                              amplitude=float(amplitude), vh=ratio, vh_model=model,
                              duration=float(duration), delay=float(delay))

    @classmethod
    def sampled(cls, t, ag_h, ag_v=None) -> "GroundMotion":
        """A recorded or synthetic accelerogram, linear between samples.

        Parameters
        ----------
        t : array_like
            Strictly increasing sample times [s], starting at 0.
        ag_h : array_like
            Horizontal ground acceleration at `t` [m/s2].
        ag_v : array_like, optional
            Vertical ground acceleration at `t` [m/s2]; zero if omitted.
        """
        t = np.asarray(t, dtype=float)
        ag_h = np.asarray(ag_h, dtype=float)
        ag_v = np.zeros_like(t) if ag_v is None else np.asarray(ag_v, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise ValueError("GroundMotion.time must be a 1-D array of at least 2 samples")
        for name, arr in (("ag_h", ag_h), ("ag_v", ag_v)):
            if arr.shape != t.shape:
                raise ValueError(f"GroundMotion.{name} has {arr.size} samples, time has {t.size}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"GroundMotion.{name} contains NaN or infinite values")
        if not np.all(np.isfinite(t)) or abs(t[0]) > 1e-12:
            raise ValueError("GroundMotion.time must be finite and start at 0")
        if np.any(np.diff(t) <= 0.0):
            raise ValueError("GroundMotion.time must be strictly increasing")
        return SampledMotion(t_end=float(t[-1]), time=t, ag_h=ag_h, ag_v=ag_v)

    @classmethod
    def from_at2(cls, horizontal_path, vertical_path=None, vertical_delay: float = 0.0,
                 pga: float | None = None, t_end: float | None = None) -> "GroundMotion":
        """A motion from PEER NGA `.AT2` files (values in g).

        Parameters
        ----------
        horizontal_path, vertical_path : paths of the two components (vertical optional)
        vertical_delay : the vertical component starts this much later [s], >= 0
        pga : scale both components by one factor so the horizontal peak is `pga` [m/s2]
        t_end : end of the analysis [s]; zeros (free vibration) after the record
        """
        from .records import RecordError, read_at2
        h = read_at2(horizontal_path)
        v = read_at2(vertical_path) if vertical_path is not None else None
        if v is not None and abs(v.dt - h.dt) > 1e-9 * h.dt:
            raise RecordError(f"{vertical_path}: DT = {v.dt} s but {horizontal_path} has "
                              f"DT = {h.dt} s (mismatched components)")
        return cls._assemble(h.dt, h.accel, None if v is None else v.accel, vertical_delay,
                             pga, t_end)

    @classmethod
    def from_table(cls, path, units: str = "m/s2", columns=None, vertical_delay: float = 0.0,
                   pga: float | None = None, t_end: float | None = None) -> "GroundMotion":
        """A motion from a text/CSV table: time [s], horizontal, optional vertical, in `units`
        ("m/s2", "g", "cm/s2"/"gal", "mm/s2"); `columns` picks them (`bridge.records.
        read_table`); the other keywords as in `from_at2`."""
        from .records import read_table
        t, h, v = read_table(path, units=units,
                             columns=None if columns is None else tuple(columns))
        return cls._assemble(float(t[1] - t[0]), h, v, vertical_delay, pga, t_end)

    @classmethod
    def pulse(cls, period: float, peak_velocity: float, gamma: float = 2.0, phase: float = 0.0,
              t0: float = 0.6, vh: float = 0.65, vertical_delay: float = 0.0, dt: float = 0.001,
              t_end: float = 3.0) -> "GroundMotion":
        """A near-fault velocity pulse (Mavroeidis & Papageorgiou 2003) sampled at dt [s].

        The horizontal acceleration is the derivative of the pulse of period T_p [s], peak
        velocity A [m/s], oscillation gamma and phase nu [rad] centred at t0 [s]; the vertical
        one is `vh` times it, `vertical_delay` [s] later.
        """
        from .records import mavroeidis_papageorgiou
        _check_positive("period", period)
        _check_positive("peak_velocity", peak_velocity)
        _check_positive("dt", dt)
        _check_positive("t_end", t_end)
        _check_non_negative("vh", vh)
        _check_non_negative("vertical_delay", vertical_delay)
        t = dt * np.arange(int(math.floor(t_end / dt + 1e-9)) + 1)
        h = mavroeidis_papageorgiou(t, period, peak_velocity, gamma, phase, t0)
        v = vh * mavroeidis_papageorgiou(t - vertical_delay, period, peak_velocity, gamma,
                                         phase, t0)
        return cls.sampled(t, h, v)

    @classmethod
    def _assemble(cls, dt, h, v, vertical_delay, pga, t_end) -> "GroundMotion":
        """Two components sampled at dt [s] into one motion: the vertical `vertical_delay`
        [s] later, the shorter component padded with zeros to the longer one (nothing of
        either is cut), both scaled to the horizontal `pga` [m/s2], cut at `t_end` [s] or
        padded with zeros (free vibration) up to it. A delay of a whole number of samples
        shifts the vertical samples; any other delay puts the vertical on its own time axis,
        which both solvers follow exactly (the motion is linear between samples)."""
        delay = _check_non_negative("vertical_delay", vertical_delay)
        v = np.zeros(0) if v is None else v
        if pga is not None:
            pga = _check_positive("pga", pga)
            peak = float(np.max(np.abs(h)))
            if peak == 0.0:
                raise ValueError("GroundMotion.pga: the horizontal component is zero everywhere, "
                                 "so it cannot be scaled to a peak")
            h, v = h * (pga / peak), v * (pga / peak)
        shift = delay / dt
        whole = abs(shift - round(shift)) <= 1e-9 * max(1.0, shift)
        offset = round(shift) * dt if whole else delay
        record_end = max((h.size - 1) * dt, offset + (v.size - 1) * dt if v.size else 0.0)
        end = record_end if t_end is None else _check_positive("t_end", t_end)
        cover = int(math.ceil(end / dt - 1e-9)) + 1          # samples up to t_end, or past it
        if whole:
            k = int(round(shift))
            n = max(cover, h.size, k + v.size)
            ag_v = np.zeros(n)
            ag_v[k:k + v.size] = v
            return SampledMotion(t_end=float(end), time=dt * np.arange(n), ag_h=_padded(h, n),
                                 ag_v=ag_v)
        n = max(cover, h.size)
        m = max(v.size, int(math.ceil((end - offset) / dt - 1e-9)) + 1)
        return SampledMotion(t_end=float(end), time=dt * np.arange(n), ag_h=_padded(h, n),
                             ag_v=np.concatenate([[0.0], _padded(v, m)]),
                             vertical_time=np.concatenate([[0.0], offset + dt * np.arange(m)]))

    # ---- evaluation (the interface) ---------------------------------------------------
    def segments(self, direction: Direction) -> list[Segment]:
        """The component as closed-form pieces covering [0, t_end] (zero pieces omitted; a
        record's last piece may reach past t_end, where the analysis stops)."""
        raise NotImplementedError

    def has(self, direction: Direction) -> bool:
        """Whether the component in `direction` is non-zero somewhere."""
        raise NotImplementedError

    def linear_samples(self, direction: Direction) -> tuple[np.ndarray, np.ndarray] | None:
        """(times [s], accelerations [m/s2]) between which the component is exactly linear
        (its `segments` joined), or None if it is not a record."""
        return None

    def default_dt(self) -> float:
        """The motion's natural output step [s]."""
        raise NotImplementedError

    def describe(self) -> dict:
        """A JSON-friendly description (for result metadata and cache keys)."""
        raise NotImplementedError

    def samples(self, direction: Direction, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(times [s], accelerations [m/s2]) that represent the component exactly when
        interpolated linearly, or as well as `grid` [s] allows: what a time-stepping solver
        is given."""
        raise NotImplementedError

    def _final(self, direction: Direction) -> float:
        """The acceleration at and after t_end [m/s2]."""
        return 0.0

    def window(self, t0: float, t1: float | None = None) -> "GroundMotion":
        """The motion on [t0, t1] [s] (t1: its end by default), as a record starting at 0.

        Exact for a record (linear between samples: the window's ends are the interpolated
        values, every sample inside is kept); the source times are in `describe()["window_s"]`,
        so a response says which part of the record it is. Analysed from rest at the
        window's start: it equals the record's response over the window only where the
        bridge is at rest at t0 (the tests' premise). A harmonic motion has no window.
        """
        raise TypeError(f"{type(self).__name__} has no window; a record (GroundMotion.sampled, "
                        ".from_at2, .from_table, .pulse) has")

    def scaled(self, factor: float) -> "GroundMotion":
        """Both components times `factor` [-] (a predictability horizon perturbs the input
        by a relative 1e-6 this way)."""
        raise NotImplementedError

    def acceleration(self, direction: Direction, t) -> np.ndarray:
        """Ground acceleration of one component at times `t` [m/s2]."""
        t = np.asarray(t, dtype=float)
        out = np.zeros_like(t)
        for seg in self.segments(direction):
            inside = (t >= seg.t0) & (t < seg.t1)
            out[inside] = seg.value(t[inside])
        out[t >= self.t_end] = self._final(direction)
        return out



def _cut(time: np.ndarray, values: np.ndarray, t0: float, t1: float):
    """The samples of a piecewise-linear signal on [t0, t1], its ends interpolated (a sample
    within 1e-9 s of an end is that end)."""
    tol = 1e-9
    inside = (time > t0 + tol) & (time < t1 - tol)
    ends = np.interp([t0, t1], time, values, right=0.0)
    return (np.concatenate([[t0], time[inside], [t1]]),
            np.concatenate([[ends[0]], values[inside], [ends[1]]]))


def _padded(values: np.ndarray, n: int) -> np.ndarray:
    """`values` followed by zeros to n samples (never shorter)."""
    out = np.zeros(max(n, values.size))
    out[:values.size] = values
    return out


def _check_direction(direction) -> None:
    if direction not in DIRECTIONS:
        raise ValueError(f"direction must be one of {DIRECTIONS}, got {direction!r}")


@dataclass(frozen=True)
class HarmonicMotion(GroundMotion):
    """The paper's harmonic excitation (docs/model.md §3); build it with `GroundMotion.harmonic`.

    period : excitation period T [s]; amplitude : horizontal amplitude a_H [m/s2]
    vh : V/H ratio lambda used [-]; vh_model : "fixed" (given) or "dynamic" (Eq 29)
    duration : length t_d of the harmonic input [s], free vibration after it
    delay : arrival-time difference t_cr [s]: the vertical component starts that much later
    """

    kind: ClassVar[str] = "harmonic"
    period: float = 1.0
    amplitude: float = 0.0
    vh: float = 0.0
    vh_model: str = "fixed"
    duration: float = 0.0
    delay: float = 0.0

    def _amplitude(self, direction: Direction) -> float:
        return self.amplitude * (1.0 if direction == "horizontal" else self.vh)

    def scaled(self, factor: float) -> "HarmonicMotion":
        return dataclasses.replace(self, amplitude=self.amplitude
                                   * _check_positive("scale factor", factor))

    def has(self, direction: Direction) -> bool:
        return self._amplitude(direction) > 0.0

    def segments(self, direction: Direction) -> list[Segment]:
        _check_direction(direction)
        start = 0.0 if direction == "horizontal" else self.delay
        amp = self._amplitude(direction)
        stop = min(start + self.duration, self.t_end)
        if amp == 0.0 or start >= stop:
            return []
        omega = 2.0 * math.pi / self.period
        return [Segment(start, stop, terms=_sine_terms(amp, omega, 0.0))]

    def default_dt(self) -> float:
        """T/200 [s]."""
        return self.period / 200.0

    def samples(self, direction: Direction, grid: np.ndarray):
        # Newmark sees the load only at step ends: sample on the analysis grid
        return grid, self.acceleration(direction, grid)

    def describe(self) -> dict:
        return {"kind": "harmonic", "period_s": self.period, "amplitude_m_s2": self.amplitude,
                "vh": self.vh, "vh_model": self.vh_model, "duration_s": self.duration,
                "delay_s": self.delay, "t_end_s": self.t_end}


@dataclass(frozen=True, eq=False)
class SampledMotion(GroundMotion):
    """A record, linear between samples; build it with `GroundMotion.sampled` or a reader.

    time : sample times [s] from 0; ag_h, ag_v : horizontal and vertical accelerations at
    them [m/s2]; vertical_time : the vertical's own sample times [s] when it is delayed by a
    fraction of a sample (None: `time`). The analysis ends at t_end [s], which may cut a
    record short of its last sample. source_window : the (t0, t1) [s] of the record this
    motion is a `window` of (None: the whole record). Equality is identity (the arrays are
    not compared); `describe` carries a digest of the samples for cache keys.
    """

    kind: ClassVar[str] = "sampled"
    time: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    ag_h: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    ag_v: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    vertical_time: np.ndarray | None = field(default=None, repr=False)
    source_window: tuple[float, float] | None = None

    def _samples(self, direction: Direction) -> np.ndarray:
        return self.ag_h if direction == "horizontal" else self.ag_v

    def times(self, direction: Direction) -> np.ndarray:
        """The sample times [s] of one component (the vertical's own after a sub-sample
        delay, `time` otherwise)."""
        if direction == "vertical" and self.vertical_time is not None:
            return self.vertical_time
        return self.time

    def has(self, direction: Direction) -> bool:
        return bool(np.any(self._samples(direction) != 0.0))

    def segments(self, direction: Direction) -> list[Segment]:
        _check_direction(direction)
        values, time = self._samples(direction), self.times(direction)
        slopes = np.diff(values) / np.diff(time)
        return [Segment(float(t0), float(t1), float(v0), float(s))
                for t0, t1, v0, s in zip(time[:-1], time[1:], values[:-1], slopes)]

    def linear_samples(self, direction: Direction) -> tuple[np.ndarray, np.ndarray]:
        _check_direction(direction)
        return self.times(direction), self._samples(direction)

    def _final(self, direction: Direction) -> float:
        return float(np.interp(self.t_end, self.times(direction), self._samples(direction)))

    def default_dt(self) -> float:
        """The (smallest) sample interval [s]; a window's cut ends, shorter, do not count."""
        steps = np.diff(self.time)
        if self.source_window is not None and steps.size > 2:
            steps = steps[1:-1]
        return float(np.min(steps))

    def samples(self, direction: Direction, grid: np.ndarray):
        # linear between samples, so the samples themselves are the exact representation
        return self.times(direction), self._samples(direction)

    def describe(self) -> dict:
        digest = hashlib.sha256(b"".join(np.ascontiguousarray(a, dtype=float).tobytes()
                                         for a in (self.time, self.ag_h, self.ag_v,
                                                   self.times("vertical"))))
        out = {"kind": "sampled", "samples": int(self.time.size), "t_end_s": self.t_end,
               "pga_h_m_s2": float(np.max(np.abs(self.ag_h))),
               "pga_v_m_s2": float(np.max(np.abs(self.ag_v))),
               "sha256": digest.hexdigest()[:16]}
        if self.source_window is not None:
            out["window_s"] = list(self.source_window)
        return out

    def scaled(self, factor: float) -> "SampledMotion":
        factor = _check_positive("scale factor", factor)
        return dataclasses.replace(self, ag_h=factor * self.ag_h, ag_v=factor * self.ag_v)

    def window(self, t0: float, t1: float | None = None) -> "SampledMotion":
        t0 = _check_non_negative("window start t0", t0)
        t1 = self.t_end if t1 is None else float(t1)
        if not t0 < t1 <= self.t_end + 1e-12:
            raise ValueError(f"GroundMotion.window: need 0 <= t0 < t1 <= t_end = "
                             f"{self.t_end:g} s, got t0 = {t0:g} s, t1 = {t1:g} s")
        h_time, h = _cut(self.time, self.ag_h, t0, t1)
        v_time, v = _cut(self.times("vertical"), self.ag_v, t0, t1)
        shift = self.source_window[0] if self.source_window is not None else 0.0
        window = (shift + t0, shift + t1)
        own_axis = not (v_time.shape == h_time.shape and np.array_equal(v_time, h_time))
        return SampledMotion(t_end=t1 - t0, time=h_time - t0, ag_h=h, ag_v=v,
                             vertical_time=v_time - t0 if own_axis else None,
                             source_window=window)


def _check_positive(name: str, value) -> float:
    return checks.positive("GroundMotion", name, value)


def _check_non_negative(name: str, value) -> float:
    return checks.non_negative("GroundMotion", name, value)
