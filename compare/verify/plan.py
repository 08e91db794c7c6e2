"""What a verify run runs: the baseline's Table 1 set, or a bridge file's own.

`VerifyPlan.baseline()` is the paper's page (`reports/table1.md`): Table 1's periods, the
error budget, the separation survey against the paper's statement. `VerifyPlan.for_bridge`
is any other bridge's page (`reports/<bridge name>/table1.md`), from the bridge file's
`[verify]` table or, by default, harmonic periods placed around the bridge's own first
vertical and horizontal periods (where its switching happens) and the shipped pulse; the
same gates either way, no paper columns, no budget.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from bridge import Bridge, checks

from compare.records.analysis import RecordInput
from compare.verify import demands, design, table1

#: [verify] keys of a bridge file
VERIFY_KEYS = ("periods", "vh", "contact", "pulse", "records", "convergence", "shear_keys")
#: Default periods, as multiples of the bridge's own: its first vertical contact period
#: (resonant vertical shaking lifts the girder), its first horizontal one, and beyond it.
DEFAULT_MULTIPLES = (("vertical", 1.0), ("horizontal", 1.0), ("horizontal", 1.5))


@dataclass(frozen=True)
class VerifyPlan:
    """name : the page's folder (reports/ for the baseline, reports/<name>/ otherwise)
    gated, budget : the Table 1 studies that gate and those that only inform
    converge : the studies whose rows get the convergence study
    records : records run through both solvers, gated up to their agreement horizon
    paper : whether the page sets the paper's Table 1 beside ours and surveys separation
        against the paper's statement (the baseline only)
    key_cases : the (T [s], V/H) harmonic cases of the shear-key collision rows (the
        paper's two on its page; on a bridge file's, those at which its keys close,
        `compare.verify.design.key_cases`); none: no shear-key rows
    notes : sentences the page states about how its cases were chosen
    """

    name: str
    gated: tuple = table1.GATED
    budget: tuple = table1.BUDGET
    converge: tuple = (table1.FIXED,)
    records: tuple = ()
    paper: bool = True
    key_cases: tuple = demands.CASES
    notes: tuple = field(default=())

    @classmethod
    def baseline(cls, convergence: str = "all") -> "VerifyPlan":
        """The paper's page; `convergence` "all" studies every gated row, "fixed" the
        V/H = 0.65 rows only."""
        checks.choice("VerifyPlan", "convergence", convergence, ("fixed", "all"))
        return cls("baseline", converge=table1.GATED if convergence == "all"
                   else (table1.FIXED,))

    @classmethod
    def for_bridge(cls, bridge: Bridge, table: dict | None = None, where: str = "[verify]",
                   folder: Path | None = None) -> "VerifyPlan":
        """The plan of a bridge file's page: its `[verify]` table (keys `VERIFY_KEYS`;
        `where` names the file in errors, record paths are relative to `folder`)."""
        table = dict(table or {})
        unknown = sorted(set(table) - set(VERIFY_KEYS))
        if unknown:
            raise ValueError(f"{where}: unknown keys {unknown}; known: {', '.join(VERIFY_KEYS)}")
        notes = []
        if "periods" in table:
            periods = _periods(table["periods"], where)
        else:
            periods, note = default_periods(bridge)
            notes.append(note)
        vhs = table.get("vh", [0.65, "dynamic"])
        if not isinstance(vhs, list) or not vhs:
            raise ValueError(f"{where}: vh must be a non-empty list of V/H values or "
                             f"'dynamic', got {vhs!r}")
        gated = [_harmonic_study(vh, periods, where) for vh in vhs]
        if "vh" not in table:
            lifting, note = _lifting_study(bridge, periods, where)
            gated += lifting
            notes.append(note)
        if _flag(table, "contact", where):
            gated.append(dataclasses.replace(table1.CONTACT, periods=periods))
        if _flag(table, "pulse", where):
            gated.append(table1.PULSE)
        records = tuple(_record(spec, i, where, folder or Path("."))
                        for i, spec in enumerate(table.get("records", [])))
        converge = (gated[0],) if _flag(table, "convergence", where) else ()
        key_cases = ()
        if _flag(table, "shear_keys", where):
            key_cases, note = design.key_cases(bridge, periods)
            notes.append(note)
        return cls(bridge.variant, gated=tuple(gated), budget=(), converge=converge,
                   records=records, paper=False, key_cases=key_cases, notes=tuple(notes))


def default_periods(bridge: Bridge) -> tuple[tuple[float, ...], str]:
    """Harmonic periods [s] around the bridge's own (`DEFAULT_MULTIPLES`), rounded to 0.01 s,
    and a sentence saying where they come from."""
    from analytic import periods
    own = {d: float(periods(bridge, d, "contact", n=1)[0]) for d in ("vertical", "horizontal")}
    chosen = sorted({max(0.05, round(k * own[d], 2)) for d, k in DEFAULT_MULTIPLES})
    note = (f"The harmonic periods are placed around this bridge's own (the bridge file has "
            f"no [verify] periods): its first vertical contact-state period "
            f"{own['vertical']:.3f} s, its first horizontal one {own['horizontal']:.3f} s and "
            f"1.5 times that, rounded to 0.01 s: {', '.join(f'{p:g}' for p in chosen)} s.")
    return tuple(chosen), note


def _periods(values, where: str) -> tuple[float, ...]:
    if not isinstance(values, list) or not values:
        raise ValueError(f"{where}: periods must be a non-empty list of periods [s], "
                         f"got {values!r}")
    try:
        return tuple(sorted({checks.positive("[verify]", "periods", v) for v in values}))
    except ValueError as err:
        raise ValueError(f"{where}: {str(err).replace('[verify].', '')}") from None


def _flag(table: dict, key: str, where: str) -> bool:
    value = table.get(key, True)
    if not isinstance(value, bool):
        raise ValueError(f"{where}: {key} must be true or false, got {value!r}")
    return value


def _harmonic_study(vh, periods: tuple, where: str) -> table1.Study:
    if vh == "dynamic":
        return dataclasses.replace(table1.DYNAMIC, periods=periods)
    if isinstance(vh, bool) or not isinstance(vh, (int, float)) or vh <= 0:
        raise ValueError(f"{where}: vh values must be numbers > 0 or 'dynamic', got {vh!r}")
    if vh == table1.FIXED.vh:
        return dataclasses.replace(table1.FIXED, periods=periods)
    return dataclasses.replace(table1.FIXED, name=f"vh_{vh:g}", vh=float(vh), periods=periods,
                               title=f"V/H = {vh:g}, matched models")


def _lifting_study(bridge: Bridge, periods: tuple, where: str) -> tuple[list, str]:
    """The study at the smallest V/H at which the analytic solver lifts a bearing at
    enough of the page's periods (`design.lifting_vh`), where the default V/H = 0.65 does
    not already (then none), and the sentence saying so."""
    vh, found = design.lifting_vh(bridge, periods)
    if vh is None:
        return [], (f"No V/H up to {design.LIFT_VH[-1]:g} lifts a bearing of this bridge at "
                    "the page's periods in the analytic solver: every harmonic row compares "
                    "the contact state, and the page claims nothing about switching.")
    lifted = ", ".join(f"{n} at T = {p:g} s" for p, n in found.items() if n)
    said = (f"separations in the analytic solver: {lifted}")
    if vh == table1.FIXED.vh:
        return [], f"V/H = {vh:g} lifts the bearings at the page's periods ({said})."
    study = dataclasses.replace(
        _harmonic_study(vh, periods, where), name=f"lift_vh_{vh:g}",
        title=f"V/H = {vh:g}, where this bridge's bearings lift, matched models")
    return [study], (f"V/H = {table1.FIXED.vh:g} lifts no bearing at enough of the page's "
                     f"periods, so the page adds V/H = {vh:g}, the smallest of "
                     f"{', '.join(f'{v:g}' for v in design.LIFT_VH)} at which one lifts at "
                     f"{min(design.LIFTED_PERIODS, len(periods))} of them ({said}).")


def _record(spec, index: int, where: str, folder: Path) -> RecordInput:
    """A [verify] record: "H.AT2", ["H.AT2", "V.AT2"], or a table { table = "r.csv",
    units = "g" }, each optionally with pga [m/s2]."""
    if isinstance(spec, str):
        spec = {"horizontal": spec}
    elif isinstance(spec, list) and 1 <= len(spec) <= 2 and all(isinstance(s, str) for s in spec):
        spec = dict(zip(("horizontal", "vertical"), spec))
    if not isinstance(spec, dict):
        raise ValueError(f"{where}: records[{index}] must be a file, a [horizontal, vertical] "
                         f"pair or a table, got {spec!r}")
    known = {"horizontal", "vertical", "table", "units", "pga", "name"}
    unknown = sorted(set(spec) - known)
    if unknown or ("horizontal" in spec) == ("table" in spec):
        raise ValueError(f"{where}: records[{index}] needs 'horizontal' (AT2) or 'table' "
                         f"(CSV), and only the keys {sorted(known)}, got {spec!r}")
    first = folder / spec.get("horizontal", spec.get("table"))
    vertical = folder / spec["vertical"] if "vertical" in spec else None
    for path in (first, vertical):
        if path is not None and not path.is_file():
            raise ValueError(f"{where}: records[{index}]: no such file {path}")
    pga = spec.get("pga")
    if pga is not None and (isinstance(pga, bool) or not isinstance(pga, (int, float))
                            or pga <= 0):
        raise ValueError(f"{where}: records[{index}].pga must be > 0 [m/s2], got {pga!r}")
    return RecordInput(str(spec.get("name", first.stem)), first, vertical,
                       units=str(spec.get("units", "g")), pga=pga)
