"""A folder of ground-motion records through both solvers, one row per record.

`discover` pairs the files of a folder: PEER `.AT2` files by the station and component at the
end of their names (`RSN1063_NORTHR_RRS228.AT2` with `RSN1063_NORTHR_RRS-UP.AT2`; `H1`, `H2`,
numeric azimuths or `H`/`E`/`N` are horizontal, `UP`, `DWN`, `V`, `VER`, `Z` vertical), each
horizontal component with its station's vertical; CSV and text tables (time, horizontal,
optional vertical) one record each. The bridge model has one horizontal direction (the
transverse y), so each horizontal component is its own record.

A bouncing girder's landings are a chaotic sequence: the rows gate the peaks on
[0, horizon], where the horizon is the `compare.verify.metrics.agreement_horizon` of the two
solvers' events, and report statistics beyond it (separations per second, the fraction of
time open, the peak lift, the peak contact force) ungated. Beside it each row has the
analytic solver's **predictability horizon**: its agreement horizon with itself when the
input is scaled by 1 + `PERTURBATION`. Where the solvers' horizon reaches it, they agree as
long as the problem itself is predictable.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from bridge import Bridge, GroundMotion, Response
from bridge.records import UNITS

from compare.run.cases import Case, paired, perturbed
from compare.verify import gates, metrics
from compare.verify.demands import beyond_capacity

VERTICAL = ("UP", "DWN", "DN", "V", "VER", "VERT", "Z")
#: the component codes a record file's name may end with
_CODES = r"H1|H2|HN|HE|UP|DWN|DN|VERT|VER|V|Z|H|E|N|\d{1,3}"
_COMPONENT = re.compile(rf"^(?P<station>.*?)[-_.]?(?P<component>{_CODES})$", re.IGNORECASE)
TABLE_SUFFIXES = (".csv", ".txt", ".dat")
#: Matched models, as the gated Table 1 studies.
OPTIONS = dict(switching="full", damping="modal")
QUANTITIES = {"pier_top_y": "pier top", "girder_y": "girder", "bearing_y": "bearing"}
#: Relative change of the input for the predictability horizon [-].
PERTURBATION = 1e-6


@dataclass(frozen=True)
class RecordInput:
    """One record to run: a horizontal component and, optionally, its vertical.

    name : the row's name (station and component)
    horizontal, vertical : AT2 files, or `horizontal` a table holding both components
    units : a table's acceleration unit (a key of `bridge.records.UNITS`)
    pga : scale both components so that the horizontal peak is `pga` [m/s2] (None: as read)
    vertical_delay : the vertical component starts this much later [s]
    """

    name: str
    horizontal: Path
    vertical: Path | None = None
    units: str = "g"
    pga: float | None = None
    vertical_delay: float = 0.0

    @property
    def is_table(self) -> bool:
        return self.horizontal.suffix.lower() in TABLE_SUFFIXES

    def motion(self) -> GroundMotion:
        """The record as a `GroundMotion` (read, validated, scaled)."""
        if self.is_table:
            return GroundMotion.from_table(self.horizontal, units=self.units, pga=self.pga,
                                           vertical_delay=self.vertical_delay)
        return GroundMotion.from_at2(self.horizontal, self.vertical, pga=self.pga,
                                     vertical_delay=self.vertical_delay)


def split_name(stem: str) -> tuple[str, str, bool]:
    """(station, component, is vertical) of a record file's stem, read alone: the longest
    component code at the end (`_COMPONENT`), the whole stem where none is."""
    match = _COMPONENT.match(stem)
    if not match or not match.group("station"):
        return stem, "", False
    component = match.group("component")
    return match.group("station"), component, component.upper() in VERTICAL


def _readings(stem: str) -> list[tuple[str, str, bool]]:
    """Every way to read `stem` as station + [separator] + component code, the whole stem as
    a station with no component last. A name such as OAKLAND_STATION ends in a letter that
    is also a code (N), so which reading is meant shows only beside the other files."""
    out = []
    for cut in range(1, len(stem)):
        component = stem[cut:]
        if not re.fullmatch(_CODES, component, re.IGNORECASE):
            continue
        station = stem[:cut]
        station = station[:-1] if station[-1] in "-_." else station
        if station:
            out.append((station, component, component.upper() in VERTICAL))
    return out + [(stem, "", False)]


@dataclass(frozen=True)
class Survey:
    """What a folder of records holds: the records to run, and each file not used, with
    why (`unused`: (file name, reason))."""

    records: list
    unused: list


def survey(folder, units: str = "g", pga: float | None = None) -> Survey:
    """Every record of `folder`, sorted by name, and the files not used (see the module
    docstring for the pairing).

    Each vertical AT2 file is paired with the horizontals whose station it names, however
    those read alone; a vertical that pairs with no horizontal, a station with two
    verticals, or a folder with no record, is refused, naming the files: what the user
    meant by them is not clear, and running without them would drop a component silently."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder}: not a folder of records")
    if units not in UNITS:
        raise ValueError(f"units must be one of {sorted(UNITS)}, got {units!r}")
    out, unused, at2 = [], [], []
    for path in sorted(folder.iterdir()):
        suffix = path.suffix.lower()
        if path.is_dir():
            unused.append((path.name, "a folder (records are read from this folder only)"))
        elif suffix in TABLE_SUFFIXES:
            out.append(RecordInput(path.stem, path, units=units, pga=pga))
        elif suffix == ".at2":
            at2.append(path)
        else:
            unused.append((path.name, f"not a record file (*.AT2, or tables "
                                      f"{', '.join(TABLE_SUFFIXES)})"))
    for station, horizontals, vertical in _pair(folder, at2):
        for component, path in horizontals:
            name = f"{station}_{component}" if component else station
            out.append(RecordInput(name, path, vertical, pga=pga))
    if not out:
        raise ValueError(f"{folder}: no record files (*.AT2, or tables {TABLE_SUFFIXES})"
                         + (f"; not used: {', '.join(n for n, _ in unused)}" if unused else ""))
    return Survey(sorted(out, key=lambda r: r.name), unused)


