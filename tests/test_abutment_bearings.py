"""A girder on bearings at its abutments too (`Bridge.abutment_bearing_kh`, `_kz`): the
exact modes of every state, the static reactions, the switched solver (the girder tipping
on one bearing or in flight included), and agreement with OpenSees."""
import itertools

import numpy as np
import pandas as pd
import pytest

import analytic
import fem
from analytic import continuous
from analytic.trial import RIGID_OMEGA, state_modes, trial_space
from bridge import Bridge, GroundMotion, Response
from bridge.files import BridgeFileError, read_bridge
from compare.cli import case_lines
from fem.solver import check_agreement


ON_BEARINGS = dict(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                   abutment_bearing_kh=1.0e9, abutment_bearing_kz=2.0e9)
#: near the first vertical period, a V/H that lifts the girder off both abutments and, a
#: few times, tips it on one bearing
LIFTING = GroundMotion.harmonic(0.26, vh=0.4)


@pytest.fixture
def on_bearings(baseline):
    return baseline.replace(**ON_BEARINGS)


@pytest.fixture(scope="module")
def lifted():
    """Both solvers' responses of the bridge on abutment bearings to `LIFTING`."""
    bridge = Bridge.baseline().replace(**ON_BEARINGS)
    return analytic.solve(bridge, LIFTING), fem.solve(bridge, LIFTING)


def _state(bridge, engaged) -> str:
    """The state name of the bearings `engaged` (in `Bridge.bearing_supports`' order)."""
    opened = sorted(s for s, e in zip(bridge.bearing_supports, engaged) if not e)
    return "open " + ",".join(map(str, opened)) if opened else "contact"


def test_the_parameters_are_both_or_neither_and_one_or_two_values(baseline):
    from bridge.columns import Layout
    assert not baseline.abutment_bearings and not Layout.of(baseline).suffixed
    assert "abutment_bearing_kz" not in baseline.to_dict()       # the paper's dict as it was
    with pytest.raises(ValueError, match="abutment_bearing_kh is None"):
        baseline.replace(abutment_bearing_kz=2e9)
    with pytest.raises(ValueError, match="has 3 values; it takes one"):
        baseline.replace(abutment_bearing_kh=1e9, abutment_bearing_kz=(1e9, 2e9, 3e9))
    with pytest.raises(ValueError, match="abutment_bearing_kz must be > 0"):
        baseline.replace(abutment_bearing_kh=1e9, abutment_bearing_kz=-1.0)
    both = baseline.replace(abutment_bearing_kh=1e9, abutment_bearing_kz=(2e9, 3e9))
    assert Layout.of(both).suffixed and both.abutment(both.n_spans) == (1e9, 3e9)
    assert both.bearing_supports == (1, 0, 2)
    with pytest.raises(ValueError, match="abutments 0 and 2"):
        both.open_supports("open 3")


def test_a_bridge_file_puts_the_abutments_on_bearings(tmp_path):
    path = tmp_path / "ends.toml"
    path.write_text('base = "baseline"\n[bridge.abutment_bearing_kh]\nvalue = 1.0e6\n'
                    'unit = "kN/m"\n[bridge.abutment_bearing_kz]\nvalue = [2.0e9, 3.0e9]\n')
    bridge = read_bridge(path)
    assert bridge.abutment(0) == (1.0e9, 2.0e9) and bridge.abutment(2) == (1.0e9, 3.0e9)
    path.write_text('base = "baseline"\n[bridge.abutment_bearing_kz]\nvalue = 2.0e9\n')
    with pytest.raises((BridgeFileError, ValueError), match="abutment_bearing_kh is None"):
        read_bridge(path)


