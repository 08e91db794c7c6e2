"""Command line of the workbench: `python -m compare --help`."""
from __future__ import annotations

import argparse
import sys

from bridge import SWITCHING, VARIANTS, Bridge

from . import gates
from .solvers import SOLVERS


def _bridge(args) -> Bridge:
    return Bridge.baseline(args.variant)


def cmd_verify(args) -> int:
    from . import report, table1, verify
    command = "python -m compare verify" + (f" --variant {args.variant}" if args.variant else "")
    converge = (table1.FIXED,)
    if args.convergence == "all":
        converge, command = table1.GATED, command + " --convergence all"
    result = verify.run(_bridge(args), progress=not args.quiet, exact_pct=args.exact,
                        acceptable_pct=args.acceptable, cache=_response_cache(args),
                        command=command, converge=converge)
    print(f"wrote {report.REPORTS / 'table1.md'}")
    if not result.passed:
        for line in result.failures:
            print(f"failed: {line}", file=sys.stderr)
        return 1
    return 0


def _response_cache(args):
    from pathlib import Path

    from .cache import DEFAULT_CACHE
    if args.no_cache:
        return None
    return Path(args.cache) if args.cache else DEFAULT_CACHE / "responses"


def cmd_case(args) -> int:
    from bridge import GroundMotion

    from . import solvers
    bridge = _bridge(args)
    try:
        vh = args.vh if args.vh == "dynamic" else float(args.vh)
    except ValueError:
        raise ValueError(f"--vh must be a number or 'dynamic', got {args.vh!r}") from None
    motion = GroundMotion.harmonic(args.period, amplitude=args.amplitude, vh=vh)
    options = dict(switching=args.switching, shear_keys=args.shear_keys)
    if args.solver == "analytic":
        options["n_modes"] = args.n_modes
    resp = solvers.get(args.solver).solve(bridge, motion, **options)
    for col in ("pier_top_y", "girder_y", "bearing_y"):
        print(f"peak {col}: {1e3 * resp.peak(col):.3f} mm")
    print(f"peak contact force: {resp.frame['contact_force'].max() / 1e6:.3f} MN, "
          f"min {resp.frame['contact_force'].min() / 1e6:.3f} MN")
    print(f"events: {len(resp.events)}" + (f", first at {resp.events[0].time:.6f} s"
                                           if resp.events else ""))
    if args.csv:
        resp.frame.to_csv(args.csv)
        print(f"wrote {args.csv}")
    return 0


def _executor(args):
    if getattr(args, "scheduler", None):
        from .sweep import dask_executor
        return dask_executor(args.scheduler)
    return None


def _cache(args):
    from .cache import DEFAULT_CACHE
    return None if args.no_cache else DEFAULT_CACHE


def cmd_study(args) -> int:
    from . import studies
    names = list(studies.STUDIES) if args.command == "figures" else args.names
    results, page = studies.run(names, variant=args.variant, executor=_executor(args),
                                cache=_cache(args), progress=not args.quiet,
                                opensees=args.opensees)
    for r in results:
        verdicts = ", ".join(c.verdict for c in r.claims)
        print(f"{r.name}: {page.parent / r.figure}, {page.parent / r.table} ({verdicts})")
    print(f"wrote {page}")
    return 0


def cmd_sweep(args) -> int:
    from pathlib import Path

    from . import report
    from .sweep import Sweep, run
    grid = Sweep.from_toml(args.file)
    table = run(grid, executor=_executor(args), cache=_cache(args), progress=not args.quiet)
    out = Path(args.out) if args.out else report.REPORTS / f"sweep_{grid.name}.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(out, index=False, float_format="%.6g")
    print(f"{len(table)} cases; wrote {out}")
    return 0


