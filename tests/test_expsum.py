"""The compiled search (`analytic.kernel`) against its numpy reference (`analytic.events`):
on random exponential sums and on whole solves, the same switches to 1e-12 s."""
import numpy as np
import pytest

import analytic
from analytic import kernel
from analytic.events import Watched, search
from analytic.expsum import ExpSum, grid
from analytic.modal_kernel import Fallback
from bridge import Bridge, GroundMotion

pytestmark = pytest.mark.skipif(not kernel.USE_COMPILED, reason="numba not installed")


def random_form(rng, pieces: int, width: int, zero_at_start: bool = False,
                secular: int = 0) -> ExpSum:
    """Decaying oscillations about a level near zero on `pieces` pieces of 0.05 s; the
    rates are the values' exact derivatives, as the solver's are. The last `secular` of
    six terms are secular (`analytic.expsum`): an undamped mode driven at its own
    frequency, or within 1e-6 of it; the rate of c G(u) being c (lam G + e^(mu u)), each
    brings a plain term e^(mu u) into the rates' columns."""
    K = 6
    exps = -rng.uniform(0.0, 2.0, K) + 1j * rng.uniform(5.0, 400.0, K)
    values = rng.normal(size=(pieces, K, width)) + 1j * rng.normal(size=(pieces, K, width))
    rates = values * exps[None, :, None]
    mus, flags = np.zeros(K + secular, dtype=complex), np.zeros(K + secular, dtype=bool)
    for n, k in enumerate(range(K - secular, K)):
        exps[k] = 1j * exps[k].imag
        mus[k] = exps[k] * (1.0 + (1e-6 if n % 2 else 0.0))
        flags[k] = True
        rates[:, k] = values[:, k] * exps[k]
    exps = np.concatenate([exps, mus[K - secular:K]])
    values = np.concatenate([values, np.zeros((pieces, secular, width))], axis=1)
    rates = np.concatenate([rates, values[:, K - secular:K]], axis=1)
    start = np.append(0.05 * np.arange(pieces), np.inf)
    coef = np.concatenate([values, rates], axis=2)
    const = np.concatenate([rng.normal(scale=3.0, size=(pieces, width)),
                            np.zeros((pieces, width))], axis=1)
    slope = rng.normal(size=(pieces, width))
    const[:, width:] = slope
    slope = np.concatenate([slope, np.zeros((pieces, width))], axis=1)
    form = ExpSum(exps, start, coef, const, slope, mus, flags)
    if zero_at_start:
        const = const.copy()
        const[:, :width] -= form.evaluate(np.array([0.0]))[0, :width]
        form = ExpSum(exps, start, coef, const, slope, mus, flags)
    return form


def both(form, width, step, span, first):
    levels = np.full(width, 0.01)
    last = int(round(span / step))
    compiled = kernel.next_crossing(form, levels, step, span, 0, last, first)
    reference = search(Watched.from_form(form, levels), step, span, first)
    return compiled, reference


def test_random_forms_rates_are_their_values_derivatives():
    """The property the search relies on, secular terms included (central differences)."""
    rng = np.random.default_rng(7)
    form = random_form(rng, pieces=1, width=2, secular=2)
    taus, h = np.linspace(0.01, 0.2, 50), 1e-6
    numeric = (form.evaluate(taus + h) - form.evaluate(taus - h))[:, :2] / (2 * h)
    assert np.allclose(numeric, form.evaluate(taus)[:, 2:], rtol=1e-6, atol=1e-5)


