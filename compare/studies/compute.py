"""The paper's parametric studies (§3.1 Figs 5-10, §3.2 Figs 11-15): what each one runs.

Each study runs its grid through `compare.run.sweep` (cached, on any executor) or a few
histories through `compare.run.cases`, and returns a `StudyData`: the table its CSV holds,
the histories its figure draws, and the bridge's own numbers its claims are read against
(capacities, natural periods). `compare.studies.judge` turns that into findings with
verdicts; `compare.render.studies_page` words and draws them. The analytic solver runs
every study; with `opensees=True` a few points of each grid are re-run with OpenSees, a
spot check of the analytic curve.

Displacement peaks are the girder's at x = 0 relative to the ground ("horizontal relative
displacement" in the paper, which does not say relative to what; the bearing deformation
is in the tables too). Shear keys are off in Figs 5-12, as the paper's displacements of
over 100 mm (more than any plausible gap) imply, and on in Figs 13-15.
"""
from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from analytic import periods
from bridge import STANDARD_GRAVITY, Bridge, GroundMotion
from bridge.capacity import moment_capacity, shear_key_capacity

from compare.run.cases import Case, run_all
from compare.run.paths import DEFAULT_CACHE, REPORTS
from compare.run.sweep import Sweep, run as run_sweep

# amplitudes are quoted in g, as in the paper: standard gravity, like a record in g
G = STANDARD_GRAVITY
PERIODS_6_7 = [round(x, 3) for x in np.arange(0.05, 0.6001, 0.025)]
PERIODS_11_14 = [round(x, 3) for x in np.arange(0.10, 0.5001, 0.025)]
AMPLITUDES_G = [round(x, 2) for x in np.arange(0.1, 0.6001, 0.05)]
# Fig 15 goes on to 1 g: with the assumed 50 mm gap the key is barely reached at 0.6 g
AMPLITUDES_15_G = [round(x, 2) for x in np.arange(0.1, 1.0001, 0.05)]
DELAYS_S = [round(x, 3) for x in np.arange(0.0, 0.2001, 0.01)]
SPANS_M = [20.0, 22.5, 25.0, 27.5, 30.0, 32.5, 35.0, 37.5, 40.0, 42.5, 45.0, 47.5, 50.0]
#: Fig 5's periods [s] and Fig 13's V/H ratios, in the order their histories are run
FIG5_PERIODS = (0.1, 0.2, 0.5)
FIG13_RATIOS = (1.5, 0.65, "dynamic")


@dataclass
class Context:
    """What every study needs: where to run, where to write, which bridge (`base`, e.g. a
    bridge file's, else the baseline with `variant` applied)."""

    variant: str | None = None
    base: Bridge | None = None
    out: Path = REPORTS
    executor: Executor | None = None
    cache: Path | None = DEFAULT_CACHE
    progress: bool = True
    opensees: bool = False
    spot_points: int = 3

    @property
    def bridge(self) -> Bridge:
        return self.base if self.base is not None else Bridge.baseline(self.variant)

    def sweep(self, name: str, motion: dict, bridge: dict | None = None,
              options: dict | None = None, spot_axis: str | None = None) -> pd.DataFrame:
        """The analytic sweep, plus OpenSees rows at `spot_points` values of `spot_axis`."""
        grid = Sweep(name, motion=motion, bridge=bridge or {}, options=options or {},
                     variant=self.variant, base=self.base)
        table = run_sweep(grid, executor=self.executor, cache=self.cache,
                          progress=self.progress)
        if self.opensees and spot_axis is not None:
            part = "motion" if spot_axis in motion else "bridge"
            values = getattr(grid, part)[spot_axis]
            picks = [values[i] for i in np.linspace(0, len(values) - 1,
                                                    self.spot_points).round().astype(int)]
            axes = {"motion": dict(motion), "bridge": dict(bridge or {})}
            axes[part][spot_axis] = picks
            spot = Sweep(name + "-opensees", motion=axes["motion"], bridge=axes["bridge"],
                         options=options or {}, solver="opensees", variant=self.variant,
                         base=self.base)
            table = pd.concat([table, run_sweep(spot, executor=self.executor, cache=self.cache,
                                                progress=self.progress)], ignore_index=True)
        return table

    def histories(self, cases: list[Case]):
        return run_all(cases, progress=self.progress, executor=self.executor, desc="histories")


