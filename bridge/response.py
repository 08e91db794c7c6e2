"""The response container both solvers return, so the comparison never asks which one ran."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from .columns import Layout

#: Columns of every `Response.frame`, SI units. Displacements are relative to the ground;
#: vertical ones are measured from the static equilibrium under gravity (zero at rest).
COLUMNS: dict[str, str] = {
    "girder_y": "horizontal displacement of the girder at x = 0 (over the pier) [m]",
    "pier_top_y": "horizontal displacement of the pier top [m]",
    "bearing_y": "bearing deformation, girder_y - pier_top_y [m]",
    "girder_z": "vertical displacement of the girder at x = 0 from static equilibrium [m]",
    "pier_top_z": "vertical displacement of the pier top from static equilibrium [m]",
    "contact_force": "vertical bearing contact force N(t), compression positive [N]",
    "pier_base_moment": "pier-base bending moment E_c I_c y''(0) (Eq 31) [N m]",
    "shear_key_force": "shear-key collision force F_col(t) (Eq 33-36) [N]",
    "bearing_force_y": "horizontal bearing force on the girder's side, spring + dashpot [N]",
    "dcr_moment": "pier-base flexural demand-capacity ratio |M(0, t)| / M_u (Eq 30) [-]",
    "dcr_moment_axial": "as dcr_moment, with M_u at the axial load N(t) + pier and cap weight [-]",
    "dcr_shear_key": "shear-key demand-capacity ratio |F_col(t)| / V_N (Eq 33) [-]",
    "state": "vertical contact state: 'contact' or 'separated'",
    "coupling": "horizontal bearing: 'coupled' or 'decoupled' (follows `state` by the switching policy)",
}


def _missing(names, layout: Layout) -> list[str]:
    """The shared columns a frame with columns `names` lacks for its `layout`: each pier's
    of `COLUMNS`."""
    names = set(names)
    return [c for c in layout.pier_columns(COLUMNS) if c not in names]


#: what a demand-capacity ratio past 1 means in this elastic model, by column
BEYOND_CAPACITY = {
    "dcr_moment": "the pier-base moment exceeds M_u; the model's pier is elastic, so past "
                  "this point it would have yielded and the later response is not the "
                  "bridge's",
    "dcr_shear_key": "the shear-key force exceeds V_N; the model's key is elastic, so it "
                     "would have failed",
}


def _per_pier(value, i: int) -> float:
    """Entry i of a per-support parameter as a response's meta holds it: the bridge's tuple
    (a list once read back from JSON), or one number in a meta written by hand."""
    return value[i] if isinstance(value, (list, tuple)) else value


def capacity_note(column: str, ratio: str, value: float | dict[str, float]) -> str:
    """One sentence for a peak demand-capacity ratio `value` >= 1 of `column`, the
    `ratio` of `BEYOND_CAPACITY` at some support (`Response.ratio_columns`); `value` may be
    each solver's, by name, so that a page beside a table of both says whose number it
    quotes."""
    if isinstance(value, dict):
        said = " and ".join(f"{v:.2f} ({solver})" for solver, v in value.items())
    else:
        said = f"{value:.2f}"
    return f"{column} = {said}: {BEYOND_CAPACITY[ratio]}"


@dataclass
class Response:
    """Time histories of one solver run on one case.

    Attributes
    ----------
    frame : pandas.DataFrame
        Indexed by time [s] (index name "time"), with the columns of `COLUMNS`.
    meta : dict
        At least "solver" ("analytic" or "opensees"), "options" (the solver keywords used),
        "bridge" (parameter dict), "motion" (motion description) and "events" (a list of
        `bridge.contract.Event`); `bridge.contract.assemble_response` builds it.
    """

    frame: pd.DataFrame
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if "layout" not in self.meta:
            raise ValueError("Response.meta lacks its 'layout' (the supports its columns are "
                             "of, bridge.columns.Layout.as_meta): a solver's response and "
                             "the results reader declare it")
        missing = _missing(self.frame.columns, self.layout)
        if missing:
            raise ValueError(f"Response.frame lacks columns {missing}")
        if self.frame.index.name != "time":
            raise ValueError("Response.frame must be indexed by 'time' [s]")

    @classmethod
    def from_arrays(cls, time: np.ndarray, meta: dict[str, Any], **columns) -> "Response":
        """A response from output times [s] and one array per column (every column of
        `COLUMNS`, SI units; a solver's extra columns, such as the analytic
        `horizontal_energy` [J], follow them)."""
        if "layout" not in meta:
            raise ValueError("Response.from_arrays: meta lacks its 'layout' "
                             "(bridge.columns.Layout.as_meta)")
        layout = Layout.from_meta(meta["layout"])
        missing = _missing(columns, layout)
        if missing:
            raise ValueError(f"Response.from_arrays lacks columns {missing}")
        shared = layout.pier_columns(COLUMNS)
        # solver-specific extras (e.g. the analytic energy) follow the shared columns
        order = list(shared) + [name for name in columns if name not in shared]
        frame = pd.DataFrame({name: columns[name] for name in order},
                             index=pd.Index(np.asarray(time, dtype=float), name="time"))
        return cls(frame=frame, meta={**meta, "layout": layout.as_meta()})

    @classmethod
    def from_csv(cls, path, columns: dict[str, str] | None = None,
                 units: dict[str, str] | None = None, time: str = "time",
                 solver: str = "external") -> "Response":
        """A finite-element model's own results in the CSV file `path` (an OpenSees
        recorder's output joined into one table, or the exported script's CSV) as a
        response of solver `solver`, so that the workbench compares it with its own.

        columns : the file's column for each of ours (`COLUMNS`: girder_y, contact_force,
            ...); by default every column of the file named as ours
        units : the unit of each of our columns as the file gives it ("mm", "kN", "kN*m",
            ...; `bridge.results.UNITS`); SI where not said
        time : the file's time column [s]

        What the file does not give is NaN; the separations and re-contacts follow from
        the contact force (compression positive) where it is given (`bridge.results`). A
        multi-span model's file gives its columns per interior support (`girder_y_2`, ...:
        `bridge.columns.Layout`), as many supports as its highest number, and those of its
        abutments' bearings where it has them (`abutment_contact_force_0`, ...:
        `bridge.columns.ABUTMENT_COLUMNS`)."""
        from .results import read_table
        t, given, read = read_table(path, columns=columns, units=units, time=time)
        nan = np.full(t.size, np.nan)
        layout = read.pop("layout")
        names = layout.pier_columns(COLUMNS)
        # an abutment's bearing: the quantities the file gives there, and its state
        names += [n for n in given if n.startswith("abutment_")]
        data = {name: given.get(name, nan.copy()) for name in names}
        return cls.from_arrays(t, {"solver": solver, **read, "layout": layout.as_meta()},
                               **data)

    @property
    def layout(self) -> Layout:
        """The response's support axis (`bridge.columns.Layout`), as its solver declared it."""
        return Layout.from_meta(self.meta["layout"])

    @property
    def supports(self) -> tuple[int, ...]:
        """The supports this response has columns for, numbered along the bridge (0 the
        left abutment, 1 .. N - 1 the piers, N the right abutment): (1,) for the paper's
        bridge, (1, 2) for three spans on pinned abutments."""
        return self.layout.supports

    @property
    def piers(self) -> tuple[int, ...]:
        """The pier supports, 1 .. N - 1."""
        return self.layout.piers

    @property
    def multi_span(self) -> bool:
        """Whether the response's columns are per support (`girder_y_2`): every bridge but
        the paper's two-span one."""
        return self.layout.suffixed

    def meta_at(self, key: str, support: int | None = None):
        """A per-pier value of the meta (a capacity, a static force: a list, pier by pier)
        at the pier at `support`; `support` may be left out on a response of one pier."""
        return self.meta[key][self._pier_index(support)]

    def parameter_at(self, name: str, support: int | None = None) -> float:
        """A per-support parameter of the response's bridge (`Bridge.PER_SUPPORT`, in its
        SI unit) at the pier at `support`; `support` may be left out on one pier."""
        return _per_pier(self.meta["bridge"][name], self._pier_index(support))

    def _pier_index(self, support: int | None) -> int:
        """The index of the pier at `support` in a per-pier list (None: the one pier)."""
        if support is None:
            if len(self.piers) != 1:
                raise ValueError(f"say which pier, one of {self.piers}")
            support = self.piers[0]
        return self.piers.index(support)

    def column(self, quantity: str, support: int | None = None) -> str:
        """The frame's column of `quantity` (a name of `COLUMNS`) at `support` (along the
        bridge; may be left out where the response has one support)."""
        return self.layout.column(quantity, support)

    def series(self, quantity: str, support: int | None = None) -> np.ndarray:
        """The history of `quantity` at `support` (`column`), in its SI unit."""
        return self.frame[self.column(quantity, support)].to_numpy()

    def static_bearing(self, support: int | None = None, abutment: bool = False
                       ) -> tuple[float, float]:
        """(static contact force [N], K_z [N/m]) of a bearing, from the meta: the two-span
        model's one (support None), interior support j's, or with `abutment` the one under
        girder end j (0 or N). A vertical displacement from the static equilibrium opens
        the gap beyond the bearing's static compression N / K_z."""
        bridge = self.meta["bridge"]
        if abutment:
            side = 0 if support == 0 else 1
            return (self.meta["static_abutment_force_N"][side],
                    _per_pier(bridge["abutment_bearing_kz"], side))
        return (self.meta_at("static_contact_force_N", support),
                self.parameter_at("bearing_kz", support))

    @property
    def abutment_numbers(self) -> list:
        """The abutments (0 the left, N the right) whose bearings the response has columns
        for (`abutment_<quantity>_<j>`): none where the abutments are pinned."""
        return list(self.layout.abutments)

    @property
    def time(self) -> np.ndarray:
        """Output times [s]."""
        return self.frame.index.to_numpy()

    @property
    def solver(self) -> str:
        return str(self.meta.get("solver", "?"))

    @property
    def events(self) -> list:
        """The switching events (`bridge.events.Event`: kind, time [s], side), in time
        order."""
        return list(self.meta.get("events", []))

    def peak(self, column: str, until: float | None = None, support: int | None = None
             ) -> float:
        """max |column| over the history, or over t <= `until` [s] (SI units of the column);
        with `support`, `column` is a quantity and the peak that support's (`column`).

        Where the solver located its peaks between the output samples (`meta["peaks"]`:
        per column the times [s] and signed values of its candidate peaks, found on the
        exact solution by the analytic solver, over every analysis step by OpenSees), the
        peak is the largest of those and of the samples, so that it does not depend on the
        output step; otherwise it is the largest output sample."""
        if support is not None:
            column = self.column(column, support)
        if column not in self.frame.columns or column.split("_")[0] in ("state", "coupling"):
            numeric = [c for c in self.frame.columns
                       if c.split("_")[0] not in ("state", "coupling")]
            raise KeyError(f"Response.peak: no numeric column {column!r}; the columns are "
                           f"{', '.join(numeric)}")
        samples, located = self._values(column, until=until)
        return float(max(np.max(np.abs(samples), initial=0.0),
                         np.max(np.abs(located), initial=0.0)))

    def maximum(self, column: str, since: float | None = None) -> float:
        """The largest signed value of `column` (a compression-positive contact force's
        peak) over t >= `since` [s] (all of it if None), located peaks included as in
        `peak`."""
        return self.extremes(column, since=since)[1]

    def extremes(self, column: str, since: float | None = None, until: float | None = None
                 ) -> tuple[float, float]:
        """(smallest, largest) signed value of `column` on since <= t <= until [s] (all of
        it where None), located peaks included as in `peak`: what a signed comparison
        takes, so that a history with its sign flipped does not compare equal; NaN where
        the window holds nothing."""
        samples, located = self._values(column, since=since, until=until)
        if not (samples.size or located.size):
            return float("nan"), float("nan")
        return (float(min(np.min(samples, initial=np.inf), np.min(located, initial=np.inf))),
                float(max(np.max(samples, initial=-np.inf),
                          np.max(located, initial=-np.inf))))

    def _values(self, column: str, since: float | None = None, until: float | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
        """The output samples of `column` and the solver's located peak values
        (`meta["peaks"]`, none if it gave none) on since <= t <= until [s] (the samples
        up to half an output step past `until`, so that the one at `until` counts)."""
        t, values = self.time, self.frame[column].to_numpy()
        dt = float(t[1] - t[0]) if t.size > 1 else 0.0
        keep = np.ones(t.size, dtype=bool)
        if since is not None:
            keep &= t >= since
        if until is not None:
            keep &= t <= until + 0.5 * dt
        found = self.meta.get("peaks", {}).get(column) or {"times": [], "values": []}
        times, peaks = np.asarray(found["times"], float), np.asarray(found["values"], float)
        inside = np.ones(times.size, dtype=bool)
        if since is not None:
            inside &= times >= since
        if until is not None:
            inside &= times <= until
        return values[keep], peaks[inside]

    def beyond_capacity(self) -> dict[str, float]:
        """The peak demand-capacity ratios that reach 1 (Eq 30, 33), by column: the pier is
        elastic in both solvers, so a demand past its capacity is a number the model gives
        but the pier would not survive, and a page must say so beside it."""
        return {c: self.peak(c) for c in self.ratio_columns() if self.peak(c) >= 1.0}

    def ratio_columns(self, support: int | None = None) -> dict[str, str]:
        """The columns of the demand-capacity ratios of `BEYOND_CAPACITY` the response has,
        each with its ratio ("dcr_moment_2": "dcr_moment"), at `support` or at every pier,
        named by the layout rather than read back out of the columns' names."""
        piers = self.piers if support is None else (support,)
        named = {self.column(ratio, j): ratio for j in piers for ratio in BEYOND_CAPACITY}
        return {c: ratio for c, ratio in named.items() if c in self.frame.columns}

    def event_times(self, kind: str, support: int | None = None) -> list[float]:
        """Times [s] of the events of `kind`, in order: "separation" and "recontact" (the
        bearing's), "impact" and "release" (either shear key's); with `support`, those of
        that support's bearing or keys alone (`Event.support`)."""
        return [ev.time for ev in self.events
                if ev.kind == kind and (support is None or ev.support == support)]

    def first_event(self, kind: str, support: int | None = None) -> float:
        """Time [s] of the first event of `kind` (at `support`, as `event_times`), NaN if
        there is none."""
        times = self.event_times(kind, support)
        return times[0] if times else float("nan")
