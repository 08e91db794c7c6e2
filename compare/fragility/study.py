"""What a fragility study runs: suite, intensity measure, levels, methods, limit states,
OpenSees checks; read from a TOML study file (docs/fragility.md) and validated on
construction, a bad entry named with its file and key.

Example::

    suite = "synthetic"            # or a folder of records, or records = [...]
    measure = "pga"                # pga, pgv, sa_t1h, sa_t1v, pga_v
    levels = [0.1, 0.2, 0.4, 0.8]  # in the measure's page unit (g, or m/s for pgv)
    methods = ["stripes", "cloud"] # and "ida"
    fe_checks = 8
    vertical_damping_ratio = 0.05  # replaces the bridge's
    [[limit_state]]
    name = "pier"
    demand = "dcr_moment"
    threshold = 1.0
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from bridge.files import read_toml
from compare.fragility.intensity import MEASURES, check_measure
from compare.fragility.limits import DEFAULTS, LimitState

METHODS = ("stripes", "ida", "cloud")
#: the default number of stripes, spread from half the suite's smallest IM to 1.5 times
#: its largest (geometrically)
DEFAULT_STRIPES = 8
#: a suite smaller than this is fitted with a warning about its size
SMALL_SUITE = 10
KEYS = {"suite", "records", "units", "measure", "levels", "methods", "limit_state",
        "fe_checks", "fe_check", "vertical_damping_ratio", "ida_bisections", "bootstrap",
        "modal_check"}


@dataclass(frozen=True)
class Study:
    """suite : "synthetic", a folder of records, or None with `records` (files)
    measure : a key of `intensity.MEASURES`
    levels : IM levels of the stripes, in the measure's page unit (g for accelerations,
        m/s for pgv); None: `DEFAULT_STRIPES` spanning the suite
    methods : of `METHODS`; stripes always runs when ida does (IDA starts from them)
    limit_states : `limits.LimitState`s
    fe_checks : runs rerun in OpenSees (0: none)
    fe_check : OpenSees' own discretisation check on those runs (3x their cost)
    vertical_damping_ratio : replaces the bridge's (None: the bridge's own)
    ida_bisections : halvings of each record's bracket of a capacity
    bootstrap : resamples of the records for the confidence bands
    modal_check : the analytic solver's modal check on every run
    """

    suite: str | None = "synthetic"
    records: tuple = ()
    units: str = "g"
    measure: str = "pga"
    levels: tuple | None = None
    methods: tuple = ("stripes", "cloud")
    limit_states: tuple = DEFAULTS
    fe_checks: int = 8
    fe_check: bool = False
    vertical_damping_ratio: float | None = None
    ida_bisections: int = 3
    bootstrap: int = 100
    modal_check: bool = True
    base: Path = field(default=Path("."), compare=False)

    def __post_init__(self) -> None:
        check_measure(self.measure)
        if self.suite is None and not self.records:
            raise ValueError("Study needs a suite (\"synthetic\" or a folder) or records")
        bad = [m for m in self.methods if m not in METHODS]
        if bad or not self.methods:
            raise ValueError(f"Study.methods must be some of {METHODS}, got "
                             f"{list(self.methods)!r}")
        if self.levels is not None:
            levels = tuple(self.levels)
            if len(levels) < 1 or not all(_positive(v) for v in levels) \
                    or list(levels) != sorted(set(levels)):
                raise ValueError(f"Study.levels must be increasing numbers > 0 "
                                 f"[{MEASURES[self.measure][2]}], got {list(levels)!r}")
        if not self.limit_states:
            raise ValueError("Study.limit_states must list at least one limit state")
        names = [ls.name for ls in self.limit_states]
        if len(set(names)) != len(names):
            raise ValueError(f"Study.limit_states: names repeat: {names}")
        for name, low in (("fe_checks", 0), ("ida_bisections", 1), ("bootstrap", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"Study.{name} must be an integer >= {low}, got {value!r}")
        if self.vertical_damping_ratio is not None and not (
                _number(self.vertical_damping_ratio) and 0 <= self.vertical_damping_ratio < 1):
            raise ValueError(f"Study.vertical_damping_ratio must be in [0, 1), got "
                             f"{self.vertical_damping_ratio!r}")

    @property
    def im_factor(self) -> float:
        """SI -> the measure's page unit."""
        return MEASURES[self.measure][3]

    @classmethod
    def from_toml(cls, path) -> "Study":
        """A study from its file; relative paths in it are from the file's folder."""
        path = Path(path)
        data, _ = read_toml(path, known=KEYS)
        try:
            return cls(**_arguments(data, path.parent))
        except (TypeError, ValueError) as err:
            raise ValueError(f"{path}: {err}") from err


def _arguments(data: dict, base: Path) -> dict:
    out = {k: v for k, v in data.items() if k != "limit_state"}
    if "records" in out:
        out["records"] = tuple(out["records"])
        out.setdefault("suite", None)
    if "suite" in out and out["suite"] not in (None, "synthetic"):
        folder = Path(out["suite"])
        out["suite"] = str(folder if folder.is_absolute() else base / folder)
    for key in ("levels", "methods"):
        if key in out:
            out[key] = tuple(out[key])
    if "limit_state" in data:
        entries = data["limit_state"]
        if not isinstance(entries, list):
            raise ValueError("limit_state must be an array of tables ([[limit_state]])")
        states = []
        for i, entry in enumerate(entries):
            extra = sorted(set(entry) - {"name", "demand", "threshold", "source"})
            if extra:
                raise ValueError(f"limit_state[{i}] has unknown keys {extra}")
            try:
                states.append(LimitState(**{"source": "study file", **entry}))
            except TypeError as err:
                raise ValueError(f"limit_state[{i}] needs name, demand and threshold "
                                 f"({err})") from err
        out["limit_states"] = tuple(states)
    return {**out, "base": base}


def _number(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float)) \
        and math.isfinite(value)


def _positive(value) -> bool:
    return _number(value) and value > 0
