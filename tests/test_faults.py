"""Odd inputs and faults: each gives a correct result or a clear error naming the
field, file or limit, and nothing computed is lost. The resolution checks, the records, the
output grid, the sweep cache and its failures, orphaned workers, and the limits."""
import json
import math
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import analytic
import fem
from bridge import Bridge, GroundMotion, ResolutionError
from bridge.records import RecordError, write_at2
from bridge.timegrid import output_times
from compare.run.sweep import Sweep, SweepError, case_hash, run

B = Bridge.baseline()
ROOT = Path(__file__).resolve().parent.parent


# ---- resolution: refined or refused ------------------------------------------------------
def test_a_stiff_bearing_is_refined_until_its_landings_are_resolved():
    stiff = B.replace(bearing_kz=2e11)
    resp = analytic.solve(stiff, GroundMotion.harmonic(0.2, t_end=0.6))
    verdict = resp.meta["converged"]
    assert verdict["verdict"] and verdict["vertical_modes"] >= 20
    assert "resolve the landings" in verdict["reason"]
    # the richer solve the check made is the response, its energies observed
    assert np.isfinite(resp.frame.vertical_energy).all()
    five = analytic.solve(stiff, GroundMotion.harmonic(0.2, t_end=0.6), modal_check=False)
    assert five.meta["converged"] == {"verdict": None, "vertical_modes": 5,
                                      "reason": "not checked (modal_check=False)"}
    # the unchecked 5-mode answer is the silently wrong one the check refuses to give
    assert five.frame.contact_force.max() > 1.05 * resp.frame.contact_force.max()


def test_the_baseline_passes_the_check_with_its_five_modes():
    resp = analytic.solve(B, GroundMotion.harmonic(0.2, t_end=1.0))
    assert resp.meta["converged"]["vertical_modes"] == 5
    assert resp.meta["converged"]["check_modes"] == 10


def test_a_bearing_too_stiff_for_any_refinement_is_refused():
    with pytest.raises(ResolutionError, match=r"not resolved with up to 60 modes.*MAX_MODES"):
        analytic.solve(B.replace(bearing_kz=1e15), GroundMotion.harmonic(0.2, t_end=0.6))
    with pytest.raises(ResolutionError, match=r"MAX_ELEMENT_STEPS"):
        fem.solver.Plan.of(B.replace(bearing_kz=1e15), GroundMotion.harmonic(0.2),
                           fem.Options())
    # a second of motion is refused before the first step, naming what set the step
    with pytest.raises(ResolutionError, match=r"1\.65e-06 s \(set by the landings.*"
                                              r"K_z = 1e\+15 N/m\).*MAX_ELEMENT_STEPS"):
        fem.solve(B.replace(bearing_kz=1e15), GroundMotion.harmonic(0.2, t_end=1.0))


def test_opensees_refines_its_step_to_the_contact_period():
    stiff = fem.solver.Plan.of(B.replace(bearing_kz=2e11), GroundMotion.harmonic(0.2),
                               fem.Options())
    base = fem.solver.Plan.of(B, GroundMotion.harmonic(0.2), fem.Options())
    assert base.substeps == 4 and "67 steps of the" in base.converged["rule"]
    per_period = fem.solver.STEPS_PER_CONTACT_PERIOD
    assert stiff.dt / stiff.substeps <= stiff.converged["contact_period_s"] / per_period
    assert "refined" in stiff.converged["rule"]
    # a rule is not a test: nothing reads True that no comparison produced
    assert base.converged["verdict"] is None and stiff.converged["verdict"] is None
    assert base.converged["reason"].startswith("not checked")


@pytest.mark.parametrize("solve", [analytic.solve, fem.solve])
def test_no_dead_load_with_a_unilateral_bearing_is_refused(solve):
    with pytest.raises(ValueError, match=r"Bridge\.gravity = 0 with a compression-only"):
        solve(B.replace(gravity=0.0), GroundMotion.harmonic(0.2, t_end=0.1))


