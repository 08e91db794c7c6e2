"""A finite-element model's own results read as arrays for `Response.from_csv`: a CSV of
time and named columns (an OpenSees recorder's output joined into one table, or the CSV
the exported script writes), in the units its author names, so that the workbench
compares it with its solvers on the same bridge and motion.

What the file does not give stays NaN; the bearing deformation follows from the girder and
pier-top displacements, the contact state and the separations from the contact force
(compression positive: the bearing is open where it is not above zero), each separation
and re-contact placed where the force crosses zero, linearly between the samples. A
multi-span model's file names its columns per interior support, `<quantity>_<j>` (the
exported script's), and those at its abutments' bearings `abutment_<quantity>_<j>`
(`AT_ABUTMENT`), and each bearing's events name it (`Event.support`).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from .events import Event
from .columns import ABUTMENT_COLUMNS, Layout, split_support, support_suffix

#: what each unit is in SI, by the dimension of the columns it may be given for
UNITS = {"length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "in": 0.0254, "ft": 0.3048},
         "force": {"N": 1.0, "kN": 1e3, "MN": 1e6, "kip": 4448.2216152605},
         "moment": {"N*m": 1.0, "kN*m": 1e3, "MN*m": 1e6, "kip*ft": 1355.8179483314}}
#: the dimension of each column a result file may give
DIMENSIONS = {"girder_y": "length", "pier_top_y": "length", "bearing_y": "length",
              "girder_z": "length", "pier_top_z": "length", "contact_force": "force",
              "pier_base_moment": "moment", "shear_key_force": "force",
              "bearing_force_y": "force"}
#: the unit of a dimension where the file's is not said
SI = {"length": "m", "force": "N", "moment": "N*m"}


#: the quantities a result may give at an abutment's bearing (`abutment_<quantity>_<j>`,
#: `bridge.columns.Layout.column`): the numeric ones of `ABUTMENT_COLUMNS`
AT_ABUTMENT = tuple(name for name in ABUTMENT_COLUMNS if name in DIMENSIONS)
_ABUTMENT = re.compile(rf"abutment_({'|'.join(AT_ABUTMENT)})_(\d+)")


def quantity(column: str) -> str | None:
    """The quantity of `DIMENSIONS` a result column is ("girder_y_2" is "girder_y" at
    interior support 2, "abutment_contact_force_0" "contact_force" at the left abutment's
    bearing), or None."""
    found = _ABUTMENT.fullmatch(column)
    return found.group(1) if found else split_support(column, DIMENSIONS)[0]


def _place(column: str) -> tuple[str, str, int]:
    """Where a column is: (prefix, suffix, support) of its names, ("", "_2", 2) at interior
    support 2, ("", "", 1) for the two-span model (its pier is support 1),
    ("abutment_", "_0", 0) at the left abutment's bearing."""
    found = _ABUTMENT.fullmatch(column)
    if found:
        return "abutment_", f"_{found.group(2)}", int(found.group(2))
    j = split_support(column, DIMENSIONS)[1]
    return "", support_suffix(j), 1 if j is None else j


#: a header that names its unit: "girder_y [mm]" or "girder_y (mm)"
_HEADER_UNIT = re.compile(r"(.+?)\s*[\[(]\s*([^\])]+?)\s*[\])]")
#: the units a time column may name, to seconds
TIME_UNITS = {"s": 1.0, "sec": 1.0, "ms": 1e-3}


def _header_units(path: Path, table: pd.DataFrame, time: str
                  ) -> tuple[pd.DataFrame, dict[str, str]]:
    """The table with a unit in a header ("girder_y [mm]", "time (s)") taken off its name,
    and those units by column: the column is then neither dropped nor read in the wrong
    unit. The time column is converted to seconds here; it must exist."""
    units = {}
    for head in map(str, table.columns):
        found = _HEADER_UNIT.fullmatch(head.strip())
        if found:
            table = table.rename(columns={head: found.group(1)})
            units[found.group(1)] = found.group(2).strip()
    if time not in table.columns:
        raise ValueError(f"{path}: no time column {time!r}; its columns: "
                         f"{', '.join(map(str, table.columns))}")
    if time in units:
        scale = TIME_UNITS.get(units.pop(time))
        if scale is None:
            raise ValueError(f"{path}: line 1: column {time!r}: unit not a time unit; known: "
                             f"{', '.join(TIME_UNITS)}")
        table[time] = table[time].astype(float) * scale
    return table, units


