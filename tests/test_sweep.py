"""The sweep runner: grid -> tidy table, disk cache, any executor, Dask."""
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import pandas as pd
import pytest

from compare.cli import main
from compare.run import sweep_file
from compare.run.sweep import Sweep, SweepError, case_hash, run

GRID = Sweep("test", motion={"period": [0.1, 0.4], "vh": [0.65, 0.0]},
             bridge={"span": [35.0, 40.0]}, options={"switching": ["full"]})


@pytest.fixture(scope="module")
def pooled(tmp_path_factory):
    cache = tmp_path_factory.mktemp("cache")
    with ProcessPoolExecutor(max_workers=2) as pool:
        table = run(GRID, executor=pool, cache=cache, progress=False, chunk=3)
    return table, cache


def test_one_row_per_case_with_the_parameters_as_columns(pooled):
    table, _ = pooled
    assert len(table) == GRID.size == 8
    assert {"period", "vh", "span", "switching", "solver", "girder_y_m", "separations"} \
        <= set(table.columns)
    assert not table.duplicated(["period", "vh", "span"]).any()
    # a physical sanity check on the rows: no vertical excitation, no separation
    assert (table[table.vh == 0.0].separations == 0).all()


def test_warm_cache_recomputes_nothing(pooled):
    table, cache = pooled

    class Refuses(ThreadPoolExecutor):
        def submit(self, *args, **kwargs):
            raise AssertionError("a cached case was recomputed")

    again = run(GRID, executor=Refuses(), cache=cache, progress=False)
    pd.testing.assert_frame_equal(table, again)


def test_changed_parameter_changes_the_hash():
    (_, a), (_, b) = GRID.cases()[:2]
    assert case_hash(a) != case_hash(b)
    assert case_hash(a) == case_hash(GRID.cases()[0][1])


def test_dask_local_cluster_gives_the_same_table(pooled):
    """Through `dask_executor(address)`, as `--scheduler ADDRESS` does, on loopback."""
    distributed = pytest.importorskip("distributed")
    from compare.run.sweep import dask_executor
    table, _ = pooled
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None, processes=True) as cluster:
        executor = dask_executor(cluster.scheduler_address)
        try:
            dasked = run(GRID, executor=executor, cache=None, progress=False, chunk=3)
        finally:
            distributed.default_client().close()
    pd.testing.assert_frame_equal(table, dasked)


def test_bad_grids_are_refused_naming_the_field():
    with pytest.raises(ValueError, match="Sweep.motion must list 'period'"):
        Sweep("x", motion={"amplitude": [1.0]})
    with pytest.raises(ValueError, match="Sweep.bridge.span must be a non-empty list"):
        Sweep("x", motion={"period": [0.2]}, bridge={"span": 30.0})
    with pytest.raises(ValueError, match="Bridge.span must be > 0"):
        Sweep("x", motion={"period": [0.2]}, bridge={"span": [-1.0]}).cases()


def test_cli_runs_a_toml_sweep(tmp_path, capsys):
    spec = tmp_path / "mine.toml"
    spec.write_text('name = "mine"\n[motion]\nperiod = [0.1, 0.5]\n[options]\nn_modes = [5]\n')
    out = tmp_path / "mine.csv"
    assert main(["sweep", str(spec), "--out", str(out), "--quiet", "--no-cache"]) == 0
    table = pd.read_csv(out)
    assert list(table.period_s) == [0.1, 0.5]           # each input with its unit
    assert "n_modes" in table.columns and "period" not in table.columns
    assert sweep_file.read(spec).sweep.name == "mine"


def test_cli_refuses_a_bad_toml_with_exit_2(tmp_path, capsys):
    spec = tmp_path / "bad.toml"
    spec.write_text("[motion]\namplitude = [1.0]\n")
    assert main(["sweep", str(spec), "--quiet"]) == 2
    assert "period" in capsys.readouterr().err


def test_a_failing_case_is_named(tmp_path):
    """A case that fails inside a worker (here a motion too short for one step) is reported
    with its parameters, not as a bare traceback from the pool."""
    bad = Sweep("bad", motion={"period": [0.2], "t_end": [0.0005]},
                options={"dt": [0.001]})
    with ThreadPoolExecutor(max_workers=1) as pool, \
            pytest.raises(SweepError, match=r"(?s)1 of 1 sweep cases failed.*'t_end': 0\.0005.*"
                                            r"ValueError: the motion ends at t_end = 0\.0005 s"):
        run(bad, executor=pool, cache=None, progress=False)


