"""Command line of the workbench: `python -m compare --help`."""
from __future__ import annotations

import argparse
import sys

from bridge import SWITCHING, VARIANTS, Bridge
from bridge.baseline import EXCITATION
from bridge.columns import Layout
from bridge.response import capacity_note
from bridge.records import UNITS

from compare.run.solvers import SOLVERS
from compare.verify import gates

#: the harmonic amplitude a_H of `case --period` when none is given [m/s2] (paper §3)
HARMONIC_AMPLITUDE = EXCITATION["amplitude"]


def _spectral(text: str) -> tuple[float, str | float]:
    """--sa's "ACCELERATION@PERIOD": (Sa [m/s2], "t1h", "t1v" or a period [s]); 0.8g@T1h,
    0.8g@T1v, 2.5 m/s2@0.4 or 0.8g@0.4s."""
    value, sep, at = text.partition("@")
    if not sep:
        raise argparse.ArgumentTypeError(f"--sa takes ACCELERATION@PERIOD (0.8g@T1h, 0.8g@T1v "
                                          f"or 0.8g@0.4s), got {text!r}")
    accel = _acceleration(value)
    spec = at.strip().lower()
    if spec in ("t1h", "t1v"):
        return accel, spec
    try:
        period = float(spec[:-1] if spec.endswith("s") else spec)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--sa: the period after @ is T1h, T1v or seconds, "
                                         f"got {at!r}") from None
    if not period > 0.0:
        raise argparse.ArgumentTypeError(f"--sa: the period must be > 0 s, got {at!r}")
    return accel, period


def scaled_to_sa(motion, bridge, sa: float, at) -> tuple[object, float, float]:
    """`motion` scaled by one factor (both components, as --pga) so that its 5 %-damped
    spectral acceleration is `sa` [m/s2] at `at`: the bridge's first horizontal period
    ("t1h"), the vertical component's at the first vertical period ("t1v"), or a period
    [s] of the horizontal component (`compare.fragility.intensity`). Returns the motion,
    the period [s] and the factor."""
    from compare.fragility import intensity
    if isinstance(at, str):
        period = intensity.bridge_periods(bridge)[at]
        direction = "vertical" if at == "t1v" else "horizontal"
    else:
        period, direction = float(at), "horizontal"
    t, a = intensity.component(motion, direction)
    duration = float(t[-1] - t[0])
    if period > duration:
        raise ValueError(f"--sa: a period of {period:.4g} s is longer than the record's "
                         f"{duration:.4g} s: its spectral acceleration there says nothing of "
                         "the record; take a period within it (T1h, T1v or seconds)")
    found = intensity.spectral_acceleration(t, a, period)
    if not found > 0.0:
        raise ValueError(f"--sa: the record's {direction} component has no spectral "
                         f"acceleration at {period:.4g} s to scale")
    factor = sa / found
    if not 1.0 / MAX_SCALE <= factor <= MAX_SCALE:
        raise ValueError(f"--sa: scaling the record by {factor:.3g} (its Sa({period:.4g} s) is "
                         f"{found:.3g} m/s2) is beyond a factor of {MAX_SCALE:g} either way "
                         "(compare.cli.MAX_SCALE): that makes another motion, not this one "
                         "at another intensity; choose a record nearer the target")
    return motion.scaled(factor), period, factor


#: the largest factor (and its inverse the smallest) --sa scales a record by
MAX_SCALE = 100.0


