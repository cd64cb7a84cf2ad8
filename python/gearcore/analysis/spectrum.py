"""Amplitude and order spectra, Hilbert envelopes and envelope spectra (scipy.fft/scipy.signal).

Scaling convention: single-sided *amplitude* (peak) spectra, so that a sine
``A cos(2 pi f0 t + phi)`` whose frequency ``f0`` falls on a bin centre reads exactly ``A``
at that bin, whatever the window (the coherent gain ``sum(w) / n`` is divided out).
Off a bin centre the reading falls by the window's scalloping loss (Hann: at most 1.42 dB,
a factor 0.8488 half-way between bins; flat top: < 0.01 dB) and the energy leaks into
neighbouring bins. This is the scaling of MATLAB's ``tsaresidual``/``tsadifference``
second output ("normalized FFT") and of Harris (1978), not a power spectral density
(use ``scipy.signal.welch`` for that).

References
----------
* F. J. Harris, "On the use of windows for harmonic analysis with the discrete Fourier
  transform", Proc. IEEE 66(1), 51-83, 1978 (coherent gain, scalloping loss).
* R. B. Randall, *Vibration-based Condition Monitoring*, Wiley, 2011, ch. 3 and 5
  (order tracking, envelope analysis).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

# scipy is imported inside the functions: scipy.fft/interpolate/signal take ~1.8 s to
# import, which `import gearcore` should not pay for a simulation-only script.

__all__ = ["amplitude_spectrum", "band_rms", "envelope", "envelope_spectrum", "order_spectrum"]

_SCALINGS = ("amplitude", "rms")


def _array(x: Any, name: str = "x") -> np.ndarray:
    from gearcore.analysis.tsa import SynchronousAverage

    if isinstance(x, SynchronousAverage):
        return x.signal
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers, got {x!r:.80}") from None
    if arr.ndim == 0:
        raise ValueError(f"{name} must have at least one dimension, got the scalar {x!r}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (it contains NaN or inf)")
    return arr


def _axis(axis: Any, ndim: int) -> int:
    if isinstance(axis, bool) or not isinstance(axis, (int, np.integer)):
        raise ValueError(f"axis must be an integer, got {axis!r}")
    ax = int(axis)
    if not -ndim <= ax < ndim:
        raise ValueError(f"axis={axis!r} is out of range for an array of {ndim} dimension(s)")
    return ax % ndim


def _rate(fs: Any, name: str = "fs") -> float:
    if isinstance(fs, bool):
        raise ValueError(f"{name} must be a positive sample rate, got {fs!r}")
    try:
        rate = float(fs)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive sample rate, got {fs!r}") from None
    if not (math.isfinite(rate) and rate > 0.0):
        raise ValueError(f"{name} must be a positive sample rate, got {fs!r}")
    return rate


def band_rms(x: Any, fs: float, band: tuple[float, float], *, axis: int = -1) -> Any:
    """RMS of the part of ``x`` whose frequencies lie in ``band``, by Parseval on the
    rectangular-window DFT: ``sqrt(sum over the bins f_lo <= f <= f_hi of |X_k|² c_k) / n``
    with ``c_k = 2`` for the one-sided bins and 1 at DC and Nyquist.

    Over the whole axis ``(0, fs/2)`` it is the RMS of ``x`` exactly. A tone on a bin
    centre falls entirely in its bin; off a centre it leaks (rectangular window), so a
    band edge should not cut through a tone. Samples are taken as they are: content above
    ``fs/2`` in the sampled process has already folded into the band.

    Parameters
    ----------
    x : array_like
        Uniformly sampled signal(s), any unit.
    fs : float
        Sample rate, Hz.
    band : (float, float)
        ``(f_lo, f_hi)``, Hz, ``0 <= f_lo < f_hi <= fs/2``.
    axis : int
        The time axis (default -1).

    Returns
    -------
    float or numpy.ndarray
        The band's RMS in the unit of ``x`` (an array for a multi-dimensional ``x``).

    Raises
    ------
    ValueError
        If ``x`` has fewer than 2 samples along ``axis`` or is not finite, ``fs`` is not a
        positive rate, or ``band`` is not an increasing pair inside ``[0, fs/2]``.
    """
    from scipy import fft

    arr = _array(x)
    ax = _axis(axis, arr.ndim)
    n = arr.shape[ax]
    if n < 2:
        raise ValueError(f"x needs at least 2 samples along axis {axis}, got {n}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("x must be finite (no NaN or inf)")
    rate = _rate(fs)
    try:
        f_lo, f_hi = (float(v) for v in band)
    except (TypeError, ValueError):
        raise ValueError(f"band must be a pair (f_lo, f_hi) in Hz, got {band!r}") from None
    if not (0.0 <= f_lo < f_hi <= rate / 2):
        raise ValueError(
            f"band must satisfy 0 <= f_lo < f_hi <= fs/2 = {rate / 2:g} Hz, got {band!r}"
        )
    spectrum = fft.rfft(arr, axis=ax)
    freqs = fft.rfftfreq(n, 1.0 / rate)
    weight = np.full(freqs.shape, 2.0)
    weight[0] = 1.0
    if n % 2 == 0:
        weight[-1] = 1.0  # the Nyquist bin is its own mirror
    weight[(freqs < f_lo) | (freqs > f_hi)] = 0.0
    shape = [1] * arr.ndim
    shape[ax] = len(freqs)
    power = np.sum(np.abs(spectrum) ** 2 * weight.reshape(shape), axis=ax)
    out = np.sqrt(power) / n
    return float(out) if np.ndim(out) == 0 else out


def _window(window: Any, n: int) -> np.ndarray:
    import scipy.signal

    if isinstance(window, np.ndarray) or (
        isinstance(window, (list, tuple)) and window and not isinstance(window[0], str)
    ):
        w = np.asarray(window, dtype=np.float64)
        if w.shape != (n,):
            raise ValueError(
                f"window must be a name or an array of length {n}, got an array of shape {w.shape}"
            )
    elif isinstance(window, str) and window == "boxcar":
        w = np.ones(n)  # without importing scipy.signal (~1 s) for FM0 and friends
    else:
        try:
            # DFT-even ("periodic") windows: a bin-centred sine then leaks into no other
            # bin for the cosine-sum windows (Hann, Hamming, Blackman, flat top).
            w = scipy.signal.get_window(window, n, fftbins=True)
        except (TypeError, ValueError) as err:
            raise ValueError(
                f"window={window!r} is not a window scipy.signal.get_window knows ({err})"
            ) from None
    gain = float(np.sum(w))
    if not (math.isfinite(gain) and gain > 0.0):
        raise ValueError(f"window must have a positive sum, got {gain!r}")
    return w


def amplitude_spectrum(
    x: Any,
    fs: float,
    window: Any = "hann",
    *,
    nfft: int | None = None,
    axis: int = -1,
    scaling: str = "amplitude",
) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum of a real signal, corrected for the window's gain.

    ``amp[k] = 2 |X[k]| / sum(w)`` for ``0 < f_k < fs/2`` and ``|X[k]| / sum(w)`` at 0 and
    at the Nyquist frequency, with ``X = rfft(w * x, nfft)``: a sine of amplitude ``A`` at a
    bin centre reads ``A`` (exactly for the rectangular and cosine-sum windows; other
    windows leak ~``|W(2 f0)|`` from the negative-frequency image), and within the
    window's scalloping loss between bins (Harris 1978).

    Parameters
    ----------
    x : array_like
        Signal, any unit U, sampled uniformly along ``axis``.
    fs : float
        Sample rate, Hz (or samples per revolution for an order spectrum).
    window : str, tuple or array_like, default "hann"
        Anything ``scipy.signal.get_window`` accepts (DFT-even form), or the window's
        samples (length n). ``"boxcar"`` for none: right for a whole number of periods.
    nfft : int, optional
        FFT length >= n (zero-padding interpolates the spectrum; the scaling still reads a
        sine's amplitude at its frequency). Default n.
    axis : int, default -1
        Axis along which ``x`` is sampled.
    scaling : {"amplitude", "rms"}, default "amplitude"
        Peak amplitude, or its rms (amplitude / sqrt 2 except at 0 and Nyquist).

    Returns
    -------
    freq : ndarray, shape (nfft // 2 + 1,)
        Bin frequencies, Hz (``scipy.fft.rfftfreq(nfft, 1/fs)``).
    amp : ndarray
        Amplitudes, U, shaped like ``x`` with ``axis`` replaced by the bins.

    Raises
    ------
    ValueError
        If ``x`` is not a finite real array with at least 2 samples along ``axis``,
        ``axis`` is out of range, ``fs`` is not positive, ``nfft`` is below n,
        ``window`` is not a window (or has a non-positive sum) or ``scaling`` is unknown.
    """
    import scipy.fft

    arr = _array(x)
    ax = _axis(axis, arr.ndim)
    rate = _rate(fs)
    n = arr.shape[ax]
    if n < 2:
        raise ValueError(f"x must have at least 2 samples along axis {axis}, got {n}")
    if nfft is None:
        m = n
    else:
        if isinstance(nfft, bool) or not isinstance(nfft, (int, np.integer)) or nfft < n:
            raise ValueError(f"nfft must be an integer >= the signal length {n}, got {nfft!r}")
        m = int(nfft)
    if scaling not in _SCALINGS:
        raise ValueError(f"scaling must be one of {_SCALINGS}, got {scaling!r}")
    w = _window(window, n)
    shape = [1] * arr.ndim
    shape[ax] = n
    spec = scipy.fft.rfft(arr * w.reshape(shape), n=m, axis=ax)
    factor = np.full(m // 2 + 1, 2.0 / np.sum(w))
    factor[0] *= 0.5
    if m % 2 == 0:
        factor[-1] *= 0.5
    if scaling == "rms":
        factor[1 : (m + 1) // 2] /= math.sqrt(2.0)
    shape = [1] * arr.ndim
    shape[ax] = m // 2 + 1
    return scipy.fft.rfftfreq(m, 1.0 / rate), np.abs(spec) * factor.reshape(shape)


def order_spectrum(
    x: Any,
    samples_per_rev: int | None = None,
    window: Any = "boxcar",
    *,
    axis: int = -1,
    scaling: str = "amplitude",
) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum over shaft orders of an angle-resampled signal or a TSA.

    :func:`amplitude_spectrum` with the sample rate in samples per revolution, so the
    abscissa is in orders (cycles per shaft revolution). For a TSA (one periodic
    revolution, the default rectangular window) bin k is order k exactly, without
    leakage: a gear with z teeth peaks at order z and its sidebands at z +- 1.

    Parameters
    ----------
    x : SynchronousAverage or array_like
        A TSA (its ``samples_per_rev`` is used), or any signal sampled uniformly in shaft
        angle, e.g. several revolutions of an angle-resampled signal.
    samples_per_rev : int, optional
        Samples per revolution of ``x``; required unless ``x`` is a
        :class:`~gearcore.analysis.tsa.SynchronousAverage`.
    window : str, tuple or array_like, default "boxcar"
        As :func:`amplitude_spectrum`'s. Use a window ("hann") unless ``x`` holds a whole
        number of revolutions of a periodic signal.
    axis : int, default -1
        Axis along which ``x`` is sampled in angle.
    scaling : {"amplitude", "rms"}, default "amplitude"
        Peak amplitude, or its rms (as :func:`amplitude_spectrum`).

    Returns
    -------
    orders : ndarray, shape (n // 2 + 1,)
        Bin orders, cycles per revolution (a TSA of N samples: 0, 1, ..., N // 2).
    amp : ndarray
        Amplitudes in the unit of ``x``, shaped like ``x`` with ``axis`` replaced by the
        bins.

    Raises
    ------
    ValueError
        If ``samples_per_rev`` is missing for an array, below 2, or contradicts a TSA's,
        or :func:`amplitude_spectrum` refuses the other arguments.
    """
    from gearcore.analysis.tsa import SynchronousAverage

    if isinstance(x, SynchronousAverage):
        if samples_per_rev is not None and samples_per_rev != x.samples_per_rev:
            raise ValueError(
                f"samples_per_rev={samples_per_rev!r} contradicts the TSA's {x.samples_per_rev}"
            )
        samples_per_rev = x.samples_per_rev
    if samples_per_rev is None:
        raise ValueError("samples_per_rev is required unless x is a SynchronousAverage")
    if (
        isinstance(samples_per_rev, bool)
        or not isinstance(samples_per_rev, (int, np.integer))
        or samples_per_rev < 2
    ):
        raise ValueError(f"samples_per_rev must be an integer >= 2, got {samples_per_rev!r}")
    return amplitude_spectrum(x, float(samples_per_rev), window, axis=axis, scaling=scaling)


def envelope(
    x: Any, fs: float, band: tuple[float, float] | None = None, *, order: int = 4, axis: int = -1
) -> np.ndarray:
    """Envelope ``|x + i H[x]|`` of a signal (Hilbert transform), optionally band-passed.

    The analytic signal comes from ``scipy.signal.hilbert`` (an FFT: it treats ``x`` as
    periodic, so the first and last few periods of the lowest frequency present are
    distorted unless ``x`` is periodic, e.g. a TSA). With ``band`` the signal is first
    band-passed by a Butterworth filter run forward and backward (``sosfiltfilt``: zero
    phase, magnitude response squared), the usual demodulation of a resonance excited by
    impacts (Randall 2011, ch. 5).

    Parameters
    ----------
    x : array_like
        Signal, unit U, sampled uniformly at ``fs`` along ``axis``.
    fs : float
        Sample rate, Hz.
    band : (float, float), optional
        Pass band ``(f_low, f_high)``, Hz, with ``0 < f_low < f_high < fs/2``.
    order : int, default 4
        Butterworth order of the band-pass (each pass).
    axis : int, default -1
        Axis along which ``x`` is sampled.

    Returns
    -------
    ndarray
        The envelope, U, shaped like ``x`` (non-negative).

    Raises
    ------
    ValueError
        If ``x`` is not a finite real array, ``axis`` is out of range, ``fs`` is not
        positive, ``band`` is not inside ``(0, fs/2)`` and increasing, ``order`` is not a
        positive integer, or ``x`` is too short for the band-pass filter.
    """
    import scipy.signal

    arr = _array(x)
    ax = _axis(axis, arr.ndim)
    rate = _rate(fs)
    if band is not None:
        try:
            lo, hi = (float(b) for b in band)
        except (TypeError, ValueError):
            raise ValueError(f"band must be a pair (f_low, f_high) in Hz, got {band!r}") from None
        if not (0.0 < lo < hi < 0.5 * rate):
            raise ValueError(
                f"band must satisfy 0 < f_low < f_high < fs/2 = {0.5 * rate!r} Hz, got {band!r}"
            )
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
            raise ValueError(f"order must be a positive integer, got {order!r}")
        sos = scipy.signal.butter(int(order), (lo, hi), btype="bandpass", fs=rate, output="sos")
        try:
            arr = scipy.signal.sosfiltfilt(sos, arr, axis=ax)
        except ValueError as err:
            raise ValueError(
                f"x is too short ({arr.shape[ax]} samples) for the band-pass "
                f"filter of order {order}: {err}"
            ) from None
    return np.abs(scipy.signal.hilbert(arr, axis=ax))


def envelope_spectrum(
    x: Any,
    fs: float,
    band: tuple[float, float] | None = None,
    window: Any = "hann",
    *,
    order: int = 4,
    axis: int = -1,
    scaling: str = "amplitude",
) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum of the envelope (its mean removed) of a signal.

    :func:`envelope` then :func:`amplitude_spectrum`: a carrier ``(1 + m cos 2 pi f_m t)
    A cos 2 pi f_c t`` reads ``m A`` at ``f_m`` (bin-centred). Its mean is removed first so
    the DC line does not leak into the lowest fault frequencies.

    Parameters
    ----------
    x : array_like
        Signal, unit U, sampled uniformly at ``fs`` along ``axis``.
    fs : float
        Sample rate, Hz.
    band : (float, float), optional
        Pass band ``(f_low, f_high)``, Hz, of the band-pass applied before the envelope
        (:func:`envelope`).
    window : str, tuple or array_like, default "hann"
        Window of the spectrum, as :func:`amplitude_spectrum`'s.
    order : int, default 4
        Butterworth order of the band-pass (each pass).
    axis : int, default -1
        Axis along which ``x`` is sampled.
    scaling : {"amplitude", "rms"}, default "amplitude"
        As :func:`amplitude_spectrum`.

    Returns
    -------
    freq : ndarray, shape (n // 2 + 1,)
        Bin frequencies, Hz.
    amp : ndarray
        Envelope amplitude spectrum, in the unit of ``x``, shaped like ``x`` with
        ``axis`` replaced by the bins.

    Raises
    ------
    ValueError
        If :func:`envelope` or :func:`amplitude_spectrum` refuses its arguments.
    """
    env = envelope(x, fs, band, order=order, axis=axis)
    env = env - np.mean(env, axis=axis, keepdims=True)
    return amplitude_spectrum(env, fs, window, axis=axis, scaling=scaling)
