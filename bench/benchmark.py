"""Speed of the two solvers, measured in one run as ratios (machines here are noisy).

Run with `make bench` (or `python bench/benchmark.py`). Prints:
* analytic time per case (baseline, 3 s, 5 modes per state, full switching) and the
  OpenSees time of the same case, and their ratio; the analytic time of a case without
  separation and of a sampled record;
* OpenSees wall time per case at 10, 20 and 40 elements per span and analysis steps of
  T/100, T/200 and T/400 (issue 4);
* sweep throughput: a 1000-case analytic sweep on all cores (cold cache), then the same
  sweep again with the cache warm (issue 7 targets: under 60 s and under 5 s on 2 cores);
* peak memory of this process.
Never used as a test: timings are printed, not asserted.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import analytic  # noqa: E402
import fem  # noqa: E402
from bridge import Bridge, GroundMotion  # noqa: E402
from compare.sweep import Sweep, run as run_sweep  # noqa: E402

#: 25 periods x 10 amplitudes x 4 V/H = 1000 cases; sparse and dense switching alike.
SWEEP = Sweep("bench", motion={
    "period": [round(0.05 + 0.0225 * i, 4) for i in range(25)],
    "amplitude": [round(0.981 * k, 3) for k in range(1, 11)],
    "vh": [0.0, 0.65, 1.0, "dynamic"]})


def sweep_throughput() -> None:
    with tempfile.TemporaryDirectory() as cache:
        start = time.perf_counter()
        run_sweep(SWEEP, cache=Path(cache), progress=True)
        cold = time.perf_counter() - start
        start = time.perf_counter()
        run_sweep(SWEEP, cache=Path(cache), progress=False)
        warm = time.perf_counter() - start
    cores = os.cpu_count()
    print(f"\nSweep of {SWEEP.size} analytic cases on {cores} cores (process pool)")
    print(f"{'cold cache [s]':<46}{cold:>12.1f}")
    print(f"{'cases per second':<46}{SWEEP.size / cold:>12.1f}")
    print(f"{'warm cache [s]':<46}{warm:>12.2f}")


def timed(fn, repeat: int) -> float:
    """Median wall time [s] of `repeat` calls."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="repetitions of each analytic timing")
    parser.add_argument("--quick", action="store_true", help="skip the OpenSees mesh/step grid")
    parser.add_argument("--no-sweep", action="store_true", help="skip the 1000-case sweep")
    args = parser.parse_args(argv)
    bridge = Bridge.baseline()
    motion = GroundMotion.harmonic(0.2)
    analytic.solve(bridge, motion)                      # warm the per-bridge mode caches
    t_an = timed(lambda: analytic.solve(bridge, motion, switching="full", n_modes=5), args.repeat)
    t_fe = timed(lambda: fem.solve(bridge, motion, switching="full"), 1)
    t_fe200 = timed(lambda: fem.solve(bridge, motion, switching="full", max_step=0.2 / 200), 1)
    print("Baseline case: T = 0.2 s, V/H = 0.65, 3 s, full switching")
    print(f"{'solver':<46}{'time [s]':>12}")
    print(f"{'analytic (5 modes per state, modes cached)':<46}{t_an:>12.4f}")
    print(f"{'OpenSees (20 el/span, step <= 2.5e-4 s)':<46}{t_fe:>12.3f}")
    print(f"{'OpenSees (20 el/span, step = T/200)':<46}{t_fe200:>12.3f}")
    print(f"{'ratio OpenSees / analytic (2.5e-4 s)':<46}{t_fe / t_an:>12.1f}")
    print(f"{'ratio OpenSees / analytic (T/200)':<46}{t_fe200 / t_an:>12.1f}")
    quiet = GroundMotion.harmonic(0.4)
    analytic.solve(bridge, quiet)
    t_quiet = timed(lambda: analytic.solve(bridge, quiet), args.repeat)
    record = GroundMotion.pulse(0.25, peak_velocity=0.25)
    analytic.solve(bridge, record)
    t_record = timed(lambda: analytic.solve(bridge, record), args.repeat)
    print(f"{'analytic, T = 0.4 s (no separation)':<46}{t_quiet:>12.4f}")
    print(f"{'analytic, 3000-sample pulse record':<46}{t_record:>12.4f}")
    if not args.quick:
        print("\nOpenSees wall time per case [s], T = 0.2 s, V/H = 0.65, full switching")
        steps = {"T/100": 0.2 / 100, "T/200": 0.2 / 200, "T/400": 0.2 / 400}
        print(f"{'elements per span':<20}" + "".join(f"{k:>10}" for k in steps))
        for per_span in (10, 20, 40):
            row = []
            for h in steps.values():
                # output step = analysis step, so the column's step is the one used
                row.append(timed(lambda: fem.solve(bridge, motion, switching="full", dt=h,
                                                   max_step=h, elements_per_span=per_span,
                                                   pier_elements=per_span // 2), 1))
            print(f"{per_span:<20}" + "".join(f"{t:>10.2f}" for t in row))
    if not args.no_sweep:
        sweep_throughput()
    peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"\npeak memory of this process: {peak_mib:.0f} MiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
