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

from analytic.solver import DAMPING, SWITCHING, bearing_dashpot, make_options
from analytic.timegrid import check_step, default_step, output_times
from bridge import GroundMotion, Response
from bridge.capacity import demand_columns

from .model import Mesh, apply_gravity, build
from .stepping import Stepper, run_transient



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
    bearing : {"switched", "friction"}
        "switched" (default): the bearing whose springs follow the switching policy, the
        analytic model's idealisation. "friction": a flatSliderBearing that sticks (Coulomb
        coefficient `friction`) while loaded and carries nothing horizontally when the girder
        lifts, with no switching logic; it steps with Newton iterations (about ten times
        slower) and needs `switching="full"`. It shows what the idealisation costs.
    friction : float
        Coulomb coefficient of the friction bearing [-], 10 by default (it sticks).
    shear_keys : bool
        Model the two shear keys (cushion K_p beyond the gap d, Eq 34). Off by default: the
        analytic solver has no shear keys yet, and the matched comparison needs the same
        physics on both sides.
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
    shear_keys: bool = False
    bearing: str = "switched"
    friction: float = 10.0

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
        if self.bearing not in ("switched", "friction"):
            raise ValueError(f"bearing must be 'switched' or 'friction', got {self.bearing!r}")
        if self.bearing == "friction" and self.switching != "full":
            raise ValueError("bearing='friction' opens and closes by itself: it needs "
                             f"switching='full', got {self.switching!r}")
        if not (isinstance(self.friction, (int, float)) and self.friction > 0):
            raise ValueError(f"friction must be a number > 0, got {self.friction!r}")

    @property
    def mesh(self) -> Mesh:
        return Mesh(self.elements_per_span, self.pier_elements, self.mass)


@dataclass(frozen=True)
class Plan:
    """The time grids and derived constants of one run (shared with `fem.export`).

    dt : output step [s]; t_out : output times [s]; substeps : analysis steps per output
    step; series_grid : times [s] at which a harmonic motion is sampled; dashpot [N s/m].
    """

    dt: float
    t_out: np.ndarray
    substeps: int
    series_grid: np.ndarray
    dashpot: float

    @classmethod
    def of(cls, bridge, motion: GroundMotion, opts: Options) -> "Plan":
        dt = opts.dt if opts.dt is not None else default_step(bridge, motion)
        check_step(bridge, motion, dt)
        check_step(bridge, motion, opts.max_step, "max_step")
        substeps = max(1, math.ceil(dt / opts.max_step - 1e-9))
        dashpot = bearing_dashpot(bridge) if opts.damping == "dashpot" else 0.0
        return cls(dt, output_times(motion.t_end, dt), substeps,
                   output_times(motion.t_end, dt / substeps), dashpot)

    def stepper(self, bridge, model, opts: Options) -> Stepper:
        return Stepper(bridge, model, opts.switching,
                       bridge.bearing_damping_ratio if opts.damping == "modal" else None,
                       self.dashpot, opts.modal_count, opts.max_halvings)


def ground_series(motion: GroundMotion, t_grid: np.ndarray) -> None:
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
    opts = make_options(Options, options)
    start = _time.perf_counter()
    plan = Plan.of(bridge, motion, opts)
    model = build(bridge, opts.mesh, bearing=True, dashpot=plan.dashpot,
                  shear_keys=opts.shear_keys, bearing_kind=opts.bearing, friction=opts.friction)
    apply_gravity(bridge, model)
    static_z = (ops.nodeDisp(model.girder_mid, 3), ops.nodeDisp(model.pier_top, 3))
    stepper = plan.stepper(bridge, model, opts)
    damping_info = stepper.apply_modal_damping()
    ground_series(motion, plan.series_grid)
    cols = run_transient(stepper, plan.t_out, plan.substeps, static_z)
    ops.wipe()
    dt, t_out = plan.dt, plan.t_out

    dcr, capacities = demand_columns(bridge, cols["pier_base_moment"], cols["shear_key_force"],
                                     cols["contact_force"])
    meta = {
        "solver": "opensees",
        "options": {**asdict(opts), "dt": dt},
        "bridge": bridge.to_dict(),
        "motion": motion.describe(),
        "events": stepper.events,
        "bearing_dashpot_N_s_per_m": plan.dashpot,
        "static_contact_force_N": float(cols["contact_force"][0]),
        "stepping": {**stepper.summary(), "substeps": plan.substeps,
                     "analysis_step_s": plan.dt / plan.substeps},
        "wall_time_s": _time.perf_counter() - start,
        **damping_info,
        **capacities,
    }
    return Response.from_arrays(t_out, meta, bearing_y=cols["girder_y"] - cols["pier_top_y"],
                                **cols, **dcr)
