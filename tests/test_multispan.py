"""A bridge of N spans in both solvers' modal models: the OpenSees model generated for any N
(fem.model) against the exact continuous girder (analytic.continuous), and the bridge as
sequences of spans and per-support parameters (Bridge, bridge files)."""
from pathlib import Path

import numpy as np
import openseespy.opensees as ops
import pandas as pd
import pytest

import analytic
import fem
from analytic.continuous import static_reactions
from bridge import GroundMotion, read_bridge
from bridge.capacity import static_bearing_force
from fem.model import Mesh, build, girder_positions
from fem.model import static_reactions as fem_static_reactions


@pytest.fixture(scope="module")
def three_span_file():
    return read_bridge("examples/three-span.toml")


@pytest.fixture
def three(baseline):
    return baseline.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                            cap_mass=(3.0e5, 5.0e5), variant="three")


@pytest.fixture
def four(baseline):
    return baseline.replace(span=(25.0, 35.0, 45.0, 30.0), pier_height=(7.0, 12.0, 9.0),
                            bearing_kz=(2.0e9, 3.0e9, 1.5e9), bearing_kh=(6.0e7, 4.0e7, 8.0e7),
                            pier_area=(2.5, 3.1, 2.8), variant="four")


@pytest.mark.parametrize("direction", ["horizontal", "vertical"])
@pytest.mark.parametrize("state", ["contact", "separated", "open 2"])
@pytest.mark.parametrize("name", ["three", "four"])
def test_opensees_periods_of_n_spans_agree_with_the_exact_ones(request, name, direction, state):
    """Unequal spans and piers: the OpenSees model's periods of the modes a uniform motion
    excites are the exact continuous girder's to its mesh error (20 elements a mean span,
    10 a pier: under 1e-4)."""
    bridge = request.getfixturevalue(name)
    exact = analytic.periods(bridge, direction, state, 6)
    opensees = fem.periods(bridge, direction, state, 6)
    assert np.allclose(opensees, exact, rtol=1e-4, atol=0.0)
    assert np.all(np.diff(exact) < 0.0)


def test_the_n_span_mesh_follows_the_spans(three):
    mesh = Mesh()
    x, over, counts = girder_positions(three, mesh)
    assert counts == [18, 24, 18]                      # 20 for the mean span of 33.3 m
    assert x[0] == -30.0 and x[-1] == pytest.approx(70.0, abs=1e-12)
    assert [x[i] for i in over] == pytest.approx([0.0, 40.0], abs=1e-12)
    model = build(three, mesh)
    try:
        assert sum(model.node_mass.values()) == pytest.approx(three.total_mass, rel=1e-12)
        assert [ops.nodeCoord(s.pier_nodes[0], 3) for s in model.supports] == [-8.0, -11.0]
        assert all(s.bearing is not None for s in model.supports)
    finally:
        ops.wipe()


@pytest.mark.parametrize("name", ["three", "four"])
def test_static_bearing_forces_carry_the_girders_weight_in_both_models(request, name):
    """Under gravity the bearings and abutments carry the girder's weight (each model's
    reactions summed), and the two models' bearing forces agree: OpenSees' beam elements
    are exact for a uniform load at their nodes."""
    bridge = request.getfixturevalue(name)
    forces, ends = static_reactions(bridge)
    weight = bridge.girder_mass_per_length * bridge.gravity * sum(bridge.spans)
    assert forces.sum() + sum(ends) == pytest.approx(weight, rel=1e-12)
    assert np.all(forces > 0.0) and min(ends) > 0.0
    opensees, abutments = fem_static_reactions(bridge, Mesh())
    assert np.allclose(opensees, forces, rtol=1e-9, atol=0.0)
    assert np.allclose(abutments, ends, rtol=1e-8, atol=0.0)


def test_the_general_statics_give_the_paper_bridges_closed_form_force(baseline):
    forces, _ = static_reactions(baseline)
    assert forces[0] == pytest.approx(static_bearing_force(baseline), rel=1e-12)


def test_what_a_multi_span_bridge_cannot_take_is_refused_with_its_cause(three, baseline):
    """A bearing that would be in tension at rest (a soft pier under a heavy cap shortening
    more than the girder sags) names its support (the dashpot and the friction bearing run:
    tests/test_multispan_bearings.py)."""
    motion = GroundMotion.harmonic(0.2, t_end=0.1)
    lifting = baseline.replace(span=(10.0, 10.0, 10.0), pier_height=(30.0, 5.0),
                               cap_mass=(2.0e6, 1.0e4), pier_modulus=(1.0e9, 3.0e10))
    with pytest.raises(ValueError, match=r"not compression at interior support\(s\) 1 \("):
        analytic.solve(lifting, motion)


