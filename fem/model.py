"""The OpenSeesPy model generated from a `bridge.Bridge` (docs/model.md §7, paper §4).

3D model (ndm 3, ndf 6). Global axes: X along the girder, Y horizontal transverse (the
paper's y, bending with I_bx), Z vertical. The girder runs at z = 0 from x = -span[0] (its
first interior support at x = 0) over all its spans, hinged at both ends (or on abutment
bearings); at every interior support a pier from z = -H (fixed base) to z = 0 with the cap
mass lumped at its top node, a bearing and shear keys, each with its own parameters
(`Bridge.pier(j)`). The girder's node over a pier and the pier's top node
coincide and are joined by the bearing, a zeroLength element: direction 2 (Y) the
Kelvin-Voigt spring K_h, direction 3 (Z) the vertical spring K_z. It transmits forces only, so the girder is continuous over it and the
pier top is moment-free, as in the analytic model.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
import openseespy.opensees as ops

from bridge import checks

# OpenSees echoes warnings (e.g. "fullGenLapack is VERY SLOW") without a newline into stdout;
# this package reports every failure through its own exceptions instead.
ops.logFile(os.devnull, "-noEcho")

MASS_TYPES = ("consistent", "lumped")
BEARINGS = ("switched", "friction")
#: the piers' geometry: "linear" (the reduced model's), "pdelta" (`Physics.geometry`)
GEOMETRIES = ("linear", "pdelta")
#: the piers' material: "elastic" (the reduced model's), "fibre" (`Physics.pier`)
PIERS = ("elastic", "fibre")
#: `fem.solver.Options.physics`: each option as set, or every one of them on
PHYSICS = ("reduced", "full")
#: Poisson's ratio of the concrete girder and piers [-], for their shear modulus
#: G = E / (2 (1 + nu)): assumed (docs/model.md §7); it sets only the (held) torsion unless
#: the members deform in shear
POISSON_RATIO = 0.2
#: shear coefficients kappa of the Timoshenko members (shear area kappa A) [-]: the solid
#: circular pier's Cowper value 6 (1 + nu) / (7 + 6 nu) (Cowper 1966, J. Appl. Mech. 33),
#: and for the girder, whose section the paper does not give, a rectangle's 5/6 (assumed)
PIER_SHEAR_COEFFICIENT = 6.0 * (1.0 + POISSON_RATIO) / (7.0 + 6.0 * POISSON_RATIO)
GIRDER_SHEAR_COEFFICIENT = 5.0 / 6.0


@dataclass(frozen=True)
class Physics:
    """What the OpenSees model carries of the physics the reduced model leaves out (off by
    default: the analytic model's, so that agreement proves the solution; on, it measures
    what the reduced model misses, docs/model.md §7).

    geometry : {"linear", "pdelta"}
        "pdelta": the piers' P-Delta transformation, their geometric stiffness following
        the axial load they carry at each instant (the girder's dead load from the gravity
        step, and what the vertical motion and the bearing's lift-off make of it); the run
        then iterates (Newton) each step.
    shear_deformation : bool
        Timoshenko girder and piers (shear areas `PIER_SHEAR_COEFFICIENT` and
        `GIRDER_SHEAR_COEFFICIENT` times A) in place of Euler-Bernoulli ones.
    pier : {"elastic", "fibre"}
        "fibre": reinforced-concrete piers, force-based elements on the bridge's own fibre
        section (`fem.section`: confined core, cover, bars), which crack and yield; the
        run then iterates each step.
    """

    geometry: str = "linear"
    shear_deformation: bool = False
    pier: str = "elastic"

    def __post_init__(self) -> None:
        checks.choice("Physics", "geometry", self.geometry, GEOMETRIES)
        checks.flag("Physics", "shear_deformation", self.shear_deformation)
        checks.choice("Physics", "pier", self.pier, PIERS)


@dataclass(frozen=True)
class Mesh:
    """Mesh options of the finite-element model.

    elements_per_span : int
        Girder elements in each of the two spans (>= 2).
    pier_elements : int
        Pier elements (>= 1).
    mass : {"consistent", "lumped"}
        Element mass matrix. Consistent (translational Hermitian, no rotary inertia, carried
        by mass-carrier elements, `Tags.carrier_offset`) is exact for Euler-Bernoulli beams at O(h^4); lumped
        (`-mass` of the beam elements) converges as O(h^2).
    """

    elements_per_span: int = 20
    pier_elements: int = 10
    mass: str = "consistent"

    def __post_init__(self) -> None:
        checks.integer("Mesh", "elements_per_span", self.elements_per_span, 2)
        checks.integer("Mesh", "pier_elements", self.pier_elements, 1)
        checks.choice("Mesh", "mass", self.mass, MASS_TYPES)


@dataclass
class Model:
    """Tags of the model built in the OpenSees domain.

    mesh : the mesh it was built with
    girder_nodes, girder_elements : node and element tags along the girder, left to right
    bearing_kind : "switched" or "friction" (`fem.model.BEARINGS`)
    node_mass : tributary mass of each node [kg], to classify the eigenmodes
    supports : each interior support's tags, left to right (`SupportTags`: its girder node,
        its pier's nodes and elements from the base, its bearing and shear keys)
    abutments : on abutment bearings, each girder end's (left, right): its "pier" is one
        fixed ground node, with no elements and no shear keys
    physics : what it carries beyond the reduced model (`Physics`)
    """

    mesh: Mesh
    girder_nodes: list[int]
    girder_elements: list[int]
    bearing_kind: str
    node_mass: dict[int, float] = field(default_factory=dict)
    supports: list = field(default_factory=list)
    abutments: list = field(default_factory=list)
    physics: Physics = field(default_factory=Physics)

    @property
    def nonlinear(self) -> bool:
        """Whether a step must iterate: a friction bearing, the piers' P-Delta (their
        stiffness follows their axial load) or fibre piers."""
        return (self.bearing_kind == "friction" or self.physics.geometry == "pdelta"
                or self.physics.pier == "fibre")

    @property
    def bearings(self) -> list:
        """Every bearing's tags in `Bridge.bearing_supports`' order: the interior supports',
        then the abutments'."""
        return [*self.supports, *self.abutments]


