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
from functools import lru_cache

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


def free_dofs() -> int:
    """The degrees of freedom of the model in the domain that no support holds."""
    fixed = set(ops.getFixedNodes())
    return sum(6 - (len(ops.getFixedDOFs(n)) if n in fixed else 0) for n in ops.getNodeTags())


def eigen_analysis(model: Model, count: int):
    """Run `ops.eigen(count)` and read the translational eigenvectors of the nodes with
    mass: (omega^2 [rad2/s2] (k,), vectors (k, nodes, 3) in the order of `model.node_mass`,
    tributary masses [kg] (nodes,)).

    The lowest modes by ARPACK (shift-invert on the banded matrices: 22 ms for 40 modes at
    20 elements a span, 44 ms at 40, where LAPACK's dense generalized QZ takes 33 and 256 ms,
    eigenvalues equal to 1e-14); all of them, or nearly, by LAPACK, which ARPACK cannot
    give (it needs fewer modes than degrees of freedom, with room for its Krylov basis).
    """
    nodes = list(model.node_mass)
    mass = np.array([model.node_mass[n] for n in nodes])
    solver = "-genBandArpack" if 2 * count + 1 < free_dofs() else "-fullGenLapack"
    lam = np.asarray(ops.eigen(solver, count), dtype=float)
    vectors = np.array([[ops.nodeEigenvector(n, k)[:3] for n in nodes]
                        for k in range(1, lam.size + 1)])
    return np.abs(lam), vectors, mass


def mode_table(model: Model, count: int):
    """Run `ops.eigen(count)`; per mode, its kinetic-energy share and its participation in a
    uniform motion, in X, Y and Z (tributary masses).

    Returns (omega [rad/s] (k,), share (k, 3), participation (k, 3)).
    """
    omega2, vectors, mass = eigen_analysis(model, count)
    share = np.zeros((omega2.size, 3))
    participation = np.zeros((omega2.size, 3))
    for k, vec in enumerate(vectors):                                   # vec: (nodes, 3)
        energy = (mass[:, None] * vec**2).sum(axis=0)
        if energy.sum() == 0.0:
            continue
        share[k] = energy / energy.sum()
        participation[k] = np.abs(mass @ vec) / np.sqrt(mass.sum() * energy + 1e-300)
    return np.sqrt(omega2), share, participation


#: modes whose frequencies agree to this relative difference span one eigenspace: two
#: identical members (two piers of one height standing free) give equal eigenvalues to
#: round-off, and the eigen-solver an arbitrary basis of their eigenspace [-]
DEGENERATE = 1e-8


def eigenspaces(omega: np.ndarray) -> list[list[int]]:
    """The 0-based mode numbers grouped by eigenspace: consecutive modes (ascending omega
    [rad/s]) within `DEGENERATE` of the group's first."""
    groups: list[list[int]] = []
    for k, w in enumerate(omega):
        if groups and abs(w / omega[groups[-1][0]] - 1.0) <= DEGENERATE:
            groups[-1].append(k)
        else:
            groups.append([k])
    return groups


def classify(model: Model, count: int) -> tuple[np.ndarray, dict[str, list[int]]]:
    """All omegas [rad/s] and, per direction, the 1-based numbers of the modes a uniform
    motion in it excites (energy mostly in it, participation not zero by symmetry), one
    per eigenspace (`eigenspaces`), as the exact solver counts them
    (`analytic.continuous.excited_modes`). Of a degenerate eigenspace the eigen-solver
    returns any basis, and each of its vectors may participate where only one combination
    does (the two free piers moving together; apart they excite nothing): the eigenspace
    is one mode, kept by its vectors' participations combined (the root sum of their
    squares, the best combination's), its energy share the participation-weighted one, its
    number the first's."""
    omega, share, participation = mode_table(model, count)
    kept: dict[str, list[int]] = {direction: [] for direction in DOF}
    for group in eigenspaces(omega):
        for direction, dof in DOF.items():
            p = participation[group, dof - 1]
            weights = p**2 / np.sum(p**2) if np.sum(p**2) > 0.0 else np.full(p.size, 1 / p.size)
            if (float(weights @ share[group, dof - 1]) > 0.5
                    and float(np.sqrt(np.sum(p**2))) > 1e-6):
                kept[direction].append(group[0] + 1)
    return omega, kept


