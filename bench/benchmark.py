"""Speed of the two solvers, measured in one run as ratios (machines here are noisy).

Run with `make bench` (or `python bench/benchmark.py`). Prints:
* four cases, each by both solvers with their ratio: the baseline switching case (T =
  0.2 s, V/H = 0.65, 3 s, 5 modes per state, full switching), a contact-only case (T =
  0.4 s, no separation), a 3000-sample record with separations (the shipped pulse) and
  a shear-key case (T = 0.2 s, V/H = 1.5, collisions); the analytic median of several
  runs, with and without its modal check;
* the analytic solve exactly at the first vertical and horizontal periods beside 1.01
  times them, with 5 and 40 modes per state (the compiled loop's resonant terms);
* OpenSees wall time per case at 10, 20 and 40 elements per span and analysis steps of
  T/100, T/200 and T/400;
* sweep throughput: a 1000-case analytic sweep on all cores (cold cache), then the same
  sweep again with the cache warm (targets: under 60 s and under 5 s on 2 cores);
* a cold and a warm `python -m compare verify` (wall time, own empty cache folder; it
  rewrites reports/ as `make verify` does);
* fragility throughput: a 40-record x 8-stripe multiple-stripe analysis of the synthetic
  suite's 20 s records (320 analytic runs, on all cores, cold cache, then warm), runs per
  second beside OpenSees' on the same records (targets: under 30 s cold, 2 s warm);
* where the analytic case's time goes (`bench/phases.py`): the baseline case's and the
  three-span example's solve phase by phase (vertical solve, modal check, horizontal
  solve, the located peaks' second pass, assembly), and inside the switched solves the
  states' preparation, the compiled loop and the output evaluation;
* the first baseline solve in a fresh copy of the solver, which compiles its loops, and
  in a second process, which loads them;
* peak memory of this process.
The headline figures are also kept in reports/bench.json, and the page shows each beside
the previous run's (its commit and date). Never used as a test: timings are printed, not asserted. What it prints is also written
to reports/bench.md with the date, the commit and the machine, so that numbers live in a
generated page and not in the README.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import analytic  # noqa: E402
import fem  # noqa: E402
import phases  # noqa: E402
from bridge import Bridge, GroundMotion, read_bridge  # noqa: E402
from compare.run.sweep import Sweep, run as run_sweep  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

#: 25 periods x 10 amplitudes x 4 V/H = 1000 cases; sparse and dense switching alike.
SWEEP = Sweep("bench", motion={
    "period": [round(0.05 + 0.0225 * i, 4) for i in range(25)],
    "amplitude": [round(0.981 * k, 3) for k in range(1, 11)],
    "vh": [0.0, 0.65, 1.0, "dynamic"]})


#: the headline figures of this run, by name: (value, unit), kept in reports/bench.json
FIGURES: dict[str, tuple[float, str]] = {}


def record(name: str, value: float, unit: str) -> None:
    FIGURES[name] = (float(value), unit)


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
    record("1000-case sweep, cold", cold, "s")


def fragility_throughput() -> None:
    """The 320-run multiple-stripe analysis cold and warm, and OpenSees on two of its runs."""
    from compare.fragility import Study, analysis
    from compare.fragility.suite import synthetic_suite
    suite = synthetic_suite(40)
    study = Study(methods=("stripes",), fe_checks=0, vertical_damping_ratio=0.05)
    bridge = Bridge.baseline()
    with tempfile.TemporaryDirectory() as cache:
        walls = []
        for _ in range(2):
            start = time.perf_counter()
            result = analysis.run(study, bridge, cache=Path(cache), progress=False,
                                  suite=suite)
            walls.append(time.perf_counter() - start)
    runs = len(result.runs)
    refused = len(result.refused)
    stripe = result.runs.iloc[len(result.runs) // 2]
    damped = bridge.replace(vertical_damping_ratio=0.05)
    motion = suite.records[int(stripe.record)].motion.scaled(float(stripe.scale))
    fe = timed(lambda: fem.solve(damped, motion, switching="full", damping="modal",
                                 shear_keys=True), 1)
    cores = os.cpu_count()
    print(f"\nFragility: {len(suite.records)} synthetic 20 s records x "
          f"{len(result.levels)} stripes = {runs} analytic runs on {cores} cores "
          f"({refused} refused)")
    print(f"{'cold cache [s]':<46}{walls[0]:>12.1f}")
    print(f"{'analytic runs per second (all cores)':<46}{runs / walls[0]:>12.1f}")
    print(f"{'warm cache [s]':<46}{walls[1]:>12.2f}")
    print(f"{'OpenSees runs per second (one core)':<46}{1.0 / fe:>12.3f}")
    print(f"{'analytic (all cores) / OpenSees (one core)':<46}{runs / walls[0] * fe:>12.0f}")
    record("fragility study, cold", walls[0], "s")


#: a baseline solve in a fresh process, timed from before its imports to its end [s]
FIRST_SOLVE = ("import time; start = time.perf_counter(); import analytic; "
               "from bridge import Bridge, GroundMotion; "
               "analytic.solve(Bridge.baseline(), GroundMotion.harmonic(0.2)); "
               "print(time.perf_counter() - start)")


def first_solve_times() -> None:
    """The first solve in a fresh copy of the solver (analytic/ and bridge/ copied, without
    their compiled caches), which compiles the solver's loops, and the same solve in a
    second process, which loads them: what the first command of a fresh clone waits."""
    import shutil
    walls = []
    with tempfile.TemporaryDirectory() as copy:
        for package in ("analytic", "bridge"):
            shutil.copytree(ROOT / package, Path(copy) / package,
                            ignore=shutil.ignore_patterns("__pycache__"))
        for _ in range(2):
            done = subprocess.run([sys.executable, "-c", FIRST_SOLVE], cwd=copy,
                                  env={**os.environ, "PYTHONPATH": copy}, check=True,
                                  capture_output=True, text=True)
            walls.append(float(done.stdout.split()[-1]))
    print("\nFirst baseline solve in a fresh copy of the solver (a new process each)")
    print(f"{'compiling the loops [s]':<46}{walls[0]:>12.1f}")
    print(f"{'with the loops compiled [s]':<46}{walls[1]:>12.1f}")
    record("first solve in a fresh copy, compiling", walls[0], "s")


def resonance_times(bridge, repeat: int) -> list[str]:
    """The analytic solve (median of `repeat`, no modal check) of a harmonic exactly at the
    bridge's first vertical and first horizontal period beside one at 1.01 times it, with
    5 and 40 modes per state: the compiled loop's secular terms against its particular
    solutions. Returns the table's lines."""
    lines = ["\nanalytic solve at a natural period T1 and at 1.01 T1 (V/H = 0.65, no check)",
             f"{'modes, direction of T1':<34}{'at T1':>10}{'1.01 T1':>10}{'ratio':>9}"
             f"{'backend at T1':>16}",
             f"{'':<34}{'[ms]':>10}{'[ms]':>10}{'[-]':>9}"]
    for n_modes in (5, 40):
        for direction in ("vertical", "horizontal"):
            period = float(analytic.periods(bridge, direction, "contact", 1)[0])
            times, backend = [], ""
            for factor in (1.0, 1.01):
                case = GroundMotion.harmonic(period * factor, vh=0.65)
                response = analytic.solve(bridge, case, n_modes=n_modes, modal_check=False)
                backend = backend or "/".join(sorted(set(response.meta["backend"].values())))
                times.append(timed(lambda: analytic.solve(
                    bridge, case, n_modes=n_modes, modal_check=False), repeat))
            lines.append(f"{f'{n_modes}, {direction} (T1 = {period:.4f} s)':<34}"
                         f"{1e3 * times[0]:>10.1f}{1e3 * times[1]:>10.1f}"
                         f"{times[0] / times[1]:>9.2f}{backend:>16}")
    return lines


