"""The OpenSees T = 0.2 s bearing row converges with the step, under `slow`.

The girder bounces 28 times on the bearing; each landing is an impact, which OpenSees
follows with halved steps for four contact periods. Three steps by factors of 2 from the
default: either an observed order near Newmark's 2, or (where the refinements oscillate
with the landings) an uncertainty of the default run below half the 'exact' level."""
import math

import pytest

from bridge import GroundMotion
from compare.run.cases import Case
from compare.verify import convergence, gates, metrics


@pytest.mark.slow
def test_bearing_peak_at_0p2_s_converges_with_the_step(baseline, run_cases):
    motion = GroundMotion.harmonic(0.2, vh=0.65)
    responses = run_cases([Case(baseline, motion, "opensees",
                                {"switching": "full", "damping": "modal", "max_step": h,
                                 "dt": 1e-3}) for h in convergence.STEPS_S])
    peaks = [r.peak("bearing_y") for r in responses]
    found = metrics.discretisation_uncertainty(peaks, metrics.FORMAL_ORDER["step"], default=2)
    order, error = found["observed_order"], found["uncertainty"]
    assert convergence.STEPS_S[2] == 2.5e-4             # the default step is the coarsest
    assert (math.isfinite(order) and 1.5 <= order <= 2.5) or \
        100.0 * error < gates.CONVERGED_PCT, (peaks, found)
    assert all(len(r.event_times("separation")) == 28 for r in responses)
