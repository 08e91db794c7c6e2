"""The audit: a fit recovers parameters from targets the model made itself, the
closed-form pre-checks against hand-worked values, targets files read, written and refused.
No test here asserts agreement with the paper."""
import dataclasses
import math

import pytest

import analytic
from bridge import Bridge, GroundMotion, read_bridge, write_bridge
from compare.audit import fit as audit, paper, precheck, targets as targets_file
from compare.run import sweep
from compare.run.cases import process_pool

TRUE = {"pier_height": 8.0, "girder_inertia_vertical": 20.0}


def _made_by_the_model():
    """Three targets computed from the model at `TRUE`: two periods and a contact-state peak."""
    bridge = Bridge.baseline().replace(**TRUE)
    peak = analytic.solve(bridge, GroundMotion.harmonic(0.3, vh=0.0), switching="none")
    return (
        paper.Target("horizontal period", float(analytic.periods(bridge, "horizontal",
                                                                 "contact", 1)[0]),
                     "period", ("horizontal", "contact")),
        paper.Target("vertical period", float(analytic.periods(bridge, "vertical",
                                                               "contact", 1)[0]),
                     "period", ("vertical", "contact")),
        paper.Target("pier top", peak.peak("pier_top_y"), "peak", ("pier_top_y",),
                     dict(period=0.3, vh=0.0), dict(switching="none")),
    )


@pytest.mark.slow          # 34 s: every trial a new bridge whose modes the one model prepares
def test_a_fit_recovers_the_parameters_that_made_its_targets():
    pool = process_pool(2)
    try:
        evaluator = audit.Evaluator(Bridge.baseline(), lambda items: sweep.run(
            items, executor=pool, cache=None, progress=False,
            failures="keep").to_dict(orient="records"))
        result = audit.fit(evaluator, _made_by_the_model(),
                           {k: audit.BOUNDS[k] for k in TRUE},
                           audit.Budget(starts=2, popsize=6, maxiter=25, polish=True))
    finally:
        pool.shutdown()
    for name, value in TRUE.items():
        assert result.best[name] == pytest.approx(value, rel=0.01), name
    assert all(abs(r) < 0.005 for r in result.residuals.values())
    assert result.basin == 2                         # both starts found it
    assert result.agreed and result.rounds == 1      # so no second round was run


def test_residuals_and_readings():
    t = paper.Target("d", 0.1, "peak", paper.RELATIVE)
    assert audit.best_reading(t, [0.2, 0.11]) == (1, pytest.approx(math.log(1.1)))
    count = paper.Target("n", 0, "separations")
    assert audit.log_residual(count, 3) == pytest.approx(math.log(4.0))
    assert audit.log_residual(t, None) == pytest.approx(math.log(audit.MISS))
    assert audit.relative_residual(paper.Target("n", 7, "separations"), 9) == pytest.approx(2 / 7)
    # the parabola through the largest and its neighbours finds a peak between the samples
    values = [-(T - 0.27) ** 2 for T in paper.PEAK_PERIODS_S]
    assert audit._peak_at(values) == pytest.approx(0.27, abs=1e-9)
    spans = [-(L - 37.0) ** 2 for L in paper.PEAK_SPANS_M]
    assert audit._peak_at(spans, paper.PEAK_SPANS_M) == pytest.approx(37.0, abs=1e-9)


def test_basin_counts_the_starts_at_the_optimum():
    best = {"a": 1.0}
    starts = [(0.010, {"a": 1.0}), (0.0105, {"a": 1.02}), (0.010, {"a": 2.0}), (0.5, {"a": 1.0})]
    assert audit.basin(starts, 0.010, best) == 2


# ---- closed-form pre-checks against hand-worked values ----------------------------------------
def test_pier_height_from_moment_by_hand():
    # 3 x 30e9 x 0.760 x 0.0474 / 8.38e6 = 386.9, sqrt = 19.67 m
    I = 3.09**2 / (4 * math.pi)
    assert precheck.pier_height_from_moment(8.38e6, 0.0474, 30e9, I) == pytest.approx(19.67, abs=0.01)


