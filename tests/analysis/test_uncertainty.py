"""gearcore.analysis.uncertainty: intervals against scipy at 1e-12, Fieller against its closed
form, coverage of the 95 % intervals over seeded trials, ESS of AR(1) against
n(1-ρ)/(1+ρ), replicate planning, convergence tables, and bad input (issue #23).

Coverage tolerances: a 95 % interval checked over T seeded trials covers in a fraction
whose binomial standard error is sqrt(0.95 · 0.05 / T) (0.0049 for T = 2000); the
tests accept ±3 of them (±0.0146), so an exact interval fails about once in 370 seeds,
while an interval with a quantile off by ~10 % (coverage ~0.93 or ~0.965) fails."""

from __future__ import annotations

import math
import os
import statistics
import subprocess
import sys
import warnings

import numpy as np
import pandas as pd
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy import stats
from scipy.signal import lfilter

from gearcore.analysis import uncertainty as unc
from gearcore.analysis.uncertainty import CorrelatedBatchesWarning, Estimate

TRIALS = 2000
BINOMIAL_TOL = 3 * math.sqrt(0.95 * 0.05 / TRIALS)


def ar1(rng, rho, n, trials=1):
    """Stationary AR(1) x_k = rho x_{k-1} + e_k, unit innovations, mean 0: rows of
    length n (x_0 drawn from the stationary law N(0, 1/(1-rho²)))."""
    e = rng.standard_normal((trials, n))
    e[:, 0] /= math.sqrt(1 - rho**2)
    return lfilter([1.0], [1.0, -rho], e, axis=1)


def assert_covers(hits, what):
    frac = float(np.mean(hits))
    assert abs(frac - 0.95) <= BINOMIAL_TOL, f"{what}: coverage {frac:.4f}"


def check_ttest(e, result, confidence=0.95):
    """``e`` against scipy's t-test result: its interval where scipy has one (1.10+;
    Welch 1.11+), else (the declared minimum scipy, ``tools/dev.sh mindeps``) its t
    statistic, which is mean/sem."""
    if hasattr(result, "confidence_interval"):
        ci = result.confidence_interval(confidence)
        np.testing.assert_allclose([e.ci_low, e.ci_high], [ci.low, ci.high], rtol=1e-12)
    else:
        np.testing.assert_allclose(e.mean / e.sem, result.statistic, rtol=1e-12)


# -- independent replicates: the Student-t interval -------------------------------------


@pytest.mark.parametrize("n", [2, 3, 10, 57])
@pytest.mark.parametrize("confidence", [0.5, 0.9, 0.95, 0.999])
def test_t_interval_equals_scipy(n, confidence):
    x = np.random.default_rng(n).normal(3.0, 2.0, n)
    e = unc.estimate(x, confidence)
    lo, hi = stats.t.interval(confidence, n - 1, loc=np.mean(x), scale=stats.sem(x))
    np.testing.assert_allclose([e.ci_low, e.ci_high], [lo, hi], rtol=1e-12)
    check_ttest(e, stats.ttest_1samp(x, 0.0), confidence)
    np.testing.assert_allclose(e.mean, np.mean(x), rtol=1e-14)
    np.testing.assert_allclose(e.std, np.std(x, ddof=1), rtol=1e-12)
    np.testing.assert_allclose(e.sem, stats.sem(x), rtol=1e-12)
    assert (e.n, e.n_eff, e.confidence, e.method) == (n, float(n), confidence, "t")
    assert e.symmetric
    np.testing.assert_allclose(e.half_width, (hi - lo) / 2, rtol=1e-12)


def test_a_large_offset_does_not_cost_precision():
    # About the first sample, not by raw power sums (which lose every digit of the spread
    # here): the std of 1e9 + noise 1e-3 as statistics.stdev's, exact in rationals for the
    # stored floats. (numpy's two-pass std is off by ~1e-9 here: its mean's rounding.)
    x = np.random.default_rng(3).normal(0.0, 1e-3, 20) + 1e9
    e = unc.estimate(x)
    np.testing.assert_allclose(e.std, statistics.stdev(x.tolist()), rtol=1e-14)
    np.testing.assert_allclose(e.mean, statistics.fmean(x.tolist()), rtol=1e-15)
    raw = np.sum(x * x) - np.sum(x) ** 2 / x.size  # the power sums lose it all
    assert not abs(raw / (x.size - 1) / e.std**2 - 1) < 0.5


def test_t_interval_covers_the_true_mean():
    # 2000 trials of n = 10 normal samples.
    rng = np.random.default_rng(20230)
    x = rng.normal(5.0, 3.0, (TRIALS, 10))
    assert_covers([unc.estimate(row).contains(5.0) for row in x], "estimate")


def test_t_interval_is_wrong_with_the_normal_quantile():
    # The coverage check can fail: the z interval (too narrow at n = 10, ~0.92) misses
    # the tolerance the t interval meets.
    rng = np.random.default_rng(20230)
    x = rng.normal(5.0, 3.0, (TRIALS, 10))
    m, s = x.mean(axis=1), x.std(axis=1, ddof=1) / math.sqrt(10)
    frac = np.mean(np.abs(m - 5.0) <= 1.959964 * s)
    assert abs(frac - 0.95) > BINOMIAL_TOL


def test_one_sample_has_no_uncertainty():
    e = unc.estimate([4.2])
    assert e.mean == 4.2 and e.n == 1 and e.n_eff == 1.0 and e.method == "single"
    assert all(math.isnan(v) for v in (e.std, e.sem, e.ci_low, e.ci_high, e.half_width))
    assert not e.contains(4.2)
    assert str(e) == "4.2 (n=1, no CI)"