def test_no_dead_load_is_fine_with_a_bilateral_bearing():
    resp = analytic.solve(B.replace(gravity=0.0), GroundMotion.harmonic(0.2, t_end=0.2),
                          switching="none")
    assert resp.meta_at("static_contact_force_N") == pytest.approx(0.0, abs=1e-3)


@pytest.mark.parametrize("solve", [analytic.solve, fem.solve])
def test_arguments_of_the_wrong_type_are_named(solve):
    motion = GroundMotion.harmonic(0.2, t_end=0.1)
    with pytest.raises(TypeError, match=r"bridge must be a bridge\.Bridge, got HarmonicMotion"):
        solve(motion, B)


# ---- records -----------------------------------------------------------------------------
def _pair(tmp_path, h, v, dt=0.01):
    return write_at2(tmp_path / "h.AT2", dt, np.asarray(h)), \
        write_at2(tmp_path / "v.AT2", dt, np.asarray(v))


def test_a_longer_vertical_component_is_kept_whole(tmp_path):
    h, v = _pair(tmp_path, [0.0, 1.0, 0.0], [0.0, 1.0, 2.0, 3.0, 0.0])
    m = GroundMotion.from_at2(h, v)
    assert m.t_end == pytest.approx(0.04)
    np.testing.assert_allclose(m.acceleration("vertical", [0.02, 0.03]), [2.0, 3.0], rtol=1e-9)
    np.testing.assert_allclose(m.acceleration("horizontal", [0.03, 0.04]), [0.0, 0.0])


def test_a_sub_sample_delay_is_applied_exactly(tmp_path):
    v = np.sin(np.linspace(0.0, 3.0, 31))
    h, vp = _pair(tmp_path, np.ones(31), v)
    m = GroundMotion.from_at2(h, vp, vertical_delay=0.005)
    t = np.linspace(0.01, 0.3, 59)
    expected = np.interp(t - 0.005, 0.01 * np.arange(31), v)
    np.testing.assert_allclose(m.acceleration("vertical", t), expected, rtol=1e-9, atol=1e-12)
    # both solvers follow it: the analytic one through its segments, OpenSees its samples
    times, values = m.samples("vertical", None)
    np.testing.assert_allclose(times[1:] - 0.005, 0.01 * np.arange(times.size - 1), atol=1e-15)


def test_a_missing_table_column_and_implausible_steps_are_refused(tmp_path):
    table = tmp_path / "t.csv"
    table.write_text("0,0,0\n0.01,1,2\n0.02,2,4\n")
    with pytest.raises(RecordError, match=r"t\.csv: line 1: 3 columns, but column 5"):
        GroundMotion.from_table(table, columns=(0, 1, 5))
    ms = tmp_path / "ms.csv"
    ms.write_text("time_ms,h\n0,0\n10,1\n20,0\n")
    with pytest.raises(RecordError, match=r"ms\.csv: line 3: a time step of 10 s is outside"):
        GroundMotion.from_table(ms)
    coarse = tmp_path / "coarse.AT2"
    coarse.write_text("PEER\nrecord\nUNITS OF G\nNPTS= 2, DT= 10 SEC\n0 1\n")
    with pytest.raises(RecordError, match=r"coarse\.AT2: line 4: a time step of 10 s"):
        GroundMotion.from_at2(coarse)


def test_binary_and_foreign_files_are_named_with_their_line(tmp_path):
    binary = tmp_path / "b.AT2"
    binary.write_bytes(b"PEER\nrecord\n\x00\x01\x02")
    with pytest.raises(RecordError, match=r"b\.AT2: line 3: a NUL byte"):
        GroundMotion.from_at2(binary)
    latin = tmp_path / "l.AT2"
    latin.write_bytes(b"PEER\nSt\xe9 station\nUNITS OF G\nNPTS= 2, DT= 0.01 SEC\n0 1\n")
    assert GroundMotion.from_at2(latin).t_end == pytest.approx(0.01)   # a Latin-1 title
    foreign = tmp_path / "f.AT2"
    foreign.write_bytes(b"PEER\nrecord\nUNITS OF G\nNPTS= 2, DT= 0.01 SEC\n0 \xff\n")
    with pytest.raises(RecordError, match=r"f\.AT2: line 5: byte 0xff is not text"):
        GroundMotion.from_at2(foreign)


