"""Odd inputs beside tests/test_faults.py: each gives a correct result or a clear error that
names the field, file, option or limit, and nothing computed is lost. A bearing in tension
at rest, demands past capacity, record folders whose files pair in more than one way or not
at all, a record a solver refuses, options that do not apply, outputs that cannot be
written, cache entries that are not responses, names that would leave reports/."""
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import analytic
import fem
from bridge import Bridge, GroundMotion, Response
from bridge.capacity import static_bearing_force
from compare.cli import main
from compare.records import analysis as records
from compare.records import folder as records_folder
from compare.render import records_page
from compare.run.paths import default_folder

B = Bridge.baseline()
DATA = Path(__file__).resolve().parent.parent / "bridge" / "data"


# ---- the problem itself ---------------------------------------------------------------
@pytest.mark.parametrize("solve", [analytic.solve, fem.solve])
def test_a_bearing_in_tension_at_rest_is_refused_naming_the_static_force(solve):
    short = B.replace(span=5.0)
    assert static_bearing_force(short) < 0.0
    with pytest.raises(ValueError, match=r"static bearing force is not compression at "
                                         r"interior support\(s\) 1 \(-13\.3\d* kN\).*pier "
                                         r"shortens.*girder sags"):
        solve(short, GroundMotion.harmonic(0.2, t_end=0.1))


def test_a_bearing_in_tension_at_rest_is_fine_when_bilateral():
    resp = analytic.solve(B.replace(span=5.0), GroundMotion.harmonic(0.2, t_end=0.1),
                          switching="none")
    assert resp.meta_at("static_contact_force_N") == pytest.approx(
        static_bearing_force(B.replace(span=5.0)), rel=1e-6)


def test_a_demand_past_capacity_is_flagged_beside_the_number(capsys):
    resp = analytic.solve(B, GroundMotion.harmonic(0.2, t_end=1.0))
    flagged = resp.beyond_capacity()
    assert set(flagged) == {"dcr_moment"} and flagged["dcr_moment"] > 1.0
    assert main(["case", "--period", "0.2", "--t-end", "1.0"]) == 0
    printed = capsys.readouterr().out
    assert f"beyond capacity: dcr_moment = {flagged['dcr_moment']:.2f}" in printed
    # a quiet motion stays elastic, and says nothing
    calm = analytic.solve(B, GroundMotion.harmonic(0.2, amplitude=0.5, vh=0.0, t_end=1.0))
    assert calm.beyond_capacity() == {}
    from compare.verify.demands import beyond_capacity
    assert "pier-base moment exceeds M_u" in beyond_capacity(resp, calm)
    assert beyond_capacity(calm) == ""
    # beside a table of both solvers, each one's ratio is named, not the larger one alone
    fe = fem.solve(B, GroundMotion.harmonic(0.2, t_end=1.0))
    both = beyond_capacity(resp, fe)
    assert both.startswith(f"dcr_moment = {flagged['dcr_moment']:.2f} (analytic) and "
                           f"{fe.peak('dcr_moment'):.2f} (opensees): ")


def test_a_peak_of_an_unknown_column_lists_the_columns():
    resp = analytic.solve(B, GroundMotion.harmonic(0.4, vh=0.0, t_end=0.2))
    with pytest.raises(KeyError, match=r"no numeric column 'girder_q'.*girder_y, pier_top_y"):
        resp.peak("girder_q")
    with pytest.raises(KeyError, match=r"no numeric column 'state'"):
        resp.peak("state")


def test_a_bridge_name_that_would_leave_reports_is_refused():
    with pytest.raises(ValueError, match=r"Bridge\.variant must be letters.*'\.\./\.\./x'"):
        B.replace(variant="../../x")
    with pytest.raises(ValueError, match=r"Bridge\.variant"):
        B.replace(variant="a/b")
    assert B.replace(variant="river-crossing.v2").variant == "river-crossing.v2"


def test_a_bridge_named_baseline_with_other_values_does_not_take_the_baselines_pages():
    impostor = B.replace(span=30.0, variant="baseline")
    with pytest.raises(ValueError, match=r"differs from the shipped baseline \(span\).*name "
                                         r"of its own"):
        default_folder(DATA, impostor)
    assert default_folder(DATA, B).name == "records_data"