def test_bearing_statics_by_hand():
    """Two 40 m spans, w = 2600 x 6.3 x 9.81 = 160 688 N/m, EI = 12.1e9 x 13: alone the
    girder sags 5 w (80)^4 / 384 EI = 0.5450 m at midspan, and a unit force there lifts it by
    80^3 / 48 EI = 6.781e-8 m/N. On K_z = 2e6 N/m (in series with the pier's EA/H =
    1.545e10 N/m) the bearing takes 0.5450 / (6.781e-8 + 5.0e-7 + 6.47e-11) = 0.9594 MN and
    is compressed by 0.4797 m; a rigid support would take 1.25 w L = 8.034 MN."""
    c = precheck.bearing_static(Bridge.baseline(), 2.0e6)
    assert c.force == pytest.approx(0.9594e6, rel=1e-3)
    assert c.compression == pytest.approx(0.4797, rel=1e-3)
    assert c.rigid_force == pytest.approx(8.034e6, rel=1e-3)


def test_rayleighs_period_is_the_models_period():
    """The Rayleigh estimate on the static shape against the exact first vertical mode."""
    for K in (2e6, 2e9):
        bridge = Bridge.baseline().replace(bearing_kz=K)
        exact = float(analytic.periods(bridge, "vertical", "contact", 1)[0])
        assert precheck.bearing_static(bridge).period == pytest.approx(exact, rel=0.01)
    T = precheck.bearing_static(Bridge.baseline()).period
    assert precheck.stiffness_for_period(Bridge.baseline(), T) == pytest.approx(2e9, rel=1e-6)


def test_single_mode_periods_recover_a_known_mode():
    rows = {T: precheck.steady_amplitude(0.3, T, 5.1, 0.02) for T in (0.1, 0.2, 0.4)}
    check = precheck.table1_periods(rows, 0.02)
    assert check.common == pytest.approx(0.3, rel=1e-6)
    assert all(any(abs(r - 0.3) < 1e-6 for r in roots) for roots in check.pairs.values())
    # ratios no single mode can give: the middle row far below both neighbours
    assert precheck.table1_periods({0.1: 0.05, 0.2: 1e-4, 0.4: 0.05}, 0.02).common is None


def test_implied_capacity():
    assert precheck.implied_capacity(8.38e6, 1.73) == pytest.approx(4.844e6, rel=1e-3)


# ---- targets files -----------------------------------------------------------------------------
EXAMPLE = '''base = "baseline"
[free]
pier_height = [3.0, 30.0]
[[target]]
name = "pier top at T = 0.2 s"
value = 0.0474
quantity = "peak"
column = "pier_top_y"
motion = { period = 0.2, vh = 0.65 }
options = { switching = "paper" }
[[target]]
name = "vertical period"
value = 0.23
quantity = "period"
column = "vertical/contact"
group = "periods"
'''


