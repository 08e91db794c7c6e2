"""A result depends on its case alone, not on what the process solved before it: a pool's
worker, a sweep or the convergence study solve many cases in one process, and their pages
must give the numbers a case run alone gives, to the last bit."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: solves the cases named on the command line in order, and prints the last one's peaks
SCRIPT = """
import json, sys
import numpy as np
import analytic
from bridge import Bridge, GroundMotion
bridge = Bridge.baseline()
for arg in sys.argv[1:]:
    period, modes = arg.split(":")
    resp = analytic.solve(bridge, GroundMotion.harmonic(float(period)), n_modes=int(modes))
print(json.dumps({c: float(np.abs(resp.frame[c]).max()) for c in
                  ("contact_force", "pier_top_y", "girder_y", "pier_base_moment")}
                 | {"events": [e.time for e in resp.events]}))
"""


def _last(*cases: str) -> dict:
    run = subprocess.run([sys.executable, "-c", SCRIPT, *cases], cwd=ROOT,
                         capture_output=True, text=True, check=True)
    return json.loads(run.stdout)


def test_a_switching_case_is_the_same_after_other_cases_as_alone():
    """The paper's T = 0.2 s case at 10 modes (with its check at 20) alone, and after
    cases at 5 and 20 modes and another period, which fill the mode caches first."""
    alone = _last("0.2:10")
    after = _last("0.3:5", "0.1:20", "0.2:5", "0.2:10")
    assert after == alone