# ---- record folders -------------------------------------------------------------------
def _folder(tmp_path, names, source=DATA / "pulse_H.AT2"):
    folder = tmp_path / "records"
    folder.mkdir()
    for name in names:
        (folder / name).write_bytes(source.read_bytes())
    return folder


def test_a_vertical_pairs_with_the_station_it_names_whatever_the_horizontal_reads_as(tmp_path):
    found = records.survey(_folder(tmp_path, [
        "OAKLAND_STATION.AT2", "OAKLAND_STATION_UP.AT2", "EQ1.AT2", "EQ1V.AT2",
        "notes.md"]))
    pairs = {r.name: (r.horizontal.name, r.vertical and r.vertical.name) for r in found.records}
    assert pairs == {"OAKLAND_STATION": ("OAKLAND_STATION.AT2", "OAKLAND_STATION_UP.AT2"),
                     "EQ1": ("EQ1.AT2", "EQ1V.AT2")}
    assert found.unused == [("notes.md", "not a record file (*.AT2, or tables .csv, .txt, "
                                         ".dat)")]


def test_a_vertical_that_pairs_with_nothing_is_an_error_naming_it(tmp_path):
    with pytest.raises(ValueError, match=r"BBB_UP\.AT2: a vertical component \(UP\) of station "
                                         r"'BBB', but no horizontal file"):
        records.survey(_folder(tmp_path, ["AAA_H1.AT2", "BBB_UP.AT2"]))


def test_a_folder_of_verticals_only_names_the_vertical(tmp_path):
    with pytest.raises(ValueError, match=r"STA_UP\.AT2: a vertical component"):
        records.survey(_folder(tmp_path, ["STA_UP.AT2"]))


def test_a_record_that_cannot_be_read_is_listed_and_the_others_written(tmp_path):
    folder = _folder(tmp_path, ["pulse_H.AT2"])
    (folder / "pulse_V.AT2").write_bytes((DATA / "pulse_V.AT2").read_bytes())
    (folder / "broken.csv").write_text("time,h\n0,0\n0.01,x\n")
    out = tmp_path / "out"
    code = main(["records", str(folder), "--out", str(out), "--no-cache", "--quiet"])
    assert code == 1
    page = (out / "records.md").read_text()
    assert "`broken`: cannot be read:" in page and "line 3" in page
    assert "pulse_H" in (out / "records.csv").read_text()


def test_a_record_a_solver_refuses_is_listed_with_its_reason(tmp_path):
    """A 300 s record needs more OpenSees steps than its limit: refused at once, listed,
    and the pulse beside it still runs and is written."""
    folder = _folder(tmp_path, ["pulse_H.AT2", "pulse_V.AT2"])
    t = np.arange(0.0, 300.0, 0.05)
    quiet = 0.001 * np.sin(2 * np.pi * t)
    (folder / "long.csv").write_text("t,h\n" + "\n".join(f"{a:.4f},{b:.6g}" for a, b in
                                                          zip(t, quiet)) + "\n")
    result = records_folder.run(folder, B, cache=None, progress=False)
    assert [name for name, _ in result.refused] == ["long"]
    assert "ResolutionError" in result.refused[0][1]
    assert list(result.table.record) == ["pulse_H"]
    assert any("record long: refused" in f for f in result.failures)
    page = records_page.write(result, B, tmp_path / "out")
    assert "`long`: ResolutionError" in page.read_text()


# ---- options and outputs --------------------------------------------------------------
@pytest.mark.parametrize("argv, words", [
    (["--table", "t.csv", "--amplitude", "50", "--vh", "3"],
     "--amplitude, --vh shape the harmonic of --period"),
    (["--record", "h.AT2", "--vh", "3"], "--vh shape the harmonic"),
    (["--period", "0.2", "--solver", "opensees", "--n-modes", "7"],
     "--n-modes applies to --solver analytic only"),
    (["--period", "0.2", "--solver", "opensees", "--no-modal-check"],
     "--no-modal-check applies to --solver analytic only"),
])
def test_options_that_do_not_apply_are_refused(argv, words, capsys):
    assert main(["case", *argv]) == 2
    assert words in capsys.readouterr().err


def test_no_modal_check_reaches_the_solver(capsys):
    assert main(["case", "--period", "0.2", "--t-end", "0.5", "--no-modal-check"]) == 0
    assert "separations: 1" in capsys.readouterr().out


