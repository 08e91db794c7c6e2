"""Figures of the comparison (matplotlib, PNG): time-history overlays in mm, MN, MN m."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SOLVER_STYLE = {"analytic": dict(color="C0", lw=1.6, label="analytic (modal, exact)"),
                "opensees": dict(color="C3", lw=1.0, ls="--", label="OpenSees")}


def _shade_separation(ax, response) -> None:
    state = response.frame["state"].to_numpy()
    t = response.time
    sep = state == "separated"
    if not np.any(sep):
        return
    edges = np.flatnonzero(np.diff(np.concatenate([[0], sep.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2]):
        ax.axvspan(t[a], t[min(b, t.size - 1)], color="0.85", lw=0, zorder=0)


def overlay(responses, path: Path, title: str) -> Path:
    """Pier-top and girder horizontal displacement and contact force of several responses.

    Separated intervals of the first response are shaded grey; its separations are marked.
    """
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True, constrained_layout=True)
    rows = (("pier_top_y", 1e3, "pier-top horizontal\ndisplacement [mm]"),
            ("girder_y", 1e3, "girder horizontal\ndisplacement at x = 0 [mm]"),
            ("contact_force", 1e-6, "vertical contact\nforce N [MN]"))
    for ax, (col, scale, label) in zip(axes, rows):
        _shade_separation(ax, responses[0])
        for resp in responses:
            style = SOLVER_STYLE.get(resp.solver, {})
            ax.plot(resp.time, resp.frame[col].to_numpy() * scale, **style)
        for ev in responses[0].events:
            if ev["kind"] == "separation":
                ax.axvline(ev["time"], color="0.5", lw=0.6, ls=":")
        ax.set_ylabel(label)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.grid(True, lw=0.3)
    low, high = axes[2].get_ylim()
    axes[2].set_ylim(min(low, 0.0), max(high, 0.0))   # N = 0 is where the bearing opens
    axes[0].legend(loc="upper right", fontsize=9)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def separation_survey(df, path: Path) -> Path:
    """Minimum contact force of the linear model and separations over excitation periods."""
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
    ax1.axhline(0.0, color="k", lw=0.8)
    ax1.plot(df.period_s, df.min_linear_contact_force_MN, "o-", color="C0",
             label="min N(t), linear (bilateral) model")
    ax1.plot(df.period_s, df.static_contact_force_MN, "--", color="0.5", label="static N_0")
    ax1.set_ylabel("contact force [MN]")
    ax1.legend(fontsize=9)
    ax1.grid(True, lw=0.3)
    ax2.bar(df.period_s, df.separations, width=0.015, color="C3")
    ax2.set_ylabel("separations\n(full switching)")
    ax2.set_xlabel("excitation period T [s]")
    ax2.grid(True, lw=0.3)
    fig.suptitle("Where the bearing separates: V/H = 0.65, a_H = 5.10 m/s2")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
