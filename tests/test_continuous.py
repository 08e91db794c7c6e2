"""Exact frequencies of a continuous girder over N spans (analytic.continuous): the
Wittrick-Williams count against closed forms, the paper's two-span closed forms (tests/closed_form.py) and a
brute-force finite-element mesh (tests/beam_fe.py)."""
import itertools
import math

import numpy as np
import pytest

from analytic.continuous import (Abutment, ContinuousGirder, Support, _clamped_roots,
                                 _propped_roots, pier_stiffness, span_stiffness)
from analytic.members import PierBar, PierBending
from closed_form import contact_frequencies, members

from beam_fe import frequencies as mesh_frequencies

EI, M = 3.0e11, 2.4e4            # a girder [N m2], [kg/m]
A = math.sqrt(EI / M)


def bending(H, Ma=4.0e5):
    return PierBending(1.2e11, 3.0e4, H, Ma)


def bar(H, Ma=4.0e5):
    return PierBar(4.0e11, 3.0e4, H, Ma)


def test_a_span_tends_to_the_static_beam_and_is_symmetric():
    L = 30.0
    K, j0 = span_stiffness(EI, M, L, 1e-4)
    static = EI / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L],
                                   [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]])
    assert np.allclose(K, static, rtol=1e-9) and j0 == 0
    for omega in (5.0, 80.0, 900.0, 2.0e4):
        K, _ = span_stiffness(EI, M, L, omega)
        assert np.allclose(K, K.T, rtol=1e-14, atol=0.0)
    # the piers likewise: 3 EI / H^3 and EA / H at rest
    assert pier_stiffness(bending(9.0), 1e-4)[0] == pytest.approx(3 * 1.2e11 / 9.0**3, rel=1e-9)
    assert pier_stiffness(bar(9.0), 1e-4)[0] == pytest.approx(4.0e11 / 9.0, rel=1e-9)


def test_the_members_counts_are_their_held_frequencies():
    """J0 of a span is its clamped-clamped count, of a pier its count with the top held."""
    L, H = 30.0, 9.0
    clamped = (np.array(_clamped_roots(4)) / L)**2 * A
    for j, w in enumerate(clamped):
        assert span_stiffness(EI, M, L, w * (1 - 1e-9))[1] == j
        assert span_stiffness(EI, M, L, w * (1 + 1e-9))[1] == j + 1
    pier = bending(H)
    propped = (np.array(_propped_roots(3)) / H)**2 * math.sqrt(pier.EI / pier.m)
    assert [pier_stiffness(pier, w * (1 + 1e-9))[1] for w in propped] == [1, 2, 3]
    column = bar(H)
    fixed = np.arange(1, 4) * math.pi / H * math.sqrt(column.EA / column.m)
    assert [pier_stiffness(column, w * (1 + 1e-9))[1] for w in fixed] == [1, 2, 3]


@pytest.mark.parametrize("direction", ["horizontal", "vertical"])
def test_two_equal_spans_give_the_two_span_models_modes_and_the_antisymmetric_ones(
        baseline, direction):
    """In contact: the symmetric roots of Eq 13 (tests/closed_form.py) and the antisymmetric
    modes, in which the pier stands still: each span simply supported. Separated: the
    girder simply supported over 2L and the pier with its cap alone."""
    girder, pier, K = members(baseline, direction)
    L, a = girder.L, math.sqrt(girder.EI / girder.m)
    contact = ContinuousGirder(girder.EI, girder.m, (L, L), (Support(pier, K),))
    expected = np.sort(np.concatenate([contact_frequencies(girder, pier, K, 16),
                                       (np.arange(1, 16) * math.pi / L)**2 * a]))[:20]
    assert np.allclose(contact.frequencies(20), expected, rtol=1e-13, atol=0.0)
    open_ = ContinuousGirder(girder.EI, girder.m, (L, L), (Support(pier, K, engaged=False),))
    expected = np.sort(np.concatenate([(np.arange(1, 16) * math.pi / (2 * L))**2 * a,
                                       pier.frequencies(8)]))[:14]
    # every other girder frequency lies within 1e-7 (and less, mode by mode) of a span's
    # clamped one, where the span's terms are large: the count resolves those roots to
    # about 1e-9 (see the module's docstring)
    assert np.allclose(open_.frequencies(14), expected, rtol=5e-9, atol=0.0)


