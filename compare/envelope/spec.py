"""What an envelope map samples, read from a TOML spec file (`python -m compare envelope
SPEC`) and validated on construction, a bad entry named with its file and key.

Example::

    bridge = "three-span.toml"     # a bridge file, from the spec's folder (default: the
                                   # paper's bridge, or the command's --bridge)
    period = 0.2                   # the harmonic motion's period [s], or instead
    # record = "rsn_H.AT2"         # a record's horizontal AT2 file, from the spec's folder,
    # vertical = "rsn_V.AT2"       # and its vertical one (needed for a V/H above 0)
    vh = [0.0, 0.75, 1.5]          # the V/H values mapped
    pga = [0.1, 0.2, 0.5]          # the first intensities, horizontal PGA [g]
    t_end = 1.5                    # each run's end [s]
    rounds = 1                     # rounds of refinement along each line
    parameter = "pier_height"      # a bridge parameter mapped as well (none by default)
    values = [6.0, 10.0]           # its values, in the bridge file's units (SI)

or, for several parameters, each mapped over its values with the others at the bridge's
own (one map a parameter, each filed as a map over that parameter)::

    [parameters]
    pier_height = [6.0, 10.0, 14.0]
    span = [30.0, 50.0]

or a grid over two or more at once, a map over the first at each combination of the
others' values (filed each as a map over the first, with the others fixed: `inside`
interpolates between them); a grid's maps multiply, 2 x 2 x 2 values are four maps::

    [grid]
    pier_height = [6.0, 14.0]
    pier_steel_ratio = [0.01, 0.02]
    span = [30.0, 50.0]
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path

from bridge.files import read_toml
from compare.envelope.analysis import START_PGA_G

KEYS = {"bridge", "period", "record", "vertical", "vh", "pga", "t_end", "rounds",
        "parameter", "values", "parameters", "grid"}


@dataclass(frozen=True)
class Spec:
    """bridge : a bridge file (None: the command's bridge); period [s], or record and
    vertical : a record's AT2 files in its place (`analysis.Record`); vh : the V/H
    values; pga : the first intensities [g]; t_end [s]; rounds : of refinement;
    parameter : a `Bridge` parameter mapped over its `values` [SI] (None: the one bridge);
    parameters : several, as (name, values) pairs, each mapped alone (`axes`); grid :
    two or more such pairs, the first mapped at each combination of the others' values
    (`axes`)."""

    bridge: Path | None = None
    period: float = 0.2
    vh: tuple = (0.65,)
    pga: tuple = START_PGA_G
    t_end: float = 1.5
    rounds: int = 2
    parameter: str | None = None
    values: tuple = ()
    parameters: tuple = ()
    record: Path | None = None
    vertical: Path | None = None
    grid: tuple = ()

    def __post_init__(self) -> None:
        names = [name for name, _ in self.grid]
        if self.grid and (len(self.grid) < 2 or len(set(names)) < len(names)
                          or not all(isinstance(name, str) and values
                                     and all(_number(v) for v in values)
                                     for name, values in self.grid)):
            raise ValueError("Spec.grid must name two or more bridge parameters, each once "
                             f"with a list of its values [SI], got {dict(self.grid)!r}")
        if self.grid and (self.parameters or self.parameter is not None):
            raise ValueError("Spec.grid and Spec.parameter(s): one or the other")
        if self.vertical is not None and self.record is None:
            raise ValueError(f"Spec.vertical goes with a record (Spec.record), got "
                             f"{self.vertical!r} alone")
        if self.record is not None and self.vertical is None and any(
                _number(v) and v > 0 for v in self.vh):
            raise ValueError(f"Spec.vh: a record without a vertical component maps V/H = 0 "
                             f"only, got {list(self.vh)!r}")
        for name in ("period", "t_end"):
            if not _number(getattr(self, name)) or getattr(self, name) <= 0:
                raise ValueError(f"Spec.{name} must be a number > 0 [s], got "
                                 f"{getattr(self, name)!r}")
        for name, low, unit in (("vh", 0.0, "-"), ("pga", 0.0, "g")):
            values = getattr(self, name)
            if not values or not all(_number(v) and v >= low for v in values) \
                    or (name == "pga" and min(values) == 0.0):
                raise ValueError(f"Spec.{name} must list numbers "
                                 f"{'> 0' if name == 'pga' else '>= 0'} [{unit}], got "
                                 f"{list(values)!r}")
        if isinstance(self.rounds, bool) or not isinstance(self.rounds, int) \
                or self.rounds < 0:
            raise ValueError(f"Spec.rounds must be an integer >= 0, got {self.rounds!r}")
        if self.parameter is not None and not isinstance(self.parameter, str):
            raise ValueError(f"Spec.parameter must be a bridge parameter's name, got "
                             f"{self.parameter!r}")
        if (self.parameter is None) != (len(self.values) == 0) \
                or not all(_number(v) for v in self.values):
            raise ValueError("Spec.parameter and Spec.values go together: a bridge "
                             "parameter's name and a list of its values [SI], got "
                             f"{self.parameter!r} and {list(self.values)!r}")
        if self.parameters and self.parameter is not None:
            raise ValueError("Spec.parameter and Spec.parameters: one or the other, got "
                             f"{self.parameter!r} and {dict(self.parameters)!r}")
        names = [name for name, _ in self.parameters]
        if len(set(names)) < len(names) or not all(
                isinstance(name, str) and values and all(_number(v) for v in values)
                for name, values in self.parameters):
            raise ValueError("Spec.parameters must name each bridge parameter once with a "
                             f"list of its values [SI], got {dict(self.parameters)!r}")

    @property
    def motion_name(self) -> str:
        """The map's motion in its folder's name: "T0.2", or "record_<the record's
        name>"."""
        return f"T{self.period:g}" if self.record is None else f"record_{Path(self.record).stem}"

    def axes(self) -> list[tuple[str | None, tuple, tuple]]:
        """The maps the spec asks for, as (parameter, values, across): the one bridge
        (None, (), ()), one parameter, each of several in turn, or on a grid the first
        parameter at each combination of the others' values (across: a (name, value)
        pair for each other parameter; () where nothing is held)."""
        if self.grid:
            (first, xs), *others = self.grid
            return [(first, xs, tuple((name, float(v)) for (name, _), v in zip(others, held)))
                    for held in itertools.product(*(values for _, values in others))]
        if self.parameters:
            return [(name, values, ()) for name, values in self.parameters]
        return [(self.parameter, self.values, ())]

    @classmethod
    def from_toml(cls, path) -> "Spec":
        """A spec from its file; its bridge file's path is from the file's folder."""
        path = Path(path)
        data, _ = read_toml(path, known=KEYS)
        for key in ("bridge", "record", "vertical"):
            if key in data:
                given = Path(data[key])
                data[key] = given if given.is_absolute() else path.parent / given
        if "record" in data and "period" in data:
            raise ValueError(f"{path}: period and record: one motion or the other")
        for key in ("vh", "pga", "values"):
            if key in data:
                data[key] = tuple(data[key]) if isinstance(data[key], list) else (data[key],)
        for key in ("parameters", "grid"):
            if key in data:
                table = data[key]
                if not isinstance(table, dict):
                    raise ValueError(f"{path}: {key} must be a table of a bridge "
                                     f"parameter's values per name, got {table!r}")
                data[key] = tuple((name, tuple(v) if isinstance(v, list) else (v,))
                                  for name, v in table.items())
        try:
            return cls(**data)
        except (TypeError, ValueError) as err:
            raise ValueError(f"{path}: {err}") from err


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)