def test_constant_samples_give_an_interval_of_zero_width():
    e = unc.estimate([0.1] * 7)
    assert (e.mean, e.std, e.sem, e.ci_low, e.ci_high) == (0.1, 0.0, 0.0, 0.1, 0.1)
    assert e.contains(0.1) and not e.contains(np.nextafter(0.1, 1.0))
    assert e.half_width == 0.0 and e.relative_half_width == 0.0
    z = unc.estimate([0.0, 0.0])
    assert math.isnan(z.relative_half_width)


def test_nan_policy():
    x = [1.0, float("nan"), 3.0, 2.0]
    with pytest.raises(ValueError, match=r"samples holds NaN at index 1 \(1 NaN in all\)"):
        unc.estimate(x)
    e = unc.estimate(x, nan_policy="omit")
    assert e.n == 3 and e.mean == 2.0
    with pytest.raises(ValueError, match="at least 1 sample, got 0 after dropping NaN"):
        unc.estimate([float("nan")] * 3, nan_policy="omit")
    with pytest.raises(ValueError, match="nan_policy must be one of 'raise', 'omit'"):
        unc.estimate(x, nan_policy="drop")


@pytest.mark.parametrize(
    "samples, message",
    [
        ([], "samples must hold at least 1 sample, got 0"),
        ([1.0, math.inf], r"samples must be finite, got inf at index 1"),
        ([-math.inf, 1.0, math.nan], "samples holds NaN"),
        ([[1.0, 2.0], [3.0, 4.0]], r"one-dimensional, got an array of shape \(2, 2\)"),
        (3.0, r"one-dimensional, got an array of shape \(\)"),
        ("123", "one-dimensional array of real numbers, got '123'"),
        ([1 + 2j, 3.0], "real numbers"),
        ([[1.0], [2.0, 3.0]], "real numbers"),
        (None, "real numbers, got None"),
        ({"a": 1.0}, "real numbers"),
        ([1e308, -1e308], "overflows"),
    ],
)
def test_bad_samples(samples, message):
    with pytest.raises(ValueError, match=message):
        unc.estimate(samples)


def test_infinity_is_refused_with_omit_too():
    with pytest.raises(ValueError, match="finite, got -inf at index 2"):
        unc.estimate([1.0, math.nan, -math.inf], nan_policy="omit")


@pytest.mark.parametrize("confidence", [0, 1, 1.5, -0.2, "x", "0.95", None, True, math.nan])
def test_bad_confidence(confidence):
    x = [1.0, 2.0, 3.0]
    for call in (
        lambda: unc.estimate(x, confidence),
        lambda: unc.batch_means(x * 4, confidence=confidence),
        lambda: unc.series_estimate(x, confidence),
        lambda: unc.difference(x, x, confidence=confidence),
        lambda: unc.ratio(x, x, confidence=confidence),
        lambda: unc.replicates_for(x, target_halfwidth=0.1, confidence=confidence),
        lambda: unc.running_estimates(x, confidence),
        lambda: unc.tolerance_consistency({1e-6: x, 1e-8: x}, confidence=confidence),
    ):
        with pytest.raises(ValueError, match="confidence must be a number strictly between 0"):
            call()


def test_numpy_confidence_is_accepted():
    assert unc.estimate([1.0, 2.0], np.float32(0.9)).confidence == pytest.approx(0.9)


# -- the Estimate -----------------------------------------------------------------------


def test_estimate_object():
    e = Estimate(0.12345, 0.01, 0.002, 0.12345 - 0.0041, 0.12345 + 0.0041, 20, 20.0)
    assert (e.confidence, e.method) == (0.95, "t")
    assert str(e) == "0.1235 ± 0.0041 (95 % CI, n=20)"
    assert e.half_width == pytest.approx(0.0041)
    assert e.relative_half_width == pytest.approx(0.0041 / 0.12345)
    assert e.contains(0.12) and not e.contains(0.13) and e.contains(e.ci_low)
    assert list(e.to_dict()) == ["mean", "std", "sem", "ci_low", "ci_high", "n", "n_eff"]
    assert e.to_dict()["n"] == 20
    with pytest.raises(AttributeError):
        e.mean = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="value must be a real number"):
        e.contains("a")
    with pytest.raises(ValueError, match="ci_low must not exceed ci_high"):
        Estimate(1.0, 1.0, 1.0, 2.0, 0.0, 3, 3.0)
    with pytest.raises(ValueError, match="confidence"):
        Estimate(1.0, 1.0, 1.0, 0.0, 2.0, 3, 3.0, confidence=95)


@pytest.mark.parametrize(
    "mean, half, expected",
    [
        (0.12345, 0.0041, "0.1235 ± 0.0041 (95 % CI, n=5)"),
        (123.456, 7.89, "123.5 ± 7.9 (95 % CI, n=5)"),
        (20481.0, 350.0, "20481 ± 350 (95 % CI, n=5)"),
        (1.234e-7, 4.1e-9, "(1.234 ± 0.041)e-07 (95 % CI, n=5)"),
        (3.0e7, 2.0e5, "(3.000 ± 0.020)e+07 (95 % CI, n=5)"),
        (0.5, 0.0, "0.5 ± 0 (95 % CI, n=5)"),
    ],
)
def test_estimate_text(mean, half, expected):
    e = Estimate(mean, 1.0, half / 2, mean - half, mean + half, 5, 5.0)
    assert str(e) == expected


