"""Figures of the comparison (matplotlib, PNG): time-history overlays in mm, MN, MN m."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bridge.records import STANDARD_GRAVITY  # noqa: E402

SOLVER_STYLE = {"analytic": dict(color="C0", lw=1.6, label="analytic (modal, exact)"),
                "opensees": dict(color="C3", lw=1.0, ls="--", label="OpenSees")}


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _separated(response, state: str = "state") -> list[tuple[float, float]]:
    """The (start, end) [s] of each interval the response's bearing (its column `state`) is
    separated."""
    state = response.frame[state].to_numpy()
    t = response.time
    sep = state == "separated"
    if not np.any(sep):
        return []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], sep.astype(int), [0]])))
    return [(t[a], t[min(b, t.size - 1)]) for a, b in zip(edges[::2], edges[1::2])]


#: a figure shades the first response's separated intervals on every panel up to this
#: many; beyond, the shading would be a solid comb, and the contact-state strip alone shows
#: them
SHADED_INTERVALS = 12


def _contact_strip(ax, responses, names, state: str = "state") -> None:
    """One lane per response: its separated intervals as bars, so that many separations
    stay readable and the solvers' can be compared at a glance."""
    for k, (resp, name) in enumerate(zip(responses, names)):
        spans = [(a, b - a) for a, b in _separated(resp, state)]
        color = SOLVER_STYLE.get(resp.solver, {}).get("color", f"C{k}")
        ax.broken_barh(spans, (k - 0.35, 0.7), color=color)
    ax.set_yticks(range(len(responses)), names, fontsize=8)
    ax.set_ylim(-0.6, len(responses) - 0.4)
    ax.invert_yaxis()
    ax.set_ylabel("separated", fontsize=9)
    ax.grid(True, axis="x", lw=0.3)


DISPLACEMENT_ROWS = (("pier_top_y", 1e3, "pier-top horizontal\ndisplacement [mm]"),
                     ("girder_y", 1e3, "girder horizontal\ndisplacement at x = 0 [mm]"),
                     ("contact_force", 1e-6, "vertical contact\nforce N [MN]"))


def rows_at(response, support: int) -> dict:
    """`overlay`'s rows and contact state at one support of `response` (its columns by
    `Response.column`): at a pier its top, the girder over it and its bearing's contact
    force (in the paper's words where the bridge has one pier), at an abutment on bearings
    the girder end's horizontal and vertical displacements and its bearing's force."""
    def col(quantity):
        return response.column(quantity, support)
    j = support
    if support in response.layout.abutments:
        rows = ((col("girder_y"), 1e3, f"girder end {j}\nhorizontal [mm]"),
                (col("girder_z"), 1e3, f"girder end {j}\nvertical [mm]"),
                (col("contact_force"), 1e-6, f"abutment {j} contact\nforce N [MN]"))
    elif len(response.piers) == 1:
        rows = tuple((col(q), scale, label) for q, scale, label in DISPLACEMENT_ROWS)
    else:
        rows = ((col("pier_top_y"), 1e3, f"pier {j} top\nhorizontal [mm]"),
                (col("girder_y"), 1e3, f"girder over\npier {j}, horizontal [mm]"),
                (col("contact_force"), 1e-6, f"bearing {j} contact\nforce N [MN]"))
    return {"rows": rows, "state": col("state")}


KEY_ROWS = (("bearing_y", 1e3, "girder - pier top\n(bearing) [mm]"),
            ("shear_key_force", 1e-6, "collision force\nF_col [MN]"),
            ("pier_base_moment", 1e-6, "pier-base moment\nM(0, t) [MN m]"))


