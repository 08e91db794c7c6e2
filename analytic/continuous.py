"""Exact natural frequencies of a continuous girder over N spans on N - 1 piers, in any
contact state, by the exact dynamic stiffness and the Wittrick-Williams count.

The paper solves its two spans by their symmetry: its frequency equation is the bearing's
receptance sum (docs/model.md §5, the paper's Eq 13; tests/closed_form.py keeps it as the
tests' oracle). With N spans of any lengths and piers of any heights there is no symmetry
to use, so the structure is assembled
from its members' exact dynamic stiffness matrices instead (Euler-Bernoulli spans in the
nodal displacement and rotation, each pier's driving-point stiffness at its top, its cap
mass as -omega^2 M_a there, each bearing a spring between the girder and the pier top), and
the number of natural frequencies below omega is counted exactly (Wittrick and Williams,
1971):

    J(omega) = J0(omega) + s(K(omega)),

with s the number of negative eigenvalues of the assembled matrix and J0 the number of
natural frequencies below omega of the members with their nodes held (a span clamped at both
ends, a pier with its top held, the rotation free). Brackets on J find every frequency
(`analytic.search`), repeated ones as often as they repeat, with no scan that could step
over one: equal spans give repeated and antisymmetric modes, unequal ones none of the
two-span symmetry.

Each state says which bearings carry force: a support's bearing that is open (separated
vertically, decoupled horizontally) joins nothing, and its pier vibrates alone. Abutments are
pinned (the paper's) or on bearings of their own, a spring to the ground that opens the same
way. A support may also be rigid (the girder held there), the classical continuous beam that
closed forms give.

Hyperbolic functions are written through tanh and sech, so that high modes are as accurate
as the first; each matrix is scaled by its degrees of freedom's static stiffness before
its eigenvalues are counted (a congruence, which keeps the count: Sylvester's law of
inertia) so that displacement and rotation rows of very different size count alike. Where
a structure's frequency lies within a few 1e-9 of a member's held one (a girder over two
equal spans with its middle bearing open: the odd modes of the whole nearly clamp each
span) the member's terms are large there, and the count resolves that root to about 1e-9
relative; elsewhere to round-off.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import NamedTuple

import numpy as np
from scipy.optimize import brentq

from .members import PierBar, PierBending


@lru_cache(maxsize=64)
def _clamped_roots(n: int) -> tuple[float, ...]:
    """The n lowest positive roots of cos x cosh x = 1 (a beam clamped at both ends), one
    in each (j pi, (j + 1) pi), j >= 1, found as roots of sech x - cos x."""
    return tuple(brentq(lambda x: 1.0 / math.cosh(x) - math.cos(x), j * math.pi,
                        (j + 1) * math.pi, xtol=1e-15, rtol=1e-15) for j in range(1, n + 1))


@lru_cache(maxsize=64)
def _propped_roots(n: int) -> tuple[float, ...]:
    """The n lowest positive roots of tan x = tanh x (a beam clamped at one end and pinned
    at the other), one in each (j pi, j pi + pi / 2), j >= 1."""
    return tuple(brentq(lambda x: math.sin(x) - math.tanh(x) * math.cos(x), j * math.pi,
                        j * math.pi + math.pi / 2, xtol=1e-15, rtol=1e-15)
                 for j in range(1, n + 1))


@lru_cache(maxsize=64)
def _bar_roots(n: int) -> tuple[float, ...]:
    """The n lowest positive roots of sin x = 0 (a bar fixed at both ends): j pi."""
    return tuple(j * math.pi for j in range(1, n + 1))


#: how near a member's held frequency (relative) `ContinuousGirder.count` reads J a little
#: above instead
AT_POLE = 1e-13


def _below(roots_of, x: np.ndarray) -> np.ndarray:
    """How many roots of the table `roots_of(n)` (one in each interval of length pi from
    pi on) lie below each x."""
    candidates = int(np.max(x, initial=0.0) / math.pi) + 1
    return np.searchsorted(_as_array(roots_of, max(candidates, 1)), x)


@lru_cache(maxsize=256)
def _as_array(roots_of, n: int) -> np.ndarray:
    """The table `roots_of(n)` as a read-only array."""
    out = np.array(roots_of(n))
    out.setflags(write=False)
    return out


def _near_root(roots_of, x: np.ndarray) -> np.ndarray:
    """Whether each x lies within `AT_POLE` (relative) of a root of the table `roots_of`."""
    roots = _as_array(roots_of, int(np.max(x, initial=0.0) / math.pi) + 2)
    at = np.clip(np.searchsorted(roots, x), 1, roots.size - 1)
    return np.minimum(np.abs(x - roots[at - 1]) / roots[at - 1],
                      np.abs(x - roots[at]) / roots[at]) <= AT_POLE


#: below this argument the three differences of `_combinations` are summed as series, of
#: this many terms (below 1 the seventh is 1e-20 of the first)
SERIES_BELOW = 1.0
SERIES_TERMS = 7


def _sech(x: np.ndarray) -> np.ndarray:
    """1 / cosh x for x >= 0, without overflow at large x."""
    e = np.exp(-x)
    return 2.0 * e / (1.0 + e * e)


def _combinations(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(sin x cosh x - cos x sinh x, sinh x - sin x, 1 - cos x cosh x), each divided by
    cosh x, for each x >= 0, without the cancellation of their direct forms at small x
    (they start at 2 x^3 / 3, x^3 / 3 and x^4 / 6). The series follow from sin((1 + i) x)
    and cos((1 + i) x), whose real and imaginary parts are these products."""
    x = np.asarray(x, dtype=float)
    sech = _sech(x)
    s, c, t = np.sin(x), np.cos(x), np.tanh(x)
    direct = (s - c * t, t - s * sech, sech - c)
    small = x < SERIES_BELOW
    if not np.any(small):
        return direct
    y = x[small]
    y4 = y**4
    a, b, d = np.zeros_like(y), np.zeros_like(y), np.zeros_like(y)
    term_a, term_b, term_d = 4.0 * y**3 / 6.0, 2.0 * y**3 / 6.0, 4.0 * y4 / 24.0
    for p in range(SERIES_TERMS):
        a, b, d = a + term_a, b + term_b, d + term_d
        # the next terms: x^4 more, the factorials four further, the sign of each
        n = 4 * p
        term_a = term_a * (-4.0 * y4 / ((n + 4) * (n + 5) * (n + 6) * (n + 7)))
        term_b = term_b * (y4 / ((n + 4) * (n + 5) * (n + 6) * (n + 7)))
        term_d = term_d * (-4.0 * y4 / ((n + 5) * (n + 6) * (n + 7) * (n + 8)))
    for value, series in zip(direct, (a, b, d)):
        value[small] = series * sech[small]
    return direct


