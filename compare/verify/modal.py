"""The modal verification of a bridge of any number of spans: both solvers' natural periods
in every contact state worth naming, and their static bearing forces under gravity.

For a multi-span bridge this is what both solvers compute today (their time integration
takes two spans); for the paper's bridge it checks the two-span model's periods against
OpenSees as well. The rows are data: `compare.render.modes_page` words and writes them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

import analytic
import fem
from analytic.continuous import static_reactions
from bridge import Bridge

#: below this the two solvers' periods agree to their eigen-solvers' round-off [%]
ROUND_OFF_PCT = 1e-5
#: OpenSees' mesh error is at most this times the change on halving its elements: 4/3 for
#: the axial bar's h^2 convergence (16/15 for the beams' h^4), with a margin of 1.5
MESH_ERROR_FACTOR = 1.5 * 4.0 / 3.0
#: a k-th period that moves by more than this on twice the elements is not the same mode
#: on the two meshes (one list has a mode the other lacks), whose change says nothing
#: about the mesh error: the lowest modes move by well under 0.01 % [%]
SAME_MODE_PCT = 5.0


def states(bridge: Bridge) -> list[str]:
    """The contact states compared: every bearing in contact, every interior support's
    bearing open, and for a multi-span bridge each bearing open alone (an abutment's too,
    on abutment bearings)."""
    bearings = sorted(bridge.bearing_supports)
    alone = [f"open {j}" for j in bearings] if len(bearings) > 1 else []
    return ["contact", "separated", *alone]


def period_table(bridge: Bridge, n: int = 5) -> pd.DataFrame:
    """One row per direction, state and mode (1 .. n) that a uniform ground motion excites:
    both solvers' periods [s], OpenSees' also on twice the elements, their difference [%]
    (OpenSees relative to the exact), OpenSees' change on twice the elements [%] and
    `within_mesh_error`."""
    coarse = fem.Mesh()
    fine = dict(elements_per_span=2 * coarse.elements_per_span,
                pier_elements=2 * coarse.pier_elements)
    rows = []
    for direction in ("horizontal", "vertical"):
        for state in states(bridge):
            exact = analytic.periods(bridge, direction, state, n)
            opensees = fem.periods(bridge, direction, state, n)
            finer = fem.periods(bridge, direction, state, n, **fine)
            for k, (a, f, f2) in enumerate(zip(exact, opensees, finer), start=1):
                rows.append(dict(direction=direction, state=state, mode=k, period_analytic_s=a,
                                 period_opensees_s=f, period_opensees_fine_s=f2))
    table = pd.DataFrame(rows)
    table["difference_pct"] = 100.0 * (table.period_opensees_s / table.period_analytic_s - 1.0)
    table["mesh_change_pct"] = 100.0 * (table.period_opensees_s
                                        / table.period_opensees_fine_s - 1.0)
    table["within_mesh_error"] = within_mesh_error(table)
    return table


def within_mesh_error(table: pd.DataFrame) -> pd.Series:
    """Per row, whether the difference from the exact period is OpenSees' own mesh error:
    at most `MESH_ERROR_FACTOR` times its change on twice the elements with the finer mesh
    the closer and the two meshes' k-th modes the same mode (a change within
    `SAME_MODE_PCT`), or below `ROUND_OFF_PCT`. The exact periods are then what the mesh
    converges to."""
    exact, coarse, fine = (table.period_analytic_s, table.period_opensees_s,
                           table.period_opensees_fine_s)
    difference = (100.0 * (coarse / exact - 1.0)).abs()
    change = (100.0 * (coarse / fine - 1.0)).abs()
    converging = (fine - exact).abs() <= (coarse - exact).abs()
    same_mode = change <= SAME_MODE_PCT
    return (difference <= ROUND_OFF_PCT) | (converging & same_mode
                                            & (difference <= MESH_ERROR_FACTOR * change))


def static_table(bridge: Bridge) -> pd.DataFrame:
    """One row per support under gravity (abutments and piers, left to right): both
    solvers' vertical reaction [N] (a pier's: its bearing's compression force) and their
    difference [%]."""
    (an, an_ends), (fe, fe_ends) = static_reactions(bridge), fem.static_reactions(bridge)
    names = ["left abutment", *[f"pier {j}" for j in range(1, bridge.n_spans)],
             "right abutment"]
    analytic_values = [an_ends[0], *an, an_ends[1]]
    opensees_values = [fe_ends[0], *fe, fe_ends[1]]
    return pd.DataFrame([dict(support=name, force_analytic_N=a, force_opensees_N=f,
                              difference_pct=100.0 * (f / a - 1.0))
                         for name, a, f in zip(names, analytic_values, opensees_values)])


@dataclass
class ModalResult:
    """bridge; periods : `period_table`; statics : `static_table`; weight_N : the girder's
    weight [N], which the reactions carry."""

    bridge: Bridge
    periods: pd.DataFrame
    statics: pd.DataFrame
    weight_N: float

    @property
    def worst_period_pct(self) -> float:
        return float(np.max(np.abs(self.periods.difference_pct)))

    @property
    def tensile_bearings(self) -> pd.DataFrame:
        """The static rows of compression-only bearings in tension at rest (the piers', and
        the abutments' where the girder rests on bearings there; a pinned abutment's
        reaction may pull): a state the bridge cannot be in, whose runs the solvers
        refuse."""
        bearings = self.statics.support.str.startswith("pier") | (
            self.bridge.abutment_bearings & self.statics.support.str.endswith("abutment"))
        return self.statics[bearings & (self.statics.force_analytic_N <= 0.0)]

    @property
    def outside(self) -> pd.DataFrame:
        """The period rows whose difference is not OpenSees' mesh error."""
        return self.periods[~self.periods.within_mesh_error]

    @property
    def carried(self) -> dict[str, float]:
        """How far each solver's reactions are from summing to the girder's weight, relative."""
        return {c: float(self.statics[c].sum() / self.weight_N - 1.0)
                for c in ("force_analytic_N", "force_opensees_N")}

    @property
    def passed(self) -> bool:
        """Whether every period's difference is OpenSees' mesh error, and both solvers'
        static reactions carry the girder's weight (to 1e-9) and agree (to 1e-6 %: the
        beam elements are exact for a uniform load at their nodes)."""
        return (self.outside.empty and all(abs(v) < 1e-9 for v in self.carried.values())
                and float(np.max(np.abs(self.statics.difference_pct))) < 1e-6)


def analyse(bridge: Bridge, n: int = 5) -> ModalResult:
    """Both solvers' periods and static reactions of `bridge`."""
    weight = bridge.girder_mass_per_length * bridge.gravity * sum(bridge.spans)
    return ModalResult(bridge, period_table(bridge, n), static_table(bridge), weight)