def _pair(folder: Path, files: list[Path]) -> list[tuple[str, list, Path | None]]:
    """(station, [(component, horizontal file)], vertical file or None) of the AT2 files."""
    readings = {p: _readings(p.stem) for p in files}
    horizontal_stations = {p: {r[0] for r in readings[p] if not r[2]} for p in files}
    verticals: dict[str, list[Path]] = {}
    for path in files:
        own = split_name(path.stem)
        # a vertical names the station of another file; the longest such station wins
        named = sorted((r for r in readings[path] if r[2] and any(
            r[0] in horizontal_stations[q] for q in files if q != path)),
            key=lambda r: -len(r[0]))
        if named:
            verticals.setdefault(named[0][0], []).append(path)
        elif own[2]:
            raise ValueError(f"{folder / path.name}: a vertical component ({own[1]}) of "
                             f"station {own[0]!r}, but no horizontal file of that station is "
                             "in the folder; add its horizontal component or move it out")
    for station, paths in verticals.items():
        if len(paths) > 1:
            raise ValueError(f"{folder}: station {station!r} has {len(paths)} vertical "
                             f"components ({', '.join(p.name for p in paths)}); keep one")
    taken = {p for paths in verticals.values() for p in paths}
    groups: dict[str, list] = {}
    for path in files:
        if path in taken:
            continue
        paired = sorted((r for r in readings[path] if not r[2] and r[0] in verticals),
                        key=lambda r: -len(r[0]))
        station, component, _ = paired[0] if paired else split_name(path.stem)
        groups.setdefault(station, []).append((component, path))
    return [(station, members, verticals[station][0] if station in verticals else None)
            for station, members in groups.items()]


def discover(folder, units: str = "g", pga: float | None = None) -> list[RecordInput]:
    """The records of `folder` (`survey`, without the list of files not used)."""
    return survey(folder, units, pga).records


def cases(bridge: Bridge, records: list[RecordInput], modal_check: bool = True,
          fe_check: bool = False) -> dict[tuple, Case]:
    """(record name, "analytic" | "opensees" | "perturbed") -> the matched-model case, both
    solvers on one output grid; "perturbed" is the analytic one with the input scaled by
    1 + `PERTURBATION` (for the predictability horizon). `modal_check` is the analytic
    solver's option of that name, `fe_check` OpenSees' `discretisation_check`."""
    out = {}
    analytic = OPTIONS if modal_check else {**OPTIONS, "modal_check": False}
    opensees = {**OPTIONS, "discretisation_check": True} if fe_check else OPTIONS
    for record in records:
        an, fe = paired(bridge, record.motion(), {"analytic": analytic, "opensees": opensees})
        out[(record.name, "analytic")], out[(record.name, "opensees")] = an, fe
        out[(record.name, "perturbed")] = perturbed(an, PERTURBATION)
    return out


