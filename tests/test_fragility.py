"""A fragility study end to end: a tiny suite through both solvers, a refused run listed and
left out of the fit, the page and its files; the study file; the command line."""
import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

from bridge import Bridge
from bridge.contract import ResolutionError
from bridge.records import write_at2
from compare.cli import main
from compare.fragility import LimitState, Study, analysis, page
from compare.fragility.suite import Suite, synthetic_record
from compare.run import solvers

#: four short records of the synthetic kind (6 s: the pulses arrive at 3 to 5 s)
TINY = Suite("tiny", tuple(synthetic_record(i, duration=6.0) for i in range(4)),
             synthetic=True)
STUDY = Study(levels=(0.3, 0.9, 1.5), methods=("stripes", "cloud", "ida"), fe_checks=2,
              vertical_damping_ratio=0.05, bootstrap=20, ida_bisections=1)
#: the run the test's solver refuses: record SYN02 at the top stripe
REFUSED = ("SYN02", 1.5)


class RefusingAnalytic:
    """The analytic solver, refusing the run of `REFUSED` as a solver refuses a case."""

    def __init__(self, solver):
        self.solver = solver

    def __getattr__(self, name):
        return getattr(self.solver, name)

    def solve(self, bridge, motion, **options):
        pga = motion.describe()["pga_h_m_s2"] / 9.80665
        if abs(pga - REFUSED[1]) < 1e-6 and np.allclose(
                motion.ag_h / motion.ag_h.max(), TINY.records[1].motion.ag_h
                / TINY.records[1].motion.ag_h.max()):
            raise ResolutionError("refused by the test")
        return self.solver.solve(bridge, motion, **options)


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    real = solvers.get
    patch = pytest.MonkeyPatch()
    patch.setattr(solvers, "get", lambda name: RefusingAnalytic(real(name))
                  if name == "analytic" else real(name))
    try:
        with ThreadPoolExecutor(1) as pool:
            found = analysis.run(STUDY, Bridge.baseline(), executor=pool, cache=None,
                                 progress=False, suite=TINY)
    finally:
        patch.undo()
    found.paths = page.write(found, tmp_path_factory.mktemp("fragility"))
    return found


def test_every_plan_has_its_run(result):
    runs = result.runs
    assert (runs.purpose == "stripe").sum() == 4 * 3
    assert (runs.purpose == "cloud").sum() == 4
    assert (runs.purpose == "ida").sum() > 0
    assert set(runs[runs.solver == "opensees"].purpose) == {"check"}


def test_a_refused_run_is_listed_and_left_out_of_the_fit(result):
    assert [(r["record"], round(r["level"], 6)) for r in result.refused] == [REFUSED]
    assert "refused by the test" in result.refused[0]["error"]
    for ls in result.limit_states:
        runs_at = {round(level, 6): n for level, _, n in ls.fits["stripes"].counts}
        assert runs_at == {0.3: 4, 0.9: 4, 1.5: 3}
    text = result.paths["md"].read_text()
    assert "Runs refused" in text and "refused by the test" in text


def test_opensees_checks_two_stripes_and_agrees_with_the_analytic_solver(result):
    checked = result.runs[result.runs.solver == "opensees"]
    assert len(checked) == 2 and checked["error"].isna().all()
    assert checked.level.nunique() == 2
    assert analysis.unexplained(result) == []
    for ls in result.limit_states:
        assert ls.check.runs == 2
        if np.isfinite(ls.check.ratio_median):
            assert ls.check.ratio_median == pytest.approx(1.0, abs=0.05)
    # the OpenSees rows carry the analytic demands of the same runs on the same grid
    assert checked.analytic_dcr_moment.to_numpy() == pytest.approx(
        checked.dcr_moment.to_numpy(), rel=0.05)


def test_the_fits_follow_the_counts(result):
    pier = next(ls for ls in result.limit_states if ls.name == "pier")
    stripes = pier.fits["stripes"]
    fractions = [k / n for _, k, n in stripes.counts]
    assert fractions == sorted(fractions)
    if stripes.fitted:
        p = [float(np.squeeze(analysis.fit.Lognormal(stripes.median, stripes.beta)
                              .probability(x))) for x, _, _ in stripes.counts]
        assert np.all(np.diff(p) >= 0)
    assert pier.exceedances == int(sum(k for _, k, _ in stripes.counts))