def test_asymmetric_and_unbounded_text():
    e = Estimate(0.7, 0.1, 0.1, 0.49, 1.17, 20, 20.0, method="fieller")
    assert not e.symmetric and str(e) == "0.70 (95 % CI 0.49 … 1.17, n=20)"
    u = Estimate(0.7, 0.1, 0.1, -math.inf, math.inf, 6, 6.0, 0.9, "fieller")
    assert u.half_width == math.inf and str(u) == "0.7 (90 % CI unbounded, n=6)"
    assert u.contains(1e300)


# -- one long run: batch means and effective sample size ---------------------------------


def test_batch_means_by_hand():
    x = np.arange(40.0)  # 4 batches of 10: means 4.5, 14.5, 24.5, 34.5
    with pytest.warns(CorrelatedBatchesWarning, match="batches of 10 samples"):  # a trend
        e = unc.batch_means(x, n_batches=4)
    means = np.array([4.5, 14.5, 24.5, 34.5])
    lo, hi = stats.t.interval(0.95, 3, loc=19.5, scale=stats.sem(means))
    np.testing.assert_allclose([e.mean, e.ci_low, e.ci_high], [19.5, lo, hi], rtol=1e-12)
    np.testing.assert_allclose(e.std, np.std(x, ddof=1), rtol=1e-12)
    np.testing.assert_allclose(e.n_eff, (e.std / e.sem) ** 2, rtol=1e-12)
    assert (e.n, e.method) == (40, "batch_means")


def test_batch_means_drop_the_leftover_at_the_start():
    x = np.r_[1000.0, np.tile([1.0, 3.0], 11)]  # 23 samples: 2 batches of 11
    e = unc.batch_means(x, n_batches=2)
    assert e.n == 22 and e.mean == 2.0  # the leftover sample dropped is the first
    assert unc.batch_means(np.tile([1.0, 3.0], 10), n_batches=2).ci_low == 2.0  # zero width


@pytest.mark.parametrize(
    "n, n_batches", [(2, 2), (15, 2), (39, 3), (100, 10), (199, 19), (5000, 20)]
)
def test_default_batch_count(n, n_batches):
    x = np.random.default_rng(n).standard_normal(n)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CorrelatedBatchesWarning)
        e = unc.batch_means(x)
    assert e.n == n_batches * (n // n_batches)
    width = stats.t.isf(0.025, n_batches - 1) * e.sem
    np.testing.assert_allclose(e.half_width, width, rtol=1e-12)


def test_batch_means_cover_the_mean_of_an_ar1_series():
    # AR(1), rho = 0.5 (tau = 3), 2000 samples: 20 batches of 100, much longer than tau.
    xs = ar1(np.random.default_rng(7), 0.5, 2000, TRIALS) + 2.5
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CorrelatedBatchesWarning)  # ~1 % of trials
        hits = [unc.batch_means(x).contains(2.5) for x in xs]
    assert_covers(hits, "batch means")


def test_iid_formula_fails_on_the_same_ar1_series():
    # The check has teeth: the naive t interval of the correlated samples (sem too small
    # by sqrt(tau) = sqrt(3)) covers P(|Z| < 1.96/sqrt(3)) = 0.74.
    xs = ar1(np.random.default_rng(7), 0.5, 2000, 200) + 2.5
    frac = np.mean([unc.estimate(x).contains(2.5) for x in xs])
    assert frac < 0.85


def test_short_batches_warn():
    # rho 0.99: tau = 199 samples, as long as the default batches of 200 (which need
    # 5 (tau - 1/tau) ~ 995 samples for a variance shortfall below 10 %).
    x = ar1(np.random.default_rng(1), 0.99, 4000)[0]
    with pytest.warns(CorrelatedBatchesWarning, match="batches of 200 samples are too short"):
        unc.batch_means(x)
    # 40 samples of it: tau is underestimated (~8), but still far beyond the batches.
    with pytest.warns(CorrelatedBatchesWarning, match="batches of 20 samples are too short"):
        unc.batch_means(x[:40], n_batches=2)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CorrelatedBatchesWarning)
        unc.batch_means(np.random.default_rng(2).standard_normal(4000))  # white: silent


def test_short_white_series_do_not_warn():
    # White noise has tau = 1: no batch length is too short, but the tau estimate of a
    # short series scatters (95th percentile 1.7 at 100 samples); the default batches of
    # 10 samples warn at an estimated tau above 2.41 (5 (tau - 1/tau) > 10), or by the
    # lag-1 check (1 % by construction, less at 10 batches). Measured: 0.6 % of 4000
    # seeded series; over these 500 at most 2 % (10; binomial P(X > 10) < 1e-3 at 0.6 %).
    rng = np.random.default_rng(21)
    warned = 0
    for x in rng.standard_normal((500, 100)):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", CorrelatedBatchesWarning)
            unc.batch_means(x)
        warned += bool(caught)
    assert warned <= 10, warned


def test_correlated_batch_means_warn(monkeypatch):
    # A slow oscillation (10 batches per period): the batch means follow it, r1 ~ 0.8.
    # The tau check sees it first; with tau reported as 1 the lag-1 check still does.
    k = np.arange(20000)
    x = np.sin(2 * np.pi * k / 10000) + np.random.default_rng(3).standard_normal(20000)
    with pytest.warns(CorrelatedBatchesWarning, match="integrated autocorrelation time"):
        unc.batch_means(x)
    monkeypatch.setattr(unc, "_ess", lambda x, how: float(x.size))
    with pytest.warns(CorrelatedBatchesWarning, match=r"lag-1 autocorrelation of the 20 batch"):
        unc.batch_means(x)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CorrelatedBatchesWarning)
        unc.batch_means(x, n_batches=3)  # below 4 batches: r1 not checked


