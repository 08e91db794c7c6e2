"""The multi-span switched systems on the compiled loop (analytic.switched_kernel), whose
kinds of state are built as the run first reaches them, against the numpy driver (the
reference), and the kinds built against the states the run entered."""
import numpy as np
import pytest

import analytic
from analytic import horizontal, kernel, switched_kernel, vertical
from analytic.horizontal import MultiHorizontalSystem
from analytic.vertical import MultiVerticalSystem
from bridge import Bridge, GroundMotion

pytestmark = pytest.mark.skipif(not kernel.USE_COMPILED, reason="numba not installed")

BASE = Bridge.baseline()
THREE = BASE.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0), cap_mass=(3.0e5, 5.0e5))
FOUR = BASE.replace(span=(25.0, 35.0, 45.0, 30.0), pier_height=(7.0, 12.0, 9.0),
                    bearing_kz=(2.0e9, 3.0e9, 1.5e9), pier_area=(2.5, 3.1, 2.8))
PULSE = GroundMotion.from_at2("bridge/data/pulse_H.AT2", "bridge/data/pulse_V.AT2")


def _watch_builds(monkeypatch) -> dict:
    """Per direction, the kinds each run of the compiled loop ended with and the states its
    intervals entered (kinds up to the springs' offsets)."""
    seen = {"vertical": [], "horizontal": []}

    def counted(model, *args, _drive=switched_kernel.drive, **kwargs):
        out = _drive(model, *args, **kwargs)
        if not kernel.USE_COMPILED:                  # the numpy reference's run
            return out
        assert not isinstance(out, switched_kernel.modal_kernel.Fallback), out.reason
        direction = "vertical" if isinstance(model, MultiVerticalSystem) else "horizontal"
        assert isinstance(model, (MultiVerticalSystem, MultiHorizontalSystem))
        entered = {out.kinds[k] for _, _, k in out.intervals}
        seen[direction].append((list(out.kinds), entered))
        return out
    monkeypatch.setattr(switched_kernel, "drive", counted)
    return seen


@pytest.mark.parametrize("bridge, motion, options", [
    (THREE, GroundMotion.harmonic(0.3, vh=1.5, t_end=1.5), {"shear_keys": True}),
    (FOUR, GroundMotion.harmonic(0.25, vh=1.2, t_end=1.0), {}),
    (THREE, PULSE, {"switching": "paper"}),
], ids=["three spans, keys", "four spans", "three spans, record, paper"])
def test_whole_solves_agree_compiled_and_numpy(monkeypatch, bridge, motion, options):
    # the kinds earlier tests' runs entered on this bridge are kept: forget them, so that
    # the earlier runs are this test's
    vertical._reached.cache_clear()
    horizontal._reached.cache_clear()
    seen = _watch_builds(monkeypatch)
    compiled = analytic.solve(bridge, motion, **options)
    assert compiled.meta["backend"] == {"vertical": "compiled", "horizontal": "compiled"}
    monkeypatch.setattr(kernel, "USE_COMPILED", False)
    plain = analytic.solve(bridge, motion, **options)
    assert plain.meta["backend"]["vertical"].startswith("numpy")
    a, b = compiled.events, plain.events
    assert [(e.label, e.support) for e in a] == [(e.label, e.support) for e in b]
    assert len({e.support for e in a if e.kind == "separation"}) > 1
    assert max(abs(x.time - y.time) for x, y in zip(a, b)) <= 1e-11
    for column in plain.frame.columns:
        x, y = compiled.frame[column].to_numpy(), plain.frame[column].to_numpy()
        if x.dtype.kind == "f":
            assert np.max(np.abs(x - y)) <= 1e-9 * np.max(np.abs(y), initial=1e-300), column
        else:
            assert (x == y).all(), column
    # never all 2^k kinds up front: each run describes the kinds its intervals entered and
    # those earlier runs on this bridge entered (kept, as the modes are), none other
    for direction, runs in seen.items():
        assert runs, direction
        ever = set()
        for kinds, entered in runs:
            ever |= entered
            assert len(kinds) == len(set(kinds)) and entered <= set(kinds) <= ever, direction
    assert any(len(kinds) > 1 for kinds, _ in seen["vertical"])


def test_a_kind_the_loop_reaches_is_built_where_it_stops(monkeypatch):
    """The loop stops at a switch into a kind not built yet, has it built and runs that
    interval again: the same switches as a run whose kinds were all described up front."""
    motion = GroundMotion.harmonic(0.2, vh=1.0, t_end=1.5)
    from analytic.pieces import motion_segments
    from bridge.timegrid import output_times
    t_out = output_times(motion.t_end, 0.001)
    segments = motion_segments(motion, "vertical")
    runs = {}
    for name in ("as reached", "up front"):
        model = MultiVerticalSystem(THREE, 10, 0.0, "full", t_out)
        if name == "up front":
            model.kinds = [(True, True), (False, True), (True, False), (False, False)]
        q0 = np.concatenate([model.q_static, np.zeros_like(model.q_static)])
        runs[name] = (switched_kernel.drive(model, segments, model.all_contact, q0, (), t_out),
                      model.kinds)
    (reached, reached_kinds), (front, _) = runs["as reached"], runs["up front"]
    assert len(reached_kinds) == 4 and reached_kinds[0] == (True, True)
    assert len(reached.watched) == len(front.watched) > 4
    for x, y in zip(reached.watched, front.watched):
        assert reached.kinds[x[1]] == front.kinds[y[1]] and x[2] == y[2]
        assert x[0] == pytest.approx(y[0], abs=1e-12)
    assert np.allclose(reached.Q, front.Q, rtol=0, atol=1e-12 * np.abs(front.Q).max())


def test_a_second_run_on_a_bridge_describes_the_kinds_the_first_built(monkeypatch):
    """The kinds a run built are kept per bridge, as their modes are: the same solve again
    stops for none (no `extend`) and gives the same response to the bit."""
    vertical._reached.cache_clear()
    horizontal._reached.cache_clear()
    stops = []
    for system in (MultiVerticalSystem, MultiHorizontalSystem):
        monkeypatch.setattr(system, "extend", lambda self, *a, _extend=system.extend:
                            stops.append(a) or _extend(self, *a))
    motion = GroundMotion.harmonic(0.2, vh=1.0, t_end=1.0)
    first = analytic.solve(THREE, motion, shear_keys=True)
    assert stops
    stops.clear()
    again = analytic.solve(THREE, motion, shear_keys=True)
    assert not stops
    assert first.frame.equals(again.frame)
    assert [(e.label, e.time) for e in first.events] == [(e.label, e.time) for e in again.events]
