"""The bridge parameter set shared by both solvers (docs/model.md §1-2).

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
                       sources)
from .baseline import units as baseline_units
from .baseline import values as baseline_values

__all__ = ["ABUTMENT", "ANALYSIS", "BASELINE_FILE", "EXCITATION", "NAME_PATTERN", "PER_SUPPORT", "VARIANTS",
           "Bridge", "Pier", "assumed", "sources", "units"]


@dataclass(frozen=True)
class Pier:
    """The parameters of one interior support (SI units as in `Bridge`), for a multi-span
    bridge's piers one at a time; checked where the `Bridge` was built. Its fields are
    `PER_SUPPORT`."""

    pier_height: float
    pier_modulus: float
    pier_area: float
    pier_density: float
    cap_mass: float
    bearing_kh: float
    bearing_kz: float
    shear_key_kp: float
    shear_key_gap: float
    pier_concrete_strength: float
    pier_steel_yield: float
    pier_steel_ratio: float
    pier_steel_cover: float
    shear_key_friction: float
    shear_key_area_vf: float
    shear_key_strength_vf: float
    shear_key_area_vs: float
    shear_key_strength_vs: float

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


#: the beginnings of the names of the baseline's records and fragility pages' folders in
#: reports/ (`compare.run.paths.default_folder`), which no bridge's own folder may take
RESERVED_PREFIXES = ("records_", "fragility_")

#: the longest a span and a pier can be [m]: beyond them no girder bridge this model
#: describes exists, and the solvers' grids and exponentials would overflow
PLAUSIBLE_LENGTH_M = {"span": 2000.0, "pier_height": 500.0}
PLAUSIBLE_WHY = {"span": "the longest girder spans are about 300 m, cable-supported ones 2 km",
                 "pier_height": "the tallest piers stand about 250 m"}

#: the parameters that may differ from pier to pier (`Pier`'s): a number (the same at every
#: interior support) or a sequence of N - 1, one per interior support in order along the
#: girder
PER_SUPPORT = tuple(f.name for f in dataclasses.fields(Pier))
#: the abutments' bearings (None: the paper's pinned abutments): a number, the same at
#: both, or two values (left, right), each with its unit
ABUTMENT = {"abutment_bearing_kh": "N/m", "abutment_bearing_kz": "N/m"}
#: the parameters that may be sequences: the spans, the per-support ones, the abutments'
SEQUENCES = ("span", *PER_SUPPORT, *ABUTMENT)


def units(section: str = "bridge") -> dict[str, str]:
    """The SI unit of each parameter by name: the baseline file's, and for the bridge the
    abutment bearings' too (which the baseline leaves pinned)."""
    return {**baseline_units(section), **(ABUTMENT if section == "bridge" else {})}


