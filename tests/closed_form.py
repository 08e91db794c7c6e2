"""The paper's closed forms for its two-span bridge, kept as the tests' oracle: the girder
halved by symmetry, and the exact modes of the contact and separation states in both
directions. The solver's one model (`analytic.continuous`, `analytic.trial`) is
checked against them; nothing in the project runs on them.

Contact state (paper Eq 8-13, made consistent in docs/model.md §5): girder and pier coupled by the
bearing spring K at x = 0 / xi = H. The frequency equation is written with the receptances of
the two members,

    f(omega) = 1 + K (alpha_girder(omega) + alpha_pier(omega)) = 0,

which is the paper's Eq 13 divided through. Each receptance increases with omega between its
poles (Foster's reactance theorem), so f increases from -inf to +inf between consecutive poles
of either member and has exactly one root there, and none below the first pole (f(0) > 0).
The roots are bracketed that way and polished with Brent's method; no grid scan.

Separation state (Eq 20-25, with docs/model.md §5's fix of Eq 22): the girder simply supported over
2L and the pier alone (cantilever with the cap mass, or bar with the cap mass vertically).

Fields are carried as `Fields`: samples on a composite Gauss-Legendre grid (for the mass inner
products of Eq 28) plus the point values the responses need, all from closed forms.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from analytic.members import PierBar, PierBending

STATES = ("contact", "separated")
DIRECTIONS = ("horizontal", "vertical")


def _sinh_ratio(k: float, a: np.ndarray, b: float) -> np.ndarray:
    """sinh(k a) / cosh(k b) for 0 <= a <= b without overflow."""
    return (np.exp(k * (a - b)) - np.exp(-k * (a + b))) / (1.0 + np.exp(-2.0 * k * b))


@dataclass(frozen=True)
class Girder:
    """Girder simply supported over 2L (pinned at x = +-L), fields symmetric about x = 0.

    Parameters
    ----------
    EI : float
        Bending stiffness in the direction considered [N m2].
    m : float
        Mass per unit length [kg/m].
    L : float
        Length of one span [m].
    """

    EI: float
    m: float
    L: float

    def wavenumber(self, omega):
        """k = sqrt(omega / a), a = sqrt(EI/m) (paper Eq 9) [1/m]."""
        return np.sqrt(omega / math.sqrt(self.EI / self.m))

    def frequencies(self, n: int) -> np.ndarray:
        """Symmetric simply-supported frequencies omega_j = ((2j-1) pi / 2L)^2 a (Eq 25) [rad/s]."""
        k = (2 * np.arange(1, n + 1) - 1) * math.pi / (2.0 * self.L)
        return k**2 * math.sqrt(self.EI / self.m)

    def receptance(self, omega: float) -> float:
        """Mid-span displacement per unit mid-span force at omega [m/N].

        alpha = (tan kL - tanh kL) / (4 EI k^3); the same bracket as the paper's Eq 13.
        """
        k = self.wavenumber(omega)
        return (math.tan(k * self.L) - math.tanh(k * self.L)) / (4.0 * self.EI * k**3)

    def forced_shape(self, omega: float, x: np.ndarray) -> np.ndarray:
        """Deflection under a unit harmonic force at x = 0 (paper Eq 12, girder part) [m/N]."""
        k = self.wavenumber(omega)
        s = self.L - np.asarray(x, dtype=float)
        return (np.sin(k * s) / math.cos(k * self.L) - _sinh_ratio(k, s, self.L)) / (
            4.0 * self.EI * k**3)

    def mode_shape(self, j: int, x: np.ndarray) -> np.ndarray:
        """j-th symmetric simply-supported mode cos(k_j x), k_j = (2j-1) pi / 2L (Eq 24), unscaled."""
        k = (2 * j - 1) * math.pi / (2.0 * self.L)
        return np.cos(k * np.asarray(x, dtype=float))

    def static_uniform(self, x: np.ndarray) -> np.ndarray:
        """Deflection under the load density m (unit acceleration) over the whole girder [m per m/s2]."""
        s = self.L - np.asarray(x, dtype=float)
        l = 2.0 * self.L
        return self.m * s * (l**3 - 2.0 * l * s**2 + s**3) / (24.0 * self.EI)

    def static_point(self, x: np.ndarray) -> np.ndarray:
        """Deflection under a unit force at x = 0 [m/N]."""
        s = self.L - np.asarray(x, dtype=float)
        l = 2.0 * self.L
        return s * (3.0 * l**2 - 4.0 * s**2) / (48.0 * self.EI)


def members(bridge, direction: str):
    """(girder, pier, bearing stiffness [N/m]) of the model in `direction`: the girder in
    bending about its transverse or vertical axis, the pier in bending (Eq 8-13) or as an
    axial bar (docs/model.md §4), with the bearing's K_h or K_z."""
    if direction not in ("horizontal", "vertical"):
        raise ValueError(f"direction must be 'horizontal' or 'vertical', got {direction!r}")
    horizontal = direction == "horizontal"
    span, p = _paper_span(bridge), bridge.pier(1)
    inertia = bridge.girder_inertia_transverse if horizontal else bridge.girder_inertia_vertical
    girder = Girder(bridge.girder_modulus * inertia, bridge.girder_mass_per_length, span)
    if horizontal:
        pier = PierBending(p.pier_modulus * p.pier_inertia, p.pier_mass_per_length,
                           p.pier_height, p.cap_mass)
    else:
        pier = PierBar(p.pier_modulus * p.pier_area, p.pier_mass_per_length, p.pier_height,
                       p.cap_mass)
    return girder, pier, p.bearing_kh if horizontal else p.bearing_kz