def key_overlay(responses, path: Path, title: str, labels=None, support: int | None = None
                ) -> Path:
    """Bearing deformation, collision force and pier-base moment (`overlay` with KEY_ROWS;
    of interior `support` on a multi-span bridge, its columns `<quantity>_<j>`), each with
    the level that gives it meaning: the keys' gap, their capacity V_N and the pier's M_u
    (`key_levels`)."""
    first = responses[0]
    levels = key_levels(first, support)
    if support is None:
        return overlay(responses, path, title, rows=KEY_ROWS, labels=labels, levels=levels)
    rows = tuple((first.column(column, support), scale,
                  label.replace("\n", f" {support}\n", 1)) for column, scale, label in KEY_ROWS)
    levels = {first.column(column, support): level for column, level in levels.items()}
    return overlay(responses, path, title, rows=rows, labels=labels,
                   state=first.column("state", support), levels=levels)


def key_levels(response, support: int | None = None) -> dict[str, tuple[float, str]]:
    """The levels of the key rows, SI, by KEY_ROWS' column: the gap [m] the bearing closes
    before a key is struck, the keys' capacity V_N [N] (Eq 37) and the pier-base capacity
    M_u [N m] (Eq 32), from the response's meta (per interior support on N spans)."""
    return {"bearing_y": (response.parameter_at("shear_key_gap", support), "shear-key gap"),
            "shear_key_force": (response.meta_at("shear_key_capacity_N", support),
                                "key capacity V_N"),
            "pier_base_moment": (response.meta_at("moment_capacity_N_m", support),
                                 "moment capacity M_u")}


def _motion_panel(ax, motion, time: np.ndarray) -> None:
    """The ground accelerations [g] the responses answer, horizontal and vertical, on the
    responses' own output times."""
    for direction, style in (("horizontal", dict(color="k", lw=0.8)),
                             ("vertical", dict(color="C2", lw=0.8))):
        if motion.has(direction):
            ax.plot(time, motion.acceleration(direction, time) / STANDARD_GRAVITY,
                    label=f"{direction} ground acceleration", **style)
    ax.set_ylabel("ground\nacceleration [g]")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(True, lw=0.3)


def overlay(responses, path: Path, title: str, rows=DISPLACEMENT_ROWS, labels=None,
            horizon: float | None = None, motion=None, state: str = "state",
            levels: dict | None = None) -> Path:
    """Time histories of several responses, one panel per (column, scale, label) of `rows`,
    and a strip of each one's separated intervals below (the bearing of contact-state
    column `state`: "state_2" for a multi-span bridge's second); `motion` (a
    `GroundMotion`), when given, in a panel above them.

    Lines are styled by solver, or by position with `labels` (one per response) when they
    come from the same solver. The first response's separated intervals are shaded grey
    (the legend says whose) while there are at most `SHADED_INTERVALS` of them. `horizon`
    [s]: where the solvers' event sequences part, marked on every panel. A contact-force
    panel always shows N = 0, where the bearing opens. `levels`: per column, (value in its
    SI unit, label) drawn at +/- value, labelled in the panel's legend.
    """
    names = [labels[k] if labels is not None else SOLVER_STYLE.get(r.solver, {}).get(
        "label", r.solver) for k, r in enumerate(responses)]
    top = [0.7] if motion is not None else []
    fig, axes = plt.subplots(len(top) + len(rows) + 1, 1, figsize=(9, 8.6 + 1.8 * len(top)),
                             sharex=True, constrained_layout=True,
                             gridspec_kw={"height_ratios": top + [1.0] * len(rows)
                                          + [0.12 + 0.1 * len(responses)]})
    if motion is not None:
        _motion_panel(axes[0], motion, responses[0].time)
        if horizon is not None:
            axes[0].axvline(horizon, color="k", lw=1.0, ls="--")
        axes = axes[1:]
    shaded = _separated(responses[0], state)
    shade = 0 < len(shaded) <= SHADED_INTERVALS
    for ax, row in zip(axes, rows):
        _history_panel(ax, responses, row, labels, shaded if shade else [], horizon,
                       levels, legend=ax is not axes[0])
    handles, texts = axes[0].get_legend_handles_labels()
    if shade:
        from matplotlib.patches import Patch
        handles.append(Patch(color="0.85"))
        texts.append(f"separated ({names[0]})")
    if horizon is not None:
        from matplotlib.lines import Line2D
        handles.append(Line2D([], [], color="k", lw=1.0, ls="--"))
        texts.append(f"horizon {horizon:.3f} s: the solvers' events part")
    axes[0].legend(handles, texts, loc="upper right", fontsize=8)
    _contact_strip(axes[-1], responses, names, state)
    if horizon is not None:
        axes[-1].axvline(horizon, color="k", lw=1.0, ls="--")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return _save(fig, path)


