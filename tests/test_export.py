"""fem.export_script: a standalone OpenSeesPy script that reproduces fem.solve."""
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import fem
from bridge import GroundMotion, Response


def test_exported_script_reproduces_fem_solve(baseline, tmp_path):
    motion = GroundMotion.harmonic(0.2, t_end=1.0)        # four switches within 1 s
    script = fem.export_script(baseline, motion, tmp_path / "bridge_model.py")
    text = script.read_text()
    for package in ("bridge", "analytic", "fem", "compare"):
        assert f"import {package}" not in text and f"from {package}" not in text
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin")}   # nothing of this project
    out = tmp_path / "histories.csv"
    run = subprocess.run([sys.executable, str(script), str(out)], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "bearing switches:" in run.stdout
    replay = pd.read_csv(out)
    reference = fem.solve(baseline, motion)
    assert len(reference.events) > 0
    np.testing.assert_allclose(replay.time, reference.time, rtol=0, atol=1e-12)
    for col in ("girder_y", "pier_top_y", "girder_z", "contact_force", "pier_base_moment"):
        ref = reference.frame[col].to_numpy()
        np.testing.assert_allclose(replay[col], ref, rtol=0, atol=1e-9 * np.max(np.abs(ref)))


def test_the_script_of_a_multi_span_bridge_reproduces_fem_solve(baseline, tmp_path):
    """Three spans on two different piers, shear keys: every support's columns as
    fem.solve gives them, each bearing switched on its own."""
    three = baseline.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                             cap_mass=(3.0e5, 5.0e5), shear_key_gap=(0.03, 0.012))
    motion = GroundMotion.harmonic(0.3, vh=1.5, t_end=0.8)
    script = fem.export_script(three, motion, tmp_path / "three.py", shear_keys=True)
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin")}   # nothing of this project
    out = tmp_path / "histories.csv"
    run = subprocess.run([sys.executable, str(script), str(out)], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    replay = pd.read_csv(out)
    reference = fem.solve(three, motion, shear_keys=True)
    assert {e.support for e in reference.events if e.kind == "separation"} == {1, 2}
    assert {e.support for e in reference.events if e.kind == "impact"} == {1, 2}
    assert f"bearing switches: {len(reference.events)}" in run.stdout
    columns = [c for c in replay.columns if c != "time"]
    assert len(columns) == 16 and set(columns) <= set(reference.frame.columns)
    for col in columns:
        ref = reference.frame[col].to_numpy()
        np.testing.assert_allclose(replay[col], ref, rtol=0,
                                   atol=1e-9 * max(np.max(np.abs(ref)), 1e-12), err_msg=col)
    # read back as your own results: every support's columns, each bearing's separations
    from compare.verify.external import compare
    given = Response.from_csv(out)
    assert given.piers == (1, 2)
    for j in (1, 2):      # each bearing's, from its own sampled force (within a step)
        mine = [e for e in given.events if e.support == j]
        theirs = [e for e in reference.events if e.support == j
                  and e.kind in ("separation", "recontact")]
        assert [e.kind for e in mine] == [e.kind for e in theirs]
        assert max(abs(a.time - b.time) for a, b in zip(mine, theirs)) <= float(
            reference.meta["options"]["dt"])
    result = compare(given, reference)
    assert len(result.rows) == 18 and result.separations[0] == result.separations[1] > 2
    # each support's switches matched on their own: to the end, though the two bearings'
    # separate within a step of each other in either order
    assert result.horizon == result.end
    assert result.rows.peak_difference_pct.abs().max() < 1e-6


def test_the_export_command_writes_the_script_of_its_case(baseline, tmp_path):
    """`python -m compare export` writes what fem.export_script writes for the same bridge
    and motion, and refuses a name the script cannot run under."""
    from compare.cli import main
    shell = tmp_path / "shell.py"
    assert main(["export", "--period", "0.2", "--t-end", "1.0", "--shear-keys",
                 "-o", str(shell)]) == 0
    direct = fem.export_script(baseline, GroundMotion.harmonic(0.2, t_end=1.0),
                               tmp_path / "shell_direct.py", switching="full", shear_keys=True)
    name = "shell"
    assert shell.read_text() == direct.read_text().replace("shell_direct", name)
    assert main(["export", "--period", "0.2", "-o", str(tmp_path / "model.txt")]) == 2


def _exported_run(baseline, tmp_path, motion):
    """The exported script of `motion` run as a user runs it: its CSV's path."""
    script = fem.export_script(baseline, motion, tmp_path / "model.py")
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin")}
    run = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    return tmp_path / "model.csv"


def test_external_results_of_the_exported_script_agree_with_fem_solve(baseline, tmp_path):
    """A user's OpenSees results (the exported script's CSV), read in the units the user
    names and compared with fem.solve on the same case, agree to round-off; the
    separations found from the contact force match one to one to the end."""
    from compare.verify.external import compare
    motion = GroundMotion.harmonic(0.2, t_end=1.0)
    csv = _exported_run(baseline, tmp_path, motion)
    reference = fem.solve(baseline, motion)
    result = compare(Response.from_csv(csv), reference)
    assert set(result.rows.quantity) >= {"girder_y", "contact_force", "pier_base_moment"}
    assert result.rows.peak_difference_pct.abs().max() <= 1e-9
    assert result.rows.history_error_pct.max() <= 1e-7
    assert result.separations[0] == result.separations[1] == len(reference.event_times(
        "separation")) > 0 and result.horizon == result.end
    # the same results as an engineer's table: other names, mm and kN m
    table = pd.read_csv(csv)
    mine = pd.DataFrame({"t": table.time, "Uy_deck": 1e3 * table.girder_y,
                         "M_base": 1e-3 * table.pier_base_moment})
    mine.to_csv(tmp_path / "mine.csv", index=False, float_format="%.17g")
    converted = Response.from_csv(tmp_path / "mine.csv", time="t",
                             columns={"girder_y": "Uy_deck", "pier_base_moment": "M_base"},
                             units={"girder_y": "mm", "pier_base_moment": "kN m"})
    rows = compare(converted, reference).rows.set_index("quantity")
    assert list(rows.index) == ["girder_y", "pier_base_moment"]
    assert rows.peak_difference_pct.abs().max() <= 1e-9
    assert compare(converted, reference).separations is None


def test_external_results_refuse_what_they_cannot_read(tmp_path):
    import pytest
    path = tmp_path / "r.csv"
    pd.DataFrame({"time": [0.0, 0.01, 0.02], "girder_y": [0.0, 1.0, 2.0]}).to_csv(path)
    with pytest.raises(ValueError, match="not a length unit"):
        Response.from_csv(path, units={"girder_y": "kN"})
    with pytest.raises(ValueError, match="no column 'uy'"):
        Response.from_csv(path, columns={"girder_y": "uy"})
    with pytest.raises(ValueError, match="no time column 'T'"):
        Response.from_csv(path, time="T")
    with pytest.raises(ValueError, match="not a column a result may give"):
        Response.from_csv(path, columns={"girder_x": "girder_y"})


def test_the_external_command_writes_its_page(baseline, tmp_path):
    from compare.cli import main
    csv = _exported_run(baseline, tmp_path, GroundMotion.harmonic(0.2, t_end=1.0))
    out = tmp_path / "page"
    assert main(["external", str(csv), "--period", "0.2", "--t-end", "1.0", "-o", str(out)]) == 0
    text = (out / "external.md").read_text()
    assert "# Your results against analytic" in text and (out / "external.png").is_file()
    rows = pd.read_csv(out / "external.csv")
    # OpenSees' results against the analytic solver: close, not identical
    assert 0.0 < rows.peak_difference_pct.abs().max() < 5.0
    assert main(["external", str(csv), "--period", "0.2", "--unit", "girder_y"]) == 2


@pytest.mark.parametrize("options", [dict(damping="dashpot"),
                                     dict(bearing="friction", damping="none")],
                         ids=["dashpot", "friction"])
def test_the_script_of_a_multi_span_bridge_takes_the_bearing_options(baseline, tmp_path,
                                                                      options):
    """The dashpot and the friction bearing on three spans: the script replays fem.solve."""
    three = baseline.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0))
    motion = GroundMotion.harmonic(0.2, vh=1.0, t_end=0.3)
    script = fem.export_script(three, motion, tmp_path / "three.py", **options)
    out = tmp_path / "histories.csv"
    run = subprocess.run([sys.executable, str(script), str(out)], cwd=tmp_path,
                         env={"PATH": os.environ.get("PATH", "/usr/bin:/bin")},
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    replay, reference = pd.read_csv(out), fem.solve(three, motion, **options)
    assert {e.support for e in reference.events if e.kind == "separation"} == {1, 2}
    for col in (c for c in replay.columns if c != "time"):
        ref = reference.frame[col].to_numpy()
        np.testing.assert_allclose(replay[col], ref, rtol=0,
                                   atol=1e-9 * max(np.max(np.abs(ref)), 1e-12), err_msg=col)


def test_the_script_carries_the_physics_options(baseline, tmp_path):
    """Every option together (physics="full": the piers' P-Delta transformation, the
    Timoshenko members' sections, the fibre piers' materials and section, the iterating
    stepper) replays as fem.solve runs it."""
    motion = GroundMotion.harmonic(0.2, t_end=0.45)       # the first separation and landing
    # a coarse mesh and step: the replay is the point, not the discretisation
    options = {"physics": "full", "elements_per_span": 4, "pier_elements": 2,
               "max_step": 1e-3}
    script = fem.export_script(baseline, motion, tmp_path / "physics.py", **options)
    text = script.read_text()
    for command in ("'PDelta'", "'forceBeamColumn'", "'Concrete02'", "'Steel02'",
                    "'Aggregator'", "nonlinear=True"):
        assert command in text, command
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin")}
    out = tmp_path / "histories.csv"
    run = subprocess.run([sys.executable, str(script), str(out)], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    replay = pd.read_csv(out)
    reference = fem.solve(baseline, motion, **options)
    assert reference.events
    # an iterating model replays to its Newton tolerance (1e-9 m of a displacement
    # increment), not to the last bit: 5e-9 of the pier-base moment seen
    for col in ("girder_y", "pier_top_y", "contact_force", "pier_base_moment"):
        ref = reference.frame[col].to_numpy()
        np.testing.assert_allclose(replay[col], ref, rtol=0, atol=1e-7 * np.max(np.abs(ref)),
                                   err_msg=col)
