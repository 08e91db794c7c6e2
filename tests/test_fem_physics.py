"""The physics the reduced model leaves out, carried by the OpenSees model on request
(`fem.model.Physics`), each checked against a closed form on the pier alone (the bearings
open, so that the pier is a cantilever with its cap on top): P-Delta against the lateral
stiffness of a cantilever under axial compression, shear deformation against Timoshenko's
tip deflection; and each option run through `fem.solve`, changing the response by what
its physics should."""
import math

import openseespy.opensees as ops
import pytest

import fem
from bridge import Bridge, GroundMotion
from fem.model import (PIER_SHEAR_COEFFICIENT, POISSON_RATIO, Mesh, Physics, apply_gravity,
                       build, static_analysis)

#: a slender pier under a heavy cap, its own weight negligible: the cap's weight is the
#: axial load P along the whole height, about a third of the buckling load
SLENDER = Bridge.baseline().replace(pier_height=30.0, cap_mass=2.0e6, pier_density=1.0)
LATERAL_N = 1.0e3


def _pier_top_stiffness(bridge: Bridge, physics: Physics, pier_elements: int) -> float:
    """The lateral (Y) stiffness [N/m] of the pier top under its dead load, bearings open:
    gravity first, then a small lateral force at the top."""
    model = build(bridge, Mesh(pier_elements=pier_elements), bearing=False, physics=physics)
    try:
        apply_gravity(bridge, model)
        top = model.supports[0].pier_nodes[-1]
        before = ops.nodeDisp(top, 2)
        ops.timeSeries("Constant", 200)
        ops.pattern("Plain", 200, 200)
        ops.load(top, 0.0, LATERAL_N, 0.0, 0.0, 0.0, 0.0)
        static_analysis(1e-14)
        assert ops.analyze(1) == 0
        return LATERAL_N / (ops.nodeDisp(top, 2) - before)
    finally:
        ops.wipe()


def _cantilever_under_compression(EI: float, P: float, H: float) -> float:
    """Lateral tip stiffness [N/m] of a cantilever of height H under an axial compression P
    at its tip: P k / (tan kH - kH), k = sqrt(P / EI) (Timoshenko and Gere, Theory of
    Elastic Stability, §1.11); 3 EI / H^3 at P = 0."""
    k = math.sqrt(P / EI)
    return P * k / (math.tan(k * H) - k * H)


def test_pdelta_softens_the_pier_as_a_cantilever_under_its_axial_load():
    pier = SLENDER.pier(1)
    EI, H = pier.pier_modulus * pier.pier_inertia, pier.pier_height
    P = (pier.cap_mass + pier.pier_mass_per_length * H) * SLENDER.gravity
    assert 0.25 < P / (math.pi**2 * EI / (4 * H**2)) < 0.4
    linear = _pier_top_stiffness(SLENDER, Physics(), 10)
    assert linear == pytest.approx(3 * EI / H**3, rel=1e-9)      # exact for cubic elements
    closed = _cantilever_under_compression(EI, P, H)
    assert 1 - closed / linear > 0.25                             # what P-Delta is worth here
    # the transformation's chord rotations converge on the exact softening as O(1/n^2)
    errors = [abs(_pier_top_stiffness(SLENDER, Physics(geometry="pdelta"), n) / closed - 1)
              for n in (5, 10, 20)]
    assert errors[2] < 2e-3 and errors[2] < errors[1] < errors[0]


def test_shear_deformation_adds_timoshenkos_shear_flexibility():
    pier = SLENDER.pier(1)
    E, A, H = pier.pier_modulus, pier.pier_area, pier.pier_height
    G = E / (2 * (1 + POISSON_RATIO))
    flexibility = H**3 / (3 * E * pier.pier_inertia) + H / (PIER_SHEAR_COEFFICIENT * G * A)
    stiffness = _pier_top_stiffness(SLENDER, Physics(shear_deformation=True), 4)
    assert stiffness == pytest.approx(1 / flexibility, rel=1e-9)  # exact for the element
    # and it matters most on a squat pier: the paper's 6 m one loses a few per cent
    squat = Bridge.baseline().pier(1)
    bending = squat.pier_height**3 / (3 * squat.pier_modulus * squat.pier_inertia)
    shear = squat.pier_height / (PIER_SHEAR_COEFFICIENT * G * squat.pier_area)
    assert 0.01 < shear / bending < 0.1


def test_both_together_soften_the_pier_by_both():
    """P-Delta on Timoshenko piers (the force-based members' transformation): softer than
    either alone, and the two flexibilities add to within the small interaction of the
    axial load with the shear strain."""
    alone = {name: _pier_top_stiffness(SLENDER, physics, 10) for name, physics in (
        ("linear", Physics()), ("pdelta", Physics(geometry="pdelta")),
        ("shear", Physics(shear_deformation=True)),
        ("both", Physics(geometry="pdelta", shear_deformation=True)))}
    assert alone["both"] < min(alone["pdelta"], alone["shear"])
    added = 1 / (1 / alone["pdelta"] + 1 / alone["shear"] - 1 / alone["linear"])
    assert alone["both"] == pytest.approx(added, rel=2e-3)


@pytest.fixture(scope="module")
def runs():
    """The paper's bridge, T = 0.2 s for 0.8 s (its first separations), with each physics
    option and without."""
    motion = GroundMotion.harmonic(0.2, t_end=0.8)
    bridge = Bridge.baseline()
    # one coarse mesh and step for all three: the options' effect is the point
    coarse = {"elements_per_span": 10, "pier_elements": 4, "max_step": 5e-4}
    return {name: fem.solve(bridge, motion, **coarse, **options) for name, options in (
        ("reduced", {}), ("pdelta", {"geometry": "pdelta"}),
        ("shear", {"shear_deformation": True}))}


def test_each_option_changes_the_paper_bridges_response_by_its_small_physics(runs):
    """On the paper's stocky 6 m pier (P / P_cr under 1 %) P-Delta moves the pier top by
    well under a per cent; shear deformation (a few per cent of the pier's and the girder's
    flexibility) by a few per cent at most; neither is nothing."""
    reduced = runs["reduced"].peak("pier_top_y")
    for name, most in (("pdelta", 0.01), ("shear", 0.1)):
        change = abs(runs[name].peak("pier_top_y") / reduced - 1)
        assert 0 < change < most, (name, change)
    assert runs["pdelta"].meta["options"]["geometry"] == "pdelta"


def test_a_bad_physics_option_names_the_field():
    with pytest.raises(ValueError, match=r"Options\.geometry must be one of"):
        fem.Options(geometry="corotational")
    with pytest.raises(ValueError, match=r"Options\.shear_deformation"):
        fem.Options(shear_deformation="yes")