@dataclass(frozen=True)
class SupportTags:
    """One interior support of the model: the girder node over it, its pier's nodes (base
    to top) and elements, its bearing (None where open), its shear keys by side and the
    OpenSees parameters the steppers switch, by name (`PARAMETERS`: "kh_E", "kh_eta",
    "kh_eps", "kz_E" of a switched bearing, "key_E+1", "key_E-1" of its keys)."""

    girder_node: int
    pier_nodes: list
    pier_elements: list
    bearing: int | None
    shear_keys: dict
    parameters: dict = field(default_factory=dict)


GIRDER_TRANSF, PIER_TRANSF = 1, 2
#: the girder's nodes and elements are tagged from 1, pier j's (0-based, base up) from
#: 1001 + PIER_TAGS j, an abutment bearing's ground node as a further pier's base
PIER_TAGS = 1000
#: the switched springs' OpenSees parameters by name: (the zeroLength's material number,
#: the material's parameter), of the bearing ("kh_", "kz_") or of a key ("key_")
PARAMETERS = {"kh_E": ("1", "E"), "kh_eta": ("1", "eta"), "kh_eps": ("1", "epsInit"),
              "kz_E": ("2", "E"), "key_E+1": ("1", "E"), "key_E-1": ("1", "E")}


class Tags:
    """The OpenSees tags of the springs, their materials and parameters, handed out in the
    order they are made: one counter per kind, so that any number of supports fits. The
    spring elements are numbered after every beam element (`first_spring`), which keeps
    OpenSees' element order (beams, then bearings and keys support by support, then the
    beams' mass carriers) and so its round-off the same for every bridge."""

    def __init__(self, n_piers: int):
        self._next = {"element": self.first_spring(n_piers), "material": 1, "parameter": 1,
                      "friction": 1}

    @staticmethod
    def first_spring(n_piers: int) -> int:
        """The first spring element's tag: past every pier's elements (9000 up to 8 piers)."""
        return max(9000, 1001 + PIER_TAGS * n_piers)

    @staticmethod
    def carrier_offset(n_piers: int) -> int:
        """How far a beam's mass carrier's tag is from the beam's: past every spring's
        (50 000 up to 45 piers)."""
        springs_end = Tags.first_spring(n_piers) + 3 * (n_piers + 2)
        return max(50_000, 10 ** math.ceil(math.log10(springs_end + 1)))

    def __call__(self, kind: str) -> int:
        tag = self._next[kind]
        self._next[kind] += 1
        return tag