def _scalar_or_array(omega, *parts):
    """`parts` as computed on np.atleast_1d(omega), squeezed back for a scalar omega."""
    if np.ndim(omega) == 0:
        return tuple(p[0] if p.ndim > 1 else p[0].item() for p in parts)
    return parts


def span_stiffness(EI: float, m: float, L: float, omega):
    """The exact dynamic stiffness of an Euler-Bernoulli span [N/m, N, N m] in its end
    displacements and rotations (w1, theta1, w2, theta2) at omega > 0 [rad/s], and the
    number of its clamped-clamped frequencies below omega (its J0): (4, 4) and an int, or
    (n, 4, 4) and (n,) for n frequencies.

    With lambda = k L, k^4 = omega^2 m / EI: the classical matrix (e.g. Banerjee, 1997),
    each term divided through by cosh lambda; at omega -> 0 it tends to the static beam
    stiffness (12, 6L, 4L^2, 2L^2) EI / L^3."""
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    lam = L * np.sqrt(np.sqrt(w**2 * m / EI))
    s, c, t, sech = np.sin(lam), np.cos(lam), np.tanh(lam), _sech(lam)
    sc_cs, S_s, delta = _combinations(lam)
    f3, f2, f1 = (EI * lam**3 / (L**3 * delta), EI * lam**2 / (L**2 * delta),
                  EI * lam / (L * delta))
    k11, k12 = f3 * (c * t + s), f2 * s * t
    k13, k14 = -f3 * (t + s * sech), f2 * (1.0 - c * sech)
    k22, k24 = f1 * sc_cs, f1 * S_s
    K = np.empty(w.shape + (4, 4))
    K[:, 0, 0] = K[:, 2, 2] = k11
    K[:, 1, 1] = K[:, 3, 3] = k22
    K[:, 0, 1] = K[:, 1, 0] = k12
    K[:, 2, 3] = K[:, 3, 2] = -k12
    K[:, 0, 2] = K[:, 2, 0] = k13
    K[:, 0, 3] = K[:, 3, 0] = k14
    K[:, 1, 2] = K[:, 2, 1] = -k14
    K[:, 1, 3] = K[:, 3, 1] = k24
    return _scalar_or_array(omega, K, _below(_clamped_roots, lam))


def pier_stiffness(pier, omega):
    """The driving-point dynamic stiffness of a pier at its top [N/m] at omega > 0 [rad/s],
    its cap mass left out (the assembly puts it on the node), and the number of its
    frequencies below omega with the top held (its J0): floats, or arrays for an array of
    omega.

    Bending (`PierBending`, base fixed, top moment-free): EI k^3 (1 + cos x cosh x) /
    (sin x cosh x - cos x sinh x), x = k H, the inverse of its receptance with M_a = 0; the
    top held is a propped cantilever (tan x = tanh x). As a bar (`PierBar`, base fixed):
    EA kappa cot(kappa H); the top held is a fixed-fixed bar (kappa H = j pi)."""
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if isinstance(pier, PierBending):
        k = pier.wavenumber(w)
        x = k * pier.H
        sc_cs, _, _ = _combinations(x)
        return _scalar_or_array(omega, pier.EI * k**3 * (_sech(x) + np.cos(x)) / sc_cs,
                                _below(_propped_roots, x))
    if isinstance(pier, PierBar):
        kappa = pier.wavenumber(w)
        x = kappa * pier.H
        return _scalar_or_array(omega, pier.EA * kappa * np.cos(x) / np.sin(x),
                                np.maximum(np.ceil(x / math.pi).astype(int) - 1, 0))
    raise TypeError(f"a pier is a PierBending or a PierBar, got {type(pier).__name__}")