def test_rigid_supports_give_the_continuous_beam():
    """Two equal spans on a rigid middle support: each span simply supported
    (antisymmetric) or clamped-pinned (symmetric) (e.g. Blevins, Table 8-1)."""
    L = 25.0
    beam = ContinuousGirder(EI, M, (L, L), (Support(None),))
    expected = np.sort(np.concatenate([(np.arange(1, 8) * math.pi / L)**2 * A,
                                       (np.array(_propped_roots(7)) / L)**2 * A]))[:12]
    assert np.allclose(beam.frequencies(12), expected, rtol=1e-12, atol=0.0)


def test_every_bearing_open_leaves_the_girder_and_each_pier_alone():
    """Three unequal spans, every bearing open: the girder simply supported over the total
    length, and each pier (different heights) with its cap mass, each frequency once."""
    spans, heights = (30.0, 40.0, 30.0), (8.0, 11.0)
    for pier in (bending, bar):
        piers = [pier(h) for h in heights]
        girder = ContinuousGirder(EI, M, spans, [Support(p, 1e9, engaged=False) for p in piers])
        expected = np.sort(np.concatenate(
            [(np.arange(1, 13) * math.pi / sum(spans))**2 * A,
             *[p.frequencies(6) for p in piers]]))[:14]
        assert np.allclose(girder.frequencies(14), expected, rtol=5e-9, atol=0.0)


def test_a_girder_on_open_abutment_bearings_too_is_free_free():
    """Every bearing open, abutments on bearings: two rigid-body modes (returned as 0), then
    the free-free beam over the total length (cos x cosh x = 1) and the piers."""
    spans = (30.0, 40.0, 30.0)
    piers = [bending(8.0), bending(11.0)]
    girder = ContinuousGirder(EI, M, spans, [Support(p, 1e9, engaged=False) for p in piers],
                              (Abutment(1e9, engaged=False), Abutment(1e9, engaged=False)))
    expected = np.sort(np.concatenate([(np.array(_clamped_roots(8)) / sum(spans))**2 * A,
                                       *[p.frequencies(4) for p in piers]]))[:8]
    found = girder.frequencies(10)
    assert list(found[:2]) == [0.0, 0.0]
    assert np.allclose(found[2:], expected, rtol=5e-9, atol=0.0)


def test_identical_piers_apart_give_each_frequency_twice():
    girder = ContinuousGirder(EI, M, (30.0, 30.0, 30.0),
                              [Support(bending(9.0), 1e9, engaged=False)] * 2)
    pier = bending(9.0).frequencies(2)
    found = girder.frequencies(16)
    for w in pier:
        assert np.sum(np.isclose(found, w, rtol=1e-10)) == 2


CASES = {
    "three spans in contact, horizontal": ContinuousGirder(
        EI, M, (30.0, 40.0, 30.0), [Support(bending(8.0), 2.0e8), Support(bending(11.0), 5.0e8)]),
    "three spans in contact, vertical": ContinuousGirder(
        EI, M, (30.0, 40.0, 30.0), [Support(bar(8.0), 6.0e9), Support(bar(11.0), 3.0e9)]),
    "four spans, one bearing open, abutment bearings": ContinuousGirder(
        EI, M, (25.0, 35.0, 45.0, 30.0),
        [Support(bending(7.0), 3.0e8), Support(bending(12.0), 3.0e8, engaged=False),
         Support(bending(9.0, 8.0e5), 1.0e8)], (Abutment(2.0e8), Abutment(5.0e8))),
    "four spans, vertical, a rigid support": ContinuousGirder(
        EI, M, (25.0, 35.0, 45.0, 30.0),
        [Support(bar(7.0), 4.0e9), Support(None), Support(bar(9.0), 4.0e9, engaged=False)]),
}