@pytest.mark.parametrize(
    "n_batches, message",
    [
        (1, "n_batches must be from 2 to 40, got 1"),
        (41, "n_batches must be from 2 to 40, got 41"),
        (2.0, "n_batches must be an integer, got 2.0"),
        (True, "n_batches must be an integer"),
    ],
)
def test_bad_batches(n_batches, message):
    with pytest.raises(ValueError, match=message):
        unc.batch_means(np.zeros(40), n_batches=n_batches)


@pytest.mark.parametrize(
    "series, message",
    [
        ([1.0], "series must hold at least 2 samples, got 1"),
        ([1.0, math.nan, 2.0], r"series holds NaN at index 1 \(1 NaN in all\)$"),
        ([1.0, math.inf], "series must be finite"),
        ([[1.0, 2.0]], "one-dimensional"),
    ],
)
def test_bad_series(series, message):
    for call in (unc.batch_means, unc.effective_sample_size, unc.series_estimate):
        with pytest.raises(ValueError, match=message):
            call(series)


# ESS of AR(1), tau = (1+rho)/(1-rho): over 50 series of 20 000 samples the estimators
# scatter by 2 % (rho 0) to 8 % (rho 0.9, Geyer; 12 % Sokal) per series (measured over
# seeds), so the mean of 50 has a standard error below 1.7 %: accepted within 5 % (10 %
# for Sokal at rho 0.9, whose window truncation biases tau up by ~5 %), each series
# within 35 %.
@pytest.mark.parametrize(
    "rho, method, tol",
    [
        (0.0, "geyer", 0.05),
        (0.5, "geyer", 0.05),
        (0.9, "geyer", 0.05),
        (-0.5, "geyer", 0.05),
        (0.0, "sokal", 0.05),
        (0.5, "sokal", 0.05),
        (0.9, "sokal", 0.10),
    ],
)
def test_effective_sample_size_of_ar1(rho, method, tol):
    n = 20000
    xs = ar1(np.random.default_rng(11), rho, n, 50)
    exact = n * (1 - rho) / (1 + rho)
    ratios = np.array([unc.effective_sample_size(x, method) for x in xs]) / exact
    assert abs(ratios.mean() - 1) <= tol, ratios.mean()
    assert np.all(np.abs(ratios - 1) <= 0.35)


def test_effective_sample_size_edges():
    assert unc.effective_sample_size(np.full(50, 3.0)) == 50.0  # constant: n
    assert unc.effective_sample_size([1.0, 2.0]) <= 2.0
    # Alternating: tau would vanish; the guard keeps n_eff <= n log10 n.
    alt = np.tile([1.0, -1.0], 500)
    for method in ("geyer", "sokal"):
        assert unc.effective_sample_size(alt, method) == pytest.approx(1000 * 3.0)
    with pytest.raises(ValueError, match="method must be one of 'geyer', 'sokal', got 'x'"):
        unc.effective_sample_size(alt, "x")


@pytest.mark.parametrize("method", ["geyer", "sokal"])
def test_series_estimate_covers_the_mean_of_an_ar1_series(method):
    xs = ar1(np.random.default_rng(8), 0.5, 2000, TRIALS) - 1.0
    hits = [unc.series_estimate(x, method=method).contains(-1.0) for x in xs]
    assert_covers(hits, method)


def test_series_estimate_fields():
    x = ar1(np.random.default_rng(9), 0.7, 3000)[0]
    e = unc.series_estimate(x)
    n_eff = unc.effective_sample_size(x)
    assert e.method == "ess_geyer" and e.n == 3000 and e.n_eff == n_eff
    np.testing.assert_allclose(e.sem, np.std(x, ddof=1) / math.sqrt(n_eff), rtol=1e-12)
    np.testing.assert_allclose(e.half_width, stats.t.isf(0.025, n_eff - 1) * e.sem, rtol=1e-12)
    assert unc.series_estimate(x, method="sokal").method == "ess_sokal"
    b = unc.series_estimate(x, method="batch_means")
    assert b == unc.batch_means(x)
    c = unc.series_estimate(np.full(10, 2.0))
    assert (c.ci_low, c.ci_high, c.n_eff) == (2.0, 2.0, 10.0)


def test_series_estimate_with_at_most_one_effective_sample_is_unbounded(monkeypatch):
    # Geyer's estimate stays near 3 even for a pure trend; the branch is kept for any
    # estimator that reaches n_eff <= 1.
    monkeypatch.setattr(unc, "_ess", lambda x, how: 0.8)
    e = unc.series_estimate([1.0, 2.0, 4.0])
    assert (e.ci_low, e.ci_high, e.n_eff) == (-math.inf, math.inf, 0.8)


def test_series_estimate_errors():
    x = np.arange(10.0)
    with pytest.raises(ValueError, match="method must be one of 'geyer', 'sokal', 'batch_means'"):
        unc.series_estimate(x, method="t")


# -- two designs: difference --------------------------------------------------------------


@pytest.mark.parametrize("na, nb", [(2, 2), (5, 12), (30, 7)])
@pytest.mark.parametrize("confidence", [0.9, 0.95, 0.99])
def test_welch_equals_scipy(na, nb, confidence):
    rng = np.random.default_rng(na * 100 + nb)
    a, b = rng.normal(1.0, 1.0, na), rng.normal(0.4, 3.0, nb)
    e = unc.difference(a, b, confidence=confidence)
    check_ttest(e, stats.ttest_ind(a, b, equal_var=False), confidence)
    np.testing.assert_allclose(e.mean, a.mean() - b.mean(), rtol=1e-12)
    np.testing.assert_allclose(e.sem, math.sqrt(a.var(ddof=1) / na + b.var(ddof=1) / nb))
    np.testing.assert_allclose(e.std, math.sqrt(a.var(ddof=1) + b.var(ddof=1)), rtol=1e-12)
    assert (e.n, e.method) == (na + nb, "welch")


