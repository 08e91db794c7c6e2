"""A brute-force finite-element reference for `analytic.continuous`: the same girder, piers,
cap masses and bearings meshed with Hermite beam elements (and linear bar elements for a
pier vertically), consistent mass, and solved as a generalised eigenproblem. Its
frequencies converge from above as the mesh is refined (h^4 for beams, h^2 for bars), and
the number of them below omega is what the Wittrick-Williams count must give."""
from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import eigsh

from analytic.members import PierBar, PierBending


def _beam(EI, m, h):
    k = EI / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                              [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    mm = m * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                 [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    return k, mm


def frequencies(structure, n: int, per_span: int = 60, per_pier: int = 60) -> np.ndarray:
    """The n lowest frequencies [rad/s] of `structure` (an `analytic.continuous.ContinuousGirder`)
    meshed with `per_span` elements per span and `per_pier` per pier."""
    blocks = []      # (indices, k, m) to assemble
    count = 0

    def new(k):
        nonlocal count
        out = list(range(count, count + k))
        count += k
        return out

    # girder nodes along its length: (w, theta) each
    nodes = [new(2) for _ in range(sum(per_span for _ in structure.spans) + 1)]
    held = []
    support_nodes = [0]
    for L in structure.spans:
        start = support_nodes[-1]
        for e in range(per_span):
            k, mm = _beam(structure.EI, structure.m, L / per_span)
            blocks.append((nodes[start + e] + nodes[start + e + 1], k, mm))
        support_nodes.append(start + per_span)
    springs = []
    for end, abutment in zip((support_nodes[0], support_nodes[-1]), structure.abutments):
        if abutment.K is None:
            held.append(nodes[end][0])
        elif abutment.engaged:
            springs.append((nodes[end][0], None, abutment.K))
    for node, support in zip(support_nodes[1:-1], structure.supports):
        pier = support.pier
        if pier is None:
            held.append(nodes[node][0])
            continue
        if isinstance(pier, PierBending):
            dofs = [new(2) for _ in range(per_pier + 1)]      # base to top: (u, theta)
            held += dofs[0]
            for e in range(per_pier):
                k, mm = _beam(pier.EI, pier.m, pier.H / per_pier)
                blocks.append((dofs[e] + dofs[e + 1], k, mm))
            top = dofs[-1][0]
        else:
            assert isinstance(pier, PierBar)
            dofs = [new(1) for _ in range(per_pier + 1)]
            held += dofs[0]
            h = pier.H / per_pier
            for e in range(per_pier):
                k = pier.EA / h * np.array([[1.0, -1.0], [-1.0, 1.0]])
                mm = pier.m * h / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
                blocks.append((dofs[e] + dofs[e + 1], k, mm))
            top = dofs[-1][0]
        blocks.append(([top], np.zeros((1, 1)), np.array([[pier.Ma]])))
        if support.engaged:
            springs.append((nodes[node][0], top, support.K))
    K, M = np.zeros((count, count)), np.zeros((count, count))
    for index, k, mm in blocks:
        K[np.ix_(index, index)] += k
        M[np.ix_(index, index)] += mm
    for a, b, stiffness in springs:
        K[a, a] += stiffness
        if b is not None:
            K[b, b] += stiffness
            K[a, b] -= stiffness
            K[b, a] -= stiffness
    free = np.setdiff1d(np.arange(count), held)
    K, M = K[np.ix_(free, free)], M[np.ix_(free, free)]
    # a congruence that keeps the eigenvalues and gives displacement and rotation rows one
    # size, without which round-off swamps the discretisation error on fine meshes
    d = 1.0 / np.sqrt(np.diag(K))
    K, M = sparse.csc_matrix(d[:, None] * K * d), sparse.csc_matrix(d[:, None] * M * d)
    # shift-invert about zero: the lowest frequencies as the largest eigenvalues of K^-1 M,
    # each to a round-off of its own size; a dense solver's is that of the highest mesh
    # frequency, which swamps the discretisation error beyond about 20 elements a span
    values = eigsh(K, k=n, M=M, sigma=0.0, which="LM", tol=1e-15)[0]
    return np.sqrt(np.clip(np.sort(values), 0.0, None))
