"""Transient OpenSees runs of the generated model, returning the shared `bridge.Response`.

Gravity is applied statically first; then the ground motion acts as UniformExcitation in Y
and Z (relative displacements), Newmark average acceleration, one analysis step per output
step (sub-stepped on non-convergence). Damping mirrors the analytic options: "modal" puts
zeta on the horizontal (Y) modes and none on the vertical ones through `ops.modalDamping`
(DESIGN.md §7); "dashpot" a viscous bearing with the same c_h as the analytic solver.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import asdict, dataclass

import numpy as np
import openseespy.opensees as ops

from analytic.solver import bearing_dashpot, output_times
from bridge import GroundMotion, Response

from .eigen import classify
from .model import Mesh, Model, apply_gravity, build

SWITCHING = ("none",)
DAMPING = ("modal", "dashpot", "none")


@dataclass(frozen=True)
class Options:
    """Options of `fem.solve` (validated on construction).

    switching : {"none"}
        "none": linear vertical spring and the horizontal bearing engaged throughout.
    damping : {"modal", "dashpot", "none"}
        As in `analytic.Options`.
    dt : float or None
        Output and analysis step [s]; default `motion.default_dt()` (T/200).
    substeps : int
        Analysis steps per output step (>= 1).
    modal_count : int
        Number of eigenmodes `ops.modalDamping` works on; the Y-dominant ones among them get
        zeta, the others 0.
    elements_per_span, pier_elements, mass
        Mesh (see `fem.model.Mesh`).
    max_halvings : int
        How many times a step that does not converge is halved before the run fails.
    """

    switching: str = "none"
    damping: str = "modal"
    dt: float | None = None
    substeps: int = 1
    modal_count: int = 40
    elements_per_span: int = 20
    pier_elements: int = 10
    mass: str = "consistent"
    max_halvings: int = 6

    def __post_init__(self) -> None:
        if self.switching not in SWITCHING:
            raise ValueError(f"switching must be one of {SWITCHING} in this version of fem.solve, "
                             f"got {self.switching!r}")
        if self.damping not in DAMPING:
            raise ValueError(f"damping must be one of {DAMPING}, got {self.damping!r}")
        if self.dt is not None and not (isinstance(self.dt, (int, float)) and self.dt > 0
                                        and math.isfinite(self.dt)):
            raise ValueError(f"dt must be a number > 0 [s], got {self.dt!r}")
        for name, low in (("substeps", 1), ("modal_count", 1), ("max_halvings", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
        Mesh(self.elements_per_span, self.pier_elements, self.mass)

    @property
    def mesh(self) -> Mesh:
        return Mesh(self.elements_per_span, self.pier_elements, self.mass)


class ConvergenceError(RuntimeError):
    """A transient step did not converge even after sub-stepping."""


def _ground_series(motion: GroundMotion, t_grid: np.ndarray) -> None:
    """UniformExcitation patterns in Y (dir 2) and Z (dir 3), sampled on `t_grid`.

    A component that is zero everywhere is left out: openseespy 3.7.1 returns NaN at the
    first step for a zero-factor series (DESIGN.md §7).
    """
    for tag, (direction, dof) in enumerate((("horizontal", 2), ("vertical", 3)), start=1):
        if not motion.has(direction):
            continue
        if motion.kind == "sampled":
            t, a = motion.time, motion.ag_v if direction == "vertical" else motion.ag_h
        else:
            t, a = t_grid, motion.acceleration(direction, t_grid)
        ops.timeSeries("Path", 10 + tag, "-time", *t.tolist(), "-values", *a.tolist())
        ops.pattern("UniformExcitation", 10 + tag, dof, "-accel", 10 + tag)


def _damping(bridge, model: Model, opts: Options) -> dict:
    if opts.damping != "modal":
        return {}
    omega, kept = classify(model, opts.modal_count)
    horizontal = set()
    # every Y-dominant mode gets zeta (symmetric or not), the others none
    for k in range(1, omega.size + 1):
        vec = np.array([ops.nodeEigenvector(n, k)[:3] for n in model.node_mass])
        mass = np.array(list(model.node_mass.values()))
        energy = (mass[:, None] * vec**2).sum(axis=0)
        if energy.sum() > 0 and energy[1] / energy.sum() > 0.5:
            horizontal.add(k)
    factors = [bridge.bearing_damping_ratio if k in horizontal else 0.0
               for k in range(1, omega.size + 1)]
    ops.modalDamping(*factors)
    return {"modal_damping_modes": int(omega.size), "damped_horizontal_modes": len(horizontal)}


def _analysis(modal: bool) -> None:
    """Linear model: factor the Newmark operator once. `ops.modalDamping` adds a dense damping
    matrix, which only the FullGeneral system keeps in the factorised operator (with a banded
    system the Linear algorithm would drop it, and Newton would need many iterations)."""
    ops.constraints("Plain")
    ops.numberer("RCM")
    ops.system("FullGeneral" if modal else "BandGeneral")
    ops.test("NormDispIncr", 1e-10, 50, 0)
    ops.algorithm("Linear", "-factorOnce")
    ops.integrator("Newmark", 0.5, 0.25)
    ops.analysis("Transient")


def _step(dt: float, substeps: int, max_halvings: int, t_now: float) -> int:
    """Advance one output step; on failure halve the sub-step. Returns the sub-steps used."""
    for level in range(max_halvings + 1):
        n = substeps * 2**level
        ok = True
        for _ in range(n):
            if ops.analyze(1, dt / n) != 0:
                ok = False
                break
        if ok:
            return n
        ops.revertToLastCommit()
        ops.setTime(t_now)
    raise ConvergenceError(f"OpenSees step at t = {t_now:.6f} s did not converge with "
                           f"{substeps * 2**max_halvings} sub-steps")


def solve(bridge, motion: GroundMotion, **options) -> Response:
    """Response of the OpenSees model of `bridge` to `motion`, in the shared `Response` form.

    Parameters
    ----------
    bridge : bridge.Bridge
    motion : bridge.GroundMotion
    **options
        Keywords of `fem.solver.Options`.
    """
    opts = Options(**options)
    start = _time.perf_counter()
    dt = opts.dt if opts.dt is not None else motion.default_dt()
    t_out = output_times(motion.t_end, dt)
    dashpot = bearing_dashpot(bridge) if opts.damping == "dashpot" else 0.0
    model = build(bridge, opts.mesh, bearing=True, vertical_spring="linear", dashpot=dashpot)
    apply_gravity(bridge, model)
    static_z = (ops.nodeDisp(model.girder_mid, 3), ops.nodeDisp(model.pier_top, 3))
    damping_info = _damping(bridge, model, opts)
    _ground_series(motion, t_out)
    _analysis(modal=opts.damping == "modal")

    cols = {k: np.empty(t_out.size) for k in ("girder_y", "pier_top_y", "girder_z", "pier_top_z",
                                                "contact_force", "pier_base_moment",
                                                "bearing_force_y")}

    def record(i: int) -> None:
        cols["girder_y"][i] = ops.nodeDisp(model.girder_mid, 2)
        cols["pier_top_y"][i] = ops.nodeDisp(model.pier_top, 2)
        cols["girder_z"][i] = ops.nodeDisp(model.girder_mid, 3) - static_z[0]
        cols["pier_top_z"][i] = ops.nodeDisp(model.pier_top, 3) - static_z[1]
        force = ops.eleResponse(model.bearing, "basicForce")
        cols["bearing_force_y"][i] = force[0]
        cols["contact_force"][i] = -force[1]
        # global end forces of the base element at its base node: Mx is the moment of the
        # pier bending in the Y-Z plane, positive as E_c I_c y''(0)
        cols["pier_base_moment"][i] = ops.eleResponse(model.base_element, "force")[3]

    record(0)
    substeps_used = []
    for i in range(1, t_out.size):
        substeps_used.append(_step(t_out[i] - t_out[i - 1], opts.substeps, opts.max_halvings,
                                   float(t_out[i - 1])))
        record(i)
    ops.wipe()

    n = t_out.size
    meta = {
        "solver": "opensees",
        "options": {**asdict(opts), "dt": dt},
        "bridge": bridge.to_dict(),
        "motion": motion.describe(),
        "events": [],
        "bearing_dashpot_N_s_per_m": dashpot,
        "max_substeps": int(max(substeps_used, default=opts.substeps)),
        "refined_steps": int(sum(s > opts.substeps for s in substeps_used)),
        "static_contact_force_N": float(cols["contact_force"][0]),
        "wall_time_s": _time.perf_counter() - start,
        **damping_info,
    }
    return Response.from_arrays(
        t_out, meta, girder_y=cols["girder_y"], pier_top_y=cols["pier_top_y"],
        bearing_y=cols["girder_y"] - cols["pier_top_y"], girder_z=cols["girder_z"],
        pier_top_z=cols["pier_top_z"], contact_force=cols["contact_force"],
        pier_base_moment=cols["pier_base_moment"], shear_key_force=np.zeros(n),
        state=np.full(n, "contact", dtype=object), coupling=np.full(n, "coupled", dtype=object),
        bearing_force_y=cols["bearing_force_y"])