@pytest.mark.parametrize("n", [2, 9, 40])
def test_paired_difference_equals_scipy(n):
    rng = np.random.default_rng(n)
    common = rng.normal(10.0, 5.0, n)  # the shared perturbation: paired is far narrower
    a, b = common + rng.normal(1.0, 0.3, n), common + rng.normal(0.0, 0.3, n)
    e = unc.difference(a, b, paired=True)
    check_ttest(e, stats.ttest_rel(a, b))
    assert (e.n, e.method) == (n, "paired_t")
    if n > 2:
        assert e.half_width < unc.difference(a, b).half_width / 3


def test_welch_covers_the_true_difference():
    rng = np.random.default_rng(31)
    a = rng.normal(2.0, 1.0, (TRIALS, 6))
    b = rng.normal(1.5, 4.0, (TRIALS, 15))
    assert_covers([unc.difference(x, y).contains(0.5) for x, y in zip(a, b)], "welch")


def test_difference_edges():
    assert unc.difference([1.0], [2.0, 3.0]).method == "single"
    e = unc.difference([3.0, 3.0, 3.0], [1.0, 1.0])
    assert (e.mean, e.ci_low, e.ci_high, e.sem) == (2.0, 2.0, 2.0, 0.0)
    assert e.n_eff == pytest.approx(2 * 3 * 2 / 5)
    p = unc.difference([1.0, 2.0, 4.0], [0.5, 1.5, 3.5], paired=True)  # constant shift
    assert (p.ci_low, p.ci_high) == (0.5, 0.5)
    with pytest.raises(ValueError, match="same length when paired, got 3 and 2"):
        unc.difference([1.0, 2.0, 3.0], [1.0, 2.0], paired=True)
    with pytest.raises(ValueError, match="paired must be True or False, got 'yes'"):
        unc.difference([1.0, 2.0], [1.0, 2.0], paired="yes")
    with pytest.raises(ValueError, match="b must hold at least 1 sample"):
        unc.difference([1.0, 2.0], [])
    with pytest.raises(ValueError, match="b holds NaN at index 1"):
        unc.difference([1.0, 2.0], [1.0, math.nan], paired=True)
    q = unc.difference(
        [1.0, math.nan, 3.0, 4.0], [0.0, 1.0, math.nan, 3.0], paired=True, nan_policy="omit"
    )
    assert q.n == 2 and q.mean == 1.0
    with pytest.raises(ValueError, match="a must be finite, got inf at index 0"):
        unc.difference([math.inf, 1.0], [1.0, 2.0])


# -- two designs: ratio (Fieller) ------------------------------------------------------------


def fieller_closed_form(ma, mb, vaa, vbb, q):
    """The textbook roots for independent means (v_ab = 0), Fieller (1954):
    [ma mb ± q sqrt(ma² vbb + mb² vaa - q² vaa vbb)] / (mb² - q² vbb)."""
    root = q * math.sqrt(ma**2 * vbb + mb**2 * vaa - q**2 * vaa * vbb)
    den = mb**2 - q**2 * vbb
    return (ma * mb - root) / den, (ma * mb + root) / den


def test_fieller_unpaired_by_hand():
    a, b = np.array([8.0, 10.0, 12.0]), np.array([4.0, 5.0, 6.0, 5.0])
    # mean 10, var 4: v_aa = 4/3; mean 5, var 2/3: v_bb = 1/6; R = 2.
    wa, wb = 4 / 3, 4 * (1 / 6)  # a - R b's variance terms
    df = (wa + wb) ** 2 / (wa**2 / 2 + wb**2 / 3)
    q = stats.t.isf(0.025, df)
    e = unc.ratio(a, b)
    lo, hi = fieller_closed_form(10.0, 5.0, 4 / 3, 1 / 6, q)
    np.testing.assert_allclose([e.mean, e.ci_low, e.ci_high], [2.0, lo, hi], rtol=1e-12)
    assert e.method == "fieller" and not e.symmetric and e.ci_high - 2.0 > 2.0 - e.ci_low
    np.testing.assert_allclose(e.sem, math.sqrt(4 / 3 + 4 / 6) / 5, rtol=1e-12)
    d = unc.ratio(a, b, method="delta")
    np.testing.assert_allclose([d.ci_low, d.ci_high], [2 - q * d.sem, 2 + q * d.sem], rtol=1e-12)
    assert d.method == "delta" and d.sem == e.sem


def test_fieller_with_an_exact_denominator_is_the_t_interval_scaled():
    a = np.random.default_rng(4).normal(7.0, 1.0, 8)
    e = unc.ratio(a, np.full(8, 2.0), paired=True)
    t = unc.estimate(a)
    np.testing.assert_allclose(
        [e.mean, e.ci_low, e.ci_high], [t.mean / 2, t.ci_low / 2, t.ci_high / 2], rtol=1e-12
    )


def test_fieller_of_proportional_pairs_is_a_point():
    b = np.random.default_rng(5).normal(3.0, 1.0, 12)
    e = unc.ratio(1.75 * b, b, paired=True)
    np.testing.assert_allclose([e.ci_low, e.mean, e.ci_high], 1.75, rtol=1e-12)


