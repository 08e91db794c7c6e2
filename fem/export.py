"""A standalone OpenSeesPy script of the generated model and analysis (`fem.export_script`).

The model, gravity and ground-motion commands are recorded while they run, exactly as
`fem.solve` issues them, and written out as plain `ops.` calls; the event-driven stepping
(`fem.stepping`) is copied in from its source. The script needs only numpy and openseespy,
runs the same analysis, prints the peaks and writes the histories to a CSV file, so a user
can inspect and change the model without this project.
"""
from __future__ import annotations

import inspect
from contextlib import contextmanager
from pathlib import Path

import openseespy.opensees as ops

from bridge import contract, events, peaks
from bridge.columns import Layout
from bridge.contract import check_problem
from bridge.results import AT_ABUTMENT

from . import eigen, excitation, model as model_module, section, solver, stepping
from .model import apply_gravity, build

LONG_ARGUMENT_LISTS = 50


class _Recorder:
    """Forwards every `ops.<command>(...)` to openseespy and keeps it as a line of Python."""

    def __init__(self):
        self.lines: list[str] = []
        self._arrays = 0

    def __getattr__(self, name):
        command = getattr(ops, name)

        def call(*args):
            if len(args) > LONG_ARGUMENT_LISTS and "-values" in args:   # a time series
                split = args.index("-values") + 1
                self._arrays += 1
                var = f"_values_{self._arrays}"
                self.lines.append(f"{var} = {list(args[split:])!r}")
                self.lines.append(f"ops.{name}({', '.join(map(repr, args[:split]))}, *{var})")
            else:
                self.lines.append(f"ops.{name}({', '.join(map(repr, args))})")
            return command(*args)
        return call


@contextmanager
def _recording(recorder: _Recorder):
    modules = (model_module, section, solver, excitation)
    saved = [m.ops for m in modules]
    try:
        for m in modules:
            m.ops = recorder
        yield recorder
    finally:
        for m, original in zip(modules, saved):
            m.ops = original


HEADER = '''"""Standalone OpenSeesPy model of the {spans} girder bridge, written by fem.export_script.

Bridge: {bridge}
Motion: {motion}
Options: {options}

Run it with plain `python {name}` (needs numpy and openseespy). It prints the peaks and
writes the time histories [SI units] to {csv}. The model part below is the exact sequence of
commands the workbench issued; the stepping part is the workbench's event-driven stepper:
between bearing switches the model is linear (Linear -factorOnce), each vertical crossing is
predicted inside its step and the step cut there, and the bearing springs are switched
through ops.updateParameter.
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import openseespy.opensees as ops

ops.logFile("{log}", "-noEcho")
'''


def export_script(bridge, motion, path, **options) -> Path:
    """Write a standalone OpenSeesPy script of `fem.solve(bridge, motion, **options)`.

    The script reproduces `fem.solve`'s histories to round-off and writes them to
    `<path stem>.csv` beside itself, in the columns of a `bridge.Response` of that bridge
    (the paper's two spans unsuffixed, a multi-span bridge's `<quantity>_<j>` per interior
    support and `abutment_<quantity>_<j>` per abutment bearing). Returns the path of the
    script.
    """
    opts = solver.Options.from_keywords(options)
    check_problem(bridge, motion, opts)
    path = Path(path)
    plan = solver.Plan.of(bridge, motion, opts)
    loads = solver.inertia_loads(bridge, opts.mesh)
    recorder = _Recorder()
    with _recording(recorder):
        model = build(bridge, opts.mesh, dashpot=list(plan.dashpots) or 0.0,
                      shear_keys=opts.shear_keys, bearing_kind=opts.bearing,
                      friction=opts.friction, physics=opts.carried)
        apply_gravity(bridge, model)
        recorder.lines.append(
            "STEPPER = Stepper(BRIDGE, MODEL, {!r}, {!r}, {!r}, {!r}, {!r}, "
            "landing_substeps={!r}, landing_window={!r}, vertical_zeta={!r})".format(
                opts.switching, bridge.bearing_damping_ratio if opts.damping == "modal" else None,
                list(plan.dashpots), opts.modal_count, opts.max_halvings, plan.landing_substeps,
                plan.landing_window, contract.vertical_zeta(bridge, opts)))
        recorder.lines.append("STEPPER.apply_modal_damping()")
        recorder.lines.append("static = STEPPER.sample()")
        solver.ground_series(motion, plan.series_grid, loads)
    ops.wipe()
    run = [f"T_OUT = np.array({plan.t_out.tolist()!r})",
           f"run = run_transient(STEPPER, T_OUT, {plan.substeps}, static)"]
    spans, table = _table_lines(bridge)
    return _write(path, spans, bridge, motion, options, _namespaces(bridge, model),
                  recorder.lines, run + table)


