"""Exact modes: closed forms, the boundary-value problem behind Eq 9-13, limits, orthonormality.

References: simply supported beam omega_j = (j pi / l)^2 sqrt(EI/m); cantilever roots of
1 + cos b cosh b = 0 (b = 1.8751040687, 4.6940911330, 7.8547574382, Blevins, Formulas for
Natural Frequency and Mode Shape, Table 8-1); cantilever with tip mass and bar with tip mass
from their textbook frequency equations, solved here by a plain scan independent of the
bracketing used in the code.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import analytic
from closed_form import STATES, exact_modes, members, metric_for


def scan_roots(f, lo, hi, count, steps=200000):
    x = np.linspace(lo, hi, steps)
    v = np.array([f(t) for t in x])
    idx = np.nonzero(np.sign(v[:-1]) != np.sign(v[1:]))[0]
    return np.array([brentq(f, x[i], x[i + 1], xtol=1e-15) for i in idx[:count]])


def test_separated_girder_is_simply_supported_over_2L(baseline):
    b = baseline
    a = math.sqrt(b.girder_modulus * b.girder_inertia_transverse / b.girder_mass_per_length)
    girder_periods = [2 * math.pi / (((2 * j - 1) * math.pi / (2 * b.span[0])) ** 2 * a)
                      for j in (1, 2, 3)]
    got = analytic.periods(b, "horizontal", "separated", 10)
    for T in girder_periods:
        assert np.min(np.abs(got / T - 1)) < 1e-8


def test_cantilever_without_tip_mass_matches_textbook_roots(baseline):
    b = baseline.replace(cap_mass=0.0)
    _, pier, _ = members(b, "horizontal")
    c1 = math.sqrt(pier.EI / pier.m)
    for beta, omega in zip((1.8751040687, 4.6940911330, 7.8547574382), pier.frequencies(3)):
        assert omega == pytest.approx((beta / b.pier(1).pier_height) ** 2 * c1, rel=1e-8)


def test_cantilever_with_tip_mass_solves_its_frequency_equation(baseline):
    _, pier, _ = members(baseline, "horizontal")
    ratio = pier.Ma / (pier.m * pier.H)
    eq = lambda x: (1 + math.cos(x) * math.cosh(x)
                    + ratio * x * (math.cos(x) * math.sinh(x) - math.sin(x) * math.cosh(x)))
    roots = scan_roots(eq, 1e-6, 20.0, 5)
    c1 = math.sqrt(pier.EI / pier.m)
    np.testing.assert_allclose(pier.frequencies(5), (roots / pier.H) ** 2 * c1, rtol=1e-8)


def test_bar_with_tip_mass_solves_its_frequency_equation(baseline):
    _, bar, _ = members(baseline, "vertical")
    ratio = bar.m * bar.H / bar.Ma
    roots = scan_roots(lambda x: x * math.tan(x) - ratio if abs(math.cos(x)) > 1e-9 else 1.0,
                       1e-6, 14.0, 8)
    roots = np.array([r for r in roots if abs(r * math.tan(r) - ratio) < 1e-6])[:4]
    c = math.sqrt(bar.EA / bar.m)
    np.testing.assert_allclose(bar.frequencies(4), roots / bar.H * c, rtol=1e-8)


def bvp_matrix(bridge, omega):
    """Eq 9-11 made consistent: half girder [0, L] (symmetric) and pier, 8 x 8."""
    girder, pier, K = members(bridge, "horizontal")
    kb, kc = float(girder.wavenumber(omega)), float(pier.wavenumber(omega))
    L, H, EIb, EIc, Ma = girder.L, pier.H, girder.EI, pier.EI, pier.Ma

    def basis(k, x, d):   # d-th derivative of [sin, cos, sinh, cosh](k x)
        s, c, S, C = math.sin(k * x), math.cos(k * x), math.sinh(k * x), math.cosh(k * x)
        table = [[s, c, S, C], [c, -s, C, S], [-s, -c, S, C], [-c, s, C, S]]
        return np.array(table[d]) * k**d

    z = np.zeros(4)
    rows = [np.r_[basis(kb, L, 0), z], np.r_[basis(kb, L, 2), z], np.r_[basis(kb, 0, 1), z],
            # 2 EI_b phi'''(0) = K (psi(H) - phi(0)): the bearing force on the girder
            np.r_[2 * EIb * basis(kb, 0, 3) + K * basis(kb, 0, 0), -K * basis(kc, H, 0)],
            np.r_[z, basis(kc, 0, 0)], np.r_[z, basis(kc, 0, 1)], np.r_[z, basis(kc, H, 2)],
            # tip: -omega^2 Ma psi(H) - EI_c psi'''(H) = -K (psi(H) - phi(0))
            np.r_[-K * basis(kb, 0, 0), (K - omega**2 * Ma) * basis(kc, H, 0)
                  - EIc * basis(kc, H, 3)]]
    A = np.array(rows)
    A = A / np.linalg.norm(A, axis=1)[:, None]   # rows mix O(1) and O(K) entries
    return A / np.linalg.norm(A, axis=0)


def test_contact_roots_make_the_boundary_value_problem_singular(baseline):
    for omega in 2 * math.pi / analytic.periods(baseline, "horizontal", "contact", 4):
        at_root = np.linalg.svd(bvp_matrix(baseline, omega), compute_uv=False)
        nearby = np.linalg.svd(bvp_matrix(baseline, omega * 1.001), compute_uv=False)
        assert at_root[-1] / at_root[0] < 1e-9
        assert nearby[-1] / nearby[0] > 1e3 * at_root[-1] / at_root[0]


@pytest.mark.parametrize("direction", ["horizontal", "vertical"])
def test_soft_bearing_limit_gives_separated_modes(baseline, direction):
    soft = baseline.replace(bearing_kh=1e-2, bearing_kz=1e-2)
    np.testing.assert_allclose(analytic.periods(soft, direction, "contact", 5),
                               analytic.periods(soft, direction, "separated", 5), rtol=1e-8)


def test_stiff_bearing_limit_ties_girder_to_pier(baseline):
    """K_h -> infinity: girder and pier top move together (alpha_g + alpha_p = 0)."""
    girder, pier, _ = members(baseline, "horizontal")
    stiff = baseline.replace(bearing_kh=1e16)
    for omega in 2 * math.pi / analytic.periods(stiff, "horizontal", "contact", 3):
        tied = brentq(lambda w: girder.receptance(w) + pier.receptance(w),
                      omega * (1 - 1e-4), omega * (1 + 1e-4), xtol=1e-14)
        assert omega == pytest.approx(tied, rel=1e-7)


@pytest.mark.parametrize("direction", ["horizontal", "vertical"])
@pytest.mark.parametrize("state", STATES)
@pytest.mark.parametrize("n", [5, 20])
def test_modes_are_mass_orthonormal(baseline, direction, state, n):
    metric = metric_for(baseline, direction, n)
    modes = exact_modes(baseline, direction, state, n, metric)
    gram = metric.gram(modes.fields, modes.fields)
    np.testing.assert_allclose(gram, np.eye(gram.shape[0]), atol=1e-11)


def test_design_assumptions_hold(baseline):
    """docs/model.md §2: I_bz gives T_1v ~ 0.23 s (the paper's T_1v, printed to two digits, so
    +-0.005 s); H gives a first horizontal period near Fig 7's 0.3 s peak (read off a figure
    sampled every 0.025 s, so +-0.03 s). The values themselves are pinned to 1e-6 below: a
    change there moves every result of the workbench."""
    T1v = analytic.periods(baseline, "vertical", "contact", 1)[0]
    T1h = analytic.periods(baseline, "horizontal", "contact", 1)[0]
    assert T1v == pytest.approx(0.23, abs=0.005)
    assert T1h == pytest.approx(0.30, abs=0.03)
    assert (T1v, T1h) == (pytest.approx(0.2300344, rel=1e-6), pytest.approx(0.3270478, rel=1e-6))


def test_bad_arguments_are_named(baseline):
    with pytest.raises(ValueError, match="direction"):
        analytic.periods(baseline, "sideways", "contact")
    with pytest.raises(ValueError, match="state"):
        analytic.periods(baseline, "horizontal", "flying")
    with pytest.raises(ValueError, match="number of modes"):
        analytic.periods(baseline, "horizontal", "contact", 0)