@dataclass
class StudyData:
    """What one study ran. table : its CSV (analytic rows, and OpenSees rows where spot
    checked: column `solver`); histories : the responses its figure draws; bridge : the
    bridge's own numbers its claims are read against (SI units, named with their unit)."""

    name: str
    table: pd.DataFrame
    histories: list = field(default_factory=list)
    bridge: dict = field(default_factory=dict)


def _shortest_flight(resp) -> float:
    """The shortest time [s] between a bearing's separation and its next re-contact, over
    the bearings of the response's piers (NaN if none)."""
    flights = [d - u for j in resp.piers
               for u, d in zip(resp.event_times("separation", j),
                               resp.event_times("recontact", j))]
    return min(flights) if flights else float("nan")


def _largest(resp, quantity: str) -> float:
    """The largest peak of `quantity` over the response's piers (the paper's one pier's on
    its bridge): the envelope a sweep's row gives on N spans (`compare.run.sweep`)."""
    return max(resp.peak(quantity, support=j) for j in resp.piers)


def _two_spans(ctx: "Context", name: str, why: str) -> None:
    """Refuse a study whose claims are about the paper's one span or one pier (`why`) on a
    bridge of more spans."""
    if ctx.bridge.n_spans != 2:
        raise ValueError(f"{name} {why}: a bridge of {ctx.bridge.n_spans} spans has more; the "
                         "other studies take it (their rows the envelope over its piers)")


# ---- §3.1 --------------------------------------------------------------------------------
def fig5(ctx: Context) -> StudyData:
    """Vertical and horizontal histories at T = 0.1, 0.2, 0.5 s (V/H = 0.65), and without
    the vertical excitation; histories: the three with it, then the three without."""
    with_v = [Case(ctx.bridge, GroundMotion.harmonic(T), "analytic") for T in FIG5_PERIODS]
    without = [Case(ctx.bridge, GroundMotion.harmonic(T, vh=0.0), "analytic")
               for T in FIG5_PERIODS]
    responses = ctx.histories(with_v + without)
    rows = []
    for i, T in enumerate(FIG5_PERIODS):
        full, hor = responses[i], responses[i + len(FIG5_PERIODS)]
        rows.append({"period_s": T,
                     "separations": len(full.event_times("separation")),
                     "shortest_flight_s": _shortest_flight(full),
                     "min_contact_force_MN": 1e-6 * min(
                         float(full.series("contact_force", j).min()) for j in full.piers),
                     "girder_peak_mm": 1e3 * _largest(full, "girder_y"),
                     "girder_peak_no_vertical_mm": 1e3 * _largest(hor, "girder_y"),
                     "bearing_peak_mm": 1e3 * _largest(full, "bearing_y")})
    return StudyData("fig5", pd.DataFrame(rows), responses)


def fig6_7(ctx: Context) -> StudyData:
    """Fixed V/H = 0.65 against the dynamic V/H of Eq 29 over T = 0.05-0.6 s."""
    return StudyData("fig6_7", ctx.sweep("fig6-7", motion={"period": PERIODS_6_7,
                                                           "vh": [0.65, "dynamic"]},
                                         spot_axis="period"))


def fig8(ctx: Context) -> StudyData:
    """Arrival-time difference t_cr = 0-0.2 s (T = 0.2 s, dynamic V/H), beside the peak
    without vertical excitation, d_max [m]."""
    table = ctx.sweep("fig8", motion={"period": [0.2], "vh": ["dynamic"], "delay": DELAYS_S},
                      spot_axis="delay")
    ref = ctx.sweep("fig8-novertical", motion={"period": [0.2], "vh": [0.0]})
    return StudyData("fig8", table, bridge={"d_max_m": float(ref.girder_y_m.iloc[0])})


def fig9_10(ctx: Context) -> StudyData:
    """Span L = 20-50 m with and without vertical excitation (T = 0.2 s, dynamic V/H), with
    each span's first horizontal contact-state period (column T1_horizontal_s), which says
    where the resonance is."""
    _two_spans(ctx, "fig9_10", "varies the paper's one span length")
    table = ctx.sweep("fig9-10", motion={"period": [0.2], "vh": ["dynamic", 0.0]},
                      bridge={"span": SPANS_M}, spot_axis="span")
    first = {L: float(periods(ctx.bridge.replace(span=L), "horizontal", "contact", 1)[0])
             for L in SPANS_M}
    table["T1_horizontal_s"] = table.span.map(first)
    return StudyData("fig9_10", table)


