"""Sweep files: a `Sweep` read from TOML (docs/inputs.md, "Sweeps"), its values in the units
a drawing gives them, and every error naming the file, the line and the key.

    name = "spans"
    solver = "analytic"
    [motion]
    period = [0.15, 0.2, 0.25]           # s
    vh = [0.65, "dynamic"]
    amplitude = { values = [0.3, 0.5], unit = "g" }
    [bridge]
    span = { values = [30, 40, 50], unit = "m" }
    pier_height = 9.0                    # a single value: a list of one
    [options]
    shear_keys = [true]
    [plot]                               # optional: what `sweep FILE` draws beside its CSV
    x = "period"
    y = "girder_y_m"
    hue = "span"

A value list is a list, a single value, or a table of `values` and `unit` (converted to
the SI unit of the quantity, `bridge.units`). A key that is not known is refused with the
nearest known one. Each bridge value is checked by `Bridge` and each motion value by
`GroundMotion.harmonic` when the file is read, not when its case runs.
"""
from __future__ import annotations

import dataclasses
import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bridge import Bridge, GroundMotion
from bridge.columns import Layout
from bridge.parameters import units as bridge_units
from bridge.files import key_lines, key_place, read_toml
from bridge.units import UnitError, to_si

from compare.run import solvers
from compare.run.sweep import MOTION_KEYS, SUMMARY_KEYS, Sweep, support_key

TOP_KEYS = ("name", "solver", "variant", "motion", "bridge", "options", "plot")
#: the SI unit of each motion keyword
MOTION_UNITS = {"period": "s", "amplitude": "m/s2", "vh": "1", "duration": "s", "delay": "s",
                "t_end": "s"}
PLOT_KEYS = ("x", "y", "hue")


class SweepFileError(ValueError):
    """A sweep file that cannot be read; the message names the file, line and key."""


@dataclass(frozen=True)
class SweepFile:
    """sweep : the validated grid; plot : the file's [plot] table ({} if none); path."""

    sweep: Sweep
    path: Path
    plot: dict = field(default_factory=dict)


def nearest(name: str, known) -> str:
    """" (did you mean 'period'?)" for the closest of `known`, or ""."""
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _values(entry: Any, si: str | None, where: str) -> list:
    """A value list: a list, a single value (a list of one), or {values, unit} converted to
    the SI unit `si` (None: no unit is taken)."""
    if isinstance(entry, dict):
        unknown = set(entry) - {"values", "unit"}
        if unknown or "values" not in entry:
            raise SweepFileError(f"{where}: a table of values has 'values' and 'unit', got "
                                 f"{sorted(entry)}")
        values, unit = entry["values"], entry.get("unit")
        values = values if isinstance(values, list) else [values]
        if unit is None:
            return values
        if si is None:
            raise SweepFileError(f"{where}: takes no unit")
        try:
            return [to_si(v, unit, si) if isinstance(v, (int, float))
                    and not isinstance(v, bool) else v for v in values]
        except UnitError as err:
            raise SweepFileError(f"{where}.unit: {err}") from None
    values = entry if isinstance(entry, list) else [entry]
    if not values:
        raise SweepFileError(f"{where}: an empty list of values")
    return values


def _part(spec: dict, part: str, known, units, path: Path, lines: dict) -> dict[str, list]:
    table = spec.get(part, {})
    if not isinstance(table, dict):
        raise SweepFileError(f"{key_place(path, lines, part)}: must be a table")
    out = {}
    for name, entry in table.items():
        where = key_place(path, lines, part, name)
        if known is not None and name not in known:
            raise SweepFileError(f"{where}: unknown key{nearest(name, known)}; known: "
                                 f"{', '.join(known)}")
        out[name] = _values(entry, units.get(name) if units else None, where)
    return out


def _check_values(sweep: Sweep, path: Path, lines: dict) -> None:
    """Each bridge, motion and option value on its own, as `Bridge`, `GroundMotion` and the
    solver's options take it."""
    try:
        base = Bridge.baseline(sweep.variant)
    except ValueError as err:
        raise SweepFileError(f"{key_place(path, lines, 'variant')}: {err}") from None
    options = solvers.get(sweep.solver).options
    known = [f.name for f in dataclasses.fields(options)]
    for name, values in sweep.options.items():
        if name not in known:
            raise SweepFileError(f"{key_place(path, lines, 'options', name)}: unknown option"
                                 f"{nearest(name, known)} of the {sweep.solver} solver; known: "
                                 f"{', '.join(known)}")
        for value in values:
            try:
                options.from_keywords({name: value})
            except (ValueError, TypeError) as err:
                raise SweepFileError(f"{key_place(path, lines, 'options', name)}: {value!r}: "
                                     f"{err}") from None
    for name, values in sweep.bridge.items():
        for value in values:
            try:
                base.replace(**{name: value})
            except (ValueError, TypeError) as err:
                raise SweepFileError(f"{key_place(path, lines, 'bridge', name)}: {value!r}: "
                                     f"{err}") from None
    period = sweep.motion["period"][0]
    for name, values in sweep.motion.items():
        for value in values:
            try:
                GroundMotion.harmonic(**{"period": period, name: value})
            except (ValueError, TypeError) as err:
                raise SweepFileError(f"{key_place(path, lines, 'motion', name)}: {value!r}: "
                                     f"{err}") from None


