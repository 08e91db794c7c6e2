"""Whether a case lies inside a mapped envelope (`compare.envelope.analysis`), and the
reduced model's error there: `inside(bridge, motion)`.

A map is of one bridge, one harmonic period and one V/H (its envelope.json, where
`python -m compare envelope` writes it by default); a case is mapped where a map of its
bridge at its period and V/H exists and its intensity lies within the sampled ones. The
estimate is the all-physics error interpolated in log intensity between the two sampled
intensities that bracket the case, and its uncertainty half their difference: between
two samples the error moves by no more than that where it changes monotonically, which
the refinement at every crossing makes the likely case.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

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
    if not math.isclose(found["vh"], motion.vh):
        return Estimate(False, f"not mapped: {path} is at V/H = {found['vh']:g}, the case at "
                               f"{motion.vh:g}")
    pga = motion.amplitude / STANDARD_GRAVITY
    levels = sorted({s["pga_g"] for s in found["samples"]})
    if not levels[0] <= pga <= levels[-1]:
        return Estimate(False, f"outside the map ({path}): PGA {pga:.3g} g beyond its "
                               f"{levels[0]:.3g}-{levels[-1]:.3g} g")
    errors = {}
    for q in QUANTITIES:
        by = {s["pga_g"]: s["error_pct"] for s in found["samples"]
              if s["option"] == TOGETHER and s["quantity"] == q}
        lo = max(g for g in by if g <= pga)
        hi = min(g for g in by if g >= pga)
        share = 0.0 if hi == lo else math.log(pga / lo) / math.log(hi / lo)
        errors[q] = (by[lo] + share * (by[hi] - by[lo]), abs(by[hi] - by[lo]) / 2.0)
    return Estimate(True, f"inside the map {path} (PGA {pga:.3g} g of "
                          f"{levels[0]:.3g}-{levels[-1]:.3g} g)", errors)
