"""Whether a case lies inside a mapped envelope (`compare.envelope.analysis`), and the
reduced model's error there: `inside(bridge, motion)`.

A map is of one bridge under one motion, a harmonic period or a record, over one or
several V/H, and perhaps over the values of one bridge parameter (its envelope.json, where
`python -m compare envelope` writes it by default: envelope_T<period>/ or
envelope_record_<name>/, and envelope_T<period>_<parameter>/ over a parameter); a case is
mapped where a map of its bridge under its motion exists (or one over a parameter whose
base bridge its bridge is but for that parameter), its V/H (and value) lies within the
mapped ones and its intensity within the sampled ones. A record's case is the map's record
at any scale of each component (`analysis.same_record`: its intensity the horizontal PGA,
its V/H the vertical's over it), run no longer than the map's runs. A grid over
several parameters is a map over the first at each combination of the others' values
(its "across"); a bridge between the values of the others is estimated in the maps at the
corners around it (two for a grid of two parameters, four for three) and weighted
multilinearly between them, its uncertainty the farthest bound the corners give. The
estimate is the all-physics error interpolated in log intensity along each mapped line
that brackets the case (the V/H either side, or the one it lies on; likewise the
values), then linearly between the lines. Its uncertainty is the larger of two: the
distance from the estimate to the farthest of the samples it was interpolated from (where
the error changes monotonically between them it lies between them), and what
interpolating across the interval the case lies in was measured to miss by. Every sample
but the first round's split an interval of the samples before it at its geometric mean (a
crossing's refinement, or the check round, which splits every interval no round split:
`analysis.unsplit`), so every interval between two samples has an end that did, and
interpolating across the interval it split missed it by its defect, which bounds the
interpolation's miss on either half wherever the error is resolved at half the interval
(a smooth error's miss shrinks fourfold). A peak of the error between two samples, which
no crossing refines, shows as a large defect: on the paper's bridge at V/H 0.75 over the
first 0.3 s (the tests' map), the pier top's error was 11.3 % at 0.2 g and 11.9 % at
0.4 g, and 17.7 % at 0.3 g. A map from before the check round gives the first alone, and
says so (`Estimate.checked`).
"""
from __future__ import annotations

import fnmatch
import itertools
import json
import math
import os
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from bridge import Bridge
from bridge.motion import HarmonicMotion, SampledMotion
from bridge.records import STANDARD_GRAVITY
from compare.envelope.analysis import QUANTITIES, fingerprint, same_record
from compare.run.paths import REPORTS, default_folder

#: the option whose error a case is given: every omitted physics together
TOGETHER = "all together"
#: where maps are looked for (reports/, as `envelope` writes them by default)
MAPS = REPORTS


@dataclass(frozen=True)
class Estimate:
    """mapped : whether the case lies inside a map; why : which map, or why none reaches
    it, in words; errors : per quantity, (estimated error [%], its uncertainty [%]);
    checked : whether the map measured its interpolation where the case lies (its check
    round: the module docstring)."""

    mapped: bool
    why: str
    errors: dict = field(default_factory=dict)
    checked: bool = False


@dataclass(frozen=True)
class Tally:
    """Where maps reach several cases (a sweep's, a fragility study's runs): how many
    `cases`, how many lie `inside` a map and how many `beyond` one (a map of the case's
    bridge and motion exists, but not at its intensity, V/H or length), the rest not
    mapped; `worst_pct` the largest estimated error [%] of any quantity among the cases
    inside (NaN where none is)."""

    cases: int
    inside: int
    beyond: int
    worst_pct: float

    @property
    def not_mapped(self) -> int:
        return self.cases - self.inside - self.beyond

    def sentence(self, noun: str = "cases") -> str:
        """The tally in words ("" where no case is mapped or beyond a map)."""
        if not self.inside and not self.beyond:
            return ""
        text = (f"{self.inside} of {self.cases} {noun} inside a map of the reduced model's "
                "validity")
        if self.inside:
            text += f" (largest estimated error {self.worst_pct:.1f} %)"
        if self.beyond:
            text += f", {self.beyond} beyond it"
        return text + f", {self.not_mapped} not mapped"


def tally(found: list[Estimate]) -> Tally:
    """The `Tally` of the estimates `inside` gave for several cases."""
    within = [f for f in found if f.mapped]
    beyond = [f for f in found if not f.mapped and not f.why.startswith("not mapped")]
    worst = max((abs(e) for f in within for e, _ in f.errors.values()), default=math.nan)
    return Tally(len(found), len(within), len(beyond), float(worst))