@pytest.mark.parametrize("name", CASES)
def test_unequal_spans_agree_with_a_mesh_and_its_count(name):
    """The mesh's frequencies converge to the exact ones from above at the elements' order
    (h^4 for beams, h^2 for bars: a halved mesh a fourth of the error or less), and the count
    below omega equals the mesh's between its frequencies: no mode missed or doubled."""
    structure = CASES[name]
    exact = structure.frequencies(12)
    bars = 10 if isinstance(next(s.pier for s in structure.supports if s.pier), PierBar) else 1
    coarse = mesh_frequencies(structure, 12, per_span=20, per_pier=20 * bars)
    fine = mesh_frequencies(structure, 12, per_span=40, per_pier=40 * bars)
    assert np.all(exact <= fine * (1 + 1e-10)) and np.all(fine <= coarse * (1 + 1e-10))
    assert np.allclose(exact, fine, rtol=2e-5, atol=0.0)
    assert np.all(fine - exact <= 0.3 * (coarse - exact) + 1e-10 * exact)
    for j, (a, b) in enumerate(zip(fine[:-1], fine[1:]), start=1):
        if b - a > 1e-4 * b:
            assert structure.count(0.5 * (a + b)) == j


def test_a_structure_is_checked_on_construction():
    with pytest.raises(ValueError, match="3 spans need 2 interior supports"):
        ContinuousGirder(EI, M, (30.0, 40.0, 30.0), [Support(None)])
    with pytest.raises(ValueError, match="spans must be lengths > 0"):
        ContinuousGirder(EI, M, (30.0, -1.0), [Support(None)])
    with pytest.raises(ValueError, match="Support.K"):
        Support(bending(8.0), 0.0)
    with pytest.raises(ValueError, match="Abutment.K"):
        Abutment(-1.0)
    with pytest.raises(ValueError, match="integer >= 1"):
        ContinuousGirder(EI, M, (30.0, 30.0), [Support(None)]).frequencies(0)


def test_the_modes_effective_masses_sum_to_the_total_mass(baseline):
    """sum Gamma_k^2 / m_k over the modes tends to the total mass from below: the girder,
    both piers and their caps (three unequal spans)."""
    from analytic.continuous import excited_modes, structure
    bridge = baseline.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                              cap_mass=(3.0e5, 5.0e5))
    for direction in ("horizontal", "vertical"):
        _, gamma = excited_modes(structure(bridge, direction), 40)
        assert 0.98 * bridge.total_mass < np.sum(gamma**2) < bridge.total_mass * (1 + 1e-9)


def test_a_state_names_its_open_bearings(baseline):
    from analytic.continuous import structure
    four = baseline.replace(span=(30.0, 40.0, 40.0, 30.0))
    assert four.open_supports("contact") == frozenset()
    assert four.open_supports("separated") == {1, 2, 3}
    assert four.open_supports("open 1,3") == {1, 3}
    bridge = baseline.replace(span=(30.0, 40.0, 30.0))
    assert [s.engaged for s in structure(bridge, "vertical", "open 2").supports] == [True, False]
    for bad in ("open", "open 4", "open x", "lifted"):
        with pytest.raises(ValueError, match="'open J"):
            four.open_supports(bad)


