"""The verify gate's verdict names every failed check (compare.verify.gates.failures)."""
import pandas as pd
import pytest

from compare.verify import gates


def _gated(**change):
    row = {"study": "fixed", "period_s": 0.2, "quantity": "bearing", "difference_pct": 0.65,
           "signed_difference_pct": -0.4, "tolerance_pct": 5.0, "within_tolerance": True, "separations_analytic": 28,
           "separations_opensees": 28, "first_separation_difference_s": 1e-8,
           "first_separation_within_step": True}
    row.update(change)
    return pd.DataFrame([row])


def _keys(**change):
    row = {"period_s": 0.2, "vh": 1.5, "force_difference_pct": 1.2,
           "force_within_tolerance": True, "first_impact_within_step": True,
           "collisions_analytic": 5, "collisions_opensees": 5,
           "first_impact_analytic_s": 0.5, "first_impact_opensees_s": 0.5}
    row.update(change)
    return pd.DataFrame([row])


def test_a_passing_gate_has_no_failures():
    assert gates.failures(_gated(), _keys()) == []


def test_each_failed_check_is_named_with_its_numbers():
    out = gates.failures(
        _gated(difference_pct=7.5, within_tolerance=False),
        _keys(force_difference_pct=-6.0, force_within_tolerance=False))
    assert out == [
        "fixed, T = 0.2 s, bearing: not acceptable: peak difference +7.50 %, signed -0.40 % "
        "(tolerance 5 %)",
        "shear keys, T = 0.2 s, V/H = 1.5: peak collision force difference -6.00 % "
        "(tolerance 5 %)"]


def test_an_unresolved_row_fails_the_gate_with_its_cause():
    """A difference inside the solvers' own numerical error shows no agreement: the row's
    verdict is "unresolved" and the gate names the error estimate, once (not also as a
    tolerance failure)."""
    out = gates.failures(_gated(difference_pct=-0.34, verdict="unresolved",
                                numerical_error_pct=26.7, convergence="no: step 14.16 %"),
                         _keys())
    assert out == ["fixed, T = 0.2 s, bearing: unresolved: the solvers' numerical error "
                   "estimate 26.70 % exceeds the tolerance 5 % (OpenSees converged: no: step "
                   "14.16 %)"]
    assert gates.failures(_gated(verdict="exact", numerical_error_pct=0.2), _keys()) == []


def test_the_verdict_levels_are_checked():
    import pytest
    with pytest.raises(ValueError, match=r"--exact 2 % must not exceed --acceptable 1 %"):
        gates.check_levels(2.0, 1.0)
    with pytest.raises(ValueError, match=r"--acceptable must be a positive number"):
        gates.check_levels(1.0, float("nan"))


def test_separation_and_collision_timing_failures_are_named():
    out = gates.failures(
        _gated(first_separation_within_step=False, separations_opensees=27,
               first_separation_difference_s=0.002),
        _keys(first_impact_within_step=False, collisions_opensees=4))
    assert len(out) == 2
    assert "28 analytic against 27 OpenSees separations" in out[0]
    assert "0.002 s" in out[0]
    assert "5 analytic against 4 OpenSees collisions" in out[1]


def _budget(paper_fe, dashpot, linear, linear_history=1.0):
    rows = []
    for study, diffs, history in (("paper_fe", paper_fe, 1.0), ("paper_fe_dashpot", dashpot, 1.0),
                                  ("paper_fe_linear", linear, linear_history)):
        rows += [{"study": study, "quantity": "pier top", "period_s": T, "difference_pct": d,
                  "history_error_pct": history} for T, d in zip((0.1, 0.2, 0.4), diffs)]
    return pd.DataFrame(rows)


def test_the_budget_conclusion_follows_its_numbers():
    """The budget's judge names the choice that explains the gap from its rows, and the
    page's sentence says it."""
    from compare.render import report
    from compare.verify import budget
    cases = {"damping": _budget((8, 4, 8), (7.5, 3.5, 7.9), (0.1, 0.2, 0.1)),
             "vertical model": _budget((8, 4, 8), (0.5, 0.4, 0.2), (6.0, 2.0, 7.0)),
             "together": _budget((8, 4, 8), (2.0, 1.0, 1.5), (1.0, 2.0, 1.0))}
    found = {name: budget.judge(rows, {}) for name, rows in cases.items()}
    assert {name: f.dominant for name, f in found.items()} == {n: n for n in cases}
    assert found["damping"].gaps_pct == [8, 4, 8] and found["together"].gap_pct == 8
    damping = report.budget_conclusion(found["damping"])
    assert "+8.0 %, +4.0 %, +8.0 %" in damping[0]
    assert "damping different things" in damping[1]
    vertical = report.budget_conclusion(found["vertical model"])
    assert "damping different things" not in vertical[1]
    assert "comes from the vertical model" in vertical[1]
    neither = report.budget_conclusion(found["together"])
    assert "Neither choice alone" in neither[1] and "8.0 %" in neither[1]