def test_an_all_zero_record_cannot_be_scaled(tmp_path):
    h = write_at2(tmp_path / "z.AT2", 0.01, np.zeros(5))
    with pytest.raises(ValueError, match=r"GroundMotion\.pga: the horizontal component is zero"):
        GroundMotion.from_at2(h, pga=5.0)


# ---- the output grid ---------------------------------------------------------------------
def test_the_output_grid_ends_at_t_end(tmp_path):
    rec = GroundMotion.from_at2(write_at2(tmp_path / "r.AT2", 0.005, np.sin(np.arange(801))))
    grid = output_times(rec.t_end, analytic.default_step(B, rec))
    # 5 ms is coarser than the baseline's 3.9 ms limit: halved, so every sample stays on it
    assert grid.size == 1601 and grid[-1] == pytest.approx(4.0, abs=1e-12)
    np.testing.assert_allclose(grid[::2], rec.time, atol=1e-12)
    slow = analytic.solve(B, GroundMotion.harmonic(1e6))
    assert slow.time[-1] == 3.0
    assert np.all(np.isfinite(slow.frame.girder_y))


def test_opensees_steps_a_shorter_last_step():
    motion = GroundMotion.harmonic(0.2, vh=0.0, t_end=0.1005)
    an = analytic.solve(B, motion, switching="none", dt=0.001)
    fe = fem.solve(B, motion, switching="none", dt=0.001)
    assert an.time[-1] == fe.time[-1] == 0.1005
    assert fe.frame.pier_top_y.iloc[-1] == pytest.approx(an.frame.pier_top_y.iloc[-1],
                                                         rel=0.02)


def test_a_run_asking_for_too_many_rows_is_refused():
    with pytest.raises(ValueError, match=r"over the limit of 1e\+07 \(bridge\.timegrid\.MAX_ROWS\)"):
        analytic.solve(B, GroundMotion.harmonic(1e-6))


def test_a_bridge_whose_modes_cannot_be_scanned_is_refused():
    with pytest.raises(ValueError, match=r"MAX_SCAN_POINTS"):
        # bilateral, so that the bearing's tension at rest (refused first) does not apply
        analytic.solve(B.replace(span=0.1), GroundMotion.harmonic(0.2, t_end=1.0),
                       switching="none", shear_keys=True)


# ---- sweeps: nothing computed is lost ----------------------------------------------------
def _sweep(name="faults", **motion):
    return Sweep(name, motion={"period": [0.15, 0.2, 0.25], "t_end": [0.3], **motion})


def test_invalid_cache_entries_are_recomputed_and_said_once(tmp_path, capsys):
    sweep = _sweep()
    first = run(sweep, executor=ThreadPoolExecutor(1), cache=tmp_path, progress=False)
    paths = [tmp_path / f"{case_hash(case)}.json" for _, case in sweep.cases()]
    paths[0].write_text("{}")
    paths[1].write_text(paths[1].read_text()[:20])              # truncated
    row = json.loads(paths[2].read_text())
    del row["girder_y_m"]
    paths[2].write_text(json.dumps(row))
    again = run(sweep, executor=ThreadPoolExecutor(1), cache=tmp_path, progress=False)
    err = capsys.readouterr().err
    assert err.count("sweep cache: 3 invalid entries") == 1
    assert not again.girder_y_m.isna().any()
    pd.testing.assert_frame_equal(again, first)
    assert all(json.loads(p.read_text())["girder_y_m"] > 0 for p in paths)


