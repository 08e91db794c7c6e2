"""The page of a fragility study: fragility.md, fragility.csv, fragility.json and figures.

Renders a `compare.fragility.analysis.Result`; every sentence is made from its numbers.
"""
from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from bridge.columns import Layout  # noqa: E402
from compare.fragility import intensity  # noqa: E402
from compare.fragility.limits import DEMANDS  # noqa: E402

METHOD_NAMES = {"stripes": "multiple stripes", "cloud": "cloud", "ida": "IDA"}
SPECTRUM_PERIODS_S = np.geomspace(0.05, 3.0, 50)


def md_table(header: list, rows: list) -> str:
    """A Markdown table; a "|" in a cell is escaped."""
    def line(cells):
        return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"
    return "\n".join([line(header), line(["---"] * len(header)), *map(line, rows)])


def _unit(result) -> str:
    return intensity.MEASURES[result.study.measure][2]


def _im_label(result) -> str:
    return {"pga": "PGA", "pgv": "PGV", "sa_t1h": "Sa(T1h)", "sa_t1v": "Sa(T1v)",
            "pga_v": "PGA_v"}[result.study.measure]


def _fmt(value: float, digits: int = 3) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


def _band(pair) -> str:
    lo, hi = pair
    return "no band" if not (math.isfinite(lo) and math.isfinite(hi)) else \
        f"{_fmt(lo)} to {_fmt(hi)}"


