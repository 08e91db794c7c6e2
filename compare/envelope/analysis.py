"""The reduced model's error against OpenSees with the physics it leaves out, over the
intensity of a harmonic ground motion and its V/H, sampled where the error crosses its
levels.

Both sides are OpenSees on one mesh and step (`MESH`): the reduced model's physics (which
the analytic solver reproduces, `verify`'s page proves by how much) and the same model with
one omitted physics on (`OPTIONS`: P-Delta, shear deformation, fibre piers), or all of
them. Their difference is the modelling error alone: the discretisation is the same on both
sides and cancels to first order, so a coarse mesh that makes the fibre runs affordable
measures it as well as a fine one would.

Sampling: the intensities `START_PGA_G` at each V/H first, then, along each V/H, for every
quantity and option whose error crosses one of `LEVELS_PCT` between two neighbouring
intensities, their geometric mean, for `rounds` rounds. The intensity is refined and the
V/H is not: the error's levels are crossed as the shaking grows (the piers crack, the
girder lifts off), while V/H is the few values a design code or a record gives. Each run
is a cached case (`compare.run.cases.run_all`), so a map resumes where it stopped, and runs
on a Dask cluster as every sweep does.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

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


@dataclass(frozen=True)
class Envelope:
    """A map of one bridge at one excitation period over the V/H values `vh`: every sample
    (`samples`: a row per intensity, V/H, option and quantity with both peaks and the
    error), the boundaries (`boundaries`: per V/H, option, quantity and level, the smallest
    intensity past it), and what ran."""

    bridge: Bridge
    period_s: float
    vh: tuple
    t_end_s: float
    samples: pd.DataFrame
    boundaries: pd.DataFrame
    rounds: int
    runs: int = 0
    notes: list = field(default_factory=list)


def motion(pga_g: float, period: float, vh: float, t_end: float) -> GroundMotion:
    """The harmonic motion of one intensity: its horizontal amplitude `pga_g` [g]."""
    return GroundMotion.harmonic(period, amplitude=pga_g * STANDARD_GRAVITY, vh=vh,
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


def _cases(bridge: Bridge, points: list[tuple], period: float, t_end: float,
           options: tuple) -> list[Case]:
    """The reduced and each of `options`' OpenSees case at each (intensity [g], V/H) of
    `points`, in that order."""
    return [Case(bridge, motion(g, period, vh, t_end), "opensees", {**MESH, **physics})
            for g, vh in points for physics in ({}, *[OPTIONS[o] for o in options])]


def _rows(points: list[tuple], responses: list, options: tuple) -> list[dict]:
    """The samples of `points` from their responses (`_cases`' order)."""
    rows, per = [], 1 + len(options)
    for i, (g, vh) in enumerate(points):
        reduced, *others = responses[i * per:(i + 1) * per]
        for name, full in zip(options, others):
            for q, error in errors(reduced, full).items():
                rows.append({"pga_g": g, "vh": vh, "option": name, "quantity": q,
                             "reduced": peak(reduced, q), "full": peak(full, q),
                             "error_pct": error})
    return rows


def crossings(samples: pd.DataFrame) -> list[tuple]:
    """(intensity [g], V/H) of the geometric means of neighbouring intensities at one V/H
    between which some option's error in some quantity crosses a level of `LEVELS_PCT`
    (the next round's points)."""
    wanted = set()
    for (vh, _, _), group in samples.groupby(["vh", "option", "quantity"]):
        group = group.sort_values("pga_g")
        g, e = group.pga_g.to_numpy(), np.abs(group.error_pct.to_numpy())
        for k in range(len(g) - 1):
            if any((e[k] - level) * (e[k + 1] - level) < 0 for level in LEVELS_PCT):
                wanted.add((round(math.sqrt(g[k] * g[k + 1]), 6), float(vh)))
    return sorted(wanted - set(zip(samples.pga_g.round(6), samples.vh.astype(float))))


def boundaries(samples: pd.DataFrame) -> pd.DataFrame:
    """Per V/H, option, quantity and level, the smallest sampled-intensity bracket where
    |error| first exceeds the level, the boundary interpolated in log intensity inside it;
    "below" where the smallest intensity already exceeds it, "beyond" where no sample
    does."""
    rows = []
    for (vh, option, quantity), group in samples.groupby(["vh", "option", "quantity"],
                                                         sort=False):
        group = group.sort_values("pga_g")
        g, e = group.pga_g.to_numpy(), np.abs(group.error_pct.to_numpy())
        for level in LEVELS_PCT:
            past = np.flatnonzero(e > level)
            if past.size == 0:
                at, where = float("nan"), "beyond"
            elif past[0] == 0:
                at, where = float(g[0]), "below"
            else:
                k = past[0]
                share = (level - e[k - 1]) / (e[k] - e[k - 1])
                at = float(math.exp(math.log(g[k - 1]) + share * math.log(g[k] / g[k - 1])))
                where = "between"
            rows.append({"vh": vh, "option": option, "quantity": quantity,
                         "level_pct": level, "pga_g": at, "where": where})
    return pd.DataFrame(rows)


def run(bridge: Bridge, period: float = 0.2, vh=0.65, t_end: float = 1.5,
        rounds: int = 2, start=START_PGA_G, executor=None, cache=None,
        progress: bool = True, options: tuple = tuple(OPTIONS)) -> Envelope:
    """The map of `bridge` under a harmonic motion of `period` [s] at each V/H of `vh` (one
    value or several), for `t_end` [s]: the intensities `start` [g], then `rounds` rounds of
    refinement (module docstring); `options`, names of `OPTIONS`, the omitted physics
    compared (all by default: a map of "all together" alone, which `inside` reads, costs
    two runs a point instead of five)."""
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown or not options:
        raise ValueError(f"envelope options must be some of {list(OPTIONS)}, got "
                         f"{list(options)!r}")
    values = tuple(sorted({float(v) for v in np.atleast_1d(vh)}))
    points = [(g, v) for v in values for g in sorted(start)]
    samples, runs = pd.DataFrame(), 0
    for round_ in range(rounds + 1):
        cases = _cases(bridge, points, period, t_end, options)
        responses = run_all(cases, progress=progress, executor=executor, cache=cache,
                            desc=f"envelope, round {round_}")
        runs += len(cases)
        samples = pd.concat([samples, pd.DataFrame(_rows(points, responses, options))],
                            ignore_index=True)
        points = crossings(samples)
        if not points:
            break
    samples = samples.sort_values(["vh", "option", "quantity", "pga_g"], ignore_index=True)
    notes = [] if not points else [
        f"{len(points)} further points would refine a crossing; more --rounds run them"]
    return Envelope(bridge, period, values, t_end, samples, boundaries(samples), rounds,
                    runs, notes)
