"""Exact time integration of the modal equations for closed-form loads (paper Eq 15-17, 26).

The modal equations of one state,

    q'' + C q' + diag(omega^2) q = p a(t) + f0,

are written in first-order form x' = A x + B(t), x = [q, q'], and A is diagonalised once per
state: z = V^-1 x, z' = lambda z + g a(t) + g0. On a `bridge.Segment` the ground
acceleration is a(t0 + tau) = c0 + c1 tau + sum_j c_j exp(mu_j tau), and every term has a
closed-form convolution with exp(lambda tau):

    int_0^tau exp(lambda (tau - s)) exp(mu s) ds = tau exp(lambda tau) phi1((mu - lambda) tau)
    int_0^tau exp(lambda (tau - s)) s ds          = tau^2 phi2(lambda tau)

with phi1(x) = (e^x - 1)/x and phi2(x) = (e^x - 1 - x)/x^2 evaluated without cancellation.
This is the paper's Duhamel integral (Eq 17) in closed form; it stays exact at resonance and
without damping, and it takes a full (non-proportional) damping matrix, which the bearing
dashpot gives. A recorded motion is linear between samples, the Nigam-Jennings case: its
samples are merged into a `LinearRun` and marched by the exact one-step recursion, all
samples at once. Away from resonance the convolutions are replaced by particular solutions
(cheaper, same result), and only one of each conjugate eigenpair is evaluated.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

# exp_convolution and phi1 live beside ExpSum, whose secular terms are such convolutions
from .expsum import ExpSum, exp_convolution, phi1
from .filters import states_from_rest


#: A forcing term within this relative distance of an eigenvalue, |mu - lam_k| <= RESONANCE
#: |lam_k|, is convolved instead of split into free vibration and particular solution: the
#: split cancels, with a relative error of about eps / (|mu - lam_k| tau), 1e-12 / (|lam_k|
#: tau) at the edge. Measured per mode: against the largest eigenvalue (the stiff contact
#: mode, 3700 rad/s) a forcing at 0.23 s fell within 4e-3 rad/s of the 27.3 rad/s
#: horizontal mode and took the slow path with no accuracy to gain.
RESONANCE = 1e-4


def phi2(x: np.ndarray) -> np.ndarray:
    """(exp(x) - 1 - x) / x^2, 1/2 at x = 0; a Taylor series where the direct form cancels."""
    x = np.asarray(x, dtype=complex)
    out = np.empty_like(x)
    small = np.abs(x) < 1e-2
    xs = x[small]
    out[small] = 0.5 + xs * (1 / 6 + xs * (1 / 24 + xs * (1 / 120 + xs / 720)))
    xl = x[~small]
    out[~small] = (np.expm1(xl) - xl) / xl**2
    return out


def _ground_parts(E, c1g, c2g, g, inv, const, slope) -> tuple[np.ndarray, ...]:
    """`ModalSystem._record_parts` from its factors: the states from rest, R_{k+1} = E R_k +
    c1 g a_k + c2 g b_k (a linear filter per mode; compiled where numba runs,
    `analytic.filters.states_from_rest`), the particular solution's ramp
    D_k = -g b_k / lam and steady part S_k = (D_k - g a_k) / lam, and R_k - S_k."""
    states = states_from_rest(E, c1g, c2g, const, slope)
    ramp = -np.outer(slope, g * inv)
    steady = (ramp - np.outer(const, g)) * inv
    return states, states - steady, steady, ramp


@dataclass(frozen=True, eq=False)
class LinearRun:
    """Consecutive linear pieces of a record, all of length h [s] (the Nigam-Jennings case).

    a(t0 + k h + s) = const[k] + slope[k] s for 0 <= s <= h, k = 0 .. K-1 [m/s2, m/s3].
    `ModalSystem.propagate` takes one in place of a `bridge.Segment` and marches the modal
    state from sample to sample by the exact one-step recursion, all samples at once.
    Compared and hashed by identity (its arrays are not hashable): one run is made per
    solve and direction, and the systems cache their work on it.
    """

    t0: float
    h: float
    const: np.ndarray
    slope: np.ndarray

    @property
    def t1(self) -> float:
        return self.t0 + self.h * self.const.size

    @property
    def terms(self) -> tuple:
        return ()

    def sample(self, t: np.ndarray) -> np.ndarray:
        """The index of the piece holding each time t [s] (clipped to the run)."""
        return np.clip(np.floor((t - self.t0) / self.h + 1e-9).astype(int), 0,
                       self.const.size - 1)


@dataclass(frozen=True)
class ModalSystem:
    """One state's modal equations, diagonalised for exact propagation.

    omega : (r,) circular frequencies [rad/s]
    lam, V, Vinv : eigen-decomposition of the first-order operator
    g, g0 : V^-1 applied to the modal load per unit ground acceleration p and to the
        constant modal load f0 (gravity, bearing pre-strain)
    """

    omega: np.ndarray
    lam: np.ndarray
    V: np.ndarray
    Vinv: np.ndarray
    g: np.ndarray
    g0: np.ndarray
    paired: bool = False
    # per ground-motion segment: the particular-solution coefficients, or None near resonance
    _particular: dict = field(default_factory=dict, compare=False, repr=False)
    # per record run: the ground response at its samples (independent of the constant load,
    # so `with_constant` copies share it)
    _ground: dict = field(default_factory=dict, compare=False, repr=False)
    # the compiled loop's arrays of this system that do not depend on the motion, by what
    # they do depend on (`analytic.switched_kernel.Prepared`): shared by `fresh` copies
    _loop: dict = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def build(cls, omega, damping, load, constant) -> "ModalSystem":
        omega = np.asarray(omega, dtype=float)
        r = omega.size
        A = np.zeros((2 * r, 2 * r))
        A[:r, r:] = np.eye(r)
        A[r:, :r] = -np.diag(omega**2)
        A[r:, r:] = -np.asarray(damping, dtype=float)
        lam, V = np.linalg.eig(A)
        Vinv = np.linalg.inv(V)
        zeros = np.zeros(r)
        g = Vinv @ np.concatenate([zeros, load])
        g0 = Vinv @ np.concatenate([zeros, constant])
        # LAPACK returns the eigenpairs of a real matrix as conjugate pairs side by side; the
        # modal state of a real motion then pairs the same way, and half of it is enough
        paired = bool(lam.size % 2 == 0 and np.all(lam[0::2].imag > 0.0)
                      and np.array_equal(lam[1::2], lam[0::2].conj())
                      and np.array_equal(V[:, 1::2], V[:, 0::2].conj()))
        return cls(omega, lam, V, Vinv, g, g0, paired)

    def with_constant(self, constant: np.ndarray) -> "ModalSystem":
        """The same system with another constant modal load f0 (no new eigen-solve)."""
        r = self.size
        g0 = self.Vinv @ np.concatenate([np.zeros(r), constant])
        return replace(self, g0=g0, _particular={}, _loop={})

    def fresh(self) -> "ModalSystem":
        """The same system with empty caches of work on a motion: one solve's copy of a
        system shared between solves (the compiled loop's motion-free arrays stay shared)."""
        return replace(self, _particular={}, _ground={})

    @property
    def size(self) -> int:
        return self.omega.size

    def to_modal(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        return self.Vinv @ np.concatenate([q, qdot])

    def propagate(self, z0: np.ndarray, segment, t0: float, tau: np.ndarray) -> np.ndarray:
        """z at t0 + tau (nt,) -> (nt, 2r), starting from z0 at t0.

        `segment` is the `bridge.Segment` of the ground acceleration that covers
        [t0, t0 + max(tau)], or None for no ground acceleration.

        Away from resonance the solution is written as free vibration plus the particular
        solution of each forcing term, z = e^(lam tau) (z0 - P(0)) + P(tau): one exponential
        per mode and one per term, no division over the time grid. Within `RESONANCE` of a
        mode's own eigenvalue, where that splitting cancels, the convolution form below is
        used instead.
        """
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        lam = self.lam
        if isinstance(segment, LinearRun):
            return self._propagate_run(z0, segment, t0, tau)
        coefficients = self._coefficients(segment)
        if coefficients is not None:
            return self._propagate_particular(z0, segment, t0, tau, coefficients)
        e_lam = np.exp(np.outer(tau, lam))
        z = e_lam * z0[None, :]
        e0 = exp_convolution(lam, 0.0, tau, e_lam)
        z = z + self.g0[None, :] * e0
        if segment is None:
            return z
        # the segment's expression is in tau measured from segment.t0, not from t0
        shift = t0 - segment.t0
        forcing = (segment.const + segment.slope * shift) * e0
        if segment.slope != 0.0:
            forcing = forcing + segment.slope * tau[:, None] ** 2 * phi2(np.outer(tau, lam))
        for coef, rate in segment.terms:
            forcing = forcing + coef * np.exp(rate * shift) * exp_convolution(lam, rate, tau, e_lam)
        return z + self.g[None, :] * forcing

    def _coefficients(self, segment):
        """Particular-solution coefficients for `segment` (cached), None near resonance:
        (steady, ramp, [(d_j, mu_j)]) with P = steady + ramp tau + sum_j d_j e^(mu_j tau)
        for the segment's own tau; the shift to another start is applied by the caller."""
        key = None if segment is None else (segment.const, segment.slope, segment.terms)
        if key in self._particular:
            return self._particular[key]
        lam = self.lam
        if segment is None:
            found = (-self.g0 / lam, np.zeros_like(lam), [])
        elif any(np.min(np.abs(rate - lam) / np.abs(lam)) <= RESONANCE
                 for _, rate in segment.terms):
            found = None
        else:
            found = (-(self.g0 + self.g * segment.const) / lam - self.g * segment.slope / lam**2,
                     -self.g * segment.slope / lam,
                     [(self.g * coef / (rate - lam), rate) for coef, rate in segment.terms])
        self._particular[key] = found
        return found

    def split_coefficients(self, segment):
        """`_coefficients` with every forcing term split by mode: (steady, ramp,
        [(d_j, mu_j, resonant_j)]), where for the modes within `RESONANCE` of mu_j
        (resonant_j) d_j holds g c_j, the factor of the term's convolution
        G(tau) = int_0^tau e^(lam (tau - s)) e^(mu_j s) ds (`analytic.kernel.secular`, a
        particular solution with G(0) = 0), and elsewhere the particular solution's
        g c_j / (mu_j - lam) as `_coefficients` has it. The compiled loop's form of every
        segment, resonant or not (`analytic.modal_kernel.coefficients`)."""
        found = self._coefficients(segment)
        if found is not None:
            steady, ramp, terms = found
            return steady, ramp, [(d, rate, np.zeros(self.lam.size, dtype=bool))
                                  for d, rate in terms]
        lam, g = self.lam, self.g
        steady = -(self.g0 + g * segment.const) / lam - g * segment.slope / lam**2
        terms = []
        for coef, rate in segment.terms:
            resonant = np.abs(rate - lam) / np.abs(lam) <= RESONANCE
            with np.errstate(divide="ignore", invalid="ignore"):
                d = np.where(resonant, g * coef, g * coef / (rate - lam))
            terms.append((d, rate, resonant))
        return steady, -g * segment.slope / lam, terms

    def _propagate_particular(self, z0, segment, t0: float, tau: np.ndarray,
                              coefficients) -> np.ndarray:
        """`propagate` by particular solutions (lam != 0 always: every omega > 0).

        z' = lam z + g0 + g a, with a(segment.t0 + s) = c + k s + sum_j c_j e^(mu_j s):
        P(s) = -(g0 + g c) / lam - g k / lam^2 - g k s / lam + sum_j g c_j e^(mu_j s) / (mu_j - lam),
        evaluated at s = shift + tau with shift = t0 - segment.t0.
        """
        # with conjugate pairs, evaluate the first of each pair and mirror the second
        free, steady, ramp, terms = self._particular_from(z0, segment, t0, coefficients)
        z = np.exp(np.outer(tau, self.lam[self._half()])) * free[None, :] + steady[None, :]
        if ramp is not None:
            z = z + np.outer(tau, ramp)
        for d, rate in terms:
            z = z + np.outer(np.exp(rate * tau), d)
        return self._mirrored(z)

    def _particular_from(self, z0, segment, t0: float, coefficients):
        """The particular solution's parts from t0 on, first of each pair: (free vibration
        z0 - P(0), steady part, ramp or None, [(d_j, mu_j)]) with P(tau) = steady + ramp tau +
        sum_j d_j e^(mu_j tau) (`_coefficients` shifted from the segment's start to t0)."""
        half = self._half()
        steady, ramp, terms = coefficients
        shift = 0.0 if segment is None else t0 - segment.t0
        steady = steady[half] + ramp[half] * shift
        terms = [(d[half] * np.exp(rate * shift), rate) for d, rate in terms]
        free = z0[half] - steady - sum((d for d, _ in terms), np.zeros_like(steady))
        sloped = segment is not None and segment.slope != 0.0
        return free, steady, ramp[half] if sloped else None, terms

    def _propagate_run(self, z0, run: LinearRun, t0: float, tau: np.ndarray) -> np.ndarray:
        """`propagate` over a `LinearRun` (Nigam & Jennings 1969, exact for linear pieces).

        R(t), the response from rest at the run's start, is known at every sample from the
        one-step recursion R_(k+1) = E R_k + F_k (E = e^(lam h)), computed once per system
        and run by a linear filter per mode; between samples, from the sample before:
            R(t_k + u) = e^(lam u) R_k + c1(u) (g0 + g a_k) + c2(u) g b_k,
            c1(u) = u phi1(lam u), c2(u) = u^2 phi2(lam u)
        (a_k, b_k the piece's value and slope). Any other state differs from R by a free
        vibration, so z(t) = e^(lam (t - t0)) (z0 - R(t0)) + R(t): each call costs the
        requested times only, wherever in the record they are.
        """
        half = self._half()
        t_abs = t0 + tau
        z = (np.exp(np.outer(tau, self.lam[half])) * self.run_free(z0, run, t0)[None, :]
             + self._run_reference(run, t_abs))
        return self._mirrored(z)

    def _run_reference(self, run: LinearRun, t: np.ndarray) -> np.ndarray:
        """R(t) of `_propagate_run` at times t [s] -> (nt, m), the first of each pair."""
        half = self._half()
        lam, g, g0 = self.lam[half], self.g[half], self.g0[half]
        k = run.sample(t)
        u = t - (run.t0 + k * run.h)
        lu = np.outer(u, lam)
        c1, c2 = u[:, None] * phi1(lu), (u**2)[:, None] * phi2(lu)
        load = g0[None, :] + g[None, :] * run.const[k][:, None]
        # the constant load from rest in closed form: (g0 / lam) (E^k - 1)
        R_k = (self._ground_at_samples(run, half)[k]
               + (g0 / lam)[None, :] * np.expm1(np.outer(k * run.h, lam)))
        return (np.exp(lu) * R_k + c1 * load
                + c2 * (g[None, :] * run.slope[k][:, None]))

    def _half(self) -> slice:
        """The first of each conjugate pair, or every mode if unpaired."""
        return slice(0, None, 2) if self.paired else slice(None)

    def half_observer(self, observe: np.ndarray) -> np.ndarray:
        """(m, C) W with Re(z @ observe) = Re(z[first of each pair] @ W) for real
        observations (an `observer`), since the second of a pair is the conjugate."""
        return 2.0 * observe[0::2] if self.paired else observe

    def exponential_form(self, z0: np.ndarray, segment, t0: float, W: np.ndarray
                         ) -> ExpSum | None:
        """The real columns Re(z(t0 + tau) @ observe) on one piece of the ground motion (a
        `bridge.Segment` or None) as an `ExpSum` in tau [s], one exponential per mode and
        forcing term, from z0 at t0, with W = `half_observer(observe)`. None near a
        resonance, where the particular solution does not exist (`propagate` takes the
        convolution form there)."""
        coefficients = self._coefficients(segment)
        if coefficients is None:
            return None
        free, steady, ramp, terms = self._particular_from(z0, segment, t0, coefficients)
        coef = np.concatenate([free[:, None] * W] + [(d @ W)[None, :] for d, _ in terms])
        exps = np.concatenate([self.lam[self._half()], [rate for _, rate in terms]])
        slope = (ramp @ W).real if ramp is not None else np.zeros(W.shape[1])
        return ExpSum(exps, np.array([0.0, np.inf]), coef[None], (steady @ W).real[None],
                      slope[None])

    def run_free(self, z0: np.ndarray, run: LinearRun, t0: float) -> np.ndarray:
        """z0 - R(t0) (first of each pair): the free vibration that `run_form` carries."""
        return z0[self._half()] - self._run_reference(run, np.array([t0]))[0]

    def run_form(self, free: np.ndarray, run: LinearRun, t0: float, W: np.ndarray,
                 lo: float, hi: float) -> ExpSum:
        """`exponential_form` on the samples of a record `run` that cover t0 + [lo, hi] [s],
        for the state with free vibration `free` (`run_free`) at t0.

        `_propagate_run`'s c1 and c2 written out: on sample k (from t_k, u = t - t_k),
        R = e^(lam u) (R_k - S_k) + S_k + u D_k with the particular solution's steady part
        S_k = -G_k / lam - H_k / lam^2 and ramp D_k = -H_k / lam (G_k = g0 + g a_k,
        H_k = g b_k). The constant load's share of R_k - S_k is (g0 / lam) e^(lam (t_k -
        t_run)); the ground's share is cached (`_record_parts`); the free vibration is
        e^(lam (t_k - t0)) e^(lam u) free."""
        half = self._half()
        lam, g0 = self.lam[half], self.g0[half]
        first, last = run.sample(np.array([t0 + lo, t0 + hi]))
        k = np.arange(first, last + 1)
        t_k = run.t0 + k * run.h
        _, amplitude, steady, ramp = (part[k] for part in self._record_parts(run, half))
        carried = free + (g0 / lam) * np.exp(lam * (t0 - run.t0))
        amplitude = np.exp(np.outer(t_k - t0, lam)) * carried[None, :] + amplitude
        steady = steady - (g0 / lam)[None, :]
        return ExpSum(lam, np.append(t_k - t0, t_k[-1] + run.h - t0),
                      amplitude[:, :, None] * W[None, :, :], (steady @ W).real,
                      (ramp @ W).real)

    def _ground_at_samples(self, run: LinearRun, half) -> np.ndarray:
        """(K, m) states at the run's samples from rest under the ground load alone."""
        return self._record_parts(run, half)[0]

    def _record_parts(self, run: LinearRun, half) -> tuple[np.ndarray, ...]:
        """(K, m) each, the ground load's parts at the run's samples (cached: shared by the
        systems that differ only in their constant load): the states from rest, and for
        `run_form` R_k - S_k, S_k and D_k without the constant load."""
        if run not in self._ground:
            self._ground[run] = _ground_parts(*self._record_factors(run, half), run.const,
                                              run.slope)
        return self._ground[run]

    def _record_factors(self, run: LinearRun, half) -> tuple[np.ndarray, ...]:
        """(E, c1 g, c2 g, g, 1 / lam) of `_ground_parts` for the run's sample length."""
        lam, g = self.lam[half], self.g[half]
        h = run.h
        c1, c2 = h * phi1(lam * h), h**2 * phi2(lam * h)
        inv = 1.0 / lam                    # complex division is the costly operation
        return np.exp(lam * h), c1 * g, c2 * g, g, inv

    def _mirrored(self, z: np.ndarray) -> np.ndarray:
        """Full modal states from the first of each conjugate pair (as is, if unpaired)."""
        if not self.paired:
            return z
        full = np.empty((z.shape[0], self.lam.size), dtype=complex)
        full[:, 0::2] = z
        full[:, 1::2] = z.conj()
        return full

    def observer(self, vectors: np.ndarray) -> np.ndarray:
        """(2r, 2w) map from modal-state rows to [vectors^T q, vectors^T q'] for (r, w)
        `vectors`: the watched combinations without forming q and q' themselves."""
        r = self.size
        return np.concatenate([self.V[:r].T @ vectors, self.V[r:].T @ vectors], axis=1)

    def displacement_velocity(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q') from modal-state rows z (nt, 2r) -> each (nt, r), real."""
        x = (z @ self.V.T).real
        r = self.size
        return x[:, :r], x[:, r:]
