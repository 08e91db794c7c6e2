"""Eigen-analysis of the OpenSees model, keeping the modes a uniform ground motion excites.

The 3D model also has modes the analytic model leaves out by symmetry or direction
(antisymmetric girder modes, pier bending along the girder, torsion). A mode is kept for
`direction` when its kinetic energy lies mostly in that direction and its participation in
a uniform motion of that direction is not zero by symmetry. Both measures use the nodes'
tributary masses: they classify modes, they do not enter any result.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import openseespy.opensees as ops

from .model import Mesh, Model, build

DOF = {"horizontal": 2, "vertical": 3}


@dataclass(frozen=True)
class FEModes:
    """Modes of the model kept for one direction.

    omega : circular frequencies, ascending [rad/s]
    index : 1-based OpenSees mode numbers
    """

    omega: np.ndarray
    index: np.ndarray

    @property
    def periods(self) -> np.ndarray:
        return 2.0 * math.pi / self.omega


def classify(model: Model, count: int) -> tuple[np.ndarray, dict[str, list[int]]]:
    """Run `ops.eigen(count)`; return all omegas and the 1-based mode numbers per direction."""
    nodes = list(model.node_mass)
    mass = np.array([model.node_mass[n] for n in nodes])
    lam = np.asarray(ops.eigen("-fullGenLapack", count), dtype=float)
    kept: dict[str, list[int]] = {"horizontal": [], "vertical": []}
    for k in range(1, lam.size + 1):
        vec = np.array([ops.nodeEigenvector(n, k)[:3] for n in nodes])  # (nodes, 3)
        energy = (mass[:, None] * vec**2).sum(axis=0)
        total = energy.sum()
        if total == 0.0:
            continue
        for direction, dof in DOF.items():
            comp = vec[:, dof - 1]
            share = energy[dof - 1] / total
            participation = abs(mass @ comp) / math.sqrt(mass.sum() * energy[dof - 1] + 1e-300)
            if share > 0.5 and participation > 1e-6:
                kept[direction].append(k)
    return np.sqrt(np.abs(lam)), kept


def horizontal_modes(model: Model, count: int) -> tuple[int, set[int]]:
    """Run `ops.eigen(count)`; return the count and the 1-based numbers of the Y-dominant
    modes (symmetric or not), the ones modal damping gives zeta (DESIGN.md §7)."""
    nodes = list(model.node_mass)
    mass = np.array([model.node_mass[n] for n in nodes])
    lam = ops.eigen("-fullGenLapack", count)
    horizontal = set()
    for k in range(1, len(lam) + 1):
        vec = np.array([ops.nodeEigenvector(n, k)[:3] for n in nodes])
        energy = (mass[:, None] * vec**2).sum(axis=0)
        if energy.sum() > 0.0 and energy[1] / energy.sum() > 0.5:
            horizontal.add(k)
    return len(lam), horizontal


def modes(bridge, direction: str, state: str, n: int, mesh: Mesh) -> FEModes:
    """The n lowest excited modes of the model in `state` and `direction`."""
    model = build(bridge, mesh, bearing=(state == "contact"))
    count = 4 * n + 12
    while True:
        omega, kept = classify(model, count)
        if len(kept[direction]) >= n or count >= 2000:
            break
        count *= 2
    idx = np.array(kept[direction][:n])
    if idx.size < n:
        raise RuntimeError(f"only {idx.size} {direction} modes found among {count}")
    return FEModes(omega[idx - 1], idx)


def periods(bridge, direction: str, state: str, n: int = 5, **mesh) -> np.ndarray:
    """Periods [s], longest first, of the n lowest modes a uniform motion in `direction` excites.

    Parameters
    ----------
    bridge : bridge.Bridge
    direction : {"horizontal", "vertical"}
    state : {"contact", "separated"}
        Contact: the bearing joins girder and pier; separated: no bearing element.
    n : int
    **mesh
        Keywords of `fem.model.Mesh` (elements_per_span, pier_elements, mass).
    """
    if direction not in DOF:
        raise ValueError(f"direction must be one of {tuple(DOF)}, got {direction!r}")
    if state not in ("contact", "separated"):
        raise ValueError(f"state must be 'contact' or 'separated', got {state!r}")
    result = modes(bridge, direction, state, n, Mesh(**mesh))
    ops.wipe()
    return result.periods
