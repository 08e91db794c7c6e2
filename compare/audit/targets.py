"""A user's own targets for `python -m compare audit --targets FILE.toml`::

    base = "baseline"                    # a variant name or a bridge file
    [free]                               # parameter = [lower, upper], fitted on a log scale
    pier_height = [3.0, 30.0]
    [[target]]
    name = "pier top at T = 0.2 s"
    value = 47.4
    unit = "mm"                          # optional: converted to SI (bridge.units); default SI
    quantity = "peak"                    # peak | first_separation | separations | period | ...
    column = "pier_top_y"                # a Response column (peak), or "vertical/contact"
    motion = { period = 0.2, vh = 0.65 } # GroundMotion.harmonic keywords
    options = { switching = "paper" }    # analytic.solve options
    group = "table 1"                    # optional: targets fitted together (default: one group)

Every error names the file, the line and the key.
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

from bridge import COLUMNS, VARIANTS, Bridge
from bridge.files import NAME_PATTERN, key_lines, read_bridge, read_toml
from bridge.units import UnitError, to_si

from compare.audit.fit import MOTION_FREE
from compare.audit.paper import QUANTITIES, Target, TargetGroup

TOP_KEYS = ("base", "free", "target", "name")
TARGET_KEYS = ("name", "value", "unit", "quantity", "column", "motion", "options", "bridge",
               "group", "place")
#: the SI unit of a target by its quantity ("peak": its column's, from bridge.COLUMNS)
QUANTITY_UNITS = {"separations": "1", "first_separation": "s", "first_impact": "s",
                  "first_release": "s", "period": "s", "peak_period": "s", "peak_span": "m"}


def si_unit(quantity: str, columns: tuple) -> str:
    """The SI unit a target's value is in: its quantity's, or for a peak its column's
    ("m", "N", "N m", "1")."""
    if quantity != "peak":
        return QUANTITY_UNITS[quantity]
    units = {re.search(r"\[([^\]]*)\]$", COLUMNS[c]).group(1) for c in columns if c in COLUMNS}
    unit = units.pop() if len(units) == 1 else "1"
    return "1" if unit == "-" else unit


class TargetsFileError(ValueError):
    """A targets file that cannot be read; the message names the file, line and key."""


@dataclass(frozen=True)
class TargetsFile:
    """base : the bridge the free parameters modify, and how the file named it; free : name
    -> (lower, upper) [SI]; groups : the targets by group, in the file's order."""

    name: str
    base: Bridge
    base_spec: str
    free: dict
    groups: tuple

    @property
    def targets(self) -> tuple:
        return tuple(t for g in self.groups for t in g.targets)


def _target_lines(text: str) -> list[dict[str, int]]:
    """For each [[target]] block: its header line and the line of each key in it."""
    blocks: list[dict[str, int]] = []
    inside = False
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if re.match(r"^\[\[\s*target\s*\]\]", stripped):
            blocks.append({"[[target]]": number})
            inside = True
        elif stripped.startswith("["):
            inside = False
        elif inside:
            match = re.match(r"^([A-Za-z0-9_\-]+)\s*=", stripped)
            if match:
                blocks[-1].setdefault(match.group(1), number)
    return blocks


def _base(spec, path: Path, where: str) -> Bridge:
    if not isinstance(spec, str):
        raise TargetsFileError(f"{where}: must be a variant name, 'baseline' or a bridge file, "
                               f"got {spec!r}")
    if spec == "baseline" or spec in VARIANTS:
        return Bridge.baseline(None if spec == "baseline" else spec)
    other = path.parent / spec
    if not other.is_file():
        raise TargetsFileError(f"{where}: {spec!r} is neither a variant (baseline, "
                               f"{', '.join(sorted(VARIANTS))}) nor a file ({other})")
    return read_bridge(other)


