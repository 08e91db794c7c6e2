"""The verify gate's verdict names every failed check (compare.report.failures)."""
import pandas as pd

from compare import report


def _gated(**change):
    row = {"study": "fixed", "period_s": 0.2, "quantity": "bearing", "difference_pct": 0.65,
           "tolerance_pct": 5.0, "within_tolerance": True, "separations_analytic": 28,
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
    assert report.failures(_gated(), _keys()) == []


def test_each_failed_check_is_named_with_its_numbers():
    out = report.failures(
        _gated(difference_pct=7.5, within_tolerance=False),
        _keys(force_difference_pct=-6.0, force_within_tolerance=False))
    assert out == [
        "fixed, T = 0.2 s, bearing: peak difference +7.50 % (tolerance 5 %)",
        "shear keys, T = 0.2 s, V/H = 1.5: peak collision force difference -6.00 % "
        "(tolerance 5 %)"]


def test_separation_and_collision_timing_failures_are_named():
    out = report.failures(
        _gated(first_separation_within_step=False, separations_opensees=27,
               first_separation_difference_s=0.002),
        _keys(first_impact_within_step=False, collisions_opensees=4))
    assert len(out) == 2
    assert "28 analytic against 27 OpenSees separations" in out[0]
    assert "0.002 s" in out[0]
    assert "5 analytic against 4 OpenSees collisions" in out[1]
