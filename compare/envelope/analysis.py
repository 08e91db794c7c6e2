"""The reduced model's error against OpenSees with the physics it leaves out, over the
intensity of a ground motion and its V/H, sampled where the error crosses its levels. The
motion is a harmonic one of a period, or a record (`Record`): its horizontal component
scaled to each intensity's PGA, its vertical to V/H times that.

Both sides are OpenSees on one mesh and step (`MESH`): the reduced model's physics (which
the analytic solver reproduces, `verify`'s page proves by how much) and the same model with
one omitted physics on (`OPTIONS`: P-Delta, shear deformation, fibre piers), or all of
them. Their difference is the modelling error alone: the discretisation is the same on both
sides and cancels to first order, so a coarse mesh that makes the fibre runs affordable
measures it as well as a fine one would.

Sampling: the intensities `START_PGA_G` at each V/H first, then, along each V/H, for every
quantity and option whose error crosses one of `LEVELS_PCT` between two neighbouring
intensities, their geometric mean, for `rounds` rounds; last, a check round: the geometric
mean of every two neighbouring intensities on a line that no round has split, every
omitted physics on (`CHECKED`). Each sample keeps the round that added it (`round`), so
that every interval between two samples has an end that split an earlier interval in two,
and what interpolating across that one missed there is measured, not assumed
(`compare.envelope.inside`). The intensity is refined and the
V/H is not: the error's levels are crossed as the shaking grows (the piers crack, the
girder lifts off), while V/H is the few values a design code or a record gives. A map may
also run over the values of one bridge parameter (`parameter`, `values`: the pier's
height, its steel ratio), each value a bridge of its own with the same intensities and
V/H, refined as they are. Each run
is a cached case (`compare.run.cases.run_all`), so a map resumes where it stopped, and runs
on a Dask cluster as every sweep does.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from bridge import Bridge, GroundMotion
from bridge.records import STANDARD_GRAVITY
from compare.run.cases import Case, run_all

#: the quantities mapped, each the envelope over the piers of its peak |value|
QUANTITIES = ("pier_top_y", "girder_y", "bearing_y", "contact_force", "pier_base_moment")
#: how each quantity is named on the page, and its report unit's factor from SI
LABELS = {"pier_top_y": ("pier top", "mm", 1e3), "girder_y": ("girder", "mm", 1e3),
          "bearing_y": ("bearing deformation", "mm", 1e3),
          "contact_force": ("contact force", "MN", 1e-6),
          "pier_base_moment": ("pier-base moment", "MN·m", 1e-6)}
#: the error levels whose boundaries are found [%]
LEVELS_PCT = (2.0, 5.0, 10.0)
#: each omitted physics alone, and all together (`fem.Options`)
OPTIONS = {"P-Delta": {"geometry": "pdelta"},
           "shear deformation": {"shear_deformation": True},
           "fibre pier": {"pier": "fibre"},
           "all together": {"physics": "full"}}
#: the mesh and step of every run of a map, reduced and full alike
MESH = {"elements_per_span": 10, "pier_elements": 4, "max_step": 5e-4}
#: the first intensities, the horizontal peak ground acceleration [g]
START_PGA_G = (0.05, 0.1, 0.2, 0.4, 0.8)
#: the option whose interpolation between samples the check round tests: the one
#: `compare.envelope.inside` reads
CHECKED = "all together"


@dataclass(frozen=True)
class Record:
    """A record a map shakes the bridge with: its horizontal and (optional) vertical AT2
    files. At each point (intensity [g], V/H) it runs to the run's end, each component
    scaled on its own: the horizontal to the intensity's PGA, the vertical to V/H times
    it, each peak the record's own (over all its samples, as `inside` reads a case's)."""

    horizontal: Path
    vertical: Path | None = None

    @property
    def name(self) -> str:
        """The record's name: its horizontal file's stem."""
        return Path(self.horizontal).stem

    def motion(self, pga_g: float, vh: float, t_end: float) -> GroundMotion:
        """The record at horizontal PGA `pga_g` [g] and vertical PGA vh times that, to
        `t_end` [s]."""
        shape = GroundMotion.from_at2(self.horizontal, self.vertical, t_end=t_end)
        peak_h, peak_v = (float(np.max(np.abs(a))) for a in (shape.ag_h, shape.ag_v))
        if vh > 0.0 and peak_v == 0.0:
            raise ValueError(f"envelope record {self.name}: V/H = {vh:g} needs a vertical "
                             "component, and it has none")
        pga = pga_g * STANDARD_GRAVITY
        return replace(shape, ag_h=shape.ag_h * (pga / peak_h),
                       ag_v=shape.ag_v * (vh * pga / peak_v) if peak_v > 0.0 else shape.ag_v)

    def describe(self) -> str:
        """The record in words: "record pulse_H (vertical pulse_V)"."""
        return f"record {self.name}" + (f" (vertical {Path(self.vertical).stem})"
                                        if self.vertical else "")


#: the samples of a record's shape a map keeps (`fingerprint`)
FINGERPRINT_POINTS = 32


def fingerprint(motion) -> dict:
    """What tells a record's motion at any intensity and V/H (`Record.motion`) from another
    record's: its sample step [s] and count, and each component divided by its own peak at
    `FINGERPRINT_POINTS` of its samples spread over it (rounded to 1e-9, far above a
    rescaling's round-off; none for a component that is zero, a V/H of 0)."""
    out = {"dt_s": round(float(motion.time[1] - motion.time[0]), 12),
           "samples": int(motion.time.size)}
    for name, a in (("horizontal", motion.ag_h), ("vertical", motion.ag_v)):
        peak = float(np.max(np.abs(a))) if a.size else 0.0
        at = np.linspace(0, a.size - 1, FINGERPRINT_POINTS).astype(int)
        out[name] = [round(float(x) / peak, 9) for x in a[at]] if peak > 0.0 else []
    return out


def same_record(a: dict, b: dict) -> bool:
    """Whether two `fingerprint`s are of one record's motion: the same step and samples,
    the shapes within 1e-8 of each other (a rescaled record's samples move by round-off
    only), the vertical's only where both have one (at V/H 0 a motion has none)."""
    def alike(x, y):
        return len(x) == len(y) and np.allclose(x, y, rtol=0.0, atol=1e-8)
    return (a["dt_s"] == b["dt_s"] and a["samples"] == b["samples"]
            and alike(a["horizontal"], b["horizontal"])
            and (not (a["vertical"] and b["vertical"]) or alike(a["vertical"], b["vertical"])))


@dataclass(frozen=True)
class Envelope:
    """A map of one bridge under one motion, a harmonic one of `period_s` [s] or a record
    (`record`), over the V/H values `vh` (and, where `parameter` names one of the bridge's,
    over its `values` [SI]; on a grid, `across` the (name, value) pairs of the other
    parameters this map holds, its bridge's own): every sample
    (`samples`: a row per intensity, V/H, value, option and quantity with both peaks and
    the error), the boundaries (`boundaries`: per V/H, value, option, quantity and level,
    the smallest intensity past it), and what ran."""

    bridge: Bridge
    period_s: float | None
    vh: tuple
    t_end_s: float
    samples: pd.DataFrame
    boundaries: pd.DataFrame
    rounds: int
    runs: int = 0
    notes: list = field(default_factory=list)
    parameter: str | None = None
    values: tuple = ()
    record: Record | None = None
    across: tuple = ()

    @property
    def shaking(self) -> str:
        """The motion in words: "T = 0.2 s", or "record pulse_H (vertical pulse_V)"."""
        return self.record.describe() if self.record else f"T = {self.period_s:g} s"

    @property
    def lines(self) -> list[tuple]:
        """The map's lines along the intensity: (V/H,) or (V/H, value), in order."""
        return [(v,) for v in self.vh] if self.parameter is None else [
            (v, x) for x in self.values for v in self.vh]


def line_keys(samples: pd.DataFrame) -> list[str]:
    """The columns that name a line along the intensity: "vh", and "value" on a map over
    a bridge parameter."""
    return ["vh", "value"] if "value" in samples else ["vh"]


def motion(pga_g: float, shaking: float | Record, vh: float, t_end: float) -> GroundMotion:
    """The motion of one intensity: `shaking` a period [s], the harmonic motion of
    horizontal amplitude `pga_g` [g]; a `Record`, that record at horizontal PGA `pga_g`."""
    if isinstance(shaking, Record):
        return shaking.motion(pga_g, vh, t_end)
    return GroundMotion.harmonic(shaking, amplitude=pga_g * STANDARD_GRAVITY, vh=vh,
                                 duration=min(2.0, t_end), t_end=t_end)


def peak(resp, quantity: str) -> float:
    """The largest peak |value| of `quantity` over the piers (SI)."""
    return max(resp.peak(quantity, support=j) for j in resp.piers)


def errors(reduced, full) -> dict[str, float]:
    """The reduced model's error in each quantity's peak against the fuller physics [%]:
    100 (reduced - full) / full (positive: the reduced model overestimates)."""
    out = {}
    for q in QUANTITIES:
        a, b = peak(reduced, q), peak(full, q)
        out[q] = 100.0 * (a - b) / b if b > 0 else float("nan")
    return out


def varied(bridge: Bridge, parameter: str | None, point: tuple) -> Bridge:
    """The bridge of a point (intensity [g], V/H[, value]): `bridge` with `parameter` at
    the point's value, where the map runs over one."""
    return bridge if len(point) < 3 else bridge.replace(**{parameter: point[2]})


def _cases(bridge: Bridge, points: list[tuple], shaking: float | Record, t_end: float,
           options: tuple, parameter: str | None = None) -> list[Case]:
    """The reduced and each of `options`' OpenSees case at each (intensity [g], V/H[,
    value of `parameter`]) of `points`, in that order, under `shaking` (a harmonic motion's
    period [s] or a `Record`: `motion`)."""
    return [Case(varied(bridge, parameter, point), motion(point[0], shaking, point[1], t_end),
                 "opensees", {**MESH, **physics})
            for point in points for physics in ({}, *[OPTIONS[o] for o in options])]


def _rows(points: list[tuple], responses: list, options: tuple) -> list[dict]:
    """The samples of `points` from their responses (`_cases`' order)."""
    rows, per = [], 1 + len(options)
    for i, point in enumerate(points):
        reduced, *others = responses[i * per:(i + 1) * per]
        where = {"pga_g": point[0], "vh": point[1],
                 **({"value": point[2]} if len(point) > 2 else {})}
        for name, full in zip(options, others):
            for q, error in errors(reduced, full).items():
                rows.append({**where, "option": name, "quantity": q,
                             "reduced": peak(reduced, q), "full": peak(full, q),
                             "error_pct": error})
    return rows


def crossings(samples: pd.DataFrame) -> list[tuple]:
    """(intensity [g], V/H[, value]) of the geometric means of neighbouring intensities on
    one line between which some option's error in some quantity crosses a level of
    `LEVELS_PCT` (the next round's points)."""
    keys, wanted = line_keys(samples), set()
    for line, group in samples.groupby([*keys, "option", "quantity"]):
        group = group.sort_values("pga_g")
        g, e = group.pga_g.to_numpy(), np.abs(group.error_pct.to_numpy())
        for k in range(len(g) - 1):
            if any((e[k] - level) * (e[k + 1] - level) < 0 for level in LEVELS_PCT):
                wanted.add((round(math.sqrt(g[k] * g[k + 1]), 6),
                            *[float(v) for v in line[:len(keys)]]))
    done = set(zip(samples.pga_g.round(6), *[samples[k].astype(float) for k in keys]))
    return sorted(wanted - done)


def unsplit(samples: pd.DataFrame) -> list[tuple]:
    """(intensity [g], V/H[, value]) of the geometric mean of every two neighbouring
    intensities on each line that are both of the first round (no round split them): the
    check round's points."""
    keys, wanted = line_keys(samples), []
    for line, group in samples.groupby(keys):
        line = line if isinstance(line, tuple) else (line,)
        first = group.groupby("pga_g")["round"].max().sort_index()
        g, r = first.index.to_numpy(), first.to_numpy()
        wanted += [(round(math.sqrt(g[k] * g[k + 1]), 6), *[float(v) for v in line])
                   for k in range(len(g) - 1) if r[k] == 0 and r[k + 1] == 0]
    return sorted(wanted)


def boundaries(samples: pd.DataFrame) -> pd.DataFrame:
    """Per line (V/H[, value]), option, quantity and level, the smallest sampled-intensity
    bracket where |error| first exceeds the level, the boundary interpolated in log
    intensity inside it; "below" where the smallest intensity already exceeds it, "beyond"
    where no sample does."""
    rows, keys = [], line_keys(samples)
    for line, group in samples.groupby([*keys, "option", "quantity"], sort=False):
        *at_line, option, quantity = line
        group = group.sort_values("pga_g")
        g, e = group.pga_g.to_numpy(), np.abs(group.error_pct.to_numpy())
        for level in LEVELS_PCT:
            past = np.flatnonzero(e > level)
            if past.size == 0:
                at, side = float("nan"), "beyond"
            elif past[0] == 0:
                at, side = float(g[0]), "below"
            else:
                k = past[0]
                share = (level - e[k - 1]) / (e[k] - e[k - 1])
                at = float(math.exp(math.log(g[k - 1]) + share * math.log(g[k] / g[k - 1])))
                side = "between"
            rows.append({**dict(zip(keys, at_line)), "option": option, "quantity": quantity,
                         "level_pct": level, "pga_g": at, "where": side})
    return pd.DataFrame(rows)


def _check(env: Envelope, options: tuple, values) -> None:
    """Refuse, before any run, a map `run` cannot draw: options not of `OPTIONS`, a
    parameter without values (or values without one), a value that is no valid bridge, a
    grid's map whose bridge does not hold its across value, a V/H its record cannot give."""
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown or not options:
        raise ValueError(f"envelope options must be some of {list(OPTIONS)}, got "
                         f"{list(options)!r}")
    if (env.parameter is None) != (len(values) == 0):
        raise ValueError("envelope: a parameter needs its values, and values their parameter")
    for x in env.values:         # each value a valid bridge, named in the error if not
        varied(env.bridge, env.parameter, (0.0, 0.0, x))
    for name, value in env.across:
        if env.parameter in (None, name) or env.bridge.replace(**{name: value}) != env.bridge:
            raise ValueError(f"envelope: a map at {name} = {value:g} on a grid runs over "
                             "another parameter, on a bridge that has that value")
    for v in env.vh if env.record else ():
        env.record.motion(1.0, v, env.t_end_s)


def run(bridge: Bridge, period: float = 0.2, vh=0.65, t_end: float = 1.5,
        rounds: int = 2, start=START_PGA_G, executor=None, cache=None,
        progress: bool = True, options: tuple = tuple(OPTIONS), parameter: str | None = None,
        values=(), record: Record | None = None, across: tuple = ()) -> Envelope:
    """The map of `bridge` under a harmonic motion of `period` [s], or `record` in its
    place, at each V/H of `vh` (one value or several), for `t_end` [s], and where
    `parameter` names one of the bridge's, at each of its `values` [SI] (on a grid,
    `across` the (name, value) pairs of the others, which `bridge` has): the intensities
    `start` [g], then `rounds` rounds of refinement (module docstring); `options`, names
    of `OPTIONS`, the omitted physics
    compared (all by default: a map of "all together" alone, which `inside` reads, costs
    two runs a point instead of five)."""
    env = Envelope(bridge, None if record else period,
                   tuple(sorted({float(v) for v in np.atleast_1d(vh)})),
                   t_end, pd.DataFrame(), pd.DataFrame(), rounds, parameter=parameter,
                   values=tuple(sorted({float(x) for x in values})), record=record,
                   across=tuple((str(name), float(value)) for name, value in across))
    _check(env, options, values)
    shaking = record or period
    points = [(g, *line) for line in env.lines for g in sorted(start)]
    samples, runs = pd.DataFrame(), 0
    for round_ in range(rounds + 1):
        cases = _cases(bridge, points, shaking, t_end, options, parameter)
        responses = run_all(cases, progress=progress, executor=executor, cache=cache,
                            desc=f"envelope, round {round_}")
        runs += len(cases)
        samples = pd.concat([samples, pd.DataFrame(_rows(points, responses, options))
                             .assign(round=round_)], ignore_index=True)
        points = crossings(samples)
        if not points:
            break
    notes = [] if not points else [
        f"{len(points)} further points would refine a crossing; more --rounds run them"]
    samples = samples.assign(check=False)
    checks = unsplit(samples) if CHECKED in options else []
    if checks:
        # the intervals no round split, at their midpoints, every physics on: what the
        # interpolation `inside` makes across them misses, measured (a peak of the error
        # between two samples is seen by no crossing)
        cases = _cases(bridge, checks, shaking, t_end, (CHECKED,), parameter)
        responses = run_all(cases, progress=progress, executor=executor, cache=cache,
                            desc="envelope, check")
        runs += len(cases)
        samples = pd.concat([samples, pd.DataFrame(_rows(checks, responses, (CHECKED,)))
                            .assign(round=round_ + 1, check=True)], ignore_index=True)
    samples = samples.sort_values([*line_keys(samples), "option", "quantity", "pga_g"],
                                  ignore_index=True)
    return replace(env, samples=samples, boundaries=boundaries(samples), runs=runs,
                   notes=notes)
