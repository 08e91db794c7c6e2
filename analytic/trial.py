"""The trial space of a bridge and the Ritz modes of each of its contact states (the
paper's two spans the case of one bearing).

With k bearings a direction has up to 2^k states (each bearing engaged or open). Every
state works in one space V, so that the projection of the fields at a switch is lossless
(Eq 27-28 to round-off; the paper projects onto the new state's 5 modes, which loses part
of the field, docs/model.md "Where this departs"). V is spanned by

    the exact modes of the state with every bearing engaged (the n lowest a uniform motion
        excites, and any it does not excite below them),
    the exact modes of the members with every pier's bearing open: the girder simply
        supported over its whole length (2n of them, symmetric and antisymmetric) and each
        pier with its cap (n each); where the girder rests on abutment bearings, the exact
        modes of the girder on them alone with the piers apart (as many),
    the static shapes of both of those states under a uniform acceleration load,
    and, for each bearing, the static shape of a unit force pair across it (every bearing
        engaged): the shape by which opening that bearing changes the others' states.

The bearings are the piers' (interior supports left to right), then the abutments' where
there are any (`ContinuousGirder.contacts`), an abutment's between the girder end and the
ground. A state that leaves the girder on fewer than two of them (none pinned) has one or
two rigid-body modes (tipping about its one bearing, flight), of zero frequency: V holds
them to round-off, and they are integrated as modes of `RIGID_OMEGA` (`_rigid_ritz`), a
departure from exact modal integration by (omega t)^2 / 12 relative over a time t in that
state; one that V does not hold is refused by name (`bridge.contract.OutsideModelError`).

The two extreme states' lowest modes are exact in V; a state with some bearings open is
the Ritz approximation in V, whose static response is exact (the static shapes and the
pair shapes span it) and whose lowest frequencies are within the tolerance
`tests/test_multispan_basis.py` measures. The stiffness entries need no second derivatives:
a_S(u, v) = a_H(u, v) + sum_j (K_j [j engaged in S] - K_j [j engaged in H]) b_j(u) b_j(v),
with H the state whose relation u satisfies: a_H(e, v) = omega_e^2 m(e, v) for its mode e,
a_H(r, v) = m(1, v) for its static shape r, a_H(g_j, v) = b_j(v) for the pair shape g_j;
b_j is bearing j's deformation (girder minus pier top, or the girder end at an
abutment).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from bridge.contract import OutsideModelError

from .continuous import (ContinuousGirder, Support, _gauss, _pier_shape, excited_modes,
                         pier_base, pinned_frequencies, static_nodal, structure)


@dataclass(frozen=True)
class Functions:
    """A set of fields over the whole structure, one per row.

    values : (f, P) on the grid's points, every span's then every pier's
    girder : (f, k) the girder's displacement over each bearing (`ContinuousGirder.contacts`:
        each interior support's, then each abutment's where the girder rests on bearings)
    top : (f, k) the pier top's under each (0 at an abutment: the ground)
    base : (f, k) each pier's base action (its axial force [N] as a bar, its bending
        moment [N m] horizontally), per unit amplitude (0 at an abutment)
    """

    values: np.ndarray
    girder: np.ndarray
    top: np.ndarray
    base: np.ndarray

    @property
    def count(self) -> int:
        return self.values.shape[0]

    @property
    def bearing(self) -> np.ndarray:
        """(f, k) each bearing's deformation, girder minus pier top."""
        return self.girder - self.top

    def combine(self, coef: np.ndarray) -> "Functions":
        """The fields sum_i coef[i, j] row_i, one per column of `coef`."""
        c = np.asarray(coef)
        return Functions(c.T @ self.values, c.T @ self.girder, c.T @ self.top, c.T @ self.base)

    @staticmethod
    def stack(parts: list["Functions"]) -> "Functions":
        return Functions(*(np.concatenate([getattr(p, name) for p in parts], axis=0)
                           for name in ("values", "girder", "top", "base")))