def damped_modes(model: Model, count: int) -> tuple[int, set[int], set[int]]:
    """The number of modes and the 1-based numbers of the Y-dominant and of the Z-dominant
    ones (symmetric or not): modal damping gives the first zeta (docs/model.md §7), the second
    `Bridge.vertical_damping_ratio`."""
    omega, share, _ = mode_table(model, count)
    return (omega.size, {k + 1 for k in range(omega.size) if share[k, 1] > 0.5},
            {k + 1 for k in range(omega.size) if share[k, 2] > 0.5})


def modes(bridge, direction: str, state: str, n: int, mesh: Mesh) -> FEModes:
    """The n lowest excited modes of the model in `state` and `direction` (the bearings
    that `Bridge.open_supports(state)` names left out)."""
    return _kept(bridge, direction, state, n, mesh)[0]


def _kept(bridge, direction: str, state: str, n: int, mesh: Mesh
          ) -> tuple[FEModes, Model, np.ndarray]:
    """`modes`, the model whose eigen-analysis is left in the domain and every omega of
    that analysis [rad/s]."""
    opened = bridge.open_supports(state)
    model = build(bridge, mesh, open_supports=opened)
    most = 6 * len(model.node_mass)         # every degree of freedom: all there are
    count = min(4 * n + 12, most)
    while True:
        omega, kept = classify(model, count)
        if len(kept[direction]) >= n or count >= most:
            break
        count = min(2 * count, most)
        # a second ops.eigen on the same domain fails (openseespy 3.7.1): build it anew
        ops.wipe()
        model = build(bridge, mesh, open_supports=opened)
    idx = np.array(kept[direction][:n])
    if idx.size < n:
        raise RuntimeError(f"only {idx.size} {direction} modes excited by a uniform motion found "
                           f"among all {count} modes of the {state} model")
    return FEModes(omega[idx - 1], idx), model, omega


@dataclass(frozen=True)
class ModeShapes:
    """Modes of the model kept for one direction, with their shapes on the members' nodes.

    omega : circular frequencies, ascending [rad/s]
    shapes : (modes, points) each mode's displacement in the direction at `points` [m],
        normalised to unit length
    points : per member, the nodes' positions along it [m]: each span's girder nodes from
        its left end (its end nodes included), then each pier's from its base (its base,
        fixed, left out), the order of `analytic.continuous.ContinuousGirder.member_fields`
    """

    omega: np.ndarray
    shapes: np.ndarray
    points: tuple

    @property
    def periods(self) -> np.ndarray:
        return 2.0 * math.pi / self.omega


def _member_nodes(bridge, model: Model) -> list[tuple[list[int], np.ndarray]]:
    """Each member's nodes and their positions along it [m] (`ModeShapes.points`)."""
    x = np.array([ops.nodeCoord(node)[0] for node in model.girder_nodes])
    ends = np.concatenate([[x[0]], x[0] + np.cumsum(bridge.spans)])
    members = []
    for i in range(bridge.n_spans):
        on = [k for k, xk in enumerate(x) if ends[i] - 1e-9 <= xk <= ends[i + 1] + 1e-9]
        members.append(([model.girder_nodes[k] for k in on], x[on] - ends[i]))
    for support in model.supports:
        base = ops.nodeCoord(support.pier_nodes[0])[2]
        nodes = list(support.pier_nodes[1:])
        members.append((nodes, np.array([ops.nodeCoord(nd)[2] - base for nd in nodes])))
    return members