def map_file(bridge: Bridge, period: float, root: Path | None = None) -> Path:
    """Where `envelope` writes its map of `bridge` at `period` [s] by default, below
    `root` (default `MAPS`)."""
    folder = default_folder(Path(f"T{period:g}"), bridge, "envelope")
    return Path(root or MAPS) / folder.relative_to(REPORTS) / "envelope.json"


def inside(bridge: Bridge, motion, root: Path | None = None) -> Estimate:
    """The reduced model's error for `bridge` under `motion` where a map below `root`
    (default `MAPS`) reaches it (module docstring), else why not."""
    if isinstance(motion, HarmonicMotion):
        found = _harmonic_map(bridge, motion, root)
        pga, vh = motion.amplitude / STANDARD_GRAVITY, motion.vh
    elif isinstance(motion, SampledMotion):
        found = _record_map(bridge, motion, root)
        pga = float(np.max(np.abs(motion.ag_h))) / STANDARD_GRAVITY
        vh = float(np.max(np.abs(motion.ag_v))) / (pga * STANDARD_GRAVITY) if pga else 0.0
    else:
        return Estimate(False, f"not mapped: no map is of a {type(motion).__name__}")
    if isinstance(found, Estimate):
        return found
    if isinstance(found, list):
        return _between(bridge, motion, pga, vh, found)
    return _in_map(bridge, motion, pga, vh, *found)


def _between(bridge: Bridge, motion, pga: float, vh: float, maps: list) -> Estimate:
    """The estimate between the maps of a grid at the corners around the case's values of
    the parameters they hold ((path, map, weight) each): each map's, weighted
    multilinearly, its uncertainty the largest of each map's own plus its distance from
    the weighted value (the farthest bound the corners give)."""
    found = [(_in_map(bridge, motion, pga, vh, path, data), w) for path, data, w in maps]
    for estimate_, _ in found:
        if not estimate_.mapped:
            return estimate_
    errors = {}
    for q in QUANTITIES:
        value = sum(w * e.errors[q][0] for e, w in found)
        errors[q] = (value, max(e.errors[q][1] + abs(e.errors[q][0] - value)
                                for e, _ in found))
    values = {name: sorted({dict(_held(data))[name] for _, data, _ in maps})
              for name, _ in _held(maps[0][1])}
    at = ", ".join(f"{name} {' and '.join(f'{y:g}' for y in ys)}"
                   for name, ys in values.items())
    return Estimate(True, f"between the maps of a grid at {at}: "
                          + "; ".join(e.why for e, _ in found), errors,
                    all(e.checked for e, _ in found))


def _in_map(bridge: Bridge, motion, pga: float, vh: float, path: Path, found: dict
            ) -> Estimate:
    """The estimate for `bridge` at intensity `pga` [g] and `vh` inside one map (`path`,
    its JSON `found`), or why the case lies outside it."""
    if found.get("record") and motion.t_end > found["t_end_s"] * (1.0 + 1e-9):
        # a record's strongest shaking may come after the map's runs ended
        return Estimate(False, f"outside the map ({path}): the case runs to "
                               f"{motion.t_end:g} s, the map's runs to {found['t_end_s']:g} s")
    parameter = found.get("parameter")
    mapped = sorted(float(v) for v in np.atleast_1d(found["vh"]))
    by_vh = _bracket(mapped, vh)
    if not by_vh:
        return Estimate(False, f"not mapped: {path} is at V/H = "
                               f"{', '.join(f'{v:g}' for v in mapped)}, the case at "
                               f"{vh:.3g}")
    corners = [((v,), w) for v, w in by_vh]
    if parameter:
        x = _value(bridge, parameter)
        by_value = _bracket(sorted(found["values"]), x)
        if not by_value:
            return Estimate(False, f"outside the map ({path}): {parameter} = {x:g} beyond "
                                   f"its {min(found['values']):g}-{max(found['values']):g}")
        corners = [((v, xv), w * wx) for v, w in by_vh for xv, wx in by_value]
    # a map written before maps had a V/H axis holds its one V/H beside its samples
    together = [{"vh": mapped[0], **s} for s in found["samples"] if s["option"] == TOGETHER]
    levels = sorted({s["pga_g"] for s in together})
    if not levels[0] <= pga <= levels[-1]:
        return Estimate(False, f"outside the map ({path}): PGA {pga:.3g} g beyond its "
                               f"{levels[0]:.3g}-{levels[-1]:.3g} g")
    found_errors = {q: estimate(together, q, pga, corners) for q in QUANTITIES}
    checked = all(c for *_, c in found_errors.values())
    where = (f"V/H {mapped[0]:g}" if len(mapped) == 1
             else f"V/H {mapped[0]:g}-{mapped[-1]:g}")
    if parameter:
        where += f", {parameter} {min(found['values']):g}-{max(found['values']):g}"
    unchecked = "" if checked else (
        "; its interpolation is not checked here (no midpoint sampled), so the uncertainty "
        "holds only where the error changes monotonically between its samples")
    return Estimate(True, f"inside the map {path} (PGA {pga:.3g} g of "
                          f"{levels[0]:.3g}-{levels[-1]:.3g} g, {where}){unchecked}",
                    {q: (e, u) for q, (e, u, _) in found_errors.items()}, checked)


