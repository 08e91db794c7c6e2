"""Lognormal fragility functions P(exceeded | IM = x) = Phi(ln(x / median) / beta).

Three estimators, one for each way of running a suite (Baker 2015, Earthquake Spectra
31(1):579-599):

* `fit_lognormal`: maximum likelihood on binomial counts (Baker's Eq 11), for multiple-stripe
  analysis; with one record a level it is the probit regression of a cloud's outcomes.
* `fit_capacities`: the lognormal of incremental dynamic analysis' capacities, each the IM
  at which a record first reached the limit state; records that never reached it up to the
  largest level run are right-censored there (maximum likelihood; with no censored record
  it is the method of moments of Baker's Eq 5-6 with the n - 1 standard deviation replaced
  by the maximum-likelihood n).
* `fit_cloud`: the linear regression ln D = a + b ln IM of unscaled records (Cornell et
  al. 2002): median = exp((ln threshold - a) / b), beta = sigma / b, sigma the
  regression's standard error.

A fit that the data cannot give (no record reached the limit state, or every one did at
every level) is refused with that reason (`FitError`), not returned as a number.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.optimize import minimize
from scipy.special import log_ndtr
from scipy.stats import norm

#: beta is kept in [BETA_MIN, BETA_MAX]: a perfectly sorted suite has its likelihood's
#: supremum at beta -> 0, given as a step of BETA_MIN at the geometric middle of its gap
BETA_MIN, BETA_MAX = 1e-3, 5.0
_LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)


class Lognormal(NamedTuple):
    """A fitted fragility: median [the IM's unit] and beta, the log standard deviation [-]."""

    median: float
    beta: float

    def probability(self, im) -> np.ndarray:
        im = np.asarray(im, dtype=float)
        with np.errstate(divide="ignore"):
            return norm.cdf(np.log(im / self.median) / self.beta)


class FitError(ValueError):
    """The data cannot give a fragility (the message says why)."""


def _counts(im, exceeded, total) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    im, k, n = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (im, exceeded, total))
    n = np.broadcast_to(n, im.shape).astype(float)
    if not (im.shape == k.shape == n.shape) or im.ndim != 1 or im.size == 0:
        raise ValueError("im, exceeded and total must be 1-D of one length (total may be "
                         "one number)")
    if np.any(~np.isfinite(im)) or np.any(im <= 0):
        raise ValueError("im levels must be finite and > 0")
    if np.any(n < 1) or np.any(k < 0) or np.any(k > n) or np.any(k != np.round(k)) \
            or np.any(n != np.round(n)):
        raise ValueError("exceeded and total must be whole counts with 0 <= exceeded <= "
                         "total and total >= 1")
    return im, k, n


def _start(x: np.ndarray, k: np.ndarray, n: np.ndarray) -> tuple[float, float]:
    """Starting (a, b) of the probit a + b ln IM: the weighted least squares of the
    empirical probits Phi^-1((k + 1/2) / (n + 1)) on ln IM, close to the maximum where
    the levels differ; a flat start where they do not."""
    z = norm.ppf((k + 0.5) / (n + 1.0))
    if np.ptp(x) == 0:
        return float(z.mean()), 1.0
    b, a = np.polyfit(x, z, 1, w=np.sqrt(n))
    b = float(np.clip(b, 1.0 / BETA_MAX, 1.0 / BETA_MIN)) if b > 0 else 1.0
    return float(np.average(z - b * x, weights=n)), b


def fit_lognormal(im, exceeded, total) -> Lognormal:
    """Maximum-likelihood lognormal fragility from counts (Baker 2015, Eq 11).

    Parameters
    ----------
    im : IM levels (> 0, any unit; the median comes in it)
    exceeded : number of runs at each level that reached the limit state
    total : number of runs at each level (one number for all)

    Refused (`FitError`) where no run or every run reached it (the likelihood then has no
    maximum at a finite median), where the runs stand at fewer than two IM levels (one level
    fixes a probability, not a median and a dispersion), and where the fraction reaching it
    does not rise with IM (the likelihood's maximum then lies at beta beyond `BETA_MAX` or at
    a falling curve: no fragility describes such counts)."""
    im, k, n = _counts(im, exceeded, total)
    levels = np.unique(im)
    if levels.size < 2:
        raise FitError(f"every run stands at one IM level ({levels[0]:.4g}): a fragility's "
                       "median and dispersion need runs at two or more levels")
    if k.sum() == 0:
        raise FitError(f"not reached by any of the {int(n.sum())} runs up to IM = "
                       f"{im.max():.4g}")
    if np.all(k == n):
        raise FitError(f"reached by every run from IM = {im.min():.4g}")
    order = np.argsort(im)
    p = (k / n)[order]
    if np.all((p == 0) | (p == 1)) and np.all(np.diff(p) >= 0):
        # perfectly sorted: the likelihood's supremum is a step (beta -> 0) anywhere
        # between the last level no run reached and the first every run did
        cut = int(np.argmax(p))
        return Lognormal(float(math.sqrt(im[order][cut - 1] * im[order][cut])), BETA_MIN)
    a, b = _probit(np.log(im), k, n)
    if b <= (1.0 + 1e-9) / BETA_MAX:
        counts = ", ".join(f"{x:.3g}: {int(e)}/{int(m)}"
                           for x, e, m in zip(im[order], k[order], n[order]))
        raise FitError(f"the fraction of runs reaching it does not rise with IM ({counts}): "
                       f"the best lognormal would have beta at or beyond its bound {BETA_MAX:g}; "
                       "no fragility describes these counts")
    return Lognormal(float(math.exp(-a / b)), float(1.0 / b))


