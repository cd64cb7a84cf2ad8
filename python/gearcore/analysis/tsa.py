"""Time-synchronous averaging and the regular, residual and difference signals of a gear.

Time-synchronous averaging (TSA) resamples a vibration signal onto a fixed grid of shaft
angle, cuts it into whole revolutions and averages them: everything locked to the shaft
(the gear's mesh tone, its sidebands, a damaged tooth's impact once per revolution)
survives, anything not synchronous with it (noise, other shafts, bearings) falls by
``1/sqrt(M)`` with ``M`` revolutions. Because the grid is in angle, not in time, the
average is valid at varying speed (McFadden 1987; Braun 1975).

One averaged revolution of ``N`` samples is periodic, so its discrete Fourier transform
has a bin at every integer *shaft order* ``k`` (k cycles per revolution) and nothing in
between: bin ``k`` is order ``k`` exactly. A gear with ``z`` teeth on the synchronized
shaft meshes at order ``z``. The regular, residual and difference signals are formed by
keeping or zeroing whole order bins (``scipy.fft``; zero-phase, no leakage, no filter
transient), as MATLAB's ``tsaregular``/``tsaresidual``/``tsadifference`` do in their
default frequency domain:

* **regular** = the mean (order 0) + shaft orders ``1..shaft_harmonics`` + mesh
  harmonics ``k z`` for ``k = 1..mesh_harmonics``;
* **residual** = TSA - regular (Lebold et al. 2000: "the TSA with the shaft frequency and
  its harmonics and the mesh frequency and its harmonics removed");
* **difference** = residual - the sidebands ``k z +- j`` (``j = 1..sidebands``, first
  order by default) of every mesh harmonic kept in the regular signal (Lebold et al. 2000:
  "the TSA with the regular meshing components - shaft and mesh orders and their
  harmonics and the first-order sidebands of the mesh orders - removed").

So ``TSA = regular + residual`` and ``residual = difference + sidebands``, exactly.

Where the sources differ or are silent, this module chooses (and says so):

* "shaft frequency and its harmonics" cannot mean *all* integer orders (every component of
  a TSA is one); the regular signal keeps orders ``1..shaft_harmonics``, default 2 as
  MATLAB's ``NumHarmonics`` default.
* Mesh harmonics: default *all* below the Nyquist order ``N // 2`` (Lebold, Stewart: "the
  mesh frequency and its harmonics"); MATLAB keeps ``NumHarmonics`` = 2 by default, which
  leaves the third and higher mesh harmonics in the residual and difference signals and
  pulls a healthy gear's FM4 below 3.
* The mean (order 0) belongs to the regular signal, so residual and difference signals
  have zero mean.

References
----------
* P. D. McFadden, "A revised model for the extraction of periodic waveforms by time
  domain averaging", Mech. Syst. Signal Process. 1(1), 83-95, 1987.
* M. Lebold, K. McClintic, R. Campbell, C. Byington, K. Maynard, "Review of vibration
  analysis methods for gearbox diagnostics and prognostics", Proc. 54th Meeting of the
  Society for Machinery Failure Prevention Technology (MFPT), 623-634, 2000.
* MathWorks, Predictive Maintenance Toolbox: ``tsaregular``, ``tsaresidual``,
  ``tsadifference``; Signal Processing Toolbox: ``tsa``.
"""

from __future__ import annotations

import dataclasses
import math
import operator
from typing import Any

import numpy as np

# scipy is imported inside the functions: scipy.fft/interpolate/signal take ~1.8 s to
# import, which `import gearcore` should not pay for a simulation-only script.

__all__ = [
    "Decomposition",
    "SynchronousAverage",
    "decompose",
    "difference",
    "regular",
    "residual",
    "synchronous_average",
]

_TWO_PI = 2.0 * math.pi
DEFAULT_SHAFT_HARMONICS = 2
_METHODS = ("cubic", "linear")
_BLOCK_POINTS = 1 << 20  # grid points resampled per block of revolutions
_MARGIN = 32  # samples beyond a block in its spline


# -- argument checks ------------------------------------------------------------------