# ---- §3.2 --------------------------------------------------------------------------------
def fig11(ctx: Context) -> StudyData:
    """Pier-base moment over excitation periods (V/H = 0.65), beside M_u (Eq 32)."""
    _two_spans(ctx, "fig11", "reads the one pier's moment against its height and capacity")
    pier = ctx.bridge.pier(1)
    table = ctx.sweep("fig11", motion={"period": PERIODS_11_14}, spot_axis="period")
    return StudyData("fig11", table, bridge={
        "moment_capacity_N_m": moment_capacity(ctx.bridge),
        "pier_EI_N_m2": pier.pier_modulus * pier.pier_inertia, "pier_height_m": pier.pier_height})


def fig12(ctx: Context) -> StudyData:
    """Peak DCR_M with and without vertical motion over amplitudes (T = 0.25 s, V/H = 0.65)."""
    table = ctx.sweep("fig12", motion={"period": [0.25], "vh": [0.65, 0.0],
                                       "amplitude": [a * G for a in AMPLITUDES_G]},
                      spot_axis="amplitude")
    table["amplitude_g"] = (table.amplitude / G).round(4)
    return StudyData("fig12", table)


def fig13(ctx: Context) -> StudyData:
    """Collision-force history at T = 0.2 s: V/H = 1.5 (the verify report's shear-key case,
    drawn first so that its separations are shaded), 0.65 and the dynamic V/H."""
    options = {"shear_keys": True}
    cases = [Case(ctx.bridge, GroundMotion.harmonic(0.2, vh=vh), "analytic", options)
             for vh in FIG13_RATIOS]
    if ctx.opensees:
        cases += [Case(c.bridge, c.motion, "opensees", options) for c in cases]
    responses = ctx.histories(cases)
    rows = []
    for resp in responses:
        impacts, releases = resp.event_times("impact"), resp.event_times("release")
        rows.append({"solver": resp.solver, "vh": resp.meta["motion"]["vh"],
                     "collisions": len(impacts),
                     "first_impact_s": impacts[0] if impacts else float("nan"),
                     "first_release_s": releases[0] if releases else float("nan"),
                     "peak_force_MN": 1e-6 * _largest(resp, "shear_key_force"),
                     "bearing_peak_mm": 1e3 * _largest(resp, "bearing_y")})
    # the narrowest gap of the piers' keys: the first to close
    gap = min(ctx.bridge.pier(j).shear_key_gap for j in range(1, ctx.bridge.n_spans))
    return StudyData("fig13", pd.DataFrame(rows), responses[:len(FIG13_RATIOS)],
                     bridge={"shear_key_gap_m": gap})


def fig14(ctx: Context) -> StudyData:
    """Peak collision force over periods, with and without vertical motion (V/H = 0.65)."""
    return StudyData("fig14", ctx.sweep("fig14", motion={"period": PERIODS_11_14,
                                                         "vh": [0.65, 0.0]},
                                        options={"shear_keys": [True]}, spot_axis="period"))


def fig15(ctx: Context) -> StudyData:
    """Peak collision force against V_N (Eq 37) over amplitudes (T = 0.2 s, V/H = 0.65 and
    none)."""
    table = ctx.sweep("fig15", motion={"period": [0.2], "vh": [0.65, 0.0],
                                       "amplitude": [a * G for a in AMPLITUDES_15_G]},
                      options={"shear_keys": [True]}, spot_axis="amplitude")
    table["amplitude_g"] = (table.amplitude / G).round(4)
    # on several piers the envelope of the keys' forces meets the weakest key's capacity
    weakest = min(shear_key_capacity(ctx.bridge.pier(j)) for j in range(1, ctx.bridge.n_spans))
    return StudyData("fig15", table, bridge={"shear_key_capacity_N": weakest})


STUDIES: dict[str, Callable[[Context], StudyData]] = {
    "fig5": fig5, "fig6_7": fig6_7, "fig8": fig8, "fig9_10": fig9_10, "fig11": fig11,
    "fig12": fig12, "fig13": fig13, "fig14": fig14, "fig15": fig15,
}