def test_a_failing_case_loses_no_other_case(tmp_path):
    sweep = Sweep("mixed", motion={"period": [0.2], "t_end": [0.3, 0.0005, 0.2]},
                  options={"dt": [0.001]})
    with pytest.raises(SweepError, match=r"(?s)1 of 3 sweep cases failed.*'t_end': 0\.0005"):
        run(sweep, executor=ThreadPoolExecutor(1), cache=tmp_path, progress=False)
    assert len(list(tmp_path.glob("*.json"))) == 2
    # a rerun computes only what is missing: the same failure, nothing recomputed
    stamps = {p: p.stat().st_mtime_ns for p in tmp_path.glob("*.json")}
    with pytest.raises(SweepError):
        run(sweep, executor=ThreadPoolExecutor(1), cache=tmp_path, progress=False)
    assert {p: p.stat().st_mtime_ns for p in tmp_path.glob("*.json")} == stamps


def test_a_sweep_name_stays_inside_reports():
    with pytest.raises(ValueError, match=r"Sweep\.name must be letters"):
        Sweep("../../x", motion={"period": [0.2]})


def test_a_malformed_sweep_file_is_named(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[motion\nperiod = [0.2]\n")
    from compare.run import sweep_file
    with pytest.raises(ValueError, match=r"bad\.toml: not a valid TOML file"):
        sweep_file.read(bad)


def test_a_large_sweep_shows_progress_while_it_prepares(tmp_path, capsys):
    from compare.run.sweep import _prepare
    big = Sweep("big", motion={"period": list(np.linspace(0.1, 0.5, 40)),
                               "vh": list(np.linspace(0.0, 1.0, 50))})
    items, hashes = _prepare(big, progress=True)
    assert len(items) == len(set(hashes)) == 2000
    assert "big: preparing" in capsys.readouterr().err


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_killed_sweep_leaves_no_worker_behind(tmp_path):
    spec = tmp_path / "long.toml"
    spec.write_text("name = 'long'\n[motion]\nperiod = [%s]\n" %
                    ", ".join(f"{p:.4f}" for p in np.linspace(0.1, 0.5, 400)))
    proc = subprocess.Popen([sys.executable, "-m", "compare", "sweep", str(spec), "--no-cache",
                             "--quiet", "--out", str(tmp_path / "out.csv")], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        workers = []
        while time.monotonic() < deadline and not workers:
            time.sleep(0.2)
            workers = _children(proc.pid)
        assert workers, "the sweep started no worker"
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and any(Path(f"/proc/{w}").exists() for w in workers):
            time.sleep(0.2)
        alive = [w for w in workers if Path(f"/proc/{w}").exists()
                 and "Z" not in Path(f"/proc/{w}/stat").read_text().rsplit(")", 1)[1][:3]]
        assert alive == []
    finally:
        if proc.poll() is None:
            proc.kill()
        for w in _children(proc.pid):
            os.kill(w, signal.SIGKILL)
    assert math.isfinite(proc.returncode)


def test_a_library_upgrade_changes_the_cache_key(monkeypatch):
    from compare.run import cache
    before = cache.code_version("analytic")
    versions = cache.library_versions("analytic")
    assert set(versions) == {"numpy", "scipy", "numba"}
    cache.code_version.cache_clear()
    monkeypatch.setattr(cache, "library_versions",
                        lambda solver: {**versions, "numpy": versions["numpy"] + ".post1"})
    try:
        assert cache.code_version("analytic") != before
    finally:
        cache.code_version.cache_clear()


def test_the_cache_command_counts_and_clears_entries(tmp_path, capsys):
    from compare.cli import main
    (tmp_path / "responses").mkdir()
    (tmp_path / "responses" / "a.pkl").write_bytes(b"x" * 1000)
    (tmp_path / "fragility-1").mkdir()
    (tmp_path / "fragility-1" / "b.json").write_text("{}")
    (tmp_path / "notes.txt").write_text("kept")
    assert main(["cache", "--cache", str(tmp_path)]) == 0
    assert "2 entries" in capsys.readouterr().out
    assert main(["cache", "--cache", str(tmp_path), "--clear"]) == 0
    assert "removed 2 cache entries" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]