def _harmonic_map(bridge: Bridge, motion: HarmonicMotion, root: Path | None):
    """(path, map) of the map that reaches `bridge` at the motion's period: its own, or one
    over a bridge parameter filed under its base bridge; the (path, map, weight) of a
    grid's two maps either side of it (`_on_grid`); else the `Estimate` that says why
    none does."""
    path = map_file(bridge, motion.period, root)
    found = _read(path) if path.is_file() else None
    if found is not None and _base(found) == bridge:
        return path, found
    # maps over a bridge parameter (and a grid's) are filed under their base bridge
    others = [(q, _read(q)) for q in _map_files(root, f"envelope_T{motion.period:g}_*")]
    over = _over_parameter(bridge, others) or _on_grid(bridge, others)
    if over:
        return over
    if found is None:
        return Estimate(False, f"not mapped: no map of this bridge at T = "
                               f"{motion.period:g} s (python -m compare envelope "
                               f"--period {motion.period:g} --vh {motion.vh:g} makes one)")
    return Estimate(False, f"not mapped: {path} is of another bridge")


def _record_map(bridge: Bridge, motion: SampledMotion, root: Path | None):
    """(path, map) of a record map below `root` whose record the motion is (at any
    intensity and V/H: `analysis.same_record`) and whose bridge is `bridge`, or whose base
    bridge it is but for the map's parameter; a grid's two maps either side of it
    (`_on_grid`); else the `Estimate` that says why none is."""
    shape = fingerprint(motion)
    records = [(path, found) for path in _map_files(root, "envelope_record_*")
               if (found := _read(path)).get("record")
               and same_record(found["record"]["fingerprint"], shape)]
    for path, found in records:
        if not found.get("parameter") and _base(found) == bridge:
            return path, found
    over = _over_parameter(bridge, records) or _on_grid(bridge, records)
    if over:
        return over
    if records:
        return Estimate(False, f"not mapped: the maps of this record ({records[0][0]}) are "
                               "of other bridges")
    return Estimate(False, "not mapped: no map of this record (python -m compare envelope "
                           "--record FILE makes one)")


def _map_files(root: Path | None, folders: str) -> list[Path]:
    """The envelope.json of every folder named like `folders` (a glob pattern) below
    `root` (default `MAPS`), in order; folders whose name starts with a dot are not
    entered: the result cache (reports/.cache) holds a file per case run, tens of
    thousands after an audit, and a recursive glob through them cost 44 ms for each case
    a sweep asked about."""
    top, found = Path(root or MAPS), []
    for here, names, files in os.walk(top):
        names[:] = [n for n in names if not n.startswith(".")]
        if Path(here) != top and "envelope.json" in files \
                and fnmatch.fnmatch(Path(here).name, folders):
            found.append(Path(here) / "envelope.json")
    return sorted(found)


def _read(path: Path) -> dict:
    """A map's JSON, read once while the file stays as it is (a sweep asks for every case)."""
    return _read_as_of(path, path.stat().st_mtime_ns)


@lru_cache(maxsize=64)
def _read_as_of(path: Path, mtime_ns: int) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def _base(found: dict) -> Bridge:
    """The bridge a map's JSON was made of (its base bridge, on a map over a parameter)."""
    return Bridge(**{k: v for k, v in found["bridge"].items() if k != "variant"})


def _value(bridge: Bridge, parameter: str) -> float:
    """A bridge's value of `parameter`, one number (a per-support one the same at every
    support; NaN where they differ, which no map over one value reaches)."""
    value = getattr(bridge, parameter)
    values = set(np.atleast_1d(value).tolist())
    return float(values.pop()) if len(values) == 1 else float("nan")


def _over_parameter(bridge: Bridge, maps: list):
    """(path, map) of the first of `maps` ((path, map) each, of the case's motion) over a
    bridge parameter whose base bridge is `bridge` but for that parameter, or None
    (`envelope` writes such a map to envelope_T<period>_<parameter>/ beside the bridge's
    own)."""
    for path, found in maps:
        parameter = found.get("parameter")
        if parameter and math.isfinite(x := _value(bridge, parameter)) \
                and _base(found).replace(**{parameter: x}) == bridge.replace(**{parameter: x}):
            return path, found
    return None