def motions(cases: dict) -> dict:
    """record name -> the `GroundMotion` of its analytic case (`cases`' keys are
    (record, solver), as `cases` makes them)."""
    return {name: case.motion for (name, solver), case in cases.items() if solver == "analytic"}


def _matched_starts(an: Response, fe: Response, horizon: float) -> float:
    """The largest |start difference| [s] of the events both solvers have before `horizon`."""
    pairs = [(a.time, b.time) for a, b in zip(an.events, fe.events)
             if max(a.time, b.time) < horizon]
    return max((abs(a - b) for a, b in pairs), default=float("nan"))


def _separations(resp: Response, support: int | None) -> list[float]:
    """Times [s] of the separations of the bearing over interior support `support` (None:
    the two-span model's one bearing)."""
    return resp.event_times("separation", support)


def row(name: str, an: Response, fe: Response, twin: Response | None = None,
        tolerance_pct: dict = gates.PULSE_TOLERANCE_PCT, support: int | None = None,
        abutment: bool = False) -> dict:
    """One record's comparison: peaks over [0, horizon] (gated), statistics after it (not
    gated), and, with `twin` (the analytic run of the perturbed input), the predictability
    horizon. Lengths in mm, forces in MN, times in s. On a multi-span bridge, one row per
    interior `support` (its columns `<quantity>_<j>`, its bearing's separations, its pier's
    demands), and with `abutment` one for the bearing under the girder end `support` (0 or
    N: its `abutment_<quantity>_<j>` columns, the girder end's displacement gated, no pier);
    the horizon is every bearing's, as on the multi-span verify page."""
    dt = float(an.meta["options"]["dt"])
    horizon, _, whole = metrics.agreed_window(an, fe, dt)
    predictable = (metrics.agreement_horizon(an, twin, tolerance=dt) if twin is not None
                   else float("nan"))
    out = {"record": name, "support": support,
           **({"abutment": abutment} if an.abutment_numbers else {}),
           "duration_s": float(min(an.time[-1], fe.time[-1])), "dt_s": dt,
           "horizon_s": horizon, "whole_record": whole,
           "predictability_s": predictable,
           "at_predictability": bool(horizon >= predictable - dt)}
    peaks, within = _peaks(an, fe, None if whole else horizon, tolerance_pct, support,
                           abutment)
    out.update(peaks)
    sa, sf = _separations(an, support), _separations(fe, support)
    t1a, t1f = (times[0] if times else float("nan") for times in (sa, sf))
    out.update({
        "separations_analytic": len(sa), "separations_opensees": len(sf),
        "first_separation_analytic_s": t1a, "first_separation_opensees_s": t1f,
        "first_separation_difference_s": t1f - t1a,
        "worst_start_difference_s": _matched_starts(an, fe, horizon),
        # the analytic modal check doubles the vertical modes until the landings converge
        "analytic_vertical_modes": an.meta["converged"].get("vertical_modes",
                                                            an.meta["options"]["n_modes"]),
        "analytic_modal_check": an.meta["converged"]["reason"],
        "analytic_verdict": checked(an),
        "opensees_check": fe.meta["converged"]["reason"],
        "opensees_verdict": checked(fe),
        "analytic_n_modes": an.meta["options"]["n_modes"],
        **{f"{key}_{solver}": value for solver, resp in (("analytic", an), ("opensees", fe))
           for key, value in beyond(resp, horizon, support, abutment).items()},
        "dcr_moment_analytic": float("nan") if abutment else an.peak("dcr_moment",
                                                                     support=support),
        "dcr_moment_opensees": float("nan") if abutment else fe.peak("dcr_moment",
                                                                     support=support),
        "beyond_capacity": "" if abutment else beyond_capacity(an, fe, support=support),
        "within_tolerance": within,
        "first_separation_within_step": metrics.same_time(t1a, t1f, dt),
    })
    return out