@pytest.mark.parametrize("seed", range(60))
def test_compiled_search_finds_the_numpy_switch(seed):
    """Forms of one to four pieces, a third starting on a zero, and with one or two
    secular terms in every second form of one piece (the compiled loop's resonant
    pieces)."""
    rng = np.random.default_rng(seed)
    width = int(rng.integers(1, 3))
    pieces = int(rng.integers(1, 5))
    form = random_form(rng, pieces=pieces, width=width, zero_at_start=seed % 3 == 0,
                       secular=(1 + seed % 4 // 2) if pieces == 1 and seed % 2 else 0)
    span = 0.2
    step = span / int(rng.integers(20, 3000))
    compiled, reference = both(form, width, step, span, first=seed % 3 == 0)
    assert reference is not None
    assert compiled[1] == reference[1]
    assert abs(compiled[0] - reference[0]) <= 1e-12


def test_compiled_search_sees_a_graze_between_scan_points():
    """f = -1e-3 + 0.1 sin(10 t) on scan points 0 and 0.33 s, both negative, rising then
    falling, with both tangents above zero: a possible graze, and a crossing inside."""
    exps = np.array([10j])
    coef = np.array([[[-0.05j, 0.5]]])                  # Re(-0.05j e^(10jt)) = 0.05 sin
    form = ExpSum(exps, np.array([0.0, np.inf]), coef * 2.0,
                  np.array([[-1e-3, 0.0]]), np.zeros((1, 2)))
    compiled, reference = both(form, 1, 0.33, 0.99, first=False)
    assert compiled[1] == reference[1] == 0
    assert abs(compiled[0] - reference[0]) <= 1e-12
    assert abs(compiled[0] - np.arcsin(0.01) / 10.0) <= 1e-12


def test_grid_ends_exactly_at_the_span():
    taus = grid(0.1 / 7, 0.1, np.arange(8))
    assert taus[-1] == 0.1 and np.allclose(np.diff(taus), 0.1 / 7)


def _count_compiled_loops(monkeypatch) -> dict:
    """Counts the compiled loop's runs that gave a result, per direction, and those that
    fell back."""
    from analytic import switched_kernel
    from analytic.vertical import MultiVerticalSystem
    ran = {"vertical": 0, "horizontal": 0, "fell back": 0}

    def counted(model, *args, _drive=switched_kernel.drive, **kwargs):
        out = _drive(model, *args, **kwargs)
        direction = "vertical" if isinstance(model, MultiVerticalSystem) else "horizontal"
        ran["fell back" if isinstance(out, Fallback) else direction] += 1
        return out
    monkeypatch.setattr(switched_kernel, "drive", counted)
    return ran


@pytest.mark.parametrize("motion, options", [
    (GroundMotion.harmonic(0.2, vh=0.65), {}),
    (GroundMotion.harmonic(0.2, vh=1.5, t_end=1.5), {"shear_keys": True}),
    (GroundMotion.pulse(0.25, 0.25), {}),
    (GroundMotion.harmonic(0.3, vh=1.0), {"damping": "dashpot"}),
    (GroundMotion.harmonic(0.2, vh="dynamic"), {"switching": "paper"}),
    (GroundMotion.harmonic(0.2, vh=1.0, t_end=2.0), {"vertical_damping": 0.02}),
    (GroundMotion.pulse(0.25, 0.8), {"shear_keys": True}),
    (GroundMotion.harmonic(0.3, vh=0.65, t_end=2.0), {"shear_keys": True, "damping": "dashpot",
                                                      "switching": "paper"}),
], ids=["harmonic", "keys", "record", "dashpot", "paper", "vertical-damping", "record-keys",
        "keys-dashpot-paper"])
def test_whole_solves_agree_compiled_and_numpy(monkeypatch, motion, options):
    """The compiled search and loop (analytic.kernel, .switched_kernel) against the numpy
    driver and search, whole solves."""
    bridge = Bridge.baseline()
    if "vertical_damping" in options:
        bridge = bridge.replace(vertical_damping_ratio=options.pop("vertical_damping"))
    ran = _count_compiled_loops(monkeypatch)
    compiled = analytic.solve(bridge, motion, **options)
    # the compiled loops ran both directions (a fallback would compare numpy with numpy)
    assert ran["vertical"] > 0 and ran["horizontal"] > 0 and not ran["fell back"]
    monkeypatch.setattr(kernel, "USE_COMPILED", False)
    plain = analytic.solve(bridge, motion, **options)
    a, b = compiled.events, plain.events
    assert [e.label for e in a] == [e.label for e in b] and len(a) > 0
    # each instant is polished to 1e-13 s on either path, and along a chain of switches
    # the difference carries into the later ones (1.2e-12 s after 27 on the keyed pulse)
    assert max(abs(x.time - y.time) for x, y in zip(a, b)) <= 1e-11
    for column in ("girder_y", "pier_top_y", "contact_force", "pier_base_moment",
                   "bearing_force_y", "shear_key_force", "girder_z", "pier_top_z",
                   "horizontal_energy", "vertical_energy", "vertical_damping_power"):
        x, y = compiled.frame[column].to_numpy(), plain.frame[column].to_numpy()
        assert np.max(np.abs(x - y)) <= 1e-9 * np.max(np.abs(x), initial=1e-300), column
    for column in ("state", "coupling"):
        assert (compiled.frame[column] == plain.frame[column]).all()
    # the fields and energies on both sides of every coupling switch
    sa, sb = compiled.meta["horizontal_switches"], plain.meta["horizontal_switches"]
    assert len(sa) == len(sb)
    for side in ("before", "after"):
        assert [s[side]["state"] for s in sa] == [s[side]["state"] for s in sb]
        for name in ("girder_u", "pier_top_v", "kinetic_J", "bearing_strain_J"):
            x = np.array([s[side][name] for s in sa])
            y = np.array([s[side][name] for s in sb])
            assert np.max(np.abs(x - y), initial=0.0) <= 1e-9 * np.max(np.abs(y), initial=1.0)


def clearances(seed):
    """(form, width, tau, step, steps cleared) of `analytic.kernel._steps_below` at 20
    random points of a random, discontinuous form whose levels lie well below zero, so
    that long stretches can be cleared; every third one, of one piece, with two secular
    terms."""
    rng = np.random.default_rng(seed)
    width = int(rng.integers(1, 3))
    secular = 2 if seed % 3 == 0 else 0
    form = random_form(rng, pieces=1 if secular else int(rng.integers(1, 5)), width=width,
                       secular=secular)
    const = form.const.copy()
    # the secular forms' two undamped terms reach further: their levels start lower
    const[:, :width] -= rng.uniform(10.0 if secular else 3.0, 30.0)
    form = ExpSum(form.exps, form.start, form.coef, const, form.slope, form.mus,
                  form.secular)
    step = 0.2 / int(rng.integers(200, 3000))
    for tau in rng.uniform(0.0, 0.15, 20):
        p = int(form.piece(np.array([tau]))[0])
        u = tau - form.start[p]
        e = form.bases(np.array([u]))[0]
        cur = form.evaluate(np.array([tau]))[0]
        terms = kernel.terms(form)
        yield form, width, tau, step, kernel._steps_below(
            terms, e, np.exp(form.mus * u), p, tau, cur, width, step, 256,
            kernel.speeds(terms), np.empty((4, form.exps.size)))


@pytest.mark.parametrize("seed", range(30))
def test_steps_the_bound_clears_stay_below_zero(seed):
    """Every function stays below zero throughout the scan steps the bound lets the
    search skip (sampled 16 times a step), so no crossing nor graze is skipped; and it
    does clear steps."""
    cleared = 0
    for form, width, tau, step, ahead in clearances(seed):
        if ahead > 0:
            cleared += ahead
            taus = tau + step * np.linspace(0.0, ahead, 16 * ahead + 1)
            assert (form.evaluate(taus)[:, :width] < 0.0).all()
    assert cleared > 0


def test_the_bound_is_near_enough_to_tight_that_the_test_above_can_fail():
    """Stretched four times, the clearances reach zero on some of the same forms: the
    property test checks a bound that is close to the functions, not one clearing little."""
    reached = sum(bool((form.evaluate(tau + step * np.linspace(0.0, 4 * ahead, 64 * ahead))
                        [:, :width] >= 0.0).any())
                  for seed in range(30) for form, width, tau, step, ahead in clearances(seed)
                  if 0 < ahead < 256)
    assert reached > 0


def test_the_response_says_which_backend_ran(monkeypatch):
    bridge, motion = Bridge.baseline(), GroundMotion.harmonic(0.2, vh=0.65)
    assert analytic.solve(bridge, motion).meta["backend"] == {"vertical": "compiled",
                                                              "horizontal": "compiled"}
    monkeypatch.setattr(kernel, "USE_COMPILED", False)
    backend = analytic.solve(bridge, motion).meta["backend"]
    assert all(v.startswith("numpy: numba is not installed") for v in backend.values())


def test_a_fallback_names_the_numpy_driver_and_its_compiled_search(monkeypatch):
    """Where the loop does not apply but numba runs, the numpy driver locates the switches
    with the compiled search: the backend says both, and the reason."""
    from analytic import switched_kernel
    monkeypatch.setattr(switched_kernel, "drive", lambda *a, **k: Fallback("a test's reason"))
    backend = analytic.solve(Bridge.baseline(), GroundMotion.harmonic(0.2, vh=0.65),
                             modal_check=False).meta["backend"]
    assert backend == {"vertical": "numpy, compiled search: a test's reason",
                       "horizontal": "numpy, compiled search: a test's reason"}


@pytest.mark.parametrize("direction, options", [("vertical", {}), ("horizontal", {}),
                                               ("horizontal", {"shear_keys": True})])
def test_a_resonant_forcing_runs_compiled_and_agrees_with_numpy(monkeypatch, direction,
                                                                 options):
    """Exactly at the bridge's first period of a direction: the undamped vertical modes
    (or the horizontal mode) have no particular solution there, and the compiled loop
    carries the secular term t e^(lam t) instead (`analytic.kernel.secular`); the numpy
    path convolves. Both directions compiled, the same switches and histories."""
    bridge = Bridge.baseline()
    period = float(analytic.periods(bridge, direction, "contact", 1)[0])
    motion = GroundMotion.harmonic(period, vh=0.65)
    ran = _count_compiled_loops(monkeypatch)
    compiled = analytic.solve(bridge, motion, modal_check=False, **options)
    assert ran["vertical"] > 0 and ran["horizontal"] > 0 and not ran["fell back"]
    assert compiled.meta["backend"] == {"vertical": "compiled", "horizontal": "compiled"}
    monkeypatch.setattr(kernel, "USE_COMPILED", False)
    plain = analytic.solve(bridge, motion, modal_check=False, **options)
    a, b = compiled.events, plain.events
    assert [e.label for e in a] == [e.label for e in b] and len(a) > 0
    assert max(abs(x.time - y.time) for x, y in zip(a, b)) <= 1e-11
    for column in ("girder_y", "pier_base_moment", "girder_z", "contact_force",
                   "horizontal_energy", "vertical_energy"):
        x, y = compiled.frame[column].to_numpy(), plain.frame[column].to_numpy()
        assert np.max(np.abs(x - y)) <= 1e-9 * np.max(np.abs(x), initial=1e-300), column
