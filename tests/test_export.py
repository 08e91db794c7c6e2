"""fem.export_script: a standalone OpenSeesPy script that reproduces fem.solve."""
import os
import subprocess
import sys

import numpy as np
import pandas as pd

import fem
from bridge import GroundMotion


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