def test_run_all_reads_cached_responses_back(tmp_path, monkeypatch):
    """The verify runner's response cache: a second run computes nothing and gives the same
    responses; a changed case is computed."""
    from bridge import Bridge, GroundMotion
    from compare.run.cases import Case, run_all
    base = Bridge.baseline()
    cases = [Case(base, GroundMotion.harmonic(T, t_end=0.4), "analytic") for T in (0.2, 0.3)]
    with ThreadPoolExecutor(1) as pool:
        first = run_all(cases, progress=False, executor=pool, cache=tmp_path)
    assert len(list(tmp_path.glob("*.pkl"))) == 2

    def refuse(self):
        raise AssertionError("recomputed a cached case")

    monkeypatch.setattr(Case, "run", refuse)
    with ThreadPoolExecutor(1) as pool:
        again = run_all(cases, progress=False, executor=pool, cache=tmp_path)
    for a, b in zip(first, again):
        pd.testing.assert_frame_equal(a.frame, b.frame)
        assert a.events == b.events
    changed = [Case(base, GroundMotion.harmonic(0.25, t_end=0.4), "analytic")]
    with ThreadPoolExecutor(1) as pool, pytest.raises(AssertionError, match="recomputed"):
        run_all(changed, progress=False, executor=pool, cache=tmp_path)


def test_a_cached_row_is_checked_for_every_summary_key():
    """compare.run.sweep.SUMMARY_KEYS (what an entry must hold to be valid) are the keys of
    compare.run.sweep.summarize: a new summary column makes old entries invalid, not NaN."""
    import analytic
    from bridge import Bridge, GroundMotion
    from compare.run.sweep import SUMMARY_KEYS, summarize
    resp = analytic.solve(Bridge.baseline(), GroundMotion.harmonic(0.2, t_end=0.2))
    assert tuple(summarize(resp)) == SUMMARY_KEYS


