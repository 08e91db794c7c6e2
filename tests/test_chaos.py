"""A chaotic bounce is compared by its statistics after the horizon (compare.verify.chaos):
the analytic solution at T = 0.2 s, V/H = 2 parts from its own twin with the input scaled by
1 + 1e-6 at 2.59 s of 3 s; its ensemble's statistics bound a solver that bounces the same
way, and not one that bounces differently."""

import pytest

import analytic
from bridge import Bridge, GroundMotion
from compare.run.cases import Case
from compare.verify import chaos


@pytest.fixture(scope="module")
def chaotic():
    case = Case(Bridge.baseline(), GroundMotion.harmonic(0.2, vh=2.0), "analytic",
                {"modal_check": False})
    an = analytic.solve(case.bridge, case.motion, **case.options)
    twins = [analytic.solve(c.bridge, c.motion, **c.options) for c in chaos.cases(case)]
    return case, an, twins


def test_the_analytic_solution_parts_from_its_own_twins_before_the_end(chaotic):
    _, an, twins = chaotic
    assert 1.5 < chaos.predictability(an, twins) < an.time[-1]


def test_a_twin_of_the_ensemble_lies_within_its_statistics(chaotic):
    """Another member of the same physics (the input scaled by 1 + 2e-5, not in the
    ensemble) bounces differently after the horizon but within the ensemble's spread."""
    case, an, twins = chaotic
    other = analytic.solve(case.bridge, case.motion.scaled(1 + 2e-5), **case.options)
    horizon = chaos.predictability(an, [other])
    rows = chaos.rows("lift", 0.2, an, other, twins, horizon)
    assert [r["statistic"] for r in rows] == list(chaos.STATISTICS)
    assert all(r["within"] for r in rows), rows


def test_a_bounce_of_other_physics_lies_outside(chaotic):
    """The same case on a bearing 30 % stiffer vertically lands at other rates: its
    statistics after the horizon fall outside the ensemble's range."""
    case, an, twins = chaotic
    stiffer = case.bridge.replace(bearing_kz=1.3 * case.bridge.pier(1).bearing_kz)
    other = analytic.solve(stiffer, case.motion, **case.options)
    rows = chaos.rows("lift", 0.2, an, other, twins, chaos.predictability(an, twins))
    assert not all(r["within"] for r in rows)


def test_a_parted_rows_verdict_says_statistics_after_where_its_case_is_chaotic():
    """The rows of a chaotic case read "exact to t = X s, statistics after" (and say where
    the statistics fall outside); a parted case that is not chaotic is unresolved, over
    how much of the history it was compared said beside it."""
    import pandas as pd

    from compare.render.report import shown
    from compare.verify.analysis import _after_horizon
    gated = pd.DataFrame([
        {"study": "lift", "period_s": 0.2, "verdict": "exact", "whole_history": False,
         "window": "horizon", "compared_to_s": 2.589, "compared_fraction": 0.863,
         "horizon_s": 2.589},
        {"study": "fixed", "period_s": 0.2, "verdict": "exact", "whole_history": False,
         "window": "horizon", "compared_to_s": 1.5, "compared_fraction": 0.5,
         "horizon_s": 1.5},
        {"study": "fixed", "period_s": 0.4, "verdict": "exact", "whole_history": True,
         "window": "horizon", "compared_to_s": 3.0, "compared_fraction": 1.0,
         "horizon_s": 3.0}])
    statistics = pd.DataFrame([{"study": "lift", "period_s": 0.2, "within": True},
                               {"study": "lift", "period_s": 0.2, "within": True}])
    rows = _after_horizon(gated, statistics)
    assert list(rows.after_horizon) == ["statistics", "not compared", ""]
    assert list(shown(rows).verdict_shown) == [
        "exact to t = 2.589 s, statistics after", "unresolved, over 50 % of the history",
        "exact"]
    assert rows.unresolved_cause[1].startswith("the two solvers' event sequences part at "
                                               "1.500 s of 3 s")
    statistics.loc[1, "within"] = False
    assert shown(_after_horizon(gated, statistics)).verdict_shown[0].endswith(
        "statistics after (outside the ensemble)")
