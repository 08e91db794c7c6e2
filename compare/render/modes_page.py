"""The page of a bridge's modal verification (`compare.verify.modal`): both solvers' periods
per direction and contact state, and their static reactions, as Markdown, CSV and JSON."""
from __future__ import annotations

import json
from pathlib import Path

from compare.render.report import json_default, markdown_table, parameter_table
from compare.verify.modal import MESH_ERROR_FACTOR, ROUND_OFF_PCT, SAME_MODE_MAC, ModalResult

PERIOD_COLUMNS = {"mode": ("mode", 0), "period_analytic_s": ("analytic T [s]", 5),
                  "opensees_mode": ("OpenSees mode", 0), "mac": ("MAC", 4),
                  "period_opensees_s": ("OpenSees T [s]", 5),
                  "difference_pct": ("diff. [%]", 5),
                  "mesh_change_pct": ("OpenSees on twice the elements, change [%]", 5),
                  "within_mesh_error": ("the mesh's error", 0)}
STATIC_COLUMNS = {"support": ("support", 0), "force_analytic_MN": ("analytic [MN]", 4),
                  "force_opensees_MN": ("OpenSees [MN]", 4), "difference_pct": ("diff. [%]", 6)}


def _state_words(state: str, heading: bool = False) -> str:
    if state == "contact":
        return "every bearing in contact"
    if state == "separated":
        return "every bearing open" + (" (the girder lifted off, decoupled horizontally)"
                                       if heading else "")
    return f"the bearing of pier {state.split()[1]} open" + (", the others in contact"
                                                              if heading else "")


def verdict(result: ModalResult) -> str:
    """The page's first sentence, from the run's numbers."""
    worst = result.periods.loc[result.periods.difference_pct.abs().idxmax()]
    where = (f"{worst.direction} mode {worst['mode']} with {_state_words(worst.state)}")
    statics = float(result.statics.difference_pct.abs().max())
    head = "PASS" if result.passed else "FAIL"
    outside = result.outside
    exact = len(result.periods) - len(result.opensees_only)
    periods = (f"every exact mode of the {exact} has its OpenSees partner by shape, and "
               "every difference of their periods is OpenSees' own mesh error"
               if outside.empty else
               f"{len(outside)} of the {exact} exact modes have no OpenSees partner by shape "
               "or differ from it by more than OpenSees' own mesh error (" + "; ".join(
                   f"{r.direction} mode {r.mode}, {_state_words(r.state)}: "
                   + ("no OpenSees mode of its shape (best MAC "
                      f"{r.mac:.2f})" if r.pairing == "analytic only" else
                      f"{r.difference_pct:+.3g} % against a change of "
                      f"{r.mesh_change_pct:+.3g} %")
                   for r in outside.itertuples()) + ")")
    only = result.opensees_only
    extra = ("" if only.empty else
             f"; OpenSees also lists {len(only)} mode{'s' if len(only) > 1 else ''} whose "
             "shape matches no exact mode a uniform motion excites (" + "; ".join(
                 f"{r.direction}, {_state_words(r.state)}: its mode {r.opensees_mode}, "
                 f"T = {r.period_opensees_s:.4g} s" for r in only.itertuples())
             + "), listed as such and not compared")
    return (f"**{head}**: {periods}; the largest, {result.worst_period_pct:.2g} %, is the "
            f"{where}{extra}; the static bearing forces and abutment reactions agree to "
            f"{statics:.2g} %." + tension_warning(result))


def tension_warning(result: ModalResult) -> str:
    """A sentence where a compression-only bearing is in tension at rest, else nothing."""
    tensile = result.tensile_bearings
    if tensile.empty:
        return ""
    which = ", ".join(f"{r.support} ({r.force_analytic_N / 1e6:.4g} MN)"
                      for r in tensile.itertuples())
    return (f" **Warning**: the compression-only bearing(s) at {which} would carry tension "
            "at rest, which they cannot: the states \"every bearing in contact\" here describe "
            "no state this bridge can rest in, and both solvers refuse its runs (change the "
            "spans or piers, or take bilateral bearings with switching='none').")


def write(result: ModalResult, out: Path, command: str) -> Path:
    """modes.md, modes_periods.csv, modes_statics.csv and modes.json in `out`; returns the
    page's path."""
    out.mkdir(parents=True, exist_ok=True)
    bridge = result.bridge
    result.periods.to_csv(out / "modes_periods.csv", index=False, float_format="%.10g")
    statics = result.statics.assign(force_analytic_MN=result.statics.force_analytic_N / 1e6,
                                    force_opensees_MN=result.statics.force_opensees_N / 1e6)
    result.statics.to_csv(out / "modes_statics.csv", index=False, float_format="%.10g")
    spans = " + ".join(f"{s:g}" for s in bridge.spans)
    carried = result.carried
    lines = [f"# Modes of `{bridge.variant}`: {bridge.n_spans} spans ({spans} m)", "",
             verdict(result), "",
             f"Generated by `{command}`. The exact periods are the analytic model's "
             "(`analytic.periods`: the exact dynamic stiffness of the continuous girder and the "
             "Wittrick-Williams count, docs/multispan.md); OpenSees' are its model's eigenvalues "
             "(`fem.periods`, the default mesh). Each lists the modes a uniform ground "
             "motion excites, longest first; each exact mode is compared with the OpenSees "
             "mode of the same shape on OpenSees' nodes (the modal assurance criterion *MAC* "
             f"at least {SAME_MODE_MAC:g}, the largest first), whatever its place in "
             "OpenSees' list, and a mode only one solver has is listed as such. "
             "*OpenSees on twice the elements* is how much "
             "its period changes when its elements are doubled (the mode of the same "
             "shape there); *the mesh's error* says whether "
             "the difference from the exact period is that discretisation error (at most "
             f"{MESH_ERROR_FACTOR:.2g} times the change, the finer mesh the closer, or "
             f"below {ROUND_OFF_PCT:g} %).", ""]
    for (direction, state), rows in result.periods.groupby(["direction", "state"], sort=False):
        lines += [f"## {direction.capitalize()}, {_state_words(state, heading=True)}", "",
                  markdown_table(rows, PERIOD_COLUMNS), ""]
    lines += ["## Static reactions under gravity", "",
              "Every bearing in contact. The reactions sum to the girder's weight "
              f"({result.weight_N / 1e6:.4f} MN) to {abs(carried['force_analytic_N']):.1g} "
              f"(analytic) and {abs(carried['force_opensees_N']):.1g} (OpenSees), relative.",
              "",
              markdown_table(statics, STATIC_COLUMNS), "",
              "## Parameters", "", parameter_table(bridge), ""]
    page = out / "modes.md"
    page.write_text("\n".join(lines))
    summary = {"pass": result.passed, "worst_period_pct": result.worst_period_pct,
               "carried": carried, "bridge": bridge.to_dict(),
               "periods": result.periods.to_dict("records"),
               "statics": result.statics.to_dict("records")}
    (out / "modes.json").write_text(json.dumps(summary, indent=1, default=json_default))
    return page