def _free(table, path: Path, lines: dict, base: Bridge) -> dict:
    if not isinstance(table, dict) or not table:
        raise TargetsFileError(f"{path}: line {lines.get(('free',), '?')}: free: a [free] "
                               "table of parameter = [lower, upper] is required")
    known = [f for f in Bridge.__dataclass_fields__ if f not in ("variant", "provenance")]
    out = {}
    for name, bounds in table.items():
        where = f"{path}: line {lines.get(('free', name), '?')}: free.{name}"
        if name not in known and name not in MOTION_FREE:
            raise TargetsFileError(f"{where}: unknown parameter; known: "
                                   f"{', '.join(known + list(MOTION_FREE))}")
        ok = (isinstance(bounds, list) and len(bounds) == 2
              and all(isinstance(b, (int, float)) and not isinstance(b, bool)
                      and math.isfinite(b) for b in bounds)
              and 0 < bounds[0] < bounds[1])
        if not ok:
            raise TargetsFileError(f"{where}: must be [lower, upper], finite numbers with "
                                   f"0 < lower < upper (a log scale), got {bounds!r}")
        if name not in MOTION_FREE:
            for bound in bounds:
                # a bound the bridge refuses would end the fit in its middle: say it here
                try:
                    base.replace(**{name: float(bound)})
                except ValueError as err:
                    raise TargetsFileError(f"{where}: the bound {bound!r} is outside the "
                                           f"parameter's range ({err})") from None
        out[name] = (float(bounds[0]), float(bounds[1]))
    return out


def _target(entry, index: int, path: Path, lines: dict) -> tuple[str, Target]:
    def where(key):
        line = lines.get(key, lines.get("[[target]]", "?"))
        return f"{path}: line {line}: target[{index}].{key}"
    if not isinstance(entry, dict):
        raise TargetsFileError(f"{where('[[target]]')}: must be a table")
    unknown = sorted(set(entry) - set(TARGET_KEYS))
    if unknown:
        raise TargetsFileError(f"{where(unknown[0])}: unknown key; a target has "
                               f"{', '.join(TARGET_KEYS)}")
    for key in ("name", "value", "quantity"):
        if key not in entry:
            raise TargetsFileError(f"{where('[[target]]')}: no '{key}'")
    value = entry["value"]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value):
        raise TargetsFileError(f"{where('value')}: must be a finite number (in its 'unit', "
                               f"else SI), got {value!r}")
    if entry["quantity"] not in QUANTITIES:
        raise TargetsFileError(f"{where('quantity')}: must be one of {', '.join(QUANTITIES)}, "
                               f"got {entry['quantity']!r}")
    column = entry.get("column", "")
    columns = tuple(column.split("/")) if entry["quantity"] == "period" else (
        tuple(column) if isinstance(column, list) else ((column,) if column else ()))
    if "unit" in entry:
        if not isinstance(entry["unit"], str):
            raise TargetsFileError(f"{where('unit')}: must be a string, got {entry['unit']!r}")
        try:
            value = to_si(value, entry["unit"], si_unit(entry["quantity"], columns))
        except UnitError as err:
            raise TargetsFileError(f"{where('unit')}: {err}") from None
    for key in ("motion", "options", "bridge"):
        if not isinstance(entry.get(key, {}), dict):
            raise TargetsFileError(f"{where(key)}: must be an inline table, got "
                                   f"{entry[key]!r}")
    try:
        target = Target(str(entry["name"]), float(value), entry["quantity"], columns,
                        dict(entry.get("motion", {})), dict(entry.get("options", {})),
                        dict(entry.get("bridge", {})), str(entry.get("place", "")))
    except ValueError as err:
        raise TargetsFileError(f"{where('column' if 'columns' in str(err) else 'value')}: "
                               f"{err}") from None
    for key, check in (("motion", _check_motion), ("options", _check_options),
                       ("bridge", _check_bridge)):
        try:
            check(target)
        except (ValueError, TypeError) as err:
            raise TargetsFileError(f"{where(key)}: {err}") from None
    return str(entry.get("group", "targets")), target


def _check_motion(target: Target) -> None:
    """The target's motion is refused here, not in the middle of a fit."""
    from bridge import GroundMotion
    if target.quantity == "period":
        return
    motion = dict(target.motion)
    if target.quantity == "peak_period":
        motion.setdefault("period", 0.2)         # scanned over paper.PEAK_PERIODS_S
    if "period" not in motion:
        raise ValueError("needs a period [s] (GroundMotion.harmonic keywords)")
    GroundMotion.harmonic(**motion)


