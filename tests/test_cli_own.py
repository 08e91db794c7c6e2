"""Your own bridge and records from the shell (issue 15): `case` with a record gives the
Python API's numbers, `records` one row per record, `verify --bridge` a page that passes."""
import json
from pathlib import Path

import pandas as pd
import pytest

import analytic
from bridge import Bridge, GroundMotion
from compare.__main__ import case_lines, main

DATA = Path("bridge/data")


def test_case_with_a_record_prints_the_python_apis_numbers(capsys, tmp_path):
    out = tmp_path / "h.csv"
    assert main(["case", "--record", str(DATA / "pulse_H.AT2"), "--vertical",
                 str(DATA / "pulse_V.AT2"), "--pga", "5.0", "--csv", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    motion = GroundMotion.from_at2(DATA / "pulse_H.AT2", DATA / "pulse_V.AT2", pga=5.0)
    resp = analytic.solve(Bridge.baseline(), motion)
    assert printed[:-1] == case_lines(resp)
    assert "separations: " in printed[4] and int(printed[4].split()[1].rstrip(",")) > 0
    frame = pd.read_csv(out, index_col=0)
    assert frame.girder_y.abs().max() == pytest.approx(resp.peak("girder_y"), rel=1e-12)


def test_case_with_a_table_and_a_bridge_file(capsys, tmp_path):
    table = tmp_path / "r.csv"
    motion = GroundMotion.pulse(0.25, 0.25)
    h, v = motion.linear_samples("horizontal")[1], motion.linear_samples("vertical")[1]
    lines = ["t,h,v"] + [f"{float(t)!r},{float(a) / 9.80665!r},{float(b) / 9.80665!r}"
                         for t, a, b in zip(motion.time, h, v)]
    table.write_text("\n".join(lines) + "\n")
    bridge_file = tmp_path / "b.toml"
    Bridge.baseline().replace(span=30.0).to_toml(bridge_file)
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
    assert summary["pass"] and summary["bridge"]["span"] == 30.0
    assert [r["period_s"] for r in summary["gated"]] == [0.38] * 3
    assert [r["record"] for r in summary["records"]] == ["pulse_H"]
    page = (out / "table1.md").read_text()
    assert page.startswith("# Bridge `second`")
    assert "The paper's Table 1 beside ours" not in page and "Error budget" not in page
    assert "example: a taller pier" in page                 # the sources of the file's values


def test_sweep_and_study_take_a_bridge_file(tmp_path):
    bridge = Bridge.baseline().replace(span=30.0, pier_height=9.0)
    bridge_file = bridge.to_toml(tmp_path / "b.toml")
    grid = tmp_path / "g.toml"
    grid.write_text('name = "g"\n[motion]\nperiod = [0.3]\n')
    out = tmp_path / "g.csv"
    assert main(["sweep", str(grid), "--bridge", str(bridge_file), "--out", str(out),
                 "--no-cache", "--quiet"]) == 0
    row = pd.read_csv(out).iloc[0]
    expected = analytic.solve(bridge, GroundMotion.harmonic(0.3))
    assert row.girder_y_m == pytest.approx(expected.peak("girder_y"), rel=1e-5)