def test_a_late_collision_start_is_explained_by_its_numbers():
    """The page says what limits a start more than a step apart, from the rows: the input
    change that moves the analytic solver's own events there against OpenSees'
    discretisation error at the same period."""
    from compare.render import report
    from compare.verify import late_starts

    def said(keys, conv):
        return " ".join(report._late_start_sentence(late_starts.explain(keys, conv)))

    conv = pd.DataFrame([{"period_s": 0.2, "fe_step_gci_pct": 0.31, "fe_mesh_error_pct": 0.1}])
    keys = _keys(late_start_s=2.099, late_start_sensitive_to=1e-4)
    (found,) = late_starts.explain(keys, conv)
    assert found.limited_by_sensitivity and found.fe_error_pct == pytest.approx(0.31)
    text = said(keys, conv)
    assert "2.0990 s moves by more than a step" in text and "relative 0.0001" in text
    assert "up to 0.31 %" in text and "not by a solver fault" in text
    # a start that a 1e-2 change is needed to move, against a 0.31 % error: not explained
    keys = _keys(late_start_s=2.099, late_start_sensitive_to=1e-2)
    assert late_starts.explain(keys, conv)[0].limited_by_sensitivity is False
    assert "does not explain" in said(keys, conv)
    # insensitive starts are the solvers'
    text = said(_keys(late_start_s=2.099, late_start_sensitive_to=float("nan")), conv)
    assert "stays within a step" in text and "the solvers'" in text
    assert late_starts.explain(_keys(late_start_s=float("nan"),
                                     late_start_sensitive_to=float("nan")), conv) == []


def test_sensitivity_is_the_smallest_change_that_moves_the_events():
    from types import SimpleNamespace

    import numpy as np

    from bridge.contract import Event
    from compare.verify import demands

    def response(*times):
        return SimpleNamespace(events=[Event("impact", t, side=1) for t in times],
                               time=np.array([0.0, 3.0]))
    an = response(0.5, 1.0, 2.0)
    twins = {1e-6: response(0.5, 1.0, 2.0), 1e-4: response(0.5, 1.0, 2.05),
             1e-2: response(0.5, 1.2, 2.0)}
    assert demands.sensitivity(2.0, an, twins, 1e-3) == 1e-4
    assert demands.sensitivity(1.0, an, twins, 1e-3) == 1e-2
    assert np.isnan(demands.sensitivity(0.5, an, twins, 1e-3))


def test_an_unconverged_row_says_what_its_switching_instants_show():
    from compare.render.report import _unconverged
    row = pd.Series({"study": "dynamic", "quantity": "bearing", "period_s": 0.2,
                     "not_converged_because": "step 0.69 %", "fe_step_6.25e-05_mm": 51.923,
                     "fe_step_0.000125_mm": 51.851, "fe_step_0.00025_mm": 51.706,
                     "fe_step_observed_order": 1.02, "fe_step_gci_pct": 0.69, "fe_mesh_error_pct": 0.1,
                     "difference_pct": -0.2, "fe_peak_time_s": 2.12,
                     "fe_events_before_peak": 39, "fe_event_order": 1.9,
                     "fe_event_shift_s": 2.7e-4})
    text = _unconverged(row)
    assert "observed order 1.02" in text and "within OpenSees' own" in text
    assert "after 39 switches" in text and "the landings are resolved" in text
    unresolved = _unconverged(row.copy().replace({1.9: 1.0}))
    assert "order 1.0 (median)" in unresolved and "resolved" not in unresolved


def test_budget_rows_compare_whole_histories_and_matched_rows_their_horizon():
    """A budget row compares different physics on purpose: its peaks are the whole
    history's, not those before the first analytic separation where its horizon lies."""
    import dataclasses

    import analytic
    from bridge import Bridge, GroundMotion
    from compare.verify import table1
    assert all(s.window == "whole" for s in table1.BUDGET)
    assert all(s.window == "horizon" for s in table1.GATED)
    bridge, motion = Bridge.baseline(), GroundMotion.harmonic(0.2, t_end=1.5)
    switched = analytic.solve(bridge, motion)
    linear = analytic.solve(bridge, motion, switching="none")
    whole = table1.rows(table1.LINEAR_ONLY, 0.2, switched, linear)
    cut = table1.rows(dataclasses.replace(table1.LINEAR_ONLY, window="horizon"), 0.2,
                      switched, linear)
    bearing = {r["window"]: r for r in (whole[2], cut[2])}
    assert bearing["whole"]["analytic_mm"] == 1e3 * switched.peak("bearing_y")
    assert bearing["whole"]["whole_history"] and bearing["whole"]["compared_fraction"] == 1.0
    # up to the horizon (the first separation) the switched girder has not lifted yet
    assert bearing["horizon"]["compared_to_s"] == switched.first_event("separation")
    assert bearing["horizon"]["analytic_mm"] < 0.5 * bearing["whole"]["analytic_mm"]


