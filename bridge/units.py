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


#: what a quantity in each SI unit of the workbench is, in words, and units it may be given
#: in: so that a unit of the wrong kind is explained as "a force, not a stiffness", not in
#: pint's dimensions
KINDS = {
    "m": ("a length", "m, mm, cm or ft"),
    "m**2": ("an area", "m2, mm2, cm2 or ft2"),
    "m**4": ("a second moment of area", "m4, mm4, cm4 or in4"),
    "kg": ("a mass", "kg, t or lb"),
    "kg/m**3": ("a density", "kg/m3, t/m3 or lb/ft3"),
    "kg/m": ("a mass per length", "kg/m or t/m"),
    "N": ("a force", "N, kN, MN or kip"),
    "N/m": ("a stiffness", "N/m, kN/m, kN/mm, MN/m or kip/in"),
    "Pa": ("a stress or modulus", "Pa, kPa, MPa, GPa or ksi"),
    "m/s**2": ("an acceleration", "m/s2, g or gal"),
    "s": ("a time", "s or ms"),
    "N*m": ("a moment", "N*m, kN*m or MN*m"),
}


def _kind(dimensionality) -> str:
    """What a unit of pint's `dimensionality` measures, in words ("a force"), or its
    dimension where no quantity of `KINDS` has it."""
    registry = _registry()
    for si, (words, _) in KINDS.items():
        if registry.Quantity(1.0, si).dimensionality == dimensionality:
            return words
    if not dimensionality:
        return "a number (dimensionless)"
    return f"of dimension {dimensionality}"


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
        given = _kind(registry.Quantity(1.0, name).dimensionality)
        kind = KINDS.get(_normal(si).replace(" ", ""))
        wanted = (f"{kind[0]}: give it in {kind[1]}" if kind else
                  f"a unit of {si!r}: give it in {si!r} or a multiple of it")
        raise UnitError(f"unit {unit!r} is {given}, not {wanted}") from None
    except (pint.UndefinedUnitError, pint.errors.DefinitionSyntaxError, AttributeError,
            TypeError, ValueError, AssertionError) as err:
        raise UnitError(f"unknown unit {unit!r} ({err}); give e.g. {si!r} or a multiple of "
                        "it (mm, kN/m, MPa, t, ft)") from None
