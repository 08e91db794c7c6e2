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
from .modes import Fields, MassMetric, exact_modes, metric_for, static_field

#: Directions of V whose Gram eigenvalue is below this fraction of the largest are dropped.
#: Dropping more loses parts of the exact functions: at 1e-11 the static contact force of the
#: 10-mode space is off by 3e-8 and the 5-mode switching sequence is no longer converged.
GRAM_CUTOFF = 1e-14


@dataclass(frozen=True)
class TrialSpace:
    """The functions spanning V for one direction, with their defining properties.

    fields : the functions, each mass-normalized
    home : for each function, the coupling stiffness [N/m] of the state whose eigen/static
        relation it satisfies (0 for the separated members)
    eigenvalue : omega^2 [rad2/s2] for an exact mode, NaN for a static shape
    load_scale : for a static shape r/|r|, 1/|r|, so that a_T(e, v) = load_scale m(1, v)
    bearing_stiffness : K of the contact state [N/m]
    """

    direction: str
    n: int
    metric: MassMetric
    fields: Fields
    home: np.ndarray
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

    def coupling(self, state: str) -> float:
        """The coupling stiffness [N/m] of a named state."""
        return self.bearing_stiffness if state == "contact" else 0.0


@dataclass(frozen=True)
class StateModes:
    """Ritz modes of one state in the shared trial space, mass-orthonormal.

    coupling : the stiffness [N/m] between girder (x = 0) and pier top (xi = H) in the state
    omega : (r,) circular frequencies, ascending [rad/s]
    coef : (f, r) coefficients over the trial functions
    fields : the mode shapes
    participation : (r,) Gamma_k = m(1, phi_k) [kg], the load of a unit ground acceleration
    bearing : (r,) b(phi_k) = phi_k(girder, 0) - phi_k(pier, H), bearing deformation per mode
    rotation : (k, r) the modes in the orthonormal coordinates of the trial space, coef = T rotation
    """

    direction: str
    coupling: float
    omega: np.ndarray
    coef: np.ndarray
    fields: Fields
    participation: np.ndarray
    bearing: np.ndarray
    rotation: np.ndarray


def trial_space(bridge, direction: str, n: int, extra: tuple[float, ...] = ()) -> TrialSpace:
    """V for `direction` with n exact modes per state and member (cached per bridge).

    extra : further coupling stiffnesses [N/m] whose exact modes and static shape join V, so
        that those states' lowest n modes are exact as well (the shear-key states).
    """
    return _trial_space(bridge, direction, int(n), tuple(float(k) for k in extra))


@lru_cache(maxsize=64)
def _trial_space(bridge, direction: str, n: int, extra: tuple[float, ...]) -> TrialSpace:
    metric = metric_for(bridge, direction, n)
    _, _, K = members(bridge, direction)
    # each member of V: (state kind, coupling stiffness it belongs to)
    homes = [("contact", K), ("separated", 0.0)] + [("contact", k) for k in extra]
    parts, home, lam, scale = [], [], [], []
    for state, k in homes:
        modes = exact_modes(bridge, direction, state, n, metric, stiffness=k)
        parts.append(modes.fields)
        home += [k] * modes.fields.count
        lam.append(modes.omega**2)
        scale.append(np.full(modes.fields.count, np.nan))
    for state, k in homes:
        shape, _ = static_field(bridge, direction, state, metric, stiffness=k)
        norm = np.sqrt(metric.gram(shape, shape)[0, 0])
        parts.append(shape.combine(np.array([[1.0 / norm]])))
        home.append(k)
        lam.append(np.array([np.nan]))
        scale.append(np.array([1.0 / norm]))
    fields = Fields.stack(parts)
    gram = metric.gram(fields, fields)
    return TrialSpace(direction, n, metric, fields, np.asarray(home), np.concatenate(lam),
                      np.concatenate(scale), K, gram, TrialSpace.orthonormalize(gram))


def stiffness(space: TrialSpace, coupling: float) -> np.ndarray:
    """The stiffness matrix a_S(e_i, e_j) over the trial functions of the state whose
    girder-pier coupling is `coupling` [N/m] (module notes)."""
    gram = space.gram
    rigid = space.metric.rigid_overlap(space.fields)
    b = space.fields.bearing
    rows = np.empty_like(gram)
    for i, (home, lam, scale) in enumerate(zip(space.home, space.eigenvalue, space.load_scale)):
        base = scale * rigid if np.isnan(lam) else lam * gram[i]
        rows[i] = base + (coupling - home) * b[i] * b
    asym = np.max(np.abs(rows - rows.T)) / np.max(np.abs(rows))
    if asym > 1e-6:
        raise ArithmeticError(f"{space.direction} K = {coupling:.3g} N/m stiffness not symmetric "
                              f"({asym:.2e}): the trial functions do not satisfy their defining "
                              "relations")
    return 0.5 * (rows + rows.T)


def state_modes(bridge, direction: str, state: str, n: int,
                extra: tuple[float, ...] = ()) -> StateModes:
    """Ritz modes of `state` ("contact" or "separated") in the trial space (cached)."""
    space = trial_space(bridge, direction, n, extra)
    return coupled_modes(bridge, direction, space.coupling(state), n, extra)


def coupled_modes(bridge, direction: str, coupling: float, n: int,
                  extra: tuple[float, ...] = ()) -> StateModes:
    """Ritz modes, in the trial space with `extra`, of the state whose girder-pier coupling
    stiffness is `coupling` [N/m] (cached per bridge, direction, coupling, n, extra)."""
    return _coupled_modes(bridge, direction, float(coupling), int(n),
                          tuple(float(k) for k in extra))


@lru_cache(maxsize=128)
def _coupled_modes(bridge, direction: str, coupling: float, n: int,
                   extra: tuple[float, ...]) -> StateModes:
    space = _trial_space(bridge, direction, n, extra)
    T = space.orthonormal
    w2, V = ritz(T, stiffness(space, coupling), f"{direction} K = {coupling:.3g} N/m")
    coef = T @ V
    fields = space.fields.combine(coef)
    return StateModes(direction, coupling, np.sqrt(w2), coef, fields,
                      space.metric.rigid_overlap(fields), fields.bearing, V)


def ritz(T: np.ndarray, K: np.ndarray, what: str) -> tuple[np.ndarray, np.ndarray]:
    """The Ritz eigenvalues omega^2 [rad2/s2] and eigenvectors of the stiffness `K` over the
    trial functions in the orthonormal coordinates T (T^T M T = I), ascending; a
    non-positive eigenvalue is refused, `what` naming the state."""
    Kt = T.T @ K @ T
    w2, V = np.linalg.eigh(0.5 * (Kt + Kt.T))
    if np.any(w2 <= 0.0):
        raise ArithmeticError(f"{what}: non-positive Ritz eigenvalue {w2.min():.3e}")
    return w2, V


def project(space: TrialSpace, source: StateModes, target: StateModes, q: np.ndarray) -> np.ndarray:
    """Modal coordinates in `target` of the field sum_k q_k phi_k(source) (paper Eq 28).

    The mass-weighted projection q_target = Phi_target^T M Phi_source q, lossless here because
    both states' modes span the same trial space. Both are rotations of the same orthonormal
    coordinates (Phi = T R with T^T M T = I), so it is evaluated as R_target^T R_source q,
    which keeps round-off at machine precision however ill-conditioned the trial functions.
    """
    return target.rotation.T @ (source.rotation @ q)
