"""Signal statistics in the C++ core: RMS, peak, crest factor, moments, kurtosis.

Every function reduces along ``axis`` (default: the last) of an array of any shape and
returns a float for 1-D input, else an array of the remaining shape. float32 and float64
are read in place (any strides, no copy) and accumulated in double precision; other real
dtypes are converted to float64 first.

The reductions are numerically stable: each cache-sized block of 2048 samples is reduced
in two passes (its mean, then the powers of the deviations from it) and the blocks are
merged pairwise with the update formulas of Chan, Golub & LeVeque (1979) and Pebay (2008,
Sandia report SAND2008-6212). A signal riding on an offset of 1e9 keeps its kurtosis to
~1e-7 relative, where raw power sums lose every digit. Results do not depend on the
number of threads, bit for bit.

Every statistic is finite wherever its value is representable in float64: a block whose
values or deviations are beyond ~2^+-200 (their 4th powers would over- or underflow), or
beyond 2^1000, or denormal, is first scaled by a power of two (exact), as BLAS ``nrm2``
does, and its central sums are kept in that scale; ordinary signals never take that path.
So the RMS of values of 1e200 is 1e200, the kurtosis of data of spread 1e152 about 1e160
is right (to the ~1e-8 of the spread that the block means' rounding costs at that
offset), and the RMS of denormals is not 0. A variance that is not representable (1e400)
is inf; its standard deviation (1e200) is still returned.

Conventions
-----------
* Moments are the population (biased) estimators, as ``scipy.stats`` defaults.
* :func:`kurtosis` is Pearson's (Gaussian = 3, sine = 1.5) unless ``fisher=True``;
  note that ``scipy.stats.kurtosis`` defaults to Fisher's (Gaussian = 0).
* ``nan_policy`` is scipy's: ``"propagate"`` (a NaN makes that signal's result NaN),
  ``"raise"`` (ValueError) or ``"omit"`` (NaNs are skipped).
* A constant signal has no defined skewness, kurtosis or higher standardized moment:
  the result is NaN and a :class:`DegenerateSignalWarning` says so. Its crest factor is
  1 unless it is all zeros (NaN: 0/0). A signal counts as constant when its standard
  deviation is at most 4 eps |mean| (variation at the rounding level of the mean),
  whatever its magnitude.
* ``threads`` (default: all cores) splits batches of signals, or a single long signal,
  over C++ threads with the GIL released.
"""

from __future__ import annotations

import operator
import warnings
from typing import Any, NamedTuple

import numpy as np

from gearcore import _core

__all__ = [
    "DegenerateSignalWarning",
    "Moments",
    "crest_factor",
    "kurtosis",
    "mean",
    "moments",
    "peak",
    "peak_to_peak",
    "rms",
    "skewness",
    "standardized_moment",
    "std",
    "var",
]

_NAN_POLICIES = ("propagate", "raise", "omit")


class DegenerateSignalWarning(RuntimeWarning):
    """A statistic is undefined for some signal (constant, or no samples left)."""


def _signal(x: Any) -> np.ndarray:
    """``x`` as an array the core reads in place where it can."""
    if type(x) is np.ndarray and x.dtype.char in "df" and x.dtype.isnative:
        arr = x
    else:
        arr = np.asarray(x)
        if arr.dtype.kind == "c":
            raise ValueError("x must be real, got a complex array")
        if not (arr.dtype.kind == "f" and arr.dtype.itemsize in (4, 8) and arr.dtype.isnative):
            try:
                arr = arr.astype(np.float64)
            except (TypeError, ValueError):
                raise ValueError(
                    f"x must be an array of real numbers, got dtype {arr.dtype}"
                ) from None
    if arr.ndim == 0:
        raise ValueError("x must have at least one dimension, got a scalar")
    if not arr.flags.aligned:  # strides that are not whole elements
        arr = np.ascontiguousarray(arr)
    return arr


def _options(axis: Any, nan_policy: Any, threads: Any) -> tuple[int, bool, int]:
    try:
        axis = operator.index(axis)
    except TypeError:
        raise ValueError(f"axis must be an integer, got {axis!r}") from None
    if nan_policy not in _NAN_POLICIES:
        raise ValueError(f"nan_policy must be one of {_NAN_POLICIES}, got {nan_policy!r}")
    if threads is None:
        threads = 0
    else:
        try:
            threads = operator.index(threads)
        except TypeError:
            raise ValueError(
                f"threads must be a positive integer or None, got {threads!r}"
            ) from None
        if threads < 1:
            raise ValueError(f"threads must be a positive integer or None, got {threads!r}")
    return axis, nan_policy == "omit", threads


