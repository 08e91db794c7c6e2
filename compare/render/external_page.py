"""The page of a user's own results against a workbench solver
(`compare.verify.external`): a Markdown table, its CSV and an overlay of the histories."""
from __future__ import annotations

import math
from pathlib import Path

from bridge import Response
from bridge.results import DIMENSIONS
from compare.verify import gates
from compare.verify.external import REPORT_UNITS, ExternalResult, failures

from . import plots

LABELS = {"girder_y": "girder horizontal\nat x = 0 [mm]",
          "pier_top_y": "pier-top\nhorizontal [mm]", "bearing_y": "bearing\ndeformation [mm]",
          "girder_z": "girder vertical [mm]", "pier_top_z": "pier-top vertical [mm]",
          "contact_force": "contact force\nN [MN]", "pier_base_moment": "pier-base\nmoment [MN m]",
          "shear_key_force": "shear-key\nforce [MN]",
          "bearing_force_y": "bearing horizontal\nforce [MN]"}
#: the overlay's scale from SI by report unit (the comparison's own)
SCALES = dict(REPORT_UNITS.values())


def _label(quantity: str, support: int | None) -> str:
    """The overlay label of a quantity, on a layout whose columns name their support
    (`support` not None) with that support."""
    label = LABELS[quantity]
    if support is None:
        return label
    return (label.replace("\n", f" {support}\n", 1) if "\n" in label
            else f"{label}, support {support}")


def _columns(given: Response) -> dict[str, tuple[str, int]]:
    """(quantity, support) of every pier column of `given` a row may name, from its
    layout rather than read back out of the names."""
    return {given.column(q, j): (q, j) for q in DIMENSIONS for j in given.piers}


def _separations(result: ExternalResult) -> str:
    if result.separations is None:
        return "The file gives no contact force, so its separations are not compared."
    mine, theirs = result.separations
    end = result.end
    if result.horizon >= end - 1e-9:
        return (f"Separations: {mine} in the file, {theirs} from {result.reference_solver}; "
                f"every separation and re-contact matches one to one within an output step "
                f"to the end ({end:g} s).")
    return (f"Separations: {mine} in the file, {theirs} from {result.reference_solver}; "
            f"they match one to one within an output step up to t = {result.horizon:.4g} s, "
            "where the two part (a bouncing girder's landings are chaotic: peaks after "
            "that time compare two different bounce sequences).")


def _verdict_line(result: ExternalResult) -> str:
    """PASS or FAIL and why, from the rows' verdicts (`external.failures`)."""
    failed = failures(result)
    if failed:
        return "**FAIL**: " + "; ".join(failed) + "."
    return (f"**PASS**: every quantity is exact or acceptable ({gates.EXACT_PCT:g} %, "
            f"{gates.ACCEPTABLE_PCT:g} %) on its signed peak difference (the largest and the "
            "smallest values apart) and on its history error up to the agreement horizon.")


def write(result: ExternalResult, given: Response, reference: Response, out: Path,
          what: str, motion=None) -> Path:
    """Write external.md, external.csv and external.png into `out`; `what` says which
    bridge and motion (one line), `motion` (the `GroundMotion`) is drawn above the
    overlay. Returns the page's path."""
    out.mkdir(parents=True, exist_ok=True)
    rows = result.rows
    rows.to_csv(out / "external.csv", index=False, float_format="%.6g")
    named = _columns(given)
    shown = [(c, u, *named[c]) for c, u in zip(rows.quantity[:4], rows.unit[:4])]
    # the paper's layout names its one pier's columns by their quantity alone
    numbered = given.layout.suffixed
    plots.overlay([reference, given], out / "external.png",
                  f"{given.meta['source']} vs {result.reference_solver}",
                  rows=[(c, SCALES[u], _label(q, j if numbered else None))
                        for c, u, q, j in shown],
                  labels=[result.reference_solver, "your results"], motion=motion,
                  state=given.column("state", shown[0][3] if shown else given.piers[0]))
    ref = f"peak_{result.reference_solver}"
    lines = [f"# Your results against {result.reference_solver}", "",
             f"{given.meta['source']}: {what}; compared on the file's {len(given.time)} output "
             f"times up to {result.end:g} s.", "",
             _verdict_line(result), "",
             f"| quantity | unit | peak, yours | peak, {result.reference_solver} | difference "
             "[%] | history error to the horizon [%] | Sprague-Geers M / P / C | verdict |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows.itertuples(index=False):
        row = r._asdict()
        lines.append(f"| {row['quantity']} | {row['unit']} | {row['peak_given']:.4g} | "
                     f"{row[ref]:.4g} | {row['peak_difference_pct']:+.3g} | "
                     f"{row['history_error_pct']:.3g} | {row['sg_magnitude']:+.3g} / "
                     f"{row['sg_phase']:.3g} / {row['sg_combined']:.3g} | {row['verdict']} |")
    worst = rows.loc[rows.peak_difference_pct.abs().idxmax()] if len(rows) else None
    lines += [""]
    if worst is not None and math.isfinite(worst.peak_difference_pct):
        lines.append(f"The largest peak difference is {worst.peak_difference_pct:+.3g} % "
                     f"({worst.quantity}); the largest history error "
                     f"{rows.history_error_pct.max():.3g} % of the peak.")
    if result.zero:
        lines.append(f"Zero throughout in both, not compared: {', '.join(result.zero)}.")
    lines += ["", _separations(result), "",
              "Peaks are those of the samples on both sides (the solver's located peaks "
              "would count your output step as a model difference).", "",
              "![overlay](external.png)", ""]
    page = out / "external.md"
    page.write_text("\n".join(lines))
    return page
