"""The shared trial space of `analytic.basis` (the project's main departure from the paper's
Eq 27-28): each state's exact modes come out unchanged, and the projection is lossless."""
import numpy as np
import pytest

import analytic
from analytic.basis import coupled_modes, project, state_modes, trial_space

DIRECTIONS = ("horizontal", "vertical")


@pytest.mark.parametrize("direction", DIRECTIONS)
@pytest.mark.parametrize("state", ("contact", "separated"))
def test_the_lowest_ritz_modes_are_the_exact_ones(baseline, direction, state):
    ritz = state_modes(baseline, direction, state, 5)
    exact = analytic.periods(baseline, direction, state, 5)
    # the uniform-motion (symmetric) modes among the Ritz modes
    periods = 2 * np.pi / ritz.omega
    for T in exact:
        assert np.min(np.abs(periods / T - 1.0)) < 1e-9


@pytest.mark.parametrize("direction", DIRECTIONS)
def test_projection_round_trip_is_the_identity(baseline, direction):
    space = trial_space(baseline, direction, 5)
    contact = state_modes(baseline, direction, "contact", 5)
    separated = state_modes(baseline, direction, "separated", 5)
    q = np.random.default_rng(1).normal(size=contact.omega.size)
    back = project(space, separated, contact, project(space, contact, separated, q))
    np.testing.assert_allclose(back, q, rtol=0, atol=1e-12 * np.abs(q).max())


@pytest.mark.parametrize("direction", DIRECTIONS)
def test_projection_keeps_the_field_everywhere_it_is_sampled(baseline, direction):
    """Eq 27: the displacement field is the same before and after a switch (the paper's
    5-mode projection loses part of it; the shared space loses nothing)."""
    space = trial_space(baseline, direction, 5)
    contact = state_modes(baseline, direction, "contact", 5)
    separated = state_modes(baseline, direction, "separated", 5)
    q = np.random.default_rng(2).normal(size=contact.omega.size)
    moved = project(space, contact, separated, q)
    for name in ("girder_mid", "pier_top"):
        before = q @ getattr(contact.fields, name)
        after = moved @ getattr(separated.fields, name)
        assert after == pytest.approx(before, rel=1e-10)
    # the bearing deformation too, which the two states weigh differently
    assert moved @ separated.bearing == pytest.approx(q @ contact.bearing, rel=1e-10)


def test_key_states_share_the_space_when_shear_keys_are_on(baseline):
    extra = (baseline.shear_key_kp, baseline.bearing_kh + baseline.shear_key_kp)
    space = trial_space(baseline, "horizontal", 5, extra)
    states = [coupled_modes(baseline, "horizontal", k, 5, extra)
              for k in (0.0, baseline.bearing_kh, *extra)]
    assert len({m.omega.size for m in states}) == 1
    q = np.random.default_rng(3).normal(size=states[0].omega.size)
    for target in states[1:]:
        np.testing.assert_allclose(project(space, target, states[0],
                                           project(space, states[0], target, q)), q,
                                   atol=1e-12 * np.abs(q).max())
