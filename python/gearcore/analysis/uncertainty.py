"""Estimates with their uncertainty, from samples.

A rattling gear is chaotic: a metric of one run is one sample of a distribution. This
module turns samples into an :class:`Estimate` (mean, standard deviation, standard
error, confidence interval, sample size and effective sample size) for the designs a
study meets:

- independent replicates (an ensemble): :func:`estimate`, the Student-t interval;
- one long run whose windows are the samples (autocorrelated): :func:`batch_means`,
  :func:`effective_sample_size` and :func:`series_estimate`;
- two designs compared: :func:`difference` (Welch or paired t), :func:`ratio`
  (Fieller's interval or the delta method), :func:`relative_change` and
  :func:`reduction` in % (both from a baseline to a variant, from the ratio);
- convergence: :func:`replicates_for` (replicates for a target CI half-width),
  :func:`running_estimates` (the CI after 2, 3, ... n replicates) and
  :func:`tolerance_consistency` (is the mean at each solver tolerance inside the
  reference tolerance's CI);
- tidy tables: :meth:`Estimate.to_dict` and :func:`summarize`.

Everything is plain numpy/scipy; the samples are in the metric's own unit and the
estimates carry it. Argument errors are ValueErrors naming the argument and its value.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import _checks

# scipy (stats, fft) and pandas are imported inside the functions, as in
# gearcore.analysis.spectrum: `import gearcore` should not pay for them in a simulation-only script.

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = [
    "CorrelatedBatchesWarning",
    "Estimate",
    "batch_means",
    "difference",
    "effective_sample_size",
    "estimate",
    "ratio",
    "reduction",
    "relative_change",
    "replicates_for",
    "running_estimates",
    "series_estimate",
    "summarize",
    "tolerance_consistency",
]

NAN_POLICIES = ("raise", "omit")
ESS_METHODS = ("geyer", "sokal")
SERIES_METHODS = ("geyer", "sokal", "batch_means")
RATIO_METHODS = ("fieller", "delta")

# Default batch means: this many batches (Schmeiser 1982: 10 to 30 batches; more add
# little to the interval's precision and shorten the batches), fewer for a short series
# so that each batch holds at least _MIN_BATCH_LENGTH samples, never fewer than 2.
_DEFAULT_BATCHES = 20
_MIN_BATCH_LENGTH = 10
# One-sided 1 % point of the standard normal: the lag-1 correlation of b independent
# batch means is about N(-1/b, 1/b), so r1 > 2.326/sqrt(b) happens by chance in 1 % of
# good series; checked from 4 batches on (the bound exceeds 1 below 6 anyway).
_LAG1_Z = 2.3263478740408408
_LAG1_MIN_BATCHES = 4
# Batches warn when the variance of their means falls short of its large-batch limit
# σ² tau / L by more than this fraction, judged as for an AR(1) of the series' tau: there
# Var x̄_L = σ² [tau - 2ρ(1 - ρ^L)/(L (1-ρ)²)] / L, a shortfall of about
# 2ρ/(L (1 - ρ²)) = (tau² - 1)/(2 tau L) relative (ρ = (tau-1)/(tau+1)). 10 % asks for
# L ≥ 5 (tau - 1/tau): about 5 tau for a long correlation, nothing for white noise
# (tau = 1). Measured on AR(1) series (20 batches, rho 0.5 to 0.95, 20 000 seeded
# trials), a 95 % interval covers 93.4-93.7 % at a shortfall of 11-13 %, 94.3-94.4 % at
# 6-7 %; a 5 % bound would also warn on 6 % of white series of 100 samples (batches of
# 10), whose tau estimate scatters up to 1.7 (95th percentile).
_MAX_SHORTFALL = 0.10
# Sokal's automatic window: the smallest M with M >= c tau(M).
_SOKAL_C = 5.0


class CorrelatedBatchesWarning(UserWarning):
    """The batch means of :func:`batch_means` are correlated (lag-1 autocorrelation above
    its one-sided 1 % bound for independent means): the batches are shorter than the
    series' correlation time, or the series drifts, and the interval is too narrow. Use
    fewer, longer batches, a longer run, or drop the transient."""


@dataclasses.dataclass(frozen=True)
class Estimate:
    """A mean with its uncertainty, from samples.

    Made by :func:`estimate`, :func:`batch_means`, :func:`series_estimate`,
    :func:`difference`, :func:`ratio`, :func:`relative_change` and :func:`reduction`;
    every number is in the unit of the samples (a ratio is dimensionless, a relative
    change or a reduction in %).

    Attributes
    ----------
    mean : float
        The point estimate.
    std : float
        Standard deviation of one sample (ddof 1). For a difference of independent
        samples ``sqrt(var_a + var_b)``, for a ratio the standard deviation of one
        sample linearized by the delta method (see :func:`ratio`). NaN for one sample.
    sem : float
        Standard error of ``mean``. NaN for one sample; 0 for constant samples.
    ci_low, ci_high : float
        The ``confidence`` interval of the mean: NaN for one sample, equal to ``mean``
        (zero width) for constant samples, ``(-inf, inf)`` when unbounded (Fieller's
        interval of a ratio whose denominator is not significantly non-zero, a series
        holding at most one effective sample).
    n : int
        Samples used (for two unpaired samples, both together; for paired ones, the
        pairs).
    n_eff : float
        Effective sample size, ``(std / sem)**2``: ``n`` for independent samples, fewer
        for positively correlated ones (:func:`effective_sample_size`).
    confidence : float, default 0.95
        Confidence level of the interval, in (0, 1).
    method : str, default "t"
        How the interval was made: "t" (Student t), "single" (one sample: no
        uncertainty), "batch_means", "ess_geyer", "ess_sokal", "welch", "paired_t",
        "fieller", "delta".
    """

    mean: float
    std: float
    sem: float
    ci_low: float
    ci_high: float
    n: int
    n_eff: float
    confidence: float = 0.95
    method: str = "t"

    def __post_init__(self) -> None:
        _confidence(self.confidence)
        if not (self.ci_low <= self.ci_high) and not (
            math.isnan(self.ci_low) or math.isnan(self.ci_high)
        ):
            raise ValueError(
                f"Estimate: ci_low must not exceed ci_high, got ({self.ci_low!r}, {self.ci_high!r})"
            )

    @property
    def half_width(self) -> float:
        """Half the width of the confidence interval, ``(ci_high - ci_low) / 2``, in the
        unit of ``mean`` (inf when unbounded, NaN for one sample)."""
        if math.isinf(self.ci_low) or math.isinf(self.ci_high):
            return math.inf
        return (self.ci_high - self.ci_low) / 2.0

    @property
    def relative_half_width(self) -> float:
        """:attr:`half_width` over ``|mean|``, dimensionless: inf when ``mean`` is zero
        and the half-width is not (NaN when both are zero, or either is NaN)."""
        h = self.half_width
        if self.mean == 0.0:
            return math.inf if h > 0 else math.nan
        return h / abs(self.mean)

    @property
    def symmetric(self) -> bool:
        """Whether the interval is ``mean ± half_width`` (False for an unbounded or
        asymmetric interval, e.g. Fieller's, and for one sample)."""
        lo, hi = self.mean - self.ci_low, self.ci_high - self.mean
        if not (math.isfinite(lo) and math.isfinite(hi)):
            return False
        return abs(hi - lo) <= 1e-9 * max(abs(hi), abs(lo))

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in the closed confidence interval.

        Parameters
        ----------
        value : float
            A value in the unit of ``mean`` (e.g. 0 for a difference, 1 for a ratio).

        Returns
        -------
        bool
            ``ci_low <= value <= ci_high``; False when the interval is NaN (one sample).

        Raises
        ------
        ValueError
            If ``value`` is not a real number.
        """
        x = _checks.real(value, "value")
        return bool(self.ci_low <= x <= self.ci_high)

    def to_dict(self) -> dict[str, float]:
        """The numbers of a tidy table row.

        Returns
        -------
        dict
            Keys ``mean, std, sem, ci_low, ci_high, n, n_eff`` in that order (floats;
            ``n`` an int). ``confidence`` and ``method`` are not columns: a table
            holds one confidence level, and its method is its caption's business.
        """
        return {
            "mean": self.mean,
            "std": self.std,
            "sem": self.sem,
            "ci_low": self.ci_low,
            "ci_high": self.ci_high,
            "n": self.n,
            "n_eff": self.n_eff,
        }

    def __str__(self) -> str:
        level = f"{100.0 * self.confidence:.4g} % CI"
        if math.isnan(self.ci_low) or math.isnan(self.ci_high):
            return f"{_number(self.mean)} (n={self.n}, no CI)"
        if math.isinf(self.half_width):
            return f"{_number(self.mean)} ({level} unbounded, n={self.n})"
        if self.symmetric:
            return f"{_plus_minus(self.mean, self.half_width)} ({level}, n={self.n})"
        m, lo, hi = _three(self.mean, self.ci_low, self.ci_high, self.half_width)
        return f"{m} ({level} {lo} … {hi}, n={self.n})"


# --- formatting ------------------------------------------------------------------------


def _number(x: float) -> str:
    return f"{x:.6g}"


def _decimals(h: float) -> int:
    """Decimals that give ``h`` two significant digits."""
    return 1 - math.floor(math.log10(h))


def _plus_minus(m: float, h: float) -> str:
    """``m ± h`` with ``h`` to two significant digits and ``m`` to the same decimal;
    a common power of ten outside [1e-4, 1e6)."""
    if not (h > 0 and math.isfinite(h)):
        return f"{_number(m)} ± {h:g}"
    big = max(abs(m), h)
    if 1e-4 <= big < 1e6 and h >= 1e-4:
        d = max(_decimals(h), 0)
        return f"{m:.{d}f} ± {h:.{d}f}"
    e = math.floor(math.log10(big))
    d = max(_decimals(h / 10.0**e), 0)
    return f"({m / 10.0**e:.{d}f} ± {h / 10.0**e:.{d}f})e{e:+03d}"


def _three(m: float, lo: float, hi: float, h: float) -> tuple[str, str, str]:
    """``m``, ``lo`` and ``hi`` to the decimal that gives ``h`` two significant digits
    (three significant digits each outside [1e-4, 1e6) or for zero width)."""
    if h > 0 and 1e-4 <= max(abs(lo), abs(hi), h) < 1e6 and h >= 1e-4:
        d = max(_decimals(h), 0)
        return f"{m:.{d}f}", f"{lo:.{d}f}", f"{hi:.{d}f}"
    return f"{m:.3g}", f"{lo:.3g}", f"{hi:.3g}"


# --- argument checks -------------------------------------------------------------------


def _confidence(value: Any, name: str = "confidence") -> float:
    """A confidence level strictly between 0 and 1."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise ValueError(
            f"{name} must be a number strictly between 0 and 1, got {_checks.brief(value)}"
        )
    c = float(value)
    if not (0.0 < c < 1.0):
        raise ValueError(f"{name} must be a number strictly between 0 and 1, got {value!r}")
    return c