@pytest.mark.slow
def test_opensees_checks_a_multi_span_run_against_half_the_step_and_twice_the_mesh(three):
    """`discretisation_check=True` on N spans: two refined solves, every support's peaks and
    every bearing's separations compared; a check too strict for the refinements' changes
    says which peak moved (so the verdict comes from the comparison)."""
    from fem import solver
    motion = GroundMotion.harmonic(0.2, vh=1.0, t_end=0.6)
    checked = fem.solve(three, motion, discretisation_check=True)
    verdict = checked.meta["converged"]
    assert verdict["verdict"] is True, verdict["reason"]
    assert verdict["step_check"]["separations"] == verdict["mesh_check"]["separations"]
    assert verdict["step_check"]["separations"][0] >= 2
    moved = max(verdict[c]["largest_change"] for c in ("step_check", "mesh_check"))
    assert 0.0 < moved < solver.CHECK_TOLERANCE
    assert verdict["step_check"]["of"].rsplit("_", 1)[1] in ("1", "2")
    plain = fem.solve(three, motion)
    assert plain.meta["converged"]["verdict"] is None
    # the checked run's histories are the plain run's (OpenSees repeats a run to round-off)
    for column in ("girder_y_2", "contact_force_1", "pier_base_moment_2"):
        x, y = checked.frame[column].to_numpy(), plain.frame[column].to_numpy()
        assert np.max(np.abs(x - y)) <= 1e-9 * np.max(np.abs(y))


def test_a_bridge_file_gives_spans_and_per_support_values(tmp_path):
    path = tmp_path / "three.toml"
    path.write_text('name = "three"\nbase = "baseline"\n'
                    '[bridge.span]\nvalue = [30.0, 40.0, 30.0]\nsource = "example"\n'
                    '[bridge.pier_height]\nvalue = [8000.0, 11000.0]\nunit = "mm"\n'
                    '[bridge]\ncap_mass = [3.0e5, 5.0e5]\n')
    bridge = read_bridge(path)
    assert bridge.spans == (30.0, 40.0, 30.0) and bridge.pier(2).pier_height == 11.0
    assert bridge.pier(1).cap_mass == 3.0e5 and bridge.pier(2).bearing_kz == bridge.bearing_kz[1]
    assert "given as [8000, 11000] mm" in bridge.source("pier_height")
    path.write_text('base = "baseline"\n[bridge]\nspan = [30.0, 40.0, 30.0]\n'
                    'pier_height = [8.0, 9.0, 10.0]\n')
    with pytest.raises(ValueError, match=r"line 4: bridge.pier_height.*has 3 values.*"
                                         r"3 spans has 2"):
        read_bridge(path)


def test_a_bridge_checks_its_sequences(baseline):
    with pytest.raises(ValueError, match=r"Bridge.span\[1\] must be > 0"):
        baseline.replace(span=(30.0, -1.0))
    with pytest.raises(ValueError, match="N >= 2 span lengths"):
        baseline.replace(span=(30.0,))
    with pytest.raises(ValueError, match="Bridge.pier_height has 2 values.*2 spans has 1"):
        baseline.replace(pier_height=(8.0, 9.0))
    with pytest.raises(ValueError, match=r"Bridge.pier_steel_cover\[1\] must be <"):
        baseline.replace(span=(30.0, 40.0, 30.0), pier_steel_cover=(0.05, 5.0))
    # a pier's own properties are its `pier(j)`'s on every bridge, none the bridge's
    with pytest.raises(AttributeError):
        baseline.pier_inertia


def test_modes_writes_both_solvers_periods_and_reactions(tmp_path, capsys):
    """`python -m compare modes` on the shipped three-span file: every period's difference
    is OpenSees' mesh error, and the page and its JSON say so from the numbers."""
    import json

    from compare.cli import main
    assert main(["modes", "--bridge", "examples/three-span.toml", "-n", "3", "-o",
                 str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "modes.json").read_text())
    assert summary["pass"] and len(summary["periods"]) == 2 * 4 * 3      # 2 directions, 4 states
    assert {r["state"] for r in summary["periods"]} == {"contact", "separated", "open 1",
                                                        "open 2"}
    page = (tmp_path / "modes.md").read_text()
    assert page.startswith("# Modes of `three-span`: 3 spans (30 + 40 + 30 m)")
    assert ("every exact mode of the 24 has its OpenSees partner by shape, and every "
            "difference of their periods is OpenSees' own mesh error") in page
    assert "| pier 2 |" in page and "| 30, 40, 30 | m |" in page
    assert capsys.readouterr().out.startswith("PASS")


