"""Where an analytic case spends its time: the solve's phases, and inside its switched
solves the preparation of the states, the compiled switching loop and the output.

`phases(bridge, motion, repeat)` times each phase of `analytic.solve_bridge.solve` by
wrapping its steps in that module's namespace for the duration of the runs (nothing is
changed outside them): the vertical solve at the case's modes, the modal check's solves
at twice as many, the horizontal solve, the located peaks' second observation pass on the
refined grid, and the response's assembly. `inside(bridge, motion, repeat)` takes the
same runs through cProfile and sums, over every switched solve of every phase, the
preparation of the states' systems (`switched_kernel.prepare`), the compiled loop
(`switched_kernel.switched_loop`) and the output evaluation (`record_all` of the vertical
and horizontal systems). Both return the table's lines for reports/bench.md.
"""
from __future__ import annotations

import cProfile
import pstats
import time
from contextlib import contextmanager

import analytic
from analytic import solve_bridge

#: the phases, in the order a solve runs them
PHASES = ("vertical solve (n modes)", "modal check (2n modes)", "horizontal solve",
          "peak location (second pass)", "response assembly")
#: (file name, function) whose cumulative times `inside` sums, by label
INSIDE = {"states' systems prepared": (("switched_kernel.py", "prepare"),),
          "compiled switching loop": (("switched_kernel.py", "switched_loop"),),
          "output evaluation": (("vertical.py", "record_all"), ("horizontal.py", "record_all"))}


@contextmanager
def _timed_phases(totals: dict):
    """Wraps the steps of `solve_bridge.solve` so that their wall times add to `totals`
    (phase -> s) while the block runs."""
    originals = {name: getattr(solve_bridge, name) for name in (
        "resolve_vertical", "solve_vertical", "solve_horizontal", "_locate",
        "assemble_response")}
    where = []                      # the enclosing step: "resolve" or "locate"
    calls = {"vertical": 0}

    def timed(phase_of, original):
        def run(*args, **kwargs):
            phase = phase_of()
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                if phase is not None:
                    totals[phase] = totals.get(phase, 0.0) + time.perf_counter() - start
        return run

    def enclosing(name, original):
        def run(*args, **kwargs):
            where.append(name)
            calls["vertical"] = 0
            try:
                return original(*args, **kwargs)
            finally:
                where.pop()
        return run

    def vertical_phase():
        if where and where[-1] == "locate":
            return None                 # counted with the peak location
        calls["vertical"] += 1
        return PHASES[0] if calls["vertical"] == 1 else PHASES[1]

    def horizontal_phase():
        return None if where and where[-1] == "locate" else PHASES[2]

    solve_bridge.resolve_vertical = enclosing("resolve", originals["resolve_vertical"])
    solve_bridge.solve_vertical = timed(vertical_phase, originals["solve_vertical"])
    solve_bridge.solve_horizontal = timed(horizontal_phase, originals["solve_horizontal"])
    solve_bridge._locate = timed(lambda: PHASES[3], enclosing("locate", originals["_locate"]))
    solve_bridge.assemble_response = timed(lambda: PHASES[4], originals["assemble_response"])
    try:
        yield
    finally:
        for name, original in originals.items():
            setattr(solve_bridge, name, original)


def phases(bridge, motion, repeat: int, **options) -> list[str]:
    """Per phase, the mean wall time of `repeat` solves [ms] and its share of the whole."""
    analytic.solve(bridge, motion, **options)               # warm the caches
    totals: dict = {}
    with _timed_phases(totals):
        start = time.perf_counter()
        for _ in range(repeat):
            analytic.solve(bridge, motion, **options)
        whole = (time.perf_counter() - start) / repeat
    lines = [f"{'phase':<40}{'[ms]':>10}{'share':>9}"]
    for phase in PHASES:
        t = totals.get(phase, 0.0) / repeat
        lines.append(f"{phase:<40}{1e3 * t:>10.2f}{100 * t / whole:>8.0f}%")
    rest = whole - sum(totals.values()) / repeat
    lines.append(f"{'the rest (setup, output grid, meta)':<40}{1e3 * rest:>10.2f}"
                 f"{100 * rest / whole:>8.0f}%")
    lines.append(f"{'whole solve':<40}{1e3 * whole:>10.2f}{100:>8.0f}%")
    return lines


def inside(bridge, motion, repeat: int, **options) -> list[str]:
    """Inside every switched solve of `repeat` solves (cProfile, so each figure carries
    the profiler's overhead): the mean time per solve [ms] of each of `INSIDE`."""
    analytic.solve(bridge, motion, **options)
    profile = cProfile.Profile()
    profile.enable()
    for _ in range(repeat):
        analytic.solve(bridge, motion, **options)
    profile.disable()
    found = pstats.Stats(profile).stats          # (file, line, name) -> (cc, nc, tt, ct, callers)
    whole = max(ct for *_, ct, _ in found.values()) / repeat
    lines = [f"{'inside the switched solves (profiled)':<40}{'[ms]':>10}{'share':>9}"]
    for label, functions in INSIDE.items():
        t = sum(ct for (path, _, name), (_, _, _, ct, _) in found.items()
                if any(path.endswith(f) and name == n for f, n in functions)) / repeat
        lines.append(f"{label:<40}{1e3 * t:>10.2f}{100 * t / whole:>8.0f}%")
    lines.append(f"{'whole solve, profiled':<40}{1e3 * whole:>10.2f}{100:>8.0f}%")
    return lines
