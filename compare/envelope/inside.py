"""Whether a case lies inside a mapped envelope (`compare.envelope.analysis`), and the
reduced model's error there: `inside(bridge, motion)`.

A map is of one bridge and one harmonic period over one or several V/H (its envelope.json,
where `python -m compare envelope` writes it by default); a case is mapped where a map of
its bridge at its period exists, its V/H lies within the mapped ones and its intensity
within the sampled ones. The estimate is the all-physics error interpolated in log
intensity along each of the two mapped V/H that bracket the case (the one it lies on,
where it does), then linearly between them; its uncertainty is half the spread of the
samples it was interpolated from: between neighbouring samples the error moves by no more
than that where it changes monotonically, which the refinement at every crossing makes the
likely case.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bridge import Bridge
from bridge.motion import HarmonicMotion
from bridge.records import STANDARD_GRAVITY
from compare.envelope.analysis import QUANTITIES
from compare.run.paths import REPORTS, default_folder

#: the option whose error a case is given: every omitted physics together
TOGETHER = "all together"
#: where maps are looked for (reports/, as `envelope` writes them by default)
MAPS = REPORTS


@dataclass(frozen=True)
class Estimate:
    """mapped : whether the case lies inside a map; why : which map, or why none reaches
    it, in words; errors : per quantity, (estimated error [%], its uncertainty [%])."""

    mapped: bool
    why: str
    errors: dict = field(default_factory=dict)


def map_file(bridge: Bridge, period: float, root: Path | None = None) -> Path:
    """Where `envelope` writes its map of `bridge` at `period` [s] by default, below
    `root` (default `MAPS`)."""
    folder = default_folder(Path(f"T{period:g}"), bridge, "envelope")
    return Path(root or MAPS) / folder.relative_to(REPORTS) / "envelope.json"


def inside(bridge: Bridge, motion, root: Path | None = None) -> Estimate:
    """The reduced model's error for `bridge` under `motion` where a map below `root`
    (default `MAPS`) reaches it (module docstring), else why not."""
    if not isinstance(motion, HarmonicMotion):
        return Estimate(False, "not mapped: the maps are of harmonic motions")
    path = map_file(bridge, motion.period, root)
    if not path.is_file():
        return Estimate(False, f"not mapped: no map of this bridge at T = {motion.period:g} s "
                               f"(python -m compare envelope --period {motion.period:g} "
                               f"--vh {motion.vh:g} makes one)")
    found = json.loads(path.read_text(encoding="utf-8"))
    if Bridge(**{k: v for k, v in found["bridge"].items() if k != "variant"}) != bridge:
        return Estimate(False, f"not mapped: {path} is of another bridge")
    mapped = sorted(float(v) for v in np.atleast_1d(found["vh"]))
    lines = _bracket(mapped, motion.vh)
    if not lines:
        return Estimate(False, f"not mapped: {path} is at V/H = "
                               f"{', '.join(f'{v:g}' for v in mapped)}, the case at "
                               f"{motion.vh:g}")
    pga = motion.amplitude / STANDARD_GRAVITY
    # a map written before maps had a V/H axis holds its one V/H beside its samples
    together = [{"vh": mapped[0], **s} for s in found["samples"] if s["option"] == TOGETHER]
    levels = sorted({s["pga_g"] for s in together})
    if not levels[0] <= pga <= levels[-1]:
        return Estimate(False, f"outside the map ({path}): PGA {pga:.3g} g beyond its "
                               f"{levels[0]:.3g}-{levels[-1]:.3g} g")
    errors = {q: estimate(together, q, pga, motion.vh, lines) for q in QUANTITIES}
    where = (f"V/H {mapped[0]:g}" if len(mapped) == 1
             else f"V/H {mapped[0]:g}-{mapped[-1]:g}")
    return Estimate(True, f"inside the map {path} (PGA {pga:.3g} g of "
                          f"{levels[0]:.3g}-{levels[-1]:.3g} g, {where})", errors)


def _bracket(mapped: list[float], vh: float) -> list[float]:
    """The mapped V/H the case is interpolated between: the one it lies on, or the two
    either side of it; none outside them."""
    on = [v for v in mapped if math.isclose(v, vh, rel_tol=1e-9, abs_tol=1e-12)]
    if on:
        return on[:1]
    below, above = [v for v in mapped if v < vh], [v for v in mapped if v > vh]
    return [below[-1], above[0]] if below and above else []


def estimate(samples: list[dict], quantity: str, pga: float, vh: float,
             lines: list[float]) -> tuple[float, float]:
    """(error [%], uncertainty [%]) of `quantity` at `pga` [g] and `vh` from `samples` (one
    option's), along the mapped V/H `lines` (module docstring)."""
    values, corners = [], []
    for line in lines:
        by = {s["pga_g"]: s["error_pct"] for s in samples
              if s["quantity"] == quantity and math.isclose(s["vh"], line, abs_tol=1e-12)}
        lo = max(g for g in by if g <= pga)
        hi = min(g for g in by if g >= pga)
        share = 0.0 if hi == lo else math.log(pga / lo) / math.log(hi / lo)
        values.append(by[lo] + share * (by[hi] - by[lo]))
        corners += [by[lo], by[hi]]
    share = 0.0 if len(lines) == 1 else (vh - lines[0]) / (lines[1] - lines[0])
    value = values[0] + share * (values[-1] - values[0])
    return value, max(max(corners) - value, value - min(corners))
