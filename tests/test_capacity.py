"""Capacities and demand-capacity ratios: Eq 32 by hand, its pure-concrete limit,
Eq 37 by hand, and the dead load both capacities and solvers start from."""
import math

import numpy as np
import pytest

import analytic
from bridge import GroundMotion
from bridge.capacity import (circular_section_capacity, moment_capacity, pier_axial_load,
                             shear_key_capacity, static_bearing_force)


def test_gb50010_circular_section_by_hand():
    """A worked example of Eq 32 (GB 50010-2010 Eq 6.2.7) chosen so alpha = 1/2.

    r = 1 m, A = pi m2, f_c = 10 MPa, f_y A_s = 4 MN (A_s = 0.01 m2 at 400 MPa), r_s = 0.9 m.
    alpha = 1/2 gives alpha_t = 1.25 - 2 * 0.5 = 0.25 and sin(2 pi alpha) = 0, so
      N   = 0.5 * 10e6 * pi * (1 - 0) + (0.5 - 0.25) * 4e6       = 15.70796 + 1.0 = 16.70796 MN
      M_u = 2/3 * 10e6 * pi * 1 * sin^3(pi/2) / pi                 = 6.66667 MN m
          + 4e6 * 0.9 * (sin(pi/2) + sin(pi/4)) / pi = 3.6e6 * 1.707107 / pi = 1.956200 MN m
          = 8.622867 MN m
    Given that N the implementation must recover alpha = 1/2 and that M_u.
    """
    N = 0.5 * 10e6 * math.pi + 0.25 * 4e6
    M_u, alpha = circular_section_capacity(N, 10e6, math.pi, 400e6, 0.01, 0.9)
    assert alpha == pytest.approx(0.5, abs=1e-12)
    assert M_u == pytest.approx(6.666667e6 + 1.956200e6, rel=1e-6)


@pytest.mark.parametrize("ratio", [0.05, 0.2, 0.4, 0.7])
def test_pure_concrete_limit_is_the_stress_block_on_a_circle(ratio):
    """Without steel Eq 32 is the uniform f_c block over a circular segment: integrate it."""
    r, fc = 0.992, 14.3e6
    A = math.pi * r**2
    N = ratio * fc * A
    M_u, alpha = circular_section_capacity(N, fc, A, 360e6, 0.0, 0.9)
    # the block covers y > c, y the distance from the centre line; solve c from N numerically
    y = np.linspace(-r, r, 200_001)
    width = 2.0 * np.sqrt(np.clip(r**2 - y**2, 0.0, None))
    force = fc * np.cumsum((width * (y[1] - y[0]))[::-1])[::-1]       # block from y up to r
    i = np.searchsorted(-force, -N)
    moment = fc * np.sum((width * y)[i:]) * (y[1] - y[0])
    assert M_u == pytest.approx(moment, rel=1e-4)
    assert math.cos(math.pi * alpha) * r == pytest.approx(y[i], abs=1e-4)


def test_axial_load_beyond_the_squash_load_is_refused():
    with pytest.raises(ValueError, match="squash load"):
        circular_section_capacity(1e9, 14.3e6, 3.09, 360e6, 0.03, 0.9)


def test_shear_key_capacity_by_hand(baseline):
    """Eq 37: 1.4 * (3.77e-3 * 360e6 + 2.51e-3 * 360e6) = 1.4 * 2.2608e6 = 3.16512 MN."""
    assert shear_key_capacity(baseline.pier(1)) == pytest.approx(3.16512e6, rel=1e-12)


def test_baseline_capacities_and_the_paper(baseline):
    """M_u at the static axial load. The paper's pair (8.38 MN m at DCR 1.73) implies
    4.84 MN m; the code-typical assumed section gives more (reported, not tuned)."""
    assert pier_axial_load(baseline) == pytest.approx(
        static_bearing_force(baseline) + 9.81 * (2e5 + 2600 * 3.09 * 6.0))
    # docs/model.md's and the report's 13.7 MN m (Eq 32 at the static axial load, checked by hand
    # above on a simpler section): pinned, since every DCR_M scales with it
    assert moment_capacity(baseline) == pytest.approx(13.738236e6, rel=1e-6)


def test_static_bearing_force_matches_the_analytic_static_solution(baseline):
    resp = analytic.solve(baseline, GroundMotion.harmonic(0.1, vh=0.0, t_end=0.05))
    assert resp.meta_at("static_contact_force_N") == pytest.approx(
        static_bearing_force(baseline), rel=1e-10)
    paper = baseline.replace(bearing_kz=2e6)
    resp = analytic.solve(paper, GroundMotion.harmonic(0.1, vh=0.0, t_end=0.05))
    assert resp.meta_at("static_contact_force_N") == pytest.approx(
        static_bearing_force(paper), rel=1e-10)


def test_dcr_columns_are_the_demands_over_the_capacities(baseline):
    resp = analytic.solve(baseline, GroundMotion.harmonic(0.3), shear_keys=True)
    frame, meta = resp.frame, resp.meta
    np.testing.assert_allclose(frame.dcr_moment,
                               frame.pier_base_moment.abs() / meta["moment_capacity_N_m"][0])
    np.testing.assert_allclose(frame.dcr_shear_key,
                               frame.shear_key_force.abs() / meta["shear_key_capacity_N"][0])
    assert frame.dcr_shear_key.max() > 1.0          # T = 0.3 s collides hard (12 MN)


def test_capacity_follows_the_axial_load(baseline):
    """Eq 32 with N(t): M_u drops while the girder lifts (N = 0) and rises under a landing;
    at the static contact force it is the static M_u."""
    from bridge.capacity import moment_capacity_history
    n0 = static_bearing_force(baseline)
    m = moment_capacity_history(baseline.pier(1), baseline.gravity,
                                np.array([0.0, n0, 3 * n0, 1e9]))
    assert m[0] < m[1] < m[2] and m[3] == 0.0          # beyond the squash load: nothing left
    assert m[1] == pytest.approx(moment_capacity(baseline), rel=1e-4)   # the table's interpolation
    resp = analytic.solve(baseline, GroundMotion.harmonic(0.2))
    lifted = resp.frame.state == "separated"
    ratio = resp.frame.dcr_moment_axial / resp.frame.dcr_moment
    assert (ratio[lifted] > 1.0).all()
