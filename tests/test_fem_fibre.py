"""The fibre pier (`fem.solve(..., pier="fibre")`, `fem.section`): its section's moment
against an independent section analysis of the same section (the same material laws,
integrated on a fine polar grid here), its capacity against the workbench's Eq 32, and
a run in which the elastic pier goes three times past its capacity and the fibre pier
stays at it."""
import math

import numpy as np
import openseespy.opensees as ops
import pytest
from scipy.optimize import brentq

import fem
from bridge import Bridge, GroundMotion
from bridge.capacity import moment_capacity, pier_axial_load
from fem import section as fibre
from fem.model import static_analysis

BRIDGE = Bridge.baseline()
PIER = BRIDGE.pier(1)
AXIAL_N = pier_axial_load(BRIDGE)           # the paper's pier under its dead load


def _concrete(eps: np.ndarray, c: fibre.Concrete) -> np.ndarray:
    """Concrete02's monotonic envelope [Pa] (compression negative): the Hognestad parabola
    to (epsc0, fpc), a line to (epsu, fpcu), then fpcu; in tension its initial slope
    2 fpc / epsc0 to ft, then softening by ets to nothing."""
    eta = eps / c.epsc0
    parabola = c.fpc * (2 * eta - eta**2)
    softening = c.fpc + (c.fpcu - c.fpc) * (eps - c.epsc0) / (c.epsu - c.epsc0)
    compression = np.where(eps >= c.epsc0, parabola, np.where(eps >= c.epsu, softening, c.fpcu))
    e0 = 2 * c.fpc / c.epsc0
    cracking = c.ft / e0
    tension = np.where(eps <= cracking, e0 * eps, np.maximum(c.ft - c.ets * (eps - cracking), 0))
    return np.where(eps < 0, compression, tension)


def _steel(eps: np.ndarray, s: fibre.Steel) -> np.ndarray:
    """Steel02 on its first loading [Pa]: Menegotto-Pinto from the origin with R = R0."""
    R = 20.0
    x = eps / (s.fy / s.es)
    return s.fy * (s.b * x + (1 - s.b) * x / (1 + np.abs(x)**R)**(1 / R))


def _fine_grid(inner: float, outer: float, rings: int, around: int = 720):
    """Midpoint fibres of an annulus: their z [m] and areas [m2]."""
    r = inner + (np.arange(rings) + 0.5) * (outer - inner) / rings
    theta = (np.arange(around) + 0.5) * 2 * math.pi / around
    area = np.outer(r * (outer - inner) / rings * 2 * math.pi / around, np.ones(around))
    return (np.outer(r, np.sin(theta))).ravel(), area.ravel()


def _independent_moment(s: fibre.Section, axial: float, curvature: float) -> float:
    """M [N m] of the section at `curvature` [1/m] under the compression `axial` [N]: the
    axial strain that balances it (Brent), then the moment of every fibre's stress."""
    core_z, core_a = _fine_grid(0.0, s.bar_radius, 160)
    cover_z, cover_a = _fine_grid(s.bar_radius, s.radius, 20)
    bar_z = s.bar_radius * np.sin(np.arange(fibre.BARS) * 2 * math.pi / fibre.BARS)
    bar_a = np.full(fibre.BARS, s.steel_area / fibre.BARS)

    def forces(eps0):
        parts = ((core_z, core_a, lambda e: _concrete(e, s.core)),
                 (cover_z, cover_a, lambda e: _concrete(e, s.cover)),
                 (bar_z, bar_a, lambda e: _steel(e, s.steel)))
        n = m = 0.0
        for z, a, law in parts:
            stress = law(eps0 - curvature * z)
            n += np.sum(stress * a)
            m += np.sum(stress * a * z)
        return n, m
    eps0 = brentq(lambda e: forces(e)[0] + axial, -0.01, 0.01, xtol=1e-14)
    return -forces(eps0)[1]