def test_a_history_of_the_wrong_sign_is_not_acceptable_though_its_peak_matches():
    """The row's verdict takes the signed difference (largest and smallest values apart):
    the pulse's response with its sign flipped has Table 1's peak difference 0 % and, its
    peaks one-sided (largest and smallest 5-27 % apart in size), reads not acceptable; the
    response against itself stays exact."""
    import analytic
    from bridge import Bridge, Response
    from compare.verify import table1
    an = analytic.solve(Bridge.baseline(), table1.PULSE.motion(0.25))
    flipped_columns = ("pier_top_y", "girder_y", "bearing_y")
    frame = an.frame.copy()
    frame[list(flipped_columns)] *= -1.0
    peaks = {name: ({"times": found["times"], "values": [-v for v in found["values"]]}
                    if name in flipped_columns else found)
             for name, found in an.meta.get("peaks", {}).items()}
    flipped = Response(frame=frame, meta={**an.meta, "peaks": peaks, "solver": "opensees"})
    rows = table1.rows(table1.PULSE, 0.25, an, flipped)
    assert [r["difference_pct"] for r in rows] == [0.0, 0.0, 0.0]
    assert all(abs(r["signed_difference_pct"]) > r["tolerance_pct"] for r in rows)
    assert all(r["verdict"] == "not acceptable" and not r["within_tolerance"] for r in rows)
    assert all(r["verdict"] == "exact" and r["signed_difference_pct"] == 0.0
               for r in table1.rows(table1.PULSE, 0.25, an, an))


def test_a_row_compared_over_part_of_its_history_says_how_much():
    from compare.render.report import shown
    rows = pd.DataFrame([{"verdict": "exact", "whole_history": False, "window": "horizon",
                          "compared_to_s": 0.55, "compared_fraction": 0.55 / 3.0},
                         {"verdict": "acceptable", "whole_history": True, "window": "whole",
                          "compared_to_s": 3.0, "compared_fraction": 1.0}])
    out = shown(rows)
    assert list(out.verdict_shown) == ["exact, over 18 % of the history", "acceptable"]
    assert list(out.compared_over) == ["0-0.550 s (18 %)", "whole history (budget rule)"]
    # a part of a history never reads as the whole: 2.986 s of 3 s is 99 %, not 100 %
    nearly = shown(rows.assign(compared_to_s=[2.986, 3.0],
                               compared_fraction=[2.986 / 3.0, 1.0]))
    assert nearly.verdict_shown[0] == "exact, over 99 % of the history"


def test_the_key_overlays_draw_the_gap_and_both_capacities(tmp_path):
    """A shear-key figure shows what its numbers are measured against: the bearing's travel
    against the keys' gap, the collision force against V_N (Eq 37), the pier-base moment
    against M_u (Eq 32), each the response's own (per support on three spans)."""
    import analytic
    from bridge import Bridge, GroundMotion
    from bridge.capacity import moment_capacity, shear_key_capacity
    from compare.render import plots
    b = Bridge.baseline()
    an = analytic.solve(b, GroundMotion.harmonic(0.3, t_end=0.2), shear_keys=True)
    levels = plots.key_levels(an)
    assert levels["bearing_y"][0] == b.pier(1).shear_key_gap
    assert levels["shear_key_force"][0] == pytest.approx(shear_key_capacity(b.pier(1)))
    assert levels["pier_base_moment"][0] == pytest.approx(moment_capacity(b))
    three = b.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0))
    multi = analytic.solve(three, GroundMotion.harmonic(0.3, t_end=0.2), shear_keys=True)
    moments = [plots.key_levels(multi, j)["pier_base_moment"][0] for j in (1, 2)]
    assert moments == multi.meta["moment_capacity_N_m"] and moments[0] != moments[1]
    assert plots.key_overlay([multi, multi], tmp_path / "k.png", "t", labels=["a", "b"],
                             support=2).is_file()