def _fix_supports(girder_nodes: list[int], piers: list[list[int]], ends_free: bool = False
                  ) -> None:
    """Hinged girder ends (torsion held so the girder has no torsional mechanism), fixed
    pier bases, and the degrees of freedom that no ground motion excites held; with
    `ends_free` (abutment bearings) the ends move in Y and Z, held by their bearings."""
    for tag in (girder_nodes[0], girder_nodes[-1]):
        held = 0 if ends_free else 1
        ops.fix(tag, 1, held, held, 1, 0, 0)
    for pier_nodes in piers:
        ops.fix(pier_nodes[0], 1, 1, 1, 1, 1, 1)
    # The degrees of freedom neither ground motion can excite are held: the girder's
    # axial and torsional ones, the pier's bending along the girder and its torsion.
    # In this linear model they are exactly decoupled from the Y and Z motions (straight
    # members, centroidal bearing acting in Y and Z only), so holding them changes no
    # response, and it makes every eigen-analysis (one at each coupling switch, for the
    # modal damping) about four times cheaper.
    for tag in girder_nodes[1:-1]:
        ops.fix(tag, 1, 0, 0, 1, 0, 0)
    for pier_nodes in piers:
        for tag in pier_nodes[1:]:
            ops.fix(tag, 1, 0, 0, 0, 1, 1)




def _beam(mesh: Mesh, tag: int, i: int, j: int, area: float, modulus: float, shear_modulus: float,
          torsion: float, inertia_y: float, inertia_z: float, transf: int, mass: float,
          carrier_offset: int, shear_area: float | None = None,
          integration: int | None = None) -> None:
    """A beam element: elasticBeamColumn stiffness (Euler-Bernoulli); with a `shear_area`
    [m2] (both transverse directions) a Timoshenko one; with an `integration` (a
    beamIntegration tag, the fibre pier's) a forceBeamColumn on it; `mass` [kg/m] lumped
    on it or, for consistent mass, carried by a massless-stiffness twin.

    The Timoshenko member is a forceBeamColumn on an elastic section with its shear
    coefficients (three Gauss-Legendre points: exact for a prismatic elastic member, its
    tip flexibility H^3 / 3EI + H / kappa G A to round-off, tests/test_fem_physics.py). An
    ElasticTimoshenkoBeam would be the shorter choice, but in openseespy 3.7 it leaves out
    the P-Delta of its transformation (measured: the same stiffness with and without), so
    shear deformation and P-Delta together would silently be shear alone.

    The twin (tag + `carrier_offset`) is an ElasticTimoshenkoBeam with E = 0 (no bending or
    axial stiffness, shear factor phi = 0) and I_y = I_z = 0 (no rotary inertia): its mass
    matrix is the elasticBeamColumn's `-cMass` one (translational Hermitian, torsional rho
    J / A), assembled to round-off (tests/test_fem_modes.py), but formed once, in global
    axes, where elasticBeamColumn re-forms and transforms it at every call: that was three
    quarters of a transient step's cost. Its G = 1 Pa gives a torsional stiffness of order
    1e-10 of the beam's, on torsional degrees of freedom the supports hold anyway.
    The carriers must not be driven by UniformExcitation, which in openseespy 3.7 moves
    an ElasticTimoshenkoBeam3d's mass with twice the ground acceleration (it subtracts
    the inertia load twice; tests/test_fem_loads.py): `fem.solver` applies -M iota as nodal
    loads instead (`inertia_loads`).
    """
    lumped = ("-mass", mass) if mesh.mass == "lumped" else ()
    if integration is None and shear_area is not None:
        kappa = shear_area / area
        ops.section("Elastic", tag, modulus, area, inertia_z, inertia_y, shear_modulus, torsion,
                    kappa, kappa)
        ops.beamIntegration("Legendre", tag, tag, 3)
        integration = tag
    if integration is None:
        ops.element("elasticBeamColumn", tag, i, j, area, modulus, shear_modulus, torsion,
                    inertia_y, inertia_z, transf, *lumped)
    else:
        ops.element("forceBeamColumn", tag, i, j, transf, integration, *lumped)
    if lumped:
        return
    ops.element("ElasticTimoshenkoBeam", tag + carrier_offset, i, j, 0.0, 1.0, area, torsion,
                0.0, 0.0, 1.0, 1.0, transf, "-mass", mass, "-cMass")