def test_fieller_paired_endpoints_solve_the_quadratic():
    rng = np.random.default_rng(6)
    b = rng.normal(4.0, 1.0, 10)
    a = 0.8 * b + rng.normal(0.0, 0.5, 10)
    e = unc.ratio(a, b, paired=True, confidence=0.9)
    n = 10
    C = np.cov(a, b, ddof=1) / n
    q = stats.t.isf(0.05, n - 1)
    for rho in (e.ci_low, e.ci_high):
        lhs = (a.mean() - rho * b.mean()) ** 2
        rhs = q**2 * (C[0, 0] - 2 * rho * C[0, 1] + rho**2 * C[1, 1])
        np.testing.assert_allclose(lhs, rhs, rtol=1e-10)
    assert e.ci_low < a.mean() / b.mean() < e.ci_high


def test_fieller_is_unbounded_when_the_denominator_is_not_significant():
    a, b = np.array([1.0, 2.0, 3.0]), np.array([-1.0, 0.5, 2.0])
    e = unc.ratio(a, b)
    assert (e.ci_low, e.ci_high) == (-math.inf, math.inf) and e.mean == 4.0
    assert "unbounded" in str(e)
    assert math.isfinite(unc.ratio(a, b, method="delta").half_width)
    with pytest.raises(ValueError, match="mean\\(b\\) is zero"):
        unc.ratio(a, [-1.0, 1.0])


def test_paired_fieller_covers_the_true_ratio():
    # Bivariate normal pairs: the paired Fieller interval is exact (t with n-1 df).
    rng = np.random.default_rng(41)
    b = rng.normal(5.0, 1.0, (TRIALS, 8))
    a = 0.6 * b + rng.normal(0.0, 0.4, (TRIALS, 8))  # E a / E b = 0.6
    assert_covers([unc.ratio(x, y, paired=True).contains(0.6) for x, y in zip(a, b)], "fieller")


def test_unpaired_fieller_covers_the_true_ratio():
    # Welch-Satterthwaite degrees of freedom at R: an approximation, within the tolerance.
    rng = np.random.default_rng(42)
    a = rng.normal(3.0, 1.0, (TRIALS, 10))
    b = rng.normal(4.0, 1.0, (TRIALS, 12))
    assert_covers([unc.ratio(x, y).contains(0.75) for x, y in zip(a, b)], "unpaired fieller")


def test_reduction_and_relative_change():
    rigid = np.array([10.0, 11.0, 9.5, 10.5, 10.2])
    floating = np.array([7.9, 8.4, 7.6, 8.2, 8.0])
    r = unc.ratio(floating, rigid)
    red = unc.reduction(rigid, floating)
    np.testing.assert_allclose(red.mean, 100 * (1 - floating.mean() / rigid.mean()), rtol=1e-12)
    np.testing.assert_allclose(
        [red.ci_low, red.ci_high], [100 * (1 - r.ci_high), 100 * (1 - r.ci_low)]
    )
    np.testing.assert_allclose([red.std, red.sem], [100 * r.std, 100 * r.sem])
    assert not red.contains(0.0) and red.method == "fieller" and red.n == 10
    ch = unc.relative_change(rigid, floating, method="delta")
    np.testing.assert_allclose(ch.mean, -red.mean, rtol=1e-12)
    np.testing.assert_allclose(
        ch.ci_low, 100 * (unc.ratio(floating, rigid, method="delta").ci_low - 1)
    )
    u = unc.reduction([-1.0, 0.5, 2.0], [1.0, 2.0, 3.0])
    assert (u.ci_low, u.ci_high) == (-math.inf, math.inf)
    p = unc.reduction(rigid, floating, paired=True)
    assert p.n == 5
    assert unc.ratio([2.0], [1.0, 2.0]).method == "single"
    assert unc.ratio([2.0], [1.0], paired=True).method == "single"


