"""How a column is named at an interior support of a multi-span bridge (`<quantity>_<j>`) and
at an abutment's bearing (`ABUTMENT_COLUMNS`), for the response and the results reader alike (a
leaf: it imports nothing of the package).

`Layout` is a response's support axis: which supports it has columns for, numbered along
the bridge (0 the left abutment, 1 .. N - 1 the piers, N the right abutment), and how
their columns are named. The solver declares it from the bridge (`Layout.of`) and the
results reader from the file's columns; `Layout.column` names a (quantity, support)'s
column, so that nothing reads a support back out of a column's name.
"""
from __future__ import annotations

from dataclasses import dataclass

#: the quantities of a bearing under a girder end (`Bridge.abutment_bearings`), whose
#: "pier top" is the ground: its deformation is the girder's displacement there
ABUTMENT_COLUMNS: dict[str, str] = {
    "girder_y": "horizontal displacement of the girder end [m]",
    "bearing_force_y": "horizontal force of the abutment's bearing on the girder [N]",
    "girder_z": "vertical displacement of the girder end from static equilibrium [m]",
    "contact_force": "vertical contact force of the abutment's bearing, compression "
                     "positive [N]",
    "state": "the abutment bearing's vertical contact state: 'contact' or 'separated'",
    "coupling": "the abutment bearing's horizontal coupling: 'coupled' or 'decoupled'",
}


def support_suffix(j: int | None) -> str:
    """The column suffix of interior support j ("_2"), "" for None: the two-span model's
    one pier, whose columns have none."""
    return "" if j is None else f"_{j}"


def split_support(column: str, names) -> tuple[str | None, int | None]:
    """(quantity, interior support) of a column among the quantities `names`:
    ("girder_y", 2) for a multi-span response's "girder_y_2", ("girder_y", None) for the
    two-span model's "girder_y", (None, None) for a column that is neither."""
    if column in names:
        return column, None
    head, _, tail = column.rpartition("_")
    if tail.isdigit() and int(tail) > 0 and head in names:
        return head, int(tail)
    return None, None


@dataclass(frozen=True)
class Layout:
    """The supports a response has columns for and how they are named.

    piers : the pier supports, 1 .. N - 1 (the paper's bridge: (1,))
    abutments : the abutments on bearings, 0 and N, or none
    suffixed : whether the piers' columns carry their support (`girder_y_2`); the paper's
        two-span layout names its one pier's columns by their quantity alone (`girder_y`)
    """

    piers: tuple[int, ...]
    abutments: tuple[int, ...] = ()
    suffixed: bool = True

    @classmethod
    def of(cls, bridge) -> "Layout":
        """The layout of a solver's response of `bridge`: every pier, the abutments on
        bearings, suffixed wherever the bridge has more than one bearing (a bridge on one
        bearing, the paper's, names its columns by their quantity alone)."""
        ends = (0, bridge.n_spans) if bridge.abutment_bearings else ()
        return cls(tuple(range(1, bridge.n_spans)), ends, len(bridge.bearing_supports) > 1)

    @classmethod
    def from_meta(cls, found: dict) -> "Layout":
        return cls(tuple(found["piers"]), tuple(found["abutments"]), bool(found["suffixed"]))

    def as_meta(self) -> dict:
        return {"piers": list(self.piers), "abutments": list(self.abutments),
                "suffixed": self.suffixed}

    @property
    def supports(self) -> tuple[int, ...]:
        """Every support with columns, along the bridge."""
        return tuple(sorted(self.piers + self.abutments))

    def pier_columns(self, quantities) -> list[str]:
        """Every pier's column of each of `quantities`, pier by pier, left to right."""
        return [self.column(q, j) for j in self.piers for q in quantities]

    def column(self, quantity: str, support: int | None = None) -> str:
        """The column of `quantity` at `support` ("girder_y", 2 -> "girder_y_2"; at an
        abutment "abutment_girder_y_0"; on the paper's layout its pier's "girder_y").
        `support` may be left out where the layout has one support."""
        if support is None:
            if len(self.supports) != 1:
                raise ValueError(f"{quantity}: say which support, one of {self.supports}")
            support = self.supports[0]
        if support in self.abutments:
            if quantity not in ABUTMENT_COLUMNS:
                raise KeyError(f"an abutment's bearing has no {quantity!r}; it has "
                               f"{', '.join(ABUTMENT_COLUMNS)}")
            return f"abutment_{quantity}_{support}"
        if support not in self.piers:
            raise KeyError(f"no support {support!r}: the response has columns for supports "
                           f"{self.supports}")
        return f"{quantity}_{support}" if self.suffixed else quantity
