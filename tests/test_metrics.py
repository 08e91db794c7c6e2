"""Comparison metrics against worked examples (Sprague-Geers, GCI, verdict levels).

Sprague-Geers worked cases (Schwer 2007, §3): a response 20 % larger in amplitude and in
phase has M = 0.2 and P = 0; a pure phase shift phi of a sinusoid over whole periods has
M = 0 and P = phi / pi. GCI: Roache's formula with a hand-worked three-grid example.
"""
import math

import numpy as np
import pytest

from compare.verify import metrics

T = np.linspace(0.0, 2.0, 20001)[:-1]     # whole periods of sin(2 pi t)
REF = np.sin(2 * np.pi * T)


def test_sprague_geers_magnitude_only():
    m, p, c = metrics.sprague_geers(REF, 1.2 * REF)
    assert m == pytest.approx(0.2, abs=1e-12)
    assert p == pytest.approx(0.0, abs=1e-6)
    assert c == pytest.approx(0.2, abs=1e-6)


@pytest.mark.parametrize("phi", [0.1 * math.pi, 0.25 * math.pi, 0.5 * math.pi])
def test_sprague_geers_phase_only(phi):
    m, p, c = metrics.sprague_geers(REF, np.sin(2 * np.pi * T + phi))
    assert m == pytest.approx(0.0, abs=1e-9)
    assert p == pytest.approx(phi / math.pi, rel=1e-9)
    assert c == pytest.approx(math.hypot(m, p))


def test_sprague_geers_identity_and_opposite():
    assert metrics.sprague_geers(REF, REF) == pytest.approx((0.0, 0.0, 0.0), abs=1e-7)
    assert metrics.sprague_geers(REF, -REF)[1] == pytest.approx(1.0)


def test_peak_difference_and_history_error():
    assert metrics.peak_difference_pct([0.0, -2.0, 1.0], [0.0, 2.1, 0.0]) == pytest.approx(5.0)
    assert metrics.max_norm_error([0.0, 2.0], [0.5, 2.0]) == pytest.approx(0.25)


def test_observed_order_and_gci_by_hand():
    # f = 1 + h^2 at h = 1, 2, 4: e21 = 3, e32 = 12 -> p = log(12/3)/log 2 = 2
    f1, f2, f3 = 2.0, 5.0, 17.0
    p = metrics.observed_order(f1, f2, f3, ratio=2.0)
    assert p == pytest.approx(2.0)
    # coarse: 1.25 |(5 - 2)/5| 2^2 / (2^2 - 1) = 1.0
    assert metrics.gci_coarse(f1, f2, 2.0, p) == pytest.approx(1.0)
    assert math.isnan(metrics.observed_order(1.0, 1.0, 1.0, 2.0))


def test_oscillating_refinements_get_three_times_half_their_range():
    """The class comes from R = e21 / e32 (a bouncing girder's bearing peak at three steps,
    in mm): |R| >= 1 diverges, -1 < R < 0 oscillates, 0 < R < 1 converges monotonically; an
    oscillating study has no order and gets 3 x half the range of its values."""
    values = (35.62, 35.67, 35.65)          # e21 = +0.05, e32 = -0.02: R = -2.5, divergent
    assert metrics.convergence_kind(*values) == "divergent"
    values = (35.62, 35.65, 35.70)          # e21 = 0.03, e32 = 0.05: R = 0.6, monotone
    assert metrics.convergence_kind(*values) == "monotone"
    values = (35.62, 35.67, 35.60)          # e21 = 0.05, e32 = -0.07: R = -0.71, oscillatory
    assert metrics.convergence_kind(*values) == "oscillatory"
    assert math.isnan(metrics.observed_order(*values, ratio=2.0))
    found = metrics.discretisation_uncertainty(values, formal=2.0, default=1)
    assert found["safety_factor"] == 3.0
    assert found["uncertainty"] == pytest.approx(3.0 * 0.5 * 0.07 / 35.67)
    assert metrics.convergence_kind(2.0, 5.0, 17.0) == "monotone"
    assert metrics.convergence_kind(1.0, 1.0, 2.0) == "round-off"
    assert metrics.convergence_kind(1.0, 2.0, 3.0) == "divergent"     # R = 1: no gain


def test_the_gci_earns_its_lower_safety_factor_only_near_the_formal_order():
    """f = 1 + h^2 at h = 1, 2, 4 converges at Newmark's order 2 exactly: F_s = 1.25 and the
    observed order. An observed order of 9.2 where the formal one is 4 (the mesh row whose
    20 -> 10 element change was 5 % and its 40 -> 20 one 0.009 %) is outside the band: F_s =
    3 at the formal order 4, which raises the estimate from 0.011 % to 0.029 %."""
    found = metrics.discretisation_uncertainty((2.0, 5.0, 17.0), formal=2.0, default=1)
    assert (found["convergence_class"], found["safety_factor"]) == ("monotone", 1.25)
    assert found["observed_order"] == pytest.approx(2.0)
    assert found["uncertainty"] == pytest.approx(1.0)       # 1.25 x 3/5 x 4/3
    e32, p = 0.05, 9.2
    e21 = e32 / 2.0**p
    fine = (1.0, 1.0 + e21, 1.0 + e21 + e32)
    found = metrics.discretisation_uncertainty(fine, formal=4.0, default=1)
    assert found["observed_order"] == pytest.approx(9.2)
    assert found["safety_factor"] == 3.0
    uncapped = metrics.gci_coarse(fine[0], fine[1], 2.0, p)
    assert found["uncertainty"] == pytest.approx(3.0 * e21 / fine[1] * 16.0 / 15.0)
    assert found["uncertainty"] > 2.5 * uncapped
    near = (1.0, 1.0 + e32 / 2.0**4.3, 1.0 + e32 / 2.0**4.3 + e32)      # order 4.3: in band
    assert metrics.discretisation_uncertainty(near, formal=4.0, default=1)["safety_factor"] \
        == 1.25


