"""Transient OpenSees runs of the generated model, returning the shared `bridge.Response`.

Gravity is applied statically first; then the ground motion acts as UniformExcitation in Y
and Z (relative displacements), Newmark average acceleration, on the output grid (cut at
each bearing switch, see `fem.stepping`). Damping mirrors the analytic options: "modal" puts
zeta on the horizontal (Y) modes of the current state and none on the vertical ones through
`ops.modalDamping` (DESIGN.md §7); "dashpot" a viscous bearing with the analytic solver's c_h.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import asdict, dataclass

import numpy as np
import openseespy.opensees as ops

from analytic.solver import bearing_dashpot, output_times
from bridge import GroundMotion, Response

from .model import Mesh, apply_gravity, build
from .stepping import Stepper

SWITCHING = ("none", "paper", "full")
DAMPING = ("modal", "dashpot", "none")


@dataclass(frozen=True)
class Options:
    """Options of `fem.solve` (validated on construction).

    switching : {"full", "paper", "none"}
        The same policies as `analytic.Options.switching`, the same default ("full").
    damping : {"modal", "dashpot", "none"}
        As in `analytic.Options`.
    dt : float or None
        Output step [s]; default `motion.default_dt()` (T/200).
    max_step : float
        Largest analysis step [s]; each output step is cut into equal sub-steps no longer
        than this. 2.5e-4 s by default: every landing of the girder on the stiff bearing is
        an impact, and at T = 0.2 s a 1e-3 s step changes the sequence of landings (63
        switches instead of the converged 55) and the peak contact force by -6 %.
    modal_count : int
        Eigenmodes `ops.modalDamping` works on; the Y-dominant ones among them get zeta.
    elements_per_span, pier_elements, mass
        Mesh (see `fem.model.Mesh`).
    max_halvings : int
        How often a failing step is halved before the run stops with a `ConvergenceError`.
    """

    switching: str = "full"
    damping: str = "modal"
    dt: float | None = None
    max_step: float = 2.5e-4
    modal_count: int = 40
    elements_per_span: int = 20
    pier_elements: int = 10
    mass: str = "consistent"
    max_halvings: int = 6

    def __post_init__(self) -> None:
        if self.switching not in SWITCHING:
            raise ValueError(f"switching must be one of {SWITCHING}, got {self.switching!r}")
        if self.damping not in DAMPING:
            raise ValueError(f"damping must be one of {DAMPING}, got {self.damping!r}")
        if self.dt is not None and not (isinstance(self.dt, (int, float)) and self.dt > 0
                                        and math.isfinite(self.dt)):
            raise ValueError(f"dt must be a number > 0 [s], got {self.dt!r}")
        if not (isinstance(self.max_step, (int, float)) and self.max_step > 0
                and math.isfinite(self.max_step)):
            raise ValueError(f"max_step must be a number > 0 [s], got {self.max_step!r}")
        for name, low in (("modal_count", 1), ("max_halvings", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
        self.mesh  # validates the mesh fields

    @property
    def mesh(self) -> Mesh:
        return Mesh(self.elements_per_span, self.pier_elements, self.mass)


def _ground_series(motion: GroundMotion, t_grid: np.ndarray) -> None:
    """UniformExcitation patterns in Y (dir 2) and Z (dir 3).

    A harmonic component is sampled on `t_grid` (Newmark sees the load only at step ends);
    a record is passed with its own samples. A component that is zero everywhere is left
    out: openseespy 3.7.1 returns NaN at the first step for a zero-factor series (DESIGN.md §7).
    """
    for tag, (direction, dof) in enumerate((("horizontal", 2), ("vertical", 3)), start=1):
        if not motion.has(direction):
            continue
        if motion.kind == "sampled":
            t, a = motion.time, motion.ag_v if direction == "vertical" else motion.ag_h
        else:
            t, a = t_grid, motion.acceleration(direction, t_grid)
        steps = np.diff(t)
        if np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
            # uniform samples: '-dt' finds its interval directly; a '-time' series searches
            # from its start at every call, quadratic in the record length
            ops.timeSeries("Path", 10 + tag, "-dt", float(steps[0]), "-values", *a.tolist())
        else:
            ops.timeSeries("Path", 10 + tag, "-time", *t.tolist(), "-values", *a.tolist())
        ops.pattern("UniformExcitation", 10 + tag, dof, "-accel", 10 + tag)


def solve(bridge, motion: GroundMotion, **options) -> Response:
    """Response of the OpenSees model of `bridge` to `motion`, in the shared `Response` form.

    Parameters
    ----------
    bridge : bridge.Bridge
    motion : bridge.GroundMotion
    **options
        Keywords of `fem.solver.Options`.

    Returns
    -------
    bridge.Response
        meta["events"] lists the bearing switches (time [s], kind, and whether the step
        prediction missed it and it was switched late, at the end of its step).
    """
    opts = Options(**options)
    start = _time.perf_counter()
    dt = opts.dt if opts.dt is not None else motion.default_dt()
    t_out = output_times(motion.t_end, dt)
    dashpot = bearing_dashpot(bridge) if opts.damping == "dashpot" else 0.0
    model = build(bridge, opts.mesh, bearing=True, dashpot=dashpot)
    apply_gravity(bridge, model)
    static_z = (ops.nodeDisp(model.girder_mid, 3), ops.nodeDisp(model.pier_top, 3))
    stepper = Stepper(bridge, model, opts.switching,
                      bridge.bearing_damping_ratio if opts.damping == "modal" else None,
                      dashpot, opts.modal_count, opts.max_halvings)
    damping_info = stepper.apply_modal_damping()
    substeps = max(1, math.ceil(dt / opts.max_step - 1e-9))
    _ground_series(motion, output_times(motion.t_end, dt / substeps))

    names = ("girder_y", "pier_top_y", "girder_z", "pier_top_z", "contact_force",
             "pier_base_moment", "bearing_force_y")
    cols = {k: np.empty(t_out.size) for k in names}
    state = np.empty(t_out.size, dtype=object)
    coupling = np.empty(t_out.size, dtype=object)

    def record(i: int) -> None:
        cols["girder_y"][i] = ops.nodeDisp(model.girder_mid, 2)
        cols["pier_top_y"][i] = ops.nodeDisp(model.pier_top, 2)
        cols["girder_z"][i] = ops.nodeDisp(model.girder_mid, 3) - static_z[0]
        cols["pier_top_z"][i] = ops.nodeDisp(model.pier_top, 3) - static_z[1]
        force = ops.eleResponse(model.bearing, "basicForce")
        cols["bearing_force_y"][i] = force[0]
        cols["contact_force"][i] = -force[1]
        # global end forces of the base element at its base node: Mx is the moment of the
        # pier bending in the Y-Z plane, positive as E_c I_c y''(0) (checked in the tests)
        cols["pier_base_moment"][i] = ops.eleResponse(model.base_element, "force")[3]
        state[i] = stepper.vertical
        coupling[i] = "coupled" if stepper.coupled else "decoupled"

    record(0)
    h = dt / substeps
    for i in range(1, t_out.size):
        for k in range(substeps):
            stepper.advance(t_out[i - 1] + k * h, h)
        record(i)
    ops.wipe()

    meta = {
        "solver": "opensees",
        "options": {**asdict(opts), "dt": dt},
        "bridge": bridge.to_dict(),
        "motion": motion.describe(),
        "events": stepper.events,
        "bearing_dashpot_N_s_per_m": dashpot,
        "static_contact_force_N": float(cols["contact_force"][0]),
        "stepping": {**stepper.summary(), "substeps": substeps, "analysis_step_s": h},
        "wall_time_s": _time.perf_counter() - start,
        **damping_info,
    }
    return Response.from_arrays(
        t_out, meta, girder_y=cols["girder_y"], pier_top_y=cols["pier_top_y"],
        bearing_y=cols["girder_y"] - cols["pier_top_y"], girder_z=cols["girder_z"],
        pier_top_z=cols["pier_top_z"], contact_force=cols["contact_force"],
        pier_base_moment=cols["pier_base_moment"], shear_key_force=np.zeros(t_out.size),
        state=state, coupling=coupling, bearing_force_y=cols["bearing_force_y"])