def _refuse_non_finite(path: Path, table: pd.DataFrame, names) -> None:
    """Refuse a cell of the columns `names` that is not a finite number (empty, NaN, text),
    naming its line (the header is line 1) and column."""
    for name in names:
        values = pd.to_numeric(table[name], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise ValueError(f"{path}: line {bad[0] + 2}: column {name!r}: "
                             f"{str(table[name].iloc[bad[0]])!r} is not a finite number"
                             + (f" ({bad.size} such lines)" if bad.size > 1 else ""))


def _refuse_near_misses(path: Path, names, time: str) -> None:
    """Refuse a column whose name is close to one the results may give but is none of them
    ("girder_Y", "contact_forces"): it would be left out without a word. Columns nothing
    like ours (a step counter, a recorder's tag) are not read and need no name."""
    import difflib
    known = list(DIMENSIONS) + [f"abutment_{q}" for q in AT_ABUTMENT]
    for number, name in enumerate(map(str, names), start=1):
        if name == time or quantity(name):
            continue
        bare = re.sub(r"_\d+$", "", name)
        close = difflib.get_close_matches(bare.lower(), known, n=1, cutoff=0.8)
        if close:
            raise ValueError(f"{path}: line 1: column {number} {name!r} is not a column a "
                             f"result may give: did you mean {close[0]!r}"
                             f"{name[len(bare):] and ' with its support suffix'}? (or name "
                             "the columns with --column OURS=THEIRS)")


def _layout(columns) -> Layout:
    """The support axis a file's columns give (this is where a support is read from a
    column's name: the file's own naming): the paper's one pier where they are
    unsuffixed, else the piers 1 .. the highest numbered, and the abutments named."""
    places = [_place(c) for c in columns]
    numbered = [j for head, at, j in places if not head and at]
    ends = tuple(sorted({j for head, _, j in places if head}))
    if not numbered and not ends:
        return Layout((1,), (), False)
    return Layout(tuple(range(1, max(numbered, default=1) + 1)), ends, True)


def _unit(column: str, unit: str) -> float:
    """The SI factor of `unit` for `column` ("kN m", "kN.m" and "kNm" read as "kN*m")."""
    dimension = DIMENSIONS[quantity(column)]
    name = re.sub(r"(?<=[A-Za-z])[ .·]?(?=m$|ft$)", "*", unit.strip()) \
        if dimension == "moment" else unit.strip()
    known = UNITS[dimension]
    if name not in known:
        raise ValueError(f"{column}: unit {unit!r} is not a {dimension} unit; known: "
                         f"{', '.join(known)}")
    return known[name]


def contact_events(time: np.ndarray, force: np.ndarray, support: int = 1) -> list[Event]:
    """The separations (the force falling to zero or below) and re-contacts (rising above
    it) of a sampled contact force [N], at the zero crossing interpolated linearly [s]; of
    the bearing at `support` (1 the two-span model's pier, 0 and N the abutments)."""
    closed = force > 0.0
    events = []
    for k in np.flatnonzero(closed[1:] != closed[:-1]) + 1:
        f0, f1 = force[k - 1], force[k]
        t = time[k - 1] + (time[k] - time[k - 1]) * f0 / (f0 - f1) if f0 != f1 else time[k]
        events.append(Event("separation" if closed[k - 1] else "recontact", float(t),
                            support=support))
    return events


def read_table(path, columns: dict[str, str] | None = None,
               units: dict[str, str] | None = None, time: str = "time"
               ) -> tuple[np.ndarray, dict[str, np.ndarray], dict]:
    """The results in the CSV file `path`: its times [s], our columns it gives (SI units;
    `bearing_y` from the girder and pier top where not given, `state` from the contact
    force) and what was read (source, columns, units, events). `Response.from_csv` makes
    them a response; its docstring says the arguments."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such results file")
    table, header_units = _header_units(path, pd.read_csv(path), time)
    columns = _our_columns(path, table, columns, time)
    t = table[time].to_numpy(dtype=float)
    if t.size < 2 or np.any(np.diff(t) <= 0.0):
        raise ValueError(f"{path}: the times of column {time!r} must increase")
    units = _column_units(path, columns, units, header_units)
    _refuse_non_finite(path, table, [time, *columns.values()])
    data = {}
    for ours, theirs in columns.items():
        try:
            factor = _unit(ours, units.get(ours, SI[DIMENSIONS[quantity(ours)]]))
        except ValueError as err:
            where = f"line 1: column {theirs!r}: " if theirs in header_units else ""
            raise ValueError(f"{path}: {where}{err}") from None
        data[ours] = table[theirs].to_numpy(dtype=float) * factor
    events = _derived(t, data, columns)
    read = {"source": str(path), "columns": columns, "units": units,
            "events": sorted(events, key=lambda e: e.time), "layout": _layout(columns)}
    return t, data, read


def _our_columns(path: Path, table: pd.DataFrame, columns: dict[str, str] | None,
                 time: str) -> dict[str, str]:
    """Our column -> the file's, as given (checked: ours a known quantity, theirs in the
    file) or, where none are given, every column of the file named as ours."""
    if not columns:
        _refuse_near_misses(path, table.columns, time)
    columns = dict(columns or {c: c for c in table.columns if quantity(str(c))})
    for ours, theirs in columns.items():
        if not quantity(ours):
            raise ValueError(f"{ours!r} is not a column a result may give; known: "
                             f"{', '.join(DIMENSIONS)}, or one of them per interior support "
                             "of a multi-span model (girder_y_2), or abutment_<quantity>_<j> "
                             f"at an abutment's bearing ({', '.join(AT_ABUTMENT)})")
        if theirs not in table.columns:
            raise ValueError(f"{path}: no column {theirs!r} (for {ours}); its columns: "
                             f"{', '.join(map(str, table.columns))}")
    if not columns:
        raise ValueError(f"{path}: none of its columns is one of {', '.join(DIMENSIONS)} "
                         "(name them with columns=)")
    return columns


def _column_units(path: Path, columns: dict[str, str], units: dict[str, str] | None,
                  header_units: dict[str, str]) -> dict[str, str]:
    """Our column -> the unit its values are in: the one given, or the file's header's
    (a header that contradicts a given unit, or a unit given for a column not read, is
    refused)."""
    units = dict(units or {})
    for ours, theirs in columns.items():
        if theirs in header_units:
            if ours in units and units[ours] != header_units[theirs]:
                raise ValueError(f"{path}: line 1: column {theirs!r} says its unit is "
                                 f"{header_units[theirs]!r}, the units given {units[ours]!r}")
            units[ours] = header_units[theirs]
    unknown = set(units) - set(columns)
    if unknown:
        raise ValueError(f"units given for {', '.join(sorted(unknown))}, which the file is not "
                         "read for")
    return units


def _derived(t: np.ndarray, data: dict[str, np.ndarray], columns: dict[str, str]) -> list:
    """Fill in, at each support the columns give, what follows from them (the bearing's
    deformation where not given, the contact state, an empty coupling) and return the
    separations and re-contacts its contact force shows."""
    nan = np.full(t.size, np.nan)
    events = []
    for head, at, support in sorted({_place(c) for c in columns}):
        if not head and f"bearing_y{at}" not in columns:
            data[f"bearing_y{at}"] = (data.get(f"girder_y{at}", nan)
                                      - data.get(f"pier_top_y{at}", nan))
        force = data.get(f"{head}contact_force{at}")
        data[f"{head}state{at}"] = (np.where(force > 0.0, "contact", "separated")
                                    if force is not None else np.full(t.size, "", dtype=object))
        data[f"{head}coupling{at}"] = np.full(t.size, "", dtype=object)
        if force is not None:
            events += contact_events(t, force, support)
    return events