def test_a_period_off_the_mesh_error_fails_and_is_named(three):
    """The verdict comes from the comparison: an exact period moved by 0.1 % (far beyond the
    mesh's change) is named with its numbers and fails the page."""
    from compare.render.modes_page import verdict
    from compare.verify import modal
    result = modal.analyse(three, 2)
    assert result.passed
    periods = result.periods.copy()
    periods.loc[3, "period_analytic_s"] *= 1.001
    periods["difference_pct"] = 100.0 * (periods.period_opensees_s
                                         / periods.period_analytic_s - 1.0)
    periods["within_mesh_error"] = modal.within_mesh_error(periods)
    wrong = modal.ModalResult(three, periods, result.statics, result.weight_N)
    assert not wrong.passed and list(wrong.outside.index) == [3]
    assert verdict(wrong).startswith("**FAIL**: 1 of the 16 exact modes have no OpenSees "
                                     "partner by shape or differ from it by more than "
                                     "OpenSees' own mesh error (horizontal mode 2")


def test_two_free_piers_of_one_height_are_one_excited_mode_in_both_solvers():
    """A symmetric four-span bridge with every bearing open: its piers 1 and 3 (9 m) stand
    free with equal periods, one eigenspace of which only the piers moving together is
    excited. OpenSees' eigen-solver returns any basis of it, two vectors that each
    participate; counted as one mode (`fem.eigen.eigenspaces`) its list is the exact one,
    mode by mode, where counting both shifted modes 4 and 5 by 16 % and 178 %."""
    from bridge import Bridge
    from fem.eigen import eigenspaces
    bridge = Bridge.baseline().replace(span=(30.0, 40.0, 40.0, 30.0),
                                       pier_height=(9.0, 12.0, 9.0))
    from compare.verify import modal
    exact = analytic.periods(bridge, "horizontal", "separated", 5)
    opensees = fem.periods(bridge, "horizontal", "separated", 5)
    assert opensees == pytest.approx(exact, rel=1e-5)
    assert eigenspaces(np.array([1.0, 2.0, 2.0 * (1 + 1e-12), 3.0])) == [[0], [1, 2], [3]]
    # and by shape: the eigenspace's participating combination is the exact mode (the
    # first vector of OpenSees' basis alone had a MAC of 0.13 with it)
    periods, [(partner, alone)] = modal._paired(bridge, "horizontal", "separated", 5,
                                                [fem.Mesh()])
    assert [number for _, number, _ in partner] == [1, 2, 3, 4, 5] and not alone
    assert min(mac for *_, mac in partner) > 0.999


def test_modes_are_paired_by_shape_not_by_their_place_in_the_lists():
    """The largest modal assurance criterion pairs first, each mode at most once, none
    below `SAME_MODE_MAC`: a list shifted by a mode the other lacks pairs mode by mode
    again, and the extra mode is left over, as is an exact mode no OpenSees mode matches."""
    from compare.verify import modal
    shifted = np.array([[0.99, 0.02, 0.00, 0.01],
                        [0.01, 0.05, 0.98, 0.00],      # OpenSees' mode 2 is the extra one
                        [0.00, 0.01, 0.02, 0.97]])
    assert modal.pairs(shifted) == {0: 0, 1: 2, 2: 3}
    assert modal.pairs(np.array([[0.95, 0.93], [0.94, 0.20]])) == {0: 0}
    assert modal.pairs(np.array([[0.5, 0.3]])) == {}
    # a difference counts as mesh error only with the finer mesh the closer
    table = pd.DataFrame({"period_analytic_s": [0.30, 0.30],
                          "period_opensees_s": [0.3001, 0.300001],
                          "period_opensees_fine_s": [0.3003, 0.3000002]})
    assert list(modal.within_mesh_error(table)) == [False, True]


def test_the_shell_takes_a_multi_span_bridge_where_it_can_and_says_where_not(capsys):
    """`case` prints each interior support's block; the two-span pages refuse the file by
    name, saying which commands take it."""
    from compare.cli import main
    assert main(["case", "--bridge", "examples/three-span.toml", "--period", "0.2",
                 "--t-end", "0.6"]) == 0
    out = capsys.readouterr().out
    assert "interior support 1:" in out and "interior support 2:" in out
    assert "peak pier-base moment" in out and "check: " in out
    # verify's other name takes it too
    from argparse import Namespace
    from compare.cli import _bridge_file
    assert _bridge_file(Namespace(command="table1", bridge="examples/three-span.toml",
                                  variant=None)).bridge.n_spans == 3
    # the paper's own pages stay on its bridge
    for argv, instead in ((["audit"], "audit --targets FILE --bridge"),
                          (["figures"], "study NAMES --bridge")):
        assert main([*argv, "--bridge", "examples/three-span.toml"]) == 2
        err = capsys.readouterr().err
        assert "of its one-bearing bridge" in err and instead in err, err
        assert ("case, envelope, export, external, fragility, modes, records, study, sweep "
                "and verify take it") in err