class _Plan(NamedTuple):
    """A girder's assembly: the number of free degrees of freedom, per span its terms'
    (row, column) in the 4 x 4 and in the whole, the bearings' springs (n, n), each pier
    top's index and `ContinuousGirder._scale`."""

    n: int
    span_terms: tuple
    springs: np.ndarray
    tops: np.ndarray
    scale: np.ndarray


@dataclass(frozen=True)
class Support:
    """An interior support of the girder: a pier (`PierBending` horizontally, `PierBar`
    vertically, its cap mass M_a at the top) under a bearing of stiffness K [N/m] that
    carries force while `engaged`; or, with `pier` None, a rigid support that holds the
    girder (K and engaged unused)."""

    pier: PierBending | PierBar | None
    K: float = 0.0
    engaged: bool = True

    def __post_init__(self) -> None:
        if self.pier is not None and not (math.isfinite(self.K) and self.K > 0.0):
            raise ValueError(f"Support.K must be a finite stiffness > 0 [N/m], got {self.K!r}")


@dataclass(frozen=True)
class Abutment:
    """A girder end: pinned (K None, the paper's) or on a bearing of stiffness K [N/m] to
    the ground that carries force while `engaged`."""

    K: float | None = None
    engaged: bool = True

    def __post_init__(self) -> None:
        if self.K is not None and not (math.isfinite(self.K) and self.K > 0.0):
            raise ValueError(f"Abutment.K must be None (pinned) or a finite stiffness > 0 "
                             f"[N/m], got {self.K!r}")


PINNED = Abutment()


