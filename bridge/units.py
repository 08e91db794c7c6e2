"""Quantities in the units a drawing gives them, converted to the SI units the workbench
computes in.

pint reads the unit: prefixes (mm, kN, MPa, GPa), imperial units (ft, in, kip, ksi, lbf),
compound units (kN/m, t/m3, kN m) and the check that a unit has the dimension asked for,
which a hand-written table would repeat unit by unit and check less. Its registry takes
about a second to build, so it is built only when a unit other than the SI one is written:
a file in SI units reads as fast as before. Exponents may be digits ("m4", "kg/m3",
"m/s2"), "^" or "**"; in an acceleration "g" is standard gravity and "gal" the galileo
(pint's own "g" is the gram and its "gal" the gallon); "t" is the tonne.
"""
from __future__ import annotations

import functools
import re

#: spellings of the dimensionless unit "1"
DIMENSIONLESS = {"1", "", "-"}
#: the units a dimensionless quantity (a ratio) may be given in besides "1": pint also
#: takes angles (a radian is dimensionless to it) and counts, which no ratio is
RATIOS = {"%": 0.01, "percent": 0.01}
#: what an acceleration's "g" and "gal" mean (not pint's gram and gallon)
_ACCELERATION_ALIASES = {"g": "standard_gravity", "gal": "galileo"}


class UnitError(ValueError):
    """A unit that is unknown or of another dimension than the quantity's."""


def _normal(unit: str) -> str:
    """`unit` in pint's spelling: "^" and trailing digits as "**" ("m4" -> "m**4")."""
    text = unit.strip().replace("^", "**")
    return re.sub(r"(?<=[A-Za-z])(?<!\*)(\d+)", r"**\1", text)


def same(given: str, si: str) -> bool:
    """Whether `given` is the SI unit `si` as written (spaces, "^" and "**" aside)."""
    if si == "1":
        return given.strip() in DIMENSIONLESS
    return _normal(given).replace(" ", "") == _normal(si).replace(" ", "")


@functools.lru_cache(maxsize=1)
def _registry():
    import pint
    return pint.UnitRegistry()


def to_si(value: float, unit: str, si: str) -> float:
    """`value` given in `unit`, in the SI unit `si` (e.g. 30 "kN/m" -> 30000.0 in "N/m").

    Raises UnitError naming both units if `unit` is unknown or not of si's dimension."""
    if same(unit, si):
        return float(value)
    if si == "1":
        ratio = RATIOS.get(unit.strip().lower())
        if ratio is None:
            raise UnitError(f"unit {unit!r} is not a unit of a ratio: give it as a number "
                            "(\"1\", \"-\") or in percent (\"%\")")
        return float(value) * ratio
    import pint
    registry = _registry()
    name = _normal(unit)
    if _normal(si) == "m/s**2":
        name = _ACCELERATION_ALIASES.get(name.lower(), name)
    try:
        quantity = registry.Quantity(float(value), name)
        return float(quantity.to(_normal(si) if si != "1" else "dimensionless").magnitude)
    except pint.DimensionalityError:
        raise UnitError(f"unit {unit!r} is not a unit of {si!r} (its dimension is "
                        f"{registry.Quantity(1.0, name).dimensionality}, the quantity's "
                        f"{registry.Quantity(1.0, _normal(si) or 'dimensionless').dimensionality})"
                        ) from None
    except (pint.UndefinedUnitError, pint.errors.DefinitionSyntaxError, AttributeError,
            TypeError, ValueError, AssertionError) as err:
        raise UnitError(f"unknown unit {unit!r} ({err}); give e.g. {si!r} or a multiple of "
                        "it (mm, kN/m, MPa, t, ft)") from None