def _int(value: Any, name: str, minimum: int) -> int:
    if isinstance(value, bool):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    try:
        out = operator.index(value)
    except TypeError:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}") from None
    if out < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return out


def _real_array(value: Any, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers, got {value!r:.80}") from None
    if arr.ndim == 0:
        raise ValueError(f"{name} must have at least one dimension, got the scalar {value!r}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr.ravel()))[0])
        raise ValueError(
            f"{name} must be finite, got {float(arr.ravel()[bad])!r} at flat index {bad}"
        )
    return arr


def _increasing(value: Any, name: str, n: int | None = None) -> np.ndarray:
    arr = _real_array(value, name)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise ValueError(f"{name} must have one value per sample of x ({n}), got {arr.size}")
    step = np.diff(arr)
    if np.any(step <= 0.0):
        i = int(np.flatnonzero(step <= 0.0)[0])
        raise ValueError(
            f"{name} must be strictly increasing, got {name}[{i}] = {arr[i]!r} followed by "
            f"{name}[{i + 1}] = {arr[i + 1]!r}"
        )
    return arr


def _times(fs: Any, t: Any, n: int) -> np.ndarray | None:
    if fs is not None and t is not None:
        raise ValueError("give the sample rate fs or the sample times t, not both")
    if fs is not None:
        if isinstance(fs, bool):
            raise ValueError(f"fs must be a positive sample rate in Hz, got {fs!r}")
        try:
            rate = float(fs)
        except (TypeError, ValueError):
            raise ValueError(f"fs must be a positive sample rate in Hz, got {fs!r}") from None
        if not (math.isfinite(rate) and rate > 0.0):
            raise ValueError(f"fs must be a positive sample rate in Hz, got {fs!r}")
        return np.arange(n, dtype=np.float64) / rate
    if t is not None:
        return _increasing(t, "t", n)
    return None


def _pulse_times(tacho: Any, times: np.ndarray) -> np.ndarray:
    """Pulse times (s) from pulse times or from a pulse train sampled with x."""
    arr = _real_array(tacho, "tacho")
    if arr.ndim != 1:
        raise ValueError(f"tacho must be one-dimensional, got shape {arr.shape}")
    if arr.size != times.size:
        return _increasing(arr, "tacho")
    # A pulse train: rising crossings of the level half-way between its extremes, placed
    # between samples by linear interpolation (resolution well below one sample). With
    # hysteresis: a crossing counts only if the train fell below the quarter level since
    # the previous crossing, so noise on an edge does not trigger twice. The first
    # crossing also counts without a low before it if the train was never above the mid
    # level before it (the record starts on a rising edge, between the quarter and the
    # mid level); noise on a falling edge at the start still does not trigger.
    lo, hi = float(arr.min()), float(arr.max())
    if hi == lo:
        raise ValueError(f"tacho is a constant pulse train (every sample {lo!r}): no pulses")
    level = 0.5 * (lo + hi)
    i = np.flatnonzero((arr[:-1] < level) & (arr[1:] >= level))
    low = np.flatnonzero(arr < lo + 0.25 * (hi - lo))
    last_low = np.searchsorted(low, i, side="right") - 1
    last_low_index = np.where(last_low >= 0, low[np.maximum(last_low, 0)], -1)
    previous = np.concatenate(([-1], i[:-1]))
    keep = last_low_index > previous
    if i.size and not keep[0] and arr[: i[0] + 1].max() < level:
        keep[0] = True
    i = i[keep]
    frac = (level - arr[i]) / (arr[i + 1] - arr[i])
    return times[i] + frac * (times[i + 1] - times[i])


def _tsa_array(x: Any, name: str = "x") -> np.ndarray:
    if isinstance(x, SynchronousAverage):
        return x.signal
    arr = _real_array(x, name)
    if arr.shape[-1] < 4:
        raise ValueError(
            f"{name} must hold one revolution of at least 4 samples along its last axis, "
            f"got shape {arr.shape}"
        )
    return arr


# -- the average ------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True, eq=False)
class SynchronousAverage:
    """One time-synchronously averaged shaft revolution.

    ``numpy.asarray(avg)`` is ``avg.signal``; the functions of :mod:`gearcore.analysis.tsa`,
    :mod:`~gearcore.analysis.indicators` and :func:`~gearcore.analysis.spectrum.order_spectrum`
    accept the object wherever they take a TSA.

    Attributes
    ----------
    signal : ndarray, shape (..., samples_per_rev)
        The averaged revolution, in the units of ``x``; sample ``j`` is at shaft angle
        ``start_angle + angle[j]`` (mod 2 pi).
    angle : ndarray, shape (samples_per_rev,)
        Angle of each sample within the revolution, rad: ``2 pi j / samples_per_rev``.
    revolutions : int
        Number M of whole revolutions averaged.
    samples_per_rev : int
        Samples per revolution N of the angle grid; bin k of its DFT is shaft order k.
    start_angle : float
        Shaft angle, rad, at which the first averaged revolution begins: the first
        multiple of 2 pi reached by ``angle``, or 0 at the first tacho pulse.
    shaft_frequency : float
        Mean shaft speed over the averaged revolutions, rev/s (Hz); NaN if the sample
        times were not given (angle without fs or t). Order k is k * shaft_frequency Hz.
    """

    signal: np.ndarray
    angle: np.ndarray
    revolutions: int
    samples_per_rev: int
    start_angle: float
    shaft_frequency: float

    def __array__(self, dtype=None, copy=None):
        if dtype is None:
            return self.signal
        return self.signal.astype(dtype)

    def __repr__(self) -> str:
        return (
            f"SynchronousAverage(revolutions={self.revolutions}, "
            f"samples_per_rev={self.samples_per_rev}, shape={self.signal.shape}, "
            f"shaft_frequency={self.shaft_frequency:.6g} Hz)"
        )


def synchronous_average(
    x: Any,
    *,
    fs: float | None = None,
    t: Any = None,
    angle: Any = None,
    tacho: Any = None,
    pulses_per_rev: int = 1,
    samples_per_rev: int | None = None,
    revolutions: int | None = None,
    method: str = "cubic",
) -> SynchronousAverage:
    """Time-synchronous average of ``x`` over whole shaft revolutions, in angle.

    The signal is interpolated, as a function of shaft angle, onto ``samples_per_rev``
    equally spaced angles per revolution over ``M`` whole revolutions, and the
    revolutions are averaged sample by sample (the angle-domain TSA of McFadden 1987;
    MATLAB's ``tsa`` resamples the same way between tacho pulses). Interpolating in angle
    makes the average valid at varying speed: at constant speed it is the classical
    time-domain average.

    Parameters
    ----------
    x : array_like, shape (..., n)
        Signal samples along the last axis (any unit); leading axes are channels sharing
        the same timing.
    fs : float, optional
        Sample rate, Hz (samples at ``k / fs``). Give ``fs`` or ``t`` with ``tacho``;
        with ``angle`` they only set :attr:`SynchronousAverage.shaft_frequency`.
    t : array_like, shape (n,), optional
        Sample times, s, strictly increasing (non-uniform sampling is allowed).
    angle : array_like, shape (n,), optional
        Shaft angle at each sample, rad, strictly increasing (a shaft turning backwards:
        pass ``-angle``). A simulation gives it exactly:
        ``Solution.position(dof)``. The average starts at the first multiple of 2 pi
        reached, so averages of different runs are aligned to the shaft's zero angle.
    tacho : array_like, optional
        Tachometer: either the pulse times, s (strictly increasing, ``pulses_per_rev``
        pulses per revolution, the first pulse is angle 0), or a pulse train sampled with
        ``x`` (an array of length n; its rising crossings of the mid level are the
        pulses, with hysteresis: the train must fall below the quarter level between
        pulses). The angle between pulses is a not-a-knot cubic spline through the
        pulses: exact for a constant angular acceleration. Give ``angle`` or ``tacho``.
    pulses_per_rev : int, default 1
        Tacho pulses per shaft revolution (equally spaced in angle).
    samples_per_rev : int, optional
        Samples N per revolution of the result. Default: the smallest power of two at
        least the largest number of original sample intervals in any averaged revolution
        (the slowest one), so the resampling does not decimate (no aliasing beyond the
        original sampling's).
    revolutions : int, optional
        Average the first M whole revolutions; default all whole revolutions available.
    method : {"cubic", "linear"}, default "cubic"
        Interpolation in angle. A tone of 20 original samples per period comes through
        the cubic (not-a-knot) spline to ~3e-5 of its amplitude; linear interpolation
        attenuates it by ~1 %.

    Returns
    -------
    SynchronousAverage
        ``signal`` (..., N), the angle grid, M, N, the start angle and the mean shaft
        frequency.

    Raises
    ------
    ValueError
        Naming the argument: both or neither of ``angle``/``tacho``; ``fs`` with ``t``;
        a length that does not match ``x``; a non-increasing ``angle``, ``t`` or pulse
        time; non-finite values; fewer whole revolutions than one (or than
        ``revolutions``); ``tacho`` without ``fs`` or ``t``.
    """
    import scipy.interpolate

    xs = _real_array(x, "x")
    n = xs.shape[-1]
    if n < 2:
        raise ValueError(
            f"x must have at least 2 samples along its last axis, got shape {xs.shape}"
        )
    if method not in _METHODS:
        raise ValueError(f"method must be one of {_METHODS}, got {method!r}")
    if (angle is None) == (tacho is None):
        raise ValueError(
            "give exactly one of angle (rad per sample) or tacho (pulses), "
            f"got angle={'None' if angle is None else 'array'}, "
            f"tacho={'None' if tacho is None else 'array'}"
        )
    times = _times(fs, t, n)

    if angle is not None:
        theta = _increasing(angle, "angle", n)
        # The first multiple of 2 pi at or after the first sample; an angle a rounding
        # error short of a multiple counts as on it (an integrator's 0 may be -1e-17).
        k0 = theta[0] / _TWO_PI
        start = _TWO_PI * (round(k0) if abs(k0 - round(k0)) < 1e-9 else math.ceil(k0))
        available = math.floor((theta[-1] - start) / _TWO_PI + 1e-9)
        span = f"angle spans {theta[0]!r} .. {theta[-1]!r} rad"
    else:
        if times is None:
            raise ValueError("tacho needs the sample rate fs or the sample times t")
        ppr = _int(pulses_per_rev, "pulses_per_rev", 1)
        pulses = _pulse_times(tacho, times)
        # A revolution counts only if samples cover it: drop pulses outside the record.
        pulses = pulses[(pulses >= times[0]) & (pulses <= times[-1])]
        available = (pulses.size - 1) // ppr if pulses.size else 0
        span = f"tacho has {pulses.size} pulse(s) at {ppr} per revolution"
        if available >= 1:
            pulse_angle = _TWO_PI * np.arange(pulses.size) / ppr
            to_angle = scipy.interpolate.CubicSpline(pulses, pulse_angle)
            # A few samples either side of the pulse span, so the first and last grid
            # points are interpolated, not extrapolated, in x.
            i0 = max(int(np.searchsorted(times, pulses[0])) - 2, 0)
            i1 = min(int(np.searchsorted(times, pulses[-1], side="right")) + 2, n)
            times, xs = times[i0:i1], xs[..., i0:i1]
            theta = to_angle(times)
            if np.any(np.diff(theta) <= 0.0):
                raise ValueError(
                    "tacho: the shaft angle interpolated between the pulses is not "
                    "increasing (the speed changes too fast for the pulse rate, or "
                    "spurious pulses); give more pulses_per_rev or the angle directly"
                )
        start = 0.0

    if revolutions is None:
        m = available
    else:
        m = _int(revolutions, "revolutions", 1)
        if m > available:
            raise ValueError(
                f"revolutions={m} but only {max(available, 0)} whole revolution(s) are "
                f"available ({span})"
            )
    if m < 1:
        raise ValueError(f"x must cover at least one whole revolution, got none ({span})")

    edges = start + _TWO_PI * np.arange(m + 1)
    bounds = np.searchsorted(theta, edges)
    if samples_per_rev is None:
        # Sample intervals per revolution (count - 1): a sample that rounding puts on
        # both edges of a revolution must not double N.
        most = int(np.max(np.diff(bounds))) - 1
        big_n = 1 << max(3, math.ceil(math.log2(max(most, 1))))
    else:
        big_n = _int(samples_per_rev, "samples_per_rev", 4)

    # Blocks of revolutions bound the memory of long records. Each block's spline runs
    # _MARGIN samples past the block: the not-a-knot end condition's influence decays by
    # 2 - sqrt(3) = 0.27 a sample, so the blocks agree with one global spline to ~1e-18.
    step = _TWO_PI / big_n
    block = max(1, _BLOCK_POINTS // big_n)
    total = np.zeros(xs.shape[:-1] + (big_n,))
    for r0 in range(0, m, block):
        r1 = min(r0 + block, m)
        lo = max(int(bounds[r0]) - _MARGIN, 0)
        hi = min(int(bounds[r1]) + _MARGIN, theta.size)
        knots, values = theta[lo:hi], xs[..., lo:hi]
        if method == "cubic" and knots.size >= 4:
            interp = scipy.interpolate.CubicSpline(knots, values, axis=-1)
        else:
            interp = scipy.interpolate.make_interp_spline(knots, values, k=1, axis=-1)
        grid = start + step * np.arange(r0 * big_n, r1 * big_n, dtype=np.float64)
        resampled = interp(grid)
        total += resampled.reshape(*resampled.shape[:-1], r1 - r0, big_n).sum(axis=-2)
    average = total / m

    if times is not None:
        t0, t1 = np.interp([edges[0], edges[-1]], theta, times)
        shaft_frequency = m / (t1 - t0)
    else:
        shaft_frequency = math.nan
    return SynchronousAverage(
        signal=average,
        angle=(_TWO_PI / big_n) * np.arange(big_n, dtype=np.float64),
        revolutions=m,
        samples_per_rev=big_n,
        start_angle=float(start),
        shaft_frequency=float(shaft_frequency),
    )


# -- regular / residual / difference ------------------------------------------------------


def _order_sets(
    n: int, teeth: Any, shaft_harmonics: Any, mesh_harmonics: Any, sidebands: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Boolean masks over the rfft bins (orders 0..n//2): regular, sidebands, mesh."""
    nyquist = n // 2
    z = _int(teeth, "teeth", 1)
    if z > nyquist:
        raise ValueError(
            f"teeth={z}: the mesh order is above the Nyquist order {nyquist} of a TSA with "
            f"{n} samples per revolution"
        )
    ns = _int(shaft_harmonics, "shaft_harmonics", 0)
    if mesh_harmonics is None:
        nm = nyquist // z
    else:
        nm = _int(mesh_harmonics, "mesh_harmonics", 1)
        if nm * z > nyquist:
            raise ValueError(
                f"mesh_harmonics={nm}: harmonic {nm} of the mesh (order {nm * z}) is above the "
                f"Nyquist order {nyquist} of a TSA with {n} samples per revolution"
            )
    nsb = _int(sidebands, "sidebands", 0)
    if nsb >= z:
        raise ValueError(
            f"sidebands={nsb} must be below teeth={z} (sidebands of adjacent "
            "mesh harmonics would overlap)"
        )
    orders = np.arange(nyquist + 1)
    mesh = np.zeros(nyquist + 1, dtype=bool)
    mesh[z * np.arange(1, nm + 1)] = True
    reg = (orders <= ns) | mesh
    sb = np.zeros(nyquist + 1, dtype=bool)
    for j in range(1, nsb + 1):
        for k in range(1, nm + 1):
            for o in (k * z - j, k * z + j):
                if 0 <= o <= nyquist:
                    sb[o] = True
    sb &= ~reg
    return reg, sb, mesh


def _rfft(x: np.ndarray) -> np.ndarray:
    import scipy.fft

    return scipy.fft.rfft(x, axis=-1)


def _keep(spectrum: np.ndarray, mask: np.ndarray, n: int) -> np.ndarray:
    import scipy.fft

    return scipy.fft.irfft(np.where(mask, spectrum, 0.0), n=n, axis=-1)


@dataclasses.dataclass(frozen=True, eq=False)
class Decomposition:
    """The regular, residual and difference signals of one TSA (see :func:`decompose`).

    Attributes
    ----------
    regular, residual, difference : numpy.ndarray, shape (..., N)
        The three signals, shaped like the TSA and in its units.
    """

    regular: np.ndarray
    residual: np.ndarray
    difference: np.ndarray


def decompose(
    x: Any,
    teeth: int,
    *,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
    mesh_harmonics: int | None = None,
    sidebands: int = 1,
) -> Decomposition:
    """Regular, residual and difference signals of a TSA, from one FFT.

    Parameters
    ----------
    x : SynchronousAverage or array_like, shape (..., N)
        One averaged revolution (N samples along the last axis), or a batch of them.
    teeth : int
        Number of teeth z of the gear on the synchronized shaft: it meshes at order z.
    shaft_harmonics : int, default 2
        Shaft orders ``1..shaft_harmonics`` belong to the regular signal (0: none).
    mesh_harmonics : int, optional
        Mesh harmonics ``k z``, ``k = 1..mesh_harmonics``, in the regular signal; default
        all up to the Nyquist order N // 2.
    sidebands : int, default 1
        Orders ``k z +- 1..sidebands`` around each of those mesh harmonics are removed
        from the residual to form the difference signal (Lebold et al. 2000: first order).

    Returns
    -------
    Decomposition
        ``regular`` (mean + shaft orders + mesh harmonics), ``residual`` (TSA - regular),
        ``difference`` (residual - mesh sidebands); each shaped like ``x``, in its units.
        Definitions and sources: the module docstring of :mod:`gearcore.analysis.tsa`.

    Raises
    ------
    ValueError
        If ``x`` holds fewer than 4 samples per revolution or non-finite values, an
        integer argument is out of range, or an order asked for (``teeth``, its
        ``mesh_harmonics``) is above the Nyquist order N // 2, or ``sidebands >= teeth``.
    """
    arr = _tsa_array(x)
    n = arr.shape[-1]
    reg, sb, _ = _order_sets(n, teeth, shaft_harmonics, mesh_harmonics, sidebands)
    spec = _rfft(arr)
    return Decomposition(
        regular=_keep(spec, reg, n),
        residual=_keep(spec, ~reg, n),
        difference=_keep(spec, ~(reg | sb), n),
    )


def regular(
    x: Any,
    teeth: int,
    *,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
    mesh_harmonics: int | None = None,
) -> np.ndarray:
    """Regular signal of a TSA: its mean, shaft orders and mesh harmonics.

    ``regular = mean + orders 1..shaft_harmonics + orders k z (k = 1..mesh_harmonics)``,
    as MATLAB's ``tsaregular`` (mesh harmonics plus the shaft order and their harmonics)
    and the "regular meshing components" of Lebold et al. (2000) without their sidebands.
    Arguments as :func:`decompose`; returns an array shaped like ``x``.

    Parameters
    ----------
    x : SynchronousAverage or array_like, shape (..., N)
        One averaged revolution (N samples along the last axis, any unit), or a batch.
    teeth : int
        Number of teeth z of the gear on the synchronized shaft: it meshes at order z.
    shaft_harmonics : int, default 2
        Shaft orders ``1..shaft_harmonics`` belong to the regular signal (0: none).
    mesh_harmonics : int, optional
        Mesh harmonics ``k z``, ``k = 1..mesh_harmonics``, in the regular signal; default
        all up to the Nyquist order N // 2.

    Returns
    -------
    numpy.ndarray, shape like ``x``
        The regular signal, in the units of ``x``.

    Raises
    ------
    ValueError
        If ``x`` holds fewer than 4 samples per revolution or non-finite values, an
        integer argument is out of range, or an order asked for (``teeth``, its
        ``mesh_harmonics``) is above the Nyquist order N // 2.
    """
    arr = _tsa_array(x)
    n = arr.shape[-1]
    reg, _, _ = _order_sets(n, teeth, shaft_harmonics, mesh_harmonics, 0)
    return _keep(_rfft(arr), reg, n)


def residual(
    x: Any,
    teeth: int,
    *,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
    mesh_harmonics: int | None = None,
) -> np.ndarray:
    """Residual signal of a TSA: TSA - :func:`regular`.

    Lebold et al. (2000): the TSA with the shaft frequency and its harmonics and the mesh
    frequency and its harmonics removed; MATLAB's ``tsaresidual``. Zero mean. Input of
    NA4 (Zakrajsek 1993). Arguments as :func:`decompose`; returns an array shaped like
    ``x``.

    Parameters
    ----------
    x : SynchronousAverage or array_like, shape (..., N)
        One averaged revolution (N samples along the last axis, any unit), or a batch.
    teeth : int
        Number of teeth z of the gear on the synchronized shaft: it meshes at order z.
    shaft_harmonics : int, default 2
        Shaft orders ``1..shaft_harmonics`` belong to the regular signal (0: none).
    mesh_harmonics : int, optional
        Mesh harmonics ``k z``, ``k = 1..mesh_harmonics``, in the regular signal; default
        all up to the Nyquist order N // 2.

    Returns
    -------
    numpy.ndarray, shape like ``x``
        The residual signal, in the units of ``x``. Zero mean.

    Raises
    ------
    ValueError
        If ``x`` holds fewer than 4 samples per revolution or non-finite values, an
        integer argument is out of range, or an order asked for (``teeth``, its
        ``mesh_harmonics``) is above the Nyquist order N // 2.
    """
    arr = _tsa_array(x)
    n = arr.shape[-1]
    reg, _, _ = _order_sets(n, teeth, shaft_harmonics, mesh_harmonics, 0)
    return _keep(_rfft(arr), ~reg, n)


def difference(
    x: Any,
    teeth: int,
    *,
    shaft_harmonics: int = DEFAULT_SHAFT_HARMONICS,
    mesh_harmonics: int | None = None,
    sidebands: int = 1,
) -> np.ndarray:
    """Difference signal of a TSA: :func:`residual` - the mesh sidebands.

    Lebold et al. (2000): the TSA with the regular meshing components (shaft orders, mesh
    harmonics and the first-order sidebands ``k z +- 1`` of the mesh harmonics) removed;
    MATLAB's ``tsadifference`` (``NumSidebands`` = ``sidebands``). Zero mean. Input of
    FM4 (Stewart 1977), M6A and M8A (Martin 1989). Arguments as :func:`decompose`;
    returns an array shaped like ``x``.

    Parameters
    ----------
    x : SynchronousAverage or array_like, shape (..., N)
        One averaged revolution (N samples along the last axis, any unit), or a batch.
    teeth : int
        Number of teeth z of the gear on the synchronized shaft: it meshes at order z.
    shaft_harmonics : int, default 2
        Shaft orders ``1..shaft_harmonics`` belong to the regular signal (0: none).
    mesh_harmonics : int, optional
        Mesh harmonics ``k z``, ``k = 1..mesh_harmonics``, in the regular signal; default
        all up to the Nyquist order N // 2.
    sidebands : int, default 1
        Orders ``k z +- 1..sidebands`` around each mesh harmonic are removed as well.

    Returns
    -------
    numpy.ndarray, shape like ``x``
        The difference signal, in the units of ``x``. Zero mean.

    Raises
    ------
    ValueError
        If ``x`` holds fewer than 4 samples per revolution or non-finite values, an
        integer argument is out of range, or an order asked for (``teeth``, its
        ``mesh_harmonics``) is above the Nyquist order N // 2, or ``sidebands >= teeth``.
    """
    return decompose(
        x,
        teeth,
        shaft_harmonics=shaft_harmonics,
        mesh_harmonics=mesh_harmonics,
        sidebands=sidebands,
    ).difference