@dataclass(frozen=True)
class Grid:
    """Gauss points of every member (`members`: (x [m], weights [m]) per span, then per
    pier, x from the span's left end or the pier's base) and the mass inner product on
    them: `mass` [kg/m * m] per point, the cap masses `caps` [kg] at the pier tops (0
    under an abutment's bearing)."""

    members: tuple
    mass: np.ndarray
    caps: np.ndarray

    @classmethod
    def of(cls, girder: ContinuousGirder, omega_max: float) -> "Grid":
        """Panels of a quarter wavelength at most at `omega_max` [rad/s] on every member."""
        members, mass = [], []
        k = math.sqrt(math.sqrt(omega_max**2 * girder.m / girder.EI))
        for L in girder.spans:
            x, w = _gauss(L, k, 12)
            members.append((x, w))
            mass.append(girder.m * w)
        for support in girder.supports:
            pier = support.pier
            x, w = _gauss(pier.H, float(pier.wavenumber(omega_max)), 12)
            members.append((x, w))
            mass.append(pier.m * w)
        caps = np.array([s.pier.Ma for s in girder.supports]
                        + [0.0] * (len(girder.contacts()) - len(girder.supports)))
        return cls(tuple(members), np.concatenate(mass), caps)

    def gram(self, a: Functions, b: Functions) -> np.ndarray:
        """m(a_i, b_j): the members' mass and the caps' [kg m2 per unit amplitudes]."""
        return (a.values * self.mass) @ b.values.T + (a.top * self.caps) @ b.top.T

    def rigid_overlap(self, a: Functions) -> np.ndarray:
        """m(1, a_i): each field's load under a unit uniform ground acceleration (Eq 16)."""
        return a.values @ self.mass + a.top @ self.caps


def mode_functions(girder: ContinuousGirder, grid: Grid, omega: float,
                   vector: np.ndarray) -> Functions:
    """A mode of `girder` at omega [rad/s] with nodal `vector`, on `grid`
    (`ContinuousGirder.member_fields` there)."""
    members = girder.member_fields(omega, vector, points=grid.members)
    piers = [m for m in members if m.kind == "pier"]
    return Functions(np.concatenate([m.values for m in members])[None],
                     *_per_contact(girder, np.append(vector, 0.0), [m.tip for m in piers],
                                   [m.base for m in piers]))


