"""The bridge parameter set shared by both solvers (DESIGN.md §1-2).

`Bridge` is frozen and validated on construction: a bad value raises a `ValueError` that names
the field. The values come from one shipped file, `baseline.toml` (`bridge.baseline`), that
gives each value with its unit and its source (a section of the paper, or "assumed" and why); a
user's bridge file is read by `bridge.files`.
"""
from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field
from typing import Any

from . import checks
from .baseline import (ANALYSIS, BASELINE_FILE, EXCITATION, NAME_PATTERN, VARIANTS, assumed,
                       sources, units)
from .baseline import values as baseline_values

__all__ = ["ANALYSIS", "BASELINE_FILE", "EXCITATION", "NAME_PATTERN", "VARIANTS", "Bridge",
           "assumed", "sources", "units"]


@dataclass(frozen=True)
class Bridge:
    """Two-span girder on a single pier with one bearing and two shear keys.

    Geometry of DESIGN.md §1: girder over x in [-span, +span], hinged at both abutments;
    pier of height `pier_height` fixed at its base, cap mass at its top; bearing at x = 0.
    y is the horizontal transverse direction, z the vertical one.

    Parameters
    ----------
    span : float
        Length L of each of the two spans [m].
    girder_density : float
        Girder density rho_b [kg/m3].
    girder_modulus : float
        Girder Young's modulus E_b [Pa].
    girder_area : float
        Girder cross-section area A_b [m2].
    girder_inertia_transverse : float
        Girder second moment of area I_bx for bending in y [m4].
    girder_inertia_vertical : float
        Girder second moment of area I_bz for bending in z [m4].
    pier_height : float
        Pier height H [m].
    pier_modulus : float
        Pier Young's modulus E_c [Pa].
    pier_area : float
        Pier cross-section area A_c [m2]; the section is circular.
    pier_density : float
        Pier density rho_c [kg/m3].
    cap_mass : float
        Lumped cap-beam mass M_a at the pier top [kg].
    bearing_kh : float
        Horizontal (y) bearing stiffness K_h [N/m].
    bearing_kz : float
        Vertical (z) compression-only bearing stiffness K_z [N/m].
    bearing_damping_ratio : float
        Damping ratio zeta of the horizontal response (paper Eq 15) [-].
    vertical_damping_ratio : float
        Modal damping ratio of the vertical modes of the current contact state [-]; 0 is
        the paper's reading (undamped). Both solvers apply it with damping="modal".
    shear_key_kp : float
        Shear-key cushion stiffness K_p [N/m].
    shear_key_gap : float
        Clear gap d between girder and each shear key [m].
    gravity : float
        Gravitational acceleration g [m/s2].
    pier_concrete_strength : float
        Design compressive strength f_c of the pier concrete (Eq 32) [Pa].
    pier_steel_yield : float
        Design yield strength f_y of the pier's longitudinal bars (Eq 32) [Pa].
    pier_steel_ratio : float
        Longitudinal reinforcement ratio A_s / A_c of the pier [-].
    pier_steel_cover : float
        Distance from the pier surface to the bars' centroid circle, r - r_s [m].
    shear_key_friction : float
        Shear-friction coefficient mu of Eq 37 [-].
    shear_key_area_vf, shear_key_area_vs : float
        Areas of the bars crossing the shear plane and the key-base interface (Eq 37) [m2].
    shear_key_strength_vf, shear_key_strength_vs : float
        Their yield strengths (Eq 37) [Pa].
    variant : str
        The set's name: "baseline", a variant of the baseline file, or a bridge file's name
        (informative only: it names reports, it takes no part in equality or cache keys).
    provenance : tuple of (parameter, source) pairs
        Where the values came from where that is known (a bridge file's `source` entries);
        `source(name)` answers for every parameter. Informative only, like `variant`.
    """

    span: float
    girder_density: float
    girder_modulus: float
    girder_area: float
    girder_inertia_transverse: float
    girder_inertia_vertical: float
    pier_height: float
    pier_modulus: float
    pier_area: float
    pier_density: float
    cap_mass: float
    bearing_kh: float
    bearing_kz: float
    bearing_damping_ratio: float
    vertical_damping_ratio: float
    shear_key_kp: float
    shear_key_gap: float
    gravity: float
    pier_concrete_strength: float
    pier_steel_yield: float
    pier_steel_ratio: float
    pier_steel_cover: float
    shear_key_friction: float
    shear_key_area_vf: float
    shear_key_strength_vf: float
    shear_key_area_vs: float
    shear_key_strength_vs: float
    variant: str = field(default="custom", compare=False)
    provenance: tuple = field(default=(), compare=False, repr=False)

    # Fields that may be zero; every other number (lengths, stiffnesses, masses, moduli,
    # strengths) must be > 0, the damping ratios lie in [0, 1), the steel ratio in [0, 0.1).
    _NON_NEGATIVE = ("cap_mass", "gravity", "pier_steel_cover", "shear_key_area_vf",
                     "shear_key_area_vs")

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.name in ("variant", "provenance"):
                continue
            value = getattr(self, f.name)
            if f.name in ("bearing_damping_ratio", "vertical_damping_ratio"):
                value = checks.real("Bridge", f.name, value, low=0.0, high=1.0)
            elif f.name == "pier_steel_ratio":       # A_s / A_c
                value = checks.real("Bridge", f.name, value, low=0.0, high=0.1)
            elif f.name in self._NON_NEGATIVE:
                value = checks.non_negative("Bridge", f.name, value)
            else:
                value = checks.positive("Bridge", f.name, value)
            object.__setattr__(self, f.name, value)
        if not isinstance(self.variant, str) or not re.fullmatch(NAME_PATTERN, self.variant):
            raise ValueError(f"Bridge.variant must be letters, digits, '_', '-' or '.', starting "
                             f"with a letter or digit (it names the bridge's reports/<name>/ "
                             f"folder), got {self.variant!r}")
        radius = math.sqrt(self.pier_area / math.pi)
        if self.pier_steel_cover >= radius:
            raise ValueError(f"Bridge.pier_steel_cover must be < the pier radius {radius:.4g} m, "
                             f"got {self.pier_steel_cover!r}")

    # ---- construction -------------------------------------------------------------------
    @classmethod
    def baseline(cls, variant: str | None = None) -> "Bridge":
        """The baseline bridge of `baseline.toml`, optionally with a named variant applied.

        Raises
        ------
        ValueError
            If `variant` is not a variant of the file (the message lists the known ones).
        """
        values = baseline_values("bridge")
        name = "baseline"
        if variant is not None:
            if variant not in VARIANTS:
                raise ValueError(
                    f"unknown variant {variant!r}; known variants: {sorted(VARIANTS)}"
                )
            changes = {k: v for k, v in VARIANTS[variant].items() if k != "description"}
            unknown = set(changes) - set(values)
            if unknown:
                raise ValueError(f"variant {variant!r} sets unknown parameters {sorted(unknown)}")
            values.update(changes)
            name = variant
        return cls(**values, variant=name)

    def replace(self, **changes: Any) -> "Bridge":
        """A validated copy with some parameters changed (names as in `baseline.toml`)."""
        names = {f.name for f in dataclasses.fields(self)} - {"provenance"}
        unknown = set(changes) - names
        if unknown:
            raise ValueError(f"unknown Bridge parameters {sorted(unknown)}; known: {sorted(names)}")
        changes.setdefault("variant", "custom")
        # a changed value no longer has the source it was read with
        kept = tuple((k, s) for k, s in self.provenance if k not in changes)
        return dataclasses.replace(self, **changes, provenance=kept)

    def to_dict(self) -> dict[str, Any]:
        """All parameters by name, SI units, and the set's name as "variant" (for result
        metadata and reports)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name != "provenance"}

    def source(self, name: str) -> str:
        """Where parameter `name`'s value comes from: the source it was read with, else the
        baseline file's when the value is the baseline's, else the baseline value it
        replaces."""
        own = dict(self.provenance)
        if name in own:
            return own[name]
        base = baseline_values("bridge")
        if name not in base:
            raise ValueError(f"unknown Bridge parameter {name!r}")
        if getattr(self, name) == base[name]:
            return sources()[name]
        return f"changed from the baseline's {base[name]:g} {units()[name]}"

    # ---- derived properties (SI) --------------------------------------------------------
    @property
    def girder_mass_per_length(self) -> float:
        """rho_b A_b [kg/m]."""
        return self.girder_density * self.girder_area

    @property
    def pier_mass_per_length(self) -> float:
        """rho_c A_c [kg/m]."""
        return self.pier_density * self.pier_area

    @property
    def pier_diameter(self) -> float:
        """Diameter of the circular pier section [m]."""
        return math.sqrt(4.0 * self.pier_area / math.pi)

    @property
    def pier_inertia(self) -> float:
        """Second moment of area of the circular pier section, A_c^2 / (4 pi) [m4]."""
        return self.pier_area**2 / (4.0 * math.pi)

    @property
    def total_mass(self) -> float:
        """Girder, pier and cap mass together [kg]."""
        return (
            2.0 * self.span * self.girder_mass_per_length
            + self.pier_height * self.pier_mass_per_length
            + self.cap_mass
        )
