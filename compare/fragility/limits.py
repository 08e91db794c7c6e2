"""Limit states of a fragility study: a demand of one run and the threshold it must reach.

Each demand is read off a `bridge.Response` (SI units) by `demands`; a limit state is
exceeded when its demand reaches its threshold (>=). `first_exceedance` gives the time a
run first reached it, so that a page can say whether that came before the run's agreement
horizon (a bouncing girder's late landings are a chaotic sequence, `compare.records.analysis`).
On a multi-span bridge a demand is the worst of its interior supports' (the bridge reaches a
limit state where any bearing, key or pier does): every bearing's separations counted, the
largest lift, ratio and deformation, the earliest exceedance; on abutment bearings their
lift and deformation (the girder end's) count too.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from bridge import Response

#: demand -> (description, SI unit)
DEMANDS = {
    "separations": ("separations of the girder from the bearing", "1"),
    "lift_m": ("peak lift of the girder off the bearing", "m"),
    "dcr_shear_key": ("shear-key demand-capacity ratio DCR_V (Eq 33)", "1"),
    "dcr_moment": ("pier-base demand-capacity ratio DCR_M (Eq 30)", "1"),
    "bearing_y_m": ("peak horizontal bearing deformation, girder relative to the pier cap",
                    "m"),
}


@dataclass(frozen=True)
class LimitState:
    """name : a word for pages and file columns; demand : a key of `DEMANDS`;
    threshold : the demand's value at which the limit state is reached [the demand's SI
    unit, > 0]; source : where the threshold comes from."""

    name: str
    demand: str
    threshold: float
    source: str = "assumed"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not re.fullmatch(r"[a-z][a-z0-9_-]*", self.name):
            raise ValueError(f"LimitState.name must be lower-case letters, digits, '_' or "
                             f"'-', starting with a letter, got {self.name!r}")
        if self.demand not in DEMANDS:
            raise ValueError(f"LimitState.demand of {self.name!r} must be one of "
                             f"{sorted(DEMANDS)}, got {self.demand!r}")
        if isinstance(self.threshold, bool) or not isinstance(self.threshold, (int, float)) \
                or not np.isfinite(self.threshold) or self.threshold <= 0:
            raise ValueError(f"LimitState.threshold of {self.name!r} must be a finite number "
                             f"> 0 [{DEMANDS[self.demand][1]}], got {self.threshold!r}")

    def describe(self) -> str:
        what, unit = DEMANDS[self.demand]
        if self.demand == "separations":
            return ("first separation" if self.threshold == 1
                    else f"{self.threshold:g} separations")
        if unit == "m":
            return f"{what} >= {1e3 * self.threshold:g} mm"
        return f"{what} >= {self.threshold:g}"


#: the defaults of a study with no limit states of its own
DEFAULTS = (
    LimitState("separation", "separations", 1, "any separation at the bearing"),
    LimitState("lift-off", "lift_m", 0.01, "assumed: 10 mm, a lift that unseats a bearing "
                                            "pad or dowel"),
    LimitState("shear-key", "dcr_shear_key", 1.0, "DCR_V = 1: the key's capacity V_N (Eq 37)"),
    LimitState("pier", "dcr_moment", 1.0, "DCR_M = 1: the pier-base capacity M_u (Eq 32)"),
    LimitState("bearing", "bearing_y_m", 0.10, "assumed: 100 mm horizontal deformation "
                                                "capacity of the bearing"),
    LimitState("unseating", "bearing_y_m", 0.25, "assumed: a 250 mm seat length"),
)


def _places(resp: Response, demand: str) -> list[int]:
    """The supports whose bearing has `demand` in a run: every pier's, and for the lift and
    the bearing deformation the abutments' bearings too (which have no pier or key)."""
    if demand not in ("lift_m", "bearing_y_m"):
        return list(resp.piers)
    return list(resp.supports)


def _lift(resp: Response, support: int) -> np.ndarray:
    """The girder's lift off the bearing at `support` [m] at the output times (0 in
    contact): the gap opened beyond the static compression N_static / K_z, since z is from
    equilibrium (an abutment's bearing stands on the ground)."""
    end = support in resp.abutment_numbers
    static, kz = resp.static_bearing(support, abutment=end)
    gap = resp.series("girder_z", support) - (0.0 if end else resp.series("pier_top_z", support))
    return np.maximum(gap - static / kz, 0.0)


def _deformation(resp: Response, support: int) -> str:
    """The horizontal bearing deformation's column at `support`: an abutment's is its
    girder end's."""
    end = support in resp.abutment_numbers
    return resp.column("girder_y" if end else "bearing_y", support)


#: how each demand other than the count of separations is read off a response at one
#: support: its history at the output times, and its peak (located between the samples
#: where the solver did)
_HISTORY = {"lift_m": _lift,
            "dcr_shear_key": lambda r, j: r.series("dcr_shear_key", j),
            "dcr_moment": lambda r, j: r.series("dcr_moment", j),
            "bearing_y_m": lambda r, j: r.frame[_deformation(r, j)].to_numpy()}
_PEAK = {"lift_m": lambda r, j: float(np.max(_lift(r, j))),
         "dcr_shear_key": lambda r, j: r.peak("dcr_shear_key", support=j),
         "dcr_moment": lambda r, j: r.peak("dcr_moment", support=j),
         "bearing_y_m": lambda r, j: r.peak(_deformation(r, j))}


def demands(resp: Response) -> dict[str, float]:
    """Every demand of `DEMANDS` for one run (SI), the worst support's on a multi-span
    bridge."""
    return {"separations": float(len(resp.event_times("separation"))),
            **{name: max(peak(resp, j) for j in _places(resp, name))
               for name, peak in _PEAK.items()}}


#: the pier at its moment capacity (DCR_M = 1, Eq 30): past it the elastic pier of both
#: solvers no longer describes the bridge (it would have yielded)
PIER_CAPACITY = LimitState("pier-capacity", "dcr_moment", 1.0, "Eq 30: M(0, t) = M_u")


def first_exceedance(resp: Response, limit: LimitState) -> float:
    """The time [s] the run first reached `limit` (NaN if it never did): the n-th
    separation's start for a count, else the first output time the demand's history reached
    the threshold (the located peak's time where only the peak between samples did); the
    earliest support's on a multi-span bridge."""
    if limit.demand == "separations":
        times = resp.event_times("separation")
        n = int(np.ceil(limit.threshold))
        return float(times[n - 1]) if len(times) >= n else float("nan")
    found = [_first(resp, limit, j) for j in _places(resp, limit.demand)]
    return float(np.nanmin(found)) if not np.all(np.isnan(found)) else float("nan")


def _first(resp: Response, limit: LimitState, support: int) -> float:
    """`first_exceedance` at the bearing of `support`."""
    history = _HISTORY[limit.demand](resp, support)
    reached = np.flatnonzero(np.abs(history) >= limit.threshold)
    if reached.size:
        return float(resp.time[reached[0]])
    if _PEAK[limit.demand](resp, support) >= limit.threshold:
        return float(resp.time[int(np.argmax(np.abs(history)))])
    return float("nan")