def test_an_output_that_cannot_be_written_is_refused_before_computing(monkeypatch, capsys,
                                                                      tmp_path):
    from compare.run import solvers

    def never(name):
        raise AssertionError("computed before the output was checked")
    monkeypatch.setattr(solvers, "get", never)
    assert main(["case", "--period", "0.2", "--csv", "/missing/dir/out.csv"]) == 2
    assert "the folder /missing/dir does not exist" in capsys.readouterr().err
    assert main(["case", "--period", "0.2", "--csv", str(tmp_path)]) == 2
    assert "is a folder, not a file" in capsys.readouterr().err


def test_a_closed_pipe_ends_quietly():
    run = subprocess.Popen([sys.executable, "-m", "compare", "case", "--period", "0.2",
                            "--t-end", "0.3"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           cwd=DATA.parent.parent)
    run.stdout.close()                      # the reader is gone before the first line
    err = run.stderr.read().decode()
    # the one line a first solve in a fresh copy owes (analytic.kernel.prepare), nothing else
    said = [line for line in err.splitlines()
            if not line.startswith("analytic: compiling the solver's loops")]
    assert run.wait() == 0 and said == []


# ---- the response cache ---------------------------------------------------------------
def _case():
    from compare.run.cases import Case
    return Case(B, GroundMotion.harmonic(0.4, vh=0.0, t_end=0.2), "analytic")


def test_a_cache_entry_holding_another_object_is_recomputed(tmp_path, capsys):
    from compare.run.cache import case_hash
    from compare.run.cases import run_all
    case = _case()
    (tmp_path / f"{case_hash(case)}.pkl").write_bytes(pickle.dumps({"not": "a response"}))
    [resp] = run_all([case], progress=False, cache=tmp_path)
    assert isinstance(resp, Response)
    assert "1 invalid entry" in capsys.readouterr().err


def test_a_cache_that_cannot_be_written_costs_nothing_computed(tmp_path, capsys):
    from compare.run.cases import run_all
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    [resp] = run_all([_case()], progress=False, cache=blocked)
    assert isinstance(resp, Response)
    err = capsys.readouterr().err
    assert err.count("response cache: cannot write") == 1 and "without the cache" in err


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_a_cache_folder_without_permission_costs_nothing_computed(tmp_path, capsys):
    from compare.run.cases import run_all
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    [resp] = run_all([_case()], progress=False, cache=locked)
    assert isinstance(resp, Response)


# ---- verdicts that a comparison produced ----------------------------------------------
def test_a_chaotic_record_is_checked_up_to_its_own_horizon():
    """At 6 m/s2 the long record's bounces are chaotic: the solution parts from itself under
    a 1e-6 input change seconds before the record ends. The check still gives a verdict
    (not a bearing too stiff for the modal model, the cause it used to name): either more
    modes agree over the whole history, or up to a horizon at least as far as the solution
    is predictable, and then it says the rest is chaotic. Which of the two a machine's
    round-off reaches is itself chaotic, so both are allowed; the chaos is checked apart."""
    from bridge.contract import events_horizon
    motion = GroundMotion.from_at2(DATA / "long_H.AT2", DATA / "long_V.AT2", pga=6.0)
    resp = analytic.solve(B, motion)
    checked = resp.meta["converged"]
    dt = resp.meta["options"]["dt"]
    assert checked["verdict"] is True
    twin = analytic.solve(B, motion.scaled(1.0 + 1e-6), modal_check=False,
                          n_modes=checked["vertical_modes"])
    assert events_horizon(resp.events, twin.events, dt, motion.t_end) < motion.t_end - 1.0
    if "horizon_s" in checked:
        assert checked["predictability_s"] < motion.t_end - 1.0
        assert checked["horizon_s"] >= checked["predictability_s"] - dt
        assert "chaotic, not under-resolved" in checked["reason"]
    else:
        assert "separations bearing by bearing" in checked["reason"]


def test_an_opensees_verdict_comes_from_refined_solves():
    motion = GroundMotion.harmonic(0.2, t_end=0.6)
    plain = fem.solve(B, motion)
    assert plain.meta["converged"]["verdict"] is None
    checked = fem.solve(B, motion, discretisation_check=True)
    verdict = checked.meta["converged"]
    assert verdict["verdict"] is True and "half the step and twice the mesh agree" in \
        verdict["reason"]
    for name in ("step_check", "mesh_check"):
        assert verdict[name]["largest_change"] <= fem.solver.CHECK_TOLERANCE
        assert verdict[name]["separations"][0] == verdict[name]["separations"][1] > 0
    # the check can fail: a history 2 % off is not the same solution
    moved = Response(checked.frame.assign(girder_y=1.02 * checked.frame.girder_y),
                     checked.meta)
    found = fem.solver.check_agreement(checked, moved, 1e-3)
    assert not found["agree"] and found["of"] == "girder_y"
    assert found["largest_change"] == pytest.approx(0.02)


# ---- errors that name what is wrong ---------------------------------------------------
def test_a_bridge_file_whose_base_is_a_folder_names_it(tmp_path):
    from bridge.files import BridgeFileError, read
    path = tmp_path / "b.toml"
    path.write_text('base = "."\n')
    with pytest.raises(BridgeFileError, match=r"b\.toml: line 1: base: '\.' is a folder"):
        read(path)


def test_a_table_whose_times_fall_names_the_line(tmp_path):
    from bridge.records import RecordError
    path = tmp_path / "t.csv"
    path.write_text("t,h\n0.02,0\n0.01,1\n0.0,0\n")
    with pytest.raises(RecordError, match=r"t\.csv: line 3: time 0\.01 s does not increase"):
        GroundMotion.from_table(path)


# ---- peaks found, not sampled ---------------------------------------------------------
def test_an_analytic_peak_does_not_depend_on_the_output_step():
    """A stiff bearing's landing lasts less than a 1 ms output step: the largest sample
    misses most of its force, the located peak does not."""
    stiff, motion = B.replace(bearing_kz=2e11), GroundMotion.harmonic(0.2, t_end=1.0)
    coarse = analytic.solve(stiff, motion, dt=1e-3)
    fine = analytic.solve(stiff, motion, dt=2.5e-4)
    for column in ("contact_force", "girder_y", "bearing_y", "pier_base_moment"):
        assert coarse.peak(column) == pytest.approx(fine.peak(column), rel=1e-4), column
        assert coarse.peak(column) >= coarse.frame[column].abs().max()
    assert coarse.frame.contact_force.max() < 0.95 * coarse.peak("contact_force")


def test_an_opensees_peak_is_the_largest_over_its_analysis_steps():
    motion = GroundMotion.harmonic(0.2, t_end=0.8)
    coarse, fine = fem.solve(B, motion, dt=1e-3), fem.solve(B, motion, dt=5e-4)
    for column in ("contact_force", "girder_y", "bearing_y"):
        assert coarse.peak(column) == pytest.approx(fine.peak(column), rel=1e-6), column
        assert coarse.peak(column) >= coarse.frame[column].abs().max()


def test_a_peak_up_to_a_time_takes_the_located_peaks_before_it():
    resp = analytic.solve(B, GroundMotion.harmonic(0.4, vh=0.0, t_end=0.5), switching="none")
    found = resp.meta["peaks"]["girder_y"]
    assert found["times"] and all(abs(v) <= resp.peak("girder_y") for v in found["values"])
    half = resp.peak("girder_y", until=0.25)
    assert half <= resp.peak("girder_y")
    assert half >= resp.frame.girder_y[resp.time <= 0.25].abs().max()


def test_an_interrupted_command_says_what_it_kept():
    """Ctrl-C in the middle of a run, at a point the run reaches (its progress bar has
    counted the first finished case of several, so OpenSees cases are still running), not
    after a guessed time: a clock-based wait races the machine's speed. The command starts
    with Ctrl-C at its default, as a shell's foreground command does: pytest started in the
    background of a script inherits SIGINT ignored, and so would the command."""
    import re
    import signal
    run = subprocess.Popen([sys.executable, "-m", "compare", "records", str(DATA),
                            "--no-cache", "--out", "/tmp/interrupted-records"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                           cwd=DATA.parent.parent, start_new_session=True,
                           preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    seen = b""
    while not (counted := re.search(rb"\b1/(\d+) ", seen)):
        chunk = os.read(run.stderr.fileno(), 4096)
        assert chunk, f"the command ended before its first case finished: {seen[-400:]!r}"
        seen += chunk
    assert int(counted.group(1)) >= 3, "too few cases to be interrupted in the middle"
    os.killpg(run.pid, signal.SIGINT)           # as a terminal's Ctrl-C: the whole group
    _, err = run.communicate(timeout=60)
    err = seen + err
    assert run.returncode == 130, err.decode()[-400:]
    assert "interrupted (--no-cache: a rerun computes every case again)" in err.decode()
    assert "Traceback" not in err.decode()


def test_nothing_prints_after_the_last_line_of_an_opensees_command():
    """OpenSees' library says "Process 0 Terminating" as the process exits; a command's
    last line is its own (the verdict a user reads), and its stderr holds nothing of
    OpenSees'."""
    run = subprocess.run([sys.executable, "-m", "compare", "case", "--period", "0.2",
                          "--t-end", "0.2", "--solver", "opensees"],
                         capture_output=True, text=True, cwd=DATA.parent.parent)
    assert run.returncode == 0, run.stderr[-400:]
    assert "Terminating" not in run.stdout + run.stderr
    # its check, or where a map of the reduced model's validity reaches the case, that line
    assert run.stdout.rstrip().splitlines()[-1].startswith(("check:", "validity:"))


def test_a_multi_span_run_too_large_for_opensees_is_refused_at_once():
    """One bearing of the three-span example at K_z = 1e15 N/m needs microsecond steps:
    refused before the first step with the work and its limit, as on two spans (it ran
    for minutes)."""
    from bridge import read_bridge
    from bridge.contract import ResolutionError
    three = read_bridge(DATA.parent.parent / "examples" / "three-span.toml")
    stiff = three.replace(bearing_kz=(1e15, three.pier(2).bearing_kz))
    with pytest.raises(ResolutionError, match=r"contact period of the bearing at support 1 .*"
                                              r"MAX_ELEMENT_STEPS"):
        fem.solve(stiff, GroundMotion.harmonic(0.2))


@pytest.mark.parametrize("given, message", [
    (dict(pier_height=1e6), r"Bridge.pier_height must be at most 500 m .* is its unit metres"),
    (dict(span=(40.0, 9.46e15)), r"Bridge.span\[1\] must be at most 2000 m"),
], ids=["a pier 1000 km tall", "a span of a light-year"])
def test_an_implausible_length_is_refused_naming_the_field(given, message):
    """A unit slip in a length is refused where the bridge is made, not met as an
    OverflowError or a petabyte allocation inside a solver."""
    with pytest.raises(ValueError, match=message):
        B.replace(**given)


@pytest.mark.parametrize("solve", [analytic.solve, fem.solve], ids=["analytic", "opensees"])
def test_abutment_bearings_in_tension_are_named_as_the_abutments(solve):
    """Short end spans beside a long one tip the girder ends up off their bearings: the
    refusal names the abutments (supports 0 and N) and that cause, not interior supports
    or a pier."""
    tipping = B.replace(span=(5.0, 60.0, 5.0), pier_height=8.0, abutment_bearing_kh=2e9,
                        abutment_bearing_kz=2e9)
    with pytest.raises(ValueError) as refused:
        solve(tipping, GroundMotion.harmonic(0.2, t_end=0.1))
    said = str(refused.value)
    assert "the left abutment (support 0) and the right abutment (support 3)" in said
    assert "girder end would lift off" in said and "interior support" not in said


def test_an_output_never_replaces_an_input(tmp_path, capsys):
    """case --csv naming its own record, sweep -o naming its sweep file, external -o into
    the results' folder, records -o into the records' folder: each refused before any
    computing, the input untouched; a bridge named as the baseline's records pages are
    refused too (its verify page would share their folder)."""
    import shutil
    record = tmp_path / "pulse_H.AT2"
    shutil.copy(DATA / "pulse_H.AT2", record)
    sweep = tmp_path / "spans.toml"
    shutil.copy(DATA.parent.parent / "examples" / "spans.toml", sweep)
    results = tmp_path / "external.csv"
    results.write_text("time,girder_y\n0.0,0.0\n0.001,0.0\n0.002,0.0\n")
    folder = tmp_path / "records"
    shutil.copytree(DATA, folder)
    before = {p: p.read_bytes() for p in (record, sweep, results)}
    for argv in (["case", "--record", str(record), "--csv", str(record)],
                 ["sweep", str(sweep), "-o", str(sweep)],
                 ["external", str(results), "--period", "0.2", "-o", str(tmp_path)],
                 ["records", str(folder), "-o", str(folder)]):
        assert main(argv) == 2, argv
        assert "an output never replaces an input" in capsys.readouterr().err
    assert all(p.read_bytes() == data for p, data in before.items())
    with pytest.raises(ValueError, match="records_<folder>"):
        B.replace(variant="records_mydata")


def test_the_modes_page_warns_of_bearings_in_tension_at_rest():
    """Short end spans on abutment bearings: the static table listed -6.6 MN in
    compression-only bearings under "every bearing in contact" without a word; the page now
    names them (a pinned abutment's pull is no warning)."""
    import pandas as pd

    from compare.render.modes_page import tension_warning
    from compare.verify.modal import ModalResult
    statics = pd.DataFrame({"support": ["left abutment", "pier 1", "pier 2", "right abutment"],
                            "force_analytic_N": [-6.6e6, 3.0e7, 3.0e7, -6.6e6]})
    on_bearings = B.replace(span=(5.0, 60.0, 5.0), pier_height=8.0, abutment_bearing_kh=2e9,
                            abutment_bearing_kz=2e9)
    said = tension_warning(ModalResult(on_bearings, pd.DataFrame(), statics, 1.0))
    assert "left abutment (-6.6 MN), right abutment (-6.6 MN)" in said and "refuse" in said
    pinned = B.replace(span=(5.0, 60.0, 5.0), pier_height=8.0)
    assert tension_warning(ModalResult(pinned, pd.DataFrame(), statics, 1.0)) == ""


def test_external_results_of_another_bridge_are_refused_naming_both(tmp_path, capsys):
    """A three-span CSV against the two-span bridge, and the two-span CSV against a
    three-span one, died with a KeyError; each names its columns and both bridges."""
    three = tmp_path / "three.csv"
    three.write_text("time,girder_y_1,girder_y_2\n0,0,0\n0.001,0.001,0.001\n0.002,0,0\n")
    two = tmp_path / "two.csv"
    two.write_text("time,girder_y\n0,0\n0.001,0.001\n0.002,0\n")
    bridge = str(DATA.parent.parent / "examples" / "three-span.toml")
    for argv, words in ((["external", str(three), "--period", "0.2", "--t-end", "0.1"],
                         "girder_y_1, girder_y_2 are of a bridge of 3 spans, the bridge "
                         "compared with has two spans"),
                        (["external", str(two), "--period", "0.2", "--t-end", "0.1", "--bridge",
                          bridge], "girder_y are of the two-span bridge, the bridge compared "
                                   "with has 3 spans")):
        assert main([*argv, "-o", str(tmp_path / "out")]) == 2
        assert words in capsys.readouterr().err


def test_a_bearing_a_thousand_times_too_soft_is_warned_about(capsys):
    """K_z typed in kN/m where N/m was meant (2.5e6 for 2.5e9) passes every validity check
    and runs; `case` says the bearing compresses 466 mm under the girder's weight, and the
    paper's bridge (4 mm) and the three-span example get no warning."""
    from bridge.plausibility import notes
    quick = GroundMotion.harmonic(0.3, t_end=0.05)
    soft = analytic.solve(B.replace(bearing_kz=2.5e6), quick)
    [note] = notes(soft)
    assert "support 1 compresses 466 mm" in note and "is K_z in N/m?" in note
    assert notes(analytic.solve(B, quick)) == []
    assert main(["case", "--period", "0.3", "--t-end", "0.05", "--solver", "analytic",
                 "--bridge", str(DATA.parent.parent / "examples" / "three-span.toml")]) == 0
    assert "warning" not in capsys.readouterr().out


def test_a_dead_load_past_the_squash_load_names_what_to_check():
    """A density in t/m3 read as kg/m3 makes the pier carry 7970 MN against a 55 MN squash
    load: the refusal says what makes up the load and which fields to check, not
    `axial_force must be in [0, ...)` of a function the user never called."""
    heavy = B.replace(girder_density=2.6e6)
    with pytest.raises(ValueError, match=r"dead load, 7970 MN .* squash load .* 55.31 MN"
                                         r".*girder_density \[kg/m3\]"):
        analytic.solve(heavy, GroundMotion.harmonic(0.3, t_end=0.05))
