"""The trial space of a multi-span bridge (analytic.trial): the paper's closed-form
modes where the bridge is two equal spans, exact modes of the extreme states, near-exact ones of
the states between, exact statics in every state and a lossless projection."""
import itertools

import numpy as np
import pytest

from analytic import continuous
from analytic import trial as ms


@pytest.fixture
def four(baseline):
    return baseline.replace(span=(25.0, 35.0, 45.0, 30.0), pier_height=(7.0, 12.0, 9.0),
                            bearing_kz=(2.0e9, 3.0e9, 1.5e9), bearing_kh=(6.0e7, 4.0e7, 8.0e7),
                            pier_area=(2.5, 3.1, 2.8))


def _name(engaged):
    opened = [str(j + 1) for j, e in enumerate(engaged) if not e]
    return "contact" if not opened else "open " + ",".join(opened)


@pytest.mark.parametrize("direction", ["horizontal", "vertical"])
def test_two_equal_spans_give_the_two_span_models_ritz_modes(baseline, direction):
    """The paper's bridge in the general model: the modes a uniform motion excites are its
    closed-form ones (Eq 13, 20-25, on the half girder by symmetry), in frequency and
    participation."""
    from closed_form import exact_modes, metric_for
    space = ms.trial_space(baseline, direction, 5)
    metric = metric_for(baseline, direction, 5)
    for state, engaged in (("contact", (True,)), ("separated", (False,))):
        general = ms.state_modes(space, engaged)
        closed = exact_modes(baseline, direction, state, 5, metric)
        excited = np.abs(general.participation) > 1e-6 * np.abs(general.participation).max()
        # the n exact ones (above them the Ritz modes are static corrections)
        assert np.allclose(general.omega[excited][:5], closed.omega[:5], rtol=1e-10, atol=0.0)
        # a participation 1e-3 of the largest is a cancellation: the closed form's
        # quadrature holds it to 1e-10 of the largest
        load = np.abs(metric.rigid_overlap(closed.fields)[:5])
        assert np.allclose(np.abs(general.participation[excited][:5]), load, rtol=1e-8,
                           atol=1e-10 * load.max())


@pytest.mark.parametrize("direction", ["horizontal", "vertical"])
def test_every_states_lowest_modes_are_the_exact_ones(four, direction):
    """All eight states of a four-span bridge: the n = 5 lowest Ritz frequencies within 1e-8
    of the exact ones (analytic.continuous); exact for the extreme states by construction,
    and for the states between because V holds each bearing's pair shape."""
    space = ms.trial_space(four, direction, 5)
    for engaged in itertools.product((True, False), repeat=3):
        exact = continuous.structure(four, direction, _name(engaged) if any(
            not e for e in engaged) else "contact").frequencies(5)
        found = ms.state_modes(space, engaged).omega[:5]
        assert np.allclose(found, exact, rtol=1e-8, atol=0.0), engaged


def test_every_states_static_response_is_exact(four):
    """Under gravity in any state, the modal static solution q = -g Gamma / omega^2 gives
    the exact static bearing forces (continuous.static_nodal in that state)."""
    space = ms.trial_space(four, "vertical", 5)
    for engaged in itertools.product((True, False), repeat=3):
        modes = ms.state_modes(space, engaged)
        q = -four.gravity * modes.participation / modes.omega**2
        girder = continuous.structure(four, "vertical")
        state = continuous.ContinuousGirder(
            girder.EI, girder.m, girder.spans,
            tuple(continuous.Support(s.pier, s.K, e) for s, e in zip(girder.supports, engaged)))
        u = continuous.static_nodal(state, -four.gravity)
        w, _, top, _ = state._dofs()
        deformation = np.array([u[w[j + 1]] - u[top[j]] for j in range(3)])
        assert np.allclose(modes.bearing.T @ q, deformation, rtol=1e-9, atol=1e-15)


def test_the_projection_between_states_is_lossless(four):
    space = ms.trial_space(four, "vertical", 5)
    rng = np.random.default_rng(7)
    a = ms.state_modes(space, (True, True, True))
    b = ms.state_modes(space, (True, False, True))
    q = rng.standard_normal(a.omega.size)
    there = ms.project(a, b, q)
    field, same = a.functions.combine(q[:, None]), b.functions.combine(there[:, None])
    # the trial functions are nearly dependent (T's entries are large): the field agrees to
    # what combining them loses, the coordinates to round-off
    assert np.allclose(field.values, same.values, rtol=0.0, atol=1e-9 * np.abs(field.values).max())
    assert np.allclose(field.bearing, same.bearing, rtol=0.0,
                       atol=1e-9 * np.abs(field.bearing).max())
    assert np.allclose(ms.project(b, a, there), q, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("direction", ["horizontal", "vertical"])
def test_forty_modes_per_state_hold_their_relations(direction):
    """The three-span example at 40 modes per state: the stiffness built from each
    function's relation is symmetric to round-off (it was 1.4e-3 while a phantom frequency
    at the end spans' clamped one stood in for a mode of the whole), and the Ritz modes of
    the contact state are its exact ones."""
    from bridge import read_bridge
    bridge = read_bridge("examples/three-span.toml")
    space = ms.trial_space(bridge, direction, 40)
    rows = space.relation_rows(space.stiffness)
    assert np.max(np.abs(rows - rows.T)) < 1e-10 * np.max(np.abs(rows))
    exact = continuous.structure(bridge, direction).frequencies(40)
    assert ms.state_modes(space, (True, True)).omega[:40] == pytest.approx(exact, rel=1e-8)