def multispan_times(bridge, repeat: int) -> list[str]:
    """The analytic solve (median of `repeat`) of the two-span baseline and of the shipped
    three-span example, at T = 0.2 s, V/H = 0.65: at 5 and at 10 modes per state without
    the modal check (the same work per mode on each bridge), and with the check, each
    bridge at the modes it chooses; a three-span case against the two-span one (the goal
    is at most twice). Returns the table's lines."""
    three = read_bridge(Path(__file__).resolve().parent.parent / "examples" / "three-span.toml")
    case = GroundMotion.harmonic(0.2, vh=0.65)
    rows = {"two spans (the paper's)": bridge, "three spans (examples/)": three}
    runs = {"5 modes": dict(n_modes=5, modal_check=False),
            "10 modes": dict(n_modes=10, modal_check=False), "modal check": {}}
    times, chosen = {}, {}
    for run, options in runs.items():
        for name, which in rows.items():
            response = analytic.solve(which, case, **options)   # warm the mode caches
            chosen[name, run] = response.meta["converged"].get("vertical_modes")
            times[name, run] = timed(lambda: analytic.solve(which, case, **options), repeat)
    lines = ["\nanalytic solve of N spans, T = 0.2 s, V/H = 0.65 (median of "
             f"{repeat}; the modal check's modes per state in brackets)",
             f"{'bridge':<26}" + "".join(f"{run + ' [ms]':>20}{'/ two':>7}" for run in runs)]
    for name in rows:
        row = f"{name:<26}"
        for run in runs:
            t, base = times[name, run], times["two spans (the paper's)", run]
            modes = f" ({chosen[name, run]})" if run == "modal check" else ""
            row += f"{f'{1e3 * t:.1f}{modes}':>20}{t / base:>7.1f}"
        lines.append(row)
    record("three spans / two, with the modal check",
           times["three spans (examples/)", "modal check"]
           / times["two spans (the paper's)", "modal check"], "-")
    return lines