def read(path, base=None) -> SweepFile:
    """Read and check a sweep file (the module docstring); SweepFileError names the file,
    line and key of what is wrong. `base` (a `Bridge`, e.g. a bridge file's) is the bridge
    its [bridge] values modify instead of its variant's; its plot is checked against it (a
    multi-span bridge has its supports' result columns)."""
    path = Path(path)
    spec, text = read_toml(path, SweepFileError)
    lines = key_lines(text)
    for key in spec:
        if key not in TOP_KEYS:
            raise SweepFileError(f"{key_place(path, lines, key)}: unknown key"
                                 f"{nearest(key, TOP_KEYS)}; a sweep file has "
                                 f"{', '.join(TOP_KEYS)}")
    if "motion" not in spec:
        raise SweepFileError(f"{path}: a [motion] table with at least 'period' is required")
    bridge_known = [k for k in bridge_units() if k != "variant"]
    try:
        sweep = Sweep(name=str(spec.get("name", path.stem)),
                      motion=_part(spec, "motion", MOTION_KEYS, MOTION_UNITS, path, lines),
                      bridge=_part(spec, "bridge", bridge_known, bridge_units(), path, lines),
                      options=_part(spec, "options", None, None, path, lines),
                      solver=spec.get("solver", "analytic"),
                      variant=None if base is not None else spec.get("variant"), base=base)
    except SweepFileError:
        raise
    except ValueError as err:
        named = re.match(r"Sweep\.(\w+)(?:\.(\w+))?", str(err))
        keys = [k for k in named.groups() if k] if named else []
        raise SweepFileError(f"{key_place(path, lines, *keys) if keys else path}: {err}") from None
    _check_values(sweep, path, lines)
    plot = spec.get("plot", {})
    if not isinstance(plot, dict) or set(plot) - set(PLOT_KEYS):
        raise SweepFileError(f"{key_place(path, lines, 'plot')}: a table of {', '.join(PLOT_KEYS)}"
                             f", got {plot!r}")
    if plot:
        try:
            check_plot(plot, sweep)
        except ValueError as err:
            raise SweepFileError(f"{key_place(path, lines, 'plot')}: {err}") from None
    return SweepFile(sweep, path, dict(plot))


#: the columns a sweep's table adds to its varied parameters (`compare.run.sweep.run`, then
#: `first_periods`)
RESULT_COLUMNS = (*SUMMARY_KEYS, "T1_horizontal_s", "T1_vertical_s")


def check_plot(plot: dict, sweep: Sweep) -> None:
    """Refuse a sweep plot before anything runs: x and hue must be varied parameters, y a
    result column (on a multi-span bridge also a support's, `sweep.support_key`); a name
    that is neither is refused with the nearest one."""
    if "x" not in plot or "y" not in plot:
        raise ValueError(f"a sweep plot needs x and y, got {plot}")
    plot = plot_keys(plot, sweep)
    varied = [*sweep.motion, *sweep.bridge, *sweep.options]
    results = list(RESULT_COLUMNS)
    if sweep.base is not None and Layout.of(sweep.base).suffixed:
        results += [support_key(key, j) for j in range(1, sweep.base.n_spans)
                    for key in SUMMARY_KEYS[:-2]]
    for key, name in plot.items():
        choices, what = ((results, "result column") if key == "y"
                         else (varied, "varied parameter"))
        if name not in choices:
            raise ValueError(f"sweep plot {key}={name!r}: not a {what} of the sweep"
                             f"{nearest(name, choices)}; {what}s: {', '.join(choices)}")


def unit_suffix(unit: str) -> str:
    """A unit as a column-name suffix, as the result columns carry theirs ("N/m" ->
    "_N_per_m", "m/s2" -> "_m_per_s2"); none for a ratio or a solver option."""
    if unit in ("", "1"):
        return ""
    return "_" + unit.replace("/", "_per_").replace(" ", "_")


def csv_columns(sweep: Sweep) -> dict[str, str]:
    """Each varied parameter's column name in the written table: its name with its SI unit
    (`period_s`, `span_m`, `bearing_kh_N_per_m`), as the results beside it say theirs."""
    return {name: name + unit_suffix(unit) for name, unit in varied_units(sweep).items()}


def plot_keys(plot: dict, sweep: Sweep) -> dict:
    """The plot's keys with a varied parameter named by its column in the written table
    (`period_s`) read as the parameter (`period`), so that either name draws it."""
    back = {column: name for name, column in csv_columns(sweep).items()}
    return {key: back.get(name, name) if key != "y" else name for key, name in plot.items()}


def varied_units(sweep: Sweep) -> dict[str, str]:
    """Each parameter the sweep varies and its SI unit ("" for a solver option)."""
    return {**{k: MOTION_UNITS[k] for k in sweep.motion},
            **{k: bridge_units()[k] for k in sweep.bridge}, **{k: "" for k in sweep.options}}
