"""Bridge files: a `Bridge` (and the excitations to verify it with) read from and written to
TOML in the layout of `baseline.toml`.

A bridge file gives each parameter as a table with its value, unit and source, or as a bare
number; it may name a base (a variant of `baseline.toml`, "baseline", or another bridge file,
relative to this one) whose values it overrides::

    name = "river-crossing"            # names reports/<name>/; default: the file's stem
    base = "baseline"
    description = "a 30 m two-span bridge on a 9 m pier"

    [bridge.span]
    value = 30.0
    unit = "m"                         # optional; any unit of the parameter's dimension
    source = "drawing S-101"

    [bridge.bearing_kh]
    value = 37500.0
    unit = "kN/m"                      # converted to the SI unit N/m (`bridge.units`)

    [bridge]
    pier_height = 9.0                  # a bare number: the parameter's SI unit is implied

    [verify]                           # optional: what `python -m compare verify --bridge` runs
    periods = [0.2, 0.3]               # harmonic periods [s]
    vh = [0.65, "dynamic"]             # V/H values of the harmonic studies
    records = [["../bridge/data/pulse_H.AT2", "../bridge/data/pulse_V.AT2"]]

A unit other than the parameter's SI unit is converted (`bridge.units.to_si`: mm, kN/m,
MPa, t, ft ...) and kept with the source ("drawing S-101; given as 37500 kN/m"); one of
another dimension (a stiffness in "m") is refused. Every error names the file, the line and
the key.
"""
from __future__ import annotations

import dataclasses
import difflib
import json
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .baseline import NAME_PATTERN, VARIANTS
from .parameters import ABUTMENT, SEQUENCES, Bridge, units
from .units import UnitError, same, to_si

TOP_KEYS = ("name", "base", "description", "bridge", "verify")
ENTRY_KEYS = ("value", "unit", "source")


class BridgeFileError(ValueError):
    """A bridge file that cannot be read; the message names the file, line and key."""


@dataclass(frozen=True)
class BridgeFile:
    """What a bridge file holds.

    bridge : the validated parameter set, named by the file (`Bridge.variant`)
    verify : the file's [verify] table as written ({} if none), checked by
        `compare.verify.plan.VerifyPlan.from_table`, which names this file in its errors
    path : the file
    description : its description ("" if none)
    """

    bridge: Bridge
    path: Path
    verify: dict = field(default_factory=dict)
    description: str = ""

    def line_of(self, *keys: str) -> int | None:
        """The line of `keys` (e.g. "verify", "periods") in the file, or None."""
        return key_lines(self.path.read_text(encoding="utf-8")).get(keys)


def key_lines(text: str) -> dict[tuple[str, ...], int]:
    """The 1-based line where each key path of a TOML text is defined: a table header
    ("bridge", "span") or a key ("bridge", "span", "value"); dotted keys are split.

    tomllib gives no positions; this reads the lines the way TOML defines keys, enough to
    point at a bad value (keys inside multi-line arrays or strings are not found, and an
    error then names the nearest enclosing key)."""
    lines: dict[tuple[str, ...], int] = {}
    table: tuple[str, ...] = ()
    header = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
    key = re.compile(r"^\s*([A-Za-z0-9_\-.\"' ]+?)\s*=")
    for number, line in enumerate(text.splitlines(), start=1):
        match = header.match(line)
        if match:
            table = _split_key(match.group(1))
            lines.setdefault(table, number)
            continue
        match = key.match(line)
        if match:
            path = table + _split_key(match.group(1))
            lines.setdefault(path, number)
            for k, v in _inline_keys(line[match.end():]):
                lines.setdefault(path + (k,), number)
    return lines


def _split_key(text: str) -> tuple[str, ...]:
    return tuple(part.strip().strip("\"'") for part in text.split("."))


def _inline_keys(rest: str):
    """The keys of an inline table on one line: `{ value = 30.0, unit = "m" }`."""
    rest = rest.strip()
    if not rest.startswith("{"):
        return []
    return [(k, None) for k in re.findall(r"([A-Za-z0-9_\-]+)\s*=", rest)]


def key_place(path: Path, lines: dict, *keys: str) -> str:
    """"file: line n: a.b" for the deepest of `keys` the file defines."""
    for depth in range(len(keys), 0, -1):
        if keys[:depth] in lines:
            return f"{path}: line {lines[keys[:depth]]}: {'.'.join(keys)}"
    return f"{path}: {'.'.join(keys)}"


@dataclass
class _Origin:
    """Where one parameter's value was set: file and line (for errors) and its source."""

    where: str
    source: str