def verify_times() -> None:
    """Wall time of `python -m compare verify` with an empty cache, then again."""
    root = Path(__file__).resolve().parent.parent
    with tempfile.TemporaryDirectory() as cache:
        walls, codes = [], []
        for _ in range(2):
            start = time.perf_counter()
            done = subprocess.run([sys.executable, "-m", "compare", "verify", "--quiet",
                                   "--cache", cache], cwd=root, stdout=subprocess.DEVNULL)
            walls.append(time.perf_counter() - start)
            codes.append(done.returncode)
    gate = "passed" if codes == [0, 0] else f"exit codes {codes}: a gate failed"
    print(f"\npython -m compare verify on {os.cpu_count()} cores (wall time; {gate})")
    print(f"{'cold cache [s]':<46}{walls[0]:>12.1f}")
    print(f"{'warm cache [s]':<46}{walls[1]:>12.1f}")
    record("python -m compare verify, cold", walls[0], "s")


def timed(fn, repeat: int) -> float:
    """Median wall time [s] of `repeat` calls."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


class Tee:
    """Writes to the terminal and keeps a copy for the page."""

    def __init__(self, stream) -> None:
        self.stream, self.lines = stream, []

    def write(self, text: str) -> int:
        self.lines.append(text)
        return self.stream.write(text)

    def flush(self) -> None:
        self.stream.flush()


def machine() -> str:
    """The processor, its cores and the Python, as the page's header gives them."""
    import platform
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def _previous(path: Path) -> dict:
    """The previous run's figures (reports/bench.json), or none."""
    import json
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def comparison(previous: dict) -> str:
    """The headline figures of this run beside the previous run's, as a Markdown table."""
    if not FIGURES:
        return ""
    before = previous.get("figures", {})
    head = (f"previous run ({previous.get('commit', '?')}, {previous.get('date', '?')})"
            if previous else "previous run (none kept)")
    lines = ["## Headline figures beside the previous run's", "",
             f"| figure | unit | this run | {head} | ratio |", "|---|---|---|---|---|"]
    for name, (value, unit) in FIGURES.items():
        old = before.get(name, [None])[0]
        ratio = f"{value / old:.2f}" if old else "—"
        lines.append(f"| {name} | {unit} | {value:.4g} | "
                     f"{'—' if old is None else f'{old:.4g}'} | {ratio} |")
    return "\n".join(lines) + "\n\n"


def write_page(text: str, argv: list[str]) -> Path:
    """reports/bench.md: when, on what and from which commit the numbers were measured,
    the headline figures beside the previous run's; reports/bench.json keeps this run's
    for the next."""
    import json
    root = Path(__file__).resolve().parent.parent
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root,
                            capture_output=True, text=True).stdout.strip() or "unknown"
    dirty = subprocess.run(["git", "status", "--porcelain"], cwd=root, capture_output=True,
                           text=True).stdout.strip()
    page = root / "reports" / "bench.md"
    page.parent.mkdir(exist_ok=True)
    kept = page.with_suffix(".json")
    stamp = time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())
    page.write_text(
        "# Speed of the two solvers (`make bench`)\n\n"
        f"Measured {stamp} on {machine()}, "
        f"commit {commit}{' with uncommitted changes' if dirty else ''}"
        f"{', options ' + ' '.join(argv) if argv else ''}. One run: the machines here are "
        "noisy, so compare ratios within it, not numbers across runs.\n\n"
        + comparison(_previous(kept)) + "## This run\n\n"
        "```\n" + text.rstrip() + "\n```\n")
    kept.write_text(json.dumps({"commit": commit, "date": stamp, "machine": machine(),
                                "figures": FIGURES}, indent=1))
    return page