def _probit_terms(a: float, b: float, x, k, n):
    """log-likelihood, gradient and Hessian in (a, b) of the probit P = Phi(a + b x): with
    lambda(z) = phi(z) / Phi(z), dl/dz = k lambda(z) - (n - k) lambda(-z) and
    d2l/dz2 = -k lambda(z) (z + lambda(z)) - (n - k) lambda(-z) (lambda(-z) - z) < 0, so
    the log-likelihood is concave and Newton's method finds its maximum."""
    z = a + b * x
    up, down = log_ndtr(z), log_ndtr(-z)
    density = -0.5 * z * z - _LOG_SQRT_2PI
    lam_up, lam_down = np.exp(density - up), np.exp(density - down)
    g = k * lam_up - (n - k) * lam_down
    h = -k * lam_up * (z + lam_up) - (n - k) * lam_down * (lam_down - z)
    value = float(np.sum(k * up + (n - k) * down))
    grad = np.array([g.sum(), (g * x).sum()])
    hess = np.array([[h.sum(), (h * x).sum()], [(h * x).sum(), (h * x * x).sum()]])
    return value, grad, hess


def _newton_step(hess: np.ndarray, grad: np.ndarray) -> np.ndarray:
    """-hess^-1 grad for the 2x2 Hessian; where one level leaves it singular, the
    minimum-norm step, along the one direction the data fix (the Hessian's eigenvector
    of the largest curvature)."""
    (p, q), (_, r) = hess
    det = p * r - q * q
    if abs(det) > 1e-12 * (p * p + r * r):
        return -np.array([r * grad[0] - q * grad[1], p * grad[1] - q * grad[0]]) / det
    values, vectors = np.linalg.eigh(hess)
    v = vectors[:, int(np.argmax(np.abs(values)))]
    return -v * (v @ grad) / values[int(np.argmax(np.abs(values)))]


def _probit(x, k, n) -> tuple[float, float]:
    """(a, b) of the maximum-likelihood probit in ln IM, b kept in [1/BETA_MAX, 1/BETA_MIN]
    (Newton's method with step halving; along the bound, in a alone)."""
    a, b = _start(x, k, n)
    low, high = 1.0 / BETA_MAX, 1.0 / BETA_MIN
    value, grad, hess = _probit_terms(a, b, x, k, n)
    for _ in range(200):
        pinned = (b >= high and grad[1] > 0) or (b <= low and grad[1] < 0)
        if pinned:
            if hess[0, 0] > -1e-300:
                break
            step = np.array([-grad[0] / hess[0, 0], 0.0])
        else:
            step = _newton_step(hess, grad)
        t = 1.0
        while t > 1e-12:
            na, nb = a + t * step[0], float(np.clip(b + t * step[1], low, high))
            new = _probit_terms(na, nb, x, k, n)
            if new[0] >= value - 1e-12 * abs(value):
                break
            t *= 0.5
        else:
            break
        gain = new[0] - value
        a, b = na, nb
        value, grad, hess = new
        # along a flat ridge (nearly sorted outcomes) the likelihood stops growing long
        # before the parameters stop moving: what it no longer tells apart is not fitted
        if gain < 1e-12 * (1.0 + abs(value)):
            break
    return a, b