def write(result, folder: Path) -> dict[str, Path]:
    """Write the page and its files into `folder`; returns them by kind."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = {"md": folder / "fragility.md", "csv": folder / "fragility.csv",
             "json": folder / "fragility.json", "curves": folder / "fragility.png",
             "ida": folder / "ida.png", "spectra": folder / "spectra.png"}
    _csv(result, paths["csv"])
    paths["json"].write_text(json.dumps(result.to_json(), indent=2, default=_plain) + "\n")
    plot_curves(result, paths["curves"])
    plot_ida(result, paths["ida"])
    plot_spectra(result, paths["spectra"])
    paths["md"].write_text(markdown(result, paths))
    return paths


def _plain(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(type(value))


def _csv(result, path: Path) -> None:
    """One row per run, SI units named in the columns."""
    frame = result.runs.rename(columns={"level": f"level_{result.study.measure}_si",
                                        "im_pga": "im_pga_m_s2", "im_pgv": "im_pgv_m_s",
                                        "im_sa_t1h": "im_sa_t1h_m_s2",
                                        "im_sa_t1v": "im_sa_t1v_m_s2",
                                        "im_pga_v": "im_pga_v_m_s2"})
    frame.to_csv(path, index=False, float_format="%.6g")


def _sentence(result, ls) -> str:
    """What the multiple-stripe fit says of one limit state, from its numbers."""
    unit, label = _unit(result), _im_label(result)
    stripes = ls.fits["stripes"]
    if not stripes.fitted:
        return f"- **{ls.name}** ({ls.description}): {stripes.error} {unit}."
    text = (f"- **{ls.name}** ({ls.description}): half the records reach it at {label} = "
            f"{_fmt(stripes.median)} {unit} (90 % band {_band(stripes.median_band)} {unit}), "
            f"beta = {_fmt(stripes.beta, 2)}")
    others = {k: v for k, v in ls.fits.items() if k != "stripes" and v.fitted}
    if others:
        medians = [stripes.median] + [v.median for v in others.values()]
        spread = 100.0 * (max(medians) / min(medians) - 1.0)
        text += (f"; the {' and '.join(METHOD_NAMES[k] for k in others)} median"
                 f"{'s' if len(others) > 1 else ''} "
                 f"{', '.join(_fmt(v.median) for v in others.values())} {unit}, "
                 f"{spread:.0f} % apart from the smallest to the largest")
    if ls.exceedances:
        text += (f". {ls.before_horizon} of its {ls.exceedances} exceedances in the stripes "
                 "came before their run's predictability horizon")
    if ls.past_capacity:
        text += (f". **Outside the reduced model's validity**: {ls.past_capacity} of them "
                 "came only after the run's pier had reached its moment capacity (DCR_M = 1), "
                 "where the elastic pier of both solvers no longer describes the bridge (it "
                 "would have yielded); `python -m compare envelope` maps the error against a "
                 "fibre pier")
    return text + "."


def _fit_cell(summary, unit: str) -> str:
    if summary is None:
        return "not run"
    if not summary.fitted:
        return f"{summary.error} {unit}"
    return (f"{_fmt(summary.median)} ({_band(summary.median_band)}), "
            f"beta {_fmt(summary.beta, 2)}" + (f"; *{summary.note}*" if summary.note else ""))


def _check_sentence(result, ls) -> str:
    check = ls.check
    if not check.runs:
        return ""
    unit, names = _unit(result), [r.name for r in result.suite.records]
    text = (f"- **{ls.name}**: OpenSees and the analytic solver agree on exceeded or not in "
            f"{check.agree} of {check.runs} runs")
    if math.isfinite(check.ratio_median):
        text += (f"; OpenSees' demand is {check.ratio_median:.3f} times the analytic one at "
                 f"the median run ({check.ratio_range[0]:.3f} to {check.ratio_range[1]:.3f})")
    wrong = [f"{names[d['record']]} at {_fmt(d['level'])} {unit} ({DEMANDS[ls.demand][0]} "
             f"{_fmt(d['analytic'], 4)} analytic, {_fmt(d['opensees'], 4)} OpenSees: "
             f"{d['why']})" for d in check.disagreements]
    if wrong:
        text += "; they disagree on " + "; ".join(wrong)
    return text + "."


def _spans(bridge) -> str:
    """What a demand is on a bridge of more than two spans, in a sentence ("" for two)."""
    if not Layout.of(bridge).suffixed:
        return ""
    spans = " + ".join(f"{s:g}" for s in bridge.spans)
    return (f" The bridge has {bridge.n_spans} spans ({spans} m) on {bridge.n_spans - 1} "
            "piers: each run's demand is the worst of its interior supports' (every bearing's "
            "separations counted, the largest lift, ratio and bearing deformation), so a limit "
            "state is reached where any bearing, key or pier reaches it.")


def markdown(result, paths: dict[str, Path]) -> str:
    study, suite = result.study, result.suite
    unit, label = _unit(result), _im_label(result)
    analytic = result.runs[result.runs.solver == "analytic"]
    opensees = result.runs[result.runs.solver == "opensees"]
    kind = "synthetic records, made by the workbench from a seed, not recorded motions" \
        if suite.synthetic else "the user's records"
    lines = [f"# Fragility of bridge `{result.bridge.variant}` under the suite "
             f"`{suite.name}`", "",
             f"{len(suite.records)} records ({kind}); intensity measure {label} "
             f"({intensity.MEASURES[study.measure][0]}, {unit}); stripes at "
             f"{', '.join(_fmt(v) for v in result.levels)} {unit}; methods: "
             f"{', '.join(METHOD_NAMES[m] for m in study.methods)}. "
             f"{len(analytic)} analytic runs, {len(opensees)} OpenSees runs. The bridge's "
             f"first periods: T1h = {result.periods['t1h']:.3f} s horizontal, "
             f"T1v = {result.periods['t1v']:.3f} s vertical; vertical damping ratio "
             f"{result.bridge.vertical_damping_ratio:g}." + _spans(result.bridge), ""]
    if result.warnings:
        lines += ["## Warnings", "", *[f"- {w}" for w in result.warnings], ""]
    lines += ["## Fragilities", "", *[_sentence(result, ls) for ls in result.limit_states], ""]
    lines += _validity(result)
    header = ["limit state", "reached when", "threshold from"] + \
        [f"{METHOD_NAMES[m]}: median [{unit}] (90 % band), beta" for m in study.methods]
    rows = [[ls.name, ls.description, ls.source] +
            [_fit_cell(ls.fits.get(m), unit) for m in study.methods]
            for ls in result.limit_states]
    lines += [md_table(header, rows), "", f"![fragility curves]({paths['curves'].name})", ""]
    lines += _check_section(result)
    lines += ["## IDA curves and the suite's spectra", "",
              f"![IDA curves]({paths['ida'].name})", "",
              f"![response spectra]({paths['spectra'].name})", ""]
    if result.refused:
        lines += ["## Runs refused (left out of the fits)", "",
                  md_table(["record", f"level [{unit}]", "solver", "reason"],
                           [[r["record"], _fmt(r["level"]), r["solver"], r["error"]]
                            for r in result.refused]), ""]
    if suite.unused:
        lines += ["## Files not used", "", *[f"- {name}: {why}" for name, why in suite.unused],
                  ""]
    lines += [f"Files: [{paths['csv'].name}]({paths['csv'].name}) (one row per run, SI), "
              f"[{paths['json'].name}]({paths['json'].name}) (the fits).", ""]
    return "\n".join(lines)


def _validity(result) -> list[str]:
    """Where maps of the reduced model's validity reach the stripes' runs: a paragraph, or
    none where no run's record is mapped."""
    said = result.validity.sentence("runs") if result.validity is not None else ""
    if not said:
        return []
    return [f"**Validity.** {said[0].upper()}{said[1:]} (`python -m compare envelope "
            "--record`: the reduced model's error against every physics it leaves out, "
            "estimated from the map of the run's record).", ""]


