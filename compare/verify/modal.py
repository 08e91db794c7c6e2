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

import fem
import fem.eigen
from analytic.continuous import excited_shapes, static_reactions, structure
from bridge import Bridge

#: below this the two solvers' periods agree to their eigen-solvers' round-off [%]
ROUND_OFF_PCT = 1e-5
#: OpenSees' mesh error is at most this times the change on halving its elements: 4/3 for
#: the axial bar's h^2 convergence (16/15 for the beams' h^4), with a margin of 1.5
MESH_ERROR_FACTOR = 1.5 * 4.0 / 3.0
#: two modes are the same mode when their shapes on OpenSees' nodes agree to this modal
#: assurance criterion, (a . b)^2 / (|a|^2 |b|^2): the lowest modes of the bridges measured
#: pair at 0.999 and above, distinct modes below 0.4
SAME_MODE_MAC = 0.9
#: OpenSees' modes listed beyond the n compared: a mode the exact model does not have
#: shifts its list, so its n-th may be the exact model's (n - 1)-th
EXTRA_MODES = 3


def states(bridge: Bridge) -> list[str]:
    """The contact states compared: every bearing in contact, every interior support's
    bearing open, and for a multi-span bridge each bearing open alone (an abutment's too,
    on abutment bearings)."""
    bearings = sorted(bridge.bearing_supports)
    alone = [f"open {j}" for j in bearings] if len(bearings) > 1 else []
    return ["contact", "separated", *alone]


def pairs(mac: np.ndarray) -> dict[int, int]:
    """The modes of one list (rows of `mac`) paired with those of another (columns) by
    shape: the largest MAC first, each mode at most once, none below `SAME_MODE_MAC`."""
    found, mac = {}, np.array(mac, dtype=float)
    while mac.size and np.nanmax(mac) >= SAME_MODE_MAC:
        i, j = np.unravel_index(int(np.nanargmax(mac)), mac.shape)
        found[int(i)] = int(j)
        mac[i, :], mac[:, j] = -1.0, -1.0
    return found


def _paired(bridge, direction: str, state: str, n: int, meshes) -> tuple:
    """The n exact periods [s] of one direction and state, and per mesh of `meshes`
    OpenSees' on it: each exact mode's partner (its period [s], its number in OpenSees'
    list, their MAC; NaN where none), and OpenSees' modes in the compared range that pair
    with none (number, period [s]). The exact modes are found once, their shapes taken at
    each mesh's nodes."""
    found = [fem.eigen.mode_shapes(bridge, direction, state, n + EXTRA_MODES, mesh)
             for mesh in meshes]
    omega, exact = excited_shapes(structure(bridge, direction, state), n,
                                  *[fe.points for fe in found])
    shortest = 2.0 * np.pi / omega[-1]
    out = []
    for fe, shapes in zip(found, exact):
        mac = (shapes @ fe.shapes.T) ** 2
        paired = pairs(mac)
        partner = [(fe.periods[paired[k]], paired[k] + 1, mac[k, paired[k]]) if k in paired
                   else (np.nan, np.nan, float(np.max(mac[k]))) for k in range(n)]
        alone = [(j + 1, fe.periods[j]) for j in range(fe.periods.size)
                 if j not in paired.values() and fe.periods[j] >= shortest * (1.0 - 1e-9)]
        out.append((partner, alone))
    return 2.0 * np.pi / omega, out


def period_table(bridge: Bridge, n: int = 5) -> pd.DataFrame:
    """One row per direction, state and mode (1 .. n) that a uniform ground motion excites:
    both solvers' periods [s], OpenSees' also on twice the elements, each OpenSees mode the
    one whose shape on its nodes matches the exact mode's (`pairs`: the modal assurance
    criterion, `mac`), not the one at the same place in its list; their difference [%]
    (OpenSees relative to the exact), OpenSees' change on twice the elements [%] and
    `within_mesh_error`. A mode only OpenSees has within the range of the n exact ones
    gets a row of its own, `pairing` "OpenSees only" (its exact period NaN); an exact mode
    OpenSees does not have, "analytic only"."""
    coarse = fem.Mesh()
    fine = fem.Mesh(elements_per_span=2 * coarse.elements_per_span,
                    pier_elements=2 * coarse.pier_elements)
    rows = []
    for direction in ("horizontal", "vertical"):
        for state in states(bridge):
            exact, ((partner, alone), (finer, _)) = _paired(bridge, direction, state, n,
                                                             (coarse, fine))
            for k, (a, (f, number, mac), (f2, _, _)) in enumerate(zip(exact, partner, finer),
                                                                   start=1):
                rows.append(dict(direction=direction, state=state, mode=k,
                                 period_analytic_s=a, period_opensees_s=f,
                                 period_opensees_fine_s=f2, opensees_mode=number, mac=mac,
                                 pairing="both" if np.isfinite(f) else "analytic only"))
            for number, f in alone:
                rows.append(dict(direction=direction, state=state, mode=np.nan,
                                 period_analytic_s=np.nan, period_opensees_s=f,
                                 period_opensees_fine_s=np.nan, opensees_mode=number,
                                 mac=np.nan, pairing="OpenSees only"))
    table = pd.DataFrame(rows).astype({"mode": "Int64", "opensees_mode": "Int64"})
    table["difference_pct"] = 100.0 * (table.period_opensees_s / table.period_analytic_s - 1.0)
    table["mesh_change_pct"] = 100.0 * (table.period_opensees_s
                                        / table.period_opensees_fine_s - 1.0)
    table["within_mesh_error"] = within_mesh_error(table)
    return table


def within_mesh_error(table: pd.DataFrame) -> pd.Series:
    """Per row, whether the difference from the exact period is OpenSees' own mesh error:
    at most `MESH_ERROR_FACTOR` times its change on twice the elements, with the finer
    mesh the closer and the finer mesh's mode the same mode (paired with the same exact
    mode by shape), or below `ROUND_OFF_PCT`. The exact periods are then what the mesh
    converges to. A mode only one solver has is not (its difference is NaN)."""
    exact, coarse, fine = (table.period_analytic_s, table.period_opensees_s,
                           table.period_opensees_fine_s)
    difference = (100.0 * (coarse / exact - 1.0)).abs()
    change = (100.0 * (coarse / fine - 1.0)).abs()
    converging = (fine - exact).abs() <= (coarse - exact).abs()
    return (difference <= ROUND_OFF_PCT) | (converging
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
        """The largest |difference| of a paired mode's periods [%]."""
        return float(np.nanmax(np.abs(self.periods.difference_pct)))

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
        """The exact modes whose OpenSees partner's difference is not its mesh error, or
        that OpenSees does not have."""
        exact = self.periods[self.periods.pairing != "OpenSees only"]
        return exact[~exact.within_mesh_error.astype(bool)]

    @property
    def opensees_only(self) -> pd.DataFrame:
        """OpenSees' modes within the compared range that match no exact mode by shape."""
        return self.periods[self.periods.pairing == "OpenSees only"]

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
