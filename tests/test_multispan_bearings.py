"""The two-span model's bearing options on a three-span bridge: the dashpot in both solvers
(each bearing's c_h = 2 zeta K_h / omega_1, projected on the modes analytically, a viscous
spring in OpenSees) and OpenSees' friction bearing against its switched one, agreeing as
they do on two spans (tests/test_fem_friction.py, tests/test_fem_switching.py)."""
import numpy as np
import pytest

import analytic
import fem
from analytic.horizontal import bearing_dashpots
from bridge import Bridge, GroundMotion
from compare.run.cases import Case, run_all

THREE = Bridge.baseline().replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                                  cap_mass=(3.0e5, 5.0e5))


@pytest.fixture(scope="module")
def dashpot():
    motion = GroundMotion.harmonic(0.2, vh=1.0, t_end=0.8)
    return analytic.solve(THREE, motion, damping="dashpot"), \
        fem.solve(THREE, motion, damping="dashpot")


def test_the_dashpots_are_the_two_span_definition_bearing_by_bearing():
    """c_h,j = 2 zeta K_h,j / omega_1 with omega_1 the first excited horizontal frequency:
    on the paper's two spans its closed form (omega_1 the first root of Eq 13) to
    round-off."""
    from closed_form import contact_frequencies, members
    two = Bridge.baseline()
    girder, pier, K = members(two, "horizontal")
    closed = 2.0 * two.bearing_damping_ratio * two.pier(1).bearing_kh / contact_frequencies(
        girder, pier, K, 1)[0]
    assert bearing_dashpots(two)[0] == pytest.approx(closed, rel=1e-12)
    three = bearing_dashpots(THREE)
    assert three.shape == (2,) and np.all(three > 0.0)
    assert three[0] == pytest.approx(three[1], rel=1e-12)        # the same K_h at both


def test_both_solvers_agree_with_the_dashpot(dashpot):
    """The pier tops within 0.1 %, the bearings and contact forces within 1 %, the bearing
    force within 2 % (a dashpot's force follows the deformation rate, spiky at landings;
    modal damping on this bridge: 1.7 %), the separations one to one within 1 ms: as the
    two-span model's dashpot and this bridge's modal damping agree."""
    an, fe = dashpot
    assert an.meta["bearing_dashpot_N_s_per_m"] == pytest.approx(
        fe.meta["bearing_dashpot_N_s_per_m"], rel=2e-3)       # each solver's own omega_1
    for j in (1, 2):
        assert fe.peak(f"pier_top_y_{j}") == pytest.approx(an.peak(f"pier_top_y_{j}"), rel=1e-3)
        for q in ("bearing_y", "contact_force"):
            assert fe.peak(f"{q}_{j}") == pytest.approx(an.peak(f"{q}_{j}"), rel=1e-2), (q, j)
        assert fe.peak(f"bearing_force_y_{j}") == pytest.approx(
            an.peak(f"bearing_force_y_{j}"), rel=2e-2)
        a = [e.time for e in an.events if e.support == j and e.kind == "separation"]
        f = [e.time for e in fe.events if e.support == j and e.kind == "separation"]
        assert len(a) >= 2 and np.max(np.abs(np.array(a[:2]) - f[:2])) <= 1e-3


def test_the_dashpot_damps_an_engaged_bearing_only(dashpot):
    """Its force is the spring's plus c_h times the deformation rate while engaged, none
    while the bearing is lifted."""
    an, _ = dashpot
    for j in (1, 2):
        lifted = an.frame[f"coupling_{j}"] == "decoupled"
        assert lifted.any()
        assert np.all(an.frame[f"bearing_force_y_{j}"][lifted] == 0.0)


@pytest.fixture(scope="module")
def friction():
    # undamped and short (the first separations at 0.154 s) to keep Newton stepping cheap
    motion = GroundMotion.harmonic(0.2, vh=1.0, t_end=0.45)
    opts = dict(damping="none", dt=0.001)
    return tuple(run_all([Case(THREE, motion, "opensees", {**opts, "bearing": kind})
                          for kind in ("friction", "switched")], progress=False))


def test_each_friction_bearing_separates_when_its_switched_one_does(friction):
    found, switched = friction
    h = found.meta["stepping"]["analysis_step_s"]
    for j in (1, 2):
        a = [e.time for e in found.events if e.support == j and e.kind == "separation"]
        b = [e.time for e in switched.events if e.support == j and e.kind == "separation"]
        assert len(a) == len(b) >= 2
        assert np.max(np.abs(np.array(a) - b)) <= h + 1e-12


def test_a_lifted_friction_bearing_carries_nothing_and_agrees_in_contact(friction):
    """1 % before the first separation: different physics (the slider slips as the normal
    force falls); measured 0.05 %."""
    found, switched = friction
    for j in (1, 2):
        lifted = found.frame[f"state_{j}"] == "separated"
        assert lifted.any()
        assert np.all(found.frame[f"contact_force_{j}"][lifted] == 0.0)
        assert np.all(np.abs(found.frame[f"bearing_force_y_{j}"][lifted]) <= 1e-3)
        before = found.frame.index < switched.first_event("separation") - 0.01
        for col in ("pier_top_y", "girder_y", "contact_force"):
            a, b = found.frame[f"{col}_{j}"][before], switched.frame[f"{col}_{j}"][before]
            assert np.max(np.abs(a - b)) <= 1e-2 * np.max(np.abs(b)), (col, j)


def test_friction_is_refused_on_abutment_bearings():
    on_bearings = THREE.replace(abutment_bearing_kh=2e9, abutment_bearing_kz=2e9)
    with pytest.raises(ValueError, match="abutment bearings .* are switched springs"):
        fem.solve(on_bearings, GroundMotion.harmonic(0.2, t_end=0.1), bearing="friction")