def _acceleration(text: str) -> float:
    """An option's acceleration with its unit (`bridge.records.acceleration`) [m/s2]."""
    from bridge.records import acceleration
    try:
        return acceleration(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from err


#: the commands that take a bridge of more than one bearing (docs/multispan.md); the
#: others (`PAPERS_OWN`) are the paper's own pages, of its bridge
MULTI_SPAN_COMMANDS = ("case", "envelope", "export", "external", "fragility", "modes",
                       "records", "study", "sweep", "verify")
#: the commands that are the paper's own, of its one-bearing bridge, and what does the
#: same on another bridge
PAPERS_OWN = {"figures": "regenerates the paper's figures, of its one-bearing bridge (study "
                         "NAMES --bridge runs a study on yours)",
              "audit": "fits the paper's own numbers, of its one-bearing bridge (audit "
                       "--targets FILE --bridge fits your targets on yours)"}
#: a command's other names (argparse gives the name typed)
ALIASES = {"table1": "verify"}


def _bridge_file(args):
    """The --bridge file read (`bridge.files.BridgeFile`), or None without one; a bridge
    of more than one bearing is refused by the paper's own commands (`PAPERS_OWN`)."""
    from bridge.files import read
    if args.bridge and args.variant:
        raise ValueError("give --variant or --bridge, not both")
    found = read(args.bridge) if args.bridge else None
    command = ALIASES.get(getattr(args, "command", None), getattr(args, "command", None))
    # your own targets fit any bridge; the paper's audit is the paper's bridge's
    takes = command in MULTI_SPAN_COMMANDS or (command == "audit" and getattr(args, "targets",
                                                                             None))
    if found and Layout.of(found.bridge).suffixed and not takes:
        why = PAPERS_OWN.get(command, "is of the paper's bridge")
        raise ValueError(
            f"{args.bridge}: a bridge of {found.bridge.n_spans} spans"
            f"{' on abutment bearings' if found.bridge.abutment_bearings else ''}, more than "
            f"one bearing: `{command}` {why}; "
            f"{', '.join(MULTI_SPAN_COMMANDS[:-1])} and {MULTI_SPAN_COMMANDS[-1]} take it, "
            "and analytic.solve and fem.solve from Python (docs/multispan.md)")
    return found


def _bridge(args) -> Bridge:
    found = _bridge_file(args)
    return found.bridge if found else Bridge.baseline(args.variant)


def _bridge_flags(p, default) -> None:
    """--variant and --bridge, on the main parser (default None) and on every command
    (default SUPPRESS, so that a command's absent flag leaves the main parser's value)."""
    p.add_argument("--variant", choices=["baseline", *sorted(VARIANTS)], default=default,
                   help="named parameter variant of bridge/baseline.toml (default: baseline)")
    p.add_argument("--bridge", default=default, metavar="FILE",
                   help="a bridge file (the layout of bridge/baseline.toml, with an optional "
                   "base it overrides; docs/inputs.md)")


def _flags_text(args) -> str:
    return "".join(f" --{name} {getattr(args, name)}" for name in ("variant", "bridge")
                   if getattr(args, name))


def cmd_verify(args) -> int:
    from pathlib import Path

    from compare.render.report import output_folder, verdict_words, write
    from compare.verify.analysis import analyse
    from compare.verify.plan import VerifyPlan
    command = "python -m compare verify" + _flags_text(args)
    found = _bridge_file(args)
    bridge = found.bridge if found else Bridge.baseline(args.variant)
    if found:
        if args.convergence is not None:
            raise ValueError("--convergence is for the baseline's page; a bridge file's "
                             "[verify] table says what its page runs (docs/inputs.md)")
        plan = VerifyPlan.for_bridge(bridge, found.verify, where=f"{args.bridge}: [verify]",
                                     folder=found.path.parent)
    else:
        plan = VerifyPlan.baseline(args.convergence or "all")
        if args.convergence == "fixed":
            command += " --convergence fixed"
    out = Path(_writable_folder(args.out, "--out") if args.out else output_folder(plan))
    result = analyse(bridge, plan, progress=not args.quiet, exact_pct=args.exact,
                     acceptable_pct=args.acceptable, cache=_response_cache(args))
    write(result, command=command, out=out)
    for line in result.failures:
        print(f"failed: {line}", file=sys.stderr)
    print(f"{verdict_words(result)}; page {out / 'table1.md'}")
    return 0 if result.passed else 1


def _response_cache(args):
    from pathlib import Path

    from compare.run.paths import DEFAULT_CACHE
    if args.no_cache:
        return None
    return Path(args.cache) if args.cache else DEFAULT_CACHE / "responses"


def cmd_case(args) -> int:
    from compare.run import solvers
    bridge = _bridge(args)
    csv = _writable_file(args.csv, "--csv") if args.csv else None
    motion = case_motion(args, bridge)
    options = dict(switching=args.switching, shear_keys=args.shear_keys)
    analytic_only = {"--n-modes": args.n_modes is not None,
                     "--no-modal-check": args.no_modal_check}
    if args.solver == "analytic":
        if args.n_modes is not None:
            options["n_modes"] = args.n_modes
        options["modal_check"] = not args.no_modal_check
    elif any(analytic_only.values()):
        given = ", ".join(flag for flag, on in analytic_only.items() if on)
        raise ValueError(f"{given} applies to --solver analytic only, not {args.solver}")
    if args.fe_check:
        if args.solver != "opensees":
            raise ValueError(f"--fe-check applies to --solver opensees only, not {args.solver}")
        options["discretisation_check"] = True
    resp = solvers.get(args.solver).solve(bridge, motion, **options)
    print("\n".join(case_lines(resp)))
    validity = validity_line(bridge, motion)
    if validity:
        print(validity)
    if csv:
        resp.frame.to_csv(csv)
        print(f"wrote {csv}")
    return 0


def validity_line(bridge, motion) -> str:
    """Where a map of the reduced model's validity (`python -m compare envelope`) reaches
    the case: its estimated error against every omitted physics, or that the case lies
    outside the map; "" where no map of this bridge, period and V/H exists."""
    from compare.envelope.analysis import LABELS
    from compare.envelope.inside import inside
    found = inside(bridge, motion)
    if found.mapped:
        return (f"validity: {found.why}; the reduced model's error against every omitted "
                "physics: " + ", ".join(f"{LABELS[q][0]} {e:+.1f} ± {u:.1f} %"
                                       for q, (e, u) in found.errors.items()))
    return "" if found.why.startswith("not mapped") else f"validity: {found.why}"


def sweep_validity(grid) -> str:
    """Where maps of the reduced model's validity reach a sweep's cases: how many lie
    inside one (with the largest estimated error among them) and how many beyond it; ""
    where no case's bridge, period and V/H is mapped (`validity_line` for one case)."""
    from compare.envelope.inside import inside, tally
    found = [inside(case.bridge, case.motion) for _, case in grid.iter_cases()]
    said = tally(found).sentence()
    return f"validity: {said}" if said else ""


#: the arguments that name a command's input files and folders
INPUT_FILES = ("record", "vertical", "table", "bridge", "results", "file", "study", "targets")
INPUT_FOLDERS = ("folder", "suite")
#: the command line's arguments once parsed, for the outputs' check against the inputs
_ARGS = None


def _inputs(args) -> tuple[set, set]:
    """The resolved paths of `args`' input files and input folders."""
    from pathlib import Path
    files = {Path(v).resolve() for name in INPUT_FILES
             if isinstance(v := getattr(args, name, None), str) and Path(v).is_file()}
    folders = {Path(v).resolve() for name in INPUT_FOLDERS
               if isinstance(v := getattr(args, name, None), str) and Path(v).is_dir()}
    return files, folders


def _not_an_input(target, flag: str, folder: bool) -> None:
    """Refuse an output that could replace one of the command's inputs: a file that is an
    input file; a folder that is an input folder (a rerun would read the pages as input) or
    holds an input file (a page or table written there may carry its name)."""
    if _ARGS is None:
        return
    files, folders = _inputs(_ARGS)
    where = target.resolve()
    if folder:
        clash = where in folders or any(f.parent == where for f in files)
    else:
        clash = where in files
    if clash:
        raise ValueError(f"{flag} {target}: is, or holds, an input of this command; an output "
                         "never replaces an input: name another")


def _writable_folder(path: str, flag: str):
    """`path` as a Path once it is sure a folder can be written there: it is one, or the
    nearest folder above it that exists can be written into, and it is none of the
    command's inputs (checked before any computing)."""
    import os
    from pathlib import Path
    target = Path(path)
    _not_an_input(target, flag, folder=True)
    if target.exists() and not target.is_dir():
        raise ValueError(f"{flag} {path}: is a file, not a folder")
    existing = target
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ValueError(f"{flag} {path}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK):
        raise ValueError(f"{flag} {path}: cannot be written ({existing} is not writable)")
    return target


def _writable_file(path: str, flag: str):
    """`path` as a Path once it is sure a file can be written there (checked before any
    computing, so that an output that cannot be written costs no run), and not one of the
    command's input files."""
    import os
    from pathlib import Path
    target = Path(path)
    _not_an_input(target, flag, folder=False)
    if target.is_dir():
        raise ValueError(f"{flag} {path}: is a folder, not a file")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise ValueError(f"{flag} {path}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK) or (target.exists() and not os.access(target, os.W_OK)):
        raise ValueError(f"{flag} {path}: cannot be written (permission denied)")
    return target


def case_motion(args, bridge):
    """The motion of `case`: a harmonic of --period, an AT2 pair or a table, scaled by
    --pga or --sa (on `bridge`'s periods)."""
    motion = _unscaled_motion(args)
    if getattr(args, "sa", None) is None:
        return motion
    if args.pga is not None:
        raise ValueError("give --pga or --sa, not both: each scales the record")
    if args.period is not None:
        raise ValueError("--sa scales a --record or a --table")
    scaled, period, factor = scaled_to_sa(motion, bridge, *args.sa)
    print(f"scaled by {factor:.4g} to Sa = {args.sa[0] / 9.80665:.4g} g at {period:.4g} s")
    return scaled


def _unscaled_motion(args):
    """`case_motion` before --sa."""
    from bridge import GroundMotion
    given = [name for name in ("period", "record", "table") if getattr(args, name) is not None]
    if len(given) != 1:
        raise ValueError("give one of --period (harmonic), --record H.AT2 [--vertical V.AT2] "
                         f"or --table FILE.csv, got {', '.join('--' + g for g in given) or 'none'}")
    record = dict(pga=args.pga, vertical_delay=args.vertical_delay, t_end=args.t_end)
    if given[0] != "period":
        harmonic_only = [flag for flag, value in (("--amplitude", args.amplitude),
                                                  ("--vh", args.vh)) if value is not None]
        if harmonic_only:
            raise ValueError(f"{', '.join(harmonic_only)} shape the harmonic of --period; a "
                             f"--{given[0]} brings its own motion (scale it with --pga)")
    if args.record is not None:
        return GroundMotion.from_at2(args.record, args.vertical, **record)
    if args.vertical is not None:
        raise ValueError("--vertical goes with --record (a table holds its own vertical)")
    if args.table is not None:
        return GroundMotion.from_table(args.table, units=args.units, **record)
    if args.pga is not None or args.vertical_delay:
        raise ValueError("--pga and --vertical-delay go with --record or --table")
    vh_text = "0.65" if args.vh is None else args.vh
    try:
        vh = vh_text if vh_text == "dynamic" else float(vh_text)
    except ValueError:
        raise ValueError(f"--vh must be a number or 'dynamic', got {vh_text!r}") from None
    harmonic = dict(amplitude=HARMONIC_AMPLITUDE if args.amplitude is None else args.amplitude,
                    vh=vh)
    if args.t_end is not None:
        harmonic["t_end"] = args.t_end
    return GroundMotion.harmonic(args.period, **harmonic)


def case_lines(resp) -> list[str]:
    """What `case` prints: the peaks, the contact force, the separations, support by
    support (`Response.supports`: the paper's one pier without a heading, every pier of a
    multi-span bridge, then each abutment bearing); first a line that says what ran
    (`case_header`)."""
    from bridge.plausibility import notes
    lines = [case_header(resp)] + [f"warning: {note}" for note in notes(resp)]
    for j in resp.piers:
        block = _support_lines(resp, j, resp.meta_at("moment_capacity_N_m", j))
        lines += [f"interior support {j}:", *("  " + line for line in block)] \
            if resp.multi_span else block
    for j in resp.abutment_numbers:
        separations = resp.event_times("separation", j)
        force = resp.series("contact_force", j)
        lines += [f"abutment {j} (its bearing):",
                  f"  peak girder_y: {1e3 * resp.peak('girder_y', support=j):.3f} mm",
                  f"  peak contact force: {force.max() / 1e6:.3f} MN, "
                  f"min {force.min() / 1e6:.3f} MN",
                  f"  separations: {len(separations)}" + (
                      f", first at {separations[0]:.6f} s" if separations else "")]
    return lines + [f"check: {resp.meta['converged']['reason']}"]


def case_header(resp) -> str:
    """Which solver ran which bridge under which motion, from the response's own meta:
    "analytic solver: bridge baseline (2 spans: 40 + 40 m); harmonic T = 0.2 s, a_H = 5.1
    m/s2, V/H = 0.65 (fixed), to 3 s"."""
    bridge, motion = resp.meta["bridge"], resp.meta["motion"]
    spans = bridge["span"] if isinstance(bridge["span"], (list, tuple)) else [bridge["span"]] * 2
    name = bridge.get("variant") or "baseline"
    head = (f"{resp.meta['solver']} solver: bridge {name} ({len(spans)} spans: "
            f"{' + '.join(f'{s:g}' for s in spans)} m); ")
    if motion["kind"] == "harmonic":
        return head + (f"harmonic T = {motion['period_s']:g} s, a_H = "
                       f"{motion['amplitude_m_s2']:.3g} m/s2, V/H = {motion['vh']:g} "
                       f"({motion['vh_model']}), to {motion['t_end_s']:g} s")
    return head + (f"a record of {motion['samples']} samples, PGA {motion['pga_h_m_s2']:.3g} "
                   f"m/s2 horizontal and {motion['pga_v_m_s2']:.3g} m/s2 vertical, to "
                   f"{motion['t_end_s']:g} s")


def _support_lines(resp, j: int, capacity: float) -> list[str]:
    """`case_lines` of the pier at support j, its moment capacity M_u [N m] `capacity`."""
    def peak(quantity):
        return resp.peak(quantity, support=j)
    separations = resp.event_times("separation", j)
    lines = [f"peak {q}: {1e3 * peak(q):.3f} mm" for q in ("pier_top_y", "girder_y", "bearing_y")]
    force = resp.series("contact_force", j)
    lines.append(f"peak contact force: {force.max() / 1e6:.3f} MN, "
                 f"min {force.min() / 1e6:.3f} MN")
    lines.append(f"separations: {len(separations)}" + (
        f", first at {separations[0]:.6f} s" if len(separations) else ""))
    lines.append(f"events: {sum(e.support == j for e in resp.events)}")
    lines.append(f"peak pier-base moment: {peak('pier_base_moment') / 1e6:.3f} MN m, DCR_M "
                 f"{peak('dcr_moment'):.2f} (M_u = {capacity / 1e6:.2f} MN m)")
    if peak("shear_key_force") > 0.0:
        lines.append(f"peak shear-key force: {peak('shear_key_force') / 1e6:.3f} MN, DCR_V "
                     f"{peak('dcr_shear_key'):.2f}")
    mine = resp.ratio_columns(j)
    lines += [f"beyond capacity: {capacity_note(name, mine[name], value)}"
              for name, value in resp.beyond_capacity().items() if name in mine]
    return lines


def cmd_records(args) -> int:
    from pathlib import Path

    from compare.records import folder
    from compare.render import records_page
    from compare.run.paths import default_folder
    bridge = _bridge(args)
    out = (_writable_folder(args.out, "--out") if args.out
           else default_folder(Path(args.folder), bridge))
    result = folder.run(args.folder, bridge, units=args.units, pga=args.pga,
                        cache=None if args.no_cache else _response_cache(args),
                        progress=not args.quiet, modal_check=not args.no_modal_check,
                        fe_check=args.fe_check)
    page = records_page.write(result, bridge, out, "python -m compare records " + args.folder
                              + _flags_text(args))
    print(f"{len(set(result.table.record))} records; wrote {page}")
    for line in result.failures:
        print(f"failed: {line}", file=sys.stderr)
    return 1 if result.failures else 0


def cmd_fragility(args) -> int:
    import dataclasses

    from compare import fragility
    from compare.fragility.analysis import unexplained
    study = fragility.Study.from_toml(args.study) if args.study else fragility.Study()
    changes = {}
    if args.suite is not None:
        changes.update(suite=args.suite, records=())
    if args.fe_checks is not None:
        changes["fe_checks"] = args.fe_checks
    if args.fe_check:
        changes["fe_check"] = True
    if args.no_modal_check:
        changes["modal_check"] = False
    study = dataclasses.replace(study, **changes) if changes else study
    out = _writable_folder(args.out, "--out") if args.out else None
    result, paths = fragility.run(study, _bridge(args), out=out,
                                  executor=_executor(args),
                                  cache=None if args.no_cache else (args.cache or "default"),
                                  progress=not args.quiet)
    for ls in result.limit_states:
        print(fragility_line(result, ls))
    if said := result.validity.sentence("runs"):
        print(f"validity: {said}")
    failures = unexplained(result)
    for line in failures:
        print(f"failed: {line}", file=sys.stderr)
    print(f"wrote {paths['md']}")
    return 1 if failures else 0


def fragility_line(result, ls) -> str:
    """One limit state in a line: the stripes' median and beta, or why there is none."""
    from compare.fragility.page import _im_label, _unit
    stripes = ls.fits["stripes"]
    if not stripes.fitted:
        return f"{ls.name}: {stripes.error} {_unit(result)}"
    check = (f"; OpenSees agrees on {ls.check.agree} of {ls.check.runs} runs"
             if ls.check.runs else "")
    beyond = max(result.levels)
    said = (f" (extrapolated beyond the largest level run, {beyond:.3g} {_unit(result)})"
            if stripes.median > beyond else "")
    return (f"{ls.name}: median {_im_label(result)} {stripes.median:.3g} {_unit(result)}"
            f"{said}, beta {stripes.beta:.2f}{check}")


def cmd_cache(args) -> int:
    from pathlib import Path

    from compare.run import cache
    from compare.run.paths import DEFAULT_CACHE
    folder = Path(args.cache) if args.cache else DEFAULT_CACHE
    if args.clear:
        count, size = cache.clear(folder)
        print(f"removed {count} cache entries ({size / 1e6:.1f} MB) from {folder}")
        return 0
    found = cache.entries(folder)
    size = sum(p.stat().st_size for p in found)
    print(f"{folder}: {len(found)} entries, {size / 1e6:.1f} MB "
          f"(python -m compare cache --clear removes them)")
    return 0


def cmd_audit(args) -> int:
    from pathlib import Path

    from compare.audit import analysis, fit as audit, paper
    from compare.render import audit_page, report
    budget = audit.Budget(starts=args.starts, popsize=args.popsize, maxiter=args.maxiter,
                          rounds=args.rounds, tolerance=args.tolerance / 100.0,
                          refine_steps=args.refine_steps)
    cache = None if args.no_cache else Path(_cache(args)) / "audit"
    common = dict(budget=budget, executor=_executor(args), cache=cache,
                  progress=not args.quiet, with_alternatives=not args.no_alternatives)
    if args.targets:
        from compare.audit import targets as targets_file
        spec = targets_file.read(args.targets)
        several = len(spec.groups) > 1
        # a base given on the command line replaces the file's, and the page names it
        base = _bridge(args) if (args.bridge or args.variant) else spec.base
        targets_file.check_base(spec, base, args.targets)
        out = (_writable_folder(args.out, "--out") if args.out
               else report.REPORTS / f"audit_{Path(args.targets).stem}")
        result = analysis.analyse(spec.groups, base, bounds=spec.free,
                                  pairs=several and not args.no_pairs, joint=several,
                                  with_prechecks=False, **common)
        command = f"python -m compare audit --targets {args.targets}"
    else:
        out = _writable_folder(args.out, "--out") if args.out else report.REPORTS
        result = analysis.analyse(paper.GROUPS, _bridge(args), pairs=not args.no_pairs,
                                  **common)
        command = "python -m compare audit"
    page = audit_page.write(result, out, command + _flags_text(args))
    for line in audit_page.findings(result):
        print(line)
    print(f"wrote {page} in {result.wall_time_s:.0f} s")
    return 0


def _executor(args):
    if getattr(args, "scheduler", None):
        from compare.run.sweep import dask_executor
        return dask_executor(args.scheduler)
    return None


def _cache(args):
    from pathlib import Path

    from compare.run.paths import DEFAULT_CACHE
    if args.no_cache:
        return None
    return Path(args.cache) if args.cache else DEFAULT_CACHE


def cmd_study(args) -> int:
    from compare.render import studies_page as studies
    names = list(studies.STUDIES) if args.command == "figures" else args.names
    found = _bridge_file(args)
    base = found.bridge if found else None
    where = {"out": _writable_folder(args.out, "--out")} if args.out else {}
    results, page = studies.run(names, variant=args.variant, base=base, executor=_executor(args),
                                cache=_cache(args), progress=not args.quiet,
                                opensees=args.opensees, **where)
    for r in results:
        verdicts = ", ".join(c.verdict for c in r.claims)
        print(f"{r.name}: {page.parent / r.figure}, {page.parent / r.table} ({verdicts})")
    print(f"wrote {page}")
    return 0


def cmd_sweep(args) -> int:
    from compare.render import plots, report
    from compare.run import sweep_file
    from compare.run.sweep import first_periods, run
    found = sweep_file.read(args.file, base=_bridge(args) if args.bridge or args.variant
                            else None)
    grid = found.sweep
    plot = {**found.plot, **_plot_flags(args.plot)}
    if plot:
        sweep_file.check_plot(plot, grid)
        plot = sweep_file.plot_keys(plot, grid)
    out = (_writable_file(args.out, "--out") if args.out
           else report.REPORTS / f"sweep_{grid.name}.csv")
    table = run(grid, executor=_executor(args), cache=_cache(args), progress=not args.quiet)
    table = first_periods(grid, table)
    out.parent.mkdir(parents=True, exist_ok=True)
    # the file says each input's unit as it says each result's
    table.rename(columns=sweep_file.csv_columns(grid)).to_csv(out, index=False,
                                                              float_format="%.6g")
    print(f"{len(table)} cases; wrote {out}")
    said = sweep_validity(grid)
    if said:
        print(said)
    if plot:
        figure = plots.sweep_plot(table, plot, sweep_file.varied_units(grid),
                                  out.with_suffix(".png"), f"sweep {grid.name} ({grid.solver})")
        print(f"wrote {figure}")
    return 0


def _plot_flags(items: list[str] | None) -> dict:
    """--plot x=period y=girder_y_m [hue=span] as a dict."""
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or key not in ("x", "y", "hue") or not value:
            raise ValueError(f"--plot takes x=COLUMN y=COLUMN [hue=COLUMN], got {item!r}")
        out[key] = value
    return out


def _add_verify(sub) -> None:
    p = sub.add_parser("verify", aliases=["table1"],
                       help="regenerate Table 1 and its verification report in reports/ (what "
                       "`make verify` runs), or with --bridge FILE that bridge's report in "
                       "reports/<name>/; exits 1 if a row is out of tolerance")
    _bridge_flags(p, argparse.SUPPRESS)
    p.add_argument("--exact", type=float, default=gates.EXACT_PCT,
                   help="largest |peak difference| [%%] called 'exact' "
                   f"(default {gates.EXACT_PCT:g})")
    p.add_argument("--acceptable", type=float, default=gates.ACCEPTABLE_PCT,
                   help="largest |peak difference| [%%] called 'acceptable' "
                   f"(default {gates.ACCEPTABLE_PCT:g})")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-cache", action="store_true",
                   help="recompute every case (default: reuse reports/.cache/responses, keyed "
                   "by the case and its solver's source)")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="the response cache folder (default reports/.cache/responses)")
    p.add_argument("-o", "--out", default=None, metavar="DIR",
                   help="where to write the page (default reports/, or reports/<bridge name>/ "
                   "with --bridge)")
    p.add_argument("--convergence", choices=("fixed", "all"), default=None,
                   help="convergence study for every gated row (all, the default) or for the "
                   "V/H = 0.65 rows only (fixed: about half the OpenSees work)")
    p.set_defaults(func=cmd_verify)


def _add_case(sub) -> None:
    p = sub.add_parser("case", help="run one case (a harmonic, an AT2 record or a table) with "
                       "one solver and print its peaks and separations")
    _bridge_flags(p, argparse.SUPPRESS)
    _motion_flags(p)
    p.add_argument("--solver", choices=list(SOLVERS), default="analytic",
                   help="which solver runs the case (default analytic)")
    _model_flags(p)
    p.add_argument("--n-modes", type=int, default=None,
                   help="analytic modes per state (default 5; --solver analytic only)")
    _check_flags(p, "--solver analytic only", "--solver opensees only")
    p.add_argument("-o", "--csv", default=None, metavar="FILE.csv",
                   help="write the time histories to this CSV file")
    p.set_defaults(func=cmd_case)


def _model_flags(p) -> None:
    """--switching and --shear-keys: what the model of one case holds, for either solver."""
    p.add_argument("--switching", choices=SWITCHING, default="full",
                   help="how the horizontal bearing follows the vertical contact: full "
                   "(default; decoupled while separated), paper (decoupled from the first "
                   "separation on) or none (the linear model)")
    p.add_argument("--shear-keys", action="store_true", help="model the shear-key collisions")


def _motion_flags(p) -> None:
    """The motion of one case: a harmonic (--period), an AT2 pair or a table (`case_motion`)."""
    p.add_argument("--period", type=float, default=None, help="harmonic excitation period T [s]")
    p.add_argument("--record", default=None, metavar="H.AT2",
                   help="a PEER NGA AT2 file: the horizontal (transverse) component")
    p.add_argument("--vertical", default=None, metavar="V.AT2",
                   help="its vertical component (with --record)")
    p.add_argument("--table", default=None, metavar="FILE.csv",
                   help="a table of time [s], horizontal and optional vertical acceleration")
    p.add_argument("--units", default="m/s2", choices=sorted(UNITS),
                   help="the table's acceleration unit (default m/s2)")
    p.add_argument("--pga", type=_acceleration, default=None,
                   help="scale the record so its horizontal peak is PGA: 0.5g, 320 gal, "
                   "3.2 m/s2 (a bare number is m/s2)")
    p.add_argument("--sa", type=_spectral, default=None, metavar="SA@PERIOD",
                   help="scale the record (both components by one factor) so its 5 %%-damped "
                   "spectral acceleration is SA at PERIOD: 0.8g@T1h (the bridge's first "
                   "horizontal period), 0.8g@T1v (the vertical component at the first "
                   "vertical period) or 0.8g@0.4s")
    p.add_argument("--vertical-delay", type=float, default=0.0,
                   help="the vertical component starts this much later [s]")
    p.add_argument("--t-end", type=float, default=None,
                   help="end of the analysis [s] (a record: zeros after it ends)")
    p.add_argument("--amplitude", type=_acceleration, default=None,
                   help=f"horizontal amplitude of the harmonic: 0.52g, 5.1 m/s2 (a bare "
                   f"number is m/s2; default {HARMONIC_AMPLITUDE:g} m/s2; with --period only)")
    p.add_argument("--vh", default=None, help="V/H ratio of the harmonic, or 'dynamic' for "
                   "the paper's Eq 29 (default 0.65; with --period only)")


def _add_modes(sub) -> None:
    p = sub.add_parser("modes", help="both solvers' natural periods in every contact state "
                       "and their static reactions, for a bridge of any number of spans "
                       "(reports/<bridge>/modes.md; docs/multispan.md)")
    _bridge_flags(p, argparse.SUPPRESS)
    p.add_argument("-n", "--modes", type=int, default=5,
                   help="modes per direction and state that a uniform motion excites "
                   "(default 5)")
    p.add_argument("-o", "--out", default=None,
                   help="where to write modes.md, its CSVs and modes.json (default "
                   "reports/<bridge name>/)")
    p.set_defaults(func=cmd_modes)


def cmd_modes(args) -> int:
    from pathlib import Path

    from compare.render.modes_page import verdict, write
    from compare.run.paths import REPORTS
    from compare.verify.modal import analyse
    if args.modes < 1:
        raise ValueError(f"--modes must be an integer >= 1, got {args.modes}")
    bridge = _bridge(args)
    out = _writable_folder(args.out, "--out") if args.out else REPORTS / bridge.variant
    result = analyse(bridge, args.modes)
    page = write(result, Path(out), "python -m compare modes" + _flags_text(args))
    print(verdict(result).replace("**", ""))
    print(f"wrote {page}")
    return 0 if result.passed else 1


def _add_external(sub) -> None:
    p = sub.add_parser("external", help="your own finite-element results (a CSV of time and "
                       "named columns) against a workbench solver on the same bridge and "
                       "motion, with the Table 1 metrics and an overlay")
    p.add_argument("results", metavar="RESULTS.csv",
                   help="a CSV with a time column [s] and columns named as the workbench's "
                   "(girder_y, contact_force, ...; docs/inputs.md) or mapped with --column")
    _bridge_flags(p, argparse.SUPPRESS)
    _motion_flags(p)
    p.add_argument("--column", action="append", default=[], metavar="OURS=THEIRS",
                   help="read our column OURS from the file's column THEIRS (repeatable)")
    p.add_argument("--unit", action="append", default=[], metavar="OURS=UNIT",
                   help="the unit the file gives OURS in: mm, cm, m, in, ft; N, kN, MN, kip; "
                   "N*m, kN*m, MN*m, kip*ft (repeatable; SI where not said)")
    p.add_argument("--time", default="time", help="the file's time column [s] (default time)")
    p.add_argument("--solver", choices=list(SOLVERS), default="analytic",
                   help="the workbench solver to compare with (default analytic)")
    _model_flags(p)
    p.add_argument("-o", "--out", default=None,
                   help="where to write external.md, .csv and .png (default reports/"
                   "external_<file stem>/)")
    p.set_defaults(func=cmd_external)


def _pairs(items: list[str], flag: str) -> dict[str, str]:
    """--flag A=B options as a dict, each refused with the flag named if it is not A=B."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise ValueError(f"{flag} {item!r}: give it as NAME=VALUE")
        out[key.strip()] = value.strip()
    return out


def cmd_external(args) -> int:
    from pathlib import Path

    from bridge import Response
    from compare.render.external_page import write
    from compare.run import solvers
    from compare.run.paths import REPORTS
    from compare.verify.external import compare, failures
    given = Response.from_csv(args.results, columns=_pairs(args.column, "--column") or None,
                              units=_pairs(args.unit, "--unit"), time=args.time)
    bridge = _bridge(args)
    motion = case_motion(args, bridge)
    reference = solvers.get(args.solver).solve(bridge, motion, switching=args.switching,
                                               shear_keys=args.shear_keys)
    result = compare(given, reference)
    out = (_writable_folder(args.out, "--out") if args.out
           else REPORTS / f"external_{Path(args.results).stem}")
    described = motion.describe()
    what = f"bridge {bridge.variant}, " + ", ".join(
        f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in described.items()
        if isinstance(v, (str, int, float)) and k != "sha256")
    page = write(result, given, reference, out, what, motion)
    print(result.rows.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    print(f"wrote {page}")
    failed = failures(result)
    for line in failed:
        print(f"FAIL: {line}")
    if not failed:
        print(f"PASS: {len(result.rows)} quantities exact or acceptable")
    return 1 if failed else 0


def _add_export(sub) -> None:
    p = sub.add_parser("export", help="write the standalone OpenSeesPy script of one case "
                       "(fem.export_script), which needs only openseespy and numpy")
    _bridge_flags(p, argparse.SUPPRESS)
    _motion_flags(p)
    p.add_argument("-o", "--out", required=True, metavar="SCRIPT.py",
                   help="the script to write")
    _model_flags(p)
    p.set_defaults(func=cmd_export)


def cmd_export(args) -> int:
    import fem
    target = _writable_file(args.out, "--out")
    if target.suffix != ".py":
        raise ValueError(f"--out {args.out}: the script's name must end in .py")
    bridge = _bridge(args)
    script = fem.export_script(bridge, case_motion(args, bridge), target,
                               switching=args.switching, shear_keys=args.shear_keys)
    print(f"wrote {script}: 'python {script.name} [OUT.csv]' writes its histories to OUT.csv "
          f"(default {script.with_suffix('.csv').name} in the folder it runs in)")
    return 0


def _add_records(sub) -> None:
    p = sub.add_parser("records", help="every record of a folder (AT2 pairs, CSV tables) "
                       "through both solvers: one row per record, a Markdown page and a CSV")
    _bridge_flags(p, argparse.SUPPRESS)
    p.add_argument("folder", help="the folder of records (e.g. bridge/data)")
    p.add_argument("--units", default="m/s2", choices=sorted(UNITS),
                   help="the acceleration unit of the folder's tables (AT2 files are in g)")
    p.add_argument("--pga", type=_acceleration, default=None,
                   help="scale every record so its horizontal peak is PGA: 0.5g, 320 gal, "
                   "3.2 m/s2 (a bare number is m/s2)")
    p.add_argument("-o", "--out", default=None, metavar="DIR",
                   help="where to write (default reports/records_<folder>/ for the baseline, "
                   "reports/<bridge>/records_<folder>/ otherwise)")
    p.add_argument("--no-cache", action="store_true", help="recompute every case")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="the response cache folder (default reports/.cache/responses)")
    _check_flags(p, "every record", "every record; default: not checked")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_records)


def _add_fragility(sub) -> None:
    p = sub.add_parser("fragility", help="fragility functions of the bridge over a suite of "
                       "records (multiple stripes, cloud, IDA), verified by OpenSees on a "
                       "subset: reports/fragility_<suite>/")
    p.add_argument("suite", nargs="?", default=None,
                   help="'synthetic' (the shipped synthetic near-fault suite) or a folder of "
                   "records as `records` reads them (default: the study file's, else "
                   "synthetic)")
    p.add_argument("--study", default=None, metavar="FILE.toml",
                   help="the study file: measure, levels, methods, limit states, checks "
                   "(docs/fragility.md)")
    p.add_argument("--fe-checks", type=int, default=None, metavar="N",
                   help="runs rerun in OpenSees (default: the study's, 8)")
    p.add_argument("-o", "--out", default=None, metavar="DIR",
                   help="where to write (default reports/fragility_<suite>/ for the baseline, "
                   "reports/<bridge>/fragility_<suite>/ otherwise)")
    _check_flags(p, "every run", "the checked runs; default: not checked")
    _runner_flags(p)
    p.set_defaults(func=cmd_fragility)


def _add_envelope(sub) -> None:
    p = sub.add_parser("envelope", help="where the reduced model holds: its error against "
                       "OpenSees with the physics it leaves out (P-Delta, shear deformation, "
                       "fibre piers) over the intensity and V/H, of a harmonic motion or a "
                       "record: reports/envelope_T<period>/ or envelope_record_<name>/")
    p.add_argument("spec", nargs="?", default=None, metavar="SPEC",
                   help="a TOML spec of the map (examples/envelope.toml: bridge, period or "
                   "record and vertical, vh, pga, t_end, rounds, parameter and values, a "
                   "[parameters] table, each mapped in turn, or a [grid] of two or more); "
                   "the flags below replace its entries")
    p.add_argument("--period", type=float, default=None, metavar="T",
                   help="the harmonic excitation's period [s] (default 0.2, Table 1's)")
    p.add_argument("--record", default=None, metavar="FILE.AT2",
                   help="a record's horizontal AT2 file as the motion instead of a harmonic "
                   "one: scaled to each intensity's PGA (reports/envelope_record_<name>/)")
    p.add_argument("--vertical", default=None, metavar="FILE.AT2",
                   help="the record's vertical AT2 file, scaled to V/H times the "
                   "horizontal PGA (needed for a V/H above 0)")
    p.add_argument("--vh", type=float, nargs="+", default=None, metavar="V",
                   help="the V/H values mapped (default 0.65)")
    p.add_argument("--t-end", type=float, default=None, metavar="S",
                   help="end of each run [s] (default 1.5: the shaking's first 1.5 s)")
    p.add_argument("--pga", type=float, nargs="+", default=None, metavar="G",
                   help="the first intensities, horizontal PGA [g] (default 0.05 0.1 0.2 "
                   "0.4 0.8)")
    p.add_argument("--rounds", type=int, default=None, metavar="N",
                   help="rounds of refinement along each line where an error crosses 2, 5 or "
                   "10 %% (default 2)")
    p.add_argument("--parameter", default=None, metavar="NAME",
                   help="a bridge parameter mapped as well (pier_height, pier_steel_ratio, "
                   "...; with --values)")
    p.add_argument("--values", type=float, nargs="+", default=None, metavar="X",
                   help="the parameter's values, in the bridge file's units (SI)")
    p.add_argument("-o", "--out", default=None, metavar="DIR",
                   help="where to write (default reports/envelope_T<period>/ for the "
                   "baseline, reports/<bridge>/envelope_T<period>/ otherwise; "
                   "envelope_T<period>_<parameter>/ for a map over a parameter, one such "
                   "folder inside DIR for each of a spec's several parameters or each map "
                   "of its grid)")
    _runner_flags(p)
    p.set_defaults(func=cmd_envelope)


def cmd_envelope(args) -> int:
    from dataclasses import replace
    from pathlib import Path

    from bridge.files import read
    from compare import envelope
    from compare.envelope import page
    from compare.envelope.spec import Spec
    from compare.run.paths import default_folder
    from compare.envelope.analysis import Record
    spec = Spec.from_toml(args.spec) if args.spec else Spec()
    if args.period is not None and args.record:
        raise ValueError("envelope: give --period or --record, not both")
    if args.period is not None:
        spec = replace(spec, record=None, vertical=None)
    if args.record or args.vertical:
        try:
            spec = replace(spec, record=Path(args.record) if args.record else spec.record,
                           vertical=Path(args.vertical) if args.vertical else None)
        except ValueError as err:
            raise ValueError(f"envelope --record/--vertical: {err}") from None
    given = {"period": args.period, "t_end": args.t_end, "rounds": args.rounds,
             "vh": tuple(args.vh) if args.vh else None,
             "pga": tuple(args.pga) if args.pga else None}
    for key, value in given.items():
        if value is not None:
            try:
                spec = replace(spec, **{key: value})
            except ValueError as err:
                raise ValueError(f"envelope --{key.replace('_', '-')}: {err}") from None
    if args.parameter or args.values:
        try:
            spec = replace(spec, parameter=args.parameter,
                           values=tuple(args.values or ()), parameters=(), grid=())
        except ValueError as err:
            raise ValueError(f"envelope --parameter/--values: {err}") from None
    bridge = (_bridge(args) if (args.bridge or args.variant or not spec.bridge)
              else read(spec.bridge).bridge)
    axes = spec.axes()
    root = _writable_folder(args.out, "--out") if args.out else None
    executor, cache = _executor(args), _cache(args)
    for parameter, values, across in axes:
        # a map over a parameter beside the bridge's own map, not in its place; on a grid
        # one such map at each combination of the other parameters' values, which its
        # name says
        held = "_".join(f"{name}_{value:g}" for name, value in across)
        name = spec.motion_name + (f"_{parameter}" if parameter else "") + (
            f"_at_{held}" if across else "")
        out = (default_folder(Path(name), bridge, "envelope") if root is None
               else root if len(axes) == 1 else root / f"envelope_{name}")
        record = Record(spec.record, spec.vertical) if spec.record else None
        base = bridge.replace(**dict(across)) if across else bridge
        env = envelope.run(base, spec.period, spec.vh, spec.t_end, spec.rounds, spec.pga,
                           executor=executor, cache=cache, progress=not args.quiet,
                           parameter=parameter, values=values, record=record, across=across)
        paths = page.write(env, out)
        for line in page.first_past(env, 5.0):
            print(line)
        print(f"wrote {paths['md']}")
    return 0


def _add_cache(sub) -> None:
    p = sub.add_parser("cache", help="how many results the cache holds (reports/.cache), or "
                       "--clear to remove them; entries are keyed by the case, the solver's "
                       "source and its libraries' versions, so a stale one is never read")
    p.add_argument("--clear", action="store_true", help="remove every cache entry")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="the cache folder (default reports/.cache)")
    p.set_defaults(func=cmd_cache)


def _check_flags(p, analytic: str, opensees: str) -> None:
    """--no-modal-check and --fe-check, the solvers' own checks, with where each applies."""
    p.add_argument("--no-modal-check", action="store_true",
                   help="skip the analytic solver's check of its vertical modes against twice "
                   f"as many (modal_check=False; {analytic})")
    p.add_argument("--fe-check", action="store_true",
                   help="test OpenSees against half its step and twice its mesh "
                   f"(discretisation_check=True, about five runs each; {opensees})")


def _add_audit(sub) -> None:
    from compare.audit.fit import Budget
    p = sub.add_parser("audit", help="fit the paper's unknown parameters to groups of its "
                       "reported numbers and show which groups contradict each other "
                       "(reports/audit.md), or your own targets with --targets FILE.toml")
    p.add_argument("--targets", default=None, metavar="FILE.toml",
                   help="your own targets (docs/inputs.md, 'Targets for the audit'); writes "
                   "reports/audit_<stem>/")
    defaults = Budget()
    p.add_argument("--starts", type=int, default=defaults.starts,
                   help=f"differential-evolution starts per fit (default {defaults.starts})")
    p.add_argument("--popsize", type=int, default=defaults.popsize,
                   help=f"members per free parameter (default {defaults.popsize})")
    p.add_argument("--maxiter", type=int, default=defaults.maxiter,
                   help=f"generations per start (default {defaults.maxiter})")
    p.add_argument("--rounds", type=int, default=defaults.rounds,
                   help="rounds of starts, the generations doubled each round, while fewer "
                   f"than two starts reach the best optimum (default {defaults.rounds})")
    p.add_argument("--tolerance", type=float, default=100.0 * defaults.tolerance,
                   metavar="PCT", help="the targets' precision [%%]: each fit goes on until "
                   "every target is met within it or no step improves it, and says which "
                   f"(default {100.0 * defaults.tolerance:g})")
    p.add_argument("--refine-steps", type=int, default=defaults.refine_steps, metavar="N",
                   help="local steps after each start's evolution (default "
                   f"{defaults.refine_steps}; 0: none)")
    p.add_argument("--no-pairs", action="store_true",
                   help="skip the joint fits of the conflict matrix")
    p.add_argument("--no-alternatives", action="store_true",
                   help="fit the targets' options as given only, not also the paper's "
                   "switching policy and the bearing dashpot")
    _runner_flags(p)
    _out_flag(p, "reports/, or reports/audit_<stem>/ with --targets")
    p.set_defaults(func=cmd_audit)


def _runner_flags(p, opensees=False) -> None:
    _bridge_flags(p, argparse.SUPPRESS)
    if opensees:
        p.add_argument("--opensees", action="store_true",
                       help="spot-check a few points of each study with OpenSees")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on the Dask scheduler at ADDRESS (tcp://host:8786; needs the "
                   "[dask] extra) instead of a local process pool on all cores")
    p.add_argument("--no-cache", action="store_true",
                   help="recompute every case (default: reuse reports/.cache)")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="the cache folder (default reports/.cache)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")


