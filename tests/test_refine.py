"""OpenSees refined where the two solvers' event sequences part (compare.verify.refine): the
first refined run that matches the analytic sequence to the end replaces the default one;
where none does within the budget, the default run stays and the log says how far each got."""
import analytic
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
    assert row["default_horizon_s"] < 1.5 and row["horizon_s"] == 1.5


def test_a_case_no_refinement_resolves_keeps_its_default_run_and_says_so():
    an, fe, case = _pair()
    out, log = refine.refine({("dynamic", 0.2): case}, {("dynamic", 0.2): (an, fe)},
                             lambda cases: [fe for _ in cases])
    assert out[("dynamic", 0.2)][1] is fe
    (row,) = log.to_dict("records")
    assert not row["whole_history"] and row["refined_step_s"] != row["refined_step_s"]
    assert row["steps_tried_s"] == "0.000125, 6.25e-05"