def test_a_count_landing_on_a_members_held_frequency_finds_no_phantom():
    """30 + 40 + 30 m: the end spans' clamped frequency is 196 times the bisection's
    starting scale, a dyadic midpoint it lands on exactly, where the matrix's entries are
    infinite and its inertia round-off. Read there, J counted a phantom frequency at the pole
    in place of the structure's own one just above it; the frequencies now move smoothly
    with the spans (a 1e-9 change of every span moves each by about 2e-9) and every mode is
    mass-orthogonal to the others."""
    supports = (Support(bar(8.0), 2e9), Support(bar(11.0), 2e9))
    girder = ContinuousGirder(EI, M, (30.0, 40.0, 30.0), supports)
    pole = (_clamped_roots(10)[-1] / 30.0)**2 * A            # both end spans clamped
    assert girder.count(pole) == girder.count(pole * (1 - 1e-12))
    exact = girder.frequencies(60)
    nudged = ContinuousGirder(EI, M, tuple(L * (1 + 1e-9) for L in girder.spans),
                              supports).frequencies(60)
    assert np.max(np.abs(nudged / exact - 1)) < 1e-8
    near = [w for w in exact if abs(w / pole - 1) < 0.05]
    assert len(near) >= 2
    vectors = [girder.mode_vectors(w)[:, 0] for w in near]
    for (a, va), (b, vb) in itertools.combinations(zip(near, vectors), 2):
        mass = math.sqrt(_overlap_pair(girder, a, va, a, va)
                         * _overlap_pair(girder, b, vb, b, vb))
        assert abs(_overlap_pair(girder, a, va, b, vb)) < 1e-9 * mass


def _overlap_pair(girder, a, va, b, vb) -> float:
    """m(phi_a, phi_b) [kg m2] of two modes at their own frequencies a, b [rad/s], on one
    grid fine enough for both."""
    from analytic.trial import Grid, mode_functions
    grid = Grid.of(girder, 1.5 * max(a, b))
    fa, fb = mode_functions(girder, grid, a, va), mode_functions(girder, grid, b, vb)
    return float(grid.gram(fa, fb)[0, 0])


@pytest.mark.parametrize("spans, heights", [
    ((40.0, 40.0), (8.0,)), ((30.0, 40.0, 30.0), (8.0, 11.0)),
    ((35.0, 45.0, 35.0, 35.0), (9.0, 9.0, 12.0)), ((27.3, 27.3), (13.9,))])
def test_the_separated_states_closed_forms_are_its_searched_modes(spans, heights):
    """With every bearing open on pinned abutments the members decouple: the periods
    come from the girder's and the piers' closed forms, equal to the whole structure's
    Wittrick-Williams search and its excitation test (equal piers' shared frequency one
    eigenspace) within 1e-12 over the five lowest, which the output step is made of
    (higher up the search drifts from the exact (j pi / L)^2 sqrt(EI / m) of the girder: by
    1.5e-10 at 1241 rad/s on 27.3 m spans, its members' dynamic stiffness ill-conditioned
    there)."""
    from analytic.continuous import excited_modes, periods, structure
    from bridge import Bridge
    bridge = Bridge.baseline().replace(span=spans, pier_height=heights)
    for direction in ("horizontal", "vertical"):
        omega, _ = excited_modes(structure(bridge, direction, "separated"), 5)
        assert periods(bridge, direction, "separated", 5) == pytest.approx(
            2.0 * math.pi / omega, rel=1e-12)


def test_the_frequencies_do_not_depend_on_what_was_asked_before():
    """A bracket a few ulp wide closes on whichever end the points evaluated before give,
    and a bouncing girder amplifies that ulp to 1e-5 of a contact force: the search finds
    its frequencies in blocks, so 5 then 40 frequencies, 9 then 23 then 40, and 40 at once
    are the same to the last bit."""
    from analytic.search import Search
    girder = ContinuousGirder(EI, M, (40.0, 40.0), (Support(bending(8.0), 2.0e9),))
    at_once = Search(girder, 4e-16).lowest(40)
    for steps in ((5, 40), (9, 23, 40)):
        search = Search(girder, 4e-16)
        for n in steps:
            found = search.lowest(n)
        assert np.array_equal(found, at_once)
