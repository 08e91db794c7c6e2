"""The pier's fibre section (`fem.model.Physics`, pier="fibre"): what a reinforced-concrete
pier does past its elastic range, which the reduced model leaves out.

The section is the bridge's own (docs/model.md §7): a solid circle of the pier's area, its
longitudinal bars (`pier_steel_ratio` of it, on the circle `pier_steel_cover` inside the
surface) in 24 bars, the concrete inside that circle confined by a spiral, the cover
outside it unconfined. Materials: Concrete02 for both concretes (a Hognestad parabola to
the peak, linear softening to a residual, linear tension softening), Steel02 for the bars
(Menegotto-Pinto). What the paper does not give is assumed and said here:

* the concretes' initial tangent E_0 (Concrete02's 2 f / eps_0, which sets each one's
  peak strain) is E - E_s I_s / I_g, so that the uncracked section's bending stiffness,
  E_0 I_g of the concrete and E_s I_s of the bars, is the elastic pier's E I_g
  (`initial_modulus`). About its dead-load state the pier vibrates on Concrete02's
  unloading and reloading lines, whose slope at these strains is the initial one: a
  cycle of small curvature gives 0.997 E I_g on the paper's pier. So the fibre pier
  starts as stiff as the elastic one, and what it changes is what cracking and yielding
  do, not a different elastic pier. Before, the concretes started at the pier's modulus
  and the confined core at Mander's peak strain, which on Concrete02's parabola put the
  core's initial tangent at 48 % of E: the paper's pier started at 61 % of E I_g and
  the reduced model's base moment was 55 % off at 0.01 g. Now E_0 is 26.5 GPa on the
  paper's pier (30 GPa, 1 % of steel), the cover's eps_0 1.08e-3 at the design strength's
  14.3 MPa, the core's peak strain 2 f_cc / E_0, earlier than Mander's (his strength and
  ultimate strain are kept);
* the cover's ultimate strain is GB 50010's eps_cu = 0.0033, the code of Eq 32;
* the spiral's volumetric ratio is 0.5 % (`SPIRAL_RATIO`) of bars of the longitudinal
  bars' yield strength; the core's strength, peak and ultimate strains follow Mander,
  Priestley and Park (1988, J. Struct. Eng. 114(8)) with k_e = 0.95 for circular spirals;
* tension: f_t = 0.1 f_c, softening over 2e-3 of strain; steel E_s = 200 GPa, 1 %
  hardening, Steel02's recommended R0 = 20, cR1 = 0.925, cR2 = 0.15.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import openseespy.opensees as ops

#: the spiral's volumetric ratio rho_s [-] (assumed: the paper gives no transverse steel)
SPIRAL_RATIO = 0.005
#: Mander's confinement effectiveness of circular spirals [-]
CONFINEMENT_EFFECTIVENESS = 0.95
#: the cover's ultimate compressive strain (GB 50010) [-]
COVER_ULTIMATE_STRAIN = 0.0033
#: the bars' modulus [Pa] and hardening ratio [-]
STEEL_MODULUS = 2.0e11
STEEL_HARDENING = 0.01
#: Steel02's transition parameters R0, cR1, cR2 (its recommended values)
STEEL_TRANSITION = (20.0, 0.925, 0.15)
#: tensile strength over compressive [-], and the strain over which tension softens [-]
TENSION_RATIO = 0.1
TENSION_SOFTENING_STRAIN = 2.0e-3
#: the bars, and the fibres around and across the core and the cover
BARS = 24
FIBRES_AROUND, CORE_RINGS, COVER_RINGS = 36, 12, 2
#: material tags of pier j (1-based): past every spring material's (`fem.model.Tags`)
MATERIAL_TAGS = 900_000


@dataclass(frozen=True)
class Concrete:
    """Concrete02's parameters, compression negative as OpenSees takes them [Pa, -]."""

    fpc: float
    epsc0: float
    fpcu: float
    epsu: float
    ft: float
    ets: float
    lam: float = 0.1

    def arguments(self) -> tuple:
        return (self.fpc, self.epsc0, self.fpcu, self.epsu, self.lam, self.ft, self.ets)