def _check_options(target: Target) -> None:
    from analytic import Options
    Options.from_keywords(target.options)


def _check_bridge(target: Target) -> None:
    Bridge.baseline().replace(**target.bridge)


#: what varies the paper's one span length: a bridge of more spans has several
SPAN_LENGTH = ("span",)


def check_base(spec: TargetsFile, base: Bridge, where) -> None:
    """Refuse targets that a `base` of other than two equal spans cannot give: a free span
    length or a target that scans it (`peak_span`), both the paper's one span length. On such a bridge a peak
    target reads the envelope over its piers (the sweep row's two-span names), and a free
    per-support parameter takes one value at every support."""
    if base.n_spans == 2 and base.span[0] == base.span[1]:
        return
    spans = [name for name in spec.free if name in SPAN_LENGTH]
    scans = [t.name for t in spec.targets if t.quantity == "peak_span"]
    if spans or scans:
        what = ", ".join([f"free {n}" for n in spans] + [f"target {n!r} (peak_span)"
                                                          for n in scans])
        raise TargetsFileError(f"{where}: {what}: the span length is the paper's one span; "
                               f"a bridge of {base.n_spans} spans has several")


def read(path) -> TargetsFile:
    """Read and validate a targets file (module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise TargetsFileError(f"{path}: no such targets file")
    spec, text = read_toml(path, TargetsFileError)
    lines = key_lines(text)
    unknown = sorted(set(spec) - set(TOP_KEYS))
    if unknown:
        raise TargetsFileError(f"{path}: line {lines.get((unknown[0],), '?')}: {unknown[0]}: "
                               f"unknown key; a targets file has {', '.join(TOP_KEYS)}")
    name = spec.get("name", path.stem)
    if not isinstance(name, str) or not re.fullmatch(NAME_PATTERN, name):
        raise TargetsFileError(f"{path}: line {lines.get(('name',), '?')}: name: must be "
                               f"letters, digits, '_', '-' or '.', got {name!r}")
    base_spec = spec.get("base", "baseline")
    base = _base(base_spec, path, f"{path}: line {lines.get(('base',), '?')}: base")
    free = _free(spec.get("free"), path, lines, base)
    entries = spec.get("target", [])
    if not isinstance(entries, list) or not entries:
        raise TargetsFileError(f"{path}: at least one [[target]] table is required")
    blocks = _target_lines(text)
    grouped: dict[str, list[Target]] = {}
    for i, entry in enumerate(entries):
        group, target = _target(entry, i, path, blocks[i] if i < len(blocks) else {})
        grouped.setdefault(group, []).append(target)
    names = [t.name for ts in grouped.values() for t in ts]
    if len(set(names)) != len(names):
        raise TargetsFileError(f"{path}: target names must be unique, got {names}")
    groups = tuple(TargetGroup(g, g, tuple(ts), tuple(free)) for g, ts in grouped.items())
    found = TargetsFile(name, base, str(base_spec), free, groups)
    check_base(found, base, path)
    return found


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"cannot write {value!r} to TOML")


def write(targets: TargetsFile, path) -> Path:
    """Write a targets file that `read` gives back equal."""
    lines = [f"name = {_toml_value(targets.name)}", f"base = {_toml_value(targets.base_spec)}",
             "", "[free]"]
    lines += [f"{k} = {_toml_value(list(v))}" for k, v in targets.free.items()]
    for group in targets.groups:
        for t in group.targets:
            column = "/".join(t.columns) if t.quantity == "period" else (
                t.columns[0] if len(t.columns) == 1 else list(t.columns))
            lines += ["", "[[target]]", f"name = {_toml_value(t.name)}",
                      f"value = {_toml_value(float(t.value))}",
                      f"quantity = {_toml_value(t.quantity)}"]
            if t.columns:
                lines.append(f"column = {_toml_value(column)}")
            for key in ("motion", "options", "bridge"):
                if getattr(t, key):
                    lines.append(f"{key} = {_toml_value(getattr(t, key))}")
            if t.place:
                lines.append(f"place = {_toml_value(t.place)}")
            lines.append(f"group = {_toml_value(group.name)}")
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")
    return Path(path)

