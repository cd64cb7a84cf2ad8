"""gearcore.analysis.signal at the edges of float64: near overflow, near underflow, denormals,
large offsets (issue #21).

Every statistic is compared with an exact reference: the samples are turned into the
integers x * 2^1074 (every float64 is an integer multiple of 2^-1074), so means, central
moments and their ratios are exact fractions; square roots are taken to ~150 bits. The
reference is converted to float64 once (correctly rounded; +-inf where the result is not
representable), so a kernel that overflows, underflows or cancels where the true value is
a normal float fails here.

Tolerances are relative to the exact value, with a floor of a few steps of the denormal
grid (2^-1074 = 5e-324: no float64 result can be closer than half a step, and a result
in that range is rounded once or twice). Each is stated with the case it covers.
"""

from __future__ import annotations

import math
import sys
import warnings
from fractions import Fraction

import numpy as np
import pytest

from gearcore.analysis import indicators
from gearcore.analysis import signal as gs

TINY = 5e-324  # 2^-1074, the denormal grid step
SHIFT = 1074
BIG = sys.float_info.max


class Exact:
    """Exact statistics of a float64 sample, as Fractions."""

    def __init__(self, x: np.ndarray):
        x = np.asarray(x, dtype=np.float64)
        self.n = x.size
        ints = []
        for v in x.tolist():
            p, q = v.as_integer_ratio()  # q is a power of two <= 2^1074
            ints.append(p * ((1 << SHIFT) // q))
        self.ints = ints
        self.total = sum(ints)
        # n * 2^1074 * (x_i - mean): exact integers.
        self.dev = [self.n * v - self.total for v in ints]
        self.lo = Fraction(min(ints), 1 << SHIFT)
        self.hi = Fraction(max(ints), 1 << SHIFT)

    def mean(self) -> Fraction:
        return Fraction(self.total, self.n << SHIFT)

    def central(self, k: int) -> Fraction:
        """mean((x - mean)^k)."""
        return Fraction(sum(d**k for d in self.dev), self.n ** (k + 1) << (SHIFT * k))

    def var(self) -> Fraction:
        return self.central(2)

    def std(self) -> Fraction:
        return sqrt(self.var())

    def rms(self) -> Fraction:
        return sqrt(Fraction(sum(v * v for v in self.ints), self.n << (2 * SHIFT)))

    def peak(self) -> Fraction:
        return max(abs(self.lo), abs(self.hi))

    def peak_to_peak(self) -> Fraction:
        return self.hi - self.lo

    def crest_factor(self) -> Fraction:
        return self.peak() / self.rms()

    def standardized(self, k: int) -> Fraction:
        m2 = self.var()
        scale = m2 ** (k // 2) * (sqrt(m2) if k % 2 else 1)
        return self.central(k) / scale


def sqrt(q: Fraction) -> Fraction:
    """sqrt(q) to ~150 bits (relative), q >= 0."""
    if q == 0:
        return Fraction(0)
    p, r = q.numerator, q.denominator
    s = max(0, (300 - (p.bit_length() - r.bit_length())) // 2 + 1)
    return Fraction(math.isqrt((p << (2 * s)) // r), 1 << s)


def to_float(q: Fraction) -> float:
    """q correctly rounded to float64, +-inf where it is out of range."""
    try:
        return float(q)
    except OverflowError:
        return math.inf if q > 0 else -math.inf


def check(got: float, exact: Fraction, rtol: float, what: str, floor_steps: int = 4) -> None:
    """|got - exact| <= rtol |exact| + floor_steps * 2^-1074; inf exactly where exact is
    out of range."""
    want = to_float(exact)
    if math.isinf(want):
        assert got == want, f"{what}: got {got!r}, exact {want!r} (out of range)"
        return
    assert math.isfinite(got), f"{what}: got {got!r}, exact {want!r}"
    err = abs(Fraction(got) - exact)
    bound = Fraction(rtol) * abs(exact) + floor_steps * Fraction(TINY)
    assert err <= bound, (
        f"{what}: got {got!r}, exact {want!r}, "
        f"relative error {float(err / abs(exact)) if exact else float(err):.3g}"
        f" > {rtol:g}"
    )


def check_ratio(got: float, exact: Fraction, rtol: float, what: str) -> None:
    """A dimensionless ratio: |got - exact| <= rtol max(|exact|, 1) (a Gaussian's skewness
    and fifth moment are ~0, so a relative bound would be meaningless there)."""
    assert math.isfinite(got), f"{what}: got {got!r}, exact {to_float(exact)!r}"
    err = abs(Fraction(got) - exact)
    assert err <= Fraction(rtol) * max(abs(exact), 1), (
        f"{what}: got {got!r}, exact {to_float(exact)!r}, error {float(err):.3g}"
    )


def _cases() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(21)
    n = 5000  # two full blocks of 2048 and a ragged one: the merge is exercised
    z = rng.standard_normal(n)
    u = rng.uniform(-1.0, 1.0, n)
    return {
        # d^2 overflows (1e400), the result (~1e200) does not.
        "1e200": 1e200 * (z + 0.5),
        # d^2 and every power overflow; x^2 too.
        "1e300": 1e300 * z,
        # The block sums overflow (5000 x 1.6e308); so do the variance and the
        # peak-to-peak (+inf is their exact float64 rounding), not the std, rms or ratios.
        "near max": 0.9 * BIG * u,
        # d^2 underflows (1e-600).
        "1e-300": 1e-300 * (z - 0.25),
        # Denormal samples (~44 bits each): d^2 is 0 in double.
        "1e-310": 1e-310 * (1.0 + 0.1 * u),
        # Denormal integers -1000..1000 times 2^-1074, the coarsest grid.
        "denormal": TINY * rng.integers(-1000, 1001, n).astype(np.float64),
        # An offset 1e8 x the spread at 1e160: m4 ~ 1e608 overflows in double.
        "offset 1e8 at 1e160": 1e160 + 1e152 * z,
        # A control: an ordinary signal (passes before the fix too).
        "normal": 3.0 + z,
    }


CASES = _cases()

# Relative tolerances: far above rounding, far below the errors of a wrong method (inf,
# NaN, 0 or O(1) before the fix). Measured with the fixed kernels on these cases:
# * mean, var, std, rms, crest factor: <= 1.4e-16 (sums of 5000 terms, pairwise over
#   blocks: a few eps); tolerance 1e-13. Results that are themselves denormal (the mean,
#   std and rms of the 1e-310 and denormal cases) are as good as their grid allows,
#   <= 0.25 of a step measured, within the 4-step floor. The mean is judged against the
#   RMS, not itself: a Gaussian's mean is ~1e-2 of its spread, so its relative error is
#   ~eps * rms / |mean|.
# * skewness, kurtosis, standardized moments k = 3..8: <= 2.3e-14 (the odd moments of the
#   1e-310 case: the center of the k-th moment pass is the mean, rounded to eps of
#   itself, 2e-15 of the spread; elsewhere <= 2e-15); tolerance 1e-12, against
#   max(|value|, 1): a Gaussian's skewness and 5th moment are ~0.
# * peak is exact (a max of samples), peak-to-peak one rounding (hi - lo).
RTOL = {
    "mean": 1e-13,
    "var": 1e-13,
    "std": 1e-13,
    "rms": 1e-13,
    "peak": 0.0,
    "peak_to_peak": 2**-53,
    "crest_factor": 1e-13,
    "ratio": 1e-12,
}
# The offset case: each block's mean is rounded to ulp(1e160)/2 ~ 1e-8 of the spread
# (eps x offset / spread), and the pairwise merge takes its between-block terms from those
# means; the standardized moments take the rounded mean as their center. That is the
# accuracy of the method at an offset of 1e8 x the spread whatever the magnitude (the
# results are bit-identical to those of the same data scaled by 2^-531 to ~1): measured
# 3e-10 (variance) and 3e-8 (the fifth moment), loosened ~30x.
OFFSET_RTOL = {"var": 1e-8, "std": 1e-8, "ratio": 1e-6}


def rtol_for(case: str, what: str) -> float:
    if case.startswith("offset") and what in OFFSET_RTOL:
        return OFFSET_RTOL[what]
    return RTOL[what]


@pytest.fixture(scope="module")
def exact():
    return {name: Exact(x) for name, x in CASES.items()}


@pytest.mark.parametrize("case", list(CASES))
def test_first_and_second_order_statistics_are_exact_to_rounding(case, exact):
    x, ref = CASES[case], exact[case]
    scale = ref.rms()
    err = abs(Fraction(gs.mean(x)) - ref.mean())
    assert err <= Fraction(RTOL["mean"]) * scale + 4 * Fraction(TINY), f"mean: {gs.mean(x)!r}"
    check(gs.var(x), ref.var(), rtol_for(case, "var"), "var")
    check(
        gs.var(x, ddof=1),
        ref.var() * Fraction(ref.n, ref.n - 1),
        rtol_for(case, "var"),
        "var ddof=1",
    )
    check(gs.std(x), ref.std(), rtol_for(case, "std"), "std")
    check(gs.rms(x), ref.rms(), RTOL["rms"], "rms")
    check(gs.peak(x), ref.peak(), RTOL["peak"], "peak", floor_steps=0)
    check(gs.peak_to_peak(x), ref.peak_to_peak(), RTOL["peak_to_peak"], "peak_to_peak", 1)
    check(gs.crest_factor(x), ref.crest_factor(), RTOL["crest_factor"], "crest_factor")


@pytest.mark.parametrize("case", list(CASES))
def test_normalized_moments_are_exact_to_rounding(case, exact):
    x, ref = CASES[case], exact[case]
    rtol = rtol_for(case, "ratio")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a "constant signal" warning fails the test
        got = {
            "skewness": gs.skewness(x),
            "kurtosis": gs.kurtosis(x),
            "excess kurtosis": gs.kurtosis(x, fisher=True),
        }
        for k in (3, 4, 5, 6, 8):
            got[f"standardized_moment k={k}"] = gs.standardized_moment(x, k)
    want = {
        "skewness": ref.standardized(3),
        "kurtosis": ref.standardized(4),
        "excess kurtosis": ref.standardized(4) - 3,
    }
    for k in (3, 4, 5, 6, 8):
        want[f"standardized_moment k={k}"] = ref.standardized(k)
    for name, value in got.items():
        check_ratio(value, want[name], rtol, name)


@pytest.mark.parametrize("case", list(CASES))
def test_moments_gives_every_statistic_at_once(case, exact):
    x, ref = CASES[case], exact[case]
    rtol = rtol_for(case, "ratio")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = gs.moments(x)
    assert m.count == ref.n
    check(m.std, ref.std(), rtol_for(case, "std"), "std")
    check(m.rms, ref.rms(), RTOL["rms"], "rms")
    check(m.min, ref.lo, 0.0, "min", 0)
    check(m.max, ref.hi, 0.0, "max", 0)
    check(m.peak, ref.peak(), 0.0, "peak", 0)
    check(m.peak_to_peak, ref.peak_to_peak(), RTOL["peak_to_peak"], "peak_to_peak", 1)
    check(m.crest_factor, ref.crest_factor(), RTOL["crest_factor"], "crest_factor")
    check_ratio(m.kurtosis, ref.standardized(4), rtol, "kurtosis")
    check_ratio(m.skewness, ref.standardized(3), rtol, "skewness")


def test_rms_of_ten_values_of_1e200():
    # The example: mean^2 = 1e400 overflowed, the RMS is 1e200.
    assert gs.rms(np.full(10, 1e200)) == 1e200
    assert gs.crest_factor(np.full(10, 1e200)) == 1.0
    assert gs.rms(np.full(10, -1.5e308)) == 1.5e308
    with pytest.warns(gs.DegenerateSignalWarning, match="constant"):  # for the kurtosis
        m = gs.moments(np.full(10, 1e200), nan_policy="omit")
    assert m.rms == 1e200 and m.std == 0.0 and m.crest_factor == 1.0


def test_rms_of_denormals_is_not_zero():
    # mean^2 and the variance underflow to 0 in double; the RMS is ~1e-310. Against the
    # exact value: within 2 steps of the denormal grid (the result's own ulp is one step).
    x = np.full(7, 1e-310)
    assert gs.rms(x) == 1e-310
    y = np.array([3, -4] * 50) * TINY  # rms sqrt(12.5) steps
    check(gs.rms(y), Exact(y).rms(), 0.0, "rms of +-denormals", floor_steps=2)
    check(gs.crest_factor(y), Exact(y).crest_factor(), 1e-15, "crest factor of denormals")
    # The RMS 2^-1075 is not representable (it rounds to 0); the crest factor 2 is.
    assert gs.crest_factor(np.array([TINY, 0.0, 0.0, 0.0])) == 2.0


def test_kurtosis_around_1e160_is_not_constant():
    # The example: NaN with a "constant signal" warning although the data vary.
    rng = np.random.default_rng(160)
    for n in (10, 1000, 30_000):
        x = 1e160 + 1e152 * rng.standard_normal(n)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            got = gs.kurtosis(x), gs.skewness(x), gs.std(x)
        ref = Exact(x)
        check_ratio(got[0], ref.standardized(4), OFFSET_RTOL["ratio"], f"kurtosis n={n}")
        check_ratio(got[1], ref.standardized(3), OFFSET_RTOL["ratio"], f"skewness n={n}")
        check(got[2], ref.std(), OFFSET_RTOL["std"], f"std n={n}")


# (value, also test two values one ulp apart). At 1e-310 and 2^-1074 one ulp is a step
# of the denormal grid, 5e-14 .. 100% of the value: the data vary at their own
# resolution and every statistic of them is computable, so that is not "constant".
@pytest.mark.parametrize(
    "value, ulp_apart",
    [
        (1e160, True),
        (1e300, True),
        (-1.7e308, True),
        (1e-300, True),
        (1e-310, False),
        (TINY, False),
    ],
)
def test_constant_signals_stay_constant_at_every_magnitude(value, ulp_apart):
    # Exactly constant, and constant but for the mean's rounding (one ulp apart): the
    # normalized moments are undefined there (cf. scipy.stats), NaN with the warning.
    signals = [np.full(3000, value)]
    if ulp_apart:
        signals.append(np.where(np.arange(3000) % 3 == 0, value, np.nextafter(value, 0.0)))
    for x in signals:
        with pytest.warns(gs.DegenerateSignalWarning, match="constant"):
            assert np.isnan(gs.kurtosis(x))
        with pytest.warns(gs.DegenerateSignalWarning, match="constant"):
            assert np.isnan(gs.standardized_moment(x, 8))
        assert gs.std(x) <= 4 * np.finfo(float).eps * abs(value)
        check(gs.rms(x), Exact(x).rms(), 1e-15, f"rms of constant {value!r}", floor_steps=0)


def test_varying_signals_at_the_extremes_are_not_constant():
    # Relative spread 1e-8 (far above the mean's rounding, 1e-16) at any magnitude; 1e-300
    # made the old threshold underflow to 0, 1e300 overflow to inf.
    rng = np.random.default_rng(5)
    z = rng.standard_normal(3000)
    for value in (1e-300, 1e-200, 1e160, 1e300):
        x = value * (1.0 + 1e-8 * z)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            k = gs.kurtosis(x)
        # Against the exact kurtosis of the samples: the block means are rounded to
        # 1e-8 of the spread, as in the offset case.
        check_ratio(k, Exact(x).standardized(4), OFFSET_RTOL["ratio"], f"kurtosis at {value:g}")


def test_threads_and_batches_at_the_extremes():
    # Per-block rescaling must not depend on how a signal is split over threads (a signal
    # is split from 16 chunks of 65536 samples) or batched with others.
    rng = np.random.default_rng(9)
    for scale in (1e300, 1e-305):
        x = scale * rng.standard_normal(1_100_000)
        one, two = gs.moments(x, threads=1), gs.moments(x, threads=2)
        for name in ("mean", "std", "rms", "skewness", "kurtosis"):
            assert getattr(one, name) == getattr(two, name), name
        # 2^-k scaling is exact: the same bits as the data scaled to O(1).
        k = -math.frexp(scale)[1]
        assert one.kurtosis == gs.kurtosis(np.ldexp(x, k))
        assert one.std == np.ldexp(gs.std(np.ldexp(x, k)), -k)
    batch = np.stack(
        [
            1e300 * rng.standard_normal(20_000),
            1e-305 * rng.standard_normal(20_000),
            rng.standard_normal(20_000),
        ]
    )
    each = [gs.kurtosis(row) for row in batch]
    assert gs.kurtosis(batch, threads=2).tolist() == each
    assert np.all(np.isfinite(each))


def test_mixed_magnitudes_in_one_signal():
    # Blocks of very different scales merged: 1e-300 noise, then 1e300 noise, then zeros.
    rng = np.random.default_rng(11)
    x = np.concatenate(
        [
            1e-300 * rng.standard_normal(3000),
            1e300 * rng.standard_normal(3000),
            np.zeros(3000),
            np.full(2500, 1e-310),
        ]
    )
    ref = Exact(x)
    check(gs.std(x), ref.std(), 1e-13, "std")
    check(gs.rms(x), ref.rms(), 1e-13, "rms")
    check_ratio(gs.kurtosis(x), ref.standardized(4), 1e-12, "kurtosis")
    check_ratio(gs.standardized_moment(x, 6), ref.standardized(6), 1e-12, "M6")
    # Constant blocks at different tiny levels: the only spread is between the blocks.
    y = np.concatenate([np.full(4096, 1e-310), np.full(4096, 3e-310)])
    check(gs.std(y), Exact(y).std(), 1e-13, "std of two constant blocks")
    check_ratio(gs.kurtosis(y), Fraction(1), 1e-13, "kurtosis of two constant blocks")


@pytest.mark.parametrize("case", ["1e300", "offset 1e8 at 1e160", "1e-300", "denormal"])
def test_indicators_at_the_extremes(case, exact):
    # FM4, M6A, M8A and NA4 (one record: its kurtosis) on the same kernels; NA4* (a
    # baseline of 4x the record's variance) and NA4 with a history, where the variance is
    # representable (they take variances as input).
    x, ref = CASES[case], exact[case]
    rtol = rtol_for(case, "ratio")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_ratio(indicators.fm4(x), ref.standardized(4), rtol, "FM4")
        check_ratio(indicators.m6a(x), ref.standardized(6), rtol, "M6A")
        check_ratio(indicators.m8a(x), ref.standardized(8), rtol, "M8A")
        check_ratio(indicators.na4(x), ref.standardized(4), rtol, "NA4")
        var = to_float(ref.var())
        if 0.0 < var < math.inf and var * 4 < math.inf:
            check_ratio(indicators.na4_star(x, [4 * var]), ref.standardized(4) / 16, rtol, "NA4*")
            check_ratio(
                indicators.na4(x, [var, 7 * var]), ref.standardized(4) / 9, rtol, "NA4 with history"
            )
