"""OpenSees refined where the two solvers' event sequences part (compare.verify.refine): the
first refined run that matches the analytic sequence to the end replaces the default one;
where none does within the budget, the default run stays and the log says how far each got."""
import analytic
import pytest
from bridge import Bridge, GroundMotion
from compare.run.cases import Case
from compare.verify import refine


def _pair():
    """An analytic response and a stand-in for OpenSees whose bounce sequence parts from it
    (V/H 0.66 against 0.65), with the stand-in's case."""
    bridge = Bridge.baseline()
    an = analytic.solve(bridge, GroundMotion.harmonic(0.2, vh=0.65, t_end=1.5))
    other = GroundMotion.harmonic(0.2, vh=0.66, t_end=1.5)
    fe = analytic.solve(bridge, other)
    assert not refine.whole(an, fe)[1]
    return an, fe, Case(bridge, other, "opensees", {"switching": "full"})


def test_the_first_refined_run_that_matches_to_the_end_is_compared():
    an, fe, case = _pair()
    asked = []

    def run(cases):
        asked.extend(c.options["max_step"] for c in cases)
        # the halved step's run matches the analytic sequence to the end
        return [an for _ in cases]
    out, log = refine.refine({("dynamic", 0.2): case}, {("dynamic", 0.2): (an, fe)}, run)
    assert out[("dynamic", 0.2)][1] is an and asked == [refine.STEPS_S[0]] == [1.25e-4]
    (row,) = log.to_dict("records")
    assert row["whole_history"] and row["refined_step_s"] == 1.25e-4
    assert row["refined_mesh"] == "default"
    assert row["default_horizon_s"] < 1.5 and row["horizon_s"] == 1.5


def test_a_case_no_refinement_resolves_keeps_its_default_run_and_says_so():
    an, fe, case = _pair()
    out, log = refine.refine({("dynamic", 0.2): case}, {("dynamic", 0.2): (an, fe)},
                             lambda cases: [fe for _ in cases])
    assert out[("dynamic", 0.2)][1] is fe
    (row,) = log.to_dict("records")
    assert not row["whole_history"] and row["refined_step_s"] != row["refined_step_s"]
    assert row["steps_tried_s"] == "0.000125, 6.25e-05, 6.25e-05 on 40/20 elements"
    assert row["refined_mesh"] == ""


def test_the_last_try_doubles_the_mesh():
    """Where neither finer step matches, the quartered step on twice the elements is tried
    last, and a match there is kept with its mesh named."""
    an, fe, case = _pair()
    asked = []

    def run(cases):
        asked.extend((c.options["max_step"], c.options.get("elements_per_span"))
                     for c in cases)
        return [an if c.options.get("elements_per_span") else fe for c in cases]
    out, log = refine.refine({("dynamic", 0.2): case}, {("dynamic", 0.2): (an, fe)}, run)
    assert asked == [(1.25e-4, None), (6.25e-5, None), (6.25e-5, 40)]
    assert out[("dynamic", 0.2)][1] is an
    (row,) = log.to_dict("records")
    assert row["whole_history"] and row["refined_mesh"] == "40/20"


def test_a_bridge_files_page_shows_the_refined_run_its_rows_compare(tmp_path):
    """The river-crossing bridge at T = 0.16 s, V/H = 1.5: at OpenSees' default step its
    bounce sequence parts from the analytic one at 0.89 s of 3 s; with the step halved it
    matches to the end, and the page's rows compare that run over the whole history and
    say so (about 15 s)."""
    import json
    from pathlib import Path

    from compare.cli import main
    bridge_file = tmp_path / "river.toml"
    bridge_file.write_text(
        f'name = "river"\nbase = "{Path("examples/river-crossing.toml").resolve()}"\n'
        "[verify]\nperiods = [0.16]\nvh = [1.5]\ncontact = false\npulse = false\n"
        "convergence = false\nshear_keys = false\nrecords = []\n")
    out = tmp_path / "page"
    assert main(["verify", "--bridge", str(bridge_file), "--out", str(out), "--no-cache",
                 "-q"]) == 0
    summary = json.loads((out / "table1.json").read_text())
    (refined,) = summary["refinements"]
    assert refined["default_horizon_s"] < 1.5 and refined["refined_step_s"] == 1.25e-4
    assert all(r["whole_history"] and r["opensees_step_s"] == 1.25e-4
               and r["separations_opensees"] == r["separations_analytic"] > 0
               for r in summary["gated"])
    page = (out / "table1.md").read_text()
    assert "## OpenSees refined where the solvers parted" in page
    assert "over part of the history" not in summary["verdict"]


def test_a_row_compared_over_part_of_a_history_that_is_not_chaotic_is_unresolved():
    """Where the solvers part before the end, the refinements within the budget do not
    match and the case is not chaotic (no statistics compared), nothing compares the rest
    of the history: the row is unresolved with that cause and fails the gate, whatever
    its peaks over the part compared; a chaotic case's row keeps its verdict, with its
    statistics after the horizon, and a whole-history row is untouched."""
    import pandas as pd

    from compare.verify import gates, table1
    from compare.verify.analysis import _after_horizon
    rows = pd.DataFrame({
        "study": ["fixed", "dynamic", "contact"], "period_s": [0.26, 0.2, 0.2],
        "quantity": ["bearing"] * 3, "verdict": ["exact"] * 3,
        "whole_history": [False, False, True], "horizon_s": [2.986, 2.5, 3.0],
        "compared_fraction": [2.986 / 3.0, 2.5 / 3.0, 1.0], "within_tolerance": [True] * 3,
        "gated_difference_pct": [0.1] * 3, "tolerance_pct": [5.0] * 3,
        "difference_pct": [0.1] * 3, "signed_difference_pct": [0.1] * 3,
        "first_separation_within_step": [True] * 3})
    statistics = pd.DataFrame({"study": ["dynamic"], "period_s": [0.2], "within": [True]})
    out = table1.with_convergence(_after_horizon(rows, statistics), pd.DataFrame())
    assert list(out.verdict) == ["unresolved", "exact", "exact"]
    assert list(out.after_horizon) == ["not compared", "statistics", ""]
    (failed,) = gates.row_failures(out)
    assert failed.startswith("fixed, T = 0.26 s, bearing: unresolved: the two solvers' event "
                             "sequences part at 2.986 s of 3 s")
    assert "not chaotic" in failed


