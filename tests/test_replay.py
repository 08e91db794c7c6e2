"""A run observed on other output times (`analytic.switched_kernel.observe`, from its
`Replay`) is the same solution there: the located peaks' refined pass relies on it. The
solution between switches depends only on each state interval's start, so an observed run
must reproduce the run it observes at every output time the two share, to the round-off
of the output evaluation, and a fresh scan on the finer grid must find the same switches
to within the scan's own round-off."""
from pathlib import Path

import numpy as np
import pytest

from analytic import kernel
from analytic.horizontal import solve_horizontal
from analytic.vertical import solve_vertical
from bridge import Bridge, GroundMotion, read_bridge
from bridge.timegrid import output_times

ROOT = Path(__file__).resolve().parents[1]
COARSE = output_times(2.0, 0.005)
#: every coarse time and three between each pair: the coarse rows are every fourth
FINE = output_times(2.0, 0.00125)

#: the two grids march the exponentials from output time to output time along different
#: steps, so their round-off differs; a wrong interval start moves the history by its
#: whole size
ROUNDING = 1e-10

pytestmark = pytest.mark.skipif(not kernel.USE_COMPILED, reason="the compiled loop replays")


def _cases():
    three = read_bridge(ROOT / "examples" / "three-span.toml")
    return {"paper, T = 0.2 s": (Bridge.baseline(), GroundMotion.harmonic(0.2, t_end=2.0)),
            "three spans, keys": (three, GroundMotion.harmonic(0.3, vh=1.5, t_end=2.0))}


@pytest.mark.parametrize("name", list(_cases()))
def test_a_replayed_run_is_the_run_observed_elsewhere(name):
    bridge, motion = _cases()[name]
    vertical = solve_vertical(bridge, motion, 5, 0.0, "full", COARSE)
    assert len(vertical.events) >= 4                   # a case that switches
    again = solve_vertical(bridge, motion, 5, 0.0, "full", FINE, vertical.replay)
    assert [(e.kind, e.time, e.support) for e in again.events] == \
        [(e.kind, e.time, e.support) for e in vertical.events]
    scale = np.abs(vertical.contact_force).max()
    assert np.max(np.abs(again.contact_force[::4] - vertical.contact_force)) <= ROUNDING * scale
    horizontal = solve_horizontal(bridge, motion, 5, "modal", True, "full",
                                  vertical.intervals, COARSE)
    replayed = solve_horizontal(bridge, motion, 5, "modal", True, "full", vertical.intervals,
                                FINE, horizontal.replay)
    for column in ("girder_y", "pier_base_moment", "shear_key_force"):
        scale = max(np.abs(horizontal.out[column]).max(), 1.0)
        assert np.max(np.abs(replayed.out[column][::4] - horizontal.out[column])) \
            <= ROUNDING * scale, column
    # a fresh scan at the finer grid's own scan step finds the same switches: its times
    # move by the root finder's round-off only
    scanned = solve_vertical(bridge, motion, 5, 0.0, "full", FINE)
    assert [(e.kind, e.support) for e in scanned.events] == \
        [(e.kind, e.support) for e in vertical.events]
    assert max(abs(a.time - b.time) for a, b in zip(scanned.events, vertical.events)) < 1e-9


def test_a_run_replayed_on_its_own_times_and_one_without_energies_are_that_run():
    """Replayed on its own output times a run is that run to the last bit (the modal check
    observes a richer solution that becomes the response so, with its energies); a run
    that leaves its energies out has every other output the same to the last bit."""
    bridge, motion = _cases()["paper, T = 0.2 s"]
    run = solve_vertical(bridge, motion, 5, 0.0, "full", COARSE)
    bare = solve_vertical(bridge, motion, 5, 0.0, "full", COARSE, energies=False)
    again = solve_vertical(bridge, motion, 5, 0.0, "full", COARSE, bare.replay)
    assert np.isnan(bare.energy).all() and np.isnan(bare.damping_power).all()
    for other in (bare, again):
        assert other.events == run.events
        for name in ("girder_z", "pier_top_z", "contact_force", "in_contact"):
            assert np.array_equal(getattr(other, name), getattr(run, name)), name
    assert np.array_equal(again.energy, run.energy)
    assert np.array_equal(again.damping_power, run.damping_power)
    horizontal = solve_horizontal(bridge, motion, 5, "modal", True, "full", run.intervals,
                                  COARSE)
    quiet = solve_horizontal(bridge, motion, 5, "modal", True, "full", run.intervals,
                             COARSE, energies=False)
    assert np.isnan(quiet.out["energy"]).all()
    for column in ("girder_y", "pier_top_y", "pier_base_moment", "shear_key_force"):
        assert np.array_equal(quiet.out[column], horizontal.out[column]), column