def fit_capacities(capacities, censored=None) -> Lognormal:
    """The lognormal of IDA capacities [IM unit] by maximum likelihood, `censored[i]` True
    where record i had not reached the limit state at the largest level run, given as its
    capacity (module docstring)."""
    c = np.asarray(capacities, dtype=float)
    cut = np.zeros(c.shape, bool) if censored is None else np.asarray(censored, dtype=bool)
    if c.ndim != 1 or c.shape != cut.shape or c.size == 0:
        raise ValueError("capacities and censored must be 1-D of one length")
    if np.any(~np.isfinite(c)) or np.any(c <= 0):
        raise ValueError("capacities must be finite and > 0")
    if np.all(cut):
        raise FitError(f"not reached by any of the {c.size} records up to IM = {c.max():.4g}")
    if np.unique(c[~cut]).size < 2:
        raise FitError("a lognormal of capacities needs two different capacities, got "
                       f"{np.unique(c[~cut]).size}")
    y = np.log(c)
    if not cut.any():
        return Lognormal(float(np.exp(y.mean())), float(max(y.std(), BETA_MIN)))

    def negative_log_likelihood(theta):
        beta = math.exp(theta[1])
        z = (y - theta[0]) / beta
        return -float(np.sum(norm.logpdf(z[~cut]) - math.log(beta)) + np.sum(norm.logsf(z[cut])))

    start = np.array([y.mean(), math.log(max(y.std(), 0.1))])
    theta = minimize(negative_log_likelihood, start, method="Nelder-Mead",
                     options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 4000}).x
    return Lognormal(float(math.exp(theta[0])), float(np.clip(math.exp(theta[1]),
                                                                BETA_MIN, BETA_MAX)))


class CloudFit(NamedTuple):
    """ln D = intercept + slope ln IM, with the standard error sigma of ln D [-]."""

    intercept: float
    slope: float
    sigma: float

    def fragility(self, threshold: float) -> Lognormal:
        """P(D >= threshold | IM) as a lognormal in IM."""
        if self.slope <= 0:
            raise FitError(f"the demand does not grow with the IM (slope {self.slope:.3g})")
        return Lognormal(float(math.exp((math.log(threshold) - self.intercept) / self.slope)),
                         float(max(self.sigma / self.slope, BETA_MIN)))


def fit_cloud(im, demand) -> CloudFit:
    """Least squares of ln `demand` on ln `im` (both > 0), sigma with n - 2 degrees of
    freedom."""
    x, y = np.log(np.asarray(im, dtype=float)), np.asarray(demand, dtype=float)
    if x.shape != y.shape or np.unique(x).size < 3:
        raise FitError(f"a cloud regression needs records at 3 or more different IMs, got "
                       f"{np.unique(x).size}")
    if np.any(y <= 0):
        raise FitError("a demand of 0 has no logarithm")
    y = np.log(y)
    slope, intercept = np.polyfit(x, y, 1)
    residual = y - (intercept + slope * x)
    return CloudFit(float(intercept), float(slope),
                    float(math.sqrt(np.sum(residual ** 2) / (x.size - 2))))


def bootstrap(fit, groups: list, draws: int = 200, seed: int = 0,
              level: float = 0.90) -> dict:
    """Confidence band of a fit by resampling records with replacement.

    fit : function(list of groups) -> Lognormal (raising FitError where a resample cannot
        be fitted, which is left out and counted)
    groups : one entry per record, whatever `fit` takes (a record's outcomes at every level)
    Returns the `level` band of the median and beta, the draws that could be fitted, and
    the fitted (median, beta) pairs for curve bands."""
    rng = np.random.default_rng(seed)
    pairs = []
    for _ in range(draws):
        pick = rng.integers(0, len(groups), len(groups))
        try:
            pairs.append(tuple(fit([groups[i] for i in pick])))
        except FitError:
            continue
    if not pairs:
        return {"draws": draws, "fitted": 0, "median": (math.nan, math.nan),
                "beta": (math.nan, math.nan), "pairs": []}
    arr = np.array(pairs)
    tail = 50.0 * (1.0 - level)
    lo, hi = np.percentile(arr, [tail, 100.0 - tail], axis=0)
    return {"draws": draws, "fitted": len(pairs), "median": (float(lo[0]), float(hi[0])),
            "beta": (float(lo[1]), float(hi[1])), "pairs": pairs}


def curve_band(pairs, im, level: float = 0.90) -> tuple[np.ndarray, np.ndarray]:
    """The pointwise `level` band of P(exceeded | im) over bootstrap `pairs`."""
    if not pairs:
        nan = np.full(np.shape(im), np.nan)
        return nan, nan
    curves = np.array([Lognormal(m, b).probability(im) for m, b in pairs])
    tail = 50.0 * (1.0 - level)
    return np.percentile(curves, tail, axis=0), np.percentile(curves, 100.0 - tail, axis=0)
