"""The state-switching semi-analytical solver (paper §2.2-2.5, docs/model.md §4-6): its
options, its limits and its entry point. One model solves every bridge, the paper's two
spans included (`analytic.solve_bridge`).

Data flow: the vertical problem is solved first (`analytic.vertical`), because it
does not depend on the horizontal one. Each bearing's contact force N_j(t) decides its
contact state (Eq 1-2); each switching instant is located inside the step on the exact
solution (`analytic.events`). The horizontal response (`analytic.horizontal`) is
then integrated state by state, each bearing's coupling following its contact history by
the switching policy and the shear-key impacts and releases (Eq 34) as further switches,
the fields carried across each switch by the mass-weighted projection of Eq 27-28
(lossless here, see `analytic.trial`). Both directions run on one driver,
`analytic.driver.drive`.

Between switches each state is linear and its modal equations are integrated exactly
(`analytic.propagate`, driven piece by piece of the ground motion by `analytic.pieces`),
so the only approximations are the number of modes and the switching model itself.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from bridge import GroundMotion, Response
from bridge import checks
from bridge.contract import Solver, SolverOptions, check_problem
from bridge.timegrid import RESOLVED_MODES, check_step, step_limit
from bridge.timegrid import default_step as _default_step

from . import solve_bridge
from .continuous import periods


#: The most exact modes per state and member the solver takes.
MAX_MODES = 60
#: The vertical contact dynamics are resolved with n modes when 2n modes give the same
#: separations and re-contacts, each within one output step, and a peak contact force
#: within this relative difference [-].
MODAL_TOLERANCE = 0.02
#: A solution without separations whose contact force never falls below this fraction of
#: the static one is linear in contact throughout and needs no check [-].
CONTACT_MARGIN = 0.1


@dataclass(frozen=True)
class Options(SolverOptions):
    """Options of `analytic.solve` (validated on construction): those of
    `bridge.contract.SolverOptions` (switching, damping, dt, shear_keys) and

    n_modes : int
        Exact modes per state and member, 5 by default as in the paper. With the static
        shapes in the trial space that is converged: at the baseline, T = 0.2 s, every peak
        is within 0.2 % of the 20-mode result and the switching instants within 1e-4 s
        (reports/convergence_modes.md).
    modal_check : bool
        Check that the vertical contact dynamics are resolved (`resolve_vertical`): every
        landing is an impact, and a stiff bearing puts it beyond the retained modes. On by
        default; False skips the check, and `meta["converged"]` says it was not made.

    The "dashpot" damping projects each bearing's c_h (`analytic.horizontal.bearing_dashpots`)
    onto the modes of each state.
    Switching instants are located independently of the output step `dt`.
    """

    n_modes: int = 5
    modal_check: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        checks.integer("Options", "n_modes", self.n_modes, 1, MAX_MODES)
        checks.flag("Options", "modal_check", self.modal_check)


@lru_cache(maxsize=64)
def coarsest_step(bridge) -> float:
    """The largest output step [s]: a quarter of the shortest period among the five lowest
    exact modes of every state and direction (`bridge.timegrid.step_limit`)."""
    return step_limit(min(float(np.min(periods(bridge, d, s, RESOLVED_MODES)))
                          for d in ("horizontal", "vertical") for s in ("contact", "separated")))


def default_step(bridge, motion: GroundMotion, options: Options | None = None) -> float:
    """The output step [s] when none is given (`bridge.timegrid.default_step`); it does
    not depend on the `options`."""
    return _default_step(coarsest_step(bridge), motion)


#: the relative input change with which the modal check measures how far ahead a vertical
#: solution is predictable at all (its bounce sequence against itself) [-]
PERTURBATION = 1e-6


#: the modal check's limits by name, as `analytic.solve_bridge` takes them
MODAL_CHECK = dict(MODAL_TOLERANCE=MODAL_TOLERANCE, MAX_MODES=MAX_MODES,
                   CONTACT_MARGIN=CONTACT_MARGIN, PERTURBATION=PERTURBATION)


def solve(bridge, motion: GroundMotion, **options) -> Response:
    """Response of `bridge` to `motion` by the state-switching semi-analytical method.

    Parameters
    ----------
    bridge : bridge.Bridge
    motion : bridge.GroundMotion
    **options
        Keywords of `Options`: switching ("full"), damping ("modal"), dt, shear_keys
        (False), n_modes (5), modal_check (True). The vertical modes are damped by
        `bridge.vertical_damping_ratio` (closed form, as the horizontal ones) with
        damping="modal".

    Every bridge is solved by the one model of `analytic.solve_bridge`; its response's
    columns follow the bridge's layout (`bridge.columns.Layout.of`: per support,
    `<quantity>_<j>`, on several bearings; under the plain names on one, the paper's).

    Returns
    -------
    bridge.Response
        Columns of `bridge.COLUMNS` (and `horizontal_energy` [J], `vertical_energy` [J] and
        `vertical_damping_power` [W], `analytic.vertical.MultiVerticalResult`) on
        the grid 0, dt, ...
        t_end; meta["events"] lists the separations, re-contacts and shear-key impacts and
        releases (`bridge.contract.Event`), each located to about 1e-12 s;
        meta["backend"] says per direction which path ran: "compiled", "numpy: <why>"
        (numba absent or switched off) or "numpy, compiled search: <why the compiled loop
        did not run it>" (a motion of two record runs, ...), `analytic.switched.SwitchedRun`.
    """
    opts = Options.from_keywords(options)
    check_problem(bridge, motion, opts)
    dt = opts.dt if opts.dt is not None else default_step(bridge, motion)
    check_step(coarsest_step(bridge), motion, dt)
    return solve_bridge.solve(bridge, motion, opts, dt, MODAL_CHECK)


SOLVER = Solver("analytic", Options, solve, default_step)
