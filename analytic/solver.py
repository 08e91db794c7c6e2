"""The state-switching semi-analytical solver (paper §2.2-2.5, DESIGN.md §4-6).

Data flow: the vertical problem is solved first (`analytic.vertical`), because it does not
depend on the horizontal one. Its contact force N(t) decides the contact state (Eq 1-2);
each switching instant is located inside the step on the exact solution
(`analytic.events`). The horizontal response (`analytic.horizontal`) is then integrated
state by state, the bearing's coupling following the contact history by the switching
policy and the shear-key impacts and releases (Eq 34) as further switches, the fields
carried across each switch by the mass-weighted projection of Eq 27-28 (lossless here, see
`analytic.basis`). Both directions run on one driver, `analytic.driver.drive`.

Between switches each state is linear and its modal equations are integrated exactly
(`analytic.propagate`, driven piece by piece of the ground motion by `analytic.pieces`),
so the only approximations are the number of modes and the switching model itself.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from bridge import GroundMotion, Response
from bridge import checks
from bridge.contract import Solver, SolverOptions, assemble_response
from bridge.timegrid import RESOLVED_MODES, check_step, output_times, step_limit
from bridge.timegrid import default_step as _default_step

from .horizontal import solve_horizontal
from .members import members
from .modes import contact_frequencies, periods
from .vertical import solve_vertical


@dataclass(frozen=True)
class Options(SolverOptions):
    """Options of `analytic.solve` (validated on construction): those of
    `bridge.contract.SolverOptions` (switching, damping, dt, shear_keys) and

    n_modes : int
        Exact modes per state and member, 5 by default as in the paper. With the static
        shapes in the trial space that is converged: at the baseline, T = 0.2 s, every peak
        is within 0.2 % of the 20-mode result and the switching instants within 1e-4 s
        (reports/convergence_modes.md).
    vertical_damping : float
        Modal damping ratio of the vertical modes [-]; 0 by default (DESIGN.md §4).

    The "dashpot" damping projects c_h (`bearing_dashpot`) onto the modes of each state.
    Switching instants are located independently of the output step `dt`.
    """

    n_modes: int = 5
    vertical_damping: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        checks.integer("Options", "n_modes", self.n_modes, 1, 60)
        object.__setattr__(self, "vertical_damping", checks.real(
            "Options", "vertical_damping", self.vertical_damping, low=0.0, high=1.0))


def bearing_dashpot(bridge) -> float:
    """Bearing dashpot c_h [N s/m]: 2 zeta K_h / omega_1 (assumed; the paper gives only zeta).

    The loss factor of the Kelvin-Voigt bearing equals 2 zeta at the first horizontal
    contact-state frequency omega_1 (the exact one, Eq 13).
    """
    girder, pier, K = members(bridge, "horizontal")
    omega1 = contact_frequencies(girder, pier, K, 1)[0]
    return 2.0 * bridge.bearing_damping_ratio * bridge.bearing_kh / omega1


@lru_cache(maxsize=64)
def coarsest_step(bridge) -> float:
    """The largest output step [s]: a quarter of the shortest period among the five lowest
    exact modes of every state and direction (`bridge.timegrid.step_limit`)."""
    return step_limit(min(float(np.min(periods(bridge, d, s, RESOLVED_MODES)))
                          for d in ("horizontal", "vertical") for s in ("contact", "separated")))


def default_step(bridge, motion: GroundMotion) -> float:
    """The output step [s] when none is given (`bridge.timegrid.default_step`)."""
    return _default_step(coarsest_step(bridge), motion)


def solve(bridge, motion: GroundMotion, **options) -> Response:
    """Response of `bridge` to `motion` by the state-switching semi-analytical method.

    Parameters
    ----------
    bridge : bridge.Bridge
    motion : bridge.GroundMotion
    **options
        Keywords of `Options`: switching ("full"), damping ("modal"), dt, shear_keys
        (False), n_modes (5), vertical_damping (0).

    Returns
    -------
    bridge.Response
        Columns of `bridge.COLUMNS` (and `horizontal_energy` [J]) on the grid 0, dt, ...
        t_end; meta["events"] lists the separations, re-contacts and shear-key impacts and
        releases (`bridge.contract.Event`), each located to about 1e-12 s.
    """
    opts = Options.from_keywords(options)
    start = _time.perf_counter()
    dt = opts.dt if opts.dt is not None else default_step(bridge, motion)
    check_step(coarsest_step(bridge), motion, dt)
    t_out = output_times(motion.t_end, dt)
    vertical = solve_vertical(bridge, motion, opts.n_modes, opts.vertical_damping,
                              opts.switching, t_out)
    dashpot = bearing_dashpot(bridge)
    horizontal, coupling, switches, key_events = solve_horizontal(
        bridge, motion, opts.n_modes, opts.damping, dashpot, opts.shear_keys, opts.switching,
        vertical.intervals, t_out)
    columns = dict(
        girder_y=horizontal["girder_y"], pier_top_y=horizontal["pier_top_y"],
        girder_z=vertical.girder_z, pier_top_z=vertical.pier_top_z,
        contact_force=vertical.contact_force, pier_base_moment=horizontal["pier_base_moment"],
        shear_key_force=horizontal["shear_key_force"], state=vertical.state,
        coupling=coupling, bearing_force_y=horizontal["bearing_force_y"],
        horizontal_energy=horizontal["energy"])
    return assemble_response(
        "analytic", bridge, motion, opts, dt, t_out, columns, vertical.events + key_events,
        static_contact_force_N=vertical.static_force, bearing_dashpot_N_s_per_m=dashpot,
        contact_intervals=[(float(a), float(b), s) for a, b, s in vertical.intervals],
        horizontal_switches=switches, wall_time_s=_time.perf_counter() - start)


SOLVER = Solver("analytic", Options, solve, default_step)