def read_toml(path: Path, error=ValueError, known=None) -> tuple[dict, str]:
    """The tables of the TOML file `path` and its text; `error` (a ValueError) naming the
    file where it cannot be read, is not TOML, or has top-level keys outside `known`
    (None: any)."""
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise error(f"{path}: not a text (UTF-8) file") from None
    except OSError as err:
        raise error(f"{path}: cannot be read ({err})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise error(f"{path}: not a valid TOML file ({err})") from None
    unknown = sorted(set(data) - set(known)) if known is not None else []
    if unknown:
        raise error(f"{path}: unknown keys {unknown}; known: {sorted(known)}")
    return data, text


def _load(path: Path) -> tuple[dict, dict]:
    spec, text = read_toml(path, BridgeFileError)
    return spec, key_lines(text)


def _base_values(base: Any, path: Path, lines: dict, seen: tuple[Path, ...]
                 ) -> tuple[dict[str, Any], dict[str, _Origin]]:
    """The values (and their origins) of the file's base: a variant name, "baseline" or a
    bridge file relative to `path`."""
    baseline = Path(__file__).with_name("baseline.toml")
    if base == "baseline" or base in VARIANTS:
        bridge = Bridge.baseline(None if base == "baseline" else base)
        # as numbers where they are one, so that the file's own span count broadcasts them
        values = {k: bridge.compact(k) for k in bridge.to_dict() if k != "variant"}
        own = key_lines(baseline.read_text(encoding="utf-8"))
        changed = VARIANTS.get(base, {})
        origin = {k: _Origin(key_place(baseline, own, "variants", base, k) if k in changed
                             else key_place(baseline, own, "bridge", k, "value"), bridge.source(k))
                  for k in values}
        return values, origin
    if not isinstance(base, str):
        raise BridgeFileError(f"{key_place(path, lines, 'base')}: must be a variant name, "
                              f"'baseline' or a bridge file, got {base!r}")
    other = (path.parent / base).resolve()
    if not other.exists():
        raise BridgeFileError(
            f"{key_place(path, lines, 'base')}: {base!r} is neither a variant of "
            f"{baseline.name} (known: baseline, {', '.join(sorted(VARIANTS))}) nor a file "
            f"({other} does not exist)")
    if not other.is_file():
        raise BridgeFileError(f"{key_place(path, lines, 'base')}: {base!r} is a folder ({other}), "
                              "not a bridge file")
    if other in seen:
        chain = " -> ".join(str(p) for p in (*seen, other))
        raise BridgeFileError(f"{key_place(path, lines, 'base')}: the bases form a loop ({chain})")
    return _values(other, seen)


def _entry(name: str, entry: Any, path: Path, lines: dict) -> tuple[float, str | None]:
    """(value [SI], source) of one [bridge] entry: a number in the parameter's SI unit, or
    a table of value/unit/source whose unit is converted (and named in the source)."""
    where = key_place(path, lines, "bridge", name)
    unit = units()[name]
    source, given = None, None
    if isinstance(entry, dict):
        unknown = set(entry) - set(ENTRY_KEYS)
        if unknown:
            raise BridgeFileError(f"{where}: unknown keys {sorted(unknown)}; an entry has "
                                  f"{', '.join(ENTRY_KEYS)}")
        if "value" not in entry:
            raise BridgeFileError(f"{where}: no 'value' (the parameter's value in {unit})")
        if "unit" in entry:
            given = entry["unit"]
            if not isinstance(given, str):
                raise BridgeFileError(f"{key_place(path, lines, 'bridge', name, 'unit')}: must "
                                      f"be a string (a unit of {unit!r}), got {given!r}")
        if "source" in entry:
            if not isinstance(entry["source"], str):
                raise BridgeFileError(f"{key_place(path, lines, 'bridge', name, 'source')}: "
                                      f"must be a string, got {entry['source']!r}")
            source = entry["source"]
        where = key_place(path, lines, "bridge", name, "value")
        entry = entry["value"]
    if isinstance(entry, list) and name in SEQUENCES:
        numbers = entry
        if not numbers or any(isinstance(v, bool) or not isinstance(v, (int, float))
                              for v in numbers):
            raise BridgeFileError(f"{where}: must be a number or a list of numbers in "
                                  f"{given or unit}, got {entry!r}")
    elif isinstance(entry, bool) or not isinstance(entry, (int, float)):
        kind = "a number or a list of numbers" if name in SEQUENCES else "a number"
        raise BridgeFileError(f"{where}: must be {kind} in {given or unit}, got {entry!r}")
    else:
        numbers = [entry]
    if given is None or same(given, unit):
        values = [float(v) for v in numbers]
    else:
        try:
            values = [to_si(v, given, unit) for v in numbers]
        except UnitError as err:
            raise BridgeFileError(f"{key_place(path, lines, 'bridge', name, 'unit')}: {err}"
                                  ) from None
        shown = f"{entry:g}" if not isinstance(entry, list) else \
            f"[{', '.join(f'{v:g}' for v in numbers)}]"
        source = f"{source or f'set in {path.name}'}; given as {shown} {given}"
    return (tuple(values) if isinstance(entry, list) else values[0]), source


def _values(path: Path, seen: tuple[Path, ...] = (), loaded: tuple[dict, dict] | None = None
            ) -> tuple[dict[str, Any], dict[str, _Origin]]:
    """The parameter values of the file at `path` (its base's, overridden by its own), with
    the origin of each; `loaded`: the file's (spec, key lines) if already read."""
    spec, lines = loaded or _load(path)
    unknown = set(spec) - set(TOP_KEYS)
    if unknown:
        first = min(unknown, key=lambda k: lines.get((k,), 0))
        raise BridgeFileError(f"{key_place(path, lines, first)}: unknown key; a bridge file has "
                              f"{', '.join(TOP_KEYS)}")
    values: dict[str, Any] = {}
    origin: dict[str, _Origin] = {}
    if "base" in spec:
        values, origin = _base_values(spec["base"], path, lines, (*seen, path.resolve()))
    table = spec.get("bridge", {})
    if not isinstance(table, dict):
        raise BridgeFileError(f"{key_place(path, lines, 'bridge')}: must be a table of parameters")
    known = [f.name for f in dataclasses.fields(Bridge) if f.init and f.name not in
             ("variant", "provenance")]
    for name, entry in table.items():
        if name not in known:
            close = difflib.get_close_matches(name, known, n=3, cutoff=0.6)
            hint = (f"did you mean {_either(close)}?" if close else
                    f"the parameters are {', '.join(known)}")
            raise BridgeFileError(f"{key_place(path, lines, 'bridge', name)}: unknown "
                                  f"parameter; {hint} (docs/inputs.md)")
        value, source = _entry(name, entry, path, lines)
        values[name] = value
        origin[name] = _Origin(key_place(path, lines, "bridge", name, "value"),
                               source or f"set in {path.name}")
    # the abutments are pinned unless a file puts them on bearings
    missing = [k for k in known if k not in values and k not in ABUTMENT]
    if missing:
        raise BridgeFileError(f"{path}: no value for {', '.join(missing)} (give them, or a "
                              "base = \"baseline\" whose values the file overrides)")
    return values, origin


def read(path) -> BridgeFile:
    """Read and validate a bridge file (see the module docstring for its layout).

    Raises
    ------
    BridgeFileError
        A malformed file, an unknown key, a unit that is not the parameter's, or a value
        `Bridge` refuses, each with the file, line and key named.
    """
    path = Path(path)
    if not path.is_file():
        raise BridgeFileError(f"{path}: no such bridge file")
    spec, lines = _load(path)
    values, origin = _values(path, loaded=(spec, lines))
    name = spec.get("name", path.stem)
    if not isinstance(name, str) or not re.fullmatch(NAME_PATTERN, name):
        raise BridgeFileError(f"{key_place(path, lines, 'name')}: must be letters, digits, '_', "
                              f"'-' or '.', starting with a letter or digit (it names "
                              f"reports/<name>/), got {name!r}")
    provenance = tuple((k, o.source) for k, o in origin.items())
    try:
        bridge = Bridge(**values, variant=name, provenance=provenance)
    except ValueError as err:
        field_name = re.match(r"Bridge\.(\w+)", str(err))
        known = field_name and field_name.group(1) in origin
        where = origin[field_name.group(1)].where if known else str(path)
        raise BridgeFileError(f"{where}: {err}") from None
    verify = spec.get("verify", {})
    if not isinstance(verify, dict):
        raise BridgeFileError(f"{key_place(path, lines, 'verify')}: must be a table")
    description = spec.get("description", "")
    if not isinstance(description, str):
        raise BridgeFileError(f"{key_place(path, lines, 'description')}: must be a string")
    return BridgeFile(bridge=bridge, path=path, verify=verify, description=description)


def read_bridge(path) -> Bridge:
    """The `Bridge` of a bridge file (`read`; errors name the file, line and key)."""
    return read(path).bridge


def _toml_string(text: str) -> str:
    # a JSON string is a TOML basic string (the same escapes) when non-ASCII stays literal
    return json.dumps(text, ensure_ascii=False)


def write_bridge(bridge: Bridge, path, description: str = "") -> Path:
    """Write every parameter of `bridge` to a bridge file that `read_bridge` gives back equal
    (values as Python's shortest round-trip decimal; no base, so nothing depends on the
    shipped baseline staying as it is)."""
    path = Path(path)
    if not re.fullmatch(NAME_PATTERN, bridge.variant):
        raise ValueError(f"Bridge.variant {bridge.variant!r} cannot name a bridge file's "
                         "reports: use letters, digits, '_', '-' or '.' (bridge.replace("
                         "variant=...))")
    unit = units()
    lines = ["# A bridge file of the workbench (bridge/files.py): SI units, one table per",
             "# parameter with its value, unit and source.",
             f"name = {_toml_string(bridge.variant)}"]
    if description:
        lines.append(f"description = {_toml_string(description)}")
    for name in bridge.to_dict():
        if name == "variant":
            continue
        value = bridge.compact(name)
        written = ([float(v) for v in value] if isinstance(value, tuple) else float(value))
        lines += ["", f"[bridge.{name}]", f"value = {written!r}",
                  f"unit = {_toml_string(unit[name])}",
                  f"source = {_toml_string(bridge.source(name))}"]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _either(names: list[str]) -> str:
    """"a", "a or b", "a, b or c"."""
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} or {names[-1]}"