def _out_flag(p, default: str) -> None:
    p.add_argument("-o", "--out", default=None, metavar="DIR",
                   help=f"where to write (default {default})")


def _add_runners(sub) -> None:
    from compare.studies import NAMES as STUDIES
    p = sub.add_parser("study", help="run named studies of the paper's figures, writing their "
                       "PNG and CSV to reports/ and their claims to reports/studies_NAMES.md "
                       f"({', '.join(STUDIES)})")
    p.add_argument("names", nargs="+", choices=list(STUDIES), metavar="NAME",
                   help=f"one or more of: {', '.join(STUDIES)}")
    _runner_flags(p, opensees=True)
    _out_flag(p, "reports/, or reports/<bridge>/ with --bridge")
    p.set_defaults(func=cmd_study)

    p = sub.add_parser("figures", help="run every study (Figs 5-15) and write reports/studies.md "
                       "(what `make figures` runs)")
    _runner_flags(p, opensees=True)
    _out_flag(p, "reports/, or reports/<bridge>/ with --bridge")
    p.set_defaults(func=cmd_study)

    p = sub.add_parser("sweep", help="run your own sweep from a TOML file ([motion], [bridge], "
                       "[options] tables of value lists) into one CSV row per case")
    p.add_argument("file", help="the sweep's TOML file (docs/inputs.md, 'Sweeps')")
    p.add_argument("-o", "--out", default=None,
                   help="CSV to write (default reports/sweep_NAME.csv)")
    p.add_argument("--plot", nargs="+", metavar="KEY=COLUMN", default=None,
                   help="draw the sweep beside its CSV (a PNG of the same name): x=COLUMN "
                   "y=COLUMN [hue=COLUMN], e.g. x=period y=girder_y_m hue=span; overrides "
                   "the file's [plot] table")
    _runner_flags(p)
    p.set_defaults(func=cmd_sweep)