def _check_section(result) -> list[str]:
    study = result.study
    checked = [ls for ls in result.limit_states if ls.check.runs]
    if not checked:
        return ["## OpenSees", "", "No run was checked in OpenSees (fe_checks = "
                f"{study.fe_checks}).", ""]
    unit = _unit(result)
    fe = result.runs[result.runs.solver == "opensees"]
    ok = fe[fe["error"].isna()]
    stripes = sorted({_fmt(v * study.im_factor) for v in ok.level})
    verdicts = ok.verdict.to_numpy(dtype=float)
    own = ("OpenSees' discretisation check passed on "
           f"{int(np.nansum(verdicts))} of {int(np.sum(np.isfinite(verdicts)))} runs"
           if study.fe_check else "OpenSees' own discretisation check was not run "
           "(fe_check = false)")
    pairs = sum(ls.check.runs for ls in checked)
    agree = sum(ls.check.agree for ls in checked)
    whys = [d["why"] for ls in checked for d in ls.check.disagreements]
    open_ = sum(1 for why in whys if why == "unexplained")
    verdict = (f"OpenSees and the analytic solver agree on reached or not in {agree} of "
               f"{pairs} (run, limit state) pairs" +
               ("." if not whys else
                f"; {len(whys) - open_} of the {len(whys)} disagreements are explained by "
                "the demands' tolerance or the runs' horizons" +
                (f", {open_} are not (the command exits 1)." if open_ else ".")))
    lines = ["## OpenSees on a subset", "", verdict, "",
             f"{len(ok)} runs rerun in OpenSees, chosen near each limit state's median at "
             f"the stripes {', '.join(stripes)} {unit}, records nearest the threshold first; "
             f"{own}.", "", *[_check_sentence(result, ls) for ls in checked], ""]
    header = ["limit state", "agree", f"analytic on these runs: median [{unit}], beta",
              f"OpenSees on these runs: median [{unit}], beta"]
    rows = [[ls.name, f"{ls.check.agree} of {ls.check.runs}",
             _fit_cell(ls.check.analytic, unit), _fit_cell(ls.check.opensees, unit)]
            for ls in checked]
    return lines + [md_table(header, rows), ""]


#: a fit whose median's 90 % range spans more than this fraction of the panel's IM axis
#: says little beyond "few runs", and its band shaded hides the curves beneath it: it is
#: drawn as that range instead (an interval at P = 0.5)
WIDE_BAND = 0.5


def _curve(ax, summary, grid, color, label, style="-", band: float = 0.15, **line) -> bool:
    """Draw one fit and its band; an extrapolated one (`FitSummary.extrapolated`) faint and
    said so in its label, a band wider than `WIDE_BAND` as its median's range. Whether
    anything was drawn."""
    if summary is None or not summary.fitted:
        return False
    from compare.fragility.fit import Lognormal, curve_band
    if summary.extrapolated:
        label, line = f"{label} (extrapolated)", {**line, "alpha": 0.45}
    ax.plot(grid, Lognormal(summary.median, summary.beta).probability(grid),
            linestyle=style, color=color, label=label, **line)
    lo, hi = curve_band(summary.draws, grid)
    if not band or not np.all(np.isfinite(lo)) or summary.extrapolated:
        return True
    low, high = summary.median_band
    if not (np.isfinite(low) and np.isfinite(high)) or high - low <= WIDE_BAND * grid[-1]:
        ax.fill_between(grid, lo, hi, color=color, alpha=band, linewidth=0)
    else:
        ax.errorbar([summary.median], [0.5], xerr=[[summary.median - low],
                                                     [high - summary.median]],
                    color=color, fmt="none", capsize=3, lw=1.2, zorder=4,
                    label=f"{label.split(' (')[0]}: 90 % range of its median "
                          "(band too wide to shade)")
    return True


def _fractions(ax, summary, color, marker, label) -> bool:
    if summary is None or not summary.counts:
        return False
    x, k, n = np.array(summary.counts, dtype=float).T
    ax.plot(x, k / n, marker, color=color, linestyle="none", label=label)
    return bool(np.any(k > 0))


def _figure_title(result) -> str:
    """What the curves are of: the suite, its records and whether they are synthetic,
    each said once (a suite named "synthetic" is not called synthetic twice)."""
    suite = result.suite
    kind = ("synthetic records" if suite.synthetic and "synthetic" not in suite.name.lower()
            else "records")
    return f"Fragility over the suite {suite.name}: {len(suite.records)} {kind}"