@pytest.mark.parametrize("direction", ["vertical", "horizontal"])
def test_stiff_abutment_bearings_tend_to_the_pinned_abutments(on_bearings, direction):
    """K -> infinity at the abutments is the paper's pinned girder ends (the error falls
    as 1 / K); K -> 0 leaves the girder on its piers' bearings alone (the ends free)."""
    pinned = on_bearings.replace(abutment_bearing_kh=None, abutment_bearing_kz=None)
    exact = continuous.periods(pinned, direction, "contact", 4)
    errors = [np.max(np.abs(continuous.periods(on_bearings.replace(
        abutment_bearing_kh=K, abutment_bearing_kz=K), direction, "contact", 4) / exact - 1))
        for K in (1e11, 1e12)]
    assert errors[1] < 2e-3 and errors[1] < 0.2 * errors[0]
    free = continuous.structure(on_bearings.replace(abutment_bearing_kh=1e-3,
                                                    abutment_bearing_kz=1e-3), direction)
    ends = continuous.ContinuousGirder(free.EI, free.m, free.spans, free.supports,
                                       (continuous.Abutment(1e-3, engaged=False),) * 2)
    assert free.frequencies(4) == pytest.approx(ends.frequencies(4), rel=1e-6)


@pytest.mark.parametrize("direction", ["vertical", "horizontal"])
def test_every_state_has_its_exact_modes_in_the_trial_space(on_bearings, direction):
    """All 16 states of four bearings: the Ritz modes of each against the exact
    dynamic-stiffness count; a state on fewer than two bearings has its rigid-body motions
    (tipping, flight) in the space to round-off, integrated at `RIGID_OMEGA`."""
    space = trial_space(on_bearings, direction, 10)
    rigid = []
    for engaged in itertools.product([True, False], repeat=4):
        girder = continuous.structure(on_bearings, direction, _state(on_bearings, engaged))
        exact = girder.frequencies(6)
        omega = state_modes(space, engaged).omega[:6]
        r = girder.rigid_modes
        assert np.all(omega[:r] == RIGID_OMEGA) and np.all(exact[:r] == 0.0)
        assert omega[r:] == pytest.approx(exact[r:], rel=1e-8)
        rigid.append(r)
    assert sorted(rigid) == [0] * 11 + [1] * 4 + [2]


def test_static_bearing_forces_carry_the_weight_in_both_solvers(on_bearings):
    forces, ends = continuous.static_reactions(on_bearings)
    weight = on_bearings.girder_mass_per_length * sum(on_bearings.spans) * on_bearings.gravity
    assert (forces.sum() + sum(ends)) / weight == pytest.approx(1.0, rel=1e-12)
    fe_forces, fe_ends = fem.model.static_reactions(on_bearings)
    assert fe_forces == pytest.approx(forces, rel=1e-9)
    assert fe_ends == pytest.approx(ends, rel=1e-9)


@pytest.mark.parametrize("state", ["contact", "open 0", "open 0,3", "separated"])
def test_opensees_periods_match_the_exact_ones(on_bearings, state):
    for direction in ("vertical", "horizontal"):
        assert fem.periods(on_bearings, direction, state, 3) == pytest.approx(
            continuous.periods(on_bearings, direction, state, 3), rel=1e-5)


def test_a_rigid_body_motion_does_not_depend_on_the_frequency_it_is_integrated_at(
        on_bearings, monkeypatch):
    """The girder tipping on one bearing and in flight (from 0.3 s on, at T = 0.15 s and
    V/H = 0.45): its rigid modes at RIGID_OMEGA or a fifth of it give the same response to
    1e-6 (the modal solution departs from the rigid one by (omega t)^2 / 12 over a time t
    in that state)."""
    from analytic import horizontal, trial, vertical
    motion = GroundMotion.harmonic(0.15, vh=0.45, t_end=0.8)
    runs = []
    for omega in (trial.RIGID_OMEGA, trial.RIGID_OMEGA / 5):
        monkeypatch.setattr(trial, "RIGID_OMEGA", omega)
        # the states' modes live on their trial spaces: dropping the spaces drops them
        for cache in (trial._trial_space, vertical._reached, horizontal._reached):
            cache.cache_clear()
        runs.append(analytic.solve(on_bearings, motion, modal_check=False))
    for cache in (trial._trial_space, vertical._reached, horizontal._reached):
        cache.cache_clear()
    a, b = runs
    assert any(sum(state) == 0 for _, _, state in a.meta["contact_intervals"])    # flight
    assert [(e.label, e.support) for e in a.events] == [(e.label, e.support) for e in b.events]
    assert max(abs(x.time - y.time) for x, y in zip(a.events, b.events)) < 1e-6
    for column in ("abutment_contact_force_0", "contact_force_1", "girder_y_2"):
        assert b.peak(column) == pytest.approx(a.peak(column), rel=1e-6)