def build(bridge, mesh: Mesh, bearing: bool = True, dashpot=0.0,
          shear_keys: bool = False, bearing_kind: str = "switched",
          friction: float = 10.0, supports: bool = True, open_supports=frozenset(),
          physics: Physics = Physics()) -> Model:
    """Wipe the domain and build the model of `bridge`.

    Parameters
    ----------
    bridge : bridge.Bridge
    mesh : Mesh
    bearing : bool
        Whether the bearings join girder and piers (contact state) or not (separated state).
    dashpot : float or sequence of float
        Viscous coefficient of the horizontal bearing [N s/m] (0: no dashpot): one for
        every bearing, or one per bearing in `Bridge.bearing_supports`' order.
    shear_keys : bool
        Whether the two shear keys (cushion K_p beyond the gap d) are modelled.
    bearing_kind : {"switched", "friction"}
        "switched": the zeroLength bearing whose springs fem.stepping switches (the
        idealisation of the analytic model). "friction": a flatSliderBearing, elastic K_h in
        shear up to a Coulomb capacity `friction` N, with a no-tension axial spring K_z: its
        horizontal force vanishes with the normal force, with no switching logic at all.
    friction : float
        Coulomb friction coefficient of the "friction" bearing [-]; high, so that it sticks
        while in contact.
    supports : bool
        Whether the supports are fixed (False: a free model, for its full mass matrix).
    open_supports : set of int
        The interior supports (1-based, left to right) whose bearings are open (`bearing`
        False: all of them).
    physics : Physics
        What the model carries beyond the reduced model's physics (none by default).
    """
    if bearing_kind not in BEARINGS:
        raise ValueError(f"bearing must be one of {BEARINGS}, got {bearing_kind!r}")
    opened = frozenset(range(1, bridge.n_spans)) if not bearing else frozenset(open_supports)
    ops.wipe()
    ops.model("basic", "-ndm", 3, "-ndf", 6)
    girder_nodes, piers, over = _nodes(bridge, mesh)
    if supports:
        _fix_supports(girder_nodes, piers, bridge.abutment_bearings)
    for j, pier_nodes in enumerate(piers):
        cap = bridge.pier(j + 1).cap_mass
        ops.mass(pier_nodes[-1], cap, cap, cap, 0.0, 0.0, 0.0)
    girder_elements, pier_elements = _members(bridge, mesh, girder_nodes, piers, physics)
    allot, tags, dashpots = Tags(len(piers)), [], _per_bearing(bridge, dashpot)
    for j, (pier_nodes, girder_node) in enumerate(zip(piers, over)):
        bearing_tag = None
        if j + 1 not in opened:
            bearing_tag = _bearing(bridge.pier(j + 1), allot, bearing_kind, dashpots[j], friction,
                                   pier_nodes[-1], girder_node)
        keys = _shear_keys(bridge.pier(j + 1), allot, pier_nodes[-1], girder_node) \
            if shear_keys else {}
        tags.append(SupportTags(girder_node, pier_nodes, pier_elements[j], bearing_tag, keys))
    ends = _abutment_bearings(bridge, allot, girder_nodes, opened, dashpots[len(piers):]) \
        if bridge.abutment_bearings else []
    _parameters(allot, tags + ends, bearing_kind)
    return Model(mesh, girder_nodes, girder_elements, bearing_kind,
                 _node_mass(bridge, mesh, girder_nodes, piers), tags, ends, physics)