def _check(
    what: str, nan_policy: str, with_nan: int, constant: int, empty: int, normalized: bool
) -> None:
    if nan_policy == "raise" and with_nan:
        raise ValueError(f"x contains NaN ({with_nan} signal(s)) and nan_policy='raise'")
    if empty:
        warnings.warn(
            f"{what}: {empty} signal(s) have no samples left after omitting NaN; result is NaN",
            DegenerateSignalWarning,
            stacklevel=3,
        )
    if normalized and constant:
        warnings.warn(
            f"{what}: {constant} signal(s) are constant, so the normalized moment is "
            "undefined; result is NaN",
            DegenerateSignalWarning,
            stacklevel=3,
        )


def _stat(
    name: str,
    x: Any,
    axis: Any,
    nan_policy: Any,
    threads: Any,
    ddof: float = 0.0,
    normalized: bool = False,
) -> Any:
    arr = _signal(x)
    ax, omit, nthreads = _options(axis, nan_policy, threads)
    value, with_nan, constant, empty = _core.signal_stat(arr, ax, name, omit, float(ddof), nthreads)
    if with_nan or empty or (normalized and constant):
        _check(name, nan_policy, with_nan, constant, empty, normalized)
    return value


def mean(x: Any, axis: int = -1, *, nan_policy: str = "propagate", threads: int | None = None):
    """Arithmetic mean along ``axis``.

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    float or numpy.ndarray
        The mean, x's unit;
        a float for 1-D ``x``, else an array of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.
    """
    return _stat("mean", x, axis, nan_policy, threads)


def var(
    x: Any,
    axis: int = -1,
    *,
    ddof: float = 0.0,
    nan_policy: str = "propagate",
    threads: int | None = None,
):
    """Variance ``sum((x - mean)^2) / (n - ddof)`` along ``axis`` (numpy's convention).

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    ddof : float, default 0.0
        Delta degrees of freedom: the divisor is ``n - ddof``.
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    float or numpy.ndarray
        The variance, x's unit squared;
        a float for 1-D ``x``, else an array of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.
    """
    return _stat("var", x, axis, nan_policy, threads, ddof=ddof)


def std(
    x: Any,
    axis: int = -1,
    *,
    ddof: float = 0.0,
    nan_policy: str = "propagate",
    threads: int | None = None,
):
    """Standard deviation, the square root of :func:`var`.

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    ddof : float, default 0.0
        Delta degrees of freedom: the divisor is ``n - ddof``.
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    float or numpy.ndarray
        The standard deviation, x's unit;
        a float for 1-D ``x``, else an array of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.
    """
    return _stat("std", x, axis, nan_policy, threads, ddof=ddof)


def rms(x: Any, axis: int = -1, *, nan_policy: str = "propagate", threads: int | None = None):
    """Root mean square ``sqrt(mean(x^2))``, formed as ``sqrt(mean^2 + variance)``
    (scaled by a power of two where a square would over- or underflow).

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    float or numpy.ndarray
        The RMS, x's unit;
        a float for 1-D ``x``, else an array of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.
    """
    return _stat("rms", x, axis, nan_policy, threads)


def peak(x: Any, axis: int = -1, *, nan_policy: str = "propagate", threads: int | None = None):
    """Peak value ``max(|x|)``.

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    float or numpy.ndarray
        The peak, x's unit;
        a float for 1-D ``x``, else an array of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.
    """
    return _stat("peak", x, axis, nan_policy, threads)


def peak_to_peak(
    x: Any, axis: int = -1, *, nan_policy: str = "propagate", threads: int | None = None
):
    """Peak-to-peak value ``max(x) - min(x)``.

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    float or numpy.ndarray
        The peak-to-peak value, x's unit;
        a float for 1-D ``x``, else an array of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.
    """
    return _stat("peak_to_peak", x, axis, nan_policy, threads)


def crest_factor(
    x: Any, axis: int = -1, *, nan_policy: str = "propagate", threads: int | None = None
):
    """Crest factor ``peak / rms`` (a sine: sqrt(2); NaN for an all-zero signal).

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    float or numpy.ndarray
        The crest factor, dimensionless;
        a float for 1-D ``x``, else an array of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.
    """
    return _stat("crest_factor", x, axis, nan_policy, threads)


def skewness(x: Any, axis: int = -1, *, nan_policy: str = "propagate", threads: int | None = None):
    """Skewness ``m3 / m2^1.5`` (population moments, as ``scipy.stats.skew``).

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    float or numpy.ndarray
        The skewness, dimensionless;
        a float for 1-D ``x``, else an array of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.

    Warns
    -----
    DegenerateSignalWarning
        For a constant signal (result NaN) or one with no samples left after omitting NaN.
    """
    return _stat("skewness", x, axis, nan_policy, threads, normalized=True)


