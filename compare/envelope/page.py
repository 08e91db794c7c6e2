"""The envelope's page (reports/envelope/ for the baseline, reports/<bridge>/envelope/
otherwise): what the map found, in words from its numbers, a figure of the reduced model's
error over the intensity per quantity and V/H (each omitted physics alone and all
together), over several V/H a contour map of the error with every physics on, the
boundaries as a table, and every sample."""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib
import matplotlib.ticker
import matplotlib.tri as mtri
import numpy as np
import pandas as pd

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from compare.envelope.analysis import (LABELS, LEVELS_PCT, MESH, OPTIONS, QUANTITIES,  # noqa: E402
                                       Envelope, fingerprint, line_keys)
from compare.render.report import json_default, markdown_table  # noqa: E402

def write(env: Envelope, out: Path) -> dict[str, Path]:
    """The page, its figure and its tables in `out`; returns their paths by kind."""
    out.mkdir(parents=True, exist_ok=True)
    paths = {"md": out / "envelope.md", "png": out / "envelope.png",
             "samples": out / "envelope.csv", "boundaries": out / "boundaries.csv",
             "json": out / "envelope.json"}
    samples = _reported(env.samples)
    samples.to_csv(paths["samples"], index=False)
    env.boundaries.to_csv(paths["boundaries"], index=False)
    _figure(env, paths["png"])
    if _contoured(env):
        paths["map"] = out / "envelope_map.png"
        _contours(env, paths["map"])
    paths["md"].write_text("\n".join(_page(env, samples)) + "\n", encoding="utf-8")
    paths["json"].write_text(json.dumps({
        "bridge": env.bridge.to_dict(), "samples": env.samples.to_dict("records"),
        "period_s": env.period_s, "record": _record(env), "vh": list(env.vh),
        "t_end_s": env.t_end_s,
        "parameter": env.parameter, "values": list(env.values),
        "across": [list(pair) for pair in env.across] or None, "runs": env.runs,
        "rounds": env.rounds, "mesh": MESH, "intensities_g": sorted(set(env.samples.pga_g)),
        "boundaries": env.boundaries.to_dict("records"), "notes": env.notes},
        indent=2, default=json_default), encoding="utf-8")
    return paths


def _record(env: Envelope) -> dict | None:
    """A record map's record: its name, files and `analysis.fingerprint` (by which
    `compare.envelope.inside` knows a case's motion to be this record's); None for a
    harmonic map."""
    if env.record is None:
        return None
    with_vertical = 1.0 if env.record.vertical else 0.0
    shape = env.record.motion(1.0, with_vertical, env.t_end_s)
    return {"name": env.record.name, "horizontal": str(env.record.horizontal),
            "vertical": None if env.record.vertical is None else str(env.record.vertical),
            "fingerprint": fingerprint(shape)}


def _reported(samples):
    """The samples with their peaks in the report units (mm, MN, MN·m)."""
    out = samples.copy()
    factor = out.quantity.map({q: LABELS[q][2] for q in QUANTITIES})
    out["unit"] = out.quantity.map({q: LABELS[q][1] for q in QUANTITIES})
    out["reduced"], out["full"] = out.reduced * factor, out.full * factor
    return out


def first_past(env: Envelope, level: float) -> list[str]:
    """Per quantity, the option whose error leaves `level` % at the lowest intensity over
    every V/H, in words ("pier-base moment: fibre pier from 0.12 g at V/H = 0.65"), from
    the boundaries."""
    b = env.boundaries[(env.boundaries.level_pct == level)
                       & (env.boundaries.option != "all together")]
    if b.empty:
        return ["the map ran every omitted physics together only: which one is responsible "
                "takes a map of each alone"]
    lines = []
    for q in QUANTITIES:
        rows = b[b.quantity == q]
        found = rows[rows["where"] != "beyond"].sort_values("pga_g")
        if found.empty:
            lines.append(f"{LABELS[q][0]}: within {level:g} % for every option over the "
                         f"sampled range")
            continue
        r = found.iloc[0]
        at = ("below the smallest intensity sampled, " if r["where"] == "below" else "from ")
        lines.append(f"{LABELS[q][0]}: {r.option} {at}{r.pga_g:.3g} g"
                     + (f" at {_line_name(env, _line_of(r))}" if len(env.lines) > 1 else ""))
    return lines


def _line_of(row) -> tuple:
    """The line (V/H[, value]) of a sample's or boundary's row."""
    return (row["vh"],) if "value" not in row or pd.isna(row["value"]) else (
        row["vh"], row["value"])


def _line_name(env: Envelope, line: tuple) -> str:
    """A line in words: "V/H = 0.65", "V/H = 0.65, pier_height = 10" (the value in SI)."""
    name = f"V/H = {line[0]:g}"
    return name if len(line) == 1 else f"{name}, {env.parameter} = {line[1]:g}"


def _on(frame: pd.DataFrame, line: tuple) -> pd.DataFrame:
    """The rows of `frame` on `line`."""
    keep = frame.vh == line[0]
    return frame[keep & (frame.value == line[1])] if len(line) > 1 else frame[keep]