def _opensees_moments(curvatures: list[float]) -> list[float]:
    """The fibre section's moment [N m] at each curvature [1/m] in turn under the dead
    load, from a zeroLengthSection in displacement control."""
    ops.wipe()
    ops.model("basic", "-ndm", 3, "-ndf", 6)
    fibre.define(PIER, 1, 1, 1e12)
    ops.node(1, 0.0, 0.0, 0.0)
    ops.node(2, 0.0, 0.0, 0.0)
    ops.fix(1, 1, 1, 1, 1, 1, 1)
    ops.fix(2, 0, 1, 1, 1, 0, 1)
    ops.element("zeroLengthSection", 1, 1, 2, 1)
    ops.timeSeries("Constant", 1)
    ops.pattern("Plain", 1, 1)
    ops.load(2, -AXIAL_N, 0.0, 0.0, 0.0, 0.0, 0.0)
    static_analysis(1e-14, 50)
    assert ops.analyze(1) == 0
    ops.loadConst("-time", 0.0)
    ops.timeSeries("Linear", 2)
    ops.pattern("Plain", 2, 2)
    ops.load(2, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    out, at, step = [], 0.0, 2e-5
    for target in curvatures:
        while abs(target - at) > 1e-12:
            h = math.copysign(min(step, abs(target - at)), target - at)
            ops.integrator("DisplacementControl", 2, 5, h)
            assert ops.analyze(1) == 0
            at += h
        out.append(ops.getLoadFactor(2))
    ops.wipe()
    return out


def test_the_fibre_section_is_its_section_analysis():
    """From first yield of the outermost bar to four times past it, and at the largest
    curvature the pier is likely to see: within 0.5 % of the same section integrated on a
    grid twenty times finer (the fibres' discretisation, nothing else: 0.2 % measured)."""
    s = fibre.section(PIER)
    yield_curvature = (s.steel.fy / s.steel.es) / (2 * s.bar_radius)   # a first estimate
    curvatures = [yield_curvature, 2 * yield_curvature, 4 * yield_curvature, 0.02]
    theirs = _opensees_moments(curvatures)
    ours = [_independent_moment(s, AXIAL_N, k) for k in curvatures]
    np.testing.assert_allclose(theirs, ours, rtol=5e-3)
    assert ours[0] < ours[1] < ours[2]


def test_the_uncracked_fibre_section_vibrates_as_the_elastic_pier():
    """Under its dead load, in cycles of a curvature far below cracking, the fibre
    section's stiffness (concrete and bars, on Concrete02's unloading and reloading lines,
    once the first cycle has taken each fibre past its dead-load strain) is the elastic
    pier's E I within the fibres' discretisation (0.5 %; 0.3 % measured):
    the fibre pier differs from the elastic one only by what cracking and yielding do.
    Before its concretes' modulus was calibrated it was 61 % of E I."""
    EI = PIER.pier_modulus * PIER.pier_inertia
    # the first cycle takes each fibre past its dead-load strain once; the next ones cycle
    _, down, up, again = _opensees_moments([1e-5, -1e-5, 1e-5, -1e-5])
    assert (up - down) / 2e-5 == pytest.approx(EI, rel=5e-3)
    assert (up - again) / 2e-5 == pytest.approx(EI, rel=5e-3)
    s = fibre.section(PIER)
    assert s.core.fpc / s.core.epsc0 == pytest.approx(s.cover.fpc / s.cover.epsc0, rel=1e-12)


def test_its_capacity_is_eq_32s_with_the_confinement_it_adds():
    """Eq 32 is the unconfined section's ultimate moment at the code's rectangular block;
    the fibre section's, its confined core and hardening bars included, lies above it by
    less than a fifth (the spiral is assumed, docs/model.md §7)."""
    s = fibre.section(PIER)
    peak = max(_independent_moment(s, AXIAL_N, k) for k in (0.005, 0.01, 0.02, 0.03))
    capacity = moment_capacity(BRIDGE, AXIAL_N)
    assert 1.0 < peak / capacity < 1.2
    assert s.core.fpc < s.cover.fpc < 0                  # the core confined beyond f_c


def test_the_fibre_pier_holds_at_its_capacity_where_the_elastic_one_goes_past_it():
    """T = 0.2 s, V/H = 0.65 (Table 1's, DCR_M about 3 in the elastic model): the fibre
    pier's base moment stays within a few per cent of its section's capacity, the
    elastic pier's goes well past it; the pier top, which the girder and bearing drive,
    moves by little."""
    motion = GroundMotion.harmonic(0.2, t_end=0.4)
    coarse = {"elements_per_span": 10, "pier_elements": 4, "max_step": 5e-4}
    elastic = fem.solve(BRIDGE, motion, **coarse)
    yielding = fem.solve(BRIDGE, motion, pier="fibre", **coarse)
    s = fibre.section(PIER)
    capacity = max(_independent_moment(s, AXIAL_N, k) for k in (0.005, 0.01, 0.02))
    assert elastic.peak("pier_base_moment") > 2 * capacity
    assert yielding.peak("pier_base_moment") < 1.05 * capacity
    assert yielding.peak("pier_top_y") == pytest.approx(elastic.peak("pier_top_y"), rel=0.1)
    assert yielding.meta["options"]["pier"] == "fibre"