def test_both_solvers_lift_the_girder_off_its_abutments_alike(lifted):
    """Near the first vertical period at V/H = 0.4 the girder lifts off both abutments and
    its piers, tips on one bearing now and then, and lands again: each abutment's first
    separations one to one, the peaks within Table 1's tolerances."""
    an, fe = lifted
    assert any(sum(state) < 2 for _, _, state in an.meta["contact_intervals"])
    assert an.meta["converged"]["verdict"] and an.meta["static_abutment_force_N"] == \
        pytest.approx(fe.meta["static_abutment_force_N"], rel=1e-9)
    for support in (0, 3):
        times = [[e.time for e in r.events if e.kind == "separation" and e.support == support]
                 for r in (an, fe)]
        assert len(times[0]) >= 5
        assert np.max(np.abs(np.subtract(times[0][:5], times[1][:5]))) < 2e-3
    for column, tolerance in (("girder_y_1", 0.01), ("pier_base_moment_2", 0.01),
                              ("contact_force_1", 0.02), ("abutment_contact_force_0", 0.02),
                              ("abutment_girder_y_0", 0.02)):
        assert fe.peak(column) == pytest.approx(an.peak(column), rel=tolerance), column
    assert np.all(an.frame["abutment_contact_force_3"] >= -1e-6)
    assert set(an.frame["abutment_state_0"]) == {"contact", "separated"}
    assert an.abutment_numbers == [0, 3] and an.piers == (1, 2)
    # OpenSees' discretisation check weighs the abutments' bearings too
    moved = Response(frame=fe.frame.assign(abutment_contact_force_3=lambda f: 1.05 * f[
        "abutment_contact_force_3"]), meta={k: v for k, v in fe.meta.items() if k != "peaks"})
    assert check_agreement(moved, moved, 0.001)["agree"]
    check = check_agreement(moved, fe, 0.001)
    assert check["of"] == "abutment_contact_force_3" and not check["agree"]
    lines = case_lines(an)
    count = sum(e.kind == "separation" and e.support == 0 for e in an.events)
    assert lines[lines.index("abutment 0 (its bearing):") + 3].startswith(
        f"  separations: {count}, first at")


def test_the_modes_page_compares_each_abutments_bearing_open_alone(on_bearings, baseline):
    from compare.verify.modal import states
    assert states(on_bearings) == ["contact", "separated", "open 0", "open 1", "open 2",
                                   "open 3"]
    three = baseline.replace(span=(30.0, 40.0, 30.0))
    assert states(three) == ["contact", "separated", "open 1", "open 2"]


