"""Closed-form solutions for the piers of the model: a pier in bending, a pier as a bar
(the girder's spans are `analytic.continuous`'s; the paper's two-span girder, halved by
symmetry, is the tests' oracle in tests/closed_form.py).

Everything here is exact for Euler-Bernoulli beams and an axial bar. Coordinates: xi in
[0, H] from the fixed base to the top, where the cap mass M_a sits.

Each member gives its own natural frequencies (the separation-state modes, paper Eq 21-25),
its driving-point receptance at the bearing (displacement per unit force at frequency omega,
from which the contact-state frequency equation follows, docs/model.md §5), the shape it takes
under a unit harmonic force at the bearing, and its static shapes under a unit uniform
acceleration load and a unit point force. Hyperbolic functions are written through
exp(-k x) and tanh so that the 20th mode is as accurate as the first.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq


def _cosh_ratio(k: float, a: np.ndarray, b: float) -> np.ndarray:
    """cosh(k a) / cosh(k b) for 0 <= a <= b without overflow."""
    return (np.exp(k * (a - b)) + np.exp(-k * (a + b))) / (1.0 + np.exp(-2.0 * k * b))


@dataclass(frozen=True)
class PierBending:
    """Cantilever pier (fixed base, moment-free top) with the cap mass M_a at its top.

    Parameters
    ----------
    EI : float
        Bending stiffness E_c I_c [N m2].
    m : float
        Mass per unit length rho_c A_c [kg/m].
    H : float
        Height [m].
    Ma : float
        Cap-beam mass [kg].
    """

    EI: float
    m: float
    H: float
    Ma: float

    base_action_name = "moment"

    def wavenumber(self, omega):
        """k = sqrt(omega / c_1), c_1 = sqrt(E_c I_c / rho_c A_c) (paper Eq 9) [1/m]."""
        return np.sqrt(omega / math.sqrt(self.EI / self.m))

    def _omega(self, k):
        return k**2 * math.sqrt(self.EI / self.m)

    def frequencies(self, n: int) -> np.ndarray:
        """Natural frequencies of the cantilever with tip mass [rad/s].

        Roots x = kH of 1 + cos x cosh x + (M_a k / rho_c A_c)(cos x sinh x - sin x cosh x) = 0
        (docs/model.md §5; the paper's Eq 25 rearranged). One root lies between consecutive roots
        of tan x = tanh x (the top pinned, M_a -> infinity), the first one below the first of them.
        """
        roots = _cantilever_roots(self.Ma / (self.m * self.H), max(n, ROOTS_AT_ONCE))[:n]
        return self._omega(np.array(roots) / self.H)

    def _parts(self, k: float):
        """The trigonometric and hyperbolic pieces at wavenumber k [1/m] shared by the mode
        shape, the receptance and the forced shape: (sin kH, cos kH, tanh kH, sech kH, r, q)
        with r = (sin kH + sinh kH) / (cos kH + cosh kH) written as r = 1 + q sech kH, so
        that no sinh or cosh of a large argument is formed."""
        x = k * self.H
        s, c, t, sech = math.sin(x), math.cos(x), math.tanh(x), 1.0 / math.cosh(x)
        # (r - 1) cosh(k xi) = q cosh(k xi)/cosh(kH) with q bounded, so no sinh/cosh overflow
        q = (s - c - math.exp(-x)) / (c * sech + 1.0)
        r = 1.0 + q * sech
        return s, c, t, sech, r, q

    def _h(self, k: float, xi: np.ndarray, second: bool):
        """(sin - sinh) - r (cos - cosh), r = (sin kH + sinh kH)/(cos kH + cosh kH), stable form."""
        xi = np.asarray(xi, dtype=float)
        *_, r, q = self._parts(k)
        tail = q * _cosh_ratio(k, xi, self.H) + np.exp(-k * xi)
        if second:
            return k**2 * (-np.sin(k * xi) + r * np.cos(k * xi) + tail)
        return np.sin(k * xi) - r * np.cos(k * xi) + tail

    def _dyn_denominator(self, omega: float, k: float) -> float:
        s, c, t, sech, *_ = self._parts(k)
        return self.EI * k**3 * (sech + c) - omega**2 * self.Ma * (s - t * c)

    def receptance(self, omega: float) -> float:
        """Top displacement per unit top force at omega, cap mass included [m/N]."""
        k = float(self.wavenumber(omega))
        s, c, t, *_ = self._parts(k)
        return (s - t * c) / self._dyn_denominator(omega, k)

    def _forced_scale(self, omega: float) -> tuple[float, float]:
        k = float(self.wavenumber(omega))
        s, c, t, sech, *_ = self._parts(k)
        return k, (c * sech + 1.0) / (2.0 * self._dyn_denominator(omega, k))

    def forced_shape(self, omega: float, xi: np.ndarray, second: bool = False) -> np.ndarray:
        """Deflection (or its second derivative) under a unit harmonic top force [m/N, 1/N]."""
        k, scale = self._forced_scale(omega)
        return scale * self._h(k, xi, second)

    def mode_shape(self, omega: float, xi: np.ndarray, second: bool = False) -> np.ndarray:
        """Free mode at one of `frequencies` (paper Eq 24, pier part), unscaled."""
        return self._h(float(self.wavenumber(omega)), xi, second)

    def static_uniform(self, xi: np.ndarray, second: bool = False) -> np.ndarray:
        """Deflection under the load density m (unit acceleration), cap mass excluded."""
        xi = np.asarray(xi, dtype=float)
        H = self.H
        if second:
            return self.m * (H - xi) ** 2 / (2.0 * self.EI)
        return self.m * xi**2 * (6 * H**2 - 4 * H * xi + xi**2) / (24.0 * self.EI)

    def static_point(self, xi: np.ndarray, second: bool = False) -> np.ndarray:
        """Deflection under a unit force at the top [m/N]."""
        xi = np.asarray(xi, dtype=float)
        if second:
            return (self.H - xi) / self.EI
        return xi**2 * (3.0 * self.H - xi) / (6.0 * self.EI)

    def base_action(self, second_at_base: np.ndarray) -> np.ndarray:
        """Base bending moment E_c I_c y''(0) from the curvature at the base (Eq 31) [N m]."""
        return self.EI * second_at_base


@dataclass(frozen=True)
class PierBar:
    """The pier as an axial bar (fixed base) with the cap mass at its top: the vertical model.

    Parameters
    ----------
    EA : float
        Axial stiffness E_c A_c [N].
    m : float
        Mass per unit length [kg/m].
    H : float
        Height [m].
    Ma : float
        Cap-beam mass [kg].
    """

    EA: float
    m: float
    H: float
    Ma: float

    base_action_name = "axial force"

    def wavenumber(self, omega):
        """kappa = omega / c, c = sqrt(E_c / rho_c) [1/m]."""
        return omega / math.sqrt(self.EA / self.m)

    def frequencies(self, n: int) -> np.ndarray:
        """Roots x = kappa H of cos x - (M_a / rho_c A_c H) x sin x = 0, one in each ((j-1) pi, j pi)."""
        roots = _bar_roots(self.Ma / (self.m * self.H), max(n, ROOTS_AT_ONCE))[:n]
        return np.array(roots) / self.H * math.sqrt(self.EA / self.m)

    def _denominator(self, omega: float) -> float:
        x = self.wavenumber(omega) * self.H
        return self.EA * self.wavenumber(omega) * math.cos(x) - omega**2 * self.Ma * math.sin(x)

    def receptance(self, omega: float) -> float:
        """Top displacement per unit top force at omega, cap mass included [m/N]."""
        return math.sin(self.wavenumber(omega) * self.H) / self._denominator(omega)

    def forced_shape(self, omega: float, xi: np.ndarray, second: bool = False) -> np.ndarray:
        """Displacement (or, with `second`, the strain u') under a unit harmonic top force."""
        kappa = self.wavenumber(omega)
        xi = np.asarray(xi, dtype=float)
        shape = kappa * np.cos(kappa * xi) if second else np.sin(kappa * xi)
        return shape / self._denominator(omega)

    def mode_shape(self, omega: float, xi: np.ndarray, second: bool = False) -> np.ndarray:
        """Free mode sin(kappa xi) at one of `frequencies` (or its strain), unscaled."""
        kappa = self.wavenumber(omega)
        xi = np.asarray(xi, dtype=float)
        return kappa * np.cos(kappa * xi) if second else np.sin(kappa * xi)

    def static_uniform(self, xi: np.ndarray, second: bool = False) -> np.ndarray:
        """Displacement (or strain) under the load density m (unit acceleration), cap excluded."""
        xi = np.asarray(xi, dtype=float)
        if second:
            return self.m * (self.H - xi) / self.EA
        return self.m * (self.H * xi - xi**2 / 2.0) / self.EA

    def static_point(self, xi: np.ndarray, second: bool = False) -> np.ndarray:
        """Displacement (or strain) under a unit top force [m/N]."""
        xi = np.asarray(xi, dtype=float)
        return np.full_like(xi, 1.0 / self.EA) if second else xi / self.EA

    def base_action(self, second_at_base: np.ndarray) -> np.ndarray:
        """Base normal force E_c A_c u'(0) from the strain at the base [N]."""
        return self.EA * second_at_base


#: the members' frequency roots are found this many at a time and kept (each root has its
#: own bracket, so the first n of them do not depend on how many are found)
ROOTS_AT_ONCE = 8


@lru_cache(maxsize=256)
def _cantilever_roots(mu: float, n: int) -> tuple[float, ...]:
    """The n lowest roots x = kH of `PierBending.frequencies`' equation for the mass
    ratio mu = M_a / (rho_c A_c H): a function of mu alone, so a sweep that leaves the pier
    and its cap alone finds them once."""
    def f(x):
        t = math.tanh(x)
        return 1.0 / math.cosh(x) + math.cos(x) + mu * x * (t * math.cos(x) - math.sin(x))

    def propped(j):
        return brentq(lambda x: math.sin(x) - math.tanh(x) * math.cos(x),
                      j * math.pi, j * math.pi + math.pi / 2, xtol=1e-15, rtol=1e-15)

    edges = [0.0] + [propped(j) for j in range(1, n + 1)]
    return tuple(brentq(f, a, b, xtol=1e-15, rtol=1e-15) for a, b in zip(edges[:-1], edges[1:]))


@lru_cache(maxsize=256)
def _bar_roots(beta: float, n: int) -> tuple[float, ...]:
    """The n lowest roots x = kappa H of `PierBar.frequencies`' equation for the mass ratio
    beta = M_a / (rho_c A_c H), one in each ((j-1) pi, j pi)."""
    return tuple(brentq(lambda x: math.cos(x) - beta * x * math.sin(x), (j - 1) * math.pi,
                        j * math.pi, xtol=1e-15, rtol=1e-15) for j in range(1, n + 1))
