"""Warnings for a bridge that runs but is unlikely to be the one meant: a unit slip in a
stiffness or a density passes every validity check (the values are positive and finite)
and gives a response, only not the bridge's. A bearing 1000 times too soft (2.5e6 N/m
typed for 2.5e9) compresses by more than a metre under the girder's weight; a density
given in t/m3 where kg/m3 was meant makes a girder of thousands of tonnes per metre.

The bounds are wide on purpose: each is an order of magnitude beyond what a girder bridge
has, so that a warning means "check the unit", never "unusual design".
"""
from __future__ import annotations

#: a laminated elastomeric or pot bearing compresses by a few millimetres under dead load;
#: past this [m] the vertical stiffness is almost certainly in the wrong unit
MAX_STATIC_COMPRESSION_M = 0.05
#: the girder's mass per length [kg/m]: a footbridge deck has about 1 t/m, a wide box
#: girder about 50 t/m
MASS_PER_LENGTH_KG_M = (300.0, 300_000.0)


def notes(response) -> list[str]:
    """One sentence per implausible value of the response's bridge: each bearing's static
    compression N / K_z (from the solver's static state) and the girder's mass per length.
    Empty where nothing is out of bounds."""
    out = []
    # the paper's one bearing (support None in its response) stands on support 1, its pier
    bearings = [(f"the bearing at support {j}", j, False) for j in response.piers]
    bearings += [(f"the bearing at abutment {j}", j, True) for j in response.abutment_numbers]
    for name, j, abutment in bearings:
        force, kz = response.static_bearing(j, abutment=abutment)
        compression = force / kz
        if compression > MAX_STATIC_COMPRESSION_M:
            out.append(f"{name} compresses {1e3 * compression:.0f} mm under the girder's "
                       f"weight (N / K_z = {force / 1e6:.3g} MN / {kz:.3g} N/m); a bearing "
                       f"compresses a few millimetres: is K_z in N/m?")
    bridge = response.meta["bridge"]
    mass = bridge["girder_density"] * bridge["girder_area"]
    low, high = MASS_PER_LENGTH_KG_M
    if not low <= mass <= high:
        out.append(f"the girder weighs {mass / 1e3:.3g} t/m (density {bridge['girder_density']:.4g}"
                   f" kg/m3 x area {bridge['girder_area']:.4g} m2), outside {low / 1e3:g}-"
                   f"{high / 1e3:g} t/m: are the density in kg/m3 and the area in m2?")
    return out
