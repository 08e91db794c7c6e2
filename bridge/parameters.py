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
    """A girder continuous over N spans on N - 1 piers, each pier with a bearing and two
    shear keys; the paper's bridge is two spans on one pier.

    Geometry of docs/model.md §1: girder from the left abutment over the spans, hinged at
    both abutments (or on bearings there); each pier fixed at its base, a cap mass at its
    top, a bearing between cap and girder. y is the horizontal transverse direction, z the
    vertical one.

    Every bridge is the one model of N >= 2 spans on N - 1 piers, typed as it is: `span` is
    the tuple of the N span lengths (left to right), each parameter of `PER_SUPPORT` the
    tuple of N - 1 values (one per interior support along the girder, `pier(j)` one pier's),
    each abutment bearing's the pair (left, right) or None. A number given for any of them
    is broadcast on construction (`span=40` is two 40 m spans; `pier_height=8` the same at
    every pier), and `compact` gives it back as a number where it is one. The paper's
    bridge is `span=(40, 40)` on one pier.

    Parameters (a per-support one, `PER_SUPPORT`, is a tuple of N - 1: "per pier" below)
    ----------
    span : tuple of N float (a number: two equal spans)
        The span lengths, left to right [m]; the paper's L = 40 m twice.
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
    pier_height : per pier
        Pier height H [m].
    pier_modulus : per pier
        Pier Young's modulus E_c [Pa].
    pier_area : per pier
        Pier cross-section area A_c [m2]; the section is circular.
    pier_density : per pier
        Pier density rho_c [kg/m3].
    cap_mass : per pier
        Lumped cap-beam mass M_a at the pier top [kg].
    bearing_kh : per pier
        Horizontal (y) bearing stiffness K_h [N/m].
    bearing_kz : per pier
        Vertical (z) compression-only bearing stiffness K_z [N/m].
    bearing_damping_ratio : float
        Damping ratio zeta of the horizontal response (paper Eq 15) [-].
    vertical_damping_ratio : float
        Modal damping ratio of the vertical modes of the current contact state [-]; 0 is
        the paper's reading (undamped). Both solvers apply it with damping="modal".
    shear_key_kp : per pier
        Shear-key cushion stiffness K_p [N/m].
    shear_key_gap : per pier
        Clear gap d between girder and each shear key [m].
    gravity : float
        Gravitational acceleration g [m/s2].
    pier_concrete_strength : per pier
        Design compressive strength f_c of the pier concrete (Eq 32) [Pa].
    pier_steel_yield : per pier
        Design yield strength f_y of the pier's longitudinal bars (Eq 32) [Pa].
    pier_steel_ratio : per pier
        Longitudinal reinforcement ratio A_s / A_c of the pier [-].
    pier_steel_cover : per pier
        Distance from the pier surface to the bars' centroid circle, r - r_s [m].
    shear_key_friction : per pier
        Shear-friction coefficient mu of Eq 37 [-].
    shear_key_area_vf, shear_key_area_vs : per pier
        Areas of the bars crossing the shear plane and the key-base interface (Eq 37) [m2].
    shear_key_strength_vf, shear_key_strength_vs : per pier
        Their yield strengths (Eq 37) [Pa].
    abutment_bearing_kh, abutment_bearing_kz : (left, right) or None
        Horizontal and vertical stiffness of a bearing under each girder end [N/m]: a
        number (both abutments) or (left, right). None (the default, both None) is the
        paper's pinned abutments; given, the girder rests on each abutment through a
        bearing like the piers', compression-only vertically, so that it can lift off an
        abutment too.
    variant : str
        The set's name: "baseline", a variant of the baseline file, or a bridge file's name
        (informative only: it names reports, it takes no part in equality or cache keys).
    provenance : tuple of (parameter, source) pairs
        Where the values came from where that is known (a bridge file's `source` entries);
        `source(name)` answers for every parameter. Informative only, like `variant`.
    """

    span: tuple[float, ...]
    girder_density: float
    girder_modulus: float
    girder_area: float
    girder_inertia_transverse: float
    girder_inertia_vertical: float
    pier_height: tuple[float, ...]
    pier_modulus: tuple[float, ...]
    pier_area: tuple[float, ...]
    pier_density: tuple[float, ...]
    cap_mass: tuple[float, ...]
    bearing_kh: tuple[float, ...]
    bearing_kz: tuple[float, ...]
    bearing_damping_ratio: float
    vertical_damping_ratio: float
    shear_key_kp: tuple[float, ...]
    shear_key_gap: tuple[float, ...]
    gravity: float
    pier_concrete_strength: tuple[float, ...]
    pier_steel_yield: tuple[float, ...]
    pier_steel_ratio: tuple[float, ...]
    pier_steel_cover: tuple[float, ...]
    shear_key_friction: tuple[float, ...]
    shear_key_area_vf: tuple[float, ...]
    shear_key_strength_vf: tuple[float, ...]
    shear_key_area_vs: tuple[float, ...]
    shear_key_strength_vs: tuple[float, ...]
    abutment_bearing_kh: tuple[float, float] | None = None
    abutment_bearing_kz: tuple[float, float] | None = None
    variant: str = field(default="custom", compare=False)
    provenance: tuple = field(default=(), compare=False, repr=False)

    # Fields that may be zero; every other number (lengths, stiffnesses, masses, moduli,
    # strengths) must be > 0, the damping ratios lie in [0, 1), the steel ratio in [0, 0.1).
    _NON_NEGATIVE = ("cap_mass", "gravity", "pier_steel_cover", "shear_key_area_vf",
                     "shear_key_area_vs")

    def __post_init__(self) -> None:
        # the span count first: it sets how many values each per-support parameter takes
        sequence = isinstance(self.span, (list, tuple))
        if sequence and len(self.span) < 2:
            raise ValueError(f"Bridge.span must be a number (two equal spans) or N >= 2 "
                             f"span lengths, got {list(self.span)}")
        spans = len(self.span) if sequence else 2
        counts = {"span": spans, **{name: spans - 1 for name in PER_SUPPORT},
                  **{name: 2 for name in ABUTMENT}}
        for f in dataclasses.fields(self):
            if f.name in ("variant", "provenance"):
                continue
            value = getattr(self, f.name)
            if f.name in ABUTMENT and value is None:
                continue
            if f.name in SEQUENCES:
                value = self._sequence(f.name, value, counts[f.name])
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
        given = [name for name in ABUTMENT if getattr(self, name) is not None]
        if len(given) == 1:
            missing = next(name for name in ABUTMENT if name not in given)
            raise ValueError(f"Bridge.{missing} is None but Bridge.{given[0]} is given: an "
                             "abutment bearing has both stiffnesses (give both, or neither "
                             "for the pinned abutments)")
        for j in range(self.n_spans - 1):
            pier = self.pier(j + 1)
            radius = math.sqrt(pier.pier_area / math.pi)
            if pier.pier_steel_cover >= radius:
                where = f"[{j}]" if self.n_spans > 2 else ""
                raise ValueError(f"Bridge.pier_steel_cover{where} must be < the pier radius "
                                 f"{radius:.4g} m, got {pier.pier_steel_cover!r}")

    def _sequence(self, name: str, value, count: int) -> tuple[float, ...]:
        """Parameter `name` as the tuple of `count` checked values it always is: a number
        broadcast (the same at every support, or both abutments), a sequence of exactly
        `count` (one per span, per interior support, or left and right abutment)."""
        if not isinstance(value, (list, tuple)):
            return (self._checked(name, name, value),) * count
        if not value:
            raise ValueError(f"Bridge.{name} must be a number or a non-empty sequence, got "
                             f"{value!r}")
        if len(value) != count:
            if name in ABUTMENT:
                raise ValueError(f"Bridge.{name} has {len(value)} values; it takes one (both "
                                 "abutments) or two (left, right)")
            raise ValueError(f"Bridge.{name} has {len(value)} values, one per interior "
                             f"support; a bridge of {self.n_spans} spans has {count}")
        return tuple(self._checked(f"{name}[{i}]", name, v) for i, v in enumerate(value))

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
        return self.abutment_bearing_kh[side], self.abutment_bearing_kz[side]

    @property
    def n_spans(self) -> int:
        """The number of spans N."""
        return len(self.span)

    @property
    def spans(self) -> tuple[float, ...]:
        """The span lengths, left to right [m] (`span`, by the name a sequence reads)."""
        return self.span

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
        return Pier(**{name: getattr(self, name)[j - 1] for name in PER_SUPPORT})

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
        # a value the same at every support goes on as that number, so that a change of
        # the span count broadcasts it to the new supports
        kept_values = {name: self.compact(name) for name in SEQUENCES
                       if name not in changes and name != "span"}
        # a changed value no longer has the source it was read with
        kept = tuple((k, s) for k, s in self.provenance if k not in changes)
        return dataclasses.replace(self, **kept_values, **changes, provenance=kept)

    def compact(self, name: str):
        """Parameter `name` as a person writes it: one number where it is the same at
        every support (or both abutments, or over two equal spans), else its tuple. It
        reads back as the same bridge (`Bridge(**...)` broadcasts a number), which a span
        sequence of N != 2 equal lengths would not, so that one stays a tuple."""
        value = getattr(self, name)
        if not isinstance(value, tuple) or len(set(value)) != 1:
            return value
        return value if name == "span" and len(value) != 2 else value[0]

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
        if self.compact(name) == base[name]:
            return sources()[name]
        return f"changed from the baseline's {base[name]:g} {units()[name]}"

    # ---- derived properties (SI; a pier's are `pier(j)`'s) -----------------------------------
    @property
    def girder_mass_per_length(self) -> float:
        """rho_b A_b [kg/m]."""
        return self.girder_density * self.girder_area

    @property
    def total_mass(self) -> float:
        """Girder, piers and cap masses together [kg]."""
        piers = [self.pier(j + 1) for j in range(self.n_spans - 1)]
        return (sum(self.spans) * self.girder_mass_per_length
                + sum(p.pier_height * p.pier_mass_per_length + p.cap_mass for p in piers))
