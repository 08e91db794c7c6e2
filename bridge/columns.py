"""How a column is named at an interior support of a multi-span bridge (`<quantity>_<j>`) and
at an abutment's bearing (`ABUTMENT_COLUMNS`), for the response and the results reader alike (a
leaf: it imports nothing of the package).
"""
from __future__ import annotations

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
