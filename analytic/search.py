"""The natural frequencies of a `ContinuousGirder` from its Wittrick-Williams count, the
trial frequencies of each round evaluated at once.

J(omega), the number of frequencies below omega, is exact at any omega: the i-th frequency
is where J steps from i - 1 to i, and a bracket [lo, up] with J(lo) < i <= J(up) holds it
whatever the matrix does in between. Each round evaluates, in one batch of eigenvalue
problems (`ContinuousGirder.inertia`), the points every unfinished frequency asks for:

- its bracket's midpoint, always: the bracket at least halves, and while it holds more than
  the one frequency (or a member's held frequency, where the matrix's entries pass through
  infinity) this bisection is all there is, and it cannot miss a frequency;
- once the bracket holds the frequency alone, the scaled matrix's eigenvalue that changes
  sign there is smooth and crosses zero once, so its linear interpolation between the
  bracket's ends lies near the root: that point and a guard on either side at the
  interpolation's expected error (quadratic in the bracket's width), which close the bracket
  around the root in a handful of rounds where bisection alone takes fifty.

A frequency is done when its bracket is `rtol` wide (relative); the upper end is returned,
as a bisection's would be. The points evaluated are kept per girder (equal girders share
them), so a later call for more frequencies starts from what the earlier ones found. Which
end a bracket closes on depends on the points evaluated before, so the frequencies are
found in blocks of `BLOCK`, each from the state its predecessors left: the points, and so
every frequency to the last bit, are the same whatever calls came before (asked for 5 and
then 20 frequencies or 20 at once). A bracket a few ulp wide may close on either end, and
a bouncing girder's landings amplify that ulp to 1e-5 of a contact force.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

#: how many points each round of the first expansion tries, doubling from the scale of
#: the first span frequency
EXPANSION = 8

#: the guards' distance from the interpolated root, relative to the bracket's width, at
#: most (the interpolation's error is about width^2 / omega once the bracket is narrow)
GUARD = 0.01

#: frequencies are found this many at a time (module docstring)
BLOCK = 16


@lru_cache(maxsize=256)
def search(girder, rtol: float) -> "Search":
    """The frequency search of `girder` to relative width `rtol`, one per equal girder."""
    return Search(girder, rtol)


class Search:
    """The points of one girder's count evaluated so far, sorted by omega [rad/s]: J, the
    members' J0, the scaled matrix's eigenvalues, whether each lay at a member's held
    frequency; and the frequencies found, lowest first."""

    def __init__(self, girder, rtol: float) -> None:
        self.girder, self.rtol = girder, rtol
        self.omega = np.array([0.0])
        self.J = np.array([girder.rigid_modes])
        self.j0 = np.array([-1])
        self.values = np.full((1, girder._plan.n), np.nan)
        self.pole = np.array([True])
        self.found = [0.0] * girder.rigid_modes

    def lowest(self, n: int) -> np.ndarray:
        """The n lowest frequencies [rad/s], each repeated as often as it repeats."""
        while len(self.found) < n:
            self._block(len(self.found) + BLOCK)
        return np.array(self.found[:n])

    def _block(self, n: int) -> None:
        """Find the frequencies after those found up to the n-th."""
        self._bound(n)
        done = {}
        pending = list(range(len(self.found) + 1, n + 1))
        while pending:
            pending = self._round(pending, done)
        self.found += [done[i] for i in range(len(self.found) + 1, n + 1)]

    def _bound(self, n: int) -> None:
        """Points up to one with J >= n, then a grid below it, uniform in the square root
        of omega (as beam frequencies are spaced), that isolates most frequencies at once."""
        girder = self.girder
        scale = (math.pi / max(girder.spans))**2 * math.sqrt(girder.EI / girder.m)
        start = max(scale, self.omega[-1])
        while self.J.max() < n:
            self._add(start * 2.0 ** np.arange(EXPANSION))
            start = self.omega[-1] * 2.0
        top = self.omega[np.flatnonzero(self.J >= n)[0]]
        low = self.found[-1] if self.found else 0.0
        points = 3 * (n - len(self.found)) + EXPANSION
        root = np.linspace(math.sqrt(low), math.sqrt(top), points + 2)[1:-1]
        self._add(root**2)

    def _round(self, pending: list[int], done: dict) -> list[int]:
        """One round: the frequencies of `pending` (1-based) whose bracket is `rtol` wide go
        to `done`, the others' points are evaluated; the ones still pending."""
        proposals, still = [], []
        for i in pending:
            lo, up = self._bracket(i)
            if self.omega[up] - self.omega[lo] <= self.rtol * self.omega[up]:
                done[i] = float(self.omega[up])
                continue
            still.append(i)
            proposals.append(0.5 * (self.omega[lo] + self.omega[up]))
            proposals += self._interpolated(i, lo, up)
        if proposals:
            self._add(np.array(proposals))
        return still

    def _bracket(self, i: int) -> tuple[int, int]:
        """The indices of the known points nearest the i-th frequency: the highest with
        J < i, the lowest with J >= i."""
        return int(np.flatnonzero(self.J < i)[-1]), int(np.flatnonzero(self.J >= i)[0])

    def _interpolated(self, i: int, lo: int, up: int) -> list[float]:
        """The root of the eigenvalue that changes sign in the bracket (lo, up), linearly
        interpolated, and a guard either side; none where the bracket holds more than the
        i-th frequency, or a member's held frequency, or the eigenvalue does not change
        sign."""
        if self.J[lo] != i - 1 or self.J[up] != i or self.j0[lo] != self.j0[up] \
                or self.pole[lo] or self.pole[up]:
            return []
        index = i - 1 - int(self.j0[lo])
        if not 0 <= index < self.values.shape[1]:
            return []
        f_lo, f_up = self.values[lo, index], self.values[up, index]
        if not f_lo > 0.0 > f_up:
            return []
        a, b = self.omega[lo], self.omega[up]
        width = b - a
        x = a + width * f_lo / (f_lo - f_up)
        spread = max(0.5 * self.rtol * b, width * min(GUARD, width / b))
        return [x - spread, x, x + spread]

    def _add(self, points: np.ndarray) -> None:
        """Evaluate the count at the new ones of `points` [rad/s] and keep them, sorted."""
        points = np.unique(points[points > 0.0])
        points = points[~np.isin(points, self.omega)]
        if points.size == 0:
            return
        J, j0, values, pole = self.girder.inertia(points)
        order = np.argsort(np.concatenate([self.omega, points]), kind="stable")
        self.omega = np.concatenate([self.omega, points])[order]
        self.J = np.concatenate([self.J, J])[order]
        self.j0 = np.concatenate([self.j0, j0])[order]
        self.values = np.concatenate([self.values, values])[order]
        self.pole = np.concatenate([self.pole, pole])[order]
