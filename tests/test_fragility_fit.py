"""The lognormal fragility fits against closed forms, an independent maximum search and
scipy's censored fit."""
import math

import numpy as np
import pytest
from scipy.stats import CensoredData, norm

from compare.fragility import FitError, Lognormal, fit_lognormal
from compare.fragility.fit import BETA_MIN, bootstrap, curve_band, fit_capacities, fit_cloud

#: The multiple-stripe example of Baker's fragility-fitting scripts (Baker 2015): IM levels
#: [g], 40 records a level, collapses counted at each.
BAKER_IM = [0.2, 0.3, 0.4, 0.6, 0.7, 0.8, 0.9, 1.0]
BAKER_COLLAPSES = [0, 0, 0, 4, 6, 13, 12, 16]


def log_likelihood(median, beta, im, k, n):
    """The binomial log-likelihood, broadcast over arrays of medians and betas."""
    z = np.log(np.asarray(im, float) / np.asarray(median)[..., None]) / np.asarray(beta)[..., None]
    k, n = np.asarray(k, float), np.asarray(n, float)
    return np.sum(k * norm.logcdf(z) + (n - k) * norm.logcdf(-z), axis=-1)


def test_baker_example_is_the_maximum_of_the_binomial_likelihood():
    fitted = fit_lognormal(BAKER_IM, BAKER_COLLAPSES, 40)
    # an independent search: the likelihood on a fine grid around the fit
    medians = fitted.median * np.exp(np.linspace(-0.3, 0.3, 241))
    betas = fitted.beta * np.exp(np.linspace(-0.5, 0.5, 241))
    grid = log_likelihood(medians[:, None], betas[None, :], BAKER_IM, BAKER_COLLAPSES, 40)
    i, j = np.unravel_index(np.argmax(grid), grid.shape)
    assert medians[i] == pytest.approx(fitted.median, rel=3e-3)
    assert betas[j] == pytest.approx(fitted.beta, rel=5e-3)
    assert log_likelihood(*fitted, BAKER_IM, BAKER_COLLAPSES, 40) >= grid.max() - 1e-9
    # the collapses rise from 0 to 16 of 40 over the levels: the median lies beyond 1 g
    assert 1.0 < fitted.median < 2.0 and 0.2 < fitted.beta < 0.8


def test_two_stripes_are_fitted_exactly_through_their_fractions():
    # two parameters, two levels: the maximum passes through both observed fractions
    im, k, n = [0.3, 0.6], [5, 30], 40
    fitted = fit_lognormal(im, k, n)
    z1, z2 = norm.ppf(5 / 40), norm.ppf(30 / 40)
    beta = math.log(0.6 / 0.3) / (z2 - z1)
    assert fitted.beta == pytest.approx(beta, rel=1e-5)
    assert fitted.median == pytest.approx(0.3 * math.exp(-beta * z1), rel=1e-5)


def test_a_perfectly_sorted_suite_gives_a_step_between_its_levels():
    fitted = fit_lognormal([0.1, 0.2, 0.4, 0.8], [0, 0, 20, 20], 20)
    assert fitted.median == pytest.approx(math.sqrt(0.2 * 0.4))
    assert fitted.beta == pytest.approx(BETA_MIN, rel=1e-6)
    assert fitted.probability(0.2) < 1e-6 and fitted.probability(0.4) > 1 - 1e-6


@pytest.mark.parametrize("k, why", [([0, 0, 0], "not reached"), ([10, 10, 10], "every run")])
def test_counts_with_no_crossing_are_refused(k, why):
    with pytest.raises(FitError, match=why):
        fit_lognormal([0.1, 0.2, 0.3], k, 10)


@pytest.mark.parametrize("im, k, n", [([0.1, -0.2], [0, 1], 2), ([0.1, 0.2], [0, 3], 2),
                                      ([0.1, 0.2], [0, 1.5], 2), ([0.1], [0, 1], 2)])
def test_bad_counts_are_refused(im, k, n):
    with pytest.raises(ValueError):
        fit_lognormal(im, k, n)