def test_your_own_targets_fit_a_multi_span_bridge(tmp_path, capsys):
    """`audit --targets --bridge` of the three-span example: the free pier height takes one
    value at both piers, a peak target reads the envelope over them; a free span length
    (the paper's one span) is refused with its cause."""
    import json

    from compare.cli import main
    assert main(["audit", "--targets", "examples/targets.toml", "--bridge",
                 "examples/three-span.toml", "--starts", "2", "--popsize", "2", "--maxiter",
                 "2", "--rounds", "1", "--no-alternatives", "-q", "--out", str(tmp_path),
                 "--no-cache"]) == 0
    found = json.loads((tmp_path / "audit.json").read_text())
    fit = found["groups"]["targets"]
    assert found["base"] == "three-span" and list(fit["best"]) == ["pier_height"]
    fitted = read_bridge("examples/three-span.toml").replace(
        pier_height=fit["best"]["pier_height"])
    assert fitted.pier(1).pier_height == fitted.pier(2).pier_height
    response = analytic.solve(fitted, GroundMotion.harmonic(0.2, vh=0.65))
    # the same solve, up to the round-off its landings amplify (3e-8 seen)
    assert fit["values"]["pier top at T = 0.2 s"] == pytest.approx(
        max(response.peak("pier_top_y", support=j) for j in (1, 2)), rel=1e-6)
    spans = tmp_path / "spans.toml"
    spans.write_text(Path("examples/targets.toml").read_text().replace(
        "pier_height = [5.0, 20.0]", "span = [20.0, 50.0]"))
    capsys.readouterr()
    assert main(["audit", "--targets", str(spans), "--bridge", "examples/three-span.toml",
                 "-q", "--out", str(tmp_path)]) == 2
    assert "free span: the span length is the paper's one span; a bridge of 3 spans has " \
           "several" in capsys.readouterr().err


def test_a_study_runs_on_a_multi_span_bridge_or_says_why_not(tmp_path, capsys):
    """`study --bridge` of the three-span example: Fig 5's histories at the pier that
    separates most, its rows the envelope over the piers; Figs 9-10, whose claims are about
    the paper's one span length, refused with that cause."""
    from compare.cli import main
    assert main(["study", "fig5", "--bridge", "examples/three-span.toml", "-q", "--out",
                 str(tmp_path), "--no-cache"]) == 0
    assert (tmp_path / "fig5.png").exists()
    table = pd.read_csv(tmp_path / "fig5.csv")
    three = read_bridge("examples/three-span.toml")
    full = analytic.solve(three, GroundMotion.harmonic(0.2))
    row = table[table.period_s == 0.2].iloc[0]
    assert row.girder_peak_mm == pytest.approx(
        1e3 * max(full.peak("girder_y", support=j) for j in (1, 2)), rel=1e-5)
    assert row.separations == len(full.event_times("separation"))
    capsys.readouterr()
    assert main(["study", "fig9_10", "--bridge", "examples/three-span.toml", "-q", "--out",
                 str(tmp_path)]) == 2
    assert "fig9_10 varies the paper's one span length: a bridge of 3 spans has more" in \
        capsys.readouterr().err


def test_records_compare_a_multi_span_bridge_support_by_support(tmp_path, capsys):
    """`records DIR --bridge` on the three-span example with the shipped pulse: a row per
    interior support, each its own bearing's separations and its pier's peaks (those of
    the responses' own columns), an overlay per support; the verdict from the rows."""
    import json
    import shutil

    import pandas as pd

    from compare.cli import main
    folder = tmp_path / "suite"
    folder.mkdir()
    for name in ("pulse_H.AT2", "pulse_V.AT2"):
        shutil.copy(Path("bridge/data") / name, folder / name)
    out = tmp_path / "page"
    assert main(["records", str(folder), "--bridge", "examples/three-span.toml", "--out",
                 str(out), "--no-cache", "-q"]) == 0
    assert capsys.readouterr().out.startswith("1 records; wrote")
    df = pd.read_csv(out / "records.csv")
    assert list(df.record) == ["pulse_H", "pulse_H"] and list(df.support) == [1, 2]
    an = analytic.solve(read_bridge("examples/three-span.toml"),
                        GroundMotion.from_at2(folder / "pulse_H.AT2", folder / "pulse_V.AT2"),
                        dt=float(df.dt_s[0]))
    for r in df.itertuples():
        own = [e for e in an.events if e.kind == "separation" and e.support == r.support]
        assert r.separations_analytic == len(own) > 0
        # the CSV's six digits
        assert r.first_separation_analytic_s == pytest.approx(own[0].time, rel=1e-5)
        assert r.pier_top_y_analytic_mm == pytest.approx(
            1e3 * an.peak(f"pier_top_y_{r.support}"), rel=1e-5)
        assert (out / f"record_pulse_H_support{r.support}.png").exists()
    assert df.separations_analytic.nunique() == 2       # each bearing its own count
    summary = json.loads((out / "records.json").read_text())
    assert summary["failures"] == [] and len(summary["records"]) == 2
    page = (out / "records.md").read_text()
    assert "| record | support |" in page and "1 of 1 records have every peak" in page