def _history_panel(ax, responses, row: tuple, labels, shaded: list, horizon, levels,
                   legend: bool) -> None:
    """One panel of `overlay`: the (column, scale, label) `row` of every response over the
    first one's `shaded` separated intervals, the horizon and the column's `levels`
    (labelled in the panel's own legend where `legend`)."""
    col, scale, label = row
    for a, b in shaded:
        ax.axvspan(a, b, color="0.85", lw=0, zorder=0)
    for k, resp in enumerate(responses):
        style = (SOLVER_STYLE.get(resp.solver, {}) if labels is None
                 else dict(color=f"C{k}", lw=1.2, label=labels[k]))
        ax.plot(resp.time, resp.frame[col].to_numpy() * scale, **style)
    if horizon is not None:
        ax.axvline(horizon, color="k", lw=1.0, ls="--")
    if col.startswith("contact_force"):
        low, high = ax.get_ylim()
        ax.set_ylim(min(low, 0.0), max(high, 0.0))
    if levels and col in levels:
        _level(ax, responses, col, scale, *levels[col], legend=legend)
    ax.set_ylabel(label)
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.grid(True, lw=0.3)


def _level(ax, responses, column: str, scale: float, value: float, name: str,
           legend: bool) -> None:
    """A level `value` [SI] of `column` drawn at +value, and at -value where a history
    goes below zero (a collision force is a magnitude); labelled in the panel's own legend,
    or (`legend` False) in the one the first panel gathers."""
    both = any(np.nanmin(r.frame[column].to_numpy()) < 0.0 for r in responses)
    for sign in (1.0, -1.0) if both else (1.0,):
        line = ax.axhline(sign * value * scale, color="C3", lw=0.9, ls=":")
    said = f"{'+/- ' if both else ''}{name}"
    if legend:
        ax.legend([line], [said], loc="upper right", fontsize=7)
    else:
        line.set_label(said)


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
    return _save(fig, path)