def _per_bearing(bridge, dashpot) -> list[float]:
    """`build`'s dashpot [N s/m] as one value per bearing (`Bridge.bearing_supports`' order):
    a sequence as given, a number for every bearing."""
    return list(dashpot) if np.ndim(dashpot) else [float(dashpot)] * len(bridge.bearing_supports)


def _abutment_bearings(bridge, allot: Tags, girder_nodes: list[int], opened, dashpots
                       ) -> list[SupportTags]:
    """A bearing under each girder end, between it and a fixed ground node beside it (its
    K_h and K_z switched as a pier's bearing, with its dashpot [N s/m] of `dashpots`, left
    and right, tagged on from the piers'); none where `opened` names the abutment (0, N)."""
    k, out = bridge.n_spans - 1, []
    for side, (end, support) in enumerate(((girder_nodes[0], 0),
                                           (girder_nodes[-1], bridge.n_spans))):
        ground = 1001 + PIER_TAGS * (k + side)
        ops.node(ground, *ops.nodeCoord(end))
        ops.fix(ground, 1, 1, 1, 1, 1, 1)
        kh, kz = bridge.abutment(support)
        tag = None if support in opened else _switched_bearing(allot, kh, kz, dashpots[side],
                                                               ground, end)
        out.append(SupportTags(end, [ground], [], tag, {}))
    return out


def _parameters(allot: Tags, tags: list[SupportTags], bearing_kind: str) -> None:
    """The switched springs' OpenSees parameters (`PARAMETERS`), support by support, kept
    by name in each support's tags: what the steppers switch through ops.updateParameter."""
    for support in tags:
        springs = {"key_E+1": support.shear_keys.get(+1), "key_E-1": support.shear_keys.get(-1)}
        if bearing_kind == "switched" and support.bearing is not None:
            springs |= {name: support.bearing for name in ("kh_E", "kh_eta", "kh_eps", "kz_E")}
        for name, (mat, what) in PARAMETERS.items():
            if springs.get(name) is not None:
                tag = allot("parameter")
                ops.parameter(tag, "element", springs[name], "material", mat, what)
                support.parameters[name] = tag


def _mirrored(bridge) -> bool:
    """Whether the bridge is two equal spans, mirrored about its one pier at x = 0."""
    return bridge.n_spans == 2 and bridge.span[0] == bridge.span[1]


def girder_positions(bridge, mesh: Mesh) -> tuple[list[float], list[int], list[float]]:
    """The girder nodes' x [m] (the left abutment at -span[0], so that the first interior
    support is at x = 0), the index of the node over each interior support and each span's
    element count. Each span has elements in proportion to its length, `elements_per_span`
    for a span of the mean length (and at least 2)."""
    ne = mesh.elements_per_span
    if _mirrored(bridge):
        # two equal spans mirror each other node for node about the pier (-L + i L / ne:
        # the paper's bridge's positions, which the sums below would round differently)
        L = bridge.span[0]
        return [-L + i * L / ne for i in range(2 * ne + 1)], [ne], [ne, ne]
    spans = bridge.spans
    mean = sum(spans) / len(spans)
    x, over, counts, start = [-spans[0]], [], [], -spans[0]
    for L in spans:
        n = max(2, round(ne * L / mean))
        x += [start + i * L / n for i in range(1, n + 1)]
        over.append(len(x) - 1)
        counts.append(n)
        start += L
    return x, over[:-1], counts


