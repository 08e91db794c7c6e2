"""The compiled scan against its numpy twin (`analytic.expsum`), and whole solves run both
ways: the same flagged steps, the same switching instants to 1e-12 s."""
import numpy as np
import pytest

import analytic
from analytic import expsum
from analytic.expsum import ExpSum, first_candidate, first_candidate_numpy, grid
from bridge import Bridge, GroundMotion

pytestmark = pytest.mark.skipif(not expsum.USE_COMPILED, reason="numba not installed")


def random_form(rng, pieces: int, width: int) -> ExpSum:
    """Decaying oscillations about a level near zero, on `pieces` pieces of 0.05 s."""
    K, C = 6, 2 * width
    exps = -rng.uniform(0.0, 2.0, K) + 1j * rng.uniform(5.0, 400.0, K)
    start = np.append(0.05 * np.arange(pieces), np.inf)
    coef = rng.normal(size=(pieces, K, C)) + 1j * rng.normal(size=(pieces, K, C))
    const = rng.normal(scale=3.0, size=(pieces, C))
    slope = rng.normal(size=(pieces, C))
    return ExpSum(exps, start, coef, const, slope)


@pytest.mark.parametrize("seed", range(40))
def test_compiled_scan_flags_the_same_steps_as_numpy(seed):
    rng = np.random.default_rng(seed)
    form = random_form(rng, pieces=int(rng.integers(1, 5)), width=int(rng.integers(1, 3)))
    width = form.columns // 2
    span = 0.2
    step = span / int(rng.integers(50, 3000))
    last = int(round(span / step))
    lo, found = 0, 0
    while lo < last:
        ours = first_candidate(form, width, step, span, lo, last)
        theirs = first_candidate_numpy(form.evaluate, width, step, span, lo, last)
        assert ours == theirs
        if ours < 0:
            break
        lo, found = ours + 1, found + 1
    assert found > 0


def test_grid_ends_exactly_at_the_span():
    taus = grid(0.1 / 7, 0.1, np.arange(8))
    assert taus[-1] == 0.1 and np.allclose(np.diff(taus), 0.1 / 7)


@pytest.mark.parametrize("motion, options", [
    (GroundMotion.harmonic(0.2, vh=0.65), {}),
    (GroundMotion.harmonic(0.2, vh=1.5, t_end=1.5), {"shear_keys": True}),
    (GroundMotion.pulse(0.25, 0.25), {}),
], ids=["harmonic", "keys", "record"])
def test_whole_solves_agree_compiled_and_numpy(monkeypatch, motion, options):
    bridge = Bridge.baseline()
    compiled = analytic.solve(bridge, motion, **options)
    monkeypatch.setattr(expsum, "USE_COMPILED", False)
    plain = analytic.solve(bridge, motion, **options)
    a, b = compiled.events, plain.events
    assert [e.label for e in a] == [e.label for e in b] and len(a) > 0
    assert max(abs(x.time - y.time) for x, y in zip(a, b)) <= 1e-12
    for column in ("girder_y", "contact_force", "pier_base_moment"):
        x, y = compiled.frame[column].to_numpy(), plain.frame[column].to_numpy()
        assert np.max(np.abs(x - y)) <= 1e-9 * np.max(np.abs(x))