def _held(found: dict) -> tuple:
    """The (name, value) pairs a grid's map holds (its "across"; a map written when grids
    were of two parameters holds one pair, [name, value])."""
    across = found.get("across") or ()
    if across and isinstance(across[0], str):
        across = [across]
    return tuple((str(name), float(value)) for name, value in across)


def _on_grid(bridge: Bridge, maps: list) -> list:
    """(path, map, weight) of the maps of a grid (each over one parameter at one
    combination of the others' values, its "across") at the corners around the case's
    values of those others, each weighted multilinearly, whose base bridge `bridge` is but
    for the grid's parameters; [] where no grid's maps surround it."""
    held = {}
    for path, found in maps:
        across, parameter = _held(found), found.get("parameter")
        if not across or not parameter:
            continue
        names = tuple(name for name, _ in across)
        at = {name: _value(bridge, name) for name in (parameter, *names)}
        if all(math.isfinite(x) for x in at.values()) and (
                _base(found).replace(**at) == bridge.replace(**at)):
            key = tuple(value for _, value in across)
            held.setdefault((parameter, names), {})[key] = (path, found)
    for (_, names), by_values in held.items():
        brackets = [_bracket(sorted({key[i] for key in by_values}), _value(bridge, name))
                    for i, name in enumerate(names)]
        corners = [(tuple(v for v, _ in corner), math.prod(w for _, w in corner))
                   for corner in itertools.product(*brackets)]
        if all(brackets) and all(key in by_values for key, _ in corners):
            return [(*by_values[key], weight) for key, weight in corners]
    return []


def _bracket(mapped: list[float], x: float) -> list[tuple[float, float]]:
    """The mapped values (V/H, or a parameter's) the case is interpolated between, each
    with its linear weight: the one it lies on, or the two either side of it; none
    outside them."""
    on = [v for v in mapped if math.isclose(v, x, rel_tol=1e-9, abs_tol=1e-12)]
    if on:
        return [(on[0], 1.0)]
    below, above = [v for v in mapped if v < x], [v for v in mapped if v > x]
    if not (below and above):
        return []
    share = (x - below[-1]) / (above[0] - below[-1])
    return [(below[-1], 1.0 - share), (above[0], share)]


def estimate(samples: list[dict], quantity: str, pga: float,
             corners: list[tuple[tuple, float]]) -> tuple[float, float, bool]:
    """(error [%], uncertainty [%], checked) of `quantity` at `pga` [g] from `samples`
    (one option's): interpolated in log intensity along each mapped line of `corners`
    ((V/H,) or (V/H, value), with its weight), then weighted between them; the
    uncertainty the larger of the distance to the farthest sample interpolated from and
    the largest defect of the intervals interpolated across, `checked` whether each had
    one (module docstring)."""
    value, used, defect, checked = 0.0, [], 0.0, True
    for line, weight in corners:
        rows = [s for s in samples
                if s["quantity"] == quantity and math.isclose(s["vh"], line[0], abs_tol=1e-12)
                and (len(line) == 1 or math.isclose(s["value"], line[1], rel_tol=1e-12))]
        by = {s["pga_g"]: s["error_pct"] for s in rows}
        lo = max(g for g in by if g <= pga)
        hi = min(g for g in by if g >= pga)
        share = 0.0 if hi == lo else math.log(pga / lo) / math.log(hi / lo)
        value += weight * (by[lo] + share * (by[hi] - by[lo]))
        used += [by[lo], by[hi]]
        if hi != lo:
            found = _defect(by, {s["pga_g"]: s.get("round", 0) for s in rows}, lo, hi)
            checked = checked and found is not None
            defect = max(defect, found or 0.0)
    return value, max(max(used) - value, value - min(used), defect), checked


def _defect(by: dict, rounds: dict, lo: float, hi: float) -> float | None:
    """How far [%] interpolating across the interval that the later of `lo`, `hi` [g]
    split missed the error sampled there (`by`, `rounds`: intensity -> error, the round
    that added it); None where both are of the first round (a map before the check
    round)."""
    young, old = (hi, lo) if rounds[hi] > rounds[lo] else (lo, hi)
    if rounds[young] == 0:
        return None
    # the interval it split: the older end, and the nearest sample beyond it then
    earlier = [g for g in by if rounds[g] < rounds[young]
               and (g > young if young > old else g < young)]
    if not earlier:
        return None
    far = min(earlier, key=lambda g: abs(g - young))
    share = math.log(young / old) / math.log(far / old)
    return abs(by[young] - (by[old] + share * (by[far] - by[old])))