def _per_contact(girder: ContinuousGirder, nodal: np.ndarray, tops: list, bases: list
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(girder, top, base), each (1, k), over the bearings of `girder.contacts`: the girder's
    nodal value over each (`nodal`, its held values the last entry, zero), the piers'
    `tops` and `bases` (one per pier), zero under an abutment's bearing."""
    ground = [0.0] * (len(girder.contacts()) - len(tops))
    over = [nodal[-1 if o is None else o] for o, _ in girder.contacts()]
    return np.array([over]), np.array([list(tops) + ground]), np.array([list(bases) + ground])


def static_functions(girder: ContinuousGirder, grid: Grid, uniform: float = 1.0,
                     pair: int | None = None) -> Functions:
    """The static shape of `girder` under a uniform acceleration load `uniform` [m/s2] and,
    with `pair`, a unit force pair across that bearing (`continuous.static_nodal`): each
    span the cubic through its end values plus the clamped span's m x^2 (L - x)^2 / 24 EI,
    each pier its static shape under its own weight and the top force that gives its top's
    displacement."""
    w, theta, top, _ = girder._dofs()
    u = static_nodal(girder, uniform, pair)
    at = [(-1 if d is None else d) for d in w], [(-1 if d is None else d) for d in theta]
    parts = []
    for i, L in enumerate(girder.spans):
        x = grid.members[i][0]
        s = x / L
        w1, t1, w2, t2 = u[[at[0][i], at[1][i], at[0][i + 1], at[1][i + 1]]]
        hermite = (w1 * (1 - 3 * s**2 + 2 * s**3) + t1 * L * (s - 2 * s**2 + s**3)
                   + w2 * (3 * s**2 - 2 * s**3) + t2 * L * (s**3 - s**2))
        parts.append(hermite + uniform * girder.m * x**2 * (L - x)**2 / (24.0 * girder.EI))
    tops, bases = [], []
    for i, support in enumerate(girder.supports):
        pier = support.pier
        x = grid.members[len(girder.spans) + i][0]
        end = np.array([pier.H])
        force = (u[top[i]] - uniform * pier.static_uniform(end)[0]) / pier.static_point(end)[0]
        parts.append(uniform * pier.static_uniform(x) + force * pier.static_point(x))
        tops.append(u[top[i]])
        zero = np.array([0.0])
        bases.append(float(pier.base_action(uniform * pier.static_uniform(zero, True)
                                            + force * pier.static_point(zero, True))[0]))
    return Functions(np.concatenate(parts)[None], *_per_contact(girder, u, tops, bases))


def _alone(girder: ContinuousGirder) -> ContinuousGirder:
    """The structure with every interior support's bearing open (its abutments as they
    are)."""
    return ContinuousGirder(girder.EI, girder.m, girder.spans,
                            tuple(Support(s.pier, s.K, engaged=False) for s in girder.supports),
                            girder.abutments)


@dataclass(frozen=True)
class Space:
    """V for one direction of a bridge (module docstring).

    functions : the trial functions, each mass-normalised; grid : their grid and mass
    stiffness : (k,) each bearing's stiffness [N/m] (`ContinuousGirder.contacts`' order)
    home : (f, k) which bearings are engaged in the state whose relation each function
        satisfies; eigenvalue : omega^2 [rad2/s2] of an exact mode, NaN otherwise;
    load_scale : for a static shape r / |r|, 1 / |r|; pair : the bearing (0-based) of a
        pair shape, -1 otherwise
    gram, orthonormal : m(u_i, u_j) and T with T^T G T = I (`orthonormalize`)
    pinned : how many abutments hold the girder (2 pinned, 0 on bearings)
    derived : what is built from this space and must not outlive it (`derived_from`)
    """

    direction: str
    n: int
    grid: Grid
    functions: Functions
    stiffness: np.ndarray
    home: np.ndarray
    eigenvalue: np.ndarray
    load_scale: np.ndarray
    pair: np.ndarray
    gram: np.ndarray
    orthonormal: np.ndarray
    pinned: int = 2
    derived: dict = field(default_factory=dict, compare=False, repr=False)

    def derived_from(self, key, build):
        """build(), once per `key` for this space: the states' modes and modal equations,
        whose coordinates are this space's. They are kept on the space, not in a cache of
        their own, because a space rebuilt after its cache let it go need not have the same
        near-parallel directions to round-off: modes of the old one used with
        projections of the new one gained 70 % of the energy at a shear-key impact (a
        long test session that evicted the paper's space and kept its modes)."""
        found = self.derived.get(key)
        if found is None:
            found = self.derived[key] = build()
        return found

    def relation_rows(self, coupling: np.ndarray) -> np.ndarray:
        """a_S(u_i, u_j), row i from function i's own relation (module docstring), for the
        state whose bearings couple girder and pier tops with the stiffnesses `coupling`
        ((k,) [N/m]: a bearing's own, 0 where open, more with a shear key engaged). Exact
        functions give a symmetric matrix; how far it is from symmetric measures them."""
        f, b = self.functions, self.functions.bearing
        rigid = self.grid.rigid_overlap(f)
        rows = np.empty_like(self.gram)
        for i in range(f.count):
            if not np.isnan(self.eigenvalue[i]):
                base = self.eigenvalue[i] * self.gram[i]
            elif self.pair[i] >= 0:
                base = self.load_scale[i] * b[:, self.pair[i]]
            else:
                base = self.load_scale[i] * rigid
            change = np.asarray(coupling, float) - self.stiffness * self.home[i]
            rows[i] = base + (b * change) @ b[i]
        return rows

    def stiffness_matrix(self, coupling: np.ndarray) -> np.ndarray:
        """a_S(u_i, u_j) over the trial functions (`relation_rows`, symmetrised), refused
        where the rows are not symmetric to 1e-6: the functions would not satisfy their
        relations."""
        rows = self.relation_rows(coupling)
        asym = np.max(np.abs(rows - rows.T)) / np.max(np.abs(rows))
        if asym > 1e-6:
            raise ArithmeticError(f"{self.direction} stiffness not symmetric ({asym:.2e}): the "
                                  "trial functions do not satisfy their defining relations")
        return 0.5 * (rows + rows.T)


def trial_space(bridge, direction: str, n: int) -> Space:
    """V for `direction` of `bridge` with n exact modes per member and state
    (cached per bridge)."""
    return _trial_space(bridge, direction, int(n))


@lru_cache(maxsize=16)
def _trial_space(bridge, direction: str, n: int) -> Space:
    engaged = structure(bridge, direction)
    alone = _alone(engaged)
    k = len(engaged.contacts())
    # the contact modes: the n lowest excited, and every mode below the n-th
    excited, _ = excited_modes(engaged, n)
    contact = engaged.frequencies(engaged.count(excited[-1] * (1 + 1e-9)))
    if bridge.abutment_bearings:
        # the piers' bearings open, the girder on its abutments' alone: no closed form, so
        # that state's exact modes, as many as the closed forms below give
        separate = alone.frequencies(2 * n + n * len(engaged.supports))
        omega_max = max(contact[-1], separate[-1])
    else:
        girder_modes = pinned_frequencies(engaged, 2 * n)
        pier_modes = [s.pier.frequencies(n) for s in engaged.supports]
        omega_max = max(contact[-1], girder_modes[-1], *[p[-1] for p in pier_modes])
    grid = Grid.of(engaged, 1.5 * omega_max)
    parts, home, lam, scale, pair = [], [], [], [], []

    def add(functions, engaged_in, eigenvalue=np.nan, load=np.nan, which=-1):
        parts.append(functions)
        home.append(engaged_in)
        lam.append(eigenvalue)
        scale.append(load)
        pair.append(which)

    def add_modes(state, omegas, engaged_in):
        for omega, functions in _exact_modes(state, grid, omegas):
            add(functions, engaged_in, omega**2)

    everything = np.ones(k)
    # open: the piers' bearings; the abutments' (where there are bearings) still carry
    nothing = np.array([0.0] * len(engaged.supports) + [1.0] * (k - len(engaged.supports)))
    add_modes(engaged, contact, everything)
    if bridge.abutment_bearings:
        add_modes(alone, separate, nothing)
    else:
        # every bearing open: the girder alone is simply supported over its length, and
        # each pier carries its cap alone (closed forms, as the two-span model's separated
        # state)
        for omega in girder_modes:
            add(_girder_alone(engaged, grid, omega), nothing, omega**2)
        for index, omegas in enumerate(pier_modes):
            for omega in omegas:
                add(_pier_alone(engaged, grid, index, omega), nothing, omega**2)
    for state, engaged_in in ((engaged, everything), (alone, nothing)):
        add(static_functions(state, grid), engaged_in, load=1.0)
    for j in range(k):
        add(static_functions(engaged, grid, 0.0, pair=j), everything, load=1.0, which=j)
    functions = Functions.stack(parts)
    norms = np.sqrt(np.diag(grid.gram(functions, functions)))
    functions = functions.combine(np.diag(1.0 / norms))
    lam, scale = np.array(lam), np.array(scale) / norms
    gram = grid.gram(functions, functions)
    stiffness = np.array(engaged.contact_stiffness)
    return Space(direction, n, grid, functions, stiffness, np.array(home), lam, scale,
                 np.array(pair), gram, orthonormalize(gram),
                 0 if bridge.abutment_bearings else 2)


def _exact_modes(girder: ContinuousGirder, grid: Grid, omegas: np.ndarray) -> list:
    """(omega [rad/s], its mode on `grid`) of each natural frequency `omegas` of `girder`
    (ascending), a repeated one's modes once each."""
    out, i = [], 0
    while i < omegas.size:
        repeated = int(np.sum(np.abs(omegas - omegas[i]) <= 1e-10 * omegas[i]))
        out += [(omegas[i], mode_functions(girder, grid, omegas[i], v))
                for v in girder.mode_vectors(omegas[i], repeated).T]
        i += repeated
    return out


def _girder_alone(girder: ContinuousGirder, grid: Grid, omega: float) -> Functions:
    """The girder's mode sin(j pi s / L_total) at omega [rad/s] (s along the whole girder),
    the piers still."""
    k = math.sqrt(math.sqrt(omega**2 * girder.m / girder.EI))
    parts, start = [], 0.0
    for i, L in enumerate(girder.spans):
        parts.append(np.sin(k * (start + grid.members[i][0])))
        start += L
    supports = len(girder.supports)
    for i in range(supports):
        parts.append(np.zeros(grid.members[len(girder.spans) + i][0].size))
    over = np.sin(k * np.cumsum(girder.spans)[:-1])
    zero = np.zeros((1, supports))
    return Functions(np.concatenate(parts)[None], over[None], zero, zero)


def _pier_alone(girder: ContinuousGirder, grid: Grid, index: int, omega: float) -> Functions:
    """Pier `index`'s own mode with its cap at omega [rad/s], the girder and the other
    piers still."""
    pier = girder.supports[index].pier
    parts = [np.zeros(x.size) for x, _ in grid.members]
    x = grid.members[len(girder.spans) + index][0]
    shape = _pier_shape(pier, omega, np.append(x, pier.H))
    parts[len(girder.spans) + index] = shape[:-1]
    supports = len(girder.supports)
    top, base = np.zeros((1, supports)), np.zeros((1, supports))
    top[0, index] = shape[-1]
    base[0, index] = pier_base(pier, omega) * shape[-1]
    return Functions(np.concatenate(parts)[None], np.zeros((1, supports)), top, base)


@dataclass(frozen=True)
class Modes:
    """Ritz modes of one state in the trial space, mass-orthonormal: coupling : (k,) each
    bearing's coupling stiffness in it [N/m] (0 open); omega [rad/s] ascending; coef (f, r)
    over the trial functions; functions; participation (r,) m(1, phi) [kg]; bearing (r, k)
    each bearing's deformation per mode; rotation (t, r) in the space's orthonormal
    coordinates."""

    coupling: tuple
    omega: np.ndarray
    coef: np.ndarray
    functions: Functions
    participation: np.ndarray
    bearing: np.ndarray
    rotation: np.ndarray


def state_modes(space: Space, engaged: tuple[bool, ...]) -> Modes:
    """The Ritz modes in `space` of the state whose engaged bearings are `engaged` (one
    bool per bearing, left to right), each engaged one at its own stiffness."""
    return coupled_modes(space, tuple(float(k) * bool(e)
                                      for k, e in zip(space.stiffness, engaged)))


def coupled_modes(space: Space, coupling: tuple[float, ...]) -> Modes:
    """The Ritz modes in `space` of the state whose bearings couple girder and pier tops
    with `coupling` ((k,) [N/m], left to right): 0 where a bearing is open, its own
    stiffness, or more with a shear key engaged."""
    holds = space.pinned + sum(c > 0.0 for c in coupling)
    T = space.orthonormal
    if holds < 2:
        w2, V = _rigid_ritz(T, space.stiffness_matrix(np.array(coupling)), 2 - holds)
    else:
        w2, V = ritz(T, space.stiffness_matrix(np.array(coupling)),
                     f"{space.direction} coupling {coupling}")
    coef = T @ V
    functions = space.functions.combine(coef)
    return Modes(tuple(float(c) for c in coupling), np.sqrt(w2), coef, functions,
                 space.grid.rigid_overlap(functions), functions.bearing, V)


#: the frequency a rigid-body mode is integrated at [rad/s] (`_rigid_ritz`)
RIGID_OMEGA = 0.01


def _rigid_ritz(T: np.ndarray, K: np.ndarray, rigid: int) -> tuple[np.ndarray, np.ndarray]:
    """`ritz` of a state whose girder rests on fewer than two bearings: its `rigid` lowest
    Ritz eigenvalues are zero to round-off (the girder tips or flies as a rigid body; the
    trial space holds those motions), and they are integrated as modes of `RIGID_OMEGA`:
    the modal solution f (1 - cos wt) / w^2 of a rigid coordinate under a constant load f
    departs from f t^2 / 2 by (wt)^2 / 12 relative, and 0.01 rad/s keeps that below 1e-6
    for a third of a second in such a state, while its particular solution g / w^2 = 1e5 m
    leaves round-off of about 1e-11 m."""
    Kt = T.T @ K @ T
    w2, V = np.linalg.eigh(0.5 * (Kt + Kt.T))
    if np.any(np.abs(w2[:rigid]) > 1e-12 * w2[-1]) or w2[rigid] <= RIGID_OMEGA**2:
        raise OutsideModelError(f"a state with {rigid} rigid-body motion(s) whose Ritz "
                                f"eigenvalues are not zero to round-off: {w2[:rigid + 1]}")
    w2[:rigid] = RIGID_OMEGA**2
    return w2, V


#: Directions of V whose Gram eigenvalue is below this fraction of the largest are dropped.
#: Dropping more loses parts of the exact functions: at 1e-11 the static contact force of the
#: paper's 10-mode space was off by 3e-8 and the 5-mode switching sequence no longer
#: converged.
GRAM_CUTOFF = 1e-14


def orthonormalize(gram: np.ndarray) -> np.ndarray:
    """T with T^T G T = I over the well-conditioned part of V (shared by every state).

    Directions whose Gram eigenvalue is below GRAM_CUTOFF of the largest are dropped: the
    trial functions span them twice over (K -> 0 makes the contact modes the separated
    ones, high contact modes are nearly member modes)."""
    evals, evecs = np.linalg.eigh(gram)
    keep = evals > GRAM_CUTOFF * evals.max()
    return evecs[:, keep] / np.sqrt(evals[keep])


def ritz(T: np.ndarray, K: np.ndarray, what: str) -> tuple[np.ndarray, np.ndarray]:
    """The Ritz eigenvalues omega^2 [rad2/s2] and eigenvectors of the stiffness `K` over the
    trial functions in the orthonormal coordinates T (T^T M T = I), ascending; a
    non-positive eigenvalue is refused, `what` naming the state."""
    Kt = T.T @ K @ T
    w2, V = np.linalg.eigh(0.5 * (Kt + Kt.T))
    if np.any(w2 <= 0.0):
        raise ArithmeticError(f"{what}: non-positive Ritz eigenvalue {w2.min():.3e}")
    return w2, V


def project(source: Modes, target: Modes, q: np.ndarray) -> np.ndarray:
    """Modal coordinates in `target` of the field sum_k q_k phi_k(source) (Eq 28), lossless
    since both span the space."""
    return target.rotation.T @ (source.rotation @ q)


__all__ = ["Functions", "Grid", "Modes", "Space", "coupled_modes", "project", "state_modes",
           "trial_space"]