def test_the_refined_grid_is_each_windows_linspace():
    """analytic.peaks.refined_grid forms every window's points at once: they are those of
    np.linspace over each window (REFINE per output step, at least three), to the last bit,
    on windows of one sample, of several, off the output grid and repeated."""
    from analytic.peaks import REFINE, refined_grid
    rng = np.random.default_rng(5)
    dt = 1e-3
    t_out = dt * np.arange(1501)
    for _ in range(200):
        spans = {}
        for name in ("girder_y", "contact_force", "shear_key_force"):
            starts = rng.integers(0, t_out.size, size=rng.integers(0, 6))
            # on the output grid (a located peak's), or anywhere (a short contact's)
            ends = [(t_out[i], t_out[min(i + rng.integers(0, 4), t_out.size - 1)])
                    if rng.random() < 0.5 else tuple(sorted(1.5 * rng.random(2)))
                    for i in starts]
            spans[name] = [(float(a), float(b)) for a, b in ends]
        expected = [np.linspace(a, b, max(int(np.ceil((b - a) / dt * REFINE)), 2) + 1)
                    for found in spans.values() for a, b in found]
        grid = np.concatenate([t_out[[0, -1]], *expected])
        expected = np.unique(grid[(grid >= t_out[0]) & (grid <= t_out[-1])])
        assert np.array_equal(refined_grid(t_out, spans), expected)


def test_a_located_peak_is_never_extrapolated_across_a_gap_of_the_refined_grid():
    """analytic.peaks.located: a window whose largest value is at its edge, next to a grid
    point many output steps away (another window's), gives that value, not the vertex of a
    parabola through the far point."""
    from analytic.peaks import located
    grid = np.array([2.45575, 2.455875, 2.456, 2.88305553, 2.88317825, 2.88330097])
    values = np.array([0.0, 0.0, 0.0, 26.505e6, 25.961e6, 25.408e6])
    found = located(grid, values, [(2.88305553, 2.88330097)])
    assert found["values"] == [26.505e6] and found["times"] == [2.88305553]
    # inside a window the vertex refines the peak between the samples, as before
    t = np.linspace(0.0, 1.0, 11)
    inside = located(t, 1.0 - (t - 0.43) ** 2, [(0.3, 0.6)])
    assert inside["times"][0] == pytest.approx(0.43) and inside["values"][0] == pytest.approx(1.0)


def test_the_three_span_examples_located_contact_force_is_its_solutions(three_span_file):
    """The case that showed the extrapolation: the located peak contact force of bearing 2
    lies between its largest sample and the largest value on a grid ten times finer."""
    motion = GroundMotion.harmonic(0.2, vh=1.0)
    coarse = analytic.solve(three_span_file, motion)
    fine = analytic.solve(three_span_file, motion, dt=coarse.meta["options"]["dt"] / 10)
    sampled = coarse.frame["contact_force_2"].max()
    assert sampled <= coarse.peak("contact_force_2") <= 1.001 * fine.frame["contact_force_2"].max()


def test_a_sweep_row_of_a_multi_span_bridge_has_every_supports_results(three):
    """`compare.run.sweep.summarize`: each support's results from its own columns and its
    own bearing's and keys' events, and their envelope under the two-span names."""
    from compare.run.sweep import SUMMARY_KEYS, summarize, support_key
    response = analytic.solve(three, GroundMotion.harmonic(0.3, vh=1.5, t_end=1.0),
                              shear_keys=True)
    row = summarize(response)
    for j in (1, 2):
        assert row[support_key("girder_y_m", j)] == response.peak(f"girder_y_{j}")
        assert row[support_key("separations", j)] == sum(
            e.kind == "separation" and e.support == j for e in response.events)
        assert row[f"first_separation_{j}_s"] == min(
            e.time for e in response.events if e.kind == "separation" and e.support == j)
    assert row["separations"] == row["separations_1"] + row["separations_2"] > 2
    assert row["collisions"] == sum(e.kind == "impact" for e in response.events) > 0
    assert row["pier_base_moment_N_m"] == max(row["pier_base_moment_1_N_m"],
                                              row["pier_base_moment_2_N_m"])
    assert row["min_contact_force_N"] == min(row["min_contact_force_1_N"],
                                             row["min_contact_force_2_N"])
    assert set(SUMMARY_KEYS) <= set(row)