def _paper_span(bridge) -> float:
    """The one span length L of a bridge of two equal spans, the closed forms' geometry."""
    if bridge.n_spans != 2 or bridge.span[0] != bridge.span[1]:
        raise ValueError(f"the closed forms are two equal spans', not {list(bridge.span)}")
    return bridge.span[0]




@lru_cache(maxsize=8)
def _gauss_legendre(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (numpy's, found once per order; read-only,
    since every grid shares them)."""
    rule = np.polynomial.legendre.leggauss(order)
    for part in rule:
        part.setflags(write=False)
    return rule


@dataclass(frozen=True)
class Grid:
    """Quadrature nodes and weights on the half girder [0, L] and the pier [0, H] [m]."""

    x: np.ndarray
    wx: np.ndarray
    xi: np.ndarray
    wxi: np.ndarray

    @classmethod
    def for_wavenumber(cls, L: float, H: float, k_max: float, order: int = 12) -> "Grid":
        """Enough panels that each holds less than a quarter wavelength at `k_max` [1/m]."""
        def composite(length: float):
            panels = max(8, int(math.ceil(2.0 * k_max * length / math.pi)) + 4)
            t, w = _gauss_legendre(order)
            edges = np.linspace(0.0, length, panels + 1)
            half = np.diff(edges) / 2.0
            mid = (edges[:-1] + edges[1:]) / 2.0
            return ((mid[:, None] + half[:, None] * t).ravel(), (half[:, None] * w).ravel())

        x, wx = composite(L)
        xi, wxi = composite(H)
        return cls(x, wx, xi, wxi)


@dataclass(frozen=True)
class Fields:
    """A set of symmetric fields over the structure, one per row.

    girder : (n, Ng) values on the half girder at `Grid.x` [m per unit amplitude]
    pier : (n, Np) values on the pier at `Grid.xi`
    girder_mid : (n,) value at x = 0 (bearing, girder side)
    pier_top : (n,) value at xi = H (bearing, pier side)
    pier_base : (n,) pier-base action: bending moment [N m] or normal force [N] per amplitude
    """

    girder: np.ndarray
    pier: np.ndarray
    girder_mid: np.ndarray
    pier_top: np.ndarray
    pier_base: np.ndarray

    @property
    def count(self) -> int:
        return self.girder.shape[0]

    @property
    def bearing(self) -> np.ndarray:
        """Bearing deformation girder_mid - pier_top of each field (the coupling functional)."""
        return self.girder_mid - self.pier_top

    def combine(self, coef: np.ndarray) -> "Fields":
        """Fields sum_i coef[i, j] row_i, one per column of `coef`."""
        c = np.asarray(coef)
        return Fields(c.T @ self.girder, c.T @ self.pier, c.T @ self.girder_mid,
                      c.T @ self.pier_top, c.T @ self.pier_base)

    @staticmethod
    def stack(parts: list["Fields"]) -> "Fields":
        return Fields(*(np.concatenate([getattr(p, name) for p in parts], axis=0)
                        for name in ("girder", "pier", "girder_mid", "pier_top", "pier_base")))


@dataclass(frozen=True)
class MassMetric:
    """The mass inner product m(u, v) = 2 int_0^L m_b u v dx + int_0^H m_c u v dxi + M_a u(H) v(H).

    The factor 2 counts both girder halves (fields are symmetric about x = 0); M_a is the cap
    mass lumped at the pier top (Eq 28 with the lumped masses, docs/model.md §4).
    """

    grid: Grid
    m_girder: float
    m_pier: float
    Ma: float

    def gram(self, a: Fields, b: Fields) -> np.ndarray:
        return (2.0 * self.m_girder * (a.girder * self.grid.wx) @ b.girder.T
                + self.m_pier * (a.pier * self.grid.wxi) @ b.pier.T
                + self.Ma * np.outer(a.pier_top, b.pier_top))

    def rigid_overlap(self, a: Fields) -> np.ndarray:
        """m(1, u) for each field: the participation of a uniform ground acceleration (Eq 16)."""
        return (2.0 * self.m_girder * a.girder @ self.grid.wx
                + self.m_pier * a.pier @ self.grid.wxi + self.Ma * a.pier_top)


@dataclass(frozen=True)
class ModeSet:
    """Exact modes of one state and direction, mass-orthonormal (Phi^T M Phi = I).

    omega : natural circular frequencies, ascending [rad/s]
    fields : the mode shapes
    parts : for the separation state, "girder" or "pier" per mode; "coupled" in contact
    """

    direction: str
    state: str
    omega: np.ndarray
    fields: Fields
    parts: tuple[str, ...]

    @property
    def periods(self) -> np.ndarray:
        """Natural periods 2 pi / omega, longest first [s]."""
        return 2.0 * math.pi / self.omega


def contact_frequencies(girder, pier, K: float, n: int) -> np.ndarray:
    """The n lowest roots of 1 + K (alpha_g + alpha_p) = 0 [rad/s] (Eq 13, docs/model.md §5);
    kept per members, stiffness and n (a solve asks for the same ones from its modes, its
    periods and its step limit)."""
    return np.array(_contact_frequencies(girder, pier, float(K), int(n)))


@lru_cache(maxsize=256)
def _contact_frequencies(girder, pier, K: float, n: int) -> tuple[float, ...]:
    poles = np.sort(np.concatenate([girder.frequencies(n + 1), pier.frequencies(n + 1)]))[: n + 1]

    def f(omega):
        return 1.0 + K * (girder.receptance(omega) + pier.receptance(omega))

    roots = []
    for lo, hi in zip(poles[:-1], poles[1:]):
        if hi - lo <= 1e-9 * hi:
            raise ValueError(
                f"girder and pier natural frequencies coincide at {lo:.6g} rad/s: the bearing "
                "carries no force in that mode; perturb a parameter slightly")
        a, b = lo * (1.0 + 1e-12), hi * (1.0 - 1e-12)
        fa, fb = f(a), f(b)
        if fa >= 0.0:      # a very soft bearing: the root lies within 1e-12 of the pole below
            roots.append(a)
        elif fb <= 0.0:    # ... or of the pole above
            roots.append(b)
        else:
            roots.append(brentq(f, a, b, xtol=1e-13, rtol=1e-15, maxiter=200))
    return tuple(roots)


def _normalize(metric: MassMetric, fields: Fields) -> Fields:
    norms = np.sqrt(np.diag(metric.gram(fields, fields)))
    return fields.combine(np.diag(1.0 / norms))


def _sample(girder_vals, pier_vals, pier_second, pier, grid_pts) -> Fields:
    x, xi = grid_pts
    return Fields(
        girder=np.atleast_2d(girder_vals(x)),
        pier=np.atleast_2d(pier_vals(xi)),
        girder_mid=np.atleast_1d(girder_vals(np.array([0.0]))[..., 0]),
        pier_top=np.atleast_1d(pier_vals(np.array([pier.H]))[..., 0]),
        pier_base=np.atleast_1d(pier.base_action(pier_second(np.array([0.0]))[..., 0])),
    )


def _grid_for(bridge, direction: str, n: int) -> tuple[Grid, tuple]:
    girder, pier, K = members(bridge, direction)
    # The highest wavenumber any field of this direction will have: a safe upper bound is the
    # (n+2)-th pole of either member (contact roots interlace those poles).
    omega_max = max(girder.frequencies(n + 2)[-1], pier.frequencies(n + 2)[-1])
    k_max = max(float(girder.wavenumber(omega_max)), float(pier.wavenumber(omega_max)))
    grid = Grid.for_wavenumber(_paper_span(bridge), bridge.pier(1).pier_height, k_max)
    return grid, (girder, pier, K)


def metric_for(bridge, direction: str, n: int) -> MassMetric:
    """The mass inner product on a grid fine enough for n modes per state."""
    grid, (girder, pier, _) = _grid_for(bridge, direction, n)
    return MassMetric(grid, girder.m, pier.m, pier.Ma)


def exact_modes(bridge, direction: str, state: str, n: int, metric: MassMetric | None = None,
                stiffness: float | None = None) -> ModeSet:
    """The n lowest exact modes of `state` per member, mass-normalized.

    In contact: the n lowest coupled modes. Separated: n girder modes and n pier modes
    (the paper's Eq 26 keeps i = 1..n of each), sorted by frequency. `stiffness` [N/m]
    replaces the bearing's in contact: a shear key engaged couples the same two points
    (Eq 34), through K_p alone or K_h + K_p.
    """
    _check(direction, state, n)
    girder, pier, K = members(bridge, direction)
    K = K if stiffness is None else stiffness
    metric = metric or metric_for(bridge, direction, n)
    pts = (metric.grid.x, metric.grid.xi)

    def zeros(a):
        return np.zeros_like(np.asarray(a, dtype=float))

    rows, omegas, parts = [], [], []
    if state == "contact":
        for w in contact_frequencies(girder, pier, K, n):
            # unit force on the girder, its reaction on the pier (the bearing pair)
            rows.append(_sample(lambda x, w=w: girder.forced_shape(w, x),
                                lambda xi, w=w: -pier.forced_shape(w, xi),
                                lambda xi, w=w: -pier.forced_shape(w, xi, second=True), pier, pts))
            omegas.append(w)
            parts.append("coupled")
    else:
        for j, w in enumerate(girder.frequencies(n), start=1):
            rows.append(_sample(lambda x, j=j: girder.mode_shape(j, x), zeros, zeros, pier, pts))
            omegas.append(w)
            parts.append("girder")
        for w in pier.frequencies(n):
            rows.append(_sample(zeros, lambda xi, w=w: pier.mode_shape(w, xi),
                                lambda xi, w=w: pier.mode_shape(w, xi, second=True), pier, pts))
            omegas.append(w)
            parts.append("pier")
    order = np.argsort(omegas)
    fields = _normalize(metric, Fields.stack([rows[i] for i in order]))
    return ModeSet(direction, state, np.asarray(omegas)[order], fields,
                   tuple(parts[i] for i in order))


def static_field(bridge, direction: str, state: str, metric: MassMetric,
                 stiffness: float | None = None) -> tuple[Fields, float]:
    """Static response to a unit uniform acceleration load (density m, M_a at the cap).

    Returns the field and the bearing force on the girder [N per m/s2] (0 when separated).
    `stiffness` [N/m] replaces the bearing's in contact, as in `exact_modes`.
    Gravity is this load times -g in the vertical direction; a ground acceleration a(t) loads
    the structure with -a(t) times it. In contact the bearing force follows from
    compatibility, F = (u_p(H) - y_g(0)) / (1/K + c_g + c_p) with the members' flexibilities.
    """
    girder, pier, K = members(bridge, direction)
    K = K if stiffness is None else stiffness
    if state == "contact":
        a_g = float(girder.static_uniform(np.array([0.0]))[0])
        c_g = float(girder.static_point(np.array([0.0]))[0])
        c_p = float(pier.static_point(np.array([pier.H]))[0])
        a_p = float(pier.static_uniform(np.array([pier.H]))[0]) + pier.Ma * c_p
        force = (a_p - a_g) / (1.0 / K + c_g + c_p)
    else:
        force = 0.0
    tip = pier.Ma - force
    fields = _sample(lambda x: girder.static_uniform(x) + force * girder.static_point(x),
                     lambda xi: pier.static_uniform(xi) + tip * pier.static_point(xi),
                     lambda xi: pier.static_uniform(xi, True) + tip * pier.static_point(xi, True),
                     pier, (metric.grid.x, metric.grid.xi))
    return fields, force


def periods(bridge, direction: str, state: str, n: int = 5) -> np.ndarray:
    """Periods [s], longest first, of the n lowest modes a uniform ground motion excites.

    Parameters
    ----------
    bridge : bridge.Bridge
        The paper's two spans.
    direction : {"horizontal", "vertical"}
    state : {"contact", "separated"}
        In the separated state the girder's and the pier's modes are merged and the n longest
        periods of the two are returned.
    n : int
        Number of periods.
    """
    _check(direction, state, n)
    girder, pier, K = members(bridge, direction)
    if state == "contact":
        omega = contact_frequencies(girder, pier, K, n)
    else:
        omega = np.sort(np.concatenate([girder.frequencies(n), pier.frequencies(n)]))[:n]
    return 2.0 * math.pi / omega


def _check(direction: str, state: str, n: int) -> None:
    if direction not in DIRECTIONS:
        raise ValueError(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    if state not in STATES:
        raise ValueError(f"state must be one of {STATES}, got {state!r}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n (number of modes) must be an integer >= 1, got {n!r}")