def test_the_page_files_hold_the_result(result):
    paths = result.paths
    for kind in ("md", "csv", "json", "curves", "ida", "spectra"):
        assert paths[kind].exists() and paths[kind].stat().st_size > 0
    table = pd.read_csv(paths["csv"])
    assert len(table) == len(result.runs)
    assert {"record_name", "im_pga_m_s2", "im_sa_t1h_m_s2", "dcr_moment", "horizon_s"} \
        <= set(table.columns)
    data = json.loads(paths["json"].read_text())
    assert [ls["name"] for ls in data["limit_states"]] == [ls.name for ls in
                                                           result.limit_states]
    assert data["vertical_damping_ratio"] == 0.05 and data["synthetic"] is True
    text = paths["md"].read_text()
    assert "synthetic" in text and "4 records" in text
    assert any("4 records" in w for w in result.warnings)


def test_undamped_vertical_modes_are_warned_of():
    study = Study(vertical_damping_ratio=None)
    warnings = analysis._warnings(study, TINY, Bridge.baseline(), [], [])
    assert any("undamped" in w for w in warnings)
    assert not any("undamped" in w for w in analysis._warnings(
        study, TINY, Bridge.baseline().replace(vertical_damping_ratio=0.05), [], []))


def test_a_sentence_states_what_its_fit_found(result):
    for ls in result.limit_states:
        sentence = page._sentence(result, ls)
        stripes = ls.fits["stripes"]
        if stripes.fitted:
            assert f"{stripes.median:.3g}" in sentence
        else:
            assert stripes.error in sentence


@pytest.mark.parametrize("text, words", [
    ("measure = 'pgd'", "intensity measure must be one of"),
    ("levels = [0.5, 0.2]", "levels must be increasing"),
    ("methods = ['stripes', 'monte-carlo']", "methods must be some of"),
    ("fe_checks = -1", "fe_checks must be an integer"),
    ("colour = 'blue'", "unknown keys"),
    ("[[limit_state]]\nname = 'x'\ndemand = 'drift'\nthreshold = 1.0", "demand of 'x'"),
    ("[[limit_state]]\nname = 'x'\ndemand = 'dcr_moment'\nthreshold = 0", "threshold"),
    ("[[limit_state]]\nname = 'x'\ndemand = 'dcr_moment'", "needs name, demand"),
    ("vertical_damping_ratio = 1.5", "vertical_damping_ratio"),
    ("levels = [", "not a valid TOML file"),
])
def test_a_bad_study_file_is_refused_naming_file_and_key(tmp_path, text, words):
    path = tmp_path / "study.toml"
    path.write_text(text + "\n")
    with pytest.raises(ValueError, match=words) as err:
        Study.from_toml(path)
    assert str(path) in str(err.value)


def test_a_study_file_reads_its_limit_states_and_paths(tmp_path):
    (tmp_path / "suite").mkdir()
    path = tmp_path / "study.toml"
    path.write_text("suite = 'suite'\nlevels = [0.2, 0.4]\n[[limit_state]]\nname = 'pier'\n"
                    "demand = 'dcr_moment'\nthreshold = 0.8\n")
    study = Study.from_toml(path)
    assert study.suite == str(tmp_path / "suite")
    assert study.levels == (0.2, 0.4)
    assert study.limit_states == (LimitState("pier", "dcr_moment", 0.8, "study file"),)