def kurtosis(
    x: Any,
    axis: int = -1,
    *,
    fisher: bool = False,
    nan_policy: str = "propagate",
    threads: int | None = None,
):
    """Kurtosis ``m4 / m2^2``: Pearson's (Gaussian 3, sine 1.5) or, with ``fisher=True``,
    the excess (Gaussian 0; ``scipy.stats.kurtosis``'s default).

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    fisher : bool, default False
        Subtract 3 (the excess kurtosis, Fisher's definition).
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    float or numpy.ndarray
        The kurtosis, dimensionless;
        a float for 1-D ``x``, else an array of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.

    Warns
    -----
    DegenerateSignalWarning
        For a constant signal (result NaN) or one with no samples left after omitting NaN.
    """
    k = _stat("kurtosis", x, axis, nan_policy, threads, normalized=True)
    return k - 3.0 if fisher else k


def standardized_moment(
    x: Any, k: int, axis: int = -1, *, nan_policy: str = "propagate", threads: int | None = None
):
    """``mean((x - mean)^k) / std^k`` for an integer order 1 <= k <= 64.

    k = 3 is the skewness, 4 the kurtosis, 6 and 8 the moments of the M6A and M8A
    indicators (Martin 1989). Reads the data twice (the mean first).

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    k : int
        The order, 1 <= k <= 64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    float or numpy.ndarray
        The k-th standardized moment, dimensionless;
        a float for 1-D ``x``, else an array of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.

    Warns
    -----
    DegenerateSignalWarning
        For a constant signal (result NaN) or one with no samples left after omitting NaN.
    """
    try:
        order = operator.index(k)
    except TypeError:
        raise ValueError(f"k must be an integer in 1..64, got {k!r}") from None
    if not 1 <= order <= 64:
        raise ValueError(f"k must be an integer in 1..64, got {k!r}")
    arr = _signal(x)
    ax, omit, nthreads = _options(axis, nan_policy, threads)
    value, with_nan, constant, empty = _core.signal_standardized_moment(
        arr, ax, order, omit, nthreads
    )
    if with_nan or empty or constant:
        _check(f"standardized_moment(k={order})", nan_policy, with_nan, constant, empty, True)
    return value


class Moments(NamedTuple):
    """All one-pass statistics of a signal (floats) or of a batch (arrays).

    ``count`` is the number of samples used (NaNs omitted or not); ``mean``, ``std``,
    ``rms``, ``min``, ``max``, ``peak`` and ``peak_to_peak`` carry the signal's unit;
    ``crest_factor``, ``skewness`` and ``kurtosis`` (Pearson's) are dimensionless.
    """

    count: Any
    mean: Any
    std: Any
    rms: Any
    min: Any
    max: Any
    peak: Any
    peak_to_peak: Any
    crest_factor: Any
    skewness: Any
    kurtosis: Any

    def as_dict(self) -> dict[str, Any]:
        """The statistics by name.

        Returns
        -------
        dict
            ``{"count": ..., "mean": ..., ..., "kurtosis": ...}``, in field order.
        """
        return self._asdict()


def moments(
    x: Any, axis: int = -1, *, nan_policy: str = "propagate", threads: int | None = None
) -> Moments:
    """Every statistic of this module (kurtosis Pearson) from one reduction of ``x``.

    Parameters
    ----------
    x : array_like, shape (..., n, ...)
        Samples, any unit (the result carries it); real, float32 and float64 read in
        place, other real dtypes converted to float64.
    axis : int, default -1
        The axis reduced, of length n (the samples of each signal).
    nan_policy : {"propagate", "raise", "omit"}, default "propagate"
        What a NaN does: make that signal's result NaN, raise, or be skipped.
    threads : int or None, default None
        C++ threads (None: all cores); the result does not depend on it.

    Returns
    -------
    Moments
        Fields count (samples used), mean, std, rms, min, max, peak, peak_to_peak (x's unit),
        crest_factor, skewness, kurtosis (dimensionless); floats for 1-D ``x``, else
        arrays of ``x``'s shape without ``axis``.

    Raises
    ------
    ValueError
        If ``x`` is complex, not numeric or a scalar, ``axis`` is not an integer (or out
        of range), ``nan_policy`` or ``threads`` is invalid, or ``x`` holds a NaN and
        ``nan_policy="raise"``.

    Warns
    -----
    DegenerateSignalWarning
        For a constant signal (result NaN) or one with no samples left after omitting NaN.
    """
    arr = _signal(x)
    ax, omit, nthreads = _options(axis, nan_policy, threads)
    values, with_nan, constant, empty = _core.signal_moments(arr, ax, omit, nthreads)
    if with_nan or empty or constant:
        _check("moments", nan_policy, with_nan, constant, empty, True)
    return Moments._make(values)