def _version() -> str:
    """The installed project's version (pyproject.toml)."""
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("bridge-switching-workbench")
    except PackageNotFoundError:
        return "(not installed)"


def build_parser() -> argparse.ArgumentParser:
    """The command line: verify, case, export, external, modes, records, study, figures, sweep,
    audit, fragility, cache."""
    parser = argparse.ArgumentParser(
        prog="python -m compare",
        description="Verification workbench: the state-switching analytic bridge model vs OpenSees.")
    parser.add_argument("--version", action="version",
                        version=f"%(prog)s {_version()}")
    _bridge_flags(parser, None)
    sub = parser.add_subparsers(dest="command", required=True)
    _add_verify(sub)
    _add_case(sub)
    _add_export(sub)
    _add_external(sub)
    _add_modes(sub)
    _add_records(sub)
    _add_runners(sub)
    _add_audit(sub)
    _add_fragility(sub)
    _add_envelope(sub)
    _add_cache(sub)
    return parser


def _what_is_kept(args) -> str:
    """What an interrupted command keeps: each case is cached as it finishes, where the
    command caches at all."""
    if not hasattr(args, "no_cache"):
        return ""
    if args.no_cache:
        return " (--no-cache: a rerun computes every case again)"
    return ": the cases that finished are in the cache, and a rerun computes only the rest"


def quiet_exit() -> None:
    """Let nothing print after the command's last line: OpenSees' library says "Process 0
    Terminating" on stderr from its own clean-up at process exit, after the verdict a user
    reads last. Python's output is flushed, then stderr points at nothing for that
    clean-up alone."""
    import os
    sys.stdout.flush()
    sys.stderr.flush()
    if "openseespy.opensees" in sys.modules:
        import atexit
        atexit.register(lambda: os.dup2(os.open(os.devnull, os.O_WRONLY), 2))


def main(argv=None) -> int:
    global _ARGS
    args = _ARGS = build_parser().parse_args(argv)
    if getattr(args, "variant", None) == "baseline":
        args.variant = None                 # the shipped bridge itself, by its own name
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"interrupted{_what_is_kept(args)}", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (`... | head`): what it wanted it has; say nothing more, and
        # point stdout at nothing so that the interpreter's last flush cannot fail again
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (ValueError, TypeError, OSError, RuntimeError) as err:
        # a bad input, a missing file, a failed sweep case or a missing optional extra:
        # one line that says which, no traceback
        print(f"error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