def mode_shapes(bridge, direction: str, state: str, n: int, mesh: Mesh) -> ModeShapes:
    """The n lowest excited modes of the model in `state` and `direction` (`modes`) and
    their shapes on the members' nodes, for pairing them with the exact modes by shape
    (`compare.verify.modal`)."""
    found, model, omega = _kept(bridge, direction, state, n, mesh)
    members = _member_nodes(bridge, model)
    dof = DOF[direction] - 1
    at = [node for nodes, _ in members for node in nodes]
    massed = list(model.node_mass)
    mass = np.array([model.node_mass[node] for node in massed])
    groups = {group[0] + 1: group for group in eigenspaces(omega)}
    shapes = []
    for k in found.index:
        # of a degenerate eigenspace, the combination that carries its participation (the
        # one mode `classify` kept of it, and the one the exact solver returns)
        vectors = [np.array([ops.nodeEigenvector(node, g + 1)[dof] for node in at])
                   for g in groups[int(k)]]
        loads = [float(mass @ [ops.nodeEigenvector(node, g + 1)[dof] for node in massed])
                 for g in groups[int(k)]]
        shapes.append(sum(c * v for c, v in zip(loads, vectors)) if len(vectors) > 1
                      else vectors[0])
    ops.wipe()
    shapes = np.array(shapes)
    shapes /= np.linalg.norm(shapes, axis=1, keepdims=True)
    return ModeShapes(found.omega, shapes, tuple(x for _, x in members))


def periods(bridge, direction: str, state: str, n: int = 5, **mesh) -> np.ndarray:
    """Periods [s], longest first, of the n lowest modes a uniform motion in `direction` excites.

    Parameters
    ----------
    bridge : bridge.Bridge
    direction : {"horizontal", "vertical"}
    state : {"contact", "separated"}
        Contact: the bearing joins girder and pier; separated: no bearing element. A
        multi-span bridge's may also be "open 1,3": no bearing at those interior supports
        (counted from the left, from 1).
    n : int
    **mesh
        Keywords of `fem.model.Mesh` (elements_per_span, pier_elements, mass); a span of
        a multi-span bridge has elements in proportion to its length.
    """
    if direction not in DOF:
        raise ValueError(f"direction must be one of {tuple(DOF)}, got {direction!r}")
    result = modes(bridge, direction, state, n, Mesh(**mesh))
    ops.wipe()
    return result.periods


@lru_cache(maxsize=64)
def contact_period(bridge, mesh: Mesh, support: int = 0) -> float:
    """The period [s] of the vertical contact dynamics at the bearing: 2 pi / omega_c, with
    omega_c^2 the mean of the contact-state modes' omega_k^2 weighted by each mode's share
    of the static bearing flexibility, b_k^2 / (m_k omega_k^2) (b_k the mode's vertical
    bearing deformation, m_k its modal mass). All modes of the model take part: a stiff
    bearing puts its contact mode at the top of the spectrum. It matches the analytic
    model's (369 / 1150 / 3700 rad/s at K_z = 2e9 / 2e10 / 2e11 N/m). `support`: which
    bearing (0-based in `Bridge.bearing_supports`' order: a multi-span bridge has one per
    pier, then the abutments' on bearings). Cached per bridge, mesh and support."""
    model = build(bridge, mesh, bearing=True)
    omega2, vectors, mass = eigen_analysis(model, 6 * len(model.node_mass))
    ops.wipe()
    nodes, at = list(model.node_mass), model.bearings[support]
    below = at.pier_nodes[-1]
    # the ground under an abutment's bearing does not move
    bearing = vectors[:, nodes.index(at.girder_node), 2] - (
        vectors[:, nodes.index(below), 2] if below in nodes else 0.0)
    modal_mass = np.einsum("n,knd->k", mass, vectors**2)
    resolved = (modal_mass > 0.0) & (omega2 > 0.0)
    weights = np.zeros(omega2.size)
    weights[resolved] = bearing[resolved] ** 2 / (modal_mass[resolved] * omega2[resolved])
    omega_c = math.sqrt(float(weights @ omega2) / float(weights.sum()))
    return 2.0 * math.pi / omega_c