def _nodes(bridge, mesh: Mesh) -> tuple[list[int], list[list[int]], list[int]]:
    """The girder's nodes (tags from 1, left to right), each pier's from its base up (tags
    from 1001, `PIER_TAGS` more for each further pier) and the girder node over each."""
    x, over, _ = girder_positions(bridge, mesh)
    if len(x) >= 1001:
        raise ValueError(f"Mesh: {len(x) - 1} girder elements; the model's tags hold 1000")
    girder_nodes = []
    for i, xi in enumerate(x):
        ops.node(1 + i, xi, 0.0, 0.0)
        girder_nodes.append(1 + i)
    npier, piers = mesh.pier_elements, []
    for j, node in enumerate(over):
        H = bridge.pier(j + 1).pier_height
        # between two equal spans the pier stands at x = 0 exactly, as the paper's does
        at = 0.0 if _mirrored(bridge) else x[node]
        pier_nodes = []
        for i in range(npier + 1):
            tag = 1001 + PIER_TAGS * j + i
            ops.node(tag, at, 0.0, -H + i * H / npier)
            pier_nodes.append(tag)
        piers.append(pier_nodes)
    return girder_nodes, piers, [girder_nodes[i] for i in over]


def _members(bridge, mesh: Mesh, girder_nodes: list[int], piers: list[list[int]],
             physics: Physics) -> tuple[list[int], list[list[int]]]:
    """The girder's and each pier's elastic elements (tags), with `physics`' geometry and
    shear deformation."""
    m_b = bridge.girder_mass_per_length
    carrier = Tags.carrier_offset(len(piers))
    # girder local y = global Y (bending about local z uses I_bx), local z = global Z; the
    # girder carries no axial load (its ends slide nothing along it), so only the piers'
    # transformation takes P-Delta
    ops.geomTransf("Linear", GIRDER_TRANSF, 0.0, 0.0, 1.0)
    ops.geomTransf("PDelta" if physics.geometry == "pdelta" else "Linear", PIER_TRANSF,
                   1.0, 0.0, 0.0)
    nu = POISSON_RATIO
    sheared = physics.shear_deformation
    girder_elements = []
    for i in range(len(girder_nodes) - 1):
        tag = 1 + i
        J = bridge.girder_inertia_transverse + bridge.girder_inertia_vertical
        _beam(mesh, tag, girder_nodes[i], girder_nodes[i + 1], bridge.girder_area,
              bridge.girder_modulus, bridge.girder_modulus / (2 + 2 * nu), J,
              bridge.girder_inertia_vertical, bridge.girder_inertia_transverse,
              GIRDER_TRANSF, m_b, carrier,
              GIRDER_SHEAR_COEFFICIENT * bridge.girder_area if sheared else None)
        girder_elements.append(tag)
    pier_elements = []
    for j, pier_nodes in enumerate(piers):
        pier, tags = bridge.pier(j + 1), []
        I, G = pier.pier_inertia, pier.pier_modulus / (2 + 2 * nu)
        shear_area = PIER_SHEAR_COEFFICIENT * pier.pier_area if sheared else None
        integration = (_fibre_pier(pier, j + 1, G * 2 * I, G * shear_area if sheared else None)
                       if physics.pier == "fibre" else None)
        for i in range(mesh.pier_elements):
            tag = 1001 + PIER_TAGS * j + i
            _beam(mesh, tag, pier_nodes[i], pier_nodes[i + 1], pier.pier_area,
                  pier.pier_modulus, G, 2 * I, I, I, PIER_TRANSF, pier.pier_mass_per_length,
                  carrier, shear_area, integration)
            tags.append(tag)
        pier_elements.append(tags)
    return girder_elements, pier_elements


#: the fibre piers' section and integration tags (pier j's: these + j), past the
#: Timoshenko members' (which take their elements' tags)
FIBRE_SECTION_TAGS, SHEAR_SECTION_TAGS = 800_000, 810_000
#: integration points of a fibre pier element (Gauss-Lobatto: one at each end, where a
#: cantilever's moment is largest)
FIBRE_POINTS = 5


def _fibre_pier(pier, j: int, torsion: float, shear_stiffness: float | None) -> int:
    """The fibre section of the pier at support j (`fem.section`), with its elastic shear
    stiffness kappa G A [N] aggregated where the members deform in shear, and its
    Gauss-Lobatto integration: returns the integration's tag."""
    from . import section
    tag = FIBRE_SECTION_TAGS + j
    section.define(pier, tag, j, torsion)
    if shear_stiffness is not None:
        shear = section.MATERIAL_TAGS + 10 * j + 4
        ops.uniaxialMaterial("Elastic", shear, shear_stiffness)
        ops.section("Aggregator", SHEAR_SECTION_TAGS + j, shear, "Vy", shear, "Vz",
                    "-section", tag)
        tag = SHEAR_SECTION_TAGS + j
    ops.beamIntegration("Lobatto", FIBRE_SECTION_TAGS + j, tag, FIBRE_POINTS)
    return FIBRE_SECTION_TAGS + j