@dataclass(frozen=True)
class Bridge:
    """Two-span girder on a single pier with one bearing and two shear keys, or a girder
    continuous over N spans on N - 1 piers.

    Geometry of docs/model.md §1: girder over x in [-span, +span], hinged at both abutments;
    pier of height `pier_height` fixed at its base, cap mass at its top; bearing at x = 0.
    y is the horizontal transverse direction, z the vertical one.

    `span` may be a sequence of N >= 2 lengths (left to right), and each parameter of
    `PER_SUPPORT` a sequence of N - 1 values (one per interior support, in order along the
    girder) or a number, the same at every support: a multi-span bridge (`multi_span`),
    whose piers `pier(j)` gives one by one. With numbers only it is the paper's two equal
    spans, and every result is the two-span model's.

    Parameters
    ----------
    span : float or sequence of float
        Length L of each of the two spans, or the N span lengths [m].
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
    abutment_bearing_kh, abutment_bearing_kz : float, pair of float or None
        Horizontal and vertical stiffness of a bearing under each girder end [N/m]: a
        number (both abutments) or (left, right). None (the default, both None) is the
        paper's pinned abutments; given, the girder rests on each abutment through a
        bearing like the piers', compression-only vertically, so that it can lift off an
        abutment too (a multi-span model, `multi_span`).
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
    abutment_bearing_kh: float | tuple | None = None
    abutment_bearing_kz: float | tuple | None = None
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
            if f.name in ABUTMENT and value is None:
                continue
            if f.name in SEQUENCES and isinstance(value, (list, tuple)):
                if not value:
                    raise ValueError(f"Bridge.{f.name} must be a number or a non-empty "
                                     f"sequence, got {value!r}")
                value = tuple(self._checked(f"{f.name}[{i}]", f.name, v)
                              for i, v in enumerate(value))
            else:
                value = self._checked(f.name, f.name, value)
            object.__setattr__(self, f.name, value)
        if not isinstance(self.variant, str) or not re.fullmatch(NAME_PATTERN, self.variant):
            raise ValueError(f"Bridge.variant must be letters, digits, '_', '-' or '.', starting "
                             f"with a letter or digit (it names the bridge's reports/<name>/ "
                             f"folder), got {self.variant!r}")
        if self.variant.startswith(RESERVED_PREFIXES):
            raise ValueError(f"Bridge.variant {self.variant!r} begins as the baseline's "
                             f"{', '.join(p + '<folder>' for p in RESERVED_PREFIXES)} pages in "
                             "reports/ are named: its verify page would share their folder; "
                             "name it otherwise")
        if isinstance(self.span, tuple) and len(self.span) < 2:
            raise ValueError(f"Bridge.span must be a number (two equal spans) or N >= 2 span "
                             f"lengths, got {list(self.span)}")
        given = [name for name in ABUTMENT if getattr(self, name) is not None]
        if len(given) == 1:
            missing = next(name for name in ABUTMENT if name not in given)
            raise ValueError(f"Bridge.{missing} is None but Bridge.{given[0]} is given: an "
                             "abutment bearing has both stiffnesses (give both, or neither "
                             "for the pinned abutments)")
        for name in given:
            value = getattr(self, name)
            if isinstance(value, tuple) and len(value) != 2:
                raise ValueError(f"Bridge.{name} has {len(value)} values; it takes one (both "
                                 "abutments) or two (left, right)")
        supports = self.n_spans - 1
        for name in PER_SUPPORT:
            value = getattr(self, name)
            if isinstance(value, tuple) and len(value) != supports:
                raise ValueError(f"Bridge.{name} has {len(value)} values, one per interior "
                                 f"support; a bridge of {self.n_spans} spans has {supports}")
        for j in range(supports):
            pier = self.pier(j + 1)
            radius = math.sqrt(pier.pier_area / math.pi)
            if pier.pier_steel_cover >= radius:
                where = f"[{j}]" if self.multi_span else ""
                raise ValueError(f"Bridge.pier_steel_cover{where} must be < the pier radius "
                                 f"{radius:.4g} m, got {pier.pier_steel_cover!r}")

    def _checked(self, label: str, name: str, value) -> float:
        """One value of parameter `name` checked as its kind of number (`label` names it in
        the message: "span" or "span[2]"); a length is also held to what a bridge can be
        (`PLAUSIBLE_LENGTH_M`), so that a unit slip is caught here, not as an overflow or an
        allocation of petabytes inside a solver."""
        if name in PLAUSIBLE_LENGTH_M:
            length = checks.positive("Bridge", label, value, "m")
            if length > PLAUSIBLE_LENGTH_M[name]:
                raise ValueError(f"Bridge.{label} must be at most {PLAUSIBLE_LENGTH_M[name]:g} m "
                                 f"({PLAUSIBLE_WHY[name]}), got {value!r}: is its unit metres?")
            return length
        if name in ("bearing_damping_ratio", "vertical_damping_ratio"):
            return checks.real("Bridge", label, value, low=0.0, high=1.0)
        if name == "pier_steel_ratio":       # A_s / A_c
            return checks.real("Bridge", label, value, low=0.0, high=0.1)
        if name in self._NON_NEGATIVE:
            return checks.non_negative("Bridge", label, value)
        return checks.positive("Bridge", label, value)

    # ---- spans and supports ------------------------------------------------------------
    @property
    def multi_span(self) -> bool:
        """Whether any parameter is a sequence (spans or per-support values) or the
        abutments are on bearings: the general N-span model, not the paper's two equal spans
        on one pier (whose symmetric model has pinned abutments)."""
        return self.abutment_bearings or any(isinstance(getattr(self, name), tuple)
                                             for name in SEQUENCES)

    @property
    def abutment_bearings(self) -> bool:
        """Whether the girder rests on bearings at its abutments (not pinned there)."""
        return self.abutment_bearing_kz is not None

    @property
    def bearing_supports(self) -> tuple[int, ...]:
        """The support of each bearing, in the order both solvers number the bearings: the
        interior supports 1 .. N - 1 left to right, then, on abutment bearings, the left
        abutment (0) and the right one (N)."""
        ends = (0, self.n_spans) if self.abutment_bearings else ()
        return (*range(1, self.n_spans), *ends)

    def abutment(self, support: int) -> tuple[float, float]:
        """(K_h, K_z) [N/m] of the bearing at the abutment at `support`, numbered along the
        bridge as events and columns are: 0 the left, N the right."""
        if not self.abutment_bearings:
            raise ValueError("the abutments are pinned (Bridge.abutment_bearing_kh and _kz "
                             "are None)")
        if isinstance(support, bool) or support not in (0, self.n_spans):
            raise IndexError(f"the abutments of a bridge of {self.n_spans} spans are supports "
                             f"0 (left) and {self.n_spans} (right), not {support!r}")
        side = 0 if support == 0 else 1
        return tuple(v[side] if isinstance(v, tuple) else v
                     for v in (self.abutment_bearing_kh, self.abutment_bearing_kz))

    @property
    def n_spans(self) -> int:
        """The number of spans N (2 for a number `span`)."""
        return len(self.span) if isinstance(self.span, tuple) else 2

    @property
    def spans(self) -> tuple[float, ...]:
        """The span lengths, left to right [m]."""
        return self.span if isinstance(self.span, tuple) else (self.span, self.span)

    def open_supports(self, state: str) -> frozenset[int]:
        """The supports whose bearings are open in `state`, numbered along the girder (the
        interior ones 1 .. N - 1; on abutment bearings the left abutment 0 and the right
        N): "contact" (none), "separated" (every interior support's; the abutments stay
        as they are) or "open 1,3" (those named)."""
        supports = self.n_spans - 1
        if state == "contact":
            return frozenset()
        if state == "separated":
            return frozenset(range(1, supports + 1))
        words = state.split(maxsplit=1) if isinstance(state, str) else []
        try:
            named = frozenset(int(j) for j in words[1].split(",")) \
                if len(words) == 2 and words[0] == "open" else frozenset()
        except ValueError:
            named = frozenset()
        allowed = set(range(1, supports + 1))
        if self.abutment_bearings:
            allowed |= {0, self.n_spans}
        if not named or not named <= allowed:
            ends = f" (or the abutments 0 and {self.n_spans})" if self.abutment_bearings else ""
            raise ValueError(f"state must be 'contact', 'separated' or 'open J[,J...]' with the "
                             f"open supports J among 1 .. {supports}{ends}, got {state!r}")
        return named

    def pier(self, j: int) -> "Pier":
        """The per-support parameters of the pier at support j, numbered along the bridge
        as events and columns are: 1 .. N - 1 left to right (the paper's pier is 1)."""
        if isinstance(j, bool) or not isinstance(j, int) or not 1 <= j <= self.n_spans - 1:
            raise IndexError(f"a bridge of {self.n_spans} spans has its piers at supports 1 "
                             f".. {self.n_spans - 1} (0 and {self.n_spans} are the "
                             f"abutments), not {j!r}")
        return Pier(**{name: (getattr(self, name)[j - 1] if isinstance(getattr(self, name),
                                                                       tuple)
                              else getattr(self, name)) for name in PER_SUPPORT})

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
                if f.name != "provenance"
                and not (f.name in ABUTMENT and getattr(self, f.name) is None)}

    def source(self, name: str) -> str:
        """Where parameter `name`'s value comes from: the source it was read with, else the
        baseline file's when the value is the baseline's, else the baseline value it
        replaces."""
        own = dict(self.provenance)
        if name in own:
            return own[name]
        if name in ABUTMENT:
            return ("pinned abutments, as the paper's" if getattr(self, name) is None
                    else "set where the bridge was built")
        base = baseline_values("bridge")
        if name not in base:
            raise ValueError(f"unknown Bridge parameter {name!r}")
        if getattr(self, name) == base[name]:
            return sources()[name]
        return f"changed from the baseline's {base[name]:g} {units()[name]}"

    # ---- derived properties (SI; of the two-span bridge, or `pier(j)`'s) ------------------
    @property
    def girder_mass_per_length(self) -> float:
        """rho_b A_b [kg/m]."""
        return self.girder_density * self.girder_area

    def _only_pier(self, what: str) -> "Pier":
        """The one pier of a two-span bridge; a multi-span bridge has one per support."""
        if self.multi_span:
            raise ValueError(f"Bridge.{what} is a two-span bridge's; a multi-span bridge's "
                             f"piers are Bridge.pier(j), j = 1 .. {self.n_spans - 1}")
        return self.pier(1)

    @property
    def pier_mass_per_length(self) -> float:
        """rho_c A_c [kg/m] (two-span)."""
        return self._only_pier("pier_mass_per_length").pier_mass_per_length

    @property
    def pier_diameter(self) -> float:
        """Diameter of the circular pier section [m] (two-span)."""
        return self._only_pier("pier_diameter").pier_diameter

    @property
    def pier_inertia(self) -> float:
        """Second moment of area of the circular pier section, A_c^2 / (4 pi) [m4]
        (two-span)."""
        return self._only_pier("pier_inertia").pier_inertia

    @property
    def total_mass(self) -> float:
        """Girder, piers and cap masses together [kg]."""
        piers = [self.pier(j + 1) for j in range(self.n_spans - 1)]
        return (sum(self.spans) * self.girder_mass_per_length
                + sum(p.pier_height * p.pier_mass_per_length + p.cap_mass for p in piers))
