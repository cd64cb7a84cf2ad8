"""gearcore.analysis.signal against scipy.stats / numpy, closed forms and adversarial input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.stats as st
from hypothesis import given, settings
from hypothesis import strategies as hs
from hypothesis.extra import numpy as hnp

import gearcore as gc
from gearcore.analysis import signal as gs


def _reference(x: np.ndarray, axis: int) -> dict[str, np.ndarray]:
    """The same statistics by numpy/scipy in float64 (scipy works in the input dtype)."""
    x = x.astype(np.float64)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # scipy's precision-loss notes
        return _reference_stats(x, axis)


def _reference_stats(x: np.ndarray, axis: int) -> dict[str, np.ndarray]:
    return {
        "mean": np.mean(x, axis=axis),
        "std": np.std(x, axis=axis),
        "rms": np.sqrt(np.mean(x * x, axis=axis)),
        "peak": np.max(np.abs(x), axis=axis),
        "peak_to_peak": np.ptp(x, axis=axis),
        "skewness": st.skew(x, axis=axis),
        "kurtosis": st.kurtosis(x, axis=axis, fisher=False),
    }


# Values drawn well inside float range with a spread that keeps moments away from the
# constant-signal limit; tolerance 1e-9 relative: the statistics are computed in double
# either way and differ by summation order only (cond. number of m4/m2^2 <~ 1e4 here).
arrays = hnp.arrays(
    dtype=hs.sampled_from([np.float64, np.float32]),
    shape=hnp.array_shapes(min_dims=1, max_dims=3, min_side=4, max_side=40),
    elements=hs.floats(-1e3, 1e3, width=32),
)


@settings(max_examples=60)
@given(x=arrays, axis_pick=hs.integers(0, 2))
def test_statistics_match_scipy_on_random_shapes(x, axis_pick):
    axis = axis_pick % x.ndim
    ref = _reference(x, axis)
    spread = np.ptp(x.astype(np.float64), axis=axis)
    scale = np.max(np.abs(x.astype(np.float64)), axis=axis)
    ok = spread > 1e-3 * np.maximum(scale, 1e-30)  # far from constant
    for name in ("mean", "std", "rms", "peak", "peak_to_peak"):
        got = getattr(gs, name)(x, axis=axis)
        np.testing.assert_allclose(got, ref[name], rtol=1e-9, atol=1e-9 * np.max(scale))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.DegenerateSignalWarning)
        for name in ("skewness", "kurtosis"):
            got = np.asarray(getattr(gs, name)(x, axis=axis))
            want = np.asarray(ref[name])
            np.testing.assert_allclose(got[ok], want[ok], rtol=1e-7, atol=1e-7)


def test_moments_is_every_statistic_at_once():
    x = np.random.default_rng(1).standard_normal((5, 3000))
    m = gs.moments(x)
    for name in (
        "mean",
        "std",
        "rms",
        "peak",
        "peak_to_peak",
        "crest_factor",
        "skewness",
        "kurtosis",
    ):
        np.testing.assert_allclose(getattr(m, name), getattr(gs, name)(x), rtol=1e-15)
    assert m.count.tolist() == [3000] * 5
    assert gs.moments(x[0]).count == 3000


def test_sine_closed_forms():
    # Whole periods: crest factor sqrt(2), Pearson kurtosis 3/2, skewness 0, M6 = 5/2^3/.5^3
    t = np.arange(100_000) / 100_000
    x = 3.0 * np.sin(2 * np.pi * 50 * t)
    assert gs.crest_factor(x) == pytest.approx(np.sqrt(2), rel=1e-12)
    assert gs.kurtosis(x) == pytest.approx(1.5, rel=1e-12)
    assert gs.kurtosis(x, fisher=True) == pytest.approx(-1.5, rel=1e-12)
    assert abs(gs.skewness(x)) < 1e-12
    assert gs.rms(x) == pytest.approx(3 / np.sqrt(2), rel=1e-13)
    # E[sin^6]/E[sin^2]^3 = (5/16)/(1/8) = 2.5
    assert gs.standardized_moment(x, 6) == pytest.approx(2.5, rel=1e-12)


def test_gaussian_kurtosis_is_three():
    x = np.random.default_rng(2).standard_normal(2_000_000)
    # Standard error of the sample kurtosis ~ sqrt(24/n) = 0.0035: 5 sigma.
    assert gs.kurtosis(x) == pytest.approx(3.0, abs=0.02)
    assert gs.standardized_moment(x, 4) == pytest.approx(gs.kurtosis(x), rel=1e-12)


def test_large_offset_keeps_its_digits():
    # Raw power sums lose everything at an offset of 1e9 (x^4 ~ 1e36 vs m4 ~ 3).
    rng = np.random.default_rng(3)
    z = rng.standard_normal(300_001)
    exact = st.kurtosis(z, fisher=False)
    assert gs.kurtosis(z + 1e9) == pytest.approx(exact, rel=1e-6)
    assert gs.std(z + 1e9) == pytest.approx(np.std(z), rel=1e-6)
    naive = np.mean((z + 1e9) ** 4)  # what a power-sum method would start from
    assert np.isfinite(naive)


def test_huge_dynamic_range_and_long_array():
    # Rare huge spikes on zeros: a scaled Bernoulli(p) signal, whose Pearson kurtosis is
    # (1 - 6p(1-p)) / (p(1-p)) + 3 and crest factor 1/sqrt(p), whatever the amplitude.
    x = np.zeros(3_000_000)
    x[::1000] = 1e60
    p = 1e-3
    assert gs.kurtosis(x) == pytest.approx((1 - 6 * p * (1 - p)) / (p * (1 - p)) + 3, rel=1e-10)
    assert gs.crest_factor(x) == pytest.approx(np.sqrt(1000), rel=1e-12)
    assert gs.peak_to_peak(x - 1e60) == 1e60


def test_threads_do_not_change_results():
    x = np.random.default_rng(4).standard_normal((3, 400_001)) + 5.0
    one = gs.moments(x, threads=1)
    two = gs.moments(x, threads=2)
    for name in ("mean", "std", "skewness", "kurtosis"):
        assert np.array_equal(getattr(one, name), getattr(two, name))
    assert gs.kurtosis(x[0], threads=1) == gs.kurtosis(x[0], threads=2)


def test_non_contiguous_views_and_other_dtypes():
    base = np.random.default_rng(5).standard_normal((40, 60))
    view = base[::3, ::-2]
    np.testing.assert_allclose(
        gs.kurtosis(view, axis=0), st.kurtosis(view, axis=0, fisher=False), rtol=1e-12
    )
    ints = np.arange(100, dtype=np.int16)
    assert gs.mean(ints) == pytest.approx(49.5)
    assert gs.rms([3.0, 4.0]) == pytest.approx(np.sqrt(12.5))
    big_endian = base.astype(">f8")
    np.testing.assert_allclose(gs.std(big_endian), np.std(base, axis=-1), rtol=1e-13)


def test_nan_policies():
    x = np.array([[1.0, 2.0, np.nan, 4.0, 3.0], [1.0, 2.0, 5.0, 4.0, 3.0]])
    prop = gs.mean(x)
    assert np.isnan(prop[0]) and prop[1] == 3.0
    omit = gs.mean(x, nan_policy="omit")
    assert omit[0] == pytest.approx(2.5)
    np.testing.assert_allclose(
        gs.kurtosis(x, nan_policy="omit"), st.kurtosis(x, axis=-1, nan_policy="omit", fisher=False)
    )
    with pytest.raises(ValueError, match="NaN"):
        gs.rms(x, nan_policy="raise")
    with pytest.warns(gs.DegenerateSignalWarning, match="no samples"):
        assert np.isnan(gs.mean([np.nan, np.nan], nan_policy="omit"))
    assert gs.peak([1.0, np.inf, -2.0]) == np.inf


def test_constant_signal_is_nan_with_a_warning():
    with pytest.warns(gs.DegenerateSignalWarning, match="constant"):
        assert np.isnan(gs.kurtosis(np.full(1000, 0.1)))
    with pytest.warns(gs.DegenerateSignalWarning, match="constant"):
        assert np.isnan(gs.standardized_moment(np.full(10, 7.0), 6))
    assert gs.crest_factor(np.full(10, -2.0)) == pytest.approx(1.0)
    assert np.isnan(gs.crest_factor(np.zeros(10)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert gs.std(np.full(10, 3.0)) == 0.0  # std of a constant is defined: no warning


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: gs.rms([]), "empty"),
        (lambda: gs.rms(np.zeros((3, 0))), "empty"),
        (lambda: gs.rms(3.0), "scalar"),
        (lambda: gs.rms([1.0, 2.0], axis=1), "axis"),
        (lambda: gs.rms([1.0, 2.0], axis=1.5), "axis"),
        (lambda: gs.rms([1j, 2.0]), "complex"),
        (lambda: gs.rms(["a", "b"]), "real"),
        (lambda: gs.rms([1.0], nan_policy="ignore"), "nan_policy"),
        (lambda: gs.rms([1.0], threads=0), "threads"),
        (lambda: gs.standardized_moment([1.0, 2.0], 0), "k must"),
        (lambda: gs.standardized_moment([1.0, 2.0], 2.5), "k must"),
    ],
)
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_exported_from_the_package():
    assert gc.signal.kurtosis is gs.kurtosis