def plot_curves(result, path: Path) -> None:
    """One panel per limit state: the stripes' observed fractions and fit with its band,
    the other methods' fits, and OpenSees' subset beside the analytic one on it."""
    states = result.limit_states
    cols = min(3, len(states))
    rows = math.ceil(len(states) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.3 * rows), squeeze=False)
    top = max(result.levels) * 1.1
    grid = np.linspace(top / 400, top, 400)
    for ax, ls in zip(axes.flat, states):
        stripes = ls.fits["stripes"]
        drawn = [_fractions(ax, stripes, "C0", "o", "analytic, observed"),
                 _curve(ax, stripes, grid, "C0", "analytic, stripes fit")]
        for method, style in (("cloud", "--"), ("ida", ":")):
            drawn.append(_curve(ax, ls.fits.get(method), grid,
                                "C2" if method == "cloud" else "C4",
                                f"analytic, {METHOD_NAMES[method]} fit", style))
        _fractions(ax, ls.check.opensees, "C3", "x", "OpenSees, observed")
        # the analytic fit on OpenSees' subset, wide and pale beneath OpenSees' own, so that
        # where the two agree both stay visible
        _curve(ax, ls.check.analytic, grid, "C1", "analytic on the same subset", "-",
               band=0.0, lw=3.5, zorder=1)
        # a few runs give a wide band: drawn faintly (or as its median's range, `WIDE_BAND`),
        # so that the suite's stays readable
        _curve(ax, ls.check.opensees, grid, "C3", "OpenSees subset fit", "-.", band=0.06,
               zorder=3)
        if not any(drawn):
            why = f"{stripes.error} {_unit(result)}" if stripes.error else "no run reached it"
            ax.text(0.5, 0.5, textwrap.fill(why, 40),
                    transform=ax.transAxes, ha="center", va="center", fontsize=8)
        ax.set_title(textwrap.fill(f"{ls.name}: {ls.description}", 48), fontsize=8)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlim(0, top)
        ax.set_xlabel(f"{_im_label(result)} [{_unit(result)}]")
        ax.set_ylabel("P(reached)")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(states):]:
        ax.axis("off")
    handles = {}
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(_figure_title(result))
    fig.tight_layout(rect=(0, 0.08, 1, 0.97))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_ida(result, path: Path) -> None:
    """Each record's demand against the IM over its stripe and IDA runs, one panel per
    demand, with the limit states' thresholds."""
    table = result.runs[(result.runs.solver == "analytic")
                        & result.runs.purpose.isin(["stripe", "ida"])
                        & result.runs["error"].isna()]
    used = list(dict.fromkeys(ls.demand for ls in result.limit_states))
    fig, axes = plt.subplots(1, len(used), figsize=(3.6 * len(used), 3.4), squeeze=False)
    factor = result.study.im_factor
    for ax, demand in zip(axes.flat, used):
        scale = 1e3 if DEMANDS[demand][1] == "m" else 1.0
        for _, runs_ in table.groupby("record"):
            runs_ = runs_.sort_values("level")
            ax.plot(runs_[demand] * scale, runs_.level * factor, "-", color="0.5", lw=0.7,
                    alpha=0.7)
        for ls in result.limit_states:
            if ls.demand == demand:
                ax.axvline(ls.threshold * scale, color="C3", lw=1, ls="--")
                ax.text(ls.threshold * scale, 0.98, f" {ls.name}", color="C3", fontsize=7,
                        va="top", transform=ax.get_xaxis_transform())
        unit = "mm" if scale == 1e3 else "-"
        ax.set_xlabel(f"{demand.removesuffix('_m')} [{unit}]")
        ax.set_ylabel(f"{_im_label(result)} [{_unit(result)}]")
        ax.grid(alpha=0.3)
    fig.suptitle("IDA curves (analytic): one line per record")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_spectra(result, path: Path) -> None:
    """The suite's 5 %-damped spectra, horizontal and vertical, unscaled, with the bridge's
    first periods."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    g = 9.80665
    for ax, direction, key in ((axes[0], "horizontal", "t1h"), (axes[1], "vertical", "t1v")):
        curves = []
        for record in result.suite.records:
            t, a = intensity.component(record.motion, direction)
            sa = intensity.spectrum(t, a, SPECTRUM_PERIODS_S) / g
            curves.append(sa)
            ax.loglog(SPECTRUM_PERIODS_S, sa, color="0.6", lw=0.6)
        ax.loglog(SPECTRUM_PERIODS_S, np.median(curves, axis=0), color="k", lw=1.5,
                  label="median")
        ax.axvline(result.periods[key], color="C3", ls="--",
                   label=f"{key.upper()} = {result.periods[key]:.3f} s")
        ax.set_title(f"{direction}, 5 % damping", fontsize=9)
        ax.set_xlabel("period [s]")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axes[0].set_ylabel("Sa [g]")
    fig.suptitle(f"Response spectra of the suite {result.suite.name}"
                 + (" (synthetic)" if result.suite.synthetic else "") + ", unscaled")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