def _table_lines(bridge) -> tuple[str, list[str]]:
    """The bridge in the script's header ("two-span", or "3-span (30 + 40 + 30 m)") and
    the script's last lines: each support's peaks printed, and the `names` and `table` of
    its columns (the paper's two spans unsuffixed, a multi-span bridge's `<quantity>_<j>`
    per interior support and `abutment_<quantity>_<j>` per abutment bearing)."""
    if not Layout.of(bridge).suffixed:
        return "two-span", [
            "for name in ('girder_y', 'pier_top_y', 'contact_force', 'pier_base_moment'):",
            "    print(f'peak {name}: {np.max(np.abs(run.columns[name])):.6g}')",
            "print(f'bearing switches: {len(STEPPER.events)}')",
            "names = ['time', *COLUMNS]",
            "table = np.column_stack([T_OUT] + [run.columns[c][:, 0] for c in COLUMNS])"]
    spans = " + ".join(f"{s:g}" for s in bridge.spans)
    return f"{bridge.n_spans}-span ({spans} m)", [
        "K = len(MODEL.supports)",
        "for name in ('girder_y', 'pier_top_y', 'contact_force', 'pier_base_moment'):",
        "    for j in range(K):",
        "        print(f'peak {name}_{j + 1}: {np.max(np.abs(run.columns[name][:, j])):.6g}')",
        "print(f'bearing switches: {len(STEPPER.events)}')",
        "# the bearings under the girder ends follow the piers' "
        "(abutment_<quantity>_<j>, j = 0 and N)",
        "ENDS = [(j, BRIDGE.bearing_supports[j], c) for j in range(K, "
        f"len(MODEL.bearings)) for c in {AT_ABUTMENT!r}]",
        "names = ['time'] + [f'{c}_{j + 1}' for j in range(K) for c in COLUMNS] "
        "+ [f'abutment_{c}_{s}' for _, s, c in ENDS]",
        "table = np.column_stack([T_OUT] + [run.columns[c][:, j] "
        "for j in range(K) for c in COLUMNS] + [run.columns[c][:, j] "
        "for j, _, c in ENDS])"]


def _write(path: Path, spans: str, bridge, motion, options: dict, namespaces: list,
           recorded: list, transient: list) -> Path:
    """The script at `path`: its header (of a `spans` bridge), the workbench's stepping,
    the model's `namespaces`, the `recorded` commands, the `transient` lines (which leave
    `names` and `table`) and the CSV they write."""
    code = [
        HEADER.format(spans=spans, bridge=bridge.to_dict(), motion=motion.describe(),
                      options=options, name=path.name, csv=path.with_suffix(".csv").name,
                      log="/dev/null"),
        *_workbench_sources(), "",
        "# ---- the model, gravity and ground motion, as issued by fem.solve ----",
        *namespaces, "", *recorded, "",
        "# ---- the transient analysis ----", *transient,
        f"np.savetxt(sys.argv[1] if len(sys.argv) > 1 else {path.with_suffix('.csv').name!r}, "
        "table, delimiter=',', header=','.join(names), comments='', fmt='%.17g')",
        "",
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(code))
    return path


def _namespaces(bridge, model) -> list[str]:
    """The lines that give the exported `Stepper` the model's tags and the bridge's
    per-bearing values it reads (`MODEL`, `BRIDGE`: the piers' and, on abutment bearings,
    the abutments'), without this project."""
    def tags(s):
        return (f"SimpleNamespace(girder_node={s.girder_node}, pier_nodes={s.pier_nodes!r}, "
                f"pier_elements={s.pier_elements!r}, bearing={s.bearing}, "
                f"shear_keys={s.shear_keys!r}, parameters={s.parameters!r})")
    piers = ", ".join(
        f"SimpleNamespace(bearing_kz={p.bearing_kz!r}, bearing_kh={p.bearing_kh!r}, "
        f"shear_key_kp={p.shear_key_kp!r}, shear_key_gap={p.shear_key_gap!r})"
        for p in (bridge.pier(j) for j in range(1, bridge.n_spans)))
    ends = [bridge.abutment(end) for end in (0, bridge.n_spans)] if bridge.abutment_bearings else []
    # the supports numbered along the bridge, as `Bridge.pier` and `Bridge.abutment` take them
    return [f"MODEL = SimpleNamespace(node_mass={model.node_mass!r}, "
            f"bearing_kind={model.bearing_kind!r}, nonlinear={model.nonlinear!r}, "
            f"supports=[{', '.join(tags(s) for s in model.supports)}], "
            f"abutments=[{', '.join(tags(s) for s in model.abutments)}])",
            "MODEL.bearings = MODEL.supports + MODEL.abutments",
            f"PIERS = [{piers}]",
            f"ABUTMENTS = {ends!r}          # (K_h, K_z) [N/m] under the left and right girder end",
            "BRIDGE = SimpleNamespace(pier=lambda j: PIERS[j - 1], abutment=lambda support: "
            f"ABUTMENTS[0 if support == 0 else 1], n_spans={bridge.n_spans}, "
            f"bearing_supports={bridge.bearing_supports!r}, "
            f"abutment_bearings={bridge.abutment_bearings!r})"]


def _workbench_sources() -> list[str]:
    """The workbench's own stepping (fem.stepping, fem.eigen's mode table, the located
    peaks) as source, so that the script steps exactly as `fem.solve` does."""
    return [
        "# ---- the workbench's stepping (fem.stepping, fem.eigen's mode table) ----",
        "DOF = " + repr(eigen.DOF), "",
        inspect.getsource(eigen.free_dofs), "",
        inspect.getsource(eigen.eigen_analysis), "",
        inspect.getsource(eigen.mode_table), "",
        inspect.getsource(eigen.damped_modes), "",
        f"EVENT_KINDS = {events.EVENT_KINDS!r}", "",
        inspect.getsource(events.Event), "",
        inspect.getsource(stepping.ConvergenceError), "",
        inspect.getsource(stepping.first_crossing), "",
        inspect.getsource(stepping.Stepper), "",
        f"COLUMNS = {stepping.COLUMNS!r}", "",
        f"STEPPED = {stepping.STEPPED!r}", "",
        inspect.getsource(stepping.Run), "",
        inspect.getsource(stepping.run_transient), "",
        f"CANDIDATE_MARGIN, FLAT = {peaks.CANDIDATE_MARGIN!r}, {peaks.FLAT!r}", "",
        inspect.getsource(peaks.record_setting), "",
        inspect.getsource(peaks.candidate_peaks), "",
    ]