def test_sweep_runs_a_multi_span_bridge_and_plots_a_supports_result(tmp_path, capsys):
    """`sweep FILE --bridge three-span.toml`: the file's values modify the three-span
    bridge (a number is every pier's), a plot may name a support's result, and a name
    neither the envelope nor a support has is refused before anything runs."""
    import pandas as pd

    from compare.cli import main
    sweep = tmp_path / "kz.toml"
    sweep.write_text('name = "kz"\n[motion]\nperiod = [0.2]\nvh = [1.0]\nt_end = [0.8]\n'
                     '[bridge]\nbearing_kz = { values = [1.0, 4.0], unit = "GN/m" }\n'
                     '[plot]\nx = "bearing_kz"\ny = "separations_2"\n')
    out = tmp_path / "kz.csv"
    assert main(["sweep", str(sweep), "--bridge", "examples/three-span.toml", "--out", str(out),
                 "-q", "--no-cache"]) == 0
    table = pd.read_csv(out)
    assert list(table.bearing_kz_N_per_m) == [1.0e9, 4.0e9]
    assert (table.separations == table.separations_1 + table.separations_2).all()
    assert out.with_suffix(".png").exists()
    capsys.readouterr()
    sweep.write_text(sweep.read_text().replace("separations_2", "separations_3"))
    assert main(["sweep", str(sweep), "--bridge", "examples/three-span.toml", "--out", str(out),
                 "-q", "--no-cache"]) == 2
    assert "sweep plot y='separations_3': not a result column" in capsys.readouterr().err


def _verify_three(tmp_path, verify: str = ""):
    """`verify` of the three-span example at one period and V/H = 1 with the [verify] lines
    `verify` added: (the bridge file, the page's folder, its table1.json read)."""
    import json

    from compare.cli import main
    bridge_file = tmp_path / "three.toml"
    if "convergence" not in verify:
        verify += "convergence = false\n"
    bridge_file.write_text(f'name = "three"\nbase = "{Path("examples/three-span.toml").resolve()}"'
                           '\n[verify]\nperiods = [0.2]\nvh = [1.0]\ncontact = false\n'
                           'pulse = false\n' + verify)
    out = tmp_path / "page"
    assert main(["verify", "--bridge", str(bridge_file), "--out", str(out), "--no-cache",
                 "-q"]) == 0
    return bridge_file, out, json.loads((out / "table1.json").read_text())


@pytest.mark.slow
def test_verify_gates_a_multi_span_bridge_support_by_support(tmp_path, capsys):
    """`verify --bridge` on a three-span file: one row per period, quantity and interior
    support under the two-span page's gates, its record's and its shear-key rows per
    support, its verdict from the rows, what it did not run said."""
    pulse = [str(Path(f"bridge/data/pulse_{c}.AT2").resolve()) for c in "HV"]
    _, out, summary = _verify_three(
        tmp_path, f'records = [["{pulse[0]}", "{pulse[1]}"]]\n')
    # the record's rows, one per support, each its own bearing's separations
    assert [(r["record"], r["support"]) for r in summary["records"]] == [("pulse_H", 1),
                                                                         ("pulse_H", 2)]
    assert all(r["within_tolerance"] and r["separations_analytic"] > 0
               for r in summary["records"])
    assert (out / "record_pulse_H_support2.png").exists()
    assert summary["pass"] and summary["supports"] == [1, 2]
    assert [(r["support"], r["quantity"]) for r in summary["gated"]] == [
        (1, "pier top 1"), (1, "girder 1"), (1, "bearing 1"),
        (2, "pier top 2"), (2, "girder 2"), (2, "bearing 2")]
    assert all(r["first_separation_within_step"] and r["separations_analytic"] > 0
               for r in summary["gated"])
    # each pier's bearing's contact force gated on its own, its landings compared
    assert [(r["support"], r["quantity"]) for r in summary["contact_force"]] == [
        (1, "contact force 1"), (2, "contact force 2")]
    assert all(r["within_tolerance"] and r["landings"] > 0 for r in summary["contact_force"])
    page = (out / "table1.md").read_text()
    words = ("PASS: 6 of 6 gated rows pass, 2 of 2 contact-force rows pass, 1 record within "
             "tolerance, 1 of 1 cases switched")
    assert page.startswith("# Bridge `three`: 3 spans (30 + 40 + 30 m), the state-switching "
                           f"analytic model against OpenSees\n\n**{words}**.")
    assert "## Records" in page
    assert (out / "table1_vh_1_T0.2.png").exists()
    assert capsys.readouterr().out.strip().endswith(f"{words}; page {out / 'table1.md'}")
    assert "No convergence study ran" in page
    assert all(r["convergence"] == "not studied" for r in summary["gated"])
    # what the case lifted, support by support
    assert "- **Bearings lifted**: supports 1, 2." in page
    # no key of this bridge closes at T = 0.2 s up to V/H = 3, nor at the paper's two
    # cases: no shear-key rows, and no claim about the keys
    assert summary["shear_keys"] == [] and "shear keys matched" not in page
    assert "No shear key of this bridge closes in the analytic solver" in page