def _bearing(pier, allot: Tags, bearing_kind: str, dashpot: float, friction: float,
             pier_top: int, girder_node: int) -> int:
    """The bearing of an interior support (`bridge.Pier` `pier`) between its pier top and
    the girder over it (its tag)."""
    if bearing_kind == "friction":
        tag, model = allot("element"), allot("friction")
        kz, free = allot("material"), allot("material")
        ops.frictionModel("Coulomb", model, friction)
        ops.uniaxialMaterial("Elastic", kz, pier.bearing_kz)        # made no-tension
        ops.uniaxialMaterial("Elastic", free, 1.0)                  # no moment, no torsion
        # iNode: sliding surface on the pier; local x = global Z (axial), y = global Y
        ops.element("flatSliderBearing", tag, pier_top, girder_node, model,
                    pier.bearing_kh, "-P", kz, "-T", free, "-My", free, "-Mz", free,
                    "-orient", 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, "-iter", 100, 1e-3)
        return tag
    return _switched_bearing(allot, pier.bearing_kh, pier.bearing_kz, dashpot, pier_top,
                             girder_node)


def _switched_bearing(allot: Tags, kh: float, kz: float, dashpot: float, below: int,
                      girder_node: int) -> int:
    """The switched zeroLength bearing of stiffness kh and kz [N/m] between node `below`
    (a pier top, or an abutment's ground) and the girder node over it (its tag)."""
    tag = allot("element")
    base, horizontal, vertical = allot("material"), allot("material"), allot("material")
    # Horizontal: Kelvin-Voigt spring wrapped in an initial strain, so that it can be
    # switched off (E, eta -> 0) and re-engaged unstrained at any deformation (epsInit).
    # Vertical: elastic K_z, switched off while the girder is lifted off the bearing.
    ops.uniaxialMaterial("Elastic", base, kh, dashpot)
    ops.uniaxialMaterial("InitStrainMaterial", horizontal, base, 0.0)
    ops.uniaxialMaterial("Elastic", vertical, kz)
    # deformation = girder (node j) - pier top (node i); material 1 is y, material 2 is z
    ops.element("zeroLength", tag, below, girder_node, "-mat", horizontal, vertical,
                "-dir", 2, 3)
    return tag


def _shear_keys(pier, allot: Tags, pier_top: int, girder_node: int) -> dict[int, int]:
    """The shear keys of an interior support (`bridge.Pier` `pier`), one on each side of
    the girder on the cap beam: an elastic cushion K_p acting beyond the clear gap d,
    F = K_p (b - d) on the + side, K_p (b + d) on the - side, b = girder - pier top. Its E
    is 0 until the gap closes (switched by the steppers). Returns the element tag by side."""
    key_tags = {}
    for side in (+1, -1):
        tag, base, cushion = allot("element"), allot("material"), allot("material")
        ops.uniaxialMaterial("Elastic", base, 0.0)
        ops.uniaxialMaterial("InitStrainMaterial", cushion, base, -side * pier.shear_key_gap)
        ops.element("zeroLength", tag, pier_top, girder_node, "-mat", cushion, "-dir", 2)
        key_tags[side] = tag
    return key_tags


def _node_mass(bridge, mesh: Mesh, girder_nodes: list[int], piers: list[list[int]]
               ) -> dict[int, float]:
    """Each node's lumped share of the members' mass, the caps' on the pier tops [kg]."""
    m_b = bridge.girder_mass_per_length
    _, _, counts = girder_positions(bridge, mesh)
    node_mass = dict.fromkeys(girder_nodes, 0.0)
    first = 0
    for L, n in zip(bridge.spans, counts):
        for i in range(n + 1):
            share = 0.5 if i in (0, n) else 1.0
            node_mass[girder_nodes[first + i]] += m_b * L / n * share
        first += n
    for j, pier_nodes in enumerate(piers):
        pier, npier = bridge.pier(j + 1), len(pier_nodes) - 1
        for tag in pier_nodes:
            share = 0.5 if tag in (pier_nodes[0], pier_nodes[-1]) else 1.0
            cap = pier.cap_mass if tag == pier_nodes[-1] else 0.0
            node_mass[tag] = pier.pier_mass_per_length * pier.pier_height / npier * share + cap
    return node_mass


