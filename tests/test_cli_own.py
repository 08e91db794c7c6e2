"""Your own bridge and records from the shell: `case` with a record gives the
Python API's numbers, `records` one row per record, `verify --bridge` a page that passes."""
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import analytic
from bridge import Bridge, GroundMotion, read_bridge, write_bridge
from compare.cli import case_lines, main

DATA = Path("bridge/data")


def test_case_with_a_record_prints_the_python_apis_numbers(capsys, tmp_path):
    out = tmp_path / "h.csv"
    assert main(["case", "--record", str(DATA / "pulse_H.AT2"), "--vertical",
                 str(DATA / "pulse_V.AT2"), "--pga", "5.0", "--csv", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    motion = GroundMotion.from_at2(DATA / "pulse_H.AT2", DATA / "pulse_V.AT2", pga=5.0)
    resp = analytic.solve(Bridge.baseline(), motion)
    assert printed[:-1] == case_lines(resp)
    assert printed[0].startswith("analytic solver: bridge baseline (2 spans: 40 + 40 m); a record")
    assert "separations: " in printed[5] and int(printed[5].split()[1].rstrip(",")) > 0
    frame = pd.read_csv(out, index_col=0)
    assert frame.girder_y.abs().max() == pytest.approx(resp.frame.girder_y.abs().max(), rel=1e-12)


def test_case_with_a_table_and_a_bridge_file(capsys, tmp_path):
    table = tmp_path / "r.csv"
    motion = GroundMotion.pulse(0.25, 0.25)
    h, v = motion.linear_samples("horizontal")[1], motion.linear_samples("vertical")[1]
    lines = ["t,h,v"] + [f"{float(t)!r},{float(a) / 9.80665!r},{float(b) / 9.80665!r}"
                         for t, a, b in zip(motion.time, h, v)]
    table.write_text("\n".join(lines) + "\n")
    bridge_file = tmp_path / "b.toml"
    write_bridge(Bridge.baseline().replace(span=30.0), bridge_file)
    assert main(["case", "--bridge", str(bridge_file), "--table", str(table),
                 "--units", "g"]) == 0
    printed = capsys.readouterr().out.splitlines()
    resp = analytic.solve(Bridge.baseline().replace(span=30.0),
                          GroundMotion.from_table(table, units="g"))
    assert printed == case_lines(resp)


@pytest.mark.parametrize("argv, words", [
    (["case"], "give one of --period"),
    (["case", "--period", "0.2", "--record", "x.AT2"], "give one of --period"),
    (["case", "--period", "0.2", "--pga", "3"], "go with --record"),
    (["case", "--table", "x.csv", "--vertical", "v.AT2"], "goes with --record"),
    (["--variant", "short-span", "case", "--bridge", "x.toml", "--period", "0.2"],
     "not both"),
    (["case", "--bridge", "no/such.toml", "--period", "0.2"], "no such bridge file"),
])
def test_case_refuses_ambiguous_inputs(capsys, argv, words):
    assert main(argv) == 2
    assert words in capsys.readouterr().err


@pytest.mark.slow
def test_records_gives_one_row_per_record(tmp_path, capsys):
    assert main(["records", str(DATA), "--out", str(tmp_path), "--no-cache", "--quiet"]) == 0
    df = pd.read_csv(tmp_path / "records.csv").set_index("record")
    assert sorted(df.index) == ["long_H", "noise_H", "pulse_H"]
    assert (df.separations_analytic > 0).all() and df.within_tolerance.all()
    page = (tmp_path / "records.md").read_text()
    assert "pulse_H.AT2 with pulse_V.AT2" in page and "| noise_H |" in page
    assert (tmp_path / "record_pulse_H.png").exists()
    # the long record is chaotic: the solvers part, and the page says what sets the horizon
    long = df.loc["long_H"]
    assert 5.0 < long.horizon_s < long.duration_s and long.predictability_s < long.duration_s
    assert long.separations_analytic > 40 and long.rate_per_s_analytic > 0
    assert ("as well as the physics allows" in page) == bool(long.at_predictability)
    assert "long_H (" in page


def test_verify_bridge_writes_its_page_and_passes(tmp_path, capsys):
    bridge_file = tmp_path / "second.toml"
    bridge_file.write_text(
        f'name = "second"\nbase = "{Path("examples/river-crossing.toml").resolve()}"\n'
        "[verify]\nperiods = [0.38]\nvh = [0.65]\ncontact = false\npulse = false\n"
        "convergence = false\nshear_keys = false\n"
        f'records = [["{(DATA / "pulse_H.AT2").resolve()}", '
        f'"{(DATA / "pulse_V.AT2").resolve()}"]]\n')
    out = tmp_path / "page"
    assert main(["verify", "--bridge", str(bridge_file), "--out", str(out), "--no-cache",
                 "--quiet"]) == 0
    summary = json.loads((out / "table1.json").read_text())
    assert summary["pass"] and summary["bridge"]["span"] == [30.0, 30.0]
    assert [r["period_s"] for r in summary["gated"]] == [0.38] * 3
    assert [r["record"] for r in summary["records"]] == ["pulse_H"]
    page = (out / "table1.md").read_text()
    assert page.startswith("# Bridge `second`")
    assert "The paper's Table 1 beside ours" not in page and "Error budget" not in page
    assert "example: a taller pier" in page                 # the sources of the file's values
    last = capsys.readouterr().out.strip().splitlines()[-1]
    # the page's first line and the command's last say the same, the record's check too
    # V/H = 0.65 at T = 0.38 s lifts nothing on this bridge, and the page says so
    words = ("PASS: 3 of 3 gated rows pass, 1 of 1 contact-force rows pass, 1 record within "
             "tolerance, 0 of 1 cases switched")
    assert "**Switching: not exercised.**" in page
    assert last == f"{words}; page {out / 'table1.md'}"
    assert f"**{words}**." in page


def test_sweep_and_study_take_a_bridge_file(tmp_path):
    bridge = Bridge.baseline().replace(span=30.0, pier_height=9.0)
    bridge_file = write_bridge(bridge, tmp_path / "b.toml")
    grid = tmp_path / "g.toml"
    grid.write_text('name = "g"\n[motion]\nperiod = [0.3]\n')
    out = tmp_path / "g.csv"
    assert main(["sweep", str(grid), "--bridge", str(bridge_file), "--out", str(out),
                 "--no-cache", "--quiet"]) == 0
    row = pd.read_csv(out).iloc[0]
    expected = analytic.solve(bridge, GroundMotion.harmonic(0.3))
    assert row.girder_y_m == pytest.approx(expected.peak("girder_y"), rel=1e-5)


# ---- the pieces behind the commands ------------------------------------------------------------
def test_records_are_paired_by_station_and_component(tmp_path):
    from compare.records import analysis as records
    names = ["RSN1063_NORTHR_RRS228.AT2", "RSN1063_NORTHR_RRS318.AT2",
             "RSN1063_NORTHR_RRS-UP.AT2", "ABC_HNE.AT2", "ABC_HNZ.AT2", "lonely_H1.AT2",
             "table.csv", "notes.txt.bak"]
    for name in names:
        (tmp_path / name).write_text("x")
    found = {r.name: r for r in records.discover(tmp_path, units="g")}
    assert sorted(found) == ["ABC_HN_E", "RSN1063_NORTHR_RRS_228", "RSN1063_NORTHR_RRS_318",
                             "lonely_H1", "table"]
    assert found["RSN1063_NORTHR_RRS_228"].vertical.name == "RSN1063_NORTHR_RRS-UP.AT2"
    assert found["ABC_HN_E"].vertical.name == "ABC_HNZ.AT2"
    assert found["lonely_H1"].vertical is None and found["table"].is_table
    (tmp_path / "RSN1063_NORTHR_RRS-DWN.AT2").write_text("x")
    with pytest.raises(ValueError, match="2 vertical components"):
        records.discover(tmp_path)
    with pytest.raises(ValueError, match="no record files"):
        records.discover(_empty(tmp_path))


def _empty(tmp_path):
    folder = tmp_path / "empty"
    folder.mkdir()
    return folder


def test_default_verify_periods_follow_the_bridge():
    import analytic
    from compare.verify.plan import VerifyPlan, default_periods
    bridge = read_bridge("examples/river-crossing.toml")
    periods, note = default_periods(bridge)
    own_h = float(analytic.periods(bridge, "horizontal", "contact", 1)[0])
    own_v = float(analytic.periods(bridge, "vertical", "contact", 1)[0])
    assert periods == tuple(sorted({round(own_v, 2), round(own_h, 2), round(1.5 * own_h, 2)}))
    assert f"{own_v:.3f} s" in note and f"{own_h:.3f} s" in note
    plan = VerifyPlan.for_bridge(bridge, {})
    assert [s.name for s in plan.gated] == ["fixed", "dynamic", "lift_vh_1.5", "contact",
                                            "pulse"]
    assert all(s.periods == periods for s in plan.gated[:4]) and not plan.paper


def test_a_bridge_files_page_designs_cases_that_lift_its_bearings_and_close_its_keys():
    """V/H = 0.65 lifts the river-crossing bridge's bearing at fewer than three of its own
    periods: the plan adds the smallest V/H of the ladder that lifts it at all three (1.5;
    at the V/H below it one stays down), and shear-key cases at which its keys close
    (the paper's two do not close them), each checked here by the analytic solver."""
    import analytic
    from bridge import GroundMotion
    from compare.verify import design
    from compare.verify.plan import VerifyPlan
    bridge = read_bridge("examples/river-crossing.toml")
    plan = VerifyPlan.for_bridge(bridge, {})
    lift = next(s for s in plan.gated if s.name.startswith("lift_"))

    def count(period, vh, kind, **options):
        return len(analytic.solve(bridge, GroundMotion.harmonic(period, vh=vh),
                                  **options).event_times(kind))
    assert all(count(p, lift.vh, "separation") > 0 for p in lift.periods)
    below = design.LIFT_VH[design.LIFT_VH.index(lift.vh) - 1]
    assert sum(count(p, below, "separation") > 0 for p in lift.periods) < len(lift.periods)
    assert any("the page adds V/H = 1.5" in note for note in plan.notes)
    assert plan.key_cases and len({t for t, _ in plan.key_cases}) == len(plan.key_cases)
    assert all(count(t, vh, "impact", shear_keys=True) > 0 for t, vh in plan.key_cases)
    assert all(count(t, vh, "impact", shear_keys=True) == 0 for t, vh in design.CASES)


@pytest.mark.parametrize("table, words", [
    ({"period": [0.2]}, "unknown keys ['period']"),
    ({"periods": []}, "non-empty list"),
    ({"periods": [0.2], "vh": [-1]}, "numbers > 0 or 'dynamic'"),
    ({"periods": [0.2], "pulse": "yes"}, "pulse must be true or false"),
    ({"periods": [0.2, -0.1]}, "periods must be > 0"),
    ({"periods": [0.2], "records": ["missing.AT2"]}, "no such file"),
    ({"periods": [0.2], "records": [{"horizontal": "a", "table": "b"}]}, "needs 'horizontal'"),
])
def test_a_bad_verify_table_is_refused_with_the_file_named(table, words):
    from compare.verify.plan import VerifyPlan
    with pytest.raises(ValueError, match=r"^b\.toml: \[verify\]: .*") as err:
        VerifyPlan.for_bridge(Bridge.baseline(), table, where="b.toml: [verify]")
    assert words in str(err.value)


def test_the_command_line_says_its_version(capsys):
    from importlib.metadata import version
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == \
        f"python -m compare {version('bridge-switching-workbench')}"


@pytest.mark.parametrize("text, m_s2", [("0.5g", 0.5 * 9.80665), ("0.5 g", 0.5 * 9.80665),
                                        ("320 gal", 3.2), ("3.2 m/s2", 3.2),
                                        ("3.2 m/s^2", 3.2), ("4", 4.0), ("250 cm/s2", 2.5)])
def test_accelerations_are_read_with_their_units(text, m_s2):
    from bridge.records import acceleration
    assert acceleration(text) == pytest.approx(m_s2)


def test_a_pga_in_g_from_the_shell_is_the_same_case(capsys):
    args = ["case", "--record", str(DATA / "pulse_H.AT2"), "--vertical", str(DATA / "pulse_V.AT2")]
    assert main(args + ["--pga", "0.5g"]) == 0
    in_g = capsys.readouterr().out
    assert main(args + ["--pga", str(0.5 * 9.80665)]) == 0
    assert capsys.readouterr().out == in_g


@pytest.mark.parametrize("value, words", [("0.5 ft/s2", "unknown acceleration unit 'ft/s2'"),
                                          ("fast", "not an acceleration")])
def test_an_acceleration_with_an_unknown_unit_is_refused(capsys, value, words):
    with pytest.raises(SystemExit):
        main(["case", "--period", "0.2", "--amplitude", value])
    assert words in capsys.readouterr().err


def _subcommands():
    import argparse

    from compare.cli import build_parser
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {name: sub for name, sub in action.choices.items()}


def test_every_command_follows_the_same_conventions():
    """-q beside every --quiet, -o beside every --out, a --cache beside every --no-cache, a
    help line for every option, and --out on every command that writes pages."""
    writes = {"verify", "table1", "external", "export", "records", "fragility", "audit",
              "study", "figures", "sweep"}
    for name, sub in _subcommands().items():
        flags = {s: a for a in sub._actions for s in a.option_strings}
        if "--quiet" in flags:
            assert flags["--quiet"] is flags.get("-q"), f"{name}: --quiet without -q"
        if "--out" in flags:
            assert flags["--out"] is flags.get("-o"), f"{name}: --out without -o"
        if "--no-cache" in flags:
            assert "--cache" in flags, f"{name}: --no-cache without --cache"
        if name in writes:
            assert "--out" in flags, f"{name} writes but has no --out"
        for action in sub._actions:
            if action.option_strings and action.dest != "help":
                assert action.help, f"{name} {action.option_strings}: no help"


def test_an_out_folder_that_cannot_be_written_is_refused_before_anything_runs(
        tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    assert main(["records", "bridge/data", "--out", str(blocker), "--quiet"]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err
    assert main(["figures", "-o", str(blocker / "sub"), "-q"]) == 2
    assert f"{blocker} is a file, not a folder" in capsys.readouterr().err


def test_the_baseline_is_a_variant_by_its_own_name(capsys):
    """--variant baseline is the shipped bridge, the same case as no --variant."""
    assert main(["case", "--period", "0.4", "--variant", "baseline"]) == 0
    named = capsys.readouterr().out
    assert main(["case", "--period", "0.4"]) == 0
    assert capsys.readouterr().out == named


@pytest.mark.parametrize("at", ["T1h", "t1v", "0.4s", "0.4"])
def test_a_record_scaled_to_a_spectral_acceleration_has_it(at):
    """--sa SA@PERIOD: after scaling, the record's 5 %-damped Sa at that period (the bridge's
    first horizontal, the vertical component's at the first vertical, or seconds) is SA."""
    from compare.cli import _spectral, scaled_to_sa
    from compare.fragility import intensity
    bridge = Bridge.baseline()
    motion = GroundMotion.from_at2("bridge/data/pulse_H.AT2", "bridge/data/pulse_V.AT2")
    sa, spec = _spectral(f"0.8g@{at}")
    assert sa == pytest.approx(0.8 * 9.80665)
    scaled, period, factor = scaled_to_sa(motion, bridge, sa, spec)
    direction = "vertical" if spec == "t1v" else "horizontal"
    t, a = intensity.component(scaled, direction)
    assert intensity.spectral_acceleration(t, a, period) == pytest.approx(sa, rel=1e-12)
    expected = {"t1h": intensity.bridge_periods(bridge)["t1h"],
                "t1v": intensity.bridge_periods(bridge)["t1v"]}.get(spec, 0.4)
    assert period == pytest.approx(expected)
    # both components by the one factor
    t0, h0 = intensity.component(motion, "horizontal")
    t1, h1 = intensity.component(scaled, "horizontal")
    assert np.max(np.abs(h1)) == pytest.approx(factor * np.max(np.abs(h0)), rel=1e-12)


@pytest.mark.parametrize("argv, words", [
    (["--sa", "0.8g@T1h", "--period", "0.2"], "--sa scales a --record or a --table"),
    (["--sa", "0.8g@T1h", "--pga", "0.5g", "--record", "bridge/data/pulse_H.AT2"],
     "give --pga or --sa, not both"),
    # a period far beyond the 3 s record scaled it by 2e9 (a 66 000 km girder displacement)
    (["--sa", "0.8g@1e4s", "--record", "bridge/data/pulse_H.AT2"],
     "is longer than the record's 3 s"),
    (["--sa", "800g@0.4s", "--record", "bridge/data/pulse_H.AT2"],
     "beyond a factor of 100 either way"),
], ids=["no record", "both", "period beyond the record", "absurd factor"])
def test_sa_refuses_what_it_cannot_scale(capsys, argv, words):
    assert main(["case", *argv]) == 2
    assert words in capsys.readouterr().err


@pytest.mark.parametrize("text", ["0.8g", "0.8g@T2x", "0.8g@-1s"])
def test_a_malformed_sa_is_a_usage_error(capsys, text):
    with pytest.raises(SystemExit):
        main(["case", "--record", "bridge/data/pulse_H.AT2", "--sa", text])
    assert "--sa" in capsys.readouterr().err