def _choice(value: Any, name: str, allowed: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in allowed:
        options = ", ".join(repr(a) for a in allowed)
        raise ValueError(f"{name} must be one of {options}, got {_checks.brief(value)}")
    return value


def _array(value: Any, name: str) -> np.ndarray:
    """``value`` as a one-dimensional float array (not yet checked for NaN or inf)."""
    if isinstance(value, (str, bytes, Mapping)) or value is None:
        raise ValueError(
            f"{name} must be a one-dimensional array of real numbers, got {_checks.brief(value)}"
        )
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        arr = np.asarray(None)  # a ragged list: refused below
    if arr.dtype.kind not in "biuf":
        raise ValueError(
            f"{name} must be a one-dimensional array of real numbers, got {_checks.brief(value)}"
        )
    if arr.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got an array of shape {arr.shape}")
    return arr.astype(float)


def _check_inf(x: np.ndarray, name: str) -> None:
    bad = np.flatnonzero(np.isinf(x))
    if bad.size:
        raise ValueError(
            f"{name} must be finite, got {x[bad[0]]} at index {bad[0]} "
            f"({bad.size} infinite values in all)"
        )


def _nan_error(x: np.ndarray, name: str, omit_hint: bool) -> ValueError:
    bad = np.flatnonzero(np.isnan(x))
    hint = "; pass nan_policy='omit' to drop them" if omit_hint else ""
    return ValueError(f"{name} holds NaN at index {bad[0]} ({bad.size} NaN in all){hint}")


def _samples(value: Any, name: str, nan_policy: str = "raise", minimum: int = 1) -> np.ndarray:
    """Finite samples of one argument, NaN dropped (``"omit"``) or refused."""
    x = _array(value, name)
    nan = np.isnan(x)
    if nan.any():
        if nan_policy == "raise":
            raise _nan_error(x, name, True)
        _check_inf(x, name)  # index in the caller's array
        x = x[~nan]
    _check_inf(x, name)
    if x.size < minimum:
        left = " after dropping NaN" if nan.any() else ""
        raise ValueError(
            f"{name} must hold at least {minimum} sample{'s' * (minimum > 1)}, got {x.size}{left}"
        )
    return x


def _pairs(
    a: Any, b: Any, nan_policy: str, names: tuple[str, str] = ("a", "b")
) -> tuple[np.ndarray, np.ndarray]:
    """Paired samples: same length, a pair dropped (``"omit"``) when either is NaN;
    messages name the arguments ``names``."""
    na, nb = names
    x, y = _array(a, na), _array(b, nb)
    if x.size != y.size:
        raise ValueError(
            f"{na} and {nb} must have the same length when paired, got {x.size} and {y.size}"
        )
    nan = np.isnan(x) | np.isnan(y)
    if nan.any():
        if nan_policy == "raise":
            if np.isnan(x).any():
                raise _nan_error(x, na, True)
            raise _nan_error(y, nb, True)
        _check_inf(x, na)
        _check_inf(y, nb)
        x, y = x[~nan], y[~nan]
    _check_inf(x, na)
    _check_inf(y, nb)
    if x.size < 1:
        left = " after dropping pairs with NaN" if nan.any() else ""
        raise ValueError(f"{na} and {nb} must hold at least 1 pair, got 0{left}")
    return x, y


def _series(value: Any, name: str = "series", minimum: int = 2) -> np.ndarray:
    """A time series: finite, in order, NaN refused (dropping samples would join
    samples that are not neighbours in time)."""
    x = _array(value, name)
    if np.isnan(x).any():
        raise _nan_error(x, name, False)
    _check_inf(x, name)
    if x.size < minimum:
        raise ValueError(f"{name} must hold at least {minimum} samples, got {x.size}")
    return x


def _integer(value: Any, name: str, low: int, high: int | None = None) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {_checks.brief(value)}")
    k = int(value)
    if k < low or (high is not None and k > high):
        span = f"at least {low}" if high is None else f"from {low} to {high}"
        raise ValueError(f"{name} must be {span}, got {k}")
    return k


# --- kernels ---------------------------------------------------------------------------


def _mean_std(x: np.ndarray, name: str) -> tuple[float, float]:
    """Mean and standard deviation (ddof 1; NaN for one sample), computed about the first
    sample: exact for constant samples (std 0), and free of the cancellation a large
    offset would cause."""
    shift = x[0]
    with np.errstate(over="ignore", invalid="ignore"):  # overflow: refused below
        d = x - shift
        m = float(shift + d.mean())
        s = float(d.std(ddof=1)) if x.size > 1 else math.nan
    if not math.isfinite(m) or (x.size > 1 and not math.isfinite(s)):
        raise ValueError(f"{name}: the mean or standard deviation overflows the float range")
    return m, s


def _t_quantile(confidence: float, df: float) -> float:
    """The two-sided Student-t quantile ``t_{(1+c)/2, df}`` (normal for df = inf)."""
    import scipy.stats

    return float(scipy.stats.t.isf((1.0 - confidence) / 2.0, df))


def _interval(m: float, sem: float, q: float) -> tuple[float, float]:
    if sem == 0.0:
        return m, m
    return m - q * sem, m + q * sem


def _single(m: float, n: int, confidence: float) -> Estimate:
    nan = math.nan
    return Estimate(m, nan, nan, nan, nan, n, float(n), confidence, "single")


def _t_estimate(x: np.ndarray, confidence: float, name: str, method: str = "t") -> Estimate:
    n = x.size
    m, s = _mean_std(x, name)
    if n == 1:
        return _single(m, 1, confidence)
    sem = s / math.sqrt(n)
    lo, hi = _interval(m, sem, _t_quantile(confidence, n - 1))
    return Estimate(m, s, sem, lo, hi, n, float(n), confidence, method)


def _affine(e: Estimate, scale: float, offset: float) -> Estimate:
    """``offset + scale × e`` (its interval mapped, reordered when ``scale < 0``)."""
    lo, hi = offset + scale * e.ci_low, offset + scale * e.ci_high
    if scale < 0:
        lo, hi = hi, lo
    return dataclasses.replace(
        e,
        mean=offset + scale * e.mean,
        std=abs(scale) * e.std,
        sem=abs(scale) * e.sem,
        ci_low=lo,
        ci_high=hi,
    )


# --- independent replicates ------------------------------------------------------------


def estimate(samples: Any, confidence: float = 0.95, *, nan_policy: str = "raise") -> Estimate:
    """Mean of independent samples (replicates) with its Student-t confidence interval.

    ``mean ± t_{(1+c)/2, n-1} · s/√n`` with ``s`` the sample standard deviation (ddof 1):
    exact for normal samples, and close for others once n is moderate (the mean is
    nearly normal). Constant samples give ``std = sem = 0`` and an interval of zero
    width at the mean (exactly: the mean is computed about the first sample). One
    sample gives its value with NaN ``std``, ``sem`` and interval, method "single".

    Parameters
    ----------
    samples : array_like, shape (n,)
        One metric's value per replicate, finite, in its own unit.
    confidence : float, default 0.95
        Confidence level, strictly between 0 and 1.
    nan_policy : {"raise", "omit"}, default "raise"
        What a NaN sample (a failed replicate) does: raise, or be dropped (``n`` then
        counts the rest).

    Returns
    -------
    Estimate
        Method "t" (or "single"), ``n_eff = n``.

    Raises
    ------
    ValueError
        If ``samples`` is not a one-dimensional array of real numbers, holds an infinity,
        a NaN (with ``nan_policy="raise"``) or no sample, if ``confidence`` is not a
        number in (0, 1) or ``nan_policy`` is neither "raise" nor "omit".
    """
    c = _confidence(confidence)
    policy = _choice(nan_policy, "nan_policy", NAN_POLICIES)
    x = _samples(samples, "samples", policy)
    return _t_estimate(x, c, "samples")


# --- one long run ----------------------------------------------------------------------


def _default_batches(n: int) -> int:
    return max(2, min(_DEFAULT_BATCHES, n // _MIN_BATCH_LENGTH))


def _lag1(means: np.ndarray) -> float:
    d = means - means.mean()
    denom = float(d @ d)
    return float(d[:-1] @ d[1:]) / denom if denom > 0 else 0.0


def batch_means(series: Any, n_batches: int | None = None, confidence: float = 0.95) -> Estimate:
    """Mean of an autocorrelated series (windows of one long run) by non-overlapping
    batch means.

    The series is cut into ``b`` consecutive batches of equal length ``L = n // b``
    (the ``n - b L`` leftover samples are dropped from the *start*, nearest the
    transient); the batch means are nearly independent and normal once ``L`` exceeds
    the series' correlation time, so the Student-t interval of the ``b`` batch means
    (``b - 1`` degrees of freedom) holds for the series mean (Schmeiser 1982,
    "Batch size effects in the analysis of simulation output", Operations Research
    30(3):556-568, doi:10.1287/opre.30.3.556).

    Default ``b``: 20 batches (Schmeiser: 10 to 30 batches; more add little precision
    and shorten the batches), fewer when the series is short so that each batch holds
    at least 10 samples, and never fewer than 2: ``b = max(2, min(20, n // 10))``.

    The checks, each issuing a :class:`CorrelatedBatchesWarning` (the batches are too
    short and the interval too narrow): the batch length ``L`` is below
    ``5 (tau - 1/tau)``, with ``tau = n / n_eff`` the integrated autocorrelation time of
    the series (Geyer's estimate, see :func:`effective_sample_size`): for an AR(1) with
    that ``tau`` the variance of a batch mean then falls more than 10 % short of its
    large-batch limit (the shortfall is about ``(tau² - 1)/(2 tau L)``; about ``5 tau``
    samples for a long correlation, no bound for white noise), and a 95 % interval
    covers about 93.5 % or less. Or else the lag-1
    autocorrelation ``r1`` of the batch means exceeds ``2.326/√b``, its one-sided 1 %
    bound for independent means (about ``N(-1/b, 1/b)``; checked from 4 batches on).
    The second catches what the first may miss (a drift), but has little power with 20
    batches. A series much shorter than its correlation time underestimates ``tau``;
    the first check may then pass.

    Parameters
    ----------
    series : array_like, shape (n,)
        The samples in time order (e.g. a metric per forcing cycle), finite, at least 2.
    n_batches : int, optional
        Number of batches ``b``, from 2 to n; default the rule above.
    confidence : float, default 0.95
        Confidence level, strictly between 0 and 1.

    Returns
    -------
    Estimate
        Method "batch_means": ``mean`` of the samples used, ``std`` their standard
        deviation (ddof 1), ``sem`` the standard deviation of the batch means over √b,
        ``n`` the samples used (``b L``), ``n_eff = (std/sem)²`` (``n`` for a constant
        series).

    Raises
    ------
    ValueError
        If ``series`` is not a one-dimensional array of at least 2 finite real numbers
        (NaN refused: dropping samples would join ones that are not neighbours in time),
        ``n_batches`` is not an integer from 2 to n or ``confidence`` is not in (0, 1).

    Warns
    -----
    CorrelatedBatchesWarning
        When the batch means are correlated (see above).
    """
    c = _confidence(confidence)
    x = _series(series)
    n = x.size
    b = _default_batches(n) if n_batches is None else _integer(n_batches, "n_batches", 2, n)
    length = n // b
    used = x[n - b * length :]
    means = used.reshape(b, length).mean(axis=1)
    m, s = _mean_std(used, "series")
    sem = _mean_std(means, "series")[1] / math.sqrt(b)
    tau = n / _ess(x, "geyer")
    shortfall = (tau * tau - 1.0) / (2.0 * tau * length)
    if shortfall > _MAX_SHORTFALL:
        need = math.ceil((tau - 1.0 / tau) / (2.0 * _MAX_SHORTFALL))
        warnings.warn(
            f"batch_means: batches of {length} samples are too short for the series' "
            f"integrated autocorrelation time (tau = {tau:.3g} samples, Geyer): the "
            f"variance of a batch mean falls about {100.0 * shortfall:.2g} % short and the "
            f"interval is too narrow; use batches of at least {need} samples (fewer "
            "batches or a longer run)",
            CorrelatedBatchesWarning,
            stacklevel=2,
        )
    elif b >= _LAG1_MIN_BATCHES:
        r1 = _lag1(means)
        bound = _LAG1_Z / math.sqrt(b)
        if r1 > bound:
            warnings.warn(
                f"batch_means: the lag-1 autocorrelation of the {b} batch means of "
                f"{length} samples is {r1:.3f} (above {bound:.3f}): the batches are "
                "shorter than the correlation time, or the series drifts; the interval "
                "is too narrow",
                CorrelatedBatchesWarning,
                stacklevel=2,
            )
    lo, hi = _interval(m, sem, _t_quantile(c, b - 1))
    n_eff = (s / sem) ** 2 if sem > 0 else float(used.size)
    return Estimate(m, s, sem, lo, hi, int(used.size), n_eff, c, "batch_means")


def _autocovariance(x: np.ndarray) -> np.ndarray:
    """Biased (divided by n) sample autocovariance at lags 0 .. n-1, by FFT."""
    n = x.size
    d = x - x.mean()
    import scipy.fft

    size = scipy.fft.next_fast_len(2 * n)
    f = scipy.fft.rfft(d, size)
    return np.asarray(scipy.fft.irfft(f.real**2 + f.imag**2, size)[:n] / n)


def _tau_geyer(gamma: np.ndarray) -> float:
    """Integrated autocorrelation time by Geyer's initial monotone sequence."""
    pairs = gamma.size // 2
    big = gamma[0 : 2 * pairs : 2] + gamma[1 : 2 * pairs : 2]
    stop = np.flatnonzero(big <= 0.0)
    big = big[: stop[0]] if stop.size else big
    big = np.minimum.accumulate(big)
    return float((-gamma[0] + 2.0 * big.sum()) / gamma[0])


def _tau_sokal(gamma: np.ndarray) -> float:
    """Integrated autocorrelation time by Sokal's automatic window."""
    taus = 2.0 * np.cumsum(gamma / gamma[0]) - 1.0
    window = np.arange(taus.size) >= _SOKAL_C * taus
    m = int(np.argmax(window)) if window.any() else taus.size - 1
    return float(taus[m])


def _ess(x: np.ndarray, method: str) -> float:
    n = x.size
    gamma = _autocovariance(x)
    if not gamma[0] > 0.0:
        return float(n)
    tau = _tau_geyer(gamma) if method == "geyer" else _tau_sokal(gamma)
    # Stan's guard (Vehtari et al. 2021): n_eff at most n log10(n), against the
    # vanishing or negative tau of a nearly alternating series; at most n for n < 10.
    tau = max(tau, 1.0 / max(1.0, math.log10(n)))
    return n / tau


def effective_sample_size(series: Any, method: str = "geyer") -> float:
    """Effective sample size of an autocorrelated series: ``n / tau``, with ``tau`` the
    integrated autocorrelation time ``1 + 2 Σ_{k≥1} ρ_k``, so that the variance of the
    series mean is ``var / n_eff``.

    ``"geyer"`` (default): Geyer's initial monotone sequence estimator (Geyer 1992,
    "Practical Markov chain Monte Carlo", Statistical Science 7(4):473-483,
    doi:10.1214/ss/1177011137): the sums of adjacent autocovariances
    ``Γ_m = γ_{2m} + γ_{2m+1}`` are summed up to the first non-positive one and made
    non-increasing. It holds for positively and negatively correlated series (an AR(1)
    with either sign of ρ).

    ``"sokal"``: Sokal's automatic window (Sokal 1997, "Monte Carlo methods in
    statistical mechanics: foundations and new algorithms", in Functional Integration,
    NATO ASI Series B 361, Springer, pp. 131-192, doi:10.1007/978-1-4899-0319-8_6): the
    autocorrelations are summed up to the smallest lag M with ``M ≥ 5 tau(M)``. For
    positively correlated series; it underestimates ``tau`` of an alternating one.

    The autocovariances are the biased (1/n) sample estimates, by FFT. As in Stan
    (Vehtari et al. 2021, "Rank-normalization, folding, and localization: an improved
    R-hat for assessing convergence of MCMC", Bayesian Analysis 16(2):667-718,
    doi:10.1214/20-BA1221), ``tau`` is kept at least ``1/log10(n)`` (``n_eff ≤ n log10
    n``; ``≤ n`` for n < 10). A constant series has ``n_eff = n``.

    Parameters
    ----------
    series : array_like, shape (n,)
        The samples in time order, finite, at least 2.
    method : {"geyer", "sokal"}, default "geyer"
        The estimator of ``tau``.

    Returns
    -------
    float
        ``n_eff``, in samples (may exceed n for an anticorrelated series).

    Raises
    ------
    ValueError
        If ``series`` is not a one-dimensional array of at least 2 finite real numbers
        or ``method`` is neither "geyer" nor "sokal".
    """
    how = _choice(method, "method", ESS_METHODS)
    return _ess(_series(series), how)


def series_estimate(series: Any, confidence: float = 0.95, method: str = "geyer") -> Estimate:
    """Mean of an autocorrelated series with its confidence interval, from its
    effective sample size (or by batch means).

    With ``method`` "geyer" or "sokal": ``sem = std / √n_eff`` (:func:`effective_sample_size`)
    and the interval ``mean ± t_{(1+c)/2, n_eff-1} sem`` (a Student-t quantile with
    fractional degrees of freedom; unbounded, ``(-inf, inf)``, when ``n_eff ≤ 1``: the
    series holds at most one independent sample). With "batch_means":
    :func:`batch_means` with its default batches.

    Parameters
    ----------
    series : array_like, shape (n,)
        The samples in time order (e.g. a metric per forcing cycle of one long run),
        finite, at least 2.
    confidence : float, default 0.95
        Confidence level, strictly between 0 and 1.
    method : {"geyer", "sokal", "batch_means"}, default "geyer"
        How the correlation is accounted for.

    Returns
    -------
    Estimate
        Method "ess_geyer", "ess_sokal" or "batch_means"; ``n`` the samples, ``std``
        their standard deviation (ddof 1).

    Raises
    ------
    ValueError
        If ``series`` is not a one-dimensional array of at least 2 finite real numbers,
        ``confidence`` is not in (0, 1) or ``method`` is not one of the three.

    Warns
    -----
    CorrelatedBatchesWarning
        With "batch_means", as :func:`batch_means`.
    """
    c = _confidence(confidence)
    how = _choice(method, "method", SERIES_METHODS)
    if how == "batch_means":
        return batch_means(series, confidence=c)
    x = _series(series)
    m, s = _mean_std(x, "series")
    n_eff = _ess(x, how)
    sem = s / math.sqrt(n_eff)
    if sem == 0.0:
        lo, hi = m, m
    elif n_eff <= 1.0:
        lo, hi = -math.inf, math.inf
    else:
        lo, hi = _interval(m, sem, _t_quantile(c, n_eff - 1.0))
    return Estimate(m, s, sem, lo, hi, int(x.size), n_eff, c, f"ess_{how}")


# --- two designs -----------------------------------------------------------------------


def difference(
    a: Any,
    b: Any,
    paired: bool = False,
    confidence: float = 0.95,
    *,
    nan_policy: str = "raise",
) -> Estimate:
    """Difference of the means ``mean(a) - mean(b)`` of two designs, with its interval.

    Unpaired (independent replicates of each design): Welch's interval (Welch 1947,
    "The generalization of 'Student's' problem when several different population
    variances are involved", Biometrika 34(1-2):28-35, doi:10.1093/biomet/34.1-2.28),
    ``sem² = s_a²/n_a + s_b²/n_b`` with the Welch-Satterthwaite degrees of freedom; it
    does not assume equal variances. Paired (replicate i of both designs shares its
    perturbation, e.g. the same initial deviation or pitch realization): the Student-t
    interval of the differences ``a_i - b_i``, narrower when the pairs are positively
    correlated.

    Parameters
    ----------
    a, b : array_like, shape (n_a,) and (n_b,)
        The metric's samples of the two designs, finite, in the same unit; equal lengths
        when paired.
    paired : bool, default False
        Whether ``a[i]`` and ``b[i]`` are a pair.
    confidence : float, default 0.95
        Confidence level, strictly between 0 and 1.
    nan_policy : {"raise", "omit"}, default "raise"
        What a NaN does: raise, or be dropped (paired: the whole pair).

    Returns
    -------
    Estimate
        Method "welch" (``std = sqrt(s_a² + s_b²)``, the spread of one replicate's
        difference; ``n = n_a + n_b``) or "paired_t" (``std`` of the differences,
        ``n`` pairs); "single" with NaN uncertainty when a design has one sample (or
        there is one pair). Both designs constant: zero width.

    Raises
    ------
    ValueError
        If ``a`` or ``b`` is not a one-dimensional array of finite real numbers or holds
        no sample (or NaN with ``nan_policy="raise"``), if the lengths differ when
        paired, if ``paired`` is not a bool, ``confidence`` is not in (0, 1) or
        ``nan_policy`` is neither "raise" nor "omit".
    """
    c = _confidence(confidence)
    policy = _choice(nan_policy, "nan_policy", NAN_POLICIES)
    if _paired(paired):
        x, y = _pairs(a, b, policy)
        return _t_estimate(x - y, c, "a - b", method="paired_t")
    x, y = _samples(a, "a", policy), _samples(b, "b", policy)
    (ma, sa), (mb, sb) = _mean_std(x, "a"), _mean_std(y, "b")
    n = x.size + y.size
    if x.size < 2 or y.size < 2:
        return _single(ma - mb, n, c)
    wa, wb = sa**2 / x.size, sb**2 / y.size
    sem = math.sqrt(wa + wb)
    std = math.sqrt(sa**2 + sb**2)
    if sem == 0.0:
        lo = hi = ma - mb
        n_eff = 2.0 * x.size * y.size / n  # the equal-variance limit of (std/sem)²
    else:
        df = (wa + wb) ** 2 / (wa**2 / (x.size - 1) + wb**2 / (y.size - 1))
        lo, hi = _interval(ma - mb, sem, _t_quantile(c, df))
        n_eff = (std / sem) ** 2
    return Estimate(ma - mb, std, sem, lo, hi, n, n_eff, c, "welch")


def _paired(value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"paired must be True or False, got {_checks.brief(value)}")
    return bool(value)


def ratio(
    a: Any,
    b: Any,
    paired: bool = False,
    confidence: float = 0.95,
    method: str = "fieller",
    *,
    nan_policy: str = "raise",
) -> Estimate:
    """Ratio of the means ``mean(a) / mean(b)`` of two designs, with Fieller's interval
    (or the delta method's).

    Fieller's interval (Fieller 1954, "Some problems in interval estimation", Journal
    of the Royal Statistical Society B 16(2):175-185,
    doi:10.1111/j.2517-6161.1954.tb00159.x) is the set of ρ for which
    ``mean(a) - ρ mean(b)`` is not significantly different from zero::

        (ā - ρ b̄)² ≤ q² (v_aa - 2 ρ v_ab + ρ² v_bb)

    with ``v`` the (co)variances of the two means (``v_ab = 0`` unpaired, the sample
    covariance over n when paired) and ``q`` the Student-t quantile: ``n - 1`` degrees
    of freedom paired (exact for bivariate normal pairs), unpaired the
    Welch-Satterthwaite degrees of freedom of ``a - R b`` at the point estimate R (an
    approximation). The interval is bounded when ``b̄`` is significantly non-zero,
    ``b̄² > q² v_bb``, and asymmetric about R; otherwise it is unbounded (the whole line
    or two rays) and reported as ``(-inf, inf)``. Exactly proportional pairs
    (``a_i = k b_i``) give the point ``k`` when bounded and the whole line otherwise:
    both sides of the inequality are then multiples of ``(k - ρ)²``.

    The delta method (``method="delta"``) gives ``R ± q sem``, symmetric and always
    bounded, with ``sem² = (v_aa - 2 R v_ab + R² v_bb) / b̄²``; it agrees with Fieller's
    when ``b̄`` is many standard errors from zero. ``sem`` is this in both methods.

    Parameters
    ----------
    a, b : array_like, shape (n_a,) and (n_b,)
        Numerator and denominator samples, finite, in the same unit; equal lengths when
        paired.
    paired : bool, default False
        Whether ``a[i]`` and ``b[i]`` are a pair (the covariance then enters).
    confidence : float, default 0.95
        Confidence level, strictly between 0 and 1.
    method : {"fieller", "delta"}, default "fieller"
        The interval.
    nan_policy : {"raise", "omit"}, default "raise"
        What a NaN does: raise, or be dropped (paired: the whole pair).

    Returns
    -------
    Estimate
        Dimensionless; ``mean = R``; ``std`` the standard deviation of one replicate
        linearized, ``(a_i - R b_i)/b̄`` (unpaired ``sqrt(s_a² + R² s_b²)/|b̄|``);
        ``n`` as :func:`difference`; method "fieller" or "delta" ("single" with NaN
        uncertainty when a design has one sample).

    Raises
    ------
    ValueError
        As :func:`difference`, and if ``mean(b)`` is zero (the ratio is undefined) or
        ``method`` is neither "fieller" nor "delta".
    """
    return _ratio(a, b, paired, confidence, method, nan_policy, ("a", "b"), "ratio")


def _ratio(
    a: Any,
    b: Any,
    paired: Any,
    confidence: Any,
    method: Any,
    nan_policy: Any,
    names: tuple[str, str],
    caller: str,
) -> Estimate:
    """:func:`ratio`, its messages naming the caller's arguments ``names`` (numerator,
    denominator) and the caller."""
    na, nb = names
    c = _confidence(confidence)
    how = _choice(method, "method", RATIO_METHODS)
    policy = _choice(nan_policy, "nan_policy", NAN_POLICIES)
    pairs = _paired(paired)
    if pairs:
        xs, ys = _pairs(a, b, policy, names)
    else:
        xs, ys = _samples(a, na, policy), _samples(b, nb, policy)
    (ma, sa), (mb, sb) = _mean_std(xs, na), _mean_std(ys, nb)
    if mb == 0.0:
        raise ValueError(f"{caller}: mean({nb}) is zero, the ratio of the means is undefined")
    r = ma / mb
    if pairs:
        n = xs.size
        if n == 1:
            return _single(r, 1, c)
        da, db = xs - xs.mean(), ys - ys.mean()
        # Every (co)variance from centred residuals, not from differences of squares:
        # exactly proportional pairs then give a zero-width interval (when bounded).
        v_aa, v_bb, v_ab = (float(u @ v) / ((n - 1) * n) for u, v in ((da, da), (db, db), (da, db)))
        lin = (xs - r * ys) / mb
        var_r = float(np.var(lin, ddof=1)) / n  # (v_aa - 2 R v_ab + R² v_bb) / b̄²
        std = float(np.std(lin, ddof=1))
        beta = v_ab / v_bb if v_bb > 0 else 0.0
        det = v_bb * float(np.var(da - beta * db, ddof=1)) / n  # v_aa v_bb - v_ab²
        df: float = n - 1
    else:
        n = xs.size + ys.size
        if xs.size < 2 or ys.size < 2:
            return _single(r, n, c)
        v_aa, v_bb, v_ab = sa**2 / xs.size, sb**2 / ys.size, 0.0
        var_r = (v_aa + r**2 * v_bb) / mb**2
        std = math.sqrt(sa**2 + r**2 * sb**2) / abs(mb)
        det = v_aa * v_bb
        wa, wb = v_aa, r**2 * v_bb
        df = (wa + wb) ** 2 / (wa**2 / (xs.size - 1) + wb**2 / (ys.size - 1)) if wa + wb else 1.0
    sem = math.sqrt(var_r)
    n_eff = (std / sem) ** 2 if sem > 0 else float(n)
    q = _t_quantile(c, df)
    if how == "delta":
        lo, hi = _interval(r, sem, q)
    else:
        lo, hi = _fieller(r, mb, v_ab, v_bb, var_r * mb**2, det, q)
    return Estimate(r, std, sem, lo, hi, n, n_eff, c, how)


def _fieller(
    r: float, mb: float, v_ab: float, v_bb: float, v_r: float, det: float, q: float
) -> tuple[float, float]:
    """Fieller's interval, in the form ``[R - w v_ab ± sqrt(w v_r - w² det)] / (1 - g)``
    with ``w = q²/b̄²``, ``g = w v_bb``, ``v_r = v_aa - 2 R v_ab + R² v_bb`` and
    ``det = v_aa v_bb - v_ab²`` (the quadratic's roots divided through by ``b̄²``: no
    squares of the means, so no cancellation between them)."""
    w = q * q / (mb * mb)
    g = w * v_bb
    if not g < 1.0:
        return -math.inf, math.inf
    root = math.sqrt(w * max(v_r - w * max(det, 0.0), 0.0))
    centre = r - w * v_ab
    # A bounded Fieller set holds R (its left side is 0 there); rounding of a zero-width
    # set (proportional pairs) must not put R outside.
    return min((centre - root) / (1.0 - g), r), max((centre + root) / (1.0 - g), r)


def relative_change(
    baseline: Any,
    variant: Any,
    paired: bool = False,
    confidence: float = 0.95,
    method: str = "fieller",
    *,
    nan_policy: str = "raise",
) -> Estimate:
    """Relative change of a metric from ``baseline`` to ``variant`` in %:
    ``100 (mean(variant) / mean(baseline) - 1)``, with the interval of :func:`ratio`
    mapped (positive: the variant is higher). The negative of :func:`reduction`.

    Parameters
    ----------
    baseline : array_like, shape (n_b,)
        The reference design's samples, finite.
    variant : array_like, shape (n_v,)
        The changed design's samples, finite, same unit; as many as ``baseline`` when
        paired.
    paired : bool, default False
        Whether ``baseline[i]`` and ``variant[i]`` are a pair.
    confidence : float, default 0.95
        Confidence level, strictly between 0 and 1.
    method : {"fieller", "delta"}, default "fieller"
        The interval of the ratio ``mean(variant) / mean(baseline)``.
    nan_policy : {"raise", "omit"}, default "raise"
        What a NaN does: raise, or be dropped (paired: the whole pair).

    Returns
    -------
    Estimate
        In %; ``std`` and ``sem`` are the ratio's times 100; an unbounded ratio interval
        stays ``(-inf, inf)``; method "fieller" or "delta" ("single" with NaN
        uncertainty when a design has one sample).

    Raises
    ------
    ValueError
        As :func:`ratio`, with ``variant`` the numerator and ``baseline`` the
        denominator: also if the baseline's mean is zero.
    """
    e = _ratio(
        variant,
        baseline,
        paired,
        confidence,
        method,
        nan_policy,
        ("variant", "baseline"),
        "relative_change",
    )
    return _affine(e, 100.0, -100.0)


def reduction(
    baseline: Any,
    variant: Any,
    paired: bool = False,
    confidence: float = 0.95,
    method: str = "fieller",
    *,
    nan_policy: str = "raise",
) -> Estimate:
    """Reduction of a metric by a design change in %: ``100 (1 - mean(variant) /
    mean(baseline))``, with the interval of :func:`ratio` mapped (positive: the variant
    is lower; e.g. the floating idler's reduction of V_s against the rigid one).

    The reduction is significant at the confidence level when its interval excludes 0
    (``not e.contains(0)``).

    Parameters
    ----------
    baseline : array_like, shape (n_b,)
        The reference design's samples (the rigid idler), finite.
    variant : array_like, shape (n_v,)
        The changed design's samples (the floating idler), finite, same unit; as many as
        ``baseline`` when paired.
    paired : bool, default False
        Whether ``baseline[i]`` and ``variant[i]`` are a pair.
    confidence : float, default 0.95
        Confidence level, strictly between 0 and 1.
    method : {"fieller", "delta"}, default "fieller"
        The interval of the ratio.
    nan_policy : {"raise", "omit"}, default "raise"
        What a NaN does: raise, or be dropped (paired: the whole pair).

    Returns
    -------
    Estimate
        In %; ``std`` and ``sem`` are the ratio's times 100; an unbounded ratio interval
        stays ``(-inf, inf)``; method "fieller" or "delta" ("single" with NaN
        uncertainty when a design has one sample).

    Raises
    ------
    ValueError
        As :func:`ratio`, with ``variant`` the numerator and ``baseline`` the
        denominator: also if the baseline's mean is zero.
    """
    e = _ratio(
        variant,
        baseline,
        paired,
        confidence,
        method,
        nan_policy,
        ("variant", "baseline"),
        "reduction",
    )
    return _affine(e, -100.0, 100.0)


# --- convergence -----------------------------------------------------------------------


def replicates_for(
    samples: Any,
    target_halfwidth: float | None = None,
    *,
    relative: float | None = None,
    confidence: float = 0.95,
) -> int:
    """Replicates needed for a target confidence-interval half-width, from a pilot
    sample.

    The smallest ``n ≥ 2`` with ``t_{(1+c)/2, n-1} · s / √n ≤ h``, ``s`` the pilot's
    standard deviation (ddof 1) and ``h`` the target; the t quantile's dependence on n
    is kept (a search over n, not the normal ``(z s/h)²``). It is a planning number: the
    interval drawn with that many replicates has about the target half-width (its own
    ``s`` scatters about the pilot's). The pilot's replicates count toward it.

    Parameters
    ----------
    samples : array_like, shape (n_pilot,)
        Pilot replicates of the metric, finite, at least 2.
    target_halfwidth : float, optional
        Target half-width in the metric's unit, positive. Exactly one of
        ``target_halfwidth`` and ``relative`` is given.
    relative : float, optional
        Target half-width as a fraction of the pilot's ``|mean|`` (0.05: ±5 %),
        positive.
    confidence : float, default 0.95
        Confidence level, strictly between 0 and 1.

    Returns
    -------
    int
        The total number of replicates, at least 2 (2 for a constant pilot).

    Raises
    ------
    ValueError
        If ``samples`` is not a one-dimensional array of at least 2 finite real numbers,
        if neither or both of ``target_halfwidth`` and ``relative`` are given, either is
        not a positive finite number, ``relative`` is given with a pilot mean of zero,
        or ``confidence`` is not in (0, 1).
    """
    c = _confidence(confidence)
    x = _samples(samples, "samples", minimum=2)
    if (target_halfwidth is None) == (relative is None):
        raise ValueError("replicates_for: give exactly one of target_halfwidth and relative")
    m, s = _mean_std(x, "samples")
    if target_halfwidth is not None:
        h = _checks.positive(target_halfwidth, "target_halfwidth")
    else:
        rel = _checks.positive(relative, "relative")
        if m == 0.0:
            raise ValueError("replicates_for: relative needs a pilot mean other than zero")
        h = rel * abs(m)
    if s == 0.0:
        return 2

    def fits(k: int) -> bool:
        return _t_quantile(c, k - 1) * s / math.sqrt(k) <= h

    # t > z: no n below (z s/h)² fits; double up from there, then bisect.
    z = _t_quantile(c, math.inf)
    low = max(2, math.floor((z * s / h) ** 2))
    if fits(low):
        return low
    high = max(low + 1, 2 * low)
    while not fits(high):
        low, high = high, 2 * high
    while high - low > 1:  # invariant: low does not fit, high fits
        mid = (low + high) // 2
        low, high = (low, mid) if fits(mid) else (mid, high)
    return high


def running_estimates(samples: Any, confidence: float = 0.95) -> pandas.DataFrame:
    """The estimate after the first 2, 3, ... n replicates, for a convergence plot (the
    mean and its interval against the number of replicates).

    Parameters
    ----------
    samples : array_like, shape (n,)
        Replicates in the order they were run, finite, at least 2.
    confidence : float, default 0.95
        Confidence level, strictly between 0 and 1.

    Returns
    -------
    pandas.DataFrame
        One row per prefix length ``n`` = 2 .. len(samples), columns
        ``n, mean, std, sem, ci_low, ci_high, n_eff`` (as :func:`estimate` of
        ``samples[:n]``, up to rounding: cumulative sums about the first sample).

    Raises
    ------
    ValueError
        If ``samples`` is not a one-dimensional array of at least 2 finite real numbers
        or ``confidence`` is not in (0, 1).
    """
    import pandas as pd

    c = _confidence(confidence)
    x = _samples(samples, "samples", minimum=2)
    d = x - x[0]
    k = np.arange(1, x.size + 1, dtype=float)
    mean_d = np.cumsum(d) / k
    # Σ (d - mean_d)² from the running sums, about the first sample; clamped at 0.
    ss = np.maximum(np.cumsum(d * d) - k * mean_d**2, 0.0)
    k, mean_d, ss = k[1:], mean_d[1:], ss[1:]
    std = np.sqrt(ss / (k - 1))
    sem = std / np.sqrt(k)
    import scipy.stats

    q = scipy.stats.t.isf((1.0 - c) / 2.0, k - 1)
    mean = x[0] + mean_d
    half = np.where(sem == 0.0, 0.0, q * sem)
    return pd.DataFrame(
        {
            "n": k.astype(int),
            "mean": mean,
            "std": std,
            "sem": sem,
            "ci_low": mean - half,
            "ci_high": mean + half,
            "n_eff": k,
        }
    )


def tolerance_consistency(
    by_rtol: Mapping[float, Any],
    reference: float | None = None,
    confidence: float = 0.95,
) -> pandas.DataFrame:
    """Whether a metric's mean at each solver tolerance lies within the confidence
    interval of the reference (tightest) tolerance's mean: the check that a result is
    not an artefact of ``rtol`` (the metric's mean at every rtol must lie within the
    reference's CI).

    Parameters
    ----------
    by_rtol : mapping of float to array_like or Estimate
        ``rtol -> samples`` (the metric's replicates at that tolerance, passed to
        :func:`estimate`) or ``rtol -> Estimate``; at least two tolerances.
    reference : float, optional
        The tolerance whose interval is the reference, a key of ``by_rtol``; default
        the smallest.
    confidence : float, default 0.95
        Confidence level of the intervals computed from samples (an Estimate keeps its
        own), strictly between 0 and 1.

    Returns
    -------
    pandas.DataFrame
        One row per tolerance, loosest first, columns ``rtol, mean, sem, ci_low,
        ci_high, n, reference`` (True on the reference row), ``shift`` (mean minus the
        reference mean, the metric's unit), ``shift_in_sem`` (shift over the reference's
        sem) and ``within`` (the mean lies in the reference's interval). All of
        ``within`` True: consistent.

    Raises
    ------
    ValueError
        If ``by_rtol`` is not a mapping of at least two positive finite tolerances, a
        value is neither an Estimate nor valid samples for :func:`estimate`,
        ``reference`` is not one of its keys, the reference has no interval (one
        sample), or ``confidence`` is not in (0, 1).
    """
    import pandas as pd

    c = _confidence(confidence)
    if not isinstance(by_rtol, Mapping) or len(by_rtol) < 2:
        raise ValueError(
            "by_rtol must be a mapping rtol -> samples or Estimate with at least two "
            f"tolerances, got {_checks.brief(by_rtol)}"
        )
    found: dict[float, Estimate] = {}
    for key, value in by_rtol.items():
        rtol = _checks.positive(key, "by_rtol key (rtol)")
        if isinstance(value, Estimate):
            found[rtol] = value
        else:
            try:
                found[rtol] = estimate(value, c)
            except ValueError as err:
                raise ValueError(f"by_rtol[{key!r}]: {err}") from None
    if reference is None:
        ref_key = min(found)
    else:
        ref_key = _checks.real(reference, "reference")
        if ref_key not in found:
            raise ValueError(
                f"reference must be one of the tolerances {sorted(found)}, got {reference!r}"
            )
    ref = found[ref_key]
    if math.isnan(ref.ci_low):
        raise ValueError(
            f"the reference rtol {ref_key:g} has no confidence interval (n={ref.n}); "
            "it needs at least two replicates"
        )
    rows = []
    for rtol in sorted(found, reverse=True):
        e = found[rtol]
        shift = e.mean - ref.mean
        if ref.sem > 0:
            in_sem = shift / ref.sem
        else:
            in_sem = 0.0 if shift == 0 else math.copysign(math.inf, shift)
        rows.append(
            {
                "rtol": rtol,
                "mean": e.mean,
                "sem": e.sem,
                "ci_low": e.ci_low,
                "ci_high": e.ci_high,
                "n": e.n,
                "reference": rtol == ref_key,
                "shift": shift,
                "shift_in_sem": in_sem,
                "within": ref.contains(e.mean),
            }
        )
    return pd.DataFrame(rows)


def summarize(
    table: pandas.DataFrame,
    values: str | Sequence[str],
    by: str | Sequence[str] | None = None,
    confidence: float = 0.95,
    *,
    nan_policy: str = "raise",
) -> pandas.DataFrame:
    """Summary of a tidy table of replicates: one row per group and metric with the
    columns of :meth:`Estimate.to_dict` (:func:`estimate` of the group's samples).

    Parameters
    ----------
    table : pandas.DataFrame
        One row per variant × replicate.
    values : str or sequence of str
        The metric columns summarized.
    by : str or sequence of str, optional
        The columns naming a variant (e.g. the swept parameter); default one group.
    confidence : float, default 0.95
        Confidence level, strictly between 0 and 1.
    nan_policy : {"raise", "omit"}, default "raise"
        What a NaN sample does: raise, or be dropped.

    Returns
    -------
    pandas.DataFrame
        The ``by`` columns, ``metric`` (the value column's name), then
        ``mean, std, sem, ci_low, ci_high, n, n_eff``; groups in sorted order, metrics
        in the order given.

    Raises
    ------
    ValueError
        If ``table`` is not a DataFrame, a column of ``values`` or ``by`` is missing,
        ``values`` is empty, a group's samples are invalid for :func:`estimate` (the
        message names the group and the metric), or ``confidence`` or ``nan_policy``
        is invalid.
    """
    import pandas as pd

    c = _confidence(confidence)
    policy = _choice(nan_policy, "nan_policy", NAN_POLICIES)
    if not isinstance(table, pd.DataFrame):
        raise ValueError(f"table must be a pandas.DataFrame, got {type(table).__name__}")
    metrics = [values] if isinstance(values, str) else list(values)
    keys = [] if by is None else ([by] if isinstance(by, str) else list(by))
    if not metrics:
        raise ValueError("values must name at least one column")
    for col in metrics + keys:
        if col not in table.columns:
            raise ValueError(f"table has no column {col!r} (columns: {list(table.columns)})")
    groups = table.groupby(keys, sort=True) if keys else [((), table)]
    rows = []
    for key, part in groups:
        labels = key if isinstance(key, tuple) else (key,)
        for metric in metrics:
            try:
                e = estimate(part[metric].to_numpy(), c, nan_policy=policy)
            except ValueError as err:
                where = ", ".join(f"{k}={v!r}" for k, v in zip(keys, labels))
                raise ValueError(f"{metric}{' at ' + where if where else ''}: {err}") from None
            rows.append({**dict(zip(keys, labels)), "metric": metric, **e.to_dict()})
    return pd.DataFrame(rows)
