"""The ground motion as loads on the OpenSees model: the effective earthquake loads -M iota
formed once, and the ground accelerations as the load patterns that scale them."""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import openseespy.opensees as ops

from bridge import GroundMotion

from .model import Mesh, assembled_matrix, build


@lru_cache(maxsize=16)
def inertia_loads(bridge, mesh: Mesh = Mesh()) -> dict[str, tuple[tuple[int, tuple], ...]]:
    """The effective earthquake loads per unit ground acceleration [N per m/s2, N m per
    m/s2]: -M iota for a uniform unit acceleration iota in Y ("horizontal") and Z
    ("vertical"), as (node, 6 load components) pairs.

    They are what `UniformExcitation` applies, -sum_e M_e iota_e a_g(t) with each
    element's consistent mass and the nodal masses, supports included; the mass matrix
    comes from a free copy of the model (`GimmeMCK`, so the elements' coupling to the
    support degrees of freedom is kept). Applied as nodal loads scaled by a_g(t), they
    are formed once instead of at every step: UniformExcitation re-forms every element's
    consistent mass matrix at each step, which made up two thirds of a step's cost.
    """
    build(bridge, mesh, bearing=False, supports=False)
    mass, dofs = assembled_matrix()
    n = mass.shape[0]
    ops.wipe()
    loads = {}
    for direction, dof in (("horizontal", 1), ("vertical", 2)):
        iota = np.zeros(n)
        iota[[d[dof] for d in dofs.values()]] = 1.0
        force = -(mass @ iota)
        loads[direction] = tuple((node, tuple(float(force[d]) for d in dofs[node]))
                                 for node in sorted(dofs))
    return loads


def ground_series(motion: GroundMotion, t_grid: np.ndarray, loads: dict) -> None:
    """The ground motion as load patterns in Y (dir 2) and Z (dir 3): the `inertia_loads`
    scaled by the ground acceleration, the relative formulation of UniformExcitation.

    Each component as `GroundMotion.samples` gives it: a harmonic one sampled on `t_grid`
    [s], a record with its own samples. A component that is zero everywhere is left
    out: openseespy 3.7.1 returns NaN at the first step for a zero-factor series (docs/model.md §7).
    """
    for tag, direction in enumerate(("horizontal", "vertical"), start=1):
        if not motion.has(direction):
            continue
        t, a = motion.samples(direction, t_grid)
        steps = np.diff(t)
        if np.allclose(steps, steps[0], rtol=1e-9, atol=0.0):
            # uniform samples: '-dt' finds its interval directly; a '-time' series searches
            # from its start at every call, quadratic in the record length
            ops.timeSeries("Path", 10 + tag, "-dt", float(steps[0]), "-values", *a.tolist())
        else:
            ops.timeSeries("Path", 10 + tag, "-time", *t.tolist(), "-values", *a.tolist())
        ops.pattern("Plain", 10 + tag, 10 + tag)
        for node, force in loads[direction]:
            ops.load(node, *force)