@pytest.mark.slow
def test_the_shear_key_rows_of_a_multi_span_page_are_each_supports(tmp_path):
    """Keys with narrow gaps on the three-span example: each support's row counts that
    pier's collisions in each solver and compares its own key force; the page's key verdict
    is the gate's on those rows (here the solvers' collision counts part late in the motion
    at both piers, and the page says FAILED). Half a minute: make test-all."""
    import json

    from compare.cli import main
    from compare.verify import demands, gates
    bridge_file = tmp_path / "keys.toml"
    bridge_file.write_text(
        f'name = "keys"\nbase = "{Path("examples/three-span.toml").resolve()}"\n'
        '[bridge.shear_key_gap]\nvalue = [20.0, 12.0]\nunit = "mm"\n'
        '[verify]\nperiods = [0.2]\nvh = [1.0]\ncontact = false\npulse = false\n')
    out = tmp_path / "page"
    code = main(["verify", "--bridge", str(bridge_file), "--out", str(out), "--no-cache", "-q"])
    summary = json.loads((out / "table1.json").read_text())
    rows = pd.DataFrame(summary["shear_keys"])
    bridge = read_bridge(bridge_file)
    for r in rows[rows.period_s == 0.2].itertuples():
        an = analytic.solve(bridge, GroundMotion.harmonic(0.2, vh=1.5), **demands.OPTIONS)
        dt = float(an.meta["options"]["dt"])
        assert r.collisions_analytic == len(demands.collisions(an, dt, r.support)[0]) > 0
        assert r.peak_force_analytic_MN == pytest.approx(
            1e-6 * an.peak(f"shear_key_force_{r.support}"), rel=1e-9)
    failed = gates.key_failures(rows)
    assert summary["pass"] == (code == 0) == (not failed)
    page = (out / "table1.md").read_text()
    assert ("shear keys FAILED" in page) == bool(failed)
    assert (out / "keys_T0.2_vh1.5_support2.png").exists()


@pytest.mark.slow
def test_verify_studies_a_multi_span_pages_convergence_support_by_support(tmp_path):
    """`convergence = true` on a three-span file: the two-span page's convergence study of
    every row (OpenSees over three steps and three meshes, the analytic solver over 5, 10
    and 20 modes), each row's verdict taking both solvers' error estimates (about a
    minute)."""
    _, out, summary = _verify_three(tmp_path, "convergence = true\n")
    studied = {(r["quantity"], r["period_s"]) for r in summary["convergence"]}
    assert studied == {(r["quantity"], r["period_s"]) for r in summary["gated"]}
    assert len(studied) == 6
    for row in summary["gated"]:
        assert row["convergence"] in ("yes",) or row["convergence"].startswith("no: ")
        assert 0.0 <= row["numerical_error_pct"] < row["tolerance_pct"]
    for row in summary["convergence"]:
        # the analytic 20-mode run is exactly 20 modes: its own column, not a refined one
        assert row["analytic_20_modes_mm"] > 0 and row["fe_step_0.00025_mm"] > 0
    page = (out / "table1.md").read_text()
    assert "## Convergence" in page and "No convergence study" not in page


def test_the_long_record_resolves_its_landings_with_twice_the_modes(three):
    """The long record on a three-span bridge: 10 and 20 modes per state part, 20 and 40
    give the same separations at every bearing (the trial space holds its relations at 40
    modes per state: `tests/test_multispan_basis.py`)."""
    motion = GroundMotion.from_at2("bridge/data/long_H.AT2", "bridge/data/long_V.AT2")
    checked = analytic.solve(three, motion).meta["converged"]
    assert checked["verdict"] is True
    assert (checked["vertical_modes"], checked["check_modes"]) == (20, 40)