def test_capacities_without_censoring_are_the_moments_of_their_logs():
    c = np.array([0.31, 0.45, 0.52, 0.6, 0.77, 0.9])
    fitted = fit_capacities(c)
    assert fitted.median == pytest.approx(math.exp(np.mean(np.log(c))))
    assert fitted.beta == pytest.approx(np.std(np.log(c)))


def test_censored_capacities_match_scipys_censored_fit():
    c = np.array([0.31, 0.45, 0.52, 0.6, 0.77, 1.2, 1.2, 1.2])
    cut = np.array([False] * 5 + [True] * 3)
    fitted = fit_capacities(c, cut)
    mu, sigma = norm.fit(CensoredData(uncensored=np.log(c[~cut]), right=np.log(c[cut])))
    assert fitted.median == pytest.approx(math.exp(mu), rel=1e-4)
    assert fitted.beta == pytest.approx(sigma, rel=1e-4)
    # censoring moves the median above that of the uncensored records alone
    assert fitted.median > fit_capacities(c[~cut]).median
    with pytest.raises(FitError, match="not reached"):
        fit_capacities(c, np.ones(c.size, bool))


def test_cloud_regression_recovers_a_power_law_and_its_fragility():
    rng = np.random.default_rng(1)
    im = np.geomspace(0.1, 2.0, 400)
    demand = 2.0 * im ** 1.5 * np.exp(0.3 * rng.standard_normal(im.size))
    cloud = fit_cloud(im, demand)
    assert cloud.slope == pytest.approx(1.5, abs=0.05)
    assert cloud.intercept == pytest.approx(math.log(2.0), abs=0.05)
    assert cloud.sigma == pytest.approx(0.3, abs=0.03)
    fragility = cloud.fragility(1.0)
    assert fragility.median == pytest.approx(math.exp(-cloud.intercept / cloud.slope))
    assert fragility.beta == pytest.approx(cloud.sigma / cloud.slope)
    with pytest.raises(FitError, match="logarithm"):
        fit_cloud([0.1, 0.2, 0.3], [0.0, 1.0, 2.0])


def test_bootstrap_band_holds_the_fit_and_is_reproducible():
    rng = np.random.default_rng(3)
    truth = Lognormal(0.5, 0.4)
    levels = np.array([0.2, 0.35, 0.5, 0.7, 1.0])
    groups = [[(i, bool(rng.random() < truth.probability(x))) for i, x in enumerate(levels)]
              for _ in range(30)]

    def fitter(gs):
        k, n = np.zeros(levels.size), np.zeros(levels.size)
        for g in gs:
            for i, h in g:
                k[i] += h
                n[i] += 1
        return fit_lognormal(levels, k, n)

    best = fitter(groups)
    band = bootstrap(fitter, groups, draws=100, seed=7)
    assert band["median"][0] < best.median < band["median"][1]
    assert band["beta"][0] < best.beta < band["beta"][1]
    assert band == bootstrap(fitter, groups, draws=100, seed=7)
    lo, hi = curve_band(band["pairs"], levels)
    assert np.all(lo <= best.probability(levels) + 1e-9)
    assert np.all(best.probability(levels) <= hi + 1e-9)


def test_the_median_has_half_probability():
    assert Lognormal(0.4, 0.5).probability(0.4) == pytest.approx(0.5)


@pytest.mark.parametrize("im, exceeded, words", [
    ([1.0], [3], "one IM level"),
    ([0.5, 0.5, 0.5], [2, 3, 4], "one IM level"),
    ([0.2, 0.4, 0.6], [8, 5, 2], "does not rise with IM"),
], ids=["one level", "three runs at one level", "falling counts"])
def test_counts_that_cannot_determine_a_fragility_are_refused(im, exceeded, words):
    """One level gave beta 1.84 (a curve through its one fraction, its dispersion
    arbitrary), falling counts the clamp 5.0, each as if fitted."""
    with pytest.raises(FitError, match=words):
        fit_lognormal(im, exceeded, 10)