@dataclass(frozen=True)
class Steel:
    """Steel02's parameters [Pa, -]."""

    fy: float
    es: float = STEEL_MODULUS
    b: float = STEEL_HARDENING

    def arguments(self) -> tuple:
        return (self.fy, self.es, self.b, *STEEL_TRANSITION)


@dataclass(frozen=True)
class Section:
    """The pier section's geometry [m, m2] and materials."""

    radius: float
    bar_radius: float
    steel_area: float
    cover: Concrete
    core: Concrete
    steel: Steel


def section(pier) -> Section:
    """The fibre section of `pier` (a `Bridge.pier(j)`), SI (module docstring)."""
    fc = pier.pier_concrete_strength
    radius = math.sqrt(pier.pier_area / math.pi)
    bar_radius = radius - pier.pier_steel_cover
    steel_area = pier.pier_steel_ratio * pier.pier_area
    ft = TENSION_RATIO * fc
    ets = ft / TENSION_SOFTENING_STRAIN
    # Mander: the lateral pressure of the spiral, the confined strength and ultimate strain
    fy = pier.pier_steel_yield
    lateral = 0.5 * CONFINEMENT_EFFECTIVENESS * SPIRAL_RATIO * fy
    fcc = fc * (-1.254 + 2.254 * math.sqrt(1.0 + 7.94 * lateral / fc) - 2.0 * lateral / fc)
    # the spiral's fracture strain 0.09 in Mander's energy balance, as Priestley's 1.4 form
    epscu = 0.004 + 1.4 * SPIRAL_RATIO * fy * 0.09 / fcc
    E0 = initial_modulus(pier)
    cover = Concrete(-fc, -2.0 * fc / E0, -0.2 * fc, -COVER_ULTIMATE_STRAIN, ft, ets)
    core = Concrete(-fcc, -2.0 * fcc / E0, -0.8 * fcc, -epscu, ft, ets)
    return Section(radius, bar_radius, steel_area, cover, core, Steel(fy))


def initial_modulus(pier) -> float:
    """The concretes' initial tangent E_0 = E - E_s I_s / I_g [Pa]: the modulus at which
    the uncracked section, concrete over the whole circle (the bars overlay it) and bars
    evenly on their circle (I_s = A_s r_b^2 / 2 about any diameter), bends as the elastic
    pier, E I_g."""
    r = math.sqrt(pier.pier_area / math.pi)
    rb = r - pier.pier_steel_cover
    bars = 0.5 * pier.pier_steel_ratio * pier.pier_area * rb**2
    return pier.pier_modulus - STEEL_MODULUS * bars / (math.pi * r**4 / 4.0)


def define(pier, tag: int, j: int, torsion: float) -> None:
    """The fibre section `tag` of the pier at support j (1-based; its materials tagged from
    `MATERIAL_TAGS`), with the elastic torsional stiffness `torsion` G J [N m2] (held by
    the supports; a 3D fibre section needs one)."""
    s = section(pier)
    cover, core, steel = (MATERIAL_TAGS + 10 * j + k for k in (1, 2, 3))
    ops.uniaxialMaterial("Concrete02", cover, *s.cover.arguments())
    ops.uniaxialMaterial("Concrete02", core, *s.core.arguments())
    ops.uniaxialMaterial("Steel02", steel, *s.steel.arguments())
    ops.section("Fiber", tag, "-GJ", torsion)
    ops.patch("circ", core, FIBRES_AROUND, CORE_RINGS, 0.0, 0.0, 0.0, s.bar_radius, 0.0, 360.0)
    ops.patch("circ", cover, FIBRES_AROUND, COVER_RINGS, 0.0, 0.0, s.bar_radius, s.radius,
              0.0, 360.0)
    # the last bar one spacing short of 360 degrees, so the first is not doubled
    ops.layer("circ", steel, BARS, s.steel_area / BARS, 0.0, 0.0, s.bar_radius, 0.0,
              360.0 * (1.0 - 1.0 / BARS))