@pytest.mark.slow
def test_the_exported_script_and_your_own_results_take_the_abutments_bearings(tmp_path):
    """`fem.export_script` of the example on abutment bearings replays `fem.solve`,
    abutments' columns included (`abutment_<quantity>_<j>`), and the CSV read back as your
    own results has each abutment's separations from its own contact force."""
    import os
    import subprocess
    import sys

    import pandas as pd
    bridge = read_bridge("examples/three-span-abutments.toml")
    motion = GroundMotion.harmonic(0.26, vh=0.3, t_end=2.2)
    script = fem.export_script(bridge, motion, tmp_path / "ends.py")
    out = tmp_path / "ends.csv"
    run = subprocess.run([sys.executable, str(script), str(out)], cwd=tmp_path,
                         env={"PATH": os.environ.get("PATH", "/usr/bin:/bin")},
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    replay, reference = pd.read_csv(out), fem.solve(bridge, motion)
    ends = [c for c in replay.columns if c.startswith("abutment_")]
    assert len(ends) == 8
    for column in [c for c in replay.columns if c != "time"]:
        ref = reference.frame[column].to_numpy()
        np.testing.assert_allclose(replay[column], ref, rtol=0,
                                   atol=1e-9 * max(np.max(np.abs(ref)), 1e-12), err_msg=column)
    given = Response.from_csv(out)
    assert given.abutment_numbers == [0, 3]
    for j in (0, 3):
        mine = [e.time for e in given.events if e.support == j and e.kind == "separation"]
        theirs = [e.time for e in reference.events if e.support == j and e.kind == "separation"]
        assert len(mine) == len(theirs) > 0
        assert max(abs(a - b) for a, b in zip(mine, theirs)) <= reference.meta["options"]["dt"]


def test_a_records_page_has_a_row_and_an_overlay_per_abutment_bearing(lifted, tmp_path):
    """The records rows of a bridge on abutment bearings: one per interior support and one
    per abutment, the abutment's gating the girder end's peak (no pier there), its
    separations its own bearing's; the page's table and overlays name the abutments."""
    from compare.records import analysis
    from compare.render.report import records_section
    an, fe = lifted
    df = pd.DataFrame([analysis.row("harmonic", an, fe, support=j) for j in an.piers]
                      + [analysis.row("harmonic", an, fe, support=j, abutment=True)
                         for j in an.abutment_numbers])
    ends = df[df.abutment]
    assert list(ends.support) == [0, 3] and list(df[~df.abutment].support) == [1, 2]
    for r in ends.itertuples():
        assert np.isnan(r.pier_top_y_difference_pct) and np.isnan(r.dcr_moment_analytic)
        assert r.girder_y_analytic_mm == pytest.approx(
            1e3 * an.peak(f"abutment_girder_y_{r.support}", None if r.whole_record
                          else r.horizon_s))
        assert r.separations_analytic == sum(e.kind == "separation" and e.support == r.support
                                             for e in an.events) > 0
        assert r.within_tolerance and r.peak_contact_MN_analytic > 0
    lines = records_section(df, {("harmonic", "analytic"): an, ("harmonic", "opensees"): fe},
                            {}, tmp_path, [])
    assert (tmp_path / "record_harmonic_abutment0.png").exists()
    assert any("| abutment |" in line or "abutment |" in line for line in lines)
    moved = df.assign(girder_y_difference_pct=np.where(df.abutment, 9.0, 0.0),
                      within_tolerance=~df.abutment)
    assert any(f.startswith("record harmonic, abutment 0: girder peak differs by +9.00 %")
               for f in analysis.failures(moved))


def test_a_sweep_row_has_each_abutment_bearings_results_in_its_envelope(lifted):
    from compare.run.sweep import summarize
    an, _ = lifted
    row = summarize(an)
    counts = {j: sum(e.kind == "separation" and e.support == j for e in an.events)
              for j in (0, 1, 2, 3)}
    assert row["abutment_separations_0"] == counts[0] > 0
    assert row["separations"] == sum(counts.values())
    assert row["abutment_girder_y_3_m"] == an.peak("abutment_girder_y_3")
    assert row["min_contact_force_N"] == min(row["abutment_min_contact_force_0_N"],
                                             row["min_contact_force_1_N"], 0.0) == 0.0
    firsts = [e.time for e in an.events if e.kind == "separation"]
    assert row["first_separation_s"] == min(firsts)


def test_fragility_demands_take_the_abutments_lift_and_deformation(lifted):
    """A run's lift and bearing deformation are the worst bearing's, abutments' included
    (their girder end's), and the first time a limit is reached the earliest bearing's."""
    from compare.fragility import limits
    an, _ = lifted
    found = limits.demands(an)
    static = an.meta["static_abutment_force_N"][0] / 2.0e9
    lift_0 = max(float(np.max(an.frame["abutment_girder_z_0"].to_numpy() - static)), 0.0)
    assert found["lift_m"] >= lift_0 > 0.0
    assert found["bearing_y_m"] >= an.peak("abutment_girder_y_0")
    assert found["separations"] == len(an.event_times("separation"))
    first = limits.first_exceedance(an, limits.LimitState("lift", "lift_m", 0.5 * lift_0))
    assert first <= float(an.time[np.argmax(an.frame["abutment_girder_z_0"].to_numpy()
                                            - static >= 0.5 * lift_0)])