def test_a_folder_suite_runs_from_the_shell(tmp_path, capsys):
    folder = tmp_path / "suite"
    folder.mkdir()
    for record in TINY.records:
        for direction, code in (("horizontal", "H1"), ("vertical", "UP")):
            t, a = record.motion.linear_samples(direction)
            write_at2(folder / f"{record.name}_{code}.AT2", float(t[1] - t[0]),
                      a / 9.80665, record.source)
    (folder / "notes.txt.bak").write_text("not a record")
    study = tmp_path / "study.toml"
    study.write_text("levels = [0.3, 1.0]\nmethods = ['stripes']\nbootstrap = 10\n"
                     "vertical_damping_ratio = 0.05\n")
    out = tmp_path / "out"
    assert main(["fragility", str(folder), "--study", str(study), "--fe-checks", "0",
                 "--out", str(out), "--no-cache", "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "pier:" in printed and f"wrote {out / 'fragility.md'}" in printed
    text = (out / "fragility.md").read_text()
    assert "the user's records" in text and "notes.txt.bak" in text
    assert "No run was checked in OpenSees" in text


def test_the_shell_refuses_a_missing_suite(capsys, tmp_path):
    assert main(["fragility", str(tmp_path / "none"), "--no-cache", "--quiet"]) == 2
    assert "not a folder of records" in capsys.readouterr().err


def test_a_new_scale_factor_builds_no_modes():
    # the trial space is built once per bridge (and number of modes, which the modal check
    # may double on a run that lifts off), each state's modes and modal system when a run
    # first enters it: a stripe is a new amplitude, and running the stripes again builds
    # nothing
    import analytic
    from analytic import trial
    bridge = Bridge.baseline().replace(vertical_damping_ratio=0.05)
    motion = TINY.records[0].motion
    factors = (1.0, 0.5, 2.0, 3.0)
    for factor in factors:
        analytic.solve(bridge, motion.scaled(factor), shear_keys=True, modal_check=False)
    spaces = [trial.trial_space(bridge, d, 5) for d in ("vertical", "horizontal")]
    # the states' modes live on their spaces (`Space.derived_from`)
    built = [dict(space.derived) for space in spaces]
    assert all(built)
    misses = trial._trial_space.cache_info().misses
    for factor in factors:
        analytic.solve(bridge, motion.scaled(factor), shear_keys=True, modal_check=False)
    assert trial._trial_space.cache_info().misses == misses
    assert all(trial.trial_space(bridge, d, 5) is space
               for d, space in zip(("vertical", "horizontal"), spaces))
    for space, before in zip(spaces, built):
        assert space.derived.keys() == before.keys()
        assert all(space.derived[k] is v for k, v in before.items())


@pytest.mark.parametrize("measure", ["pga_v", "sa_t1v"])
def test_a_vertical_measure_of_records_without_a_vertical_is_refused(measure):
    """It failed inside numpy ("Geometric sequence cannot include zero"): refused naming
    the measure and the records, before any run."""
    import dataclasses

    from compare.fragility.suite import SuiteRecord
    from bridge import GroundMotion
    flat = tuple(SuiteRecord(r.name, GroundMotion.sampled(
        r.motion.time, r.motion.ag_h, np.zeros_like(r.motion.ag_h)), r.source)
        for r in TINY.records)
    suite = dataclasses.replace(TINY, records=flat)
    with pytest.raises(ValueError, match=rf"measure = '{measure}'.* is zero for 4 of the 4 "
                                         r"records \(SYN01"):
        analysis.run(Study(measure=measure, levels=None), Bridge.baseline(), suite=suite)


def test_a_curve_beyond_what_the_runs_show_is_marked_an_extrapolation():
    """A median past the largest IM run, or a cloud regression of a limit state no run
    reached (a curve drawn from no exceedance), is an extrapolation of the demand model:
    the fit says so, and the figure draws it faint and labelled."""
    groups = [(0.2, 0.1), (0.4, 0.2), (0.8, 0.4)]

    def fitter(g):
        x, d = np.array(g).T
        return analysis.fit.fit_cloud(x, d).fragility(1.0)
    never = analysis._summary("cloud", fitter, groups, 0, largest=0.8, reached=False)
    assert never.fitted and never.extrapolated and "no run reached" in never.note
    assert never.median > 0.8 and "extrapolated beyond the largest IM run" in never.note
    within = analysis._summary("cloud", lambda g: analysis.fit.Lognormal(0.5, 0.4), groups,
                               0, largest=0.8)
    assert not within.extrapolated


def test_the_summary_line_says_an_extrapolated_median_and_an_empty_panel_says_why(
        result, monkeypatch, tmp_path):
    import dataclasses

    from compare.cli import fragility_line
    ls = result.limit_states[0]
    far = dataclasses.replace(ls, fits={**ls.fits, "stripes": analysis.FitSummary(
        "stripes", median=10 * max(result.levels), beta=0.5)})
    assert "(extrapolated beyond the largest level run, 1.5 g)" in fragility_line(result, far)
    unreached = dataclasses.replace(ls, fits={"stripes": analysis.FitSummary(
        "stripes", error="not reached by any of the 12 runs up to IM = 1.5")},
        check=analysis.Check())
    said = []
    from matplotlib.axes import Axes
    real = Axes.text
    monkeypatch.setattr(Axes, "text", lambda self, *a, **k: said.append(a[2]) or
                        real(self, *a, **k))
    page.plot_curves(dataclasses.replace(result, limit_states=[unreached]),
                     tmp_path / "curves.png")
    assert said and "not reached by any of the 12 runs up to IM = 1.5 g" in " ".join(
        said[0].split())


def test_a_band_too_wide_to_read_is_drawn_as_its_medians_range_and_the_title_says_it_once(
        result, monkeypatch, tmp_path):
    """A fit from a few runs has a 90 % band over most of the panel (its median's range
    over more than half the IM axis): shaded, it hides the suite's curves and says only
    "few runs", so it is drawn as its median's 90 % range at P = 0.5; a narrow band stays
    shaded. The figure's title names the suite's records once
    (a suite named "synthetic" was called "synthetic (synthetic)")."""
    import dataclasses

    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    grid = np.linspace(0.01, 2.0, 200)
    drawn = {"fill": 0, "range": []}
    monkeypatch.setattr(Axes, "fill_between",
                        lambda self, *a, **k: drawn.__setitem__("fill", drawn["fill"] + 1))
    monkeypatch.setattr(Axes, "errorbar",
                        lambda self, x, y, xerr=None, **k: drawn["range"].append((x, xerr)))
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    rng = np.random.default_rng(1)
    spread = zip(np.exp(rng.normal(0.0, 0.8, 200)), rng.uniform(0.1, 1.5, 200))
    wide = analysis.FitSummary("stripes", median=1.0, beta=0.4, median_band=(0.3, 3.0),
                               draws=[(float(m), float(b)) for m, b in spread])
    close = np.exp(rng.normal(0.0, 0.02, 200))
    narrow = analysis.FitSummary("stripes", median=1.0, beta=0.4, median_band=(0.95, 1.05),
                                 draws=[(float(m), 0.4) for m in close])
    assert page._curve(ax, wide, grid, "C3", "OpenSees subset fit")
    assert drawn["fill"] == 0 and len(drawn["range"]) == 1
    x, ((below,), (above,)) = drawn["range"][0]
    assert x == [1.0] and (below, above) == pytest.approx((0.7, 2.0))
    assert page._curve(ax, narrow, grid, "C0", "analytic, stripes fit")
    assert drawn["fill"] == 1 and len(drawn["range"]) == 1
    plt.close(fig)
    titles = []
    monkeypatch.setattr(Figure, "suptitle", lambda self, t, **k: titles.append(t))
    named = dataclasses.replace(result, suite=dataclasses.replace(
        result.suite, name="synthetic", synthetic=True))
    page.plot_curves(named, tmp_path / "curves.png")
    assert titles[0].count("synthetic") == 1
    assert f"{len(result.suite.records)} records" in titles[0]


def test_exceedances_past_the_piers_capacity_are_marked_outside_the_models_validity(result):
    """An exceedance that came only after its run's elastic pier reached M_u (DCR_M = 1) is
    of a pier the bridge would not have: counted per limit state, and the page says so.
    The pier's own capacity limit state is reached at that instant, never after it."""
    stripes = result.runs[(result.runs.purpose == "stripe") & result.runs.error.isna()] \
        if "error" in result.runs else result.runs[result.runs.purpose == "stripe"]
    capacity = stripes.t_past_capacity_s.to_numpy(dtype=float)
    assert np.isfinite(capacity).any(), "no run of the tiny suite passes M_u"
    marked = 0
    for ls in result.limit_states:
        first = stripes[f"t_{ls.name}_s"].to_numpy(dtype=float)
        hit = np.isfinite(first)
        assert ls.past_capacity == int(np.sum(np.isfinite(capacity[hit])
                                              & (first[hit] > capacity[hit])))
        if ls.demand == "dcr_moment" and ls.threshold == 1.0:
            assert ls.past_capacity == 0
        sentence = page._sentence(result, ls)
        assert ("Outside the reduced model's validity" in sentence) == (ls.past_capacity > 0)
        marked += ls.past_capacity
    assert marked > 0
