"""The shared trial space (the project's main departure from the paper's Eq 27-28) on the
paper's bridge, its one bearing: each state's exact modes come out unchanged, and the
projection between states, the shear keys' among them, is lossless."""
import numpy as np
import pytest

import analytic
from analytic import trial as ms

import rounding

DIRECTIONS = ("horizontal", "vertical")
STATES = {"contact": (True,), "separated": (False,)}


@pytest.mark.parametrize("direction", DIRECTIONS)
@pytest.mark.parametrize("state", STATES)
def test_the_lowest_ritz_modes_are_the_exact_ones(baseline, direction, state):
    ritz = ms.state_modes(ms.trial_space(baseline, direction, 5), STATES[state])
    exact = analytic.periods(baseline, direction, state, 5)     # the closed forms
    # the uniform-motion (symmetric) modes among the Ritz modes
    periods = 2 * np.pi / ritz.omega
    for T in exact:
        assert np.min(np.abs(periods / T - 1.0)) < 1e-9


@pytest.mark.parametrize("direction", DIRECTIONS)
def test_projection_round_trip_is_the_identity(baseline, direction):
    space = ms.trial_space(baseline, direction, 5)
    contact, separated = (ms.state_modes(space, e) for e in STATES.values())
    q = np.random.default_rng(1).normal(size=contact.omega.size)
    back = ms.project(separated, contact, ms.project(contact, separated, q))
    np.testing.assert_allclose(back, q, rtol=0, atol=1e-12 * np.abs(q).max())


@pytest.mark.parametrize("direction", DIRECTIONS)
def test_projection_keeps_the_field_everywhere_it_is_sampled(baseline, direction):
    """Eq 27: the displacement field is the same before and after a switch (the paper's
    5-mode projection loses part of it; the shared space loses nothing). Lossless up to
    the trial space's round-off (`rounding.trial_space_rounding`, 2.8e-8 of the field's
    largest value horizontally, 4.4e-9 vertically), which the BLAS kernels reach: a fixed
    1e-9 of a point's own value failed under Haswell and Zen. A lost mode would move the
    field by percent."""
    space = ms.trial_space(baseline, direction, 5)
    contact, separated = (ms.state_modes(space, e) for e in STATES.values())
    q = np.random.default_rng(2).normal(size=contact.omega.size)
    moved = ms.project(contact, separated, q)
    before = contact.functions.combine(q[:, None])
    after = separated.functions.combine(moved[:, None])
    scale = np.abs(before.values).max()
    tolerance = rounding.trial_space_rounding(baseline, 5, direction) * scale
    np.testing.assert_allclose(after.values, before.values, rtol=0, atol=tolerance)
    for name in ("girder", "top"):
        assert getattr(after, name)[0, 0] == pytest.approx(getattr(before, name)[0, 0],
                                                           rel=0, abs=tolerance)
    # the bearing deformation too, which the two states weigh differently
    assert moved @ separated.bearing[:, 0] == pytest.approx(q @ contact.bearing[:, 0],
                                                            rel=0, abs=tolerance)


def test_key_states_share_the_space_when_shear_keys_are_on(baseline):
    """A key engaged couples girder and pier top through K_p alone (the bearing open) or
    K_h + K_p (Eq 34): the same space, so the same number of modes, and lossless."""
    space = ms.trial_space(baseline, "horizontal", 5)
    kh, kp = baseline.pier(1).bearing_kh, baseline.pier(1).shear_key_kp
    states = [ms.coupled_modes(space, (k,)) for k in (0.0, kh, kp, kh + kp)]
    assert len({m.omega.size for m in states}) == 1
    q = np.random.default_rng(3).normal(size=states[0].omega.size)
    for target in states[1:]:
        np.testing.assert_allclose(ms.project(target, states[0],
                                              ms.project(states[0], target, q)), q,
                                   atol=1e-12 * np.abs(q).max())


def test_a_states_modes_never_outlive_the_trial_space_they_are_in(baseline):
    """The states' modes are kept on their trial space (`Space.derived_from`): a space
    rebuilt after its cache let it go gets modes of its own, never the old space's, whose
    coordinates need not be its own to round-off (mixing the two once gained 70 % of the
    energy at a shear-key impact in a long test session)."""
    from analytic import horizontal, trial, vertical
    kind = ((True,), (0,))
    old = trial.trial_space(baseline, "horizontal", 5)
    modes_old = horizontal._unloaded(baseline, 5, "none", kind)[0]
    vertical_old = vertical._state(baseline, 5, 0.0, (True,))[0]
    assert horizontal._unloaded(baseline, 5, "none", kind)[0] is modes_old
    trial._trial_space.cache_clear()
    new = trial.trial_space(baseline, "horizontal", 5)
    assert new is not old
    assert horizontal._unloaded(baseline, 5, "none", kind)[0] is not modes_old
    assert vertical._state(baseline, 5, 0.0, (True,))[0] is not vertical_old
    assert any(v[0] is horizontal._unloaded(baseline, 5, "none", kind)[0]
               for v in new.derived.values())