def _sweep_file(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_sweep_file_takes_units_and_single_values(tmp_path):
    """Values in the units a drawing gives them are converted to SI; a single value is a
    list of one."""
    found = sweep_file.read(_sweep_file(tmp_path, (
        '[motion]\nperiod = 0.2\namplitude = { values = [0.5], unit = "g" }\n'
        '[bridge]\nspan = { values = [30000, 40000], unit = "mm" }\n'
        'bearing_kh = { values = [37500], unit = "kN/m" }\npier_height = 9.0\n')))
    s = found.sweep
    assert s.motion == {"period": [0.2], "amplitude": [pytest.approx(0.5 * 9.80665)]}
    assert s.bridge["span"] == [pytest.approx(30.0), pytest.approx(40.0)]
    assert s.bridge["bearing_kh"] == [pytest.approx(3.75e7)]
    assert s.bridge["pier_height"] == [9.0] and s.size == 2


@pytest.mark.parametrize("text, where, words", [
    ('[motion]\nperiods = [0.2]\n', "line 2: motion.periods", "did you mean 'period'?"),
    ('solver = "ansys"\n[motion]\nperiod = 0.2\n', "line 1: solver", "must be one of"),
    ('[motion]\nperiod = 0.2\n[bridge]\nbearing_kh = { values = [3], unit = "m" }\n',
     "line 4: bridge.bearing_kh.unit", "unit 'm' is a length, not a stiffness"),
    ('[motion]\nperiod = 0.2\n[bridge]\nspan = [30.0, -3.0]\n', "line 4: bridge.span",
     "-3.0: Bridge.span must be > 0"),
    ('[motion]\nperiod = 0.2\n[bridge]\nspam = [30.0]\n', "line 4: bridge.spam",
     "did you mean 'span'?"),
    ('[motion]\nperiod = 0.2\n[options]\nshear_key = [true]\n', "line 4: options.shear_key",
     "did you mean 'shear_keys'?"),
    ('[motion]\nperiod = [0.2, -1.0]\n', "line 2: motion.period", "-1.0"),
    ('[motoin]\nperiod = 0.2\n', "line 1: motoin", "did you mean 'motion'?"),
    ('[motion]\nperiod = 0.2\n[plot]\nx = "period"\ny = "girder_ym"\n', "line 3: plot",
     "did you mean 'girder_y_m'?"),
])
def test_a_bad_sweep_file_is_refused_with_file_line_and_key(tmp_path, text, where, words):
    path = _sweep_file(tmp_path, text)
    with pytest.raises(sweep_file.SweepFileError) as err:
        sweep_file.read(path)
    assert str(err.value).startswith(f"{path}: {where}"), str(err.value)
    assert words in str(err.value)


def test_the_sweep_command_plots_and_gives_each_row_its_periods(tmp_path):
    """`sweep FILE --plot` writes the PNG beside the CSV; every row carries its own bridge's
    first horizontal and vertical periods; a plot of a column that is not there is refused
    before anything runs."""
    import analytic
    from bridge import Bridge
    spec = _sweep_file(tmp_path, '[motion]\nperiod = [0.15, 0.2]\n[bridge]\nspan = [30.0, 40.0]\n')
    out = tmp_path / "s.csv"
    assert main(["sweep", str(spec), "--out", str(out), "--quiet", "--no-cache",
                 "--plot", "x=period", "y=girder_y_m", "hue=span"]) == 0
    assert out.with_suffix(".png").stat().st_size > 10_000
    table = pd.read_csv(out)
    assert {"period_s", "span_m"} <= set(table.columns)
    for span, group in table.groupby("span_m"):
        bridge = Bridge.baseline().replace(span=span)
        assert group.T1_horizontal_s.tolist() == pytest.approx(
            [float(analytic.periods(bridge, "horizontal", "contact", 1)[0])] * 2, rel=1e-5)
        assert group.T1_vertical_s.tolist() == pytest.approx(
            [float(analytic.periods(bridge, "vertical", "contact", 1)[0])] * 2, rel=1e-5)
    assert table.T1_horizontal_s.nunique() == 2
    other = tmp_path / "never.csv"
    assert main(["sweep", str(spec), "--out", str(other), "--quiet", "--no-cache",
                 "--plot", "x=periodd", "y=girder_y_m"]) == 2
    assert not other.exists()


def test_a_sweep_plot_says_its_units_and_its_envelope(monkeypatch, tmp_path):
    """The legend gives each line's value with its unit ("bearing_kh = 5e+08 N/m", where it
    read "bearing_kh = 5e+08"), and a multi-span sweep's unnumbered result says it is the
    envelope over the supports."""
    import pandas as pd
    from compare.render import plots
    seen = {}
    monkeypatch.setattr(plots, "versus", lambda data, x, hue, ys, *rest, **kw:
                        seen.update(lines=sorted(set(data[hue])), label=ys))
    table = pd.DataFrame({"period": [0.2, 0.3, 0.2, 0.3], "bearing_kh": [5e8, 5e8, 1e9, 1e9],
                          "max_girder_y_m": [0.1, 0.2, 0.3, 0.4],
                          "max_girder_y_1_m": [0.1, 0.2, 0.3, 0.4]})
    plots.sweep_plot(table, {"x": "period", "y": "max_girder_y_m", "hue": "bearing_kh"},
                     {"period": "s", "bearing_kh": "N/m"}, tmp_path / "p.png", "t")
    assert seen["lines"] == ["bearing_kh = 1e+09 N/m", "bearing_kh = 5e+08 N/m"]
    assert "envelope over the supports" in seen["label"]["max_girder_y_m"][0]


def test_inputs_are_named_with_their_units_and_a_plot_takes_either_name(tmp_path):
    """The written table says each varied parameter's SI unit in its name, as the results
    beside it do (`period_s`, `span_m`, `bearing_kh_N_per_m`; a ratio and a solver option
    none), and a plot names a parameter either way."""
    spec = _sweep_file(tmp_path, '[motion]\nperiod = [0.2]\nvh = [0.65]\n[bridge]\n'
                       'span = [30.0]\nbearing_kh = [2e9]\n[options]\nn_modes = [5]\n')
    grid = sweep_file.read(spec).sweep
    assert sweep_file.csv_columns(grid) == {
        "period": "period_s", "vh": "vh", "span": "span_m",
        "bearing_kh": "bearing_kh_N_per_m", "n_modes": "n_modes"}
    for x, hue in (("period", "span"), ("period_s", "span_m")):
        plot = {"x": x, "y": "girder_y_m", "hue": hue}
        sweep_file.check_plot(plot, grid)
        assert sweep_file.plot_keys(plot, grid) == {"x": "period", "y": "girder_y_m",
                                                    "hue": "span"}
    with pytest.raises(ValueError, match="not a varied parameter"):
        sweep_file.check_plot({"x": "period_m", "y": "girder_y_m"}, grid)


def test_a_bridges_cases_go_to_one_worker_together():
    """Each bridge's cases in one chunk (its modes are then prepared once, in one worker),
    every case once, each chunk but the last at least the chunk size."""
    from bridge import Bridge, GroundMotion
    from compare.run.cases import Case
    from compare.run.sweep import by_bridge
    bridges = [Bridge.baseline().replace(pier_height=h) for h in (7.0, 8.0, 9.0, 10.0, 11.0)]
    items = [({}, Case(b, GroundMotion.harmonic(T), "analytic")) for b in bridges
             for T in (0.1, 0.2, 0.4)]
    items = items[1::2] + items[0::2]                  # a bridge's cases apart in the list
    chunks = by_bridge(items, list(range(len(items))), 8)
    assert sorted(i for c in chunks for i in c) == list(range(len(items)))
    assert all(len(c) >= 8 for c in chunks[:-1])
    for b in bridges:
        holding = [c for c in chunks if any(items[i][1].bridge == b for i in c)]
        assert len(holding) == 1
    # one bridge of many cases (a sweep over periods) is shared out, `chunk` at a time
    many = [({}, Case(bridges[0], GroundMotion.harmonic(0.1 + 0.01 * k), "analytic"))
            for k in range(20)]
    assert [len(c) for c in by_bridge(many, list(range(20)), 8)] == [8, 8, 4]