def assembled_matrix(mass: float = 1.0, damping: float = 0.0, stiffness: float = 0.0):
    """mass M + damping C + stiffness K of the model in the domain, assembled by OpenSees
    (`GimmeMCK`, Plain numbering, as a dense (n, n) array [SI]), and each node's
    equation numbers (-1 for a held degree of freedom). Leaves no analysis behind."""
    ops.constraints("Plain")
    ops.numberer("Plain")
    ops.system("FullGeneral")
    ops.algorithm("Linear")
    ops.integrator("GimmeMCK", mass, damping, stiffness)
    ops.analysis("Transient")
    ops.analyze(1, 0.0)
    n = ops.systemSize()
    matrix = np.array(ops.printA("-ret")).reshape(n, n)
    dofs = {node: ops.nodeDOFs(node) for node in ops.getNodeTags()}
    ops.wipeAnalysis()
    return matrix, dofs


def static_analysis(tolerance: float = 1e-12, iterations: int = 25) -> None:
    """A static analysis in one load step, iterated (Newton) to a displacement increment of
    `tolerance` [m]: what the gravity step runs, and a static check of the model."""
    ops.constraints("Plain")
    ops.numberer("RCM")
    ops.system("BandGeneral")
    ops.test("NormDispIncr", tolerance, iterations, 0)
    ops.algorithm("Newton")
    ops.integrator("LoadControl", 1.0)
    ops.analysis("Static")


def apply_gravity(bridge, model: Model) -> None:
    """Static gravity step (loads held constant afterwards, time reset to 0)."""
    g = bridge.gravity
    ops.timeSeries("Constant", 100)
    ops.pattern("Plain", 100, 100)
    # girder: local z = global Z; pier: local x = global Z (axial, positive from base to top)
    ops.eleLoad("-ele", *model.girder_elements, "-type", "-beamUniform", 0.0,
                -bridge.girder_mass_per_length * g, 0.0)
    for j, support in enumerate(model.supports):
        pier = bridge.pier(j + 1)
        ops.eleLoad("-ele", *support.pier_elements, "-type", "-beamUniform", 0.0, 0.0,
                    -pier.pier_mass_per_length * g)
        ops.load(support.pier_nodes[-1], 0.0, 0.0, -pier.cap_mass * g, 0.0, 0.0, 0.0)
    static_analysis()
    code = ops.analyze(1)
    if code != 0:
        raise RuntimeError(f"OpenSees gravity step failed (analyze returned {code})")
    ops.loadConst("-time", 0.0)
    ops.wipeAnalysis()



def static_reactions(bridge, mesh: Mesh | None = None
                     ) -> tuple[np.ndarray, tuple[float, float]]:
    """Under gravity, every bearing in contact: the compression force of each interior
    support's bearing [N] (left to right) and the two abutments' vertical reactions [N]
    (their bearings' compression on abutment bearings), from the model's static gravity step (`apply_gravity`) on `mesh` (default `Mesh()`).
    Leaves the domain empty."""
    model = build(bridge, mesh or Mesh())
    try:
        apply_gravity(bridge, model)
        ops.reactions()
        forces = np.array([-ops.eleResponse(s.bearing, "basicForce")[1]
                           for s in model.supports])
        if model.abutments:
            ends = tuple(-ops.eleResponse(s.bearing, "basicForce")[1] for s in model.abutments)
        else:
            ends = (ops.nodeReaction(model.girder_nodes[0], 3),
                    ops.nodeReaction(model.girder_nodes[-1], 3))
    finally:
        ops.wipe()
    return forces, ends