def main(argv=None) -> int:
    tee = Tee(sys.stdout)
    sys.stdout = tee
    try:
        code = measure(argv)
    finally:
        sys.stdout = tee.stream
    if code == 0 and "--compile-only" not in (argv if argv is not None else sys.argv[1:]):
        print(f"wrote {write_page(''.join(tee.lines), argv if argv is not None else sys.argv[1:])}")
    return code


def measure(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=21,
                        help="repetitions of each analytic timing (their median is shown)")
    parser.add_argument("--quick", action="store_true", help="skip the OpenSees mesh/step grid")
    parser.add_argument("--no-sweep", action="store_true", help="skip the 1000-case sweep")
    parser.add_argument("--no-fragility", action="store_true",
                        help="skip the 320-run fragility throughput")
    parser.add_argument("--no-verify", action="store_true",
                        help="skip the cold and warm `python -m compare verify`")
    parser.add_argument("--no-compile", action="store_true",
                        help="skip the first solve in a fresh copy (it compiles for ~40 s)")
    parser.add_argument("--compile-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    # one BLAS thread, as in the workers of every pool (threads only slow small products)
    from threadpoolctl import threadpool_limits
    threadpool_limits(1)
    bridge = Bridge.baseline()
    motion = GroundMotion.harmonic(0.2)
    cases = {"baseline switching, T = 0.2 s": (motion, {}),
             "contact only, T = 0.4 s": (GroundMotion.harmonic(0.4), {}),
             "3000-sample pulse record": (GroundMotion.pulse(0.25, peak_velocity=0.25), {}),
             "shear keys, T = 0.2 s, V/H = 1.5": (GroundMotion.harmonic(0.2, vh=1.5),
                                                  {"shear_keys": True})}
    if args.compile_only:
        for case, options in cases.values():
            analytic.solve(bridge, case, **options)
        return 0
    # numba compiles the analytic loops on their first call after a source change and
    # keeps them on disk; compiled here, its few hundred MiB would slow the timed runs'
    # fresh arrays (the pulse record read 11 ms without its check, 6.6 ms loaded), so a
    # separate process compiles them first and this one loads them
    subprocess.run([sys.executable, __file__, "--compile-only"], check=True)
    print(f"{'case':<34}{'analytic':>10}{'no check':>10}{'OpenSees':>10}{'ratio':>9}")
    print(f"{'':<34}{'[ms]':>10}{'[ms]':>10}{'[s]':>10}{'[-]':>9}")
    # every analytic timing before the first OpenSees run, whose few hundred MiB would
    # otherwise change what the analytic runs' fresh arrays cost
    analytic_times = {}
    for name, (case, options) in cases.items():
        analytic.solve(bridge, case, **options)      # warm the per-bridge mode caches
        analytic_times[name] = (
            timed(lambda: analytic.solve(bridge, case, **options), args.repeat),
            timed(lambda: analytic.solve(bridge, case, modal_check=False, **options),
                  args.repeat))
    first = next(iter(cases))
    resonance = resonance_times(bridge, max(3, args.repeat // 4))
    spans = multispan_times(bridge, 3)
    profiled = [f"\nwhere the baseline case's {1e3 * analytic_times[first][0]:.1f} ms go "
                f"(T = 0.2 s, mean of {args.repeat} solves; bench/phases.py)",
                *phases.phases(bridge, motion, args.repeat), "",
                *phases.inside(bridge, motion, args.repeat),
                "\nthe three-span example, T = 0.2 s (mean of 5 solves)",
                *phases.phases(read_bridge(ROOT / "examples" / "three-span.toml"), motion, 5)]
    for name, (case, options) in cases.items():
        t_an, t_unchecked = analytic_times[name]
        t_fe = timed(lambda: fem.solve(bridge, case, **options), 1)
        print(f"{name:<34}{1e3 * t_an:>10.1f}{1e3 * t_unchecked:>10.1f}{t_fe:>10.2f}"
              f"{t_fe / t_an:>9.0f}")
        record(f"{name}: analytic", 1e3 * t_an, "ms")
        record(f"{name}: OpenSees / analytic", t_fe / t_an, "-")
    t_fe200 = timed(lambda: fem.solve(bridge, motion, max_step=0.2 / 200), 1)
    print(f"{'baseline, OpenSees at T/200':<34}{'':>20}{t_fe200:>10.2f}")
    print("\n".join(resonance))
    print("\n".join(spans))
    print("\n".join(profiled))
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
    if not args.no_fragility:
        fragility_throughput()
    if not args.no_verify:
        verify_times()
    if not args.no_compile:
        first_solve_times()
    peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"\npeak memory of this process: {peak_mib:.0f} MiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