def _contoured(env: Envelope) -> bool:
    """Whether the map has a second axis to draw contours over (several V/H, or several
    values of its parameter) and more than one intensity along it (a contour needs an
    area, not a line of points)."""
    return (len(env.vh) > 1 or len(env.values) > 1) and env.samples.pga_g.nunique() > 1


def _motion_words(env: Envelope) -> str:
    """The map's motion in a sentence."""
    if env.record is None:
        return f"a harmonic motion of T = {env.period_s:g} s"
    return (f"the {env.record.describe()}, its horizontal scaled to each PGA and its "
            "vertical to V/H times it")


def _page(env: Envelope, samples) -> list[str]:
    together = env.boundaries[env.boundaries.option == "all together"]
    rows = [{"quantity": LABELS[q][0], "V/H": line[0],
             **({env.parameter: line[1]} if env.parameter else {}),
             **{f"{lv:g} %": _at(_on(together, line), q, lv) for lv in LEVELS_PCT}}
            for q in QUANTITIES for line in env.lines]
    shape = (f"V/H = {env.vh[0]:g}" if len(env.vh) == 1 else
             f"V/H = {', '.join(f'{v:g}' for v in env.vh)}")
    if env.parameter:
        shape += (f", the bridge's {env.parameter} at "
                  f"{', '.join(f'{x:g}' for x in env.values)} (SI)")
    if env.across:
        held = " and ".join(f"{name} at {value:g}" for name, value in env.across)
        shape += f" with its {held} (one map of a grid)"
    lines = [
        "# Where the reduced model holds", "",
        f"The reduced model's error against OpenSees with the physics it leaves out, over the "
        f"horizontal peak ground acceleration of {_motion_words(env)}, at {shape}, to "
        f"{env.t_end_s:g} s, on bridge {env.bridge.variant}: "
        f"{env.runs} OpenSees runs at "
        f"{len(samples[['pga_g', *line_keys(samples)]].drop_duplicates())} "
        f"points, intensities "
        f"{', '.join(f'{g:.3g}' for g in sorted(set(samples.pga_g)))} g, refined in "
        f"{env.rounds} round(s) along each line where an error crosses "
        f"{', '.join(f'{v:g}' for v in LEVELS_PCT)} %{_checked(samples)}.",
        "",
        "Both sides are OpenSees on one mesh and step (" + ", ".join(
            f"{k} = {v:g}" for k, v in MESH.items()) + "): the reduced model's physics, "
        "which the analytic solver reproduces (the verify page proves by how much), and the "
        "same model with the omitted physics on, so the difference is the modelling error "
        "alone. Error = (reduced - full) / full: positive where the reduced model "
        "overestimates.", "",
        "## The intensity at which the error leaves each level, all physics together", "",
        markdown_table(pd.DataFrame(rows), {"quantity": ("quantity", 0), "V/H": ("V/H", 2),
                                            **({env.parameter: (env.parameter, 3)}
                                               if env.parameter else {}),
                                            **{f"{lv:g} %": (f"{lv:g} %", 0)
                                               for lv in LEVELS_PCT}}), "",
        f"Which omitted physics leaves {LEVELS_PCT[1]:g} % first, option by option alone:", "",
        *[f"- {line}" for line in first_past(env, LEVELS_PCT[1])], "",
        "![The reduced model's error over the intensity](envelope.png)", "",
        *([f"Over intensity and {_axis(env)[1]}, every omitted physics on: the contours are "
           f"the error levels {', '.join(f'{v:g}' for v in LEVELS_PCT)} %, the dots the "
           "points run.", "",
           f"![The reduced model's error over intensity and {_axis(env)[1]}]"
           "(envelope_map.png)", ""] if _contoured(env) else []),
        "Every sample: `envelope.csv` (peaks in mm, MN and MN·m); the boundaries of every "
        "option: `boundaries.csv`.",
    ]
    return lines + ([""] + [f"Note: {n}." for n in env.notes] if env.notes else [])


def _checked(samples) -> str:
    """What the check round sampled, in words (`analysis.unsplit`), or "" without one."""
    if "check" not in samples or not samples.check.any():
        return ""
    points = samples[samples.check][["pga_g", *line_keys(samples)]].drop_duplicates()
    return (f", then checked at the midpoint of every interval no round split, every physics "
            f"on ({len(points)} points: what interpolating between two samples misses, which "
            "`inside()` adds to its uncertainty)")


def _at(boundaries, quantity: str, level: float) -> str:
    """A boundary in words: "0.12 g", "below 0.05 g", "beyond 0.8 g"."""
    r = boundaries[(boundaries.quantity == quantity) & (boundaries.level_pct == level)].iloc[0]
    if r["where"] == "beyond":
        return "beyond the range"
    return f"below {r.pga_g:.3g} g" if r["where"] == "below" else f"{r.pga_g:.3g} g"