def versus(table, x: str, by: str | None, panels: dict, path: Path, title: str, xlabel: str,
           hlines: dict | None = None, named: bool = True) -> Path:
    """Sweep results: one panel per column of `panels` ({column: (label, scale)}), one line
    per value of `by` (labelled "by = value", or the value alone if not `named`); OpenSees
    rows (spot checks) as markers on the analytic lines."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 3.2 * len(panels) + 0.6),
                             sharex=True, constrained_layout=True, squeeze=False)
    groups = [(None, table)] if by is None else list(table.groupby(by, sort=False))
    for ax, (column, (label, scale)) in zip(axes[:, 0], panels.items()):
        for k, (value, group) in enumerate(groups):
            name = "" if by is None else (f"{by} = {value}" if named else str(value))
            an = group[group.solver == "analytic"].sort_values(x)
            fe = group[group.solver == "opensees"].sort_values(x)
            ax.plot(an[x], an[column] * scale, "o-", ms=3, color=f"C{k}",
                    label=f"analytic {name}".strip())
            if not fe.empty:
                ax.plot(fe[x], fe[column] * scale, "s", mfc="none", ms=8, color=f"C{k}",
                        label=f"OpenSees {name}".strip())
        for text, value in (hlines or {}).items():
            ax.axhline(value, color="k", lw=0.9, ls="--")
            ax.annotate(text, (0.01, value), xycoords=("axes fraction", "data"),
                        va="bottom", fontsize=8)
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel(xlabel)
    fig.suptitle(title)
    return _save(fig, path)


def fig5(periods, with_vertical, without_vertical, path: Path, support: int = 1) -> Path:
    """Paper Fig 5: (a) vertical girder and pier-top displacement, (b) horizontal girder
    displacement with and without the vertical excitation, one row per period; at the pier
    at `support` (the paper's one pier, 1, on its bridge)."""
    fig, axes = plt.subplots(len(periods), 2, figsize=(12, 2.8 * len(periods) + 0.6),
                             sharex=True, constrained_layout=True, squeeze=False)
    for row, (T, full, hor) in enumerate(zip(periods, with_vertical, without_vertical)):
        ax_v, ax_h = axes[row]
        for ax in (ax_v, ax_h):
            for a, b in _separated(full, full.column("state", support)):
                ax.axvspan(a, b, color="0.85", lw=0, zorder=0)
            ax.grid(True, lw=0.3)
        ax_v.plot(full.time, 1e3 * full.series("girder_z", support), color="C0",
                  label="girder over the pier")
        ax_v.plot(full.time, 1e3 * full.series("pier_top_z", support), color="C1", lw=1.0,
                  label="pier top")
        ax_v.set_ylabel(f"T = {T:g} s\nvertical [mm]")
        ax_h.plot(full.time, 1e3 * full.series("girder_y", support), color="C0",
                  label="with vertical")
        ax_h.plot(hor.time, 1e3 * hor.series("girder_y", support), color="0.4", lw=1.0,
                  ls="--", label="horizontal only")
        ax_h.set_ylabel("girder horizontal [mm]")
    axes[0, 0].legend(fontsize=8)
    axes[0, 1].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    at = "" if len(with_vertical[0].piers) == 1 else f", pier {support}"
    fig.suptitle(f"Fig 5: V/H = 0.65, a_H = 0.5 g{at} (separated intervals shaded)")
    return _save(fig, path)


#: report units of a sweep result by its SI suffix: (suffix, unit, scale)
SWEEP_UNITS = (("_N_m", "MN m", 1e-6), ("_N", "MN", 1e-6), ("_m", "mm", 1e3), ("_s", "s", 1.0))


def _result_label(column: str) -> tuple[str, float]:
    """The axis label of a sweep result in report units, and its scale from SI."""
    for suffix, unit, scale in SWEEP_UNITS:
        if column.endswith(suffix):
            return f"{column[:-len(suffix)]} [{unit}]", scale
    return column, 1.0


def sweep_plot(table, plot: dict, varied: dict, path: Path, title: str) -> Path:
    """A sweep's result plot["y"] against the parameter plot["x"], one line per value of
    plot["hue"] and of every other parameter the sweep varies (so that no line joins two
    bridges), in report units; `varied` maps each varied parameter to its SI unit."""
    from compare.run.sweep import support_key
    label, scale = _result_label(plot["y"])
    if support_key(plot["y"], 1) in table.columns:
        # a multi-span sweep's unnumbered result is the envelope of its supports' (its row
        # has each support's beside it, `compare.run.sweep.summarize`)
        label += "\nenvelope over the supports"
    x = plot["x"]
    unit = varied.get(x, "")
    others = [k for k in varied if k != x and k != plot.get("hue") and table[k].nunique() > 1]
    keys = ([plot["hue"]] if "hue" in plot else []) + others

    def said(k, value):
        """"bearing_kh = 5e+08 N/m": the value in the SI unit the sweep gives it."""
        if not isinstance(value, float):
            return f"{k} = {value}"
        si = varied.get(k, "")
        return f"{k} = {value:g}" + (f" {si}" if si and si != "1" else "")
    data = table.copy()
    if keys:
        data["line"] = data.apply(lambda r: ", ".join(said(k, r[k]) for k in keys), axis=1)
    return versus(data, x, "line" if keys else None, {plot["y"]: (label, scale)}, path, title,
                  f"{x} [{unit}]" if unit and unit != "1" else x, named=False)