def test_a_multi_span_bridges_fragility_takes_its_worst_support(three_span_file, tmp_path):
    """compare.fragility on the three-span example: each run's demand the worst support's
    (limits.demands against the response's own columns), the first exceedance the
    earliest support's, and the page saying so."""
    from concurrent.futures import ThreadPoolExecutor

    from compare.fragility import Study, analysis, limits, page
    from compare.fragility.suite import Suite, synthetic_record
    bridge = three_span_file.replace(vertical_damping_ratio=0.05)
    record = synthetic_record(1, duration=6.0)
    response = analytic.solve(bridge, record.motion.scaled(1.5))
    found = limits.demands(response)
    assert found["dcr_moment"] == max(response.peak("dcr_moment_1"),
                                      response.peak("dcr_moment_2"))
    assert found["bearing_y_m"] == max(response.peak("bearing_y_1"),
                                       response.peak("bearing_y_2"))
    assert found["separations"] == len(response.event_times("separation")) > 0
    pier = next(ls for ls in limits.DEFAULTS if ls.name == "pier")
    first = limits.first_exceedance(response, pier)
    at = [response.time[np.flatnonzero(response.frame[f"dcr_moment_{j}"] >= 1.0)]
          for j in (1, 2)]
    assert first == min(float(t[0]) for t in at if t.size)
    suite = Suite("two", tuple(synthetic_record(i, duration=6.0) for i in range(2)),
                  synthetic=True)
    study = Study(levels=(0.3, 1.2), methods=("stripes",), fe_checks=0,
                  vertical_damping_ratio=0.05, bootstrap=10)
    with ThreadPoolExecutor(1) as pool:
        result = analysis.run(study, three_span_file, executor=pool, cache=None,
                              progress=False, suite=suite)
    text = page.markdown(result, page.write(result, tmp_path))
    assert "each run's demand is the worst of its interior supports'" in text
    assert len(result.runs) == 4


def test_each_supports_events_are_matched_on_their_own():
    """bridge.contract.events_horizon on a multi-span bridge: two bearings separating within
    the tolerance of each other in swapped order still match; a support whose own sequence
    parts ends the horizon there; one support's events alone (the two-span model's) as
    before."""
    from bridge.contract import events_horizon
    from bridge.events import Event
    a = [Event("separation", 1.0, support=1), Event("separation", 1.0002, support=2),
         Event("recontact", 1.5, support=2)]
    b = [Event("separation", 1.0001, support=2), Event("separation", 1.0003, support=1),
         Event("recontact", 1.6, support=2)]
    assert events_horizon(a, b, 5e-4, 2.0) == 1.5
    assert events_horizon(a[:2], b[:2], 5e-4, 2.0) == 2.0
    one = [Event("separation", 1.0), Event("recontact", 1.2)]
    assert events_horizon(one, [Event("separation", 1.0), Event("recontact", 1.3)],
                          5e-4, 2.0) == 1.2


def test_the_modal_check_compares_every_landing_of_every_bearing():
    """Two solutions with the same overall peak contact force at a bearing but one landing
    10 % weaker: `landing_change` sees it (the overall peak alone would not), bearing by
    bearing, up to the horizon it is given."""
    from types import SimpleNamespace

    from analytic.solve_bridge import landing_change
    from bridge.events import Event
    t = np.linspace(0.0, 1.0, 1001)
    events = [Event("separation", 0.3, support=1), Event("recontact", 0.5, support=1)]

    def solution(second: float):
        force = np.where(t < 0.3, 10.0 - 8.0 * t / 0.3, 0.0)          # from rest, lifting
        force = np.where(t > 0.5, second * np.sin(np.pi * (t - 0.5) / 0.5), force)
        other = np.full_like(t, 5.0)                                    # bearing 2 in contact
        return SimpleNamespace(contact_force=np.stack([force, other], axis=1), events=events,
                               supports=(1, 2))
    a, b = solution(8.0), solution(7.2)
    assert np.max(a.contact_force[:, 0]) == np.max(b.contact_force[:, 0]) == 10.0
    assert landing_change(a, b, t, 1.0) == pytest.approx(0.08, rel=1e-3)
    assert landing_change(a, b, t, 0.4) == 0.0           # the landing lies past the horizon


def test_the_modal_check_matches_every_event_not_only_the_counts(three_span_file):
    """The three-span example at T = 0.26 s, V/H = 0.65: 5 and 10 modes per state give the
    same 21 separations bearing by bearing, the first of each within an output step, but
    a late short contact of bearing 2 separates 2.3 ms apart (2.9896 s against 2.9873 s,
    beyond the 1.3 ms output step), where 20 and 40 modes agree with 10 to 0.02 ms. The
    check matches every event one to one, so 5 modes are not accepted: the case runs at
    10, whose events are those of 20 to within a step."""
    from compare.verify.table1 import FIXED
    three = three_span_file
    an_case, _ = FIXED.cases(three, 0.26)
    checked = analytic.solve(three, an_case.motion, **an_case.options)
    converged = checked.meta["converged"]
    assert converged["verdict"] is True
    assert (converged["vertical_modes"], converged["check_modes"]) == (10, 20)
    richer = analytic.solve(three, an_case.motion, **{**an_case.options, "n_modes": 20,
                                                      "modal_check": False})
    assert [(e.label) for e in checked.events] == [e.label for e in richer.events]
    assert max(abs(a.time - b.time) for a, b in zip(checked.events, richer.events)) \
        < an_case.options["dt"]