def _figure(env: Envelope, path: Path) -> None:
    """The error over the intensity, a row of quantities per V/H, a line per option."""
    rows = len(env.lines)
    fig, grid = plt.subplots(rows, len(QUANTITIES), figsize=(4 * len(QUANTITIES), 3.4 * rows),
                             sharex=True, squeeze=False)
    for axes, line in zip(grid, env.lines):
        at = _on(env.samples, line)
        for ax, q in zip(axes, QUANTITIES):
            for option in [o for o in OPTIONS if o in set(at.option)]:
                curve = at[(at.quantity == q) & (at.option == option)].sort_values("pga_g")
                ax.plot(curve.pga_g, curve.error_pct, marker="o", ms=3, label=option,
                        lw=2.2 if option == "all together" else 1.2)
            for level in LEVELS_PCT:
                for sign in (1, -1):
                    ax.axhline(sign * level, color="0.7", lw=0.6, ls="--")
            ax.set_xscale("log")
            ax.set_xticks(_ticks(env.samples.pga_g))
            ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
            ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
            ax.set_title(f"{LABELS[q][0]}, {_line_name(env, line)}", fontsize=9)
        axes[0].set_ylabel("reduced model's error [%]")
    for ax in grid[-1]:
        ax.set_xlabel("horizontal PGA [g]")
    grid[0][-1].legend(fontsize=7)
    fig.suptitle(f"{env.shaking}: the reduced model against OpenSees with the "
                 "physics it leaves out")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _ticks(pga) -> list[float]:
    """A 1-2-5 scale of intensities [g] across the sampled ones (the samples themselves
    are the markers)."""
    lo, hi = float(pga.min()) * (1 - 1e-9), float(pga.max()) * (1 + 1e-9)
    return [g for g in (m * 10.0**e for e in range(-3, 2) for m in (1, 2, 5)) if lo <= g <= hi]


def _axis(env: Envelope) -> tuple[str, str]:
    """The contour map's second axis: its column and its name (V/H where the map has
    several, else its parameter)."""
    return ("vh", "V/H") if len(env.vh) > 1 else ("value", env.parameter)


def _contours(env: Envelope, path: Path) -> None:
    """The error with every omitted physics on over log intensity and the second axis
    (`_axis`), a panel per quantity, a row of them per value of the parameter where V/H is
    the axis: filled by the error, lines at the levels, a dot per point run."""
    column, label = _axis(env)
    together = env.samples[env.samples.option == "all together"]
    groups = ([(f", {env.parameter} = {x:g}", together[together.value == x])
               for x in env.values] if column == "vh" and env.parameter else [("", together)])
    height = 3.6 * len(groups)
    fig, grid = plt.subplots(len(groups), len(QUANTITIES),
                             figsize=(3.4 * len(QUANTITIES), height), sharey=True,
                             squeeze=False)
    for axes, (suffix, frame) in zip(grid, groups):
        for ax, q in zip(axes, QUANTITIES):
            filled = _panel(ax, frame[frame.quantity == q].dropna(subset=["error_pct"]),
                            column)
            ax.set_title(LABELS[q][0] + suffix, fontsize=9)
        axes[0].set_ylabel(label)
    for ax in grid[-1]:
        ax.set_xlabel("horizontal PGA [g]")
    fig.suptitle(f"{env.shaking}, every omitted physics on: where the reduced "
                 "model holds")
    top, bottom = 1.0 - 0.55 / height, 0.6 / height
    fig.subplots_adjust(top=top, bottom=bottom, left=0.05, right=0.92, wspace=0.12,
                        hspace=0.35)
    fig.colorbar(filled, cax=fig.add_axes([0.935, bottom, 0.008, top - bottom]),
                 label="reduced model's error [%]", extend="both")
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _panel(ax, rows: pd.DataFrame, column: str):
    """One quantity's contours over log intensity and `column`; returns the filling."""
    # the colours stop at twice the largest level: past it the model is out either way
    bound = 2.0 * LEVELS_PCT[-1]
    x, y = np.log10(rows.pga_g.to_numpy()), rows[column].to_numpy(dtype=float)
    # the second axis scaled to the intensity's span, so that the triangles are not slivers
    scale = (np.ptp(x) or 1.0) / (np.ptp(y) or 1.0)
    tri = mtri.Triangulation(x, y * scale)
    filled = ax.tricontourf(tri, rows.error_pct.clip(-bound, bound),
                            levels=np.linspace(-bound, bound, 17), cmap="RdBu_r",
                            extend="both")
    lines = ax.tricontour(tri, rows.error_pct, levels=sorted(
        {s * v for v in LEVELS_PCT for s in (-1, 1)}), colors="k", linewidths=0.8)
    ax.clabel(lines, fmt="%g %%", fontsize=7)
    ax.plot(x, y * scale, "k.", ms=3, clip_on=False)
    ticks = np.array(sorted(set(y)))
    ax.set_yticks(ticks * scale, [f"{v:g}" for v in ticks])
    pad = 0.04 * (np.ptp(y * scale) or 1.0)
    ax.set_ylim(y.min() * scale - pad, y.max() * scale + pad)
    shown = _ticks(rows.pga_g)
    ax.set_xticks(np.log10(shown), [f"{g:g}" for g in shown])
    return filled