def test_a_key_case_whose_collisions_part_is_refined_until_they_match():
    """A shear-key case whose collisions do not match at OpenSees' default step is re-run
    finer; the first run whose collisions match (count, first start, peak force) is the
    one its row compares, and the log names its step. The stand-in for OpenSees is the
    analytic solver at V/H 1.6 against 1.5 (the collisions part), the refined one the
    analytic solution itself."""
    from compare.verify import demands, gates
    from compare.verify.analysis import refined_keys
    bridge = Bridge.baseline()
    cases = demands.cases(bridge, ((0.2, 1.5),))
    an = cases[("keys", "analytic", 0.2, 1.5)].run()
    other = cases[("keys", "opensees", 0.2, 1.5)]
    fe = analytic.solve(bridge, GroundMotion.harmonic(0.2, vh=1.6),
                        **{k: v for k, v in other.options.items() if k != "max_step"})
    done = {("keys", "analytic", 0.2, 1.5): an, ("keys", "opensees", 0.2, 1.5): fe}
    assert demands.failing(done) == [(0.2, 1.5)]
    asked = []

    def run(todo):
        asked.extend(c.options["max_step"] for c in todo)
        return [fe if c.options["max_step"] == refine.STEPS_S[0] else an for c in todo]
    keys, log = refined_keys(done, cases, run)
    assert asked == list(refine.STEPS_S)
    assert keys[("keys", "opensees", 0.2, 1.5)] is an
    (row,) = log.to_dict("records")
    assert row["whole_history"] and row["refined_step_s"] == refine.STEPS_S[1]
    assert row["vh"] == 1.5 and row["study"] == "keys"
    assert gates.key_failures(demands.table(keys)) == []
    from compare.render.report import key_refine_sentence
    (said, _) = key_refine_sentence(log)
    assert "T = 0.2 s, V/H = 1.5: matched at a step of 6.25e-05 s, compared below" in said
    # a case that matches at its default step is not re-run
    assert refined_keys(keys, cases, run)[1].empty


def test_a_study_out_of_its_asymptotic_range_that_leaves_a_row_unresolved_gets_a_finer_level():
    """Only the studies of an unresolved row (its uncertainty beyond its tolerance) that are
    out of their asymptotic range, or whose own uncertainty is more than half the
    tolerance, get the finer level; a resolved row, or one a window left unresolved, none."""
    import pandas as pd

    from compare.verify import convergence, table1
    gated = pd.DataFrame([
        dict(study="fixed", period_s=0.26, quantity="bearing", verdict="unresolved",
             tolerance_pct=5.0, unresolved_cause=""),
        dict(study="fixed", period_s=0.26, quantity="pier top", verdict="exact",
             tolerance_pct=2.0, unresolved_cause=""),
        dict(study="dynamic", period_s=0.5, quantity="bearing", verdict="unresolved",
             tolerance_pct=5.0, unresolved_cause="the solvers part at 1.2 s"),
    ])
    conv = pd.DataFrame([
        dict(study="fixed", period_s=0.26, quantity="bearing", fe_step_gci_pct=1.0,
             fe_step_convergence_class="monotone", fe_mesh_error_pct=42.0,
             fe_mesh_convergence_class="oscillatory"),
        dict(study="fixed", period_s=0.26, quantity="pier top", fe_step_gci_pct=9.0,
             fe_step_convergence_class="divergent", fe_mesh_error_pct=0.1,
             fe_mesh_convergence_class="monotone"),
        dict(study="dynamic", period_s=0.5, quantity="bearing", fe_step_gci_pct=9.0,
             fe_step_convergence_class="divergent", fe_mesh_error_pct=9.0,
             fe_mesh_convergence_class="divergent"),
    ])
    assert convergence.to_refine(gated, conv) == {("fixed", 0.26): {"mesh"}}
    cases = convergence.finer_cases(Bridge.baseline(), table1.FIXED, 0.2, {"mesh", "step"})
    assert {key: (case.options.get("max_step"), case.options.get("elements_per_span"))
            for key, case in cases.items()} == {
        ("fixed", "step", convergence.FINER_STEP_S, 0.2): (3.125e-5, None),
        ("fixed", "mesh", 80, 0.2): (None, 80)}


def test_the_analytic_uncertainty_is_that_of_the_modes_the_compared_run_used():
    """A drawn three-span bridge's bearing peak at 5, 10 and 20 modes: 28.83, 20.83 and
    20.84 mm. Its compared run had 10 modes (its modal check doubled them), so its
    uncertainty is 0.07 %, not the 5-mode run's 38 %, which had left the row unresolved."""
    from compare.verify import convergence
    modes = [28.8274, 20.8289, 20.8435]
    assert convergence.modes_error(modes, 5) == pytest.approx((28.8274 - 20.8435) / 20.8435)
    assert convergence.modes_error(modes, 10) == pytest.approx((20.8435 - 20.8289) / 20.8435)
    # at the most modes studied or more: the change of the next fewer bounds it
    assert convergence.modes_error(modes, 20) == convergence.modes_error(modes, 40) \
        == convergence.modes_error(modes, 10)
