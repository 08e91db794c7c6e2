"""The trial space shared by the two states of one direction, and each state's modes in it.

Why: the paper's Eq 27-28 carry the displacement and velocity fields across a switch by
projecting them onto the new state's modes. With a truncated set of modes that projection
loses part of the field, so displacement and velocity jump at the switch (by about 1/n^3 at
the bearing). Here both states work in one space V spanned by

    the n exact contact modes, the n exact modes of each separated member,
    and the static shapes of both states under a uniform acceleration load,

and each state's modes are the Rayleigh-Ritz modes of its own stiffness in V. Because V holds
the exact modes of a state, those come out of the Ritz problem unchanged (the lowest n of the
state are exact); the other Ritz modes are a static correction, so quasi-static load paths
(gravity, N_0) are exact too. The projection of Eq 28 between the two states' modes is then
lossless: Eq 27 (continuity) holds to round-off at every switch. This departs from the paper,
which projects onto 5 modes per state and does not say how much that projection loses.

Stiffness entries need no second-derivative integrals. With a_S the strain energy bilinear
form of state S and K_S its bearing stiffness (K in contact, 0 separated),
a_S(u, v) = a_T(u, v) + (K_S - K_T) b(u) b(v) with b the bearing deformation; and for an
exact mode e of state T, a_T(e, v) = omega_e^2 m(e, v); for a static shape r_T of state T,
a_T(r_T, v) = m(1, v).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .members import members
from .modes import STATES, Fields, MassMetric, exact_modes, metric_for, static_field

#: Directions of V whose Gram eigenvalue is below this fraction of the largest are dropped.
#: Dropping more loses parts of the exact functions: at 1e-11 the static contact force of the
#: 10-mode space is off by 3e-8 and the 5-mode switching sequence is no longer converged.
GRAM_CUTOFF = 1e-14


@dataclass(frozen=True)
class TrialSpace:
    """The functions spanning V for one direction, with their defining properties.

    fields : the functions, each mass-normalized
    home : for each function, the state whose eigen/static relation it satisfies
    eigenvalue : omega^2 [rad2/s2] for an exact mode, NaN for a static shape
    load_scale : for a static shape r/|r|, 1/|r|, so that a_T(e, v) = load_scale m(1, v)
    """

    direction: str
    n: int
    metric: MassMetric
    fields: Fields
    home: tuple[str, ...]
    eigenvalue: np.ndarray
    load_scale: np.ndarray
    bearing_stiffness: float
    gram: np.ndarray
    orthonormal: np.ndarray

    @staticmethod
    def orthonormalize(gram: np.ndarray) -> np.ndarray:
        """T with T^T G T = I over the well-conditioned part of V (shared by both states).

        Directions whose Gram eigenvalue is below GRAM_CUTOFF of the largest are dropped: the
        trial functions span them twice over (K -> 0 makes the contact modes the separated
        ones, high contact modes are nearly member modes).
        """
        evals, evecs = np.linalg.eigh(gram)
        keep = evals > GRAM_CUTOFF * evals.max()
        return evecs[:, keep] / np.sqrt(evals[keep])


@dataclass(frozen=True)
class StateModes:
    """Ritz modes of one state in the shared trial space, mass-orthonormal.

    omega : (r,) circular frequencies, ascending [rad/s]
    coef : (f, r) coefficients over the trial functions
    fields : the mode shapes
    participation : (r,) Gamma_k = m(1, phi_k) [kg], the load of a unit ground acceleration
    bearing : (r,) b(phi_k) = phi_k(girder, 0) - phi_k(pier, H), bearing deformation per mode
    rotation : (k, r) the modes in the orthonormal coordinates of the trial space, coef = T rotation
    """

    direction: str
    state: str
    omega: np.ndarray
    coef: np.ndarray
    fields: Fields
    participation: np.ndarray
    bearing: np.ndarray
    rotation: np.ndarray


def trial_space(bridge, direction: str, n: int) -> TrialSpace:
    """V for `direction` with n exact modes per state and member (cached per bridge)."""
    return _trial_space(bridge, direction, int(n))


@lru_cache(maxsize=64)
def _trial_space(bridge, direction: str, n: int) -> TrialSpace:
    metric = metric_for(bridge, direction, n)
    parts, home, lam, scale = [], [], [], []
    for state in STATES:
        modes = exact_modes(bridge, direction, state, n, metric)
        parts.append(modes.fields)
        home += [state] * modes.fields.count
        lam.append(modes.omega**2)
        scale.append(np.full(modes.fields.count, np.nan))
    for state in STATES:
        shape, _ = static_field(bridge, direction, state, metric)
        norm = np.sqrt(metric.gram(shape, shape)[0, 0])
        parts.append(shape.combine(np.array([[1.0 / norm]])))
        home.append(state)
        lam.append(np.array([np.nan]))
        scale.append(np.array([1.0 / norm]))
    _, _, K = members(bridge, direction)
    fields = Fields.stack(parts)
    gram = metric.gram(fields, fields)
    return TrialSpace(direction, n, metric, fields, tuple(home), np.concatenate(lam),
                      np.concatenate(scale), K, gram, TrialSpace.orthonormalize(gram))


def stiffness(space: TrialSpace, state: str) -> np.ndarray:
    """The stiffness matrix a_S(e_i, e_j) of `state` over the trial functions (module notes)."""
    K_state = space.bearing_stiffness if state == "contact" else 0.0
    gram = space.gram
    rigid = space.metric.rigid_overlap(space.fields)
    b = space.fields.bearing
    rows = np.empty_like(gram)
    for i, (home, lam, scale) in enumerate(zip(space.home, space.eigenvalue, space.load_scale)):
        base = scale * rigid if np.isnan(lam) else lam * gram[i]
        K_home = space.bearing_stiffness if home == "contact" else 0.0
        rows[i] = base + (K_state - K_home) * b[i] * b
    asym = np.max(np.abs(rows - rows.T)) / np.max(np.abs(rows))
    if asym > 1e-6:
        raise ArithmeticError(f"{space.direction} {state} stiffness not symmetric ({asym:.2e}): "
                              "the trial functions do not satisfy their defining relations")
    return 0.5 * (rows + rows.T)


def state_modes(bridge, direction: str, state: str, n: int) -> StateModes:
    """Ritz modes of `state` in the shared trial space (cached per bridge, direction, state, n)."""
    return _state_modes(bridge, direction, state, int(n))


@lru_cache(maxsize=128)
def _state_modes(bridge, direction: str, state: str, n: int) -> StateModes:
    space = trial_space(bridge, direction, n)
    T = space.orthonormal
    Kt = T.T @ stiffness(space, state) @ T
    w2, V = np.linalg.eigh(0.5 * (Kt + Kt.T))
    if np.any(w2 <= 0.0):
        raise ArithmeticError(f"{direction} {state}: non-positive Ritz eigenvalue {w2.min():.3e}")
    coef = T @ V
    fields = space.fields.combine(coef)
    return StateModes(direction, state, np.sqrt(w2), coef, fields,
                      space.metric.rigid_overlap(fields), fields.bearing, V)


def project(space: TrialSpace, source: StateModes, target: StateModes, q: np.ndarray) -> np.ndarray:
    """Modal coordinates in `target` of the field sum_k q_k phi_k(source) (paper Eq 28).

    The mass-weighted projection q_target = Phi_target^T M Phi_source q, lossless here because
    both states' modes span the same trial space. Both are rotations of the same orthonormal
    coordinates (Phi = T R with T^T M T = I), so it is evaluated as R_target^T R_source q,
    which keeps round-off at machine precision however ill-conditioned the trial functions.
    """
    return target.rotation.T @ (source.rotation @ q)