def _add_verify(sub) -> None:
    p = sub.add_parser("verify", aliases=["table1"],
                       help="regenerate Table 1 and its verification report in reports/ (what "
                       "`make verify` runs); exits 1 if a row is out of tolerance")
    p.add_argument("--exact", type=float, default=gates.EXACT_PCT,
                   help="largest |peak difference| [%%] called 'exact' "
                   f"(default {gates.EXACT_PCT:g})")
    p.add_argument("--acceptable", type=float, default=gates.ACCEPTABLE_PCT,
                   help="largest |peak difference| [%%] called 'acceptable' "
                   f"(default {gates.ACCEPTABLE_PCT:g})")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-cache", action="store_true",
                   help="recompute every case (default: reuse reports/.cache/responses, keyed "
                   "by the case and its solver's source)")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="the response cache folder (default reports/.cache/responses)")
    p.add_argument("--convergence", choices=("fixed", "all"), default="fixed",
                   help="convergence study for the V/H = 0.65 rows (default) or for every "
                   "gated row (about four times the OpenSees work of the default verify)")
    p.set_defaults(func=cmd_verify)


def _add_case(sub) -> None:
    p = sub.add_parser("case", help="run one harmonic case with one solver and print its peaks")
    p.add_argument("--period", type=float, required=True, help="excitation period T [s]")
    p.add_argument("--amplitude", type=float, default=5.10, help="horizontal amplitude [m/s2]")
    p.add_argument("--vh", default="0.65", help="V/H ratio, or 'dynamic' for the paper's Eq 29")
    p.add_argument("--solver", choices=list(SOLVERS), default="analytic")
    p.add_argument("--switching", choices=SWITCHING, default="full")
    p.add_argument("--shear-keys", action="store_true", help="model the shear-key collisions")
    p.add_argument("--n-modes", type=int, default=5, help="analytic modes per state (default 5)")
    p.add_argument("--csv", default=None, help="write the time histories to this CSV file")
    p.set_defaults(func=cmd_case)


def _runner_flags(p, opensees=False) -> None:
    if opensees:
        p.add_argument("--opensees", action="store_true",
                       help="spot-check a few points of each study with OpenSees")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on the Dask scheduler at ADDRESS (tcp://host:8786; needs the "
                   "[dask] extra) instead of a local process pool on all cores")
    p.add_argument("--no-cache", action="store_true",
                   help="recompute every case (default: reuse reports/.cache)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _add_runners(sub) -> None:
    from .studies import STUDIES
    p = sub.add_parser("study", help="run named studies of the paper's figures, writing their "
                       "PNG and CSV to reports/ and their claims to reports/studies_NAMES.md "
                       f"({', '.join(STUDIES)})")
    p.add_argument("names", nargs="+", choices=list(STUDIES), metavar="NAME",
                   help=f"one or more of: {', '.join(STUDIES)}")
    _runner_flags(p, opensees=True)
    p.set_defaults(func=cmd_study)

    p = sub.add_parser("figures", help="run every study (Figs 5-15) and write reports/studies.md "
                       "(what `make figures` runs)")
    _runner_flags(p, opensees=True)
    p.set_defaults(func=cmd_study)

    p = sub.add_parser("sweep", help="run your own sweep from a TOML file ([motion], [bridge], "
                       "[options] tables of value lists) into one CSV row per case")
    p.add_argument("file", help="the sweep's TOML file (see README, 'Your own sweep')")
    p.add_argument("--out", default=None, help="CSV to write (default reports/sweep_NAME.csv)")
    _runner_flags(p)
    p.set_defaults(func=cmd_sweep)


def build_parser() -> argparse.ArgumentParser:
    """The command line: verify, case, study, figures, sweep."""
    parser = argparse.ArgumentParser(
        prog="python -m compare",
        description="Verification workbench: the state-switching analytic bridge model vs OpenSees.")
    parser.add_argument("--variant", choices=sorted(VARIANTS), default=None,
                        help="named parameter variant of bridge/baseline.toml (default: baseline)")
    sub = parser.add_subparsers(dest="command", required=True)
    _add_verify(sub)
    _add_case(sub)
    _add_runners(sub)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, TypeError, OSError, RuntimeError) as err:
        # a bad input, a missing file, a failed sweep case or a missing optional extra:
        # one line that says which, no traceback
        print(f"error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
