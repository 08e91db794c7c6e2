"""Command line of the workbench: `python -m compare --help`."""
from __future__ import annotations

import argparse
import sys

from bridge import VARIANTS, Bridge


def _bridge(args) -> Bridge:
    return Bridge.baseline(args.variant)


def cmd_verify(args) -> int:
    from . import report, verify
    summary = verify.run(_bridge(args), progress=not args.quiet, exact_pct=args.exact,
                         acceptable_pct=args.acceptable,
                         command="python -m compare verify" + (f" --variant {args.variant}"
                                                               if args.variant else ""))
    print(f"wrote {report.REPORTS / 'table1.md'}")
    if not summary["pass"]:
        bad = [r for r in summary["gated"]
               if not (r["within_tolerance"] and r["first_separation_within_step"])]
        for r in bad:
            print(f"out of tolerance: {r['study']} T = {r['period_s']:g} s {r['quantity']}: "
                  f"{r['difference_pct']:+.2f} % (tolerance {r['tolerance_pct']:g} %), "
                  f"t1 difference {r['first_separation_difference_s']:.3g} s", file=sys.stderr)
        return 1
    return 0


def cmd_case(args) -> int:
    import analytic
    import fem
    from bridge import GroundMotion
    bridge = _bridge(args)
    vh = args.vh if args.vh == "dynamic" else float(args.vh)
    motion = GroundMotion.harmonic(args.period, amplitude=args.amplitude, vh=vh)
    solver = analytic if args.solver == "analytic" else fem
    resp = solver.solve(bridge, motion, switching=args.switching)
    for col in ("pier_top_y", "girder_y", "bearing_y"):
        print(f"peak {col}: {1e3 * resp.peak(col):.3f} mm")
    print(f"peak contact force: {resp.frame['contact_force'].max() / 1e6:.3f} MN, "
          f"min {resp.frame['contact_force'].min() / 1e6:.3f} MN")
    print(f"events: {len(resp.events)}" + (f", first at {resp.events[0]['time']:.6f} s"
                                           if resp.events else ""))
    if args.csv:
        resp.frame.to_csv(args.csv)
        print(f"wrote {args.csv}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m compare",
        description="Verification workbench: the state-switching analytic bridge model vs OpenSees.")
    parser.add_argument("--variant", choices=sorted(VARIANTS), default=None,
                        help="named parameter variant of bridge/baseline.toml (default: baseline)")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("verify", help="regenerate Table 1 and its verification report in "
                       "reports/ (what `make verify` runs); exits 1 if a row is out of tolerance")
    p.add_argument("--exact", type=float, default=1.0,
                   help="largest |peak difference| [%%] called 'exact' (default 1)")
    p.add_argument("--acceptable", type=float, default=5.0,
                   help="largest |peak difference| [%%] called 'acceptable' (default 5)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_verify)

    p = sub.add_parser("case", help="run one harmonic case with one solver and print its peaks")
    p.add_argument("--period", type=float, required=True, help="excitation period T [s]")
    p.add_argument("--amplitude", type=float, default=5.10, help="horizontal amplitude [m/s2]")
    p.add_argument("--vh", default="0.65", help="V/H ratio, or 'dynamic' for the paper's Eq 29")
    p.add_argument("--solver", choices=("analytic", "opensees"), default="analytic")
    p.add_argument("--switching", choices=("full", "paper", "none"), default="full")
    p.add_argument("--csv", default=None, help="write the time histories to this CSV file")
    p.set_defaults(func=cmd_case)

    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