def test_ratio_argument_errors():
    with pytest.raises(ValueError, match="method must be one of 'fieller', 'delta'"):
        unc.ratio([1.0, 2.0], [1.0, 2.0], method="bootstrap")
    with pytest.raises(
        ValueError, match="variant and baseline must have the same length when paired, got 1 and 2"
    ):
        unc.reduction([1.0, 2.0], [1.0], paired=True)  # variant is b
    # Messages name the caller's arguments.
    with pytest.raises(ValueError, match="variant must be finite, got inf at index 1"):
        unc.reduction([1.0, 2.0], [1.0, math.inf])
    with pytest.raises(ValueError, match="baseline holds NaN at index 0"):
        unc.relative_change([math.nan, 2.0], [1.0, 2.0])
    with pytest.raises(ValueError, match=r"reduction: mean\(baseline\) is zero"):
        unc.reduction([-1.0, 1.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="paired must be True or False"):
        unc.relative_change([1.0, 2.0], [1.0, 2.0], paired=1)


# -- convergence helpers ------------------------------------------------------------------


def standardized(n, sigma, seed):
    z = np.random.default_rng(seed).standard_normal(n)
    return (z - z.mean()) / z.std(ddof=1) * sigma + 10.0  # std exactly sigma


@pytest.mark.parametrize("h", [2.0, 0.5, 0.2, 0.05])
def test_replicates_for_is_the_smallest_n_meeting_the_target(h):
    sigma = 2.0
    n = unc.replicates_for(standardized(30, sigma, 1), target_halfwidth=h)
    width = lambda k: stats.t.isf(0.025, k - 1) * sigma / math.sqrt(k)
    assert width(n) <= h * (1 + 1e-12) and (n == 2 or width(n - 1) > h)
    # n is (t sigma/h)² with the t quantile at n - 1 or n - 2 degrees of freedom, above the
    # normal (z sigma/h)².
    t = lambda df: stats.t.isf(0.025, df)
    assert (t(n - 1) * sigma / h) ** 2 <= n * (1 + 1e-12)
    assert n == 2 or n - 1 < (t(n - 2) * sigma / h) ** 2
    assert n >= (1.959964 * sigma / h) ** 2


def test_replicates_for_from_a_random_pilot():
    # A pilot of 400 from N(10, 2²): its s scatters by 1/sqrt(2·399) = 3.5 %, n as s² by
    # 7 %: n within 3 of those (21 %) of (t sigma/h)² with the true sigma.
    sigma, h = 2.0, 0.1
    pilot = np.random.default_rng(12).normal(10.0, sigma, 400)
    n = unc.replicates_for(pilot, target_halfwidth=h)
    ideal = (stats.t.isf(0.025, 1600) * sigma / h) ** 2  # ~1537
    assert abs(n / ideal - 1) <= 0.21
    # Intervals drawn with n replicates have the target half-width on average: over 300
    # draws the mean half-width is c4(n) t sigma/sqrt(n) within 3 standard errors
    # (each half-width scatters by ~1/sqrt(2n) relative).
    draws = np.random.default_rng(13).normal(10.0, sigma, (300, n))
    widths = np.array([unc.estimate(x).half_width for x in draws])
    expected = stats.t.isf(0.025, n - 1) * sigma / math.sqrt(n)
    rel_se = 1 / math.sqrt(2 * n) / math.sqrt(300)
    assert abs(widths.mean() / expected - 1) <= 3 * rel_se + 1 / (4 * n)  # c4 ≈ 1 - 1/4n
    assert abs(widths.mean() / h - 1) <= 0.21


def test_replicates_for_relative_and_edges():
    pilot = standardized(20, 1.0, 2)  # mean 10, std 1
    assert unc.replicates_for(pilot, relative=0.01) == unc.replicates_for(
        pilot, target_halfwidth=0.1
    )
    assert unc.replicates_for([3.0, 3.0, 3.0], target_halfwidth=1e-9) == 2
    assert unc.replicates_for(pilot, target_halfwidth=100.0) == 2
    n99 = unc.replicates_for(pilot, target_halfwidth=0.1, confidence=0.99)
    assert n99 > unc.replicates_for(pilot, target_halfwidth=0.1)
    assert unc.replicates_for(pilot, target_halfwidth=1e-6) > 10**12  # no cap, no loop
    for kwargs, message in [
        ({}, "exactly one of target_halfwidth and relative"),
        (
            {"target_halfwidth": 0.1, "relative": 0.1},
            "exactly one of target_halfwidth and relative",
        ),
        ({"target_halfwidth": 0.0}, "target_halfwidth must be a positive finite number, got 0.0"),
        ({"target_halfwidth": math.inf}, "target_halfwidth must be a positive finite number"),
        ({"relative": -0.1}, "relative must be a positive finite number"),
        ({"target_halfwidth": "x"}, "target_halfwidth must be a real number"),
    ]:
        with pytest.raises(ValueError, match=message):
            unc.replicates_for(pilot, **kwargs)
    with pytest.raises(ValueError, match="at least 2 samples, got 1"):
        unc.replicates_for([1.0], target_halfwidth=0.1)
    with pytest.raises(ValueError, match="pilot mean other than zero"):
        unc.replicates_for([-1.0, 1.0], relative=0.1)


def test_running_estimates_are_the_estimates_of_the_prefixes():
    x = np.random.default_rng(14).normal(100.0, 3.0, 60)
    table = unc.running_estimates(x, 0.9)
    assert list(table.columns) == ["n", "mean", "std", "sem", "ci_low", "ci_high", "n_eff"]
    assert list(table["n"]) == list(range(2, 61))
    for row in table.itertuples():
        e = unc.estimate(x[: row.n], 0.9)
        np.testing.assert_allclose(
            [row.mean, row.std, row.sem, row.ci_low, row.ci_high],
            [e.mean, e.std, e.sem, e.ci_low, e.ci_high],
            rtol=1e-10,
        )
    const = unc.running_estimates([2.0, 2.0, 2.0])
    assert (const["ci_low"] == 2.0).all() and (const["std"] == 0.0).all()
    with pytest.raises(ValueError, match="at least 2 samples"):
        unc.running_estimates([1.0])


def test_tolerance_consistency():
    rng = np.random.default_rng(15)
    base = rng.normal(5.0, 0.5, 40)
    by_rtol = {
        1e-6: base + rng.normal(0.0, 0.5, 40) * 0.1,  # solver noise: consistent
        1e-8: rng.normal(5.0, 0.5, 40),
        1e-10: base,
        1e-4: base + 1.0,  # biased by a loose tolerance
    }
    t = unc.tolerance_consistency(by_rtol)
    assert list(t["rtol"]) == [1e-4, 1e-6, 1e-8, 1e-10]
    assert list(t.columns) == [
        "rtol",
        "mean",
        "sem",
        "ci_low",
        "ci_high",
        "n",
        "reference",
        "shift",
        "shift_in_sem",
        "within",
    ]
    assert list(t["reference"]) == [False, False, False, True]
    ref = unc.estimate(base)
    assert list(t["within"]) == [False, True, ref.contains(by_rtol[1e-8].mean()), True]
    np.testing.assert_allclose(t["shift"].iloc[0], 1.0, rtol=1e-12)
    np.testing.assert_allclose(t["shift_in_sem"].iloc[0], 1.0 / ref.sem, rtol=1e-12)
    # Estimates are accepted as they are; another reference.
    t2 = unc.tolerance_consistency({1e-6: unc.estimate(base + 0.01), 1e-8: ref}, reference=1e-6)
    assert list(t2["reference"]) == [True, False] and t2["within"].all()
    for bad, message in [
        ({1e-6: base}, "at least two tolerances"),
        ([base, base], "mapping"),
        ({1e-6: base, -1.0: base}, "rtol\\) must be a positive finite number, got -1.0"),
        ({1e-6: base, 1e-8: [1.0, math.inf]}, "by_rtol\\[1e-08\\]: samples must be finite"),
        ({1e-6: base, 1e-8: [1.0]}, "the reference rtol 1e-08 has no confidence interval"),
    ]:
        with pytest.raises(ValueError, match=message):
            unc.tolerance_consistency(bad)
    with pytest.raises(ValueError, match="reference must be one of the tolerances"):
        unc.tolerance_consistency(by_rtol, reference=1e-7)


def test_summarize_a_tidy_table():
    rng = np.random.default_rng(16)
    table = pd.DataFrame(
        {
            "idler": np.repeat(["rigid", "floating"], 12),
            "case": np.tile(np.repeat(["gap", "step"], 6), 2),
            "V_s": rng.normal(1.0, 0.1, 24),
            "peak": rng.normal(3.0, 0.2, 24),
        }
    )
    s = unc.summarize(table, ["V_s", "peak"], by=["idler", "case"])
    assert list(s.columns) == [
        "idler",
        "case",
        "metric",
        "mean",
        "std",
        "sem",
        "ci_low",
        "ci_high",
        "n",
        "n_eff",
    ]
    assert len(s) == 8 and list(s["idler"][:4]) == ["floating"] * 4  # sorted groups
    row = s[(s.idler == "rigid") & (s.case == "step") & (s.metric == "peak")].iloc[0]
    ref = unc.estimate(table.peak[(table.idler == "rigid") & (table.case == "step")])
    assert row["ci_low"] == ref.ci_low and row["n"] == 6
    one = unc.summarize(table, "V_s")
    assert len(one) == 1 and one["n"].iloc[0] == 24 and "metric" in one
    by1 = unc.summarize(table, "V_s", by="idler")
    assert list(by1["idler"]) == ["floating", "rigid"]
    table.loc[3, "V_s"] = math.nan
    with pytest.raises(ValueError, match="V_s at idler='rigid': samples holds NaN"):
        unc.summarize(table, "V_s", by="idler")
    assert unc.summarize(table, "V_s", by="idler", nan_policy="omit")["n"].tolist() == [12, 11]
    with pytest.raises(ValueError, match="table has no column 'Vs'"):
        unc.summarize(table, "Vs")
    with pytest.raises(ValueError, match="table must be a pandas.DataFrame"):
        unc.summarize({"V_s": [1.0]}, "V_s")
    with pytest.raises(ValueError, match="values must name at least one column"):
        unc.summarize(table, [])


# -- properties ------------------------------------------------------------------------------

finite = st.floats(-1e6, 1e6, allow_nan=False)


@given(st.lists(finite, min_size=2, max_size=30), finite, st.floats(0.01, 100.0))
def test_estimate_is_affine_equivariant(x, shift, scale):
    x = np.array(x)
    e, f = unc.estimate(x), unc.estimate(scale * x + shift)
    tol = 1e-9 * (abs(shift) + scale * (np.abs(x).max() + 1.0))
    assert abs(f.mean - (scale * e.mean + shift)) <= tol
    assert abs(f.half_width - scale * e.half_width) <= tol
    assert e.ci_low <= e.mean <= e.ci_high


@given(st.lists(finite, min_size=2, max_size=30), st.floats(0.5, 0.999))
def test_wider_confidence_gives_a_wider_interval(x, c):
    lo, hi = unc.estimate(x, c), unc.estimate(x, (1 + c) / 2)
    assert hi.half_width >= lo.half_width


@given(st.lists(st.floats(0.1, 1e3), min_size=3, max_size=20), st.floats(0.1, 10.0))
def test_ratio_of_scaled_pairs(b, k):
    # Exactly proportional pairs: Fieller's set is the point k when mean(b) is
    # significantly non-zero (b̄² > q² s_b²/n), the whole line otherwise (both sides of
    # its inequality are multiples of (k - rho)²); the boundary itself is left out.
    b = np.array(b)
    q = stats.t.isf(0.025, b.size - 1)
    g = q**2 * b.var(ddof=1) / b.size / b.mean() ** 2
    assume(abs(g - 1.0) > 1e-6)
    e = unc.ratio(k * b, b, paired=True)
    assert e.ci_low <= e.mean <= e.ci_high
    assert abs(e.mean - k) <= 1e-12 * k
    if g < 1.0:
        assert e.half_width <= 1e-6 * k
    else:
        assert (e.ci_low, e.ci_high) == (-math.inf, math.inf)


# -- the package ---------------------------------------------------------------------------


def test_exported_from_the_package_without_importing_scipy():
    import gearcore as gc

    assert gc.uncertainty is unc and "uncertainty" in gc.__all__
    # scipy.stats and pandas are imported by the functions that need them, not by
    # `import gearcore` (as gearcore.analysis.spectrum does with scipy.signal).
    code = "import sys, gearcore; print(sorted(m for m in ('scipy.stats', 'scipy.fft', 'pandas') if m in sys.modules))"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=os.environ
    )
    assert out.stdout.strip() == "[]"