def test_a_finer_level_takes_the_class_from_the_three_finest():
    """A drawn bridge's bearing peak over 40, 20 and 10 elements per span (9.759, 9.764,
    7.025 mm) reads as oscillatory, R = -0.002, and 3 x half the range gives 42 % for the
    default 20-element run: the 10-element mesh is outside the asymptotic range. With 80
    elements (9.754 mm) the three finest converge monotonically, at an order far from the
    formal 4, so F_s = 3 with the formal order gives the default run's GCI against 40."""
    three = (9.7589, 9.7639, 7.0255)
    found = metrics.discretisation_uncertainty(three, formal=4.0, default=1)
    assert found["convergence_class"] == "oscillatory"
    assert found["uncertainty"] == pytest.approx(3.0 * 0.5 * (9.7639 - 7.0255) / 9.7639)
    four = (9.7543, *three)
    found = metrics.discretisation_uncertainty(four, formal=4.0, default=2)
    assert (found["convergence_class"], found["safety_factor"]) == ("monotone", 3.0)
    assert found["uncertainty"] == pytest.approx(3.0 * 0.0050 / 9.7639 * 16.0 / 15.0)
    # the default the coarsest of four (a step study): its GCI against the next finer
    steps = (9.7386, 9.7768, 9.8292, 9.7639)
    found = metrics.discretisation_uncertainty(steps, formal=2.0, default=3)
    assert found["convergence_class"] == "monotone"
    assert found["uncertainty"] == pytest.approx(3.0 * (9.8292 - 9.7639) / 9.7639 * 4.0 / 3.0)


@pytest.mark.parametrize("d, expected", [(0.5, "exact"), (-1.0, "exact"), (3.0, "acceptable"),
                                         (-5.0, "acceptable"), (5.01, "not acceptable"),
                                         (float("nan"), "n/a")])
def test_verdict_levels(d, expected):
    assert metrics.verdict(d) == expected


def test_verdict_levels_are_configurable():
    assert metrics.verdict(3.0, exact_pct=5.0) == "exact"
    assert metrics.verdict(3.0, acceptable_pct=2.0) == "not acceptable"


def test_a_difference_inside_the_numerical_error_is_not_exact():
    # 0.2 % apart with 0.9 % of numerical error: within the 1 % only together
    assert metrics.verdict(0.2, numerical_pct=0.7) == "exact"
    assert metrics.verdict(0.2, numerical_pct=0.9) == "acceptable"
    # an error past the tolerance shows nothing, however small the difference
    assert metrics.verdict(-0.34, numerical_pct=22.66) == "unresolved"
    assert metrics.verdict(0.0, acceptable_pct=2.0, numerical_pct=2.5) == "unresolved"
    # not estimated: the difference alone decides
    assert metrics.verdict(0.5, numerical_pct=float("nan")) == "exact"


def test_numerical_errors_combine_by_root_sum_of_squares():
    assert metrics.numerical_error_pct(0.3, 0.4, float("nan")) == pytest.approx(0.5)
    assert math.isnan(metrics.numerical_error_pct(float("nan")))


def test_agreement_horizon_on_constructed_event_lists():
    from types import SimpleNamespace

    from bridge.contract import Event

    def response(*events, t_end=3.0):
        return SimpleNamespace(events=[Event(k, t, side=1 if k == "impact" else 0)
                                       for k, t in events], time=np.array([0.0, t_end]))
    a = response(("separation", 0.4), ("recontact", 0.5), ("separation", 0.9))
    same = response(("separation", 0.4001), ("recontact", 0.5), ("separation", 0.9))
    late = response(("separation", 0.4), ("recontact", 0.52), ("separation", 0.9))
    fewer = response(("separation", 0.4), ("recontact", 0.5))
    other = response(("separation", 0.4), ("impact", 0.45), ("recontact", 0.5))
    assert metrics.agreement_horizon(a, same, 1e-3) == 3.0
    assert metrics.agreement_horizon(a, late, 1e-3) == 0.5
    assert metrics.agreement_horizon(a, fewer, 1e-3) == 0.9
    assert metrics.agreement_horizon(a, other, 1e-3) == 0.45
    assert metrics.agreement_horizon(a, response(), 1e-3) == 0.4


def test_event_convergence_reads_the_order_of_the_switching_instants():
    exact = np.array([0.2, 0.5, 0.9, 1.4])
    # errors proportional to h^2 (h = 1, 2, 4 units): the instants converge at order 2
    runs = [list(exact + 1e-6 * h**2 * np.array([1.0, -2.0, 0.5, 3.0])) for h in (1, 2, 4)]
    order, shift, n = metrics.event_convergence(*runs, until=1.0)
    assert n == 3 and order == pytest.approx(2.0, abs=1e-6)
    assert shift == pytest.approx(1e-6 * (16 - 4) * 2.0)
    # a run with fewer events up there has no order
    order, _, n = metrics.event_convergence(runs[0], runs[1][:2], runs[2], until=1.0)
    assert n == 3 and np.isnan(order)
