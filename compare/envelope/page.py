"""The envelope's page (reports/envelope/ for the baseline, reports/<bridge>/envelope/
otherwise): what the map found, in words from its numbers, a figure of the reduced model's
error over the intensity per quantity, the boundaries as a table, and every sample."""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib
import matplotlib.ticker
import pandas as pd

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from compare.envelope.analysis import (LABELS, LEVELS_PCT, MESH, OPTIONS, QUANTITIES,  # noqa: E402
                                       Envelope)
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
    paths["md"].write_text("\n".join(_page(env, samples)) + "\n", encoding="utf-8")
    paths["json"].write_text(json.dumps({
        "bridge": env.bridge.to_dict(), "samples": env.samples.to_dict("records"),
        "period_s": env.period_s, "vh": env.vh, "t_end_s": env.t_end_s, "runs": env.runs,
        "rounds": env.rounds, "mesh": MESH, "intensities_g": sorted(set(env.samples.pga_g)),
        "boundaries": env.boundaries.to_dict("records"), "notes": env.notes},
        indent=2, default=json_default), encoding="utf-8")
    return paths


def _reported(samples):
    """The samples with their peaks in the report units (mm, MN, MN·m)."""
    out = samples.copy()
    factor = out.quantity.map({q: LABELS[q][2] for q in QUANTITIES})
    out["unit"] = out.quantity.map({q: LABELS[q][1] for q in QUANTITIES})
    out["reduced"], out["full"] = out.reduced * factor, out.full * factor
    return out


def first_past(env: Envelope, level: float) -> list[str]:
    """Per quantity, the option whose error leaves `level` % at the lowest intensity,
    in words ("pier-base moment: fibre pier from 0.12 g"), from the boundaries."""
    b = env.boundaries[(env.boundaries.level_pct == level)
                       & (env.boundaries.option != "all together")]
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
        lines.append(f"{LABELS[q][0]}: {r.option} {at}{r.pga_g:.3g} g")
    return lines


def _page(env: Envelope, samples) -> list[str]:
    together = env.boundaries[env.boundaries.option == "all together"]
    rows = [{"quantity": LABELS[q][0], **{f"{lv:g} %": _at(together, q, lv)
                                          for lv in LEVELS_PCT}} for q in QUANTITIES]
    lines = [
        "# Where the reduced model holds", "",
        f"The reduced model's error against OpenSees with the physics it leaves out, over the "
        f"horizontal peak ground acceleration of a harmonic motion (T = {env.period_s:g} s, "
        f"V/H = {env.vh:g}, to {env.t_end_s:g} s) on bridge {env.bridge.variant}: "
        f"{env.runs} OpenSees runs over {samples.pga_g.nunique()} intensities "
        f"({', '.join(f'{g:.3g}' for g in sorted(set(samples.pga_g)))} g), refined in "
        f"{env.rounds} round(s) where an error crosses {', '.join(f'{v:g}' for v in LEVELS_PCT)} %.",
        "",
        "Both sides are OpenSees on one mesh and step (" + ", ".join(
            f"{k} = {v:g}" for k, v in MESH.items()) + "): the reduced model's physics, "
        "which the analytic solver reproduces (the verify page proves by how much), and the "
        "same model with the omitted physics on, so the difference is the modelling error "
        "alone. Error = (reduced - full) / full: positive where the reduced model "
        "overestimates.", "",
        "## The intensity at which the error leaves each level, all physics together", "",
        markdown_table(pd.DataFrame(rows), {"quantity": ("quantity", 0),
                                            **{f"{lv:g} %": (f"{lv:g} %", 0)
                                               for lv in LEVELS_PCT}}), "",
        f"Which omitted physics leaves {LEVELS_PCT[1]:g} % first, option by option alone:", "",
        *[f"- {line}" for line in first_past(env, LEVELS_PCT[1])], "",
        "![The reduced model's error over the intensity](envelope.png)", "",
        "Every sample: `envelope.csv` (peaks in mm, MN and MN·m); the boundaries of every "
        "option: `boundaries.csv`.",
    ]
    return lines + ([""] + [f"Note: {n}." for n in env.notes] if env.notes else [])


def _at(boundaries, quantity: str, level: float) -> str:
    """A boundary in words: "0.12 g", "below 0.05 g", "beyond 0.8 g"."""
    r = boundaries[(boundaries.quantity == quantity) & (boundaries.level_pct == level)].iloc[0]
    if r["where"] == "beyond":
        return "beyond the range"
    return f"below {r.pga_g:.3g} g" if r["where"] == "below" else f"{r.pga_g:.3g} g"


def _figure(env: Envelope, path: Path) -> None:
    fig, axes = plt.subplots(1, len(QUANTITIES), figsize=(4 * len(QUANTITIES), 3.6),
                             sharex=True)
    for ax, q in zip(axes, QUANTITIES):
        for option in OPTIONS:
            rows = env.samples[(env.samples.quantity == q)
                               & (env.samples.option == option)].sort_values("pga_g")
            ax.plot(rows.pga_g, rows.error_pct, marker="o", ms=3, label=option,
                    lw=2.2 if option == "all together" else 1.2)
        for level in LEVELS_PCT:
            for sign in (1, -1):
                ax.axhline(sign * level, color="0.7", lw=0.6, ls="--")
        ax.set_xscale("log")
        ax.set_xticks(sorted(set(env.samples.pga_g)))
        ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%.3g"))
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_title(LABELS[q][0])
        ax.set_xlabel("horizontal PGA [g]")
    axes[0].set_ylabel("reduced model's error [%]")
    axes[-1].legend(fontsize=7)
    fig.suptitle(f"T = {env.period_s:g} s, V/H = {env.vh:g}: the reduced model against "
                 "OpenSees with the physics it leaves out")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