@dataclass(frozen=True)
class ContinuousGirder:
    """A girder of bending stiffness EI [N m2] and mass m [kg/m], continuous over `spans`
    [m] (N >= 1 lengths, left to right), on the N - 1 interior `supports` in order and
    the two `abutments` (left, right)."""

    EI: float
    m: float
    spans: tuple[float, ...]
    supports: tuple[Support, ...]
    abutments: tuple[Abutment, Abutment] = (PINNED, PINNED)

    def __post_init__(self) -> None:
        object.__setattr__(self, "spans", tuple(float(s) for s in self.spans))
        object.__setattr__(self, "supports", tuple(self.supports))
        if not self.spans or any(not (math.isfinite(s) and s > 0.0) for s in self.spans):
            raise ValueError(f"ContinuousGirder.spans must be lengths > 0 [m], got {self.spans}")
        if len(self.supports) != len(self.spans) - 1:
            raise ValueError(f"ContinuousGirder.supports: {len(self.spans)} spans need "
                             f"{len(self.spans) - 1} interior supports, got "
                             f"{len(self.supports)}")
        for name, value in (("EI", self.EI), ("m", self.m)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"ContinuousGirder.{name} must be > 0, got {value!r}")

    @property
    def length(self) -> float:
        """The girder's total length [m]."""
        return sum(self.spans)

    @property
    def rigid_modes(self) -> int:
        """How many rigid-body modes the girder has: two (translation and rotation) less one
        per point that holds it (a pinned abutment, a rigid support, an engaged bearing),
        none below zero; the piers are fixed at their bases."""
        holds = sum(a.K is None or a.engaged for a in self.abutments) + sum(
            s.pier is None or s.engaged for s in self.supports)
        return max(0, 2 - holds)

    def _dofs(self) -> tuple[list[int | None], list[int | None], list[int | None], int]:
        """The global index of each girder node's displacement and rotation (None where
        held) and of each pier top, and how many there are."""
        count = 0
        w, theta, top = [], [], []
        held = [self.abutments[0].K is None] + [s.pier is None for s in self.supports] + [
            self.abutments[1].K is None]
        for is_held in held:
            w.append(None if is_held else count)
            count += not is_held
            theta.append(count)
            count += 1
        for support in self.supports:
            top.append(None if support.pier is None else count)
            count += support.pier is not None
        return w, theta, top, count

    def contacts(self) -> list[tuple[int, int | None]]:
        """The bearings of the girder, in the order the trial space and the switched systems
        number them: each pier's (interior supports left to right), then each abutment's
        (left, right; a pinned abutment has none); per bearing the index of the girder's
        displacement over it and of the pier top under it (None: the ground)."""
        w, _, top, _ = self._dofs()
        out = [(w[i + 1], top[i]) for i, s in enumerate(self.supports) if s.pier is not None]
        out += [(w[node], None) for node, a in zip((0, len(self.spans)), self.abutments)
                if a.K is not None]
        return out

    @property
    def contact_stiffness(self) -> tuple[float, ...]:
        """Each bearing's stiffness [N/m], in the order of `contacts`."""
        return tuple([s.K for s in self.supports if s.pier is not None]
                     + [a.K for a in self.abutments if a.K is not None])

    @cached_property
    def _plan(self) -> "_Plan":
        """Where each member's terms go in the assembled matrix (built once per girder)."""
        w, theta, top, n = self._dofs()
        span_terms = []
        for i in range(len(self.spans)):
            index = [w[i], theta[i], w[i + 1], theta[i + 1]]
            pairs = [(a, b, ia, ib) for a, ia in enumerate(index) for b, ib in enumerate(index)
                     if ia is not None and ib is not None]
            span_terms.append(tuple(np.array(column) for column in zip(*pairs)))
        springs = np.zeros((n, n))
        tops = []
        for i, support in enumerate(self.supports):
            if support.pier is None:
                continue
            p, g = top[i], w[i + 1]
            tops.append(p)
            if support.engaged:
                springs[[p, g], [p, g]] += support.K
                springs[[p, g], [g, p]] -= support.K
        for node, abutment in zip((0, len(self.spans)), self.abutments):
            if abutment.K is not None and abutment.engaged:
                springs[w[node], w[node]] += abutment.K
        return _Plan(n, tuple(span_terms), springs, np.array(tops, dtype=int), self._scale())

    def _assemble(self, spans: list, tops: list) -> np.ndarray:
        """The matrices in the free degrees of freedom, (m, n, n), of each span's m 4 x 4
        (`spans`, each (m, 4, 4) in the order of `span_stiffness`), each non-rigid pier
        top's own diagonal term (`tops`, each (m,), in order), the engaged bearings as
        springs between girder and pier top and the engaged abutment bearings as springs to
        the ground."""
        plan = self._plan
        size = np.shape(spans[0])[0] if spans else np.shape(tops[0])[0]
        K = np.broadcast_to(plan.springs, (size, plan.n, plan.n)).copy()
        for ke, (a, b, ia, ib) in zip(spans, plan.span_terms):
            K[:, ia, ib] += ke[:, a, b]
        for p, diagonal in zip(plan.tops, tops):
            K[:, p, p] += diagonal
        return K

    def dynamic_stiffness(self, omega):
        """The assembled dynamic stiffness at omega [rad/s] in the free degrees of freedom,
        and the members' J0 summed (the count of `count` before the matrix's): (n, n) and an
        int, or (m, n, n) and (m,) for m frequencies."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        # equal spans (the paper's two) share one matrix
        unique = {L: span_stiffness(self.EI, self.m, L, w) for L in set(self.spans)}
        spans = [unique[L] for L in self.spans]
        piers = [(*pier_stiffness(s.pier, w), s.pier.Ma) for s in self.supports
                 if s.pier is not None]
        K = self._assemble([ke for ke, _ in spans], [d - w**2 * Ma for d, _, Ma in piers])
        j0 = sum((j for _, j in spans), np.zeros(w.shape, dtype=int)) + sum(
            (j for _, j, _ in piers), np.zeros(w.shape, dtype=int))
        return _scalar_or_array(omega, K, j0)

    def _scale(self) -> np.ndarray:
        """1 / sqrt of each degree of freedom's static stiffness (12 EI / L^3 and 4 EI / L
        from each span at a node, 3 EI / H^3 or EA / H of a pier at its top): the
        congruence that gives displacement and rotation rows one size at every omega."""
        w, theta, top, n = self._dofs()
        diagonal = np.zeros(n)
        for i, L in enumerate(self.spans):
            for node in (i, i + 1):
                if w[node] is not None:
                    diagonal[w[node]] += 12.0 * self.EI / L**3
                diagonal[theta[node]] += 4.0 * self.EI / L
        for i, support in enumerate(self.supports):
            pier = support.pier
            if pier is not None:
                diagonal[top[i]] += (3.0 * pier.EI / pier.H**3 if isinstance(pier, PierBending)
                                     else pier.EA / pier.H)
        return 1.0 / np.sqrt(diagonal)

    def _scaled(self, omegas: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The assembled matrices at each of `omegas` [rad/s] scaled by `_scale` (m, n, n),
        the scale (n,) and the members' J0 (m,)."""
        K, j0 = self.dynamic_stiffness(np.atleast_1d(omegas))
        scale = self._plan.scale
        return scale[:, None] * K * scale, scale, j0

    def count(self, omega: float) -> int:
        """J(omega): how many natural frequencies lie below omega [rad/s] (Wittrick-Williams:
        the members' J0 plus the negative eigenvalues of the assembled matrix).

        Within `AT_POLE` of a member's held frequency the matrix's entries are that close to
        infinite and its inertia is round-off, so J is counted a little above, where it is
        not: a bisection may land on such a point exactly (the end spans' clamped frequency
        of a 30 + 40 + 30 m girder is 196 times the search's starting scale, a dyadic
        midpoint), and J read there would be a phantom frequency."""
        return int(self.inertia(np.array([omega]))[0][0])

    def inertia(self, omegas: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                  np.ndarray]:
        """`count` at each of `omegas` [rad/s] in one pass (m,), the members' J0 there (m,),
        the assembled scaled matrix's eigenvalues (m, n) and whether each omega lay at a
        member's held frequency (m,), where J and the rest are read just above it."""
        omegas = np.asarray(omegas, dtype=float)
        at_pole = self._at_pole(omegas)
        K, _, j0 = self._scaled(np.where(at_pole, omegas * (1.0 + 4.0 * AT_POLE), omegas))
        values = np.linalg.eigvalsh(K)
        return j0 + np.count_nonzero(values < 0.0, axis=1), j0, values, at_pole

    def _at_pole(self, omegas: np.ndarray) -> np.ndarray:
        """Whether each of `omegas` [rad/s] lies within `AT_POLE` of a member's held
        frequency (a span clamped at both ends, a pier with its top held)."""
        k = np.sqrt(np.sqrt(omegas**2 * self.m / self.EI))
        out = np.zeros(omegas.shape, dtype=bool)
        for L in set(self.spans):
            out |= _near_root(_clamped_roots, k * L)
        for s in self.supports:
            if isinstance(s.pier, PierBending):
                out |= _near_root(_propped_roots, s.pier.wavenumber(omegas) * s.pier.H)
            elif isinstance(s.pier, PierBar):
                out |= _near_root(_bar_roots, s.pier.wavenumber(omegas) * s.pier.H)
        return out

    def frequencies(self, n: int, rtol: float = 4e-16) -> np.ndarray:
        """The n lowest natural frequencies [rad/s], ascending, each repeated as often as it
        repeats, each bracketed by the count to a relative width of `rtol`
        (`analytic.search`; what one call finds, the next on an equal girder reuses).

        A state in which the girder is held at fewer than two points (every bearing open,
        no pinned abutment) has `rigid_modes` at zero frequency, returned as 0: they are
        counted from the structure, since at omega -> 0 their eigenvalues -omega^2 m drown
        in the round-off of the stiffness."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n (number of frequencies) must be an integer >= 1, got {n!r}")
        from .search import search
        return search(self, rtol).lowest(int(n))

    # ---- mode shapes -------------------------------------------------------------------
    def mode_vectors(self, omega: float, multiplicity: int = 1) -> np.ndarray:
        """The nodal values (the free degrees of freedom of `dynamic_stiffness`) of the
        modes at the natural frequency omega [rad/s]: (dofs, multiplicity), the null space
        of the assembled matrix there (its eigenvectors of the smallest eigenvalues in
        magnitude, of the matrix scaled as in `count`; found once per girder, frequency and
        multiplicity, since the trial space and the excited modes ask for the same, and
        returned read-only)."""
        return _mode_vectors(self, float(omega), int(multiplicity))

    def member_fields(self, omega: float, vector: np.ndarray, order: int = 12,
                      points: tuple | None = None) -> list["MemberField"]:
        """A mode's displacement on every member at Gauss points (each span, then each
        pier; rigid supports have none), following the members' exact solutions at omega
        [rad/s] from the nodal `vector`; `points`, per member (x [m], weights [m]), in
        place of the Gauss points of `order` resolving omega.

        A span's field is a combination of cos kx, sin kx, e^(-k x), e^(-k (L - x)) (no
        growing exponential) through its end displacements and rotations; a pier's is its
        top displacement times its exact shape with the base fixed and the top moment-free
        (bending) or free (a bar), one at the top, with its base action (axial force or
        moment) per that."""
        w, theta, top, _ = self._dofs()
        value = np.append(vector, 0.0)              # a held value is index -1: zero

        def at(index):
            return value[-1 if index is None else index]

        out = []
        k = math.sqrt(math.sqrt(omega**2 * self.m / self.EI))
        given = iter(points) if points is not None else None
        for i, L in enumerate(self.spans):
            x, weights = next(given) if given else _gauss(L, k, order)
            ends = np.array([at(w[i]), at(theta[i]), at(w[i + 1]), at(theta[i + 1])])
            f, df = _span_basis(k, L, np.array([0.0, L]))
            c = np.linalg.solve(np.array([f[:, 0], df[:, 0], f[:, 1], df[:, 1]]), ends)
            out.append(MemberField("span", i, x, weights, self.m,
                                   _span_basis(k, L, x)[0].T @ c, 0.0, 0.0, 0.0))
        for i, support in enumerate(self.supports):
            pier = support.pier
            if pier is None:
                continue
            x, weights = next(given) if given else _gauss(pier.H,
                                                            float(pier.wavenumber(omega)), order)
            shape = _pier_shape(pier, omega, np.append(x, pier.H))
            u_top = at(top[i])
            out.append(MemberField("pier", i, x, weights, pier.m, u_top * shape[:-1] / shape[-1],
                                   u_top, pier.Ma, u_top * pier_base(pier, omega)))
        return out

    def participation(self, omega: float, vector: np.ndarray) -> tuple[float, float]:
        """(m(1, phi) [kg m], m(phi, phi) [kg m2]) of the mode with nodal `vector` at omega
        [rad/s]: its load under a unit uniform ground acceleration and its modal mass (the
        members' mass per length and the cap masses at the pier tops)."""
        load = mass = 0.0
        for member in self.member_fields(omega, vector):
            load += member.m * float(member.weights @ member.values) + member.tip_mass * member.tip
            mass += member.m * float(member.weights @ member.values**2) \
                + member.tip_mass * member.tip**2
        return load, mass


@lru_cache(maxsize=1024)
def _mode_vectors(girder: ContinuousGirder, omega: float, multiplicity: int) -> np.ndarray:
    """`ContinuousGirder.mode_vectors`, cached."""
    K, scale, _ = girder._scaled(np.array([omega]))
    values, vectors = np.linalg.eigh(K[0])
    nearest = np.argsort(np.abs(values))[:multiplicity]
    out = scale[:, None] * vectors[:, nearest]
    out.setflags(write=False)
    return out


class MemberField(NamedTuple):
    """One member's share of a mode: kind ("span" or "pier") and its index (left to
    right), Gauss points x [m] along it (from the span's left end, from the pier's base)
    and their weights [m], its mass per length m [kg/m], the field's values there, the
    value at the pier's top with the cap mass there [kg] and its base action [N or N m]
    (0, 0 and 0 on a span)."""

    kind: str
    index: int
    x: np.ndarray
    weights: np.ndarray
    m: float
    values: np.ndarray
    tip: float
    tip_mass: float
    base: float


def pier_base(pier, omega: float) -> float:
    """A pier's base action per unit top displacement in its free shape at omega [rad/s]:
    the axial force EA u'(0) of a bar, the moment EI u''(0) in bending."""
    shape = _pier_shape(pier, omega, np.array([pier.H]))[0]
    if isinstance(pier, PierBar):
        return pier.EA * float(pier.wavenumber(omega)) / shape
    return float(pier.base_action(pier.mode_shape(omega, np.array([0.0]), second=True))[0]
                 / shape)


@lru_cache(maxsize=16)
def _legendre(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (numpy's, found once per order; read-only,
    since every member's grid shares them)."""
    rule = np.polynomial.legendre.leggauss(order)
    for part in rule:
        part.setflags(write=False)
    return rule


def _gauss(length: float, k: float, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre points and weights on [0, length] [m], enough panels that
    each holds less than a quarter wavelength at wavenumber k [1/m]."""
    panels = max(4, int(math.ceil(2.0 * k * length / math.pi)) + 2)
    t, w = _legendre(order)
    edges = np.linspace(0.0, length, panels + 1)
    half, mid = np.diff(edges) / 2.0, (edges[:-1] + edges[1:]) / 2.0
    return (mid[:, None] + half[:, None] * t).ravel(), (half[:, None] * w).ravel()


def _span_basis(k: float, L: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The four solutions cos kx, sin kx, e^(-k x), e^(-k (L - x)) of a span at x [m] and
    their slopes, (4, x.size) each."""
    ex, eL = np.exp(-k * x), np.exp(-k * (L - x))
    f = np.array([np.cos(k * x), np.sin(k * x), ex, eL])
    df = k * np.array([-np.sin(k * x), np.cos(k * x), -ex, eL])
    return f, df


def _pier_shape(pier, omega: float, xi: np.ndarray) -> np.ndarray:
    """A pier's exact shape at omega [rad/s] on xi [m] with its base fixed and its top
    free to move (moment-free in bending): `PierBending.mode_shape`'s function, which
    holds for any omega, or sin(kappa xi) for a bar."""
    if isinstance(pier, PierBending):
        return pier.mode_shape(omega, xi)
    return np.sin(pier.wavenumber(omega) * xi)


#: a mode is excited by a uniform ground motion when its participation m(1, phi), relative
#: to sqrt(total mass * modal mass), is above this (below: zero by symmetry, to round-off)
EXCITED = 1e-6


def structure(bridge, direction: str, state: str = "contact") -> ContinuousGirder:
    """The girder of `bridge` over its spans, in bending in `direction`, on its piers
    (`PierBending` horizontally, `PierBar` vertically, each with its own height, section
    and cap mass) through each bearing's K_h or K_z, on its abutments (pinned, or on their
    bearings' K_h or K_z), the bearings of `state` open."""
    if direction not in ("horizontal", "vertical"):
        raise ValueError(f"direction must be 'horizontal' or 'vertical', got {direction!r}")
    horizontal = direction == "horizontal"
    inertia = bridge.girder_inertia_transverse if horizontal else bridge.girder_inertia_vertical
    opened = bridge.open_supports(state)
    supports = []
    for j in range(bridge.n_spans - 1):
        p = bridge.pier(j + 1)
        if horizontal:
            pier = PierBending(p.pier_modulus * p.pier_inertia, p.pier_mass_per_length,
                               p.pier_height, p.cap_mass)
        else:
            pier = PierBar(p.pier_modulus * p.pier_area, p.pier_mass_per_length, p.pier_height,
                           p.cap_mass)
        supports.append(Support(pier, p.bearing_kh if horizontal else p.bearing_kz,
                                engaged=j + 1 not in opened))
    abutments = (PINNED, PINNED)
    if bridge.abutment_bearings:
        abutments = tuple(Abutment(bridge.abutment(node)[0 if horizontal else 1],
                                   engaged=node not in opened)
                          for node in (0, bridge.n_spans))
    return ContinuousGirder(bridge.girder_modulus * inertia, bridge.girder_mass_per_length,
                            bridge.spans, tuple(supports), abutments)


def excited_modes(girder: ContinuousGirder, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The n lowest modes a uniform ground motion excites: (omega [rad/s], participation
    m(1, phi) / sqrt(m(phi, phi)) [kg]); a repeated frequency's modes are rotated so that
    one carries all its participation and the others none."""
    kept = _excited(girder, n)
    return np.array([w for w, _, _ in kept]), np.array([g for _, g, _ in kept])


def excited_shapes(girder: ContinuousGirder, n: int, *point_sets: tuple
                   ) -> tuple[np.ndarray, list[np.ndarray]]:
    """The n lowest excited modes (`excited_modes`) and their exact shapes at each of
    `point_sets` (per member, positions [m] along it, as `ContinuousGirder.member_fields`
    takes them: each span's from its left end, then each pier's from its base): (omega
    [rad/s], per point set the shapes (n, points) normalised to unit length), the mode of
    a repeated frequency the one that carries its eigenspace's participation. For pairing
    another solver's modes with these by shape (the modal assurance criterion,
    `compare.verify.modal`), on one or several meshes of its nodes."""
    kept = _excited(girder, n)
    out = []
    for points in point_sets:
        given = tuple((np.asarray(x, dtype=float), np.ones(len(x))) for x in points)
        shapes = np.array([np.concatenate([f.values for f in girder.member_fields(
            w, vector, points=given)]) for w, _, vector in kept])
        out.append(shapes / np.linalg.norm(shapes, axis=1, keepdims=True))
    return np.array([w for w, _, _ in kept]), out


@lru_cache(maxsize=256)
def _excited(girder: ContinuousGirder, n: int) -> tuple[tuple[float, float, np.ndarray], ...]:
    """(omega [rad/s], participation [kg], nodal vector of the participating mode, read-only)
    of the n lowest modes a uniform ground motion excites (`excited_modes`); found once per
    girder and n, since a new bridge's output step (`periods`) and its trial space ask for
    the same ones."""
    total = girder.m * girder.length + sum(
        s.pier.m * s.pier.H + s.pier.Ma for s in girder.supports if s.pier is not None)
    count = n + 4
    kept, i = [], 0
    while True:
        omega = girder.frequencies(count)
        while i < omega.size and len(kept) < n:
            repeated = int(np.sum(np.abs(omega - omega[i]) <= 1e-10 * omega[i]))
            if i + repeated == omega.size and count <= 40 * n:
                break                   # the last frequency may repeat beyond the list
            vectors = girder.mode_vectors(omega[i], repeated)
            gamma, vector = _eigenspace_load(girder, omega[i], vectors)
            if gamma > EXCITED * math.sqrt(total):
                vector.setflags(write=False)
                kept.append((float(omega[i]), gamma, vector))
            i += repeated
        if len(kept) >= n or count > 40 * n:
            break
        count *= 2
    if len(kept) < n:
        raise ValueError(f"only {len(kept)} modes excited by a uniform ground motion among the "
                         f"{count} lowest")
    return tuple(kept)


def _eigenspace_load(girder: ContinuousGirder, omega: float, vectors: np.ndarray
                     ) -> tuple[float, np.ndarray]:
    """m(1, phi) [kg] of the unit-mass mode of one frequency omega [rad/s] that carries the
    whole load of its eigenspace (the nodal `vectors`, (dofs, multiplicity)), and that
    mode's nodal vector: the modal masses of one frequency's modes need not be orthogonal,
    so it is the norm of the loads in the eigenspace's orthonormal basis, and the mode
    the combination G^-1 loads of the vectors (G their mass Gram matrix)."""
    fields = [girder.member_fields(omega, v) for v in vectors.T]
    loads = np.array([sum(p.m * float(p.weights @ p.values) + p.tip_mass * p.tip for p in f)
                      for f in fields])
    gram = np.array([[_field_overlap(a, b) for b in fields] for a in fields])
    combination = np.linalg.solve(gram, loads)
    return (math.sqrt(max(float(loads @ combination), 0.0)),
            np.asarray(vectors) @ combination)


def _field_overlap(fa: list, fb: list) -> float:
    """m(phi_a, phi_b) [kg m2] of two modes' `member_fields` on one grid."""
    return sum(p.m * float(p.weights @ (p.values * q.values)) + p.tip_mass * p.tip * q.tip
               for p, q in zip(fa, fb))


def periods(bridge, direction: str, state: str = "contact", n: int = 5) -> np.ndarray:
    """Periods [s], longest first, of the n lowest modes of `bridge` that a uniform ground
    motion in `direction` excites, in `state` ("contact", "separated", or "open 1,3": the
    bearings of those interior supports open, counted from the left)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n (number of modes) must be an integer >= 1, got {n!r}")
    girder = structure(bridge, direction, state)
    if state == "separated" and not bridge.abutment_bearings:
        return 2.0 * math.pi / _decoupled_modes(girder, n)
    omega, _ = excited_modes(girder, n)
    return 2.0 * math.pi / omega


def pinned_frequencies(girder: ContinuousGirder, count: int) -> list[float]:
    """The `count` lowest frequencies [rad/s] of the girder alone, simply supported over
    its whole length on its pinned abutments (every bearing open): (j pi / L)^2
    sqrt(EI / m), j = 1 .. count."""
    return [(j * math.pi / girder.length)**2 * math.sqrt(girder.EI / girder.m)
            for j in range(1, count + 1)]


def _decoupled_modes(girder: ContinuousGirder, n: int) -> np.ndarray:
    """The n lowest frequencies [rad/s] a uniform ground motion excites in the state of
    every bearing open on pinned abutments, from its decoupled members' closed forms, where
    `excited_modes` would search the whole structure: the girder simply supported over its
    length (its odd modes; the even ones are antisymmetric and take no load) and each pier
    a cantilever with its cap (`PierBending` or `PierBar`). A frequency two members share
    (equal piers) is one eigenspace with one excited mode, as the search counts it. Equal to
    the search within 1e-12 over the five lowest; higher up, exact where the search drifts
    by up to 1e-10 (tests/test_continuous.py)."""
    found = pinned_frequencies(girder, 2 * n)[::2]
    found += [float(w) for support in girder.supports for w in support.pier.frequencies(n)]
    kept: list[float] = []
    for omega in sorted(found):
        if not kept or omega - kept[-1] > 1e-10 * omega:
            kept.append(omega)
    return np.array(kept[:n])


def static_nodal(girder: ContinuousGirder, uniform: float = 1.0, pair: int | None = None
                 ) -> np.ndarray:
    """The static nodal solution (the free degrees of freedom of `dynamic_stiffness`, a
    held value appended as the last, zero) under a uniform acceleration load `uniform`
    [m/s2] (density m on the members, M_a at the caps) and, with `pair`, a unit force pair
    at that bearing (0-based, in the order of `ContinuousGirder.contacts`: +1 N on the
    girder, -1 N on the pier top, the ground taking it at an abutment).

    The girder by its static beam stiffness with the uniform load's fixed-end forces, each
    pier by its static top stiffness 1 / c with c its top flexibility, loaded at the top by
    the force that holds its top still under its own weight (a_uniform(H) / c: m H / 2 for a
    bar, 3 m H / 8 in bending) and its cap; the engaged bearings as springs."""
    w, theta, top, n = girder._dofs()
    f = np.zeros(n)
    for i, L in enumerate(girder.spans):
        fe = uniform * girder.m * np.array([L / 2.0, L**2 / 12.0, L / 2.0, -L**2 / 12.0])
        for r, ir in enumerate([w[i], theta[i], w[i + 1], theta[i + 1]]):
            if ir is not None:
                f[ir] += fe[r]
    tops = []
    for i, support in enumerate(girder.supports):
        pier = support.pier
        if pier is None:
            continue
        flexibility = float(pier.static_point(np.array([pier.H]))[0])
        held = float(pier.static_uniform(np.array([pier.H]))[0]) / flexibility
        tops.append(1.0 / flexibility)
        f[top[i]] += uniform * (held + pier.Ma)
    if pair is not None:
        over, under = girder.contacts()[pair]
        f[over] += 1.0
        if under is not None:
            f[under] -= 1.0
    K = girder._assemble([static_span(girder.EI, L)[None] for L in girder.spans],
                         [np.array([t]) for t in tops])[0]
    return np.append(np.linalg.solve(K, f), 0.0)


def static_span(EI: float, L: float) -> np.ndarray:
    """A span's static beam stiffness (12, 6L, 4L^2, 2L^2) EI / L^3 in (w1, theta1, w2,
    theta2) [N/m, N, N m], `span_stiffness` at omega = 0."""
    return EI / L**3 * np.array([[12.0, 6 * L, -12.0, 6 * L],
                                 [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                                 [-12.0, -6 * L, 12.0, -6 * L],
                                 [6 * L, 2 * L**2, -6 * L, 4 * L**2]])


def static_reactions(bridge) -> tuple[np.ndarray, tuple[float, float]]:
    """Under gravity, every bearing in contact: the compression force of each interior
    support's bearing [N] (left to right) and the two abutments' reactions [N] (their
    bearings' compression where the girder rests on bearings there), from `static_nodal`
    with the uniform load -g. The bearings and the abutments carry the girder's weight
    between them."""
    vertical = structure(bridge, "vertical")
    w, theta, top, _ = vertical._dofs()
    u = static_nodal(vertical, -bridge.gravity)
    # a bearing's compression is K (pier top - girder); the ground is the top at an abutment
    compression = [K * ((0.0 if under is None else u[under]) - u[over])
                   for (over, under), K in zip(vertical.contacts(), vertical.contact_stiffness)]
    k = len(vertical.supports)
    forces = np.array(compression[:k])
    if bridge.abutment_bearings:
        return forces, (float(compression[k]), float(compression[k + 1]))
    # a pinned abutment's reaction is the end span's nodal force there, k u - f at its w
    ends = []
    q = bridge.girder_mass_per_length * bridge.gravity
    for i, row in ((0, 0), (len(vertical.spans) - 1, 2)):
        L = vertical.spans[i]
        local = u[[-1 if d is None else d for d in (w[i], theta[i], w[i + 1], theta[i + 1])]]
        ends.append(float(static_span(vertical.EI, L)[row] @ local + q * L / 2.0))
    return forces, (ends[0], ends[1])