def _peaks(an: Response, fe: Response, until: float | None, tolerance_pct: dict,
           support: int | None, abutment: bool) -> tuple[dict, bool]:
    """Each solver's located peak [mm] of every `QUANTITIES` column at `support` (None: the
    paper's one pier) up to `until` [s] (all of it for None), their difference [%], and
    whether all are within `tolerance_pct`; at an abutment's bearing the girder end's
    alone, the others NaN (no pier there)."""
    out, within = {}, True
    for column in QUANTITIES:
        if abutment and column != "girder_y":
            out.update(dict.fromkeys((f"{column}_analytic_mm", f"{column}_opensees_mm",
                                      f"{column}_difference_pct"), float("nan")))
            continue
        a, f = (r.peak(column, until, support=support) for r in (an, fe))
        diff = metrics.relative_pct(a, f)
        out.update({f"{column}_analytic_mm": 1e3 * a, f"{column}_opensees_mm": 1e3 * f,
                    f"{column}_difference_pct": diff})
        within &= bool(abs(diff) <= tolerance_pct[column])
    return out, within


def checked(resp: Response) -> str:
    """A solver's own verdict in a word: "passed", "failed", or "not checked" where it
    made no comparison (`meta["converged"]["verdict"]` None)."""
    verdict = resp.meta["converged"]["verdict"]
    return "not checked" if verdict is None else ("passed" if verdict else "failed")


def beyond(resp: Response, horizon: float, support: int | None = None,
           abutment: bool = False) -> dict[str, float]:
    """Statistics of the response after `horizon` [s] (the whole record if it is 0), where
    the event sequences no longer match one to one: separations per second, the fraction of
    the time the bearing is open [-], the peak lift of the girder off the bearing [mm] and
    the peak contact force [MN]; of the bearing over interior `support` on a multi-span
    bridge, or with `abutment` of the one under that girder end (on the ground)."""
    frame = resp.frame[resp.frame.index >= horizon]
    span = float(resp.time[-1] - horizon)
    if frame.empty or span <= 0.0:
        return {"rate_per_s": float("nan"), "open_fraction": float("nan"),
                "peak_lift_mm": float("nan"), "peak_contact_MN": float("nan")}
    # z is from static equilibrium, where the bearing is compressed by N_static / K_z
    static, kz = resp.static_bearing(support, abutment)
    gap = frame[resp.column("girder_z", support)].to_numpy() - (
        0.0 if abutment else frame[resp.column("pier_top_z", support)].to_numpy())
    separations = [t for t in _separations(resp, support) if t >= horizon]
    return {"rate_per_s": len(separations) / span,
            "open_fraction": float(np.mean(frame[resp.column("state", support)].to_numpy()
                                           == "separated")),
            "peak_lift_mm": 1e3 * float(max(np.max(gap) - static / kz, 0.0)),
            "peak_contact_MN": 1e-6 * resp.maximum(resp.column("contact_force", support),
                                                   since=horizon)}


def table(records: list[RecordInput], done: dict[tuple, Response]) -> pd.DataFrame:
    """One row per record (per record and interior support on a multi-span bridge, and
    abutment bearing where it has them) from responses keyed (record name, solver)."""
    rows = []
    for r in records:
        an = done[(r.name, "analytic")]
        fe, twin = done[(r.name, "opensees")], done.get((r.name, "perturbed"))
        rows += [row(r.name, an, fe, twin, support=j) for j in an.piers]
        rows += [row(r.name, an, fe, twin, support=j, abutment=True)
                 for j in an.abutment_numbers]
    return pd.DataFrame(rows)


def where(r) -> str:
    """A row's name in a sentence: "record X", and its support on a multi-span bridge."""
    support = getattr(r, "support", None)
    if support is None or support != support:
        return f"record {r.record}"
    place = "abutment" if getattr(r, "abutment", False) is True else "support"
    return f"record {r.record}, {place} {int(support)}"


def failures(df: pd.DataFrame) -> list[str]:
    """One sentence per record out of tolerance up to its horizon."""
    out = []
    for _, r in df.iterrows():
        if not r.within_tolerance:
            # an abutment's row has the girder end's alone (the others NaN)
            worst = max(QUANTITIES, key=lambda c: np.nan_to_num(
                abs(r[f"{c}_difference_pct"]), nan=-1.0))
            out.append(f"{where(r)}: {QUANTITIES[worst]} peak differs by "
                       f"{r[f'{worst}_difference_pct']:+.2f} % up to {r.horizon_s:.3f} s")
        if not r.first_separation_within_step:
            out.append(f"{where(r)}: first separation {r.first_separation_analytic_s:.4f} "
                       f"s (analytic) vs {r.first_separation_opensees_s:.4f} s (OpenSees)")
    return out