def test_a_targets_file_round_trips(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(EXAMPLE)
    first = targets_file.read(path)
    assert first.free == {"pier_height": (3.0, 30.0)}
    assert [g.name for g in first.groups] == ["targets", "periods"]
    assert first.targets[0].options == {"switching": "paper"}
    again = targets_file.read(targets_file.write(first, tmp_path / "again.toml"))
    assert again.targets == first.targets and again.free == first.free
    assert [g.name for g in again.groups] == [g.name for g in first.groups]


BAD = [
    ("nope = 1\n" + EXAMPLE, 1, "nope", "unknown key"),
    (EXAMPLE.replace('pier_height = [3.0, 30.0]', 'pier_hieght = [3.0, 30.0]'), 3,
     "free.pier_hieght", "unknown parameter"),
    (EXAMPLE.replace('[3.0, 30.0]', '[30.0, 3.0]'), 3, "free.pier_height", "0 < lower < upper"),
    (EXAMPLE.replace('quantity = "peak"', 'quantity = "peek"'), 7, "target[0].quantity",
     "must be one of"),
    (EXAMPLE.replace('value = 0.0474', 'value = "big"'), 6, "target[0].value",
     "a finite number"),
    (EXAMPLE.replace('value = 0.0474', 'value = inf'), 6, "target[0].value",
     "a finite number"),
    (EXAMPLE.replace('[3.0, 30.0]', '[3.0, inf]'), 3, "free.pier_height", "finite numbers"),
    (EXAMPLE.replace('pier_height = [3.0, 30.0]', 'bearing_damping_ratio = [0.01, 2.0]'), 3,
     "free.bearing_damping_ratio", "the bound 2.0 is outside the parameter's range"),
    (EXAMPLE.replace('column = "pier_top_y"', 'column = "pier_top"'), 8, "target[0].column",
     "columns must be"),
    (EXAMPLE.replace('vh = 0.65 }', 'vh = 0.65, speed = 3 }'), 9, "target[0].motion",
     "speed"),
    (EXAMPLE.replace('switching = "paper"', 'switching = "sometimes"'), 10,
     "target[0].options", "switching"),
    (EXAMPLE.replace('group = "periods"\n', 'grup = "periods"\n'), 16, "target[1].grup",
     "unknown key"),
    (EXAMPLE.replace('base = "baseline"', 'base = "nowhere.toml"'), 1, "base", "neither"),
    (EXAMPLE.replace('value = 0.0474', 'value = 47.4\nunit = "kN"'), 7, "target[0].unit",
     "unit 'kN' is a force, not a length"),
]


def test_a_targets_value_is_read_in_its_unit(tmp_path):
    """A target's `unit` is converted to the SI unit of its quantity: mm for a peak
    displacement, ms for a period."""
    path = tmp_path / "t.toml"
    path.write_text(EXAMPLE.replace('value = 0.0474', 'value = 47.4\nunit = "mm"')
                    .replace('value = 0.23', 'value = 230\nunit = "ms"'))
    values = [t.value for t in targets_file.read(path).targets]
    assert values == [pytest.approx(0.0474, rel=1e-12), pytest.approx(0.23, rel=1e-12)]


@pytest.mark.parametrize("text, line, key, words", BAD)
def test_malformed_targets_files_are_refused_with_file_line_and_key(tmp_path, text, line, key,
                                                                     words):
    path = tmp_path / "t.toml"
    path.write_text(text)
    with pytest.raises(targets_file.TargetsFileError) as err:
        targets_file.read(path)
    message = str(err.value)
    assert message.startswith(f"{path}: line {line}: {key}"), message
    assert words in message


def test_the_paper_targets_are_well_formed():
    names = [t.name for g in paper.GROUPS for t in g.targets]
    assert len(names) == len(set(names)) >= 20
    for group in paper.GROUPS:
        assert set(group.free) <= set(audit.BOUNDS)


def test_the_audit_command_on_a_users_targets(tmp_path, capsys, monkeypatch):
    """`audit --targets`: periods only (no case to run), two groups, so the conflict
    matrix and the joint fit are there too; the JSON has `best` and `residuals`."""
    import json

    from compare.cli import main
    from compare.render import report
    monkeypatch.setattr(report, "REPORTS", tmp_path)
    path = tmp_path / "mine.toml"
    path.write_text('base = "baseline"\n[free]\npier_height = [3.0, 30.0]\n'
                    'girder_inertia_vertical = [2.0, 60.0]\n'
                    '[[target]]\nname = "horizontal period"\nvalue = 0.40\n'
                    'quantity = "period"\ncolumn = "horizontal/contact"\ngroup = "h"\n'
                    '[[target]]\nname = "vertical period"\nvalue = 0.30\n'
                    'quantity = "period"\ncolumn = "vertical/contact"\ngroup = "v"\n')
    assert main(["audit", "--targets", str(path), "--no-cache", "--quiet", "--starts", "2"]) == 0
    summary = json.loads((tmp_path / "audit_mine" / "audit.json").read_text())
    assert set(summary["best"]) == {"pier_height", "girder_inertia_vertical"}
    assert set(summary["residuals"]) == {"horizontal period", "vertical period"}
    assert all(abs(r) < 0.05 for r in summary["residuals"].values())
    assert summary["groups"]["h"]["met"] and "h|v" in summary["conflicts"]
    page = (tmp_path / "audit_mine" / "audit.md").read_text()
    assert "## Conflict matrix" in page and "Closed-form pre-checks" not in page
    bridge = read_bridge(tmp_path / "audit_mine" / "audit_bridges" / "h.toml")
    assert bridge.pier(1).pier_height == pytest.approx(
        summary["groups"]["h"]["best"]["pier_height"])
    # with its progress bar, the run says which group it fits and how far it has come
    capsys.readouterr()
    assert main(["audit", "--targets", str(path), "--no-cache", "--starts", "1",
                 "--rounds", "1", "--refine-steps", "0", "--no-pairs"]) == 0
    said = capsys.readouterr().err
    assert "h: " in said and "v: " in said and "parameter sets so far" in said


@pytest.mark.slow          # 15 s, as the fit above (the README's audit command runs in CI)
def test_a_base_on_the_command_line_is_used_and_named_and_alternatives_can_be_off(
        tmp_path, monkeypatch):
    """--bridge with --targets replaces the file's base (and the page and JSON say which);
    --no-alternatives fits the targets' options as given only; `best_alternative` names
    the alternative that won."""
    import json

    from compare.cli import main
    from compare.render import report
    monkeypatch.setattr(report, "REPORTS", tmp_path)
    write_bridge(Bridge.baseline().replace(span=30.0, variant="short30"), tmp_path / "b.toml")
    path = tmp_path / "own.toml"
    path.write_text('base = "baseline"\n[free]\npier_height = [3.0, 30.0]\n'
                    '[[target]]\nname = "pier top"\nvalue = 0.02\nquantity = "peak"\n'
                    'column = "pier_top_y"\nmotion = { period = 0.3, vh = 0.0 }\n'
                    'options = { switching = "none" }\n')
    assert main(["audit", "--targets", str(path), "--bridge", str(tmp_path / "b.toml"),
                 "--no-cache", "--quiet", "--starts", "2", "--no-alternatives"]) == 0
    summary = json.loads((tmp_path / "audit_own" / "audit.json").read_text())
    assert summary["base"] == "short30"
    assert summary["best_alternative"] == "as given"
    assert list(summary["groups"]["targets"]["alternatives"]) == ["as given"]
    assert isinstance(summary["agreed"], bool)
    page = (tmp_path / "audit_own" / "audit.md").read_text()
    assert "Base bridge: `short30`" in page
    fitted = read_bridge(tmp_path / "audit_own" / "audit_bridges" / "targets.toml")
    assert fitted.span == (30.0, 30.0)               # the base given, not the file's


def test_a_search_budget_is_checked():
    with pytest.raises(ValueError, match=r"Budget\.rounds must be an integer >= 1"):
        audit.Budget(rounds=0)


def _sway_of(bridge):
    """The first horizontal period of `bridge` and its pier-top peak under a harmonic
    motion at 0.3 s, bearings bonded: two targets that weigh its pier height and its cap
    mass differently."""
    peak = analytic.solve(bridge, GroundMotion.harmonic(0.3, vh=0.0), switching="none")
    return (paper.Target("h period", float(analytic.periods(bridge, "horizontal", "contact",
                                                            1)[0]),
                         "period", ("horizontal", "contact")),
            paper.Target("pier top", peak.peak("pier_top_y"), "peak", ("pier_top_y",),
                         dict(period=0.3, vh=0.0), dict(switching="none")))


def _evaluator():
    return audit.Evaluator(Bridge.baseline(), lambda items: sweep.run(
        items, cache=None, progress=False, failures="keep").to_dict(orient="records"))


FREE = {k: audit.BOUNDS[k] for k in ("pier_height", "cap_mass")}


def test_a_fit_goes_on_to_the_targets_precision():
    """Where an evolution stopped short of the targets (the issue's case: 9.375 m and
    1.95e5 kg for a 9 m pier under a 3e5 kg cap, at percent residuals), the local search
    (`audit.refine`) carries it on until every target is met within the targets'
    precision, so that the bridge that made them is found; the targets determine it
    there (`parameter_spread`)."""
    made = Bridge.baseline().replace(pier_height=9.0, cap_mass=3e5)
    targets, evaluator = _sway_of(made), _evaluator()
    names, start = list(FREE), {"pier_height": 9.375, "cap_mass": 1.95e5}
    bounds = [(math.log(lo), math.log(hi)) for lo, hi in FREE.values()]
    before = audit.largest_residual(targets, evaluator.values(targets, [start])[0])
    assert before > 0.01
    (cost, best, miss), = audit.refine(evaluator, targets, names, bounds, [(1.0, start)],
                                       audit.Budget())
    assert miss <= 1e-3
    assert best["pier_height"] == pytest.approx(9.0, rel=0.01)
    assert best["cap_mass"] == pytest.approx(3e5, rel=0.05)
    spread = audit.parameter_spread(evaluator, targets, names, best, 1e-3)
    assert max(spread.values()) <= audit.SAME_PARAMETER


def test_a_fit_the_targets_do_not_determine_says_so():
    """One period cannot pin down a pier height and a cap mass (a line of optima): every
    start meets it, wherever on the line it ends, so the fit says the targets do not
    determine the parameters rather than naming one of them as the answer, and runs no
    more starts (more cannot determine what the targets do not)."""
    target = _sway_of(Bridge.baseline().replace(pier_height=9.0, cap_mass=3e5))[:1]
    result = audit.fit(_evaluator(), target, FREE,
                       audit.Budget(starts=2, popsize=4, maxiter=3, rounds=2))
    assert result.reached
    assert result.spread == {"pier_height": math.inf, "cap_mass": math.inf}
    assert not result.determined and not result.agreed and result.rounds == 1


def test_a_fit_that_cannot_meet_its_targets_says_it_did_not():
    """Two targets no bridge meets at once (the same period asked as two values 20 %
    apart): the fit ends at the compromise and says it missed the precision."""
    a, = _sway_of(Bridge.baseline())[:1]
    targets = (a, dataclasses.replace(a, name="again", value=1.2 * a.value))
    result = audit.fit(_evaluator(), targets, {"pier_height": audit.BOUNDS["pier_height"]},
                       audit.Budget(starts=2, popsize=4, maxiter=3, rounds=1))
    assert not result.reached and result.largest_residual_pct > 5.0


def test_a_precision_is_checked():
    with pytest.raises(ValueError, match=r"Budget\.tolerance must be a relative precision"):
        audit.Budget(tolerance=0.0)
    with pytest.raises(ValueError, match=r"Budget\.refine_steps must be an integer >= 0"):
        audit.Budget(refine_steps=-1)


def test_a_fits_cases_are_told_apart_without_a_mode_search_in_the_calling_process(
        monkeypatch):
    """Every parameter set of a fit is a bridge not seen before: keying its cases by their
    resolved options would search its modes in the main process (for the default step),
    serially, before the workers search them again."""
    from compare.run import cases as cases_module

    def resolved(case):
        raise AssertionError("an option resolved in the calling process")
    monkeypatch.setattr(cases_module, "_resolved", resolved)
    (group,) = [g for g in paper.GROUPS if g.name == "table1"]
    asked = []

    def run(items):
        asked.extend(case for _, case in items)
        return [{"pier_top_y_m": 0.01} for _ in items]
    evaluator = audit.Evaluator(Bridge.baseline(), run)
    params = [{"pier_height": 8.0, "cap_mass": 3e5, "span": 40.0}] * 2
    values = evaluator.values(group.targets, params)
    assert len(asked) == len(group.targets)         # the two equal sets' cases run once
    assert values[0] == values[1] == [[0.01]] * len(group.targets)
